//! Buffer proposal (paper Algorithm 1; docs/MODEL.md, *The planners*).
//!
//! Candidates are the points of a grid of spacing `r` over the floor, each moved by a Gaussian
//! offset `N(0, r^2 I)` (continuous) or not at all (discrete), sorted by distance to the object's
//! current position. A candidate `p` for object `o_i` is kept when `o_i` placed at `p` overlaps
//! no other object, blocks neither tunnel of the object of interest `o_k` nor the picking tunnels
//! of the dependency objects, and its own placing tunnel `T(p)` is free; at most `m` are kept.
//! Every predicate here involves the planner-chosen `p`, so all use [`BUFFER_TOL`].

use std::cell::Cell;

use rand::Rng;

use smallvec::SmallVec;

use crate::body::{ANGLE_TOL, Body, ObjectShape, normalize_angle, same_angle};
use crate::geometry::{BUFFER_TOL, Point, Tunnel, TunnelProbe, discs_overlap, inside_floor};
use crate::scene::Scene;

/// How candidates are laid out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BufferParams {
    /// Grid spacing as a multiple of the object's radius (paper: 1).
    pub spacing: f64,
    /// Gaussian sigma as a multiple of the object's radius (paper: 1); 0 gives the discrete
    /// proposal of the `ms-mcts-discrete` ablation.
    pub sigma: f64,
    /// Candidates kept per call (`m`, authors' code: 4).
    pub max_candidates: usize,
}

impl Default for BufferParams {
    fn default() -> Self {
        BufferParams {
            spacing: 1.0,
            sigma: 1.0,
            max_candidates: 4,
        }
    }
}

/// A standard normal draw (rand_distr's ziggurat sampler, written out in this crate so that
/// its common path is inlined: every proposal draws two per grid point); the same values from
/// the same random numbers as `rng.sample(rand_distr::StandardNormal)`.
#[inline(always)]
pub fn standard_normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    super::ziggurat::standard_normal(rng)
}

/// The candidate set `P` of Algorithm 1 for object `i`: the grid of spacing
/// `params.spacing * r` over the floor, each point moved by `N(0, (params.sigma * r)^2 I)`,
/// keeping the points whose disc lies inside the floor (with the buffer margin). For a box `r`
/// is its circumradius, and a point is kept when the disc of its smaller half extent lies
/// inside (some angle may fit there; each pose is checked on its own later).
pub fn jittered_grid<R: Rng + ?Sized>(
    scene: &Scene,
    i: usize,
    params: &BufferParams,
    rng: &mut R,
    out: &mut Vec<Point>,
) {
    jittered_grid_cells(scene, i, params, rng, out, None);
}

/// [`jittered_grid`], also pushing onto `cells` each kept point's grid cell (the index of its
/// unmoved grid point, row by row).
fn jittered_grid_cells<R: Rng + ?Sized>(
    scene: &Scene,
    i: usize,
    params: &BufferParams,
    rng: &mut R,
    out: &mut Vec<Point>,
    mut cells: Option<&mut Vec<u32>>,
) {
    let r = scene.radii[i];
    let step = params.spacing * r;
    let sigma = params.sigma * r;
    let nx = (scene.width / step).floor() as usize;
    let ny = (scene.depth / step).floor() as usize;
    for gy in 1..ny.max(1) {
        for gx in 1..nx.max(1) {
            let mut p = Point::new(gx as f64 * step, gy as f64 * step);
            if sigma > 0.0 {
                p.x += sigma * standard_normal(rng);
                p.y += sigma * standard_normal(rng);
            }
            let inside = match box_half(scene, i) {
                Some(h) => inside_floor(p, h[0].min(h[1]), scene.width, scene.depth, BUFFER_TOL),
                None => scene.inside(i, p, BUFFER_TOL),
            };
            if inside {
                out.push(p);
                if let Some(cells) = cells.as_deref_mut() {
                    cells.push((gy * nx.max(1) + gx) as u32);
                }
            }
        }
    }
}

/// The squared distance limits of the rounds of a scan but the last, in squared grid
/// spacings (increasing): the first round checks the candidates within four grid spacings of
/// the object (about 50), the second within eight (about 200). (Five rounds, limits 4, 12,
/// 36 and 108, cost 2 % more instructions on the hard level.)
const ROUND_LIMITS: [f64; ROUNDS - 1] = [16.0, 64.0];
const ROUNDS: usize = 3;

/// Candidate sets kept per object for [`BufferProposer::prepare_pooled`].
pub const POOL: usize = 8;

/// One candidate set `P` of Algorithm 1 for one object, with each point's placing tunnel
/// when the set is pooled (computed once per set, not once per check; a fresh set is scanned
/// once, so it computes the tunnels of the few candidates that reach that check instead).
///
/// A pooled set also keeps, per point, whether the checks that depend on nothing but the point
/// pass (its disc and placing tunnel clear of the walls and obstacles; found out the first time
/// it is checked), and what scans have learnt for good: `ruled_out[2 j]` (`[2 j + 1]`) lists
/// the points that object `j` standing at its start (goal) rules out (overlaps, or blocks the
/// point's placing tunnel). A fact about two fixed places holds in every arrangement, so a
/// preparation where `j` stands there leaves those points out of the scan altogether: they are
/// rejected, as the scan would find. Every set keeps each point's grid cell, the key of the
/// proposer's *witnesses* (see [`BufferProposer`]).
#[derive(Debug, Clone, Default)]
struct CandidateSet {
    points: Vec<Point>,
    tunnels: Vec<Tunnel>,
    fixed_ok: Vec<Cell<u8>>,
    cells: Vec<u32>,
    ruled_out: Vec<Vec<u32>>,
}

/// No witness yet: the point was never checked against the others.
const NO_WITNESS: u32 = u32::MAX;

/// No witness: the last check against the others found none ruling the point out.
const NONE_RULES_OUT: u32 = u32::MAX - 1;

