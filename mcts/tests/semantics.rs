//! Behaviour the planner relies on: stop modes, dead ends, expansion timing, child order,
//! re-rooting, export.

use mcts::{Budget, Domain, ExpandTiming, Search, SearchConfig, SearchRng, StopMode, StopReason};

/// A line 0..=goal: action +1 costs 1, action +2 costs 3; state `trap` has no actions.
#[derive(Clone)]
struct Line {
    goal: u32,
    trap: Option<u32>,
    penalty: Option<f64>,
}

impl Domain for Line {
    type State = u32;
    type Action = u32;
    fn expand(&mut self, s: &u32, _d: usize, _rng: &mut SearchRng, out: &mut Vec<u32>) {
        if Some(*s) == self.trap {
            return;
        }
        out.extend([1, 2].into_iter().filter(|a| s + a <= self.goal));
    }
    fn apply(&self, s: &u32, a: &u32) -> u32 {
        s + a
    }
    fn reward(&self, _s: &u32, a: &u32) -> f64 {
        if *a == 1 { -1.0 } else { -3.0 }
    }
    fn is_goal(&self, s: &u32) -> bool {
        *s == self.goal
    }
    fn dead_end_penalty(&self) -> Option<f64> {
        self.penalty
    }
}

fn cfg(iters: u64, stop: StopMode, expand: ExpandTiming) -> SearchConfig {
    SearchConfig {
        budget: Budget {
            iterations: Some(iters),
            time: None,
            nodes: None,
            cancel: None,
        },
        stop,
        max_rollout_depth: 24,
        expand,
        ..SearchConfig::default()
    }
}

#[test]
fn first_goal_stops_at_first_goal_node() {
    let d = Line {
        goal: 3,
        trap: None,
        penalty: None,
    };
    for expand in [ExpandTiming::FirstVisit, ExpandTiming::WhenVisited] {
        let mut s = Search::new(d.clone(), 0, cfg(10_000, StopMode::FirstGoal, expand), 1);
        let r = s.run();
        assert_eq!(r.stats.stop_reason, StopReason::Goal);
        let sol = r.solution.unwrap();
        assert!(sol.in_tree);
        assert_eq!(sol.actions.iter().sum::<u32>(), 3);
        // The goal node is the newest node of the tree.
        let last = mcts::NodeId(s.tree().len() as u32 - 1);
        assert!(s.tree().node(last).is_goal());
        assert_eq!(s.tree().path_to(last), sol.actions);
        assert!(r.stats.iterations < 20);
        // A second run returns at once.
        let r2 = s.run();
        assert_eq!(r2.stats.iterations, 0);
        assert_eq!(r2.solution.unwrap().actions, sol.actions);
    }
}

#[test]
fn anytime_finds_best_and_uses_budget() {
    let d = Line {
        goal: 6,
        trap: None,
        penalty: None,
    };
    let mut config = cfg(300, StopMode::Anytime, ExpandTiming::WhenVisited);
    config.prune_exhausted = false;
    let r = Search::new(d.clone(), 0, config, 5).run();
    assert_eq!(r.stats.iterations, 300);
    assert_eq!(r.stats.stop_reason, StopReason::Iterations);
    assert_eq!(r.solution.unwrap().reward, -6.0); // six +1 steps
}

#[test]
fn rollout_goals_are_recorded_in_anytime() {
    // One iteration with expansion when visited is a rollout from the root; on a line of
    // length 2 every rollout reaches the goal.
    let d = Line {
        goal: 2,
        trap: None,
        penalty: None,
    };
    let r = Search::new(
        d.clone(),
        0,
        cfg(1, StopMode::Anytime, ExpandTiming::WhenVisited),
        9,
    )
    .run();
    let sol = r.solution.unwrap();
    assert!(!sol.in_tree);
    assert_eq!(sol.actions.iter().sum::<u32>(), 2);
    assert_eq!(r.stats.nodes, 1);
}

