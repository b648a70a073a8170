//! The command line with wall checks (docs/MODEL.md, *Simulation*): `--check-walls` on `plan`,
//! `validate` and `bench`, the instance's `"check_walls"`, the unsolvable case answered at once
//! with exit 1 naming the object and the wall, and bad heights as bad input.

mod common;

use common::{assert_bad_instance, code, msmcts, scratch, stderr, stdout_json, write_json};

use std::time::{Duration, Instant};

use serde_json::{Value, json};

/// `b`'s start tunnel crosses the left wall (its far corner is at x = -0.22).
fn by_the_wall() -> Value {
    json!({
        "workspace": {"width": 20.0, "depth": 20.0},
        "robot": {"home": [10.0, -2.0], "path_width": 4.0},
        "object_radius": 1.0,
        "objects": [{"id": "b", "start": [2.0, 10.0], "goal": [10.0, 10.0]}]
    })
}

#[test]
fn plan_with_check_walls_is_unsolvable_at_once_naming_object_and_wall() {
    let dir = scratch("unsolvable");
    let path = write_json(&dir, "wall.json", &by_the_wall());
    let free = msmcts(["plan".as_ref(), path.as_os_str()]);
    assert_eq!(code(&free), 0, "{}", stderr(&free));
    let t0 = Instant::now();
    let out = msmcts([
        "plan".as_ref(),
        path.as_os_str(),
        "--check-walls".as_ref(),
        "--time-limit".as_ref(),
        "30".as_ref(),
    ]);
    assert!(t0.elapsed() < Duration::from_secs(5));
    assert_eq!(code(&out), 1, "{}", stderr(&out));
    let plan = stdout_json(&out);
    assert_eq!(plan["solved"], json!(false));
    let reason = plan["reason"].as_str().expect("reason");
    assert!(
        reason.contains("\"b\"") && reason.contains("left wall"),
        "{reason}"
    );
    assert!(stderr(&out).contains("left wall"));
    // The same from the instance's own flag.
    let mut inst = by_the_wall();
    inst["check_walls"] = json!(true);
    let path2 = write_json(&dir, "wall2.json", &inst);
    assert_eq!(code(&msmcts(["plan".as_ref(), path2.as_os_str()])), 1);

    // validate --check-walls judges the plan made without walls: its pick tunnel crosses.
    let plan_path = write_json(&dir, "plan.json", &stdout_json(&free));
    let ok = msmcts(["validate".as_ref(), path.as_os_str(), plan_path.as_os_str()]);
    assert_eq!(code(&ok), 0);
    let bad = msmcts([
        "validate".as_ref(),
        path.as_os_str(),
        plan_path.as_os_str(),
        "--check-walls".as_ref(),
    ]);
    assert_eq!(code(&bad), 1);
    let report = stdout_json(&bad);
    assert_eq!(report["rule"], json!("pick-tunnel"));
    assert!(
        report["message"]
            .as_str()
            .is_some_and(|m| m.contains("crosses the left wall")),
        "{report}"
    );
}

#[test]
fn bench_with_check_walls_counts_the_unsolvable() {
    let dir = scratch("bench");
    let inst = dir.join("instances");
    std::fs::create_dir_all(&inst).expect("dir");
    write_json(&inst, "wall.json", &by_the_wall());
    let run = |walls: bool| {
        let mut args = vec![
            "bench".to_string(),
            "--instances".into(),
            inst.display().to_string(),
            "--planners".into(),
            "ms-mcts".into(),
            "--iterations".into(),
            "500".into(),
        ];
        if walls {
            args.push("--check-walls".into());
        }
        let out = msmcts(&args);
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let free = run(false);
    let walls = run(true);
    assert!(free.contains("| 1 | 100.00 |"), "{free}");
    assert!(walls.contains("| 1 | 0.00 |"), "{walls}");
    assert!(
        walls.contains("Walls checked: 1 of 1 instances are unsolvable"),
        "{walls}"
    );
}

#[test]
fn heights_are_checked() {
    let mut inst = by_the_wall();
    inst["object_height"] = json!(4.0);
    inst["shelf_height"] = json!(3.0);
    assert_bad_instance(
        "heights",
        &inst,
        &["shelf_height", "must exceed the object height 4"],
    );
    let mut inst = by_the_wall();
    inst["check_walls"] = json!("yes");
    assert_bad_instance("check_walls_type", &inst, &["check_walls"]);
}
