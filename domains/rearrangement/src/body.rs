//! Object shapes (docs/MODEL.md, *Movable boxes*): an object is a disc or an oriented rectangle
//! (a box standing on the floor), and [`Body`] is one object's shape at a pose (centre and
//! angle), with the predicates every part of the crate judges objects by.
//!
//! A disc's predicates are the hand-written fast paths of [`crate::geometry`] (the same calls
//! with the same floats as before boxes existed, so disc scenes keep their numbers bit for bit);
//! a box's reuse the separating-axis test of [`crate::obstacles::Rect`], whose smallest overlap
//! over the four edge normals of two rectangles is their penetration depth. Every predicate is
//! "penetration deeper than `tol`" (touching is allowed); [`Body::parry`] gives the same shapes to
//! parry2d, whose `contact` query is the reference the property tests hold the fast paths to.

use parry2d_f64::math::Pose;
use parry2d_f64::shape::{Ball, SharedShape};

use crate::geometry::{Point, TOL, Tunnel, discs_overlap, inside_floor};
use crate::obstacles::{Obstacle, ObstacleShape, Rect, obstacle_overlaps_disc};

/// The tolerance on angles (radians): two poses of a box have the same angle when their angles
/// differ by a multiple of its symmetry period up to this much.
pub const ANGLE_TOL: f64 = 1e-4;

/// The shape of an object. A disc's radius stays in [`crate::scene::Scene::radii`]; a box's
/// entry there is its circumradius `hypot(a, b)`, a bound only.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ObjectShape {
    /// A disc (of the scene's radius for the object).
    #[default]
    Disc,
    /// An oriented rectangle.
    Box {
        /// Half of its extent along its own X and Y axes, `(a, b)`.
        half_extents: [f64; 2],
    },
}

impl ObjectShape {
    /// `"disc"` or `"box"`.
    pub fn name(&self) -> &'static str {
        match self {
            ObjectShape::Disc => "disc",
            ObjectShape::Box { .. } => "box",
        }
    }

    /// The half extents of a box (`None` for a disc).
    pub fn half_extents(&self) -> Option<[f64; 2]> {
        match *self {
            ObjectShape::Disc => None,
            ObjectShape::Box { half_extents } => Some(half_extents),
        }
    }
}

/// The supports `(e_perp, e_par)` of a box of half extents `half = (a, b)` at angle `phi`,
/// reached along the direction angle `theta`: across the arm `e_perp = |a sin(phi - theta)| +
/// |b cos(phi - theta)|`, along it `e_par = |a cos(phi - theta)| + |b sin(phi - theta)|`.
#[inline]
pub fn box_supports(half: [f64; 2], phi: f64, theta: f64) -> (f64, f64) {
    let (s, c) = (phi - theta).sin_cos();
    let (a, b) = (half[0], half[1]);
    ((a * s).abs() + (b * c).abs(), (a * c).abs() + (b * s).abs())
}

/// The symmetry period of a box's angle: `pi/2` for a square (`|a - b| <= TOL`), else `pi`.
#[inline]
pub fn angle_period(half: [f64; 2]) -> f64 {
    if (half[0] - half[1]).abs() <= TOL {
        std::f64::consts::FRAC_PI_2
    } else {
        std::f64::consts::PI
    }
}

/// Whether the angles `a` and `b` of a box of half extents `half` are the same pose: they differ
/// by a multiple of `pi` (of `pi/2` for a square) up to `tol`. Not-finite angles are never the
/// same.
#[inline]
pub fn same_angle(a: f64, b: f64, half: [f64; 2], tol: f64) -> bool {
    let period = angle_period(half);
    let d = (a - b).rem_euclid(period);
    d.min(period - d) <= tol
}

/// `a` reduced to `[0, pi)` (to `[0, pi/2)` for a square box).
#[inline]
pub fn normalize_angle(a: f64, half: [f64; 2]) -> f64 {
    let period = angle_period(half);
    let r = a.rem_euclid(period);
    if r >= period { 0.0 } else { r }
}