impl CandidateSet {
    fn draw<R: Rng + ?Sized>(
        &mut self,
        scene: &Scene,
        i: usize,
        params: &BufferParams,
        rng: &mut R,
        with_tunnels: bool,
    ) {
        self.points.clear();
        self.cells.clear();
        jittered_grid_cells(
            scene,
            i,
            params,
            rng,
            &mut self.points,
            Some(&mut self.cells),
        );
        self.tunnels.clear();
        self.fixed_ok.clear();
        self.ruled_out.clear();
        if with_tunnels {
            self.ruled_out.resize(2 * scene.len(), Vec::new());
            self.tunnels
                .extend(self.points.iter().map(|&p| scene.tunnel(p, i)));
            self.fixed_ok
                .resize(self.points.len(), Cell::new(UNCHECKED));
        }
    }

    /// The placing tunnel `T(p)` of candidate `idx` for object `i`.
    #[inline]
    fn tunnel(&self, scene: &Scene, i: usize, idx: usize) -> Tunnel {
        match self.tunnels.get(idx) {
            Some(t) => *t,
            None => scene.tunnel(self.points[idx], i),
        }
    }
}

/// Which candidate set is being scanned.
#[derive(Debug, Clone, Copy)]
enum Source {
    Fresh,
    Pool(usize, usize),
}

fn active<'a>(
    source: Source,
    fresh: &'a CandidateSet,
    pool: &'a [Vec<CandidateSet>],
) -> &'a CandidateSet {
    match source {
        Source::Fresh => fresh,
        Source::Pool(i, k) => &pool[i][k],
    }
}

/// Reusable buffer proposer: holds the candidate scratch space so that proposing allocates
/// nothing after the first call, and the pools of [`BufferProposer::prepare_pooled`] (so a
/// proposer belongs to one scene).
///
/// It also keeps, per object and grid cell, a *witness*: the other object (as an index into
/// `others`) that last ruled out a candidate of that cell for that object (overlapping it or
/// blocking its placing tunnel). The sets of one object are scanned again and again, in
/// arrangements that differ in a few objects, and their points in one cell lie within about a
/// grid spacing of each other: in a crowded arrangement the object that ruled out the cell's
/// last candidate most often rules out the next one too, and testing it first rejects the
/// candidate with one test instead of a pass over all objects. The answers are the same (the
/// witness is one of the tests the pass makes; only the order of the tests changes).
#[derive(Debug, Clone)]
pub struct BufferProposer {
    params: BufferParams,
    fresh: CandidateSet,
    pool: Vec<Vec<CandidateSet>>,
    source: Source,
    /// The active set's candidates with their cached checks, grouped by the round of a scan
    /// that checks them (see [`BufferProposer::scan_prefix`]), each group in the set's order.
    rounds: [Vec<Candidate>; ROUNDS],
    /// Scratch of a scan: the nearest admissible candidates so far, nearest first, and the
    /// tunnels to keep free with the buffered object's radius applied.
    best: Vec<Candidate>,
    probes: Vec<TunnelProbe>,
    /// After a scan with `len` kept free found nothing (so it checked every candidate): that
    /// `len` (else `usize::MAX`), and the candidates whose first blocked tunnel comes before it,
    /// as `(blocked_at, round, index in round)`. Every other candidate was rejected.
    failed_len: usize,
    unblocking: Vec<(u8, u8, u32)>,
    /// The other objects of the arrangement with the object's radius applied.
    others: Vec<Other>,
    /// The witnesses, by object and grid cell.
    witnesses: Vec<Vec<Cell<u32>>>,
    /// Scratch: the active pooled set's points left out of this preparation (see
    /// [`CandidateSet`]), and the facts a scan learnt, as `(point, list)` of `ruled_out`.
    covered: Vec<bool>,
    learned: Vec<(u32, u32)>,
    object: usize,
    shadow: Vec<(Point, f64)>,
    /// The posed scan (scenes with boxes): the active set's candidate poses, nearest point
    /// first, each point's angles in [`candidate_angles`] order, with their cached checks; the
    /// other objects' bodies; the shadow bodies.
    posed: Vec<PosedCandidate>,
    posed_others: Vec<Body>,
    posed_shadow: Vec<Body>,
}

/// A candidate pose of the posed scan: a point of the active set and an angle.
#[derive(Debug, Clone, Copy)]
struct PosedCandidate {
    idx: u32,
    angle: f64,
    base: u8,
    blocked_at: u8,
}

/// The half extents of object `i` when it is a box.
#[inline]
pub(crate) fn box_half(scene: &Scene, i: usize) -> Option<[f64; 2]> {
    match scene.shapes.get(i) {
        Some(ObjectShape::Box { half_extents }) => Some(*half_extents),
        _ => None,
    }
}

/// The angles a buffer of object `i` at `p` may take, in the order they are tried
/// (docs/MODEL.md, *Movable boxes*): for a box of half extents `(a, b)` reached along the
/// direction angle `theta` from the home, the angle that makes its support across the arm
/// `e_perp` smallest (its longer side along the arm: `theta`, or `theta + pi/2` when `b > a`),
/// its goal angle, its start angle, and the angle that makes its support along the arm `e_par`
/// smallest; repeated angles (the same modulo the box's symmetry) once. A disc: `[0]`.
pub fn candidate_angles(scene: &Scene, i: usize, p: Point) -> SmallVec<[f64; 4]> {
    let mut out: SmallVec<[f64; 4]> = SmallVec::new();
    let Some(half) = box_half(scene, i) else {
        out.push(0.0);
        return out;
    };
    let d = p - scene.home;
    let theta = d.y.atan2(d.x);
    let turned = theta + std::f64::consts::FRAC_PI_2;
    let (narrow, short) = if half[1] <= half[0] {
        (theta, turned)
    } else {
        (turned, theta)
    };
    let goal = scene.goal_angles.get(i).copied().unwrap_or(0.0);
    let start = scene.start_angles.get(i).copied().unwrap_or(0.0);
    for a in [
        normalize_angle(narrow, half),
        goal,
        start,
        normalize_angle(short, half),
    ] {
        if !out.iter().any(|&b| same_angle(a, b, half, ANGLE_TOL)) {
            out.push(a);
        }
    }
    out
}

