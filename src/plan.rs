//! `msmcts plan`: plans one instance, checks the plan with the validator and writes it
//! (SPEC sections 5 and 8).
//!
//! The planner runs in a worker thread; the main thread enforces the deadline as a backstop, so
//! the process exits within `--time-limit + 1` seconds even if a planner overruns.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

use clap::Args;
use rearrangement::plan::{Action, Metrics, PlanFile};
use rearrangement::planner::{Certificate, PlanOptions, Planner};
use rearrangement::registry::DEFAULT_PLANNER;
use rearrangement::scene::Scene;
use rearrangement::validate::validate;

use crate::error::{self, CliError};

/// How long after the time limit the main thread waits for the worker before giving up.
const GRACE: Duration = Duration::from_millis(500);

/// Reason written when the backstop fires.
pub const TIME_LIMIT_REACHED: &str = "time limit reached";

/// Options of `msmcts plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The instance file (SPEC section 5).
    pub instance: PathBuf,
    /// Planner name; an unknown name is answered with the list of known ones.
    #[arg(long, default_value = DEFAULT_PLANNER)]
    pub planner: String,
    /// Seed of the planner's random choices.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Wall-clock budget in seconds; the process exits within this plus one second.
    #[arg(long, default_value_t = 60.0)]
    pub time_limit: f64,
    /// Total search iterations: a machine-independent budget (same seed, same plan).
    #[arg(long)]
    pub iterations: Option<u64>,
    /// Keep improving the plan until the budget ends, then return the best one.
    #[arg(long)]
    pub anytime: bool,
    /// Write the plan here instead of stdout.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Also draw the plan step by step (or the scene, when unsolved) as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

/// What came out of a checked planning call.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// A plan that the validator accepted, with its metrics (planning time and bounds filled).
    Solved {
        /// The actions, in order.
        actions: Vec<Action>,
        /// Metrics of SPEC section 4.
        metrics: Metrics,
        /// What a certifying planner proved about the plan's steps.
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
                actions, metrics, ..
            } => Outcome::Solved {
                actions,
                metrics,
                optimality: planned.stats.optimality,
            },
            failed => failed,
        },
    }
}

/// Validates a planner's actions and completes their metrics. An invalid plan becomes a failure
/// whose reason says it is a planner bug; the caller reports it on stderr.
pub fn check(scene: &Scene, planner: &str, actions: Vec<Action>, elapsed: Duration) -> Outcome {
    match validate(scene, &actions) {
        Ok(mut metrics) => {
            metrics.planning_time_s = Some(elapsed.as_secs_f64());
            Outcome::Solved {
                actions,
                metrics,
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

/// The plan options of the command-line flags.
pub fn options(
    time_limit_s: f64,
    iterations: Option<u64>,
    anytime: bool,
) -> Result<PlanOptions, CliError> {
    Ok(PlanOptions {
        time_limit: Some(error::time_limit(time_limit_s)?),
        iterations,
        anytime,
        cancel: None,
    })
}

/// Runs `msmcts plan`.
pub fn run(args: &PlanArgs) -> Result<ExitCode, CliError> {
    let planner = error::planner(&args.planner)?;
    let options = options(args.time_limit, args.iterations, args.anytime)?;
    let scene = error::load_scene(&args.instance)?;
    let name = planner.name().to_string();
    let outcome = plan_checked(planner, &scene, &options, args.seed);
    let (file, svg, code) = match &outcome {
        Outcome::Solved {
            actions,
            metrics,
            optimality,
        } => (
            PlanFile::solved(&scene, actions, *metrics, &name).with_certificate(*optimality),
            args.svg
                .as_ref()
                .map(|_| rearrangement::render::storyboard_svg(&scene, actions)),
            ExitCode::SUCCESS,
        ),
        Outcome::Failed { reason } => {
            eprintln!("{reason}");
            (
                PlanFile::unsolved(reason, &name),
                args.svg
                    .as_ref()
                    .map(|_| rearrangement::render::scene_svg(&scene)),
                ExitCode::from(1),
            )
        }
    };
    if let (Some(path), Some(svg)) = (&args.svg, svg) {
        error::write_text(path, &svg)?;
    }
    let json = file.to_json();
    match &args.output {
        Some(path) => error::write_text(path, &format!("{json}\n"))?,
        None => error::print(&format!("{json}\n")),
    }
    Ok(code)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rearrangement::geometry::Point;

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
        let bad = vec![Action {
            object: 0,
            from: Point::new(5.0, 5.0),
            to: Point::new(15.0, 15.0),
        }];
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
            Action {
                object: 0,
                from: p(5.0, 5.0),
                to: p(2.0, 8.0),
            },
            Action {
                object: 1,
                from: p(15.0, 5.0),
                to: p(5.0, 15.0),
            },
            Action {
                object: 0,
                from: p(2.0, 8.0),
                to: p(15.0, 15.0),
            },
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
        ) -> Result<rearrangement::planner::Planned, rearrangement::planner::PlanFailure> {
            std::thread::sleep(Duration::from_secs(5));
            Err(rearrangement::planner::PlanFailure::Budget("slept".into()))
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
