//! The search tree: an arena of nodes addressed by [`NodeId`].
//!
//! Nodes live in one `Vec`; the actions a node gets when it is expanded are stored
//! contiguously in a shared edge pool, next to the ids of the children created so far
//! (children are created lazily, in the order the domain gave the actions). The tree is
//! read-only from outside the crate: inspect it with [`Tree::root`], [`Tree::node`],
//! [`Tree::children`], [`Tree::parent`] and the [`Node`] accessors.

use serde::{Deserialize, Serialize};

#[allow(unused_imports)] // rustdoc links
use crate::game::Player;

/// The index of a node in the tree's arena.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct NodeId(pub u32);

impl NodeId {
    /// The id used for "no node" (a root's parent, an uncreated child).
    pub const NONE: NodeId = NodeId(u32::MAX);

    /// The arena index of this id.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Visit statistics of a node: every return backed up through it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NodeStats {
    /// How many returns were backed up through the node.
    pub visits: u64,
    /// Sum of the backed-up returns.
    pub sum: f64,
    /// Sum of the squares of the backed-up returns.
    pub sum_sq: f64,
    /// Best (highest) backed-up return; `-inf` before the first visit.
    pub best: f64,
}

impl Default for NodeStats {
    fn default() -> Self {
        NodeStats {
            visits: 0,
            sum: 0.0,
            sum_sq: 0.0,
            best: f64::NEG_INFINITY,
        }
    }
}

impl NodeStats {
    /// Records one return.
    #[inline]
    pub fn push(&mut self, ret: f64) {
        self.visits += 1;
        self.sum += ret;
        self.sum_sq += ret * ret;
        if ret > self.best {
            self.best = ret;
        }
    }

    /// Mean backed-up return (0 when unvisited).
    #[inline]
    pub fn mean(&self) -> f64 {
        if self.visits == 0 {
            0.0
        } else {
            self.sum / self.visits as f64
        }
    }

    /// Mean of the squared returns (0 when unvisited).
    #[inline]
    pub fn mean_sq(&self) -> f64 {
        if self.visits == 0 {
            0.0
        } else {
            self.sum_sq / self.visits as f64
        }
    }

    /// Shifts every recorded return by `delta` (used when the tree is re-rooted).
    pub(crate) fn shift(&mut self, delta: f64) {
        let n = self.visits as f64;
        // sum (x + d)^2 = sum x^2 + 2 d sum x + n d^2
        self.sum_sq += 2.0 * delta * self.sum + n * delta * delta;
        self.sum += n * delta;
        self.best += delta;
    }
}

pub(crate) const FLAG_EXPANDED: u16 = 1;
pub(crate) const FLAG_GOAL: u16 = 2;
pub(crate) const FLAG_TERMINAL: u16 = 4;
pub(crate) const FLAG_DEAD: u16 = 8;
pub(crate) const FLAG_EXHAUSTED: u16 = 16;
/// The node's state repeats one of its ancestors' (equal transposition keys): never expanded.
pub(crate) const FLAG_REPEAT: u16 = 32;
/// Two-player search: [`Player::Second`] moves at the node.
pub(crate) const FLAG_SECOND: u16 = 64;
/// Two-player search: the node's statistics are for [`Player::Second`] (the player who moved
/// into it; at the root, the player to move there).
pub(crate) const FLAG_NEG: u16 = 128;
/// Proofs (MCTS-Solver), for the player to move at the node.
pub(crate) const FLAG_WIN: u16 = 256;
pub(crate) const FLAG_LOSS: u16 = 512;
pub(crate) const FLAG_DRAW: u16 = 1024;
pub(crate) const FLAG_PROVEN: u16 = FLAG_WIN | FLAG_LOSS | FLAG_DRAW;

/// What the solver proved about a node, for the player to move at it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Proof {
    /// The player to move wins with best play.
    Win,
    /// The player to move loses whatever they play.
    Loss,
    /// Best play by both sides ends in a draw.
    Draw,
}

