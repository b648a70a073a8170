//! `msmcts bench`: every planner on the paper's suite (or on a directory of instances), every plan
//! checked by the validator, and the paper's Table I in markdown (docs/MODEL.md, *The benchmark
//! suite* and *Command line*).
//!
//! Timing fidelity: each instance is planned and timed on one thread; `--jobs N` runs instances
//! in parallel on `N` worker threads, and the table says when timings were taken under that
//! load. `--threads T` gives every plan of the MS-MCTS family `T` search threads of its own
//! (scoped threads per stage search); when `N * T` exceeds the cores, a warning says that the
//! timings are taken under load, and the benchmark runs anyway (the plans do not depend on
//! it). Each instance's planner seed derives from `--seed` and the instance's index only, so
//! results do not depend on `--jobs`; they do depend on `--threads`.

mod report;
mod scaling;
mod shard;
pub mod stats;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use rearrangement::execution::{Execution, execute, totals};
use rearrangement::generate::{SCALED_DENSITY, case_seed, level_of};
use rearrangement::planner::{PlanOptions, Planner};
use rearrangement::registry::{BENCH_DEFAULT_PLANNERS, PLANNER_NAMES};
use rearrangement::scene::Scene;
use rearrangement::validate::{lower_bounds, validate_with_motions};

use self::shard::{MergeArgs, Settings, Shard};
use self::stats::{PlanFigures, Record};
use crate::error::{self, CliError};
use crate::generate::Suite;

/// How far past the time limit a plan may come back and still count as within the budget:
/// planners that stop at their deadline return a few milliseconds late.
pub const BUDGET_SLACK: Duration = Duration::from_millis(50);

/// Options of `msmcts bench`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct BenchArgs {
    /// `bench merge`.
    #[command(subcommand)]
    pub command: Option<BenchCommand>,
    /// Planners to compare, comma-separated, or `all` for every registered planner (default: the
    /// MS-MCTS family; the baselines `birrt-mrs` and `perts-cirs` run when named, since their
    /// failures take the whole budget).
    #[arg(long, value_delimiter = ',')]
    pub planners: Option<Vec<String>>,
    /// Instances per object count.
    #[arg(long, default_value_t = 80)]
    pub per_count: usize,
    /// Benchmark every *.json instance of this directory instead of a generated suite.
    #[arg(long, conflicts_with = "scaling")]
    pub instances: Option<PathBuf>,
    /// Wall-clock budget per instance in seconds (the paper: 60).
    #[arg(long, default_value_t = 10.0)]
    pub time_limit: f64,
    /// Seed of the suite and of the planners.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Instances planned in parallel (timings are then taken under load).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Search threads of each plan: every MS-MCTS stage is searched by N trees on N threads (the
    /// MS-MCTS family only; 1 to 64). --jobs times --threads should not exceed the cores.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub threads: usize,
    /// Write bench.json (the settings), instances.csv and summary.json (or scaling.csv and
    /// scaling.svg) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Object counts, comma-separated (default 4..=8; with --scaling 4..=16).
    #[arg(long, value_delimiter = ',')]
    pub objects: Option<Vec<usize>>,
    /// Sweep object counts on the scaled suite instead of the paper's table.
    #[arg(long)]
    pub scaling: bool,
    /// Search iterations per instance (a machine-independent budget), besides the time limit.
    #[arg(long)]
    pub iterations: Option<u64>,
    /// Add this many static obstacles to every generated instance (same objects as without).
    #[arg(long, conflicts_with = "instances")]
    pub obstacles: Option<usize>,
    /// Make this many objects of every generated instance movable boxes (same centres as
    /// without; docs/MODEL.md, Movable boxes).
    #[arg(long, conflicts_with = "instances")]
    pub boxes: Option<usize>,
    /// Objects per 20 x 20 floor of the scaled suite (any positive number; 8 is the paper's
    /// hard level) [default: 6]; only with --scaling.
    #[arg(long, value_name = "K", allow_negative_numbers = true)]
    pub density: Option<f64>,
    /// Plan only shard K of N: the instances whose index i (per object count, or in the sorted
    /// file list of --instances) has i mod N = K - 1, with the whole run's seeds; `bench merge`
    /// joins the shards.
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    /// Check tunnels and turns against the side and back walls in every instance (as if each said
    /// "check_walls": true; instances that become unsolvable count as failures).
    #[arg(long)]
    pub check_walls: bool,
    /// Keep improving every plan until its time limit (or, with --iterations, its iteration
    /// budget) ends, as `plan --anytime` does: each instance then takes its whole budget.
    #[arg(long)]
    pub anytime: bool,
}

