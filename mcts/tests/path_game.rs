//! Test vectors of the path-game benchmark domain.

use mcts::testing::{PathGame, splitmix64};
use mcts::{Budget, Domain, ExpandTiming, Search, SearchConfig, StopMode, Ucb1};

#[test]
fn splitmix_vector() {
    assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
}

#[test]
fn twenty_zero_actions() {
    let g = PathGame;
    let mut s = PathGame::start();
    for _ in 0..20 {
        assert!(!g.is_terminal(&s));
        s = g.apply(&s, &0);
    }
    assert!(g.is_terminal(&s));
    assert_eq!(s.hash, 0x31FC_7C35_A3D2_517D);
    assert_eq!(g.terminal_reward(&s), 0.19525886830872108);
}

#[test]
fn first_rollout_from_start() {
    // With expansion when visited, the first iteration is a rollout from the root with the
    // rollout RNG ChaCha8Rng::seed_from_u64(0).
    let config = SearchConfig {
        budget: Budget::iterations(1),
        max_rollout_depth: 64,
        expand: ExpandTiming::WhenVisited,
        ..SearchConfig::default()
    };
    let mut search = Search::new(PathGame, PathGame::start(), config, 0);
    let r = search.run();
    assert_eq!(r.root_value, 0.4015746534262118);
}

#[test]
fn plain_uct_adds_one_node_per_playout() {
    let config = SearchConfig {
        budget: Budget::iterations(5000),
        stop: StopMode::Anytime,
        max_rollout_depth: 64,
        expand: ExpandTiming::FirstVisit,
        prune_exhausted: false,
        ..SearchConfig::default()
    };
    let mut search = Search::new(PathGame, PathGame::start(), config, 3)
        .with_selection(Ucb1::unnormalized(std::f64::consts::SQRT_2));
    let r = search.run();
    assert_eq!(r.stats.nodes, 5001);
    assert_eq!(search.tree().node(search.tree().root()).visits(), 5000);
    assert!(r.solution.is_none());
    assert!(r.best_action.is_some());
}