impl Proof {
    /// The same result seen by the other player.
    pub fn flip(self) -> Proof {
        match self {
            Proof::Win => Proof::Loss,
            Proof::Loss => Proof::Win,
            Proof::Draw => Proof::Draw,
        }
    }

    pub(crate) fn flag(self) -> u16 {
        match self {
            Proof::Win => FLAG_WIN,
            Proof::Loss => FLAG_LOSS,
            Proof::Draw => FLAG_DRAW,
        }
    }

    pub(crate) fn from_flags(flags: u16) -> Option<Proof> {
        if flags & FLAG_WIN != 0 {
            Some(Proof::Win)
        } else if flags & FLAG_LOSS != 0 {
            Some(Proof::Loss)
        } else if flags & FLAG_DRAW != 0 {
            Some(Proof::Draw)
        } else {
            None
        }
    }

    /// The proof of a terminal outcome (`> 0` a win, `< 0` a loss, `0` a draw).
    pub(crate) fn of_outcome(o: f64) -> Proof {
        if o > 0.0 {
            Proof::Win
        } else if o < 0.0 {
            Proof::Loss
        } else {
            Proof::Draw
        }
    }
}

/// One node of the tree.
#[derive(Debug, Clone)]
pub struct Node<S> {
    pub(crate) state: S,
    pub(crate) stats: NodeStats,
    /// Sum of the transition rewards from the root to this node.
    pub(crate) path_reward: f64,
    pub(crate) parent: NodeId,
    /// Index of this node's action in the edge pool (`u32::MAX` for the root).
    pub(crate) edge: u32,
    pub(crate) edge_start: u32,
    pub(crate) num_actions: u32,
    pub(crate) num_children: u32,
    pub(crate) depth: u32,
    pub(crate) flags: u16,
}

impl<S> Node<S> {
    /// The node's state.
    pub fn state(&self) -> &S {
        &self.state
    }
    /// The node's visit statistics.
    pub fn stats(&self) -> &NodeStats {
        &self.stats
    }
    /// How many returns were backed up through the node.
    pub fn visits(&self) -> u64 {
        self.stats.visits
    }
    /// Sum of the returns backed up through the node.
    pub fn reward_sum(&self) -> f64 {
        self.stats.sum
    }
    /// Sum of the squared returns backed up through the node.
    pub fn reward_sq_sum(&self) -> f64 {
        self.stats.sum_sq
    }
    /// Mean backed-up return (0 when unvisited).
    pub fn mean(&self) -> f64 {
        self.stats.mean()
    }
    /// Best backed-up return (`-inf` when unvisited).
    pub fn best(&self) -> f64 {
        self.stats.best
    }
    /// Sum of the transition rewards from the root to this node.
    pub fn path_reward(&self) -> f64 {
        self.path_reward
    }
    /// Depth below the root (the root is 0).
    pub fn depth(&self) -> usize {
        self.depth as usize
    }
    /// Whether [`Domain::expand`](crate::Domain::expand) has been called on this node.
    pub fn is_expanded(&self) -> bool {
        self.flags & FLAG_EXPANDED != 0
    }
    /// Whether the node's state reaches the goal.
    pub fn is_goal(&self) -> bool {
        self.flags & FLAG_GOAL != 0
    }
    /// Whether the node's state is terminal (no action may follow).
    pub fn is_terminal(&self) -> bool {
        self.flags & FLAG_TERMINAL != 0
    }
    /// Whether the node is a dead end: a non-goal, non-terminal node without actions, or a
    /// node all of whose children are dead ends. Dead ends are never selected again.
    pub fn is_dead_end(&self) -> bool {
        self.flags & FLAG_DEAD != 0
    }
    /// Whether the node's subtree is exhausted: a dead end, a terminal node already evaluated,
    /// or a node all of whose children exist and are exhausted. With
    /// [`SearchConfig::prune_exhausted`](crate::SearchConfig::prune_exhausted) such nodes are
    /// not selected again (their returns are deterministic and already recorded).
    pub fn is_exhausted(&self) -> bool {
        self.flags & FLAG_EXHAUSTED != 0
    }
    /// Whether the node was cut for repetition: its state repeats an ancestor's (equal
    /// transposition keys), so it is never expanded.
    pub fn is_repetition(&self) -> bool {
        self.flags & FLAG_REPEAT != 0
    }
    /// What the solver proved about the node, for the player to move at it (two-player
    /// search only).
    pub fn proof(&self) -> Option<Proof> {
        Proof::from_flags(self.flags)
    }
    /// How many actions expansion gave this node (0 before expansion).
    pub fn num_actions(&self) -> usize {
        self.num_actions as usize
    }
    /// How many children have been created so far.
    pub fn num_children(&self) -> usize {
        self.num_children as usize
    }
}

