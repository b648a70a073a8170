//! The shapes of objects (docs/MODEL.md, *Movable boxes*): every predicate of [`Body`] against
//! parry2d's contact query near the threshold (bodies moved along parry's contact normal until
//! they sit within a few tolerances of it), and the turn of a box carried in the rigid grasp
//! against parry at sampled angles.

use parry2d_f64::query;
use proptest::prelude::*;
use rearrangement::body::{
    Body, bodies_overlap_parry, body_blocks_tunnel_parry, body_overlaps_obstacle_parry,
    box_supports,
};
use rearrangement::execution::{Judge, TurnCase};
use rearrangement::geometry::{Point, TOL, Tunnel};
use rearrangement::obstacles::{Obstacle, Rect};
use rearrangement::scene::Scene;

/// A body's shape apart from its centre: a disc radius, or box half extents and angle.
#[derive(Debug, Clone, Copy)]
enum Kind {
    Disc(f64),
    Box([f64; 2], f64),
}

fn at(k: Kind, c: Point) -> Body {
    match k {
        Kind::Disc(r) => Body::disc(c, r),
        Kind::Box(h, a) => Body::boxed(c, h, a),
    }
}

fn kind() -> impl Strategy<Value = Kind> {
    prop_oneof![
        (0.3..1.5f64).prop_map(Kind::Disc),
        (0.3..2.0f64, 0.2..1.2f64, -4.0..4.0f64).prop_map(|(a, b, t)| Kind::Box([a, b], t)),
    ]
}

/// parry's signed distance and the contact normal (from the first shape to the second).
fn contact(a: &Body, b: &Body) -> Option<(f64, Point)> {
    let (sa, pa) = a.parry();
    let (sb, pb) = b.parry();
    match query::contact(&pa, sa.as_ref(), &pb, sb.as_ref(), 1e9) {
        Ok(Some(c)) => Some((c.dist, c.normal1)),
        _ => None,
    }
}

/// `b` moved along the contact normal so that parry's signed distance to `a` is about
/// `target`.
fn near(a: &Body, kb: Kind, b: Body, target: f64) -> Body {
    match contact(a, &b) {
        Some((d, n)) if n.length() > 0.5 => at(kb, b.center + n * (target - d)),
        _ => b,
    }
}

