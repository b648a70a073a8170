//! The candidate set of buffer positions the search moves objects to, and its layout
//! ([`OptimalParams`]): a grid over the floor, grouped into classes of equivalent points, with
//! the other objects' starts and goals and, in the fine layout, a shifted grid and contact points.

use std::collections::HashMap;

use crate::body::{ANGLE_TOL, normalize_angle, same_angle};
use crate::geometry::{BUFFER_MARGIN, BUFFER_TOL, Point, TOL, Tunnel, same_position};
use crate::scene::Scene;

/// How the candidate set is laid out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimalParams {
    /// Grid spacing as a multiple of the object's radius.
    pub spacing: f64,
    /// Representatives kept per class of equivalent grid points.
    pub per_class: usize,
    /// A second grid, shifted by half a step along both axes.
    pub offset_grid: bool,
    /// Points that just clear (by twice the buffer margin) another object's start or goal, a
    /// tunnel to one, or have a tunnel that just clears one (`contact_points`).
    pub contacts: bool,
}

impl Default for OptimalParams {
    /// A grid of half the radius, two representatives per class (measured on the authors'
    /// hard instances, 10 s each: one per class gave 10.76 mean steps, two 10.75, and a grid of
    /// a quarter radius with one per class 10.78).
    fn default() -> Self {
        OptimalParams {
            spacing: 0.5,
            per_class: 2,
            offset_grid: false,
            contacts: false,
        }
    }
}

impl OptimalParams {
    /// The fine layout: the coarse grid with four representatives per class, a second grid
    /// shifted by half a step, and the contact points. The fine candidate set is the coarse set
    /// with this layout's buffers added ([`Candidates::extended`]).
    pub fn fine() -> Self {
        OptimalParams {
            spacing: 0.5,
            per_class: 4,
            offset_grid: true,
            contacts: true,
        }
    }
}

/// Slot index of an object's start.
pub(super) const START: u16 = 0;
/// Slot index of an object's goal.
pub(super) const GOAL: u16 = 1;

/// Candidate positions examined between two questions to the stop predicate of
/// [`Candidates::new_until`] (a few milliseconds of work at most).
pub const STOP_EVERY: usize = 256;

/// One pose an object may stand at (a position; for a box also an angle), with its tunnel and
/// its relations to every other object's start and goal pose (bit `j` of each mask: object `j`).
#[derive(Debug, Clone)]
pub(super) struct Slot {
    pub(super) point: Point,
    /// The box's angle at this slot (0 for a disc).
    pub(super) angle: f64,
    pub(super) tunnel: Tunnel,
    /// A start or goal (fixed by the instance), as opposed to a candidate buffer.
    pub(super) fixed: bool,
    /// This disc blocks `T(s_j)`.
    pub(super) blk_s: u64,
    /// This disc blocks `T(g_j)`.
    pub(super) blk_g: u64,
    /// This disc overlaps `s_j`.
    pub(super) ov_s: u64,
    /// This disc overlaps `g_j`.
    pub(super) ov_g: u64,
    /// `s_j` blocks this slot's tunnel.
    pub(super) by_s: u64,
    /// `g_j` blocks this slot's tunnel.
    pub(super) by_g: u64,
}

impl Slot {
    fn masks(&self) -> [u64; 6] {
        [
            self.blk_s, self.blk_g, self.ov_s, self.ov_g, self.by_s, self.by_g,
        ]
    }
}

/// Every object's slots: start (0), goal (1), then its candidate buffers.
///
/// The candidate buffers of object `i`: the points of a grid over the floor of spacing at most
/// `spacing * r_i` (coarsened to at most `MAX_AXIS` points a side; from wall to wall, each end kept twice the buffer margin inside, so that
/// buffers against a wall are candidates too) whose disc lies inside the floor and whose tunnel
/// may be used, grouped into classes of points with the same relations to every start and goal
/// (the six masks of a slot: which starts and goals the disc overlaps, which of their tunnels
/// it blocks, which of them block its own tunnel). Two points of one class are interchangeable
/// against every start and goal; they differ only against other buffers. Of each class the
/// first `per_class` points are kept: the one with the shortest detour `|s_i - b| + |b - g_i|`,
/// then, one at a time, the point farthest from those already kept (so that two objects
/// waiting at once can find buffers clear of each other).
///
/// A box's candidate buffers are poses ([`box_slots`]): the candidate positions, laid out and
/// grouped in the same way, times the angles [`buffer_angles`] lists for each position.
#[derive(Debug, Clone)]
pub struct Candidates {
    pub(super) slots: Vec<Vec<Slot>>,
    /// Each object's half extents when it is a box (`None`: a disc).
    pub(super) halves: Vec<Option<[f64; 2]>>,
}

