//! A benchmark in shards (docs/MODEL.md, *Command line*): `bench --shard K/N` plans the instances
//! whose index `i` has `i mod N = K - 1`, `bench merge` joins the shards into the files of the
//! unsharded run, equal to them in every column but the timings (an iteration budget fixes the
//! plans); and the scaled suite at a density, as `generate --scaled` writes it and `bench
//! --scaling` plans it.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use common::{assert_bad_input, code, msmcts, scratch, stderr, stdout};
use rearrangement::generate::{SuiteParams, try_instance};
use serde_json::Value;

/// The columns of `instances.csv` that hold timings (and nothing else may differ).
const TIME_COLUMNS: [&str; 1] = ["time_s"];

/// The keys of `summary.json` and the columns of `scaling.csv` derived from timings.
const TIME_KEYS: [&str; 5] = [
    "time_mean",
    "time_std",
    "time_median",
    "time_mean_s",
    "time_median_s",
];

/// Runs `msmcts bench ARGS --out DIR` (plus `extra`) and expects success.
fn bench(args: &[&str], extra: &[&str], out: &Path) -> String {
    let mut all: Vec<std::ffi::OsString> = vec!["bench".into()];
    all.extend(args.iter().map(Into::into));
    all.extend(extra.iter().map(Into::into));
    all.push("--out".into());
    all.push(out.into());
    let run = msmcts(&all);
    assert_eq!(code(&run), 0, "bench {all:?}: {}", stderr(&run));
    stdout(&run)
}

/// Runs `msmcts bench merge DIRS --out OUT`.
fn merge(dirs: &[PathBuf], out: &Path) -> std::process::Output {
    let mut all: Vec<std::ffi::OsString> = vec!["bench".into(), "merge".into()];
    all.extend(dirs.iter().map(Into::into));
    all.push("--out".into());
    all.push(out.into());
    msmcts(&all)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The file names of a directory.
fn files(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect()
}

/// A CSV (no quoted cells here) with the named columns blanked.
fn without_columns(csv: &str, names: &[&str]) -> Vec<Vec<String>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let drop: Vec<usize> = names
        .iter()
        .filter_map(|n| header.iter().position(|h| h == n))
        .collect();
    assert_eq!(drop.len(), names.len(), "columns {names:?} in {header:?}");
    std::iter::once(header.iter().map(|h| h.to_string()).collect())
        .chain(lines.map(|l| {
            l.split(',')
                .enumerate()
                .map(|(i, c)| {
                    if drop.contains(&i) {
                        String::new()
                    } else {
                        c.to_string()
                    }
                })
                .collect()
        }))
        .collect()
}

/// A JSON value with the named keys removed from every object in it.
fn without_keys(mut v: Value, keys: &[&str]) -> Value {
    match &mut v {
        Value::Object(m) => {
            for k in keys {
                m.remove(*k);
            }
            for x in m.values_mut() {
                *x = without_keys(x.take(), keys);
            }
        }
        Value::Array(a) => {
            for x in a.iter_mut() {
                *x = without_keys(x.take(), keys);
            }
        }
        _ => {}
    }
    v
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&read(path)).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The instance names of the rows of `instances.csv`.
fn row_names(csv: &str) -> Vec<String> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).expect("instance").to_string())
        .collect()
}

/// Runs `args` whole and in `n` shards (given to merge in reverse order, one with `--jobs 2`),
/// merges them, and checks that the merged directory has the whole run's files, equal but for
/// the timings. Returns the whole run's directory and the shards' directories.
fn whole_and_merged(test: &str, args: &[&str], n: usize) -> (PathBuf, Vec<PathBuf>) {
    let dir = scratch(test);
    let whole = dir.join("whole");
    bench(args, &[], &whole);
    let shards: Vec<PathBuf> = (1..=n).map(|k| dir.join(format!("shard{k}"))).collect();
    for (k, out) in shards.iter().enumerate() {
        let shard = format!("{}/{n}", k + 1);
        let jobs = if k == 0 { "2" } else { "1" };
        let table = bench(args, &["--shard", &shard, "--jobs", jobs], out);
        assert!(table.contains(&format!("shard {shard}")), "{table}");
        let settings = json(&out.join("bench.json"));
        assert_eq!(settings["shard"]["k"], k + 1);
        assert_eq!(settings["shard"]["n"], n);
    }
    let merged = dir.join("merged");
    let reversed: Vec<PathBuf> = shards.iter().rev().cloned().collect();
    let run = merge(&reversed, &merged);
    assert_eq!(code(&run), 0, "merge: {}", stderr(&run));
    assert!(
        stdout(&run).contains(&format!("merged from {n} shards")),
        "{}",
        stdout(&run)
    );

    assert_eq!(files(&merged), files(&whole));
    assert_eq!(
        read(&merged.join("bench.json")),
        read(&whole.join("bench.json"))
    );
    assert_eq!(json(&whole.join("bench.json"))["shard"], Value::Null);
    let (a, b) = (
        read(&whole.join("instances.csv")),
        read(&merged.join("instances.csv")),
    );
    assert_eq!(
        without_columns(&b, &TIME_COLUMNS),
        without_columns(&a, &TIME_COLUMNS)
    );
    // Every row was planned (no empty run passes), and the timings are real numbers.
    assert!(a.lines().count() > 2, "{a}");
    for name in ["summary.json", "scaling.csv"] {
        let (w, m) = (whole.join(name), merged.join(name));
        if !w.exists() {
            continue;
        }
        if name.ends_with(".json") {
            assert_eq!(
                without_keys(json(&m), &TIME_KEYS),
                without_keys(json(&w), &TIME_KEYS)
            );
        } else {
            assert_eq!(
                without_columns(&read(&m), &TIME_KEYS[3..]),
                without_columns(&read(&w), &TIME_KEYS[3..])
            );
        }
    }
    (whole, shards)
}

