//! Planning with boxes (docs/MODEL.md, *Movable boxes*): every planner of the MS-MCTS family and
//! `ms-mcts-fvs` on random scenes mixing discs, boxes and obstacles, judged by the validator; two
//! hand-made scenes (a box that must be turned to get out of the way, a box wider than the arm);
//! the baselines' refusal.

use std::f64::consts::PI;

use proptest::prelude::*;

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rearrangement::body::{ANGLE_TOL, same_angle};
use rearrangement::geometry::{BUFFER_TOL, Point};
use rearrangement::planner::{PlanFailure, PlanOptions};
use rearrangement::registry::{BASELINE_PLANNERS, planner_by_name};
use rearrangement::scene::Scene;
use rearrangement::validate::validate;

/// The MS-MCTS family and its variants: the planners that plan boxes.
const FAMILY: &[&str] = &[
    "ms-mcts",
    "ms-mcts-discrete",
    "ms-mcts-random-order",
    "ms-mcts-no-postopt",
    "ms-mcts-restarts",
    "ms-mcts-fvs",
    "ms-mcts-fvs-exec",
    "ms-mcts-random-permutation",
];

/// One object of a random scene: a disc (`half == None`) or a box.
struct Drawn {
    start: Point,
    goal: Point,
    half: Option<[f64; 2]>,
    start_angle: f64,
    goal_angle: f64,
}

/// A random scene on the paper's floor (20 x 20, home (10, -2), path width 4, radius 1) with
/// `discs` discs, `boxes` boxes (half extents in [0.7, 1.3] x [0.4, 0.9], angles in [0, pi))
/// and `obstacles` small disc obstacles, all apart by their bounding circles (so the scene is
/// valid by construction).
fn random_scene(seed: u64, discs: usize, boxes: usize, obstacles: usize) -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut taken_start: Vec<(Point, f64)> = Vec::new();
    let mut taken_goal: Vec<(Point, f64)> = Vec::new();
    let draw_point = |rng: &mut ChaCha8Rng, taken: &mut Vec<(Point, f64)>, r: f64| loop {
        let p = Point::new(rng.random_range(r..20.0 - r), rng.random_range(r..20.0 - r));
        if taken
            .iter()
            .all(|&(q, rq)| (p - q).length() > r + rq + 0.05)
        {
            taken.push((p, r));
            return p;
        }
    };
    let mut objects = Vec::new();
    for k in 0..discs + boxes {
        let half =
            (k >= discs).then(|| [rng.random_range(0.7..1.3), rng.random_range(0.4..0.9f64)]);
        let r = half.map_or(1.0, |h| h[0].hypot(h[1]));
        let start = draw_point(&mut rng, &mut taken_start, r);
        let goal = draw_point(&mut rng, &mut taken_goal, r);
        objects.push(Drawn {
            start,
            goal,
            half,
            start_angle: rng.random_range(0.0..PI),
            goal_angle: rng.random_range(0.0..PI),
        });
    }
    let mut posts = Vec::new();
    for _ in 0..obstacles {
        // Apart from every start and goal.
        let mut both: Vec<(Point, f64)> = taken_start.iter().chain(&taken_goal).copied().collect();
        let p = draw_point(&mut rng, &mut both, 0.4);
        taken_start.push((p, 0.4));
        taken_goal.push((p, 0.4));
        posts.push(p);
    }
    let objects: Vec<String> = objects
        .iter()
        .enumerate()
        .map(|(i, o)| match o.half {
            None => format!(
                r#"{{"id": "d{i}", "start": [{}, {}], "goal": [{}, {}]}}"#,
                o.start.x, o.start.y, o.goal.x, o.goal.y
            ),
            Some(h) => format!(
                r#"{{"id": "b{i}", "shape": "box", "half_extents": [{}, {}],
                    "start": [{}, {}], "start_angle": {}, "goal": [{}, {}], "goal_angle": {}}}"#,
                h[0], h[1], o.start.x, o.start.y, o.start_angle, o.goal.x, o.goal.y, o.goal_angle
            ),
        })
        .collect();
    let posts: Vec<String> = posts
        .iter()
        .enumerate()
        .map(|(i, p)| {
            format!(
                r#"{{"id": "post{i}", "shape": "disc", "center": [{}, {}], "radius": 0.4}}"#,
                p.x, p.y
            )
        })
        .collect();
    Scene::from_json(&format!(
        r#"{{"workspace": {{"width": 20.0, "depth": 20.0}},
            "robot": {{"home": [10.0, -2.0], "path_width": 4.0}}, "object_radius": 1.0,
            "objects": [{}], "obstacles": [{}]}}"#,
        objects.join(","),
        posts.join(",")
    ))
    .expect("a valid random scene")
}