/// What a proposal must respect, besides the arrangement.
#[derive(Debug, Clone, Copy)]
pub struct Constraints<'a> {
    /// Tunnels the buffer disc must not block (the object of interest's picking and placing
    /// tunnels, the dependency objects' picking tunnels).
    pub keep_free: &'a [Tunnel],
    /// Discs `(centre, radius)` that will stand where they are when the buffered object is
    /// picked again (the object of interest at its goal): the buffer's own tunnel must avoid
    /// them, or the object would be cut off at once.
    pub shadow: &'a [(Point, f64)],
}

impl BufferProposer {
    /// A proposer with the given layout.
    pub fn new(params: BufferParams) -> Self {
        BufferProposer {
            params,
            fresh: CandidateSet::default(),
            pool: Vec::new(),
            source: Source::Fresh,
            rounds: [Vec::new(), Vec::new(), Vec::new()],
            best: Vec::new(),
            probes: Vec::new(),
            failed_len: usize::MAX,
            unblocking: Vec::new(),
            others: Vec::new(),
            witnesses: Vec::new(),
            covered: Vec::new(),
            learned: Vec::new(),
            object: 0,
            shadow: Vec::new(),
            posed: Vec::new(),
            posed_others: Vec::new(),
            posed_shadow: Vec::new(),
        }
    }

    /// The layout.
    pub fn params(&self) -> &BufferParams {
        &self.params
    }

    /// The candidate sets drawn for object `i` by [`BufferProposer::prepare_pooled`] so far
    /// (empty before its first pooled call).
    pub fn pooled(&self, i: usize) -> Vec<&[Point]> {
        self.pool
            .get(i)
            .map(|sets| sets.iter().map(|c| c.points.as_slice()).collect())
            .unwrap_or_default()
    }

    /// Pushes onto `out` at most `m` buffer positions for object `i` of `scene` in arrangement
    /// `positions`, nearest first (Algorithm 1): [`BufferProposer::prepare`] then
    /// [`BufferProposer::scan`].
    pub fn propose<R: Rng + ?Sized>(
        &mut self,
        scene: &Scene,
        positions: &[Point],
        i: usize,
        constraints: Constraints<'_>,
        rng: &mut R,
        out: &mut Vec<Point>,
    ) {
        self.prepare(scene, positions, i, constraints.shadow, rng);
        self.scan(scene, constraints.keep_free, out);
    }

    /// Draws the candidate set `P` for object `i` in arrangement `positions` (Algorithm 1,
    /// line 5), to be scanned by one or more [`BufferProposer::scan`]s that differ only in the
    /// tunnels to keep free; the checks that do not depend on those are cached per candidate.
    pub fn prepare<R: Rng + ?Sized>(
        &mut self,
        scene: &Scene,
        positions: &[Point],
        i: usize,
        shadow: &[(Point, f64)],
        rng: &mut R,
    ) {
        self.fresh.draw(scene, i, &self.params, rng, false);
        self.source = Source::Fresh;
        self.reset(scene, positions, i, shadow);
    }

    /// Like [`BufferProposer::prepare`], but the candidate set is one of [`POOL`] sets drawn
    /// for object `i` at its first pooled call, picked at random (rollouts use this: drawing
    /// a fresh Gaussian grid per rollout move would dominate their cost).
    pub fn prepare_pooled<R: Rng + ?Sized>(
        &mut self,
        scene: &Scene,
        positions: &[Point],
        i: usize,
        shadow: &[(Point, f64)],
        rng: &mut R,
    ) {
        if self.pool.len() < scene.len() {
            self.pool.resize(scene.len(), Vec::new());
        }
        if self.pool[i].is_empty() {
            for _ in 0..POOL {
                let mut set = CandidateSet::default();
                set.draw(scene, i, &self.params, rng, true);
                self.pool[i].push(set);
            }
        }
        let pick = (rng.next_u64() % POOL as u64) as usize;
        self.source = Source::Pool(i, pick);
        self.reset(scene, positions, i, shadow);
    }

