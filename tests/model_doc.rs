//! docs/MODEL.md stays true: its sections are the ones the code cites, its worked example is what
//! the planner and the validator really say, and the help texts cite it.

use std::path::{Path, PathBuf};
use std::process::Command;

use rearrangement::plan::PlanFile;
use rearrangement::planner::PlanOptions;
use rearrangement::registry::{DEFAULT_PLANNER, planner_by_name};
use rearrangement::scene::Scene;
use rearrangement::validate::{Rule, validate, validate_plan_file};

/// The sections every copy of docs/MODEL.md has, in this order.
const SECTIONS: &[&str] = &[
    "Scene",
    "Tunnels and tolerances",
    "Actions and plans",
    "Metrics and lower bounds",
    "File formats",
    "Exit statuses",
    "The benchmark suite",
    "The planners",
    "Command line",
];

/// Sections that later work adds after those, in this order when present.
const LATER_SECTIONS: &[&str] = &[
    "Execution",
    "Static obstacles",
    "Movable boxes",
    "Python",
    "Simulation",
];

/// Names of documents outside the repository that nothing in it may cite (in pieces, so that
/// this file does not contain them either).
const OUTSIDE: [&str; 2] = [concat!("SP", "EC"), concat!("../", "shared")];

/// How a citation starts (built in pieces so that this file does not cite itself).
const CITATION: &str = concat!("docs/MODEL.md", ", *");

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn model() -> String {
    std::fs::read_to_string(root().join("docs/MODEL.md")).expect("docs/MODEL.md is readable")
}

fn headings(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| l.strip_prefix("## "))
        .map(|h| h.trim().to_string())
        .collect()
}

/// The body of section `name` (from its heading to the next `## ` heading).
fn section<'a>(text: &'a str, name: &str) -> &'a str {
    let head = format!("\n## {name}\n");
    let start = text
        .find(&head)
        .unwrap_or_else(|| panic!("no section {name:?}"))
        + head.len();
    let end = text[start..]
        .find("\n## ")
        .map_or(text.len(), |e| start + e);
    &text[start..end]
}

/// The fenced ```json blocks of `text`, in order.
fn json_blocks(text: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("```json\n") {
        let body = &rest[i + "```json\n".len()..];
        let end = body.find("\n```").expect("a closed code block");
        blocks.push(body[..end].to_string());
        rest = &body[end..];
    }
    blocks
}

#[test]
fn the_sections_are_the_documented_ones_in_order() {
    let found = headings(&model());
    assert!(
        found.len() >= SECTIONS.len() && found[..SECTIONS.len()] == *SECTIONS,
        "docs/MODEL.md sections {found:?}"
    );
    let later: Vec<&str> = found[SECTIONS.len()..].iter().map(String::as_str).collect();
    let expected: Vec<&str> = LATER_SECTIONS
        .iter()
        .copied()
        .filter(|s| later.contains(s))
        .collect();
    assert_eq!(later, expected, "sections after *Command line*");
}

/// A citation is the file name, a comma, and section names in asterisks (as in the module docs of
/// the domain crate). Every section name cited in the repository's sources and docs is a section
/// of docs/MODEL.md. Comment markers are removed first, so that a citation broken across two
/// comment lines is read whole.
#[test]
fn every_citation_names_a_real_section() {
    let sections = headings(&model());
    let mut files = Vec::new();
    for dir in [
        "src", "tests", "examples", "benches", "docs", "mcts", "domains",
    ] {
        collect(&root().join(dir), &mut files);
    }
    files.push(root().join("README.md"));
    let mut cited = 0;
    for file in &files {
        let Ok(text) = std::fs::read_to_string(file) else {
            continue;
        };
        let flat: String = text
            .lines()
            .map(|l| {
                let t = l.trim_start();
                let t = t
                    .strip_prefix("//!")
                    .or_else(|| t.strip_prefix("///"))
                    .or_else(|| t.strip_prefix("//"))
                    .unwrap_or(t);
                t.trim().to_string()
            })
            .collect::<Vec<_>>()
            .join(" ")
            .replace("[docs/MODEL.md](docs/MODEL.md)", "docs/MODEL.md");
        for (at, _) in flat.match_indices(CITATION) {
            // The citation runs to the end of its clause.
            let tail = &flat[at + "docs/MODEL.md, ".len()..];
            let end = tail.find([')', ';', ':']).unwrap_or(tail.len());
            let clause: String = tail[..end].chars().take(200).collect();
            for (k, name) in clause.split('*').enumerate() {
                if k % 2 == 1 {
                    cited += 1;
                    assert!(
                        sections.iter().any(|s| s == name),
                        "{}: cites docs/MODEL.md section {name:?}, which does not exist",
                        file.display()
                    );
                }
            }
        }
    }
    assert!(cited > 50, "only {cited} citations found");
}

