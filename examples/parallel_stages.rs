//! Parallel stage search, measured without a clock: plans a directory of instances with 1, 2, ...
//! search threads and prints, per planner and thread count, the plan quality and the iterations
//! on the critical path (`PlanStats::critical_iterations`: the most iterations one tree ran, summed
//! over the stage searches), whose ratio to the one-thread run is the speed-up the threads give
//! on idle cores when iterations cost the same (docs/BENCHMARKS.md, *Parallel stage search*).
//!
//! ```text
//! cargo run --release --example parallel_stages -- DIR [--min-objects 7] [--threads 1,2]
//!     [--planners ms-mcts,ms-mcts-fvs] [--seed 0]
//! ```
//!
//! Instance `i` of the sorted `*.json` files gets the planner seed `msmcts bench` gives it, so
//! the plans are those of `msmcts bench --instances DIR --threads N`.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use rearrangement::generate::case_seed;
use rearrangement::planner::PlanOptions;
use rearrangement::registry::planner_with_threads;
use rearrangement::scene::Scene;
use rearrangement::validate::validate;

fn list<T: std::str::FromStr>(text: &str) -> Result<Vec<T>, String> {
    text.split(',')
        .map(|s| s.trim().parse().map_err(|_| format!("bad list item {s:?}")))
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut dir = None;
    let mut min_objects = 0usize;
    let mut threads: Vec<usize> = vec![1, 2];
    let mut planners: Vec<String> = vec!["ms-mcts".into(), "ms-mcts-fvs".into()];
    let mut seed = 0u64;
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a}: a value is missing"));
        match a.as_str() {
            "--min-objects" => min_objects = value()?.parse()?,
            "--threads" => threads = list(&value()?)?,
            "--planners" => planners = list(&value()?)?,
            "--seed" => seed = value()?.parse()?,
            _ => dir = Some(PathBuf::from(a)),
        }
    }
    let dir = dir.ok_or("usage: parallel_stages DIR [--min-objects K] [--threads 1,2] ...")?;
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    let mut cases = Vec::new();
    for (i, path) in paths.iter().enumerate() {
        let scene = Scene::from_json(&std::fs::read_to_string(path)?)?;
        if scene.len() >= min_objects {
            cases.push((case_seed(seed, i as u64), scene));
        }
    }
    let options = PlanOptions {
        time_limit: Some(Duration::from_secs(10)),
        ..PlanOptions::default()
    };
    println!(
        "| planner | threads | instances | solved | steps | relocation | iterations | critical iterations | speed-up (iterations) | time s (wall, mean) |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for name in &planners {
        let mut serial_critical = None;
        for &n in &threads {
            let planner = planner_with_threads(name, n).ok_or(format!("unknown planner {name}"))?;
            let (mut solved, mut steps, mut relocation) = (0usize, 0usize, 0.0f64);
            let (mut iterations, mut critical) = (0u64, 0u64);
            let mut time = Duration::ZERO;
            for (s, scene) in &cases {
                let t0 = Instant::now();
                let planned = planner.plan(scene, &options, *s);
                time += t0.elapsed();
                if let Ok(p) = planned {
                    let m =
                        validate(scene, &p.actions).map_err(|v| format!("invalid plan: {v}"))?;
                    solved += 1;
                    steps += m.steps;
                    relocation += m.relocation_distance;
                    iterations += p.stats.iterations;
                    critical += p.stats.critical_iterations;
                }
            }
            let base = *serial_critical.get_or_insert(critical);
            let k = solved.max(1) as f64;
            // No stage search at all (a complete constructive plan): no speed-up to speak of.
            let speed_up = if critical == 0 {
                "-".to_string()
            } else {
                format!("{:.2}", base as f64 / critical as f64)
            };
            println!(
                "| {name} | {n} | {} | {solved} | {:.2} | {:.2} | {iterations} | {critical} | {speed_up} | {:.4} |",
                cases.len(),
                steps as f64 / k,
                relocation / k,
                time.as_secs_f64() / cases.len().max(1) as f64,
            );
        }
    }
    Ok(())
}
