//! The search driver: configuration, budgets, the iteration loop and results.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, Gamma};
use serde::{Deserialize, Serialize};

use crate::backup::{Backup, MeanBackup};
use crate::expand::{ExpandTiming, ProgressiveWidening};
use crate::rollout::{Rollout, UniformRollout, uniform_index};
use crate::select::{ChildStats, SelectContext, Selection, Ucb1Tuned, UnvisitedChild};
use crate::tree::{
    FLAG_DEAD, FLAG_EXHAUSTED, FLAG_EXPANDED, FLAG_GOAL, FLAG_TERMINAL, Node, NodeId, NodeStats,
    Tree,
};
use crate::{Domain, SearchRng, StopMode};

/// Limits of one [`Search::run`]. The run stops when any set limit is reached; unset limits
/// (`None`) do not apply. With no limit at all a run ends only at a goal
/// ([`StopMode::FirstGoal`]) or when the tree is exhausted.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Budget {
    /// Maximum number of iterations (playouts).
    pub iterations: Option<u64>,
    /// Maximum wall-clock time.
    pub time: Option<Duration>,
    /// Maximum number of tree nodes.
    pub nodes: Option<usize>,
    /// A stop request from outside (another thread, a signal handler): the run reads it before
    /// every iteration and stops with [`StopReason::Cancelled`] once it is `true`, so it returns
    /// within one iteration of the request. Not serialised (a flag belongs to one process).
    #[serde(skip)]
    pub cancel: Option<Arc<AtomicBool>>,
}

impl PartialEq for Budget {
    /// Equal limits, and the same cancel flag (the same `Arc`) or none on both sides.
    fn eq(&self, other: &Self) -> bool {
        self.iterations == other.iterations
            && self.time == other.time
            && self.nodes == other.nodes
            && match (&self.cancel, &other.cancel) {
                (None, None) => true,
                (Some(a), Some(b)) => Arc::ptr_eq(a, b),
                _ => false,
            }
    }
}

impl Eq for Budget {}

impl Default for Budget {
    /// 10,000 iterations, no time or node limit.
    fn default() -> Self {
        Budget {
            iterations: Some(10_000),
            time: None,
            nodes: None,
            cancel: None,
        }
    }
}

impl Budget {
    /// A budget of `n` iterations only.
    pub fn iterations(n: u64) -> Self {
        Budget {
            iterations: Some(n),
            time: None,
            nodes: None,
            cancel: None,
        }
    }

    /// Whether a stop was requested through [`Budget::cancel`].
    pub fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }
}

/// How a run's [`SearchResult::best_action`] is chosen among the root's children (the "final
/// move" of a game engine).
///
/// A root child is *proven* when its value is exact: it has been visited, is not a dead end,
/// and is terminal or exhausted (with [`SearchConfig::prune_exhausted`], every branch below it
/// has been enumerated). Its proven return is the best return backed up through it. This
/// reading assumes a deterministic domain with a complete [`Domain::expand`] (see [`Domain`],
/// *Assumptions of the search*).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum FinalChoice {
    /// The first action of the returned solution when there is one, so that `best_action`
    /// always agrees with [`SearchResult::solution`]; without a solution, as
    /// [`FinalChoice::ProvenBest`]. The default.
    #[default]
    Solution,
    /// The most visited child (ties: the earliest), the classic robust child. With pruning a
    /// solved child stops being visited, so this can name a worse child than the solution's.
    MostVisits,
    /// The visited child with the best value under the backup policy (mean return for
    /// [`MeanBackup`], best return for [`MaxBackup`](crate::MaxBackup); ties: the earliest);
    /// the most visited child if none is visited.
    BestValue,
    /// Proven best first: the proven child with the best return (ties: the earliest) if no
    /// return backed up through any other child is better; otherwise the most visited child.
    ProvenBest,
}