    fn reset(&mut self, scene: &Scene, positions: &[Point], i: usize, shadow: &[(Point, f64)]) {
        let here = positions[i];
        if self.witnesses.len() < scene.len() {
            self.witnesses.resize(scene.len(), Vec::new());
        }
        let set = active(self.source, &self.fresh, &self.pool);
        // Cells come in increasing order: the last is the largest.
        let need = set.cells.last().map_or(0, |&c| c as usize + 1);
        if self.witnesses[i].len() < need {
            self.witnesses[i].resize(need, Cell::new(NO_WITNESS));
        }
        self.covered.clear();
        if !set.ruled_out.is_empty() {
            self.covered.resize(set.points.len(), false);
            for j in (0..scene.len()).filter(|&j| j != i) {
                for (place, list) in [(scene.starts[j], 2 * j), (scene.goals[j], 2 * j + 1)] {
                    if positions[j] == place {
                        for &idx in &set.ruled_out[list] {
                            self.covered[idx as usize] = true;
                        }
                    }
                }
            }
        }
        let grid = &set.points;
        // The rounds of a scan: the candidates nearer than each limit of `ROUND_LIMITS` (in
        // grid cells: squared spacings), not nearer than the previous one; then the rest.
        let step = self.params.spacing * scene.radii[i];
        let cell = step * step;
        let [first, second] = if cell > 0.0 && cell.is_finite() {
            ROUND_LIMITS.map(|l| l * cell)
        } else {
            [f64::INFINITY; 2]
        };
        let [round1, round2, round3] = &mut self.rounds;
        round1.clear();
        round2.clear();
        round3.clear();
        for (idx, &p) in grid.iter().enumerate() {
            if self.covered.get(idx) == Some(&true) {
                continue;
            }
            let d = (p - here).length_squared();
            let c = Candidate {
                // A squared distance is never negative, so its bits order like its value.
                dist2: d.to_bits(),
                idx: idx as u32,
                base: UNCHECKED,
                blocked_at: UNCHECKED,
            };
            if d < first {
                round1.push(c);
            } else if d < second {
                round2.push(c);
            } else {
                round3.push(c);
            }
        }
        self.failed_len = usize::MAX;
        self.unblocking.clear();
        let r = scene.radii[i];
        self.others.clear();
        self.others.extend(
            positions
                .iter()
                .zip(&scene.radii)
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, (&q, &rj))| Other::new(q, r, rj)),
        );
        self.object = i;
        self.shadow.clear();
        self.shadow.extend_from_slice(shadow);
    }

    /// Pushes onto `out` at most `m` prepared candidates that are admissible with the tunnels
    /// `keep_free` kept free, nearest first (Algorithm 1, lines 5-12).
    pub fn scan(&mut self, scene: &Scene, keep_free: &[Tunnel], out: &mut Vec<Point>) {
        self.scan_prefix(scene, keep_free, keep_free.len(), out);
    }

    /// [`BufferProposer::scan`] with the first `len` tunnels of `keep_all` kept free. Every
    /// scan after one [`BufferProposer::prepare`] must pass the same `keep_all`: each
    /// candidate's first blocked tunnel in it is cached, so that trying shorter and shorter
    /// prefixes (Algorithm 2 drops one dependency object at a time) costs one comparison per
    /// candidate.
    pub fn scan_prefix(
        &mut self,
        scene: &Scene,
        keep_all: &[Tunnel],
        len: usize,
        out: &mut Vec<Point>,
    ) {
        // The result is the `m` nearest admissible candidates, nearest first (ties broken by
        // position). Candidates are checked in rounds of growing distance (`ROUND_LIMITS`, set
        // by `reset`); a candidate not nearer than the `m`-th nearest admissible one found so
        // far is not checked at all. Once `m` are found at the end of a round, every candidate
        // left is beyond its limit, so farther than them all.
        let m = self.params.max_candidates;
        if m == 0 {
            return;
        }
        let set = active(self.source, &self.fresh, &self.pool);
        let points = &set.points;
        let r = scene.radii[self.object];
        self.probes.clear();
        self.probes
            .extend(keep_all.iter().map(|t| TunnelProbe::new(t, r, BUFFER_TOL)));
        let mut check = Check {
            scene,
            set,
            object: self.object,
            others: &self.others,
            shadow: &self.shadow,
            probes: &self.probes,
            len,
            witnesses: &self.witnesses[self.object],
            learned: &mut self.learned,
        };
        let best = &mut self.best;
        best.clear();
        let narrowed = len < self.failed_len && self.failed_len != usize::MAX;
        if narrowed {
            // A scan with more tunnels kept free found nothing, so every candidate it let
            // through was rejected: only those it blocked and this one does not (first blocked
            // tunnel in `len..failed_len`) can be admissible. Which `m` are the nearest of them
            // does not depend on the order they are checked in.
            for &(b, round, at) in &self.unblocking {
                if usize::from(b) >= len {
                    let c = &mut self.rounds[usize::from(round)][at as usize];
                    consider(&mut check, points, c, best, m);
                }
            }
        } else {
            for round in &mut self.rounds {
                for c in round.iter_mut() {
                    consider(&mut check, points, c, best, m);
                }
                if best.len() == m {
                    break;
                }
            }
        }
        if best.is_empty() && len < self.failed_len {
            // Nothing found: every candidate was checked (`best` never filled), its first
            // blocked tunnel is known, and each one `len` lets through was rejected.
            self.failed_len = len;
            if narrowed {
                self.unblocking.retain(|&(b, _, _)| usize::from(b) < len);
            } else {
                self.unblocking.clear();
                for (round, cands) in self.rounds.iter().enumerate() {
                    for (at, c) in cands.iter().enumerate() {
                        if usize::from(c.blocked_at) < len {
                            self.unblocking.push((c.blocked_at, round as u8, at as u32));
                        }
                    }
                }
            }
        }
        out.extend(best.iter().map(|c| points[c.idx as usize]));
        if let Source::Pool(i, k) = self.source {
            let lists = &mut self.pool[i][k].ruled_out;
            for (idx, list) in self.learned.drain(..) {
                lists[list as usize].push(idx);
            }
        }
        self.learned.clear();
    }
}

impl BufferProposer {
    /// The posed counterpart of [`BufferProposer::prepare`] and
    /// [`BufferProposer::prepare_pooled`] for scenes with boxes (docs/MODEL.md, *Movable
    /// boxes*): the candidate set is drawn the same way (a fresh one, or with `pooled` one of
    /// the object's pooled sets), and every point gets the angles of [`candidate_angles`]; the
    /// other objects stand at `positions` with `angles`, and `shadow` holds the bodies the
    /// buffer's own tunnel must avoid.
    #[allow(clippy::too_many_arguments)]
    pub fn prepare_posed<R: Rng + ?Sized>(
        &mut self,
        scene: &Scene,
        positions: &[Point],
        angles: &[f64],
        i: usize,
        shadow: &[Body],
        pooled: bool,
        rng: &mut R,
    ) {
        if pooled {
            if self.pool.len() < scene.len() {
                self.pool.resize(scene.len(), Vec::new());
            }
            if self.pool[i].is_empty() {
                for _ in 0..POOL {
                    let mut set = CandidateSet::default();
                    set.draw(scene, i, &self.params, rng, false);
                    self.pool[i].push(set);
                }
            }
            let pick = (rng.next_u64() % POOL as u64) as usize;
            self.source = Source::Pool(i, pick);
        } else {
            self.fresh.draw(scene, i, &self.params, rng, false);
            self.source = Source::Fresh;
        }
        let points = &active(self.source, &self.fresh, &self.pool).points;
        let here = positions[i];
        let mut order: Vec<(u64, u32)> = points
            .iter()
            .enumerate()
            .map(|(idx, &p)| ((p - here).length_squared().to_bits(), idx as u32))
            .collect();
        order.sort_by(|a, b| {
            a.0.cmp(&b.0).then_with(|| {
                let (pa, pb) = (points[a.1 as usize], points[b.1 as usize]);
                pa.y.total_cmp(&pb.y).then(pa.x.total_cmp(&pb.x))
            })
        });
        self.posed.clear();
        for &(_, idx) in &order {
            for a in candidate_angles(scene, i, points[idx as usize]) {
                self.posed.push(PosedCandidate {
                    idx,
                    angle: a,
                    base: UNCHECKED,
                    blocked_at: UNCHECKED,
                });
            }
        }
        self.posed_others.clear();
        self.posed_others.extend(
            (0..positions.len())
                .filter(|&j| j != i)
                .map(|j| scene.body(j, positions[j], angles.get(j).copied().unwrap_or(0.0))),
        );
        self.posed_shadow.clear();
        self.posed_shadow.extend_from_slice(shadow);
        self.object = i;
    }