/// Two planners on the paper's suite in two shards: shard 1 holds the per-count indices 0 and
/// 2, shard 2 index 1, for every count and planner.
#[test]
fn a_merged_sharded_run_equals_the_unsharded_one() {
    let args = [
        "--planners",
        "ms-mcts,ms-mcts-fvs",
        "--objects",
        "4,5",
        "--per-count",
        "3",
        "--iterations",
        "2000",
        "--time-limit",
        "60",
    ];
    let (_, shards) = whole_and_merged("paper", &args, 2);
    let names = |k: usize| row_names(&read(&shards[k].join("instances.csv")));
    assert_eq!(
        names(0),
        [
            "paper-n4-s0-0",
            "paper-n4-s0-2",
            "paper-n5-s0-0",
            "paper-n5-s0-2"
        ]
        .repeat(2)
    );
    assert_eq!(names(1), ["paper-n4-s0-1", "paper-n5-s0-1"].repeat(2));
    // A shard writes the table's files of its own rows too.
    assert!(shards[1].join("summary.json").exists());
}

/// The scaling sweep at density 8 in four shards of three instances per count: shard 4 is
/// empty, and merges all the same.
#[test]
fn a_merged_scaling_sweep_equals_the_unsharded_one() {
    let args = [
        "--scaling",
        "--density",
        "8",
        "--planners",
        "ms-mcts",
        "--objects",
        "5,9",
        "--per-count",
        "3",
        "--iterations",
        "1500",
        "--time-limit",
        "60",
    ];
    let (whole, shards) = whole_and_merged("scaling", &args, 4);
    assert_eq!(row_names(&read(&shards[3].join("instances.csv"))).len(), 0);
    let settings = json(&whole.join("bench.json"));
    assert_eq!(settings["density"], 8.0);
    assert_eq!(settings["scaling"], true);
    assert_eq!(
        row_names(&read(&whole.join("instances.csv")))[3],
        "scaled-n9-s0-d8-0"
    );
}

/// `--instances`: the shards split the sorted file list.
#[test]
fn a_merged_run_over_instance_files_equals_the_unsharded_one() {
    let dir = scratch("files");
    let suite = dir.join("suite");
    for n in ["4", "6"] {
        let run = msmcts([
            "generate".as_ref(),
            "--objects".as_ref(),
            n.as_ref(),
            "--seed".as_ref(),
            "2".as_ref(),
            "--scaled".as_ref(),
            "--count".as_ref(),
            "3".as_ref(),
            "--out".as_ref(),
            suite.as_os_str(),
        ]);
        assert_eq!(code(&run), 0, "{}", stderr(&run));
    }
    let suite = suite.to_string_lossy().into_owned();
    let args = [
        "--planners",
        "ms-mcts",
        "--instances",
        &suite,
        "--iterations",
        "2000",
    ];
    let (_, shards) = whole_and_merged("files-run", &args, 2);
    assert_eq!(
        row_names(&read(&shards[1].join("instances.csv"))),
        [
            "scaled-n4-s2-1.json",
            "scaled-n6-s2-0.json",
            "scaled-n6-s2-2.json"
        ]
    );
}

