//! Bodies indexed by their direction from the robot home, so that a planner asking "does any of
//! these bodies overlap a candidate, or block the candidate's tunnel?" for many candidates checks
//! only the few bodies that can.
//!
//! Every tunnel starts at the home, so a body far from the home can only be in the way of
//! candidates seen from the home in nearly its own direction. Exactly: let a body `q` stand at
//! distance `rho` from the home, at direction angle `phi`, with bounding radius `r_q`; let the
//! candidate stand at direction `theta` with bounding radius `r_b`, its tunnel of half width at
//! most `hw`; let `s = r_q - tol`. If the angle `delta` between the two directions is 90 degrees
//! or more, every point of the tunnel and of the candidate is at least as far from `q` as the
//! home is, less `hw` (resp. exactly as far or farther), so `q` can only block or overlap when
//! `rho < max(2 s + hw, r_b + r_q - tol)`. Below 90 degrees, `q`'s distance from the tunnel's
//! centre line is `rho sin(delta)`, and `q` blocks the tunnel only if that is below `hw + s`, and
//! overlaps the candidate only if it is below `r_b + r_q - tol` (the distance between the centres
//! is at least the distance to the line). So a body with `rho` above the first threshold can
//! only be in the way when `sin(delta) < a / rho`, `a = max(hw + s, r_b + r_q - tol)`: an
//! interval of directions around `phi`. A body nearer the home is checked for every candidate.
//!
//! The intervals are widened by a relative and an absolute margin and by one bin, so that no
//! floating-point rounding of the directions can drop a body that the exact predicates
//! ([`Body::blocks_tunnel`], [`Body::overlaps`]) would find in the way: skipping the other
//! bodies changes no answer of an `any` over them (tested against the plain loop).

use crate::body::Body;
use crate::geometry::Point;

/// Direction bins over a full turn.
const BINS: usize = 256;

/// The bodies of one arrangement, by direction from the home (see the module). Ask it with
/// the bins [`DirectionIndex::bin`] gives for the same home.
#[derive(Debug, Clone)]
pub(crate) struct DirectionIndex {
    /// Bodies that may be in the way of a candidate in any direction.
    always: Vec<u32>,
    /// Per bin of direction, the other bodies that may be in the way of a candidate there.
    bins: Vec<Vec<u32>>,
}

impl DirectionIndex {
    /// The index of `bodies` for candidates of bounding radius at most `r_b` whose tunnels have
    /// half width at most `hw`, judged with tolerance `tol`.
    pub(crate) fn new(home: Point, bodies: &[Body], r_b: f64, hw: f64, tol: f64) -> Self {
        let mut index = DirectionIndex {
            always: Vec::new(),
            bins: vec![Vec::new(); BINS],
        };
        let width = std::f64::consts::TAU / BINS as f64;
        for (k, q) in bodies.iter().enumerate() {
            let k = k as u32;
            let d = q.center - home;
            let rho = d.length();
            let s = q.radius - tol;
            let reach = (r_b + q.radius - tol).max(0.0);
            let near = (2.0 * s + hw).max(reach);
            let a = (hw + s).max(reach);
            let margin = |x: f64| x * (1.0 + 1e-9) + 1e-9;
            if !(rho.is_finite() && a.is_finite()) || rho <= margin(near) || margin(a) >= rho {
                index.always.push(k);
                continue;
            }
            let phi = d.y.atan2(d.x);
            let alpha = (margin(a) / rho).asin() + 1e-9 + width;
            let lo = ((phi - alpha + std::f64::consts::PI) / width).floor() as i64;
            let hi = ((phi + alpha + std::f64::consts::PI) / width).floor() as i64;
            if hi - lo + 1 >= BINS as i64 {
                index.always.push(k);
                continue;
            }
            for b in lo..=hi {
                index.bins[b.rem_euclid(BINS as i64) as usize].push(k);
            }
        }
        index
    }

    /// The direction bin of a candidate at `p` seen from `home`; `None` when `p` is (nearly)
    /// the home itself, where every body must be checked.
    pub(crate) fn bin(home: Point, p: Point) -> Option<usize> {
        let d = p - home;
        let l = d.length_squared();
        if l.is_nan() || l <= 1e-18 {
            return None;
        }
        let width = std::f64::consts::TAU / BINS as f64;
        // Bodies are registered one bin wider than their interval, so a direction off by less
        // than a bin still finds them.
        let theta = approx_atan2(d.y, d.x);
        let b = ((theta + std::f64::consts::PI) / width).floor() as i64;
        Some(b.rem_euclid(BINS as i64) as usize)
    }

    /// The indices (into the indexed bodies) of the bodies that may overlap a candidate in
    /// direction bin `bin` ([`DirectionIndex::bin`]) or block its tunnel: two lists whose
    /// union holds them all.
    pub(crate) fn near_bin(&self, bin: usize) -> (&[u32], &[u32]) {
        (&self.always, &self.bins[bin % BINS])
    }

    /// [`DirectionIndex::near_bin`] for a candidate at `p` (the index built with this
    /// `home`); `None` when `p` is (nearly) the home itself.
    #[cfg(test)]
    pub(crate) fn near(&self, home: Point, p: Point) -> Option<(&[u32], &[u32])> {
        DirectionIndex::bin(home, p).map(|b| self.near_bin(b))
    }
}

