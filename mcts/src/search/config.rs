//! Search settings: budgets, the final choice and the configuration.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::expand::{ExpandTiming, ProgressiveWidening};
#[allow(unused_imports)] // rustdoc links
use crate::{Domain, Search, SearchResult, StopMode, StopReason, Ucb1Tuned, backup::MeanBackup};

/// Limits of one [`Search::run`]. The run stops when any set limit is reached; unset limits
/// (`None`) do not apply. With no limit at all a run ends only at a goal
/// ([`StopMode::FirstGoal`]) or when the tree is exhausted.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Budget {
    /// Maximum number of iterations (playouts).
    pub iterations: Option<u64>,
    /// Maximum wall-clock time.
    pub time: Option<Duration>,
    /// Maximum number of tree nodes.
    pub nodes: Option<usize>,
    /// A stop request from outside (another thread, a signal handler): the run reads it before
    /// every iteration and stops with [`StopReason::Cancelled`] once it is `true`, so it returns
    /// within one iteration of the request. Not serialised (a flag belongs to one process).
    #[serde(skip)]
    pub cancel: Option<Arc<AtomicBool>>,
}

impl PartialEq for Budget {
    /// Equal limits, and the same cancel flag (the same `Arc`) or none on both sides.
    fn eq(&self, other: &Self) -> bool {
        self.iterations == other.iterations
            && self.time == other.time
            && self.nodes == other.nodes
            && match (&self.cancel, &other.cancel) {
                (None, None) => true,
                (Some(a), Some(b)) => Arc::ptr_eq(a, b),
                _ => false,
            }
    }
}

impl Eq for Budget {}

impl Default for Budget {
    /// 10,000 iterations, no time or node limit.
    fn default() -> Self {
        Budget {
            iterations: Some(10_000),
            time: None,
            nodes: None,
            cancel: None,
        }
    }
}

impl Budget {
    /// A budget of `n` iterations only.
    pub fn iterations(n: u64) -> Self {
        Budget {
            iterations: Some(n),
            time: None,
            nodes: None,
            cancel: None,
        }
    }

    /// Whether a stop was requested through [`Budget::cancel`].
    pub fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }
}

/// How a run's [`SearchResult::best_action`] is chosen among the root's children (the "final
/// move" of a game engine).
///
/// A root child is *proven* when its value is exact: it has been visited, is not a dead end,
/// and is terminal or exhausted (with [`SearchConfig::prune_exhausted`], every branch below it
/// has been enumerated). Its proven return is the best return backed up through it. This
/// reading assumes a deterministic domain with a complete [`Domain::expand`] (see [`Domain`],
/// *Assumptions of the search*).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum FinalChoice {
    /// The first action of the returned solution when there is one, so that `best_action`
    /// always agrees with [`SearchResult::solution`]; without a solution, as
    /// [`FinalChoice::ProvenBest`]. The default.
    #[default]
    Solution,
    /// The most visited child (ties: the earliest), the classic robust child. With pruning a
    /// solved child stops being visited, so this can name a worse child than the solution's.
    MostVisits,
    /// The visited child with the best value under the backup policy (mean return for
    /// [`MeanBackup`], best return for [`MaxBackup`](crate::MaxBackup); ties: the earliest);
    /// the most visited child if none is visited.
    BestValue,
    /// Proven best first: the proven child with the best return (ties: the earliest) if no
    /// return backed up through any other child is better; otherwise the most visited child.
    ProvenBest,
}

/// Search settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchConfig {
    /// When a run stops.
    pub budget: Budget,
    /// Stop at the first goal node or keep the best solution until the budget ends.
    pub stop: StopMode,
    /// Maximum number of moves of one rollout.
    pub max_rollout_depth: usize,
    /// Exploration constant `c` of the default selection policy ([`Ucb1Tuned`]).
    pub exploration: f64,
    /// When nodes are expanded.
    pub expand: ExpandTiming,
    /// Optional progressive widening of the number of children.
    pub widening: Option<ProgressiveWidening>,
    /// Whether rollouts that reach the goal are recorded as solutions (the action path is
    /// kept during each rollout). In [`StopMode::FirstGoal`] a rollout solution is only
    /// returned if no goal node was created before the budget ended.
    pub record_rollout_goals: bool,
    /// Whether exhausted subtrees (terminal nodes already evaluated once, dead ends, and
    /// nodes whose children are all exhausted) are no longer selected. Terminal returns are
    /// deterministic, so revisiting them only reinforces statistics; pruning makes small
    /// problems enumerable (the run stops with [`StopReason::Exhausted`] once the whole tree
    /// is known, the best solution then being optimal). Default true; plain-UCT benchmarks
    /// turn it off.
    ///
    /// Pruning assumes a deterministic domain whose [`Domain::expand`] is complete (see
    /// [`Domain`], *Assumptions of the search*): with sampled children, "exhausted" means
    /// "every sampled child was tried", and the best solution of an exhausted tree is the best
    /// among those, not necessarily optimal.
    pub prune_exhausted: bool,
    /// How [`SearchResult::best_action`] is chosen (default [`FinalChoice::Solution`]: the
    /// first action of the returned solution).
    #[serde(default)]
    pub final_choice: FinalChoice,
    /// Two-player search: MCTS-Solver, proving wins, losses and draws (see
    /// [`game`](crate::game)). Default true; not read by a single-agent search.
    #[serde(default = "yes")]
    pub solver: bool,
    /// Transpositions: nodes whose states have equal [`Domain::key`]s share one statistics
    /// entry (visits, value sums and best, UCT2-style), read by selection through
    /// [`Tree::selection_stats`](crate::Tree::selection_stats). The entry holds the returns
    /// *below* the node (the return from the root minus the node's path reward), so it is
    /// valid wherever and at whatever depth the state is reached; each node still keeps its own
    /// statistics (its visits decide the final choice). A node whose key equals one of its
    /// ancestors' is a repetition: never expanded, so a cycle cannot grow the tree; it is
    /// evaluated once by a rollout and then exhausted (its subtree is its ancestor's, searched
    /// there; with pruning or in two-player search it is not selected again), and the solver
    /// proves nothing through it. Read when the search is created. Default false.
    #[serde(default)]
    pub transpositions: bool,
}

fn yes() -> bool {
    true
}

impl Default for SearchConfig {
    /// Budget of 10,000 iterations, [`StopMode::Anytime`], rollouts of at most 50 moves,
    /// `c = 1`, [`ExpandTiming::WhenVisited`], no widening, rollout goals recorded, exhausted
    /// subtrees pruned, [`FinalChoice::Solution`], the solver on (two-player search), no
    /// transpositions.
    fn default() -> Self {
        SearchConfig {
            budget: Budget::default(),
            stop: StopMode::Anytime,
            max_rollout_depth: 50,
            exploration: 1.0,
            expand: ExpandTiming::WhenVisited,
            widening: None,
            record_rollout_goals: true,
            prune_exhausted: true,
            final_choice: FinalChoice::Solution,
            solver: true,
            transpositions: false,
        }
    }
}
