//! `msmcts generate`: instances of the paper's suite, or of the scaled suite with `--scaled`
//! (docs/MODEL.md, *The benchmark suite*). Instance `i` of object count `n` depends only on
//! `(seed, n, i)` (and the density), so these are exactly the instances `msmcts bench --seed S`
//! (with `--scaling`, `msmcts bench --scaling --seed S`) uses.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rearrangement::generate::{
    SCALED_DENSITY, SuiteParams, suite_instance_name, try_instance, try_instance_with_boxes,
    try_instance_with_obstacles,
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
    /// Make this many objects of each instance movable boxes (same centres; files
    /// `paper-n<N>-s<S>[-k<K>]-b<B>-<i>.json`; docs/MODEL.md, Movable boxes).
    #[arg(long)]
    pub boxes: Option<usize>,
    /// The scaled suite instead of the paper's: a square floor of side max(20, sqrt(400 N /
    /// density)); files `scaled-n<N>-s<S>[-d<K>]-<i>.json`, the instances of `bench --scaling`.
    #[arg(long)]
    pub scaled: bool,
    /// Objects per 20 x 20 floor of the scaled suite (any positive number; 8 is the paper's
    /// hard level) [default: 6]; only with --scaled.
    #[arg(long, value_name = "K", allow_negative_numbers = true)]
    pub density: Option<f64>,
}

/// A generated suite: the paper's, or the scaled one at a density.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Suite {
    /// The paper's 20 x 20 floor.
    Paper,
    /// The scaled floor at this density (objects per 20 x 20).
    Scaled(f64),
}

impl Suite {
    /// The suite of `--scaled`/`--scaling` (`scaled`) and `--density` (`density`): a density
    /// without the scaled suite, or one that is not a positive number (or gives a floor larger
    /// than the instance format allows at `max_objects`), is bad usage naming `flag`.
    pub fn from_flags(
        scaled: bool,
        density: Option<f64>,
        flag: &str,
        max_objects: usize,
    ) -> Result<Suite, CliError> {
        match (scaled, density) {
            (false, None) => Ok(Suite::Paper),
            (false, Some(_)) => Err(CliError::usage(format!(
                "--density: only with {flag} (the paper's suite has a fixed 20 x 20 floor)"
            ))),
            (true, None) => Ok(Suite::Scaled(SCALED_DENSITY)),
            (true, Some(k)) => {
                if !(k.is_finite() && k > 0.0) {
                    return Err(CliError::usage(format!(
                        "--density: must be a positive number of objects per 20 x 20 floor, got {k}"
                    )));
                }
                let side = SuiteParams::scaled_density(max_objects, k).width;
                if !side.is_finite() || side > rearrangement::scene::MAX_MAGNITUDE {
                    return Err(CliError::usage(format!(
                        "--density: {k} gives {max_objects} objects a floor of side {side}, above {}",
                        rearrangement::scene::MAX_MAGNITUDE
                    )));
                }
                Ok(Suite::Scaled(k))
            }
        }
    }

    /// The suite's parameters at `objects` objects.
    pub fn params(self, objects: usize) -> SuiteParams {
        match self {
            Suite::Paper => SuiteParams::paper(),
            Suite::Scaled(k) => SuiteParams::scaled_density(objects, k),
        }
    }

    /// The density of a scaled suite, `None` for the paper's.
    pub fn density(self) -> Option<f64> {
        match self {
            Suite::Paper => None,
            Suite::Scaled(k) => Some(k),
        }
    }

    /// The file stem of instance `i` with `objects` objects, seed `seed` and `k` obstacles
    /// (when given): `paper-n<N>-s<S>[-k<K>]-<i>`, or `scaled-n<N>-s<S>[-d<D>][-k<K>]-<i>` where
    /// `-d<D>` appears when the density is not the default 6 (`D` printed as the shortest
    /// decimal, `8`, `7.5`).
    pub fn stem(self, objects: usize, seed: u64, i: usize, k: Option<usize>) -> String {
        self.stem_with_boxes(objects, seed, i, k, None)
    }

