//! Movable boxes in the model (docs/MODEL.md, *Movable boxes*): the judge on hand-made cases (a
//! box that fits only when turned, a box wider than the arm, the rigid grasp, the angle of
//! rule 1, the goal angle modulo the symmetry), the lower bounds and the generator.

use std::f64::consts::{FRAC_PI_2, PI};

use rearrangement::execution::execute;
use rearrangement::generate::{
    SuiteParams, find_cycle, goal_dependency_graph, try_instance, try_instance_with_boxes,
    try_instance_with_obstacles,
};
use rearrangement::geometry::{Point, Tunnel};
use rearrangement::plan::{Action, Motion};
use rearrangement::scene::Scene;
use rearrangement::validate::{Rule, lower_bounds, validate, validate_with_motions};

fn p(x: f64, y: f64) -> Point {
    Point::new(x, y)
}

/// A 20 x 20 shelf, home (10, -2), path width 4, unit discs, with `objects` (JSON list items).
fn scene(objects: &str) -> Scene {
    Scene::from_json(&format!(
        r#"{{"workspace": {{"width": 20.0, "depth": 20.0}},
            "robot": {{"home": [10.0, -2.0], "path_width": 4.0}},
            "object_radius": 1.0, "objects": [{objects}]}}"#
    ))
    .unwrap_or_else(|e| panic!("{e}"))
}

fn rule(s: &Scene, plan: &[Action]) -> Option<Rule> {
    validate(s, plan).err().map(|v| v.rule)
}

#[test]
fn a_box_fits_between_two_discs_only_when_turned() {
    // Discs at x = 7 and x = 13 leave the gap [8, 12]; the 5 x 1 box fits only upright.
    let s = scene(&format!(
        r#"{{"id": "l", "start": [7.0, 10.0], "goal": [7.0, 10.0]}},
           {{"id": "r", "start": [13.0, 10.0], "goal": [13.0, 10.0]}},
           {{"id": "b", "shape": "box", "half_extents": [2.5, 0.5],
             "start": [10.0, 3.0], "goal": [10.0, 10.0], "goal_angle": {FRAC_PI_2}}}"#
    ));
    let upright = Action::posed(2, p(10.0, 3.0), 0.0, p(10.0, 10.0), FRAC_PI_2);
    let m = validate(&s, &[upright]).expect("upright it fits");
    assert_eq!(m.steps, 1);
    // Lying it overlaps both discs (rule 2), and it is not at its goal angle anyway.
    let lying = Action::posed(2, p(10.0, 3.0), 0.0, p(10.0, 10.0), 0.0);
    let v = validate(&s, &[lying]).expect_err("lying it overlaps");
    assert_eq!(v.rule, Rule::To);
    assert_eq!(v.objects, vec![2, 0, 1]);
    assert!(v.message.contains("\"b\""), "{}", v.message);
    // Turned by pi it is the same pose: accepted, at the goal exactly.
    let flipped = Action::posed(2, p(10.0, 3.0), PI, p(10.0, 10.0), FRAC_PI_2 + PI);
    assert_eq!(rule(&s, &[flipped]), None);
    // The goal angle modulo pi, within the tolerance.
    let near = Action::posed(2, p(10.0, 3.0), 0.0, p(10.0, 10.0), FRAC_PI_2 - PI + 5e-5);
    assert_eq!(rule(&s, &[near]), None);
    let off = Action::posed(2, p(10.0, 3.0), 0.0, p(10.0, 10.0), FRAC_PI_2 + 3e-4);
    assert_eq!(rule(&s, &[off]), Some(Rule::Goal));
}

#[test]
fn a_box_wider_than_the_arm_widens_its_tunnel() {
    // Half extents (3, 0.5) reached across (angle 0, straight ahead): e_perp = 3, so the tunnel
    // is 6 wide, x in [7, 13]. A unit disc at x = 13.5 reaches 12.5: it blocks; at 14.5 not.
    for (x, blocked) in [(13.5, true), (14.5, false)] {
        let s = scene(&format!(
            r#"{{"id": "d", "start": [{x}, 5.0], "goal": [{x}, 5.0]}},
               {{"id": "b", "shape": "box", "half_extents": [3.0, 0.5],
                 "start": [10.0, 12.0], "goal": [4.0, 17.0], "goal_angle": 0.0}}"#
        ));
        let t = s.tunnel_at(1, s.starts[1], 0.0);
        assert!((t.half_width - 3.0).abs() < 1e-12 && (t.length - 14.5).abs() < 1e-12);
        let a = Action::posed(1, p(10.0, 12.0), 0.0, p(4.0, 17.0), 0.0);
        let got = rule(&s, &[a]);
        if blocked {
            assert_eq!(got, Some(Rule::PickTunnel), "x = {x}");
        } else {
            assert_eq!(got, None, "x = {x}");
        }
    }
    // Reached along its long axis the same box keeps the arm's width: e_perp = 0.5.
    let s = scene(
        r#"{"id": "b", "shape": "box", "half_extents": [3.0, 0.5],
            "start": [10.0, 12.0], "start_angle": 1.5707963267948966, "goal": [10.0, 12.0],
            "goal_angle": 1.5707963267948966}"#,
    );
    let t = s.tunnel_at(0, s.starts[0], s.start_angles[0]);
    assert_eq!(t.half_width, 2.0);
    assert!((t.length - 17.0).abs() < 1e-12);
}

