//! `msmcts render`: a picture of the scene, or of a plan step by step (the plan is validated
//! first: an invalid plan is not drawn).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rearrangement::render::{scene_svg, storyboard_svg, storyboard_svg_with_reaches};
use rearrangement::validate::validate_with_motions;

use crate::error::{self, CliError};

/// Options of `msmcts render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The instance file (format: docs/MODEL.md, File formats).
    pub instance: PathBuf,
    /// A plan file to draw step by step; without it, the scene alone.
    pub plan: Option<PathBuf>,
    /// Where to write the SVG.
    #[arg(long)]
    pub svg: PathBuf,
}

/// Runs `msmcts render`.
pub fn run(args: &RenderArgs) -> Result<ExitCode, CliError> {
    let scene = error::load_scene(&args.instance)?;
    let svg = match &args.plan {
        None => scene_svg(&scene),
        Some(path) => {
            let plan = error::load_plan(path)?;
            plan.check_angles(&scene)
                .map_err(|e| CliError::input(path, &e))?;
            let actions = match plan.actions(&scene) {
                Ok(actions) => actions,
                Err(unknown) => {
                    eprintln!("{}: invalid plan: {unknown}", path.display());
                    return Ok(ExitCode::from(1));
                }
            };
            let motions = plan.motions();
            if let Err(v) = validate_with_motions(&scene, &actions, &motions) {
                eprintln!(
                    "{}: invalid plan: step {}: {}: {}",
                    path.display(),
                    v.step,
                    v.rule.as_str(),
                    v.message
                );
                return Ok(ExitCode::from(1));
            }
            // The plan's own reaches when it gives every one, else the planner's minimal
            // retrieval.
            let given: Option<Vec<f64>> = motions.iter().map(|m| m.reach).collect();
            match given {
                Some(reaches) if !actions.is_empty() => {
                    storyboard_svg_with_reaches(&scene, &actions, &reaches)
                }
                _ => storyboard_svg(&scene, &actions),
            }
        }
    };
    error::write_text(&args.svg, &svg)?;
    Ok(ExitCode::SUCCESS)
}
