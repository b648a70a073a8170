//! Playouts per second on the path game (see `mcts::testing::PathGame`): 200,000 playouts of
//! plain UCT (c = sqrt 2, expand on first visit) for seeds 0..5; prints each run and the
//! median. Only the playout loop is timed.
//!
//! ```sh
//! cargo run --release -p msmcts-engine --example path_game [playouts]
//! ```

use mcts::testing::PathGame;
use mcts::{Budget, ExpandTiming, Search, SearchConfig, StopMode, Ucb1};

fn main() {
    let playouts: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    let config = SearchConfig {
        budget: Budget::iterations(playouts),
        stop: StopMode::Anytime,
        max_rollout_depth: 64,
        expand: ExpandTiming::FirstVisit,
        record_rollout_goals: false,
        prune_exhausted: false,
        ..SearchConfig::default()
    };
    let mut rates = Vec::new();
    for seed in 0..5u64 {
        let mut search = Search::new(PathGame, PathGame::start(), config.clone(), seed)
            .with_selection(Ucb1::unnormalized(std::f64::consts::SQRT_2));
        let result = search.run();
        let secs = result.stats.elapsed.as_secs_f64();
        let rate = result.stats.iterations as f64 / secs;
        let tree = search.tree();
        let best = tree.most_visited_child(tree.root()).expect("a root child");
        let n = tree.node(best);
        println!(
            "seed {seed}: {} playouts in {:.3} s = {:.0} playouts/s; nodes {}; best root child {} ({} visits, value {:.6})",
            result.stats.iterations,
            secs,
            rate,
            result.stats.nodes,
            tree.action(best).copied().unwrap_or_default(),
            n.visits(),
            n.mean()
        );
        rates.push(rate);
    }
    rates.sort_by(f64::total_cmp);
    println!("median: {:.0} playouts/s", rates[rates.len() / 2]);
}
