//! What the two baselines share (docs/MODEL.md, *The planners*): the monotone move rule as
//! bitmasks of objects, the budget clock, and the lattice-plus-Gauss draw of positions.
//!
//! **Move rule.** In arrangement `Z`, object `o` may go from `Z_o` to `q` when no other object,
//! where it stands in `Z`, blocks `T(Z_o)` or `T(q)` (docs/MODEL.md, *Actions and plans*). A disc
//! overlapping `q` lies inside `T(q)` (the tunnel is at least as wide as the disc and runs `r`
//! past its target), so the rule also keeps placements free of overlaps. In both monotone solvers
//! every object moves at most once, straight from `X_o` to `Y_o`, so the arrangement is fixed by
//! the set of objects already moved, and the rule reduces to two bitmasks per object
//! ([`Conflicts`]).
//!
//! **Tolerances** (docs/MODEL.md, *Tunnels and tolerances*): a position is *fixed* when it is
//! exactly the object's start or goal; any other position was drawn by the planner (a sample or a
//! buffer). A blocking test between two fixed positions uses the judge's [`TOL`]; one that
//! involves a drawn position, as the tunnel's target or as the blocker, uses [`BUFFER_TOL`].

use std::time::{Duration, Instant};

use rand::{Rng, RngExt};
use smallvec::SmallVec;

use crate::geometry::{BUFFER_TOL, Point, TOL, Tunnel};
use crate::planner::{PlanFailure, PlanOptions, preflight};
use crate::planners::ms_mcts::buffers::standard_normal;
use crate::scene::Scene;

/// The most objects a baseline handles: objects are bits of a `u64`.
pub const MAX_OBJECTS: usize = 64;

/// What both baselines check before they plan: no boxes ([`refuse_boxes`]), at most
/// [`MAX_OBJECTS`] objects (bits of a mask), then the shared [`preflight`] (bounded options, no
/// obstacle-made infeasibility).
pub fn admit(scene: &Scene, options: &PlanOptions, planner: &str) -> Result<(), PlanFailure> {
    if let Some(reason) = refuse_boxes(scene, planner) {
        return Err(PlanFailure::Unsupported(reason));
    }
    if scene.len() > MAX_OBJECTS {
        return Err(PlanFailure::Unsupported(format!(
            "{} objects; {planner} handles at most {MAX_OBJECTS}",
            scene.len()
        )));
    }
    preflight(scene, options)
}

/// Why a planner that moves discs only (the baselines, as the paper's authors re-implemented
/// them) refuses `scene`: it has a box (docs/MODEL.md, *Movable boxes*). `None` for a scene of
/// discs. The message names the planner, the first box and what plans boxes instead.
pub fn refuse_boxes(scene: &Scene, planner: &str) -> Option<String> {
    let first = (0..scene.len()).find(|&i| scene.is_box(i))?;
    let boxes = (0..scene.len()).filter(|&i| scene.is_box(i)).count();
    Some(format!(
        "{planner} plans discs only and the scene has {boxes} box{} (object {:?} is a box); plan \
         it with a planner of the MS-MCTS family (ms-mcts, ms-mcts-fvs, ...) or optimal",
        if boxes == 1 { "" } else { "es" },
        scene.ids[first]
    ))
}

/// Bitmask of objects.
pub type Mask = u64;

/// The mask of objects `0..n`.
#[inline]
pub fn full_mask(n: usize) -> Mask {
    if n >= 64 { u64::MAX } else { (1u64 << n) - 1 }
}

/// Whether `p` is exactly the start or the goal of object `i` (a position the instance fixes).
#[inline]
pub fn fixed(scene: &Scene, i: usize, p: Point) -> bool {
    p == scene.starts[i] || p == scene.goals[i]
}

/// The tolerance of a blocking test between a tunnel target and a blocker: the judge's when both
/// are fixed, the planner margin otherwise.
#[inline]
fn tol(target_fixed: bool, blocker_fixed: bool) -> f64 {
    if target_fixed && blocker_fixed {
        TOL
    } else {
        BUFFER_TOL
    }
}

/// The conflicts of a monotone move set: every object `o` goes (at most once) from `X_o` to
/// `Y_o`. `from[o]` holds the objects `j != o` that block `T(X_o)` or `T(Y_o)` while standing at
/// `X_j`; `to[o]` those that block them while standing at `Y_j`. In the arrangement where the
/// objects of `moved` stand at `Y` and the others at `X`, `o` may move exactly when
/// [`Conflicts::can_move`] says so. For CIRS (`X` = start of the round, `Y` = goal) these are its
/// sets `B_o` and `C_o`.
#[derive(Debug, Clone, Default)]
pub struct Conflicts {
    /// Blockers at `X`, per object.
    pub from: SmallVec<[Mask; 8]>,
    /// Blockers at `Y`, per object.
    pub to: SmallVec<[Mask; 8]>,
    /// Objects whose tunnels cross a wall (only when the scene checks walls) or are blocked by a
    /// static obstacle (docs/MODEL.md, *Static obstacles*): they never move.
    pub stuck: Mask,
    /// Objects with `X_o == Y_o` (exactly).
    pub same: Mask,
    /// The mask of every object.
    pub all: Mask,
}