/// One object's shape at a pose: a disc (centre, radius) or a box (a [`Rect`]). Built by
/// [`crate::scene::Scene::body`], [`Body::disc`] or [`Body::boxed`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// The centre.
    pub center: Point,
    /// A disc's radius; a box's circumradius (the radius of its bounding circle).
    pub radius: f64,
    /// The box as a rectangle (`None` for a disc).
    rect: Option<Rect>,
}

impl Body {
    /// A disc of radius `r` at `center`.
    #[inline]
    pub fn disc(center: Point, r: f64) -> Body {
        Body {
            center,
            radius: r,
            rect: None,
        }
    }

    /// A box of half extents `half` at `center`, rotated by `angle` (radians, counter-clockwise).
    #[inline]
    pub fn boxed(center: Point, half: [f64; 2], angle: f64) -> Body {
        Body {
            center,
            radius: half[0].hypot(half[1]),
            rect: Some(Rect::new(center, half, angle)),
        }
    }

    /// Whether it is a box.
    #[inline]
    pub fn is_box(&self) -> bool {
        self.rect.is_some()
    }

    /// The box as a rectangle (`None` for a disc).
    #[inline]
    pub fn rect(&self) -> Option<Rect> {
        self.rect
    }

    /// Whether the body penetrates the tunnel deeper than `tol` (a disc: its centre is closer
    /// than `r - tol` to the rectangle, [`Tunnel::blocked_by`]; a box: the rectangles'
    /// penetration depth exceeds `tol`).
    #[inline]
    pub fn blocks_tunnel(&self, t: &Tunnel, tol: f64) -> bool {
        match self.rect {
            None => t.blocked_by(self.center, self.radius, tol),
            // The bounding circle first: a box penetrates no deeper than it does.
            Some(r) => {
                t.blocked_by(self.center, self.radius, tol)
                    && r.penetration(&Rect::of_tunnel(t)) > tol
            }
        }
    }

    /// Whether the two bodies penetrate each other deeper than `tol` (touching is allowed).
    #[inline]
    pub fn overlaps(&self, other: &Body, tol: f64) -> bool {
        match (self.rect, other.rect) {
            (None, None) => {
                discs_overlap(self.center, self.radius, other.center, other.radius, tol)
            }
            (Some(r), None) => rect_overlaps_disc(&r, self.radius, other.center, other.radius, tol),
            (None, Some(r)) => rect_overlaps_disc(&r, other.radius, self.center, self.radius, tol),
            (Some(a), Some(b)) => {
                discs_overlap(self.center, self.radius, other.center, other.radius, tol)
                    && a.penetration(&b) > tol
            }
        }
    }

    /// Whether the body overlaps the obstacle deeper than `tol`.
    #[inline]
    pub fn overlaps_obstacle(&self, o: &Obstacle, tol: f64) -> bool {
        match self.rect {
            None => obstacle_overlaps_disc(o, self.center, self.radius, tol),
            Some(r) => match o.shape() {
                ObstacleShape::Disc { radius } => {
                    rect_overlaps_disc(&r, self.radius, o.center, radius, tol)
                }
                ObstacleShape::Box { .. } => {
                    discs_overlap(self.center, self.radius, o.center, o.bounding_radius(), tol)
                        && o.rect().is_some_and(|b| r.penetration(&b) > tol)
                }
            },
        }
    }

    /// Whether the body lies inside the floor `[0, w] x [0, d]` within `tol` (a disc as
    /// [`inside_floor`] says; a box when its four corners do).
    #[inline]
    pub fn inside_floor(&self, w: f64, d: f64, tol: f64) -> bool {
        match self.rect {
            None => inside_floor(self.center, self.radius, w, d, tol),
            Some(r) => r
                .corners()
                .into_iter()
                .all(|p| -tol <= p.x && p.x <= w + tol && -tol <= p.y && p.y <= d + tol),
        }
    }

    /// The shape for parry2d (a `Ball` or a `Cuboid`) and its pose: the reference of the tests.
    pub fn parry(&self) -> (SharedShape, Pose) {
        match self.rect {
            None => (
                SharedShape::new(Ball::new(self.radius)),
                Pose::translation(self.center.x, self.center.y),
            ),
            Some(r) => {
                let (c, pose) = r.parry();
                (SharedShape::new(c), pose)
            }
        }
    }