impl Candidates {
    /// The candidate set of `scene` with layout `params`.
    pub fn new(scene: &Scene, params: &OptimalParams) -> Candidates {
        match Candidates::new_until(scene, params, &mut || false) {
            Some(c) => c,
            None => unreachable!("a build that is never stopped completes"),
        }
    }

    /// [`Candidates::new`], or `None` as soon as `stop` says so: it is asked before each
    /// object's set and every [`STOP_EVERY`] candidate positions, so that a planner with a
    /// deadline does not overrun it building a large set (the fine set of 16 objects takes
    /// about 0.7 s). A set that is returned is the same as [`Candidates::new`]'s.
    pub fn new_until(
        scene: &Scene,
        params: &OptimalParams,
        stop: &mut dyn FnMut() -> bool,
    ) -> Option<Candidates> {
        let n = scene.len();
        let mut slots = Vec::with_capacity(n);
        let halves: Vec<Option<[f64; 2]>> = (0..n)
            .map(|i| scene.shapes.get(i).and_then(|s| s.half_extents()))
            .collect();
        for (i, half) in halves.iter().enumerate() {
            if stop() {
                return None;
            }
            if let Some(half) = *half {
                slots.push(box_slots(scene, i, params, half, stop)?);
                continue;
            }
            let mut own = vec![
                slot(scene, i, scene.starts[i], 0.0, true),
                slot(scene, i, scene.goals[i], 0.0, true),
            ];
            let r = scene.radii[i];
            // At most MAX_AXIS points along each side, whatever the floor and radius.
            let step = |extent: f64| (params.spacing * r).max(extent / MAX_AXIS as f64);
            let xs = axis(r, scene.width, step(scene.width));
            let ys = axis(r, scene.depth, step(scene.depth));
            let mut points: Vec<Point> = Vec::new();
            for &y in &ys {
                for &x in &xs {
                    points.push(Point::new(x, y));
                }
            }
            if params.offset_grid {
                let half =
                    |v: &[f64]| -> Vec<f64> { v.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect() };
                let (hx, hy) = (half(&xs), half(&ys));
                for &y in &hy {
                    for &x in &hx {
                        points.push(Point::new(x, y));
                    }
                }
            }
            if params.contacts {
                contact_points(scene, i, params.spacing, &mut points);
            }
            let mut grid: Vec<Slot> = Vec::new();
            for (k, p) in points.into_iter().enumerate() {
                if k % STOP_EVERY == STOP_EVERY - 1 && stop() {
                    return None;
                }
                if !scene.inside(i, p, BUFFER_TOL) {
                    continue;
                }
                let t = scene.tunnel(p, i);
                if !scene.tunnel_clear_of_walls(&t, BUFFER_TOL)
                    || !scene.disc_clear_of_obstacles(p, r, BUFFER_TOL)
                    || !scene.tunnel_clear_of_obstacles(&t, BUFFER_TOL)
                {
                    continue;
                }
                grid.push(slot(scene, i, p, 0.0, false));
            }
            let mut classes: HashMap<[u64; 6], Vec<Slot>> = HashMap::new();
            for s in grid {
                classes.entry(s.masks()).or_default().push(s);
            }
            // The other objects' starts and goals (free at some time, often exactly where a
            // grid point would touch a neighbour): candidates of their own.
            for j in (0..n).filter(|&j| j != i) {
                for p in [scene.starts[j], scene.goals[j]] {
                    if scene.inside(i, p, BUFFER_TOL)
                        && scene.tunnel_clear_of_walls(&scene.tunnel(p, i), BUFFER_TOL)
                        && scene.disc_clear_of_obstacles(p, r, BUFFER_TOL)
                        && scene.tunnel_clear_of_obstacles(&scene.tunnel(p, i), BUFFER_TOL)
                        && !own.iter().any(|s| same_position(s.point, p, TOL))
                    {
                        own.push(slot(scene, i, p, 0.0, false));
                    }
                }
            }
            let mut keys: Vec<[u64; 6]> = classes.keys().copied().collect();
            keys.sort_unstable();
            let detour = |p: Point| (p - scene.starts[i]).length() + (p - scene.goals[i]).length();
            for key in keys {
                let mut members = classes.remove(&key).unwrap_or_default();
                members.sort_by(|a, b| {
                    detour(a.point)
                        .total_cmp(&detour(b.point))
                        .then(a.point.y.total_cmp(&b.point.y))
                        .then(a.point.x.total_cmp(&b.point.x))
                });
                let mut kept: Vec<Slot> = Vec::new();
                while kept.len() < params.per_class.max(1) && !members.is_empty() {
                    let k = if kept.is_empty() {
                        0
                    } else {
                        let spread = |s: &Slot| {
                            kept.iter()
                                .map(|q| (q.point - s.point).length_squared())
                                .fold(f64::INFINITY, f64::min)
                        };
                        let mut best = 0;
                        for (k, s) in members.iter().enumerate() {
                            if spread(s) > spread(&members[best]) {
                                best = k;
                            }
                        }
                        best
                    };
                    kept.push(members.remove(k));
                }
                own.extend(kept);
            }
            own.truncate(MAX_SLOTS);
            slots.push(own);
        }
        Some(Candidates { slots, halves })
    }