    /// The posed counterpart of [`BufferProposer::scan_prefix`]: pushes onto `out` at most `m`
    /// admissible poses `(centre, angle)` with the first `len` tunnels of `keep_all` kept free,
    /// nearest point first, at most one angle per point (the first of [`candidate_angles`] that
    /// is admissible). Every scan after one [`BufferProposer::prepare_posed`] must pass the same
    /// `keep_all` (each pose's first blocked tunnel in it is cached).
    pub fn scan_posed(
        &mut self,
        scene: &Scene,
        keep_all: &[Tunnel],
        len: usize,
        out: &mut Vec<(Point, f64)>,
    ) {
        let m = self.params.max_candidates;
        if m == 0 {
            return;
        }
        let points = &active(self.source, &self.fresh, &self.pool).points;
        let i = self.object;
        let mut found = 0;
        let mut last_taken = u32::MAX;
        for c in self.posed.iter_mut() {
            if c.idx == last_taken || c.base == REJECTED {
                continue;
            }
            let p = points[c.idx as usize];
            if c.blocked_at == UNCHECKED || c.base == UNCHECKED {
                let body = scene.body(i, p, c.angle);
                if c.blocked_at == UNCHECKED {
                    let first = keep_all
                        .iter()
                        .position(|t| body.blocks_tunnel(t, BUFFER_TOL))
                        .unwrap_or(keep_all.len());
                    c.blocked_at = first.min(usize::from(UNCHECKED) - 1) as u8;
                }
                if usize::from(c.blocked_at) < len {
                    continue;
                }
                if c.base == UNCHECKED {
                    let ok = posed_base_admissible(
                        scene,
                        i,
                        p,
                        c.angle,
                        &body,
                        &self.posed_others,
                        &self.posed_shadow,
                    );
                    c.base = if ok { ACCEPTED } else { REJECTED };
                }
            }
            if usize::from(c.blocked_at) < len || c.base != ACCEPTED {
                continue;
            }
            out.push((p, c.angle));
            last_taken = c.idx;
            found += 1;
            if found == m {
                return;
            }
        }
    }
}

/// Whether object `i` at pose `(p, a)` (its shape `body`) is admissible apart from the tunnels
/// to keep free: inside the floor, its placing tunnel clear of walls and obstacles, no obstacle
/// under it, overlapping none of `others` and its placing tunnel blocked by none of them nor
/// by the `shadow` bodies (all with the buffer margin).
fn posed_base_admissible(
    scene: &Scene,
    i: usize,
    p: Point,
    a: f64,
    body: &Body,
    others: &[Body],
    shadow: &[Body],
) -> bool {
    if !scene.inside_at(i, p, a, BUFFER_TOL) {
        return false;
    }
    let place = scene.tunnel_at(i, p, a);
    if !scene.tunnel_clear_of_walls(&place, BUFFER_TOL) {
        return false;
    }
    if !scene.obstacles().is_empty()
        && (scene
            .obstacles()
            .iter()
            .any(|o| body.overlaps_obstacle(o, BUFFER_TOL))
            || !scene.tunnel_clear_of_obstacles(&place, BUFFER_TOL))
    {
        return false;
    }
    for o in others {
        if body.overlaps(o, BUFFER_TOL) || o.blocks_tunnel(&place, BUFFER_TOL) {
            return false;
        }
    }
    !shadow.iter().any(|b| b.blocks_tunnel(&place, BUFFER_TOL))
}

/// [`admissible`] with poses (scenes with boxes): object `i` at pose `(p, a)` in the
/// arrangement `positions`, `angles`, keeping `keep_free` free, its placing tunnel clear of the
/// `shadow` bodies.
#[allow(clippy::too_many_arguments)]
pub fn admissible_at(
    scene: &Scene,
    positions: &[Point],
    angles: &[f64],
    i: usize,
    p: Point,
    a: f64,
    keep_free: &[Tunnel],
    shadow: &[Body],
) -> bool {
    let body = scene.body(i, p, a);
    if keep_free.iter().any(|t| body.blocks_tunnel(t, BUFFER_TOL)) {
        return false;
    }
    let others: SmallVec<[Body; 8]> = (0..positions.len())
        .filter(|&j| j != i)
        .map(|j| scene.body(j, positions[j], angles.get(j).copied().unwrap_or(0.0)))
        .collect();
    posed_base_admissible(scene, i, p, a, &body, &others, shadow)
}

/// Checks candidate `c` unless `best` (the nearest admissible candidates so far, nearest first,
/// at most `m`) is full and `c` is not nearer than its last; keeps it in `best` if admissible.
#[inline]
fn consider(
    check: &mut Check<'_>,
    points: &[Point],
    c: &mut Candidate,
    best: &mut Vec<Candidate>,
    m: usize,
) {
    let cmp = by_distance(points);
    if best.len() == m && cmp(c, &best[m - 1]) != std::cmp::Ordering::Less {
        return;
    }
    if check.passes(c) {
        let at = best.partition_point(|b| cmp(b, c) == std::cmp::Ordering::Less);
        best.insert(at, *c);
        best.truncate(m);
    }
}

