//! The search driver: the iteration loop (selection walk, expansion, evaluation, backup).
//!
//! Its parts live in submodules: the settings (`config`), what a run returns (`result`), the
//! selection step at one node (`select_step`), the final choice (`final_choice`) and
//! re-rooting (`reroot`).

use std::time::Instant;

use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, Gamma};

use crate::backup::{Backup, MeanBackup};
use crate::expand::ExpandTiming;
use crate::game::Player;
use crate::rollout::{Rollout, UniformRollout, uniform_index};
use crate::select::{Selection, Ucb1Tuned};
use crate::tree::{
    FLAG_DEAD, FLAG_EXHAUSTED, FLAG_EXPANDED, FLAG_GOAL, FLAG_NEG, FLAG_PROVEN, FLAG_REPEAT,
    FLAG_SECOND, FLAG_TERMINAL, NO_SLOT, Node, NodeId, NodeStats, Proof, Tree,
};
use crate::{Domain, SearchRng, StopMode};

mod config;
mod final_choice;
mod reroot;
mod result;
mod select_step;

pub use config::{Budget, FinalChoice, SearchConfig};
use result::BestSolution;
pub use result::{SearchResult, SearchStats, Solution, StopReason};

/// A Monte Carlo tree search over a [`Domain`] (single-agent planning), or over a two-player
/// [`Game`](crate::Game) wrapped in [`GameDomain`](crate::GameDomain) (see [`crate::game`]).
///
/// Type parameters: the selection policy `S` (default [`Ucb1Tuned`]), the rollout policy `R`
/// (default [`UniformRollout`]) and the backup policy `B` (default [`MeanBackup`]); swap them
/// with [`Search::with_selection`], [`Search::with_rollout`] and [`Search::with_backup`].
///
/// Randomness: a tree RNG (`ChaCha8Rng::seed_from_u64(seed)` on stream 1) is passed to
/// [`Domain::expand`], breaks exact selection ties and draws root noise
/// ([`Puct::with_noise`](crate::Puct::with_noise)); a rollout RNG
/// (`ChaCha8Rng::seed_from_u64(seed)`) drives rollouts. The same seed gives the same search.
pub struct Search<D: Domain, S = Ucb1Tuned, R = UniformRollout, B = MeanBackup> {
    domain: D,
    config: SearchConfig,
    tree: Tree<D::State, D::Action>,
    selection: S,
    rollout: R,
    backup: B,
    tree_rng: SearchRng,
    rollout_rng: SearchRng,
    min_ret: f64,
    max_ret: f64,
    worst_ret: f64,
    best: Option<BestSolution<D::Action>>,
    scratch_actions: Vec<D::Action>,
    scratch_priors: Vec<f64>,
    scratch_path: Vec<D::Action>,
    total_iterations: u64,
    goals_found: u64,
    dead_ends: u64,
    expansions: u64,
    max_depth: usize,
    /// Two-player mode (the domain names a player at the root, see [`crate::game`]).
    two_player: bool,
    /// Neither two-player mode nor transpositions: the plain backup loop.
    plain: bool,
}

impl<D: Domain> Search<D> {
    /// A search from `root` with the default policies: [`Ucb1Tuned`] with
    /// `c = config.exploration`, [`UniformRollout`] and [`MeanBackup`].
    /// The search owns `domain`; pass `&mut domain` to keep it (see [`Domain`]).
    ///
    /// # Panics
    ///
    /// If the domain is a two-player game ([`Domain::player`] names a player at `root`) and
    /// `config.stop` is [`StopMode::FirstGoal`]: goals do not apply to games.
    pub fn new(domain: D, root: D::State, config: SearchConfig, seed: u64) -> Self {
        let player = domain.player(&root);
        let two_player = player.is_some();
        assert!(
            !(two_player && config.stop == StopMode::FirstGoal),
            "StopMode::FirstGoal does not apply to a two-player game (use StopMode::Anytime)"
        );
        let goal = !two_player && domain.is_goal(&root);
        let terminal = goal || domain.is_terminal(&root);
        let rollout_rng = SearchRng::seed_from_u64(seed);
        let mut tree_rng = SearchRng::seed_from_u64(seed);
        tree_rng.set_stream(1);
        let exploration = config.exploration;
        let mut tree = Tree::new(root, goal, terminal);
        if player == Some(Player::Second) {
            tree.nodes[0].flags |= FLAG_SECOND | FLAG_NEG;
        }
        let keyed = config.transpositions;
        if keyed {
            let key = domain.key(&tree.nodes[0].state);
            tree.keys.push(key);
            let neg = tree.nodes[0].flags & FLAG_NEG != 0;
            let slot = key.map_or(NO_SLOT, |k| shared_slot(&mut tree, k, neg));
            tree.slots.push(slot);
        }
        Search {
            domain,
            config,
            tree,
            selection: Ucb1Tuned::new(exploration),
            rollout: UniformRollout,
            backup: MeanBackup,
            tree_rng,
            rollout_rng,
            min_ret: f64::INFINITY,
            max_ret: f64::NEG_INFINITY,
            worst_ret: f64::INFINITY,
            best: None,
            scratch_actions: Vec::new(),
            scratch_priors: Vec::new(),
            scratch_path: Vec::new(),
            total_iterations: 0,
            goals_found: 0,
            dead_ends: 0,
            expansions: 0,
            max_depth: 0,
            two_player,
            plain: !two_player && !keyed,
        }
    }
}

