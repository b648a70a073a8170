//! The command line's contract (docs/MODEL.md, *File formats*, *Exit statuses* and *Command line*):
//! exit statuses, outputs, and one message naming the file, the field and the problem for every
//! kind of bad input.

mod common;

use common::{
    assert_bad_input, assert_bad_instance, code, cyclic_instance, msmcts, scratch, spec_instance,
    stderr, stdout, stdout_json, write, write_json,
};

use std::time::{Duration, Instant};

use serde_json::{Value, json};

/// `c` stands in front of `d`: `d` cannot be picked first.
fn line_instance() -> Value {
    json!({
        "workspace": {"width": 20.0, "depth": 20.0},
        "robot": {"home": [10.0, -2.0], "path_width": 4.0},
        "object_radius": 1.0,
        "objects": [
            {"id": "c", "start": [10.0, 3.0], "goal": [3.0, 3.0]},
            {"id": "d", "start": [10.0, 8.0], "goal": [17.0, 8.0]}
        ]
    })
}

/// Plans the swap with the given instance edit and expects bad input naming `needles`.
fn bad_instance(test: &str, edit: impl FnOnce(&mut Value), needles: &[&str]) {
    let mut inst = spec_instance();
    edit(&mut inst);
    assert_bad_instance(test, &inst, needles);
}
// ---- exit 0 -------------------------------------------------------------------------------