/// Checks a plan of `name` on `scene`: the validator accepts it, every box placed at its goal
/// gets the goal angle exactly, and every other pose a box is put at keeps the planner margin
/// from the obstacles. Returns the validator's verdict as a test result.
fn check_plan(
    scene: &Scene,
    name: &str,
    actions: &[rearrangement::plan::Action],
) -> Result<(), TestCaseError> {
    validate(scene, actions).map_err(|v| TestCaseError::fail(format!("{name}: {v}")))?;
    for a in actions {
        let k = a.object;
        if !scene.is_box(k) {
            prop_assert_eq!(a.from_angle, 0.0);
            prop_assert_eq!(a.to_angle, 0.0);
            continue;
        }
        if a.to == scene.goals[k] {
            prop_assert_eq!(
                a.to_angle,
                scene.goal_angles[k],
                "{}: a box at its goal",
                name
            );
        } else {
            prop_assert!(
                scene
                    .obstacle_overlapping_at(k, a.to, a.to_angle, BUFFER_TOL)
                    .is_none(),
                "{}: a buffer pose on an obstacle",
                name
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// Random scenes mixing discs, boxes and obstacles: every plan of the family is valid; a
    /// failure is a cyclic goal dependency graph or an obstacle that makes the scene unsolvable
    /// (`Unsolvable`), the search budget (`Budget`), or, for the random permutation only, an
    /// order that breaks the graph (`Stuck`).
    #[test]
    fn every_family_plan_on_scenes_with_boxes_is_valid(
        seed in any::<u64>(),
        discs in 0usize..=3,
        boxes in 1usize..=3,
        obstacles in 0usize..=2,
        plan_seed in 0u64..4,
    ) {
        let scene = random_scene(seed, discs, boxes, obstacles);
        prop_assert!(scene.has_boxes());
        for &name in FAMILY {
            let planner = planner_by_name(name).unwrap();
            match planner.plan(&scene, &PlanOptions::iterations(4_000), plan_seed) {
                Ok(planned) => check_plan(&scene, name, &planned.actions)?,
                Err(PlanFailure::Unsolvable(_)) | Err(PlanFailure::Budget(_)) => {}
                Err(PlanFailure::Stuck { .. }) if name == "ms-mcts-random-permutation" => {}
                Err(e) => prop_assert!(false, "{}: {}", name, e),
            }
        }
    }
}

/// Whether two or more objects block each other's picking tunnels at the start (a cycle of "the
/// picking tunnel of `i` is blocked by `j`"): none of them can move first, so the scene has no
/// plan. Random scenes with boxes have it more often than the paper's suite (a box's tunnel may
/// be wider than the arm).
fn start_deadlock(scene: &Scene) -> bool {
    use rearrangement::geometry::TOL;
    let graph: Vec<Vec<usize>> = (0..scene.len())
        .map(|i| {
            let t = scene.tunnel_at(i, scene.starts[i], scene.start_angles[i]);
            scene
                .blockers_at(&t, &scene.starts, &scene.start_angles, Some(i), TOL)
                .collect()
        })
        .collect();
    rearrangement::dependency::find_cycle(&graph).is_some()
}

/// Most random scenes with boxes are solved: ms-mcts and ms-mcts-fvs fail on at most one in ten
/// of the scenes that are not unsolvable by construction (a cyclic goal dependency graph, an
/// obstacle, a start deadlock), on 24 seeded scenes of 2 to 5 objects, half of them boxes, at
/// 20,000 iterations.
#[test]
fn ms_mcts_and_fvs_solve_random_scenes_with_boxes() {
    let mut solved = [0usize; 2];
    let mut solvable = 0usize;
    for seed in 0..24u64 {
        let n = 2 + (seed % 4) as usize;
        let boxes = n.div_ceil(2);
        let scene = random_scene(1000 + seed, n - boxes, boxes, (seed % 3) as usize);
        let unsolvable = rearrangement::dependency::find_cycle(
            &rearrangement::dependency::goal_dependency_graph(&scene),
        )
        .is_some()
            || scene.obstacle_infeasibility().is_some()
            || start_deadlock(&scene);
        if unsolvable {
            continue;
        }
        solvable += 1;
        for (k, name) in ["ms-mcts", "ms-mcts-fvs"].into_iter().enumerate() {
            let planner = planner_by_name(name).unwrap();
            match planner.plan(&scene, &PlanOptions::iterations(20_000), seed) {
                Ok(planned) => {
                    validate(&scene, &planned.actions)
                        .unwrap_or_else(|v| panic!("{name}, seed {seed}: {v}"));
                    solved[k] += 1;
                }
                Err(e) => eprintln!("{name}, seed {seed}: {e}"),
            }
        }
    }
    assert!(solvable >= 10, "{solvable} solvable scenes");
    for (k, name) in ["ms-mcts", "ms-mcts-fvs"].into_iter().enumerate() {
        assert!(
            solved[k] * 10 >= solvable * 9,
            "{name}: {} of {solvable} solved",
            solved[k]
        );
    }
}

/// A scene of the 10 x 20 floor (home (5, -2), path width 2, radius 1) with `objects`.
fn narrow_floor(objects: &str) -> Scene {
    Scene::from_json(&format!(
        r#"{{"workspace": {{"width": 10.0, "depth": 20.0}},
            "robot": {{"home": [5.0, -2.0], "path_width": 2.0}}, "object_radius": 1.0,
            "objects": [{objects}]}}"#
    ))
    .expect("a valid hand-made scene")
}

/// The box `b` (4.4 long, 1 deep, across the arm at angle 0) stands at its goal in the placing
/// tunnel of the disc `d`, whose goal is behind it: `b` must get out of the way and come back.
/// At its start angle it fits nowhere aside: its tunnel there is 4.4 wide (wider than the arm),
/// and no room beside `d`'s way is wide enough for it; turned towards the home it fits beside
/// the way, in a tunnel of the arm's width. Every planner of the family turns it, and puts it
/// back at its goal angle exactly (but the random permutation, which may place `b` first and
/// get stuck).
#[test]
fn a_box_turns_to_get_out_of_the_way() {
    let scene = narrow_floor(
        r#"{"id": "b", "shape": "box", "half_extents": [2.2, 0.5],
            "start": [5.0, 8.0], "start_angle": 0.0, "goal": [5.0, 8.0], "goal_angle": 0.0},
           {"id": "d", "start": [9.0, 3.0], "goal": [5.0, 15.0]}"#,
    );
    // At the start angle the box's tunnel is as wide as the box.
    let t = scene.tunnel_at(0, scene.starts[0], 0.0);
    assert!((t.half_width - 2.2).abs() < 1e-9, "{}", t.half_width);
    // Turned along the arm it is the arm's width.
    let turned = scene.tunnel_at(0, Point::new(2.0, 10.0), (12.0f64).atan2(-3.0));
    assert!(
        (turned.half_width - 1.0).abs() < 1e-9,
        "{}",
        turned.half_width
    );
    for &name in FAMILY
        .iter()
        .filter(|&&n| n != "ms-mcts-random-permutation")
    {
        let planner = planner_by_name(name).unwrap();
        let planned = planner
            .plan(&scene, &PlanOptions::iterations(20_000), 1)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        validate(&scene, &planned.actions).unwrap_or_else(|v| panic!("{name}: {v}"));
        let half = [2.2, 0.5];
        let aside = planned
            .actions
            .iter()
            .find(|a| a.object == 0)
            .unwrap_or_else(|| panic!("{name}: the box never moves"));
        assert!(
            !same_angle(aside.to_angle, 0.0, half, ANGLE_TOL),
            "{name}: the box went aside unturned: {aside:?}"
        );
        let back = planned.actions.iter().rfind(|a| a.object == 0).unwrap();
        assert_eq!(back.to, scene.goals[0], "{name}");
        assert_eq!(back.to_angle, 0.0, "{name}: back at its goal angle exactly");
        assert!(planned.actions.len() >= 3, "{name}");
    }
}

