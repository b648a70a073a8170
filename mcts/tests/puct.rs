//! PUCT with first-play urgency, priors and root noise.

use mcts::{
    Budget, Domain, ExpandTiming, Fpu, Puct, Search, SearchConfig, SearchRng, StopMode, Ucb1Tuned,
};

/// A combination lock: `LEVELS` levels of `B` actions; at level `d` only action
/// `(5 d + 3) mod B` goes on, every other one ends the path (terminal, return 0). The goal is
/// the end of the right path (terminal reward 1). Priors: `strong` on the right action and the
/// rest shared by the others, or uniform.
struct Lock {
    strong: Option<f64>,
}

const LEVELS: u32 = 6;
const B: u32 = 8;

fn right(depth: u32) -> u32 {
    (5 * depth + 3) % B
}

/// `(level, on the right path)`.
type LockState = (u32, bool);

impl Domain for Lock {
    type State = LockState;
    type Action = u32;

    fn expand(&mut self, s: &LockState, _: usize, _: &mut SearchRng, out: &mut Vec<u32>) {
        if s.1 && s.0 < LEVELS {
            out.extend(0..B);
        }
    }
    fn apply(&self, s: &LockState, a: &u32) -> LockState {
        (s.0 + 1, s.1 && *a == right(s.0))
    }
    fn terminal_reward(&self, s: &LockState) -> f64 {
        if self.is_goal(s) { 1.0 } else { 0.0 }
    }
    fn is_goal(&self, s: &LockState) -> bool {
        s.1 && s.0 == LEVELS
    }
    fn is_terminal(&self, s: &LockState) -> bool {
        !s.1 || s.0 >= LEVELS
    }
    fn priors(&mut self, s: &LockState, actions: &[u32], out: &mut Vec<f64>) {
        let k = actions.len() as f64;
        match self.strong {
            Some(p) => out.extend(actions.iter().map(|&a| {
                if a == right(s.0) {
                    p
                } else {
                    (1.0 - p) / (k - 1.0)
                }
            })),
            None => out.extend(actions.iter().map(|_| 1.0 / k)),
        }
    }
}

fn lock_config() -> SearchConfig {
    SearchConfig {
        budget: Budget::iterations(5_000),
        stop: StopMode::FirstGoal,
        max_rollout_depth: 10,
        expand: ExpandTiming::FirstVisit,
        ..SearchConfig::default()
    }
}

/// Iterations until the goal node is created.
fn iterations_to_goal(strong: Option<f64>, seed: u64) -> u64 {
    let result = Search::new(Lock { strong }, (0, true), lock_config(), seed)
        .with_selection(Puct::default())
        .run();
    let solution = result.solution.expect("the lock opens");
    assert!(solution.in_tree);
    assert_eq!(solution.actions, (0..LEVELS).map(right).collect::<Vec<_>>());
    result.stats.iterations
}

#[test]
fn a_strong_prior_on_the_right_child_halves_the_search() {
    for seed in 0..5 {
        let guided = iterations_to_goal(Some(0.93), seed);
        let uniform = iterations_to_goal(None, seed);
        // Following the prior opens one level per iteration (the right child wins every
        // selection: 0.5 + 1.5 * 0.93 * sqrt N / (1 + n) against an unvisited sibling's
        // 0.5 - 0.25 * sqrt 0.93 + 1.5 * 0.01 * sqrt N); uniform priors try about half of
        // each level's wrong children first (each is terminal, so pruned after one visit).
        assert!(guided <= LEVELS as u64 + 1, "seed {seed}: guided {guided}");
        assert!(
            2 * guided <= uniform,
            "seed {seed}: guided {guided}, uniform {uniform}"
        );
    }
}

/// One level of 8 children (the example), each leading to a chain of 3 more moves with
/// return 0; prior 0.93 on the last child.
struct Fan;

