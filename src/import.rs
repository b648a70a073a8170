//! `msmcts import-authors RAW_DIR OUT_DIR`: converts the stored test cases of the MS-MCTS paper's
//! authors (`test_<i>.txt`) into instance files `OUT_DIR/test_<i>.json` (docs/MODEL.md,
//! *File formats* and *The benchmark suite*).
//!
//! A raw file is a `curr config` line, one row `x y radius colour` per object (the start
//! arrangement), a `goal config` line and as many rows again (the goal arrangement); the colour
//! names the object in both blocks. The authors' floor is 20 x 20 with discs reaching from -1,
//! their robot home (10, -2) and their path width 4, so every coordinate (the home included) is
//! shifted by +1: the floor becomes [0, 20] x [0, 20] and the home (11, -1), and all relative
//! geometry is unchanged. An object carries its own `radius` only where it differs from 1.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use rearrangement::scene::{Instance, ObjectSpec, Robot, Scene, Workspace};

use crate::error::{self, CliError};

/// Shift added to every raw coordinate.
pub const SHIFT: f64 = 1.0;
/// Floor width of the converted instances.
pub const WIDTH: f64 = 20.0;
/// Floor depth of the converted instances.
pub const DEPTH: f64 = 20.0;
/// The authors' robot home, before the shift.
pub const HOME_RAW: [f64; 2] = [10.0, -2.0];
/// The authors' path width.
pub const PATH_WIDTH: f64 = 4.0;
/// The default object radius of the converted instances.
pub const OBJECT_RADIUS: f64 = 1.0;

const START_HEADER: &str = "curr config";
const GOAL_HEADER: &str = "goal config";

/// Options of `msmcts import-authors`.
#[derive(Debug, Args)]
pub struct ImportArgs {
    /// The folder of the authors' `test_<i>.txt` files (their `MCTS/test_cases/`); other files
    /// in it are ignored.
    pub raw_dir: PathBuf,
    /// Where to write `test_<i>.json` (created if missing).
    pub out_dir: PathBuf,
}

/// What is wrong with one raw file: the line (1-based) and the problem.
#[derive(Debug, Clone, PartialEq)]
pub struct RawError {
    /// The line the problem is on (one past the last line for a missing line).
    pub line: usize,
    /// What is wrong.
    pub problem: String,
}

impl RawError {
    fn new(line: usize, problem: impl Into<String>) -> Self {
        RawError {
            line,
            problem: problem.into(),
        }
    }
}

/// One row `x y radius colour`.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    line: usize,
    x: f64,
    y: f64,
    radius: f64,
    colour: String,
}

/// A converted file: the instance and its JSON text (checked by [`Scene::from_json`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Converted {
    /// The instance.
    pub instance: Instance,
    /// Its JSON text, as written to the output file.
    pub json: String,
}

fn number(line: usize, field: &str, text: &str) -> Result<f64, RawError> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(RawError::new(
            line,
            format!("{field}: {text:?} is not a finite number"),
        )),
        Err(_) => Err(RawError::new(
            line,
            format!("{field}: {text:?} is not a number"),
        )),
    }
}

fn row(line: usize, text: &str) -> Result<Row, RawError> {
    let parts: Vec<&str> = text.split_whitespace().collect();
    if parts.len() != 4 {
        return Err(RawError::new(
            line,
            format!(
                "expected a row \"x y radius colour\", found {text:?} ({} fields)",
                parts.len()
            ),
        ));
    }
    Ok(Row {
        line,
        x: number(line, "x", parts[0])?,
        y: number(line, "y", parts[1])?,
        radius: number(line, "radius", parts[2])?,
        colour: parts[3].to_string(),
    })
}

/// Rejects a colour seen twice in one block.
fn unique_colours(rows: &[Row]) -> Result<(), RawError> {
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for r in rows {
        if let Some(first) = seen.insert(r.colour.as_str(), r.line) {
            return Err(RawError::new(
                r.line,
                format!("duplicate colour {:?} (also line {first})", r.colour),
            ));
        }
    }
    Ok(())
}

