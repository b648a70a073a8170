//! `msmcts generate`: instances of the paper's suite (docs/MODEL.md, *The benchmark suite*).
//! Instance `i` of object count `n` depends only on `(seed, n, i)`, so these are exactly the
//! instances `msmcts bench --seed S` uses.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rearrangement::generate::{SuiteParams, instance_name, try_instance};
use rearrangement::scene::Scene;

use crate::error::{self, CliError};

/// Largest object count `generate` and `bench` accept (a sanity bound on memory; the paper's
/// 20 x 20 floor itself holds about 20 discs, and the generator says so beyond that).
pub const MAX_OBJECTS: usize = 1000;

/// Options of `msmcts generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Number of objects per instance (the paper: 4 to 8).
    #[arg(long)]
    pub objects: usize,
    /// Seed of the suite.
    #[arg(long)]
    pub seed: u64,
    /// Number of instances (more than one needs --out).
    #[arg(long, default_value_t = 1)]
    pub count: usize,
    /// Directory to write `paper-n<N>-s<S>-<i>.json` into (created if missing).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Checks an object count for the paper's generator.
pub fn check_objects(flag: &str, n: usize) -> Result<(), CliError> {
    if n == 0 || n > MAX_OBJECTS {
        return Err(CliError::usage(format!(
            "{flag}: must be between 1 and {MAX_OBJECTS}, got {n}"
        )));
    }
    Ok(())
}

/// Instance `i` of the paper's suite, or why it cannot be made (bad usage).
pub fn paper(objects: usize, seed: u64, i: usize) -> Result<Scene, CliError> {
    try_instance(&SuiteParams::paper(), objects, seed, i)
        .map_err(|e| CliError::usage(format!("--objects: {e}")))
}

/// Runs `msmcts generate`.
pub fn run(args: &GenerateArgs) -> Result<ExitCode, CliError> {
    check_objects("--objects", args.objects)?;
    match &args.out {
        None => {
            if args.count != 1 {
                return Err(CliError::usage(format!(
                    "--count: {} instances need --out DIR (stdout takes one)",
                    args.count
                )));
            }
            let scene = paper(args.objects, args.seed, 0)?;
            error::print(&format!("{}\n", scene.to_instance().to_json()));
        }
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .map_err(|e| CliError::io(dir, "create the directory", &e))?;
            for i in 0..args.count {
                let scene = paper(args.objects, args.seed, i)?;
                let path = dir.join(format!(
                    "{}.json",
                    instance_name(args.objects, args.seed, i)
                ));
                error::write_text(&path, &format!("{}\n", scene.to_instance().to_json()))?;
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
