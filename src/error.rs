//! The one error type of the binary: bad input or bad usage, reported on stderr with exit 2
//! (docs/MODEL.md, *Exit statuses*). Every message names the file (or the option), the field and
//! the problem.

use std::fmt;
use std::path::Path;

use rearrangement::plan::PlanFile;
use rearrangement::scene::{Scene, SceneError};

/// Bad input or bad usage: the process prints `error: <message>` and exits with status 2.
#[derive(Debug, Clone, PartialEq)]
pub struct CliError(pub String);

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CliError {}

impl CliError {
    /// A usage error (a bad option value, a bad combination of options).
    pub fn usage(message: impl Into<String>) -> Self {
        CliError(message.into())
    }

    /// A field of `path` that breaks a rule: `path: field: problem`.
    pub fn input(path: &Path, e: &SceneError) -> Self {
        if e.field.is_empty() {
            CliError(format!("{}: {}", path.display(), e.problem))
        } else {
            CliError(format!("{}: {}: {}", path.display(), e.field, e.problem))
        }
    }

    /// A file that could not be read or written.
    pub fn io(path: &Path, what: &str, e: &std::io::Error) -> Self {
        CliError(format!("{}: cannot {what}: {e}", path.display()))
    }
}

/// Reads a whole text file.
pub fn read_text(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path).map_err(|e| CliError::io(path, "read the file", &e))
}

/// Writes a whole text file.
pub fn write_text(path: &Path, text: &str) -> Result<(), CliError> {
    std::fs::write(path, text).map_err(|e| CliError::io(path, "write the file", &e))
}

/// Reads and checks an instance file (docs/MODEL.md, *Scene* and *File formats*).
pub fn load_scene(path: &Path) -> Result<Scene, CliError> {
    let text = read_text(path)?;
    Scene::from_json(&text).map_err(|e| CliError::input(path, &e))
}

/// Reads a plan file (docs/MODEL.md, *File formats*); object ids are resolved later, by the
/// validator.
pub fn load_plan(path: &Path) -> Result<PlanFile, CliError> {
    let text = read_text(path)?;
    PlanFile::from_json(&text).map_err(|e| CliError::input(path, &e))
}

/// Resolves a planner name, or names the known ones.
pub fn planner(name: &str) -> Result<Box<dyn rearrangement::planner::Planner>, CliError> {
    rearrangement::registry::planner_by_name(name).ok_or_else(|| {
        CliError::usage(format!(
            "--planner: unknown planner {name:?} (known: {})",
            rearrangement::registry::PLANNER_NAMES.join(", ")
        ))
    })
}

/// Resolves a planner name with the number of search threads of `--threads`: an unknown name
/// names the known ones (as [`planner`]), a bad count or a planner that plans on one thread
/// says so.
pub fn planner_with_threads(
    name: &str,
    threads: usize,
) -> Result<Box<dyn rearrangement::planner::Planner>, CliError> {
    planner(name)?;
    rearrangement::registry::check_threads(name, threads)
        .map_err(|e| CliError::usage(format!("--threads: {e}")))?;
    rearrangement::registry::planner_with_threads(name, threads)
        .ok_or_else(|| CliError::usage(format!("--planner: unknown planner {name:?}")))
}

/// Largest accepted `--time-limit` (about 11 days), so that deadlines never overflow.
pub const MAX_TIME_LIMIT_S: f64 = 1e6;

/// Parses a `--time-limit` value in seconds into a duration.
pub fn time_limit(seconds: f64) -> Result<std::time::Duration, CliError> {
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= MAX_TIME_LIMIT_S) {
        return Err(CliError::usage(format!(
            "--time-limit: must be a positive number of seconds up to {MAX_TIME_LIMIT_S}, got {seconds}"
        )));
    }
    Ok(std::time::Duration::from_secs_f64(seconds))
}

/// Writes `text` to stdout. A closed pipe (`msmcts generate | head -1`) is not an error worth a
/// panic: the reader has what it wanted, so write failures are ignored.
pub fn print(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|()| out.flush());
}
