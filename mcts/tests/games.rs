//! Two-player search, MCTS-Solver, transpositions, and the defects found when the engine was
//! used from outside (re-rooting, panics in parallel search, trait bounds, export, seeding).

use std::cell::Cell;
use std::sync::mpsc;
use std::time::Duration;

use mcts::rand::SeedableRng;
use mcts::{
    Budget, Domain, ExpandTiming, FinalChoice, Game, GameDomain, MaxBackup, MeanBackup,
    ParallelSearch, Player, ProgressiveWidening, Proof, Puct, Search, SearchConfig, SearchRng,
    StopMode, StopReason, Tree, Ucb1, Ucb1Tuned,
};

/// Nim with one heap: take 1 or 2 stones, whoever takes the last one wins. The player to move
/// loses exactly when the heap is a multiple of 3 (hand-checked: 0 lost, 1 and 2 won by taking
/// all, 3 lost since both moves leave a won heap, and so on).
#[derive(Debug, Clone, Copy)]
struct Nim;

impl Game for Nim {
    type State = (u32, Player);
    type Action = u32;
    fn to_move(&self, s: &(u32, Player)) -> Player {
        s.1
    }
    fn legal_actions(&mut self, s: &(u32, Player), out: &mut Vec<u32>) {
        out.extend((1..=2).filter(|&k| k <= s.0));
    }
    fn apply(&self, s: &(u32, Player), k: &u32) -> (u32, Player) {
        (s.0 - k, s.1.other())
    }
    fn outcome(&self, s: &(u32, Player)) -> Option<f64> {
        (s.0 == 0).then_some(-1.0)
    }
}

fn game_config(iterations: u64) -> SearchConfig {
    SearchConfig {
        budget: Budget::iterations(iterations),
        ..SearchConfig::default()
    }
}

#[test]
fn the_solver_proves_nim_positions_for_either_player() {
    for heap in 1..=10u32 {
        for first in [Player::First, Player::Second] {
            let mut s = Search::new(GameDomain(Nim), (heap, first), game_config(20_000), 1);
            let r = s.run();
            let want = if heap % 3 == 0 {
                Proof::Loss
            } else {
                Proof::Win
            };
            assert_eq!(s.root_proof(), Some(want), "heap {heap}, {first:?} to move");
            assert_eq!(r.stats.stop_reason, StopReason::Proven);
            if want == Proof::Win {
                // The winning move leaves a multiple of 3.
                assert_eq!((heap - r.best_action.unwrap()) % 3, 0, "heap {heap}");
            }
        }
    }
}

#[test]
fn values_are_for_the_player_to_move_under_every_policy_and_backup() {
    // Without the solver, at heap 4 (and 5) only one move wins: 4 - 1 and 5 - 2 leave 3.
    for heap in [4u32, 5, 7, 8] {
        let want = heap % 3;
        let config = SearchConfig {
            solver: false,
            ..game_config(3000)
        };
        let root = (heap, Player::Second);
        let new = || Search::new(GameDomain(Nim), root, config.clone(), 3);
        let picks = [
            new().with_selection(Ucb1Tuned::new(1.0)).run().best_action,
            new().with_selection(Ucb1::new(1.0)).run().best_action,
            new().with_selection(Puct::default()).run().best_action,
            new()
                .with_selection(Ucb1::new(1.0))
                .with_backup(MaxBackup)
                .run()
                .best_action,
            new()
                .with_selection(Puct::default())
                .with_backup(MaxBackup)
                .run()
                .best_action,
            new().with_backup(MeanBackup).run().best_action,
        ];
        for (i, p) in picks.iter().enumerate() {
            assert_eq!(*p, Some(want), "heap {heap}, policy {i}");
        }
    }
}

#[test]
fn max_backup_is_minimax() {
    // Heap 3, solver off: both moves lose against best play, so the root's negamax value for
    // the player to move is -1 once the tree is enumerated; its mean is higher (random replies).
    let config = SearchConfig {
        solver: false,
        ..game_config(2000)
    };
    let r = Search::new(GameDomain(Nim), (3, Player::First), config.clone(), 5)
        .with_backup(MaxBackup)
        .run();
    assert_eq!(r.root_value, -1.0);
    let mean = Search::new(GameDomain(Nim), (3, Player::First), config, 5).run();
    assert!(mean.root_value > -1.0, "{}", mean.root_value);
    // Heap 4: a win (take 1).
    let r = Search::new(
        GameDomain(Nim),
        (4, Player::First),
        SearchConfig {
            solver: false,
            ..game_config(2000)
        },
        5,
    )
    .with_backup(MaxBackup)
    .run();
    assert_eq!(r.root_value, 1.0);
}

