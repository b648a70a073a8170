//! The trait a planning domain implements to be searched by the engine.
//!
//! The engine never looks inside states or actions: the domain decides which children a node
//! gets ([`Domain::expand`]), applies actions ([`Domain::apply`]), scores transitions
//! ([`Domain::reward`]) and says when a state reaches the goal ([`Domain::is_goal`]) or is
//! terminal ([`Domain::is_terminal`]). Everything optional is a defaulted hook.

use crate::SearchRng;

/// A single-agent planning domain.
///
/// The return of a path is the sum of its transition rewards plus
/// [`Domain::terminal_reward`] of the state where it ends. Rewards may have any sign and scale
/// (planning domains usually give negative costs); selection policies normalise them by the
/// range the search has seen.
pub trait Domain {
    /// A node's state. Cloned once per node created and once per rollout.
    type State: Clone;
    /// An edge's label. Stored in the tree, one per node.
    type Action: Clone;

    /// Pushes onto `out` the actions of the children that a node at `state` gets when it is
    /// expanded (`out` is empty when called). Called once per expanded node. `depth` is the
    /// node's depth below the search root. The order matters: children are tried in it.
    /// The domain may draw from `rng` (e.g. to sample continuous actions); it is the search's
    /// seeded tree RNG, so the same seed gives the same children.
    fn expand(
        &self,
        state: &Self::State,
        depth: usize,
        rng: &mut SearchRng,
        out: &mut Vec<Self::Action>,
    );

    /// The state reached by taking `action` at `state`.
    fn apply(&self, state: &Self::State, action: &Self::Action) -> Self::State;

    /// The reward of the transition `state --action-->`. Default: 0.
    fn reward(&self, _state: &Self::State, _action: &Self::Action) -> f64 {
        0.0
    }

    /// Extra reward collected when a path ends at `state` (terminal or at the rollout depth
    /// limit). Default: 0.
    fn terminal_reward(&self, _state: &Self::State) -> f64 {
        0.0
    }

    /// Whether `state` fulfils the search's goal. Reaching it ends the search in
    /// [`StopMode::FirstGoal`](crate::StopMode::FirstGoal).
    fn is_goal(&self, state: &Self::State) -> bool;

    /// Whether no action may follow `state`. Default: [`Domain::is_goal`].
    fn is_terminal(&self, state: &Self::State) -> bool {
        self.is_goal(state)
    }

    /// Pushes onto `out` the actions a rollout may choose from at `state` (one is drawn
    /// uniformly by the default rollout policy). Default: the same actions as
    /// [`Domain::expand`] at depth `depth`.
    fn rollout_actions(
        &self,
        state: &Self::State,
        depth: usize,
        rng: &mut SearchRng,
        out: &mut Vec<Self::Action>,
    ) {
        self.expand(state, depth, rng, out)
    }

    /// How a rollout that ends in a non-goal state with no actions (a dead end) is scored:
    /// `Some(p)` scores it `p` below the worst return the search has seen so far; `None`
    /// (the default) scores it by its own return like any other path.
    fn dead_end_penalty(&self) -> Option<f64> {
        None
    }

    /// Pushes onto `out` one prior probability per action in `actions` (same order), used by
    /// prior-aware selection policies such as [`Puct`](crate::Puct). `out` is empty when
    /// called. Default: uniform, `1 / actions.len()` each.
    fn priors(&self, _state: &Self::State, actions: &[Self::Action], out: &mut Vec<f64>) {
        let p = 1.0 / actions.len().max(1) as f64;
        out.extend(std::iter::repeat_n(p, actions.len()));
    }
}
