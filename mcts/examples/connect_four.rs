//! Connect four as a command-line engine speaking a line protocol on stdin/stdout.
//!
//! `cargo run --release -p msmcts-engine --example connect_four -- [--iterations N] [--seed S]
//! [--uct-c C] [--no-solver]`
//!
//! Commands, one a line:
//! - `position [c1 c2 ...]`: the moves from the empty board, columns 0 to 6 (0 the left one);
//!   no answer.
//! - `go`: answers `bestmove C` (the engine's move for the player to move), or `bestmove none`
//!   on a finished position.
//! - `quit`: ends the engine.
//!
//! A bad line or an illegal move answers `error <reason>` and keeps the last good position.
//! Each `go` is a fresh search of `--iterations` iterations (default 1000) with UCB1 on the
//! raw values in `[-1, 1]` (`Q + C * sqrt(ln N / n)`, `--uct-c`, default 2), random rollouts
//! to the end of the game and MCTS-Solver (off with `--no-solver`), seeded with `--seed`
//! (default 0) plus the number of moves played.

use std::io::{BufRead, Write};

use mcts::{Budget, Game, GameDomain, Player, Search, SearchConfig, Ucb1};

/// Columns and rows of the board.
pub const WIDTH: u32 = 7;
pub const HEIGHT: u32 = 6;

/// A position as two bitboards: column `c` holds bits `7 c .. 7 c + 5` (bottom first; bit
/// `7 c + 6` is a guard). `current` is the stones of the player to move, `mask` all stones.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Position {
    pub current: u64,
    pub mask: u64,
    pub moves: u32,
}

fn bottom(col: u32) -> u64 {
    1 << (col * (HEIGHT + 1))
}

fn top(col: u32) -> u64 {
    1 << (col * (HEIGHT + 1) + HEIGHT - 1)
}

/// Whether `stones` contain four in a row.
fn four(stones: u64) -> bool {
    [1, HEIGHT + 1, HEIGHT, HEIGHT + 2].iter().any(|&s| {
        let m = stones & (stones >> s);
        m & (m >> (2 * s)) != 0
    })
}

impl Position {
    /// Whether a stone can go into `col`.
    pub fn can_play(&self, col: u32) -> bool {
        col < WIDTH && self.mask & top(col) == 0
    }

    /// The position after the player to move drops a stone into `col` (which must be
    /// playable).
    pub fn play(&self, col: u32) -> Position {
        Position {
            current: self.current ^ self.mask,
            mask: self.mask | (self.mask + bottom(col)),
            moves: self.moves + 1,
        }
    }

    /// Whether the player who just moved has four in a row.
    pub fn last_mover_won(&self) -> bool {
        four(self.current ^ self.mask)
    }

    /// Whether the game is over (a four or a full board).
    pub fn is_over(&self) -> bool {
        self.last_mover_won() || self.moves == WIDTH * HEIGHT
    }
}

/// The game.
#[derive(Debug, Clone, Copy, Default)]
pub struct ConnectFour;

impl Game for ConnectFour {
    type State = Position;
    type Action = u32;

    fn to_move(&self, p: &Position) -> Player {
        if p.moves % 2 == 0 {
            Player::First
        } else {
            Player::Second
        }
    }
    fn legal_actions(&mut self, p: &Position, out: &mut Vec<u32>) {
        out.extend((0..WIDTH).filter(|&c| p.can_play(c)));
    }
    fn apply(&self, p: &Position, col: &u32) -> Position {
        p.play(*col)
    }
    fn outcome(&self, p: &Position) -> Option<f64> {
        if p.last_mover_won() {
            Some(-1.0)
        } else if p.moves == WIDTH * HEIGHT {
            Some(0.0)
        } else {
            None
        }
    }
    fn key(&self, p: &Position) -> Option<u64> {
        Some(p.current + p.mask)
    }
}

/// The engine's settings (the command-line flags).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    pub iterations: u64,
    pub seed: u64,
    pub uct_c: f64,
    pub solver: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            iterations: 1000,
            seed: 0,
            uct_c: 2.0,
            solver: true,
        }
    }
}