impl Conflicts {
    /// The conflicts of moving every object from `x` to `y`.
    pub fn new(scene: &Scene, x: &[Point], y: &[Point]) -> Conflicts {
        let n = scene.len();
        let mut c = Conflicts {
            from: SmallVec::from_elem(0, n),
            to: SmallVec::from_elem(0, n),
            stuck: 0,
            same: 0,
            all: full_mask(n),
        };
        let fx: SmallVec<[bool; 8]> = (0..n).map(|i| fixed(scene, i, x[i])).collect();
        let fy: SmallVec<[bool; 8]> = (0..n).map(|i| fixed(scene, i, y[i])).collect();
        for o in 0..n {
            if x[o] == y[o] {
                c.same |= 1 << o;
            }
            let tx = scene.tunnel(x[o], o);
            let ty = scene.tunnel(y[o], o);
            if !scene.tunnel_clear_of_walls(&tx, tol(fx[o], fx[o]))
                || !scene.tunnel_clear_of_walls(&ty, tol(fy[o], fy[o]))
                || !scene.tunnel_clear_of_obstacles(&tx, tol(fx[o], true))
                || !scene.tunnel_clear_of_obstacles(&ty, tol(fy[o], true))
            {
                c.stuck |= 1 << o;
            }
            let blocks = |t: &Tunnel, tf: bool, j: usize, q: Point, qf: bool| {
                scene.blocks(t, j, q, tol(tf, qf))
            };
            let (mut bf, mut bt) = (0, 0);
            for j in 0..n {
                if j == o {
                    continue;
                }
                if blocks(&tx, fx[o], j, x[j], fx[j]) || blocks(&ty, fy[o], j, x[j], fx[j]) {
                    bf |= 1 << j;
                }
                if blocks(&tx, fx[o], j, y[j], fy[j]) || blocks(&ty, fy[o], j, y[j], fy[j]) {
                    bt |= 1 << j;
                }
            }
            c.from[o] = bf;
            c.to[o] = bt;
        }
        c
    }

    /// Whether `o` (not yet moved) may go from `X_o` to `Y_o` when the objects of `moved` stand
    /// at `Y` and the rest at `X`.
    #[inline]
    pub fn can_move(&self, o: usize, moved: Mask) -> bool {
        self.stuck >> o & 1 == 0 && (self.from[o] & !moved) | (self.to[o] & moved) == 0
    }
}

/// Why a baseline stopped before it found a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// The wall-clock limit passed.
    Time,
    /// [`PlanOptions::cancel`] was set.
    Cancelled,
    /// The node cap was reached.
    Nodes,
}

/// The wall-clock and cancel checks of a planning call, read every [`Clock::EVERY`] ticks so
/// that inner loops can tick once per node at no cost.
pub struct Clock<'a> {
    options: &'a PlanOptions,
    started: Instant,
    deadline: Option<Instant>,
    ticks: u32,
}

impl<'a> Clock<'a> {
    /// Ticks between two reads of the clock (a tick is a search node or a draw: well under a
    /// microsecond, so the planner looks at the clock far more often than every 10 ms).
    pub const EVERY: u32 = 256;

    /// A clock started now.
    pub fn new(options: &'a PlanOptions) -> Clock<'a> {
        let started = Instant::now();
        Clock {
            options,
            started,
            deadline: options.time_limit.map(|t| started + t),
            ticks: 0,
        }
    }

    /// Time since the call started.
    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }

    /// Reads the clock and the cancel flag now.
    pub fn check(&mut self) -> Result<(), Stop> {
        self.ticks = 0;
        if self.options.cancelled() {
            return Err(Stop::Cancelled);
        }
        if self.deadline.is_some_and(|d| Instant::now() >= d) {
            return Err(Stop::Time);
        }
        Ok(())
    }

    /// One unit of work; reads the clock every [`Clock::EVERY`] ticks.
    #[inline]
    pub fn tick(&mut self) -> Result<(), Stop> {
        self.ticks += 1;
        if self.ticks >= Self::EVERY {
            self.check()
        } else {
            Ok(())
        }
    }
}

impl Stop {
    /// The failure this stop means; `cap` is the node cap, `work` what was done so far.
    pub fn failure(self, cap: usize, work: &str) -> PlanFailure {
        PlanFailure::Budget(match self {
            Stop::Time => format!("time limit reached after {work}"),
            Stop::Cancelled => format!("cancelled after {work}"),
            Stop::Nodes => format!("node limit of {cap} nodes reached after {work}"),
        })
    }
}

/// Whether every object of `scene` can be drawn somewhere on the floor (inside it with the
/// planner margin): otherwise [`draw`] would never return.
pub fn drawable(scene: &Scene) -> bool {
    let fits = |r: f64, len: f64| r - BUFFER_TOL <= len - r + BUFFER_TOL;
    (0..scene.len()).all(|i| fits(scene.radii[i], scene.width) && fits(scene.radii[i], scene.depth))
}

/// One coordinate of a drawn position: `r + k + round(N(0, 1), 2)`, `k` uniform in
/// `0..floor(len)` (lattice spacing 1 and sigma 1, absolute numbers on every floor).
#[inline]
fn coordinate<R: Rng + ?Sized>(rng: &mut R, r: f64, len: f64) -> f64 {
    let cells = (len.floor() as u64).max(1);
    let k = rng.random_range(0..cells) as f64;
    let g = (standard_normal(rng) * 100.0).round() / 100.0;
    r + k + g
}

/// A drawn position of object `i`: x then y (integer, then normal), both redrawn until the disc
/// lies inside the floor and clear of every static obstacle with the planner margin. The caller checks [`drawable`] first; every
/// redraw ticks the clock.
pub fn draw<R: Rng + ?Sized>(
    scene: &Scene,
    i: usize,
    rng: &mut R,
    clock: &mut Clock,
) -> Result<Point, Stop> {
    let r = scene.radii[i];
    loop {
        clock.tick()?;
        let x = coordinate(rng, r, scene.width);
        let y = coordinate(rng, r, scene.depth);
        let p = Point::new(x, y);
        if scene.inside(i, p, BUFFER_TOL) && scene.disc_clear_of_obstacles(p, r, BUFFER_TOL) {
            return Ok(p);
        }
    }
}
