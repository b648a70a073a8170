//! What a run returns: solutions, statistics and stop reasons.

use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::tree::NodeId;
#[allow(unused_imports)] // rustdoc links
use crate::{Budget, Domain, FinalChoice, SearchConfig, StopMode};

/// A path from the search root that reaches the goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution<A> {
    /// The actions, from the root.
    pub actions: Vec<A>,
    /// The path's return: the sum of its transition rewards plus the terminal reward of its
    /// final state.
    pub reward: f64,
    /// Whether the goal state is a tree node (otherwise it was reached by a rollout).
    pub in_tree: bool,
    /// The iteration (counted over the search's lifetime, from 1) that found it.
    pub iteration: u64,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// A goal node was created ([`StopMode::FirstGoal`]), or one was already known.
    Goal,
    /// The iteration budget was used.
    Iterations,
    /// The time budget was used.
    Time,
    /// The node budget was used.
    Nodes,
    /// A stop was requested through [`Budget::cancel`].
    Cancelled,
    /// Every branch of the tree is a dead end, or (with
    /// [`SearchConfig::prune_exhausted`]) the whole tree has been enumerated.
    Exhausted,
    /// The root is terminal: there is nothing to search.
    RootTerminal,
    /// Two-player search with the solver: the root is proven (a win, loss or draw).
    Proven,
}

/// Statistics of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SearchStats {
    /// Iterations (playouts) of this run.
    pub iterations: u64,
    /// Nodes in the tree at the end.
    pub nodes: usize,
    /// Greatest node depth below the root.
    pub max_depth: usize,
    /// Wall-clock time of the run.
    pub elapsed: Duration,
    /// Goal states reached (tree nodes created at a goal plus rollouts ending at one) over
    /// the search's lifetime.
    pub goals_found: u64,
    /// Dead-end evaluations (dead-end nodes reached plus rollouts ending at a dead end) over
    /// the search's lifetime.
    pub dead_ends: u64,
    /// Calls of [`Domain::expand`] over the search's lifetime.
    pub expansions: u64,
    /// Why the run stopped.
    pub stop_reason: StopReason,
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchResult<A> {
    /// The best goal path known (see [`StopMode`]), if any.
    pub solution: Option<Solution<A>>,
    /// Run statistics.
    pub stats: SearchStats,
    /// The action to commit at the root, chosen by [`SearchConfig::final_choice`] (by default
    /// the first action of `solution` when there is one, see [`FinalChoice`]), if any.
    pub best_action: Option<A>,
    /// Value of the root under the backup policy (0 if unvisited); in two-player search, for
    /// the player to move at the root.
    pub root_value: f64,
}

#[derive(Debug, Clone)]
pub(super) struct BestSolution<A> {
    pub(super) leaf: NodeId,
    pub(super) tail: Vec<A>,
    pub(super) reward: f64,
    pub(super) in_tree: bool,
    pub(super) iteration: u64,
}
