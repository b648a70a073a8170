//! The paper's benchmark suite (docs/MODEL.md, *The benchmark suite*; paper section V-A): seeded
//! random instances that are the same on every machine, and the goal dependency graph that decides
//! which are valid.
//!
//! Instance `index` of object count `objects` depends only on `(params, seed, objects, index)`:
//! its random stream is a ChaCha8 generator keyed by a SplitMix64 mix of the three numbers, and
//! coordinates are made from the generator's raw 64-bit words with plain IEEE arithmetic (no
//! library sampling routine whose algorithm could change between versions).

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

use crate::body::ObjectShape;
use crate::geometry::{Point, TOL};
use crate::obstacles::{Obstacle, obstacle_overlaps_disc, obstacles_overlap};
use crate::scene::Scene;

/// Difficulty level of the paper's Table I.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Level {
    /// 4 objects.
    Easy,
    /// 5 or 6 objects.
    Medium,
    /// 7 or 8 objects.
    Hard,
}

impl Level {
    /// `"easy"`, `"medium"` or `"hard"`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Level::Easy => "easy",
            Level::Medium => "medium",
            Level::Hard => "hard",
        }
    }
}

impl std::fmt::Display for Level {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The paper's level of an object count: 4 easy, 5-6 medium, 7-8 hard, otherwise none.
pub fn level_of(objects: usize) -> Option<Level> {
    match objects {
        4 => Some(Level::Easy),
        5 | 6 => Some(Level::Medium),
        7 | 8 => Some(Level::Hard),
        _ => None,
    }
}

/// The shape of a generated suite: floor, disc radius, tunnel width, minimum centre spacing and
/// robot home.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuiteParams {
    /// Floor width `W`.
    pub width: f64,
    /// Floor depth `D`.
    pub depth: f64,
    /// Radius of every disc.
    pub radius: f64,
    /// Tunnel width `w`.
    pub path_width: f64,
    /// Minimum distance between centres within the start and within the goal arrangement.
    pub spacing: f64,
    /// Robot home `p_m`.
    pub home: [f64; 2],
}

/// The scaled suite's default density: objects per paper floor (`20 x 20`), that of 6 objects.
pub const SCALED_DENSITY: f64 = 6.0;

impl SuiteParams {
    /// The paper's suite (section V-A): a 20 x 20 floor, radius 1, path width 4, spacing 4,
    /// home (10, -2).
    pub fn paper() -> Self {
        SuiteParams {
            width: 20.0,
            depth: 20.0,
            radius: 1.0,
            path_width: 4.0,
            spacing: 4.0,
            home: [10.0, -2.0],
        }
    }

    /// The paper's suite with the floor grown for larger object counts, keeping the paper's
    /// density at 6 objects: the floor is square with area `objects * 20 * 20 / 6`, i.e.
    /// `width = depth = sqrt(objects * 400 / 6)`, but never below 20 (so counts up to 6 give the
    /// paper's floor exactly); the home stays 2 in front of the middle of the opening,
    /// `(width / 2, -2)`. Radius, path width and spacing are the paper's.
    pub fn scaled(objects: usize) -> Self {
        SuiteParams::scaled_density(objects, SCALED_DENSITY)
    }

    /// The scaled suite at density `density` (objects per `20 x 20` floor): a square floor of
    /// side `max(20, sqrt(400 objects / density))`, home `(side / 2, -2)`, the paper's radius,
    /// path width and spacing. [`SuiteParams::scaled`] is density 6; density 8 is the paper's
    /// hard level (side `sqrt(50 objects)`). The caller checks that `density` is a positive
    /// number; the instance streams do not depend on it (instance `i` of `objects` objects and
    /// seed `S` draws the same random numbers at every density).
    pub fn scaled_density(objects: usize, density: f64) -> Self {
        let side = (20.0 * 20.0 / density * objects as f64).sqrt().max(20.0);
        SuiteParams {
            width: side,
            depth: side,
            home: [0.5 * side, -2.0],
            ..SuiteParams::paper()
        }
    }
}

/// Why [`try_instance`] gave up: the parameters leave too little room (or are degenerate).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("cannot generate an instance with {objects} objects: {problem}")]
pub struct GenerateError {
    /// The requested object count.
    pub objects: usize,
    /// What went wrong.
    pub problem: String,
}

