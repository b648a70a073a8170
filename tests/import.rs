//! `msmcts import-authors RAW_DIR OUT_DIR`: the MS-MCTS authors' stored test cases become instance
//! files, shifted by +1 (docs/MODEL.md, *The benchmark suite*); every bad file is exit 2 with one
//! message naming the file, the line and the problem. The last test converts the reference set,
//! when present beside the repository, and compares the result with its converted instances.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rearrangement::scene::Scene;
use serde_json::{Value, json};

fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("import")
        .join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

fn import(raw: &Path, out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_msmcts"))
        .arg("import-authors")
        .arg(raw)
        .arg(out)
        .output()
        .expect("run msmcts")
}

/// The instance schema, `docs/schema/instance.json`.
fn instance_schema() -> jsonschema::Validator {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs")
        .join("schema")
        .join("instance.json");
    let text = std::fs::read_to_string(path).expect("schema file");
    jsonschema::draft202012::new(&serde_json::from_str(&text).expect("schema JSON"))
        .expect("schema compiles")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Exit 2, nothing on stdout, one `error:` line on stderr that mentions every `needle`.
fn assert_bad_input(out: &Output, needles: &[&str]) {
    assert_eq!(out.status.code(), Some(2), "stderr: {}", stderr(out));
    assert!(out.stdout.is_empty());
    let err = stderr(out);
    assert!(err.starts_with("error: "), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one message: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr {err:?} lacks {n:?}");
    }
}

/// `test_0.txt` of the authors' set, as published.
const TEST_0: &str = "curr config
10 7 1 yellowgreen
4 6 1 navy
5 17 1 yellow
18 14 1 lightcoral
goal config
13 17 1 yellowgreen
2 7 1 navy
18 11 1 yellow
1 17 1 lightcoral
";

#[test]
fn converts_the_test_files_and_ignores_the_rest() {
    let dir = scratch("converts");
    let raw = dir.join("raw");
    std::fs::create_dir_all(&raw).expect("raw dir");
    std::fs::write(raw.join("test_0.txt"), TEST_0).expect("write");
    // Goal rows in another order, one object of radius 0.5, Windows line ends, a blank tail.
    std::fs::write(
        raw.join("test_12.txt"),
        "curr config\r\n0 0 1 red\r\n 6.5  3 0.5 blue \r\ngoal config\r\n2 9.25 0.5 blue\r\n17 18 1 red\r\n\r\n",
    )
    .expect("write");
    for ignored in [
        "README.md",
        "test_x.txt",
        "test_1.json",
        "test_3.txt.bak",
        "notes.txt",
    ] {
        std::fs::write(raw.join(ignored), "not a test case").expect("write");
    }
    let out_dir = dir.join("out").join("authors");
    let out = import(&raw, &out_dir);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    assert!(out.stdout.is_empty());
    let err = stderr(&out);
    assert_eq!(err.trim_end().lines().count(), 1, "one summary line: {err}");
    assert!(err.contains("converted 2 files"), "{err}");
    assert!(
        err.contains("1 of 2 objects") && err.contains("1 of 4 objects"),
        "{err}"
    );

    let mut written: Vec<String> = std::fs::read_dir(&out_dir)
        .expect("out dir created")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    written.sort();
    assert_eq!(written, ["test_0.json", "test_12.json"]);

    // Every coordinate + 1; the home (10, -2) + 1.
    let header = |objects: Value| {
        json!({
            "workspace": {"width": 20.0, "depth": 20.0},
            "robot": {"home": [11.0, -1.0], "path_width": 4.0},
            "object_radius": 1.0,
            "objects": objects
        })
    };
    assert_eq!(
        read_json(&out_dir.join("test_0.json")),
        header(json!([
            {"id": "yellowgreen", "start": [11.0, 8.0], "goal": [14.0, 18.0]},
            {"id": "navy", "start": [5.0, 7.0], "goal": [3.0, 8.0]},
            {"id": "yellow", "start": [6.0, 18.0], "goal": [19.0, 12.0]},
            {"id": "lightcoral", "start": [19.0, 15.0], "goal": [2.0, 18.0]}
        ]))
    );
    assert_eq!(
        read_json(&out_dir.join("test_12.json")),
        header(json!([
            {"id": "red", "start": [1.0, 1.0], "goal": [18.0, 19.0]},
            {"id": "blue", "start": [7.5, 4.0], "goal": [3.0, 10.25], "radius": 0.5}
        ]))
    );
    let schema = instance_schema();
    for name in &written {
        let text = std::fs::read_to_string(out_dir.join(name)).expect("read");
        Scene::from_json(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(schema.is_valid(&read_json(&out_dir.join(name))), "{name}");
    }
}

/// One bad `test_5.txt` (beside a good `test_0.txt`): exit 2 naming the file, `line N` and
/// the problem, and nothing written.
fn bad_file(test: &str, text: &str, line: usize, needles: &[&str]) {
    let dir = scratch(test);
    let raw = dir.join("raw");
    std::fs::create_dir_all(&raw).expect("raw dir");
    std::fs::write(raw.join("test_0.txt"), TEST_0).expect("write");
    std::fs::write(raw.join("test_5.txt"), text).expect("write");
    let out_dir = dir.join("out");
    let out = import(&raw, &out_dir);
    let at = format!("test_5.txt: line {line}: ");
    let mut all = vec![at.as_str()];
    all.extend_from_slice(needles);
    assert_bad_input(&out, &all);
    assert!(!out_dir.exists(), "nothing is written when a file is bad");
}

#[test]
fn an_empty_file() {
    bad_file("empty", "", 1, &["empty"]);
}

#[test]
fn a_missing_start_header() {
    bad_file(
        "no_start_header",
        "10 7 1 red\ngoal config\n1 1 1 red\n",
        1,
        &["curr config", "10 7 1 red"],
    );
}

#[test]
fn a_missing_goal_header() {
    bad_file(
        "no_goal_header",
        "curr config\n10 7 1 red\n4 6 1 navy\n",
        4,
        &["goal config"],
    );
}

#[test]
fn a_second_header() {
    bad_file(
        "two_goal_headers",
        "curr config\n10 7 1 red\ngoal config\n1 1 1 red\ngoal config\n",
        5,
        &["a second \"goal config\" line"],
    );
    bad_file(
        "two_start_headers",
        "curr config\n10 7 1 red\ncurr config\ngoal config\n1 1 1 red\n",
        3,
        &["a second \"curr config\" line"],
    );
}

#[test]
fn a_row_of_three_fields() {
    bad_file(
        "three_fields",
        "curr config\n10 7 1 red\n4 6 navy\ngoal config\n1 1 1 red\n5 5 1 navy\n",
        3,
        &["x y radius colour", "3 fields"],
    );
}

#[test]
fn a_row_of_five_fields() {
    bad_file(
        "five_fields",
        "curr config\n10 7 1 red\ngoal config\n1 1 1 red extra\n",
        4,
        &["5 fields"],
    );
}

#[test]
fn a_blank_line_inside_a_block() {
    bad_file(
        "blank_line",
        "curr config\n10 7 1 red\n\n4 6 1 navy\ngoal config\n1 1 1 red\n5 5 1 navy\n",
        3,
        &["0 fields"],
    );
}

#[test]
fn a_field_that_is_not_a_number() {
    bad_file(
        "not_a_number",
        "curr config\n10 7 1 red\ngoal config\n1 seven 1 red\n",
        4,
        &["y", "\"seven\"", "not a number"],
    );
    bad_file(
        "radius_not_a_number",
        "curr config\n10 7 big red\ngoal config\n1 1 1 red\n",
        2,
        &["radius", "not a number"],
    );
    bad_file(
        "not_finite",
        "curr config\nnan 7 1 red\ngoal config\n1 1 1 red\n",
        2,
        &["x", "not a finite number"],
    );
}

#[test]
fn a_duplicate_colour() {
    bad_file(
        "duplicate_start",
        "curr config\n10 7 1 red\n4 6 1 red\ngoal config\n1 1 1 red\n5 5 1 navy\n",
        3,
        &["duplicate colour", "\"red\"", "line 2"],
    );
    bad_file(
        "duplicate_goal",
        "curr config\n10 7 1 red\n4 6 1 navy\ngoal config\n1 1 1 red\n9 9 1 red\n",
        6,
        &["duplicate colour", "\"red\"", "line 5"],
    );
}

#[test]
fn colours_that_differ_between_the_blocks() {
    bad_file(
        "colours_differ",
        "curr config\n10 7 1 red\n4 6 1 navy\ngoal config\n1 1 1 red\n5 5 1 blue\n",
        6,
        &["\"blue\"", "curr config"],
    );
}

#[test]
fn a_radius_that_differs_between_start_and_goal() {
    bad_file(
        "radius_differs",
        "curr config\n10 7 1 red\n4 6 1 navy\ngoal config\n1 1 1 red\n5 5 0.5 navy\n",
        6,
        &["\"navy\"", "radius 0.5", "but 1", "line 3"],
    );
}

#[test]
fn a_count_mismatch() {
    bad_file(
        "count_mismatch",
        "curr config\n10 7 1 red\n4 6 1 navy\ngoal config\n1 1 1 red\n",
        4,
        &["2 rows", "but 1"],
    );
}

#[test]
fn an_invalid_arrangement() {
    // Overlapping goals: navy's goal row (line 6) is the second of the pair.
    bad_file(
        "overlapping_goals",
        "curr config\n10 7 1 red\n4 6 1 navy\ngoal config\n5 5 1 red\n6 5 1 navy\n",
        6,
        &["objects[1].goal", "overlaps"],
    );
    // -1 shifts to 0: a radius-1 disc centred there leaves the floor.
    bad_file(
        "outside_the_floor",
        "curr config\n10 -1 1 red\ngoal config\n5 5 1 red\n",
        2,
        &["objects[0].start", "not inside the floor"],
    );
    // A radius above the path half-width 2.
    bad_file(
        "too_wide",
        "curr config\n10 7 2.5 red\ngoal config\n5 8 2.5 red\n",
        2,
        &["robot.path_width"],
    );
}

#[test]
fn an_unreadable_directory_or_file() {
    let dir = scratch("unreadable");
    let missing = dir.join("no-such-dir");
    let out = import(&missing, &dir.join("out"));
    assert_bad_input(&out, &["no-such-dir", "cannot read the directory"]);

    let raw = dir.join("raw");
    std::fs::create_dir_all(raw.join("test_3.txt")).expect("a directory named like a test file");
    let out = import(&raw, &dir.join("out"));
    assert_bad_input(&out, &["test_3.txt", "cannot read the file"]);

    let raw = dir.join("not-utf8");
    std::fs::create_dir_all(&raw).expect("raw dir");
    std::fs::write(raw.join("test_1.txt"), b"curr config\n\xff\xfe\n").expect("write");
    let out = import(&raw, &dir.join("out"));
    assert_bad_input(&out, &["test_1.txt", "cannot read the file"]);

    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).expect("empty dir");
    std::fs::write(empty.join("README.md"), "nothing here").expect("write");
    let out = import(&empty, &dir.join("out"));
    assert_bad_input(&out, &["empty", "no test_<i>.txt files"]);
    assert!(!dir.join("out").exists());
}

#[test]
fn an_out_dir_that_cannot_be_made() {
    let dir = scratch("bad_out");
    let raw = dir.join("raw");
    std::fs::create_dir_all(&raw).expect("raw dir");
    std::fs::write(raw.join("test_0.txt"), TEST_0).expect("write");
    let file = dir.join("a-file");
    std::fs::write(&file, "in the way").expect("write");
    let out = import(&raw, &file.join("out"));
    assert_bad_input(&out, &["a-file", "cannot create the directory"]);
}

/// Equal as JSON values, numbers within `1e-9`; the first difference, if any, by its path.
fn difference(a: &Value, b: &Value, path: &str) -> Option<String> {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64()?, y.as_f64()?);
            ((x - y).abs() > 1e-9).then(|| format!("{path}: {x} vs {y}"))
        }
        (Value::Array(x), Value::Array(y)) => {
            if x.len() != y.len() {
                return Some(format!("{path}: {} vs {} elements", x.len(), y.len()));
            }
            x.iter()
                .zip(y)
                .enumerate()
                .find_map(|(i, (x, y))| difference(x, y, &format!("{path}[{i}]")))
        }
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                (Some(x), Some(y)) => difference(x, y, &format!("{path}.{k}")),
                _ => Some(format!("{path}.{k}: present on one side only")),
            })
        }
        _ => (a != b).then(|| format!("{path}: {a} vs {b}")),
    }
}

