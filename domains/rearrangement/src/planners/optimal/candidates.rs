//! The candidate set of buffer positions the search moves objects to, and its layout
//! ([`OptimalParams`]): a grid over the floor, grouped into classes of equivalent points, with
//! the other objects' starts and goals and, in the fine layout, a shifted grid and contact points.

use std::collections::HashMap;

use crate::geometry::{BUFFER_MARGIN, BUFFER_TOL, Point, TOL, Tunnel, discs_overlap};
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

/// One position an object may stand at, with its tunnel and its relations to every other
/// object's start and goal (bit `j` of each mask: object `j`).
#[derive(Debug, Clone)]
pub(super) struct Slot {
    pub(super) point: Point,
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
#[derive(Debug, Clone)]
pub struct Candidates {
    pub(super) slots: Vec<Vec<Slot>>,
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
    pub(super) fn len(&self, i: usize) -> usize {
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
