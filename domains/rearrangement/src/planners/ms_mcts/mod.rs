//! The multi-stage driver (paper section IV-D): one single-stage search per object in stage
//! order, each starting from the arrangement the previous one left, objects already placed
//! static; then post-optimisation. [`MsMcts`] implements [`Planner`] for `ms-mcts`, its
//! ablations and its variants, which differ only in their [`MsMctsConfig`].
//!
//! With [`MsMcts::with_threads`]`(N)`, `N >= 2`, every single-stage search is `N` trees in
//! lockstep rounds on `N` threads ([`mcts::ParallelSearch::run_until_goal`]): the stage ends
//! after the first round in which a tree reaches the stage goal, the winner is the tree with the
//! best return (then the lowest index), and the stage's iteration budgets count the iterations
//! of all trees (docs/MODEL.md, *The planners*).

pub mod buffers;
pub mod postopt;
pub mod stage;
pub mod topology;
mod ziggurat;

pub use crate::planners::seeds::derive_seed;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mcts::{Budget, ParallelSearch, Search, SearchConfig, StopMode};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

use crate::plan::Action;
use crate::planner::{PlanFailure, PlanOptions, PlanStats, Planned, Planner, preflight};
use crate::planners::fvs::tight_plan;
use crate::planners::ms_mcts::buffers::{BufferParams, BufferProposer};
use crate::planners::ms_mcts::postopt::post_optimise;
use crate::planners::ms_mcts::stage::{
    Arrangement, Move, StageDomain, StageParams, goal_blocked_by_static, shuffle,
};
use crate::planners::ms_mcts::topology::{random_stage_order, stage_order};
use crate::planners::repair;
use crate::scene::Scene;

/// The share of the time limit `--anytime` improvement of `ms-mcts-fvs` may use (the rest is
/// for the step under way when it ends: at 60 objects one plan check or repair takes up to
/// ~0.2 s on a loaded machine).
pub const ANYTIME_SHARE: f64 = 0.97;

/// The most objects a scene may have: arrangements keep per-object flags in 64-bit masks.
pub const MAX_OBJECTS: usize = 64;

/// The most search threads (trees per stage search) a plan may use.
pub const MAX_THREADS: usize = 64;

/// How the stage order is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StageOrder {
    /// Topological sort of the goal dependency graph with the longitude heuristic (IV-B).
    Topology,
    /// Topological sort of the goal dependency graph with the next object drawn uniformly at
    /// random among the ready ones, from the plan's seed (the `ms-mcts-random-order` ablation):
    /// it respects the graph, only the heuristic is lost.
    Random,
    /// A seeded uniform permutation that ignores the dependency graph
    /// (`ms-mcts-random-permutation`, outside Table II): it fails with
    /// [`PlanFailure::Stuck`] whenever it breaks the graph.
    RandomPermutation,
}