#[test]
fn the_final_choice_takes_a_proven_win_and_avoids_proven_losses() {
    // Heap 4: taking 2 leaves 2, a proven win for the opponent.
    let mut s = Search::new(GameDomain(Nim), (4, Player::First), game_config(20_000), 2);
    s.run();
    for rule in [
        FinalChoice::Solution,
        FinalChoice::MostVisits,
        FinalChoice::BestValue,
        FinalChoice::ProvenBest,
    ] {
        assert_eq!(s.final_action(rule), Some(1), "{rule:?}");
    }
    let tree = s.tree();
    let kids = tree.children(tree.root());
    assert_eq!(tree.node(kids[0]).proof(), Some(Proof::Loss)); // heap 3, opponent to move
    assert_eq!(tree.node(kids[1]).proof(), Some(Proof::Win)); // heap 2, opponent to move
}

#[test]
fn widening_proves_only_wins() {
    let config = SearchConfig {
        widening: Some(ProgressiveWidening { k: 1.0, alpha: 0.5 }),
        ..game_config(5000)
    };
    // Heap 3 is lost, but a node under widening proves no loss: the root stays unproven.
    let mut s = Search::new(GameDomain(Nim), (3, Player::First), config.clone(), 1);
    let r = s.run();
    assert_eq!(s.root_proof(), None);
    assert_eq!(r.stats.stop_reason, StopReason::Iterations);
    // Heap 1 is won: a win needs one child proven lost for its mover (here the terminal one).
    let mut s = Search::new(GameDomain(Nim), (1, Player::First), config, 1);
    s.run();
    assert_eq!(s.root_proof(), Some(Proof::Win));
}

#[test]
#[should_panic(expected = "FirstGoal does not apply")]
fn first_goal_is_refused_for_games() {
    let config = SearchConfig {
        stop: StopMode::FirstGoal,
        ..game_config(10)
    };
    let _ = Search::new(GameDomain(Nim), (3, Player::First), config, 0);
}

/// A walk on a 4x4 grid from (0, 0) to (3, 3), steps right or up (cost 1) or back left
/// (cost 1): many move orders reach each cell, and left steps make cycles.
#[derive(Debug, Clone, Copy)]
struct Grid;

impl Domain for Grid {
    type State = (u8, u8);
    type Action = u8;
    fn expand(&mut self, s: &(u8, u8), _: usize, _: &mut SearchRng, out: &mut Vec<u8>) {
        if s.0 < 3 {
            out.push(0);
        }
        if s.1 < 3 {
            out.push(1);
        }
        if s.0 > 0 {
            out.push(2);
        }
    }
    fn apply(&self, s: &(u8, u8), a: &u8) -> (u8, u8) {
        match a {
            0 => (s.0 + 1, s.1),
            1 => (s.0, s.1 + 1),
            _ => (s.0 - 1, s.1),
        }
    }
    fn reward(&self, _: &(u8, u8), _: &u8) -> f64 {
        -1.0
    }
    fn is_goal(&self, s: &(u8, u8)) -> bool {
        *s == (3, 3)
    }
    fn key(&self, s: &(u8, u8)) -> Option<u64> {
        Some(u64::from(s.0) * 4 + u64::from(s.1))
    }
}

fn keyed(iterations: u64) -> SearchConfig {
    SearchConfig {
        budget: Budget::iterations(iterations),
        max_rollout_depth: 12,
        transpositions: true,
        ..SearchConfig::default()
    }
}

/// Every node of `tree` with its key, own statistics and path reward.
fn keyed_nodes<S, A>(tree: &Tree<S, A>) -> Vec<(mcts::NodeId, u64)> {
    tree.ids()
        .filter_map(|id| tree.key(id).map(|k| (id, k)))
        .collect()
}

