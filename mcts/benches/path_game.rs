//! Playouts per second on the path game (`mcts::testing::PathGame`): plain UCT with
//! c = sqrt 2, expansion on first visit (one node per playout), 200,000 playouts, seeds 0..5.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mcts::testing::PathGame;
use mcts::{Budget, ExpandTiming, Search, SearchConfig, StopMode, Ucb1};

const PLAYOUTS: u64 = 200_000;

fn config() -> SearchConfig {
    SearchConfig {
        budget: Budget::iterations(PLAYOUTS),
        stop: StopMode::Anytime,
        max_rollout_depth: 64,
        expand: ExpandTiming::FirstVisit,
        record_rollout_goals: false,
        prune_exhausted: false,
        ..SearchConfig::default()
    }
}

fn path_game(c: &mut Criterion) {
    let mut group = c.benchmark_group("path_game");
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(15));
    group.throughput(Throughput::Elements(PLAYOUTS * 5));
    group.bench_function("uct_200k_playouts_x5_seeds", |b| {
        b.iter(|| {
            for seed in 0..5u64 {
                let mut search = Search::new(PathGame, PathGame::start(), config(), seed)
                    .with_selection(Ucb1::unnormalized(std::f64::consts::SQRT_2));
                black_box(search.run());
            }
        })
    });
    group.finish();
}

criterion_group!(benches, path_game);
criterion_main!(benches);