    /// The candidate buffers of object `i` (its slots past start and goal).
    pub fn buffers(&self, i: usize) -> impl Iterator<Item = Point> + '_ {
        self.slots[i][2..].iter().map(|s| s.point)
    }

    /// The candidate buffer poses of object `i` (position and angle; 0 for a disc).
    pub fn buffer_poses(&self, i: usize) -> impl Iterator<Item = (Point, f64)> + '_ {
        self.slots[i][2..].iter().map(|s| (s.point, s.angle))
    }

    /// Number of slots of object `i` (start, goal and buffers).
    pub(super) fn len(&self, i: usize) -> usize {
        self.slots[i].len()
    }

    /// This set with the buffers of `more` added (those not already at one of its poses,
    /// within the judge's tolerances): a superset, so a search exhausted over it is exhausted
    /// over this set too.
    pub fn extended(mut self, more: Candidates) -> Candidates {
        for ((own, extra), half) in self.slots.iter_mut().zip(more.slots).zip(&self.halves) {
            for s in extra.into_iter().skip(2) {
                if !own.iter().any(|o| same_pose(*half, o, s.point, s.angle)) {
                    own.push(s);
                }
            }
            own.truncate(MAX_SLOTS);
        }
        self
    }

    /// Total number of buffers over all objects.
    pub fn total_buffers(&self) -> usize {
        self.slots.iter().map(|s| s.len() - 2).sum()
    }
}

