//! Static obstacles (docs/MODEL.md, *Static obstacles*): fixed discs and oriented boxes that no
//! object may overlap and no tunnel may cross, and the one place every part of the crate asks
//! about them.
//!
//! Every predicate takes the tolerance it is judged with, as those of [`crate::geometry`] do:
//! an overlap or a block is a penetration deeper than `tol`, touching is allowed. The tests are
//! hand-written fast paths (a point projected into a box frame; the separating-axis theorem for
//! two rectangles, whose smallest overlap over the four edge normals is their penetration
//! depth); [`Obstacle::parry`] gives the same shapes to parry2d, whose `contact` query is the
//! reference the property tests hold the fast paths to.

use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::{Ball, Cuboid, SharedShape};

use crate::geometry::{Point, Tunnel, discs_overlap};

/// The shape of an obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObstacleShape {
    /// A disc of this radius.
    Disc {
        /// Radius.
        radius: f64,
    },
    /// An oriented rectangle.
    Box {
        /// Half of its extent along its own X and Y axes.
        half_extents: [f64; 2],
        /// Rotation in radians, counter-clockwise from the floor's X axis.
        angle: f64,
    },
}

/// A fixed obstacle of a scene, made by [`Obstacle::disc`], [`Obstacle::boxed`] or
/// [`Obstacle::new`] (which cache the box's axis and the radius of its bounding circle for the
/// predicates).
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Unique label (unique among objects too).
    pub id: String,
    /// Centre of the disc or of the box.
    pub center: Point,
    /// Its shape.
    shape: ObstacleShape,
    /// `(cos angle, sin angle)` of a box.
    axis: Point,
    /// Radius of the smallest circle about the centre that holds the shape.
    bound: f64,
}

/// An oriented rectangle: centre, unit axes and half extents along them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Centre.
    pub center: Point,
    /// Unit vector of the rectangle's first axis (the second is its left normal).
    pub axis: Point,
    /// Half extents along the first and the second axis.
    pub half: [f64; 2],
}

impl Rect {
    /// The rectangle of centre `center`, half extents `half`, rotated by `angle`.
    pub fn new(center: Point, half: [f64; 2], angle: f64) -> Rect {
        Rect {
            center,
            axis: Point::new(angle.cos(), angle.sin()),
            half,
        }
    }

    /// The swept rectangle of a tunnel.
    pub fn of_tunnel(t: &Tunnel) -> Rect {
        Rect {
            center: t.origin + t.dir * (0.5 * t.length),
            axis: t.dir,
            half: [0.5 * t.length, t.half_width],
        }
    }

    fn normal(&self) -> Point {
        Point::new(-self.axis.y, self.axis.x)
    }

    /// The four corners, counter-clockwise.
    pub fn corners(&self) -> [Point; 4] {
        let a = self.axis * self.half[0];
        let b = self.normal() * self.half[1];
        [
            self.center - a - b,
            self.center + a - b,
            self.center + a + b,
            self.center - a + b,
        ]
    }

    /// Distance from `q` to the solid rectangle (0 inside).
    #[inline]
    pub fn distance_to_point(&self, q: Point) -> f64 {
        let v = q - self.center;
        let dx = (v.dot(self.axis).abs() - self.half[0]).max(0.0);
        let dy = (v.dot(self.normal()).abs() - self.half[1]).max(0.0);
        (dx * dx + dy * dy).sqrt()
    }

    /// Half the extent of the rectangle projected onto the unit vector `n`.
    #[inline]
    fn radius_along(&self, n: Point) -> f64 {
        self.half[0] * self.axis.dot(n).abs() + self.half[1] * self.normal().dot(n).abs()
    }

    /// How deep the two rectangles penetrate each other: the smallest overlap of their
    /// projections over the four edge normals (the separating-axis theorem); zero or negative
    /// when they are apart or touch (then it is minus a lower bound of their gap).
    pub fn penetration(&self, other: &Rect) -> f64 {
        let d = other.center - self.center;
        let mut depth = f64::INFINITY;
        for n in [self.axis, self.normal(), other.axis, other.normal()] {
            let overlap = self.radius_along(n) + other.radius_along(n) - d.dot(n).abs();
            depth = depth.min(overlap);
        }
        depth
    }

    /// The rectangle as a parry cuboid and its pose.
    pub fn parry(&self) -> (Cuboid, Pose) {
        (
            Cuboid::new(Vector::new(self.half[0], self.half[1])),
            Pose::new(self.center, self.axis.y.atan2(self.axis.x)),
        )
    }
}

impl Obstacle {
    /// A disc obstacle.
    pub fn disc(id: impl Into<String>, center: Point, radius: f64) -> Obstacle {
        Obstacle {
            id: id.into(),
            center,
            shape: ObstacleShape::Disc { radius },
            axis: Point::new(1.0, 0.0),
            bound: radius,
        }
    }

    /// A box obstacle.
    pub fn boxed(id: impl Into<String>, center: Point, half_extents: [f64; 2], angle: f64) -> Self {
        Obstacle {
            id: id.into(),
            center,
            shape: ObstacleShape::Box {
                half_extents,
                angle,
            },
            axis: Point::new(angle.cos(), angle.sin()),
            bound: half_extents[0].hypot(half_extents[1]),
        }
    }

