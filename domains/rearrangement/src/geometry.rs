//! Tunnels and the tolerance predicates of docs/MODEL.md, *Tunnels and tolerances*.
//!
//! Every predicate takes the tolerance `tol` it is judged with and errs in favour of validity:
//! the validator passes [`TOL`]; the planner passes [`TOL`] for what the instance fixes and
//! [`BUFFER_TOL`] (stricter by [`BUFFER_MARGIN`]) for positions it chooses itself.
//!
//! The disc-vs-tunnel test is a hand-written fast path (the disc centre projected into the
//! tunnel frame); [`Tunnel::distance_parry`] computes the same distance with parry's point
//! query, and a property test holds the two together.

use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::PointQuery;
use parry2d_f64::shape::Cuboid;

/// A point or vector of the plane (glam's `DVec2`, as used by parry2d-f64).
pub type Point = Vector;

/// The judge's tolerance (docs/MODEL.md, *Tunnels and tolerances*).
pub const TOL: f64 = 1e-4;
/// The extra margin the planner keeps for positions it chooses (buffers).
pub const BUFFER_MARGIN: f64 = 1e-3;
/// Tolerance for predicates that involve a planner-chosen position: [`TOL`] minus
/// [`BUFFER_MARGIN`], i.e. stricter than the judge.
pub const BUFFER_TOL: f64 = TOL - BUFFER_MARGIN;

/// Whether two discs overlap: `|p - q| < r_p + r_q - tol`.
#[inline]
pub fn discs_overlap(p: Point, rp: f64, q: Point, rq: f64, tol: f64) -> bool {
    let s = rp + rq - tol;
    s > 0.0 && (p - q).length_squared() < s * s
}

/// Whether a disc of radius `r` at `p` lies inside the floor `[0, w] x [0, d]`, within `tol`.
#[inline]
pub fn inside_floor(p: Point, r: f64, w: f64, d: f64, tol: f64) -> bool {
    r - tol <= p.x && p.x <= w - r + tol && r - tol <= p.y && p.y <= d - r + tol
}

/// Whether two positions are equal within `tol` (Euclidean).
#[inline]
pub fn same_position(p: Point, q: Point, tol: f64) -> bool {
    (p - q).length_squared() <= tol * tol
}

/// The swept volume `T(p)` of the linear motion planner (docs/MODEL.md, *Tunnels and tolerances*):
/// a rectangle of width `w` whose centre line starts at the home `p_m` and runs along `u = (p -
/// p_m)/|p - p_m|` for `h = |p - p_m| + r`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tunnel {
    /// Start of the centre line (the robot home).
    pub origin: Point,
    /// Unit direction `u`.
    pub dir: Point,
    /// Length `h`.
    pub length: f64,
    /// Half of the path width.
    pub half_width: f64,
}

impl Tunnel {
    /// The tunnel for reaching `p` from `home` carrying an object of radius `r`, with path width
    /// `width`. A target at the home itself gives a tunnel pointing along +Y.
    pub fn new(home: Point, p: Point, r: f64, width: f64) -> Tunnel {
        let d = p - home;
        let len = d.length();
        let dir = if len > 0.0 {
            d / len
        } else {
            Point::new(0.0, 1.0)
        };
        Tunnel {
            origin: home,
            dir,
            length: len + r,
            half_width: 0.5 * width,
        }
    }

    /// The tunnel for reaching `p` from `home` with an object whose supports across and along
    /// the direction of motion are `e_perp` and `e_par` (docs/MODEL.md, *Movable boxes*): length
    /// `|p - home| + e_par`, half width `max(width / 2, e_perp)`. For a disc (`e_perp = e_par =
    /// r`, `width >= 2 r`) this is [`Tunnel::new`] exactly.
    pub fn posed(home: Point, p: Point, e_perp: f64, e_par: f64, width: f64) -> Tunnel {
        let mut t = Tunnel::new(home, p, e_par, width);
        t.half_width = t.half_width.max(e_perp);
        t
    }

    /// The tunnel's angle `theta = atan2(u.y, u.x)`.
    pub fn angle(&self) -> f64 {
        self.dir.y.atan2(self.dir.x)
    }

    /// Squared distance from `q` to the (solid) rectangle; 0 inside.
    #[inline]
    pub fn distance_squared(&self, q: Point) -> f64 {
        let v = q - self.origin;
        self.distance_squared_in_frame(v.dot(self.dir), v.perp_dot(self.dir).abs())
    }

    /// [`Tunnel::distance_squared`] of a point given in the tunnel's frame: `along` the centre
    /// line from the origin, `perp` (non-negative) across it.
    #[inline]
    fn distance_squared_in_frame(&self, along: f64, perp: f64) -> f64 {
        let dx = if along < 0.0 {
            -along
        } else if along > self.length {
            along - self.length
        } else {
            0.0
        };
        let dy = (perp - self.half_width).max(0.0);
        dx * dx + dy * dy
    }