#[test]
fn the_tunnel_of_a_disc_is_the_disc_tunnel() {
    let s = scene(r#"{"id": "a", "start": [3.0, 7.0], "goal": [15.0, 15.0], "radius": 0.8}"#);
    for q in [p(3.0, 7.0), p(15.0, 15.0), p(10.0, -2.0), p(0.5, 19.0)] {
        assert_eq!(s.tunnel_at(0, q, 1.234), s.tunnel(q, 0));
        // The supports of a disc are its radius: the posed tunnel is the disc tunnel, bit for
        // bit, whenever the path is at least the diameter.
        assert_eq!(
            Tunnel::posed(s.home, q, 0.8, 0.8, 4.0),
            Tunnel::new(s.home, q, 0.8, 4.0)
        );
    }
}

#[test]
fn rule_one_reads_the_angle() {
    let s = scene(
        r#"{"id": "b", "shape": "box", "half_extents": [1.2, 0.5],
            "start": [5.0, 5.0], "start_angle": 0.3, "goal": [15.0, 15.0], "goal_angle": 0.3}"#,
    );
    let wrong = Action::posed(0, p(5.0, 5.0), 0.9, p(15.0, 15.0), 0.3);
    let v = validate(&s, &[wrong]).expect_err("the angle is not the box's");
    assert_eq!((v.rule, v.step), (Rule::From, 0));
    assert!(
        v.message.contains("\"b\"") && v.message.contains("0.3"),
        "{}",
        v.message
    );
    // Within the tolerance, or turned by pi, it is the box's angle.
    for a in [0.3 + 5e-5, 0.3 - PI] {
        assert_eq!(
            rule(&s, &[Action::posed(0, p(5.0, 5.0), a, p(15.0, 15.0), 0.3)]),
            None
        );
    }
    // A square box is the same turned by a quarter: its goal angle modulo pi/2.
    let sq = scene(
        r#"{"id": "q", "shape": "box", "half_extents": [0.8, 0.8],
            "start": [5.0, 5.0], "goal": [15.0, 15.0], "goal_angle": 0.2}"#,
    );
    let quarter = Action::posed(0, p(5.0, 5.0), FRAC_PI_2, p(15.0, 15.0), 0.2 + FRAC_PI_2);
    assert_eq!(rule(&sq, &[quarter]), None);
    let s2 = scene(
        r#"{"id": "q", "shape": "box", "half_extents": [0.8, 0.7],
            "start": [5.0, 5.0], "goal": [15.0, 15.0], "goal_angle": 0.2}"#,
    );
    assert_eq!(rule(&s2, &[quarter]), Some(Rule::From));
}

#[test]
fn the_rigid_grasp_turn() {
    // From (6, 10) to (14, 10): the arm turns by theta_t - theta_f; the box keeps its angle to
    // the arm only when it turns by the same.
    let home = p(10.0, -2.0);
    let theta = |q: Point| (q.y - home.y).atan2(q.x - home.x);
    let (from, to) = (p(6.0, 10.0), p(14.0, 10.0));
    let kept = theta(to) - theta(from);
    let s = scene(&format!(
        r#"{{"id": "b", "shape": "box", "half_extents": [1.2, 0.5],
             "start": [6.0, 10.0], "start_angle": 0.0, "goal": [14.0, 10.0], "goal_angle": {kept}}}"#
    ));
    let a = Action::posed(0, from, 0.0, to, kept);
    let reach = |rho: f64| Motion {
        reach: Some(rho),
        waypoints: None,
    };
    // Kept: a turn inside the shelf is accepted, and execution turns there.
    validate_with_motions(&s, &[a], &[reach(8.0)]).expect("the grasp is kept");
    let e = execute(&s, &[a]);
    assert!(e[0].reach > 0.0 && e[0].turns_inside, "{:?}", e[0]);
    // Not kept: reach 0 only.
    let s0 = scene(
        r#"{"id": "b", "shape": "box", "half_extents": [1.2, 0.5],
            "start": [6.0, 10.0], "goal": [14.0, 10.0]}"#,
    );
    let same = Action::posed(0, from, 0.0, to, 0.0);
    let v = validate_with_motions(&s0, &[same], &[reach(8.0)]).expect_err("the grasp turns");
    assert_eq!(v.rule, Rule::GraspAngle);
    assert!(v.message.contains("\"b\""), "{}", v.message);
    assert_eq!(v.rule.as_str(), "grasp-angle");
    validate_with_motions(&s0, &[same], &[reach(0.0)]).expect("at home the wrist turns it");
    assert_eq!(execute(&s0, &[same])[0].reach, 0.0);
    // A disc beside the path blocks the widened swept rectangles of a box carried across.
    let blocked = scene(&format!(
        r#"{{"id": "b", "shape": "box", "half_extents": [1.2, 0.5],
             "start": [6.0, 10.0], "start_angle": 0.0, "goal": [14.0, 10.0], "goal_angle": {kept}}},
           {{"id": "d", "start": [10.0, 9.5], "goal": [10.0, 9.5]}}"#
    ));
    let v = validate_with_motions(&blocked, &[a], &[reach(11.0)]).expect_err("swept through d");
    assert_eq!(v.rule, Rule::RotationBlocked);
    assert!(v.message.contains("\"d\""), "{}", v.message);
}

