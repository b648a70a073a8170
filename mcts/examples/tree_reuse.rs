//! Tree reuse with [`Search::advance`]: plan one move at a time (as a robot or a game player
//! does), commit the move the search recommends and keep the subtree below it for the next
//! decision, with statistics re-based on the new root.
//!
//! ```sh
//! cargo run --release -p msmcts-engine --example tree_reuse
//! ```

use mcts::{Budget, Domain, Search, SearchConfig, SearchRng, StopMode};

/// Walk from 0 to 20 with steps of +1, +2 or +5, each costing 1 (reward -1); stepping on a
/// multiple of 7 costs 5 more. The cheapest walk is four steps of +5 (cost 4).
pub struct Walk;

impl Domain for Walk {
    type State = u32;
    type Action = u32;
    fn expand(&mut self, s: &u32, _depth: usize, _rng: &mut SearchRng, out: &mut Vec<u32>) {
        out.extend([1, 2, 5].into_iter().filter(|d| s + d <= 20));
    }
    fn apply(&self, s: &u32, step: &u32) -> u32 {
        s + step
    }
    fn reward(&self, s: &u32, step: &u32) -> f64 {
        if (s + step) % 7 == 0 { -6.0 } else { -1.0 }
    }
    fn is_goal(&self, s: &u32) -> bool {
        *s == 20
    }
}

/// One committed move: the step, the nodes kept for the next decision, and their visits.
pub struct Move {
    pub step: u32,
    pub kept_nodes: usize,
    pub kept_visits: u64,
}

/// Plans with `iterations` per decision until the goal; returns the moves.
pub fn demo(iterations: u64) -> Vec<Move> {
    let config = SearchConfig {
        budget: Budget::iterations(iterations),
        stop: StopMode::Anytime,
        max_rollout_depth: 30,
        ..SearchConfig::default()
    };
    let mut search = Search::new(Walk, 0, config, 3);
    let mut moves = Vec::new();
    while !search.domain().is_goal(search.root_state()) {
        let result = search.run();
        let Some(step) = result.best_action else {
            break;
        };
        let root = search.tree().root();
        let index = search
            .tree()
            .actions(root)
            .iter()
            .position(|a| *a == step)
            .expect("the recommended step is a root action");
        search.advance(index).expect("a legal step");
        let tree = search.tree();
        moves.push(Move {
            step,
            kept_nodes: tree.len(),
            kept_visits: tree.node(tree.root()).visits(),
        });
    }
    moves
}

pub fn main() {
    let moves = demo(400);
    let mut at = 0;
    let mut cost = 0.0;
    for m in &moves {
        cost -= Walk.reward(&at, &m.step);
        at += m.step;
        println!(
            "step +{} to {at:2}: kept {} nodes with {} visits for the next decision",
            m.step, m.kept_nodes, m.kept_visits
        );
    }
    println!("reached {at} in {} steps, cost {cost}", moves.len());
}