/// `generate --scaled --density K` writes the scaled suite's instances under their names, the
/// instances `bench --scaling --density K` plans (same bounds, row by row).
#[test]
fn generate_scaled_writes_the_instances_of_bench_scaling() {
    let dir = scratch("generate_scaled");
    let generate = |extra: &[&str], out: Option<&Path>| {
        let mut all: Vec<std::ffi::OsString> = ["generate", "--objects", "12", "--seed", "5"]
            .iter()
            .map(Into::into)
            .collect();
        all.extend(extra.iter().map(Into::into));
        if let Some(out) = out {
            all.extend(["--count".into(), "2".into(), "--out".into(), out.into()]);
        }
        let run = msmcts(&all);
        assert_eq!(code(&run), 0, "{}", stderr(&run));
        run.stdout
    };
    generate(&["--scaled"], Some(&dir.join("d6")));
    generate(&["--scaled", "--density", "8"], Some(&dir.join("d8")));
    assert_eq!(
        files(&dir.join("d6")),
        BTreeSet::from(["scaled-n12-s5-0.json".into(), "scaled-n12-s5-1.json".into()])
    );
    assert_eq!(
        files(&dir.join("d8")),
        BTreeSet::from([
            "scaled-n12-s5-d8-0.json".to_string(),
            "scaled-n12-s5-d8-1.json".to_string()
        ])
    );
    // `--density 6` is the default suite, by name and content.
    assert_eq!(
        generate(&["--scaled", "--density", "6"], None),
        read(&dir.join("d6/scaled-n12-s5-0.json")).into_bytes()
    );
    // The library's instance at side sqrt(400 * 12 / 8) = sqrt(600).
    let params = SuiteParams::scaled_density(12, 8.0);
    assert!((params.width - 600f64.sqrt()).abs() < 1e-12);
    for i in 0..2 {
        let scene = try_instance(&params, 12, 5, i).expect("instance");
        assert_eq!(
            read(&dir.join(format!("d8/scaled-n12-s5-d8-{i}.json"))),
            format!("{}\n", scene.to_instance().to_json())
        );
    }
    // The same instances in bench --scaling: the bounds (functions of the instance alone)
    // agree row by row with a run over the generated files.
    let common = ["--planners", "ms-mcts", "--iterations", "300"];
    let swept = dir.join("swept");
    bench(
        &[
            &common[..],
            &[
                "--scaling",
                "--density",
                "8",
                "--objects",
                "12",
                "--per-count",
                "2",
                "--seed",
                "5",
            ],
        ]
        .concat(),
        &[],
        &swept,
    );
    let d8 = dir.join("d8").to_string_lossy().into_owned();
    let filed = dir.join("filed");
    bench(&[&common[..], &["--instances", &d8]].concat(), &[], &filed);
    let bounds = |csv: &str| -> Vec<(String, String)> {
        let table = without_columns(csv, &[]);
        let col = |name: &str| table[0].iter().position(|h| h == name).expect(name);
        let (lb, relocation, tight) =
            (col("lb_steps"), col("lb_relocation"), col("lb_steps_tight"));
        table[1..]
            .iter()
            .map(|r| {
                (
                    r[1].trim_end_matches(".json").to_string(),
                    format!("{} {} {}", r[lb], r[relocation], r[tight]),
                )
            })
            .collect()
    };
    let (a, b) = (
        bounds(&read(&swept.join("instances.csv"))),
        bounds(&read(&filed.join("instances.csv"))),
    );
    assert_eq!(a.len(), 2);
    assert_eq!(a, b);
}

/// Bad `--shard` and `--density` values: exit 2, one line naming the option.
#[test]
fn bad_shards_and_densities_exit_2() {
    for (shard, needle) in [
        ("0/4", "K must be between 1 and N = 4"),
        ("5/4", "K must be between 1 and N = 4"),
        ("1/0", "N (the number of shards) must be at least 1"),
        ("0/0", "N (the number of shards) must be at least 1"),
        ("abc", "expected K/N"),
        ("1/", "expected K/N"),
        ("-1/4", "expected K/N"),
        ("1.5/4", "expected K/N"),
    ] {
        let out = msmcts(["bench", "--per-count", "1", "--shard", shard]);
        assert_bad_input(&out, &["--shard", needle, shard]);
    }
    let out = msmcts(["bench", "--per-count", "1", "--density", "8"]);
    assert_bad_input(&out, &["--density", "only with --scaling"]);
    for bad in ["0", "-2", "nan", "inf"] {
        let out = msmcts(["bench", "--scaling", "--per-count", "1", "--density", bad]);
        assert_bad_input(&out, &["--density", "positive"]);
        let out = msmcts([
            "generate",
            "--objects",
            "4",
            "--seed",
            "0",
            "--scaled",
            "--density",
            bad,
        ]);
        assert_bad_input(&out, &["--density", "positive"]);
    }
    let out = msmcts([
        "generate",
        "--objects",
        "4",
        "--seed",
        "0",
        "--density",
        "8",
    ]);
    assert_bad_input(&out, &["--density", "only with --scaled"]);
    let out = msmcts(["bench", "--per-count", "1", "--objects", "4,5,4"]);
    assert_bad_input(&out, &["--objects", "4 appears twice"]);
}

