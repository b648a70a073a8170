//! `msmcts plan`: plans one instance, checks the plan with the validator and writes it
//! (docs/MODEL.md, *File formats* and *Command line*).
//!
//! The planner runs in a worker thread ([`rearrangement::run::plan_checked`]); the main thread
//! enforces the deadline as a backstop, so the process exits within `--time-limit + 1` seconds
//! even if a planner overruns.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rearrangement::planner::PlanOptions;
use rearrangement::registry::DEFAULT_PLANNER;
pub use rearrangement::run::{Outcome, plan_checked};

use crate::error::{self, CliError};

/// Options of `msmcts plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The instance file (format: docs/MODEL.md, File formats).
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
    /// Search every MS-MCTS stage with N trees on N threads (the MS-MCTS family only; 1 to 64;
    /// the iterations are split evenly over the trees; same seed and same N, same plan).
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub threads: usize,
    /// Check tunnels and turns against the side and back walls (as if the instance said
    /// "check_walls": true).
    #[arg(long)]
    pub check_walls: bool,
    /// Write the plan here instead of stdout.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Also draw the plan step by step (or the scene, when unsolved) as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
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
    let planner = error::planner_with_threads(&args.planner, args.threads)?;
    let options = options(args.time_limit, args.iterations, args.anytime)?;
    let mut scene = error::load_scene(&args.instance)?;
    scene.check_walls |= args.check_walls;
    let name = planner.name().to_string();
    if let Some(reason) = planner.refuses(&scene) {
        return Err(CliError::usage(format!(
            "{}: --planner {name}: {reason}",
            args.instance.display()
        )));
    }
    let outcome = plan_checked(planner, &scene, &options, args.seed);
    let file = outcome.plan_file(&scene, &name);
    let (svg, code) = match &outcome {
        Outcome::Solved { actions, .. } => (
            args.svg
                .as_ref()
                .map(|_| rearrangement::render::storyboard_svg(&scene, actions)),
            ExitCode::SUCCESS,
        ),
        Outcome::Failed { reason } => {
            eprintln!("{reason}");
            (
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
        Some(path) => {
            error::write_text(path, &format!("{json}\n"))?;
            if let Outcome::Solved { .. } = &outcome {
                eprintln!("{}", summary(&name, &outcome));
            }
        }
        None => error::print(&format!("{json}\n")),
    }
    Ok(code)
}

/// The one line `msmcts plan --output FILE` writes on stderr for a plan found:
/// `<planner>: <steps> steps (tight bound <b>), <optimality or "solved">, <t> s` (the
/// certificate's level for a certifying planner such as `optimal`, else `solved`; the planning
/// time to the millisecond). Empty for a failure, whose reason is written instead.
pub fn summary(planner: &str, outcome: &Outcome) -> String {
    match outcome {
        Outcome::Solved {
            metrics,
            optimality,
            ..
        } => format!(
            "{planner}: {} steps (tight bound {}), {}, {:.3} s",
            metrics.steps,
            metrics
                .lower_bound_steps_tight
                .unwrap_or(metrics.lower_bound_steps),
            optimality.map_or("solved", |c| c.level.as_str()),
            metrics.planning_time_s.unwrap_or(0.0),
        ),
        Outcome::Failed { .. } => String::new(),
    }
}
