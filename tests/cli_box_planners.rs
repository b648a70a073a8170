//! `msmcts plan` on an instance with a box (docs/MODEL.md, *Movable boxes*): the MS-MCTS family
//! plans it (exit 0, a plan with the boxes' angles); a baseline refuses it with exit 2 and one
//! line naming the file, the planner and the box.

mod common;

use common::{code, msmcts, scratch, stderr, stdout, write_json};
use serde_json::{Value, json};

fn instance_with_a_box() -> Value {
    json!({
        "workspace": {"width": 20.0, "depth": 20.0},
        "robot": {"home": [10.0, -2.0], "path_width": 4.0},
        "object_radius": 1.0,
        "objects": [
            {"id": "cereal", "shape": "box", "half_extents": [1.2, 0.5],
             "start": [10.0, 6.0], "start_angle": 0.3, "goal": [10.0, 14.0], "goal_angle": 1.57},
            {"id": "can", "start": [10.0, 11.0], "goal": [4.0, 4.0]}
        ]
    })
}

#[test]
fn a_baseline_refuses_a_box_with_exit_2() {
    let dir = scratch("a_baseline_refuses_a_box_with_exit_2");
    let path = write_json(&dir, "box.json", &instance_with_a_box());
    for planner in ["birrt-mrs", "perts-cirs"] {
        let out = msmcts([
            "plan",
            path.to_str().unwrap(),
            "--planner",
            planner,
            "--iterations",
            "1000",
        ]);
        assert_eq!(code(&out), 2, "{planner}: {}", stderr(&out));
        let err = stderr(&out);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        for needle in ["box.json", planner, "\"cereal\"", "box"] {
            assert!(err.contains(needle), "{planner}: {err:?} lacks {needle}");
        }
        assert!(stdout(&out).is_empty());
    }
}

#[test]
fn the_family_plans_a_box_with_its_angles() {
    let dir = scratch("the_family_plans_a_box_with_its_angles");
    let path = write_json(&dir, "box.json", &instance_with_a_box());
    for planner in ["ms-mcts", "ms-mcts-fvs"] {
        let out = msmcts([
            "plan",
            path.to_str().unwrap(),
            "--planner",
            planner,
            "--iterations",
            "20000",
        ]);
        assert_eq!(code(&out), 0, "{planner}: {}", stderr(&out));
        let plan: Value = serde_json::from_str(&stdout(&out)).expect("plan JSON");
        let actions = plan["actions"].as_array().expect("actions");
        let last_box = actions
            .iter()
            .rfind(|a| a["object"] == "cereal")
            .expect("the box moves");
        assert_eq!(last_box["to"], json!([10.0, 14.0]));
        assert_eq!(last_box["to_angle"], json!(1.57));
        for a in actions.iter().filter(|a| a["object"] == "can") {
            assert!(a.get("to_angle").is_none(), "{a}");
        }
    }
}