/// Whether parry's distance `d` is clear of the threshold `-tol` by more than rounding.
fn decided(d: f64) -> bool {
    (d + TOL).abs() > 1e-7
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(600))]

    /// Two bodies (discs and boxes, any mix) overlap by the fast path exactly when parry's
    /// penetration depth exceeds `tol`.
    #[test]
    fn overlaps_agree_with_parry(
        ka in kind(), kb in kind(),
        (x, y) in (-3.0..3.0f64, -3.0..3.0f64),
        target in prop_oneof![3 => -4e-4..2e-4f64, 1 => -1.0..1.0f64],
    ) {
        let a = at(ka, Point::new(0.0, 0.0));
        let b = near(&a, kb, at(kb, Point::new(x, y)), target);
        let (d, _) = contact(&a, &b).unwrap_or((f64::INFINITY, Point::ZERO));
        prop_assume!(decided(d));
        prop_assert_eq!(a.overlaps(&b, TOL), d < -TOL, "d = {}", d);
        prop_assert_eq!(b.overlaps(&a, TOL), d < -TOL, "d = {}", d);
        prop_assert_eq!(bodies_overlap_parry(&a, &b, TOL), d < -TOL);
    }

    /// A body blocks a tunnel by the fast path exactly when parry's penetration depth of the
    /// body and the tunnel's rectangle exceeds `tol`.
    #[test]
    fn tunnels_agree_with_parry(
        kb in kind(),
        (hx, px, py, r, extra) in (5.0..15.0f64, 0.0..20.0f64, 1.0..20.0f64, 0.5..1.5f64, 0.0..2.0f64),
        (x, y) in (0.0..20.0f64, 0.0..20.0f64),
        target in prop_oneof![3 => -4e-4..2e-4f64, 1 => -1.0..1.0f64],
    ) {
        let t = Tunnel::new(Point::new(hx, -2.0), Point::new(px, py), r, 2.0 * r + extra);
        let rect = Rect::of_tunnel(&t);
        let tb = Body::boxed(rect.center, rect.half, rect.axis.y.atan2(rect.axis.x));
        let b = near(&tb, kb, at(kb, Point::new(x, y)), target);
        let (d, _) = contact(&tb, &b).unwrap_or((f64::INFINITY, Point::ZERO));
        prop_assume!(decided(d));
        prop_assert_eq!(b.blocks_tunnel(&t, TOL), d < -TOL, "d = {}", d);
        prop_assert_eq!(body_blocks_tunnel_parry(&b, &t, TOL), d < -TOL);
    }

    /// A body overlaps an obstacle (a disc or a box) by the fast path exactly when parry says
    /// so.
    #[test]
    fn obstacles_agree_with_parry(
        ko in kind(), kb in kind(),
        (x, y) in (-3.0..3.0f64, -3.0..3.0f64),
        target in prop_oneof![3 => -4e-4..2e-4f64, 1 => -1.0..1.0f64],
    ) {
        let ob = at(ko, Point::new(10.0, 10.0));
        let b = near(&ob, kb, at(kb, Point::new(10.0 + x, 10.0 + y)), target);
        let (d, _) = contact(&ob, &b).unwrap_or((f64::INFINITY, Point::ZERO));
        prop_assume!(decided(d));
        let o = match ko {
            Kind::Disc(r) => Obstacle::disc("o", ob.center, r),
            Kind::Box(h, a) => Obstacle::boxed("o", ob.center, h, a),
        };
        prop_assert_eq!(b.overlaps_obstacle(&o, TOL), d < -TOL, "d = {}", d);
        prop_assert_eq!(body_overlaps_obstacle_parry(&b, &o, TOL), d < -TOL);
    }

    /// The tunnel of a box: the supports are the box's extent across and along the direction
    /// (the projections of its corners), and the tunnel holds the box at its target.
    #[test]
    fn box_tunnels_hold_the_box(
        (a, b, phi) in (0.3..2.5f64, 0.2..1.5f64, -4.0..4.0f64),
        (px, py) in (0.0..20.0f64, 0.5..20.0f64),
    ) {
        let s = Scene::from_json(&format!(
            r#"{{"workspace": {{"width": 40.0, "depth": 40.0}},
                "robot": {{"home": [10.0, -2.0], "path_width": 3.0}},
                "object_radius": 1.0,
                "objects": [{{"id": "b", "shape": "box", "half_extents": [{a}, {b}],
                  "start": [20.0, 20.0], "start_angle": {phi}, "goal": [20.0, 20.0],
                  "goal_angle": {phi}}}]}}"#
        )).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let p = Point::new(px, py);
        let t = s.tunnel_at(0, p, phi);
        let theta = t.dir.y.atan2(t.dir.x);
        let (e_perp, e_par) = box_supports([a, b], phi, theta);
        let body = Body::boxed(p, [a, b], phi);
        let corners = body.rect().map(|r| r.corners()).unwrap_or_default();
        let n = Point::new(-t.dir.y, t.dir.x);
        let across = corners.iter().map(|c| (*c - p).dot(n).abs()).fold(0.0, f64::max);
        let along = corners.iter().map(|c| (*c - p).dot(t.dir)).fold(0.0, f64::max);
        prop_assert!((across - e_perp).abs() < 1e-9 && (along - e_par).abs() < 1e-9);
        prop_assert!((t.half_width - e_perp.max(1.5)).abs() < 1e-12);
        // Every corner lies in the tunnel's rectangle (up to rounding).
        for c in corners {
            prop_assert!(t.distance(c) < 1e-9, "{c:?}");
        }
    }

    /// The turn of a box carried in the rigid grasp, with another body beside its path, against
    /// parry at 2,000 sampled angles: what the judge calls free is penetrated at most `2 tol`
    /// (its documented slack on boxes), what the planner calls free at most `tol`, and what the
    /// judge calls blocked is penetrated at least `tol` minus the sampling step's reach.
    #[test]
    fn box_turns_agree_with_parry(
        (a, b, phi) in (0.5..1.5f64, 0.3..0.9f64, 0.0..std::f64::consts::PI),
        (fx, fy, tx, ty) in (2.0..18.0f64, 2.0..18.0f64, 2.0..18.0f64, 2.0..18.0f64),
        ko in kind(),
        (ox, oy) in (1.0..19.0f64, 1.0..19.0f64),
        share in 0.05..1.0f64,
    ) {
        let other = match ko {
            Kind::Disc(r) => format!(r#"{{"id": "o", "start": [{ox}, {oy}], "goal": [{ox}, {oy}], "radius": {}}}"#, r.min(1.0)),
            Kind::Box(h, t) => format!(
                r#"{{"id": "o", "shape": "box", "half_extents": [{}, {}], "start": [{ox}, {oy}],
                    "start_angle": {t}, "goal": [{ox}, {oy}], "goal_angle": {t}}}"#, h[0], h[1]),
        };
        let home = Point::new(10.0, -2.0);
        let th = |q: Point| (q.y - home.y).atan2(q.x - home.x);
        let (from, to) = (Point::new(fx, fy), Point::new(tx, ty));
        let to_angle = phi + th(to) - th(from);
        let s = Scene::from_json(&format!(
            r#"{{"workspace": {{"width": 20.0, "depth": 20.0}},
                "robot": {{"home": [10.0, -2.0], "path_width": 2.0}},
                "object_radius": 1.0,
                "objects": [{{"id": "b", "shape": "box", "half_extents": [{a}, {b}],
                  "start": [{fx}, {fy}], "start_angle": {phi}, "goal": [{tx}, {ty}],
                  "goal_angle": {to_angle}}}, {other}]}}"#
        ));
        prop_assume!(s.is_ok());
        let s = s.map_err(|e| TestCaseError::fail(e.to_string()))?;
        let case = TurnCase {
            scene: &s,
            arrangement: &s.starts,
            angles: &s.start_angles,
            object: 0,
            from,
            from_angle: phi,
            to,
            to_angle,
        };
        prop_assert!(case.grasp_kept());
        let rho = share * case.max_reach();
        let turn = case.turn();
        let length = case.length_at(rho);
        let body = s.body(1, s.starts[1], s.start_angles[1]);
        let samples = 2000;
        let mut depth = f64::NEG_INFINITY;
        for i in 0..=samples {
            let theta = turn.theta_lo + turn.span * i as f64 / samples as f64;
            let r = Rect::of_tunnel(&turn.rectangle(theta, length));
            let rb = Body::boxed(r.center, r.half, r.axis.y.atan2(r.axis.x));
            if let Some((d, _)) = contact(&rb, &body) {
                depth = depth.max(-d);
            }
        }
        let reach = (length * length + turn.half_width * turn.half_width).sqrt();
        let step = reach * turn.span / samples as f64;
        if case.turn_free(rho, Judge::Validator) {
            prop_assert!(depth <= 2.0 * TOL + 1e-9, "judge free, depth {depth}");
        } else {
            prop_assert!(depth >= TOL - step - 1e-9, "judge blocked, depth {depth}");
        }
        if case.turn_free(rho, Judge::Planner) {
            prop_assert!(depth <= TOL + 1e-9, "planner free, depth {depth}");
        }
    }
}

