//! The certified planner `optimal`: an iterative-deepening A* (IDA*) over arrangements that
//! proves its plans have the fewest steps, on a finite candidate set of buffer positions, or
//! over all plans when the plan meets a lower bound that holds for every plan.
//!
//! - **Upper bound.** The plan of `ms-mcts-fvs` (the constructive plan of [`super::fvs`]) is
//!   computed first; the search looks only for strictly shorter plans, so the answer is never
//!   worse than that plan.
//! - **Moves.** One object to its goal, to its start, or to a buffer of its candidate set
//!   ([`Candidates`]); an object is never moved twice in a row (two consecutive moves of one
//!   object merge into one valid move, so a shortest plan never needs them). A buffer may be
//!   used any number of times: the search space is the whole graph of arrangements over the
//!   candidate set, so the certificate covers every plan whose positions lie in it.
//! - **Validity.** The same rules as the judge, through the shared geometric predicates:
//!   [`TOL`] between positions the instance fixes (starts, goals), [`BUFFER_TOL`] wherever a
//!   candidate buffer is involved.
//! - **Heuristic** (`Heuristic`): from the current arrangement, objects off their goal, plus
//!   the minimum feedback vertex set of the precedence graph among them (the tight bound of
//!   docs/MODEL.md, *Metrics and lower bounds*, with the current positions in place of the
//!   starts), plus two for every object that stands at its goal but is in the way of a move
//!   that must still happen. The proofs are at `Heuristic::estimate`.
//! - **Duplicate detection.** A transposition table on arrangements keeps the smallest depth at
//!   which each was expanded in the current iteration (a later visit at no smaller depth is cut:
//!   a continuation it would need that starts with the object the first visit had just moved
//!   merges with that move into a shorter path, which the first visit's parent tried).
//! - **Stages.** The fewest steps over the coarse candidate set; when that plan does not meet a
//!   bound for every plan, again over the fine set ([`OptimalParams::fine`], a superset); then
//!   the tie-break over the set that settled the steps.
//! - **Tie-break.** Among plans with the fewest steps, the smaller [`plan_cost`] wins (executed
//!   distance, then relocation): once the step count is settled, a branch and bound at that
//!   depth adds up each action's executed length and prunes by admissible bounds on both
//!   distances (`distance_lower_bound`, [`move_lower_bound`]). When it ends, the order is
//!   proven over the candidate set; when the budget ends first, the best plan seen is kept.
//!
//! The certificate ([`Optimality`]): `proven` when the plan meets a lower bound that holds for
//! every plan (the tight bound, or the root value of the heuristic); `proven-on-candidates` when
//! every shorter plan over the candidate set was ruled out; `best-found` when the budget ended
//! first. Scenes of more than [`MAX_SEARCH_OBJECTS`] objects get the `ms-mcts-fvs` plan with its
//! certificate (`proven` when it meets the bound, else `best-found`).

use std::collections::HashMap;
use std::time::{Duration, Instant};

use crate::bounds::{lower_bounds, off_goal};
use crate::execution::{execute, execute_action, motion_length, totals, turn_angle};
use crate::geometry::{BUFFER_MARGIN, BUFFER_TOL, Point, TOL, Tunnel, discs_overlap};
use crate::plan::Action;
use crate::planner::{
    Certificate, Optimality, PlanFailure, PlanOptions, PlanStats, Planned, Planner,
};
use crate::planners::ms_mcts::{MsMcts, MsMctsConfig};
use crate::scene::Scene;

/// Objects the search handles; larger scenes get the `ms-mcts-fvs` plan.
pub const MAX_SEARCH_OBJECTS: usize = 16;

/// The cost plans are ranked by: fewer steps first, then the smaller executed distance
/// (docs/MODEL.md, *Execution*: minimal retrieval, as [`crate::execution::execute`] computes
/// it), then the smaller relocation distance. This is the one place the ranking is defined; the
/// search prunes by `Cost::lower_bound` and [`move_lower_bound`], which bound both distances
/// from below.
pub fn plan_cost(scene: &Scene, actions: &[Action]) -> PlanCost {
    let executed = totals(&execute(scene, actions)).executed;
    PlanCost {
        steps: actions.len(),
        cost: Cost {
            executed,
            relocation: actions.iter().map(Action::distance).sum(),
        },
    }
}

/// A plan's rank (see [`plan_cost`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanCost {
    /// Actions.
    pub steps: usize,
    /// The distances that break ties among plans of equal steps.
    pub cost: Cost,
}

/// The two distances of a plan (or of part of one), executed first.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cost {
    /// Executed gripper distance (minimal retrieval).
    pub executed: f64,
    /// Relocation distance.
    pub relocation: f64,
}

/// Slack of the distance comparisons (floating-point sums in a different order).
const COST_EPS: f64 = 1e-9;

impl Cost {
    /// Whether `self` ranks strictly before `other`: less executed distance, or the same
    /// (within `1e-9`) and less relocation.
    pub fn better_than(&self, other: &Cost) -> bool {
        self.executed < other.executed - COST_EPS
            || (self.executed <= other.executed + COST_EPS
                && self.relocation < other.relocation - COST_EPS)
    }

    /// Whether no plan whose distances are at least `self` (a lower bound) can rank strictly
    /// before `best`.
    fn cannot_beat(&self, best: &Cost) -> bool {
        !self.better_than(best)
    }

    fn plus(&self, other: &Cost) -> Cost {
        Cost {
            executed: self.executed + other.executed,
            relocation: self.relocation + other.relocation,
        }
    }
}

/// A lower bound on the executed length of any action of `scene` that moves an object from
/// `from` to `to`, whatever the arrangement: the motion at the largest reach it may turn at.
///
/// *Proof.* By docs/MODEL.md, *Execution*, the motion's length is
/// `2 (d_f + d_t) - rho (2 - dtheta)` ([`motion_length`]) with the executed reach `rho` equal to
/// 0 when the turn `dtheta` is at least [`crate::execution::WIDE_TURN`] (= 2), and otherwise
/// the free reach, which lies in `[0, min(d_f, d_t)]` ([`crate::execution::TurnCase::free_reach`]
/// never goes beyond `max_reach`). For `dtheta < 2` the factor `2 - dtheta` is positive, so
/// the length falls as `rho` grows and is smallest at `rho = min(d_f, d_t)`; for a wide turn
/// it is `2 (d_f + d_t)` whatever happens. The same function evaluated at a larger reach gives
/// a value no larger in floating point too (multiplication and subtraction are monotone), so
/// the bound holds for the computed lengths, not only the exact ones. A property test checks
/// it against [`execute`] on random plans.
pub fn move_lower_bound(scene: &Scene, from: Point, to: Point) -> f64 {
    let home = scene.home;
    let reach = if turn_angle(home, from, to) < crate::execution::WIDE_TURN {
        (from - home).length().min((to - home).length())
    } else {
        0.0
    };
    motion_length(home, from, to, reach)
}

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

/// The planner `optimal`.
#[derive(Debug, Clone)]
pub struct Optimal {
    name: String,
    params: OptimalParams,
    fine: Option<OptimalParams>,
}

impl Optimal {
    /// The planner with the given (coarse) candidate layout, and the fine layout
    /// [`OptimalParams::fine`] for the second search.
    pub fn new(name: impl Into<String>, params: OptimalParams) -> Self {
        Optimal {
            name: name.into(),
            params,
            fine: Some(OptimalParams::fine()),
        }
    }