/// Every knob of MS-MCTS; [`MsMctsConfig::paper`] holds the defaults of docs/MODEL.md, *The
/// planners*.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MsMctsConfig {
    /// Buffer proposal layout (grid spacing, Gaussian sigma, `m`).
    pub buffers: BufferParams,
    /// Stage order.
    pub order: StageOrder,
    /// Whether the two post-optimisation steps run.
    pub post_optimise: bool,
    /// Iterations of one single-stage search before it is retried with a fresh seed (2000: this
    /// project's cap; the paper halts a stage only when a tree node reaches its goal).
    pub stage_iterations: u64,
    /// UCB1-Tuned exploration constant `c` (1).
    pub exploration: f64,
    /// Depth without progress, as a multiple of `n`, after which expansion falls back to all
    /// feasible objects (2).
    pub fallback_depth_per_object: usize,
    /// Rollout depth limit as a multiple of `n` (3).
    pub rollout_depth_per_object: usize,
    /// Whether a rollout that reached the stage goal is taken as the stage's plan when the
    /// search ends without a goal *tree node* (the paper stops at the first goal tree node and
    /// would retry instead; taking the rollout saves the retry). On (a choice of this project):
    /// on the hard level with `--iterations 200000`, retrying instead gave the same steps and
    /// relocation (14.54 / 106.53 against 14.54 / 106.34 on the generated suite, identical on
    /// the authors' instances) for 2.2 times the time (generated suite, under load), and together with the other three
    /// choices of issue 10 it solved 155 of 160 generated instances instead of 160
    /// (docs/BENCHMARKS.md, *Table II*).
    pub rollout_solutions: bool,
    /// Whether the blocker chase proposes buffers for an accessible object once per object it
    /// blocks, with that object's picking tunnel kept free (Algorithm 2, lines 16-24: one
    /// proposal per (blocking, blocked) pair), rather than once per expansion, for the first
    /// object it blocks only. On (the paper): hard level, `--iterations 200000`, steps /
    /// relocation 14.54 / 106.34 -> 14.43 / 104.30 (generated suite) and 13.53 / 102.62 ->
    /// 13.47 / 101.71 (authors' instances).
    pub pair_proposals: bool,
    /// Whether a rollout that stops at the depth cap (`3 n` moves) without reaching the stage
    /// goal scores its path minus `n * max(W, D)` (the dead-end penalty without the worst
    /// return); otherwise it scores its path only. Off (only dead ends get a penalty): with
    /// `pair_proposals`, hard level, `--iterations 200000`, 14.43 -> 14.41 steps (generated)
    /// and 13.47 -> 13.46 (authors'), no worse.
    pub cap_penalty: bool,
    /// Whether rollouts visit the objects blocking a blocker's picking tunnel in random order
    /// rather than in index order (the blockers themselves are always visited at random). Off
    /// (a choice of this project): with `pair_proposals`, hard level, `--iterations 200000`,
    /// shuffling gave 14.43 -> 14.46 steps (generated) and 13.47 -> 13.61 (authors').
    pub shuffle_pick_blockers: bool,
    /// Cost per move added to the stage reward (0: the paper's reward, minus the relocation
    /// distance).
    pub step_cost: f64,
    /// Offer a blocker's own goal before its buffers (off in the paper).
    pub goal_first: bool,
    /// Run each stage search to its iteration budget and keep its best path, instead of
    /// stopping at the first goal node (the paper).
    pub stage_anytime: bool,
    /// First try the constructive plan of [`crate::planners::fvs`], which meets the tight step bound
    /// when it succeeds (a variant; the paper has no such step).
    pub tight_first: bool,
    /// Grid spacing of the constructive plan's buffer candidates, as a multiple of `r` (finer
    /// than the search's: it picks one buffer per wait, so more candidates cost little).
    pub tight_spacing: f64,
    /// Sets of objects moving twice that the constructive plan realises at most.
    pub tight_sets: usize,
    /// Whole plans to build with fresh seeds (best one kept); 1 is the paper's algorithm.
    /// With `--anytime` the planner keeps building plans until the budget ends regardless.
    pub restarts: u32,
    /// Variant `ms-mcts-fvs-exec`: how many realisations of the constructive plan to build
    /// (fresh seeds, the first the default's); among complete plans the planner keeps the one
    /// with the fewest steps, then the smallest executed gripper distance (minimal retrieval,
    /// docs/MODEL.md, *Execution*), then the least relocation. The same order ranks anytime
    /// plans. 0 or 1: off (fewest steps, then least relocation).
    pub exec_candidates: u32,
    /// With several threads ([`MsMcts::with_threads`]): iterations each tree of a stage search
    /// runs per lockstep round (4). The trees stop together after the first round in which one
    /// reaches the stage goal, so a round wastes up to this many iterations per tree, and costs
    /// one synchronisation of the threads; a stage search takes fewer than 40 iterations on
    /// average on the authors' hard instances. Iterations on the critical path there, 2 threads: 17,913 with
    /// rounds of 1, 18,153 of 4, 18,713 of 16 (one thread: 22,232; docs/BENCHMARKS.md,
    /// *Parallel stage search*).
    pub stage_round: u64,
}

impl MsMctsConfig {
    /// The paper's algorithm with the defaults of docs/MODEL.md, *The planners*.
    pub fn paper() -> Self {
        MsMctsConfig {
            buffers: BufferParams::default(),
            order: StageOrder::Topology,
            post_optimise: true,
            stage_iterations: 2000,
            exploration: 1.0,
            fallback_depth_per_object: 2,
            rollout_depth_per_object: 3,
            rollout_solutions: true,
            pair_proposals: true,
            cap_penalty: false,
            shuffle_pick_blockers: false,
            step_cost: 0.0,
            goal_first: false,
            stage_anytime: false,
            tight_first: false,
            tight_spacing: 0.5,
            tight_sets: 4096,
            restarts: 1,
            exec_candidates: 1,
            stage_round: 4,
        }
    }

    /// The variant `ms-mcts-fvs`: the paper's algorithm, after first trying the constructive
    /// plan of [`crate::planners::fvs`] ([`MsMctsConfig::tight_first`]).
    pub fn fvs() -> Self {
        MsMctsConfig {
            tight_first: true,
            ..MsMctsConfig::paper()
        }
    }
}

