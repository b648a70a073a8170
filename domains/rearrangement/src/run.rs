//! Running a planner the way the command line and the Python binding do: in a worker thread,
//! under a deadline with a backstop, with its plan checked by the validator before anyone sees
//! it, and written as a plan file (docs/MODEL.md, *File formats*).
//!
//! The planner runs in a worker thread; the calling thread enforces the deadline as a backstop,
//! so a call returns within the time limit plus [`GRACE`] even if a planner overruns.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

use crate::execution::{Execution, execute};
use crate::plan::{Action, Metrics, PlanFile};
use crate::planner::{Certificate, PlanFailure, PlanOptions, Planner};
use crate::scene::Scene;
use crate::validate::validate_with_motions;

/// How long after the time limit the main thread waits for the worker before giving up.
pub const GRACE: Duration = Duration::from_millis(500);

/// Reason written when the backstop fires.
pub const TIME_LIMIT_REACHED: &str = "time limit reached";

/// What came out of a checked planning call.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// A plan that the validator accepted, with its metrics (planning time and bounds filled).
    Solved {
        /// The actions, in order.
        actions: Vec<Action>,
        /// Metrics of docs/MODEL.md, *Metrics and lower bounds*, with the executed gripper
        /// distance.
        metrics: Metrics,
        /// How each action is executed (minimal retrieval), checked by the validator.
        executions: Vec<Execution>,
        /// What a certifying planner (`optimal`) proved about the plan's steps.
        optimality: Option<Certificate>,
    },
    /// No plan: the planner's reason, the time limit, or an invalid plan (a planner bug).
    Failed {
        /// Why, in one line.
        reason: String,
    },
}

/// Runs `planner` on `scene` in a worker thread, stops waiting at the time limit (plus a short
/// grace), and validates what comes back. An invalid plan is turned into a failure (see
/// [`check`]): it is never passed on as solved.
pub fn plan_checked(
    planner: Box<dyn Planner>,
    scene: &Scene,
    options: &PlanOptions,
    seed: u64,
) -> Outcome {
    let name = planner.name().to_string();
    // An instance the obstacles make unsolvable is answered at once, whatever the planner.
    if let Some(reason) = scene.obstacle_infeasibility() {
        return Outcome::Failed {
            reason: PlanFailure::Unsolvable(reason).to_string(),
        };
    }
    let (tx, rx) = mpsc::channel();
    let worker_scene = scene.clone();
    // The worker gets a cancel flag of its own (chained to the caller's through `options`), so
    // that a planner that overruns the deadline is told to stop instead of running on.
    let cancel = options
        .cancel
        .clone()
        .unwrap_or_else(|| Arc::new(AtomicBool::new(false)));
    let worker_options = PlanOptions {
        cancel: Some(Arc::clone(&cancel)),
        ..options.clone()
    };
    let spawned = std::thread::Builder::new()
        .name(format!("planner {name}"))
        .stack_size(64 << 20)
        .spawn(move || {
            let t0 = Instant::now();
            let result = planner.plan(&worker_scene, &worker_options, seed);
            // The receiver may have given up already; nothing to do then.
            let _ = tx.send((result, t0.elapsed()));
        });
    if let Err(e) = spawned {
        return Outcome::Failed {
            reason: format!("cannot start the planner thread: {e}"),
        };
    }
    let received = match options.time_limit {
        Some(limit) => rx.recv_timeout(limit + GRACE).map_err(|e| match e {
            mpsc::RecvTimeoutError::Timeout => TIME_LIMIT_REACHED.to_string(),
            mpsc::RecvTimeoutError::Disconnected => format!("planner {name} crashed"),
        }),
        None => rx.recv().map_err(|_| format!("planner {name} crashed")),
    };
    let (result, elapsed) = match received {
        Ok(r) => r,
        Err(reason) => {
            cancel.store(true, Ordering::Relaxed);
            return Outcome::Failed { reason };
        }
    };
    match result {
        Err(failure) => Outcome::Failed {
            reason: failure.to_string(),
        },
        Ok(planned) => match check(scene, &name, planned.actions, elapsed) {
            Outcome::Solved {
                actions,
                metrics,
                executions,
                ..
            } => Outcome::Solved {
                actions,
                metrics,
                executions,
                optimality: planned.stats.optimality,
            },
            failed => failed,
        },
    }
}