#[test]
fn bounds_count_a_box_off_its_goal_angle() {
    let s = scene(
        r#"{"id": "b", "shape": "box", "half_extents": [1.2, 0.5],
            "start": [10.0, 10.0], "goal": [10.0, 10.0], "goal_angle": 1.0},
           {"id": "c", "shape": "box", "half_extents": [1.2, 0.5],
            "start": [4.0, 10.0], "start_angle": 0.5, "goal": [4.0, 10.0], "goal_angle": 3.6416}"#,
    );
    let lb = lower_bounds(&s);
    assert_eq!((lb.steps, lb.steps_tight), (1, 1));
    assert_eq!(lb.relocation, 0.0);
    // The start pose within the tolerances of the goal pose is the goal pose.
    assert_eq!(s.start_angles[1], s.goal_angles[1]);
    let turn = Action::posed(0, p(10.0, 10.0), 0.0, p(10.0, 10.0), 1.0);
    let m = validate(&s, &[turn]).expect("turned in place");
    assert_eq!(m.steps, 1);
    assert_eq!(rule(&s, &[]), Some(Rule::Goal));
}

#[test]
fn generated_boxes() {
    let params = SuiteParams::paper();
    for (n, i, b) in [(4, 0, 1), (6, 3, 3), (8, 5, 4), (8, 11, 8)] {
        let plain = try_instance(&params, n, 7, i).expect("an instance");
        let made = try_instance_with_boxes(&params, n, 7, i, b, None).expect("an instance");
        let s = &made.scene;
        // Same centres, the asked number of boxes (or the kept discs named), valid, acyclic.
        assert_eq!(s.starts, plain.starts);
        assert_eq!(s.goals, plain.goals);
        let boxes = (0..n).filter(|&j| s.is_box(j)).count();
        assert_eq!(boxes + made.kept_discs.len(), b);
        assert!(find_cycle(&goal_dependency_graph(s)).is_none());
        let back = Scene::from_json(&s.to_instance().to_json()).expect("a valid instance");
        assert_eq!(&back, s);
        for j in (0..n).filter(|&j| s.is_box(j)) {
            let [a, c] = s.shapes[j].half_extents().unwrap_or_default();
            assert!(
                (0.7..=1.3).contains(&a) && (0.4..=0.9).contains(&c),
                "{a} {c}"
            );
            assert!((0.0..PI).contains(&s.start_angles[j]));
            assert!((0.0..PI).contains(&s.goal_angles[j]));
        }
        // The same seed, the same instance; another box count, another stream.
        let again = try_instance_with_boxes(&params, n, 7, i, b, None).expect("an instance");
        assert_eq!(again, made);
        // No boxes: the disc instance, unchanged; obstacles after boxes keep the boxes.
        let zero = try_instance_with_boxes(&params, n, 7, i, 0, None).expect("an instance");
        assert_eq!(zero.scene, plain);
        assert!(zero.kept_discs.is_empty());
        let zero_k = try_instance_with_boxes(&params, n, 7, i, 0, Some(3)).expect("an instance");
        assert_eq!(
            zero_k.scene,
            try_instance_with_obstacles(&params, n, 7, i, 3).expect("an instance")
        );
        let with_k = try_instance_with_boxes(&params, n, 7, i, b, Some(3)).expect("an instance");
        assert_eq!(with_k.scene.shapes, s.shapes);
        assert_eq!(with_k.scene.start_angles, s.start_angles);
        assert!(with_k.scene.obstacle_infeasibility().is_none());
        Scene::from_json(&with_k.scene.to_instance().to_json()).expect("a valid instance");
    }
}