#[test]
fn equal_keys_share_one_entry_of_returns_below_the_node() {
    let mut s = Search::new(Grid, (0, 0), keyed(3000), 4);
    let r = s.run();
    assert_eq!(r.solution.unwrap().reward, -6.0);
    let tree = s.tree();
    let nodes = keyed_nodes(tree);
    assert_eq!(nodes.len(), tree.len(), "every grid state has a key");
    let mut shared_somewhere = false;
    for &(a, ka) in &nodes {
        let na = tree.node(a);
        if na.is_repetition() {
            continue;
        }
        let same: Vec<_> = nodes
            .iter()
            .filter(|&&(b, kb)| kb == ka && !tree.node(b).is_repetition())
            .map(|&(b, _)| b)
            .collect();
        shared_somewhere |= same.len() > 1;
        // The entry holds every return backed up through a node of that key, measured from
        // the node: its visits are the nodes' own visits summed, its sum their sums less
        // visits times path reward.
        let visits: u64 = same.iter().map(|&b| tree.node(b).visits()).sum();
        let below: f64 = same
            .iter()
            .map(|&b| {
                let n = tree.node(b);
                n.reward_sum() - n.visits() as f64 * n.path_reward()
            })
            .sum();
        let st = tree.selection_stats(a);
        assert_eq!(st.visits, visits, "node {a:?}");
        // Read back for `a`, it is re-based on `a`'s path reward.
        let want = below + visits as f64 * na.path_reward();
        assert!(
            (st.sum - want).abs() < 1e-6,
            "node {a:?}: {} vs {want}",
            st.sum
        );
        for &b in &same {
            let sb = tree.selection_stats(b);
            assert_eq!(sb.visits, st.visits);
            let (ma, mb) = (
                st.mean() - na.path_reward(),
                sb.mean() - tree.node(b).path_reward(),
            );
            assert!((ma - mb).abs() < 1e-9);
        }
    }
    assert!(shared_somewhere, "some cell is reached by two move orders");
}

#[test]
fn repetitions_are_not_expanded() {
    let mut s = Search::new(Grid, (0, 0), keyed(3000), 9);
    s.run();
    let tree = s.tree();
    let mut repetitions = 0;
    for id in tree.ids() {
        let mut ancestors = Vec::new();
        let mut cur = tree.parent(id);
        while let Some(p) = cur {
            ancestors.push(tree.key(p));
            cur = tree.parent(p);
        }
        let repeats = ancestors.contains(&tree.key(id));
        assert_eq!(tree.node(id).is_repetition(), repeats, "{id:?}");
        if repeats {
            repetitions += 1;
            assert!(!tree.node(id).is_expanded());
            assert_eq!(tree.node(id).num_children(), 0);
        }
    }
    assert!(repetitions > 0, "stepping left repeats a cell");
    // Without transpositions the left steps grow the tree with repeated cells.
    let mut plain = Search::new(
        Grid,
        (0, 0),
        SearchConfig {
            transpositions: false,
            ..keyed(3000)
        },
        9,
    );
    plain.run();
    let t = plain.tree();
    assert!(
        t.ids()
            .all(|id| t.key(id).is_none() && !t.node(id).is_repetition())
    );
}

/// A two-player walk: from 0 the first player must go to 1; at 1 the second player goes back
/// to 0 (a repetition) or to 2, a drawn end.
#[derive(Debug, Clone, Copy)]
struct Loop;

impl Game for Loop {
    type State = (u8, Player);
    type Action = u8;
    fn to_move(&self, s: &(u8, Player)) -> Player {
        s.1
    }
    fn legal_actions(&mut self, s: &(u8, Player), out: &mut Vec<u8>) {
        match s.0 {
            0 => out.push(1),
            _ => out.extend([0, 2]),
        }
    }
    fn apply(&self, s: &(u8, Player), a: &u8) -> (u8, Player) {
        (*a, s.1.other())
    }
    fn outcome(&self, s: &(u8, Player)) -> Option<f64> {
        (s.0 == 2).then_some(0.0)
    }
    fn key(&self, s: &(u8, Player)) -> Option<u64> {
        Some(u64::from(s.0) * 2 + u64::from(s.1 == Player::Second))
    }
}

