//! Runs the examples' logic (`mcts/examples/*.rs`) and checks what they print about, so that
//! they cannot rot.

#[allow(dead_code)]
#[path = "../examples/parallel.rs"]
mod parallel;

#[allow(dead_code)]
#[path = "../examples/tree_reuse.rs"]
mod tree_reuse;

#[allow(dead_code)]
#[path = "../examples/puct_priors.rs"]
mod puct_priors;

#[allow(dead_code)]
#[path = "../examples/custom_rollout.rs"]
mod custom_rollout;

use mcts::{Domain, Puct};

#[test]
fn parallel_example() {
    let one = parallel::demo(1);
    let two = parallel::demo(2);
    assert_eq!(two.per_tree.len(), 4);
    let solution = two.result.solution.as_ref().expect("a way to pay 42");
    assert_eq!(solution.reward, -6.0, "6 coins is the fewest for 42");
    assert_eq!(solution.actions.iter().sum::<u32>(), 42);
    // The answer does not depend on the number of threads.
    assert_eq!(one.winner, two.winner);
    assert_eq!(one.result.solution, two.result.solution);
    parallel::main();
}

#[test]
fn tree_reuse_example() {
    let moves = tree_reuse::demo(400);
    let (mut at, mut cost) = (0, 0.0);
    for m in &moves {
        cost -= tree_reuse::Walk.reward(&at, &m.step);
        at += m.step;
    }
    assert_eq!(at, 20);
    assert_eq!(cost, 4.0, "four steps of +5");
    // The first commitment keeps a subtree searched before (more than its root).
    assert!(moves[0].kept_nodes > 1 && moves[0].kept_visits > 1);
    tree_reuse::main();
}

#[test]
fn puct_priors_example() {
    for seed in 0..5 {
        let uniform = puct_priors::iterations_to_open(None, Puct::default(), seed).unwrap();
        let guided = puct_priors::iterations_to_open(Some(0.9), Puct::default(), seed).unwrap();
        assert!(2 * guided <= uniform, "seed {seed}: {guided} vs {uniform}");
    }
    let noisy = Puct::default().with_noise(0.3, 0.25);
    assert!(puct_priors::iterations_to_open(Some(0.9), noisy, 0).is_some());
    puct_priors::main();
}

#[test]
fn custom_rollout_example() {
    for seed in 0..3 {
        let u = custom_rollout::with_rollout_action_hook(seed);
        let g = custom_rollout::with_greedy_choose(seed);
        assert_eq!((u.coins, g.coins), (5.0, 5.0));
        assert!(
            u.hook_calls > 0,
            "the default rollout uses the one-action hook"
        );
        assert_eq!(g.hook_calls, 0, "a choose policy lists the actions instead");
        assert!(g.iteration < u.iteration, "seed {seed}: {g:?} vs {u:?}");
    }
    custom_rollout::main();
}
