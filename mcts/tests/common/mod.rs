//! A random synthetic domain for property tests.
#![allow(dead_code)]

use std::collections::HashMap;

use mcts::testing::splitmix64;
use mcts::{Domain, SearchRng};
use rand::Rng;

/// A random tree: state = (depth, hash); the hash decides the branching (0..=max_branching,
/// 0 being a dead end unless goal), goals, rewards. Optionally draws from the tree RNG in
/// `expand` to exercise determinism.
#[derive(Clone, Debug)]
pub struct Synthetic {
    pub seed: u64,
    pub max_depth: u32,
    pub max_branching: u64,
    pub goal_mod: u64,
    pub penalty: Option<f64>,
    pub random_expand: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SynState {
    pub depth: u32,
    pub hash: u64,
}

impl Synthetic {
    pub fn start(&self) -> SynState {
        SynState {
            depth: 0,
            hash: splitmix64(self.seed),
        }
    }
}

impl Domain for Synthetic {
    type State = SynState;
    type Action = u64;

    fn expand(&mut self, s: &SynState, _depth: usize, rng: &mut SearchRng, out: &mut Vec<u64>) {
        if s.depth >= self.max_depth {
            return;
        }
        let b = s.hash % (self.max_branching + 1);
        let salt = if self.random_expand {
            rng.next_u64() % 3
        } else {
            0
        };
        out.extend((0..b).map(|a| a * 3 + salt));
    }

    fn apply(&self, s: &SynState, a: &u64) -> SynState {
        SynState {
            depth: s.depth + 1,
            hash: splitmix64(s.hash ^ (a + 1)),
        }
    }

    fn reward(&self, s: &SynState, a: &u64) -> f64 {
        -(((s.hash ^ a) % 7) as f64)
    }

    fn terminal_reward(&self, s: &SynState) -> f64 {
        ((s.hash >> 7) % 5) as f64
    }

    fn is_goal(&self, s: &SynState) -> bool {
        s.depth > 0 && (s.hash >> 3) % self.goal_mod == 0
    }

    fn is_terminal(&self, s: &SynState) -> bool {
        self.is_goal(s) || s.depth >= self.max_depth
    }

    fn dead_end_penalty(&self) -> Option<f64> {
        self.penalty
    }
}

/// Wraps a domain and counts `expand` calls per state.
pub struct Counting<D: Domain> {
    pub inner: D,
    pub calls: HashMap<D::State, usize>,
}

impl<D: Domain> Domain for Counting<D>
where
    D::State: std::hash::Hash + Eq,
{
    type State = D::State;
    type Action = D::Action;

    fn expand(
        &mut self,
        s: &D::State,
        depth: usize,
        rng: &mut SearchRng,
        out: &mut Vec<D::Action>,
    ) {
        *self.calls.entry(s.clone()).or_default() += 1;
        self.inner.expand(s, depth, rng, out)
    }
    fn rollout_actions(
        &mut self,
        s: &D::State,
        depth: usize,
        rng: &mut SearchRng,
        out: &mut Vec<D::Action>,
    ) {
        self.inner.rollout_actions(s, depth, rng, out)
    }
    fn apply(&self, s: &D::State, a: &D::Action) -> D::State {
        self.inner.apply(s, a)
    }
    fn reward(&self, s: &D::State, a: &D::Action) -> f64 {
        self.inner.reward(s, a)
    }
    fn terminal_reward(&self, s: &D::State) -> f64 {
        self.inner.terminal_reward(s)
    }
    fn is_goal(&self, s: &D::State) -> bool {
        self.inner.is_goal(s)
    }
    fn is_terminal(&self, s: &D::State) -> bool {
        self.inner.is_terminal(s)
    }
    fn dead_end_penalty(&self) -> Option<f64> {
        self.inner.dead_end_penalty()
    }
}
