//! A benchmark in shards (docs/MODEL.md, *Command line*): `msmcts bench --shard K/N` plans the
//! instances whose index `i` has `i mod N = K - 1`, with the seeds of the whole run, and writes
//! its settings to `bench.json`; `msmcts bench merge DIR... --out DIR` checks that the shards
//! belong to one run and are all there, once each, and writes the files of the unsharded run.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::report;
use super::stats::Record;
use crate::error::{self, CliError};
use crate::generate::Suite;

/// Shard `k` of `n` (`1 <= k <= n`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, from 1.
    pub k: usize,
    /// How many shards.
    pub n: usize,
}

impl Shard {
    /// Parses `K/N` (`--shard`): two whole numbers with `1 <= K <= N`.
    pub fn parse(text: &str) -> Result<Shard, CliError> {
        let malformed = || {
            CliError::usage(format!(
                "--shard: expected K/N, two whole numbers with 1 <= K <= N (as 3/8), got {text:?}"
            ))
        };
        let (k, n) = text.split_once('/').ok_or_else(malformed)?;
        let whole = |s: &str| {
            if s.is_empty() || !s.bytes().all(|b| b.is_ascii_digit()) {
                return Err(malformed());
            }
            s.parse::<usize>().map_err(|_| malformed())
        };
        let (k, n) = (whole(k)?, whole(n)?);
        if n == 0 {
            return Err(CliError::usage(format!(
                "--shard: N (the number of shards) must be at least 1, got {text:?}"
            )));
        }
        if k == 0 || k > n {
            return Err(CliError::usage(format!(
                "--shard: K must be between 1 and N = {n}, got {text:?}"
            )));
        }
        Ok(Shard { k, n })
    }

    /// Whether the instance of index `i` belongs to this shard: `i mod N = K - 1`.
    pub fn holds(self, i: usize) -> bool {
        i % self.n == self.k - 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// `bench.json`: the settings of a run, everything its rows depend on (not `--jobs`, not
/// `--out`, not the instance directory's path, no timings), so that the shards of one run have
/// equal settings but for `shard`, and a merged run writes the unsharded run's file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// `--seed`.
    pub seed: u64,
    /// The planners, in the order of the rows.
    pub planners: Vec<String>,
    /// `--time-limit` in seconds.
    pub time_limit: f64,
    /// `--iterations`.
    pub iterations: Option<u64>,
    /// `--per-count` of a generated suite (`null` with `--instances`).
    pub per_count: Option<usize>,
    /// The object counts of a generated suite (`null` with `--instances`).
    pub objects: Option<Vec<usize>>,
    /// `--obstacles`.
    pub obstacles: Option<usize>,
    /// `--boxes`: movable boxes per generated instance (`null` without it).
    pub boxes: Option<usize>,
    /// `--scaling`: the scaled suite and the sweep's outputs.
    pub scaling: bool,
    /// The scaled suite's density (`null` without `--scaling`).
    pub density: Option<f64>,
    /// `--check-walls`: every instance planned and judged with its walls checked.
    pub check_walls: bool,
    /// `--anytime`: every plan improved until its budget ends (absent in older files: `false`).
    #[serde(default)]
    pub anytime: bool,
    /// `--shard` (`null` for a whole run).
    pub shard: Option<Shard>,
    /// The version of `msmcts` that ran.
    pub version: String,
    /// `--threads` (plans depend on it).
    pub threads: usize,
    /// With `--instances`: the instance file names, sorted (the whole run's, in every shard).
    pub instances: Option<Vec<String>>,
}

/// One instance of a run, before it is generated or read: its name and its index `i` (the
/// per-count index of a generated suite, the index in the sorted file list of a directory).
#[derive(Debug, Clone, PartialEq)]
pub struct CaseName {
    /// The instance name of the rows.
    pub name: String,
    /// The index `i` that decides the shard.
    pub index: usize,
}

impl Settings {
    /// The suite of a generated run.
    pub fn suite(&self) -> Suite {
        if self.scaling {
            Suite::Scaled(
                self.density
                    .unwrap_or(rearrangement::generate::SCALED_DENSITY),
            )
        } else {
            Suite::Paper
        }
    }

    /// Every instance of the whole run, in the order of the rows.
    pub fn cases(&self) -> Result<Vec<CaseName>, String> {
        if let Some(files) = &self.instances {
            return Ok(files
                .iter()
                .enumerate()
                .map(|(index, name)| CaseName {
                    name: name.clone(),
                    index,
                })
                .collect());
        }
        let (Some(counts), Some(per_count)) = (&self.objects, self.per_count) else {
            return Err("neither instances nor objects and per_count".to_string());
        };
        let suite = self.suite();
        Ok(counts
            .iter()
            .flat_map(|&n| {
                (0..per_count).map(move |index| CaseName {
                    name: suite.stem(n, self.seed, index, self.obstacles),
                    index,
                })
            })
            .collect())
    }