/// Parses the text of one raw file into its start rows and goal rows, in file order.
fn parse(text: &str) -> Result<(Vec<Row>, Vec<Row>), RawError> {
    let mut lines: Vec<&str> = text.lines().map(str::trim).collect();
    while lines.last() == Some(&"") {
        lines.pop();
    }
    match lines.first() {
        None => return Err(RawError::new(1, "the file is empty")),
        Some(&first) if first != START_HEADER => {
            return Err(RawError::new(
                1,
                format!("expected the header {START_HEADER:?}, found {first:?}"),
            ));
        }
        Some(_) => {}
    }
    let Some(g) = lines.iter().position(|&l| l == GOAL_HEADER) else {
        return Err(RawError::new(
            lines.len() + 1,
            format!("end of the file, but no {GOAL_HEADER:?} line came"),
        ));
    };
    if let Some(i) =
        (1..lines.len()).find(|&i| i != g && [START_HEADER, GOAL_HEADER].contains(&lines[i]))
    {
        return Err(RawError::new(
            i + 1,
            format!("a second {:?} line", lines[i]),
        ));
    }
    let block = |from: usize, to: usize| -> Result<Vec<Row>, RawError> {
        (from..to).map(|i| row(i + 1, lines[i])).collect()
    };
    let start = block(1, g)?;
    let goal = block(g + 1, lines.len())?;
    if start.len() != goal.len() {
        return Err(RawError::new(
            g + 1,
            format!(
                "{} rows in the {START_HEADER:?} block but {} in the {GOAL_HEADER:?} block",
                start.len(),
                goal.len()
            ),
        ));
    }
    unique_colours(&start)?;
    unique_colours(&goal)?;
    if let Some(r) = goal
        .iter()
        .find(|r| !start.iter().any(|s| s.colour == r.colour))
    {
        return Err(RawError::new(
            r.line,
            format!("colour {:?} is not in the {START_HEADER:?} block", r.colour),
        ));
    }
    Ok((start, goal))
}

/// Converts the text of one raw file into an instance whose JSON parses with
/// [`Scene::from_json`]; an invalid arrangement is reported at the line of the offending row.
pub fn convert(text: &str) -> Result<Converted, RawError> {
    let (start, goal) = parse(text)?;
    // `parse` checked that every start colour has exactly one goal row.
    let goal_of: HashMap<&str, &Row> = goal.iter().map(|r| (r.colour.as_str(), r)).collect();
    let mut lines = Vec::with_capacity(start.len());
    let mut objects = Vec::with_capacity(start.len());
    for s in &start {
        let Some(&g) = goal_of.get(s.colour.as_str()) else {
            return Err(RawError::new(
                s.line,
                format!("colour {:?} is not in the {GOAL_HEADER:?} block", s.colour),
            ));
        };
        if g.radius != s.radius {
            return Err(RawError::new(
                g.line,
                format!(
                    "{:?} has radius {} here but {} at its start (line {})",
                    s.colour, g.radius, s.radius, s.line
                ),
            ));
        }
        lines.push((s.line, g.line, s.radius));
        objects.push(ObjectSpec {
            id: s.colour.clone(),
            start: [s.x + SHIFT, s.y + SHIFT],
            goal: [g.x + SHIFT, g.y + SHIFT],
            radius: (s.radius != OBJECT_RADIUS).then_some(s.radius),
            shape: None,
            half_extents: None,
            start_angle: None,
            goal_angle: None,
        });
    }
    let instance = Instance {
        workspace: Workspace {
            width: WIDTH,
            depth: DEPTH,
        },
        robot: Robot {
            home: [HOME_RAW[0] + SHIFT, HOME_RAW[1] + SHIFT],
            path_width: PATH_WIDTH,
        },
        object_radius: OBJECT_RADIUS,
        objects,
        obstacles: Vec::new(),
        check_walls: None,
        object_height: None,
        shelf_height: None,
    };
    let json = format!("{}\n", instance.to_json());
    if let Err(e) = Scene::from_json(&json) {
        return Err(RawError::new(
            line_of_field(&e.field, &lines).unwrap_or(1),
            e.to_string(),
        ));
    }
    Ok(Converted { instance, json })
}