impl Settings {
    /// The settings from the command-line arguments (without the program name).
    pub fn from_args(args: &[String]) -> Result<Settings, String> {
        let mut s = Settings::default();
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let mut value = |name: &str| {
                it.next()
                    .ok_or_else(|| format!("{name} needs a value"))
                    .cloned()
            };
            match a.as_str() {
                "--iterations" => {
                    s.iterations = value(a)?
                        .parse()
                        .map_err(|_| "--iterations: not a whole number".to_string())?
                }
                "--seed" => {
                    s.seed = value(a)?
                        .parse()
                        .map_err(|_| "--seed: not a whole number".to_string())?
                }
                "--uct-c" => {
                    s.uct_c = value(a)?
                        .parse()
                        .map_err(|_| "--uct-c: not a number".to_string())?
                }
                "--no-solver" => s.solver = false,
                other => return Err(format!("unknown argument {other}")),
            }
        }
        Ok(s)
    }
}

/// What the engine does with a line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Reply {
    /// Nothing to print.
    Silent,
    /// One line to print.
    Line(String),
    /// End the engine.
    Quit,
}

/// The engine: settings and the current position.
#[derive(Debug, Clone, Default)]
pub struct Engine {
    pub settings: Settings,
    pub position: Position,
}

impl Engine {
    pub fn new(settings: Settings) -> Self {
        Engine {
            settings,
            position: Position::default(),
        }
    }

    /// The engine's move at the current position (`None` when the game is over).
    pub fn best_move(&self) -> Option<u32> {
        if self.position.is_over() {
            return None;
        }
        let s = &self.settings;
        let config = SearchConfig {
            budget: Budget::iterations(s.iterations),
            max_rollout_depth: (WIDTH * HEIGHT) as usize,
            solver: s.solver,
            ..SearchConfig::default()
        };
        let seed = s.seed.wrapping_add(u64::from(self.position.moves));
        let mut search = Search::new(GameDomain(ConnectFour), self.position, config, seed)
            .with_selection(Ucb1::unnormalized(s.uct_c));
        search.run().best_action
    }

    /// Handles one protocol line.
    pub fn handle(&mut self, line: &str) -> Reply {
        let mut words = line.split_whitespace();
        match words.next() {
            None => Reply::Silent,
            Some("quit") => Reply::Quit,
            Some("go") => match self.best_move() {
                Some(c) => Reply::Line(format!("bestmove {c}")),
                None => Reply::Line("bestmove none".to_string()),
            },
            Some("position") => {
                let mut p = Position::default();
                for (ply, w) in words.enumerate() {
                    let Ok(c) = w.parse::<u32>() else {
                        return Reply::Line(format!(
                            "error move {}: {w:?} is not a column",
                            ply + 1
                        ));
                    };
                    if c >= WIDTH {
                        return Reply::Line(format!(
                            "error move {}: column {c} is not in 0..{WIDTH}",
                            ply + 1
                        ));
                    }
                    if p.is_over() {
                        return Reply::Line(format!("error move {}: the game is over", ply + 1));
                    }
                    if !p.can_play(c) {
                        return Reply::Line(format!("error move {}: column {c} is full", ply + 1));
                    }
                    p = p.play(c);
                }
                self.position = p;
                Reply::Silent
            }
            Some(other) => Reply::Line(format!("error unknown command {other:?}")),
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let settings = match Settings::from_args(&args) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("connect_four: {e}");
            std::process::exit(2);
        }
    };
    let mut engine = Engine::new(settings);
    let stdin = std::io::stdin();
    let mut out = std::io::stdout().lock();
    for line in stdin.lock().lines() {
        let Ok(line) = line else { break };
        match engine.handle(&line) {
            Reply::Silent => {}
            Reply::Line(l) => {
                let _ = writeln!(out, "{l}");
                let _ = out.flush();
            }
            Reply::Quit => break,
        }
    }
}
