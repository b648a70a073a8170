//! The selection step: which child the tree walk goes into at an expanded node.

use super::Search;
use crate::backup::Backup;
use crate::rollout::{Rollout, uniform_index};
use crate::select::{ChildStats, SelectContext, Selection, UnvisitedChild};
use crate::tree::{
    FLAG_DEAD, FLAG_DRAW, FLAG_EXHAUSTED, FLAG_NEG, FLAG_SECOND, Node, NodeId, NodeStats, Proof,
};
use crate::{Domain, SearchRng};

impl<D, S, R, B> Search<D, S, R, B>
where
    D: Domain,
    S: Selection,
    R: Rollout<D>,
    B: Backup,
{
    /// The flags of children selection skips: dead ends, and exhausted or proven subtrees
    /// when pruning (single-agent) or in two-player search (proofs).
    #[inline]
    fn skip_flags(&self) -> u16 {
        if self.config.prune_exhausted || self.two_player {
            FLAG_DEAD | FLAG_EXHAUSTED
        } else {
            FLAG_DEAD
        }
    }

    /// Two-player search: the statistics a proven child is scored by: its exact result for the
    /// player choosing at the parent (+1 a win, 0 a draw, -1 a loss), with so many visits that
    /// no policy adds exploration to it. `None` for an unproven child.
    #[inline]
    fn proven_stats(&self, parent: &Node<D::State>, child: &Node<D::State>) -> Option<NodeStats> {
        let p = Proof::from_flags(child.flags)?;
        let same = child.flags & FLAG_SECOND == parent.flags & FLAG_SECOND;
        let v = match (p, same) {
            (Proof::Draw, _) => 0.0,
            (Proof::Win, true) | (Proof::Loss, false) => 1.0,
            _ => -1.0,
        };
        let visits = 1u64 << 52;
        let n = visits as f64;
        Some(NodeStats {
            visits,
            sum: v * n,
            sum_sq: v * v * n,
            best: v,
        })
    }

    /// The selection step at an expanded node whose allowed children all exist.
    pub(super) fn select_child(&mut self, id: NodeId) -> Option<NodeId> {
        match (self.tree.slots.is_empty(), self.two_player) {
            (true, false) => self.select_child_with::<false, false>(id),
            (false, false) => self.select_child_with::<true, false>(id),
            (true, true) => self.select_child_with::<false, true>(id),
            (false, true) => self.select_child_with::<true, true>(id),
        }
    }

    /// [`Search::select_child`], reading shared statistics (`KEYED`) or each node's own, and
    /// scoring proven children by their exact results (`TWO`: two-player search).
    #[inline]
    fn select_child_with<const KEYED: bool, const TWO: bool>(
        &mut self,
        id: NodeId,
    ) -> Option<NodeId> {
        let mut skip = self.skip_flags();
        // Proven children are scored by their exact results, except proven draws below the
        // root, which are skipped: a draw scored 0 would hold the walk at a node whose other
        // children must still be proven.
        let at_root = TWO && id.0 == 0;
        if TWO && !at_root {
            skip |= FLAG_DRAW;
        }
        let tree = &self.tree;
        let p = &tree.nodes[id.index()];
        let ctx = SelectContext::new(p.stats.visits, self.min_ret, self.max_ret);
        let start = p.edge_start as usize;
        let kids = &tree.child_ids[start..start + p.num_children as usize];
        let uniform_prior = 1.0 / p.num_actions as f64;
        let has_priors = !tree.priors.is_empty();
        let mut best = f64::NEG_INFINITY;
        let mut best_id = None;
        let mut first_live = None;
        let mut ties = 0usize;
        for (k, &c) in kids.iter().enumerate() {
            let n = &tree.nodes[c.index()];
            if n.flags & skip != 0 {
                continue;
            }
            if n.stats.visits == 0 {
                return Some(c);
            }
            first_live.get_or_insert(c);
            let shared;
            let proven = if TWO { self.proven_stats(p, n) } else { None };
            let st: &NodeStats = if let Some(s) = &proven {
                s
            } else if KEYED {
                shared = tree.selection_stats(c);
                &shared
            } else {
                &n.stats
            };
            let inv = 1.0 / st.visits as f64;
            let cs = ChildStats {
                visits: st.visits,
                value: self.backup.value(st),
                mean: st.sum * inv,
                mean_sq: st.sum_sq * inv,
                prior: if has_priors {
                    tree.priors[start + k]
                } else {
                    uniform_prior
                },
            };
            let s = self.selection.score(&ctx, &cs);
            if s > best {
                best = s;
                best_id = Some(c);
                ties = 1;
            } else if s == best {
                ties += 1;
                if uniform_index(&mut self.tree_rng, ties) == 0 {
                    best_id = Some(c);
                }
            }
        }
        best_id.or(first_live)
    }

    /// The selection step of a policy that scores unvisited children, at an expanded node:
    /// `Ok(child)` to walk into an existing child, `Err(k)` to create the child of the action
    /// at position `k` (among the node's actions; the first uncreated one with the highest
    /// prior), `None` if every child exists and is a dead end or exhausted. Uncreated children
    /// compete only while the node has fewer than `limit` children (progressive widening), or
    /// when no existing child can be selected.
    pub(super) fn select_scored(
        &mut self,
        id: NodeId,
        limit: usize,
    ) -> Option<Result<NodeId, usize>> {
        let mut skip = self.skip_flags();
        let at_root = self.two_player && id.0 == 0;
        if self.two_player && !at_root {
            skip |= FLAG_DRAW;
        }
        let keyed = !self.tree.slots.is_empty();
        let tree = &self.tree;
        let p = &tree.nodes[id.index()];
        let ctx = SelectContext::new(p.stats.visits, self.min_ret, self.max_ret);
        let start = p.edge_start as usize;
        let (created, total) = (p.num_children as usize, p.num_actions as usize);
        let uniform_prior = 1.0 / total as f64;
        let priors = if tree.priors.is_empty() {
            &[][..]
        } else {
            &tree.priors[start..start + total]
        };
        let prior = |k: usize| priors.get(k).copied().unwrap_or(uniform_prior);
        let mut best = Argmax {
            score: f64::NEG_INFINITY,
            pick: None,
            ties: 0,
        };
        // Visited children first (their prior mass feeds the first-play urgency).
        let mut visited_prior = 0.0;
        let mut unvisited = false;
        for (k, &c) in tree.child_ids[start..start + created].iter().enumerate() {
            let n = &tree.nodes[c.index()];
            if n.stats.visits == 0 {
                unvisited |= n.flags & skip == 0;
                continue;
            }
            visited_prior += prior(k);
            if n.flags & skip != 0 {
                continue;
            }
            let proven = if self.two_player {
                self.proven_stats(p, n)
            } else {
                None
            };
            let st = if let Some(s) = proven {
                s
            } else if keyed {
                tree.selection_stats(c)
            } else {
                n.stats
            };
            let inv = 1.0 / st.visits as f64;
            let cs = ChildStats {
                visits: st.visits,
                value: self.backup.value(&st),
                mean: st.sum * inv,
                mean_sq: st.sum_sq * inv,
                prior: prior(k),
            };
            best.offer(self.selection.score(&ctx, &cs), Ok(c), &mut self.tree_rng);
        }
        // The parent's value for the player choosing at it (in two-player search its
        // statistics are for the player who moved into it).
        let chooser = if (p.flags & FLAG_NEG != 0) == (p.flags & FLAG_SECOND != 0) {
            1.0
        } else {
            -1.0
        };
        let parent_value = if p.stats.visits == 0 {
            0.0
        } else {
            chooser * self.backup.value(&p.stats)
        };
        let unvisited_score = |prior: f64| {
            let u = UnvisitedChild {
                prior,
                parent_value,
                visited_prior,
            };
            self.selection.unvisited_score(&ctx, &u)
        };
        if unvisited {
            for (k, &c) in tree.child_ids[start..start + created].iter().enumerate() {
                let n = &tree.nodes[c.index()];
                if n.stats.visits == 0 && n.flags & skip == 0 {
                    best.offer(unvisited_score(prior(k)), Ok(c), &mut self.tree_rng);
                }
            }
        }
        if created < total && (created < limit || best.pick.is_none()) {
            let mut k_best = created;
            for k in created + 1..total {
                if prior(k) > prior(k_best) {
                    k_best = k;
                }
            }
            best.offer(
                unvisited_score(prior(k_best)),
                Err(k_best),
                &mut self.tree_rng,
            );
        }
        best.pick
    }
}

/// The running best of a selection step: the highest score, exact ties broken uniformly (a
/// reservoir of one, drawing from the tree RNG only on a tie).
struct Argmax<T> {
    score: f64,
    pick: Option<T>,
    ties: usize,
}

impl<T> Argmax<T> {
    #[inline]
    fn offer(&mut self, score: f64, cand: T, rng: &mut SearchRng) {
        if score > self.score || self.pick.is_none() {
            self.score = score;
            self.pick = Some(cand);
            self.ties = 1;
        } else if score == self.score {
            self.ties += 1;
            if uniform_index(rng, self.ties) == 0 {
                self.pick = Some(cand);
            }
        }
    }
}
