//! Wall checks (docs/MODEL.md, *Simulation*): the instance's `check_walls`, `object_height` and
//! `shelf_height`; every planner's plans with walls checked pass the judge with walls checked
//! (execution included); a start or goal tunnel crossing a checked wall is unsolvable at once,
//! naming the object and the wall; and a turn that would sweep the back wall is held back.

use std::time::{Duration, Instant};

use rearrangement::execution::execute;
use rearrangement::generate::paper_instance;
use rearrangement::geometry::{TOL, Wall};
use rearrangement::planner::{PlanFailure, PlanOptions};
use rearrangement::registry::{PLANNER_NAMES, planner_by_name};
use rearrangement::run::{Outcome, plan_checked};
use rearrangement::scene::{Scene, StaticBlocker};
use rearrangement::validate::validate_with_motions;

fn scene(objects: &str, extra: &str) -> Scene {
    Scene::from_json(&format!(
        r#"{{"workspace": {{"width": 20.0, "depth": 20.0}},
            "robot": {{"home": [10.0, -2.0], "path_width": 4.0}},
            "object_radius": 1.0, "objects": [{objects}]{extra}}}"#
    ))
    .unwrap_or_else(|e| panic!("{e}"))
}

/// One object from the far left to the far right corner: both tunnels clear the walls, but a
/// turn at the full reach 21.19 sweeps the back wall (at 90 degrees the carried disc's front is
/// at y = -2 + 22.19 = 20.19).
const CORNERS: &str = r#"{"id": "a", "start": [3.0, 18.0], "goal": [17.0, 18.0]}"#;

#[test]
fn the_instance_fields_are_read_and_written_back() {
    let s = scene(
        CORNERS,
        r#", "check_walls": true, "object_height": 2.5, "shelf_height": 4.0"#,
    );
    assert!(s.check_walls);
    assert_eq!((s.heights.object, s.heights.shelf), (Some(2.5), Some(4.0)));
    let back = s.to_instance();
    assert_eq!(back.check_walls, Some(true));
    assert_eq!(
        (back.object_height, back.shelf_height),
        (Some(2.5), Some(4.0))
    );
    assert!(!scene(CORNERS, "").check_walls);
    assert_eq!(scene(CORNERS, "").to_instance().check_walls, None);
}