/// The subcommands of `msmcts bench`.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Join the output directories of the shards of one run (`bench --shard K/N --out DIR`) into
    /// the files the unsharded run writes, rows in its order; refuses differing settings, a
    /// missing or repeated shard and differing numbers of shards.
    Merge(MergeArgs),
}

/// Largest `--jobs`.
pub const MAX_JOBS: usize = 1024;

/// One instance of the benchmark.
struct Case {
    name: String,
    scene: Scene,
    level: String,
    seed: u64,
}

fn level_name(objects: usize) -> String {
    level_of(objects).map_or_else(|| "other".to_string(), |l| l.as_str().to_string())
}

/// The files of `paths` (the sorted `*.json` files of a directory) whose index `held` keeps;
/// a bad file is bad input naming the file. Each keeps the planner seed of its index.
fn load_files(
    paths: &[PathBuf],
    seed: u64,
    held: &dyn Fn(usize) -> bool,
) -> Result<Vec<Case>, CliError> {
    paths
        .iter()
        .enumerate()
        .filter(|(i, _)| held(*i))
        .map(|(i, path)| {
            let scene = error::load_scene(path)?;
            Ok(Case {
                name: file_name(path),
                level: level_name(scene.len()),
                scene,
                seed: case_seed(seed, i as u64),
            })
        })
        .collect()
}

/// The generated suite: `per_count` instances of each count, paper or scaled parameters, of
/// which those whose per-count index `held` keeps are generated.
fn generate_suite(
    counts: &[usize],
    per_count: usize,
    seed: u64,
    suite: Suite,
    obstacles: Option<usize>,
    boxes: Option<usize>,
    held: &dyn Fn(usize) -> bool,
) -> Result<Vec<Case>, CliError> {
    let mut cases = Vec::new();
    for &n in counts {
        let params = suite.params(n);
        for i in (0..per_count).filter(|&i| held(i)) {
            let name = suite.stem_with_boxes(n, seed, i, obstacles, boxes);
            let scene = crate::generate::with_extras(&params, n, seed, i, obstacles, boxes, &name)?;
            cases.push(Case {
                name,
                scene,
                level: level_name(n),
                seed: case_seed(seed, ((n as u64) << 32) | i as u64),
            });
        }
    }
    Ok(cases)
}

/// Plans one case on the calling thread, times it and checks the plan.
fn run_case(
    planner: &dyn Planner,
    case: &Case,
    options: &PlanOptions,
    bar: &ProgressBar,
) -> Record {
    let bounds = lower_bounds(&case.scene);
    let t0 = Instant::now();
    // The obstacle rule first (as `plan` does), so every planner answers an instance it makes
    // unsolvable at once.
    let result = match case.scene.obstacle_infeasibility() {
        Some(reason) => Err(rearrangement::planner::PlanFailure::Unsolvable(reason)),
        None => planner.plan(&case.scene, options, case.seed),
    };
    let elapsed = t0.elapsed();
    let mut record = Record {
        planner: planner.name().to_string(),
        instance: case.name.clone(),
        objects: case.scene.len(),
        level: case.level.clone(),
        solved: false,
        valid: None,
        time_s: elapsed.as_secs_f64(),
        plan: None,
        lb_steps: bounds.steps,
        lb_relocation: bounds.relocation,
        lb_steps_tight: bounds.steps_tight,
        optimality: None,
    };
    if let Ok(planned) = result {
        record.optimality = planned
            .stats
            .optimality
            .map(|c| c.level.as_str().to_string());
        // The plan is judged with the execution every plan gets (minimal retrieval): its
        // reaches and waypoints must pass the judge too.
        let executions = execute(&case.scene, &planned.actions);
        let motions: Vec<_> = executions.iter().map(Execution::motion).collect();
        let judged = validate_with_motions(&case.scene, &planned.actions, &motions)
            .map(|m| (m, totals(&executions)));
        match judged {
            Ok((m, t)) => {
                record.valid = Some(true);
                record.plan = Some(PlanFigures {
                    steps: m.steps,
                    relocation: m.relocation_distance,
                    gripper: m.gripper_distance,
                    executed: m.executed_gripper_distance.unwrap_or(t.executed),
                    full_retrieval: t.full_retrieval,
                    turns_inside: t.turns_inside,
                });
                record.solved = options
                    .time_limit
                    .is_none_or(|limit| elapsed <= limit + BUDGET_SLACK);
                if !record.solved {
                    bar.suspend(|| {
                        eprintln!(
                            "warning: {} on {}: plan returned after {:.3} s, over the budget: counted as a failure",
                            record.planner, record.instance, record.time_s
                        )
                    });
                }
            }
            Err(v) => {
                record.valid = Some(false);
                bar.suspend(|| {
                    eprintln!(
                        "error: INVALID PLAN (a planner bug, counted as a failure): {} on {} (seed {}): step {}: {}: {}",
                        record.planner,
                        record.instance,
                        case.seed,
                        v.step,
                        v.rule.as_str(),
                        v.message
                    )
                });
            }
        }
    }
    record
}