/// The shared statistics entry of `key` for statistics of the second player (`neg`) or the
/// first, created if needed.
fn shared_slot<S, A>(tree: &mut Tree<S, A>, key: u64, neg: bool) -> u32 {
    let next = tree.shared.len() as u32;
    let slot = *tree.table.entry((key, neg)).or_insert(next);
    if slot == next {
        tree.shared.push(NodeStats::default());
    }
    slot
}

impl<D: Domain, S, R, B> Search<D, S, R, B> {
    /// Replaces the selection policy. The tree and its statistics are kept; if the new policy
    /// [uses priors](Selection::uses_priors) and the tree has none yet, the priors of every
    /// node expanded so far are computed now (and kept in step from then on, whatever the
    /// policy).
    pub fn with_selection<S2: Selection>(self, selection: S2) -> Search<D, S2, R, B> {
        let mut s = self.map_policies(|_, rollout, backup| (selection, rollout, backup));
        if s.selection.uses_priors() {
            s.sync_priors();
        }
        if s.tree.nodes[0].flags & FLAG_EXPANDED != 0 {
            s.noise_root();
        }
        s
    }

    /// Makes the prior pool parallel to the action pool: computes [`Domain::priors`] for every
    /// expanded node if the pool is not complete (priors are stored from the first expansion
    /// under a prior-using policy on; nodes expanded before got none).
    fn sync_priors(&mut self) {
        let Search {
            domain,
            tree,
            scratch_priors,
            ..
        } = self;
        if tree.priors.len() == tree.actions.len() {
            return;
        }
        tree.priors.clear();
        tree.priors.resize(tree.actions.len(), 0.0);
        for n in &tree.nodes {
            if n.flags & FLAG_EXPANDED == 0 || n.num_actions == 0 {
                continue;
            }
            let (s, k) = (n.edge_start as usize, n.num_actions as usize);
            scratch_priors.clear();
            domain.priors(&n.state, &tree.actions[s..s + k], scratch_priors);
            scratch_priors.resize(k, 1.0 / k as f64);
            tree.priors[s..s + k].copy_from_slice(scratch_priors);
        }
    }

    /// Replaces the rollout policy.
    pub fn with_rollout<R2: Rollout<D>>(self, rollout: R2) -> Search<D, S, R2, B> {
        self.map_policies(|selection, _, backup| (selection, rollout, backup))
    }

    /// Replaces the backup policy.
    pub fn with_backup<B2: Backup>(self, backup: B2) -> Search<D, S, R, B2> {
        self.map_policies(|selection, rollout, _| (selection, rollout, backup))
    }

    /// The same search state with its policies replaced by `f(selection, rollout, backup)`
    /// (the one place that moves every field).
    fn map_policies<S2, R2, B2>(
        self,
        f: impl FnOnce(S, R, B) -> (S2, R2, B2),
    ) -> Search<D, S2, R2, B2> {
        let (selection, rollout, backup) = f(self.selection, self.rollout, self.backup);
        Search {
            domain: self.domain,
            config: self.config,
            tree: self.tree,
            selection,
            rollout,
            backup,
            tree_rng: self.tree_rng,
            rollout_rng: self.rollout_rng,
            min_ret: self.min_ret,
            max_ret: self.max_ret,
            worst_ret: self.worst_ret,
            best: self.best,
            scratch_actions: self.scratch_actions,
            scratch_priors: self.scratch_priors,
            scratch_path: self.scratch_path,
            total_iterations: self.total_iterations,
            goals_found: self.goals_found,
            dead_ends: self.dead_ends,
            expansions: self.expansions,
            max_depth: self.max_depth,
            two_player: self.two_player,
            plain: self.plain,
        }
    }

