//! Expansion options: when a node's actions are generated and how many children it may have.
//!
//! Expansion itself is domain-driven ([`Domain::expand`](crate::Domain::expand) is called
//! exactly once per expanded node); children are then created lazily, one per iteration, in
//! the order the domain gave the actions, so unvisited children are tried first in that order
//! (UCB1, UCB1-Tuned). A policy with first-play urgency ([`Puct`](crate::Puct)) instead
//! creates the uncreated child with the highest prior when its score wins.

use serde::{Deserialize, Serialize};

/// When [`Domain::expand`](crate::Domain::expand) is called on a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ExpandTiming {
    /// A node is expanded as soon as it is created (its first visit): each iteration adds
    /// one node and a node without actions is recognised as a dead end at once. This is
    /// plain UCT as in most engines (and the path-game benchmark).
    FirstVisit,
    /// A node is expanded when selection reaches it after it has already been visited once
    /// (the multi-stage MCTS paper: "If the selected leaf node has already been visited, the
    /// expansion module is applied"); the first visit is a rollout from the node itself.
    /// Saves `expand` calls on nodes that are visited only once.
    #[default]
    WhenVisited,
}

/// Progressive widening: a node with `N` visits may have at most `max(1, ceil(k * N^alpha))`
/// children (capped at the number of actions expansion gave it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProgressiveWidening {
    /// The multiplier `k`.
    pub k: f64,
    /// The exponent `alpha` (typically 0.25..0.5).
    pub alpha: f64,
}

impl ProgressiveWidening {
    /// How many children a node with `visits` visits may have, given `num_actions` actions.
    #[inline]
    pub fn limit(&self, visits: u64, num_actions: usize) -> usize {
        let l = (self.k * (visits.max(1) as f64).powf(self.alpha)).ceil();
        (l.max(1.0) as usize).min(num_actions)
    }
}
