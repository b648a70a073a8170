//! Property tests on random synthetic domains: tree invariants, expand-once, determinism
//! (serial and root-parallel with 1 and 2 rayon threads).

mod common;

use common::{Counting, Synthetic};
use mcts::{
    Backup, Budget, Domain, ExpandTiming, MaxBackup, MeanBackup, NodeId, ParallelSearch,
    ProgressiveWidening, Search, SearchConfig, StopMode, Tree,
};
use proptest::prelude::*;

fn domain() -> impl Strategy<Value = Synthetic> {
    (
        any::<u64>(),
        1u32..8,
        1u64..5,
        3u64..40,
        prop::option::of(0.0f64..5.0),
        any::<bool>(),
    )
        .prop_map(
            |(seed, max_depth, max_branching, goal_mod, penalty, random_expand)| Synthetic {
                seed,
                max_depth,
                max_branching,
                goal_mod,
                penalty,
                random_expand,
            },
        )
}

fn config() -> impl Strategy<Value = SearchConfig> {
    (
        1u64..400,
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
        0usize..6,
    )
        .prop_map(
            |(iters, first_goal, first_visit, widen, prune, depth)| SearchConfig {
                budget: Budget::iterations(iters),
                stop: if first_goal {
                    StopMode::FirstGoal
                } else {
                    StopMode::Anytime
                },
                max_rollout_depth: depth,
                expand: if first_visit {
                    ExpandTiming::FirstVisit
                } else {
                    ExpandTiming::WhenVisited
                },
                widening: widen.then_some(ProgressiveWidening { k: 1.0, alpha: 0.5 }),
                prune_exhausted: prune,
                ..SearchConfig::default()
            },
        )
}

/// Checks structure and statistics of the whole tree.
fn check_tree<S, A>(tree: &Tree<S, A>, total_iterations: u64, cfg: &SearchConfig) {
    let root = tree.root();
    assert_eq!(
        tree.node(root).visits(),
        total_iterations,
        "root visits = iterations"
    );
    assert!(tree.parent(root).is_none());
    let mut seen_as_child = vec![0u32; tree.len()];
    for id in tree.ids() {
        let n = tree.node(id);
        let kids = tree.children(id);
        assert!(kids.len() <= n.num_actions());
        assert_eq!(tree.actions(id).len(), n.num_actions());
        let mut child_visits = 0;
        let mut child_sum = 0.0;
        let mut child_best = f64::NEG_INFINITY;
        for (k, &c) in kids.iter().enumerate() {
            assert!(c.index() < tree.len(), "dangling child id");
            assert_ne!(c, NodeId::NONE);
            seen_as_child[c.index()] += 1;
            assert_eq!(tree.parent(c), Some(id));
            assert_eq!(tree.child_index(c), Some(k));
            assert_eq!(tree.node(c).depth(), n.depth() + 1);
            child_visits += tree.node(c).visits();
            child_sum += tree.node(c).reward_sum();
            child_best = child_best.max(tree.node(c).best());
        }
        // Visits through a node = visits through its children + iterations that ended at it.
        assert!(n.visits() >= child_visits);
        let own = n.visits() - child_visits;
        if n.visits() > 0 && !n.is_terminal() && !n.is_dead_end() {
            let expected = if id == root && cfg.expand == ExpandTiming::FirstVisit {
                0
            } else {
                1
            };
            assert_eq!(own, expected, "own evaluations of live node {id:?}");
        }
        if n.is_dead_end() && id != root {
            assert!(
                (1..=2).contains(&own) || n.num_actions() > 0,
                "dead end evaluated {own}"
            );
        }
        if n.is_terminal() && n.visits() > 0 {
            // A terminal node's returns are all the same.
            let v = n.best();
            assert!(
                (n.reward_sum() - v * n.visits() as f64).abs()
                    < 1e-6 * (1.0 + v.abs()) * n.visits() as f64
            );
            if cfg.prune_exhausted {
                assert_eq!(n.visits(), 1, "exhausted terminal revisited");
            }
        }
        if own == 0 && n.visits() > 0 {
            assert!((n.reward_sum() - child_sum).abs() < 1e-6 * (1.0 + child_sum.abs()));
            assert_eq!(n.best(), child_best);
        }
        if n.visits() > 0 {
            assert!(n.best() >= child_best);
            let mean = n.mean();
            assert!(n.best() >= mean - 1e-9);
            // Cauchy-Schwarz: sum of squares >= sum^2 / n.
            let m = n.reward_sq_sum() / n.visits() as f64;
            assert!(m + 1e-6 * (1.0 + m.abs()) >= mean * mean);
        }
    }
    assert_eq!(seen_as_child[root.index()], 0);
    for id in tree.ids().skip(1) {
        assert_eq!(
            seen_as_child[id.index()],
            1,
            "node {id:?} is the child of exactly one node"
        );
    }
}