/// The checks of one scan: everything [`Check::passes`] needs besides the candidate.
struct Check<'a> {
    scene: &'a Scene,
    set: &'a CandidateSet,
    object: usize,
    others: &'a [Other],
    shadow: &'a [(Point, f64)],
    probes: &'a [TunnelProbe],
    len: usize,
    /// The object's witnesses, by grid cell.
    witnesses: &'a [Cell<u32>],
    /// Facts learnt for the set's `ruled_out` lists.
    learned: &'a mut Vec<(u32, u32)>,
}

impl Check<'_> {
    /// Whether prepared candidate `c` is admissible with the first `len` tunnels of the
    /// scan's `keep_all` (here `probes`) kept free, filling its caches.
    fn passes(&mut self, c: &mut Candidate) -> bool {
        if c.base == REJECTED {
            return false;
        }
        let p = self.set.points[c.idx as usize];
        if c.base == UNCHECKED {
            let idx = c.idx as usize;
            if self.set.fixed_ok.get(idx).map(Cell::get) == Some(REJECTED) {
                c.base = REJECTED;
                return false;
            }
            if let Some(k) = self.witness_rejects(p, idx) {
                c.base = REJECTED;
                self.learn(c.idx, k);
                return false;
            }
            // A cell seen for the first time: the full check finds its witness.
            if self.witness(idx).map(Cell::get) == Some(NO_WITNESS) && !self.judge_base(c) {
                return false;
            }
        }
        if c.blocked_at == UNCHECKED {
            let first = self
                .probes
                .iter()
                .position(|t| t.blocks(p))
                .unwrap_or(self.probes.len());
            c.blocked_at = first.min(usize::from(UNCHECKED) - 1) as u8;
        }
        if usize::from(c.blocked_at) < self.len {
            return false;
        }
        if c.base == UNCHECKED {
            self.judge_base(c);
        }
        c.base == ACCEPTED
    }

    /// Fills `c.base` by [`Check::base_check`] (learning what rules it out) and returns
    /// whether it is admissible apart from the tunnels to keep free.
    fn judge_base(&mut self, c: &mut Candidate) -> bool {
        let p = self.set.points[c.idx as usize];
        match self.base_check(p, c.idx as usize) {
            Ok(()) => {
                c.base = ACCEPTED;
                true
            }
            Err(by) => {
                c.base = REJECTED;
                if let Some(k) = by {
                    self.learn(c.idx, k);
                }
                false
            }
        }
    }

    /// Records, for a pooled set, that `others[k]` rules out point `idx` when `others[k]`
    /// stands at its start or goal.
    fn learn(&mut self, idx: u32, k: usize) {
        if self.set.ruled_out.is_empty() {
            return;
        }
        let j = if k < self.object { k } else { k + 1 };
        let at = self.others[k].centre;
        if at == self.scene.starts[j] {
            self.learned.push((idx, 2 * j as u32));
        }
        if at == self.scene.goals[j] {
            self.learned.push((idx, 2 * j as u32 + 1));
        }
    }

    /// The witness of candidate `idx`'s grid cell.
    #[inline]
    fn witness(&self, idx: usize) -> Option<&Cell<u32>> {
        self.set
            .cells
            .get(idx)
            .and_then(|&c| self.witnesses.get(c as usize))
    }

    /// The witness of candidate `idx`'s cell (see [`BufferProposer`]), as its index in
    /// `others`, if it rules out the candidate at `p`. `None` says nothing.
    #[inline]
    fn witness_rejects(&self, p: Point, idx: usize) -> Option<usize> {
        let k = self.witness(idx)?.get() as usize;
        let o = self.others.get(k)?;
        o.rejects(p, &self.set.tunnel(self.scene, self.object, idx))
            .then_some(k)
    }

    /// [`admissible_with`] with no tunnels to keep free, for candidate `idx` at `p` (inside the
    /// floor: the candidate set keeps only such points), with the other objects prepared: `Ok`
    /// if admissible, else `Err` with the index in `others` of the object that rules it out
    /// (`None` when a fixed check or the shadow does). Sets the cell's witness.
    fn base_check(&self, p: Point, idx: usize) -> Result<(), Option<usize>> {
        let scene = self.scene;
        let i = self.object;
        let r = scene.radii[i];
        let place = self.set.tunnel(scene, i, idx);
        let fixed_ok = match self.set.fixed_ok.get(idx) {
            Some(state) if state.get() != UNCHECKED => state.get() == ACCEPTED,
            cached => {
                let ok = fixed_checks_pass(scene, p, r, &place);
                if let Some(state) = cached {
                    state.set(if ok { ACCEPTED } else { REJECTED });
                }
                ok
            }
        };
        if !fixed_ok {
            return Err(None);
        }
        for (k, o) in self.others.iter().enumerate() {
            if o.rejects(p, &place) {
                if let Some(w) = self.witness(idx) {
                    w.set(k as u32);
                }
                return Err(Some(k));
            }
        }
        if let Some(w) = self.witness(idx) {
            w.set(NONE_RULES_OUT);
        }
        if self
            .shadow
            .iter()
            .any(|&(q, rq)| place.blocked_by(q, rq, BUFFER_TOL))
        {
            return Err(None);
        }
        Ok(())
    }
}

/// Another object of the arrangement, as [`admissible_with`] tests it against a candidate of
/// radius `r`: [`Other::overlaps`]`(p)` is `discs_overlap(p, r, centre, radius, BUFFER_TOL)`.
#[derive(Debug, Clone, Copy)]
struct Other {
    centre: Point,
    radius: f64,
    /// `r + radius - BUFFER_TOL`, and its square.
    reach: f64,
    reach2: f64,
}

impl Other {
    fn new(centre: Point, r: f64, radius: f64) -> Self {
        let reach = r + radius - BUFFER_TOL;
        Other {
            centre,
            radius,
            reach,
            reach2: reach * reach,
        }
    }

    /// The same expression as [`discs_overlap`], with the sums done once.
    #[inline]
    fn overlaps(&self, p: Point) -> bool {
        self.reach > 0.0 && (p - self.centre).length_squared() < self.reach2
    }

    /// Whether this object rules out a candidate at `p` with placing tunnel `place`: it
    /// overlaps the candidate or blocks the tunnel.
    #[inline]
    fn rejects(&self, p: Point, place: &Tunnel) -> bool {
        self.overlaps(p) || place.blocked_by(self.centre, self.radius, BUFFER_TOL)
    }
}