#[test]
fn a_shelf_no_higher_than_its_objects_is_bad_input() {
    let text = |extra: &str| {
        format!(
            r#"{{"workspace": {{"width": 20.0, "depth": 20.0}},
                "robot": {{"home": [10.0, -2.0], "path_width": 4.0}},
                "object_radius": 1.0, "objects": [{CORNERS}]{extra}}}"#
        )
    };
    let e = Scene::from_json(&text(r#", "object_height": 3.0, "shelf_height": 3.0"#))
        .expect_err("equal heights");
    assert_eq!(e.field, "shelf_height");
    assert!(e.problem.contains("must exceed the object height 3"), "{e}");
    // Against the default shelf (5 r_max = 5).
    let e = Scene::from_json(&text(r#", "object_height": 5.5"#)).expect_err("default shelf");
    assert_eq!(e.field, "object_height");
    let e = Scene::from_json(&text(r#", "shelf_height": 2.0"#)).expect_err("default objects");
    assert_eq!(e.field, "shelf_height");
    let e = Scene::from_json(&text(r#", "shelf_height": -1.0"#)).expect_err("negative");
    assert_eq!(e.field, "shelf_height");
    let e = Scene::from_json(&text(r#", "check_walls": 1"#)).expect_err("not a bool");
    assert_eq!(e.field, "check_walls");
    Scene::from_json(&text(r#", "shelf_height": 3.5"#)).expect("above the default 3");
}

#[test]
fn a_tunnel_across_a_checked_wall_is_unsolvable_at_once() {
    // b's start (2, 10): its tunnel's far corner is at x = -0.22, across the left wall.
    let objects = r#"{"id": "b", "start": [2.0, 10.0], "goal": [10.0, 10.0]}"#;
    assert!(scene(objects, "").obstacle_infeasibility().is_none());
    let s = scene(objects, r#", "check_walls": true"#);
    let reason = s.obstacle_infeasibility().expect("unsolvable");
    assert!(reason.contains("\"b\""), "{reason}");
    assert!(reason.contains("crosses the left wall"), "{reason}");
    for name in PLANNER_NAMES {
        let planner = planner_by_name(name).expect("registered");
        let t0 = Instant::now();
        let r = planner.plan(&s, &PlanOptions::default(), 0);
        assert!(
            matches!(&r, Err(PlanFailure::Unsolvable(m)) if m.contains("left wall")),
            "{name}: {r:?}"
        );
        assert!(t0.elapsed() < Duration::from_secs(1), "{name}");
    }
    // The goal side, through the right wall.
    let s = scene(
        r#"{"id": "b", "start": [10.0, 10.0], "goal": [18.0, 10.0]}"#,
        r#", "check_walls": true"#,
    );
    let reason = s.obstacle_infeasibility().expect("unsolvable");
    assert!(
        reason.contains("goal") && reason.contains("right wall"),
        "{reason}"
    );
}

#[test]
fn an_object_at_its_goal_across_a_wall_is_a_fixed_obstacle() {
    // c stands at its goal by the left wall: it can never move (its tunnel crosses the wall),
    // and a's goal tunnel runs through it: unsolvable, and the reason follows the chain.
    let s = scene(
        r#"{"id": "c", "start": [2.0, 10.0], "goal": [2.0, 10.0]},
           {"id": "a", "start": [10.0, 4.0], "goal": [2.5, 14.0]}"#,
        r#", "check_walls": true"#,
    );
    let stuck = s.immovable_objects();
    assert_eq!(stuck[0], Some(Err(StaticBlocker::Wall(Wall::Left))));
    let reason = s.obstacle_infeasibility().expect("unsolvable");
    for needle in ["\"a\"", "\"c\"", "can never move", "the left wall"] {
        assert!(reason.contains(needle), "{reason} lacks {needle}");
    }
}

#[test]
fn the_judge_names_the_back_wall_of_a_turn() {
    use rearrangement::geometry::Point;
    use rearrangement::plan::{Action, Motion};
    let s = scene(CORNERS, r#", "check_walls": true"#);
    let action = Action::new(0, Point::new(3.0, 18.0), Point::new(17.0, 18.0));
    let rho = (action.from - s.home).length();
    let waypoints = rearrangement::execution::waypoints(s.home, action.from, action.to, rho);
    let motion = Motion {
        reach: Some(rho),
        waypoints: Some(waypoints.to_vec()),
    };
    let v = validate_with_motions(&s, &[action], &[motion]).expect_err("sweeps the back wall");
    assert_eq!(v.rule.as_str(), "rotation-blocked");
    assert!(v.message.contains("the back wall"), "{}", v.message);
}

#[test]
fn with_walls_checked_the_turn_stays_clear_of_the_back_wall() {
    let free = scene(CORNERS, "");
    let walls = scene(CORNERS, r#", "check_walls": true"#);
    for (s, far) in [(&free, true), (&walls, false)] {
        let outcome = plan_checked(
            planner_by_name("ms-mcts-fvs").expect("default"),
            s,
            &PlanOptions::iterations(2_000),
            0,
        );
        let Outcome::Solved {
            actions,
            executions,
            ..
        } = outcome
        else {
            panic!("{outcome:?}");
        };
        assert_eq!(actions.len(), 1);
        let rho = executions[0].reach;
        // The arc's outer corners reach sqrt((rho + 1)^2 + 2^2) from the home at (10, -2).
        let top = -2.0 + ((rho + 1.0).powi(2) + 4.0).sqrt();
        assert_eq!(top > 20.0 + TOL, far, "reach {rho}, top {top}");
    }
}

/// Instance `i` of the paper's suite with `n` objects, less the objects whose start or goal
/// tunnel crosses a wall, with walls checked: a random scene that stays solvable by the rule.
fn walled(n: usize, i: usize) -> Scene {
    let s = paper_instance(n, 0, i);
    let keep: Vec<usize> = (0..s.len())
        .filter(|&k| {
            !s.tunnel(s.starts[k], k).hits_walls(s.width, s.depth, TOL)
                && !s.tunnel(s.goals[k], k).hits_walls(s.width, s.depth, TOL)
        })
        .collect();
    let pick = |v: &[rearrangement::geometry::Point]| keep.iter().map(|&k| v[k]).collect();
    Scene {
        ids: keep.iter().map(|&k| s.ids[k].clone()).collect(),
        radii: keep.iter().map(|&k| s.radii[k]).collect(),
        shapes: keep.iter().map(|&k| s.shapes[k]).collect(),
        start_angles: keep.iter().map(|&k| s.start_angles[k]).collect(),
        goal_angles: keep.iter().map(|&k| s.goal_angles[k]).collect(),
        starts: pick(&s.starts),
        goals: pick(&s.goals),
        check_walls: true,
        ..s
    }
}

#[test]
fn every_planner_honours_checked_walls() {
    // Random scenes with walls checked: every plan passes the judge with walls checked,
    // execution included.
    let mut planned_some = 0;
    let mut crossing_without = 0;
    for (n, i) in [(6, 0), (7, 2), (8, 3), (8, 5)] {
        let s = walled(n, i);
        assert!(s.obstacle_infeasibility().is_none());
        // The same scene planned without wall checks: its plan crosses a wall at times (so
        // the check below can fail).
        let free = Scene {
            check_walls: false,
            ..s.clone()
        };
        let planner = planner_by_name("ms-mcts").expect("registered");
        if let Ok(p) = planner.plan(&free, &PlanOptions::iterations(3_000), 0) {
            let motions: Vec<_> = execute(&free, &p.actions)
                .iter()
                .map(|e| e.motion())
                .collect();
            crossing_without +=
                usize::from(validate_with_motions(&s, &p.actions, &motions).is_err());
        }
        for name in PLANNER_NAMES {
            let planner = planner_by_name(name).expect("registered");
            let options = PlanOptions {
                time_limit: Some(Duration::from_secs(10)),
                ..PlanOptions::iterations(3_000)
            };
            let Ok(planned) = planner.plan(&s, &options, 0) else {
                continue;
            };
            planned_some += 1;
            let executions = execute(&s, &planned.actions);
            let motions: Vec<_> = executions.iter().map(|e| e.motion()).collect();
            if let Err(v) = validate_with_motions(&s, &planned.actions, &motions) {
                panic!(
                    "{name} on paper-n{n}-s0-{i} less its wall-bound objects, walls checked: \
                     step {} {}: {}",
                    v.step,
                    v.rule.as_str(),
                    v.message
                );
            }
        }
    }
    assert!(planned_some >= 30, "only {planned_some} plans");
    assert!(
        crossing_without >= 1,
        "no plan made without walls crosses one"
    );
}
