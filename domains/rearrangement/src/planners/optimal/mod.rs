//! The certified planner `optimal`: an iterative-deepening A* (IDA*) over arrangements that
//! proves its plans have the fewest steps, on a finite candidate set of buffer positions, or
//! over all plans when the plan meets a lower bound that holds for every plan.
//!
//! - **Upper bound.** The plan of `ms-mcts-fvs` (the constructive plan of [`super::fvs`]) is
//!   computed first; the search looks only for strictly shorter plans, so the answer is never
//!   worse than that plan.
//! - **Moves.** One object to its goal, to its start, or to a buffer of its candidate set
//!   ([`Candidates`]); an object is never moved twice in a row (two consecutive moves of one
//!   object merge into one valid move, so a shortest plan never needs them). A buffer may be
//!   used any number of times: the search space is the whole graph of arrangements over the
//!   candidate set, so the certificate covers every plan whose positions lie in it.
//! - **Validity.** The same rules as the judge, through the shared geometric predicates:
//!   [`TOL`](crate::geometry::TOL) between positions the instance fixes (starts, goals),
//!   [`BUFFER_TOL`](crate::geometry::BUFFER_TOL) wherever a candidate buffer is involved.
//! - **Heuristic** (`Heuristic`): from the current arrangement, objects off their goal, plus
//!   the minimum feedback vertex set of the precedence graph among them (the feedback vertex
//!   set bound of docs/MODEL.md, *Metrics and lower bounds*, with the current positions in place
//!   of the starts), plus two for every object that stands at its goal but is in the way of a move
//!   that must still happen. The proofs are at `Heuristic::estimate`.
//! - **Duplicate detection.** A transposition table on arrangements keeps the smallest depth at
//!   which each was expanded in the current iteration (a later visit at no smaller depth is cut:
//!   a continuation it would need that starts with the object the first visit had just moved
//!   merges with that move into a shorter path, which the first visit's parent tried).
//! - **Stages.** The fewest steps over the coarse candidate set; when that plan does not meet a
//!   bound for every plan, again over the fine set ([`OptimalParams::fine`], a superset); then
//!   the tie-break over the set that settled the steps.
//! - **Tie-break.** Among plans with the fewest steps, the smaller [`plan_cost`] wins (executed
//!   distance, then relocation): once the step count is settled, a branch and bound at that
//!   depth adds up each action's executed length and prunes by admissible bounds on both
//!   distances (`distance_lower_bound`, [`move_lower_bound`]). When it ends, the order is
//!   proven over the candidate set; when the budget ends first, the best plan seen is kept.
//!
//! - **Boxes.** A box's slots are poses: start pose, goal pose and candidate buffer poses,
//!   the candidate positions times its goal angle, its start angle and the two angles along and
//!   across the approach from the home ([`Candidates`]); every relation between slots is the
//!   pose predicate ([`Scene::tunnel_at`], [`Scene::blocks_at`], [`Scene::overlap_at`]), which
//!   for discs is the disc predicate itself, so disc scenes plan exactly as before. On a scene
//!   with boxes the certificate's candidate set is named `coarse-poses` or `fine-poses`.
//!
//! The certificate ([`Optimality`]): `proven` when the plan meets a lower bound that holds for
//! every plan (the tight bound, or the root value of the heuristic); `proven-on-candidates` when
//! every shorter plan over the candidate set was ruled out; `best-found` when the budget ended
//! first. Scenes of more than [`MAX_SEARCH_OBJECTS`] objects get the `ms-mcts-fvs` plan with its
//! certificate (`proven` when it meets the bound, else `best-found`).
//!
//! The code, one file per job, each using only those before it: `candidates` (the layout and the
//! candidate set), `cost` (the ranking of plans), `feedback` (feedback vertex sets of bit-mask
//! graphs), `rules` (arrangements and the move rules), `heuristic` (the step and distance
//! bounds), `search` (the IDA* and the tie-break), and here the planner that runs the stages.

use std::time::{Duration, Instant};