/// Validates a planner's actions, annotates them with their execution (minimal retrieval,
/// [`execute`]), validates them again with their reaches and waypoints, and completes their
/// metrics. An invalid plan becomes a failure whose reason says it is a planner bug; the caller
/// reports it on stderr.
pub fn check(scene: &Scene, planner: &str, actions: Vec<Action>, elapsed: Duration) -> Outcome {
    // One pass of the judge (its tight bound is a search): the rules of every action, then its
    // execution's.
    let executions = execute(scene, &actions);
    let motions: Vec<_> = executions.iter().map(Execution::motion).collect();
    match validate_with_motions(scene, &actions, &motions) {
        Ok(mut metrics) => {
            metrics.planning_time_s = Some(elapsed.as_secs_f64());
            Outcome::Solved {
                actions,
                metrics,
                executions,
                optimality: None,
            }
        }
        Err(v) => {
            let reason = format!(
                "planner {planner} returned an invalid plan (a bug): step {}: {}: {}",
                v.step,
                v.rule.as_str(),
                v.message
            );
            Outcome::Failed { reason }
        }
    }
}

impl Outcome {
    /// The plan file of this outcome (docs/MODEL.md, *File formats*): what `msmcts plan` writes
    /// and what the Python binding returns, for the planner called `planner`.
    pub fn plan_file(&self, scene: &Scene, planner: &str) -> PlanFile {
        match self {
            Outcome::Solved {
                actions,
                metrics,
                executions,
                optimality,
            } => PlanFile::solved(scene, actions, *metrics, planner)
                .with_executions(executions)
                .with_certificate(*optimality),
            Outcome::Failed { reason } => PlanFile::unsolved(reason, planner),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Point;

    fn spec_scene() -> Scene {
        Scene::from_json(
            r#"{"workspace": {"width": 20.0, "depth": 20.0},
                "robot": {"home": [10.0, -2.0], "path_width": 4.0}, "object_radius": 1.0,
                "objects": [{"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
                            {"id": "b", "start": [15.0, 5.0], "goal": [5.0, 15.0], "radius": 0.9}]}"#,
        )
        .expect("scene")
    }

    #[test]
    fn an_invalid_plan_is_never_solved() {
        let scene = spec_scene();
        // Placing a at its goal first sweeps through b.
        let bad = vec![Action::new(0, Point::new(5.0, 5.0), Point::new(15.0, 15.0))];
        match check(&scene, "buggy", bad, Duration::from_millis(5)) {
            Outcome::Failed { reason } => {
                assert!(
                    reason.contains("buggy") && reason.contains("invalid plan"),
                    "{reason}"
                );
                assert!(reason.contains("place-tunnel"), "{reason}");
            }
            other => panic!("an invalid plan came out as {other:?}"),
        }
    }

    #[test]
    fn a_valid_plan_gets_its_time_and_bounds() {
        let scene = spec_scene();
        let p = Point::new;
        let plan = vec![
            Action::new(0, p(5.0, 5.0), p(2.0, 8.0)),
            Action::new(1, p(15.0, 5.0), p(5.0, 15.0)),
            Action::new(0, p(2.0, 8.0), p(15.0, 15.0)),
        ];
        match check(&scene, "p", plan, Duration::from_millis(250)) {
            Outcome::Solved { metrics, .. } => {
                assert_eq!(metrics.steps, 3);
                assert_eq!(metrics.planning_time_s, Some(0.25));
                assert_eq!(metrics.lower_bound_steps, 2);
                assert_eq!(metrics.lower_bound_steps_tight, Some(3));
            }
            other => panic!("{other:?}"),
        }
    }

    /// A planner that ignores its time limit.
    struct Sleepy;

    impl Planner for Sleepy {
        fn name(&self) -> &str {
            "sleepy"
        }
        fn plan(
            &self,
            _: &Scene,
            _: &PlanOptions,
            _: u64,
        ) -> Result<crate::planner::Planned, crate::planner::PlanFailure> {
            std::thread::sleep(Duration::from_secs(5));
            Err(crate::planner::PlanFailure::Budget("slept".into()))
        }
    }

    #[test]
    fn the_deadline_is_enforced_when_a_planner_overruns() {
        let options = PlanOptions {
            time_limit: Some(Duration::from_millis(200)),
            iterations: None,
            anytime: false,
            cancel: None,
        };
        let t0 = Instant::now();
        let outcome = plan_checked(Box::new(Sleepy), &spec_scene(), &options, 0);
        assert!(t0.elapsed() < Duration::from_secs(1), "{:?}", t0.elapsed());
        assert_eq!(
            outcome,
            Outcome::Failed {
                reason: TIME_LIMIT_REACHED.to_string()
            }
        );
    }
}
