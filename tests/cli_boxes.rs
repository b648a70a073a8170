//! The command line with movable boxes (docs/MODEL.md, *Movable boxes*): every kind of bad box
//! and bad box action is bad input (exit 2, one line naming the file and the field), `validate`
//! judges box plans by their poses, `generate --boxes` writes the named files, the same on every
//! run, and the instances and plans match the JSON Schemas.

mod common;

use common::{
    assert_bad_input, assert_bad_instance, code, msmcts, scratch, stdout_json, write_json,
};

use serde_json::{Value, json};

/// A disc `a` and a box `b` (2.4 x 1 at 0 rad) that turns a quarter on its way to its goal.
fn instance() -> Value {
    json!({
        "workspace": {"width": 20.0, "depth": 20.0},
        "robot": {"home": [10.0, -2.0], "path_width": 4.0},
        "object_radius": 1.0,
        "objects": [
            {"id": "a", "start": [4.0, 5.0], "goal": [4.0, 15.0]},
            {"id": "b", "shape": "box", "half_extents": [1.2, 0.5],
             "start": [15.0, 5.0], "start_angle": 0.0, "goal": [15.0, 15.0], "goal_angle": std::f64::consts::FRAC_PI_2}
        ]
    })
}

fn bad(test: &str, edit: impl FnOnce(&mut Value), needles: &[&str]) {
    let mut inst = instance();
    edit(&mut inst);
    assert_bad_instance(test, &inst, needles);
}

#[test]
fn bad_box_fields() {
    bad(
        "zero_half",
        |v| v["objects"][1]["half_extents"] = json!([0.0, 0.5]),
        &["objects[1].half_extents[0]", "positive"],
    );
    bad(
        "negative_half",
        |v| v["objects"][1]["half_extents"] = json!([1.0, -0.5]),
        &["objects[1].half_extents[1]", "positive"],
    );
    bad(
        "missing_half",
        |v| {
            v["objects"][1]
                .as_object_mut()
                .map(|o| o.remove("half_extents"));
        },
        &["objects[1].half_extents", "missing"],
    );
    bad(
        "angle_not_a_number",
        |v| v["objects"][1]["start_angle"] = json!("north"),
        &["objects[1].start_angle"],
    );
    bad(
        "angle_too_large",
        |v| v["objects"][1]["goal_angle"] = json!(1e300),
        &["objects[1].goal_angle", "out of range"],
    );
    bad(
        "radius_on_a_box",
        |v| v["objects"][1]["radius"] = json!(1.0),
        &["objects[1].radius", "box"],
    );
    bad(
        "half_on_a_disc",
        |v| v["objects"][0]["half_extents"] = json!([1.0, 1.0]),
        &["objects[0].half_extents", "disc"],
    );
    bad(
        "start_angle_on_a_disc",
        |v| v["objects"][0]["start_angle"] = json!(0.3),
        &["objects[0].start_angle", "disc"],
    );
    bad(
        "goal_angle_on_a_disc",
        |v| v["objects"][0]["goal_angle"] = json!(0.3),
        &["objects[0].goal_angle", "disc"],
    );
    bad(
        "unknown_shape",
        |v| v["objects"][1]["shape"] = json!("triangle"),
        &["objects[1].shape", "unknown shape \"triangle\""],
    );
}