/// `atan2(y, x)` within [`APPROX_ATAN2_ERROR`] radians (a degree-9 odd polynomial of the
/// octant ratio), several times cheaper than the library's; its error is far below the width
/// of a bin (0.0245 rad), which is all [`DirectionIndex::bin`] needs.
#[inline]
fn approx_atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ax < ay { (ax, ay) } else { (ay, ax) };
    if hi.is_nan() || hi <= 0.0 {
        return 0.0;
    }
    let t = lo / hi;
    let t2 = t * t;
    // Minimax fit of atan on [0, 1].
    let mut a = t
        * (0.999_866
            + t2 * (-0.330_299_5 + t2 * (0.180_141 + t2 * (-0.085_133 + t2 * 0.020_835_1))));
    if ay > ax {
        a = FRAC_PI_2 - a;
    }
    if x < 0.0 {
        a = PI - a;
    }
    if y < 0.0 { -a } else { a }
}

/// The largest error of [`approx_atan2`] (radians; measured with margin in the tests).
#[cfg(test)]
const APPROX_ATAN2_ERROR: f64 = 1e-4;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{BUFFER_TOL, TOL, Tunnel};
    use proptest::prelude::*;

    fn body(x: f64, y: f64, r: f64, boxed: Option<(f64, f64)>) -> Body {
        match boxed {
            Some((a, angle)) => Body::boxed(Point::new(x, y), [r, a * r], angle),
            None => Body::disc(Point::new(x, y), r),
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

        /// The bodies the index names for a candidate are all that matter: whether any body
        /// overlaps the candidate or blocks its tunnel is the same over them as over all
        /// bodies, for discs and boxes, candidates anywhere (also behind or beside the home),
        /// with either tolerance.
        #[test]
        fn the_named_bodies_decide_like_all_bodies(
            home in (-5.0f64..25.0, -6.0f64..2.0),
            bodies in proptest::collection::vec(
                (0.0f64..20.0, 0.0f64..20.0, 0.2f64..2.0,
                 proptest::option::of((0.3f64..1.0, -3.2f64..3.2))), 0..40),
            cands in proptest::collection::vec(
                (-2.0f64..22.0, -8.0f64..22.0, 0.2f64..2.0,
                 proptest::option::of((0.3f64..1.0, -3.2f64..3.2))), 1..30),
            width in 0.5f64..4.0,
            buffer_tol in proptest::bool::ANY,
        ) {
            let tol = if buffer_tol { BUFFER_TOL } else { TOL };
            let home = Point::new(home.0, home.1);
            let bodies: Vec<Body> = bodies.iter().map(|&(x, y, r, b)| body(x, y, r, b)).collect();
            let r_max = cands.iter().map(|c| body(c.0, c.1, c.2, c.3).radius).fold(0.0, f64::max);
            let hw = (0.5 * width).max(r_max);
            let index = DirectionIndex::new(home, &bodies, r_max, hw, tol);
            for &(x, y, r, b) in &cands {
                let cand = body(x, y, r, b);
                let p = cand.center;
                let t = match b {
                    Some((a, _)) => Tunnel::posed(home, p, a * r, r, width),
                    None => Tunnel::new(home, p, r, width),
                };
                let in_way = |q: &Body| q.blocks_tunnel(&t, tol) || cand.overlaps(q, tol);
                let all = bodies.iter().any(in_way);
                let named = match index.near(home, p) {
                    Some((a, k)) => a.iter().chain(k).any(|&j| in_way(&bodies[j as usize])),
                    None => all,
                };
                prop_assert_eq!(named, all, "candidate {:?} r {} home {:?}", p, r, home);
            }
        }
    }

    /// The fast direction is within its error bound of the library's everywhere (also on the
    /// axes and diagonals), and that bound is far below a bin's width.
    #[test]
    fn the_fast_direction_is_close_to_atan2() {
        let width = std::f64::consts::TAU / BINS as f64;
        assert!(APPROX_ATAN2_ERROR < 0.01 * width);
        let mut worst = 0.0f64;
        for k in 0..200_000 {
            let a = k as f64 * std::f64::consts::TAU / 200_000.0 - std::f64::consts::PI;
            for r in [1e-6, 0.5, 3.0, 1e4] {
                let (y, x) = (r * a.sin(), r * a.cos());
                let d = (approx_atan2(y, x) - y.atan2(x)).abs();
                // The same direction when one says -pi and the other pi.
                worst = worst.max(d.min(std::f64::consts::TAU - d));
            }
        }
        for (y, x) in [
            (0.0, 1.0),
            (1.0, 0.0),
            (0.0, -1.0),
            (-1.0, 0.0),
            (1.0, 1.0),
            (-1.0, -1.0),
        ] {
            let d: f64 = approx_atan2(y, x) - f64::atan2(y, x);
            worst = worst.max(d.abs().min(std::f64::consts::TAU - d.abs()));
        }
        assert!(worst < APPROX_ATAN2_ERROR, "worst error {worst}");
    }

    /// Far bodies in other directions are not named; a body at the home's side is always named.
    #[test]
    fn far_bodies_elsewhere_are_skipped() {
        let home = Point::new(10.0, -1.0);
        let bodies = [
            Body::disc(Point::new(1.0, 18.0), 1.0),
            Body::disc(Point::new(19.0, 18.0), 1.0),
            Body::disc(Point::new(10.0, 0.5), 1.0),
        ];
        let index = DirectionIndex::new(home, &bodies, 1.0, 1.0, BUFFER_TOL);
        let (always, bin) = index.near(home, Point::new(18.0, 16.0)).unwrap();
        let named: Vec<u32> = always.iter().chain(bin).copied().collect();
        assert!(named.contains(&1) && named.contains(&2), "{named:?}");
        assert!(!named.contains(&0), "{named:?}");
    }
}
