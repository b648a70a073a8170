//! The command line with static obstacles (docs/MODEL.md, *Static obstacles*): every kind of bad
//! obstacle is bad input (exit 2, one line naming the file and the field), an instance the
//! obstacles make unsolvable exits 1 at once with a reason naming the object and what blocks it,
//! plans avoid the obstacles, and `generate --obstacles` writes the named files.

mod common;

use common::{assert_bad_instance, code, msmcts, scratch, stderr, stdout_json, write_json};

use std::time::{Duration, Instant};

use serde_json::{Value, json};

/// The swap of docs/MODEL.md, *File formats*, with a post and a crate at the back of the shelf.
fn instance() -> Value {
    json!({
        "workspace": {"width": 20.0, "depth": 20.0},
        "robot": {"home": [10.0, -2.0], "path_width": 4.0},
        "object_radius": 1.0,
        "objects": [
            {"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
            {"id": "b", "start": [15.0, 5.0], "goal": [5.0, 15.0]}
        ],
        "obstacles": [
            {"id": "post", "shape": "disc", "center": [10.0, 17.0], "radius": 0.8},
            {"id": "crate", "shape": "box", "center": [16.5, 19.0], "half_extents": [2.5, 0.8]}
        ]
    })
}

/// Plans the instance after `edit` and expects exit 2 with one `error:` line on stderr naming
/// the file and every needle.
fn bad(test: &str, edit: impl FnOnce(&mut Value), needles: &[&str]) {
    let mut inst = instance();
    edit(&mut inst);
    assert_bad_instance(test, &inst, needles);
}
#[test]
fn obstacle_outside_the_floor() {
    bad(
        "outside_disc",
        |v| v["obstacles"][0]["center"] = json!([19.5, 17.0]),
        &["obstacles[0].center", "not inside the floor"],
    );
    // A box whose centre is inside but whose rotated corner is not.
    bad(
        "outside_box",
        |v| v["obstacles"][1]["angle"] = json!(0.5),
        &["obstacles[1].center", "not inside the floor"],
    );
}

#[test]
fn obstacle_overlapping_a_start() {
    bad(
        "over_start",
        |v| v["obstacles"][0]["center"] = json!([5.5, 6.0]),
        &["obstacles[0].center", "start of objects[0]", "\"a\""],
    );
}

#[test]
fn obstacle_overlapping_a_goal() {
    bad(
        "over_goal",
        |v| v["obstacles"][1]["center"] = json!([15.0, 16.5]),
        &["obstacles[1].center", "goal of objects[0]"],
    );
}

#[test]
fn obstacle_of_non_positive_size() {
    bad(
        "zero_radius",
        |v| v["obstacles"][0]["radius"] = json!(0.0),
        &["obstacles[0].radius", "positive"],
    );
    bad(
        "negative_half_extent",
        |v| v["obstacles"][1]["half_extents"] = json!([2.5, -1.0]),
        &["obstacles[1].half_extents[1]", "positive"],
    );
}

#[test]
fn obstacle_of_unknown_shape() {
    bad(
        "unknown_shape",
        |v| v["obstacles"][1]["shape"] = json!("triangle"),
        &["obstacles[1].shape", "triangle"],
    );
}

#[test]
fn obstacle_with_an_unknown_field() {
    bad(
        "unknown_field",
        |v| v["obstacles"][1]["colour"] = json!("red"),
        &["obstacles[1].colour", "unknown field"],
    );
    // A field of the other shape.
    bad(
        "field_of_other_shape",
        |v| v["obstacles"][0]["half_extents"] = json!([1.0, 1.0]),
        &["obstacles[0].half_extents", "disc"],
    );
    bad(
        "missing_radius",
        |v| {
            if let Some(o) = v["obstacles"][0].as_object_mut() {
                o.remove("radius");
            }
        },
        &["obstacles[0].radius", "missing"],
    );
}

#[test]
fn obstacle_with_a_duplicate_id() {
    bad(
        "duplicate_obstacle_id",
        |v| v["obstacles"][1]["id"] = json!("post"),
        &["obstacles[1].id", "duplicate", "obstacles[0]"],
    );
    bad(
        "duplicate_object_id",
        |v| v["obstacles"][1]["id"] = json!("b"),
        &["obstacles[1].id", "duplicate", "objects[1]"],
    );
}

/// Obstacles may overlap each other (a fixture of several shapes): the instance is accepted,
/// planned and validated, and each shape is judged on its own.
#[test]
fn obstacles_overlapping_each_other_are_accepted_and_judged_one_by_one() {
    let dir = scratch("overlapping_obstacles");
    let mut inst = instance();
    // A second post overlapping the first (centres 1.2 apart, radii 0.8 and 0.6).
    inst["obstacles"]
        .as_array_mut()
        .expect("obstacles")
        .push(json!({"id": "post2", "shape": "disc", "center": [11.2, 17.0], "radius": 0.6}));
    let path = write_json(&dir, "scene.json", &inst);
    let plan = dir.join("plan.json");
    let out = msmcts([
        "plan".as_ref(),
        path.as_os_str(),
        "--planner".as_ref(),
        "ms-mcts-fvs".as_ref(),
        "--iterations".as_ref(),
        "20000".as_ref(),
        "--output".as_ref(),
        plan.as_os_str(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let out = msmcts(["validate".as_ref(), path.as_os_str(), plan.as_os_str()]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    // The placing tunnel to (13, 16) passes 0.32 clear of "post" but 0.6 into "post2".
    let plan = write_json(
        &dir,
        "through.json",
        &json!({"solved": true, "actions": [
            {"object": "a", "from": [5.0, 5.0], "to": [13.0, 16.0]}
        ]}),
    );
    let out = msmcts(["validate".as_ref(), path.as_os_str(), plan.as_os_str()]);
    assert_eq!(code(&out), 1, "stderr: {}", stderr(&out));
    let v = stdout_json(&out);
    assert_eq!(v["rule"], json!("place-tunnel"), "{v}");
    assert!(
        v["message"]
            .as_str()
            .is_some_and(|m| m.contains("obstacle \"post2\"")),
        "{v}"
    );
}

#[test]
fn an_instance_the_obstacles_make_unsolvable_exits_1_at_once() {
    let dir = scratch("unsolvable");
    let mut inst = instance();
    // The post moves into the placing tunnel of b's goal (5, 15).
    inst["obstacles"][0]["center"] = json!([7.5, 10.0]);
    let path = write_json(&dir, "scene.json", &inst);
    for planner in ["ms-mcts", "ms-mcts-fvs"] {
        let t0 = Instant::now();
        let out = msmcts([
            "plan".as_ref(),
            path.as_os_str(),
            "--planner".as_ref(),
            planner.as_ref(),
            "--time-limit".as_ref(),
            "30".as_ref(),
        ]);
        assert!(t0.elapsed() < Duration::from_secs(5), "not at once");
        assert_eq!(code(&out), 1, "stderr: {}", stderr(&out));
        let plan = stdout_json(&out);
        assert_eq!(plan["solved"], json!(false));
        let reason = plan["reason"].as_str().unwrap_or_default();
        assert!(
            reason.contains("\"b\"") && reason.contains("obstacle \"post\""),
            "{reason}"
        );
        assert!(stderr(&out).contains(reason));
    }
}

#[test]
fn plans_avoid_the_obstacles_and_validate() {
    let dir = scratch("plan_validate");
    let path = write_json(&dir, "scene.json", &instance());
    for planner in ["ms-mcts", "ms-mcts-fvs"] {
        let plan = dir.join(format!("{planner}.json"));
        let out = msmcts([
            "plan".as_ref(),
            path.as_os_str(),
            "--planner".as_ref(),
            planner.as_ref(),
            "--iterations".as_ref(),
            "20000".as_ref(),
            "--output".as_ref(),
            plan.as_os_str(),
        ]);
        assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
        let out = msmcts(["validate".as_ref(), path.as_os_str(), plan.as_os_str()]);
        assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    }
}

#[test]
fn validate_names_the_obstacle_in_the_way() {
    let dir = scratch("validate_obstacle");
    let mut inst = instance();
    // A bracket 0.3 inside the right edge (x = 12) of the tunnel that places a at (10, 12).
    inst["obstacles"]
        .as_array_mut()
        .expect("obstacles")
        .push(json!({"id": "bracket", "shape": "disc", "center": [12.3, 8.0], "radius": 0.5}));
    let path = write_json(&dir, "scene.json", &inst);
    let plan = write_json(
        &dir,
        "plan.json",
        &json!({"solved": true, "actions": [
            {"object": "a", "from": [5.0, 5.0], "to": [10.0, 12.0]}
        ]}),
    );
    let out = msmcts(["validate".as_ref(), path.as_os_str(), plan.as_os_str()]);
    assert_eq!(code(&out), 1, "stderr: {}", stderr(&out));
    let v = stdout_json(&out);
    assert_eq!(v["rule"], json!("place-tunnel"), "{v}");
    assert!(
        v["message"]
            .as_str()
            .is_some_and(|m| m.contains("obstacle \"bracket\"")),
        "{v}"
    );
    // Placing a disc onto the crate breaks rule 2.
    let plan = write_json(
        &dir,
        "plan2.json",
        &json!({"solved": true, "actions": [
            {"object": "b", "from": [15.0, 5.0], "to": [18.0, 17.5]}
        ]}),
    );
    let out = msmcts(["validate".as_ref(), path.as_os_str(), plan.as_os_str()]);
    assert_eq!(code(&out), 1, "stderr: {}", stderr(&out));
    let v = stdout_json(&out);
    assert_eq!(v["rule"], json!("to"), "{v}");
    assert!(
        v["message"]
            .as_str()
            .is_some_and(|m| m.contains("obstacle \"crate\"")),
        "{v}"
    );
}

#[test]
fn generate_with_obstacles_writes_named_files_with_the_same_objects() {
    let dir = scratch("generate");
    let out = msmcts([
        "generate".as_ref(),
        "--objects".as_ref(),
        "5".as_ref(),
        "--seed".as_ref(),
        "3".as_ref(),
        "--count".as_ref(),
        "3".as_ref(),
        "--obstacles".as_ref(),
        "2".as_ref(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    for i in 0..3 {
        let path = dir.join(format!("paper-n5-s3-k2-{i}.json"));
        let with: Value =
            serde_json::from_str(&std::fs::read_to_string(&path).expect("written")).expect("JSON");
        assert_eq!(with["obstacles"].as_array().map(Vec::len), Some(2));
        let plain: Value =
            serde_json::from_slice(&msmcts(["generate", "--objects", "5", "--seed", "3"]).stdout)
                .expect("JSON");
        if i == 0 {
            assert_eq!(with["objects"], plain["objects"]);
        }
        // Each file is a valid instance that plans.
        let out = msmcts([
            "plan".as_ref(),
            path.as_os_str(),
            "--iterations".as_ref(),
            "20000".as_ref(),
        ]);
        assert!(code(&out) <= 1, "stderr: {}", stderr(&out));
    }
    // Deterministic on stdout too.
    let a = msmcts([
        "generate",
        "--objects",
        "6",
        "--seed",
        "9",
        "--obstacles",
        "4",
    ]);
    let b = msmcts([
        "generate",
        "--objects",
        "6",
        "--seed",
        "9",
        "--obstacles",
        "4",
    ]);
    assert_eq!(code(&a), 0);
    assert_eq!(a.stdout, b.stdout);
}

#[test]
fn render_draws_the_obstacles_hatched() {
    let dir = scratch("render");
    let path = write_json(&dir, "scene.json", &instance());
    let svg = dir.join("scene.svg");
    let out = msmcts([
        "render".as_ref(),
        path.as_os_str(),
        "--svg".as_ref(),
        svg.as_os_str(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let text = std::fs::read_to_string(&svg).expect("svg");
    assert!(text.contains(r#"<pattern id="hatch""#));
    assert_eq!(text.matches(r#"class="obstacle""#).count(), 2);
    assert!(text.contains(">post</text>") && text.contains(">crate</text>"));
}

#[test]
fn bench_with_obstacles_names_the_instances_and_validates_every_plan() {
    let dir = scratch("bench");
    let out = msmcts([
        "bench".as_ref(),
        "--obstacles".as_ref(),
        "3".as_ref(),
        "--objects".as_ref(),
        "4,5".as_ref(),
        "--per-count".as_ref(),
        "2".as_ref(),
        "--planners".as_ref(),
        "ms-mcts,ms-mcts-fvs".as_ref(),
        "--iterations".as_ref(),
        "20000".as_ref(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let csv = std::fs::read_to_string(dir.join("instances.csv")).expect("instances.csv");
    for name in ["paper-n4-s0-k3-0", "paper-n4-s0-k3-1", "paper-n5-s0-k3-1"] {
        assert!(csv.contains(name), "{csv}");
    }
    // Every row solved with a valid plan.
    for row in csv.lines().skip(1) {
        assert!(row.contains(",true,true,"), "{row}");
    }
    // With instance files the obstacles come from the files: the flag is bad usage.
    let out = msmcts([
        "bench".as_ref(),
        "--obstacles".as_ref(),
        "3".as_ref(),
        "--instances".as_ref(),
        dir.as_os_str(),
    ]);
    assert_eq!(code(&out), 2, "stderr: {}", stderr(&out));
}