/// A box wider than the arm at every angle (half extents 1.6 x 1.3 against a half width of 1):
/// its tunnels are wider than the arm's, and every planner of the family still plans it around
/// two discs, validly.
#[test]
fn a_box_wider_than_the_arm_is_planned() {
    let scene = narrow_floor(
        r#"{"id": "wide", "shape": "box", "half_extents": [1.6, 1.3],
            "start": [5.0, 6.0], "start_angle": 0.3, "goal": [5.0, 16.0], "goal_angle": 1.2},
           {"id": "d", "start": [5.0, 12.0], "goal": [2.0, 4.0]},
           {"id": "e", "start": [8.5, 17.0], "goal": [8.0, 8.0]}"#,
    );
    for angle in [0.0, 0.5, 1.0, 1.5, 2.0, 3.0] {
        let t = scene.tunnel_at(0, scene.starts[0], angle);
        assert!(
            t.half_width >= 1.3 - 1e-9,
            "angle {angle}: {}",
            t.half_width
        );
    }
    for &name in FAMILY
        .iter()
        .filter(|&&n| n != "ms-mcts-random-permutation")
    {
        let planner = planner_by_name(name).unwrap();
        let planned = planner
            .plan(&scene, &PlanOptions::iterations(20_000), 2)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        validate(&scene, &planned.actions).unwrap_or_else(|v| panic!("{name}: {v}"));
        let last = planned.actions.iter().rfind(|a| a.object == 0).unwrap();
        assert_eq!(last.to_angle, 1.2, "{name}");
    }
}