/// The warning `bench` prints when `jobs * threads` search threads exceed `cores`, if they do.
pub fn oversubscription(jobs: usize, threads: usize, cores: usize) -> Option<String> {
    let wanted = jobs.saturating_mul(threads);
    (wanted > cores).then(|| {
        format!(
            "warning: --jobs {jobs} x --threads {threads} = {wanted} search threads on {cores} \
             cores: the timings are taken under load (the plans do not depend on it)"
        )
    })
}

/// Runs every (planner, case) pair on `jobs` worker threads (plain threads), with a progress
/// bar.
fn run_all(
    planners: &[Box<dyn Planner>],
    cases: &[Case],
    options: &PlanOptions,
    jobs: usize,
) -> Result<Vec<Record>, CliError> {
    // Instance-major order, so that the progress bar covers every planner early.
    let pairs: Vec<(usize, usize)> = (0..cases.len())
        .flat_map(|c| (0..planners.len()).map(move |p| (p, c)))
        .collect();
    let bar = ProgressBar::new(pairs.len() as u64);
    if let Ok(style) =
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} runs, {msg}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    let successes = AtomicUsize::new(0);
    bar.set_message("0 solved");
    let next = AtomicUsize::new(0);
    let work = || {
        let mut done = Vec::new();
        loop {
            let Some(&(p, c)) = pairs.get(next.fetch_add(1, Ordering::Relaxed)) else {
                return done;
            };
            let r = run_case(planners[p].as_ref(), &cases[c], options, &bar);
            let solved =
                successes.fetch_add(r.solved as usize, Ordering::Relaxed) + r.solved as usize;
            bar.set_message(format!("{solved} solved"));
            bar.inc(1);
            done.push((p, c, r));
        }
    };
    let workers = jobs.clamp(1, pairs.len().max(1));
    let mut records: Vec<(usize, usize, Record)> = std::thread::scope(|scope| {
        let mut handles = Vec::with_capacity(workers);
        for i in 0..workers {
            let handle = std::thread::Builder::new()
                .name(format!("bench worker {i}"))
                .spawn_scoped(scope, work)
                .map_err(|e| CliError::usage(format!("--jobs: cannot start {jobs} threads: {e}")));
            match handle {
                Ok(h) => handles.push(h),
                Err(e) => {
                    // The workers started so far finish the cases; then the error.
                    for h in handles {
                        let _ = h.join();
                    }
                    return Err(e);
                }
            }
        }
        let mut records = Vec::new();
        for h in handles {
            records.extend(
                h.join()
                    .map_err(|_| CliError::usage("a benchmark worker crashed"))?,
            );
        }
        Ok(records)
    })?;
    bar.finish_and_clear();
    records.sort_by_key(|&(p, c, _)| (p, c));
    Ok(records.into_iter().map(|(_, _, r)| r).collect())
}

/// The planner names of `--planners` (`all` expanded), or the default list.
fn planner_names(list: Option<&Vec<String>>) -> Vec<String> {
    match list {
        Some(list) => list
            .iter()
            .map(|s| s.trim())
            .flat_map(|s| match s {
                "all" => PLANNER_NAMES.to_vec(),
                _ => vec![s],
            })
            .map(str::to_string)
            .collect(),
        None => BENCH_DEFAULT_PLANNERS
            .iter()
            .map(|s| s.to_string())
            .collect(),
    }
}

/// The `*.json` files of `dir`, sorted by name.
fn json_files(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| CliError::io(dir, "read the directory", &e))?;
    let mut paths = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| CliError::io(dir, "read the directory", &e))?;
        let path = entry.path();
        if path.extension().is_some_and(|x| x == "json") && path.is_file() {
            paths.push(path);
        }
    }
    paths.sort();
    if paths.is_empty() {
        return Err(CliError::usage(format!(
            "--instances: {}: no *.json instance files",
            dir.display()
        )));
    }
    Ok(paths)
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map_or_else(String::new, |f| f.to_string_lossy().into_owned())
}

