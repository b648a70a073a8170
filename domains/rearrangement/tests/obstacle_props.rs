//! Static obstacles: the fast predicates against parry's contact query near the threshold, every
//! planner's plans on random scenes with obstacles checked by the judge, and the unsolvable rule
//! applied until nothing changes.

use std::time::Duration;

use proptest::prelude::*;
use rearrangement::generate::{SuiteParams, try_instance_with_obstacles};
use rearrangement::geometry::{BUFFER_TOL, Point, TOL, Tunnel};
use rearrangement::obstacles::{
    Obstacle, Rect, obstacle_blocks_tunnel, obstacle_blocks_tunnel_parry, obstacle_overlaps_disc,
    obstacle_overlaps_disc_parry, obstacles_overlap, parry_signed_distance,
};
use rearrangement::planner::{PlanFailure, PlanOptions};
use rearrangement::registry::{BASELINE_PLANNERS, PLANNER_NAMES, planner_by_name};
use rearrangement::scene::{Scene, StaticBlocker};
use rearrangement::validate::validate;

fn tunnel_strategy() -> impl Strategy<Value = Tunnel> {
    (
        0.0..20.0f64,
        -4.0..-0.5f64,
        0.0..20.0f64,
        0.0..20.0f64,
        0.5..1.5f64,
        0.0..2.0f64,
    )
        .prop_map(|(hx, hy, px, py, r, extra)| {
            Tunnel::new(Point::new(hx, hy), Point::new(px, py), r, 2.0 * r + extra)
        })
}

