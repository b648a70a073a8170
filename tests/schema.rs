//! The JSON Schemas of `docs/schema/` against the parsers (docs/MODEL.md, *File formats*): every
//! instance and plan the project reads or writes is valid, what the parser rejects as malformed
//! the schema rejects too, and `msmcts schema` prints exactly the files.

mod common;

use common::{cyclic_instance, msmcts, scratch, spec_instance, stdout_json};

use std::path::{Path, PathBuf};

use jsonschema::Validator;
use rearrangement::generate::{SuiteParams, instance, paper_instance};
use rearrangement::plan::PlanFile;
use rearrangement::scene::Scene;
use serde_json::{Value, json};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn schema_path(name: &str) -> PathBuf {
    root()
        .join("docs")
        .join("schema")
        .join(format!("{name}.json"))
}

fn schema(name: &str) -> Value {
    let text = std::fs::read_to_string(schema_path(name)).expect("schema file");
    serde_json::from_str(&text).expect("schema is JSON")
}

fn validator(name: &str) -> Validator {
    jsonschema::draft202012::new(&schema(name)).expect("schema compiles")
}

/// The schema's complaints about `value` (empty when valid).
fn complaints(v: &Validator, value: &Value) -> Vec<String> {
    v.iter_errors(value)
        .map(|e| format!("{}: {e}", e.instance_path()))
        .collect()
}

fn assert_valid(v: &Validator, value: &Value, what: &str) {
    let errs = complaints(v, value);
    assert!(
        errs.is_empty(),
        "{what} breaks the schema: {errs:?}\n{value}"
    );
}

#[test]
fn the_schemas_are_valid_draft_2020_12_schemas() {
    for name in ["instance", "plan"] {
        let s = schema(name);
        assert_eq!(
            s["$schema"],
            json!("https://json-schema.org/draft/2020-12/schema")
        );
        if let Err(e) = jsonschema::draft202012::meta::validate(&s) {
            panic!("{name}.json is not a valid schema: {e}");
        }
        assert!(
            s["description"].as_str().is_some_and(|d| !d.is_empty()),
            "{name}.json says what it cannot check"
        );
    }
    assert!(
        schema("instance")["description"]
            .as_str()
            .is_some_and(|d| d.contains("unique")),
        "the instance schema says that id uniqueness is not expressed"
    );
}

#[test]
fn the_demo_the_examples_and_generated_instances_are_valid() {
    let v = validator("instance");
    let mut checked = 0;
    let demo =
        std::fs::read_to_string(root().join("src").join("demo_instance.json")).expect("demo");
    Scene::from_json(&demo).expect("the demo parses");
    assert_valid(&v, &serde_json::from_str(&demo).expect("JSON"), "the demo");
    checked += 1;
    // Every JSON file under examples/ is an instance (none need exist).
    if let Ok(entries) = std::fs::read_dir(root().join("examples")) {
        for entry in entries.flatten() {
            let path = entry.path();
            if path.extension().is_some_and(|e| e == "json") {
                let text = std::fs::read_to_string(&path).expect("example");
                Scene::from_json(&text).expect("the example parses");
                let value = serde_json::from_str(&text).expect("JSON");
                assert_valid(&v, &value, &path.display().to_string());
                checked += 1;
            }
        }
    }
    assert_valid(&v, &spec_instance(), "the two-object example");
    let mut empty = spec_instance();
    empty["objects"] = json!([]);
    assert_valid(&v, &empty, "the empty instance");
    for (n, seed, i) in [(1, 0, 0), (4, 0, 0), (6, 3, 1), (8, 7, 2)] {
        let text = paper_instance(n, seed, i).to_instance().to_json();
        assert_valid(
            &v,
            &serde_json::from_str(&text).expect("JSON"),
            &format!("generated n{n} s{seed} {i}"),
        );
        checked += 1;
    }
    let text = instance(&SuiteParams::scaled(24), 24, 5, 0)
        .to_instance()
        .to_json();
    assert_valid(
        &v,
        &serde_json::from_str(&text).expect("JSON"),
        "scaled n24",
    );
    assert!(checked >= 5);
}