#[test]
fn expansion_timing() {
    let d = Line {
        goal: 5,
        trap: None,
        penalty: None,
    };
    // When visited: the first iteration only rolls out from the root.
    let mut s = Search::new(
        d.clone(),
        0,
        cfg(1, StopMode::Anytime, ExpandTiming::WhenVisited),
        0,
    );
    let r = s.run();
    assert_eq!(r.stats.expansions, 0);
    assert!(!s.tree().node(s.tree().root()).is_expanded());
    s.step();
    assert_eq!(s.tree().len(), 2);
    let c = s.tree().children(s.tree().root())[0];
    assert!(!s.tree().node(c).is_expanded());
    // First visit: the root and every created node are expanded at once.
    let mut s = Search::new(
        d.clone(),
        0,
        cfg(2, StopMode::Anytime, ExpandTiming::FirstVisit),
        0,
    );
    let r = s.run();
    assert_eq!(r.stats.expansions, 3);
    assert_eq!(s.tree().len(), 3);
    // Unvisited children are tried first, in expansion order.
    let kids: Vec<u32> = s
        .tree()
        .children(s.tree().root())
        .iter()
        .map(|&c| *s.tree().action(c).unwrap())
        .collect();
    assert_eq!(kids, vec![1, 2]);
}

#[test]
fn dead_ends_are_scored_and_never_selected_again() {
    // Line with a trap at 1: the +1 first move is a dead end.
    let d = Line {
        goal: 4,
        trap: Some(1),
        penalty: Some(5.0),
    };
    for expand in [ExpandTiming::FirstVisit, ExpandTiming::WhenVisited] {
        let mut config = cfg(200, StopMode::Anytime, expand);
        config.prune_exhausted = false;
        let mut s = Search::new(d.clone(), 0, config, 3);
        let r = s.run();
        let t = s.tree();
        let trap = t.children(t.root())[0];
        assert_eq!(*t.action(trap).unwrap(), 1);
        assert!(t.node(trap).is_dead_end());
        assert!(t.node(trap).visits() <= 2, "dead end selected again");
        // Its score is below every other return seen.
        let other = t.children(t.root())[1];
        assert!(t.node(trap).best() < t.node(other).best());
        assert!(r.stats.dead_ends >= 1);
        assert_eq!(r.solution.unwrap().actions[0], 2);
    }
}

#[test]
fn exhausted_tree_stops_early() {
    let d = Line {
        goal: 4,
        trap: None,
        penalty: None,
    };
    let r = Search::new(
        d.clone(),
        0,
        cfg(10_000, StopMode::Anytime, ExpandTiming::WhenVisited),
        0,
    )
    .run();
    assert_eq!(r.stats.stop_reason, StopReason::Exhausted);
    assert_eq!(r.solution.unwrap().reward, -4.0);
}

#[test]
fn all_dead_root_is_exhausted() {
    let d = Line {
        goal: 3,
        trap: Some(0),
        penalty: Some(1.0),
    };
    let r = Search::new(
        d.clone(),
        0,
        cfg(100, StopMode::FirstGoal, ExpandTiming::WhenVisited),
        0,
    )
    .run();
    assert_eq!(r.stats.stop_reason, StopReason::Exhausted);
    assert!(r.solution.is_none());
}

#[test]
fn root_goal_gives_empty_solution() {
    let d = Line {
        goal: 0,
        trap: None,
        penalty: None,
    };
    let r = Search::new(
        d.clone(),
        0,
        cfg(100, StopMode::FirstGoal, ExpandTiming::WhenVisited),
        0,
    )
    .run();
    assert_eq!(r.stats.stop_reason, StopReason::RootTerminal);
    assert_eq!(r.solution.unwrap().actions, Vec::<u32>::new());
}