/// SplitMix64's output function (Steele, Lea, Flood 2014).
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The generator of instance `(seed, objects, index)`: a 32-byte ChaCha8 key from a SplitMix64
/// chain over the three numbers.
fn instance_rng(seed: u64, objects: usize, index: usize) -> ChaCha8Rng {
    let mut h = splitmix64(seed);
    h = splitmix64(h ^ (objects as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
    h = splitmix64(h ^ (index as u64).wrapping_mul(0x8CB9_2BA7_2F3D_8DD7));
    let mut key = [0u8; 32];
    for (k, chunk) in key.chunks_exact_mut(8).enumerate() {
        h = splitmix64(h.wrapping_add(k as u64));
        chunk.copy_from_slice(&h.to_le_bytes());
    }
    ChaCha8Rng::from_seed(key)
}

/// A uniform number in `[lo, hi]` from the top 53 bits of one raw word.
fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    lo + u * (hi - lo)
}

/// Tries per disc before an arrangement is started again.
const TRIES_PER_DISC: usize = 1000;
/// Arrangements started before giving up.
const ARRANGEMENT_RESTARTS: usize = 200;
/// Goal arrangements drawn before giving up on an acyclic goal dependency graph.
const GOAL_DRAWS: usize = 10_000;

/// `objects` centres uniform in `[r, W - r] x [r, D - r]`, pairwise at least `max(spacing, 2r)`
/// apart, by sequential rejection sampling with restarts.
fn arrangement(
    params: &SuiteParams,
    objects: usize,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<Point>, GenerateError> {
    let r = params.radius;
    let (x0, x1, y0, y1) = (r, params.width - r, r, params.depth - r);
    if !(x0 <= x1 && y0 <= y1) {
        return Err(GenerateError {
            objects,
            problem: format!(
                "a disc of radius {r} does not fit on the {} x {} floor",
                params.width, params.depth
            ),
        });
    }
    let min_d = params.spacing.max(2.0 * r);
    let min_d2 = min_d * min_d;
    'restart: for _ in 0..ARRANGEMENT_RESTARTS {
        let mut pts: Vec<Point> = Vec::with_capacity(objects);
        while pts.len() < objects {
            let mut placed = false;
            for _ in 0..TRIES_PER_DISC {
                let p = Point::new(uniform(rng, x0, x1), uniform(rng, y0, y1));
                if pts.iter().all(|q| (p - *q).length_squared() >= min_d2) {
                    pts.push(p);
                    placed = true;
                    break;
                }
            }
            if !placed {
                continue 'restart;
            }
        }
        return Ok(pts);
    }
    Err(GenerateError {
        objects,
        problem: format!(
            "no arrangement with centres {min_d} apart found on the {} x {} floor",
            params.width, params.depth
        ),
    })
}

/// Instance `index` of the suite for `objects` objects and `seed` (docs/MODEL.md, *The benchmark
/// suite*), or why the parameters leave no room for one. Starts are drawn first, then goal
/// arrangements until the goal dependency graph is acyclic; both are uniform with the spacing of
/// `params`. A start drawn within `tol` of its goal is put exactly at the goal, as loading the
/// instance from its file would ([`Scene::snap_starts_to_goals`]).
pub fn try_instance(
    params: &SuiteParams,
    objects: usize,
    seed: u64,
    index: usize,
) -> Result<Scene, GenerateError> {
    let mut rng = instance_rng(seed, objects, index);
    let starts = arrangement(params, objects, &mut rng)?;
    let mut scene = Scene {
        width: params.width,
        depth: params.depth,
        home: Point::new(params.home[0], params.home[1]),
        path_width: params.path_width,
        ids: (0..objects).map(|i| format!("o{i}")).collect(),
        radii: vec![params.radius; objects],
        shapes: vec![ObjectShape::Disc; objects],
        start_angles: vec![0.0; objects],
        goal_angles: vec![0.0; objects],
        starts: starts.clone(),
        goals: Vec::new(),
        check_walls: false,
        obstacles: Vec::new(),
        heights: Default::default(),
    };
    for _ in 0..GOAL_DRAWS {
        scene.goals = arrangement(params, objects, &mut rng)?;
        scene.starts.clone_from(&starts);
        scene.snap_starts_to_goals();
        if find_cycle(&goal_dependency_graph(&scene)).is_none() {
            return Ok(scene);
        }
    }
    Err(GenerateError {
        objects,
        problem: format!(
            "no goal arrangement with an acyclic dependency graph in {GOAL_DRAWS} draws"
        ),
    })
}

/// Instance `index` of the suite (see [`try_instance`]).
///
/// # Panics
/// When the parameters leave no room for `objects` discs (never for [`SuiteParams::paper`] with
/// up to 8 objects, nor for [`SuiteParams::scaled`]); use [`try_instance`] for user input.
pub fn instance(params: &SuiteParams, objects: usize, seed: u64, index: usize) -> Scene {
    match try_instance(params, objects, seed, index) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}

/// Instance `index` of the paper's suite: [`instance`] with [`SuiteParams::paper`].
pub fn paper_instance(objects: usize, seed: u64, index: usize) -> Scene {
    instance(&SuiteParams::paper(), objects, seed, index)
}

/// The planner seed that `msmcts bench` gives the instance with key `key` (its index in a
/// directory, or `objects << 32 | index` in a generated suite) of a benchmark run with seed
/// `seed`: a SplitMix64 mix of the two, so that results depend on the seed and the instance only,
/// not on `--jobs`. Examples that reproduce a bench run use it too.
pub fn case_seed(seed: u64, key: u64) -> u64 {
    let mut z = seed
        ^ key
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(0x632B_E59B_D9B4_E019);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The file stem of a generated instance: `paper-n{objects}-s{seed}-{index}`.
pub fn instance_name(objects: usize, seed: u64, index: usize) -> String {
    format!("paper-n{objects}-s{seed}-{index}")
}

/// Draws per obstacle before an instance is given fewer obstacles than asked for.
pub const OBSTACLE_TRIES: usize = 1000;

/// The obstacle stream of instance `(seed, objects, index)` with `k` obstacles: like
/// [`instance_rng`], keyed by a SplitMix64 chain over the four numbers, started from a different
/// constant so that it never coincides with an instance's own stream.
fn obstacle_rng(seed: u64, objects: usize, index: usize, k: usize) -> ChaCha8Rng {
    let mut h = splitmix64(seed ^ 0x6F62_7374_6163_6C65); // "obstacle"
    h = splitmix64(h ^ (objects as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
    h = splitmix64(h ^ (index as u64).wrapping_mul(0x8CB9_2BA7_2F3D_8DD7));
    h = splitmix64(h ^ (k as u64).wrapping_mul(0xA24B_AED4_963E_E407));
    let mut key = [0u8; 32];
    for (j, chunk) in key.chunks_exact_mut(8).enumerate() {
        h = splitmix64(h.wrapping_add(j as u64));
        chunk.copy_from_slice(&h.to_le_bytes());
    }
    ChaCha8Rng::from_seed(key)
}

/// One obstacle draw (docs/MODEL.md, *Static obstacles*): a disc or a box with equal chance
/// (one word: below one half a disc), the centre uniform over the floor (x, then y), then a
/// disc's radius uniform in `[0.5, 1.5]`, or a box's half extents uniform in `[0.5, 2]` and
/// `[0.25, 1]` and its angle uniform in `[0, pi)`.
fn draw_obstacle(params: &SuiteParams, id: String, rng: &mut ChaCha8Rng) -> Obstacle {
    let disc = uniform(rng, 0.0, 1.0) < 0.5;
    let center = Point::new(
        uniform(rng, 0.0, params.width),
        uniform(rng, 0.0, params.depth),
    );
    if disc {
        Obstacle::disc(id, center, uniform(rng, 0.5, 1.5))
    } else {
        let hx = uniform(rng, 0.5, 2.0);
        let hy = uniform(rng, 0.25, 1.0);
        // [0, pi): the top 53 bits never give exactly 1.
        let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        Obstacle::boxed(id, center, [hx, hy], u * std::f64::consts::PI)
    }
}

/// Whether `o` may join the obstacles of `scene`: inside the floor, overlapping no other
/// obstacle, no start and no goal, and leaving the instance solvable by the rule of
/// [`Scene::obstacle_infeasibility`].
fn obstacle_fits(scene: &Scene, o: &Obstacle) -> bool {
    if !o.inside_floor(scene.width, scene.depth, TOL)
        || scene.obstacles.iter().any(|p| obstacles_overlap(o, p, TOL))
        || (0..scene.len()).any(|j| {
            if scene.is_box(j) {
                scene
                    .body(j, scene.starts[j], scene.start_angles[j])
                    .overlaps_obstacle(o, TOL)
                    || scene
                        .body(j, scene.goals[j], scene.goal_angles[j])
                        .overlaps_obstacle(o, TOL)
            } else {
                obstacle_overlaps_disc(o, scene.starts[j], scene.radii[j], TOL)
                    || obstacle_overlaps_disc(o, scene.goals[j], scene.radii[j], TOL)
            }
        })
    {
        return false;
    }
    let mut with = scene.clone();
    with.obstacles.push(o.clone());
    with.obstacle_infeasibility().is_none()
}

/// Instance `index` of the suite (exactly the objects of [`try_instance`]) with up to `k`
/// static obstacles `obs0`, `obs1`, ... drawn from their own stream of `(seed, objects, index,
/// k)`. A draw that leaves the floor, overlaps an obstacle, a start or a goal, or makes the
/// instance unsolvable is redrawn; after [`OBSTACLE_TRIES`] draws for one obstacle the instance
/// keeps the obstacles it has (fewer than `k`: the caller says so).
pub fn try_instance_with_obstacles(
    params: &SuiteParams,
    objects: usize,
    seed: u64,
    index: usize,
    k: usize,
) -> Result<Scene, GenerateError> {
    let mut scene = try_instance(params, objects, seed, index)?;
    add_obstacles(params, &mut scene, seed, index, k);
    Ok(scene)
}

/// Draws up to `k` obstacles into `scene` from the stream of `(seed, objects, index, k)` (see
/// [`try_instance_with_obstacles`]).
fn add_obstacles(params: &SuiteParams, scene: &mut Scene, seed: u64, index: usize, k: usize) {
    let mut rng = obstacle_rng(seed, scene.len(), index, k);
    'obstacles: for m in 0..k {
        for _ in 0..OBSTACLE_TRIES {
            let o = draw_obstacle(params, format!("obs{m}"), &mut rng);
            if obstacle_fits(scene, &o) {
                scene.obstacles.push(o);
                continue 'obstacles;
            }
        }
        break;
    }
}

/// Draws per box before an object stays a disc (docs/MODEL.md, *Movable boxes*).
pub const BOX_TRIES: usize = 1000;

/// The box stream of instance `(seed, objects, index)` with `b` boxes: like [`obstacle_rng`],
/// from a constant of its own.
fn box_rng(seed: u64, objects: usize, index: usize, b: usize) -> ChaCha8Rng {
    let mut h = splitmix64(seed ^ 0x6D6F_7661_626C_6562); // "movableb"
    h = splitmix64(h ^ (objects as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
    h = splitmix64(h ^ (index as u64).wrapping_mul(0x8CB9_2BA7_2F3D_8DD7));
    h = splitmix64(h ^ (b as u64).wrapping_mul(0xA24B_AED4_963E_E407));
    let mut key = [0u8; 32];
    for (j, chunk) in key.chunks_exact_mut(8).enumerate() {
        h = splitmix64(h.wrapping_add(j as u64));
        chunk.copy_from_slice(&h.to_le_bytes());
    }
    ChaCha8Rng::from_seed(key)
}

/// A uniform angle in `[0, pi)` (the top 53 bits of one word never give exactly 1).
fn half_turn(rng: &mut ChaCha8Rng) -> f64 {
    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    u * std::f64::consts::PI
}

/// Whether box `i` of `scene`, as drawn, keeps the instance valid: inside the floor and
/// overlapping no other object at its start and at its goal, and the goal dependency graph
/// acyclic.
fn box_fits(scene: &Scene, i: usize) -> bool {
    for (pts, angles) in [
        (&scene.starts, &scene.start_angles),
        (&scene.goals, &scene.goal_angles),
    ] {
        if !scene.inside_at(i, pts[i], angles[i], TOL)
            || (0..scene.len()).any(|j| {
                j != i && scene.overlap_at(i, pts[i], angles[i], j, pts[j], angles[j], TOL)
            })
        {
            return false;
        }
    }
    find_cycle(&goal_dependency_graph(scene)).is_none()
}

/// A generated instance with boxes (see [`try_instance_with_boxes`]).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxedInstance {
    /// The instance.
    pub scene: Scene,
    /// The objects that were to become boxes but stayed discs (no valid draw in [`BOX_TRIES`]).
    pub kept_discs: Vec<usize>,
}

/// Instance `index` of the suite with `boxes` of its objects made boxes, then `obstacles`
/// obstacles (when given), docs/MODEL.md, *Movable boxes*: the centres of [`try_instance`];
/// from a stream of its own of `(seed, objects, index, boxes)`, a permutation of the objects
/// (Fisher-Yates, from the last), then for each of its first `boxes` objects in turn half extents
/// uniform in `[0.7, 1.3] r` and `[0.4, 0.9] r` and start and goal angles uniform in `[0, pi)`,
/// drawn again while the object at its start or goal leaves the floor or overlaps another
/// object, or the goal dependency graph is cyclic; after [`BOX_TRIES`] draws the object stays
/// a disc. The obstacles are drawn after the boxes, from their own stream as in
/// [`try_instance_with_obstacles`]. With `boxes = 0` and no obstacles this is [`try_instance`].
pub fn try_instance_with_boxes(
    params: &SuiteParams,
    objects: usize,
    seed: u64,
    index: usize,
    boxes: usize,
    obstacles: Option<usize>,
) -> Result<BoxedInstance, GenerateError> {
    let mut scene = try_instance(params, objects, seed, index)?;
    let mut kept_discs = Vec::new();
    if boxes > 0 {
        let mut rng = box_rng(seed, objects, index, boxes);
        let mut order: Vec<usize> = (0..objects).collect();
        for j in (1..objects).rev() {
            let k = (rng.next_u64() % (j as u64 + 1)) as usize;
            order.swap(j, k);
        }
        let r = params.radius;
        for &i in order.iter().take(boxes) {
            let mut fitted = false;
            for _ in 0..BOX_TRIES {
                let half = [
                    uniform(&mut rng, 0.7 * r, 1.3 * r),
                    uniform(&mut rng, 0.4 * r, 0.9 * r),
                ];
                scene.shapes[i] = ObjectShape::Box { half_extents: half };
                scene.radii[i] = half[0].hypot(half[1]);
                scene.start_angles[i] = half_turn(&mut rng);
                scene.goal_angles[i] = half_turn(&mut rng);
                if box_fits(&scene, i) {
                    fitted = true;
                    break;
                }
            }
            if !fitted {
                scene.shapes[i] = ObjectShape::Disc;
                scene.radii[i] = r;
                scene.start_angles[i] = 0.0;
                scene.goal_angles[i] = 0.0;
                kept_discs.push(i);
            }
        }
        scene.snap_starts_to_goals();
    }
    if let Some(k) = obstacles {
        add_obstacles(params, &mut scene, seed, index, k);
    }
    Ok(BoxedInstance { scene, kept_discs })
}

/// The file stem of instance `index` of a generated suite: `paper-n<N>-s<S>[-k<K>][-b<B>]-<i>`
/// ([`boxed_instance_name`]), or with `density` (the scaled suite)
/// `scaled-n<N>-s<S>[-d<D>][-k<K>][-b<B>]-<i>`, where `-d<D>` appears when the density is not
/// [`SCALED_DENSITY`] (`D` printed as the shortest decimal, `8`, `7.5`). The names `msmcts
/// generate` writes and `bench` reports.
pub fn suite_instance_name(
    objects: usize,
    seed: u64,
    density: Option<f64>,
    k: Option<usize>,
    b: Option<usize>,
    index: usize,
) -> String {
    let Some(d) = density else {
        return boxed_instance_name(objects, seed, k, b, index);
    };
    let mut name = format!("scaled-n{objects}-s{seed}");
    if d != SCALED_DENSITY {
        name.push_str(&format!("-d{d}"));
    }
    if let Some(k) = k {
        name.push_str(&format!("-k{k}"));
    }
    if let Some(b) = b {
        name.push_str(&format!("-b{b}"));
    }
    name.push_str(&format!("-{index}"));
    name
}

/// The file stem of a generated instance with `k` obstacles (when given) and `b` boxes (when
/// given): `paper-n{objects}-s{seed}[-k{k}][-b{b}]-{index}`.
pub fn boxed_instance_name(
    objects: usize,
    seed: u64,
    k: Option<usize>,
    b: Option<usize>,
    index: usize,
) -> String {
    let mut name = format!("paper-n{objects}-s{seed}");
    if let Some(k) = k {
        name.push_str(&format!("-k{k}"));
    }
    if let Some(b) = b {
        name.push_str(&format!("-b{b}"));
    }
    name.push_str(&format!("-{index}"));
    name
}

/// The file stem of a generated instance with `k` obstacles: `paper-n{objects}-s{seed}-k{k}-{index}`.
pub fn obstacle_instance_name(objects: usize, seed: u64, k: usize, index: usize) -> String {
    format!("paper-n{objects}-s{seed}-k{k}-{index}")
}

pub use crate::dependency::{find_cycle, goal_dependency_graph};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_seeds_depend_on_seed_and_key_only() {
        assert_eq!(case_seed(7, 3), case_seed(7, 3));
        assert_ne!(case_seed(7, 3), case_seed(7, 4));
        assert_ne!(case_seed(7, 3), case_seed(8, 3));
    }

    #[test]
    fn cycles_by_hand() {
        assert_eq!(find_cycle(&[]), None);
        assert_eq!(find_cycle(&[vec![1], vec![2], vec![]]), None);
        assert_eq!(find_cycle(&[vec![0]]), Some(vec![0]));
        let c = find_cycle(&[vec![1], vec![2], vec![0, 3], vec![]]).unwrap_or_default();
        assert_eq!(c, vec![0, 1, 2]);
        // Diamond: no cycle although node 3 is reached twice.
        assert_eq!(find_cycle(&[vec![1, 2], vec![3], vec![3], vec![]]), None);
    }

    #[test]
    fn levels_and_names() {
        assert_eq!(level_of(4), Some(Level::Easy));
        assert_eq!(level_of(6), Some(Level::Medium));
        assert_eq!(level_of(8).map(|l| l.as_str()), Some("hard"));
        assert_eq!(level_of(9), None);
        assert_eq!(instance_name(7, 42, 3), "paper-n7-s42-3");
        assert_eq!(obstacle_instance_name(7, 42, 2, 3), "paper-n7-s42-k2-3");
    }

    #[test]
    fn scaled_floor() {
        assert_eq!(SuiteParams::scaled(6), SuiteParams::paper());
        assert_eq!(SuiteParams::scaled(4), SuiteParams::paper());
        let p = SuiteParams::scaled(12);
        assert!((p.width - 800f64.sqrt()).abs() < 1e-12);
        assert!((p.width * p.depth / 12.0 - 400.0 / 6.0).abs() < 1e-9);
        assert_eq!(p.home, [0.5 * p.width, -2.0]);
    }

    #[test]
    fn scaled_density_floor() {
        // Density 6 is the scaled suite, bit for bit (the constant of earlier versions was
        // `20 * 20 / 6` times the count, which is the same IEEE computation).
        for n in [1, 6, 7, 12, 16, 24, 32, 40, 60, 1000] {
            let old = (20.0 * 20.0 / 6.0 * n as f64).sqrt().max(20.0);
            assert_eq!(SuiteParams::scaled(n).width, old, "{n}");
            assert_eq!(SuiteParams::scaled_density(n, 6.0), SuiteParams::scaled(n));
        }
        // Density 8 at 60 objects: side sqrt(50 * 60) = sqrt(3000), 54.77...
        let p = SuiteParams::scaled_density(60, 8.0);
        assert!((p.width - 3000f64.sqrt()).abs() < 1e-12);
        assert_eq!(p.depth, p.width);
        assert_eq!(p.home, [0.5 * p.width, -2.0]);
        assert_eq!((p.radius, p.path_width, p.spacing), (1.0, 4.0, 4.0));
        // Never below the paper's floor: 8 objects at density 8 is the paper's hard level.
        assert_eq!(SuiteParams::scaled_density(8, 8.0), SuiteParams::paper());
        assert_eq!(SuiteParams::scaled_density(3, 0.5).width, 2400f64.sqrt());
    }

    #[test]
    fn obstacles_keep_the_objects_and_the_rules() {
        let params = SuiteParams::paper();
        for (n, i, k) in [(4, 0, 2), (6, 3, 4), (8, 5, 4)] {
            let plain = try_instance(&params, n, 7, i).unwrap();
            let with = try_instance_with_obstacles(&params, n, 7, i, k).unwrap();
            assert_eq!(with.starts, plain.starts);
            assert_eq!(with.goals, plain.goals);
            assert!(with.obstacles.len() <= k);
            assert!(with.obstacle_infeasibility().is_none());
            // The same draw again, and a valid instance file that round-trips.
            let again = try_instance_with_obstacles(&params, n, 7, i, k).unwrap();
            assert_eq!(again, with);
            let back = Scene::from_json(&with.to_instance().to_json()).unwrap();
            assert_eq!(back, with);
        }
    }
}