/// Points for object `i` that clear another object's start or goal, or a tunnel, by twice the
/// buffer margin: around every start and goal `q` of another object `j`, at distance
/// `r_i + r_j + 2 m` in 24 directions; beside every tunnel to such a `q`, at `h + r_i + 2 m` from
/// its centre line, every `spacing * r_i` along it; and on the two rays from the home whose
/// tunnels pass `q` at `h + r_j + 2 m`, every `spacing * r_i` (`m` the buffer margin, `h` half
/// the path width). Points off the floor are dropped later with the grid's.
fn contact_points(scene: &Scene, i: usize, spacing: f64, out: &mut Vec<Point>) {
    let r = scene.radii[i];
    let c = 2.0 * BUFFER_MARGIN;
    let h = 0.5 * scene.path_width;
    // As coarse as the grid at most (a bounded number of points on any floor).
    let step = (spacing * r).max(scene.width.max(scene.depth) / MAX_AXIS as f64);
    let home = scene.home;
    let far = (scene.width * scene.width + (scene.depth - home.y).powi(2)).sqrt() + r;
    for j in (0..scene.len()).filter(|&j| j != i) {
        let rj = scene.radii[j];
        for q in [scene.starts[j], scene.goals[j]] {
            for k in 0..24 {
                let a = k as f64 * std::f64::consts::TAU / 24.0;
                out.push(q + Point::new(a.cos(), a.sin()) * (r + rj + c));
            }
            let t = scene.tunnel(q, j);
            let perp = Point::new(-t.dir.y, t.dir.x);
            let mut s = 0.0;
            while s <= t.length + r {
                for side in [-1.0, 1.0] {
                    out.push(t.origin + t.dir * s + perp * (side * (t.half_width + r + c)));
                }
                s += step;
            }
            let d = (q - home).length();
            if d > h + rj + c {
                let base = (q - home).y.atan2((q - home).x);
                let off = ((h + rj + c) / d).asin();
                for a in [base - off, base + off] {
                    let u = Point::new(a.cos(), a.sin());
                    let mut s = step;
                    while s <= far {
                        out.push(home + u * s);
                        s += step;
                    }
                }
            }
        }
    }
}

/// Slots per object at most (slot indices are `u16`).
const MAX_SLOTS: usize = u16::MAX as usize;

/// Grid points along each side of the floor at most (the grid is coarsened beyond).
pub(super) const MAX_AXIS: usize = 160;

/// Grid coordinates along one side of the floor for a disc of radius `r`: from `r` to
/// `extent - r`, each end moved inwards by twice the buffer margin (so that a disc against the
/// wall keeps the margin), in equal steps of at most `step`.
fn axis(r: f64, extent: f64, step: f64) -> Vec<f64> {
    let lo = r + 2.0 * BUFFER_MARGIN;
    let hi = extent - r - 2.0 * BUFFER_MARGIN;
    if hi < lo {
        return Vec::new();
    }
    let k = ((hi - lo) / step).ceil().clamp(1.0, MAX_AXIS as f64) as usize;
    let d = (hi - lo) / k as f64;
    (0..=k).map(|t| lo + t as f64 * d).collect()
}

/// The slot of object `i` at pose `(p, angle)` with its relations to every other object's start
/// and goal pose. For discs the predicates are exactly the disc ones ([`Scene::tunnel_at`],
/// [`Scene::blocks_at`] and [`Scene::overlap_at`] call them).
fn slot(scene: &Scene, i: usize, p: Point, angle: f64, fixed: bool) -> Slot {
    let tol = if fixed { TOL } else { BUFFER_TOL };
    let tunnel = scene.tunnel_at(i, p, angle);
    let mut s = Slot {
        point: p,
        angle,
        tunnel,
        fixed,
        blk_s: 0,
        blk_g: 0,
        ov_s: 0,
        ov_g: 0,
        by_s: 0,
        by_g: 0,
    };
    for j in (0..scene.len()).filter(|&j| j != i) {
        let bit = 1u64 << j;
        let (sj, gj) = (scene.starts[j], scene.goals[j]);
        let (sa, ga) = (start_angle(scene, j), goal_angle(scene, j));
        if scene.blocks_at(&scene.tunnel_at(j, sj, sa), i, p, angle, tol) {
            s.blk_s |= bit;
        }
        if scene.blocks_at(&scene.tunnel_at(j, gj, ga), i, p, angle, tol) {
            s.blk_g |= bit;
        }
        if scene.overlap_at(i, p, angle, j, sj, sa, tol) {
            s.ov_s |= bit;
        }
        if scene.overlap_at(i, p, angle, j, gj, ga, tol) {
            s.ov_g |= bit;
        }
        if scene.blocks_at(&tunnel, j, sj, sa, tol) {
            s.by_s |= bit;
        }
        if scene.blocks_at(&tunnel, j, gj, ga, tol) {
            s.by_g |= bit;
        }
    }
    s
}

/// Object `j`'s start angle (0 for a disc or a scene without angles).
pub(super) fn start_angle(scene: &Scene, j: usize) -> f64 {
    scene.start_angles.get(j).copied().unwrap_or(0.0)
}