/// The checks of a candidate `p` (radius `r`, placing tunnel `place`) that depend on nothing
/// but the candidate: its placing tunnel clear of the walls, its disc and tunnel clear of the
/// obstacles.
fn fixed_checks_pass(scene: &Scene, p: Point, r: f64, place: &Tunnel) -> bool {
    scene.tunnel_clear_of_walls(place, BUFFER_TOL)
        && scene.disc_clear_of_obstacles(p, r, BUFFER_TOL)
        && scene.tunnel_clear_of_obstacles(place, BUFFER_TOL)
}

/// Nearest first; ties (exact in the discrete proposal) broken by position, so that the order
/// does not depend on the sorting algorithm.
fn by_distance(points: &[Point]) -> impl Fn(&Candidate, &Candidate) -> std::cmp::Ordering + '_ {
    move |a, b| {
        a.dist2.cmp(&b.dist2).then_with(|| {
            let (pa, pb) = (points[a.idx as usize], points[b.idx as usize]);
            pa.y.total_cmp(&pb.y).then(pa.x.total_cmp(&pb.x))
        })
    }
}

/// A prepared candidate with its cached checks.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    /// The squared distance to the object's position, as `f64::to_bits` (non-negative floats
    /// compare like their bits, and integers compare faster).
    dist2: u64,
    /// Index into the proposer's `points`.
    idx: u32,
    /// The checks that do not depend on the tunnels to keep free.
    base: u8,
    /// Index of the first tunnel of the scan's `keep_all` that the candidate blocks.
    blocked_at: u8,
}

/// Per-candidate cache states (`UNCHECKED` also marks an unknown `blocked_at`).
const UNCHECKED: u8 = u8::MAX;
const ACCEPTED: u8 = 1;
const REJECTED: u8 = 2;

/// Whether object `i` may be placed at `p` in arrangement `positions` under `constraints`
/// (Algorithm 1, lines 6-9): inside the floor, overlapping no other object, blocking none of
/// the tunnels to keep free, clear of the obstacles (disc and placing tunnel, with the buffer
/// margin), with a placing tunnel free of every other object and of the shadow discs.
pub fn admissible(
    scene: &Scene,
    positions: &[Point],
    i: usize,
    p: Point,
    constraints: Constraints<'_>,
) -> bool {
    admissible_with(scene, positions, i, p, &scene.tunnel(p, i), constraints)
}