#[test]
fn plans_written_by_the_cli_are_valid() {
    let dir = scratch("plans");
    let v = validator("plan");
    let demo = root().join("src").join("demo_instance.json");
    let out = msmcts([
        "plan".as_ref(),
        demo.as_os_str(),
        "--iterations".as_ref(),
        "2000".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let solved = stdout_json(&out);
    assert_eq!(solved["solved"], json!(true));
    assert!(!solved["actions"].as_array().expect("actions").is_empty());
    assert_valid(&v, &solved, "a solved plan of the demo");

    let out = msmcts([
        "plan".as_ref(),
        demo.as_os_str(),
        "--planner".as_ref(),
        "ms-mcts".as_ref(),
        "--iterations".as_ref(),
        "1".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let unsolved = stdout_json(&out);
    assert_eq!(unsolved["solved"], json!(false));
    assert_valid(&v, &unsolved, "an unsolved plan of the demo");

    let path = dir.join("cyclic.json");
    std::fs::write(&path, cyclic_instance().to_string()).expect("write");
    let out = msmcts([
        "plan".as_ref(),
        path.as_os_str(),
        "--time-limit".as_ref(),
        "2".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let unsolved = stdout_json(&out);
    assert_eq!(unsolved["solved"], json!(false));
    assert_valid(&v, &unsolved, "the plan of an unsolvable instance");

    let mut empty = spec_instance();
    empty["objects"] = json!([]);
    let path = dir.join("empty.json");
    std::fs::write(&path, empty.to_string()).expect("write");
    let out = msmcts(["plan".as_ref(), path.as_os_str()]);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    assert_valid(&v, &stdout_json(&out), "the empty plan");
}

/// Edits of the two-object instance that the parser rejects as malformed.
fn malformed() -> Vec<(&'static str, Value)> {
    let edit = |f: &dyn Fn(&mut Value)| {
        let mut v = spec_instance();
        f(&mut v);
        v
    };
    vec![
        (
            "unknown top-level field",
            edit(&|v| v["colour"] = json!("red")),
        ),
        (
            "unknown workspace field",
            edit(&|v| v["workspace"]["height"] = json!(3.0)),
        ),
        (
            "unknown robot field",
            edit(&|v| v["robot"]["speed"] = json!(1.0)),
        ),
        (
            "unknown object field",
            edit(&|v| v["objects"][0]["mass"] = json!(1.0)),
        ),
        (
            "missing object_radius",
            edit(&|v| {
                v.as_object_mut().expect("object").remove("object_radius");
            }),
        ),
        (
            "missing workspace.depth",
            edit(&|v| {
                v["workspace"]
                    .as_object_mut()
                    .expect("object")
                    .remove("depth");
            }),
        ),
        (
            "missing objects[0].goal",
            edit(&|v| {
                v["objects"][0]
                    .as_object_mut()
                    .expect("object")
                    .remove("goal");
            }),
        ),
        (
            "missing objects",
            edit(&|v| {
                v.as_object_mut().expect("object").remove("objects");
            }),
        ),
        (
            "width as a string",
            edit(&|v| v["workspace"]["width"] = json!("20")),
        ),
        (
            "id as a number",
            edit(&|v| v["objects"][0]["id"] = json!(7)),
        ),
        ("objects as an object", edit(&|v| v["objects"] = json!({}))),
        (
            "a coordinate as null",
            edit(&|v| v["objects"][1]["goal"] = json!([5.0, null])),
        ),
        (
            "3-element start",
            edit(&|v| v["objects"][0]["start"] = json!([5.0, 5.0, 0.0])),
        ),
        (
            "1-element goal",
            edit(&|v| v["objects"][1]["goal"] = json!([5.0])),
        ),
        (
            "3-element home",
            edit(&|v| v["robot"]["home"] = json!([10.0, -2.0, 1.0])),
        ),
        (
            "zero object radius",
            edit(&|v| v["objects"][0]["radius"] = json!(0.0)),
        ),
        (
            "negative object_radius",
            edit(&|v| v["object_radius"] = json!(-1.0)),
        ),
        (
            "zero path width",
            edit(&|v| v["robot"]["path_width"] = json!(0.0)),
        ),
        (
            "negative depth",
            edit(&|v| v["workspace"]["depth"] = json!(-20.0)),
        ),
        (
            "coordinate above 1e6",
            edit(&|v| v["objects"][0]["start"] = json!([2e6, 5.0])),
        ),
        (
            "home below -1e6",
            edit(&|v| v["robot"]["home"] = json!([-1.5e6, -2.0])),
        ),
        (
            "width above 1e6",
            edit(&|v| v["workspace"]["width"] = json!(1e7)),
        ),
        ("empty id", edit(&|v| v["objects"][1]["id"] = json!(""))),
        (
            "home inside the shelf",
            edit(&|v| v["robot"]["home"] = json!([10.0, 0.0])),
        ),
        ("not an object", json!([1, 2])),
        (
            "unknown obstacle shape",
            edit(&|v| {
                v["obstacles"] =
                    json!([{"id": "p", "shape": "cone", "center": [10.0, 10.0], "radius": 0.5}])
            }),
        ),
        (
            "a disc obstacle with a box's field",
            edit(&|v| {
                v["obstacles"] = json!([{"id": "p", "shape": "disc", "center": [10.0, 10.0],
                                         "radius": 0.5, "half_extents": [1.0, 1.0]}])
            }),
        ),
        (
            "a box obstacle without half extents",
            edit(&|v| {
                v["obstacles"] = json!([{"id": "p", "shape": "box", "center": [10.0, 10.0]}])
            }),
        ),
        (
            "check_walls not a bool",
            edit(&|v| v["check_walls"] = json!("yes")),
        ),
        (
            "a negative shelf height",
            edit(&|v| v["shelf_height"] = json!(-1.0)),
        ),
        (
            "a zero object height",
            edit(&|v| v["object_height"] = json!(0.0)),
        ),
        (
            "a zero obstacle radius",
            edit(&|v| {
                v["obstacles"] =
                    json!([{"id": "p", "shape": "disc", "center": [10.0, 10.0], "radius": 0.0}])
            }),
        ),
    ]
}

#[test]
fn what_the_parser_rejects_as_malformed_the_schema_rejects() {
    let v = validator("instance");
    assert_valid(&v, &spec_instance(), "the unedited instance");
    Scene::from_json(&spec_instance().to_string()).expect("the unedited instance parses");
    for (case, value) in malformed() {
        let text = value.to_string();
        assert!(
            Scene::from_json(&text).is_err(),
            "{case}: the parser accepts {text}"
        );
        assert!(
            !complaints(&v, &value).is_empty(),
            "{case}: the schema accepts {text}"
        );
    }
}

#[test]
fn what_the_schema_cannot_say_the_parser_still_rejects() {
    // Rules between fields, which the schema's description names: the schema accepts these,
    // the parser does not.
    let v = validator("instance");
    let mut duplicate = spec_instance();
    duplicate["objects"][1]["id"] = json!("a");
    let mut overlap = spec_instance();
    overlap["objects"][1]["start"] = json!([6.0, 5.0]);
    let mut outside = spec_instance();
    outside["objects"][0]["goal"] = json!([19.5, 15.0]);
    let mut narrow = spec_instance();
    narrow["robot"]["path_width"] = json!(1.5);
    let mut low = spec_instance();
    low["object_height"] = json!(3.0);
    low["shelf_height"] = json!(3.0);
    let mut low_default = spec_instance();
    // The shelf's default is 5 r_max = 5: objects 6 high do not fit under it.
    low_default["object_height"] = json!(6.0);
    for (case, value) in [
        ("duplicate id", duplicate),
        ("overlapping starts", overlap),
        ("disc outside the floor", outside),
        ("path narrower than a disc", narrow),
        ("a shelf no higher than its objects", low),
        ("objects higher than the default shelf", low_default),
    ] {
        assert_valid(&v, &value, case);
        assert!(Scene::from_json(&value.to_string()).is_err(), "{case}");
    }
}

#[test]
fn plans_the_parser_rejects_the_schema_rejects() {
    let v = validator("plan");
    let good = json!({
        "solved": true,
        "actions": [{"object": "a", "from": [5.0, 5.0], "to": [2.0, 8.0], "note": "extra key"}],
        "metrics": {"steps": 1, "relocation_distance": 4.2426, "gripper_distance": 30.0,
                    "lower_bound_steps": 2, "lower_bound_relocation": 28.2843, "speed": "extra"},
        "comment": "extra keys are allowed"
    });
    assert_valid(&v, &good, "a plan with extra keys");
    PlanFile::from_json(&good.to_string()).expect("the parser accepts extra keys too");
    let edit = |f: &dyn Fn(&mut Value)| {
        let mut p = good.clone();
        f(&mut p);
        p
    };
    for (case, value) in [
        (
            "from as a string",
            edit(&|p| p["actions"][0]["from"] = json!("here")),
        ),
        (
            "3-element to",
            edit(&|p| p["actions"][0]["to"] = json!([1.0, 2.0, 3.0])),
        ),
        (
            "missing object",
            edit(&|p| {
                p["actions"][0]
                    .as_object_mut()
                    .expect("object")
                    .remove("object");
            }),
        ),
        (
            "object as a number",
            edit(&|p| p["actions"][0]["object"] = json!(3)),
        ),
        (
            "missing actions",
            edit(&|p| {
                p.as_object_mut().expect("object").remove("actions");
            }),
        ),
        (
            "missing solved",
            edit(&|p| {
                p.as_object_mut().expect("object").remove("solved");
            }),
        ),
        ("solved as a string", edit(&|p| p["solved"] = json!("yes"))),
        (
            "steps as a string",
            edit(&|p| p["metrics"]["steps"] = json!("1")),
        ),
        (
            "metrics without steps",
            edit(&|p| {
                p["metrics"]
                    .as_object_mut()
                    .expect("object")
                    .remove("steps");
            }),
        ),
        ("reason as a number", edit(&|p| p["reason"] = json!(1))),
    ] {
        let text = value.to_string();
        assert!(
            PlanFile::from_json(&text).is_err(),
            "{case}: the parser accepts {text}"
        );
        assert!(
            !complaints(&v, &value).is_empty(),
            "{case}: the schema accepts {text}"
        );
    }
    // What `plan` writes, beyond what `validate` needs: a solved plan has metrics, an unsolved
    // one a reason and no actions.
    let no_metrics = edit(&|p| {
        p.as_object_mut().expect("object").remove("metrics");
    });
    assert!(!complaints(&v, &no_metrics).is_empty());
    let unsolved = json!({"solved": false, "actions": [], "reason": "time limit reached"});
    assert_valid(&v, &unsolved, "an unsolved plan");
    let no_reason = json!({"solved": false, "actions": []});
    assert!(!complaints(&v, &no_reason).is_empty());
    let unsolved_with_actions = edit(&|p| {
        p["solved"] = json!(false);
        p["reason"] = json!("why");
    });
    assert!(!complaints(&v, &unsolved_with_actions).is_empty());
}

#[test]
fn the_schema_command_prints_the_files() {
    for name in ["instance", "plan"] {
        let out = msmcts(["schema", name]);
        assert_eq!(out.status.code(), Some(0), "{out:?}");
        let file = std::fs::read_to_string(schema_path(name)).expect("schema file");
        assert_eq!(String::from_utf8_lossy(&out.stdout), file, "{name}");
        assert_eq!(stdout_json(&out), schema(name), "{name}");
        assert!(out.stderr.is_empty());
    }
    let out = msmcts(["schema", "scene"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    for needle in ["scene", "instance", "plan"] {
        assert!(err.contains(needle), "stderr {err:?} lacks {needle:?}");
    }
    let out = msmcts(["schema"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert!(out.stdout.is_empty());
}
