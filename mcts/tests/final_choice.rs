//! The final choice at the root (`SearchResult::best_action`, `SearchConfig::final_choice`) and
//! the issue-14 regressions around it.

use mcts::{
    Budget, Domain, FinalChoice, MaxBackup, Puct, Search, SearchConfig, SearchRng, StopMode,
};

/// Root `0` has two actions: `0` leads to a large subtree (from 1000 reach 1030 with steps of
/// +1, +2 or +3, each costing 1: the best goal path through it returns -1 - 10 = -11), and `1`
/// reaches the goal at once (return -1, the optimum). With pruning the solved child `1` is never
/// selected again after its one visit, while child `0` takes every other iteration.
struct TwoWays;

impl Domain for TwoWays {
    type State = u32;
    type Action = u32;

    fn expand(&mut self, s: &u32, _depth: usize, _rng: &mut SearchRng, out: &mut Vec<u32>) {
        match *s {
            0 => out.extend([0, 1]),
            1 => {}
            s => out.extend([1, 2, 3].into_iter().filter(|d| s + d <= 1030)),
        }
    }
    fn apply(&self, s: &u32, a: &u32) -> u32 {
        match (*s, *a) {
            (0, 0) => 1000,
            (0, _) => 1,
            (s, a) => s + a,
        }
    }
    fn reward(&self, _s: &u32, _a: &u32) -> f64 {
        -1.0
    }
    fn is_goal(&self, s: &u32) -> bool {
        *s == 1 || *s == 1030
    }
}

fn config(final_choice: FinalChoice) -> SearchConfig {
    SearchConfig {
        budget: Budget::iterations(500),
        stop: StopMode::Anytime,
        max_rollout_depth: 40,
        final_choice,
        ..SearchConfig::default()
    }
}

#[test]
fn default_final_choice_agrees_with_the_solution() {
    let mut search = Search::new(TwoWays, 0, config(FinalChoice::default()), 3);
    let result = search.run();
    let solution = result.solution.clone().expect("the goal next to the root");
    assert_eq!(solution.actions, vec![1]);
    assert_eq!(solution.reward, -1.0);
    // The scenario of the bug: the optimal child has 1 visit, the other one all the rest.
    let tree = search.tree();
    let kids = tree.children(tree.root());
    assert_eq!(tree.node(kids[1]).visits(), 1);
    assert!(
        tree.node(kids[0]).visits() >= 490,
        "{}",
        tree.node(kids[0]).visits()
    );
    // Before the fix, best_action was the most visited child, 0.
    assert_eq!(result.best_action, Some(1));
}

#[test]
fn each_final_choice_rule() {
    let pick = |rule: FinalChoice| Search::new(TwoWays, 0, config(rule), 3).run().best_action;
    // Most visits: the big subtree, whatever the returns.
    assert_eq!(pick(FinalChoice::MostVisits), Some(0));
    // Best value (mean backup): child 1 has mean -1, child 0 a mean below -11.
    assert_eq!(pick(FinalChoice::BestValue), Some(1));
    // Proven best: child 1 is solved (a goal, terminal, evaluated) with return -1, and no
    // return through child 0 is better.
    assert_eq!(pick(FinalChoice::ProvenBest), Some(1));
    assert_eq!(pick(FinalChoice::Solution), Some(1));
}

#[test]
fn without_pruning_most_visits_is_the_fallback_of_proven_best() {
    // Without pruning the solved child is revisited and wins the visits too.
    let cfg = SearchConfig {
        prune_exhausted: false,
        ..config(FinalChoice::ProvenBest)
    };
    let result = Search::new(TwoWays, 0, cfg, 3).run();
    assert_eq!(result.best_action, Some(1));
}

#[test]
fn max_backup_best_value() {
    let result = Search::new(TwoWays, 0, config(FinalChoice::BestValue), 5)
        .with_backup(MaxBackup)
        .run();
    assert_eq!(result.best_action, Some(1));
}

#[test]
fn switching_to_puct_after_a_run_does_not_panic() {
    // Bug 2: priors were only stored while a prior-using policy was active, so the first
    // PUCT selection after a UCB1-Tuned run indexed past the end of the prior pool.
    let mut search = Search::new(TwoWays, 0, config(FinalChoice::default()), 1);
    let first = search.run();
    assert_eq!(first.stats.iterations, 500);
    let mut search = search.with_selection(Puct::default());
    let second = search.run();
    assert!(second.stats.iterations > 0);
    assert_eq!(second.solution.map(|s| s.reward), Some(-1.0));
    // Every stored edge has a prior, and the root's sum to 1.
    let tree = search.tree();
    let root_kids = tree.children(tree.root());
    let sum: f64 = root_kids
        .iter()
        .map(|&c| tree.prior(c).expect("a prior"))
        .sum();
    assert!((sum - 1.0).abs() < 1e-12, "{sum}");
    for id in tree.ids().skip(1) {
        assert!(tree.prior(id).is_some());
    }
}