/// [`admissible`] with the placing tunnel `place = T(p)` of object `i` given.
fn admissible_with(
    scene: &Scene,
    positions: &[Point],
    i: usize,
    p: Point,
    place: &Tunnel,
    constraints: Constraints<'_>,
) -> bool {
    let r = scene.radii[i];
    if !scene.inside(i, p, BUFFER_TOL) {
        return false;
    }
    if constraints
        .keep_free
        .iter()
        .any(|t| t.blocked_by(p, r, BUFFER_TOL))
    {
        return false;
    }
    if !scene.tunnel_clear_of_walls(place, BUFFER_TOL)
        || !scene.disc_clear_of_obstacles(p, r, BUFFER_TOL)
        || !scene.tunnel_clear_of_obstacles(place, BUFFER_TOL)
    {
        return false;
    }
    // One pass over the other objects: none may overlap the disc at `p` or block `T(p)`.
    for (j, (&q, &rj)) in positions.iter().zip(&scene.radii).enumerate() {
        if j != i && (discs_overlap(p, r, q, rj, BUFFER_TOL) || place.blocked_by(q, rj, BUFFER_TOL))
        {
            return false;
        }
    }
    !constraints
        .shadow
        .iter()
        .any(|&(q, rq)| place.blocked_by(q, rq, BUFFER_TOL))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{SuiteParams, instance};
    use crate::test_scenes::{SWAP, paper_floor};
    use proptest::prelude::*;
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::SeedableRng;

    /// A proposer prepared for object `i` from `seed` (a fresh or a pooled candidate set).
    fn prepared(
        scene: &Scene,
        params: BufferParams,
        i: usize,
        shadow: &[(Point, f64)],
        pooled: bool,
        seed: u64,
    ) -> BufferProposer {
        let mut prop = BufferProposer::new(params);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        if pooled {
            prop.prepare_pooled(scene, &scene.starts, i, shadow, &mut rng);
        } else {
            prop.prepare(scene, &scene.starts, i, shadow, &mut rng);
        }
        prop
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

        /// One preparation scanned with fewer and fewer tunnels kept free (a scan after an
        /// empty one checks only the candidates the dropped tunnels blocked) gives at every
        /// length the buffers of a fresh preparation scanned once, and both are the `m` nearest
        /// candidates that the plain predicate `admissible` accepts: random scaled scenes
        /// (densities 6 to 12), objects, tunnel sets and seeds.
        #[test]
        fn narrowed_scans_equal_fresh_scans_and_the_plain_predicate(
            objects in 4usize..=24,
            index in 0usize..50,
            density in 6.0f64..=12.0,
            pick in any::<u64>(),
            keep_count in 0usize..=16,
            stride in 1usize..=5,
            m in 1usize..=4,
            discrete in any::<bool>(),
            pooled in any::<bool>(),
            with_shadow in any::<bool>(),
            seed in any::<u64>(),
        ) {
            let scene = instance(&SuiteParams::scaled_density(objects, density), objects, 5, index);
            let n = scene.len();
            let i = (pick % n as u64) as usize;
            let params = BufferParams {
                sigma: if discrete { 0.0 } else { 1.0 },
                max_candidates: m,
                ..BufferParams::default()
            };
            // The object of interest's tunnels, then picking tunnels of others.
            let ok = (i + 1) % n;
            let mut keep = vec![scene.tunnel(scene.starts[ok], ok), scene.tunnel(scene.goals[ok], ok)];
            keep.extend(
                (0..keep_count)
                    .map(|k| (i + 1 + k * stride) % n)
                    .filter(|&j| j != i)
                    .map(|j| scene.tunnel(scene.starts[j], j)),
            );
            let goal_disc = [(scene.goals[ok], scene.radii[ok])];
            let shadow: &[(Point, f64)] = if with_shadow { &goal_disc } else { &[] };
            let mut narrowing = prepared(&scene, params, i, shadow, pooled, seed);
            for len in (0..=keep.len()).rev() {
                let mut got = Vec::new();
                narrowing.scan_prefix(&scene, &keep, len, &mut got);
                let mut fresh = prepared(&scene, params, i, shadow, pooled, seed);
                let mut want = Vec::new();
                fresh.scan_prefix(&scene, &keep, len, &mut want);
                prop_assert_eq!(&got, &want, "len {}", len);
                let plain = plain_scan(&fresh, &scene, &scene.starts, i, Constraints {
                    keep_free: &keep[..len],
                    shadow,
                }, m);
                prop_assert_eq!(&got, &plain, "len {}", len);
            }
        }
    }

    /// The `m` nearest points of the proposer's active set that the plain predicate
    /// `admissible` accepts in arrangement `positions`, nearest first.
    fn plain_scan(
        prop: &BufferProposer,
        scene: &Scene,
        positions: &[Point],
        i: usize,
        constraints: Constraints<'_>,
        m: usize,
    ) -> Vec<Point> {
        let points = &active(prop.source, &prop.fresh, &prop.pool).points;
        let here = positions[i];
        let mut plain: Vec<Point> = points
            .iter()
            .copied()
            .filter(|&p| admissible(scene, positions, i, p, constraints))
            .collect();
        plain.sort_by(|a, b| {
            (*a - here)
                .length_squared()
                .total_cmp(&(*b - here).length_squared())
                .then(a.y.total_cmp(&b.y))
                .then(a.x.total_cmp(&b.x))
        });
        plain.truncate(m);
        plain
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// One proposer scanning fresh and pooled sets again and again, in arrangements where
        /// objects stand at their starts, at their goals or anywhere (as in a search: what it
        /// learnt about a point in one arrangement must not change its answer in the next),
        /// with tunnel sets of objects at any of those places: every scan gives the `m`
        /// nearest candidates the plain predicate accepts.
        #[test]
        fn pooled_scans_across_arrangements_equal_the_plain_predicate(
            objects in 4usize..=32,
            index in 0usize..50,
            density in 6.0f64..=10.0,
            m in 1usize..=4,
            with_shadow in any::<bool>(),
            seed in any::<u64>(),
        ) {
            let scene = instance(&SuiteParams::scaled_density(objects, density), objects, 5, index);
            let n = scene.len();
            let params = BufferParams { max_candidates: m, ..BufferParams::default() };
            let mut prop = BufferProposer::new(params);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            // Two objects only, so that their pooled sets are scanned again in other
            // arrangements (with what earlier scans learnt).
            for _ in 0..24 {
                let positions: Vec<Point> = (0..n)
                    .map(|j| match rng.next_u64() % 4 {
                        0 | 1 => scene.starts[j],
                        2 => scene.goals[j],
                        _ => Point::new(
                            rng.random_range(0.0..scene.width),
                            rng.random_range(0.0..scene.depth),
                        ),
                    })
                    .collect();
                let i = (rng.next_u64() % 2) as usize;
                let mut keep = Vec::new();
                for j in (0..n).filter(|&j| j != i) {
                    match rng.next_u64() % 6 {
                        0 => keep.push(scene.tunnel(scene.goals[j], j)),
                        1 | 2 => keep.push(scene.tunnel(positions[j], j)),
                        _ => {}
                    }
                }
                let ok = (i + 1) % n;
                let goal_disc = [(scene.goals[ok], scene.radii[ok])];
                let shadow: &[(Point, f64)] = if with_shadow { &goal_disc } else { &[] };
                if rng.next_u64() % 3 == 0 {
                    prop.prepare(&scene, &positions, i, shadow, &mut rng);
                } else {
                    prop.prepare_pooled(&scene, &positions, i, shadow, &mut rng);
                }
                for len in (0..=keep.len()).rev() {
                    let mut got = Vec::new();
                    prop.scan_prefix(&scene, &keep, len, &mut got);
                    let want = plain_scan(&prop, &scene, &positions, i, Constraints {
                        keep_free: &keep[..len],
                        shadow,
                    }, m);
                    prop_assert_eq!(&got, &want, "len {}", len);
                }
            }
        }
    }

    #[test]
    fn proposals_respect_every_constraint() {
        let scene = paper_floor(SWAP);
        let pos = scene.starts.clone();
        let keep = [
            scene.tunnel(scene.starts[1], 1),
            scene.tunnel(scene.goals[1], 1),
        ];
        for (sigma, seed) in [(1.0, 1u64), (0.0, 2)] {
            let mut prop = BufferProposer::new(BufferParams {
                sigma,
                ..BufferParams::default()
            });
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut out = Vec::new();
            prop.propose(
                &scene,
                &pos,
                0,
                Constraints {
                    keep_free: &keep,
                    shadow: &[],
                },
                &mut rng,
                &mut out,
            );
            assert_eq!(out.len(), 4);
            let mut last = 0.0;
            for &p in &out {
                let d = (p - pos[0]).length();
                assert!(d >= last, "sorted by distance");
                last = d;
                assert!(scene.inside(0, p, BUFFER_TOL));
                assert!(!discs_overlap(p, 1.0, pos[1], 1.0, BUFFER_TOL));
                for t in &keep {
                    assert!(!t.blocked_by(p, 1.0, BUFFER_TOL));
                }
                assert!(!scene.tunnel(p, 0).blocked_by(pos[1], 1.0, BUFFER_TOL));
                if sigma == 0.0 {
                    assert_eq!(p, Point::new(p.x.round(), p.y.round()), "grid point");
                }
            }
        }
    }

    #[test]
    fn normal_draws_have_unit_variance() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 20000;
        let xs: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((var - 1.0).abs() < 0.05, "{var}");
    }
}