    /// The body as a (nameless) obstacle: what the turn checks of [`crate::execution`] take.
    pub fn as_obstacle(&self) -> Obstacle {
        match self.rect {
            None => Obstacle::disc(String::new(), self.center, self.radius),
            Some(r) => {
                Obstacle::boxed(String::new(), self.center, r.half, r.axis.y.atan2(r.axis.x))
            }
        }
    }
}

/// Whether the rectangle `r` (bounding radius `bound` about its centre) and the disc of radius
/// `rd` at `c` penetrate deeper than `tol`: the disc's centre is closer than `rd - tol` to the
/// solid rectangle.
#[inline]
fn rect_overlaps_disc(r: &Rect, bound: f64, c: Point, rd: f64, tol: f64) -> bool {
    rd - tol > 0.0
        && discs_overlap(c, rd, r.center, bound, tol)
        && r.distance_to_point(c) < rd - tol
}

/// Whether the body penetrates the tunnel deeper than `tol`, by parry's contact query.
pub fn body_blocks_tunnel_parry(b: &Body, t: &Tunnel, tol: f64) -> bool {
    let (shape, pose) = b.parry();
    let (cuboid, tpose) = Rect::of_tunnel(t).parry();
    crate::obstacles::parry_signed_distance(&pose, &shape, &tpose, &SharedShape::new(cuboid)) < -tol
}

/// Whether the two bodies penetrate deeper than `tol`, by parry's contact query.
pub fn bodies_overlap_parry(a: &Body, b: &Body, tol: f64) -> bool {
    let (sa, pa) = a.parry();
    let (sb, pb) = b.parry();
    crate::obstacles::parry_signed_distance(&pa, &sa, &pb, &sb) < -tol
}

