//! Re-rooting: committing a root action and keeping its subtree.

use super::Search;
use super::result::BestSolution;
use crate::Domain;
use crate::backup::Backup;
use crate::rollout::Rollout;
use crate::select::Selection;
#[allow(unused_imports)] // rustdoc links
use crate::tree::Tree;
use crate::tree::{
    FLAG_EXPANDED, FLAG_GOAL, FLAG_NEG, FLAG_REPEAT, FLAG_SECOND, FLAG_TERMINAL, NodeId,
};

impl<D, S, R, B> Search<D, S, R, B>
where
    D: Domain,
    D::Action: PartialEq,
    S: Selection,
    R: Rollout<D>,
    B: Backup,
{
    /// Commits the root action with index `action_index` (among the root's actions as
    /// [`Tree::actions`] lists them now): the
    /// child becomes the new root, its subtree is kept (compacted, statistics re-based so
    /// returns are measured from the new root) and the rest is dropped. Expands the root
    /// and creates the child if needed. Returns the new root's old id, or `None` if the root
    /// has no such action.
    ///
    /// The best solution is kept when it goes through the new root: a goal node in the kept
    /// subtree, or a rollout's goal path whose first action is the committed one (actions are
    /// compared with `==`, hence the bound); otherwise the best goal node of the kept subtree
    /// (if any) becomes the solution. A two-player search keeps its proofs (they are about the
    /// kept subtrees).
    pub fn advance(&mut self, action_index: usize) -> Option<NodeId> {
        let root = NodeId(0);
        let n = &self.tree.nodes[0];
        if n.flags & FLAG_TERMINAL != 0 {
            return None;
        }
        if n.flags & FLAG_EXPANDED == 0 && !self.expand(root) {
            return None;
        }
        if action_index >= self.tree.nodes[0].num_actions as usize {
            return None;
        }
        while (self.tree.nodes[0].num_children as usize) <= action_index {
            self.create_child(root, false);
        }
        let child = self.tree.children(root)[action_index];
        self.advance_to(child);
        Some(child)
    }

    /// Commits the root child `child` (see [`Search::advance`]). Returns false (and does
    /// nothing) if `child` is not a child of the root.
    pub fn advance_to(&mut self, child: NodeId) -> bool {
        if self.tree.get(child).is_none_or(|n| n.parent != NodeId(0)) {
            return false;
        }
        let g0 = self.tree.nodes[child.index()].path_reward;
        // A rollout's goal path from the old root that starts with the committed action.
        let through_child = self.best.as_ref().is_some_and(|b| {
            b.leaf == NodeId(0)
                && b.tail
                    .first()
                    .is_some_and(|a| self.tree.action(child) == Some(a))
        });
        let (tree, map) = self.tree.subtree(child);
        self.tree = tree;
        self.tree.nodes[0].flags &= !FLAG_REPEAT;
        if self.two_player {
            // The root's statistics are for the player to move at it (a child's were for the
            // player who moved into it).
            let root = &mut self.tree.nodes[0];
            if (root.flags & FLAG_NEG != 0) != (root.flags & FLAG_SECOND != 0) {
                root.flags ^= FLAG_NEG;
                root.stats.sum = -root.stats.sum;
                root.stats.best = -root.stats.best;
            }
        }
        self.best = self.best.take().and_then(|mut b| {
            if through_child {
                b.leaf = NodeId(0);
                b.tail.remove(0);
                b.reward -= g0;
                return Some(b);
            }
            let l = map[b.leaf.index()];
            (l != NodeId::NONE).then(|| {
                b.leaf = l;
                b.reward -= g0;
                b
            })
        });
        self.adopt_best_goal_node();
        self.min_ret -= g0;
        self.max_ret -= g0;
        self.worst_ret -= g0;
        self.max_depth = self.tree.max_depth();
        if self.tree.nodes[0].flags & FLAG_EXPANDED != 0 {
            self.noise_root();
        }
        true
    }

    /// Makes the best goal node of the tree the solution if it beats the one kept (by return,
    /// or in [`StopMode::FirstGoal`](crate::StopMode::FirstGoal) when the one kept was found
    /// by a rollout), as a new goal node would in an iteration.
    fn adopt_best_goal_node(&mut self) {
        let mut found: Option<(NodeId, f64)> = None;
        for (i, n) in self.tree.nodes.iter().enumerate() {
            if n.flags & FLAG_GOAL != 0 {
                let ret = n.path_reward + self.domain.terminal_reward(&n.state);
                if found.is_none_or(|(_, r)| ret > r) {
                    found = Some((NodeId(i as u32), ret));
                }
            }
        }
        let Some((leaf, reward)) = found else {
            return;
        };
        let first_goal = self.config.stop == crate::StopMode::FirstGoal;
        if self
            .best
            .as_ref()
            .is_none_or(|b| reward > b.reward || (first_goal && !b.in_tree))
        {
            self.best = Some(BestSolution {
                leaf,
                tail: Vec::new(),
                reward,
                in_tree: true,
                iteration: self.total_iterations,
            });
        }
    }
}