/// The baselines refuse a scene with a box, naming themselves and the box; on the same scene
/// without the box they plan.
#[test]
fn the_baselines_refuse_boxes() {
    let scene = narrow_floor(
        r#"{"id": "crate", "shape": "box", "half_extents": [1.0, 0.5],
            "start": [3.0, 5.0], "goal": [7.0, 12.0]},
           {"id": "d", "start": [8.0, 3.0], "goal": [2.0, 15.0]}"#,
    );
    for &name in BASELINE_PLANNERS {
        let planner = planner_by_name(name).unwrap();
        let reason = planner.refuses(&scene).expect("refused");
        assert!(
            reason.contains(name) && reason.contains("\"crate\""),
            "{reason}"
        );
        match planner.plan(&scene, &PlanOptions::iterations(1000), 0) {
            Err(PlanFailure::Unsupported(r)) => assert_eq!(r, reason),
            other => panic!("{name}: {other:?}"),
        }
        let discs = narrow_floor(r#"{"id": "d", "start": [8.0, 3.0], "goal": [2.0, 15.0]}"#);
        assert!(planner.refuses(&discs).is_none());
        let planned = planner
            .plan(&discs, &PlanOptions::iterations(1000), 0)
            .unwrap();
        validate(&discs, &planned.actions).unwrap();
    }
    for &name in FAMILY {
        assert!(planner_by_name(name).unwrap().refuses(&scene).is_none());
    }
}

/// A disc scene written with `"shape": "disc"` on every object is the same scene as without it,
/// and every planner of the family plans it exactly as it plans the disc scene (same seed, same
/// iterations): boxes change nothing for discs.
#[test]
fn discs_written_with_their_shape_plan_as_before() {
    use rearrangement::generate::{SuiteParams, try_instance};
    use rearrangement::scene::Instance;
    for (n, i) in [(5usize, 0usize), (7, 3), (8, 1)] {
        let scene = try_instance(&SuiteParams::paper(), n, 0, i).expect("a generated instance");
        let mut value: serde_json::Value =
            serde_json::from_str(&scene.to_instance().to_json()).expect("json");
        for o in value["objects"].as_array_mut().expect("objects") {
            o["shape"] = serde_json::json!("disc");
        }
        let written = Scene::from_instance(&Instance::from_value(value).expect("instance"))
            .expect("a valid scene");
        assert_eq!(written, scene, "n{n}-{i}");
        assert!(!written.has_boxes());
        for name in ["ms-mcts", "ms-mcts-fvs", "ms-mcts-fvs-exec"] {
            let planner = planner_by_name(name).unwrap();
            let options = PlanOptions::iterations(3_000);
            let a = planner.plan(&scene, &options, 7).map(|p| p.actions);
            let b = planner.plan(&written, &options, 7).map(|p| p.actions);
            assert_eq!(a.is_ok(), b.is_ok(), "{name} n{n}-{i}");
            if let (Ok(a), Ok(b)) = (a, b) {
                validate(&scene, &a).unwrap_or_else(|v| panic!("{name} n{n}-{i}: {v}"));
                assert_eq!(a, b, "{name} n{n}-{i}");
                assert!(a.iter().all(|x| x.from_angle == 0.0 && x.to_angle == 0.0));
            }
        }
    }
}
