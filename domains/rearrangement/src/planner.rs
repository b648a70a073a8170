//! The one [`Planner`] interface every planner (MS-MCTS, its ablations and variants, baselines)
//! implements, and the registry of planners by name.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use crate::plan::Action;
/// A certifying planner's statement is part of a plan ([`crate::plan`]); these paths stay.
pub use crate::plan::{Certificate, Optimality};
use crate::scene::Scene;

/// What a planner may spend, and whether it should keep improving after its first plan.
#[derive(Debug, Clone)]
pub struct PlanOptions {
    /// Wall-clock limit for the whole call (topology, search, post-optimisation).
    pub time_limit: Option<Duration>,
    /// Total search iterations over all stages: a machine-independent budget. With the same seed
    /// and an iteration budget (and no time limit reached) the plan is identical on every machine.
    pub iterations: Option<u64>,
    /// Keep searching after the first plan until the budget ends and return the best plan.
    pub anytime: bool,
    /// A stop request from outside (another thread, a signal handler, the Python binding's
    /// Ctrl-C): once it reads `true`, the planner returns within about 10 ms, with the best plan
    /// found so far (anytime) or a [`PlanFailure::Budget`]. Every planner loop reads it, the
    /// engine's search before every iteration. With neither `time_limit` nor `iterations` a
    /// planner runs until it has a plan or this flag is set; with none of the three it refuses
    /// the call with [`PlanFailure::Unbounded`].
    pub cancel: Option<Arc<AtomicBool>>,
}

impl PlanOptions {
    /// A budget of `n` search iterations only (no time limit, the first plan, no stop flag): a
    /// machine-independent budget, so with a fixed seed the plan is the same on every machine.
    pub fn iterations(n: u64) -> Self {
        PlanOptions {
            time_limit: None,
            iterations: Some(n),
            anytime: false,
            cancel: None,
        }
    }

    /// Whether a stop was requested through [`PlanOptions::cancel`].
    pub fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }
}

impl Default for PlanOptions {
    /// 60 s, no iteration cap, first plan (docs/MODEL.md, *The planners*).
    fn default() -> Self {
        PlanOptions {
            time_limit: Some(Duration::from_secs(60)),
            iterations: None,
            anytime: false,
            cancel: None,
        }
    }
}

/// Statistics of one planning call.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanStats {
    /// Search iterations over all stages and retries.
    pub iterations: u64,
    /// Single-stage searches run (retries included).
    pub searches: u64,
    /// Iterations on the critical path: equal to `iterations` for a search on one thread; with
    /// several search threads (the MS-MCTS family's `threads`), the sum over the stage searches
    /// of the most iterations one tree ran. `iterations / critical_iterations` is the speed-up
    /// the threads would give on idle cores if iterations cost the same everywhere (a measure
    /// that, unlike time, does not depend on the machine or its load). The MS-MCTS family and
    /// the baselines set it; `optimal` leaves it 0.
    pub critical_iterations: u64,
    /// Wall-clock time of the call.
    pub elapsed: Duration,
    /// What the planner proved about its plan's steps (only certifying planners, such as
    /// `optimal`, say anything).
    pub optimality: Option<Certificate>,
}

/// A plan found by a planner.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// The actions, in order.
    pub actions: Vec<Action>,
    /// How it was found.
    pub stats: PlanStats,
}

/// Why a planner returned no plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanFailure {
    /// The budget ran out first.
    #[error("no plan found within the budget ({0})")]
    Budget(String),
    /// No plan exists (e.g. a cyclic goal dependency graph).
    #[error("no plan exists: {0}")]
    Unsolvable(String),
    /// The planner cannot handle this scene.
    #[error("unsupported scene: {0}")]
    Unsupported(String),
    /// The stage order placed `blocked_by` before `object`, and `blocked_by` at its goal stands
    /// in the placing tunnel of `object`'s goal: with placed objects static, no stage search can
    /// finish (only stage orders that break the goal dependency graph get here, e.g.
    /// `ms-mcts-random-permutation`). Both are object ids.
    #[error(
        "stuck: the goal of {object:?} is behind {blocked_by:?}, which is already placed (the \
         stage order breaks the goal dependency graph)"
    )]
    Stuck {
        /// The object whose stage cannot finish.
        object: String,
        /// The placed object in its goal's placing tunnel.
        blocked_by: String,
    },
    /// The options set no time limit, no iteration budget and no cancel flag: a stage that no
    /// search can finish would be retried for ever, so the call is refused. Give at least one
    /// of [`PlanOptions::time_limit`], [`PlanOptions::iterations`], [`PlanOptions::cancel`].
    #[error(
        "unbounded options: set a time limit, an iteration budget or a cancel flag (without any, \
         a stage no search can finish would be retried for ever)"
    )]
    Unbounded,
}

/// What every planner checks before it plans: options that bound the call
/// ([`PlanFailure::Unbounded`] otherwise) and a scene its static obstacles leave solvable
/// ([`PlanFailure::Unsolvable`] naming the object and what blocks it, docs/MODEL.md, *Static
/// obstacles*).
pub fn preflight(scene: &Scene, options: &PlanOptions) -> Result<(), PlanFailure> {
    if options.time_limit.is_none() && options.iterations.is_none() && options.cancel.is_none() {
        return Err(PlanFailure::Unbounded);
    }
    match scene.obstacle_infeasibility() {
        Some(reason) => Err(PlanFailure::Unsolvable(reason)),
        None => Ok(()),
    }
}

/// A rearrangement planner: scene, budget and seed in, plan or a reason out. Implementations
/// must be deterministic for a fixed seed and iteration budget, and must honour the time limit.
pub trait Planner: Send + Sync {
    /// The planner's name as the command line and the benchmark know it.
    fn name(&self) -> &str;
    /// Plans `scene` from its start to its goal arrangement.
    fn plan(&self, scene: &Scene, options: &PlanOptions, seed: u64)
    -> Result<Planned, PlanFailure>;
    /// Why the planner refuses `scene` outright, whatever the budget (a baseline given a scene
    /// with boxes, docs/MODEL.md, *Movable boxes*): `plan` then fails with
    /// [`PlanFailure::Unsupported`] and this reason, and the command line exits with status 2
    /// (bad input for this planner) instead of 1. `None` (the default): it plans the scene.
    fn refuses(&self, scene: &Scene) -> Option<String> {
        let _ = scene;
        None
    }
}