use crate::bounds::lower_bounds;
use crate::plan::Action;
use crate::planner::{
    Certificate, Optimality, PlanFailure, PlanOptions, PlanStats, Planned, Planner,
};
use crate::planners::ms_mcts::{MsMcts, MsMctsConfig};
use crate::scene::Scene;

mod candidates;
mod cost;
mod feedback;
mod heuristic;
mod rules;
mod search;
#[cfg(test)]
mod tests;

pub use candidates::{Candidates, OptimalParams};
pub use cost::{Cost, PlanCost, move_lower_bound, plan_cost};
pub use feedback::min_fvs;
pub use rules::{Key, MAX_SEARCH_OBJECTS};
pub use search::{Mode, SearchResult, search};

/// Iterations `ms-mcts-fvs` gets for the upper bound on a scene with boxes when the options
/// set no iteration budget (the search itself then runs on the options' budget).
const FVS_ITERATIONS_WITH_BOXES: u64 = 100_000;

/// The planner `optimal`.
#[derive(Debug, Clone)]
pub struct Optimal {
    name: String,
    params: OptimalParams,
    fine: Option<OptimalParams>,
}

impl Optimal {
    /// The planner with the given (coarse) candidate layout, and the fine layout
    /// [`OptimalParams::fine`] for the second search.
    pub fn new(name: impl Into<String>, params: OptimalParams) -> Self {
        Optimal {
            name: name.into(),
            params,
            fine: Some(OptimalParams::fine()),
        }
    }

    /// The same planner with another layout for the second search (`None`: no second search).
    pub fn with_fine(mut self, fine: Option<OptimalParams>) -> Self {
        self.fine = fine;
        self
    }
}

impl Planner for Optimal {
    fn name(&self) -> &str {
        &self.name
    }