    /// An obstacle of the given shape.
    pub fn new(id: impl Into<String>, center: Point, shape: ObstacleShape) -> Obstacle {
        match shape {
            ObstacleShape::Disc { radius } => Obstacle::disc(id, center, radius),
            ObstacleShape::Box {
                half_extents,
                angle,
            } => Obstacle::boxed(id, center, half_extents, angle),
        }
    }

    /// Its shape.
    pub fn shape(&self) -> ObstacleShape {
        self.shape
    }

    /// The radius of the smallest circle about the centre that holds the shape.
    pub fn bounding_radius(&self) -> f64 {
        self.bound
    }

    /// The box as a rectangle (`None` for a disc).
    #[inline]
    pub fn rect(&self) -> Option<Rect> {
        match self.shape {
            ObstacleShape::Disc { .. } => None,
            ObstacleShape::Box { half_extents, .. } => Some(Rect {
                center: self.center,
                axis: self.axis,
                half: half_extents,
            }),
        }
    }

    /// `"disc"` or `"box"`.
    pub fn shape_name(&self) -> &'static str {
        match self.shape {
            ObstacleShape::Disc { .. } => "disc",
            ObstacleShape::Box { .. } => "box",
        }
    }

    /// The shape for parry2d (a `Ball` or a `Cuboid`) and its pose.
    pub fn parry(&self) -> (SharedShape, Pose) {
        match self.shape {
            ObstacleShape::Disc { radius } => (
                SharedShape::new(Ball::new(radius)),
                Pose::translation(self.center.x, self.center.y),
            ),
            ObstacleShape::Box {
                half_extents,
                angle,
            } => (
                SharedShape::cuboid(half_extents[0], half_extents[1]),
                Pose::new(self.center, angle),
            ),
        }
    }

    /// Whether the obstacle lies inside the floor `[0, w] x [0, d]` within `tol` (a disc as an
    /// object does; a box when its four corners do).
    pub fn inside_floor(&self, w: f64, d: f64, tol: f64) -> bool {
        let inside = |p: Point| -tol <= p.x && p.x <= w + tol && -tol <= p.y && p.y <= d + tol;
        match self.shape {
            ObstacleShape::Disc { radius } => {
                crate::geometry::inside_floor(self.center, radius, w, d, tol)
            }
            ObstacleShape::Box { .. } => self
                .rect()
                .is_some_and(|r| r.corners().into_iter().all(inside)),
        }
    }
}

/// Whether the obstacle penetrates the tunnel deeper than `tol` (a disc: its centre is closer
/// than `radius - tol` to the rectangle; a box: the rectangles' penetration depth exceeds `tol`).
#[inline]
pub fn obstacle_blocks_tunnel(o: &Obstacle, t: &Tunnel, tol: f64) -> bool {
    match o.shape {
        ObstacleShape::Disc { radius } => t.blocked_by(o.center, radius, tol),
        // The bounding circle first: a box penetrates no deeper than it does.
        ObstacleShape::Box { .. } => {
            t.blocked_by(o.center, o.bound, tol)
                && o.rect()
                    .is_some_and(|r| r.penetration(&Rect::of_tunnel(t)) > tol)
        }
    }
}

/// Whether the disc of radius `r` at `center` overlaps the obstacle by more than `tol`.
#[inline]
pub fn obstacle_overlaps_disc(o: &Obstacle, center: Point, r: f64, tol: f64) -> bool {
    match o.shape {
        ObstacleShape::Disc { radius } => discs_overlap(center, r, o.center, radius, tol),
        ObstacleShape::Box { .. } => {
            // The bounding circle first: the box is no closer than it is.
            r - tol > 0.0
                && discs_overlap(center, r, o.center, o.bound, tol)
                && o.rect()
                    .is_some_and(|b| b.distance_to_point(center) < r - tol)
        }
    }
}

/// Whether two obstacles overlap by more than `tol` (touching is allowed).
pub fn obstacles_overlap(a: &Obstacle, b: &Obstacle, tol: f64) -> bool {
    match (a.shape, b.shape) {
        (ObstacleShape::Disc { radius }, _) => obstacle_overlaps_disc(b, a.center, radius, tol),
        (_, ObstacleShape::Disc { radius }) => obstacle_overlaps_disc(a, b.center, radius, tol),
        _ => match (a.rect(), b.rect()) {
            (Some(ra), Some(rb)) => ra.penetration(&rb) > tol,
            _ => false,
        },
    }
}

/// The signed distance between two parry shapes by parry's `contact` query: positive apart,
/// negative the penetration depth (the reference of the fast paths).
pub fn parry_signed_distance(
    pose1: &Pose,
    shape1: &SharedShape,
    pose2: &Pose,
    shape2: &SharedShape,
) -> f64 {
    match query::contact(pose1, shape1.as_ref(), pose2, shape2.as_ref(), 1e9) {
        Ok(Some(c)) => c.dist,
        _ => f64::INFINITY,
    }
}

