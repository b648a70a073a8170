//! Two-player zero-sum games: the [`Game`] trait and its adapter [`GameDomain`].
//!
//! A game is searched by the same [`Search`](crate::Search) as a planning domain: wrap it in
//! [`GameDomain`] (`Search::new(GameDomain(game), start, config, seed)`). The search then runs
//! in *two-player mode*:
//!
//! - Returns are terminal only: a path's return is [`Game::outcome`] of the state where it
//!   ends (0 when a rollout stops at its depth limit before the end), seen by
//!   [`Player::First`]. Each node keeps its statistics for the player who moved into it (the
//!   player to move at its parent; at the root, the player to move there), so every selection
//!   policy ([`Ucb1Tuned`](crate::Ucb1Tuned), [`Ucb1`](crate::Ucb1), [`Puct`](crate::Puct))
//!   picks the child best for the player to move at the node, and
//!   [`SearchResult::root_value`](crate::SearchResult::root_value) is the root's value for the
//!   player to move at the root.
//! - [`MeanBackup`](crate::MeanBackup) averages those returns; [`MaxBackup`](crate::MaxBackup)
//!   becomes minimax (negamax): a node's best is the best of its visited children's for the
//!   player to move at it, and a node without visited children has its mean.
//! - With [`SearchConfig::solver`](crate::SearchConfig::solver) (the default) the search is
//!   MCTS-Solver (Winands, Bjornsson and Saito, 2008): terminal states are proven wins, losses
//!   or draws ([`Proof`](crate::Proof)); a node is a proven win for the player to move when a
//!   child is a proven loss for the player to move there, a proven loss when every child is a
//!   proven win for its mover, and a proven draw when every child is settled and the best is a
//!   draw. Loss and draw proofs need every child: a node under progressive widening proves only
//!   wins. Proven nodes are not searched again: selection scores a proven child by its exact
//!   result for the player choosing (+1, 0 or -1) with no exploration term, and an iteration
//!   that reaches it backs up that result without a rollout (a proven loss is thus never
//!   chosen while any other child is open); below the root a proven draw is skipped instead,
//!   so that the node's other children still get searched and proven. A proven root ends the
//!   run
//!   ([`StopReason::Proven`](crate::StopReason::Proven)), and
//!   [`Search::root_proof`](crate::Search::root_proof) reads the result.
//! - The final choice ([`SearchResult::best_action`](crate::SearchResult::best_action)): a
//!   proven win, else the child the [`FinalChoice`](crate::FinalChoice) rule picks (most visits
//!   for the default rule), never a proven loss while another child is not one.
//! - Goals do not apply: [`StopMode::FirstGoal`](crate::StopMode::FirstGoal) is refused (the
//!   search panics when it is created), and
//!   [`SearchConfig::prune_exhausted`](crate::SearchConfig::prune_exhausted) is not read
//!   (proofs take its place).

use crate::rollout::uniform_index;
use crate::{Domain, SearchRng};

/// One of the two players of a [`Game`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Player {
    /// The player whose point of view returns are measured from.
    First,
    /// The other player.
    Second,
}

impl Player {
    /// The opponent.
    pub fn other(self) -> Player {
        match self {
            Player::First => Player::Second,
            Player::Second => Player::First,
        }
    }
}

/// A two-player zero-sum game with alternating (or any) moves and draws allowed.
///
/// Search it with [`GameDomain`] (see the [module docs](crate::game) for what the search does
/// with it).
///
/// # Example
///
/// Nim with one heap of 5: take 1 or 2, whoever takes the last stone wins. The player to move
/// at 5 wins (take 2, leave a multiple of 3), and the solver proves it:
///
/// ```
/// use mcts::{Budget, Game, GameDomain, Player, Proof, Search, SearchConfig};
///
/// struct Nim;
///
/// impl Game for Nim {
///     type State = (u32, Player); // stones left, player to move
///     type Action = u32;
///     fn to_move(&self, s: &(u32, Player)) -> Player {
///         s.1
///     }
///     fn legal_actions(&mut self, s: &(u32, Player), out: &mut Vec<u32>) {
///         out.extend((1..=2).filter(|&k| k <= s.0));
///     }
///     fn apply(&self, s: &(u32, Player), k: &u32) -> (u32, Player) {
///         (s.0 - k, s.1.other())
///     }
///     fn outcome(&self, s: &(u32, Player)) -> Option<f64> {
///         // No stones left: the previous player took the last one.
///         (s.0 == 0).then_some(-1.0)
///     }
/// }
///
/// let config = SearchConfig { budget: Budget::iterations(1000), ..SearchConfig::default() };
/// let mut search = Search::new(GameDomain(Nim), (5, Player::First), config, 7);
/// let result = search.run();
/// assert_eq!(search.root_proof(), Some(Proof::Win));
/// assert_eq!(result.best_action, Some(2));
/// ```
pub trait Game {
    /// A position, including whatever decides who moves.
    type State: Clone;
    /// A move.
    type Action: Clone;