impl Default for MsMctsConfig {
    fn default() -> Self {
        MsMctsConfig::paper()
    }
}

/// MS-MCTS as a [`Planner`].
#[derive(Debug, Clone)]
pub struct MsMcts {
    name: String,
    config: MsMctsConfig,
    threads: usize,
}

impl MsMcts {
    /// A planner called `name` with `config`, on one thread.
    pub fn new(name: impl Into<String>, config: MsMctsConfig) -> Self {
        MsMcts {
            name: name.into(),
            config,
            threads: 1,
        }
    }

    /// The same planner searching every stage with `threads` trees on as many threads (clamped
    /// to `1..=`[`MAX_THREADS`]; 1: the serial search). Each stage search runs its trees in
    /// lockstep on the calling thread and `threads - 1` scoped threads of its own
    /// ([`mcts::ParallelSearch::run_until_goal`]), whatever rayon pool the caller is in. The
    /// plan for a seed and an iteration budget is the same on every machine for a given
    /// `threads`, but differs between thread counts: the trees' seeds, their shares of the
    /// budget and the choice among them all depend on it.
    pub fn with_threads(mut self, threads: usize) -> Self {
        self.threads = threads.clamp(1, MAX_THREADS);
        self
    }

    /// Threads (trees) of each stage search.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// The paper's planner, `ms-mcts`.
    pub fn paper() -> Self {
        MsMcts::new("ms-mcts", MsMctsConfig::paper())
    }

    /// Its configuration.
    pub fn config(&self) -> &MsMctsConfig {
        &self.config
    }
}

/// What is left of the budget, the caller's stop request, and the threads of the stage searches.
struct Allowance {
    deadline: Option<Instant>,
    iterations_left: Option<u64>,
    cancel: Option<Arc<AtomicBool>>,
    workers: Workers,
}

/// The number of trees (and threads) of a plan call's stage searches.
struct Workers {
    threads: usize,
}

impl Workers {
    fn new(threads: usize) -> Self {
        Workers {
            threads: threads.max(1),
        }
    }
}

impl Allowance {
    fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }
    fn exhausted(&self) -> bool {
        self.iterations_left == Some(0)
            || self.deadline.is_some_and(|d| Instant::now() >= d)
            || self.cancelled()
    }
    fn time_left(&self) -> Option<Duration> {
        self.deadline
            .map(|d| d.saturating_duration_since(Instant::now()))
    }
    fn describe(&self) -> String {
        if self.cancelled() {
            "cancelled".into()
        } else if self.iterations_left == Some(0) {
            "iteration budget used up".into()
        } else {
            "time limit reached".into()
        }
    }
}

/// One whole multi-stage plan, or why there is none.
enum Attempt {
    Plan(Vec<Action>),
    Failed(PlanFailure),
}

