//! Scenes the unit tests share.

use crate::scene::Scene;

/// The paper's floor and robot (20 x 20, home (10, -2), path width 4, radius 1) with `objects`,
/// a comma-separated list of object JSON.
pub(crate) fn paper_floor(objects: &str) -> Scene {
    Scene::from_json(&format!(
        r#"{{"workspace": {{"width": 20.0, "depth": 20.0}},
            "robot": {{"home": [10.0, -2.0], "path_width": 4.0}},
            "object_radius": 1.0, "objects": [{objects}]}}"#
    ))
    .expect("a valid test scene")
}

/// The objects of the two-disc swap of docs/MODEL.md, *File formats* (here with equal radii): each
/// one's placing tunnel sweeps through the other's start.
pub(crate) const SWAP: &str = r#"{"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
    {"id": "b", "start": [15.0, 5.0], "goal": [5.0, 15.0]}"#;
