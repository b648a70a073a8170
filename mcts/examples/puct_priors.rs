//! PUCT with priors ([`Puct`]): a combination lock where a good prior (a policy network, a
//! heuristic) points at the right action finds the goal in a fraction of the iterations that
//! uniform priors need, because PUCT's first-play urgency lets unvisited children wait while a
//! strongly favoured one is explored. Root Dirichlet noise is optional.
//!
//! ```sh
//! cargo run --release -p msmcts-engine --example puct_priors
//! ```

use mcts::{Budget, Domain, ExpandTiming, Puct, Search, SearchConfig, SearchRng, StopMode};

/// 8 levels of 8 actions; at level `d` only action `(5 d + 3) mod 8` goes on, every other one
/// ends the path. The goal (terminal reward 1) is the end of the right path.
pub struct Lock {
    /// The prior of the right action (`None`: uniform priors).
    pub hint: Option<f64>,
}

pub const LEVELS: u32 = 8;

fn right(level: u32) -> u32 {
    (5 * level + 3) % 8
}

impl Domain for Lock {
    /// `(level, still on the right path)`.
    type State = (u32, bool);
    type Action = u32;
    fn expand(&mut self, s: &(u32, bool), _: usize, _: &mut SearchRng, out: &mut Vec<u32>) {
        if s.1 && s.0 < LEVELS {
            out.extend(0..8);
        }
    }
    fn apply(&self, s: &(u32, bool), a: &u32) -> (u32, bool) {
        (s.0 + 1, s.1 && *a == right(s.0))
    }
    fn terminal_reward(&self, s: &(u32, bool)) -> f64 {
        if self.is_goal(s) { 1.0 } else { 0.0 }
    }
    fn is_goal(&self, s: &(u32, bool)) -> bool {
        s.1 && s.0 == LEVELS
    }
    fn is_terminal(&self, s: &(u32, bool)) -> bool {
        !s.1 || s.0 >= LEVELS
    }
    fn priors(&mut self, s: &(u32, bool), actions: &[u32], out: &mut Vec<f64>) {
        let k = actions.len() as f64;
        out.extend(actions.iter().map(|&a| match self.hint {
            Some(p) if a == right(s.0) => p,
            Some(p) => (1.0 - p) / (k - 1.0),
            None => 1.0 / k,
        }));
    }
}

/// Iterations until the lock opens, with the given prior on the right action and PUCT `puct`.
pub fn iterations_to_open(hint: Option<f64>, puct: Puct, seed: u64) -> Option<u64> {
    let config = SearchConfig {
        budget: Budget::iterations(10_000),
        stop: StopMode::FirstGoal,
        max_rollout_depth: 10,
        expand: ExpandTiming::FirstVisit,
        ..SearchConfig::default()
    };
    let result = Search::new(Lock { hint }, (0, true), config, seed)
        .with_selection(puct)
        .run();
    result
        .solution
        .filter(|s| s.in_tree)
        .map(|_| result.stats.iterations)
}

pub fn main() {
    for (name, hint) in [
        ("uniform priors   ", None),
        ("prior 0.9 (right)", Some(0.9)),
    ] {
        let runs: Vec<String> = (0..5)
            .map(
                |seed| match iterations_to_open(hint, Puct::default(), seed) {
                    Some(n) => n.to_string(),
                    None => "-".into(),
                },
            )
            .collect();
        println!("{name}: iterations to open, seeds 0..5: {}", runs.join(" "));
    }
    let noisy = Puct::default().with_noise(0.3, 0.25);
    let n = iterations_to_open(Some(0.9), noisy, 0);
    println!("prior 0.9 with root noise (alpha 0.3, 25%), seed 0: {n:?}");
}
