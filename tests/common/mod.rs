//! Helpers shared by the command-line test binaries: running `msmcts`, reading its output,
//! scratch directories and fixtures. Each test binary compiles its own copy and uses a part.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::{Value, json};

/// A fresh directory for one test, below the target's temporary directory, named after the
/// test binary and the test.
pub fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(env!("CARGO_CRATE_NAME"))
        .join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write fixture");
    path
}

/// Writes `value` as pretty JSON to `dir/name` and returns the path.
pub fn write_json(dir: &Path, name: &str, value: &Value) -> PathBuf {
    write(
        dir,
        name,
        &serde_json::to_string_pretty(value).expect("json"),
    )
}

/// Runs the `msmcts` binary with `args`.
pub fn msmcts<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    Command::new(env!("CARGO_BIN_EXE_msmcts"))
        .args(args)
        .output()
        .expect("run msmcts")
}

/// The exit status.
pub fn code(out: &Output) -> i32 {
    out.status.code().expect("exit status")
}

/// Standard output as text.
pub fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Standard error as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Standard output parsed as JSON (panics with the text when it is not).
pub fn stdout_json(out: &Output) -> Value {
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {}", stdout(out)))
}

/// The two-disc swap of docs/MODEL.md, *File formats*: `a` and `b` each block the other's goal
/// tunnel from the start.
pub fn spec_instance() -> Value {
    json!({
        "workspace": {"width": 20.0, "depth": 20.0},
        "robot": {"home": [10.0, -2.0], "path_width": 4.0},
        "object_radius": 1.0,
        "objects": [
            {"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
            {"id": "b", "start": [15.0, 5.0], "goal": [5.0, 15.0], "radius": 0.9}
        ]
    })
}

/// A cyclic goal dependency: `a` at its goal blocks the goal tunnel of `b` and vice versa, so
/// whichever is placed last cannot be placed. No plan exists.
pub fn cyclic_instance() -> Value {
    json!({
        "workspace": {"width": 20.0, "depth": 20.0},
        "robot": {"home": [10.0, -2.0], "path_width": 4.0},
        "object_radius": 1.0,
        "objects": [
            {"id": "a", "start": [3.0, 15.0], "goal": [10.0, 6.0]},
            {"id": "b", "start": [17.0, 15.0], "goal": [11.9, 6.7]}
        ]
    })
}

/// Exit 2, nothing on stdout, one `error:` line on stderr that mentions every `needle`.
pub fn assert_bad_input(out: &Output, needles: &[&str]) {
    assert_eq!(code(out), 2, "stderr: {}", stderr(out));
    assert!(out.stdout.is_empty(), "stdout not empty: {}", stdout(out));
    let err = stderr(out);
    assert!(err.starts_with("error: "), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one message: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr {err:?} lacks {n:?}");
    }
}

/// Plans `instance` (written to `scene.json` in a scratch directory for `test`) and expects bad
/// input: [`assert_bad_input`] naming the file and every needle.
pub fn assert_bad_instance(test: &str, instance: &Value, needles: &[&str]) {
    let dir = scratch(test);
    let path = write_json(&dir, "scene.json", instance);
    let out = msmcts([
        "plan".as_ref(),
        path.as_os_str(),
        "--time-limit".as_ref(),
        "2".as_ref(),
    ]);
    let mut all = vec!["scene.json"];
    all.extend_from_slice(needles);
    assert_bad_input(&out, &all);
}
