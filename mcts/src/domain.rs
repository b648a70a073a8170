//! The trait a planning domain implements to be searched by the engine.
//!
//! The engine never looks inside states or actions: the domain decides which children a node
//! gets ([`Domain::expand`]), applies actions ([`Domain::apply`]), scores transitions
//! ([`Domain::reward`]) and says when a state reaches the goal ([`Domain::is_goal`]) or is
//! terminal ([`Domain::is_terminal`]). Everything optional is a defaulted hook.
//!
//! A search owns its domain value (or a `&mut` to it: `&mut D` is a domain whenever `D` is),
//! and the hooks that produce actions ([`Domain::expand`], [`Domain::rollout_actions`],
//! [`Domain::rollout_action`], [`Domain::priors`]) take `&mut self`: a domain keeps its
//! caches and scratch buffers in plain fields, with no interior mutability.
//! [`ParallelSearch`](crate::ParallelSearch) gives every tree its own clone, made on the
//! calling thread, so a domain runs in parallel as soon as it is `Clone + Send` (with states
//! and actions `Send`); it need not be `Sync`. Share large read-only data (a scene, a map)
//! by reference or `Arc` inside the domain value so that the clones are cheap.

use crate::SearchRng;
use crate::game::Player;

/// A single-agent planning domain.
///
/// # Assumptions of the search
///
/// [`SearchConfig::prune_exhausted`](crate::SearchConfig::prune_exhausted),
/// [`MaxBackup`](crate::MaxBackup) and the reading "an exhausted tree means the best solution is
/// optimal" ([`StopReason::Exhausted`](crate::StopReason::Exhausted)) assume a deterministic
/// domain whose [`Domain::expand`] is complete: `apply` and the rewards are functions of the
/// state and action, and `expand` lists every action worth considering at a state. A domain that
/// samples its children from `rng` (continuous actions) still gets a valid search, but
/// "exhausted" then means "every sampled child was tried", not "optimal".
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
        &mut self,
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

    /// Pushes onto `out` the actions a rollout policy chooses from at `state` (see
    /// [`Rollout::choose`](crate::Rollout::choose)). Default: the same actions as
    /// [`Domain::expand`] at depth `depth`.
    #[inline]
    fn rollout_actions(
        &mut self,
        state: &Self::State,
        depth: usize,
        rng: &mut SearchRng,
        out: &mut Vec<Self::Action>,
    ) {
        self.expand(state, depth, rng, out)
    }

    /// The one-action rollout hook: a random action for a rollout at `state`, or `None` at a
    /// dead end (no action). The default rollout policy,
    /// [`UniformRollout`](crate::UniformRollout), calls it at every rollout step. Override it
    /// when one random action is much cheaper to draw than the whole list (sample an object,
    /// then one of its moves). `buf` is an empty scratch vector the hook may use.
    ///
    /// Default: [`Domain::rollout_actions`] into `buf`, then one of them uniformly with
    /// [`uniform_index`](crate::rollout::uniform_index)`(rng, buf.len())`.
    #[inline]
    fn rollout_action(
        &mut self,
        state: &Self::State,
        depth: usize,
        rng: &mut SearchRng,
        buf: &mut Vec<Self::Action>,
    ) -> Option<Self::Action> {
        self.rollout_actions(state, depth, rng, buf);
        if buf.is_empty() {
            return None;
        }
        let i = crate::rollout::uniform_index(rng, buf.len());
        buf.get(i).cloned()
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
    fn priors(&mut self, _state: &Self::State, actions: &[Self::Action], out: &mut Vec<f64>) {
        let p = 1.0 / actions.len().max(1) as f64;
        out.extend(std::iter::repeat_n(p, actions.len()));
    }

    /// A transposition key of `state`: with
    /// [`SearchConfig::transpositions`](crate::SearchConfig::transpositions), nodes whose states
    /// have equal keys share one statistics entry, and a node whose key repeats an ancestor's is
    /// not expanded. Equal keys must mean equal states. Default: none (the node keeps its own
    /// statistics).
    fn key(&self, _state: &Self::State) -> Option<u64> {
        None
    }

    /// Two-player search: the player to move at `state`. `None` (the default) is a
    /// single-agent domain; [`GameDomain`](crate::GameDomain) answers `Some` for every state,
    /// which puts the search in two-player mode (see [`game`](crate::game)). The search asks it
    /// of the root when it is created, and of every node it creates in two-player mode. The
    /// solver's loss and draw proofs read a node's children as all its moves: a two-player
    /// domain whose `expand` samples moves must turn [`SearchConfig::solver`](crate::SearchConfig::solver)
    /// off or use progressive widening (which proves only wins).
    fn player(&self, _state: &Self::State) -> Option<Player> {
        None
    }
}

/// A search may borrow its domain mutably instead of owning it (`Search::new(&mut domain, ..)`),
/// to read the domain's state after the search.
impl<D: Domain + ?Sized> Domain for &mut D {
    type State = D::State;
    type Action = D::Action;

    #[inline]
    fn expand(
        &mut self,
        state: &Self::State,
        depth: usize,
        rng: &mut SearchRng,
        out: &mut Vec<Self::Action>,
    ) {
        (**self).expand(state, depth, rng, out)
    }
    #[inline]
    fn apply(&self, state: &Self::State, action: &Self::Action) -> Self::State {
        (**self).apply(state, action)
    }
    #[inline]
    fn reward(&self, state: &Self::State, action: &Self::Action) -> f64 {
        (**self).reward(state, action)
    }
    #[inline]
    fn terminal_reward(&self, state: &Self::State) -> f64 {
        (**self).terminal_reward(state)
    }
    #[inline]
    fn is_goal(&self, state: &Self::State) -> bool {
        (**self).is_goal(state)
    }
    #[inline]
    fn is_terminal(&self, state: &Self::State) -> bool {
        (**self).is_terminal(state)
    }
    #[inline]
    fn rollout_actions(
        &mut self,
        state: &Self::State,
        depth: usize,
        rng: &mut SearchRng,
        out: &mut Vec<Self::Action>,
    ) {
        (**self).rollout_actions(state, depth, rng, out)
    }
    #[inline]
    fn rollout_action(
        &mut self,
        state: &Self::State,
        depth: usize,
        rng: &mut SearchRng,
        buf: &mut Vec<Self::Action>,
    ) -> Option<Self::Action> {
        (**self).rollout_action(state, depth, rng, buf)
    }
    #[inline]
    fn dead_end_penalty(&self) -> Option<f64> {
        (**self).dead_end_penalty()
    }
    #[inline]
    fn priors(&mut self, state: &Self::State, actions: &[Self::Action], out: &mut Vec<f64>) {
        (**self).priors(state, actions, out)
    }
    #[inline]
    fn key(&self, state: &Self::State) -> Option<u64> {
        (**self).key(state)
    }
    #[inline]
    fn player(&self, state: &Self::State) -> Option<Player> {
        (**self).player(state)
    }
}