/// Object `j`'s goal angle (0 for a disc or a scene without angles).
pub(super) fn goal_angle(scene: &Scene, j: usize) -> f64 {
    scene.goal_angles.get(j).copied().unwrap_or(0.0)
}

/// Whether slot `o` is the pose `(p, a)` within the judge's tolerances: the same position
/// within [`TOL`] and, for a box (half extents `half`), the same angle within [`ANGLE_TOL`]
/// modulo its symmetry.
fn same_pose(half: Option<[f64; 2]>, o: &Slot, p: Point, a: f64) -> bool {
    same_position(o.point, p, TOL) && half.is_none_or(|h| same_angle(o.angle, a, h, ANGLE_TOL))
}

/// Angle kinds of a box's buffer poses (see [`buffer_angles`]).
const ANGLE_KINDS: usize = 4;

/// The angles of the buffer poses of box `i` (half extents `half`) at position `p`: its goal
/// angle, its start angle, and the two angles that make its supports smallest for the approach
/// from the home along direction angle `theta`: `phi = theta` and `phi = theta + pi/2` (one
/// makes `e_perp` smallest and the other `e_par`; which depends on the longer side). `None`
/// marks an angle equal, modulo the box's symmetry within [`ANGLE_TOL`], to one listed before it
/// (the goal angle first, so that a buffer angle the judge would read as the goal angle is
/// the goal angle exactly).
fn buffer_angles(scene: &Scene, i: usize, half: [f64; 2], p: Point) -> [Option<f64>; ANGLE_KINDS] {
    let d = p - scene.home;
    let theta = d.y.atan2(d.x);
    let all = [
        goal_angle(scene, i),
        start_angle(scene, i),
        normalize_angle(theta, half),
        normalize_angle(theta + std::f64::consts::FRAC_PI_2, half),
    ];
    let mut out = [None; ANGLE_KINDS];
    for k in 0..ANGLE_KINDS {
        if !all[..k]
            .iter()
            .any(|&b| same_angle(all[k], b, half, ANGLE_TOL))
        {
            out[k] = Some(all[k]);
        }
    }
    out
}

/// Whether box `i` may wait at pose `(p, a)`: inside the floor, clear of every obstacle, its
/// tunnel clear of every obstacle and (when checked) of the walls, all with the buffer margin.
fn buffer_pose_allowed(scene: &Scene, i: usize, p: Point, a: f64) -> bool {
    if !scene.inside_at(i, p, a, BUFFER_TOL) {
        return false;
    }
    let t = scene.tunnel_at(i, p, a);
    scene.tunnel_clear_of_walls(&t, BUFFER_TOL)
        && scene.obstacle_overlapping_at(i, p, a, BUFFER_TOL).is_none()
        && scene.tunnel_clear_of_obstacles(&t, BUFFER_TOL)
}