/// The arena tree of a search. `S` is the state type, `A` the action type.
#[derive(Debug, Clone)]
pub struct Tree<S, A> {
    pub(crate) nodes: Vec<Node<S>>,
    /// Actions of every expanded node, contiguous per node.
    pub(crate) actions: Vec<A>,
    /// Child ids, parallel to `actions` (`NodeId::NONE` until created).
    pub(crate) child_ids: Vec<NodeId>,
    /// Priors, parallel to `actions` once a prior-using policy has expanded a node (empty
    /// before: every node expanded earlier then gets its priors at once).
    pub(crate) priors: Vec<f64>,
    /// Transposition keys, parallel to `nodes` when transpositions are on (empty otherwise).
    pub(crate) keys: Vec<Option<u64>>,
    /// The shared statistics entry of each node, parallel to `nodes` when transpositions are
    /// on (`u32::MAX`: none, the node keeps its own).
    pub(crate) slots: Vec<u32>,
    /// Shared statistics entries: returns measured from the node (below it), not from the root.
    pub(crate) shared: Vec<NodeStats>,
    /// The entry of each (key, statistics for the second player) pair.
    pub(crate) table: std::collections::HashMap<(u64, bool), u32>,
}

/// No shared statistics entry.
pub(crate) const NO_SLOT: u32 = u32::MAX;

impl<S, A> Tree<S, A> {
    pub(crate) fn new(root_state: S, goal: bool, terminal: bool) -> Self {
        let mut flags: u16 = 0;
        if goal {
            flags |= FLAG_GOAL;
        }
        if terminal {
            flags |= FLAG_TERMINAL;
        }
        Tree {
            nodes: vec![Node {
                state: root_state,
                stats: NodeStats::default(),
                path_reward: 0.0,
                parent: NodeId::NONE,
                edge: u32::MAX,
                edge_start: 0,
                num_actions: 0,
                num_children: 0,
                depth: 0,
                flags,
            }],
            actions: Vec::new(),
            child_ids: Vec::new(),
            priors: Vec::new(),
            keys: Vec::new(),
            slots: Vec::new(),
            shared: Vec::new(),
            table: Default::default(),
        }
    }

    /// The transposition key of `id`'s state (`None` without transpositions or key).
    pub fn key(&self, id: NodeId) -> Option<u64> {
        self.keys.get(id.index()).copied().flatten()
    }

    /// The statistics selection reads for `id`: its own, or (with transpositions) the entry it
    /// shares with every node of the same key, re-based onto returns from the root.
    pub fn selection_stats(&self, id: NodeId) -> NodeStats {
        let n = &self.nodes[id.index()];
        match self.slots.get(id.index()) {
            Some(&s) if s != NO_SLOT => {
                let mut st = self.shared[s as usize];
                if n.path_reward != 0.0 {
                    st.shift(n.path_reward);
                }
                st
            }
            _ => n.stats,
        }
    }

    /// The root's id (always `NodeId(0)`).
    pub fn root(&self) -> NodeId {
        NodeId(0)
    }

