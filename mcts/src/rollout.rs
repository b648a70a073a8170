//! Rollout (simulation) policies: which of [`crate::Domain::rollout_actions`]
//! a rollout takes at each step. The engine runs the loop (depth limit, rewards, goal and
//! dead-end detection); the policy only chooses.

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
}

/// Uniformly random rollouts (the default).
///
/// The index is `(rng.next_u64() * n) >> 64` (a multiply-high without rejection: its bias is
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
