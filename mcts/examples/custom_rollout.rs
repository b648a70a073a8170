//! Custom rollouts, two ways: a [`Rollout`] policy that picks among the listed actions
//! ([`Rollout::choose`]), and a domain that draws one rollout action itself
//! ([`Domain::rollout_action`], used by the default [`UniformRollout`]) instead of listing
//! them all.
//!
//! ```sh
//! cargo run --release -p msmcts-engine --example custom_rollout
//! ```

use mcts::rollout::uniform_index;
use mcts::{Budget, Domain, Rollout, Search, SearchConfig, SearchRng, StopMode};
use rand::RngExt;

/// Pay 97 with coins of 1, 2, 5, 10, 20 and 50, each costing 1 (reward -1): the fewest coins is
/// 5 (50 + 20 + 20 + 5 + 2). `draws` counts the one-action rollout hook's calls.
#[derive(Default)]
pub struct Change {
    pub draws: u64,
}

pub const COINS: [u32; 6] = [50, 20, 10, 5, 2, 1];
pub const AMOUNT: u32 = 97;

impl Domain for Change {
    type State = u32;
    type Action = u32;
    fn expand(&mut self, left: &u32, _depth: usize, _rng: &mut SearchRng, out: &mut Vec<u32>) {
        out.extend(COINS.into_iter().filter(|c| c <= left));
    }
    fn apply(&self, left: &u32, coin: &u32) -> u32 {
        left - coin
    }
    fn reward(&self, _left: &u32, _coin: &u32) -> f64 {
        -1.0
    }
    fn is_goal(&self, left: &u32) -> bool {
        *left == 0
    }
    /// One coin, uniformly among those that fit, without building the list (the coins are
    /// sorted, so the ones that fit are a suffix).
    fn rollout_action(
        &mut self,
        left: &u32,
        _depth: usize,
        rng: &mut SearchRng,
        _buf: &mut Vec<u32>,
    ) -> Option<u32> {
        self.draws += 1;
        let first = COINS.iter().position(|c| c <= left)?;
        Some(COINS[first + uniform_index(rng, COINS.len() - first)])
    }
}

/// A rollout policy over the listed actions: the largest coin that fits (the first listed)
/// with probability `greed`, otherwise a uniform one.
pub struct Greedy {
    pub greed: f64,
}

/// Generic over the domain so that it also serves a search that borrows its domain
/// (`Search::new(&mut domain, ..)` searches the domain `&mut Change`).
impl<D: Domain<State = u32, Action = u32>> Rollout<D> for Greedy {
    fn choose(
        &mut self,
        _domain: &D,
        _left: &u32,
        _depth: usize,
        coins: &[u32],
        rng: &mut SearchRng,
    ) -> usize {
        if rng.random_bool(self.greed.clamp(0.0, 1.0)) {
            0
        } else {
            uniform_index(rng, coins.len())
        }
    }
}

fn config() -> SearchConfig {
    SearchConfig {
        budget: Budget::iterations(300),
        stop: StopMode::Anytime,
        max_rollout_depth: 100,
        ..SearchConfig::default()
    }
}

/// What a run found: the fewest coins, the iteration that found them, and how many times the
/// domain's one-action rollout hook was called.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found {
    pub coins: f64,
    pub iteration: u64,
    pub hook_calls: u64,
}

fn found(domain: &Change, solution: Option<mcts::Solution<u32>>) -> Found {
    let s = solution.expect("some way to pay");
    Found {
        coins: -s.reward,
        iteration: s.iteration,
        hook_calls: domain.draws,
    }
}

/// The default rollout policy, which calls the domain's one-action hook at every step.
pub fn with_rollout_action_hook(seed: u64) -> Found {
    let mut domain = Change::default();
    let result = Search::new(&mut domain, AMOUNT, config(), seed).run();
    found(&domain, result.solution)
}

/// The greedy [`Rollout::choose`] policy (the hook is not called: the policy picks among the
/// actions `Domain::rollout_actions` lists).
pub fn with_greedy_choose(seed: u64) -> Found {
    let mut domain = Change::default();
    let result = Search::new(&mut domain, AMOUNT, config(), seed)
        .with_rollout(Greedy { greed: 0.8 })
        .run();
    found(&domain, result.solution)
}

pub fn main() {
    println!("pay {AMOUNT} with the fewest coins (5), 300 iterations:");
    for seed in 0..3 {
        let u = with_rollout_action_hook(seed);
        let g = with_greedy_choose(seed);
        println!(
            "seed {seed}: uniform rollouts {} coins (found in iteration {}, {} hook calls); \
             greedy rollouts {} coins (found in iteration {})",
            u.coins, u.iteration, u.hook_calls, g.coins, g.iteration
        );
    }
}
