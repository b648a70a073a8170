//! Root-parallel search ([`ParallelSearch`]): four independent trees, each with its own clone
//! of the domain and its own seed, run on rayon; the tree with the best solution wins. The
//! answer depends on the seed and the number of trees, not on the number of threads.
//!
//! ```sh
//! cargo run --release -p msmcts-engine --example parallel
//! ```

use mcts::{Budget, Domain, ParallelResult, ParallelSearch, SearchConfig, SearchRng, StopMode};

/// Pay `amount` with coins of 1, 7 and 10, each coin costing 1 (reward -1): the fewest coins
/// for 42 is 6 (e.g. 10 + 10 + 7 + 7 + 7 + 1).
#[derive(Clone)]
pub struct Coins;

pub const COINS: [u32; 3] = [10, 7, 1];

impl Domain for Coins {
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
}

/// Four trees of 1,500 iterations each on a rayon pool of `threads` threads.
pub fn demo(threads: usize) -> ParallelResult<u32> {
    let config = SearchConfig {
        budget: Budget::iterations(1_500),
        stop: StopMode::Anytime,
        max_rollout_depth: 50,
        ..SearchConfig::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool");
    pool.install(|| ParallelSearch::new(Coins, 42, config, 7, 4).run())
}

pub fn main() {
    let one = demo(1);
    let two = demo(2);
    for (i, st) in two.per_tree.iter().enumerate() {
        println!(
            "tree {i}: {} iterations, {} nodes, stopped by {:?}",
            st.iterations, st.nodes, st.stop_reason
        );
    }
    let solution = two.result.solution.as_ref().expect("a way to pay 42");
    println!(
        "winner: tree {} with {} coins {:?}",
        two.winner, -solution.reward, solution.actions
    );
    println!(
        "same answer on 1 and 2 threads: {}",
        one.result.solution == two.result.solution && one.winner == two.winner
    );
}
