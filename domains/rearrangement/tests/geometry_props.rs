//! The tunnel predicates against brute force and against parry.

use proptest::prelude::*;
use rearrangement::geometry::{BUFFER_TOL, Point, TOL, Tunnel, TunnelProbe};

/// Whether `p` lies strictly inside the convex quadrilateral `c` (counter-clockwise).
fn inside_quad(c: &[Point; 4], p: Point) -> bool {
    (0..4).all(|k| {
        let a = c[k];
        let b = c[(k + 1) % 4];
        (b - a).perp_dot(p - a) > 0.0
    })
}

/// Dense polar sampling of the disc: does any sample point fall inside the rectangle?
fn brute_force_blocked(t: &Tunnel, q: Point, r: f64) -> bool {
    let corners = t.corners();
    const ANGLES: usize = 2048;
    let mut radii: Vec<f64> = (0..=32).map(|k| r * k as f64 / 32.0).collect();
    // Fine rings near the rim, where a rectangle corner first enters the disc.
    radii.extend((1..=12).map(|j| r - 0.002 * j as f64));
    radii.iter().any(|&rho| {
        (0..ANGLES).any(|m| {
            let a = std::f64::consts::TAU * m as f64 / ANGLES as f64;
            inside_quad(&corners, q + Point::new(a.cos(), a.sin()) * rho)
        })
    })
}

fn tunnel_strategy() -> impl Strategy<Value = Tunnel> {
    (
        -5.0..25.0f64,
        -6.0..-0.1f64,
        0.0..20.0f64,
        0.0..20.0f64,
        0.3..2.0f64,
        0.0..3.0f64,
    )
        .prop_map(|(hx, hy, px, py, r, extra)| {
            Tunnel::new(Point::new(hx, hy), Point::new(px, py), r, 2.0 * r + extra)
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(160))]

    #[test]
    fn tunnel_test_agrees_with_brute_force(
        t in tunnel_strategy(),
        qx in -6.0..26.0f64,
        qy in -8.0..24.0f64,
        r in 0.3..1.5f64,
    ) {
        let q = Point::new(qx, qy);
        let d = t.distance(q);
        prop_assume!((d - r).abs() >= 1e-2);
        let brute = brute_force_blocked(&t, q, r);
        prop_assert_eq!(d < r, brute, "distance {} radius {}", d, r);
        prop_assert_eq!(t.blocked_by(q, r, TOL), brute);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn fast_distance_agrees_with_parry(
        t in tunnel_strategy(),
        qx in -30.0..50.0f64,
        qy in -30.0..50.0f64,
    ) {
        let q = Point::new(qx, qy);
        let fast = t.distance(q);
        let parry = t.distance_parry(q);
        prop_assert!((fast - parry).abs() < 1e-9, "fast {} parry {}", fast, parry);
    }

    /// The predicate's early rejections (far to the side, before the start, beyond the end)
    /// never change its answer: it agrees with parry's distance wherever that distance is not
    /// within 1e-9 of the threshold. Three cases of four put the disc within 1e-3 of the
    /// threshold beside a long side, beyond the far end or before the start.
    #[test]
    fn blocked_by_agrees_with_parry(
        t in tunnel_strategy(),
        mode in 0..4u8,
        a in 0.0..1.0f64,
        b in -1.0..1.0f64,
        eps in -1e-3..1e-3f64,
        r in 0.3..1.5f64,
        buffer in proptest::bool::ANY,
    ) {
        let tol = if buffer { BUFFER_TOL } else { TOL };
        let s = r - tol;
        let (hw, len) = (t.half_width, t.length);
        // Coordinates along the tunnel and across it.
        let (along, across) = match mode {
            0 => (-4.0 + a * (len + 8.0), b * (hw + 4.0)),
            1 => (a * len, b.signum() * (hw + s + eps)),
            2 => (len + s + eps, b * hw),
            _ => (-(s + eps), b * hw),
        };
        let n = Point::new(-t.dir.y, t.dir.x);
        let q = t.origin + t.dir * along + n * across;
        let parry = t.distance_parry(q);
        prop_assume!((parry - s).abs() >= 1e-9);
        prop_assert_eq!(t.blocked_by(q, r, tol), parry < s, "distance {} threshold {}", parry, s);
    }

    /// The probe (the predicate with the disc radius applied once) gives exactly the answer
    /// of the predicate: anywhere near the tunnel, within 1e-12 of the threshold beside a long
    /// side, beyond the far end or before the start, and for radii at or below the tolerance.
    #[test]
    fn probe_agrees_with_blocked_by(
        t in tunnel_strategy(),
        mode in 0..4u8,
        a in 0.0..1.0f64,
        b in -1.0..1.0f64,
        eps in prop_oneof![Just(0.0), -1e-12..1e-12f64, -1e-3..1e-3f64],
        r in prop_oneof![0.3..1.5f64, 0.0..2e-3f64],
        buffer in proptest::bool::ANY,
    ) {
        let tol = if buffer { BUFFER_TOL } else { TOL };
        let s = r - tol;
        let (hw, len) = (t.half_width, t.length);
        let (along, across) = match mode {
            0 => (-4.0 + a * (len + 8.0), b * (hw + 4.0)),
            1 => (a * len, b.signum() * (hw + s + eps)),
            2 => (len + s + eps, b * hw),
            _ => (-(s + eps), b * hw),
        };
        let n = Point::new(-t.dir.y, t.dir.x);
        let q = t.origin + t.dir * along + n * across;
        let probe = TunnelProbe::new(&t, r, tol);
        prop_assert_eq!(probe.blocks(q), t.blocked_by(q, r, tol));
        // Beside a corner, where both the along and the across distances count.
        let corner = t.origin + t.dir * (len + a * s) + n * (hw + b.abs() * s + eps);
        prop_assert_eq!(probe.blocks(corner), t.blocked_by(corner, r, tol));
    }

    #[test]
    fn corners_span_the_tunnel(t in tunnel_strategy()) {
        let c = t.corners();
        for p in c {
            prop_assert!(t.distance(p) < 1e-9);
        }
        prop_assert!(((c[1] - c[0]).length() - t.length).abs() < 1e-9);
        prop_assert!(((c[3] - c[0]).length() - 2.0 * t.half_width).abs() < 1e-9);
        // Counter-clockwise.
        prop_assert!((c[1] - c[0]).perp_dot(c[2] - c[1]) > 0.0);
    }
}