    fn plan(
        &self,
        scene: &Scene,
        options: &PlanOptions,
        seed: u64,
    ) -> Result<Planned, PlanFailure> {
        let started = Instant::now();
        let fvs = MsMcts::new("ms-mcts-fvs", MsMctsConfig::fvs());
        let mut first = PlanOptions {
            anytime: false,
            ..options.clone()
        };
        if scene.has_boxes() {
            // On a scene with boxes the `ms-mcts-fvs` plan is only a help (it may find none):
            // it gets a quarter of the budget, and a bounded one when there is none.
            first.time_limit = options.time_limit.map(|t| t / 4);
            first.iterations = Some(
                options
                    .iterations
                    .map_or(FVS_ITERATIONS_WITH_BOXES, |n| n / 4),
            );
        }
        let upper = match fvs.plan(scene, &first, seed) {
            // On a scene with boxes the upper bound is the `ms-mcts-fvs` plan only when the
            // judge accepts it; otherwise the search runs without one.
            Ok(p)
                if scene.has_boxes() && crate::validate::check_plan(scene, &p.actions).is_err() =>
            {
                None
            }
            Ok(p) => Some(p),
            Err(PlanFailure::Budget(_)) => None,
            Err(PlanFailure::Unsupported(_)) if scene.has_boxes() => None,
            Err(e) => return Err(e),
        };
        let tight = lower_bounds(scene).steps_tight;
        let mut stats = PlanStats::default();
        if let Some(p) = &upper {
            stats.iterations = p.stats.iterations;
            stats.searches = p.stats.searches;
        }
        let finish = |actions: Vec<Action>, cert: Certificate, mut stats: PlanStats| {
            stats.elapsed = started.elapsed();
            stats.optimality = Some(cert);
            Ok(Planned { actions, stats })
        };
        let upper_cost = upper.as_ref().map(|p| plan_cost(scene, &p.actions));
        // Without a search (too many objects, or no time left to build the candidate set):
        // the `ms-mcts-fvs` plan as found, proven only when it meets the tight bound.
        let unsearched = |upper: Option<Planned>, stats: PlanStats| {
            let Some(p) = upper else {
                return Err(PlanFailure::Budget("no plan found".into()));
            };
            let level = if p.actions.len() <= tight {
                Optimality::Proven
            } else {
                Optimality::BestFound
            };
            let cert = Certificate {
                level,
                bound: tight,
                distance_settled: false,
                candidates: "coarse",
            };
            finish(p.actions, cert, stats)
        };
        if scene.len() > MAX_SEARCH_OBJECTS {
            return unsearched(upper, stats);
        }
        // The searches stop a little before the deadline, to leave time to answer.
        let search_deadline = options
            .time_limit
            .map(|t| started + t.mul_f64(0.98).saturating_sub(Duration::from_millis(5)));
        let mut nodes = 0u64;
        // The node budget is shared by the searches.
        let budget = |nodes: u64| PlanOptions {
            iterations: options.iterations.map(|n| n.saturating_sub(nodes)),
            ..options.clone()
        };
        let spent = |nodes: u64| {
            options.cancelled()
                || options.iterations.is_some_and(|n| nodes >= n)
                || search_deadline.is_some_and(|d| Instant::now() >= d)
        };
        // Building a candidate set asks the deadline too (the fine set of 16 objects takes
        // about 0.7 s, much longer on a loaded machine).
        let mut out_of_time = || spent(0);
        // 1. The fewest steps over the coarse set.
        let Some(mut cand) = Candidates::new_until(scene, &self.params, &mut out_of_time) else {
            return unsearched(upper, stats);
        };
        // On a scene with boxes the names say that a box's candidates are poses: its candidate
        // positions times the buffer angles of docs/MODEL.md, *Movable boxes*.
        let boxes = scene.has_boxes();
        let mut set = if boxes { "coarse-poses" } else { "coarse" };
        let result = search(
            scene,
            &cand,
            upper_cost,
            options,
            search_deadline,
            Mode::Steps,
        );
        nodes += result.nodes;
        let all_plans = tight.max(result.root);
        let (mut lower, mut settled) = (result.lower, result.steps_settled);
        let mut plan = match (result.actions, upper) {
            (Some(a), _) => a,
            (None, Some(p)) => p.actions,
            (None, None) => {
                return Err(PlanFailure::Budget(format!(
                    "no plan found; none has fewer than {} steps",
                    result.lower
                )));
            }
        };
        // 2. Not proven for every plan: again below the same length over the fine set (a
        // superset), when the budget allows. Its certificate replaces the coarse one only when
        // that search ends (it then settles the fewest steps over the fine set).
        if plan.len() > all_plans
            && settled
            && !spent(nodes)
            && let Some(fine) = &self.fine
            && let Some(coarse) = Candidates::new_until(scene, &self.params, &mut out_of_time)
            && let Some(extra) = Candidates::new_until(scene, fine, &mut out_of_time)
        {
            let more = coarse.extended(extra);
            let known = plan_cost(scene, &plan);
            let r = search(
                scene,
                &more,
                Some(known),
                &budget(nodes),
                search_deadline,
                Mode::Steps,
            );
            nodes += r.nodes;
            if r.steps_settled {
                if let Some(a) = r.actions {
                    plan = a;
                }
                lower = r.lower;
                cand = more;
                set = if boxes { "fine-poses" } else { "fine" };
            }
        }
        // 3. The tie-break at the fewest steps, over the set that settled them.
        let mut distance_settled = false;
        if settled && !spent(nodes) {
            let known = plan_cost(scene, &plan);
            let r = search(
                scene,
                &cand,
                Some(known),
                &budget(nodes),
                search_deadline,
                Mode::TieBreak,
            );
            nodes += r.nodes;
            distance_settled = r.distance_settled;
            if let Some(a) = r.actions {
                plan = a;
            }
        }
        settled = settled && lower >= plan.len();
        stats.iterations += nodes;
        let steps = plan.len();
        let level = if steps <= all_plans {
            Optimality::Proven
        } else if settled {
            Optimality::ProvenOnCandidates
        } else {
            Optimality::BestFound
        };
        let bound = match level {
            Optimality::Proven => all_plans,
            _ => lower.max(all_plans).min(steps),
        };
        let cert = Certificate {
            level,
            bound,
            distance_settled,
            candidates: set,
        };
        finish(plan, cert, stats)
    }
}
