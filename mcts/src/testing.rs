//! Reference domains for tests and benchmarks.
//!
//! [`PathGame`] is the engine-independent synthetic domain of the project's path-game
//! benchmark (a uniform tree of depth 20 and branching 8 with hashed terminal rewards),
//! used to compare playouts per second with other MCTS engines.

use crate::{Domain, SearchRng};

/// The splitmix64 mixing function (wrapping arithmetic).
#[inline]
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A state of the [`PathGame`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PathState {
    /// Moves made so far.
    pub depth: u8,
    /// The path hash.
    pub hash: u64,
}

/// The path game: single player, deterministic, no transpositions.
///
/// States are `(depth, hash)` from `(0, 0x9E3779B97F4A7C15)`; while `depth < 20` there are
/// exactly 8 actions `a = 0..8`, taking `depth += 1, hash = splitmix64(hash ^ (a + 1))`; at
/// depth 20 the state is terminal with reward `(hash >> 11) / 2^53` in `[0, 1)`. Never a goal.
/// Search it with plain UCT ([`Ucb1::unnormalized`](crate::Ucb1::unnormalized)`(sqrt 2)`),
/// [`ExpandTiming::FirstVisit`](crate::ExpandTiming::FirstVisit) and a rollout depth of at
/// least 20; the default [`UniformRollout`](crate::UniformRollout) then draws
/// `rng.next_u64() >> 61` as the benchmark specifies.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PathGame;

impl PathGame {
    /// Tree depth `D`.
    pub const DEPTH: u8 = 20;
    /// Branching factor `B`.
    pub const BRANCHING: u8 = 8;

    /// The start state.
    pub fn start() -> PathState {
        PathState {
            depth: 0,
            hash: 0x9E37_79B9_7F4A_7C15,
        }
    }

    /// The reward of a terminal state's hash.
    pub fn hash_reward(hash: u64) -> f64 {
        (hash >> 11) as f64 / (1u64 << 53) as f64
    }
}

impl Domain for PathGame {
    type State = PathState;
    type Action = u8;

    #[inline]
    fn expand(
        &mut self,
        state: &PathState,
        _depth: usize,
        _rng: &mut SearchRng,
        out: &mut Vec<u8>,
    ) {
        if state.depth < Self::DEPTH {
            out.extend(0..Self::BRANCHING);
        }
    }

    #[inline]
    fn apply(&self, state: &PathState, action: &u8) -> PathState {
        PathState {
            depth: state.depth + 1,
            hash: splitmix64(state.hash ^ (*action as u64 + 1)),
        }
    }

    #[inline]
    fn terminal_reward(&self, state: &PathState) -> f64 {
        if state.depth >= Self::DEPTH {
            Self::hash_reward(state.hash)
        } else {
            0.0
        }
    }

    #[inline]
    fn is_goal(&self, _state: &PathState) -> bool {
        false
    }

    #[inline]
    fn is_terminal(&self, state: &PathState) -> bool {
        state.depth >= Self::DEPTH
    }
}