impl Domain for Fan {
    type State = (u32, u32);
    type Action = u32;
    fn expand(&mut self, s: &(u32, u32), _: usize, _: &mut SearchRng, out: &mut Vec<u32>) {
        match s.0 {
            0 => out.extend(0..8),
            1..=3 => out.push(0),
            _ => {}
        }
    }
    fn apply(&self, s: &(u32, u32), a: &u32) -> (u32, u32) {
        (s.0 + 1, if s.0 == 0 { *a } else { s.1 })
    }
    fn is_goal(&self, _: &(u32, u32)) -> bool {
        false
    }
    fn is_terminal(&self, s: &(u32, u32)) -> bool {
        s.0 >= 4
    }
    fn priors(&mut self, s: &(u32, u32), actions: &[u32], out: &mut Vec<f64>) {
        if s.0 == 0 {
            out.extend(actions.iter().map(|&a| if a == 7 { 0.93 } else { 0.01 }));
        } else {
            out.extend(actions.iter().map(|_| 1.0));
        }
    }
}

fn fan_config() -> SearchConfig {
    SearchConfig {
        budget: Budget::iterations(8),
        max_rollout_depth: 10,
        expand: ExpandTiming::FirstVisit,
        prune_exhausted: false,
        ..SearchConfig::default()
    }
}

#[test]
fn priors_steer_the_first_visits() {
    let mut search = Search::new(Fan, (0, 0), fan_config(), 0).with_selection(Puct::default());
    search.run();
    let tree = search.tree();
    let root = tree.root();
    // Before first-play urgency, each of the 8 children got one of the 8 visits. Now the
    // prior-0.93 child takes them all: its score 0.5 + 1.5 * 0.93 * sqrt N / (1 + n) stays
    // above an unvisited sibling's 0.5 - 0.25 * sqrt 0.93 + 1.5 * 0.01 * sqrt N for N <= 8.
    assert_eq!(tree.children(root).len(), 1);
    let c = tree.children(root)[0];
    assert_eq!(tree.action(c), Some(&7));
    assert_eq!(tree.node(c).visits(), 8);
    // The action moved to the front of the root's actions when its child was created.
    assert_eq!(tree.actions(root)[0], 7);
    assert_eq!(tree.prior(c), Some(0.93));
}

#[test]
fn ucb_policies_still_try_unvisited_children_first_in_order() {
    let mut search = Search::new(Fan, (0, 0), fan_config(), 0);
    search.run();
    let tree = search.tree();
    let kids = tree.children(tree.root());
    assert_eq!(kids.len(), 8);
    for (a, &c) in kids.iter().enumerate() {
        assert_eq!(tree.action(c), Some(&(a as u32)));
        assert_eq!(tree.node(c).visits(), 1);
    }
    // Same with an explicit UCB1-Tuned after a PUCT phase: the tree keeps its priors but the
    // policy ignores them.
    let mut search = Search::new(Fan, (0, 0), fan_config(), 0)
        .with_selection(Puct::default())
        .with_selection(Ucb1Tuned::default());
    search.run();
    let tree = search.tree();
    assert_eq!(tree.children(tree.root()).len(), 8);
}