#[test]
fn no_arguments_runs_the_demo() {
    let out = msmcts::<_, &str>([]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let text = stdout(&out);
    for needle in [
        "step",
        "object",
        "from",
        "to",
        "distance",
        "lower bound",
        "tight bound",
    ] {
        assert!(
            text.contains(needle),
            "demo output lacks {needle:?}:\n{text}"
        );
    }
}

#[test]
fn demo_writes_an_svg() {
    let dir = scratch("demo_svg");
    let svg = dir.join("demo.svg");
    let out = msmcts(["demo".as_ref(), "--svg".as_ref(), svg.as_os_str()]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let text = std::fs::read_to_string(&svg).expect("svg written");
    assert!(text.contains("<svg"));
}

#[test]
fn plan_then_validate() {
    let dir = scratch("plan_then_validate");
    let inst = write_json(&dir, "scene.json", &spec_instance());
    let out = msmcts([
        "plan".as_ref(),
        inst.as_os_str(),
        "--iterations".as_ref(),
        "20000".as_ref(),
        "--time-limit".as_ref(),
        "20".as_ref(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let plan = stdout_json(&out);
    assert_eq!(plan["solved"], json!(true));
    let m = &plan["metrics"];
    for key in [
        "steps",
        "relocation_distance",
        "gripper_distance",
        "planning_time_s",
        "lower_bound_steps",
        "lower_bound_relocation",
        "lower_bound_steps_tight",
        "optimality_gap",
    ] {
        assert!(m.get(key).is_some(), "metrics lack {key}: {m}");
    }
    assert_eq!(
        m["optimality_gap"].as_i64(),
        Some(m["steps"].as_i64().unwrap_or(0) - m["lower_bound_steps_tight"].as_i64().unwrap_or(0))
    );
    assert_eq!(m["lower_bound_steps"], json!(2));
    assert!(
        m["steps"].as_u64().unwrap_or(0) >= 3,
        "a needs a buffer: {m}"
    );

    let plan_path = write(&dir, "plan.json", &stdout(&out));
    let out = msmcts(["validate".as_ref(), inst.as_os_str(), plan_path.as_os_str()]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    assert!(out.stderr.is_empty());
    let v = stdout_json(&out);
    assert_eq!(v["steps"], m["steps"]);
    assert_eq!(v["lower_bound_steps"], json!(2));
    assert!(v.get("lower_bound_relocation").is_some());
    assert!(v.get("lower_bound_steps_tight").is_some());
    assert_eq!(v["optimality_gap"], m["optimality_gap"]);
    // Every action carries its execution; validate reports the executed distance from them.
    for a in plan["actions"].as_array().expect("actions") {
        assert!(a["retrieval_reach"].as_f64().is_some(), "{a}");
        assert_eq!(a["waypoints"].as_array().map(Vec::len), Some(6), "{a}");
    }
    let executed = v["executed_gripper_distance"]
        .as_f64()
        .expect("executed distance");
    let full = v["full_retrieval_gripper_distance"]
        .as_f64()
        .expect("full distance");
    assert!(executed <= full + 1e-9, "{v}");
    assert_eq!(
        m["executed_gripper_distance"],
        v["executed_gripper_distance"]
    );
}

/// `a` turns from (4, 10) to (16, 10) past `b` at (10, 12), which limits the reach to
/// `sqrt((13 + 1e-4)^2 - 4) - 1` (the far corners of the turning rectangle sweep the circle of
/// radius `sqrt((rho + 1)^2 + 4)` about the home, 14 from `b`).
fn limiting_disc_instance() -> Value {
    json!({
        "workspace": {"width": 20.0, "depth": 20.0},
        "robot": {"home": [10.0, -2.0], "path_width": 4.0},
        "object_radius": 1.0,
        "objects": [
            {"id": "a", "start": [4.0, 10.0], "goal": [16.0, 10.0]},
            {"id": "b", "start": [10.0, 12.0], "goal": [10.0, 12.0]}
        ]
    })
}

/// The one action of [`limiting_disc_instance`] at reach `rho`, with its six waypoints.
fn limiting_action(rho: f64) -> Value {
    let home = (10.0f64, -2.0f64);
    let l = 180f64.sqrt();
    let (uf, ut) = ((-6.0 / l, 12.0 / l), (6.0 / l, 12.0 / l));
    json!([{
        "object": "a", "from": [4.0, 10.0], "to": [16.0, 10.0], "retrieval_reach": rho,
        "waypoints": [[home.0, home.1], [4.0, 10.0],
                      [home.0 + rho * uf.0, home.1 + rho * uf.1],
                      [home.0 + rho * ut.0, home.1 + rho * ut.1],
                      [16.0, 10.0], [home.0, home.1]]
    }])
}

#[test]
fn planned_reach_validates_and_a_reach_above_the_limiting_disc_is_rotation_blocked() {
    let dir = scratch("limiting_disc");
    let inst = write_json(&dir, "scene.json", &limiting_disc_instance());
    let out = msmcts([
        "plan".as_ref(),
        inst.as_os_str(),
        "--iterations".as_ref(),
        "2000".as_ref(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let plan = stdout_json(&out);
    let actions = plan["actions"].as_array().expect("actions");
    assert_eq!(actions.len(), 1, "{plan}");
    let rho = actions[0]["retrieval_reach"].as_f64().expect("a reach");
    let free = (13.0001f64 * 13.0001 - 4.0).sqrt() - 1.0;
    assert!(rho <= free && rho >= free - 1e-3, "{rho} vs {free}");
    let ok = write_json(
        &dir,
        "ok.json",
        &json!({"solved": true, "actions": limiting_action(rho)}),
    );
    let out = msmcts(["validate".as_ref(), inst.as_os_str(), ok.as_os_str()]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    broken(
        "limiting_disc_raised",
        limiting_disc_instance(),
        limiting_action(rho + 0.01),
        0,
        "rotation-blocked",
    );
}

#[test]
fn validate_reach_out_of_range_and_waypoints_mismatch() {
    // The nearer distance is sqrt(180) = 13.42.
    broken(
        "reach_out_of_range",
        limiting_disc_instance(),
        json!([{"object": "a", "from": [4.0, 10.0], "to": [16.0, 10.0], "retrieval_reach": 13.5}]),
        0,
        "reach-out-of-range",
    );
    let mut wrong = limiting_action(5.0);
    wrong[0]["waypoints"][2] = json!([10.0, 3.0]);
    broken(
        "waypoints_mismatch",
        limiting_disc_instance(),
        wrong,
        0,
        "waypoints-mismatch",
    );
    // Reach 0 is always accepted, and a plan without reaches is judged as before.
    let dir = scratch("reach_zero");
    let inst = write_json(&dir, "scene.json", &limiting_disc_instance());
    for actions in [
        limiting_action(0.0),
        json!([{"object": "a", "from": [4.0, 10.0], "to": [16.0, 10.0]}]),
    ] {
        let plan = write_json(
            &dir,
            "plan.json",
            &json!({"solved": true, "actions": actions}),
        );
        let out = msmcts(["validate".as_ref(), inst.as_os_str(), plan.as_os_str()]);
        assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    }
}

/// The certified planner says what it proved (the swap meets the tight bound: `proven`), and the
/// plan validates; other planners write no certificate.
#[test]
fn optimal_plan_carries_its_certificate() {
    let dir = scratch("optimal_certificate");
    let inst = write_json(&dir, "scene.json", &spec_instance());
    let out = msmcts([
        "plan".as_ref(),
        inst.as_os_str(),
        "--planner".as_ref(),
        "optimal".as_ref(),
        "--time-limit".as_ref(),
        "20".as_ref(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let plan = stdout_json(&out);
    assert_eq!(plan["planner"], json!("optimal"));
    assert_eq!(plan["optimality"], json!("proven"), "{plan}");
    assert_eq!(plan["optimality_bound"], json!(3), "{plan}");
    // Proven for every plan on the first search: the certificate names the coarse set.
    assert_eq!(plan["optimality_candidates"], json!("coarse"), "{plan}");
    assert_eq!(plan["metrics"]["steps"], json!(3));
    let plan_path = write(&dir, "plan.json", &stdout(&out));
    let out = msmcts(["validate".as_ref(), inst.as_os_str(), plan_path.as_os_str()]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));

    let out = msmcts([
        "plan".as_ref(),
        inst.as_os_str(),
        "--planner".as_ref(),
        "ms-mcts".as_ref(),
        "--iterations".as_ref(),
        "20000".as_ref(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let plan = stdout_json(&out);
    assert!(plan.get("optimality").is_none(), "{plan}");
    assert!(plan.get("optimality_bound").is_none(), "{plan}");
    assert!(plan.get("optimality_candidates").is_none(), "{plan}");
}

/// The tolerance gives no shortcut (docs/MODEL.md, *Tunnels and tolerances*): `b` starts
/// `0.9e-4` off its goal, which reaches `1.5e-4` into the placing tunnel of `a`. `optimal`
/// proves 3 steps, and `validate` rejects the one step of `a` alone (it used to accept it,
/// judging `b` at its written start), also with the positions written up to `tol` off.
#[test]
fn validate_agrees_with_optimal_at_the_tolerance() {
    let dir = scratch("tolerance_shortcut");
    let inst = write_json(
        &dir,
        "scene.json",
        &json!({
            "workspace": {"width": 20.0, "depth": 20.0},
            "robot": {"home": [10.0, -2.0], "path_width": 4.0},
            "object_radius": 1.0,
            "objects": [
                {"id": "a", "start": [4.0, 5.0], "goal": [10.0, 15.0]},
                {"id": "b", "start": [12.99994, 8.0], "goal": [12.99985, 8.0]}
            ]
        }),
    );
    let out = msmcts([
        "plan".as_ref(),
        inst.as_os_str(),
        "--planner".as_ref(),
        "optimal".as_ref(),
        "--iterations".as_ref(),
        "20000".as_ref(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let plan = stdout_json(&out);
    assert_eq!(plan["optimality"], json!("proven"), "{plan}");
    assert_eq!(plan["metrics"]["steps"], json!(3), "{plan}");
    let plan_path = write(&dir, "plan.json", &stdout(&out));
    let out = msmcts(["validate".as_ref(), inst.as_os_str(), plan_path.as_os_str()]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    for (name, to) in [("exact", [10.0, 15.0]), ("off", [10.0 - 0.9e-4, 15.0])] {
        let shortcut = write_json(
            &dir,
            &format!("shortcut-{name}.json"),
            &json!({"solved": true, "actions": [
                {"object": "a", "from": [4.0, 5.0], "to": to}
            ]}),
        );
        let out = msmcts(["validate".as_ref(), inst.as_os_str(), shortcut.as_os_str()]);
        assert_eq!(code(&out), 1, "{name}: stdout: {}", stdout(&out));
        let v = stdout_json(&out);
        assert_eq!(v["rule"], json!("place-tunnel"), "{v}");
        assert!(
            v["message"].as_str().is_some_and(|m| m.contains("\"b\"")),
            "{v}"
        );
    }
    // The mirror image: b starts 1.5e-4 deep in the tunnel, its goal 0.9e-4 away only 0.6e-4
    // deep. b is at its goal from the start, out of the way: one step, proven, and `validate`
    // accepts it (`optimal` used to return an invalid one-step plan here, and `validate` to
    // accept only the step written off the goal).
    let inst = write_json(
        &dir,
        "mirror.json",
        &json!({
            "workspace": {"width": 20.0, "depth": 20.0},
            "robot": {"home": [10.0, -2.0], "path_width": 4.0},
            "object_radius": 1.0,
            "objects": [
                {"id": "a", "start": [4.0, 5.0], "goal": [10.0, 15.0]},
                {"id": "b", "start": [12.99985, 8.0], "goal": [12.99994, 8.0]}
            ]
        }),
    );
    let out = msmcts([
        "plan".as_ref(),
        inst.as_os_str(),
        "--planner".as_ref(),
        "optimal".as_ref(),
        "--iterations".as_ref(),
        "20000".as_ref(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let plan = stdout_json(&out);
    assert_eq!(plan["optimality"], json!("proven"), "{plan}");
    assert_eq!(plan["metrics"]["steps"], json!(1), "{plan}");
    for (name, to) in [("exact", [10.0, 15.0]), ("off", [10.0 - 0.9e-4, 15.0])] {
        let one = write_json(
            &dir,
            &format!("one-{name}.json"),
            &json!({"solved": true, "actions": [
                {"object": "a", "from": [4.0, 5.0], "to": to}
            ]}),
        );
        let out = msmcts(["validate".as_ref(), inst.as_os_str(), one.as_os_str()]);
        assert_eq!(code(&out), 0, "{name}: stdout: {}", stdout(&out));
    }
}

#[test]
fn plan_is_deterministic_with_an_iteration_budget() {
    let dir = scratch("plan_deterministic");
    let inst = write_json(&dir, "scene.json", &spec_instance());
    let run = || {
        let out = msmcts([
            "plan".as_ref(),
            inst.as_os_str(),
            "--seed".as_ref(),
            "3".as_ref(),
            "--iterations".as_ref(),
            "5000".as_ref(),
        ]);
        assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
        stdout_json(&out)["actions"].clone()
    };
    assert_eq!(run(), run());
}

#[test]
fn plan_writes_output_and_svg() {
    let dir = scratch("plan_output");
    let inst = write_json(&dir, "scene.json", &spec_instance());
    let plan = dir.join("plan.json");
    let svg = dir.join("plan.svg");
    let out = msmcts([
        "plan".as_ref(),
        inst.as_os_str(),
        "--output".as_ref(),
        plan.as_os_str(),
        "--svg".as_ref(),
        svg.as_os_str(),
        "--time-limit".as_ref(),
        "10".as_ref(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    assert!(out.stdout.is_empty(), "the plan went to --output");
    let text = std::fs::read_to_string(&plan).expect("plan written");
    let v: Value = serde_json::from_str(&text).expect("plan JSON");
    assert_eq!(v["solved"], json!(true));
    assert!(std::fs::read_to_string(&svg).expect("svg").contains("<svg"));
    // One line on stderr: planner, steps, tight bound, "solved" (no certificate), time.
    let steps = v["metrics"]["steps"].as_u64().expect("steps");
    let time = v["metrics"]["planning_time_s"].as_f64().expect("time");
    assert_eq!(
        stderr(&out),
        format!("ms-mcts-fvs: {steps} steps (tight bound 3), solved, {time:.3} s\n")
    );
}

/// With `--output`, the certified planner's line names what it proved; without `--output` the
/// plan goes to stdout and stderr stays empty.
#[test]
fn plan_output_line_names_the_certificate() {
    let dir = scratch("plan_output_line");
    let inst = write_json(&dir, "scene.json", &spec_instance());
    let plan = dir.join("plan.json");
    let out = msmcts([
        "plan".as_ref(),
        inst.as_os_str(),
        "--planner".as_ref(),
        "optimal".as_ref(),
        "--output".as_ref(),
        plan.as_os_str(),
        "--time-limit".as_ref(),
        "20".as_ref(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let line = stderr(&out);
    assert!(
        line.starts_with("optimal: 3 steps (tight bound 3), proven, ") && line.ends_with(" s\n"),
        "{line:?}"
    );
    assert_eq!(line.lines().count(), 1, "{line:?}");
    let out = msmcts([
        "plan".as_ref(),
        inst.as_os_str(),
        "--iterations".as_ref(),
        "2000".as_ref(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    assert!(out.stderr.is_empty(), "{}", stderr(&out));
}

#[test]
fn anytime_uses_the_budget_and_stops_in_time() {
    let dir = scratch("anytime");
    let inst = write_json(&dir, "scene.json", &spec_instance());
    let t0 = Instant::now();
    let out = msmcts([
        "plan".as_ref(),
        inst.as_os_str(),
        "--anytime".as_ref(),
        "--time-limit".as_ref(),
        "0.5".as_ref(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    assert!(
        t0.elapsed() < Duration::from_millis(1500),
        "took {:?}",
        t0.elapsed()
    );
    assert_eq!(stdout_json(&out)["solved"], json!(true));
}

#[test]
fn empty_instance_has_an_empty_plan() {
    let dir = scratch("empty_instance");
    let mut inst = spec_instance();
    inst["objects"] = json!([]);
    let path = write_json(&dir, "scene.json", &inst);
    let out = msmcts(["plan".as_ref(), path.as_os_str()]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let plan = stdout_json(&out);
    assert_eq!(plan["actions"], json!([]));
    assert_eq!(plan["metrics"]["steps"], json!(0));
}

// ---- exit 1 -------------------------------------------------------------------------------

#[test]
fn unsolvable_instance_exits_1_within_the_time_limit() {
    let dir = scratch("unsolvable");
    let path = write_json(&dir, "cyclic.json", &cyclic_instance());
    let t0 = Instant::now();
    let out = msmcts([
        "plan".as_ref(),
        path.as_os_str(),
        "--time-limit".as_ref(),
        "2".as_ref(),
    ]);
    let elapsed = t0.elapsed();
    assert_eq!(code(&out), 1, "stderr: {}", stderr(&out));
    assert!(elapsed < Duration::from_secs(3), "took {elapsed:?}");
    let plan = stdout_json(&out);
    assert_eq!(plan["solved"], json!(false));
    assert_eq!(plan["actions"], json!([]));
    let reason = plan["reason"].as_str().expect("a reason");
    assert!(!reason.is_empty());
    assert!(stderr(&out).contains(reason), "stderr gives the reason");
}

#[test]
fn unsolved_plan_goes_to_output() {
    let dir = scratch("unsolved_output");
    let path = write_json(&dir, "cyclic.json", &cyclic_instance());
    let plan = dir.join("plan.json");
    let out = msmcts([
        "plan".as_ref(),
        path.as_os_str(),
        "--time-limit".as_ref(),
        "1".as_ref(),
        "--output".as_ref(),
        plan.as_os_str(),
    ]);
    assert_eq!(code(&out), 1);
    assert!(out.stdout.is_empty());
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).expect("written")).expect("plan JSON");
    assert_eq!(v["solved"], json!(false));
}

/// Validates `actions` against `instance`, expecting rule `rule` broken at `step`.
fn broken(test: &str, instance: Value, actions: Value, step: u64, rule: &str) {
    let dir = scratch(test);
    let inst = write_json(&dir, "scene.json", &instance);
    let plan = write_json(
        &dir,
        "plan.json",
        &json!({"solved": true, "actions": actions}),
    );
    let out = msmcts(["validate".as_ref(), inst.as_os_str(), plan.as_os_str()]);
    assert_eq!(code(&out), 1, "stderr: {}", stderr(&out));
    let v = stdout_json(&out);
    assert_eq!(v["valid"], json!(false), "{v}");
    assert_eq!(v["step"], json!(step), "{v}");
    assert_eq!(v["rule"], json!(rule), "{v}");
    let message = v["message"].as_str().expect("a message");
    assert!(!message.is_empty());
    assert_eq!(stderr(&out).trim_end(), message);
}

#[test]
fn validate_from_rule() {
    broken(
        "rule_from",
        spec_instance(),
        json!([{"object": "a", "from": [6.0, 5.0], "to": [2.0, 8.0]}]),
        0,
        "from",
    );
}

#[test]
fn validate_to_rule_outside_the_floor() {
    broken(
        "rule_to_outside",
        spec_instance(),
        json!([{"object": "a", "from": [5.0, 5.0], "to": [0.5, 8.0]}]),
        0,
        "to",
    );
}

#[test]
fn validate_to_rule_overlap() {
    broken(
        "rule_to_overlap",
        spec_instance(),
        json!([
            {"object": "a", "from": [5.0, 5.0], "to": [2.0, 8.0]},
            {"object": "b", "from": [15.0, 5.0], "to": [3.0, 8.5]}
        ]),
        1,
        "to",
    );
}

#[test]
fn validate_pick_tunnel_rule() {
    broken(
        "rule_pick",
        line_instance(),
        json!([{"object": "d", "from": [10.0, 8.0], "to": [17.0, 8.0]}]),
        0,
        "pick-tunnel",
    );
}

#[test]
fn validate_place_tunnel_rule() {
    // Placing a at its goal sweeps through b at its start (docs/MODEL.md, *File formats*).
    broken(
        "rule_place",
        spec_instance(),
        json!([{"object": "a", "from": [5.0, 5.0], "to": [15.0, 15.0]}]),
        0,
        "place-tunnel",
    );
}

#[test]
fn validate_goal_rule() {
    broken("rule_goal", spec_instance(), json!([]), 0, "goal");
}

#[test]
fn validate_unknown_object() {
    broken(
        "rule_unknown",
        spec_instance(),
        json!([{"object": "zz", "from": [5.0, 5.0], "to": [2.0, 8.0]}]),
        0,
        "unknown-object",
    );
}

#[test]
fn validate_unsolved_plan_is_a_goal_violation_at_step_0() {
    let dir = scratch("unsolved_goal");
    let inst = write_json(&dir, "scene.json", &spec_instance());
    let plan = write_json(
        &dir,
        "plan.json",
        &json!({"solved": false, "actions": [], "reason": "time limit reached", "extra": 1}),
    );
    let out = msmcts(["validate".as_ref(), inst.as_os_str(), plan.as_os_str()]);
    assert_eq!(code(&out), 1);
    let v = stdout_json(&out);
    assert_eq!(v["rule"], json!("goal"));
    assert_eq!(v["step"], json!(0));
}

#[test]
fn render_rejects_an_invalid_plan() {
    let dir = scratch("render_invalid");
    let inst = write_json(&dir, "scene.json", &spec_instance());
    let plan = write_json(
        &dir,
        "plan.json",
        &json!({"solved": true, "actions": [{"object": "a", "from": [5.0, 5.0], "to": [15.0, 15.0]}]}),
    );
    let svg = dir.join("out.svg");
    let out = msmcts([
        "render".as_ref(),
        inst.as_os_str(),
        plan.as_os_str(),
        "--svg".as_ref(),
        svg.as_os_str(),
    ]);
    assert_eq!(code(&out), 1);
    assert!(stderr(&out).contains("place-tunnel"), "{}", stderr(&out));
    assert!(!svg.exists());
}

// ---- exit 2: bad input --------------------------------------------------------------------

#[test]
fn unknown_field() {
    bad_instance(
        "unknown_field",
        |v| v["objects"][0]["colour"] = json!("red"),
        &["colour"],
    );
}

#[test]
fn unknown_top_level_field() {
    bad_instance("unknown_top_field", |v| v["shelf"] = json!(1), &["shelf"]);
}

#[test]
fn missing_field() {
    bad_instance(
        "missing_field",
        |v| {
            v["objects"][1]
                .as_object_mut()
                .expect("object")
                .remove("goal");
        },
        &["objects[1]", "goal"],
    );
}

#[test]
fn wrong_type() {
    bad_instance(
        "wrong_type",
        |v| v["workspace"]["width"] = json!("20"),
        &["workspace.width"],
    );
}

#[test]
fn number_out_of_range() {
    bad_instance(
        "out_of_range",
        |v| v["objects"][0]["goal"] = json!([1e7, 15.0]),
        &["objects[0].goal", "range"],
    );
}

#[test]
fn non_finite_number() {
    let dir = scratch("non_finite");
    let text = serde_json::to_string(&spec_instance())
        .expect("json")
        .replace("20.0", "1e400");
    let path = write(&dir, "scene.json", &text);
    let out = msmcts(["plan".as_ref(), path.as_os_str()]);
    assert_bad_input(&out, &["scene.json"]);
}

#[test]
fn non_positive_size() {
    bad_instance(
        "zero_radius",
        |v| v["object_radius"] = json!(0.0),
        &["object_radius"],
    );
    bad_instance(
        "negative_depth",
        |v| v["workspace"]["depth"] = json!(-1.0),
        &["workspace.depth"],
    );
    bad_instance(
        "zero_own_radius",
        |v| v["objects"][1]["radius"] = json!(0.0),
        &["objects[1].radius"],
    );
}

#[test]
fn path_width_below_diameter() {
    bad_instance(
        "narrow_path",
        |v| v["robot"]["path_width"] = json!(1.5),
        &["robot.path_width"],
    );
}

#[test]
fn empty_id() {
    bad_instance(
        "empty_id",
        |v| v["objects"][0]["id"] = json!(""),
        &["objects[0].id"],
    );
}

#[test]
fn duplicate_id() {
    bad_instance(
        "duplicate_id",
        |v| v["objects"][1]["id"] = json!("a"),
        &["objects[1].id", "duplicate"],
    );
}

#[test]
fn disc_outside_the_floor() {
    bad_instance(
        "outside",
        |v| v["objects"][0]["start"] = json!([0.5, 5.0]),
        &["objects[0].start"],
    );
}

#[test]
fn overlapping_starts() {
    bad_instance(
        "overlapping_starts",
        |v| v["objects"][1]["start"] = json!([6.0, 5.5]),
        &["objects[1].start", "objects[0]"],
    );
}

#[test]
fn overlapping_goals() {
    bad_instance(
        "overlapping_goals",
        |v| v["objects"][1]["goal"] = json!([14.0, 15.0]),
        &["objects[1].goal", "objects[0]"],
    );
}

#[test]
fn robot_home_inside_the_shelf() {
    bad_instance(
        "home_inside",
        |v| v["robot"]["home"] = json!([10.0, 0.0]),
        &["robot.home"],
    );
}

#[test]
fn malformed_json() {
    let dir = scratch("malformed");
    let path = write(&dir, "scene.json", "{\"workspace\": {\"width\": 20.0,");
    assert_bad_input(
        &msmcts(["plan".as_ref(), path.as_os_str()]),
        &["scene.json"],
    );
    let svg = dir.join("x.svg");
    let out = msmcts([
        "render".as_ref(),
        path.as_os_str(),
        "--svg".as_ref(),
        svg.as_os_str(),
    ]);
    assert_bad_input(&out, &["scene.json"]);
    assert!(!svg.exists());
    // A malformed plan file is bad input too.
    let inst = write_json(&dir, "good.json", &spec_instance());
    let plan = write(&dir, "plan.json", "[1, 2");
    let out = msmcts(["validate".as_ref(), inst.as_os_str(), plan.as_os_str()]);
    assert_bad_input(&out, &["plan.json"]);
}

#[test]
fn plan_with_a_wrong_type() {
    let dir = scratch("plan_wrong_type");
    let inst = write_json(&dir, "scene.json", &spec_instance());
    let plan = write_json(
        &dir,
        "plan.json",
        &json!({"solved": true, "actions": [{"object": "a", "from": "here", "to": [1.0, 1.0]}]}),
    );
    let out = msmcts(["validate".as_ref(), inst.as_os_str(), plan.as_os_str()]);
    assert_bad_input(&out, &["plan.json", "actions[0].from"]);
}

#[test]
fn missing_file() {
    let dir = scratch("missing_file");
    let path = dir.join("nope.json");
    assert_bad_input(&msmcts(["plan".as_ref(), path.as_os_str()]), &["nope.json"]);
    let inst = write_json(&dir, "scene.json", &spec_instance());
    assert_bad_input(
        &msmcts(["validate".as_ref(), inst.as_os_str(), path.as_os_str()]),
        &["nope.json"],
    );
}

#[test]
fn unknown_planner() {
    let dir = scratch("unknown_planner");
    let inst = write_json(&dir, "scene.json", &spec_instance());
    let out = msmcts([
        "plan".as_ref(),
        inst.as_os_str(),
        "--planner".as_ref(),
        "nope".as_ref(),
    ]);
    assert_bad_input(&out, &["--planner", "nope", "ms-mcts"]);
    let out = msmcts(["bench", "--planners", "ms-mcts,nope", "--per-count", "1"]);
    assert_bad_input(&out, &["--planners", "nope"]);
}

#[test]
fn bad_usage_exits_2() {
    let out = msmcts(["plan"]);
    assert_eq!(code(&out), 2);
    assert!(out.stdout.is_empty());
    let out = msmcts(["frobnicate"]);
    assert_eq!(code(&out), 2);
    let dir = scratch("bad_usage");
    let inst = write_json(&dir, "scene.json", &spec_instance());
    for limit in ["0", "-1", "nan", "1e300"] {
        let out = msmcts([
            "plan".as_ref(),
            inst.as_os_str(),
            "--time-limit".as_ref(),
            limit.as_ref(),
        ]);
        assert_eq!(code(&out), 2, "--time-limit {limit}");
        assert!(out.stdout.is_empty());
    }
}

// ---- generate -----------------------------------------------------------------------------

#[test]
fn generate_is_deterministic() {
    let a = msmcts(["generate", "--objects", "5", "--seed", "7"]);
    let b = msmcts(["generate", "--objects", "5", "--seed", "7"]);
    assert_eq!(code(&a), 0, "stderr: {}", stderr(&a));
    assert_eq!(a.stdout, b.stdout);
    let c = msmcts(["generate", "--objects", "5", "--seed", "8"]);
    assert_ne!(a.stdout, c.stdout);
    let inst = stdout_json(&a);
    assert_eq!(inst["objects"].as_array().map(Vec::len), Some(5));
}

#[test]
fn generate_count_writes_named_files() {
    let dir = scratch("generate_count");
    let out = msmcts([
        "generate".as_ref(),
        "--objects".as_ref(),
        "4".as_ref(),
        "--seed".as_ref(),
        "3".as_ref(),
        "--count".as_ref(),
        "3".as_ref(),
        "--out".as_ref(),
        dir.join("suite").as_os_str(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let mut names: Vec<String> = std::fs::read_dir(dir.join("suite"))
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "paper-n4-s3-0.json",
            "paper-n4-s3-1.json",
            "paper-n4-s3-2.json"
        ]
    );
    // Instance 0 is what stdout gets.
    let single = msmcts(["generate", "--objects", "4", "--seed", "3"]);
    let file = std::fs::read(dir.join("suite").join("paper-n4-s3-0.json")).expect("file");
    assert_eq!(single.stdout, file);
}

#[test]
fn generate_many_without_out_is_bad_usage() {
    let out = msmcts(["generate", "--objects", "4", "--seed", "1", "--count", "2"]);
    assert_bad_input(&out, &["--count"]);
    let out = msmcts(["generate", "--objects", "0", "--seed", "1"]);
    assert_bad_input(&out, &["--objects"]);
}

// ---- render -------------------------------------------------------------------------------

#[test]
fn render_scene_and_storyboard() {
    let dir = scratch("render");
    let inst = write_json(&dir, "scene.json", &spec_instance());
    let svg = dir.join("scene.svg");
    let out = msmcts([
        "render".as_ref(),
        inst.as_os_str(),
        "--svg".as_ref(),
        svg.as_os_str(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    assert!(std::fs::read_to_string(&svg).expect("svg").contains("<svg"));

    let plan = dir.join("plan.json");
    let out = msmcts([
        "plan".as_ref(),
        inst.as_os_str(),
        "--output".as_ref(),
        plan.as_os_str(),
        "--time-limit".as_ref(),
        "10".as_ref(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let story = dir.join("story.svg");
    let out = msmcts([
        "render".as_ref(),
        inst.as_os_str(),
        plan.as_os_str(),
        "--svg".as_ref(),
        story.as_os_str(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let text = std::fs::read_to_string(&story).expect("svg");
    assert!(text.contains("<svg"));
    // Each step draws its executed motion (retract, arc, extend) at the plan's reaches.
    let steps = serde_json::from_str::<Value>(&std::fs::read_to_string(&plan).expect("plan"))
        .expect("plan JSON")["actions"]
        .as_array()
        .map_or(0, Vec::len);
    assert!(steps > 0);
    assert_eq!(text.matches(r#"class="executed""#).count(), steps);
    // A plan whose reach sweeps through an object is not drawn.
    let bad = write_json(
        &dir,
        "bad.json",
        &json!({"solved": true, "actions": limiting_action(12.5)}),
    );
    let inst2 = write_json(&dir, "limiting.json", &limiting_disc_instance());
    let out = msmcts([
        "render".as_ref(),
        inst2.as_os_str(),
        bad.as_os_str(),
        "--svg".as_ref(),
        story.as_os_str(),
    ]);
    assert_eq!(code(&out), 1, "stderr: {}", stderr(&out));
    assert!(
        stderr(&out).contains("rotation-blocked"),
        "{}",
        stderr(&out)
    );
}

// ---- bench --------------------------------------------------------------------------------

/// `--planners all` runs every registered planner, the baselines included.
#[test]
fn bench_all_runs_every_planner() {
    let dir = scratch("bench-all");
    let out = msmcts([
        "bench".as_ref(),
        "--planners".as_ref(),
        "all".as_ref(),
        "--per-count".as_ref(),
        "1".as_ref(),
        "--objects".as_ref(),
        "4".as_ref(),
        "--iterations".as_ref(),
        "3000".as_ref(),
        "--time-limit".as_ref(),
        "5".as_ref(),
        "--jobs".as_ref(),
        "2".as_ref(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let csv = std::fs::read_to_string(dir.join("instances.csv")).expect("csv");
    let planners: Vec<&str> = csv
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').next())
        .collect();
    assert_eq!(planners, rearrangement::registry::PLANNER_NAMES);
    let table = stdout(&out);
    assert!(table.contains("| birrt-mrs | easy |"), "{table}");
    assert!(table.contains("| perts-cirs | easy |"), "{table}");
}

#[test]
fn bench_writes_csv_and_summary() {
    let dir = scratch("bench");
    let out = msmcts([
        "bench".as_ref(),
        "--planners".as_ref(),
        "ms-mcts".as_ref(),
        "--per-count".as_ref(),
        "2".as_ref(),
        "--objects".as_ref(),
        "4,5".as_ref(),
        "--time-limit".as_ref(),
        "5".as_ref(),
        "--jobs".as_ref(),
        "2".as_ref(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let table = stdout(&out);
    assert!(table.contains("| ms-mcts | easy |"), "{table}");
    assert!(table.contains("| ms-mcts | easy+medium |"), "{table}");
    assert!(table.contains("parallel load"), "{table}");
    let csv = std::fs::read_to_string(dir.join("instances.csv")).expect("csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "planner,instance,objects,level,solved,valid,time_s,steps,relocation,gripper,lb_steps,lb_relocation,executed_gripper,full_retrieval_gripper,turns_inside,optimality,lb_steps_tight,optimality_gap"
        )
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 4);
    assert!(
        rows[0].starts_with("ms-mcts,paper-n4-s0-0,4,easy,"),
        "{}",
        rows[0]
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("json"))
            .expect("summary JSON");
    let rows = summary.as_array().expect("a list");
    let levels: Vec<&str> = rows.iter().filter_map(|r| r["level"].as_str()).collect();
    assert_eq!(levels, ["easy", "medium", "easy+medium"]);
    for r in rows {
        let executed = r["executed_mean"].as_f64().expect("executed_mean");
        let full = r["full_retrieval_mean"]
            .as_f64()
            .expect("full_retrieval_mean");
        assert!(executed <= full, "{r}");
        assert!(r["execution_saving_pct"].as_f64().is_some(), "{r}");
        assert!(r["turns_inside_pct"].as_f64().is_some(), "{r}");
    }
    for key in [
        "planner",
        "level",
        "instances",
        "solved",
        "success_rate",
        "time_mean",
        "time_std",
        "steps_mean",
        "steps_std",
        "relocation_mean",
        "relocation_std",
        "gripper_mean",
        "gripper_std",
        "steps_lb_ratio",
        "relocation_lb_ratio",
        "steps_tight_lb_ratio",
        "optimal_steps",
    ] {
        assert!(rows[0].get(key).is_some(), "summary lacks {key}");
    }
}

#[test]
fn bench_on_a_directory() {
    let dir = scratch("bench_dir");
    let suite = dir.join("suite");
    std::fs::create_dir_all(&suite).expect("dir");
    write_json(&suite, "b-spec.json", &spec_instance());
    write_json(&suite, "a-line.json", &line_instance());
    let out = msmcts([
        "bench".as_ref(),
        "--planners".as_ref(),
        "ms-mcts".as_ref(),
        "--instances".as_ref(),
        suite.as_os_str(),
        "--time-limit".as_ref(),
        "5".as_ref(),
        "--out".as_ref(),
        dir.join("out").as_os_str(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    assert!(
        stdout(&out).contains("| ms-mcts | other |"),
        "{}",
        stdout(&out)
    );
    let csv = std::fs::read_to_string(dir.join("out").join("instances.csv")).expect("csv");
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!(
        rows[0].starts_with("ms-mcts,a-line.json,2,other,true,true,"),
        "{}",
        rows[0]
    );
    assert!(
        rows[1].starts_with("ms-mcts,b-spec.json,2,other,true,true,"),
        "{}",
        rows[1]
    );

    // A bad file is bad input naming the file.
    write(&suite, "c-bad.json", "{}");
    let out = msmcts([
        "bench".as_ref(),
        "--planners".as_ref(),
        "ms-mcts".as_ref(),
        "--instances".as_ref(),
        suite.as_os_str(),
    ]);
    assert_bad_input(&out, &["c-bad.json"]);
}

#[test]
fn bench_scaling_writes_csv_and_svg() {
    let dir = scratch("bench_scaling");
    let out = msmcts([
        "bench".as_ref(),
        "--scaling".as_ref(),
        "--planners".as_ref(),
        "ms-mcts".as_ref(),
        "--objects".as_ref(),
        "3,4".as_ref(),
        "--per-count".as_ref(),
        "1".as_ref(),
        "--time-limit".as_ref(),
        "5".as_ref(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    let csv = std::fs::read_to_string(dir.join("scaling.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(
        std::fs::read_to_string(dir.join("scaling.svg"))
            .expect("svg")
            .contains("<svg")
    );
}

/// A stage order that breaks the goal dependency graph (`ms-mcts-random-permutation` placing
/// the nearer of two goals in a column first) fails with a reason that says the plan is stuck
/// and names both objects.
#[test]
fn a_stuck_stage_order_is_the_reason() {
    let dir = scratch("stuck");
    let instance = json!({
        "workspace": {"width": 20.0, "depth": 20.0},
        "robot": {"home": [10.0, -2.0], "path_width": 4.0},
        "object_radius": 1.0,
        "objects": [
            {"id": "near", "start": [3.0, 3.0], "goal": [10.0, 6.0]},
            {"id": "far", "start": [17.0, 3.0], "goal": [10.0, 16.0]}
        ]
    });
    let path = write_json(&dir, "column.json", &instance);
    let mut stuck = false;
    for seed in 0..16 {
        let seed = seed.to_string();
        let out = msmcts([
            "plan".as_ref(),
            path.as_os_str(),
            "--planner".as_ref(),
            "ms-mcts-random-permutation".as_ref(),
            "--seed".as_ref(),
            seed.as_ref(),
            "--iterations".as_ref(),
            "3000".as_ref(),
        ]);
        if code(&out) == 1 {
            let plan = stdout_json(&out);
            let reason = plan["reason"].as_str().expect("a reason");
            assert!(
                reason.contains("stuck")
                    && reason.contains("\"far\"")
                    && reason.contains("\"near\""),
                "{reason}"
            );
            assert!(stderr(&out).contains(reason));
            stuck = true;
            break;
        }
        assert_eq!(code(&out), 0, "stderr: {}", stderr(&out));
    }
    assert!(stuck, "no seed drew the order that breaks the graph");
}