/// The first line of the table: the suite, the budget and how the timings were taken.
pub(crate) fn header(
    settings: &Settings,
    dir: Option<&Path>,
    cases: usize,
    timing: &str,
) -> String {
    let suite = match (&settings.instances, &settings.objects) {
        (Some(files), _) => match dir {
            Some(dir) => format!("{} instance files of {}", files.len(), dir.display()),
            None => format!("{} instance files", files.len()),
        },
        (None, counts) => format!(
            "{} suite ({} instances: {} per count, objects {:?}, seed {}{}{})",
            match settings.density {
                Some(k) if settings.scaling && k != SCALED_DENSITY =>
                    format!("scaled (density {k})"),
                _ if settings.scaling => "scaled".to_string(),
                _ => "paper".to_string(),
            },
            counts.as_ref().map_or(0, Vec::len) * settings.per_count.unwrap_or(0),
            settings.per_count.unwrap_or(0),
            counts.as_deref().unwrap_or_default(),
            settings.seed,
            settings
                .obstacles
                .map_or(String::new(), |k| format!(", {k} obstacles each")),
            settings
                .boxes
                .map_or(String::new(), |b| format!(", {b} boxes each")),
        ),
    };
    let shard = settings.shard.map_or(String::new(), |s| {
        format!("; shard {s}: {cases} of these instances")
    });
    format!(
        "Benchmark: {suite}{shard}; budget {} s per instance{}; {timing}. Means ± sample std over solved instances; ratios are means of per-instance ratios.",
        settings.time_limit,
        settings
            .iterations
            .map_or(String::new(), |n| format!(" and {n} iterations")),
    )
}

/// Prints the table of `records` and writes the run's files to `out`: `bench.json`,
/// `instances.csv`, and `summary.json` (or, with `--scaling`, `scaling.csv` and `scaling.svg`).
pub(crate) fn write_outputs(
    settings: &Settings,
    records: &[Record],
    header: &str,
    out: Option<&Path>,
) -> Result<(), CliError> {
    let names = &settings.planners;
    if settings.scaling {
        let mut points = Vec::new();
        for name in names {
            for &n in settings.objects.as_deref().unwrap_or_default() {
                let group = records
                    .iter()
                    .filter(|r| &r.planner == name && r.objects == n);
                points.push(scaling::Point {
                    objects: n,
                    summary: stats::summarise(name, &n.to_string(), group),
                });
            }
        }
        error::print(&scaling::markdown(&points, header));
        if let Some(out) = out {
            error::write_text(&out.join("bench.json"), &settings.to_json())?;
            error::write_text(&out.join("instances.csv"), &report::instances_csv(records))?;
            error::write_text(&out.join("scaling.csv"), &scaling::csv(&points))?;
            let svg = scaling::svg(&points, names)
                .map_err(|e| CliError::usage(format!("scaling.svg: cannot draw the plot: {e}")))?;
            error::write_text(&out.join("scaling.svg"), &svg)?;
        }
    } else {
        let summaries = stats::summaries(names, records);
        error::print(&report::markdown(&summaries, header));
        if let Some(out) = out {
            error::write_text(&out.join("bench.json"), &settings.to_json())?;
            error::write_text(&out.join("instances.csv"), &report::instances_csv(records))?;
            error::write_text(
                &out.join("summary.json"),
                &format!("{}\n", report::summary_json(&summaries)),
            )?;
        }
    }
    Ok(())
}