fn run_checked<B: Backup + Copy>(d: &Synthetic, cfg: SearchConfig, seed: u64, backup: B) {
    let counting = Counting {
        inner: d.clone(),
        calls: Default::default(),
    };
    let mut search = Search::new(counting, d.start(), cfg.clone(), seed).with_backup(backup);
    let r = search.run();
    check_tree(search.tree(), r.stats.iterations, &cfg);
    assert_eq!(r.stats.nodes, search.tree().len());
    for (_, &calls) in search.domain().calls.iter() {
        assert_eq!(calls, 1, "expand called once per node");
    }
    assert_eq!(search.domain().calls.len() as u64, r.stats.expansions);
    if let Some(sol) = &r.solution {
        // Replaying the solution reaches the goal with the stated return.
        let mut s = d.start();
        let mut ret = 0.0;
        for a in &sol.actions {
            ret += d.reward(&s, a);
            s = d.apply(&s, a);
        }
        ret += d.terminal_reward(&s);
        assert!(d.is_goal(&s));
        assert!((ret - sol.reward).abs() < 1e-9);
        if cfg.stop == StopMode::FirstGoal && sol.in_tree {
            assert_eq!(r.stats.stop_reason, mcts::StopReason::Goal);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn tree_invariants_mean(d in domain(), cfg in config(), seed in any::<u64>()) {
        run_checked(&d, cfg, seed, MeanBackup);
    }

    #[test]
    fn tree_invariants_max(d in domain(), cfg in config(), seed in any::<u64>()) {
        run_checked(&d, cfg, seed, MaxBackup);
    }

    #[test]
    fn advance_keeps_invariants(d in domain(), cfg in config(), seed in any::<u64>(), pick in 0usize..4) {
        let mut search = Search::new(d.clone(), d.start(), cfg.clone(), seed);
        search.run();
        let root = search.tree().root();
        let n = search.tree().node(root).num_actions();
        if n > 0 {
            let visits = search.tree().children(root).get(pick % n).map(|&c| search.tree().node(c).visits());
            let before = search.tree().children(root).get(pick % n).map(|&c| *search.tree().node(c).state());
            prop_assert!(search.advance(pick % n).is_some());
            if let Some(s) = before {
                prop_assert_eq!(search.tree().node(root).state(), &s);
            }
            let v = search.tree().node(root).visits();
            prop_assert_eq!(Some(v), visits.or(Some(0)));
            prop_assert_eq!(search.tree().node(root).depth(), 0);
            prop_assert_eq!(search.tree().node(root).path_reward(), 0.0);
            // Structure stays valid; the re-based root visits are the old child's.
            let mut cfg2 = cfg;
            cfg2.budget = Budget::iterations(50);
            search.set_config(cfg2.clone());
            let r = search.run();
            check_tree(search.tree(), v + r.stats.iterations, &cfg2_with_root_rule(cfg2, v));
        }
    }

    #[test]
    fn same_seed_same_result(d in domain(), cfg in config(), seed in any::<u64>()) {
        let a = Search::new(d.clone(), d.start(), cfg.clone(), seed).run();
        let b = Search::new(d.clone(), d.start(), cfg, seed).run();
        prop_assert_eq!(&a.solution, &b.solution);
        prop_assert_eq!(a.stats.iterations, b.stats.iterations);
        prop_assert_eq!(a.stats.nodes, b.stats.nodes);
        prop_assert_eq!(a.best_action, b.best_action);
        prop_assert_eq!(a.root_value.to_bits(), b.root_value.to_bits());
    }
}

/// After `advance` the new root was a created child: its one own evaluation (its creation
/// rollout) stays even in first-visit mode, so check it with the when-visited rule.
fn cfg2_with_root_rule(mut cfg: SearchConfig, old_visits: u64) -> SearchConfig {
    if old_visits > 0 {
        cfg.expand = ExpandTiming::WhenVisited;
    }
    cfg
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn parallel_independent_of_thread_count(d in domain(), cfg in config(), seed in any::<u64>(), trees in 1usize..5) {
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| ParallelSearch::new(d.clone(), d.start(), cfg.clone(), seed, trees).run())
        };
        let a = run(1);
        let b = run(2);
        let c = run(3);
        prop_assert_eq!(&a.result.solution, &b.result.solution);
        prop_assert_eq!(&a.result.solution, &c.result.solution);
        prop_assert_eq!(a.winner, b.winner);
        prop_assert_eq!(a.winner, c.winner);
        prop_assert_eq!(a.result.stats.iterations, b.result.stats.iterations);
        prop_assert_eq!(a.result.best_action, b.result.best_action);
        let ita: Vec<u64> = a.per_tree.iter().map(|s| s.nodes as u64).collect();
        let itb: Vec<u64> = b.per_tree.iter().map(|s| s.nodes as u64).collect();
        prop_assert_eq!(ita, itb);
    }
}