    /// `bench.json`'s text.
    pub fn to_json(&self) -> String {
        let text = serde_json::to_string_pretty(self).unwrap_or_else(|_| "{}".to_string());
        format!("{text}\n")
    }
}

/// Options of `msmcts bench merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The output directories of the shards (each with bench.json and instances.csv).
    #[arg(value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Write the merged run's files here (created if missing).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// A shard's directory, read and checked.
struct Part {
    dir: PathBuf,
    settings: Settings,
    shard: Shard,
    records: Vec<Record>,
}

/// The settings as JSON keys, without `shard`.
fn keys(settings: &Settings) -> serde_json::Map<String, Value> {
    match serde_json::to_value(settings) {
        Ok(Value::Object(mut m)) => {
            m.remove("shard");
            m
        }
        _ => serde_json::Map::new(),
    }
}

/// A short rendering of a setting for a message (long lists cut).
fn short(v: &Value) -> String {
    let text = v.to_string();
    if text.chars().count() > 60 {
        format!("{}...", text.chars().take(57).collect::<String>())
    } else {
        text
    }
}

fn read_settings(dir: &Path) -> Result<(Settings, Shard), CliError> {
    let path = dir.join("bench.json");
    let text = error::read_text(&path)?;
    let settings: Settings = serde_json::from_str(&text)
        .map_err(|e| CliError::usage(format!("{}: not a bench.json: {e}", path.display())))?;
    let shard = settings.shard.ok_or_else(|| {
        CliError::usage(format!(
            "{}: not a shard (its shard is null: a whole run)",
            path.display()
        ))
    })?;
    if shard.n == 0 || shard.k == 0 || shard.k > shard.n {
        return Err(CliError::usage(format!(
            "{}: shard: {shard} is not a shard (1 <= K <= N)",
            path.display()
        )));
    }
    Ok((settings, shard))
}

/// Reads the shards, checks that they are one run's `1/N .. N/N`, once each, and returns the
/// merged settings (`shard: null`) and the rows in the order of the unsharded run.
fn join(dirs: &[PathBuf]) -> Result<(Settings, Vec<Record>), CliError> {
    let mut parts: Vec<Part> = Vec::new();
    for dir in dirs {
        let (settings, shard) = read_settings(dir)?;
        let path = dir.join("bench.json");
        if let Some(first) = parts.first() {
            let first_path = first.dir.join("bench.json");
            let (a, b) = (keys(&first.settings), keys(&settings));
            for (key, va) in &a {
                let vb = b.get(key).unwrap_or(&Value::Null);
                if va != vb {
                    return Err(CliError::usage(format!(
                        "{}: setting {key} is {} but {} in {}: not shards of one run",
                        path.display(),
                        short(vb),
                        short(va),
                        first_path.display()
                    )));
                }
            }
            if shard.n != first.shard.n {
                return Err(CliError::usage(format!(
                    "{}: shard {shard} but {} is shard {}: different numbers of shards",
                    path.display(),
                    first_path.display(),
                    first.shard
                )));
            }
        }
        if let Some(twin) = parts.iter().find(|p| p.shard == shard) {
            return Err(CliError::usage(format!(
                "{}: shard {shard} again (already in {})",
                path.display(),
                twin.dir.join("bench.json").display()
            )));
        }
        let csv_path = dir.join("instances.csv");
        let records = report::parse_instances_csv(&error::read_text(&csv_path)?)
            .map_err(|e| CliError::usage(format!("{}: {e}", csv_path.display())))?;
        parts.push(Part {
            dir: dir.clone(),
            settings,
            shard,
            records,
        });
    }
    let Some(first) = parts.first() else {
        return Err(CliError::usage(
            "bench merge: no shard directories given (bench merge DIR... --out DIR)",
        ));
    };
    let n = first.shard.n;
    let missing: Vec<String> = (1..=n)
        .filter(|k| parts.iter().all(|p| p.shard.k != *k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(CliError::usage(format!(
            "bench merge: shard {} missing ({} of {n} given)",
            missing.join(", "),
            parts.len()
        )));
    }
    let cases = first
        .settings
        .cases()
        .map_err(|e| CliError::usage(format!("{}: {e}", first.dir.join("bench.json").display())))?;
    let planners = &first.settings.planners;
    // Each shard's rows must be exactly its instances, planner-major, in the run's order.
    let mut slots: Vec<Vec<Option<Record>>> = vec![vec![None; cases.len()]; planners.len()];
    for part in &parts {
        let expected: Vec<(usize, usize)> = (0..planners.len())
            .flat_map(|p| {
                cases
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| part.shard.holds(c.index))
                    .map(move |(c, _)| (p, c))
            })
            .collect();
        let path = part.dir.join("instances.csv");
        if expected.len() != part.records.len() {
            return Err(CliError::usage(format!(
                "{}: {} rows, but shard {} of this run has {} ({} planners x {} instances)",
                path.display(),
                part.records.len(),
                part.shard,
                expected.len(),
                planners.len(),
                expected.len() / planners.len().max(1)
            )));
        }
        for (row, (&(p, c), r)) in expected.iter().zip(&part.records).enumerate() {
            if r.planner != planners[p] || r.instance != cases[c].name {
                return Err(CliError::usage(format!(
                    "{}: line {}: {} on {}, expected {} on {}",
                    path.display(),
                    row + 2,
                    r.planner,
                    r.instance,
                    planners[p],
                    cases[c].name
                )));
            }
            slots[p][c] = Some(r.clone());
        }
    }
    let mut settings = first.settings.clone();
    settings.shard = None;
    let records = slots.into_iter().flatten().flatten().collect();
    Ok((settings, records))
}

/// Runs `msmcts bench merge`.
pub fn run(args: &MergeArgs) -> Result<ExitCode, CliError> {
    let Some(out) = &args.out else {
        return Err(CliError::usage(
            "bench merge: --out: missing (bench merge DIR... --out DIR)",
        ));
    };
    let (settings, records) = join(&args.dirs)?;
    let header = super::header(
        &settings,
        None,
        records.len() / settings.planners.len().max(1),
        &format!("merged from {} shards", args.dirs.len()),
    );
    std::fs::create_dir_all(out).map_err(|e| CliError::io(out, "create the directory", &e))?;
    super::write_outputs(&settings, &records, &header, Some(out))?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_syntax() {
        assert_eq!(Shard::parse("1/1"), Ok(Shard { k: 1, n: 1 }));
        assert_eq!(Shard::parse("3/8"), Ok(Shard { k: 3, n: 8 }));
        assert_eq!(Shard::parse("8/8").map(|s| s.to_string()), Ok("8/8".into()));
        for bad in [
            "", "3", "3/", "/8", "a/b", "-1/4", "+1/4", "1/4/5", " 1/4", "1.0/4",
        ] {
            let e = Shard::parse(bad).unwrap_err().0;
            assert!(e.starts_with("--shard: expected K/N"), "{bad:?}: {e}");
        }
        let e = Shard::parse("0/0").unwrap_err().0;
        assert!(
            e.contains("N (the number of shards) must be at least 1"),
            "{e}"
        );
        for bad in ["0/4", "5/4"] {
            let e = Shard::parse(bad).unwrap_err().0;
            assert!(e.contains("K must be between 1 and N = 4"), "{e}");
        }
    }

    #[test]
    fn shards_partition_the_indices() {
        let n = 3;
        for i in 0..20 {
            let owners: Vec<usize> = (1..=n).filter(|&k| Shard { k, n }.holds(i)).collect();
            assert_eq!(owners, [i % n + 1]);
        }
    }

    #[test]
    fn case_names_follow_the_suite() {
        let mut s = Settings {
            seed: 4,
            planners: vec!["ms-mcts".into()],
            time_limit: 10.0,
            iterations: None,
            per_count: Some(2),
            objects: Some(vec![12, 16]),
            obstacles: None,
            boxes: None,
            scaling: true,
            density: Some(8.0),
            check_walls: false,
            anytime: false,
            shard: None,
            version: "0".into(),
            threads: 1,
            instances: None,
        };
        let names = |s: &Settings| -> Vec<(String, usize)> {
            s.cases()
                .unwrap_or_default()
                .into_iter()
                .map(|c| (c.name, c.index))
                .collect()
        };
        assert_eq!(
            names(&s),
            [
                ("scaled-n12-s4-d8-0".to_string(), 0),
                ("scaled-n12-s4-d8-1".to_string(), 1),
                ("scaled-n16-s4-d8-0".to_string(), 0),
                ("scaled-n16-s4-d8-1".to_string(), 1)
            ]
        );
        s.instances = Some(vec!["a.json".into(), "b.json".into()]);
        assert_eq!(
            names(&s),
            [("a.json".to_string(), 0), ("b.json".to_string(), 1)]
        );
        s.instances = None;
        s.objects = None;
        assert!(s.cases().is_err());
        // bench.json reads back.
        let back: Settings = serde_json::from_str(&s.to_json()).expect("bench.json");
        assert_eq!(back, s);
    }
}
