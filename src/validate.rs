//! `msmcts validate`: checks a plan against the rules of docs/MODEL.md, *Actions and plans*, and
//! prints its metrics.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rearrangement::validate::validate_plan_file;

use crate::error::{self, CliError};

/// Options of `msmcts validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// The instance file (format: docs/MODEL.md, File formats).
    pub instance: PathBuf,
    /// The plan file (format: docs/MODEL.md, File formats); extra keys are ignored.
    pub plan: PathBuf,
    /// Check tunnels and turns against the side and back walls (as if the instance said
    /// "check_walls": true).
    #[arg(long)]
    pub check_walls: bool,
}

/// Runs `msmcts validate`: exit 0 and the metrics when valid, exit 1 and the violation when a
/// rule is broken (an unknown object id included), exit 2 on bad input.
pub fn run(args: &ValidateArgs) -> Result<ExitCode, CliError> {
    let mut scene = error::load_scene(&args.instance)?;
    scene.check_walls |= args.check_walls;
    let plan = error::load_plan(&args.plan)?;
    plan.check_angles(&scene)
        .map_err(|e| CliError::input(&args.plan, &e))?;
    match validate_plan_file(&scene, &plan) {
        Ok(mut metrics) => {
            // The judge reports no planning time: it did not plan.
            metrics.planning_time_s = None;
            error::print(&format!("{}\n", to_json(&metrics)));
            Ok(ExitCode::SUCCESS)
        }
        Err(v) => {
            let report = ViolationReport {
                valid: false,
                step: v.step,
                rule: v.rule.as_str(),
                message: &v.message,
            };
            error::print(&format!("{}\n", to_json(&report)));
            eprintln!("{}", v.message);
            Ok(ExitCode::from(1))
        }
    }
}

/// `validate`'s answer to a broken rule, keys in the order of docs/MODEL.md, *File formats*.
#[derive(serde::Serialize)]
struct ViolationReport<'a> {
    valid: bool,
    step: usize,
    rule: &'a str,
    message: &'a str,
}

/// Pretty JSON of a value that always serialises (plain structs and `json!` values).
fn to_json<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_string_pretty(value).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}
