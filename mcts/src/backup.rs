//! Backpropagation policies: how a return updates the nodes on its path, and which value of
//! a node selection exploits.
//!
//! Every node on the path from the leaf to the root receives the same return: the total
//! reward of the iteration's path from the search root (tree part plus rollout plus terminal
//! reward). Statistics always keep visits, sum, sum of squares and best return.

use crate::tree::NodeStats;

/// A backup policy.
pub trait Backup {
    /// Records the return `ret` in a node's statistics. Default: [`NodeStats::push`].
    #[inline]
    fn update(&self, stats: &mut NodeStats, ret: f64) {
        stats.push(ret);
    }

    /// The value of a visited node that selection exploits.
    fn value(&self, stats: &NodeStats) -> f64;

    /// Whether [`Backup::value`] is the best return ([`NodeStats::best`]): in two-player
    /// search the engine then keeps `best` as the node's negamax value (minimax backup, see
    /// [`game`](crate::game)). Default false.
    fn uses_best(&self) -> bool {
        false
    }
}

/// Mean-value backup (the default): a node's value is its mean return.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MeanBackup;

impl Backup for MeanBackup {
    #[inline]
    fn value(&self, stats: &NodeStats) -> f64 {
        stats.mean()
    }
}

/// Max-value backup for single-agent planning: a node's value is the best return seen
/// through it (deterministic domains: the best known continuation).
///
/// Like pruning, this assumes a deterministic domain (see [`Domain`](crate::Domain),
/// *Assumptions of the search*): with stochastic transitions or rewards the best return seen
/// is an optimistic outlier, not a value that can be reached again.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MaxBackup;

impl Backup for MaxBackup {
    #[inline]
    fn value(&self, stats: &NodeStats) -> f64 {
        stats.best
    }
    #[inline]
    fn uses_best(&self) -> bool {
        true
    }
}
