//! Rollout (simulation) policies: which action a rollout takes at each step. The engine runs
//! the loop (depth limit, rewards, goal and dead-end detection); the policy only chooses,
//! either among the list of [`crate::Domain::rollout_actions`] ([`Rollout::choose`]) or by
//! asking the domain for one action ([`Rollout::next_action`], as [`UniformRollout`] does).

use crate::{Domain, SearchRng};
use rand::Rng;

/// A rollout policy.
pub trait Rollout<D: Domain> {
    /// Chooses the index of the action to take among `actions` (never empty) at `state`,
    /// `depth` moves below the search root.
    fn choose(
        &mut self,
        domain: &D,
        state: &D::State,
        depth: usize,
        actions: &[D::Action],
        rng: &mut SearchRng,
    ) -> usize;

    /// The action a rollout takes at `state`, `depth` moves below the search root, or `None` at
    /// a dead end. `buf` is an empty scratch vector. The engine calls this; the default lists
    /// [`Domain::rollout_actions`] into `buf` and takes the one [`Rollout::choose`] picks.
    #[inline]
    fn next_action(
        &mut self,
        domain: &mut D,
        state: &D::State,
        depth: usize,
        rng: &mut SearchRng,
        buf: &mut Vec<D::Action>,
    ) -> Option<D::Action> {
        domain.rollout_actions(state, depth, rng, buf);
        if buf.is_empty() {
            return None;
        }
        let i = self.choose(domain, state, depth, buf, rng);
        Some(buf.swap_remove(i))
    }
}

/// Uniformly random rollouts (the default): each step is the domain's own random action,
/// [`Domain::rollout_action`], which by default draws uniformly from
/// [`Domain::rollout_actions`] (a domain may override it to draw one action cheaply).
///
/// The uniform index is `(rng.next_u64() * n) >> 64` (a multiply-high without rejection: its bias is
/// below `n / 2^64`), so for 8 actions it is exactly `rng.next_u64() >> 61`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UniformRollout;

/// A uniform index in `0..n` from one `u64` draw (see [`UniformRollout`]).
#[inline]
pub fn uniform_index(rng: &mut SearchRng, n: usize) -> usize {
    ((rng.next_u64() as u128 * n as u128) >> 64) as usize
}

impl<D: Domain> Rollout<D> for UniformRollout {
    #[inline]
    fn choose(
        &mut self,
        _domain: &D,
        _state: &D::State,
        _depth: usize,
        actions: &[D::Action],
        rng: &mut SearchRng,
    ) -> usize {
        uniform_index(rng, actions.len())
    }

    #[inline]
    fn next_action(
        &mut self,
        domain: &mut D,
        state: &D::State,
        depth: usize,
        rng: &mut SearchRng,
        buf: &mut Vec<D::Action>,
    ) -> Option<D::Action> {
        domain.rollout_action(state, depth, rng, buf)
    }
}

/// A rollout policy from a closure `(domain, state, depth, actions, rng) -> index`.
#[derive(Debug, Clone, Copy)]
pub struct FnRollout<F>(pub F);

impl<D, F> Rollout<D> for FnRollout<F>
where
    D: Domain,
    F: FnMut(&D, &D::State, usize, &[D::Action], &mut SearchRng) -> usize,
{
    fn choose(
        &mut self,
        domain: &D,
        state: &D::State,
        depth: usize,
        actions: &[D::Action],
        rng: &mut SearchRng,
    ) -> usize {
        (self.0)(domain, state, depth, actions, rng)
    }
}