impl MsMcts {
    /// The stage order of one plan (drawn once per plan from `seed`; stage retries keep it).
    fn order(&self, scene: &Scene, seed: u64) -> Result<Vec<usize>, PlanFailure> {
        let topo = stage_order(scene).map_err(|e| PlanFailure::Unsolvable(e.to_string()))?;
        let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, u64::MAX, 0));
        Ok(match self.config.order {
            StageOrder::Topology => topo,
            StageOrder::Random => random_stage_order(scene, &mut rng)
                .map_err(|e| PlanFailure::Unsolvable(e.to_string()))?,
            StageOrder::RandomPermutation => {
                let mut order: Vec<usize> = (0..scene.len()).collect();
                shuffle(&mut order, &mut rng);
                order
            }
        })
    }

    /// The search domain of stage `k` of `order`, with a fresh buffer proposer (so fresh
    /// rollout candidate pools).
    fn stage_domain<'a>(&self, scene: &'a Scene, order: &'a [usize], k: usize) -> StageDomain<'a> {
        let cfg = &self.config;
        StageDomain::new(
            scene,
            order,
            k,
            BufferProposer::new(cfg.buffers),
            StageParams {
                fallback_depth: cfg.fallback_depth_per_object * scene.len(),
                step_cost: cfg.step_cost,
                goal_first: cfg.goal_first,
                pair_proposals: cfg.pair_proposals,
                cap_penalty: cfg.cap_penalty,
                shuffle_pick_blockers: cfg.shuffle_pick_blockers,
            },
        )
    }

    /// Runs the single-stage search of stage `k` of `order` from `state`, retrying with a fresh
    /// seed until a search reaches the stage goal or the allowance ends, and returns the moves.
    /// Every retry builds its own [`StageDomain`], so that its rollout candidate pools are drawn
    /// from the retry's seed, not reused from the failed search. `inspect` is shown each (serial)
    /// retry's domain after its search (tests use it; the planner passes a no-op).
    #[allow(clippy::too_many_arguments)]
    fn solve_stage(
        &self,
        scene: &Scene,
        order: &[usize],
        k: usize,
        state: &Arrangement,
        seed: u64,
        allowance: &mut Allowance,
        stats: &mut PlanStats,
        inspect: &mut dyn FnMut(u64, &StageDomain),
    ) -> Result<Vec<Move>, PlanFailure> {
        let cfg = &self.config;
        let n = scene.len();
        let mut retry = 0u64;
        loop {
            if allowance.exhausted() {
                return Err(PlanFailure::Budget(allowance.describe()));
            }
            let iterations = match allowance.iterations_left {
                Some(left) => left.min(cfg.stage_iterations),
                None => cfg.stage_iterations,
            };
            let config = SearchConfig {
                budget: Budget {
                    iterations: Some(iterations),
                    time: allowance.time_left(),
                    nodes: None,
                    cancel: allowance.cancel.clone(),
                },
                stop: if cfg.stage_anytime {
                    StopMode::Anytime
                } else {
                    StopMode::FirstGoal
                },
                max_rollout_depth: cfg.rollout_depth_per_object * n,
                exploration: cfg.exploration,
                record_rollout_goals: cfg.rollout_solutions,
                ..SearchConfig::default()
            };
            let domain = self.stage_domain(scene, order, k);
            let search_seed = derive_seed(seed, k as u64, retry);
            let (result, critical) = if allowance.workers.threads <= 1 {
                let mut search = Search::new(domain, state.clone(), config, search_seed);
                let result = search.run();
                inspect(retry, &search.into_domain());
                let critical = result.stats.iterations;
                (result, critical)
            } else {
                // `N` trees in lockstep rounds; the budget above is their total.
                let search = ParallelSearch::new(
                    domain,
                    state.clone(),
                    config,
                    search_seed,
                    allowance.workers.threads,
                );
                let parallel = search.run_until_goal(cfg.stage_round);
                let critical = parallel
                    .per_tree
                    .iter()
                    .map(|t| t.iterations)
                    .max()
                    .unwrap_or(0);
                (parallel.result, critical)
            };
            stats.iterations += result.stats.iterations;
            stats.critical_iterations += critical;
            stats.searches += 1;
            if let Some(left) = allowance.iterations_left.as_mut() {
                *left = left.saturating_sub(result.stats.iterations);
            }
            if let Some(solution) = result.solution {
                return Ok(solution.actions);
            }
            retry += 1;
        }
    }

    /// Runs every stage once, retrying a failed stage with fresh seeds within the allowance.
    /// Runs stages `first..n` of `order` from `state` (objects `order[..first]` are placed and
    /// static), retrying a failed stage with fresh seeds within the allowance.
    #[allow(clippy::too_many_arguments)]
    fn build_from(
        &self,
        scene: &Scene,
        order: &[usize],
        mut state: Arrangement,
        first: usize,
        seed: u64,
        allowance: &mut Allowance,
        stats: &mut PlanStats,
    ) -> Attempt {
        let n = scene.len();
        let mut actions = Vec::new();
        for k in first..n {
            if let Some(j) = goal_blocked_by_static(scene, order, k, &state) {
                return Attempt::Failed(PlanFailure::Stuck {
                    object: scene.ids[order[k]].clone(),
                    blocked_by: scene.ids[j].clone(),
                });
            }
            if mcts::Domain::is_goal(&self.stage_domain(scene, order, k), &state) {
                continue;
            }
            let moves = match self.solve_stage(
                scene,
                order,
                k,
                &state,
                seed,
                allowance,
                stats,
                &mut |_, _| {},
            ) {
                Ok(moves) => moves,
                Err(f) => return Attempt::Failed(f),
            };
            for m in &moves {
                let o = m.object;
                actions.push(if scene.is_box(o) {
                    Action::posed(o, state.pos[o], state.ang[o], m.to, m.angle)
                } else {
                    Action::new(o, state.pos[o], m.to)
                });
                state.apply(m);
            }
        }
        Attempt::Plan(actions)
    }
}

impl MsMcts {
    /// A complete plan as returned: post-optimised when the configuration says so.
    /// Post-optimisation stops early (keeping the merges made so far) once `stop` says so.
    fn finish(&self, scene: &Scene, actions: Vec<Action>, stop: &dyn Fn() -> bool) -> Vec<Action> {
        if self.config.post_optimise {
            post_optimise(scene, &actions, stop)
        } else {
            actions
        }
    }
}