/// Whether the body and the obstacle penetrate deeper than `tol`, by parry's contact query.
pub fn body_overlaps_obstacle_parry(b: &Body, o: &Obstacle, tol: f64) -> bool {
    let (sa, pa) = b.parry();
    let (sb, pb) = o.parry();
    crate::obstacles::parry_signed_distance(&pa, &sa, &pb, &sb) < -tol
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    #[test]
    fn supports_by_hand() {
        // a = 2, b = 1. Along the box's own axis: across b, along a.
        let (p, q) = box_supports([2.0, 1.0], 0.0, 0.0);
        assert!((p - 1.0).abs() < 1e-12 && (q - 2.0).abs() < 1e-12);
        // Reached across: across a, along b.
        let (p, q) = box_supports([2.0, 1.0], FRAC_PI_2, 0.0);
        assert!(
            (p - 2.0).abs() < 1e-12 && (q - 1.0).abs() < 1e-12,
            "{p} {q}"
        );
        // At 45 degrees both are (a + b) / sqrt(2).
        let (p, q) = box_supports([2.0, 1.0], FRAC_PI_4 + 1.0, 1.0);
        let s = 3.0 / 2f64.sqrt();
        assert!((p - s).abs() < 1e-12 && (q - s).abs() < 1e-12);
        // Symmetric by pi.
        let (p1, q1) = box_supports([1.3, 0.4], 0.3, 1.1);
        let (p2, q2) = box_supports([1.3, 0.4], 0.3 + PI, 1.1);
        assert!((p1 - p2).abs() < 1e-12 && (q1 - q2).abs() < 1e-12);
    }

    #[test]
    fn angles_modulo_the_symmetry() {
        let h = [2.0, 1.0];
        assert!(same_angle(0.1, 0.1 + PI, h, ANGLE_TOL));
        assert!(same_angle(
            0.1,
            0.1 - 3.0 * PI + 0.5 * ANGLE_TOL,
            h,
            ANGLE_TOL
        ));
        assert!(!same_angle(0.1, 0.1 + FRAC_PI_2, h, ANGLE_TOL));
        assert!(!same_angle(0.1, 0.1 + 2.0 * ANGLE_TOL, h, ANGLE_TOL));
        assert!(same_angle(-0.5 * ANGLE_TOL, PI, h, ANGLE_TOL));
        let square = [1.0, 1.0];
        assert!(same_angle(0.1, 0.1 + FRAC_PI_2, square, ANGLE_TOL));
        assert!(!same_angle(0.1, 0.1 + FRAC_PI_4, square, ANGLE_TOL));
        assert!(!same_angle(f64::NAN, 0.0, h, ANGLE_TOL));
        assert!((normalize_angle(-0.25, h) - (PI - 0.25)).abs() < 1e-12);
        assert!((normalize_angle(3.0 * PI + 0.25, h) - 0.25).abs() < 1e-9);
        assert!((normalize_angle(FRAC_PI_2 + 0.25, square) - 0.25).abs() < 1e-12);
        assert_eq!(normalize_angle(-1e-18, h), 0.0);
    }

    #[test]
    fn a_box_fits_a_tunnel_only_when_turned() {
        // Tunnel x in [8, 12] (w = 4). A 2 x 1 box at x = 13.5: lying along X it reaches 12.5.
        let t = Tunnel::new(Point::new(10.0, -2.0), Point::new(10.0, 8.0), 1.0, 4.0);
        let lying = Body::boxed(Point::new(13.5, 5.0), [2.0, 1.0], 0.0);
        assert!(lying.blocks_tunnel(&t, TOL));
        let upright = Body::boxed(Point::new(13.5, 5.0), [2.0, 1.0], FRAC_PI_2);
        assert!(!upright.blocks_tunnel(&t, TOL));
        for b in [lying, upright] {
            assert_eq!(
                b.blocks_tunnel(&t, TOL),
                body_blocks_tunnel_parry(&b, &t, TOL)
            );
        }
        // A disc body is the disc fast path.
        let d = Body::disc(Point::new(13.0 - 2.0 * TOL, 5.0), 1.0);
        assert!(d.blocks_tunnel(&t, TOL));
        assert!(!Body::disc(Point::new(13.0, 5.0), 1.0).blocks_tunnel(&t, TOL));
    }

    #[test]
    fn overlaps_and_floor_by_hand() {
        let a = Body::boxed(Point::new(5.0, 5.0), [2.0, 1.0], 0.0);
        let touching = Body::boxed(Point::new(9.0, 5.0), [2.0, 1.0], 0.0);
        assert!(!a.overlaps(&touching, TOL));
        let deeper = Body::boxed(Point::new(8.99, 5.0), [2.0, 1.0], 0.0);
        assert!(a.overlaps(&deeper, TOL) && deeper.overlaps(&a, TOL));
        let disc = Body::disc(Point::new(8.0, 5.0), 1.0);
        assert!(!a.overlaps(&disc, TOL) && !disc.overlaps(&a, TOL));
        let disc_in = Body::disc(Point::new(7.9, 5.0), 1.0);
        assert!(a.overlaps(&disc_in, TOL) && disc_in.overlaps(&a, TOL));
        for (x, y) in [(a, touching), (a, deeper), (a, disc), (disc_in, a)] {
            assert_eq!(x.overlaps(&y, TOL), bodies_overlap_parry(&x, &y, TOL));
        }
        assert!(a.inside_floor(20.0, 20.0, TOL));
        let edge = Body::boxed(Point::new(1.5, 10.0), [2.0, 0.5], 0.0);
        assert!(!edge.inside_floor(20.0, 20.0, TOL));
        let turned = Body::boxed(Point::new(1.5, 10.0), [2.0, 0.5], FRAC_PI_2);
        assert!(turned.inside_floor(20.0, 20.0, TOL));
        let post = Obstacle::disc("p", Point::new(7.5, 5.0), 1.0);
        assert!(a.overlaps_obstacle(&post, TOL));
        let crate_ = Obstacle::boxed("c", Point::new(9.0, 5.0), [2.0, 1.0], 0.0);
        assert!(!a.overlaps_obstacle(&crate_, TOL));
        assert!(deeper.overlaps_obstacle(&Obstacle::boxed("c", a.center, [2.0, 1.0], 0.0), TOL));
        assert_eq!(
            a.overlaps_obstacle(&post, TOL),
            body_overlaps_obstacle_parry(&a, &post, TOL)
        );
    }
}