/// The slots of box `i` (half extents `half`): its start and goal poses, then its candidate
/// buffer poses, the candidate positions of the disc layout times the angles of
/// [`buffer_angles`]:
///
/// - the grid (and, in the fine layout, the shifted grid and the contact points) of spacing
///   `spacing * r_i` (`r_i` its circumradius), from `min(a, b)` plus twice the buffer margin
///   to the far side less as much (a box may stand closer to a wall than its circumradius);
///   positions are grouped into classes by the relations of all their poses together (the six
///   masks of each of the four angles, and which of them is allowed), and of each class the
///   first `per_class` positions are kept as for a disc, each with all its allowed poses;
/// - the other objects' starts and goals, each with its allowed poses.
///
/// A pose is allowed when [`buffer_pose_allowed`]; poses that are the box's own start or goal
/// pose (within the judge's tolerances) are not buffers.
fn box_slots(
    scene: &Scene,
    i: usize,
    params: &OptimalParams,
    half: [f64; 2],
    stop: &mut dyn FnMut() -> bool,
) -> Option<Vec<Slot>> {
    let n = scene.len();
    let (sa, ga) = (start_angle(scene, i), goal_angle(scene, i));
    let mut own = vec![
        slot(scene, i, scene.starts[i], sa, true),
        slot(scene, i, scene.goals[i], ga, true),
    ];
    let r = scene.radii[i];
    let inner = half[0].min(half[1]);
    let step = |extent: f64| (params.spacing * r).max(extent / MAX_AXIS as f64);
    let xs = axis(inner, scene.width, step(scene.width));
    let ys = axis(inner, scene.depth, step(scene.depth));
    let mut points: Vec<Point> = Vec::new();
    for &y in &ys {
        for &x in &xs {
            points.push(Point::new(x, y));
        }
    }
    if params.offset_grid {
        let half_steps =
            |v: &[f64]| -> Vec<f64> { v.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect() };
        let (hx, hy) = (half_steps(&xs), half_steps(&ys));
        for &y in &hy {
            for &x in &hx {
                points.push(Point::new(x, y));
            }
        }
    }
    if params.contacts {
        contact_points(scene, i, params.spacing, &mut points);
    }
    let fixed = [(scene.starts[i], sa), (scene.goals[i], ga)];
    let is_own = |p: Point, a: f64| {
        fixed
            .iter()
            .any(|&(q, b)| same_position(p, q, TOL) && same_angle(a, b, half, ANGLE_TOL))
    };
    // The allowed buffer poses at `p` (one slot per distinct angle) and the class key of `p`.
    let poses_at = |p: Point| -> (Vec<Slot>, Vec<u64>) {
        let mut key = Vec::with_capacity(ANGLE_KINDS * 7);
        let mut kept = Vec::new();
        for a in buffer_angles(scene, i, half, p).into_iter().flatten() {
            if buffer_pose_allowed(scene, i, p, a) {
                let s = slot(scene, i, p, a, false);
                key.push(1);
                key.extend(s.masks());
                if !is_own(p, a) {
                    kept.push(s);
                }
            } else {
                key.extend([0; 7]);
            }
        }
        (kept, key)
    };
    let mut classes: HashMap<Vec<u64>, Vec<(Point, Vec<Slot>)>> = HashMap::new();
    for (k, p) in points.into_iter().enumerate() {
        if k % STOP_EVERY == STOP_EVERY - 1 && stop() {
            return None;
        }
        let (poses, key) = poses_at(p);
        if !poses.is_empty() {
            classes.entry(key).or_default().push((p, poses));
        }
    }
    for j in (0..n).filter(|&j| j != i) {
        for p in [scene.starts[j], scene.goals[j]] {
            for a in buffer_angles(scene, i, half, p).into_iter().flatten() {
                if buffer_pose_allowed(scene, i, p, a)
                    && !own.iter().any(|s| same_pose(Some(half), s, p, a))
                {
                    own.push(slot(scene, i, p, a, false));
                }
            }
        }
    }
    // Class members are distinct grid or contact positions; only the poses placed so far (own
    // start and goal, the other objects' starts and goals) may repeat one.
    let prefix = own.len();
    let mut keys: Vec<Vec<u64>> = classes.keys().cloned().collect();
    keys.sort_unstable();
    let detour = |p: Point| (p - scene.starts[i]).length() + (p - scene.goals[i]).length();
    for key in keys {
        let mut members = classes.remove(&key).unwrap_or_default();
        members.sort_by(|a, b| {
            detour(a.0)
                .total_cmp(&detour(b.0))
                .then(a.0.y.total_cmp(&b.0.y))
                .then(a.0.x.total_cmp(&b.0.x))
        });
        let mut kept: Vec<(Point, Vec<Slot>)> = Vec::new();
        while kept.len() < params.per_class.max(1) && !members.is_empty() {
            let k = if kept.is_empty() {
                0
            } else {
                let spread = |p: Point| {
                    kept.iter()
                        .map(|q| (q.0 - p).length_squared())
                        .fold(f64::INFINITY, f64::min)
                };
                let mut best = 0;
                for (k, m) in members.iter().enumerate() {
                    if spread(m.0) > spread(members[best].0) {
                        best = k;
                    }
                }
                best
            };
            kept.push(members.remove(k));
        }
        for (_, poses) in kept {
            for s in poses {
                if !own[..prefix]
                    .iter()
                    .any(|o| same_pose(Some(half), o, s.point, s.angle))
                {
                    own.push(s);
                }
            }
        }
    }
    own.truncate(MAX_SLOTS);
    Some(own)
}
