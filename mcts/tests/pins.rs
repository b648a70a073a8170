//! Numbers worked out by hand: the progressive-widening limit, the dead-end score, the
//! re-basing of statistics on `advance` (`NodeStats::shift`) and max backup.

use mcts::testing::PathGame;
use mcts::{
    Budget, Domain, ExpandTiming, MaxBackup, ProgressiveWidening, Search, SearchConfig, SearchRng,
    StopMode, StopReason, Ucb1,
};

fn close(a: f64, b: f64) {
    assert!((a - b).abs() < 1e-9, "{a} != {b}");
}

#[test]
fn widening_limit_by_hand() {
    let w = ProgressiveWidening { k: 1.0, alpha: 0.5 };
    // ceil(1 * N^0.5), at least 1, at most the number of actions.
    assert_eq!(w.limit(0, 8), 1); // N taken as 1: ceil(1) = 1
    assert_eq!(w.limit(1, 8), 1);
    assert_eq!(w.limit(2, 8), 2); // ceil(1.414) = 2
    assert_eq!(w.limit(4, 8), 2); // ceil(2) = 2
    assert_eq!(w.limit(5, 8), 3); // ceil(2.236) = 3
    assert_eq!(w.limit(9, 8), 3);
    assert_eq!(w.limit(10, 8), 4); // ceil(3.162) = 4
    assert_eq!(w.limit(1000, 8), 8); // ceil(31.6) = 32, capped at 8
    let w = ProgressiveWidening {
        k: 2.0,
        alpha: 0.25,
    };
    assert_eq!(w.limit(16, 100), 4); // 2 * 16^0.25 = 4
    assert_eq!(w.limit(17, 100), 5); // 2 * 2.0305 = 4.061 -> 5
    let w = ProgressiveWidening { k: 0.1, alpha: 0.5 };
    assert_eq!(w.limit(1, 8), 1); // ceil(0.1) = 1
    assert_eq!(w.limit(100, 8), 1); // ceil(0.1 * 10) = 1
    assert_eq!(w.limit(101, 8), 2); // ceil(1.005) = 2
}

#[test]
fn widening_in_the_search_by_hand() {
    // The path game's root has 8 actions and every child a deep subtree, so children are only
    // created when the limit allows. Expanding when visited, the root is expanded on iteration
    // 2; iteration i sees the root with i - 1 visits and may create a child while it has fewer
    // than ceil(sqrt(i - 1)): after n iterations the root has ceil(sqrt(n - 1)) children.
    for (n, kids) in [
        (2, 1),
        (3, 2),
        (5, 2),
        (6, 3),
        (10, 3),
        (11, 4),
        (26, 5),
        (27, 6),
    ] {
        let config = SearchConfig {
            budget: Budget::iterations(n),
            max_rollout_depth: 30,
            widening: Some(ProgressiveWidening { k: 1.0, alpha: 0.5 }),
            ..SearchConfig::default()
        };
        let mut search = Search::new(PathGame, PathGame::start(), config, 1);
        search.run();
        let tree = search.tree();
        assert_eq!(
            tree.children(tree.root()).len(),
            kids,
            "after {n} iterations"
        );
    }
}

/// Root actions: `0` to a dead end (reward -1), `1` to a terminal state (reward -3), `2` to a
/// dead end (reward -2). States: 0 the root, 1..=3 the children.
struct DeadEnds;

impl Domain for DeadEnds {
    type State = u8;
    type Action = u8;
    fn expand(&mut self, s: &u8, _: usize, _: &mut SearchRng, out: &mut Vec<u8>) {
        if *s == 0 {
            out.extend([0, 1, 2]);
        }
    }
    fn apply(&self, _: &u8, a: &u8) -> u8 {
        a + 1
    }
    fn reward(&self, _: &u8, a: &u8) -> f64 {
        [-1.0, -3.0, -2.0][*a as usize]
    }
    fn is_goal(&self, _: &u8) -> bool {
        false
    }
    fn is_terminal(&self, s: &u8) -> bool {
        *s == 2
    }
    fn dead_end_penalty(&self) -> Option<f64> {
        Some(10.0)
    }
}