/// The repository stands on its own: no source, doc or manifest cites a document outside it.
#[test]
fn nothing_cites_documents_outside_the_repository() {
    let mut files = Vec::new();
    collect(&root(), &mut files);
    assert!(files.len() > 50, "only {} files found", files.len());
    let mut hits = Vec::new();
    for file in &files {
        let Ok(text) = std::fs::read_to_string(file) else {
            continue;
        };
        for (n, line) in text.lines().enumerate() {
            if OUTSIDE.iter().any(|o| line.contains(o)) {
                hits.push(format!("{}:{}: {line}", file.display(), n + 1));
            }
        }
    }
    assert!(
        hits.is_empty(),
        "citations of outside documents:\n{}",
        hits.join("\n")
    );
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            if path
                .file_name()
                .is_some_and(|n| n != "target" && !n.to_string_lossy().starts_with('.'))
            {
                collect(&path, out);
            }
        } else if path
            .extension()
            .is_some_and(|x| x == "rs" || x == "md" || x == "toml")
        {
            out.push(path);
        }
    }
}

/// The instance, the plan and the violation shown in *File formats* are what the code says: the
/// default planner with seed 0 writes that plan, and the validator gives those metrics and that
/// message.
#[test]
fn the_worked_example_is_real() {
    let text = model();
    let blocks = json_blocks(section(&text, "File formats"));
    assert!(blocks.len() >= 4, "{} json blocks", blocks.len());
    let scene = Scene::from_json(&blocks[0]).expect("the example instance is valid");
    assert_eq!(scene.ids, ["a", "b"]);
    assert_eq!(scene.radii, [1.0, 0.9]);

    // The plan: what `msmcts plan` (default planner, seed 0, 60 s) writes.
    let shown = PlanFile::from_json(&blocks[1]).expect("the example plan parses");
    assert_eq!(shown.planner.as_deref(), Some(DEFAULT_PLANNER));
    let planner = planner_by_name(DEFAULT_PLANNER).expect("registered");
    let planned = planner
        .plan(&scene, &PlanOptions::default(), 0)
        .expect("the swap is solved");
    let shown_actions = shown.actions(&scene).expect("known ids");
    assert_eq!(planned.actions, shown_actions, "the plan in docs/MODEL.md");
    let m = validate_plan_file(&scene, &shown).expect("the example plan is valid");
    let doc = shown.metrics.expect("the example has metrics");
    assert_eq!(m.steps, doc.steps);
    assert_eq!(m.lower_bound_steps, doc.lower_bound_steps);
    assert_eq!(m.lower_bound_steps_tight, doc.lower_bound_steps_tight);
    assert_eq!((m.steps, m.lower_bound_steps_tight), (3, Some(3)));
    assert_eq!(m.optimality_gap, doc.optimality_gap);
    assert_eq!(m.optimality_gap, Some(0));
    for (got, want) in [
        (m.relocation_distance, doc.relocation_distance),
        (m.gripper_distance, doc.gripper_distance),
        (m.lower_bound_relocation, doc.lower_bound_relocation),
    ] {
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }

    // The unsolved plan file names the cycle the planner reports.
    let unsolved = PlanFile::from_json(&blocks[2]).expect("the unsolved example parses");
    assert!(!unsolved.solved && unsolved.actions.is_empty());

    // The violation: `a` straight to its goal is blocked by `b`.
    let report: serde_json::Value = serde_json::from_str(&blocks[3]).expect("json");
    let straight = PlanFile::from_json(
        r#"{"solved": true, "actions": [{"object": "a", "from": [5.0, 5.0], "to": [15.0, 15.0]}]}"#,
    )
    .expect("plan");
    let v = validate_plan_file(&scene, &straight).expect_err("blocked");
    assert_eq!(v.rule, Rule::PlaceTunnel);
    assert_eq!(v.to_json(), report);

    // The hand plan of the swap: steps 3, relocation 33.150, gripper 78.257.
    let hand = PlanFile::from_json(
        r#"{"solved": true, "actions": [
            {"object": "a", "from": [5.0, 5.0], "to": [2.0, 8.0]},
            {"object": "b", "from": [15.0, 5.0], "to": [5.0, 15.0]},
            {"object": "a", "from": [2.0, 8.0], "to": [15.0, 15.0]}]}"#,
    )
    .expect("plan");
    let hm = validate(&scene, &hand.actions(&scene).expect("ids")).expect("valid");
    assert_eq!(hm.steps, 3);
    assert!((hm.relocation_distance - 33.150).abs() < 5e-4);
    assert!((hm.gripper_distance - 78.257).abs() < 5e-4);
}

/// The help of every command cites docs/MODEL.md where it names a format, and nothing outside
/// the repository.
#[test]
fn help_texts_cite_the_model() {
    for command in ["demo", "plan", "validate", "generate", "render", "bench"] {
        let out = Command::new(env!("CARGO_BIN_EXE_msmcts"))
            .args([command, "--help"])
            .output()
            .expect("msmcts runs");
        assert!(out.status.success(), "{command} --help");
        let help = String::from_utf8_lossy(&out.stdout);
        for outside in OUTSIDE {
            assert!(!help.contains(outside), "{command} --help: {help}");
        }
        if ["plan", "validate", "render"].contains(&command) {
            assert!(
                help.contains("docs/MODEL.md, File formats"),
                "{command} --help: {help}"
            );
        }
    }
}
