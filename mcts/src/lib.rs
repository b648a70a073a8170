//! A domain-agnostic Monte Carlo Tree Search engine.
//!
//! Implement [`Domain`] for a problem, then run a [`Search`]: an arena [`Tree`] grown by
//! selection ([`Ucb1Tuned`] by default, or [`Ucb1`], [`Puct`]), domain-driven expansion
//! (optionally with [`ProgressiveWidening`]), rollouts ([`UniformRollout`] by default, depth
//! limited) and backup ([`MeanBackup`] or [`MaxBackup`]), within a [`Budget`] of iterations,
//! time and nodes, stopping at the first goal node ([`StopMode::FirstGoal`]) or keeping the
//! best goal path until the budget ends ([`StopMode::Anytime`]). All randomness comes from
//! ChaCha RNGs seeded from one `u64`, so the same seed gives the same result.
//! [`ParallelSearch`] runs independent trees on rayon, to the end of their budgets
//! ([`ParallelSearch::run`]) or in lockstep rounds until one reaches a goal
//! ([`ParallelSearch::run_until_goal`]); [`Search::advance`] re-roots the tree
//! on a committed action; [`export`] writes the top of a tree as DOT or JSON.
//!
//! Two-player zero-sum games implement [`Game`] and are searched through [`GameDomain`]:
//! values for the player to move at every node, minimax with [`MaxBackup`], MCTS-Solver proofs
//! ([`Proof`]) and the final choice that honours them (see [`game`]). Any domain may give
//! transposition keys ([`Domain::key`], [`SearchConfig::transpositions`]).
//!
//! # Example
//!
//! Reach 7 from 0 with steps of +1, +2 or +3, each costing 1 (reward -1):
//!
//! ```
//! use mcts::{Budget, Domain, Search, SearchConfig, SearchRng, StopMode, StopReason};
//!
//! struct Count;
//!
//! impl Domain for Count {
//!     type State = u32;
//!     type Action = u32;
//!     fn expand(&mut self, s: &u32, _depth: usize, _rng: &mut SearchRng, out: &mut Vec<u32>) {
//!         out.extend((1..=3).filter(|d| s + d <= 7));
//!     }
//!     fn apply(&self, s: &u32, a: &u32) -> u32 {
//!         s + a
//!     }
//!     fn reward(&self, _s: &u32, _a: &u32) -> f64 {
//!         -1.0
//!     }
//!     fn is_goal(&self, s: &u32) -> bool {
//!         *s == 7
//!     }
//! }
//!
//! let config = SearchConfig {
//!     budget: Budget::iterations(2000),
//!     stop: StopMode::Anytime,
//!     max_rollout_depth: 10,
//!     ..SearchConfig::default()
//! };
//! let mut search = Search::new(Count, 0, config, 42);
//! let result = search.run();
//! let solution = result.solution.expect("a path to 7");
//! assert_eq!(solution.reward, -3.0); // e.g. 3 + 3 + 1
//! assert_eq!(solution.actions.iter().sum::<u32>(), 7);
//! // This tree is small: it is enumerated before the budget ends, so the answer is optimal.
//! assert_eq!(result.stats.stop_reason, StopReason::Exhausted);
//! assert!(result.stats.iterations < 2000);
//! ```
#![warn(missing_docs)]

#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

pub mod backup;
pub mod domain;
pub mod expand;
pub mod export;
pub mod game;
pub mod parallel;
pub mod rollout;
pub mod search;
pub mod select;
pub mod testing;
pub mod tree;

pub use backup::{Backup, MaxBackup, MeanBackup};
pub use domain::Domain;
pub use expand::{ExpandTiming, ProgressiveWidening};
pub use game::{Game, GameDomain, Player};
pub use parallel::{ParallelResult, ParallelSearch, iteration_share, tree_seed};
pub use rollout::{FnRollout, Rollout, UniformRollout};
pub use search::{
    Budget, FinalChoice, Search, SearchConfig, SearchResult, SearchStats, Solution, StopReason,
};
pub use select::{
    ChildStats, DirichletNoise, Fpu, Puct, SelectContext, Selection, Ucb1, Ucb1Tuned,
    UnvisitedChild,
};
pub use tree::{Node, NodeId, NodeStats, Proof, Tree};

/// The `rand` crate the engine draws from, so that a domain can use [`SearchRng`] (its
/// `Rng`, `RngExt` and `SeedableRng` traits) without depending on `rand` itself.
pub use rand;

/// A [`SearchRng`] seeded from `seed` (the rollout RNG of a search with that seed), for a
/// domain's or a test's own draws.
pub fn seeded_rng(seed: u64) -> SearchRng {
    use rand::SeedableRng;
    SearchRng::seed_from_u64(seed)
}

/// The seeded random number generator every search draws from.
pub type SearchRng = rand_chacha::ChaCha8Rng;

/// When a search stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum StopMode {
    /// Stop as soon as a tree node whose state reaches the goal is created; its path from
    /// the root is the solution (the paper's single-stage search). If the budget ends first,
    /// the best goal path a rollout found (if any) is returned instead.
    FirstGoal,
    /// Keep the best-return goal path found in the tree or in rollouts until the budget ends.
    #[default]
    Anytime,
}