/// The raw line behind a field of the converted instance: the start row of `objects[i]` (its
/// goal row for `objects[i].goal`), or, for a path too narrow, the first row of the largest
/// radius. `lines` holds each object's start line, goal line and radius.
fn line_of_field(field: &str, lines: &[(usize, usize, f64)]) -> Option<usize> {
    if field == "robot.path_width" {
        let widest = lines.iter().map(|l| l.2).fold(0.0, f64::max);
        return lines.iter().find(|l| l.2 == widest).map(|l| l.0);
    }
    let rest = field.strip_prefix("objects[")?;
    let (index, rest) = rest.split_once(']')?;
    let (start_line, goal_line, _) = *lines.get(index.parse::<usize>().ok()?)?;
    if rest.starts_with(".goal") {
        Some(goal_line)
    } else {
        Some(start_line)
    }
}

/// The number `i` of a file named `test_<i>.txt`, as its digits.
fn test_number(name: &str) -> Option<&str> {
    let digits = name.strip_prefix("test_")?.strip_suffix(".txt")?;
    (!digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())).then_some(digits)
}

/// What [`import_dir`] did: how many files, and how many instances of each object count.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Summary {
    /// Files converted.
    pub files: usize,
    /// Instances per object count.
    pub objects: BTreeMap<usize, usize>,
}

impl Summary {
    /// The one-line summary `import-authors` prints on stderr, such as `converted 200 files into
    /// authors: 40 of 4 objects, 40 of 5 objects, ...`.
    pub fn line(&self, out_dir: &Path) -> String {
        let counts: Vec<String> = self
            .objects
            .iter()
            .map(|(n, k)| format!("{k} of {n} objects"))
            .collect();
        format!(
            "converted {} files into {}: {}",
            self.files,
            out_dir.display(),
            counts.join(", ")
        )
    }
}

/// Converts every `test_<i>.txt` of `raw_dir` (in the order of `i`) into `out_dir/test_<i>.json`.
/// Every file is converted and checked before anything is written, so a bad file leaves
/// `out_dir` untouched.
pub fn import_dir(raw_dir: &Path, out_dir: &Path) -> Result<Summary, CliError> {
    let entries =
        std::fs::read_dir(raw_dir).map_err(|e| CliError::io(raw_dir, "read the directory", &e))?;
    let mut names = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| CliError::io(raw_dir, "read the directory", &e))?;
        let name = entry.file_name();
        if let Some(name) = name.to_str() {
            if let Some(digits) = test_number(name) {
                let trimmed = digits.trim_start_matches('0');
                names.push(((trimmed.len(), trimmed.to_string()), name.to_string()));
            }
        }
    }
    if names.is_empty() {
        return Err(CliError::usage(format!(
            "{}: no test_<i>.txt files in this directory",
            raw_dir.display()
        )));
    }
    names.sort();
    let mut converted = Vec::with_capacity(names.len());
    let mut summary = Summary::default();
    for (_, name) in &names {
        let path = raw_dir.join(name);
        let text = error::read_text(&path)?;
        let c = convert(&text).map_err(|e| {
            CliError(format!(
                "{}: line {}: {}",
                path.display(),
                e.line,
                e.problem
            ))
        })?;
        summary.files += 1;
        *summary.objects.entry(c.instance.objects.len()).or_insert(0) += 1;
        let stem = name.strip_suffix(".txt").unwrap_or(name);
        converted.push((out_dir.join(format!("{stem}.json")), c.json));
    }
    std::fs::create_dir_all(out_dir)
        .map_err(|e| CliError::io(out_dir, "create the directory", &e))?;
    for (path, json) in &converted {
        error::write_text(path, json)?;
    }
    Ok(summary)
}

