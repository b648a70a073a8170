//! `--threads N` of `msmcts plan` and `msmcts bench` (docs/MODEL.md, *Command line* and *The
//! planners*): MS-MCTS stages searched by `N` trees in lockstep rounds, plans validated and
//! reproducible for a seed and `N`, bad values and single-threaded planners refused with exit 2,
//! a warning when `--jobs` times `--threads` exceeds the cores.

mod common;

use common::{assert_bad_input, code, msmcts, scratch, stderr, stdout};

use std::path::{Path, PathBuf};
use std::process::Output;

use rearrangement::generate::paper_instance;
use rearrangement::plan::PlanFile;
use rearrangement::scene::Scene;
use rearrangement::validate::validate_plan_file;

/// A hard instance of the paper's suite, written to `dir/scene.json`.
fn hard_scene(dir: &Path) -> (Scene, PathBuf) {
    let scene = paper_instance(8, 0, 3);
    let path = dir.join("scene.json");
    std::fs::write(&path, scene.to_instance().to_json()).expect("write the scene");
    (scene, path)
}

#[test]
fn plan_with_two_threads_is_valid_and_the_same_for_the_same_seed() {
    let dir = scratch("plan");
    let (scene, path) = hard_scene(&dir);
    let path = path.to_str().unwrap();
    let run = |planner: &str, threads: &str, seed: &str| {
        let out = msmcts([
            "plan",
            path,
            "--planner",
            planner,
            "--threads",
            threads,
            "--iterations",
            "100000",
            "--seed",
            seed,
        ]);
        assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
        let file = PlanFile::from_json(&stdout(&out)).expect("a plan file");
        // The judge: every plan of two threads is valid.
        validate_plan_file(&scene, &file).expect("a valid plan");
        let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
        assert_eq!(v["solved"], true);
        v["actions"].clone()
    };
    for planner in ["ms-mcts", "ms-mcts-fvs"] {
        for seed in ["0", "5"] {
            let a = run(planner, "2", seed);
            assert_eq!(a, run(planner, "2", seed), "{planner}, seed {seed}");
        }
    }
    // One thread is the serial planner, and `--threads 1` its default.
    let out = msmcts([
        "plan",
        path,
        "--planner",
        "ms-mcts",
        "--iterations",
        "100000",
    ]);
    let default: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(default["actions"], run("ms-mcts", "1", "0"));
}

#[test]
fn bad_thread_counts_and_single_threaded_planners_exit_2() {
    let dir = scratch("bad");
    let (_, path) = hard_scene(&dir);
    let path = path.to_str().unwrap();
    for bad in ["0", "65"] {
        assert_bad_input(
            &msmcts(["plan", path, "--threads", bad]),
            &[&format!("--threads: must be between 1 and 64, got {bad}")],
        );
    }
    assert_bad_input(
        &msmcts(["plan", path, "--threads", "2", "--planner", "birrt-mrs"]),
        &[
            "--threads: birrt-mrs plans on one thread; more than one thread applies to the MS-MCTS \
         family only",
        ],
    );
    // One thread is every planner's.
    let out = msmcts([
        "plan",
        path,
        "--threads",
        "1",
        "--planner",
        "perts-cirs",
        "--time-limit",
        "0.5",
    ]);
    assert_ne!(code(&out), 2, "stderr: {}", stderr(&out));
    assert_bad_input(
        &msmcts([
            "bench",
            "--planners",
            "ms-mcts,optimal",
            "--threads",
            "2",
            "--per-count",
            "1",
        ]),
        &["--threads: optimal plans on one thread"],
    );
    assert_bad_input(
        &msmcts(["bench", "--threads", "0", "--per-count", "1"]),
        &["--threads: must be between 1 and 64, got 0"],
    );
}

#[test]
fn bench_with_threads_warns_when_jobs_times_threads_exceed_the_cores() {
    let dir = scratch("bench");
    let run = |jobs: &str| {
        msmcts([
            "bench",
            "--planners",
            "ms-mcts",
            "--per-count",
            "2",
            "--objects",
            "7",
            "--iterations",
            "100000",
            "--threads",
            "2",
            "--jobs",
            jobs,
            "--out",
            dir.to_str().unwrap(),
        ])
    };
    // 1024 jobs of 2 threads: more than the cores of any machine this runs on.
    let out = run("1024");
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let warning = format!(
        "warning: --jobs 1024 x --threads 2 = 2048 search threads on {cores} cores: the timings \
         are taken under load (the plans do not depend on it)"
    );
    assert!(stderr(&out).contains(&warning), "{}", stderr(&out));
    let table = stdout(&out);
    assert!(
        table.contains("MS-MCTS stages searched by 2 trees on 2 threads"),
        "{table}"
    );
    assert!(table.contains("| ms-mcts | hard | 2 | 100.00 |"), "{table}");
    let csv = |out: &Output| {
        assert_eq!(code(out), 0, "stderr: {}", stderr(out));
        let text = std::fs::read_to_string(dir.join("instances.csv")).expect("csv");
        // planner, instance, objects, level, solved, valid, time, then the plan's figures.
        text.lines()
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                format!("{} {}", f[..6].join(","), f[7..].join(","))
            })
            .collect::<Vec<_>>()
    };
    let many = csv(&out);
    // Fewer jobs: the same plans (they do not depend on --jobs).
    let one = csv(&run("1"));
    assert_eq!(many, one);
    assert!(many[1].contains(",true,true "), "{}", many[1]);
}