#[test]
fn a_box_outside_the_floor_or_overlapping() {
    // Lying along X at x = 19 its right end reaches 20.2; upright it fits.
    bad(
        "box_outside_start",
        |v| v["objects"][1]["start"] = json!([19.0, 5.0]),
        &["objects[1].start", "not inside the floor"],
    );
    bad(
        "box_outside_goal",
        |v| v["objects"][1]["goal"] = json!([15.0, 19.4]),
        &["objects[1].goal", "not inside the floor"],
    );
    // The disc's goal 1.9 from the box's at its goal angle (upright: half width 0.5): overlap.
    bad(
        "box_over_disc_goal",
        |v| v["objects"][0]["goal"] = json!([13.6, 15.0]),
        &["objects[1].goal", "overlaps the goal of objects[0]"],
    );
    bad(
        "box_over_obstacle",
        |v| {
            v["obstacles"] =
                json!([{"id": "post", "shape": "disc", "center": [17.0, 5.0], "radius": 1.0}]);
        },
        &["obstacles[0].center", "start of objects[1]", "\"b\""],
    );
    // The same box upright at its start clears the post and the floor.
    let mut ok = instance();
    ok["objects"][1]["start"] = json!([19.0, 5.0]);
    ok["objects"][1]["start_angle"] = json!(std::f64::consts::FRAC_PI_2);
    let dir = scratch("boxes_upright_ok");
    let path = write_json(&dir, "scene.json", &ok);
    let out = msmcts([
        "render".as_ref(),
        path.as_os_str(),
        "--svg".as_ref(),
        dir.join("s.svg").as_os_str(),
    ]);
    assert_eq!(code(&out), 0, "{}", common::stderr(&out));
}

/// Validates `plan` against [`instance`] and returns the output.
fn validate(test: &str, plan: &Value) -> std::process::Output {
    let dir = scratch(test);
    let inst = write_json(&dir, "scene.json", &instance());
    let plan = write_json(&dir, "plan.json", plan);
    msmcts(["validate".as_ref(), inst.as_os_str(), plan.as_os_str()])
}

fn plan(actions: Value) -> Value {
    json!({"solved": true, "actions": actions})
}

#[test]
fn bad_box_actions() {
    let out = validate(
        "box_action_without_angles",
        &plan(json!([{"object": "b", "from": [15.0, 5.0], "to": [15.0, 15.0]}])),
    );
    assert_bad_input(
        &out,
        &["plan.json", "actions[0].from_angle", "missing", "\"b\""],
    );
    let out = validate(
        "box_action_without_to_angle",
        &plan(json!([{"object": "b", "from": [15.0, 5.0], "from_angle": 0.0, "to": [15.0, 15.0]}])),
    );
    assert_bad_input(&out, &["plan.json", "actions[0].to_angle", "missing"]);
    let out = validate(
        "disc_action_with_angles",
        &plan(json!([{"object": "a", "from": [4.0, 5.0], "to": [4.0, 15.0], "to_angle": 0.0}])),
    );
    assert_bad_input(&out, &["plan.json", "actions[0].to_angle", "disc \"a\""]);
}

#[test]
fn validate_judges_box_poses() {
    let good = plan(json!([
        {"object": "a", "from": [4.0, 5.0], "to": [4.0, 15.0]},
        // The goal angle modulo pi: -pi/2 is pi/2.
        {"object": "b", "from": [15.0, 5.0], "from_angle": std::f64::consts::PI,
         "to": [15.0, 15.0], "to_angle": -std::f64::consts::FRAC_PI_2}
    ]));
    let out = validate("box_plan_valid", &good);
    assert_eq!(code(&out), 0, "{}", common::stderr(&out));
    assert_eq!(stdout_json(&out)["steps"], json!(2));
    // Placed at the right centre but the wrong angle: not at its goal.
    let wrong = plan(json!([
        {"object": "a", "from": [4.0, 5.0], "to": [4.0, 15.0]},
        {"object": "b", "from": [15.0, 5.0], "from_angle": 0.0, "to": [15.0, 15.0], "to_angle": 0.2}
    ]));
    let out = validate("box_plan_wrong_angle", &wrong);
    assert_eq!(code(&out), 1);
    let v = stdout_json(&out);
    assert_eq!(v["rule"], json!("goal"), "{v}");
    assert!(
        v["message"].as_str().unwrap_or("").contains("box \"b\""),
        "{v}"
    );
    // A from_angle that is not the box's angle breaks rule 1.
    let from = plan(json!([
        {"object": "b", "from": [15.0, 5.0], "from_angle": 0.5, "to": [15.0, 15.0], "to_angle": std::f64::consts::FRAC_PI_2}
    ]));
    let out = validate("box_plan_from_angle", &from);
    assert_eq!(code(&out), 1);
    let v = stdout_json(&out);
    assert_eq!(
        (v["rule"].clone(), v["step"].clone()),
        (json!("from"), json!(0)),
        "{v}"
    );
    assert!(v["message"].as_str().unwrap_or("").contains("\"b\""), "{v}");
}