#[test]
fn the_difference_check_can_fail() {
    let a = json!({"x": [1.0, 2.0], "id": "a"});
    assert_eq!(
        difference(&a, &json!({"x": [1.0, 2.0 + 1e-12], "id": "a"}), ""),
        None
    );
    assert!(difference(&a, &json!({"x": [1.0, 2.001], "id": "a"}), "").is_some());
    assert!(difference(&a, &json!({"x": [1.0, 2.0], "id": "b"}), "").is_some());
    assert!(difference(&a, &json!({"x": [1.0, 2.0]}), "").is_some());
    assert!(difference(&a, &json!({"x": [1.0], "id": "a"}), "").is_some());
}

/// The reference set: `MSMCTS_AUTHORS_REFERENCE`, else the folder of that name beside the
/// repository, holding `raw/` (the authors' files) and `json/` (their conversion).
fn reference() -> PathBuf {
    match std::env::var_os("MSMCTS_AUTHORS_REFERENCE") {
        Some(dir) => PathBuf::from(dir),
        None => Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("..")
            .join("shared")
            .join("benchmarks")
            .join("ms-mcts-authors"),
    }
}

#[test]
fn the_reference_set_converts_to_its_stored_instances() {
    let reference = reference();
    let (raw, stored) = (reference.join("raw"), reference.join("json"));
    if !raw.is_dir() || !stored.is_dir() {
        eprintln!(
            "skipped: no reference set at {} (set MSMCTS_AUTHORS_REFERENCE)",
            reference.display()
        );
        return;
    }
    let dir = scratch("reference");
    let out_dir = dir.join("json");
    let out = import(&raw, &out_dir);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .expect("listing")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".json"))
            .collect();
        v.sort();
        v
    };
    let ours = names(&out_dir);
    assert_eq!(ours, names(&stored), "the same files");
    assert!(!ours.is_empty());
    let err = stderr(&out);
    assert!(
        err.contains(&format!("converted {} files", ours.len())),
        "{err}"
    );
    let mut counts = std::collections::BTreeMap::new();
    let schema = instance_schema();
    for name in &ours {
        let (a, b) = (
            read_json(&out_dir.join(name)),
            read_json(&stored.join(name)),
        );
        assert!(schema.is_valid(&a), "{name} breaks the instance schema");
        if let Some(d) = difference(&a, &b, "") {
            panic!("{name}: {d}");
        }
        let n = b["objects"].as_array().map_or(0, Vec::len);
        *counts.entry(n).or_insert(0) += 1;
    }
    for (n, k) in counts {
        assert!(err.contains(&format!("{k} of {n} objects")), "{err}");
    }
}
