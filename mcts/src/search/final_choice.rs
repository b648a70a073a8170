//! The final choice: which root child a run commits to.

use super::Search;
use crate::Domain;
use crate::backup::Backup;
use crate::rollout::Rollout;
use crate::search::FinalChoice;
use crate::select::Selection;
use crate::tree::{FLAG_DEAD, FLAG_EXHAUSTED, FLAG_SECOND, FLAG_TERMINAL, Node, NodeId, Proof};

impl<D, S, R, B> Search<D, S, R, B>
where
    D: Domain,
    S: Selection,
    R: Rollout<D>,
    B: Backup,
{
    /// The root action `rule` chooses now (see [`FinalChoice`]), if any.
    pub fn final_action(&self, rule: FinalChoice) -> Option<D::Action> {
        if rule == FinalChoice::Solution
            && let Some(b) = &self.best
        {
            if b.leaf != self.tree.root() {
                let c = self.root_child_above(b.leaf);
                return self.tree.action(c).cloned();
            }
            if let Some(a) = b.tail.first() {
                return Some(a.clone());
            }
        }
        let c = self.final_child(rule)?;
        self.tree.action(c).cloned()
    }

    /// The root child `rule` chooses now (see [`FinalChoice`]), if the root has children. For
    /// [`FinalChoice::Solution`]: the root child on the solution's path when that path leaves
    /// the root through a tree node; otherwise (no solution, or one found by a rollout from the
    /// root) as [`FinalChoice::ProvenBest`].
    ///
    /// In two-player search (see [`crate::game`]): a child proven a win for the player to move
    /// at the root (the earliest), else the child `rule` picks among those that are not proven
    /// losses for that player (most visits for [`FinalChoice::Solution`],
    /// [`FinalChoice::ProvenBest`] and [`FinalChoice::MostVisits`]; the best value for
    /// [`FinalChoice::BestValue`]), or among all children if every one is a proven loss.
    pub fn final_child(&self, rule: FinalChoice) -> Option<NodeId> {
        if self.two_player {
            return self.final_child_two_player(rule);
        }
        let tree = &self.tree;
        let root = tree.root();
        let kids = tree.children(root);
        let earliest_max = |key: &dyn Fn(&Node<D::State>) -> Option<f64>| {
            let mut best: Option<(NodeId, f64)> = None;
            for &c in kids {
                if let Some(v) = key(tree.node(c))
                    && best.is_none_or(|(_, b)| v > b)
                {
                    best = Some((c, v));
                }
            }
            best
        };
        match rule {
            FinalChoice::MostVisits => tree.most_visited_child(root),
            FinalChoice::BestValue => {
                earliest_max(&|n| (n.stats.visits > 0).then(|| self.backup.value(&n.stats)))
                    .map(|(c, _)| c)
                    .or_else(|| tree.most_visited_child(root))
            }
            FinalChoice::Solution => match &self.best {
                Some(b) if b.leaf != root => Some(self.root_child_above(b.leaf)),
                _ => self.final_child(FinalChoice::ProvenBest),
            },
            FinalChoice::ProvenBest => {
                let proven = |n: &Node<D::State>| {
                    n.stats.visits > 0
                        && n.flags & FLAG_DEAD == 0
                        && n.flags & (FLAG_TERMINAL | FLAG_EXHAUSTED) != 0
                };
                let Some((c, v)) = earliest_max(&|n| proven(n).then_some(n.stats.best)) else {
                    return tree.most_visited_child(root);
                };
                let beaten = kids.iter().any(|&o| o != c && tree.node(o).stats.best > v);
                if beaten {
                    tree.most_visited_child(root)
                } else {
                    Some(c)
                }
            }
        }
    }

    /// [`Search::final_child`] in two-player search.
    fn final_child_two_player(&self, rule: FinalChoice) -> Option<NodeId> {
        let tree = &self.tree;
        let root = tree.root();
        let kids = tree.children(root);
        let mover = tree.nodes[0].flags & FLAG_SECOND;
        // A child's proof seen by the player to move at the root.
        let view = |c: NodeId| {
            let n = tree.node(c);
            n.proof().map(|p| {
                if n.flags & FLAG_SECOND == mover {
                    p
                } else {
                    p.flip()
                }
            })
        };
        if let Some(&c) = kids.iter().find(|&&c| view(c) == Some(Proof::Win)) {
            return Some(c);
        }
        let open: Vec<NodeId> = kids
            .iter()
            .copied()
            .filter(|&c| view(c) != Some(Proof::Loss))
            .collect();
        let pool = if open.is_empty() { kids } else { &open[..] };
        let mut best: Option<(NodeId, f64)> = None;
        for &c in pool {
            let st = &tree.node(c).stats;
            let v = match rule {
                FinalChoice::BestValue if st.visits > 0 => self.backup.value(st),
                FinalChoice::BestValue => f64::NEG_INFINITY,
                _ => st.visits as f64,
            };
            if best.is_none_or(|(_, b)| v > b) {
                best = Some((c, v));
            }
        }
        best.map(|(c, _)| c)
    }

    /// The root child on the path from the root to `id` (`id` not the root).
    fn root_child_above(&self, id: NodeId) -> NodeId {
        let mut cur = id;
        while let Some(p) = self.tree.parent(cur)
            && p != self.tree.root()
        {
            cur = p;
        }
        cur
    }
}
