//! The multi-stage driver (paper section IV-D): one single-stage search per object in stage
//! order, each starting from the arrangement the previous one left, objects already placed
//! static; then post-optimisation. [`MsMcts`] implements [`Planner`] for `ms-mcts`, its
//! ablations and its variants, which differ only in their [`MsMctsConfig`].

pub mod buffers;
pub mod postopt;
pub mod stage;
pub mod topology;

use std::time::{Duration, Instant};

use mcts::{Budget, Search, SearchConfig, StopMode};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

use crate::plan::Action;
use crate::planner::{PlanFailure, PlanOptions, PlanStats, Planned, Planner};
use crate::planners::fvs::tight_plan;
use crate::planners::ms_mcts::buffers::{BufferParams, BufferProposer};
use crate::planners::ms_mcts::postopt::post_optimise;
use crate::planners::ms_mcts::stage::{
    Arrangement, StageDomain, StageParams, goal_blocked_by_static, shuffle,
};
use crate::planners::ms_mcts::topology::stage_order;
use crate::scene::Scene;

/// The most objects a scene may have: arrangements keep per-object flags in 64-bit masks.
pub const MAX_OBJECTS: usize = 64;

/// How the stage order is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StageOrder {
    /// Topological sort of the goal dependency graph with the longitude heuristic (IV-B).
    Topology,
    /// A seeded random permutation (the `ms-mcts-random-order` ablation).
    Random,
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
    /// Iterations of one single-stage search before it is retried with a fresh seed (2000).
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
    /// would retry instead; taking the rollout saves the retry).
    pub rollout_solutions: bool,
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
            step_cost: 0.0,
            goal_first: false,
            stage_anytime: false,
            tight_first: false,
            tight_spacing: 0.5,
            tight_sets: 4096,
            restarts: 1,
            exec_candidates: 1,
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
}

impl MsMcts {
    /// A planner called `name` with `config`.
    pub fn new(name: impl Into<String>, config: MsMctsConfig) -> Self {
        MsMcts {
            name: name.into(),
            config,
        }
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

/// A seed for search `b` of `a` derived from `seed` (SplitMix64 mixing), so that every stage
/// and retry draws an independent, reproducible stream.
pub fn derive_seed(seed: u64, a: u64, b: u64) -> u64 {
    fn mix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    mix(mix(mix(seed) ^ a) ^ b.rotate_left(32))
}

/// What is left of the budget.
struct Allowance {
    deadline: Option<Instant>,
    iterations_left: Option<u64>,
}

impl Allowance {
    fn exhausted(&self) -> bool {
        self.iterations_left == Some(0) || self.deadline.is_some_and(|d| Instant::now() >= d)
    }
    fn time_left(&self) -> Option<Duration> {
        self.deadline
            .map(|d| d.saturating_duration_since(Instant::now()))
    }
    fn describe(&self) -> String {
        if self.iterations_left == Some(0) {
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
    fn order(&self, scene: &Scene, seed: u64) -> Result<Vec<usize>, PlanFailure> {
        let topo = stage_order(scene).map_err(|e| PlanFailure::Unsolvable(e.to_string()))?;
        Ok(match self.config.order {
            StageOrder::Topology => topo,
            StageOrder::Random => {
                let mut order: Vec<usize> = (0..scene.len()).collect();
                let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, u64::MAX, 0));
                shuffle(&mut order, &mut rng);
                order
            }
        })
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
        let cfg = &self.config;
        let mut actions = Vec::new();
        for k in first..n {
            if let Some(j) = goal_blocked_by_static(scene, order, k, &state) {
                let ok = order[k];
                return Attempt::Failed(PlanFailure::Budget(format!(
                    "stage {k}: the goal of {:?} is behind {:?}, which is already placed \
                     (the stage order breaks the goal dependency graph)",
                    scene.ids[ok], scene.ids[j]
                )));
            }
            let domain = StageDomain::new(
                scene,
                order,
                k,
                BufferProposer::new(cfg.buffers),
                StageParams {
                    fallback_depth: cfg.fallback_depth_per_object * n,
                    step_cost: cfg.step_cost,
                    goal_first: cfg.goal_first,
                },
            );
            if mcts::Domain::is_goal(&domain, &state) {
                continue;
            }
            let mut retry = 0u64;
            loop {
                if allowance.exhausted() {
                    return Attempt::Failed(PlanFailure::Budget(allowance.describe()));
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
                let mut search = Search::new(
                    &domain,
                    state.clone(),
                    config,
                    derive_seed(seed, k as u64, retry),
                );
                let result = search.run();
                stats.iterations += result.stats.iterations;
                stats.searches += 1;
                if let Some(left) = allowance.iterations_left.as_mut() {
                    *left = left.saturating_sub(result.stats.iterations);
                }
                if let Some(solution) = result.solution {
                    for m in &solution.actions {
                        actions.push(Action {
                            object: m.object,
                            from: state.pos[m.object],
                            to: m.to,
                        });
                        state.apply(m);
                    }
                    break;
                }
                retry += 1;
            }
        }
        Attempt::Plan(actions)
    }
}

impl MsMcts {
    /// A complete plan as returned: post-optimised when the configuration says so.
    fn finish(&self, scene: &Scene, actions: Vec<Action>) -> Vec<Action> {
        if self.config.post_optimise {
            post_optimise(scene, &actions)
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
        if let Some(reason) = scene.obstacle_infeasibility() {
            return Err(PlanFailure::Unsolvable(reason));
        }
        let started = Instant::now();
        let mut allowance = Allowance {
            deadline: options.time_limit.map(|t| started + t),
            iterations_left: options.iterations,
        };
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
                &mut rng,
            );
            // Variant `ms-mcts-fvs-exec`: more realisations of a complete constructive plan,
            // the best kept by (steps, executed distance, relocation).
            let mut first = first.map(|p| {
                if p.complete() {
                    let actions = self.finish(scene, p.actions.clone());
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
                        &mut rng,
                    ) else {
                        continue;
                    };
                    if p.complete() {
                        let actions = self.finish(scene, p.actions);
                        if self.better(scene, &actions, best_actions) {
                            *best_actions = actions;
                        }
                    }
                }
            }
            if let Some((progress, finished)) = first {
                if let Some(actions) = finished {
                    if !options.anytime {
                        stats.elapsed = started.elapsed();
                        return Ok(Planned { actions, stats });
                    }
                    // Anytime: the search may still find a shorter plan within the budget.
                    best = Some(actions);
                } else {
                    let mut state = Arrangement::start(scene);
                    state.pos = progress.positions.iter().copied().collect();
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
                    let actions = self.finish(scene, actions);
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
            // Anytime needs a budget to end, and a round that ran no search cannot improve.
            let searched = stats.iterations > iterations_before;
            let more = if options.anytime {
                searched && (options.time_limit.is_some() || options.iterations.is_some())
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