    /// Distance from `q` to the (solid) rectangle; 0 inside.
    #[inline]
    pub fn distance(&self, q: Point) -> f64 {
        self.distance_squared(q).sqrt()
    }

    /// Whether a disc of radius `r` at `q` blocks the tunnel: its centre is closer than
    /// `r - tol` to the rectangle (touching is allowed).
    #[inline]
    pub fn blocked_by(&self, q: Point, r: f64, tol: f64) -> bool {
        let s = r - tol;
        if s <= 0.0 {
            return false;
        }
        // Cheap rejections first (most discs are far to the side of a tunnel or beyond its
        // end); they imply `distance_squared(q) >= s * s`, so the answer is the same.
        let v = q - self.origin;
        let perp = v.perp_dot(self.dir).abs();
        if perp >= self.half_width + s {
            return false;
        }
        let along = v.dot(self.dir);
        if along <= -s || along >= self.length + s {
            return false;
        }
        self.distance_squared_in_frame(along, perp) < s * s
    }

    /// The rectangle as a parry cuboid and its pose.
    pub fn to_parry(&self) -> (Cuboid, Pose) {
        let centre = self.origin + self.dir * (0.5 * self.length);
        let shape = Cuboid::new(Vector::new(0.5 * self.length, self.half_width));
        (shape, Pose::new(centre, self.angle()))
    }

    /// The same distance as [`Tunnel::distance`], computed by parry (the reference the fast
    /// path is tested against).
    pub fn distance_parry(&self, q: Point) -> f64 {
        let (shape, pose) = self.to_parry();
        shape.distance_to_point(&pose, q, true)
    }

    /// The four corners of the rectangle, counter-clockwise from the home's right.
    pub fn corners(&self) -> [Point; 4] {
        let n = Point::new(-self.dir.y, self.dir.x) * self.half_width;
        let end = self.origin + self.dir * self.length;
        [self.origin - n, end - n, end + n, self.origin + n]
    }

    /// Whether the part of the tunnel inside the shelf (`y >= 0`) crosses a side wall
    /// (`x = 0`, `x = w`) or the back wall (`y = d`) by more than `tol`.
    pub fn hits_walls(&self, w: f64, d: f64, tol: f64) -> bool {
        self.wall_crossed(w, d, tol).is_some()
    }

    /// The first wall (left, right, back) that the part of the tunnel inside the shelf
    /// (`y >= 0`) crosses by more than `tol`, if any.
    pub fn wall_crossed(&self, w: f64, d: f64, tol: f64) -> Option<Wall> {
        rectangle_wall_crossed(&self.corners(), w, d, tol, 0.0)
    }
}

/// A wall of the shelf (the front is open).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wall {
    /// The side wall at `x = 0`.
    Left,
    /// The side wall at `x = width`.
    Right,
    /// The back wall at `y = depth`.
    Back,
}

impl Wall {
    /// `"left"`, `"right"` or `"back"`.
    pub fn name(self) -> &'static str {
        match self {
            Wall::Left => "left",
            Wall::Right => "right",
            Wall::Back => "back",
        }
    }
}

impl std::fmt::Display for Wall {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the {} wall", self.name())
    }
}

/// The first wall that the part above `y = clip_y` of the convex rectangle with corners `c`
/// crosses by more than `tol`: the clipped polygon's vertices decide (a convex polygon lies
/// within the walls iff its vertices do).
pub(crate) fn rectangle_wall_crossed(
    c: &[Point; 4],
    w: f64,
    d: f64,
    tol: f64,
    clip_y: f64,
) -> Option<Wall> {
    let check = |p: Point| {
        if p.x < -tol {
            Some(Wall::Left)
        } else if p.x > w + tol {
            Some(Wall::Right)
        } else if p.y > d + tol {
            Some(Wall::Back)
        } else {
            None
        }
    };
    for k in 0..4 {
        let a = c[k];
        let b = c[(k + 1) % 4];
        if a.y >= clip_y
            && let Some(wall) = check(a)
        {
            return Some(wall);
        }
        if (a.y < clip_y) != (b.y < clip_y) {
            let s = (a.y - clip_y) / (a.y - b.y);
            if let Some(wall) = check(a + (b - a) * s) {
                return Some(wall);
            }
        }
    }
    None
}

/// A tunnel with the radius `r` and tolerance `tol` of the discs to test against it applied:
/// [`TunnelProbe::blocks`]`(q)` is [`Tunnel::blocked_by`]`(q, r, tol)`, the same expressions
/// with the sums that do not depend on `q` done once (for testing many discs of one radius).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TunnelProbe {
    tunnel: Tunnel,
    /// `half_width + s`, `-s`, `length + s` and `s * s` for `s = r - tol`; `side` is minus
    /// infinity when `s <= 0` (nothing blocks).
    side: f64,
    near: f64,
    far: f64,
    s2: f64,
}

