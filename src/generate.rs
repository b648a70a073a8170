//! `msmcts generate`: instances of the paper's suite (docs/MODEL.md, *The benchmark suite*).
//! Instance `i` of object count `n` depends only on `(seed, n, i)`, so these are exactly the
//! instances `msmcts bench --seed S` uses.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rearrangement::generate::{
    SuiteParams, instance_name, obstacle_instance_name, try_instance, try_instance_with_obstacles,
};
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
    /// Add this many static obstacles to each instance (same objects; files
    /// `paper-n<N>-s<S>-k<K>-<i>.json`).
    #[arg(long)]
    pub obstacles: Option<usize>,
}

/// Largest `--obstacles`.
pub const MAX_OBSTACLES: usize = 100;

/// Checks an obstacle count.
pub fn check_obstacles(k: Option<usize>) -> Result<(), CliError> {
    match k {
        Some(k) if k > MAX_OBSTACLES => Err(CliError::usage(format!(
            "--obstacles: must be at most {MAX_OBSTACLES}, got {k}"
        ))),
        _ => Ok(()),
    }
}

/// Instance `i` of a suite with `k` obstacles (when given) and its file stem; says on stderr
/// when the instance got fewer obstacles than asked for.
pub fn with_obstacles(
    params: &SuiteParams,
    objects: usize,
    seed: u64,
    i: usize,
    k: Option<usize>,
    stem: &str,
) -> Result<Scene, CliError> {
    let Some(k) = k else {
        return try_instance(params, objects, seed, i)
            .map_err(|e| CliError::usage(format!("--objects: {e}")));
    };
    let scene = try_instance_with_obstacles(params, objects, seed, i, k)
        .map_err(|e| CliError::usage(format!("--objects: {e}")))?;
    if scene.obstacles().len() < k {
        eprintln!(
            "note: {stem}: {} of {k} obstacles (no room for more in {} draws)",
            scene.obstacles().len(),
            rearrangement::generate::OBSTACLE_TRIES
        );
    }
    Ok(scene)
}

/// The file stem of instance `i` (with `k` obstacles when given).
pub fn stem(objects: usize, seed: u64, i: usize, k: Option<usize>) -> String {
    match k {
        Some(k) => obstacle_instance_name(objects, seed, k, i),
        None => instance_name(objects, seed, i),
    }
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

/// Runs `msmcts generate`.
pub fn run(args: &GenerateArgs) -> Result<ExitCode, CliError> {
    check_objects("--objects", args.objects)?;
    check_obstacles(args.obstacles)?;
    let params = SuiteParams::paper();
    let k = args.obstacles;
    match &args.out {
        None => {
            if args.count != 1 {
                return Err(CliError::usage(format!(
                    "--count: {} instances need --out DIR (stdout takes one)",
                    args.count
                )));
            }
            let name = stem(args.objects, args.seed, 0, k);
            let scene = with_obstacles(&params, args.objects, args.seed, 0, k, &name)?;
            error::print(&format!("{}\n", scene.to_instance().to_json()));
        }
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .map_err(|e| CliError::io(dir, "create the directory", &e))?;
            for i in 0..args.count {
                let name = stem(args.objects, args.seed, i, k);
                let scene = with_obstacles(&params, args.objects, args.seed, i, k, &name)?;
                let path = dir.join(format!("{name}.json"));
                error::write_text(&path, &format!("{}\n", scene.to_instance().to_json()))?;
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