/// Search settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchConfig {
    /// When a run stops.
    pub budget: Budget,
    /// Stop at the first goal node or keep the best solution until the budget ends.
    pub stop: StopMode,
    /// Maximum number of moves of one rollout.
    pub max_rollout_depth: usize,
    /// Exploration constant `c` of the default selection policy ([`Ucb1Tuned`]).
    pub exploration: f64,
    /// When nodes are expanded.
    pub expand: ExpandTiming,
    /// Optional progressive widening of the number of children.
    pub widening: Option<ProgressiveWidening>,
    /// Whether rollouts that reach the goal are recorded as solutions (the action path is
    /// kept during each rollout). In [`StopMode::FirstGoal`] a rollout solution is only
    /// returned if no goal node was created before the budget ended.
    pub record_rollout_goals: bool,
    /// Whether exhausted subtrees (terminal nodes already evaluated once, dead ends, and
    /// nodes whose children are all exhausted) are no longer selected. Terminal returns are
    /// deterministic, so revisiting them only reinforces statistics; pruning makes small
    /// problems enumerable (the run stops with [`StopReason::Exhausted`] once the whole tree
    /// is known, the best solution then being optimal). Default true; plain-UCT benchmarks
    /// turn it off.
    ///
    /// Pruning assumes a deterministic domain whose [`Domain::expand`] is complete (see
    /// [`Domain`], *Assumptions of the search*): with sampled children, "exhausted" means
    /// "every sampled child was tried", and the best solution of an exhausted tree is the best
    /// among those, not necessarily optimal.
    pub prune_exhausted: bool,
    /// How [`SearchResult::best_action`] is chosen (default [`FinalChoice::Solution`]: the
    /// first action of the returned solution).
    #[serde(default)]
    pub final_choice: FinalChoice,
}

impl Default for SearchConfig {
    /// Budget of 10,000 iterations, [`StopMode::Anytime`], rollouts of at most 50 moves,
    /// `c = 1`, [`ExpandTiming::WhenVisited`], no widening, rollout goals recorded, exhausted
    /// subtrees pruned, [`FinalChoice::Solution`].
    fn default() -> Self {
        SearchConfig {
            budget: Budget::default(),
            stop: StopMode::Anytime,
            max_rollout_depth: 50,
            exploration: 1.0,
            expand: ExpandTiming::WhenVisited,
            widening: None,
            record_rollout_goals: true,
            prune_exhausted: true,
            final_choice: FinalChoice::Solution,
        }
    }
}

/// A path from the search root that reaches the goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution<A> {
    /// The actions, from the root.
    pub actions: Vec<A>,
    /// The path's return: the sum of its transition rewards plus the terminal reward of its
    /// final state.
    pub reward: f64,
    /// Whether the goal state is a tree node (otherwise it was reached by a rollout).
    pub in_tree: bool,
    /// The iteration (counted over the search's lifetime, from 1) that found it.
    pub iteration: u64,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// A goal node was created ([`StopMode::FirstGoal`]), or one was already known.
    Goal,
    /// The iteration budget was used.
    Iterations,
    /// The time budget was used.
    Time,
    /// The node budget was used.
    Nodes,
    /// A stop was requested through [`Budget::cancel`].
    Cancelled,
    /// Every branch of the tree is a dead end, or (with
    /// [`SearchConfig::prune_exhausted`]) the whole tree has been enumerated.
    Exhausted,
    /// The root is terminal: there is nothing to search.
    RootTerminal,
}

/// Statistics of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SearchStats {
    /// Iterations (playouts) of this run.
    pub iterations: u64,
    /// Nodes in the tree at the end.
    pub nodes: usize,
    /// Greatest node depth below the root.
    pub max_depth: usize,
    /// Wall-clock time of the run.
    pub elapsed: Duration,
    /// Goal states reached (tree nodes created at a goal plus rollouts ending at one) over
    /// the search's lifetime.
    pub goals_found: u64,
    /// Dead-end evaluations (dead-end nodes reached plus rollouts ending at a dead end) over
    /// the search's lifetime.
    pub dead_ends: u64,
    /// Calls of [`Domain::expand`] over the search's lifetime.
    pub expansions: u64,
    /// Why the run stopped.
    pub stop_reason: StopReason,
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchResult<A> {
    /// The best goal path known (see [`StopMode`]), if any.
    pub solution: Option<Solution<A>>,
    /// Run statistics.
    pub stats: SearchStats,
    /// The action to commit at the root, chosen by [`SearchConfig::final_choice`] (by default
    /// the first action of `solution` when there is one, see [`FinalChoice`]), if any.
    pub best_action: Option<A>,
    /// Value of the root under the backup policy (0 if unvisited).
    pub root_value: f64,
}