#[test]
fn nothing_is_proven_through_a_repetition() {
    let config = SearchConfig {
        transpositions: true,
        max_rollout_depth: 20,
        ..game_config(500)
    };
    let mut s = Search::new(GameDomain(Loop), (0, Player::First), config, 1);
    let r = s.run();
    let tree = s.tree();
    let node1 = tree.children(tree.root())[0];
    let kids = tree.children(node1);
    assert_eq!(kids.len(), 2);
    assert!(tree.node(kids[0]).is_repetition());
    assert_eq!(tree.node(kids[1]).proof(), Some(Proof::Draw));
    // Node 1 has every child, one of them a proven draw, but the repetition blocks the proof.
    assert_eq!(tree.node(node1).proof(), None);
    assert_eq!(s.root_proof(), None);
    assert_eq!(r.stats.stop_reason, StopReason::Iterations);
}

/// Reach 2 from 0 with +1 steps: the first iteration's rollout from the root reaches the goal.
#[derive(Debug, Clone, Copy)]
struct Two;

impl Domain for Two {
    type State = u32;
    type Action = u32;
    fn expand(&mut self, s: &u32, _: usize, _: &mut SearchRng, out: &mut Vec<u32>) {
        if *s < 2 {
            out.push(1);
        }
    }
    fn apply(&self, s: &u32, a: &u32) -> u32 {
        s + a
    }
    fn reward(&self, _: &u32, _: &u32) -> f64 {
        -1.0
    }
    fn is_goal(&self, s: &u32) -> bool {
        *s == 2
    }
}

#[test]
fn advance_keeps_a_rollout_solution_through_the_committed_action() {
    let mut s = Search::new(Two, 0, game_config(1), 0);
    let r = s.run();
    let sol = r.solution.unwrap();
    assert!(!sol.in_tree);
    assert_eq!((sol.actions, sol.reward), (vec![1, 1], -2.0));
    s.advance(0).unwrap();
    let kept = s
        .best_solution()
        .expect("the rollout's path goes through the new root");
    assert_eq!((kept.actions, kept.reward), (vec![1], -1.0));
}

/// From the root, action 0 (cost 1) or 1 (cost 2), then one step (cost 1) to the goal.
#[derive(Debug, Clone, Copy)]
struct Fork;

impl Domain for Fork {
    type State = (u8, u8);
    type Action = u8;
    fn expand(&mut self, s: &(u8, u8), _: usize, _: &mut SearchRng, out: &mut Vec<u8>) {
        match s.0 {
            0 => out.extend([0, 1]),
            1 => out.push(0),
            _ => {}
        }
    }
    fn apply(&self, s: &(u8, u8), a: &u8) -> (u8, u8) {
        (s.0 + 1, if s.0 == 0 { *a } else { s.1 })
    }
    fn reward(&self, s: &(u8, u8), a: &u8) -> f64 {
        if s.0 == 0 { -1.0 - f64::from(*a) } else { -1.0 }
    }
    fn is_goal(&self, s: &(u8, u8)) -> bool {
        s.0 == 2
    }
}

#[test]
fn advance_keeps_the_goals_of_the_subtree_it_keeps() {
    let mut s = Search::new(Fork, (0, 0), game_config(100), 0);
    let r = s.run();
    assert_eq!(r.stats.stop_reason, StopReason::Exhausted);
    assert_eq!(r.solution.unwrap().reward, -2.0);
    // Commit the worse branch: its goal node (one step, cost 1) is the solution now.
    s.advance(1).unwrap();
    let kept = s
        .best_solution()
        .expect("the kept subtree holds a goal node");
    assert_eq!(
        (kept.actions, kept.reward, kept.in_tree),
        (vec![0], -1.0, true)
    );
    assert_eq!(s.final_action(FinalChoice::Solution), Some(0));
}

/// A domain that panics in its third expansion of tree 1 (its clones count their own calls).
#[derive(Debug, Clone)]
struct Faulty {
    calls: u32,
    tree: Option<u64>,
}

impl Domain for Faulty {
    type State = u32;
    type Action = u32;
    fn expand(&mut self, s: &u32, _: usize, rng: &mut SearchRng, out: &mut Vec<u32>) {
        self.calls += 1;
        // The tree RNG's first draw tells the trees apart.
        let id = *self
            .tree
            .get_or_insert_with(|| mcts::rand::Rng::next_u64(rng) % 2);
        if id == 1 && self.calls == 3 {
            panic!("domain failure");
        }
        if *s < 50 {
            out.extend([1, 2]);
        }
    }
    fn apply(&self, s: &u32, a: &u32) -> u32 {
        s + a
    }
    fn is_goal(&self, s: &u32) -> bool {
        *s == 1000
    }
}