/// A box near the tunnel: its centre on the tunnel's edge line, moved outwards by `offset`
/// (so that its penetration is near zero for small offsets), turned by `angle`.
fn box_near(t: &Tunnel, along: f64, offset: f64, half: [f64; 2], angle: f64) -> Obstacle {
    let n = Point::new(-t.dir.y, t.dir.x);
    let edge = t.origin + t.dir * (along * t.length) + n * t.half_width;
    let rect = Rect::new(Point::ZERO, half, angle);
    // The box's extent towards the tunnel along -n.
    let reach = rect
        .corners()
        .iter()
        .map(|c| -c.dot(n))
        .fold(f64::NEG_INFINITY, f64::max);
    Obstacle::boxed("b", edge + n * (reach + offset), half, angle)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// The separating-axis penetration of a box and a tunnel equals parry's penetration depth,
    /// and the predicate agrees with parry's wherever the depth is not within 1e-9 of `tol`.
    /// Most cases put the box within 1e-3 of touching.
    #[test]
    fn box_tunnel_agrees_with_parry(
        t in tunnel_strategy(),
        along in -0.1..1.1f64,
        offset in prop_oneof![3 => -1e-3..1e-3f64, 1 => -1.5..1.5f64],
        hx in 0.5..2.0f64,
        hy in 0.25..1.0f64,
        angle in 0.0..std::f64::consts::PI,
    ) {
        let o = box_near(&t, along, offset, [hx, hy], angle);
        let rect = o.rect().expect("a box");
        let depth = rect.penetration(&Rect::of_tunnel(&t));
        let (shape, pose) = o.parry();
        let (c, tp) = Rect::of_tunnel(&t).parry();
        let parry = parry_signed_distance(&pose, &shape, &tp, &parry2d_f64::shape::SharedShape::new(c));
        if depth > 0.0 || parry < 0.0 {
            prop_assert!((depth + parry).abs() < 1e-7, "SAT {} parry {}", depth, -parry);
        }
        for tol in [TOL, BUFFER_TOL] {
            if (depth - tol).abs() > 1e-9 {
                prop_assert_eq!(
                    obstacle_blocks_tunnel(&o, &t, tol),
                    obstacle_blocks_tunnel_parry(&o, &t, tol),
                    "depth {} tol {}", depth, tol
                );
            }
        }
    }

    /// A disc against a box obstacle, and a disc obstacle against a tunnel, near touching.
    #[test]
    fn discs_agree_with_parry(
        t in tunnel_strategy(),
        cx in 2.0..18.0f64,
        cy in 2.0..18.0f64,
        hx in 0.5..2.0f64,
        hy in 0.25..1.0f64,
        angle in 0.0..std::f64::consts::PI,
        dir in 0.0..std::f64::consts::TAU,
        r in 0.5..1.5f64,
        offset in prop_oneof![3 => -1e-3..1e-3f64, 1 => -1.0..1.0f64],
    ) {
        let b = Obstacle::boxed("b", Point::new(cx, cy), [hx, hy], angle);
        let rect = b.rect().expect("a box");
        // March from the centre along `dir` to the box's edge, then `r + offset` beyond.
        let u = Point::new(dir.cos(), dir.sin());
        let mut lo = 0.0;
        let mut hi = hx + hy;
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if rect.distance_to_point(Point::new(cx, cy) + u * mid) > 0.0 { hi = mid } else { lo = mid }
        }
        let q = Point::new(cx, cy) + u * (hi + r + offset);
        let d = rect.distance_to_point(q);
        if (d - (r - TOL)).abs() > 1e-9 {
            prop_assert_eq!(
                obstacle_overlaps_disc(&b, q, r, TOL),
                obstacle_overlaps_disc_parry(&b, q, r, TOL),
                "distance {} radius {}", d, r
            );
        }
        let post = Obstacle::disc("p", q, r);
        let dist = t.distance(q);
        if (dist - (r - TOL)).abs() > 1e-9 {
            prop_assert_eq!(
                obstacle_blocks_tunnel(&post, &t, TOL),
                obstacle_blocks_tunnel_parry(&post, &t, TOL)
            );
        }
        // Overlap is symmetric.
        prop_assert_eq!(obstacles_overlap(&b, &post, TOL), obstacles_overlap(&post, &b, TOL));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(10))]

    /// Every planner on random generated scenes with obstacles: whatever it returns is a plan
    /// the judge accepts (and the paper's planner solves them all within the budget).
    #[test]
    fn every_planner_plans_validly_around_obstacles(
        n in 3usize..=6,
        seed in 0u64..1000,
        index in 0usize..50,
        k in 1usize..=4,
    ) {
        let scene = try_instance_with_obstacles(&SuiteParams::paper(), n, seed, index, k)
            .expect("instance");
        prop_assert!(scene.obstacle_infeasibility().is_none());
        let options = PlanOptions {
            time_limit: Some(Duration::from_secs(20)),
            iterations: Some(40_000),
            anytime: false,
            cancel: None,
        };
        // The baselines with a small budget (a failed PERTS round can add thousands of nodes).
        let baseline_options = PlanOptions { iterations: Some(300), ..options.clone() };
        for name in PLANNER_NAMES {
            let Some(planner) = planner_by_name(name) else { continue };
            let options = if BASELINE_PLANNERS.contains(name) { &baseline_options } else { &options };
            match planner.plan(&scene, options, seed) {
                Ok(planned) => {
                    let verdict = validate(&scene, &planned.actions);
                    prop_assert!(verdict.is_ok(), "{}: {:?}", name, verdict.err());
                    // Buffers (every place that is not the object's goal) keep the planner
                    // margin from the obstacles, for the disc and for its tunnel.
                    for a in &planned.actions {
                        let (k, r) = (a.object, scene.radii[a.object]);
                        if a.to != scene.goals[k] {
                            prop_assert!(scene.disc_clear_of_obstacles(a.to, r, BUFFER_TOL));
                            prop_assert!(
                                scene.tunnel_clear_of_obstacles(&scene.tunnel(a.to, k), BUFFER_TOL)
                            );
                        }
                    }
                }
                Err(PlanFailure::Stuck { .. }) if *name == "ms-mcts-random-permutation" => {}
                Err(PlanFailure::Budget(_)) => {
                    prop_assert!(*name != "ms-mcts" && *name != "ms-mcts-fvs", "{} missed", name);
                }
                Err(e) => prop_assert!(false, "{}: {}", name, e),
            }
        }
    }
}