impl TunnelProbe {
    /// The probe of `tunnel` for discs of radius `r` judged with tolerance `tol`.
    pub fn new(tunnel: &Tunnel, r: f64, tol: f64) -> Self {
        let s = r - tol;
        TunnelProbe {
            tunnel: *tunnel,
            side: if s <= 0.0 {
                f64::NEG_INFINITY
            } else {
                tunnel.half_width + s
            },
            near: -s,
            far: tunnel.length + s,
            s2: s * s,
        }
    }

    /// Whether a disc of the probe's radius at `q` blocks the tunnel.
    #[inline]
    pub fn blocks(&self, q: Point) -> bool {
        let t = &self.tunnel;
        let v = q - t.origin;
        let perp = v.perp_dot(t.dir).abs();
        if perp >= self.side {
            return false;
        }
        let along = v.dot(t.dir);
        if along <= self.near || along >= self.far {
            return false;
        }
        t.distance_squared_in_frame(along, perp) < self.s2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tunnel_distance_by_hand() {
        // Home (10,-2), target (10,8), r = 1, w = 4: rectangle x in [8,12], y in [-2, 9].
        let t = Tunnel::new(Point::new(10.0, -2.0), Point::new(10.0, 8.0), 1.0, 4.0);
        assert!((t.length - 11.0).abs() < 1e-12);
        assert_eq!(t.distance(Point::new(10.0, 0.0)), 0.0);
        assert!((t.distance(Point::new(15.0, 5.0)) - 3.0).abs() < 1e-12);
        assert!((t.distance(Point::new(10.0, 12.0)) - 3.0).abs() < 1e-12);
        assert!((t.distance(Point::new(15.0, 13.0)) - 5.0).abs() < 1e-12);
        // A unit disc touching the side (distance exactly 1) does not block; 0.5 closer does.
        assert!(!t.blocked_by(Point::new(13.0, 5.0), 1.0, TOL));
        assert!(t.blocked_by(Point::new(12.5, 5.0), 1.0, TOL));
        // Within the tolerance in favour of validity.
        assert!(!t.blocked_by(Point::new(13.0 - 0.5 * TOL, 5.0), 1.0, TOL));
        assert!(t.blocked_by(Point::new(13.0 - 2.0 * TOL, 5.0), 1.0, TOL));
        // The planner's stricter margin counts the near-touch as blocking.
        assert!(t.blocked_by(Point::new(13.0 - 0.5 * TOL, 5.0), 1.0, BUFFER_TOL));
    }

    #[test]
    fn parry_agrees_on_fixed_points() {
        let t = Tunnel::new(Point::new(10.0, -2.0), Point::new(3.0, 14.0), 1.0, 4.0);
        for &(x, y) in &[
            (0.0, 0.0),
            (5.0, 5.0),
            (3.0, 15.5),
            (20.0, 20.0),
            (10.0, -2.0),
        ] {
            let q = Point::new(x, y);
            assert!((t.distance(q) - t.distance_parry(q)).abs() < 1e-9, "{q:?}");
        }
    }

    #[test]
    fn walls() {
        let home = Point::new(10.0, -2.0);
        let straight = Tunnel::new(home, Point::new(10.0, 10.0), 1.0, 4.0);
        assert!(!straight.hits_walls(20.0, 20.0, TOL));
        let corner = Tunnel::new(home, Point::new(1.0, 19.0), 1.0, 4.0);
        assert!(corner.hits_walls(20.0, 20.0, TOL));
        let back = Tunnel::new(home, Point::new(10.0, 19.0), 1.0, 4.0);
        assert!(!back.hits_walls(20.0, 20.0, TOL));
        let too_far = Tunnel::new(home, Point::new(10.0, 19.5), 1.0, 4.0);
        assert!(too_far.hits_walls(20.0, 20.0, TOL));
        assert_eq!(too_far.wall_crossed(20.0, 20.0, TOL), Some(Wall::Back));
        assert_eq!(
            corner.wall_crossed(20.0, 20.0, TOL).map(Wall::name),
            Some("back")
        );
        // Towards (2, 10) the tunnel's far left corner is at x = -0.22: the left wall only.
        let left = Tunnel::new(home, Point::new(2.0, 10.0), 1.0, 4.0);
        assert_eq!(left.wall_crossed(20.0, 20.0, TOL), Some(Wall::Left));
        let right = Tunnel::new(home, Point::new(18.0, 10.0), 1.0, 4.0);
        assert_eq!(right.wall_crossed(20.0, 20.0, TOL), Some(Wall::Right));
    }

    #[test]
    fn overlap_and_floor() {
        let a = Point::new(5.0, 5.0);
        assert!(!discs_overlap(a, 1.0, Point::new(7.0, 5.0), 1.0, TOL));
        assert!(!discs_overlap(
            a,
            1.0,
            Point::new(7.0 - 0.5 * TOL, 5.0),
            1.0,
            TOL
        ));
        assert!(discs_overlap(a, 1.0, Point::new(6.9, 5.0), 1.0, TOL));
        assert!(inside_floor(Point::new(1.0, 19.0), 1.0, 20.0, 20.0, TOL));
        assert!(!inside_floor(Point::new(0.9, 10.0), 1.0, 20.0, 20.0, TOL));
    }
}
