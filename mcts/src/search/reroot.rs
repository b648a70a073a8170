//! Re-rooting: committing a root action and keeping its subtree.

use super::Search;
use crate::Domain;
use crate::backup::Backup;
use crate::rollout::Rollout;
use crate::select::Selection;
#[allow(unused_imports)] // rustdoc links
use crate::tree::Tree;
use crate::tree::{FLAG_EXPANDED, FLAG_TERMINAL, NodeId};

impl<D, S, R, B> Search<D, S, R, B>
where
    D: Domain,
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
        let (tree, map) = self.tree.subtree(child);
        self.tree = tree;
        self.best = self.best.take().and_then(|mut b| {
            let l = map[b.leaf.index()];
            (l != NodeId::NONE).then(|| {
                b.leaf = l;
                b.reward -= g0;
                b
            })
        });
        self.min_ret -= g0;
        self.max_ret -= g0;
        self.worst_ret -= g0;
        self.max_depth = self.tree.max_depth();
        if self.tree.nodes[0].flags & FLAG_EXPANDED != 0 {
            self.noise_root();
        }
        true
    }
}