/// [`obstacle_blocks_tunnel`] by parry's contact query.
pub fn obstacle_blocks_tunnel_parry(o: &Obstacle, t: &Tunnel, tol: f64) -> bool {
    let (shape, pose) = o.parry();
    let (cuboid, tpose) = Rect::of_tunnel(t).parry();
    parry_signed_distance(&pose, &shape, &tpose, &SharedShape::new(cuboid)) < -tol
}

/// [`obstacle_overlaps_disc`] by parry's contact query.
pub fn obstacle_overlaps_disc_parry(o: &Obstacle, center: Point, r: f64, tol: f64) -> bool {
    let (shape, pose) = o.parry();
    let ball = SharedShape::new(Ball::new(r));
    parry_signed_distance(&pose, &shape, &Pose::translation(center.x, center.y), &ball) < -tol
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::TOL;

    #[test]
    fn box_against_tunnel_by_hand() {
        // Tunnel from (10, -2) to (10, 8), r = 1, w = 4: x in [8, 12], y in [-2, 9].
        let t = Tunnel::new(Point::new(10.0, -2.0), Point::new(10.0, 8.0), 1.0, 4.0);
        // An axis-aligned box of half width 1 centred at x = 13 touches x = 12: no block.
        let touching = Obstacle::boxed("b", Point::new(13.0, 5.0), [1.0, 1.0], 0.0);
        assert!(!obstacle_blocks_tunnel(&touching, &t, TOL));
        // 0.01 closer penetrates by 0.01.
        let deeper = Obstacle::boxed("b", Point::new(12.99, 5.0), [1.0, 1.0], 0.0);
        assert!(obstacle_blocks_tunnel(&deeper, &t, TOL));
        // Rotated by 45 degrees its corner reaches sqrt(2) from the centre: centred at
        // x = 12 + sqrt(2) - 0.005 it penetrates 0.005 deep.
        let s2 = 2f64.sqrt();
        let diamond = Obstacle::boxed(
            "b",
            Point::new(12.0 + s2 - 0.005, 5.0),
            [1.0, 1.0],
            std::f64::consts::FRAC_PI_4,
        );
        let depth = diamond
            .rect()
            .map(|r| r.penetration(&Rect::of_tunnel(&t)))
            .unwrap_or_default();
        assert!((depth - 0.005).abs() < 1e-9, "{depth}");
        assert!(obstacle_blocks_tunnel(&diamond, &t, TOL));
        assert!(!obstacle_blocks_tunnel(&diamond, &t, 0.01));
        // Beyond the end of the tunnel (y = 9).
        let beyond = Obstacle::boxed("b", Point::new(10.0, 10.0), [3.0, 1.0], 0.0);
        assert!(!obstacle_blocks_tunnel(&beyond, &t, TOL));
        for o in [touching, deeper, diamond, beyond] {
            assert_eq!(
                obstacle_blocks_tunnel(&o, &t, TOL),
                obstacle_blocks_tunnel_parry(&o, &t, TOL),
                "{o:?}"
            );
        }
    }

    #[test]
    fn discs_against_boxes_and_floor() {
        let b = Obstacle::boxed("b", Point::new(5.0, 5.0), [2.0, 1.0], 0.0);
        // The box's right edge is x = 7: a unit disc at x = 8 touches it.
        assert!(!obstacle_overlaps_disc(&b, Point::new(8.0, 5.0), 1.0, TOL));
        assert!(obstacle_overlaps_disc(&b, Point::new(7.9, 5.0), 1.0, TOL));
        // A disc whose centre is inside the box overlaps.
        assert!(obstacle_overlaps_disc(&b, Point::new(5.0, 5.0), 0.1, TOL));
        // Corner (7, 6): a unit disc at (7.8, 6.6) is 1.0 away.
        assert!(!obstacle_overlaps_disc(&b, Point::new(7.8, 6.6), 1.0, TOL));
        assert!(b.inside_floor(20.0, 20.0, TOL));
        let tilted = Obstacle::boxed("t", Point::new(1.5, 10.0), [2.0, 0.5], 0.0);
        assert!(!tilted.inside_floor(20.0, 20.0, TOL));
        let upright = Obstacle::boxed(
            "t",
            Point::new(1.5, 10.0),
            [2.0, 0.5],
            std::f64::consts::FRAC_PI_2,
        );
        assert!(upright.inside_floor(20.0, 20.0, TOL));
        let post = Obstacle::disc("p", Point::new(9.0, 5.0), 1.0);
        assert!(!obstacles_overlap(&b, &post, TOL));
        let post2 = Obstacle::disc("p", Point::new(7.5, 5.0), 1.0);
        assert!(obstacles_overlap(&b, &post2, TOL));
        assert!(obstacles_overlap(&post2, &b, TOL));
        let b2 = Obstacle::boxed("b2", Point::new(9.0, 5.0), [2.0, 1.0], 0.0);
        assert!(!obstacles_overlap(&b, &b2, TOL));
        let b3 = Obstacle::boxed("b3", Point::new(8.9, 5.0), [2.0, 1.0], 0.0);
        assert!(obstacles_overlap(&b, &b3, TOL));
    }
}