/// `bench merge` refuses what is not one whole run's shards, naming the file.
#[test]
fn merge_refuses_what_is_not_one_runs_shards() {
    let dir = scratch("refuse");
    let args = [
        "--planners",
        "ms-mcts",
        "--objects",
        "4",
        "--per-count",
        "2",
        "--iterations",
        "500",
    ];
    let run = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        bench(&args, extra, &out);
        out
    };
    let s1 = run("s1", &["--shard", "1/2"]);
    let s2 = run("s2", &["--shard", "2/2"]);
    let t2 = run("t2", &["--shard", "2/3"]);
    let seed = run("seed", &["--shard", "2/2", "--seed", "9"]);
    let walls = run("walls", &["--shard", "2/2", "--check-walls"]);
    let anytime = run("anytime", &["--shard", "2/2", "--anytime"]);
    assert_eq!(json(&anytime.join("bench.json"))["anytime"], true);
    let whole = run("whole", &[]);
    assert_eq!(json(&whole.join("bench.json"))["anytime"], false);
    let out = dir.join("merged");
    let name = |p: &Path, f: &str| p.join(f).display().to_string();

    let r = merge(std::slice::from_ref(&s1), &out);
    assert_bad_input(&r, &["shard 2/2 missing"]);
    let r = merge(&[s1.clone(), s1.clone()], &out);
    assert_bad_input(&r, &[&name(&s1, "bench.json"), "shard 1/2 again"]);
    let r = merge(&[s1.clone(), t2.clone()], &out);
    assert_bad_input(
        &r,
        &[&name(&t2, "bench.json"), "shard 2/3", "different numbers"],
    );
    let r = merge(&[s1.clone(), seed.clone()], &out);
    assert_bad_input(&r, &[&name(&seed, "bench.json"), "setting seed is 9 but 0"]);
    let r = merge(&[s1.clone(), walls.clone()], &out);
    assert_bad_input(
        &r,
        &[
            &name(&walls, "bench.json"),
            "setting check_walls is true but false",
        ],
    );
    let r = merge(&[s1.clone(), anytime.clone()], &out);
    assert_bad_input(
        &r,
        &[
            &name(&anytime, "bench.json"),
            "setting anytime is true but false",
        ],
    );
    let r = merge(&[s1.clone(), whole.clone()], &out);
    assert_bad_input(&r, &[&name(&whole, "bench.json"), "not a shard"]);
    let r = merge(&[s1.clone(), dir.join("nowhere")], &out);
    assert_bad_input(&r, &["nowhere", "bench.json", "cannot read"]);
    let r = msmcts(["bench", "merge", "--out", "x"]);
    assert_bad_input(&r, &["no shard directories"]);
    let r = msmcts([
        "bench".as_ref(),
        "merge".as_ref(),
        s1.as_os_str(),
        s2.as_os_str(),
    ]);
    assert_bad_input(&r, &["--out", "missing"]);
    assert!(!out.exists(), "nothing merged");

    // A row that is not the shard's, and a cell that is not a number.
    let csv = read(&s2.join("instances.csv"));
    std::fs::write(
        s2.join("instances.csv"),
        csv.replace("paper-n4-s0-1", "paper-n4-s0-0"),
    )
    .expect("write");
    let r = merge(&[s1.clone(), s2.clone()], &out);
    assert_bad_input(
        &r,
        &[
            &name(&s2, "instances.csv"),
            "line 2",
            "expected ms-mcts on paper-n4-s0-1",
        ],
    );
    let mut lines: Vec<String> = csv.lines().map(str::to_string).collect();
    lines[1] = lines[1].replacen(",4,easy,", ",four,easy,", 1);
    std::fs::write(s2.join("instances.csv"), lines.join("\n")).expect("write");
    let r = merge(&[s1.clone(), s2.clone()], &out);
    assert_bad_input(
        &r,
        &[
            &name(&s2, "instances.csv"),
            "line 2: objects: not a whole number",
        ],
    );
    std::fs::write(s2.join("instances.csv"), lines[..1].join("\n")).expect("write");
    let r = merge(&[s1.clone(), s2.clone()], &out);
    assert_bad_input(&r, &[&name(&s2, "instances.csv"), "0 rows", "has 1"]);
    std::fs::write(s2.join("bench.json"), "{}").expect("write");
    let r = merge(&[s1.clone(), s2.clone()], &out);
    assert_bad_input(&r, &[&name(&s2, "bench.json"), "not a bench.json"]);

    // Restored, they merge.
    bench(&args, &["--shard", "2/2"], &s2);
    let r = merge(&[s1, s2], &out);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
}