/// Plan quality for choosing among plans: fewer steps first, then less relocation.
fn cost(actions: &[Action]) -> (usize, f64) {
    (actions.len(), actions.iter().map(Action::distance).sum())
}

/// The ranking of the variant that prefers short executions: steps, executed gripper distance,
/// relocation.
fn exec_cost(scene: &Scene, actions: &[Action]) -> (usize, f64, f64) {
    let executed = crate::execution::totals(&crate::execution::execute(scene, actions)).executed;
    (
        actions.len(),
        executed,
        actions.iter().map(Action::distance).sum(),
    )
}

impl MsMcts {
    /// Whether plan `a` ranks before plan `b` under this configuration.
    fn better(&self, scene: &Scene, a: &[Action], b: &[Action]) -> bool {
        if self.config.exec_candidates > 1 {
            exec_cost(scene, a) < exec_cost(scene, b)
        } else {
            cost(a) < cost(b)
        }
    }
}

impl Planner for MsMcts {
    fn name(&self) -> &str {
        &self.name
    }

    fn plan(
        &self,
        scene: &Scene,
        options: &PlanOptions,
        seed: u64,
    ) -> Result<Planned, PlanFailure> {
        if scene.len() > MAX_OBJECTS {
            return Err(PlanFailure::Unsupported(format!(
                "{} objects; MS-MCTS handles at most {MAX_OBJECTS}",
                scene.len()
            )));
        }
        preflight(scene, options)?;
        let started = Instant::now();
        let mut allowance = Allowance {
            deadline: options.time_limit.map(|t| started + t),
            iterations_left: options.iterations,
            cancel: options.cancel.clone(),
            workers: Workers::new(self.threads),
        };
        // Post-optimisation stops at a stop request or at the time limit (it then returns the
        // plan merged so far: with an iteration budget alone it always runs to its end).
        let deadline = allowance.deadline;
        let stop = move || options.cancelled() || deadline.is_some_and(|d| Instant::now() >= d);
        let mut stats = PlanStats::default();
        // The constructive head (variant `tight_first`): a complete plan is returned at once;
        // a partial one is completed by the stages.
        let mut head = None;
        let mut best: Option<Vec<Action>> = None;
        if self.config.tight_first {
            stage_order(scene).map_err(|e| PlanFailure::Unsolvable(e.to_string()))?;
            let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, u64::MAX - 2, 0));
            let params = BufferParams {
                spacing: self.config.tight_spacing,
                ..self.config.buffers
            };
            let first = tight_plan(
                scene,
                &params,
                self.config.tight_sets,
                allowance.deadline,
                options.cancel.as_deref(),
                &mut rng,
            );
            // Variant `ms-mcts-fvs-exec`: more realisations of a complete constructive plan,
            // the best kept by (steps, executed distance, relocation).
            let mut first = first.map(|p| {
                if p.complete() {
                    let actions = self.finish(scene, p.actions.clone(), &stop);
                    (p, Some(actions))
                } else {
                    (p, None)
                }
            });
            if let Some((_, Some(best_actions))) = first.as_mut() {
                for c in 1..self.config.exec_candidates as u64 {
                    if options.cancelled() || allowance.exhausted() {
                        break;
                    }
                    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, u64::MAX - 2, c));
                    let Some(p) = tight_plan(
                        scene,
                        &params,
                        self.config.tight_sets,
                        allowance.deadline,
                        options.cancel.as_deref(),
                        &mut rng,
                    ) else {
                        continue;
                    };
                    if p.complete() {
                        let actions = self.finish(scene, p.actions, &stop);
                        if self.better(scene, &actions, best_actions) {
                            *best_actions = actions;
                        }
                    }
                }
            }
            if let Some((progress, finished)) = first {
                if let Some(actions) = finished {
                    // A bounded repair pass, then with `--anytime` restarts of the
                    // constructive plan until the budget ends (planners/repair.rs).
                    let better = |a: &[Action], b: &[Action]| self.better(scene, a, b);
                    let actions = repair::repair_if_better(
                        scene,
                        actions,
                        seed,
                        allowance.deadline,
                        options.cancel.as_deref(),
                        &better,
                    );
                    let actions = if options.anytime {
                        // Improvement ends a little before the time limit: its last step
                        // (a check of a 60-object plan, a repair under way) must end within it.
                        let allowance = repair::Allowance {
                            deadline: options
                                .time_limit
                                .map(|t| started + t.mul_f64(ANYTIME_SHARE)),
                            cancel: options.cancel.as_deref(),
                            restarts: options.iterations.map(|i| i / repair::RESTART_ITERATIONS),
                        };
                        let (tight_sets, spacing) = (self.config.tight_sets, params);
                        repair::improve(
                            scene,
                            actions,
                            progress.origin.as_ref(),
                            &spacing,
                            tight_sets,
                            seed,
                            &allowance,
                            &better,
                        )
                        .0
                    } else {
                        actions
                    };
                    stats.elapsed = started.elapsed();
                    return Ok(Planned { actions, stats });
                } else {
                    let mut state = Arrangement::start(scene);
                    state.pos = progress.positions.iter().copied().collect();
                    state.ang = progress.angles.iter().copied().collect();
                    state.buffered = (0..scene.len())
                        .filter(|&i| progress.buffered[i])
                        .fold(0, |m, i| m | 1 << i);
                    head = Some((progress.actions, state, progress.placed));
                }
            }
        }
        let mut last_failure = None;
        let mut round = 0u64;
        loop {
            let round_seed = derive_seed(seed, u64::MAX - 1, round);
            let iterations_before = stats.iterations;
            let order = self.order(scene, round_seed)?;
            let attempt = match &head {
                Some((prefix, state, placed)) => {
                    // Placed objects first, then the rest in stage order.
                    let mut order2: Vec<usize> =
                        order.iter().copied().filter(|&o| placed[o]).collect();
                    let first = order2.len();
                    order2.extend(order.iter().copied().filter(|&o| !placed[o]));
                    match self.build_from(
                        scene,
                        &order2,
                        state.clone(),
                        first,
                        round_seed,
                        &mut allowance,
                        &mut stats,
                    ) {
                        Attempt::Plan(rest) => {
                            Attempt::Plan(prefix.iter().copied().chain(rest).collect())
                        }
                        f => f,
                    }
                }
                None => self.build_from(
                    scene,
                    &order,
                    Arrangement::start(scene),
                    0,
                    round_seed,
                    &mut allowance,
                    &mut stats,
                ),
            };
            match attempt {
                Attempt::Plan(actions) => {
                    let actions = self.finish(scene, actions, &stop);
                    let better = best
                        .as_ref()
                        .is_none_or(|b| self.better(scene, &actions, b));
                    if better {
                        best = Some(actions);
                    }
                }
                Attempt::Failed(f) => {
                    if head.take().is_some() {
                        // The stages could not complete the constructive head: start over
                        // from the start arrangement.
                        continue;
                    }
                    last_failure = Some(f);
                }
            }
            round += 1;
            // Anytime needs a budget (or a stop request) to end, and a round that ran no search
            // cannot improve.
            let searched = stats.iterations > iterations_before;
            let more = if options.anytime {
                searched
                    && (options.time_limit.is_some()
                        || options.iterations.is_some()
                        || options.cancel.is_some())
            } else {
                round < self.config.restarts as u64 && best.is_some()
            };
            if !more || allowance.exhausted() {
                break;
            }
        }
        stats.elapsed = started.elapsed();
        match best {
            Some(actions) => Ok(Planned { actions, stats }),
            None => Err(last_failure.unwrap_or_else(|| PlanFailure::Budget(allowance.describe()))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::paper_instance;
    use crate::geometry::{Point, TOL, discs_overlap};
    use crate::planners::ms_mcts::topology::{goal_dependency_graph, respects_graph};
    use crate::test_scenes::{SWAP, paper_floor};
    use crate::validate::validate;
    use proptest::prelude::*;

    fn random_order_planner() -> MsMcts {
        MsMcts::new(
            "ms-mcts-random-order",
            MsMctsConfig {
                order: StageOrder::Random,
                ..MsMctsConfig::paper()
            },
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        /// The random stage order is a topological order of the goal dependency graph, on any
        /// scene of the paper's suite and for any seed.
        #[test]
        fn random_order_respects_the_goal_dependency_graph(
            objects in 2usize..=8,
            suite_seed in 0u64..1000,
            index in 0usize..80,
            seed in any::<u64>(),
        ) {
            let scene = paper_instance(objects, suite_seed, index);
            let order = random_order_planner().order(&scene, seed).unwrap();
            let mut sorted = order.clone();
            sorted.sort_unstable();
            prop_assert_eq!(sorted, (0..objects).collect::<Vec<_>>());
            prop_assert!(respects_graph(&scene, &order), "{:?}", order);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// With two or three threads every stage search is a lockstep parallel search: its plans
        /// pass the validator on any scene of the paper's suite, and the same seed and thread
        /// count give the same plan.
        #[test]
        fn parallel_stage_plans_are_valid_and_reproducible(
            objects in 3usize..=8,
            suite_seed in 0u64..1000,
            index in 0usize..80,
            seed in any::<u64>(),
            threads in 2usize..=3,
            paper in any::<bool>(),
        ) {
            let scene = paper_instance(objects, suite_seed, index);
            let name = if paper { "ms-mcts" } else { "ms-mcts-no-postopt" };
            let config = crate::registry::ms_mcts_config(name).unwrap();
            let planner = MsMcts::new(name, config).with_threads(threads);
            let a = planner.plan(&scene, &PlanOptions::iterations(100_000), seed).unwrap();
            validate(&scene, &a.actions).map_err(|v| TestCaseError::fail(v.to_string()))?;
            let b = planner.plan(&scene, &PlanOptions::iterations(100_000), seed).unwrap();
            prop_assert_eq!(a.actions, b.actions);
            prop_assert_eq!(a.stats.iterations, b.stats.iterations);
        }
    }

    #[test]
    fn one_thread_is_the_serial_planner_and_more_threads_share_the_budget() {
        let scene = paper_instance(8, 3, 5);
        let serial = MsMcts::paper()
            .plan(&scene, &PlanOptions::iterations(50_000), 4)
            .unwrap();
        let one = MsMcts::paper()
            .with_threads(1)
            .plan(&scene, &PlanOptions::iterations(50_000), 4)
            .unwrap();
        assert_eq!(serial.actions, one.actions);
        assert_eq!(serial.stats.iterations, one.stats.iterations);
        assert_eq!(MsMcts::paper().with_threads(0).threads(), 1);
        assert_eq!(MsMcts::paper().with_threads(1000).threads(), MAX_THREADS);
        // A budget too small for a plan is spent exactly, over all trees of every search.
        for threads in [2, 3] {
            let planner = MsMcts::paper().with_threads(threads);
            let result = planner.plan(&scene, &PlanOptions::iterations(7), 4);
            assert!(matches!(result, Err(PlanFailure::Budget(_))), "{result:?}");
        }
        // The same seed with 2 threads, from two different calling threads: the same plan.
        let planner = MsMcts::paper().with_threads(2);
        let a = planner
            .plan(&scene, &PlanOptions::iterations(50_000), 4)
            .unwrap();
        let b = std::thread::scope(|s| {
            s.spawn(|| {
                planner
                    .plan(&scene, &PlanOptions::iterations(50_000), 4)
                    .unwrap()
            })
            .join()
            .unwrap()
        });
        assert_eq!(a.actions, b.actions);
        assert_eq!(a.stats.iterations, b.stats.iterations);
        validate(&scene, &a.actions).unwrap();
    }

    #[test]
    fn a_parallel_stage_search_stops_on_request() {
        let scene = paper_instance(8, 3, 5);
        let options = PlanOptions {
            time_limit: None,
            iterations: None,
            anytime: false,
            cancel: Some(Arc::new(AtomicBool::new(true))),
        };
        let result = MsMcts::paper().with_threads(2).plan(&scene, &options, 0);
        assert!(matches!(result, Err(PlanFailure::Budget(_))), "{result:?}");
        // Anytime with no budget but the flag: plans with two threads are built one after
        // another until the flag is set, then the best is returned.
        let planner = MsMcts::paper().with_threads(2);
        let cancel = Arc::new(AtomicBool::new(false));
        let options = PlanOptions {
            anytime: true,
            cancel: Some(Arc::clone(&cancel)),
            ..options
        };
        let result = std::thread::scope(|s| {
            let planning = s.spawn(|| planner.plan(&scene, &options, 0));
            // Long enough for a first plan on a loaded machine (about 10 ms idle); the flag is
            // what stops it, the sleep only decides how many plans it builds.
            std::thread::sleep(Duration::from_millis(1000));
            cancel.store(true, Ordering::Relaxed);
            planning.join().unwrap()
        });
        let planned = result.unwrap();
        validate(&scene, &planned.actions).unwrap();
        assert!(planned.stats.searches > 8, "{:?}", planned.stats);
        assert!(planned.stats.critical_iterations < planned.stats.iterations);
    }

    #[test]
    fn random_order_differs_between_seeds_when_many_orders_are_valid() {
        // Five goals along the back, 4 apart: none is in another's goal tunnel, so all 120
        // orders are valid.
        let objects: Vec<String> = (0..5)
            .map(|i| {
                let x = 2.0 + 4.0 * i as f64;
                format!(r#"{{"id": "o{i}", "start": [{x}, 3.0], "goal": [{x}, 18.0]}}"#)
            })
            .collect();
        let scene = paper_floor(&objects.join(","));
        assert!(goal_dependency_graph(&scene).iter().all(Vec::is_empty));
        let planner = random_order_planner();
        let orders: std::collections::BTreeSet<Vec<usize>> = (0..20)
            .map(|seed| planner.order(&scene, seed).unwrap())
            .collect();
        assert!(
            orders.len() >= 10,
            "{} distinct orders in 20 seeds",
            orders.len()
        );
        // The heuristic order, by contrast, is one order (the longitude ties by index).
        assert_eq!(
            MsMcts::paper().order(&scene, 7).unwrap(),
            vec![0, 1, 2, 3, 4]
        );
    }

    #[test]
    fn a_stage_retry_redraws_the_rollout_candidates() {
        // One iteration per search and no rollout plans: the swap's first stage needs two
        // moves, so every search fails and is retried until the 4 iterations are spent.
        let scene = paper_floor(SWAP);
        let planner = MsMcts::new(
            "test",
            MsMctsConfig {
                stage_iterations: 1,
                rollout_solutions: false,
                ..MsMctsConfig::paper()
            },
        );
        let order = planner.order(&scene, 0).unwrap();
        let mut allowance = Allowance {
            deadline: None,
            iterations_left: Some(4),
            cancel: None,
            workers: Workers::new(1),
        };
        let mut stats = PlanStats::default();
        let mut pools: Vec<Vec<Vec<Vec<Point>>>> = Vec::new();
        let result = planner.solve_stage(
            &scene,
            &order,
            0,
            &Arrangement::start(&scene),
            9,
            &mut allowance,
            &mut stats,
            &mut |retry, domain| {
                assert_eq!(retry as usize, pools.len());
                pools.push(
                    (0..scene.len())
                        .map(|i| domain.pooled_candidates(i))
                        .collect(),
                );
            },
        );
        assert!(matches!(result, Err(PlanFailure::Budget(_))));
        assert_eq!(pools.len(), 4);
        for retry in 1..pools.len() {
            let (a, b) = (&pools[retry - 1], &pools[retry]);
            let drawn_in_both = (0..scene.len())
                .filter(|&i| !a[i].is_empty() && !b[i].is_empty())
                .count();
            assert!(drawn_in_both > 0, "retry {retry}: rollouts drew no pools");
            for i in 0..scene.len() {
                if !a[i].is_empty() && !b[i].is_empty() {
                    assert_ne!(a[i], b[i], "retry {retry} reused object {i}'s rollout pool");
                }
            }
        }
    }

    #[test]
    fn the_object_of_interest_does_not_land_on_a_start_beside_its_goal_tunnel() {
        // Width at the scene's lower limit, 2 r - TOL: `a`'s start overlaps `b`'s goal from the
        // side by 1.2e-4 (the judge counts it), yet lies outside `b`'s placing tunnel and `b`'s
        // goal is outside `a`'s picking tunnel. `b`'s stage comes first (its goal is farther).
        let r = 0.05;
        let w = 2.0 * r - TOL;
        let a_start = Point::new(10.0 + 2.0 * r - 1.2e-4, 10.0);
        let scene = Scene::from_json(&format!(
            r#"{{"workspace": {{"width": 20.0, "depth": 20.0}},
                "robot": {{"home": [10.0, -2.0], "path_width": {w}}},
                "object_radius": {r}, "objects": [
                {{"id": "a", "start": [{}, {}], "goal": [15.0, 5.0]}},
                {{"id": "b", "start": [5.0, 5.0], "goal": [10.0, 10.0]}}]}}"#,
            a_start.x, a_start.y
        ))
        .unwrap();
        assert!(discs_overlap(a_start, r, scene.goals[1], r, TOL));
        assert!(!scene.blocks(&scene.tunnel(scene.goals[1], 1), 0, a_start, TOL));
        assert!(!scene.blocks(&scene.tunnel(a_start, 0), 1, scene.goals[1], TOL));
        assert_eq!(stage_order(&scene).unwrap(), vec![1, 0]);
        for seed in 0..8 {
            let planned = MsMcts::paper()
                .plan(&scene, &PlanOptions::iterations(20_000), seed)
                .unwrap();
            validate(&scene, &planned.actions)
                .unwrap_or_else(|v| panic!("seed {seed}: {v}: {:?}", planned.actions));
        }
    }
}
