//! The 8-puzzle, a single-agent graph search with transpositions: the same board is reached by
//! many move orders, and with `SearchConfig::transpositions` those nodes share statistics (and
//! undoing a move is a repetition, never expanded).
//!
//! Each move costs 1; a path that ends before the goal also pays the Manhattan distance left
//! (a lower bound), so a node's best return (`MaxBackup`) is minus the best `moves + distance`
//! below it. `cargo run --release -p msmcts-engine --example eight_puzzle` prints, on seeded
//! boards, the breadth-first depth and the iteration at which the search first held an optimal
//! solution, without and with transpositions.

use std::collections::{HashMap, VecDeque};

use mcts::rand::RngExt;
use mcts::{Budget, Domain, MaxBackup, Search, SearchConfig, SearchRng, Solution};

/// A board: cell `i` (row-major) holds tile `(cells >> 4 i) & 15`, 0 the blank.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Board {
    pub cells: u64,
    pub blank: u8,
}

/// Moves of the blank.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Move {
    Up,
    Down,
    Left,
    Right,
}

const MOVES: [Move; 4] = [Move::Up, Move::Down, Move::Left, Move::Right];

impl Board {
    /// The solved board `1 2 3 / 4 5 6 / 7 8 _`.
    pub fn solved() -> Board {
        let cells = (0..8u64).fold(0, |acc, i| acc | ((i + 1) << (4 * i)));
        Board { cells, blank: 8 }
    }

    fn tile(&self, i: u8) -> u64 {
        (self.cells >> (4 * i)) & 15
    }

    /// The cell the blank moves to, if on the board.
    pub fn target(&self, m: Move) -> Option<u8> {
        let (r, c) = (self.blank / 3, self.blank % 3);
        match m {
            Move::Up if r > 0 => Some(self.blank - 3),
            Move::Down if r < 2 => Some(self.blank + 3),
            Move::Left if c > 0 => Some(self.blank - 1),
            Move::Right if c < 2 => Some(self.blank + 1),
            _ => None,
        }
    }

    /// The board after moving the blank (`m` must be legal).
    pub fn apply(&self, m: Move) -> Board {
        let t = self.target(m).expect("a legal move");
        let tile = self.tile(t);
        let cells = (self.cells & !(15 << (4 * t))) | (tile << (4 * self.blank));
        Board { cells, blank: t }
    }

    /// The legal moves.
    pub fn moves(&self) -> impl Iterator<Item = Move> + '_ {
        MOVES.into_iter().filter(|&m| self.target(m).is_some())
    }

    /// The sum of the tiles' Manhattan distances to their places.
    pub fn manhattan(&self) -> u32 {
        (0..9u8)
            .filter(|&i| self.tile(i) != 0)
            .map(|i| {
                let home = (self.tile(i) - 1) as u8;
                let d = |a: u8, b: u8| a.abs_diff(b) as u32;
                d(i / 3, home / 3) + d(i % 3, home % 3)
            })
            .sum()
    }

    /// The fewest moves to the solved board (breadth-first search; `None` beyond `limit`).
    pub fn bfs_depth(&self, limit: u32) -> Option<u32> {
        let goal = Board::solved();
        let mut seen = HashMap::from([(*self, 0u32)]);
        let mut queue = VecDeque::from([*self]);
        while let Some(b) = queue.pop_front() {
            let d = seen[&b];
            if b == goal {
                return Some(d);
            }
            if d == limit {
                continue;
            }
            for m in b.moves() {
                let n = b.apply(m);
                if let std::collections::hash_map::Entry::Vacant(e) = seen.entry(n) {
                    e.insert(d + 1);
                    queue.push_back(n);
                }
            }
        }
        None
    }
}

/// The puzzle as a planning domain.
#[derive(Debug, Clone, Copy, Default)]
pub struct EightPuzzle;

impl Domain for EightPuzzle {
    type State = Board;
    type Action = Move;

    fn expand(&mut self, b: &Board, _: usize, _: &mut SearchRng, out: &mut Vec<Move>) {
        out.extend(b.moves());
    }
    fn apply(&self, b: &Board, m: &Move) -> Board {
        b.apply(*m)
    }
    fn reward(&self, _: &Board, _: &Move) -> f64 {
        -1.0
    }
    fn terminal_reward(&self, b: &Board) -> f64 {
        -f64::from(b.manhattan())
    }
    fn is_goal(&self, b: &Board) -> bool {
        *b == Board::solved()
    }
    fn key(&self, b: &Board) -> Option<u64> {
        Some(b.cells)
    }
}

/// A seeded solvable board: a random walk of `steps` moves from the solved board.
pub fn scrambled(seed: u64, steps: usize) -> Board {
    let mut rng = mcts::seeded_rng(seed);
    let mut b = Board::solved();
    for _ in 0..steps {
        let moves: Vec<Move> = b.moves().collect();
        b = b.apply(moves[rng.random_range(0..moves.len())]);
    }
    b
}

/// The search of `board`: `iterations` iterations, best-return backup, rollouts of 2 moves,
/// transpositions on or off.
pub fn solve(
    board: Board,
    iterations: u64,
    transpositions: bool,
    seed: u64,
) -> Option<Solution<Move>> {
    let config = SearchConfig {
        budget: Budget::iterations(iterations),
        max_rollout_depth: 2,
        transpositions,
        ..SearchConfig::default()
    };
    Search::new(EightPuzzle, board, config, seed)
        .with_backup(MaxBackup)
        .run()
        .solution
}

/// Whether `moves` take `board` to the solved board.
pub fn solves(board: Board, moves: &[Move]) -> bool {
    let mut b = board;
    for &m in moves {
        if b.target(m).is_none() {
            return false;
        }
        b = b.apply(m);
    }
    b == Board::solved()
}

/// Seeded boards of breadth-first depth 1 to 12 (scrambles of 6 to 40 moves, seeds from 0):
/// `(seed, board, depth)`.
pub fn boards(count: usize) -> Vec<(u64, Board, u32)> {
    (0u64..)
        .filter_map(|seed| {
            let b = scrambled(seed, 6 + (seed % 35) as usize);
            b.bfs_depth(12).filter(|&d| d > 0).map(|d| (seed, b, d))
        })
        .take(count)
        .collect()
}

fn main() {
    println!("seed depth  iterations to optimal: plain  transpositions");
    let (mut plain_sum, mut tt_sum, mut n) = (0u64, 0u64, 0u64);
    for (seed, board, depth) in boards(20) {
        let at = |tt| {
            solve(board, 20_000, tt, seed)
                .filter(|s| s.actions.len() as u32 == depth && solves(board, &s.actions))
                .map(|s| s.iteration)
        };
        let (p, t) = (at(false), at(true));
        println!("{seed:4} {depth:5}  {:>28}  {:>14}", fmt(p), fmt(t));
        if let (Some(p), Some(t)) = (p, t) {
            plain_sum += p;
            tt_sum += t;
            n += 1;
        }
    }
    if n > 0 {
        println!(
            "mean over the {n} boards both solved optimally: plain {:.0}, transpositions {:.0}",
            plain_sum as f64 / n as f64,
            tt_sum as f64 / n as f64
        );
    }
}

fn fmt(x: Option<u64>) -> String {
    x.map_or("not optimal".to_string(), |i| i.to_string())
}