#[test]
fn a_panic_in_parallel_search_reaches_the_caller() {
    for run_until_goal in [true, false] {
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let r = std::panic::catch_unwind(|| {
                let config = SearchConfig {
                    expand: ExpandTiming::FirstVisit,
                    ..game_config(4000)
                };
                let p = ParallelSearch::new(
                    Faulty {
                        calls: 0,
                        tree: None,
                    },
                    0,
                    config,
                    3,
                    4,
                );
                if run_until_goal {
                    p.run_until_goal(4).winner
                } else {
                    p.run().winner
                }
            });
            let _ = tx.send(r.is_err());
        });
        let panicked = rx
            .recv_timeout(Duration::from_secs(120))
            .expect("the parallel search returns (no hang)");
        assert!(panicked, "run_until_goal: {run_until_goal}");
    }
}

/// A domain that is `Clone + Send` but not `Sync` (a `Cell`).
#[derive(Debug, Clone)]
struct Counting(Cell<u64>);

impl Domain for Counting {
    type State = u32;
    type Action = u32;
    fn expand(&mut self, s: &u32, _: usize, _: &mut SearchRng, out: &mut Vec<u32>) {
        self.0.set(self.0.get() + 1);
        if *s < 6 {
            out.extend([1, 2]);
        }
    }
    fn apply(&self, s: &u32, a: &u32) -> u32 {
        s + a
    }
    fn reward(&self, _: &u32, _: &u32) -> f64 {
        -1.0
    }
    fn is_goal(&self, s: &u32) -> bool {
        *s == 6
    }
}

#[test]
fn parallel_search_needs_clone_and_send_only() {
    let p = ParallelSearch::new(Counting(Cell::new(0)), 0, game_config(400), 1, 3);
    assert_eq!(p.run().result.solution.unwrap().reward, -3.0);
    let r = p.run_until_goal(8);
    assert_eq!(r.result.solution.unwrap().reward, -3.0);
}

#[test]
fn the_json_export_carries_priors_keys_flags_and_proofs() {
    let config = SearchConfig {
        transpositions: true,
        ..game_config(20_000)
    };
    let mut s =
        Search::new(GameDomain(Nim), (4, Player::First), config, 1).with_selection(Puct::default());
    s.run();
    let json = s.tree().to_json(2, |a| a.to_string());
    assert_eq!(json["proven"], "win");
    assert_eq!(json["prior"], serde_json::Value::Null);
    let kids = json["children"].as_array().unwrap();
    assert_eq!(kids[0]["action"], "1");
    assert_eq!(kids[0]["prior"], 0.5);
    assert_eq!(kids[0]["proven"], "loss");
    assert_eq!(kids[0]["exhausted"], false, "proven, not exhausted");
    assert_eq!(kids[0]["terminal"], false);
    assert_eq!(kids[0]["repetition"], false);
    assert!(kids[0]["key"].is_null(), "Nim gives no keys");
    // Grid keys.
    let mut g = Search::new(Grid, (0, 0), keyed(200), 1);
    g.run();
    let json = g.tree().to_json(1, |a| a.to_string());
    assert_eq!(json["key"], 0);
    assert!(json["shared"]["visits"].as_u64().unwrap() > 0);
    assert_eq!(json["children"][0]["key"], 4);
}

#[test]
fn seeding_needs_no_rand_dependency() {
    let mut a = mcts::seeded_rng(11);
    let mut b = SearchRng::seed_from_u64(11);
    assert_eq!(
        mcts::rand::Rng::next_u64(&mut a),
        mcts::rand::Rng::next_u64(&mut b)
    );
}

#[test]
fn after_advance_a_game_root_is_valued_for_its_own_mover() {
    let config = SearchConfig {
        solver: false,
        ..game_config(3000)
    };
    let mut s = Search::new(GameDomain(Nim), (4, Player::First), config, 2);
    assert!(s.run().root_value > 0.0, "heap 4 is won for its mover");
    // Take 1: heap 3 with the second player to move, lost for them.
    s.advance(0).unwrap();
    assert_eq!(*s.root_state(), (3, Player::Second));
    assert!(s.run().root_value < 0.0, "heap 3 is lost for its mover");
    assert_eq!(s.run().best_action.map(|k| k <= 2), Some(true));
}