fn scene_with(objects: &str, obstacles: &str) -> Scene {
    Scene::from_json(&format!(
        r#"{{"workspace": {{"width": 20.0, "depth": 20.0}},
            "robot": {{"home": [10.0, -2.0], "path_width": 4.0}}, "object_radius": 1.0,
            "objects": [{objects}], "obstacles": [{obstacles}]}}"#
    ))
    .expect("scene")
}

const POST: &str = r#"{"id": "post", "shape": "disc", "center": [14.0, 3.0], "radius": 0.5}"#;

#[test]
fn the_unsolvable_rule_follows_a_chain_of_two() {
    // The post stands in the tunnel of c, c (at its goal) in the tunnel of d, d (at its goal)
    // in the placing tunnel of e's goal (10, 18); nothing else is in anyone's way. So c can
    // never move, hence d can never move, hence e can never reach its goal.
    let objects = r#"
        {"id": "c", "start": [13.5, 6.0], "goal": [13.5, 6.0]},
        {"id": "d", "start": [12.5, 12.0], "goal": [12.5, 12.0]},
        {"id": "e", "start": [4.0, 4.0], "goal": [10.0, 18.0]}"#;
    let scene = scene_with(objects, POST);
    let t = |p: Point| Tunnel::new(scene.home, p, 1.0, 4.0);
    assert!(!scene.tunnel_clear_of_obstacles(&t(scene.starts[0]), TOL));
    assert!(scene.tunnel_clear_of_obstacles(&t(scene.starts[1]), TOL));
    assert!(scene.tunnel_clear_of_obstacles(&t(scene.goals[2]), TOL));
    assert!(t(scene.starts[1]).blocked_by(scene.starts[0], 1.0, TOL));
    assert!(!t(scene.goals[2]).blocked_by(scene.starts[0], 1.0, TOL));
    assert!(t(scene.goals[2]).blocked_by(scene.starts[1], 1.0, TOL));
    let stuck = scene.immovable_objects();
    assert_eq!(
        stuck[0],
        Some(Err(StaticBlocker::Obstacle(0))),
        "c: held by the post"
    );
    assert_eq!(stuck[1], Some(Ok(0)), "d: held by c");
    assert_eq!(stuck[2], None);
    let reason = scene.obstacle_infeasibility().expect("unsolvable");
    for needle in ["\"e\"", "\"d\"", "\"c\"", "obstacle \"post\"", "goal"] {
        assert!(reason.contains(needle), "{reason:?} lacks {needle}");
    }
    // Every planner says so at once, whatever the budget.
    for name in PLANNER_NAMES {
        let Some(planner) = planner_by_name(name) else {
            continue;
        };
        let t0 = std::time::Instant::now();
        let r = planner.plan(&scene, &PlanOptions::default(), 0);
        assert!(
            matches!(r, Err(PlanFailure::Unsolvable(_))),
            "{name}: {r:?}"
        );
        assert!(t0.elapsed() < Duration::from_secs(1));
    }
    // Without the post the same objects are solvable by the rule.
    assert!(scene_with(objects, "").obstacle_infeasibility().is_none());
}

#[test]
fn an_object_at_its_goal_behind_an_obstacle_is_not_by_itself_unsolvable() {
    // c can never move, but nobody needs it to.
    let scene = scene_with(
        r#"{"id": "c", "start": [13.5, 6.0], "goal": [13.5, 6.0]},
           {"id": "a", "start": [4.0, 5.0], "goal": [4.0, 15.0]}"#,
        POST,
    );
    assert!(scene.immovable_objects()[0].is_some());
    assert!(scene.obstacle_infeasibility().is_none());
    for name in PLANNER_NAMES {
        let Some(planner) = planner_by_name(name) else {
            continue;
        };
        let options = PlanOptions {
            iterations: Some(20_000),
            ..PlanOptions::default()
        };
        let planned = planner.plan(&scene, &options, 1).expect("a plan");
        validate(&scene, &planned.actions).expect("valid");
    }
}