    /// The tree, read-only.
    pub fn tree(&self) -> &Tree<D::State, D::Action> {
        &self.tree
    }

    /// The configuration.
    pub fn config(&self) -> &SearchConfig {
        &self.config
    }

    /// Changes the configuration for the following runs (e.g. a new budget after
    /// [`Search::advance`]).
    pub fn set_config(&mut self, config: SearchConfig) {
        self.config = config;
    }

    /// The domain.
    pub fn domain(&self) -> &D {
        &self.domain
    }

    /// The domain, mutably (e.g. to change a parameter between runs).
    pub fn domain_mut(&mut self) -> &mut D {
        &mut self.domain
    }

    /// Ends the search and returns its domain.
    pub fn into_domain(self) -> D {
        self.domain
    }

    /// The root state.
    pub fn root_state(&self) -> &D::State {
        &self.tree.nodes[0].state
    }

    /// The range `[min, max]` of returns backed up so far (`None` before the first).
    pub fn return_range(&self) -> Option<(f64, f64)> {
        (self.min_ret <= self.max_ret).then_some((self.min_ret, self.max_ret))
    }

    /// Iterations run over the search's lifetime.
    pub fn total_iterations(&self) -> u64 {
        self.total_iterations
    }

    /// Whether the search is in two-player mode (the domain is a game, see [`crate::game`]).
    pub fn is_two_player(&self) -> bool {
        self.two_player
    }

    /// What the solver proved about the root, for the player to move there (two-player search
    /// with [`SearchConfig::solver`]; `None` while unproven and in single-agent search).
    pub fn root_proof(&self) -> Option<Proof> {
        self.tree.nodes[0].proof()
    }

    /// The best solution known so far.
    pub fn best_solution(&self) -> Option<Solution<D::Action>> {
        self.best.as_ref().map(|b| {
            let mut actions = self.tree.path_to(b.leaf);
            actions.extend(b.tail.iter().cloned());
            Solution {
                actions,
                reward: b.reward,
                in_tree: b.in_tree,
                iteration: b.iteration,
            }
        })
    }
}

impl<D: Domain, S: Selection, R, B> Search<D, S, R, B> {
    /// Mixes the selection policy's Dirichlet noise (if any) into the priors of the (expanded)
    /// root: called when the root is expanded, after [`Search::advance_to`] and when a policy
    /// is set.
    fn noise_root(&mut self) {
        let Some(noise) = self.selection.root_noise() else {
            return;
        };
        let root = &self.tree.nodes[0];
        let (start, k) = (root.edge_start as usize, root.num_actions as usize);
        let eps = noise.fraction;
        if k == 0
            || self.tree.priors.len() < start + k
            || !(eps > 0.0 && eps <= 1.0)
            || !(noise.alpha > 0.0 && noise.alpha.is_finite())
        {
            return;
        }
        let Ok(gamma) = Gamma::new(noise.alpha, 1.0) else {
            return;
        };
        let mut eta: Vec<f64> = (0..k).map(|_| gamma.sample(&mut self.tree_rng)).collect();
        let sum: f64 = eta.iter().sum();
        if sum > 0.0 && sum.is_finite() {
            eta.iter_mut().for_each(|x| *x /= sum);
        } else {
            // Every draw underflowed (tiny alpha): the noise is a point mass on a uniform pick.
            eta.iter_mut().for_each(|x| *x = 0.0);
            eta[uniform_index(&mut self.tree_rng, k)] = 1.0;
        }
        for (p, e) in self.tree.priors[start..start + k].iter_mut().zip(eta) {
            *p = (1.0 - eps) * *p + eps * e;
        }
    }
}