#[test]
fn a_rigid_grasp_is_kept_only_with_the_arm() {
    let s = Scene::from_json(
        r#"{"workspace": {"width": 20.0, "depth": 20.0},
            "robot": {"home": [10.0, -2.0], "path_width": 4.0}, "object_radius": 1.0,
            "objects": [{"id": "b", "shape": "box", "half_extents": [1.0, 0.5],
              "start": [6.0, 10.0], "goal": [14.0, 10.0]}]}"#,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let case = |to_angle: f64| TurnCase {
        scene: &s,
        arrangement: &s.starts,
        angles: &s.start_angles,
        object: 0,
        from: s.starts[0],
        from_angle: 0.0,
        to: s.goals[0],
        to_angle,
    };
    let turned = (12f64).atan2(4.0) - (12f64).atan2(-4.0);
    assert!(case(turned).grasp_kept());
    assert!(case(turned + std::f64::consts::PI).grasp_kept());
    assert!(!case(turned + 1e-3).grasp_kept());
    assert!(!case(0.0).grasp_kept());
    assert!(!case(0.0).turn_free(1.0, Judge::Validator));
    assert!(case(0.0).turn_free(0.0, Judge::Validator));
}

#[test]
fn moved_along_the_normal_the_bodies_sit_at_the_threshold() {
    let kinds = [
        Kind::Disc(1.0),
        Kind::Box([1.5, 0.4], 0.3),
        Kind::Box([0.8, 0.8], 2.0),
    ];
    for ka in kinds {
        for kb in kinds {
            let a = at(ka, Point::new(0.0, 0.0));
            for target in [-TOL - 1e-5, -TOL + 1e-5] {
                let b = near(&a, kb, at(kb, Point::new(1.3, 0.9)), target);
                let (d, _) = contact(&a, &b).unwrap_or((f64::INFINITY, Point::ZERO));
                assert!((d - target).abs() < 1e-9, "{ka:?} {kb:?}: {d} for {target}");
                assert_eq!(a.overlaps(&b, TOL), target < -TOL, "{ka:?} {kb:?} {target}");
            }
        }
    }
}