#[test]
fn constant_fpu_by_hand() {
    // Fpu::Constant(1.0): an unvisited child has Q = 1; every return is 0, so the range is empty
    // and a visited child has Q = 0.5. Bonus 1.5 * P * sqrt(max(N, 1)) / (1 + n); 1.5 * 0.93 =
    // 1.395, 1.5 * 0.01 = 0.015. Iteration i selects at the root with N = i - 1:
    //  i = 1 (N = 0, sqrt taken as 1): unvisited 1 + 1.395 for action 7, 1 + 0.015 others -> 7.
    //  i = 2 (N = 1): child 7 (n = 1) 0.5 + 1.395 / 2 = 1.1975 > unvisited 1.015 -> 7.
    //  i = 3 (N = 2): 0.5 + 1.395 * 1.41421 / 3 = 1.1576 > 1 + 0.015 * 1.41421 = 1.0212 -> 7.
    //  i = 4 (N = 3): 0.5 + 1.395 * 1.73205 / 4 = 1.1040 > 1.0260 -> 7.
    //  i = 5 (N = 4): 0.5 + 1.395 * 2 / 5 = 1.0580 > 1.0300 -> 7.
    //  i = 6 (N = 5): 0.5 + 1.395 * 2.23607 / 6 = 1.0199 < 1.0335 -> the first uncreated
    //    action with the highest prior (all 0.01): action 0.
    //  i = 7 (N = 6): child 7 (n = 5) 0.5 + 1.395 * 2.44949 / 6 = 1.0695 > 1.0367; child 0
    //    (n = 1) 0.5 + 0.015 * 2.44949 / 2 = 0.5184 -> 7.
    //  i = 8 (N = 7): child 7 (n = 6) 0.5 + 1.395 * 2.64575 / 7 = 1.0273 < 1.0397 -> action 1.
    let mut search = Search::new(Fan, (0, 0), fan_config(), 0)
        .with_selection(Puct::default().with_fpu(Fpu::Constant(1.0)));
    search.run();
    let tree = search.tree();
    let kids = tree.children(tree.root());
    let got: Vec<(u32, u64)> = kids
        .iter()
        .map(|&c| (*tree.action(c).unwrap(), tree.node(c).visits()))
        .collect();
    assert_eq!(got, [(7, 6), (0, 1), (1, 1)]);
    // Action 7 moved to the front when its child was created; the others keep their order.
    assert_eq!(tree.actions(tree.root()), [7, 0, 1, 2, 3, 4, 5, 6]);
}

fn root_priors<S: mcts::Selection>(search: &Search<Fan, S>) -> Vec<f64> {
    let tree = search.tree();
    tree.children(tree.root())
        .iter()
        .map(|&c| tree.prior(c).expect("priors are stored"))
        .collect()
}

#[test]
fn dirichlet_noise_is_seeded_and_mixed_at_the_root() {
    let config = SearchConfig {
        budget: Budget::iterations(200),
        ..fan_config()
    };
    let noisy = Puct::default()
        .with_fpu(Fpu::Constant(1.0))
        .with_noise(0.3, 0.25);
    let run = |seed| {
        let mut s = Search::new(Fan, (0, 0), config.clone(), seed).with_selection(noisy);
        s.run();
        s
    };
    let (a, b, c) = (run(1), run(1), run(2));
    let (pa, pb, pc) = (root_priors(&a), root_priors(&b), root_priors(&c));
    assert_eq!(pa.len(), 8);
    assert_eq!(pa, pb, "same seed, same noise");
    assert_ne!(pa, pc, "another seed, other noise");
    let sum: f64 = pa.iter().sum();
    // The clean priors sum to 0.93 + 7 * 0.01 = 1; the noise sums to 1; so does the mixture.
    assert!((sum - 1.0).abs() < 1e-12, "{sum}");
    // Each mixed prior is at least (1 - 0.25) times its clean prior.
    let tree = a.tree();
    for &k in tree.children(tree.root()) {
        let clean = if tree.action(k) == Some(&7) {
            0.93
        } else {
            0.01
        };
        let p = tree.prior(k).unwrap();
        assert!(
            p >= 0.75 * clean - 1e-12 && p <= 0.75 * clean + 0.25 + 1e-12,
            "{p}"
        );
    }
    // Without noise the root keeps the domain's priors.
    let mut clean = Search::new(Fan, (0, 0), config.clone(), 1)
        .with_selection(Puct::default().with_fpu(Fpu::Constant(1.0)));
    clean.run();
    let mut pc = root_priors(&clean);
    pc.sort_by(f64::total_cmp);
    assert_eq!(pc, [0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.93]);
}
