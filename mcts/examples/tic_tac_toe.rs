//! Tic-tac-toe, a two-player [`Game`]: MCTS-Solver proves the empty board a draw, and the
//! engine never loses to random play.
//!
//! `cargo run --release -p msmcts-engine --example tic_tac_toe`

use mcts::rand::{RngExt, SeedableRng};
use mcts::{Budget, Game, GameDomain, Player, Proof, Search, SearchConfig, SearchRng};

/// The board: the cells of X (who moves first) and of O as 9-bit masks, cell `3 * row + col`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Board {
    pub x: u16,
    pub o: u16,
}

const LINES: [u16; 8] = [
    0b000_000_111,
    0b000_111_000,
    0b111_000_000,
    0b001_001_001,
    0b010_010_010,
    0b100_100_100,
    0b100_010_001,
    0b001_010_100,
];

fn has_line(cells: u16) -> bool {
    for line in LINES {
        if cells & line == line {
            return true;
        }
    }
    false
}

impl Board {
    /// The board after `cell` is taken by the player to move.
    pub fn play(self, cell: u8) -> Board {
        let bit = 1u16 << cell;
        if self.x.count_ones() == self.o.count_ones() {
            Board {
                x: self.x | bit,
                ..self
            }
        } else {
            Board {
                o: self.o | bit,
                ..self
            }
        }
    }
    /// The empty cells.
    pub fn empty_cells(self) -> impl Iterator<Item = u8> {
        let taken = self.x | self.o;
        (0..9u8).filter(move |&c| taken & (1 << c) == 0)
    }
}

/// The game: no parameters.
#[derive(Debug, Clone, Copy, Default)]
pub struct TicTacToe;

impl Game for TicTacToe {
    type State = Board;
    type Action = u8;

    fn to_move(&self, b: &Board) -> Player {
        if b.x.count_ones() == b.o.count_ones() {
            Player::First
        } else {
            Player::Second
        }
    }
    fn legal_actions(&mut self, b: &Board, out: &mut Vec<u8>) {
        out.extend(b.empty_cells());
    }
    fn apply(&self, b: &Board, cell: &u8) -> Board {
        b.play(*cell)
    }
    fn outcome(&self, b: &Board) -> Option<f64> {
        // Only the player who just moved can have a line: a loss for the player to move.
        if has_line(b.x) || has_line(b.o) {
            Some(-1.0)
        } else if (b.x | b.o) == 0x1ff {
            Some(0.0)
        } else {
            None
        }
    }
    fn key(&self, b: &Board) -> Option<u64> {
        Some(u64::from(b.x) | (u64::from(b.o) << 9))
    }
}

/// A search configuration for tic-tac-toe: `iterations`, rollouts to the end, the solver on.
pub fn config(iterations: u64) -> SearchConfig {
    SearchConfig {
        budget: Budget::iterations(iterations),
        max_rollout_depth: 9,
        ..SearchConfig::default()
    }
}

/// Searches the empty board with up to `iterations` iterations: the root's proof and the
/// iterations run.
pub fn solve(iterations: u64) -> (Option<Proof>, u64) {
    let mut search = Search::new(
        GameDomain(TicTacToe),
        Board::default(),
        config(iterations),
        1,
    );
    let r = search.run();
    (search.root_proof(), r.stats.iterations)
}

/// One game of the engine (`iterations` per move) against uniformly random moves drawn from
/// `seed`; `engine` says which side the engine plays. The result for the engine: +1 a win, 0
/// a draw, -1 a loss.
pub fn play_random(engine: Player, seed: u64, iterations: u64) -> i32 {
    let mut rng = SearchRng::seed_from_u64(seed);
    let game = TicTacToe;
    let mut board = Board::default();
    loop {
        if let Some(o) = game.outcome(&board) {
            // `o` is for the player to move at the end.
            let mover_is_engine = game.to_move(&board) == engine;
            let o = o as i32;
            return if mover_is_engine { o } else { -o };
        }
        let cell = if game.to_move(&board) == engine {
            let mut search = Search::new(GameDomain(game), board, config(iterations), rng.random());
            search.run().best_action.expect("a legal move")
        } else {
            let cells: Vec<u8> = board.empty_cells().collect();
            cells[rng.random_range(0..cells.len())]
        };
        board = board.play(cell);
    }
}

/// Win/draw/loss of the engine over `games` games as each side against random play.
pub fn record(games: u64, iterations: u64) -> [u32; 3] {
    let mut wdl = [0u32; 3];
    for side in [Player::First, Player::Second] {
        for g in 0..games {
            match play_random(side, g, iterations) {
                1 => wdl[0] += 1,
                0 => wdl[1] += 1,
                _ => wdl[2] += 1,
            }
        }
    }
    wdl
}

fn main() {
    let (proof, iterations) = solve(200_000);
    println!("empty board: {proof:?} after {iterations} iterations");
    let [w, d, l] = record(50, 1000);
    println!("against random play, 50 games as each side: {w} wins, {d} draws, {l} losses");
}