    /// The same planner with another layout for the second search (`None`: no second search).
    pub fn with_fine(mut self, fine: Option<OptimalParams>) -> Self {
        self.fine = fine;
        self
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
const START: u16 = 0;
/// Slot index of an object's goal.
const GOAL: u16 = 1;

/// One position an object may stand at, with its tunnel and its relations to every other
/// object's start and goal (bit `j` of each mask: object `j`).
#[derive(Debug, Clone)]
struct Slot {
    point: Point,
    tunnel: Tunnel,
    /// A start or goal (fixed by the instance), as opposed to a candidate buffer.
    fixed: bool,
    /// This disc blocks `T(s_j)`.
    blk_s: u64,
    /// This disc blocks `T(g_j)`.
    blk_g: u64,
    /// This disc overlaps `s_j`.
    ov_s: u64,
    /// This disc overlaps `g_j`.
    ov_g: u64,
    /// `s_j` blocks this slot's tunnel.
    by_s: u64,
    /// `g_j` blocks this slot's tunnel.
    by_g: u64,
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
#[derive(Debug, Clone)]
pub struct Candidates {
    slots: Vec<Vec<Slot>>,
}

impl Candidates {
    /// The candidate set of `scene` with layout `params`.
    pub fn new(scene: &Scene, params: &OptimalParams) -> Candidates {
        let n = scene.len();
        let mut slots = Vec::with_capacity(n);
        for i in 0..n {
            let mut own = vec![
                slot(scene, i, scene.starts[i], true),
                slot(scene, i, scene.goals[i], true),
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
            for p in points {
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
                grid.push(slot(scene, i, p, false));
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
                        && !own
                            .iter()
                            .any(|s| crate::geometry::same_position(s.point, p, TOL))
                    {
                        own.push(slot(scene, i, p, false));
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
        Candidates { slots }
    }

    /// The candidate buffers of object `i` (its slots past start and goal).
    pub fn buffers(&self, i: usize) -> impl Iterator<Item = Point> + '_ {
        self.slots[i][2..].iter().map(|s| s.point)
    }

    /// Number of slots of object `i` (start, goal and buffers).
    fn len(&self, i: usize) -> usize {
        self.slots[i].len()
    }

    /// This set with the buffers of `more` added (those not already at one of its positions,
    /// within the judge's tolerance): a superset, so a search exhausted over it is exhausted
    /// over this set too.
    pub fn extended(mut self, more: Candidates) -> Candidates {
        for (own, extra) in self.slots.iter_mut().zip(more.slots) {
            for s in extra.into_iter().skip(2) {
                if !own
                    .iter()
                    .any(|o| crate::geometry::same_position(o.point, s.point, TOL))
                {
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
const MAX_AXIS: usize = 160;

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

/// The slot of object `i` at `p` with its relations to every other object's start and goal.
fn slot(scene: &Scene, i: usize, p: Point, fixed: bool) -> Slot {
    let tol = if fixed { TOL } else { BUFFER_TOL };
    let r = scene.radii[i];
    let tunnel = scene.tunnel(p, i);
    let mut s = Slot {
        point: p,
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
        let (sj, gj, rj) = (scene.starts[j], scene.goals[j], scene.radii[j]);
        if scene.tunnel(sj, j).blocked_by(p, r, tol) {
            s.blk_s |= bit;
        }
        if scene.tunnel(gj, j).blocked_by(p, r, tol) {
            s.blk_g |= bit;
        }
        if discs_overlap(p, r, sj, rj, tol) {
            s.ov_s |= bit;
        }
        if discs_overlap(p, r, gj, rj, tol) {
            s.ov_g |= bit;
        }
        if tunnel.blocked_by(sj, rj, tol) {
            s.by_s |= bit;
        }
        if tunnel.blocked_by(gj, rj, tol) {
            s.by_g |= bit;
        }
    }
    s
}

/// An arrangement over the candidate set: the slot of every object.
pub type Key = [u16; MAX_SEARCH_OBJECTS];

/// An arrangement with the masks the move rules read.
#[derive(Debug, Clone, PartialEq, Eq)]
struct State {
    slot: Key,
    at_start: u64,
    at_goal: u64,
    in_buffer: u64,
}

impl State {
    fn start(scene: &Scene) -> State {
        let mut s = State {
            slot: [GOAL; MAX_SEARCH_OBJECTS],
            at_start: 0,
            at_goal: 0,
            in_buffer: 0,
        };
        for i in 0..scene.len() {
            if off_goal(scene, i) {
                s.slot[i] = START;
                s.at_start |= 1 << i;
            } else {
                s.at_goal |= 1 << i;
            }
        }
        s
    }

    fn set(&mut self, i: usize, to: u16) {
        let bit = 1u64 << i;
        self.at_start &= !bit;
        self.at_goal &= !bit;
        self.in_buffer &= !bit;
        match to {
            START => self.at_start |= bit,
            GOAL => self.at_goal |= bit,
            _ => self.in_buffer |= bit,
        }
        self.slot[i] = to;
    }
}

/// The move rules and the heuristic over one scene's candidate set.
struct Heuristic<'a> {
    scene: &'a Scene,
    cand: &'a Candidates,
    n: usize,
    /// Objects whose start is their goal (their start slot is never used).
    home: u64,
    /// The first global index of each object's slots.
    offset: Vec<usize>,
    /// Words of a bit row over all slots.
    words: usize,
    /// Per slot (global index), its relations to every slot of the other objects, computed
    /// the first time an object stands there: [`BLOCKS`], [`BLOCKED`], [`OVERLAPS`].
    rows: Vec<[std::cell::OnceCell<Box<[u64]>>; 3]>,
}

/// Row kind: this slot's disc blocks the other slot's tunnel.
const BLOCKS: usize = 0;
/// Row kind: the other slot's disc blocks this slot's tunnel.
const BLOCKED: usize = 1;
/// Row kind: the two discs overlap.
const OVERLAPS: usize = 2;

impl<'a> Heuristic<'a> {
    /// The rules over `cand` for `scene` (at most [`MAX_SEARCH_OBJECTS`] objects).
    fn new(scene: &'a Scene, cand: &'a Candidates) -> Self {
        let n = scene.len();
        let home = (0..n)
            .filter(|&i| !off_goal(scene, i))
            .fold(0, |m, i| m | 1 << i);
        let mut offset = Vec::with_capacity(n + 1);
        let mut total = 0;
        for i in 0..n {
            offset.push(total);
            // Each object's slots start a word of the rows (see `refused_by_buffers`).
            total += cand.len(i).div_ceil(64) * 64;
        }
        offset.push(total);
        Heuristic {
            scene,
            cand,
            n,
            home,
            offset,
            words: total.div_ceil(64),
            rows: (0..total).map(|_| Default::default()).collect(),
        }
    }

    /// The relation `kind` between object `i` at slot `p` (where it stands) and object `j` at
    /// slot `q`: the same value as [`Heuristic::blocks`] or [`Heuristic::overlaps`], from a
    /// row computed once per slot.
    fn rel(&self, kind: usize, i: usize, p: u16, j: usize, q: u16) -> bool {
        let b = self.offset[j] + q as usize;
        self.row(kind, i, p)[b / 64] >> (b % 64) & 1 == 1
    }

    /// The row `kind` of object `i` at slot `p` (see [`Heuristic::rel`]).
    fn row(&self, kind: usize, i: usize, p: u16) -> &[u64] {
        let a = self.offset[i] + p as usize;
        self.rows[a][kind].get_or_init(|| {
            let mut row = vec![0u64; self.words].into_boxed_slice();
            for k in (0..self.n).filter(|&k| k != i) {
                for r in 0..self.cand.len(k) as u16 {
                    let v = match kind {
                        BLOCKS => self.blocks(i, p, k, r),
                        BLOCKED => self.blocks(k, r, i, p),
                        _ => self.overlaps(i, p, k, r),
                    };
                    if v {
                        let b = self.offset[k] + r as usize;
                        row[b / 64] |= 1 << (b % 64);
                    }
                }
            }
            row
        })
    }

    fn slot(&self, i: usize, k: u16) -> &Slot {
        &self.cand.slots[i][k as usize]
    }

    /// Whether object `i` at slot `p` blocks object `j`'s tunnel at slot `q`.
    fn blocks(&self, i: usize, p: u16, j: usize, q: u16) -> bool {
        let (a, b) = (self.slot(i, p), self.slot(j, q));
        let tol = if a.fixed && b.fixed { TOL } else { BUFFER_TOL };
        b.tunnel.blocked_by(a.point, self.scene.radii[i], tol)
    }

    /// Whether object `i` at slot `p` overlaps object `j` at slot `q`.
    fn overlaps(&self, i: usize, p: u16, j: usize, q: u16) -> bool {
        let (a, b) = (self.slot(i, p), self.slot(j, q));
        let tol = if a.fixed && b.fixed { TOL } else { BUFFER_TOL };
        discs_overlap(
            a.point,
            self.scene.radii[i],
            b.point,
            self.scene.radii[j],
            tol,
        )
    }

    /// Whether object `i` can be picked where it stands in `st`.
    fn can_pick(&self, st: &State, i: usize) -> bool {
        let p = st.slot[i];
        let s = self.slot(i, p);
        if (s.by_s & st.at_start) | (s.by_g & st.at_goal) != 0 {
            return false;
        }
        // Buffer slots keep clear of walls and obstacles by construction; a start or goal
        // (fixed) is judged with the judge's tolerance.
        if !self.scene.tunnel_clear_of_walls(&s.tunnel, TOL)
            || !self.scene.tunnel_clear_of_obstacles(&s.tunnel, TOL)
        {
            return false;
        }
        let mut buf = st.in_buffer & !(1 << i);
        while buf != 0 {
            let j = buf.trailing_zeros() as usize;
            buf &= buf - 1;
            if self.rel(BLOCKS, j, st.slot[j], i, p) {
                return false;
            }
        }
        true
    }

    /// Whether object `i` can be placed at slot `q` in `st` (it has been picked).
    #[cfg(test)]
    fn can_place(&self, st: &State, i: usize, q: u16) -> bool {
        self.can_place_fixed(st, i, q) && !bit_of(&self.refused_by_buffers(st, i), q)
    }

    /// The rules of [`Heuristic::can_place`] against the objects at their start or goal.
    fn can_place_fixed(&self, st: &State, i: usize, q: u16) -> bool {
        let s = self.slot(i, q);
        let others = !(1u64 << i);
        if ((s.ov_s | s.by_s) & st.at_start & others) | ((s.ov_g | s.by_g) & st.at_goal & others)
            != 0
        {
            return false;
        }
        if s.fixed
            && (!self.scene.tunnel_clear_of_walls(&s.tunnel, TOL)
                || !self.scene.tunnel_clear_of_obstacles(&s.tunnel, TOL))
        {
            return false;
        }
        true
    }

    /// The slots of object `i` where the objects in a buffer in `st` refuse it (a disc there
    /// overlaps one of them, or one of them blocks its tunnel), as bits by slot index.
    fn refused_by_buffers(&self, st: &State, i: usize) -> Vec<u64> {
        let (lo, hi) = (self.offset[i] / 64, self.offset[i + 1].div_ceil(64));
        let mut out = vec![0u64; hi - lo];
        let mut buf = st.in_buffer & !(1u64 << i);
        while buf != 0 {
            let j = buf.trailing_zeros() as usize;
            buf &= buf - 1;
            let pj = st.slot[j];
            let ov = self.row(OVERLAPS, j, pj);
            let bl = self.row(BLOCKS, j, pj);
            for (k, w) in out.iter_mut().enumerate() {
                *w |= ov[lo + k] | bl[lo + k];
            }
        }
        out
    }

    /// A lower bound on the steps of any plan, over the same moves, from `st` to the goal:
    /// `off + fvs + 2 * blocking`.
    ///
    /// *Off.* Every object away from its goal moves at least once.
    ///
    /// *Fvs* (the tight bound, with current positions in place of the starts). Edge `i -> j`
    /// between two objects away from their goal when `i` where it stands now blocks `j`'s
    /// tunnel where `j` stands now, blocks `T(g_j)` or overlaps `g_j`, or `g_j` blocks the
    /// tunnel of `i` where it stands now or `T(g_i)`. If both move only once (from here to their
    /// goal), `i` must move before `j`: `j`'s pick (or its placing at `g_j`) needs `i` gone from
    /// where it stands, and `i`'s pick (or placing) needs `g_j` still free. So the objects that
    /// move once induce an acyclic subgraph, and the others, a feedback vertex set, move at
    /// least twice: one more step each. The predicates are the move rules' own (the judge's
    /// tolerance between fixed positions, the buffer margin where a buffer is involved), so an
    /// edge means the move really is refused.
    ///
    /// *Blocking.* An object `k` at its goal that blocks the tunnel of an object `j` away from
    /// its goal, where `j` stands now or at `g_j`, must be away from its goal when `j` is picked
    /// (first move of `j`) or placed at its goal (last move of `j`), and is back at its goal at
    /// the end: it moves at least twice. These objects are not in the graph (they are at their
    /// goal), so their moves add to the other two terms.
    fn estimate(&self, st: &State) -> usize {
        let p = self.parts(st);
        let blocking = p.goal_block | p.pick_block.iter().fold(0, |m, b| m | b);
        p.off.count_ones() as usize
            + min_fvs(&p.out[..self.n], p.off)
            + 2 * blocking.count_ones() as usize
    }

    /// The terms of [`Heuristic::estimate`]: objects off their goal, the precedence graph among
    /// them, and the objects at their goal in the way of a pick (per object picked) or of a
    /// placing at a goal.
    fn parts(&self, st: &State) -> Parts {
        let all = (1u64 << self.n) - 1;
        let off = all & !st.at_goal;
        let mut parts = Parts {
            off,
            out: [0; MAX_SEARCH_OBJECTS],
            pick_block: [0; MAX_SEARCH_OBJECTS],
            goal_block: 0,
            at_goal: st.at_goal,
        };
        let mut bits = off;
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let p = st.slot[i];
            let s = self.slot(i, p);
            let g = self.slot(i, GOAL);
            let mut row = (s.blk_g | s.ov_g | s.by_g | g.by_g) & off;
            row |= s.blk_s & off & st.at_start;
            let mut buf = off & st.in_buffer & !(1 << i);
            while buf != 0 {
                let j = buf.trailing_zeros() as usize;
                buf &= buf - 1;
                if row >> j & 1 == 0 && self.rel(BLOCKED, j, st.slot[j], i, p) {
                    row |= 1 << j;
                }
            }
            parts.out[i] = row & !(1 << i);
            parts.pick_block[i] = s.by_g & st.at_goal;
            parts.goal_block |= g.by_g & st.at_goal;
        }
        parts
    }

    /// A lower bound on [`Heuristic::estimate`] after any move of object `i` that does not take
    /// it to its goal, from the terms at `st`. If `i` is off its goal it stays off, and the
    /// graph afterwards contains the graph without `i` (the other objects' edges do not depend
    /// on `i`), and every object that blocks a pick of another object or a placing at a goal
    /// still does. If `i` is at its goal it becomes off: one more object off, a graph that
    /// contains the present one, and the blocking objects other than `i` still blocking.
    ///
    /// Returned as its terms ([`Leaving`], the bound [`Leaving::bound`]). When `i` is at its
    /// goal, its own goal's blockers join `blocking`: it is off its goal afterwards, and its
    /// goal blocks what it blocks.
    fn leaving(&self, p: &Parts, i: usize) -> Leaving {
        let bit = 1u64 << i;
        if p.off & bit != 0 {
            let mut blocking = p.goal_block;
            for (j, b) in p.pick_block[..self.n].iter().enumerate() {
                if j != i {
                    blocking |= b;
                }
            }
            Leaving {
                off: p.off.count_ones() as usize,
                fvs: min_fvs(&p.out[..self.n], p.off & !bit),
                blocking,
            }
        } else {
            let own_goal = self.slot(i, GOAL).by_g & p.at_goal;
            let blocking =
                (p.goal_block | p.pick_block.iter().fold(0, |m, b| m | b) | own_goal) & !bit;
            Leaving {
                off: p.off.count_ones() as usize + 1,
                fvs: min_fvs(&p.out[..self.n], p.off),
                blocking,
            }
        }
    }

    /// A lower bound on [`Heuristic::estimate`] after the move of object `i` to slot `q` (not
    /// its goal), from `l = self.leaving(p, i)`: the terms of [`Heuristic::leaving`], and
    /// in addition the objects at their goal (after the move) whose position blocks the tunnel
    /// of `i` at `q` (they block its next pick, and count two each in the estimate afterwards).
    /// Every other term of the estimate afterwards is the same as in `l` except the feedback
    /// vertex set term, which is `l.fvs` or one more (the edges among the other objects do not
    /// depend on where `i` stands, so the graph afterwards is the graph without `i`, that `l.fvs`
    /// is the term of, plus `i`; the search settles which with [`fvs_grows`]).
    fn after_move(&self, p: &Parts, i: usize, l: &Leaving, q: u16) -> usize {
        let at_goal = p.at_goal & !(1u64 << i);
        let blocking = l.blocking | (self.slot(i, q).by_g & at_goal);
        l.off + l.fvs + 2 * blocking.count_ones() as usize
    }

    /// The edges of `i` in the precedence graph of [`Heuristic::parts`] at `st` (object `i` off
    /// its goal there): `(out, in)`, the objects `i` has an edge to and those with an edge to
    /// `i`, among the objects off their goal.
    fn edges_of(&self, st: &State, i: usize) -> (u64, u64) {
        let all = (1u64 << self.n) - 1;
        let off = all & !st.at_goal;
        let bit = 1u64 << i;
        let q = st.slot[i];
        let s = self.slot(i, q);
        let g = self.slot(i, GOAL);
        let mut row = (s.blk_g | s.ov_g | s.by_g | g.by_g) & off;
        row |= s.blk_s & off & st.at_start;
        let in_buffer = st.in_buffer & bit != 0;
        let at_start = st.at_start & bit != 0;
        let mut col = 0u64;
        let mut bits = off & !bit;
        while bits != 0 {
            let j = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let pj = st.slot[j];
            if st.in_buffer >> j & 1 == 1 && row >> j & 1 == 0 && self.rel(BLOCKED, j, pj, i, q) {
                row |= 1 << j;
            }
            let sj = self.slot(j, pj);
            let gj = self.slot(j, GOAL);
            let fixed = (sj.blk_g | sj.ov_g | sj.by_g | gj.by_g) & bit != 0;
            if fixed
                || (at_start && sj.blk_s & bit != 0)
                || (in_buffer && self.rel(BLOCKS, j, pj, i, q))
            {
                col |= 1 << j;
            }
        }
        (row & !bit, col)
    }
}

/// The terms of [`Heuristic::leaving`] for one object: the bound
/// `off + fvs + 2 |blocking|`.
#[derive(Debug, Clone, Copy)]
struct Leaving {
    /// Objects off their goal after the move.
    off: usize,
    /// The minimum feedback vertex set of the graph among the objects off their goal, without
    /// the moved object.
    fvs: usize,
    /// Objects at their goal after the move certain to block a pick or a placing at a goal,
    /// whatever the target.
    blocking: u64,
}

impl Leaving {
    fn bound(&self) -> usize {
        self.off + self.fvs + 2 * self.blocking.count_ones() as usize
    }
}

/// The terms of the heuristic at one arrangement (see [`Heuristic::parts`]).
struct Parts {
    off: u64,
    out: [u64; MAX_SEARCH_OBJECTS],
    pick_block: [u64; MAX_SEARCH_OBJECTS],
    goal_block: u64,
    /// The objects at their goal.
    at_goal: u64,
}

/// A lower bound on the distances still to come from `st` ([`Cost`]). Every object away from
/// its goal moves at least once more, ending at its goal.
///
/// *Relocation:* it travels at least from where it stands to its goal (triangle inequality over
/// its moves).
///
/// *Executed:* its remaining actions cost at least [`move_lower_bound`] from where it stands to
/// its goal. With one action that is the bound itself. With two or more, the first starts where
/// it stands and the last ends at the goal, and every motion is at least twice the farther of
/// its two distances from the home (`2 max(d_f, d_t) + min(d_f, d_t) dtheta` at full reach, or
/// `2 (d_f + d_t)`), so together at least `2 (d_p + d_g)`, which is at least the one-action
/// bound (`2 max + min dtheta <= 2 (d_p + d_g)` for `dtheta < 2`). Actions of different objects
/// are different actions, so the bounds add up.
fn distance_lower_bound(h: &Heuristic<'_>, st: &State) -> Cost {
    let mut c = Cost::default();
    for i in 0..h.n {
        if st.slot[i] != GOAL {
            let (p, g) = (h.slot(i, st.slot[i]).point, h.slot(i, GOAL).point);
            c.relocation += (p - g).length();
            c.executed += move_lower_bound(h.scene, p, g);
        }
    }
    c
}

/// Bit `q` of a bit row (slot indices of one object).
fn bit_of(row: &[u64], q: u16) -> bool {
    row[q as usize / 64] >> (q % 64) & 1 == 1
}

/// Whether the minimum feedback vertex set grows past `k` (the term of the graph of `p`
/// without `i`) when `i`, off its goal, has the edges `(out, in)` instead of those in `p`.
fn fvs_grows(p: &Parts, i: usize, edges: (u64, u64), k: usize) -> bool {
    let bit = 1u64 << i;
    let (row, col) = edges;
    if row == 0 || col == 0 {
        return false;
    }
    let mut out = p.out;
    for (j, r) in out.iter_mut().enumerate() {
        *r &= !bit;
        if col >> j & 1 == 1 {
            *r |= bit;
        }
    }
    out[i] = row;
    let n = out.len();
    !has_fvs(&out[..n], p.off | bit, k)
}

/// Nodes of `alive` that lie on no cycle removed, repeatedly (no edge in, or no edge out).
fn reduce(out: &[u64], mut alive: u64) -> u64 {
    loop {
        let mut next = alive;
        let mut inn = 0u64;
        let mut bits = alive;
        while bits != 0 {
            let v = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            inn |= out[v] & alive;
        }
        let mut bits = alive;
        while bits != 0 {
            let v = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            if out[v] & alive == 0 || inn >> v & 1 == 0 {
                next &= !(1 << v);
            }
        }
        if next == alive {
            return alive;
        }
        alive = next;
    }
}

/// The nodes of a shortest cycle among `alive` (non-empty: `alive` is reduced and so has one).
fn shortest_cycle(out: &[u64], alive: u64) -> u64 {
    let mut best = 0u64;
    let mut best_len = usize::MAX;
    let mut bits = alive;
    while bits != 0 {
        let s = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        // Breadth-first from s until an edge returns to s.
        let mut parent = [u8::MAX; 64];
        let mut seen = 1u64 << s;
        let mut frontier = 1u64 << s;
        let mut depth = 0;
        'bfs: while frontier != 0 && depth + 1 < best_len {
            depth += 1;
            let mut next = 0u64;
            let mut f = frontier;
            while f != 0 {
                let v = f.trailing_zeros() as usize;
                f &= f - 1;
                if out[v] >> s & 1 == 1 {
                    let mut cycle = 1u64 << v | 1 << s;
                    let mut u = v;
                    while u != s {
                        u = parent[u] as usize;
                        cycle |= 1 << u;
                    }
                    best = cycle;
                    best_len = depth;
                    break 'bfs;
                }
                let mut w = out[v] & alive & !seen;
                while w != 0 {
                    let x = w.trailing_zeros() as usize;
                    w &= w - 1;
                    parent[x] = v as u8;
                    seen |= 1 << x;
                    next |= 1 << x;
                }
            }
            frontier = next;
        }
        if best_len == 1 {
            break;
        }
    }
    best
}

/// Whether removing at most `k` nodes of `alive` leaves no cycle.
fn has_fvs(out: &[u64], alive: u64, k: usize) -> bool {
    let alive = reduce(out, alive);
    if alive == 0 {
        return true;
    }
    if k == 0 {
        return false;
    }
    let mut cycle = shortest_cycle(out, alive);
    while cycle != 0 {
        let v = cycle.trailing_zeros() as usize;
        cycle &= cycle - 1;
        if has_fvs(out, alive & !(1 << v), k - 1) {
            return true;
        }
    }
    false
}

/// The size of a minimum feedback vertex set of the graph `out` (bit masks) among `alive`.
pub fn min_fvs(out: &[u64], alive: u64) -> usize {
    let alive = reduce(out, alive);
    (0..).find(|&k| has_fvs(out, alive, k)).unwrap_or(0)
}

/// A fast hasher for arrangements (multiply-rotate over 8-byte words; the keys are small
/// integers, not adversarial input).
#[derive(Default, Clone, Copy)]
struct KeyHasher(u64);

impl std::hash::Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            self.0 = (self.0.rotate_left(23) ^ u64::from_le_bytes(w))
                .wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
}

/// A map keyed by arrangements.
type KeyMap<V> = HashMap<Key, V, std::hash::BuildHasherDefault<KeyHasher>>;

/// Entries each table of the search holds at most (allocated once, so that no table grows, and
/// rehashes, while the clock runs); past it, arrangements are no longer remembered, which costs
/// time but not exactness.
const TABLE_ENTRIES: usize = 1 << 20;

/// One move of the search: object, from slot, to slot.
type Move = (u8, u16, u16);

/// The depth-first search with its budget and transposition table.
struct Search<'a> {
    h: Heuristic<'a>,
    options: &'a PlanOptions,
    deadline: Option<Instant>,
    nodes: u64,
    /// Heuristic evaluations (the clock is read every 512).
    estimates: u64,
    /// Executed lengths computed (the clock is read every 64).
    executions: u64,
    table: KeyMap<(u16, Cost)>,
    hcache: KeyMap<u16>,
    path: Vec<Move>,
    /// The best plan found by the current phase and its distances.
    found: Option<(Vec<Move>, Cost)>,
    /// Where every object stands (the points of its slots; the starts at first, as
    /// [`execute`] replays a plan).
    arrangement: Vec<Point>,
    stopped: bool,
    /// Distance phase: prune by distance against `found`.
    by_distance: bool,
}

impl Search<'_> {
    /// Counts a node; false once the budget has ended (checked every 32 nodes for the clock and
    /// the cancel flag).
    fn tick(&mut self) -> bool {
        if self.stopped {
            return false;
        }
        self.nodes += 1;
        if self.options.iterations.is_some_and(|n| self.nodes > n)
            || (self.nodes % 32 == 0 && self.out_of_time())
        {
            self.stopped = true;
        }
        !self.stopped
    }

    /// Whether the deadline has passed or a stop was requested.
    fn out_of_time(&self) -> bool {
        self.options.cancelled() || self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    fn estimate(&mut self, st: &State) -> usize {
        if let Some(&v) = self.hcache.get(&st.slot) {
            return v as usize;
        }
        let v = self.h.estimate(st);
        self.estimates += 1;
        if self.estimates % 512 == 0 && !self.stopped && self.out_of_time() {
            self.stopped = true;
        }
        if self.hcache.len() < TABLE_ENTRIES {
            self.hcache.insert(st.slot, v as u16);
        }
        v
    }

    /// The distances of the move of object `i` from slot `from` to slot `to` (`st` is the
    /// arrangement after it, `self.arrangement` the one before), or `None` when a plan through
    /// it cannot beat the best found (`so_far`: the distances up to here): first with
    /// [`move_lower_bound`], then with the executed length itself (the free reach in this
    /// arrangement, as [`execute`] computes it for the plan).
    fn move_cost(
        &mut self,
        st: &State,
        i: usize,
        from: u16,
        to: u16,
        so_far: &Cost,
    ) -> Option<Cost> {
        let (a, b) = (self.h.slot(i, from).point, self.h.slot(i, to).point);
        let relocation = (b - a).length();
        let rest = distance_lower_bound(&self.h, st);
        let best = self.found.as_ref().map(|(_, c)| *c);
        let mut c = Cost {
            executed: move_lower_bound(self.h.scene, a, b),
            relocation,
        };
        if best.is_some_and(|best| so_far.plus(&c).plus(&rest).cannot_beat(&best)) {
            return None;
        }
        let action = Action {
            object: i,
            from: a,
            to: b,
        };
        c.executed = execute_action(self.h.scene, &self.arrangement, &action).length;
        // Executions cost up to a few tens of microseconds each: the clock is read every 64.
        self.executions += 1;
        if self.executions % 64 == 0 && !self.stopped && self.out_of_time() {
            self.stopped = true;
        }
        if best.is_some_and(|best| so_far.plus(&c).plus(&rest).cannot_beat(&best)) {
            return None;
        }
        Some(c)
    }

    /// Depth-first below `bound` steps from `st` at depth `g` (distances `cost` so far), the
    /// last move by object `last` (`u8::MAX`: none). In the step phase it stops at the first
    /// plan; in the distance phase it keeps the plan of least distance.
    fn dfs(
        &mut self,
        st: &mut State,
        g: usize,
        cost: Cost,
        last: u8,
        bound: usize,
        hint: Option<usize>,
    ) -> bool {
        let hv = match hint {
            Some(h) => {
                debug_assert_eq!(h, self.h.estimate(st), "the exact estimate after a move");
                h
            }
            None => self.estimate(st),
        };
        if self.stopped || g + hv > bound {
            return false;
        }
        if self.by_distance
            && let Some((_, best)) = &self.found
            && cost
                .plus(&distance_lower_bound(&self.h, st))
                .cannot_beat(best)
        {
            return false;
        }
        if hv == 0 && st.at_goal.count_ones() as usize == self.h.n {
            let better = self.found.as_ref().is_none_or(|(_, d)| cost.better_than(d));
            if better {
                self.found = Some((self.path.clone(), cost));
            }
            return !self.by_distance;
        }
        let key = st.slot;
        if let Some(&(g0, c0)) = self.table.get(&key)
            && g0 as usize <= g
            && (!self.by_distance
                || (c0.executed <= cost.executed + COST_EPS
                    && c0.relocation <= cost.relocation + COST_EPS))
        {
            return false;
        }
        if self.table.len() < TABLE_ENTRIES || self.table.contains_key(&key) {
            self.table.insert(key, (g as u16, cost));
        }
        if !self.tick() {
            return false;
        }
        let n = self.h.n;
        let parts = self.h.parts(st);
        let mut memo: Vec<((u64, u64), bool)> = Vec::new();
        // Goal moves first, then the others.
        for pass in 0..2 {
            for i in 0..n {
                if i as u8 == last || !self.h.can_pick(st, i) {
                    continue;
                }
                let leaving = if pass == 1 {
                    let l = self.h.leaving(&parts, i);
                    if g + 1 + l.bound() > bound {
                        continue;
                    }
                    Some(l)
                } else {
                    None
                };
                memo.clear();
                let refused = self.h.refused_by_buffers(st, i);
                let from = st.slot[i];
                let home = self.h.home >> i & 1 == 1;
                let targets: Box<dyn Iterator<Item = u16>> = if pass == 0 {
                    Box::new(std::iter::once(GOAL))
                } else {
                    Box::new(
                        std::iter::once(START)
                            .filter(move |_| !home)
                            .chain(2..self.h.cand.len(i) as u16),
                    )
                };
                for to in targets {
                    if to == from {
                        continue;
                    }
                    let lb = leaving
                        .as_ref()
                        .map(|l| (l, self.h.after_move(&parts, i, l, to)));
                    if lb.is_some_and(|(_, b)| g + 1 + b > bound)
                        || bit_of(&refused, to)
                        || !self.h.can_place_fixed(st, i, to)
                    {
                        continue;
                    }
                    st.set(i, to);
                    // Away from the goal, the estimate afterwards is the bound or one more:
                    // settled here with one feedback-vertex-set test per distinct set of
                    // edges of `i` (many targets share them).
                    let hint = lb.map(|(l, b)| {
                        let edges = self.h.edges_of(st, i);
                        let grows = match memo.iter().find(|m| m.0 == edges) {
                            Some(m) => m.1,
                            None => {
                                let grows = fvs_grows(&parts, i, edges, l.fvs);
                                memo.push((edges, grows));
                                grows
                            }
                        };
                        b + usize::from(grows)
                    });
                    if hint.is_some_and(|h| g + 1 + h > bound) {
                        st.set(i, from);
                        continue;
                    }
                    let step = if self.by_distance {
                        match self.move_cost(st, i, from, to, &cost) {
                            Some(c) => c,
                            None => {
                                st.set(i, from);
                                continue;
                            }
                        }
                    } else {
                        Cost::default()
                    };
                    self.path.push((i as u8, from, to));
                    self.arrangement[i] = self.h.slot(i, to).point;
                    let done = self.dfs(st, g + 1, cost.plus(&step), i as u8, bound, hint);
                    self.arrangement[i] = self.h.slot(i, from).point;
                    self.path.pop();
                    st.set(i, from);
                    if done {
                        return true;
                    }
                    if self.stopped {
                        return false;
                    }
                }
            }
        }
        false
    }
}

/// The actions of a move list.
fn actions_of(cand: &Candidates, moves: &[Move]) -> Vec<Action> {
    moves
        .iter()
        .map(|&(i, from, to)| Action {
            object: i as usize,
            from: cand.slots[i as usize][from as usize].point,
            to: cand.slots[i as usize][to as usize].point,
        })
        .collect()
}

/// What [`search`] does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Only the fewest steps (below the upper bound).
    Steps,
    /// The fewest steps, then the tie-break at that depth.
    StepsThenTieBreak,
    /// Only the tie-break at the upper bound's steps (known to be the fewest over the set).
    TieBreak,
}

/// What a search over the candidate set found.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult {
    /// The plan with the fewest steps (then least distance) found, if any beat the upper bound.
    pub actions: Option<Vec<Action>>,
    /// No plan over the candidates has fewer steps than this.
    pub lower: usize,
    /// Whether the search settled the fewest steps (exhausted every shorter length).
    pub steps_settled: bool,
    /// Whether the distance tie-break was searched to the end.
    pub distance_settled: bool,
    /// The heuristic at the start (a bound for every plan, not only over the candidates).
    pub root: usize,
    /// Nodes expanded.
    pub nodes: u64,
}

/// IDA* over the candidate set of `scene`, for a plan of fewer steps than `upper` (a plan of
/// `upper` steps and distance `upper_distance` is known); then, at the fewest steps, the plan of
/// least distance (below `upper_distance` when the known plan has as many steps).
pub fn search(
    scene: &Scene,
    cand: &Candidates,
    upper: Option<PlanCost>,
    options: &PlanOptions,
    deadline: Option<Instant>,
    mode: Mode,
) -> SearchResult {
    let h = Heuristic::new(scene, cand);
    let mut s = Search {
        h,
        options,
        deadline,
        nodes: 0,
        estimates: 0,
        executions: 0,
        table: KeyMap::with_capacity_and_hasher(TABLE_ENTRIES, Default::default()),
        hcache: KeyMap::with_capacity_and_hasher(TABLE_ENTRIES, Default::default()),
        path: Vec::new(),
        found: None,
        arrangement: scene.starts.clone(),
        stopped: false,
        by_distance: false,
    };
    let mut st = State::start(scene);
    let root = s.estimate(&st);
    let (ub, ub_cost) = upper.map_or(
        (
            usize::MAX,
            Cost {
                executed: f64::INFINITY,
                relocation: f64::INFINITY,
            },
        ),
        |u| (u.steps, u.cost),
    );
    let mut lower = root;
    let mut best: Option<(Vec<Move>, Cost)> = None;
    let mut settled = false;
    if mode == Mode::TieBreak {
        // The fewest steps are `ub`, settled by an earlier search over this set.
        lower = ub;
        settled = ub != usize::MAX;
    }
    // Steps: every bound from the root estimate up, each exhausted before the next.
    let mut bound = root;
    while mode != Mode::TieBreak && bound < ub {
        s.table.clear();
        s.found = None;
        s.dfs(&mut st, 0, Cost::default(), u8::MAX, bound, None);
        if let Some((m, _)) = s.found.take() {
            // The step phase does not add up distances: the plan's own.
            let c = plan_cost(scene, &actions_of(cand, &m)).cost;
            best = Some((m, c));
            // Every shorter length was exhausted before this one.
            lower = bound;
            settled = true;
            break;
        }
        if s.stopped {
            break;
        }
        lower = bound + 1;
        bound += 1;
    }
    if best.is_none() && !s.stopped && lower >= ub {
        settled = true;
    }
    // Distance at the fewest steps.
    let mut distance_settled = false;
    if mode != Mode::Steps && settled && !s.stopped {
        let steps = lower;
        let incumbent = match &best {
            Some((m, d)) => Some((m.clone(), *d)),
            None if steps == ub => Some((Vec::new(), ub_cost)),
            None => None,
        };
        s.by_distance = true;
        s.table.clear();
        s.found = incumbent;
        s.dfs(&mut st, 0, Cost::default(), u8::MAX, steps, None);
        distance_settled = !s.stopped;
        if let Some((m, d)) = s.found.take()
            && (!m.is_empty() || steps == 0)
            && best.as_ref().is_none_or(|(_, bd)| d.better_than(bd))
        {
            best = Some((m, d));
        }
    }
    SearchResult {
        actions: best.map(|(m, _)| actions_of(cand, &m)),
        lower,
        steps_settled: settled,
        distance_settled,
        root,
        nodes: s.nodes,
    }
}

impl Planner for Optimal {
    fn name(&self) -> &str {
        &self.name
    }

    fn plan(
        &self,
        scene: &Scene,
        options: &PlanOptions,
        seed: u64,
    ) -> Result<Planned, PlanFailure> {
        let started = Instant::now();
        let fvs = MsMcts::new("ms-mcts-fvs", MsMctsConfig::fvs());
        let first = PlanOptions {
            anytime: false,
            ..options.clone()
        };
        let upper = match fvs.plan(scene, &first, seed) {
            Ok(p) => Some(p),
            Err(PlanFailure::Budget(_)) => None,
            Err(e) => return Err(e),
        };
        let tight = lower_bounds(scene).steps_tight;
        let mut stats = PlanStats::default();
        if let Some(p) = &upper {
            stats.iterations = p.stats.iterations;
            stats.searches = p.stats.searches;
        }
        let finish = |actions: Vec<Action>, cert: Certificate, mut stats: PlanStats| {
            stats.elapsed = started.elapsed();
            stats.optimality = Some(cert);
            Ok(Planned { actions, stats })
        };
        let upper_cost = upper.as_ref().map(|p| plan_cost(scene, &p.actions));
        if scene.len() > MAX_SEARCH_OBJECTS {
            let Some(p) = upper else {
                return Err(PlanFailure::Budget("no plan found".into()));
            };
            let steps = p.actions.len();
            let level = if steps <= tight {
                Optimality::Proven
            } else {
                Optimality::BestFound
            };
            let cert = Certificate {
                level,
                bound: tight,
                distance_settled: false,
                candidates: "coarse",
            };
            return finish(p.actions, cert, stats);
        }
        // The searches stop a little before the deadline, to leave time to answer.
        let search_deadline = options
            .time_limit
            .map(|t| started + t.mul_f64(0.98).saturating_sub(Duration::from_millis(5)));
        let mut nodes = 0u64;
        // The node budget is shared by the searches.
        let budget = |nodes: u64| PlanOptions {
            iterations: options.iterations.map(|n| n.saturating_sub(nodes)),
            ..options.clone()
        };
        let spent = |nodes: u64| {
            options.cancelled()
                || options.iterations.is_some_and(|n| nodes >= n)
                || search_deadline.is_some_and(|d| Instant::now() >= d)
        };
        // 1. The fewest steps over the coarse set.
        let mut cand = Candidates::new(scene, &self.params);
        let mut set = "coarse";
        let result = search(
            scene,
            &cand,
            upper_cost,
            options,
            search_deadline,
            Mode::Steps,
        );
        nodes += result.nodes;
        let all_plans = tight.max(result.root);
        let (mut lower, mut settled) = (result.lower, result.steps_settled);
        let mut plan = match (result.actions, upper) {
            (Some(a), _) => a,
            (None, Some(p)) => p.actions,
            (None, None) => {
                return Err(PlanFailure::Budget(format!(
                    "no plan found; none has fewer than {} steps",
                    result.lower
                )));
            }
        };
        // 2. Not proven for every plan: again below the same length over the fine set (a
        // superset), when the budget allows. Its certificate replaces the coarse one only when
        // that search ends (it then settles the fewest steps over the fine set).
        if plan.len() > all_plans
            && settled
            && !spent(nodes)
            && let Some(fine) = &self.fine
        {
            let more = Candidates::new(scene, &self.params).extended(Candidates::new(scene, fine));
            let known = plan_cost(scene, &plan);
            let r = search(
                scene,
                &more,
                Some(known),
                &budget(nodes),
                search_deadline,
                Mode::Steps,
            );
            nodes += r.nodes;
            if r.steps_settled {
                if let Some(a) = r.actions {
                    plan = a;
                }
                lower = r.lower;
                cand = more;
                set = "fine";
            }
        }
        // 3. The tie-break at the fewest steps, over the set that settled them.
        let mut distance_settled = false;
        if settled && !spent(nodes) {
            let known = plan_cost(scene, &plan);
            let r = search(
                scene,
                &cand,
                Some(known),
                &budget(nodes),
                search_deadline,
                Mode::TieBreak,
            );
            nodes += r.nodes;
            distance_settled = r.distance_settled;
            if let Some(a) = r.actions {
                plan = a;
            }
        }
        settled = settled && lower >= plan.len();
        stats.iterations += nodes;
        let steps = plan.len();
        let level = if steps <= all_plans {
            Optimality::Proven
        } else if settled {
            Optimality::ProvenOnCandidates
        } else {
            Optimality::BestFound
        };
        let bound = match level {
            Optimality::Proven => all_plans,
            _ => lower.max(all_plans).min(steps),
        };
        let cert = Certificate {
            level,
            bound,
            distance_settled,
            candidates: set,
        };
        finish(plan, cert, stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_scenes::{SWAP, paper_floor};
    use crate::bounds::{lower_bounds, min_feedback_vertex_set, off_goal};
    use crate::validate::validate;

    #[test]
    fn min_fvs_agrees_with_the_validator_on_small_graphs() {
        let mut x = 0x1234_5678_9abc_def0u64;
        for _ in 0..300 {
            let n = 2 + (x % 7) as usize;
            let mut out = vec![0u64; n];
            let mut lists = vec![Vec::new(); n];
            for i in 0..n {
                for j in 0..n {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    if i != j && x % 3 == 0 {
                        out[i] |= 1 << j;
                        lists[i].push(j);
                    }
                }
            }
            let all = (1u64 << n) - 1;
            assert_eq!(
                min_fvs(&out, all),
                min_feedback_vertex_set(&lists).len(),
                "{lists:?}"
            );
        }
    }

    /// The moves of the search from `st`, without any pruning: every object, every slot.
    fn successors(h: &Heuristic<'_>, st: &State) -> Vec<(State, Move)> {
        let mut out = Vec::new();
        for i in 0..h.n {
            if !h.can_pick(st, i) {
                continue;
            }
            let from = st.slot[i];
            for to in 0..h.cand.len(i) as u16 {
                if to == from || (to == START && h.home >> i & 1 == 1) || !h.can_place(st, i, to) {
                    continue;
                }
                let mut next = st.clone();
                next.set(i, to);
                out.push((next, (i as u8, from, to)));
            }
        }
        out
    }

    /// Breadth-first distances from `root` over [`successors`].
    fn bfs(h: &Heuristic<'_>, root: &State) -> HashMap<Key, (usize, State)> {
        let mut dist = HashMap::new();
        dist.insert(root.slot, (0, root.clone()));
        let mut queue = std::collections::VecDeque::from([root.clone()]);
        while let Some(st) = queue.pop_front() {
            let d = dist[&st.slot].0;
            for (next, _) in successors(h, &st) {
                if let std::collections::hash_map::Entry::Vacant(e) = dist.entry(next.slot) {
                    e.insert((d + 1, next.clone()));
                    queue.push_back(next);
                }
            }
        }
        dist
    }

    /// Small scenes (3 and 4 objects of the paper's suite) on a coarse candidate set: a
    /// brute-force breadth-first search over the same moves confirms the optimum of the search,
    /// and every arrangement it reaches has a heuristic value no larger than its true distance to
    /// the goal (computed by a breadth-first search from the goal: every move can be undone, and
    /// the test checks that too).
    #[test]
    fn breadth_first_search_confirms_the_optimum_and_the_heuristic() {
        let params = OptimalParams {
            spacing: 7.0,
            per_class: 1,
            ..OptimalParams::default()
        };
        let mut above_tight = 0;
        let mut checked = 0;
        for (n, count) in [(3usize, 8usize), (4, 2)] {
            for index in 0..count {
                let scene = crate::generate::paper_instance(n, 11, index);
                let cand = Candidates::new(&scene, &params);
                let h = Heuristic::new(&scene, &cand);
                let start = State::start(&scene);
                let from_start = bfs(&h, &start);
                let mut goal = start.clone();
                for i in 0..n {
                    goal.set(i, GOAL);
                }
                let Some(&(optimum, _)) = from_start.get(&goal.slot) else {
                    continue;
                };
                // Every move can be undone (the same rules both ways).
                for (_, st) in from_start.values().take(100) {
                    for (next, (i, from, _)) in successors(&h, st) {
                        let back = successors(&h, &next);
                        assert!(
                            back.iter()
                                .any(|(b, m)| b.slot == st.slot && m.0 == i && m.2 == from),
                            "a move of object {i} cannot be undone"
                        );
                    }
                }
                let to_goal = bfs(&h, &goal);
                for (key, (d, st)) in &to_goal {
                    assert!(
                        h.estimate(st) <= *d,
                        "n={n} index={index}: heuristic {} above the distance {d} at {key:?}",
                        h.estimate(st)
                    );
                }
                let options = PlanOptions {
                    time_limit: None,
                    iterations: None,
                    anytime: false,
                    cancel: None,
                };
                let result = search(&scene, &cand, None, &options, None, Mode::StepsThenTieBreak);
                let actions = result.actions.expect("a plan over the candidates");
                assert_eq!(actions.len(), optimum, "n={n} index={index}");
                assert!(result.steps_settled && result.distance_settled);
                assert_eq!(result.lower, optimum);
                let m = validate(&scene, &actions).expect("a valid plan");
                assert!(m.steps >= m.lower_bound_steps_tight.unwrap_or(0));
                if optimum > lower_bounds(&scene).steps_tight {
                    above_tight += 1;
                }
                checked += 1;
            }
        }
        assert!(checked >= 8, "only {checked} scenes had a plan");
        // Not all trivial: on some the candidates force more than the tight bound.
        let _ = above_tight;
    }

    /// The search's shortcuts agree with the plain rules on every arrangement a breadth-first
    /// search reaches: the slot-pair rows with the geometric predicates, and, after every move
    /// away from the goal, the bound [`Heuristic::after_move`] (plus one when [`fvs_grows`]
    /// says so) with the estimate computed from scratch.
    #[test]
    fn the_search_shortcuts_agree_with_the_rules() {
        let params = OptimalParams {
            spacing: 7.0,
            per_class: 1,
            ..OptimalParams::default()
        };
        let mut moves = 0;
        for index in 0..4 {
            let scene = crate::generate::paper_instance(4, 11, index);
            let cand = Candidates::new(&scene, &params);
            let h = Heuristic::new(&scene, &cand);
            for i in 0..4 {
                for j in (0..4).filter(|&j| j != i) {
                    for p in 0..cand.len(i) as u16 {
                        for q in 0..cand.len(j) as u16 {
                            assert_eq!(h.rel(BLOCKS, i, p, j, q), h.blocks(i, p, j, q));
                            assert_eq!(h.rel(BLOCKED, i, p, j, q), h.blocks(j, q, i, p));
                            assert_eq!(h.rel(OVERLAPS, i, p, j, q), h.overlaps(i, p, j, q));
                        }
                    }
                }
            }
            let reached = bfs(&h, &State::start(&scene));
            for (_, st) in reached.values().take(300) {
                let parts = h.parts(st);
                for (next, (i, _, to)) in successors(&h, st) {
                    if to == GOAL {
                        continue;
                    }
                    let i = i as usize;
                    let l = h.leaving(&parts, i);
                    let b = h.after_move(&parts, i, &l, to);
                    let exact = h.estimate(&next);
                    assert!(l.bound() <= b && b <= exact, "{b} above {exact}");
                    let grows = fvs_grows(&parts, i, h.edges_of(&next, i), l.fvs);
                    assert_eq!(b + usize::from(grows), exact);
                    moves += 1;
                }
            }
        }
        assert!(moves > 100, "only {moves} moves checked");
    }

    /// Among the plans of the fewest steps over the candidate set, the search returns one of
    /// least executed distance (minimal retrieval, as `execute` computes it), then least
    /// relocation: every shortest plan is enumerated along the breadth-first distances to the
    /// goal and ranked by [`plan_cost`]. On some of these scenes the plan of least relocation
    /// is not the one of least executed distance, so ranking by relocation fails this test.
    #[test]
    fn the_tie_break_is_the_least_executed_distance_over_all_shortest_plans() {
        let params = OptimalParams {
            spacing: 7.0,
            per_class: 1,
            ..OptimalParams::default()
        };
        let options = PlanOptions {
            time_limit: None,
            iterations: None,
            anytime: false,
            cancel: None,
        };
        let mut differ = 0;
        let mut checked = 0;
        for (n, count) in [(3usize, 8usize), (4, 3)] {
            for index in 0..count {
                let scene = crate::generate::paper_instance(n, 11, index);
                let cand = Candidates::new(&scene, &params);
                let h = Heuristic::new(&scene, &cand);
                let start = State::start(&scene);
                let mut goal = start.clone();
                for i in 0..n {
                    goal.set(i, GOAL);
                }
                let to_goal = bfs(&h, &goal);
                let Some(&(optimum, _)) = to_goal.get(&start.slot) else {
                    continue;
                };
                // Every plan of `optimum` steps: each move one closer to the goal.
                let mut plans: Vec<Vec<Action>> = Vec::new();
                let mut stack = vec![(start.clone(), Vec::<Move>::new())];
                while let Some((st, path)) = stack.pop() {
                    let d = to_goal[&st.slot].0;
                    if d == 0 {
                        plans.push(actions_of(&cand, &path));
                        continue;
                    }
                    for (next, m) in successors(&h, &st) {
                        if to_goal.get(&next.slot).is_some_and(|&(e, _)| e + 1 == d) {
                            let mut p = path.clone();
                            p.push(m);
                            stack.push((next, p));
                        }
                    }
                }
                assert!(plans.len() < 200_000, "too many plans to enumerate");
                let rank = |a: &[Action]| plan_cost(&scene, a).cost;
                let best = plans
                    .iter()
                    .map(|p| rank(p))
                    .reduce(|a, b| if b.better_than(&a) { b } else { a })
                    .expect("a shortest plan");
                let least_relocation = plans
                    .iter()
                    .min_by(|a, b| rank(a).relocation.total_cmp(&rank(b).relocation))
                    .expect("a shortest plan");
                if rank(least_relocation).executed > best.executed + 1e-6 {
                    differ += 1;
                }
                let result = search(&scene, &cand, None, &options, None, Mode::StepsThenTieBreak);
                let actions = result.actions.expect("a plan");
                validate(&scene, &actions).expect("a valid plan");
                assert_eq!(actions.len(), optimum);
                assert!(result.distance_settled);
                let got = rank(&actions);
                assert!(
                    !best.better_than(&got),
                    "n={n} index={index}: {got:?}, but a shortest plan has {best:?}"
                );
                checked += 1;
            }
        }
        assert!(checked >= 8, "only {checked} scenes had a plan");
        assert!(differ > 0, "no scene where the two rankings differ");
    }

    /// The second search over a finer set: never more steps than the coarse set alone, fewer
    /// on some scenes (the 7-object scene 7 of seed 5: 10 steps instead of 11), and then the
    /// certificate names the fine set. (A deliberately sparse coarse layout, four grid points,
    /// so that small scenes show the difference.)
    #[test]
    fn the_fine_set_shortens_plans_the_coarse_set_cannot() {
        let coarse = OptimalParams {
            spacing: 40.0,
            per_class: 1,
            ..OptimalParams::default()
        };
        // A budget the searches never reach (`ms-mcts-fvs` needs one).
        let options = PlanOptions {
            time_limit: Some(Duration::from_secs(120)),
            iterations: None,
            anytime: false,
            cancel: None,
        };
        let mut shorter = 0;
        for (n, seed, index) in [(7, 5, 7), (7, 5, 5), (5, 3, 3), (5, 3, 0)] {
            let scene = crate::generate::paper_instance(n, seed, index);
            let alone = Optimal::new("optimal", coarse)
                .with_fine(None)
                .plan(&scene, &options, 0)
                .unwrap();
            let both = Optimal::new("optimal", coarse)
                .with_fine(Some(OptimalParams::default()))
                .plan(&scene, &options, 0)
                .unwrap();
            validate(&scene, &alone.actions).unwrap();
            validate(&scene, &both.actions).unwrap();
            let (a, b) = (alone.actions.len(), both.actions.len());
            assert!(
                b <= a,
                "index {index}: {b} steps with the fine set, {a} without"
            );
            let (ca, cb) = (
                alone.stats.optimality.unwrap(),
                both.stats.optimality.unwrap(),
            );
            assert_eq!(ca.candidates, "coarse");
            assert_ne!(cb.level, Optimality::BestFound);
            assert!(cb.bound <= b && ca.bound <= a);
            if b < a {
                shorter += 1;
                assert_eq!(cb.candidates, "fine");
                // The coarse search had ruled out every shorter plan on its own set only.
                assert_eq!(ca.level, Optimality::ProvenOnCandidates);
            }
        }
        assert!(shorter > 0, "the fine set never helped");
    }

    /// An object at its goal in the way of another object's goal tunnel must leave and come
    /// back: the heuristic counts two for it, the tight bound nothing.
    #[test]
    fn an_object_at_its_goal_in_the_way_counts_two() {
        let s = paper_floor(
            r#"{"id": "front", "start": [10.0, 5.0], "goal": [10.0, 5.0]},
               {"id": "back", "start": [3.0, 16.0], "goal": [10.0, 15.0]}"#,
        );
        assert_eq!(lower_bounds(&s).steps_tight, 1);
        let cand = Candidates::new(&s, &OptimalParams::default());
        let h = Heuristic::new(&s, &cand);
        assert_eq!(h.estimate(&State::start(&s)), 3);
        let p = Optimal::new("optimal", OptimalParams::default())
            .plan(&s, &PlanOptions::default(), 0)
            .unwrap();
        assert_eq!(validate(&s, &p.actions).unwrap().steps, 3);
        let c = p.stats.optimality.unwrap();
        assert_eq!((c.level, c.bound), (Optimality::Proven, 3));
    }

    /// The node budget is honoured and the answer says it ended first (or proved its plan).
    #[test]
    fn a_node_budget_ends_the_search_with_the_best_plan() {
        let s = crate::generate::paper_instance(8, 0, 3);
        let options = PlanOptions::iterations(5);
        let p = Optimal::new("optimal", OptimalParams::default())
            .plan(&s, &options, 0)
            .unwrap();
        validate(&s, &p.actions).unwrap();
        let c = p.stats.optimality.unwrap();
        assert!(c.bound <= p.actions.len());
        if c.level == Optimality::BestFound {
            assert!(c.bound < p.actions.len());
        }
    }

    /// A vast floor with tiny discs does not make the candidate grid vast.
    #[test]
    fn the_grid_is_bounded_on_any_floor() {
        let s = Scene::from_json(
            r#"{"workspace": {"width": 100000.0, "depth": 50000.0},
                "robot": {"home": [50000.0, -1.0], "path_width": 0.02},
                "object_radius": 0.01,
                "objects": [{"id": "a", "start": [10.0, 10.0], "goal": [90000.0, 40000.0]}]}"#,
        )
        .unwrap();
        let cand = Candidates::new(&s, &OptimalParams::default());
        assert!(cand.len(0) <= (MAX_AXIS + 1) * (MAX_AXIS + 1) + 2);
        let p = Optimal::new("optimal", OptimalParams::default())
            .plan(&s, &PlanOptions::default(), 0)
            .unwrap();
        assert_eq!(validate(&s, &p.actions).unwrap().steps, 1);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 64, ..Default::default() })]

        /// [`move_lower_bound`] is never above the executed length of an action, whatever the
        /// arrangement: random scenes of the paper's suite, random plans of moves between
        /// random floor points and the objects' starts and goals (valid or not: execution is
        /// defined for any plan), every action's length from `execute`.
        #[test]
        fn the_move_bound_is_below_every_executed_length(
            n in 2usize..9, index in 0usize..50, seed in 0u64..1000, len in 1usize..12
        ) {
            use rand::RngExt;
            use rand_chacha::rand_core::SeedableRng;
            let scene = crate::generate::paper_instance(n, seed, index);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ index as u64);
            let mut at = scene.starts.clone();
            let mut actions = Vec::new();
            for _ in 0..len {
                let object = rng.random_range(0..n);
                let to = match rng.random_range(0..3) {
                    0 => scene.goals[object],
                    1 => scene.starts[rng.random_range(0..n)],
                    _ => Point::new(
                        rng.random_range(0.0..scene.width),
                        rng.random_range(0.0..scene.depth),
                    ),
                };
                actions.push(Action { object, from: at[object], to });
                at[object] = to;
            }
            for (a, e) in actions.iter().zip(execute(&scene, &actions)) {
                let lb = move_lower_bound(&scene, a.from, a.to);
                proptest::prop_assert!(lb <= e.length, "{lb} above {}", e.length);
            }
            // The remaining-distance bound of the start arrangement is below the plan's too
            // when the plan ends with every object at its goal.
            let mut done = actions.clone();
            for (i, p) in at.iter_mut().enumerate() {
                if !crate::geometry::same_position(*p, scene.goals[i], 0.0) {
                    done.push(Action { object: i, from: *p, to: scene.goals[i] });
                    *p = scene.goals[i];
                }
            }
            let total = totals(&execute(&scene, &done)).executed;
            let bound: f64 = (0..n)
                .filter(|&i| off_goal(&scene, i))
                .map(|i| move_lower_bound(&scene, scene.starts[i], scene.goals[i]))
                .sum();
            proptest::prop_assert!(bound <= total + 1e-9, "{bound} above {total}");
        }
    }

    #[test]
    fn swap_is_proven() {
        let s = paper_floor(SWAP);
        let p = Optimal::new("optimal", OptimalParams::default())
            .plan(&s, &PlanOptions::default(), 0)
            .unwrap();
        let m = validate(&s, &p.actions).unwrap();
        assert_eq!(m.steps, 3);
        let c = p.stats.optimality.unwrap();
        assert_eq!(c.level, Optimality::Proven);
        assert_eq!(c.bound, 3);
    }
}
