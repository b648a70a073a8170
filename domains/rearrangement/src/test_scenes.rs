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

/// The authors' stored instances' floor after conversion (20 x 20, home (11, -1), path width 4,
/// radius 1) with `objects`.
pub(crate) fn authors_floor(objects: &str) -> Scene {
    Scene::from_json(&format!(
        r#"{{"workspace": {{"width": 20.0, "depth": 20.0}},
            "robot": {{"home": [11.0, -1.0], "path_width": 4.0}},
            "object_radius": 1.0, "objects": [{objects}]}}"#
    ))
    .expect("a valid test scene")
}

/// The authors' regression case 2: `r` and `g` swap places on one line straight ahead of the
/// home (use with [`authors_floor`]; optimum 4 moves).
pub(crate) const NESTED_SWAP: &str = r#"{"id": "r", "start": [11.0, 6.0], "goal": [11.0, 16.0]},
    {"id": "g", "start": [11.0, 16.0], "goal": [11.0, 6.0]}"#;

/// The authors' regression case 7: two objects moving straight toward the home, side by side,
/// neither in the other's way (use with [`authors_floor`]).
pub(crate) const MONOTONE: &str = r#"{"id": "r", "start": [6.0, 16.0], "goal": [6.0, 6.0]},
    {"id": "g", "start": [16.0, 16.0], "goal": [16.0, 6.0]}"#;