impl<D, S, R, B> Search<D, S, R, B>
where
    D: Domain,
    S: Selection,
    R: Rollout<D>,
    B: Backup,
{
    /// Runs iterations until the budget, the stop mode or an exhausted tree ends the run.
    /// May be called again to continue the same tree with a fresh budget.
    pub fn run(&mut self) -> SearchResult<D::Action> {
        let start = Instant::now();
        let budget = self.config.budget.clone();
        let mut iters = 0u64;
        let reason = loop {
            let root = &self.tree.nodes[0];
            if root.flags & FLAG_GOAL != 0 {
                if self.best.as_ref().is_none_or(|b| !b.in_tree) {
                    self.best = Some(BestSolution {
                        leaf: NodeId(0),
                        tail: Vec::new(),
                        reward: self.domain.terminal_reward(&root.state),
                        in_tree: true,
                        iteration: self.total_iterations,
                    });
                }
                break StopReason::RootTerminal;
            }
            if root.flags & FLAG_TERMINAL != 0 {
                break StopReason::RootTerminal;
            }
            if root.flags & (FLAG_DEAD | FLAG_EXHAUSTED | FLAG_PROVEN) != 0 {
                break if root.flags & FLAG_PROVEN != 0 {
                    StopReason::Proven
                } else {
                    StopReason::Exhausted
                };
            }
            if self.config.stop == StopMode::FirstGoal
                && self.best.as_ref().is_some_and(|b| b.in_tree)
            {
                break StopReason::Goal;
            }
            if budget.iterations.is_some_and(|m| iters >= m) {
                break StopReason::Iterations;
            }
            if budget.nodes.is_some_and(|m| self.tree.len() >= m) {
                break StopReason::Nodes;
            }
            if budget.time.is_some_and(|t| start.elapsed() >= t) {
                break StopReason::Time;
            }
            if budget.cancelled() {
                break StopReason::Cancelled;
            }
            let goal = self.iterate();
            iters += 1;
            if goal && self.config.stop == StopMode::FirstGoal {
                break StopReason::Goal;
            }
        };
        let elapsed = start.elapsed();
        let root = self.tree.root();
        SearchResult {
            solution: self.best_solution(),
            stats: SearchStats {
                iterations: iters,
                nodes: self.tree.len(),
                max_depth: self.max_depth,
                elapsed,
                goals_found: self.goals_found,
                dead_ends: self.dead_ends,
                expansions: self.expansions,
                stop_reason: reason,
            },
            best_action: self.final_action(self.config.final_choice),
            root_value: {
                let st = &self.tree.node(root).stats;
                if st.visits == 0 {
                    0.0
                } else {
                    self.backup.value(st)
                }
            },
        }
    }

    /// Runs exactly one iteration (selection, expansion, rollout, backup) unless the root is
    /// terminal or exhausted. Returns whether it created a goal node.
    pub fn step(&mut self) -> bool {
        let root = &self.tree.nodes[0];
        if root.flags & (FLAG_TERMINAL | FLAG_DEAD | FLAG_EXHAUSTED | FLAG_PROVEN) != 0 {
            return false;
        }
        self.iterate()
    }

    /// One iteration; returns whether a goal node was created.
    fn iterate(&mut self) -> bool {
        self.total_iterations += 1;
        let first_visit = self.config.expand == ExpandTiming::FirstVisit;
        let mut cur = NodeId(0);
        let leaf = loop {
            let n = &self.tree.nodes[cur.index()];
            if n.flags & (FLAG_GOAL | FLAG_TERMINAL | FLAG_DEAD | FLAG_REPEAT | FLAG_PROVEN) != 0 {
                break cur;
            }
            if n.flags & FLAG_EXPANDED == 0 {
                if first_visit || n.stats.visits >= 1 {
                    if !self.expand(cur) {
                        break cur;
                    }
                } else {
                    break cur;
                }
            }
            let n = &self.tree.nodes[cur.index()];
            let limit = match self.config.widening {
                Some(w) => w.limit(n.stats.visits, n.num_actions as usize),
                None => n.num_actions as usize,
            };
            if self.selection.scores_unvisited() {
                // First-play urgency: unvisited children compete by score.
                match self.select_scored(cur, limit) {
                    Some(Ok(c)) => {
                        cur = c;
                        continue;
                    }
                    Some(Err(k)) => {
                        self.tree.promote_edge(cur, k);
                        break self.create_child(cur, first_visit);
                    }
                    None => {}
                }
            } else {
                if (n.num_children as usize) < limit {
                    break self.create_child(cur, first_visit);
                }
                if let Some(c) = self.select_child(cur) {
                    cur = c;
                    continue;
                }
                let n = &self.tree.nodes[cur.index()];
                if n.num_children < n.num_actions {
                    break self.create_child(cur, first_visit);
                }
            }
            // Every child is a dead end or exhausted (normally marked already).
            if self.all_children_flagged(cur, FLAG_DEAD) {
                self.mark_dead(cur);
            } else {
                self.mark_exhausted(cur);
            }
            break cur;
        };
        let (ret, new_goal) = self.evaluate(leaf);
        self.backpropagate(leaf, ret);
        new_goal
    }

    /// Calls `Domain::expand` on `id`; returns false if it is a dead end.
    fn expand(&mut self, id: NodeId) -> bool {
        self.expansions += 1;
        let keep_priors = self.selection.uses_priors() || !self.tree.priors.is_empty();
        if keep_priors && self.tree.priors.len() != self.tree.actions.len() {
            self.sync_priors();
        }
        let Search {
            domain,
            tree,
            tree_rng,
            scratch_actions,
            scratch_priors,
            ..
        } = self;
        let n = &tree.nodes[id.index()];
        scratch_actions.clear();
        domain.expand(&n.state, n.depth as usize, tree_rng, scratch_actions);
        let k = scratch_actions.len();
        // Priors are kept parallel to the actions from the first prior-using expansion on.
        if keep_priors {
            scratch_priors.clear();
            domain.priors(&n.state, scratch_actions, scratch_priors);
            scratch_priors.resize(k, 1.0 / k.max(1) as f64);
            tree.priors.extend_from_slice(scratch_priors);
        }
        let start = tree.actions.len() as u32;
        tree.actions.append(scratch_actions);
        tree.child_ids.extend(std::iter::repeat_n(NodeId::NONE, k));
        let n = &mut tree.nodes[id.index()];
        n.edge_start = start;
        n.num_actions = k as u32;
        n.flags |= FLAG_EXPANDED;
        if k == 0 {
            self.mark_dead(id);
            return false;
        }
        if id.0 == 0 {
            self.noise_root();
        }
        true
    }

    /// Creates the next child of `parent` (expanding it at once in first-visit mode).
    fn create_child(&mut self, parent: NodeId, expand_now: bool) -> NodeId {
        let id = NodeId(self.tree.nodes.len() as u32);
        let p = &self.tree.nodes[parent.index()];
        let edge = p.edge_start + p.num_children;
        let action = &self.tree.actions[edge as usize];
        let r = self.domain.reward(&p.state, action);
        let state = self.domain.apply(&p.state, action);
        let goal = !self.two_player && self.domain.is_goal(&state);
        let terminal = goal || self.domain.is_terminal(&state);
        let depth = p.depth + 1;
        let path_reward = p.path_reward + r;
        let mut flags = 0;
        if goal {
            flags |= FLAG_GOAL;
        }
        if terminal {
            flags |= FLAG_TERMINAL;
        }
        if self.two_player {
            if p.flags & FLAG_SECOND != 0 {
                flags |= FLAG_NEG;
            }
            if self.domain.player(&state) == Some(Player::Second) {
                flags |= FLAG_SECOND;
            }
        }
        let key = if self.plain || self.tree.keys.is_empty() {
            None
        } else {
            Some(self.domain.key(&state))
        };
        self.tree.nodes.push(Node {
            state,
            stats: NodeStats::default(),
            path_reward,
            parent,
            edge,
            edge_start: 0,
            num_actions: 0,
            num_children: 0,
            depth,
            flags,
        });
        self.tree.child_ids[edge as usize] = id;
        self.tree.nodes[parent.index()].num_children += 1;
        self.max_depth = self.max_depth.max(depth as usize);
        if let Some(key) = key {
            self.attach_key(id, key);
        }
        if expand_now && !terminal && self.tree.nodes[id.index()].flags & FLAG_REPEAT == 0 {
            self.expand(id);
        }
        id
    }

    /// Records the transposition key of the new node `id`: a repetition of an ancestor's key
    /// marks it [`FLAG_REPEAT`] (with no shared entry), any other key gives it its entry.
    fn attach_key(&mut self, id: NodeId, key: Option<u64>) {
        let tree = &mut self.tree;
        tree.keys.push(key);
        let Some(k) = key else {
            tree.slots.push(NO_SLOT);
            return;
        };
        let mut cur = tree.nodes[id.index()].parent;
        while cur != NodeId::NONE {
            if tree.keys[cur.index()] == Some(k) {
                tree.nodes[id.index()].flags |= FLAG_REPEAT;
                tree.slots.push(NO_SLOT);
                return;
            }
            cur = tree.nodes[cur.index()].parent;
        }
        let neg = tree.nodes[id.index()].flags & FLAG_NEG != 0;
        let slot = shared_slot(tree, k, neg);
        tree.slots.push(slot);
    }

    /// MCTS-Solver: records `proof` (for the player to move at `id`) and proves the ancestors
    /// it settles: a parent is a win when a child is a loss for its own mover (seen from the
    /// parent's mover: a win), a loss when every child is a win for its mover, a draw when
    /// every child is settled and the best is a draw. Loss and draw proofs need every child
    /// created and no progressive widening; a dead end or a repetition has no proof, so it
    /// blocks them.
    fn prove(&mut self, id: NodeId, proof: Proof) {
        let tree = &mut self.tree;
        let (mut cur, mut proof) = (id, proof);
        loop {
            tree.nodes[cur.index()].flags |= proof.flag();
            let p = tree.nodes[cur.index()].parent;
            if p == NodeId::NONE || tree.nodes[p.index()].flags & FLAG_PROVEN != 0 {
                return;
            }
            let pn = &tree.nodes[p.index()];
            let p_second = pn.flags & FLAG_SECOND;
            // A child's proof seen by the parent's mover.
            let view = |c: &Node<D::State>| {
                Proof::from_flags(c.flags).map(|r| {
                    if c.flags & FLAG_SECOND == p_second {
                        r
                    } else {
                        r.flip()
                    }
                })
            };
            let next = if view(&tree.nodes[cur.index()]) == Some(Proof::Win) {
                Proof::Win
            } else {
                let complete = pn.flags & FLAG_EXPANDED != 0
                    && pn.num_children == pn.num_actions
                    && self.config.widening.is_none();
                if !complete {
                    return;
                }
                let mut draw = false;
                let mut win = false;
                for &c in tree.children(p) {
                    match view(&tree.nodes[c.index()]) {
                        None => return,
                        Some(Proof::Win) => win = true,
                        Some(Proof::Draw) => draw = true,
                        Some(Proof::Loss) => {}
                    }
                }
                if win {
                    Proof::Win
                } else if draw {
                    Proof::Draw
                } else {
                    Proof::Loss
                }
            };
            proof = next;
            cur = p;
        }
    }

    /// The return of an iteration ending at a terminal or dead-end `leaf` of a two-player
    /// search; with the solver, proves a terminal leaf.
    fn evaluate_game_end(&mut self, leaf: NodeId) -> (f64, bool) {
        let n = &self.tree.nodes[leaf.index()];
        let ret = n.path_reward + self.domain.terminal_reward(&n.state);
        if n.flags & FLAG_DEAD != 0 {
            self.dead_ends += 1;
            return (ret, false);
        }
        if self.config.solver && n.flags & FLAG_PROVEN == 0 {
            // `ret` is for the first player; the proof is for the player to move at the leaf.
            let own = if n.flags & FLAG_SECOND != 0 {
                -ret
            } else {
                ret
            };
            self.prove(leaf, Proof::of_outcome(own));
        }
        (ret, false)
    }

    fn all_children_flagged(&self, p: NodeId, flag: u16) -> bool {
        self.tree
            .children(p)
            .iter()
            .all(|&c| self.tree.nodes[c.index()].flags & flag != 0)
    }

    /// Sets `flag` on `id` and on every ancestor whose children all exist and all carry it;
    /// returns the topmost node flagged.
    fn flag_upwards(&mut self, id: NodeId, flag: u16) -> NodeId {
        let mut cur = id;
        loop {
            self.tree.nodes[cur.index()].flags |= flag;
            let p = self.tree.nodes[cur.index()].parent;
            if p == NodeId::NONE {
                return cur;
            }
            let pn = &self.tree.nodes[p.index()];
            if pn.flags & flag != 0
                || pn.num_children < pn.num_actions
                || !self.all_children_flagged(p, flag)
            {
                return cur;
            }
            cur = p;
        }
    }

    /// Marks `id` exhausted and propagates to ancestors whose children are all exhausted.
    fn mark_exhausted(&mut self, id: NodeId) {
        self.flag_upwards(id, FLAG_EXHAUSTED);
    }

    /// Marks `id` a dead end and propagates to ancestors whose children are all dead.
    fn mark_dead(&mut self, id: NodeId) {
        let top = self.flag_upwards(id, FLAG_DEAD);
        if self.config.prune_exhausted {
            self.mark_exhausted(top);
        }
    }

    /// The return of an iteration ending at `leaf`, and whether a goal node was new.
    fn evaluate(&mut self, leaf: NodeId) -> (f64, bool) {
        let n = &self.tree.nodes[leaf.index()];
        if n.flags & (FLAG_GOAL | FLAG_TERMINAL | FLAG_DEAD | FLAG_REPEAT | FLAG_PROVEN) != 0 {
            if n.flags & (FLAG_PROVEN | FLAG_REPEAT) != 0 {
                if let Some(r) = self.evaluate_proven_or_repetition(leaf) {
                    return r;
                }
                // A repetition: rolled out below.
            } else {
                return self.evaluate_end(leaf);
            }
        }
        self.rollout_from(leaf)
    }

    /// [`Search::evaluate`] at a goal, terminal or dead-end leaf.
    #[inline]
    fn evaluate_end(&mut self, leaf: NodeId) -> (f64, bool) {
        let n = &self.tree.nodes[leaf.index()];
        {
            if self.two_player {
                return self.evaluate_game_end(leaf);
            }
            let ret = n.path_reward + self.domain.terminal_reward(&n.state);
            if self.config.prune_exhausted && n.flags & FLAG_EXHAUSTED == 0 {
                self.mark_exhausted(leaf);
            }
            let n = &self.tree.nodes[leaf.index()];
            if n.flags & FLAG_GOAL != 0 {
                let new = n.stats.visits == 0;
                if new {
                    self.goals_found += 1;
                }
                let first_goal = self.config.stop == StopMode::FirstGoal;
                if self
                    .best
                    .as_ref()
                    .is_none_or(|b| ret > b.reward || (first_goal && !b.in_tree))
                {
                    self.best = Some(BestSolution {
                        leaf,
                        tail: Vec::new(),
                        reward: ret,
                        in_tree: true,
                        iteration: self.total_iterations,
                    });
                }
                self.note_return(ret);
                return (ret, new);
            }
            if n.flags & FLAG_DEAD != 0 {
                self.dead_ends += 1;
                return (self.dead_end_score(ret), false);
            }
            self.note_return(ret);
            (ret, false)
        }
    }

    /// The evaluation of a proven leaf (its exact result, or a proven terminal's outcome), or
    /// `None` for a repetition, which is marked exhausted (with pruning or in two-player
    /// search) and then rolled out once: its subtree is its ancestor's, searched there.
    #[inline(never)]
    fn evaluate_proven_or_repetition(&mut self, leaf: NodeId) -> Option<(f64, bool)> {
        let n = &self.tree.nodes[leaf.index()];
        if n.flags & FLAG_PROVEN != 0 {
            if n.flags & FLAG_TERMINAL != 0 {
                return Some(self.evaluate_game_end(leaf));
            }
            // A proven node is not searched again: its exact result, for the first player.
            let v = match n.proof() {
                Some(Proof::Win) => 1.0,
                Some(Proof::Loss) => -1.0,
                _ => 0.0,
            };
            return Some((if n.flags & FLAG_SECOND != 0 { -v } else { v }, false));
        }
        if self.config.prune_exhausted || self.two_player {
            self.mark_exhausted(leaf);
        }
        None
    }

    fn rollout_from(&mut self, leaf: NodeId) -> (f64, bool) {
        let Search {
            domain,
            tree,
            rollout,
            rollout_rng,
            scratch_actions,
            scratch_path,
            config,
            ..
        } = self;
        let n = &tree.nodes[leaf.index()];
        let record = config.record_rollout_goals;
        let max_steps = config.max_rollout_depth;
        let depth0 = n.depth as usize;
        let mut ret = n.path_reward;
        scratch_path.clear();
        let mut state = n.state.clone();
        let mut steps = 0usize;
        let mut goal = false;
        let mut dead = false;
        loop {
            if steps > 0 {
                if domain.is_goal(&state) {
                    goal = true;
                    break;
                }
                if domain.is_terminal(&state) {
                    break;
                }
            }
            if steps >= max_steps {
                break;
            }
            scratch_actions.clear();
            let Some(a) =
                rollout.next_action(domain, &state, depth0 + steps, rollout_rng, scratch_actions)
            else {
                dead = true;
                break;
            };
            ret += domain.reward(&state, &a);
            state = domain.apply(&state, &a);
            if record {
                scratch_path.push(a);
            }
            steps += 1;
        }
        ret += domain.terminal_reward(&state);
        if dead {
            self.dead_ends += 1;
            return (self.dead_end_score(ret), false);
        }
        if goal {
            self.goals_found += 1;
            if record
                && self.best.as_ref().is_none_or(|b| {
                    ret > b.reward && !(self.config.stop == StopMode::FirstGoal && b.in_tree)
                })
            {
                self.best = Some(BestSolution {
                    leaf,
                    tail: scratch_path.clone(),
                    reward: ret,
                    in_tree: false,
                    iteration: self.total_iterations,
                });
            }
        }
        self.note_return(ret);
        (ret, false)
    }

    #[inline]
    fn note_return(&mut self, ret: f64) {
        if ret < self.worst_ret {
            self.worst_ret = ret;
        }
    }

    fn dead_end_score(&self, own: f64) -> f64 {
        match self.domain.dead_end_penalty() {
            Some(p) => self.worst_ret.min(own) - p,
            None => own,
        }
    }

    fn backpropagate(&mut self, leaf: NodeId, ret: f64) {
        if !self.plain {
            self.backpropagate_general(leaf, ret);
            return;
        }
        if ret < self.min_ret {
            self.min_ret = ret;
        }
        if ret > self.max_ret {
            self.max_ret = ret;
        }
        let mut cur = leaf;
        loop {
            let n = &mut self.tree.nodes[cur.index()];
            self.backup.update(&mut n.stats, ret);
            if n.parent == NodeId::NONE {
                break;
            }
            cur = n.parent;
        }
    }

    /// The backup of a two-player search or one with transpositions: each node records the
    /// return for the player its statistics are for, a shared entry the return below its node;
    /// with a best-value backup in two-player search, each node's best becomes its negamax
    /// value.
    fn backpropagate_general(&mut self, leaf: NodeId, ret: f64) {
        let rets: &[f64] = if self.two_player {
            &[ret, -ret]
        } else {
            &[ret]
        };
        for &r in rets {
            self.min_ret = self.min_ret.min(r);
            self.max_ret = self.max_ret.max(r);
        }
        let keyed = !self.tree.slots.is_empty();
        let mut cur = leaf;
        loop {
            let n = &mut self.tree.nodes[cur.index()];
            let (own, path) = if n.flags & FLAG_NEG != 0 {
                (-ret, -n.path_reward)
            } else {
                (ret, n.path_reward)
            };
            self.backup.update(&mut n.stats, own);
            let parent = n.parent;
            if keyed {
                let slot = self.tree.slots[cur.index()];
                if slot != NO_SLOT {
                    self.backup
                        .update(&mut self.tree.shared[slot as usize], own - path);
                }
            }
            if parent == NodeId::NONE {
                break;
            }
            cur = parent;
        }
        if self.two_player && self.backup.uses_best() {
            self.negamax_path(leaf, keyed);
        }
    }

    /// Sets the best value of every node from `leaf` to the root to its negamax value: the
    /// best of its visited children's best for the player to move at it (seen by the player
    /// its statistics are for), or its mean if no child is visited.
    fn negamax_path(&mut self, leaf: NodeId, keyed: bool) {
        let tree = &mut self.tree;
        let mut cur = leaf;
        while cur != NodeId::NONE {
            let n = &tree.nodes[cur.index()];
            let mut best = f64::NEG_INFINITY;
            for &c in tree.children(cur) {
                let cs = &tree.nodes[c.index()].stats;
                if cs.visits > 0 && cs.best > best {
                    best = cs.best;
                }
            }
            let same = (n.flags & FLAG_NEG != 0) == (n.flags & FLAG_SECOND != 0);
            let v = if best == f64::NEG_INFINITY {
                n.stats.mean()
            } else if same {
                best
            } else {
                -best
            };
            let parent = n.parent;
            tree.nodes[cur.index()].stats.best = v;
            if keyed {
                let slot = tree.slots[cur.index()];
                if slot != NO_SLOT {
                    tree.shared[slot as usize].best = v;
                }
            }
            cur = parent;
        }
    }
}