/// Runs `msmcts import-authors`.
pub fn run(args: &ImportArgs) -> Result<ExitCode, CliError> {
    let summary = import_dir(&args.raw_dir, &args.out_dir)?;
    eprintln!("{}", summary.line(&args.out_dir));
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO: &str =
        "curr config\n10 7 1 red\n4 6 0.5 navy\ngoal config\n2 7 0.5 navy\n13 17 1 red\n";

    #[test]
    fn rows_are_shifted_and_matched_by_colour() {
        let c = convert(TWO).expect("converts");
        let i = &c.instance;
        assert_eq!(i.robot.home, [11.0, -1.0]);
        assert_eq!(i.robot.path_width, 4.0);
        assert_eq!((i.workspace.width, i.workspace.depth), (20.0, 20.0));
        assert_eq!(i.object_radius, 1.0);
        assert_eq!(i.objects.len(), 2);
        assert_eq!(i.objects[0].id, "red");
        assert_eq!(i.objects[0].start, [11.0, 8.0]);
        assert_eq!(i.objects[0].goal, [14.0, 18.0]);
        assert_eq!(i.objects[0].radius, None);
        assert_eq!(i.objects[1].id, "navy");
        assert_eq!(i.objects[1].start, [5.0, 7.0]);
        assert_eq!(i.objects[1].goal, [3.0, 8.0]);
        assert_eq!(i.objects[1].radius, Some(0.5));
        assert_eq!(Instance::from_json(&c.json).expect("json"), *i);
    }

    #[test]
    fn blank_lines_at_the_end_and_windows_line_ends_are_fine() {
        let text = TWO.replace('\n', "\r\n") + "\r\n\r\n";
        assert_eq!(convert(&text), convert(TWO));
    }

    #[test]
    fn an_empty_arrangement_is_an_empty_instance() {
        let c = convert("curr config\ngoal config\n").expect("converts");
        assert!(c.instance.objects.is_empty());
    }

    fn err(text: &str) -> RawError {
        convert(text).expect_err("rejected")
    }

    #[test]
    fn errors_name_the_line() {
        assert_eq!(err("").line, 1);
        assert_eq!(err("goal config\n").line, 1);
        assert_eq!(err("curr config\n1 1 1 a\n").line, 3);
        assert_eq!(err("curr config\n1 1 1\ngoal config\n1 1 1 a\n").line, 2);
        assert_eq!(err("curr config\n1 1 1 a\ngoal config\n1 x 1 a\n").line, 4);
        assert_eq!(err("curr config\n1 1 1 a\ngoal config\n").line, 3);
        assert_eq!(
            err("curr config\n1 1 1 a\n9 9 1 a\ngoal config\n1 1 1 a\n5 5 1 b\n").line,
            3
        );
        assert_eq!(err("curr config\n1 1 1 a\ngoal config\n1 1 1 b\n").line, 4);
        assert_eq!(err("curr config\n1 1 1 a\ngoal config\n1 1 2 a\n").line, 4);
        assert_eq!(
            err("curr config\n1 1 1 a\ngoal config\n1 1 inf a\n").line,
            4
        );
    }

    #[test]
    fn an_invalid_arrangement_is_reported_at_its_row() {
        // The goals of a and b overlap: b's goal row is line 6.
        let e = err("curr config\n1 1 1 a\n9 9 1 b\ngoal config\n5 5 1 a\n5.5 5 1 b\n");
        assert_eq!(e.line, 6, "{e:?}");
        assert!(e.problem.contains("objects[1].goal"), "{e:?}");
        // A start outside the floor: -1 shifts to 0, so a radius-1 disc pokes out.
        let e = err("curr config\n1 -1 1 a\ngoal config\n5 5 1 a\n");
        assert_eq!(e.line, 2, "{e:?}");
        assert!(e.problem.contains("objects[0].start"), "{e:?}");
    }

    #[test]
    fn only_test_files_count() {
        assert_eq!(test_number("test_12.txt"), Some("12"));
        assert_eq!(test_number("test_.txt"), None);
        assert_eq!(test_number("test_1a.txt"), None);
        assert_eq!(test_number("test_1.json"), None);
        assert_eq!(test_number("README.md"), None);
    }
}