#[test]
fn advance_keeps_subtree_and_solution() {
    let d = Line {
        goal: 8,
        trap: None,
        penalty: None,
    };
    let mut config = cfg(400, StopMode::Anytime, ExpandTiming::WhenVisited);
    config.prune_exhausted = false;
    let mut s = Search::new(d.clone(), 0, config, 11);
    let r = s.run();
    let sol = r.solution.unwrap();
    let first = sol.actions[0];
    let idx = s
        .tree()
        .actions(s.tree().root())
        .iter()
        .position(|&a| a == first)
        .unwrap();
    let old_child = s.tree().children(s.tree().root())[idx];
    let visits = s.tree().node(old_child).visits();
    let mut size = 0;
    let mut stack = vec![old_child];
    while let Some(n) = stack.pop() {
        size += 1;
        stack.extend_from_slice(s.tree().children(n));
    }
    assert!(s.advance(idx).is_some());
    let t = s.tree();
    assert_eq!(t.len(), size);
    assert_eq!(*t.node(t.root()).state(), first);
    assert_eq!(t.node(t.root()).visits(), visits);
    let kept = s.best_solution().unwrap();
    assert_eq!(kept.actions, sol.actions[1..].to_vec());
    let step = d.reward(&0, &first);
    assert_eq!(kept.reward, sol.reward - step);
    let r2 = s.run();
    assert!(r2.solution.unwrap().reward >= kept.reward);
}

#[test]
fn export_dot_and_json() {
    let d = Line {
        goal: 4,
        trap: Some(1),
        penalty: Some(1.0),
    };
    let mut s = Search::new(
        d.clone(),
        0,
        cfg(50, StopMode::Anytime, ExpandTiming::FirstVisit),
        0,
    );
    s.run();
    let dot = s.tree().to_dot(2, |a| format!("+{a}"));
    assert!(dot.starts_with("digraph"));
    assert!(dot.contains("n0 -> n1 [label=\"+1\"]"));
    assert!(dot.contains("grey80"));
    let json = s.tree().to_json(1, |a| a.to_string());
    assert_eq!(json["id"], 0);
    assert_eq!(json["children"][0]["action"], "1");
    assert_eq!(json["children"][0]["dead_end"], true);
    assert!(
        json["children"][0]["children"]
            .as_array()
            .unwrap()
            .is_empty()
    );
    let text = serde_json::to_string(&json).unwrap();
    assert!(text.contains("\"visits\""));
}

#[test]
fn same_seed_identical_result() {
    let d = Line {
        goal: 12,
        trap: None,
        penalty: None,
    };
    let mut config = cfg(60, StopMode::Anytime, ExpandTiming::WhenVisited);
    config.prune_exhausted = false;
    let a = Search::new(d.clone(), 0, config.clone(), 1).run();
    let mut b = Search::new(d.clone(), 0, config, 1).run();
    b.stats.elapsed = a.stats.elapsed;
    assert_eq!(a, b);
}

#[test]
fn cancel_flag_stops_a_run_without_limits() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::time::{Duration, Instant};
    let d = Line {
        goal: 1_000_000_000,
        trap: None,
        penalty: None,
    };
    // Already set: the run stops before its first iteration.
    let flag = Arc::new(AtomicBool::new(true));
    let mut config = cfg(0, StopMode::Anytime, ExpandTiming::WhenVisited);
    config.budget = Budget {
        iterations: None,
        time: None,
        nodes: None,
        cancel: Some(Arc::clone(&flag)),
    };
    let r = Search::new(d.clone(), 0, config.clone(), 1).run();
    assert_eq!(r.stats.stop_reason, StopReason::Cancelled);
    assert_eq!(r.stats.iterations, 0);
    // Set from another thread while a run without any limit is going: it returns.
    flag.store(false, Ordering::Relaxed);
    let setter = {
        let flag = Arc::clone(&flag);
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(50));
            flag.store(true, Ordering::Relaxed);
            Instant::now()
        })
    };
    let r = Search::new(d.clone(), 0, config, 1).run();
    let returned = Instant::now();
    let set = setter.join().unwrap();
    assert_eq!(r.stats.stop_reason, StopReason::Cancelled);
    assert!(r.stats.iterations > 0);
    eprintln!(
        "returned {:?} after the request",
        returned.saturating_duration_since(set)
    );
}