#[test]
fn generate_boxes_names_files_and_repeats() {
    let dir = scratch("generate_boxes");
    let out = msmcts(
        [
            "generate",
            "--objects",
            "6",
            "--seed",
            "3",
            "--boxes",
            "2",
            "--count",
            "3",
            "--out",
        ]
        .iter()
        .map(std::ffi::OsStr::new)
        .chain([dir.as_os_str()]),
    );
    assert_eq!(code(&out), 0, "{}", common::stderr(&out));
    for i in 0..3 {
        let text = std::fs::read_to_string(dir.join(format!("paper-n6-s3-b2-{i}.json")))
            .expect("the named file");
        let v: Value = serde_json::from_str(&text).expect("JSON");
        let boxes = v["objects"].as_array().map_or(0, |o| {
            o.iter().filter(|o| o["shape"] == json!("box")).count()
        });
        assert_eq!(boxes, 2, "{v}");
    }
    // The same on a second run, to stdout.
    let again = msmcts(["generate", "--objects", "6", "--seed", "3", "--boxes", "2"]);
    let first = std::fs::read_to_string(dir.join("paper-n6-s3-b2-0.json")).unwrap_or_default();
    assert_eq!(common::stdout(&again), first);
    // No boxes: the disc instance, unchanged.
    let plain = msmcts(["generate", "--objects", "6", "--seed", "3"]);
    let zero = msmcts(["generate", "--objects", "6", "--seed", "3", "--boxes", "0"]);
    assert_eq!(common::stdout(&zero), common::stdout(&plain));
    // With obstacles too: `-k<K>-b<B>`.
    let out = msmcts(
        [
            "generate",
            "--objects",
            "5",
            "--seed",
            "1",
            "--boxes",
            "1",
            "--obstacles",
            "2",
            "--count",
            "1",
            "--out",
        ]
        .iter()
        .map(std::ffi::OsStr::new)
        .chain([dir.as_os_str()]),
    );
    assert_eq!(code(&out), 0, "{}", common::stderr(&out));
    assert!(dir.join("paper-n5-s1-k2-b1-0.json").exists());
    // More boxes than objects is bad usage.
    let out = msmcts(["generate", "--objects", "4", "--seed", "0", "--boxes", "5"]);
    assert_eq!(code(&out), 2);
    assert!(common::stderr(&out).contains("--boxes"));
}

#[test]
fn instances_and_plans_with_boxes_match_the_schemas() {
    let load = |name: &str| -> jsonschema::Validator {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("docs/schema")
            .join(format!("{name}.json"));
        let s: Value =
            serde_json::from_str(&std::fs::read_to_string(path).expect("schema")).expect("JSON");
        jsonschema::draft202012::new(&s).expect("compiles")
    };
    let inst = load("instance");
    assert!(inst.is_valid(&instance()));
    for n in [4, 8] {
        let out = msmcts([
            "generate",
            "--objects",
            &n.to_string(),
            "--seed",
            "0",
            "--boxes",
            "3",
        ]);
        assert!(inst.is_valid(&stdout_json(&out)));
    }
    let mut radius_on_box = instance();
    radius_on_box["objects"][1]["radius"] = json!(1.0);
    assert!(!inst.is_valid(&radius_on_box));
    let mut angle_on_disc = instance();
    angle_on_disc["objects"][0]["start_angle"] = json!(1.0);
    assert!(!inst.is_valid(&angle_on_disc));
    let plan_schema = load("plan");
    let mut written = plan(json!([
        {"object": "b", "from": [15.0, 5.0], "from_angle": 0.0, "to": [15.0, 15.0], "to_angle": 1.0}
    ]));
    written["metrics"] = json!({"steps": 1, "relocation_distance": 10.0, "gripper_distance": 30.0,
        "lower_bound_steps": 1, "lower_bound_relocation": 10.0});
    assert!(plan_schema.is_valid(&written));
    written["actions"][0]["to_angle"] = json!("east");
    assert!(!plan_schema.is_valid(&written));
}