    /// [`Suite::stem`] with `b` boxes (when given): `-b<B>` after `-k<K>`.
    pub fn stem_with_boxes(
        self,
        objects: usize,
        seed: u64,
        i: usize,
        k: Option<usize>,
        b: Option<usize>,
    ) -> String {
        suite_instance_name(objects, seed, self.density(), k, b, i)
    }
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

/// Checks a box count against the object counts.
pub fn check_boxes(b: Option<usize>, counts: &[usize]) -> Result<(), CliError> {
    if let Some(b) = b
        && let Some(&n) = counts.iter().find(|&&n| b > n)
    {
        return Err(CliError::usage(format!(
            "--boxes: must be at most the number of objects, got {b} boxes for {n} objects"
        )));
    }
    Ok(())
}

/// Instance `i` of a suite with `k` obstacles and `b` boxes (when given) and its file stem;
/// says on stderr when the instance got fewer obstacles or boxes than asked for.
pub fn with_extras(
    params: &SuiteParams,
    objects: usize,
    seed: u64,
    i: usize,
    k: Option<usize>,
    b: Option<usize>,
    stem: &str,
) -> Result<Scene, CliError> {
    let Some(b) = b else {
        return with_obstacles(params, objects, seed, i, k, stem);
    };
    let made = try_instance_with_boxes(params, objects, seed, i, b, k)
        .map_err(|e| CliError::usage(format!("--objects: {e}")))?;
    let scene = made.scene;
    if !made.kept_discs.is_empty() {
        let ids: Vec<&str> = made
            .kept_discs
            .iter()
            .map(|&j| scene.ids[j].as_str())
            .collect();
        eprintln!(
            "note: {stem}: {} of {b} boxes ({} stayed discs: no valid draw in {} tries)",
            b - made.kept_discs.len(),
            ids.join(", "),
            rearrangement::generate::BOX_TRIES
        );
    }
    if let Some(k) = k
        && scene.obstacles().len() < k
    {
        eprintln!(
            "note: {stem}: {} of {k} obstacles (no room for more in {} draws)",
            scene.obstacles().len(),
            rearrangement::generate::OBSTACLE_TRIES
        );
    }
    Ok(scene)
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
    check_boxes(args.boxes, &[args.objects])?;
    let suite = Suite::from_flags(args.scaled, args.density, "--scaled", args.objects)?;
    let params = suite.params(args.objects);
    let k = args.obstacles;
    let b = args.boxes;
    match &args.out {
        None => {
            if args.count != 1 {
                return Err(CliError::usage(format!(
                    "--count: {} instances need --out DIR (stdout takes one)",
                    args.count
                )));
            }
            let name = suite.stem_with_boxes(args.objects, args.seed, 0, k, b);
            let scene = with_extras(&params, args.objects, args.seed, 0, k, b, &name)?;
            error::print(&format!("{}\n", scene.to_instance().to_json()));
        }
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .map_err(|e| CliError::io(dir, "create the directory", &e))?;
            for i in 0..args.count {
                let name = suite.stem_with_boxes(args.objects, args.seed, i, k, b);
                let scene = with_extras(&params, args.objects, args.seed, i, k, b, &name)?;
                let path = dir.join(format!("{name}.json"));
                error::write_text(&path, &format!("{}\n", scene.to_instance().to_json()))?;
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suite_names() {
        assert_eq!(Suite::Paper.stem(7, 42, 3, None), "paper-n7-s42-3");
        assert_eq!(Suite::Paper.stem(7, 42, 3, Some(2)), "paper-n7-s42-k2-3");
        assert_eq!(Suite::Scaled(6.0).stem(12, 0, 5, None), "scaled-n12-s0-5");
        assert_eq!(
            Suite::Scaled(6.0).stem(12, 0, 5, Some(3)),
            "scaled-n12-s0-k3-5"
        );
        assert_eq!(
            Suite::Scaled(8.0).stem(40, 1, 19, None),
            "scaled-n40-s1-d8-19"
        );
        assert_eq!(
            Suite::Scaled(7.5).stem(40, 1, 0, Some(4)),
            "scaled-n40-s1-d7.5-k4-0"
        );
    }

    #[test]
    fn density_flags() {
        let f = |scaled, d| Suite::from_flags(scaled, d, "--scaled", 60);
        assert_eq!(f(false, None), Ok(Suite::Paper));
        assert_eq!(f(true, None), Ok(Suite::Scaled(6.0)));
        assert_eq!(f(true, Some(8.0)), Ok(Suite::Scaled(8.0)));
        assert!(f(false, Some(8.0)).is_err_and(|e| e.0.contains("only with --scaled")));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-300] {
            assert!(
                f(true, Some(bad)).is_err_and(|e| e.0.starts_with("--density: ")),
                "{bad}"
            );
        }
    }
}