    /// Number of nodes in the tree.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the tree is empty (never: there is always a root).
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node with id `id`. Panics if `id` is not in the tree.
    pub fn node(&self, id: NodeId) -> &Node<S> {
        &self.nodes[id.index()]
    }

    /// The node with id `id`, or `None`.
    pub fn get(&self, id: NodeId) -> Option<&Node<S>> {
        self.nodes.get(id.index())
    }

    /// Ids of the children created so far, in the order expansion gave their actions.
    pub fn children(&self, id: NodeId) -> &[NodeId] {
        let n = &self.nodes[id.index()];
        let s = n.edge_start as usize;
        &self.child_ids[s..s + n.num_children as usize]
    }

    /// All actions expansion gave the node (children exist for the first
    /// [`Node::num_children`] of them). In the order expansion gave them, except that a policy
    /// with first-play urgency ([`Puct`](crate::Puct)) moves an action forward when it creates
    /// its child out of order.
    pub fn actions(&self, id: NodeId) -> &[A] {
        let n = &self.nodes[id.index()];
        let s = n.edge_start as usize;
        &self.actions[s..s + n.num_actions as usize]
    }

    /// The prior of the action leading to `id` (`None` for the root or when no priors are kept).
    pub fn prior(&self, id: NodeId) -> Option<f64> {
        let e = self.nodes[id.index()].edge;
        if e == u32::MAX {
            None
        } else {
            self.priors.get(e as usize).copied()
        }
    }

    /// The parent of `id` (`None` for the root).
    pub fn parent(&self, id: NodeId) -> Option<NodeId> {
        let p = self.nodes[id.index()].parent;
        (p != NodeId::NONE).then_some(p)
    }

    /// The action leading from the parent to `id` (`None` for the root).
    pub fn action(&self, id: NodeId) -> Option<&A> {
        let e = self.nodes[id.index()].edge;
        (e != u32::MAX).then(|| &self.actions[e as usize])
    }

    /// The position of `id` among its parent's children (`None` for the root).
    pub fn child_index(&self, id: NodeId) -> Option<usize> {
        let n = &self.nodes[id.index()];
        if n.parent == NodeId::NONE {
            return None;
        }
        Some((n.edge - self.nodes[n.parent.index()].edge_start) as usize)
    }

    /// The actions from the root to `id`.
    pub fn path_to(&self, id: NodeId) -> Vec<A>
    where
        A: Clone,
    {
        let mut path = Vec::with_capacity(self.nodes[id.index()].depth as usize);
        let mut cur = id;
        while let Some(a) = self.action(cur) {
            path.push(a.clone());
            cur = self.nodes[cur.index()].parent;
        }
        path.reverse();
        path
    }

    /// The root child with the most visits (ties: the earliest), if any.
    pub fn most_visited_child(&self, id: NodeId) -> Option<NodeId> {
        let mut best: Option<NodeId> = None;
        for &c in self.children(id) {
            if best.is_none_or(|b| self.node(c).visits() > self.node(b).visits()) {
                best = Some(c);
            }
        }
        best
    }

    /// Moves the action at position `k` among `id`'s actions to the first uncreated position
    /// (the uncreated actions before it shift back by one, keeping their order), so that the
    /// next child created is its child. Only uncreated edges move: existing children keep their
    /// positions.
    pub(crate) fn promote_edge(&mut self, id: NodeId, k: usize) {
        let n = &self.nodes[id.index()];
        let (s, created) = (n.edge_start as usize, n.num_children as usize);
        if k <= created || k >= n.num_actions as usize {
            return;
        }
        self.actions[s + created..=s + k].rotate_right(1);
        if !self.priors.is_empty() {
            self.priors[s + created..=s + k].rotate_right(1);
        }
    }