#[test]
fn dead_end_score_by_hand() {
    let config = SearchConfig {
        budget: Budget::iterations(100),
        expand: ExpandTiming::FirstVisit,
        ..SearchConfig::default()
    };
    let mut search = Search::new(DeadEnds, 0, config, 0);
    let result = search.run();
    // Iteration 1: child 0 is a dead end (own return -1) before any other return was seen:
    //   score min(+inf, -1) - 10 = -11.
    // Iteration 2: child 1 is terminal: return -3 (the worst non-dead-end return so far).
    // Iteration 3: child 2 is a dead end, own return -2: score min(-3, -2) - 10 = -13.
    // Then every root child is exhausted and the run stops.
    assert_eq!(result.stats.iterations, 3);
    assert_eq!(result.stats.stop_reason, StopReason::Exhausted);
    assert_eq!(result.stats.dead_ends, 2);
    let tree = search.tree();
    let sums: Vec<f64> = tree
        .children(tree.root())
        .iter()
        .map(|&c| tree.node(c).reward_sum())
        .collect();
    assert_eq!(sums, [-11.0, -3.0, -13.0]);
    assert_eq!(tree.node(tree.root()).reward_sum(), -27.0);
    // Dead-end scores are backed up like returns, so they widen the observed range.
    assert_eq!(search.return_range(), Some((-13.0, -3.0)));
    assert!(result.solution.is_none());
}

/// The root has one action (reward -2) to state 1, which has two actions to terminal states:
/// `0` with reward -1 and `1` with reward -4.
struct Rebase;

impl Domain for Rebase {
    type State = u8;
    type Action = u8;
    fn expand(&mut self, s: &u8, _: usize, _: &mut SearchRng, out: &mut Vec<u8>) {
        match s {
            0 => out.push(0),
            1 => out.extend([0, 1]),
            _ => {}
        }
    }
    fn apply(&self, s: &u8, a: &u8) -> u8 {
        if *s == 0 { 1 } else { 2 + a }
    }
    fn reward(&self, s: &u8, a: &u8) -> f64 {
        match (s, a) {
            (0, _) => -2.0,
            (_, 0) => -1.0,
            _ => -4.0,
        }
    }
    fn is_goal(&self, _: &u8) -> bool {
        false
    }
    fn is_terminal(&self, s: &u8) -> bool {
        *s >= 2
    }
}

#[test]
fn advance_rebases_statistics_by_hand() {
    let config = SearchConfig {
        budget: Budget::iterations(100),
        expand: ExpandTiming::FirstVisit,
        max_rollout_depth: 0,
        ..SearchConfig::default()
    };
    let mut search = Search::new(Rebase, 0, config, 0);
    let result = search.run();
    // Iteration 1: child A (state 1) is created; the rollout of depth 0 returns its path
    //   reward -2. Iteration 2: A's child 0, return -2 - 1 = -3. Iteration 3: A's child 1,
    //   return -2 - 4 = -6. Then everything is exhausted.
    assert_eq!(result.stats.iterations, 3);
    let tree = search.tree();
    let a = tree.children(tree.root())[0];
    let st = *tree.node(a).stats();
    assert_eq!(
        (st.visits, st.sum, st.sum_sq, st.best),
        (3, -11.0, 49.0, -2.0)
    );
    assert_eq!(search.return_range(), Some((-6.0, -2.0)));
    // Advancing to A re-bases every return on A: delta = +2, so the returns become 0, -1, -4:
    //   sum -11 + 3 * 2 = -5; sum_sq 49 + 2 * 2 * (-11) + 3 * 2^2 = 17 = 0 + 1 + 16; best 0.
    search.advance(0).expect("the root's only action");
    let tree = search.tree();
    let st = *tree.node(tree.root()).stats();
    assert_eq!(st.visits, 3);
    close(st.sum, -5.0);
    close(st.sum_sq, 17.0);
    close(st.best, 0.0);
    let kids: Vec<(f64, f64, f64, f64)> = tree
        .children(tree.root())
        .iter()
        .map(|&c| {
            let n = tree.node(c);
            (n.path_reward(), n.reward_sum(), n.reward_sq_sum(), n.best())
        })
        .collect();
    // Child 0: return -3 -> -1 (sum_sq 9 + 2 * 2 * (-3) + 4 = 1); child 1: -6 -> -4 (16).
    assert_eq!(kids, [(-1.0, -1.0, 1.0, -1.0), (-4.0, -4.0, 16.0, -4.0)]);
    assert_eq!(search.return_range(), Some((-4.0, 0.0)));
}