    /// The player to move at `state`.
    fn to_move(&self, state: &Self::State) -> Player;

    /// Pushes onto `out` every legal move at `state` (`out` is empty when called; only asked
    /// of states without an [outcome](Game::outcome)). The order is the order children are
    /// tried in.
    fn legal_actions(&mut self, state: &Self::State, out: &mut Vec<Self::Action>);

    /// The state after `action` at `state`.
    fn apply(&self, state: &Self::State, action: &Self::Action) -> Self::State;

    /// `None` while the game goes on; at the end, the result for the player to move at
    /// `state`: `+1` a win, `0` a draw, `-1` a loss (any value in between is a score; the
    /// solver reads its sign).
    fn outcome(&self, state: &Self::State) -> Option<f64>;

    /// A transposition key of `state` (see
    /// [`SearchConfig::transpositions`](crate::SearchConfig::transpositions)). Default: none.
    fn key(&self, _state: &Self::State) -> Option<u64> {
        None
    }

    /// A random move for a rollout at `state` (`buf` is an empty scratch vector), `None` if
    /// there is none. Default: uniform among [`Game::legal_actions`].
    fn rollout_action(
        &mut self,
        state: &Self::State,
        rng: &mut SearchRng,
        buf: &mut Vec<Self::Action>,
    ) -> Option<Self::Action> {
        self.legal_actions(state, buf);
        if buf.is_empty() {
            return None;
        }
        let i = uniform_index(rng, buf.len());
        Some(buf.swap_remove(i))
    }

    /// Prior probabilities of `actions` at `state` for [`Puct`](crate::Puct) (pushed onto the
    /// empty `out`). Default: uniform.
    fn priors(&mut self, _state: &Self::State, actions: &[Self::Action], out: &mut Vec<f64>) {
        let p = 1.0 / actions.len().max(1) as f64;
        out.extend(std::iter::repeat_n(p, actions.len()));
    }
}

/// A [`Game`] seen as a [`Domain`] in two-player mode: no transition rewards, the terminal
/// reward is the outcome for [`Player::First`], no goals, terminal states are those with an
/// outcome, and [`Domain::player`] says who moves.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GameDomain<G>(pub G);

impl<G: Game> Domain for GameDomain<G> {
    type State = G::State;
    type Action = G::Action;

    #[inline]
    fn expand(
        &mut self,
        state: &Self::State,
        _depth: usize,
        _rng: &mut SearchRng,
        out: &mut Vec<Self::Action>,
    ) {
        if self.0.outcome(state).is_none() {
            self.0.legal_actions(state, out);
        }
    }
    #[inline]
    fn apply(&self, state: &Self::State, action: &Self::Action) -> Self::State {
        self.0.apply(state, action)
    }
    #[inline]
    fn terminal_reward(&self, state: &Self::State) -> f64 {
        match self.0.outcome(state) {
            Some(o) if self.0.to_move(state) == Player::Second => -o,
            Some(o) => o,
            None => 0.0,
        }
    }
    #[inline]
    fn is_goal(&self, _state: &Self::State) -> bool {
        false
    }
    #[inline]
    fn is_terminal(&self, state: &Self::State) -> bool {
        self.0.outcome(state).is_some()
    }
    #[inline]
    fn rollout_action(
        &mut self,
        state: &Self::State,
        _depth: usize,
        rng: &mut SearchRng,
        buf: &mut Vec<Self::Action>,
    ) -> Option<Self::Action> {
        self.0.rollout_action(state, rng, buf)
    }
    #[inline]
    fn priors(&mut self, state: &Self::State, actions: &[Self::Action], out: &mut Vec<f64>) {
        self.0.priors(state, actions, out)
    }
    #[inline]
    fn player(&self, state: &Self::State) -> Option<Player> {
        Some(self.0.to_move(state))
    }
    #[inline]
    fn key(&self, state: &Self::State) -> Option<u64> {
        self.0.key(state)
    }
}
