//! `msmcts demo` (also `msmcts` alone): plans an embedded hard instance of the paper's suite
//! with the default planner and prints the plan beside its lower bounds.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rearrangement::plan::{Action, Metrics};
use rearrangement::registry::DEFAULT_PLANNER;
use rearrangement::scene::Scene;
use rearrangement::validate::lower_bounds;

use crate::error::{self, CliError};
use crate::plan::{Outcome, options, plan_checked};

/// A hard (8-object) instance of the paper's suite whose plan needs buffers: no monotone order
/// exists (8 objects off their goal, tight step bound 11). Generated as instance 1 of
/// `msmcts generate --objects 8 --seed 0 --count 2 --out DIR`.
pub const DEMO_INSTANCE: &str = include_str!("demo_instance.json");

/// The generated name of [`DEMO_INSTANCE`].
pub const DEMO_NAME: &str = "paper-n8-s0-1";

/// Options of `msmcts demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Also draw the plan step by step as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Seed of the planner's random choices.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Wall-clock budget in seconds.
    #[arg(long, default_value_t = 60.0)]
    pub time_limit: f64,
}

/// The demo plans with the paper's algorithm (docs/MODEL.md, *Command line*).
pub const DEMO_PLANNER: &str = "ms-mcts";

/// The embedded demo scene.
pub fn demo_scene() -> Result<Scene, CliError> {
    Scene::from_json(DEMO_INSTANCE)
        .map_err(|e| CliError::usage(format!("embedded demo instance: {e}")))
}

/// Runs `msmcts demo`.
pub fn run(args: &DemoArgs) -> Result<ExitCode, CliError> {
    let scene = demo_scene()?;
    let planner = error::planner(DEMO_PLANNER)?;
    let options = options(args.time_limit, None, false)?;
    error::print(&format!(
        "msmcts demo: {DEMO_NAME}, {} objects in a {} x {} shelf, planner {DEMO_PLANNER}, seed {}\n",
        scene.len(),
        scene.width,
        scene.depth,
        args.seed
    ));
    match plan_checked(planner, &scene, &options, args.seed) {
        Outcome::Failed { reason } => {
            eprintln!("{reason}");
            Ok(ExitCode::from(1))
        }
        Outcome::Solved {
            actions, metrics, ..
        } => {
            error::print(&report(&scene, &actions, &metrics));
            // The paper's planner first, then the project's default beside it.
            if DEFAULT_PLANNER != DEMO_PLANNER
                && let Outcome::Solved { metrics: best, .. } = plan_checked(
                    error::planner(DEFAULT_PLANNER)?,
                    &scene,
                    &options,
                    args.seed,
                )
            {
                error::print(&format!(
                    "\n{DEFAULT_PLANNER} (the default of `msmcts plan`) on the same scene: {} steps, \
                     relocation {:.3}, gripper {:.3}, {:.3}s (`msmcts plan --planner {DEFAULT_PLANNER}`)\n",
                    best.steps,
                    best.relocation_distance,
                    best.gripper_distance,
                    best.planning_time_s.unwrap_or(0.0)
                ));
            }
            if let Some(path) = &args.svg {
                error::write_text(
                    path,
                    &rearrangement::render::storyboard_svg(&scene, &actions),
                )?;
                error::print(&format!("storyboard written to {}\n", path.display()));
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The plan table (step, object, from, to, distance) and the metrics beside their bounds.
pub fn report(scene: &Scene, actions: &[Action], metrics: &Metrics) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let id_width = scene
        .ids
        .iter()
        .map(|id| id.len())
        .max()
        .unwrap_or(0)
        .max(6);
    let _ = writeln!(
        s,
        "\n{:>4}  {:<id_width$}  {:>16}  {:>16}  {:>8}",
        "step", "object", "from", "to", "distance"
    );
    for (k, a) in actions.iter().enumerate() {
        let id = scene.ids.get(a.object).map(String::as_str).unwrap_or("?");
        let buffer = if (a.to - scene.goals[a.object]).length() > 1e-4 {
            "  (buffer)"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "{:>4}  {:<id_width$}  {:>16}  {:>16}  {:>8.3}{buffer}",
            k + 1,
            id,
            format!("({:.3}, {:.3})", a.from.x, a.from.y),
            format!("({:.3}, {:.3})", a.to.x, a.to.y),
            a.distance()
        );
    }
    let tight = metrics
        .lower_bound_steps_tight
        .unwrap_or_else(|| lower_bounds(scene).steps_tight);
    let _ = writeln!(
        s,
        "\n{:<22} {:>10}  {:>12}  {:>14}",
        "metric", "plan", "lower bound", "tight bound"
    );
    let _ = writeln!(
        s,
        "{:<22} {:>10}  {:>12}  {:>14}",
        "steps", metrics.steps, metrics.lower_bound_steps, tight
    );
    let _ = writeln!(
        s,
        "{:<22} {:>10.3}  {:>12.3}",
        "relocation distance", metrics.relocation_distance, metrics.lower_bound_relocation
    );
    let _ = writeln!(
        s,
        "{:<22} {:>10.3}",
        "gripper distance", metrics.gripper_distance
    );
    if let Some(t) = metrics.planning_time_s {
        let _ = writeln!(s, "{:<22} {:>9.3}s", "planning time", t);
    }
    if metrics.steps == tight {
        let _ = writeln!(
            s,
            "\noptimal in steps: {} steps meets the tight lower bound, no plan has fewer.",
            metrics.steps
        );
    } else {
        let _ = writeln!(
            s,
            "\n{} steps, {} above the tight lower bound of {tight}.",
            metrics.steps,
            metrics.steps.saturating_sub(tight)
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use rearrangement::geometry::Point;
    use rearrangement::validate::validate;

    #[test]
    fn the_embedded_instance_is_hard_and_non_monotone() {
        let scene = demo_scene().expect("the demo instance is valid");
        assert_eq!(scene.len(), 8);
        let b = lower_bounds(&scene);
        assert!(
            b.steps_tight > b.steps,
            "no monotone plan: buffers are needed"
        );
    }

    #[test]
    fn report_says_optimal_in_steps_at_the_tight_bound() {
        // The hand plan of the two-disc swap (docs/MODEL.md, *File formats*): 3 steps, and no
        // 2-step plan exists.
        let scene = Scene::from_json(
            r#"{"workspace": {"width": 20.0, "depth": 20.0},
                "robot": {"home": [10.0, -2.0], "path_width": 4.0}, "object_radius": 1.0,
                "objects": [{"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
                            {"id": "b", "start": [15.0, 5.0], "goal": [5.0, 15.0], "radius": 0.9}]}"#,
        )
        .expect("scene");
        let p = Point::new;
        let actions = [
            Action::new(0, p(5.0, 5.0), p(2.0, 8.0)),
            Action::new(1, p(15.0, 5.0), p(5.0, 15.0)),
            Action::new(0, p(2.0, 8.0), p(15.0, 15.0)),
        ];
        let mut m = validate(&scene, &actions).expect("the hand plan of the swap is valid");
        m.lower_bound_steps_tight = Some(lower_bounds(&scene).steps_tight);
        let text = report(&scene, &actions, &m);
        assert!(text.contains("optimal in steps"), "{text}");
        assert!(text.contains("(buffer)"), "{text}");
        assert!(text.contains("33.150"), "relocation 33.1496: {text}");
    }
}
