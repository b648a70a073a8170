//! Quickstart: load an instance, plan it with the default planner, check the plan with the
//! validator and print its metrics beside the lower bounds.
//!
//! ```text
//! cargo run --example quickstart                  # the two-disc swap of docs/MODEL.md
//! cargo run --example quickstart -- scene.json    # your own instance
//! ```

use std::time::Duration;

use rearrangement::planner::PlanOptions;
use rearrangement::registry::{DEFAULT_PLANNER, planner_by_name};
use rearrangement::scene::Scene;
use rearrangement::validate::{lower_bounds, validate};

/// Two discs that each block the other's way to its goal: one must wait in a buffer.
const EMBEDDED: &str = r#"{
  "workspace": {"width": 20.0, "depth": 20.0},
  "robot": {"home": [10.0, -2.0], "path_width": 4.0},
  "object_radius": 1.0,
  "objects": [
    {"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
    {"id": "b", "start": [15.0, 5.0], "goal": [5.0, 15.0], "radius": 0.9}
  ]
}"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // 1. Load and check the instance (every rule of docs/MODEL.md, *Scene* and *File formats*).
    let text = match std::env::args().nth(1) {
        Some(path) => std::fs::read_to_string(path)?,
        None => EMBEDDED.to_string(),
    };
    let scene = Scene::from_json(&text)?;

    // 2. Plan with the default planner (MS-MCTS), ten seconds at most, seed 0.
    let planner = planner_by_name(DEFAULT_PLANNER).ok_or("the default planner is registered")?;
    let options = PlanOptions {
        time_limit: Some(Duration::from_secs(10)),
        ..PlanOptions::default()
    };
    let planned = planner.plan(&scene, &options, 0)?;

    // 3. Never trust a plan unchecked: the validator replays every action (docs/MODEL.md, *Actions
    // and plans*).
    let metrics = validate(&scene, &planned.actions)?;
    let bounds = lower_bounds(&scene);

    // 4. Report.
    for (k, a) in planned.actions.iter().enumerate() {
        println!(
            "{:>2}. {:<4} ({:6.2}, {:6.2}) -> ({:6.2}, {:6.2})",
            k + 1,
            scene.ids[a.object],
            a.from.x,
            a.from.y,
            a.to.x,
            a.to.y
        );
    }
    println!(
        "steps {} (lower bound {}, tight {}), relocation {:.2} (lower bound {:.2}), gripper {:.2}, planned in {:.3} s",
        metrics.steps,
        bounds.steps,
        bounds.steps_tight,
        metrics.relocation_distance,
        bounds.relocation,
        metrics.gripper_distance,
        planned.stats.elapsed.as_secs_f64()
    );
    Ok(())
}