    /// Iterates over all node ids.
    pub fn ids(&self) -> impl Iterator<Item = NodeId> + '_ {
        (0..self.nodes.len() as u32).map(NodeId)
    }

    /// Greatest node depth.
    pub fn max_depth(&self) -> usize {
        self.nodes
            .iter()
            .map(|n| n.depth as usize)
            .max()
            .unwrap_or(0)
    }

    /// A new tree holding the subtree under `new_root`, compacted (ids renumbered breadth
    /// first) with depths, path rewards and statistics re-based on the new root. Also returns
    /// the old-to-new id map (`NodeId::NONE` for dropped nodes).
    pub(crate) fn subtree(&self, new_root: NodeId) -> (Self, Vec<NodeId>)
    where
        S: Clone,
        A: Clone,
    {
        let mut map = vec![NodeId::NONE; self.nodes.len()];
        let mut order = vec![new_root];
        map[new_root.index()] = NodeId(0);
        let mut i = 0;
        while i < order.len() {
            let old = order[i];
            for &c in self.children(old) {
                map[c.index()] = NodeId(order.len() as u32);
                order.push(c);
            }
            i += 1;
        }
        let base = &self.nodes[new_root.index()];
        let (g0, d0) = (base.path_reward, base.depth);
        let mut t = Tree {
            nodes: Vec::with_capacity(order.len()),
            actions: Vec::new(),
            child_ids: Vec::new(),
            priors: Vec::new(),
            keys: Vec::new(),
            slots: Vec::new(),
            shared: self.shared.clone(),
            table: self.table.clone(),
        };
        for &old in &order {
            let n = &self.nodes[old.index()];
            let (parent, edge) = if old == new_root {
                (NodeId::NONE, u32::MAX)
            } else {
                let p = map[n.parent.index()];
                let k = n.edge - self.nodes[n.parent.index()].edge_start;
                (p, t.nodes[p.index()].edge_start + k)
            };
            let s = n.edge_start as usize;
            let e = s + n.num_actions as usize;
            let edge_start = t.actions.len() as u32;
            t.actions.extend_from_slice(&self.actions[s..e]);
            t.child_ids.extend(
                self.child_ids[s..e]
                    .iter()
                    .map(|&c| if c == NodeId::NONE { c } else { map[c.index()] }),
            );
            if !self.priors.is_empty() {
                t.priors.extend_from_slice(&self.priors[s..e]);
            }
            if !self.keys.is_empty() {
                t.keys.push(self.keys[old.index()]);
                t.slots.push(self.slots[old.index()]);
            }
            let mut stats = n.stats;
            stats.shift(-g0);
            t.nodes.push(Node {
                state: n.state.clone(),
                stats,
                path_reward: n.path_reward - g0,
                parent,
                edge,
                edge_start,
                num_actions: n.num_actions,
                num_children: n.num_children,
                depth: n.depth - d0,
                flags: n.flags,
            });
        }
        (t, map)
    }
}

#[cfg(test)]
mod tests {
    use super::NodeStats;

    #[test]
    fn shift_by_hand() {
        // Returns 1, 2, 4: sum 7, sum_sq 1 + 4 + 16 = 21, best 4. Shifted by -1.5 they are
        // -0.5, 0.5, 2.5: sum 2.5, sum_sq 0.25 + 0.25 + 6.25 = 6.75 (= 21 + 2 * (-1.5) * 7 +
        // 3 * 2.25), best 2.5.
        let mut st = NodeStats::default();
        for r in [1.0, 2.0, 4.0] {
            st.push(r);
        }
        assert_eq!((st.visits, st.sum, st.sum_sq, st.best), (3, 7.0, 21.0, 4.0));
        st.shift(-1.5);
        assert_eq!((st.visits, st.sum, st.sum_sq, st.best), (3, 2.5, 6.75, 2.5));
        // An unvisited node stays empty (best -inf).
        let mut empty = NodeStats::default();
        empty.shift(3.0);
        assert_eq!(
            (empty.sum, empty.sum_sq, empty.best),
            (0.0, 0.0, f64::NEG_INFINITY)
        );
    }
}