/// Root actions `0` to X (reward 0) and `1` to Y (reward -0.1); X has two terminal children
/// with rewards 0 and -10, Y two with reward -4 each.
struct MeanOrMax;

impl Domain for MeanOrMax {
    type State = u8;
    type Action = u8;
    fn expand(&mut self, s: &u8, _: usize, _: &mut SearchRng, out: &mut Vec<u8>) {
        if *s <= 2 {
            out.extend([0, 1]);
        }
    }
    fn apply(&self, s: &u8, a: &u8) -> u8 {
        if *s == 0 { 1 + a } else { 10 * s + a }
    }
    fn reward(&self, s: &u8, a: &u8) -> f64 {
        match (s, a) {
            (0, 0) => 0.0,
            (0, _) => -0.1,
            (1, 0) => 0.0,
            (1, _) => -10.0,
            _ => -4.0,
        }
    }
    fn is_goal(&self, _: &u8) -> bool {
        false
    }
    fn is_terminal(&self, s: &u8) -> bool {
        *s >= 10
    }
}

/// Visits of the root's children after a run.
fn visits<B: mcts::Backup>(mut s: Search<MeanOrMax, Ucb1, mcts::UniformRollout, B>) -> Vec<u64> {
    s.run();
    let t = s.tree();
    t.children(t.root())
        .iter()
        .map(|&c| t.node(c).visits())
        .collect()
}

fn mean_or_max_config() -> SearchConfig {
    SearchConfig {
        budget: Budget::iterations(5),
        stop: StopMode::Anytime,
        expand: ExpandTiming::FirstVisit,
        max_rollout_depth: 0,
        prune_exhausted: false,
        ..SearchConfig::default()
    }
}

#[test]
fn max_backup_by_hand() {
    // UCB1 with c = 0.01 on range-normalised values. Returns: iteration 1 creates X (rollout
    // of depth 0: 0), iteration 2 creates Y (-0.1). Iteration 3 (N = 2): X normalised 1, Y 0,
    // equal bonus -> X, creating its child 0 (return 0). Iteration 4 (N = 3): X 1 + 0.01 *
    // sqrt(ln 3 / 2) against Y 0 + 0.01 * sqrt(ln 3) -> X, creating its child 1 (return -10);
    // the range is now [-10, 0]. Iteration 5 (N = 4), ln 4 = 1.386294:
    //   mean backup: X mean -10/3 -> 0.666667 + 0.01 * sqrt(1.386294 / 3) = 0.673464;
    //                Y -0.1 -> 0.99 + 0.01 * sqrt(1.386294) = 1.001774 -> Y.
    //   max backup:  X best 0 -> 1 + 0.006798 = 1.006798 > Y 1.001774 -> X.
    let mean = Search::new(MeanOrMax, 0, mean_or_max_config(), 0).with_selection(Ucb1::new(0.01));
    assert_eq!(visits(mean), [3, 2]);
    let max = Search::new(MeanOrMax, 0, mean_or_max_config(), 0)
        .with_selection(Ucb1::new(0.01))
        .with_backup(MaxBackup);
    assert_eq!(visits(max), [4, 1]);
    // The root value under max backup is the best return (0); under mean backup the mean of
    // the five returns.
    let mut max = Search::new(MeanOrMax, 0, mean_or_max_config(), 0)
        .with_selection(Ucb1::new(0.01))
        .with_backup(MaxBackup);
    close(max.run().root_value, 0.0);
    // Mean: 0, -0.1, 0, -10 and, in iteration 5, Y's child 0 (-0.1 - 4): -14.2 / 5.
    let mut mean =
        Search::new(MeanOrMax, 0, mean_or_max_config(), 0).with_selection(Ucb1::new(0.01));
    close(mean.run().root_value, -14.2 / 5.0);
}
