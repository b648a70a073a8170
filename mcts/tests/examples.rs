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

#[allow(dead_code)]
#[path = "../examples/tic_tac_toe.rs"]
mod tic_tac_toe;

#[allow(dead_code)]
#[path = "../examples/eight_puzzle.rs"]
mod eight_puzzle;

#[allow(dead_code)]
#[path = "../examples/connect_four.rs"]
mod connect_four;

#[test]
fn tic_tac_toe_example() {
    // With the solver, the empty board is a proven draw.
    let (proof, iterations) = tic_tac_toe::solve(200_000);
    assert_eq!(
        proof,
        Some(mcts::Proof::Draw),
        "after {iterations} iterations"
    );
    assert!(iterations < 200_000);
    // 50 games as each side against seeded random play: no loss.
    let [wins, draws, losses] = tic_tac_toe::record(50, 1000);
    assert_eq!(losses, 0, "{wins} wins, {draws} draws");
    assert_eq!(wins + draws, 100);
    assert!(wins > 50, "random play loses most games: {wins} wins");
}

#[test]
fn eight_puzzle_example() {
    // Seeded boards of breadth-first depth up to 12: with transpositions, every solution is as
    // short as breadth-first search finds, and solves the board.
    let boards = eight_puzzle::boards(8);
    assert!(boards.iter().any(|&(_, _, d)| d >= 8), "{boards:?}");
    for (seed, board, depth) in boards {
        assert!(depth <= 12);
        let s = eight_puzzle::solve(board, 20_000, true, seed).expect("a solution");
        assert!(eight_puzzle::solves(board, &s.actions), "seed {seed}");
        assert_eq!(s.actions.len() as u32, depth, "seed {seed}");
        assert_eq!(s.reward, -f64::from(depth));
    }
    // Hand-checked: one move from solved, the blank on the middle-right cell.
    let one = eight_puzzle::Board::solved().apply(eight_puzzle::Move::Up);
    assert_eq!(one.bfs_depth(12), Some(1));
    assert_eq!(one.manhattan(), 1);
}

#[test]
fn connect_four_example() {
    use connect_four::{Engine, Reply, Settings};
    let line = |s: &str| Reply::Line(s.to_string());
    let mut e = Engine::new(Settings::default());
    // First has three in column 0 and is to move: it wins at once.
    assert_eq!(e.handle("position 0 1 0 1 0 1"), Reply::Silent);
    assert_eq!(e.handle("go"), line("bestmove 0"));
    // Second to move must block column 0.
    assert_eq!(e.handle("position 0 1 0 1 0"), Reply::Silent);
    assert_eq!(e.handle("go"), line("bestmove 0"));
    // Bad lines answer an error and keep the last good position.
    assert_eq!(
        e.handle("position 0 0 0 0 0 0 0"),
        line("error move 7: column 0 is full")
    );
    assert_eq!(
        e.handle("position 3 x"),
        line("error move 2: \"x\" is not a column")
    );
    assert_eq!(
        e.handle("position 9"),
        line("error move 1: column 9 is not in 0..7")
    );
    assert_eq!(e.handle("fly"), line("error unknown command \"fly\""));
    assert_eq!(e.position.moves, 5);
    assert_eq!(e.handle("go"), line("bestmove 0"));
    // A finished game: First's four in column 0.
    assert_eq!(e.handle("position 0 1 0 1 0 1 0"), Reply::Silent);
    assert_eq!(e.handle("go"), line("bestmove none"));
    assert_eq!(
        e.handle("position 0 1 0 1 0 1 0 2"),
        line("error move 8: the game is over")
    );
    assert_eq!(e.handle(""), Reply::Silent);
    assert_eq!(e.handle("quit"), Reply::Quit);
    // Flags.
    let args = |s: &str| s.split_whitespace().map(String::from).collect::<Vec<_>>();
    let s = Settings::from_args(&args("--iterations 50 --seed 3 --uct-c 1.5 --no-solver")).unwrap();
    assert_eq!(
        s,
        Settings {
            iterations: 50,
            seed: 3,
            uct_c: 1.5,
            solver: false
        }
    );
    assert!(Settings::from_args(&args("--iterations x")).is_err());
    assert!(Settings::from_args(&args("--depth 3")).is_err());
    // Without the solver it still takes the win.
    let mut e = Engine::new(s);
    e.handle("position 0 1 0 1 0 1");
    assert_eq!(e.handle("go"), line("bestmove 0"));
}