/// Runs `msmcts bench` (or `msmcts bench merge`). Exit 0, or 1 when some planner returned an
/// invalid plan.
pub fn run(args: &BenchArgs) -> Result<ExitCode, CliError> {
    if let Some(BenchCommand::Merge(m)) = &args.command {
        return shard::run(m);
    }
    let names = planner_names(args.planners.as_ref());
    if names.is_empty() || names.iter().any(String::is_empty) {
        return Err(CliError::usage("--planners: an empty planner name"));
    }
    let planners = names
        .iter()
        .map(|n| {
            error::planner_with_threads(n, args.threads)
                .map_err(|e| CliError::usage(e.0.replacen("--planner:", "--planners:", 1)))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let options = PlanOptions {
        time_limit: Some(error::time_limit(args.time_limit)?),
        iterations: args.iterations,
        anytime: args.anytime,
        cancel: None,
    };
    if args.jobs == 0 || args.jobs > MAX_JOBS {
        return Err(CliError::usage(format!(
            "--jobs: must be between 1 and {MAX_JOBS}, got {}",
            args.jobs
        )));
    }
    crate::generate::check_obstacles(args.obstacles)?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    if args.per_count == 0 && args.instances.is_none() {
        return Err(CliError::usage("--per-count: must be at least 1"));
    }
    let counts = match &args.objects {
        Some(c) => c.clone(),
        None if args.scaling => (4..=16).collect(),
        None => (4..=8).collect(),
    };
    if args.instances.is_none() {
        if counts.is_empty() {
            return Err(CliError::usage("--objects: no object counts"));
        }
        for (j, &n) in counts.iter().enumerate() {
            crate::generate::check_objects("--objects", n)?;
            if counts[..j].contains(&n) {
                return Err(CliError::usage(format!("--objects: {n} appears twice")));
            }
        }
    }
    if args.instances.is_none() {
        crate::generate::check_boxes(args.boxes, &counts)?;
    }
    let max_count = counts.iter().copied().max().unwrap_or(1);
    let suite = Suite::from_flags(args.scaling, args.density, "--scaling", max_count)?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if let Some(warning) = oversubscription(args.jobs, args.threads, cores) {
        eprintln!("{warning}");
    }
    let files = args.instances.as_deref().map(json_files).transpose()?;
    let settings = Settings {
        seed: args.seed,
        planners: names.clone(),
        time_limit: args.time_limit,
        iterations: args.iterations,
        per_count: files.is_none().then_some(args.per_count),
        objects: files.is_none().then(|| counts.clone()),
        obstacles: args.obstacles,
        boxes: args.boxes,
        scaling: args.scaling,
        density: suite.density(),
        check_walls: args.check_walls,
        anytime: args.anytime,
        shard,
        version: env!("CARGO_PKG_VERSION").to_string(),
        threads: args.threads,
        instances: files
            .as_ref()
            .map(|f| f.iter().map(|p| file_name(p)).collect()),
    };
    let held = |i: usize| shard.is_none_or(|s| s.holds(i));
    let mut cases = match &files {
        Some(paths) => load_files(paths, args.seed, &held)?,
        None => generate_suite(
            &counts,
            args.per_count,
            args.seed,
            suite,
            args.obstacles,
            args.boxes,
            &held,
        )?,
    };
    for case in &mut cases {
        case.scene.check_walls |= args.check_walls;
    }
    if let Some(out) = &args.out {
        std::fs::create_dir_all(out).map_err(|e| CliError::io(out, "create the directory", &e))?;
    }

    let t0 = Instant::now();
    let records = run_all(&planners, &cases, &options, args.jobs)?;
    let wall = t0.elapsed();
    let invalid = records.iter().filter(|r| r.valid == Some(false)).count();

    let load = if args.jobs > 1 {
        format!(
            "timings taken under parallel load ({} instances at a time)",
            args.jobs
        )
    } else {
        "each instance timed alone on one thread".to_string()
    };
    let load = if args.threads > 1 {
        format!(
            "{load}{}MS-MCTS stages searched by {} trees on {} threads",
            if args.jobs > 1 { ", " } else { "; " },
            args.threads,
            args.threads
        )
    } else {
        load
    };
    let header = header(
        &settings,
        args.instances.as_deref(),
        cases.len(),
        &format!("{load}; wall time {:.1} s", wall.as_secs_f64()),
    );
    let header = if args.check_walls {
        let unsolvable = cases
            .iter()
            .filter(|c| c.scene.obstacle_infeasibility().is_some())
            .count();
        format!(
            "{header} Walls checked: {unsolvable} of {} instances are unsolvable by the rule (a start or goal tunnel crosses a wall).",
            cases.len()
        )
    } else {
        header
    };
    write_outputs(&settings, &records, &header, args.out.as_deref())?;
    if invalid > 0 {
        eprintln!("error: {invalid} invalid plan(s): see the messages above");
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn more_search_threads_than_cores_are_warned_about() {
        assert_eq!(oversubscription(1, 2, 2), None);
        assert_eq!(oversubscription(2, 1, 2), None);
        assert_eq!(
            oversubscription(2, 2, 2).as_deref(),
            Some(
                "warning: --jobs 2 x --threads 2 = 4 search threads on 2 cores: the timings are \
                 taken under load (the plans do not depend on it)"
            )
        );
        assert!(oversubscription(usize::MAX, 2, 64).is_some());
    }
}