#[derive(Debug, Clone)]
struct BestSolution<A> {
    leaf: NodeId,
    tail: Vec<A>,
    reward: f64,
    in_tree: bool,
    iteration: u64,
}

/// A Monte Carlo tree search over a [`Domain`].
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
}

impl<D: Domain> Search<D> {
    /// A search from `root` with the default policies: [`Ucb1Tuned`] with
    /// `c = config.exploration`, [`UniformRollout`] and [`MeanBackup`].
    /// The search owns `domain`; pass `&mut domain` to keep it (see [`Domain`]).
    pub fn new(domain: D, root: D::State, config: SearchConfig, seed: u64) -> Self {
        let goal = domain.is_goal(&root);
        let terminal = goal || domain.is_terminal(&root);
        let rollout_rng = SearchRng::seed_from_u64(seed);
        let mut tree_rng = SearchRng::seed_from_u64(seed);
        tree_rng.set_stream(1);
        let exploration = config.exploration;
        Search {
            domain,
            config,
            tree: Tree::new(root, goal, terminal),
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
        }
    }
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
            if root.flags & (FLAG_DEAD | FLAG_EXHAUSTED) != 0 {
                break StopReason::Exhausted;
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
    pub fn final_child(&self, rule: FinalChoice) -> Option<NodeId> {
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

    /// Runs exactly one iteration (selection, expansion, rollout, backup) unless the root is
    /// terminal or exhausted. Returns whether it created a goal node.
    pub fn step(&mut self) -> bool {
        let root = &self.tree.nodes[0];
        if root.flags & (FLAG_TERMINAL | FLAG_DEAD | FLAG_EXHAUSTED) != 0 {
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
            if n.flags & (FLAG_GOAL | FLAG_TERMINAL | FLAG_DEAD) != 0 {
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
        let goal = self.domain.is_goal(&state);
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
        if expand_now && !terminal {
            self.expand(id);
        }
        id
    }

    fn all_children_flagged(&self, p: NodeId, flag: u8) -> bool {
        self.tree
            .children(p)
            .iter()
            .all(|&c| self.tree.nodes[c.index()].flags & flag != 0)
    }

    /// Sets `flag` on `id` and on every ancestor whose children all exist and all carry it;
    /// returns the topmost node flagged.
    fn flag_upwards(&mut self, id: NodeId, flag: u8) -> NodeId {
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

    /// The selection step at an expanded node whose allowed children all exist.
    fn select_child(&mut self, id: NodeId) -> Option<NodeId> {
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
        let skip = if self.config.prune_exhausted {
            FLAG_DEAD | FLAG_EXHAUSTED
        } else {
            FLAG_DEAD
        };
        for (k, &c) in kids.iter().enumerate() {
            let n = &tree.nodes[c.index()];
            if n.flags & skip != 0 {
                continue;
            }
            if n.stats.visits == 0 {
                return Some(c);
            }
            first_live.get_or_insert(c);
            let inv = 1.0 / n.stats.visits as f64;
            let cs = ChildStats {
                visits: n.stats.visits,
                value: self.backup.value(&n.stats),
                mean: n.stats.sum * inv,
                mean_sq: n.stats.sum_sq * inv,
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
    fn select_scored(&mut self, id: NodeId, limit: usize) -> Option<Result<NodeId, usize>> {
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
        let skip = if self.config.prune_exhausted {
            FLAG_DEAD | FLAG_EXHAUSTED
        } else {
            FLAG_DEAD
        };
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
            let inv = 1.0 / n.stats.visits as f64;
            let cs = ChildStats {
                visits: n.stats.visits,
                value: self.backup.value(&n.stats),
                mean: n.stats.sum * inv,
                mean_sq: n.stats.sum_sq * inv,
                prior: prior(k),
            };
            best.offer(self.selection.score(&ctx, &cs), Ok(c), &mut self.tree_rng);
        }
        let parent_value = if p.stats.visits == 0 {
            0.0
        } else {
            self.backup.value(&p.stats)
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

    /// The return of an iteration ending at `leaf`, and whether a goal node was new.
    fn evaluate(&mut self, leaf: NodeId) -> (f64, bool) {
        let n = &self.tree.nodes[leaf.index()];
        if n.flags & (FLAG_GOAL | FLAG_TERMINAL | FLAG_DEAD) != 0 {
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
            return (ret, false);
        }
        self.rollout_from(leaf)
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
