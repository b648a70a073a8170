//! Execution with minimal retrieval (docs/MODEL.md, *Execution*; paper, section IV-D): the
//! robot retracts the grasped object only as far as it must, turns its base there, and extends
//! along the placing direction.
//!
//! This module is model geometry, not a planner: the swept volume of a turn at reach `rho`, the
//! two predicates on it (the judge's and the planner's), the free and the executed reach, the
//! six waypoints and the length of the motion, and [`execute`], which annotates any plan.
//!
//! # The swept volume and its exact distance
//!
//! With the home `p_m` as origin, `R(theta, L)` is the rectangle of width `w = 2h` whose centre
//! line runs from `p_m` along `u(theta) = (cos theta, sin theta)` for length `L = rho + r`. The
//! turn sweeps `S = U R(theta, L)` over `theta` in the interval `I` between `theta_f` and
//! `theta_t` (the smaller angle). [`Turn::distance`] computes the distance from a point `q` to
//! `S` exactly, with four rectangle distances:
//!
//! > `dist(q, S) = min dist(q, R(theta, L))` over `theta` in `{theta_lo, theta_hi} u
//! > ({phi - beta, phi + beta} n I)`, where `phi` is the polar angle of `q - p_m` and
//! > `beta = atan2(h, L)` is the angle of the far corners of `R(0, L)`.
//!
//! *Proof.* Rotating the picture by `-theta` about `p_m` shows `dist(q, R(theta, L)) = f(alpha)`
//! with `alpha = phi - theta`, where `f(alpha)` is the distance from the point
//! `x(alpha) = rho_q (cos alpha, sin alpha)` (`rho_q = |q - p_m|`) to the fixed rectangle
//! `K = [0, L] x [-h, h]`. So `dist(q, S)` is the minimum of `f` over the interval
//! `J = phi - I`, which the minimum over the ends of `J` covers unless `f` has its minimum at an
//! interior point `alpha*`. Two cases:
//!
//! 1. `f(alpha*) > 0`. The distance to a convex set is differentiable outside it, with gradient
//!    the unit vector from the nearest point `c` of `K` to `x`; `f` is then differentiable at
//!    `alpha*` with `f' = 0`, so `x - c` is parallel to `x` (radial). Going through the nearest
//!    features of `K`: the far edge (`c = (L, b)`, `|b| < h`) needs `alpha = 0`, where `f =
//!    rho_q - L` is a local maximum (`rho_q cos alpha - L` falls both ways); the back edge needs
//!    `alpha = pi`, a maximum (`f = -rho_q cos alpha`); a side edge `t = +-h` with `0 < s < L`
//!    needs `x` on the `t` axis, which puts `c` at a near corner, not inside the edge; the near
//!    corners `(0, +-h)` need `alpha = +-pi/2`, again maxima (towards `alpha = 0` the point
//!    enters the side region, where `f = rho_q |sin alpha| - h` is smaller); the far corners
//!    `(L, +-h)` need `x` on the ray through the corner, `alpha = +-beta`, with
//!    `f = rho_q - sqrt(L^2 + h^2)`: the global minimum of `f` over the whole circle. So `alpha*`
//!    is `+-beta`.
//! 2. `f(alpha*) = 0`: `x(alpha*)` lies in `K`. The set `Z = {alpha : x(alpha) in K}` is, for
//!    `rho_q <= h`, `|alpha| <= pi/2`; for `h < rho_q <= L`, `|alpha| <= asin(h / rho_q)`; for
//!    `L < rho_q <= sqrt(L^2 + h^2)`, the two intervals `acos(L / rho_q) <= |alpha| <=
//!    asin(h / rho_q)`; beyond, empty. Since `cos beta = L / sqrt(L^2 + h^2)` and
//!    `sin beta = h / sqrt(L^2 + h^2)`, every component of `Z` contains `beta` or `-beta`. The
//!    component holding `alpha*` either lies inside `J`, so `f(+-beta) = 0` is a candidate, or
//!    it reaches an end of `J`, where `f = 0` too.
//!
//! Either way a candidate attains the minimum. The same argument holds for any `L > 0`,
//! `h > 0`, and angles are compared modulo `2 pi`. The shape itself is the sector of radius
//! `sqrt(L^2 + h^2)` between the far-corner rays, with the two end rectangles and the bands
//! their near edges sweep; the formula above never needs it spelled out.
//!
//! # Boxes
//!
//! A box carried at reach `rho > 0` keeps its angle relative to the arm (docs/MODEL.md, *Movable
//! boxes*): [`TurnCase::grasp_kept`] says whether an action does, and only such an action turns
//! inside the shelf. Its rectangles are `R(theta, rho + e_par)` of width `max(w, 2 e_perp)`, the
//! supports of its picking pose ([`TurnCase::turn`], [`TurnCase::length_at`]); other boxes of the
//! arrangement are judged against them as box obstacles are (below).
//!
//! # Static obstacles
//!
//! [`TurnCase::turn_free`] checks the scene's obstacles too (docs/MODEL.md, *Static obstacles*).
//! A disc obstacle is a disc: the exact distance above applies. A box blocks the turn when some
//! `R(theta, L)` penetrates it deeper than `tol`; no closed form covers that, so it is sampled in
//! `theta` with a certified step. Penetration depth is the smallest overlap of the two shapes'
//! projections over all directions, and a rotation by `dtheta` about `p_m` moves every point of
//! `R(theta, L)` by at most `sqrt(L^2 + h^2) dtheta`, which changes every projection, and so
//! the depth, by at most that much. [`Turn::box_blocks_judge`] and [`Turn::box_blocks_planner`]
//! take the two sides of that bound as the wall checks do.

use crate::body::{ANGLE_TOL, ObjectShape, box_supports, same_angle};
use crate::geometry::{Point, TOL, Tunnel, Wall, rectangle_wall_crossed};
use crate::obstacles::{Obstacle, ObstacleShape, obstacle_blocks_tunnel};
use crate::plan::{Action, Motion, PlanFile};
use crate::scene::Scene;

/// The margin the planner keeps on the reach: it writes a reach whose turn is free at a reach
/// `REACH_MARGIN` larger, so the written reach lies within `[rho_free - 1e-3, rho_free]`.
pub const REACH_MARGIN: f64 = 5e-4;

/// A turn wider than this (radians) is shorter at home: the executed reach is then 0.
pub const WIDE_TURN: f64 = 2.0;

/// Bisection steps for the free reach (the bracket shrinks below `1e-12` of the reach).
const BISECTION_STEPS: usize = 48;

/// Rotation step of the planner's wall check (radians): it checks the rectangles at this spacing
/// and covers the angles between them by a margin of `sqrt(L^2 + h^2) * step / 2`.
const PLANNER_WALL_STEP: f64 = 1e-3;

/// Most rectangles the judge's wall check samples for one turn.
const JUDGE_WALL_SAMPLES: usize = 1 << 20;

/// The planner's slack on a box obstacle's penetration depth: it samples the turn so finely
/// that a rectangle moves at most this much between two samples, and checks each sample that
/// much stricter.
const PLANNER_BOX_SLACK: f64 = 1e-3;

/// The swept volume of one turn about the home `p_m`: the union of the rectangles
/// `R(theta, L)`, width `2 half_width`, over `theta` in `[theta_lo, theta_lo + span]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turn {
    /// The home `p_m`, centre of the turn.
    pub home: Point,
    /// The smaller end angle (radians).
    pub theta_lo: f64,
    /// The angle turned through, in `[0, pi]` (the smaller angle between the two directions).
    pub span: f64,
    /// Half the path width.
    pub half_width: f64,
}

/// The angle of `p - home` (along +Y for `p` at the home, as [`Tunnel::new`] does).
fn angle_from(home: Point, p: Point) -> f64 {
    let d = p - home;
    if d.length_squared() > 0.0 {
        d.y.atan2(d.x)
    } else {
        std::f64::consts::FRAC_PI_2
    }
}

/// `x` reduced to `[0, 2 pi)`.
fn wrap(x: f64) -> f64 {
    let t = x.rem_euclid(std::f64::consts::TAU);
    if t >= std::f64::consts::TAU { 0.0 } else { t }
}

impl Turn {
    /// The turn from the direction of `from` to the direction of `to`, both seen from `home`,
    /// through the smaller angle, with path width `width`.
    pub fn new(home: Point, from: Point, to: Point, width: f64) -> Turn {
        let a = angle_from(home, from);
        let b = angle_from(home, to);
        // The signed smaller angle from a to b, in (-pi, pi].
        let mut d = wrap(b - a);
        if d > std::f64::consts::PI {
            d -= std::f64::consts::TAU;
        }
        let (lo, span) = if d >= 0.0 { (a, d) } else { (b, -d) };
        Turn {
            home,
            theta_lo: lo,
            span,
            half_width: 0.5 * width,
        }
    }

    /// The rectangle `R(theta, length)`.
    pub fn rectangle(&self, theta: f64, length: f64) -> Tunnel {
        Tunnel {
            origin: self.home,
            dir: Point::new(theta.cos(), theta.sin()),
            length,
            half_width: self.half_width,
        }
    }

    /// Whether `theta` lies in the turn's interval (modulo `2 pi`).
    pub fn contains_angle(&self, theta: f64) -> bool {
        wrap(theta - self.theta_lo) <= self.span
    }

    /// The exact distance from `q` to the swept volume at rectangle length `length`
    /// (`rho + r`); 0 inside. See the module documentation for the proof.
    pub fn distance(&self, q: Point, length: f64) -> f64 {
        let v = q - self.home;
        if v.length_squared() == 0.0 {
            return 0.0;
        }
        let phi = v.y.atan2(v.x);
        let beta = self.half_width.atan2(length);
        let mut best = self.rectangle(self.theta_lo, length).distance(q).min(
            self.rectangle(self.theta_lo + self.span, length)
                .distance(q),
        );
        for theta in [phi - beta, phi + beta] {
            if self.contains_angle(theta) {
                best = best.min(self.rectangle(theta, length).distance(q));
            }
        }
        best
    }

    /// The same distance by dense sampling of `theta` (`samples + 1` rectangles, ends
    /// included): an upper bound on [`Turn::distance`] that exceeds it by at most
    /// `sqrt(length^2 + half_width^2) * span / (2 samples)`. The reference of the tests.
    pub fn distance_sampled(&self, q: Point, length: f64, samples: usize) -> f64 {
        let n = samples.max(1);
        (0..=n)
            .map(|i| {
                let theta = self.theta_lo + self.span * i as f64 / n as f64;
                self.rectangle(theta, length).distance(q)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether a disc of radius `r` at `q` penetrates the swept volume at length `length`:
    /// `distance < r - tol` (touching is allowed), the disc rule of a tunnel.
    pub fn blocked_by(&self, q: Point, r: f64, length: f64, tol: f64) -> bool {
        let s = r - tol;
        if s <= 0.0 {
            return false;
        }
        // Cheap rejection: every point of the volume is within sqrt(L^2 + h^2) of the home.
        let reach = (length * length + self.half_width * self.half_width).sqrt();
        if (q - self.home).length() >= reach + s {
            return false;
        }
        self.distance(q, length) < s
    }

    /// Whether the rectangles of the turn, sampled `samples + 1` times (ends included), cross a
    /// side wall (`x = 0`, `x = width`) or the back wall (`y = depth`) by more than `tol` with
    /// their part above `y = clip_y`.
    fn walls_sampled(
        &self,
        length: f64,
        width: f64,
        depth: f64,
        tol: f64,
        clip_y: f64,
        samples: usize,
    ) -> Option<Wall> {
        let n = samples.max(1);
        (0..=n).find_map(|i| {
            let theta = self.theta_lo + self.span * i as f64 / n as f64;
            rectangle_wall_crossed(
                &self.rectangle(theta, length).corners(),
                width,
                depth,
                tol,
                clip_y,
            )
        })
    }

    /// The judge's wall check: samples so dense that a penetration between two samples is at
    /// most `tol` deeper than at the nearer one, and reports a hit only where a sampled
    /// rectangle itself crosses a wall by more than `tol`. It never calls a turn blocked that
    /// is clear; it may miss a crossing of up to `2 tol`.
    pub fn hits_walls_judge(&self, length: f64, width: f64, depth: f64, tol: f64) -> bool {
        self.wall_hit_judge(length, width, depth, tol).is_some()
    }

    /// The first wall that [`Turn::hits_walls_judge`] finds crossed (what the judge names).
    pub fn wall_hit_judge(&self, length: f64, width: f64, depth: f64, tol: f64) -> Option<Wall> {
        let radius = (length * length + self.half_width * self.half_width).sqrt();
        let step = 2.0 * tol / radius.max(1e-12);
        let samples = ((self.span / step).ceil() as usize).clamp(1, JUDGE_WALL_SAMPLES);
        self.walls_sampled(length, width, depth, tol, 0.0, samples)
    }

    /// The planner's wall check: rectangles every `PLANNER_WALL_STEP` (1e-3) radians, each checked
    /// against the walls stricter by `e = sqrt(L^2 + h^2) * step / 2` (and from `y = -e` up),
    /// which covers every angle between two samples: a point of `R(theta', L)` lies within `e`
    /// of the rotated point of the nearest sampled rectangle. It never calls a turn clear that
    /// crosses a wall by more than `tol`.
    pub fn hits_walls_planner(&self, length: f64, width: f64, depth: f64, tol: f64) -> bool {
        let radius = (length * length + self.half_width * self.half_width).sqrt();
        let samples = ((self.span / PLANNER_WALL_STEP).ceil() as usize).max(1);
        let step = self.span / samples as f64;
        let e = radius * step / 2.0;
        self.walls_sampled(length, width, depth, tol - e, -e, samples)
            .is_some()
    }

    /// Whether some of `samples + 1` rectangles (ends included) that the box obstacle `o` can
    /// reach (within `window` of the angle of its centre, see [`Turn::box_window`]) is
    /// penetrated by it deeper than `threshold`.
    fn box_sampled(&self, o: &Obstacle, length: f64, threshold: f64, samples: usize) -> bool {
        let n = samples.max(1);
        let step = self.span / n as f64;
        let window = self.box_window(o).map(|w| w + step);
        let phi = angle_from(self.home, o.center);
        (0..=n).any(|i| {
            let theta = self.theta_lo + step * i as f64;
            if let Some(w) = window {
                let mut d = wrap(theta - phi);
                if d > std::f64::consts::PI {
                    d -= std::f64::consts::TAU;
                }
                if d.abs() > w {
                    return false;
                }
            }
            obstacle_blocks_tunnel(o, &self.rectangle(theta, length), threshold)
        })
    }

    /// The angles (about the angle of the obstacle's centre seen from the home) outside which no
    /// rectangle of the turn meets the obstacle's bounding circle, whatever its length: with the
    /// circle (radius `b`, centre at `d` from the home) farther than `h + b`, a rectangle point
    /// at distance `rho > h` lies within `asin(h / rho)` of the rectangle's direction, and the
    /// circle within `asin(b / d)` of its centre's. `None` (every angle) for a nearer circle.
    fn box_window(&self, o: &Obstacle) -> Option<f64> {
        let d = (o.center - self.home).length();
        let b = o.bounding_radius();
        let near = d - b;
        if near <= self.half_width {
            return None;
        }
        Some((self.half_width / near).asin() + (b / d).asin() + 1e-9)
    }

    /// The judge's box check: rectangles so dense that the depth between two samples is at most
    /// `tol` above that of the nearer one, reporting a block only where a sampled rectangle is
    /// itself penetrated deeper than `tol`. It never calls a turn blocked that is clear; it may
    /// miss a penetration of up to `2 tol`. (A disc obstacle takes [`Turn::blocked_by`].)
    pub fn box_blocks_judge(&self, o: &Obstacle, length: f64, tol: f64) -> bool {
        let b = o.bounding_radius();
        if !self.blocked_by(o.center, b, length, tol) {
            return false;
        }
        let radius = (length * length + self.half_width * self.half_width).sqrt();
        let step = 2.0 * tol / radius.max(1e-12);
        let samples = ((self.span / step).ceil() as usize).clamp(1, JUDGE_WALL_SAMPLES);
        self.box_sampled(o, length, tol, samples)
    }

    /// The planner's box check: rectangles at most `2 PLANNER_BOX_SLACK / sqrt(L^2 + h^2)`
    /// radians apart (and at most `PLANNER_WALL_STEP`, 1e-3), each checked against the depth
    /// `tol - e`, `e = sqrt(L^2 + h^2) step / 2`: a rectangle between two samples is penetrated
    /// at most `e` deeper than the nearer one, so it never calls a turn clear that a box
    /// penetrates deeper than `tol`.
    pub fn box_blocks_planner(&self, o: &Obstacle, length: f64, tol: f64) -> bool {
        let radius = (length * length + self.half_width * self.half_width).sqrt();
        let max_step = (2.0 * PLANNER_BOX_SLACK / radius.max(1e-12)).min(PLANNER_WALL_STEP);
        let samples = ((self.span / max_step).ceil() as usize).max(1);
        let e = radius * (self.span / samples as f64) / 2.0;
        if !self.blocked_by(o.center, o.bounding_radius(), length, tol - e) {
            return false;
        }
        self.box_sampled(o, length, tol - e, samples)
    }

    /// Whether obstacle `o` blocks the turn at rectangle length `length` under `judge`, at
    /// tolerance `tol`: a disc exactly ([`Turn::blocked_by`]), a box by
    /// [`Turn::box_blocks_judge`] or [`Turn::box_blocks_planner`].
    pub fn obstacle_blocks(&self, o: &Obstacle, length: f64, tol: f64, judge: Judge) -> bool {
        match o.shape() {
            ObstacleShape::Disc { radius } => self.blocked_by(o.center, radius, length, tol),
            ObstacleShape::Box { .. } => match judge {
                Judge::Validator => self.box_blocks_judge(o, length, tol),
                Judge::Planner => self.box_blocks_planner(o, length, tol),
            },
        }
    }
}

/// Which of the two predicates a check uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Judge {
    /// The validator: exact on discs at tolerance [`TOL`], erring towards validity.
    Validator,
    /// A planner: never calls a blocked turn free (keeps [`REACH_MARGIN`] on the reach).
    Planner,
}

/// One action's turn in its arrangement: what [`TurnCase::turn_free`] needs.
#[derive(Debug, Clone, Copy)]
pub struct TurnCase<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// The arrangement before the action: positions.
    pub arrangement: &'a [Point],
    /// The arrangement before the action: angles (one per object, 0 for discs).
    pub angles: &'a [f64],
    /// The moved object.
    pub object: usize,
    /// Pick position.
    pub from: Point,
    /// The box's angle where it is picked (0 for a disc).
    pub from_angle: f64,
    /// Place position.
    pub to: Point,
    /// The box's angle where it is placed (0 for a disc).
    pub to_angle: f64,
}

impl TurnCase<'_> {
    /// The swept volume of this action's turn: for a box its rectangles have the width
    /// `max(w, 2 e_perp)` of its picking tunnel (constant through a turn that keeps the grasp).
    pub fn turn(&self) -> Turn {
        let width = match self.scene.shapes.get(self.object) {
            Some(ObjectShape::Box { half_extents }) => {
                let theta_f = angle_from(self.scene.home, self.from);
                let (e_perp, _) = box_supports(*half_extents, self.from_angle, theta_f);
                self.scene.path_width.max(2.0 * e_perp)
            }
            _ => self.scene.path_width,
        };
        Turn::new(self.scene.home, self.from, self.to, width)
    }

    /// Whether a turn inside the shelf keeps the rigid grasp (docs/MODEL.md, *Movable boxes*):
    /// always for a disc; for a box when `to_angle - theta_t` equals `from_angle - theta_f`
    /// modulo its symmetry within [`ANGLE_TOL`].
    pub fn grasp_kept(&self) -> bool {
        match self.scene.shapes.get(self.object) {
            Some(ObjectShape::Box { half_extents }) => {
                let theta_f = angle_from(self.scene.home, self.from);
                let theta_t = angle_from(self.scene.home, self.to);
                same_angle(
                    self.to_angle - theta_t,
                    self.from_angle - theta_f,
                    *half_extents,
                    ANGLE_TOL,
                )
            }
            _ => true,
        }
    }

    /// The rectangle length of the turn at reach `rho`: `rho + r` for a disc, `rho + e_par`
    /// for a box (its support along the arm at the pick).
    pub fn length_at(&self, rho: f64) -> f64 {
        match self.scene.shapes.get(self.object) {
            Some(ObjectShape::Box { half_extents }) => {
                let theta_f = angle_from(self.scene.home, self.from);
                rho + box_supports(*half_extents, self.from_angle, theta_f).1
            }
            _ => rho + self.scene.radii[self.object],
        }
    }

    /// Whether object `j` (not the moved one) of the arrangement blocks the turn at rectangle
    /// length `length`: a disc exactly ([`Turn::blocked_by`]), a box as a box obstacle is.
    fn object_blocks(&self, turn: &Turn, j: usize, length: f64, tol: f64, judge: Judge) -> bool {
        let q = self.arrangement[j];
        if self.scene.is_box(j) {
            let a = self.angles.get(j).copied().unwrap_or(0.0);
            let o = self.scene.body(j, q, a).as_obstacle();
            turn.obstacle_blocks(&o, length, tol, judge)
        } else {
            turn.blocked_by(q, self.scene.radii[j], length, tol)
        }
    }

    /// The objects of the arrangement other than the moved one that block the turn at reach
    /// `rho > 0` under `judge` (what the judge names).
    pub fn blocking_objects(&self, rho: f64, judge: Judge) -> Vec<usize> {
        if rho <= 0.0 {
            return Vec::new();
        }
        let (rho, tol) = match judge {
            Judge::Validator => (rho, TOL),
            Judge::Planner => (rho + REACH_MARGIN, TOL - 1e-9),
        };
        let length = self.length_at(rho);
        let turn = self.turn();
        (0..self.arrangement.len())
            .filter(|&j| j != self.object && self.object_blocks(&turn, j, length, tol, judge))
            .collect()
    }

    /// `min(d_f, d_t)`: the largest reach an action may turn at.
    pub fn max_reach(&self) -> f64 {
        let h = self.scene.home;
        (self.from - h).length().min((self.to - h).length())
    }

    /// Whether the turn at reach `rho` is free (docs/MODEL.md, *Execution*): reach 0 always;
    /// otherwise no other object and no static obstacle penetrates the swept volume (the disc
    /// rule at tolerance [`TOL`]; a box deeper than [`TOL`]), and it stays clear of the walls
    /// when the scene checks them.
    ///
    /// [`Judge::Validator`] is exact on discs (objects and disc obstacles, up to rounding) and
    /// errs towards validity on boxes ([`Turn::box_blocks_judge`]) and walls
    /// ([`Turn::hits_walls_judge`]): it never calls a free turn blocked. [`Judge::Planner`]
    /// judges the turn at `rho + REACH_MARGIN` (nested volumes: free there means free at `rho`),
    /// with `1e-9` of slack for rounding on the distances, [`Turn::box_blocks_planner`] on boxes
    /// and [`Turn::hits_walls_planner`] on the walls: it never calls a blocked turn free.
    pub fn turn_free(&self, rho: f64, judge: Judge) -> bool {
        if rho <= 0.0 {
            return true;
        }
        let scene = self.scene;
        let k = self.object;
        let (rho, tol) = match judge {
            Judge::Validator => (rho, TOL),
            Judge::Planner => (rho + REACH_MARGIN, TOL - 1e-9),
        };
        if !self.grasp_kept() {
            return false;
        }
        let length = self.length_at(rho);
        let turn = self.turn();
        if !scene.has_boxes() {
            for (j, &q) in self.arrangement.iter().enumerate() {
                if j != k && turn.blocked_by(q, scene.radii[j], length, tol) {
                    return false;
                }
            }
        } else if (0..self.arrangement.len())
            .any(|j| j != k && self.object_blocks(&turn, j, length, tol, judge))
        {
            return false;
        }
        if !scene.obstacles.is_empty() && self.blocking_obstacle_at(&turn, length, tol, judge) {
            return false;
        }
        if scene.check_walls {
            let hit = match judge {
                Judge::Validator => turn.hits_walls_judge(length, scene.width, scene.depth, tol),
                Judge::Planner => turn.hits_walls_planner(length, scene.width, scene.depth, tol),
            };
            if hit {
                return false;
            }
        }
        true
    }

    fn blocking_obstacle_at(&self, turn: &Turn, length: f64, tol: f64, judge: Judge) -> bool {
        self.scene
            .obstacles
            .iter()
            .any(|o| turn.obstacle_blocks(o, length, tol, judge))
    }

    /// The indices of the static obstacles that block the turn at reach `rho > 0` under `judge`
    /// (at the tolerance and reach [`TurnCase::turn_free`] uses): what the judge names.
    pub fn blocking_obstacles(&self, rho: f64, judge: Judge) -> Vec<usize> {
        if rho <= 0.0 {
            return Vec::new();
        }
        let (rho, tol) = match judge {
            Judge::Validator => (rho, TOL),
            Judge::Planner => (rho + REACH_MARGIN, TOL - 1e-9),
        };
        let length = self.length_at(rho);
        let turn = self.turn();
        (0..self.scene.obstacles.len())
            .filter(|&i| turn.obstacle_blocks(&self.scene.obstacles[i], length, tol, judge))
            .collect()
    }

    /// The free reach under `judge`: the largest `rho` in `[0, min(d_f, d_t)]` whose turn
    /// [`TurnCase::turn_free`] accepts, by bisection (freedom is monotone in `rho`). The
    /// validator's value is within `1e-12` relative below the true `rho_free`; the planner's
    /// lies in `[rho_free - 1e-3, rho_free]` against discs (with walls checked or box obstacles
    /// its margin there is taken on the distance, so its reach may lie further below).
    pub fn free_reach(&self, judge: Judge) -> f64 {
        let max = self.max_reach();
        if self.turn_free(max, judge) {
            return max;
        }
        let (mut lo, mut hi) = (0.0, max);
        for _ in 0..BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            if self.turn_free(mid, judge) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

/// The smaller angle between the directions of `from` and `to` seen from `home`, in `[0, pi]`.
pub fn turn_angle(home: Point, from: Point, to: Point) -> f64 {
    Turn::new(home, from, to, 0.0).span
}

/// The six waypoints of the motion at reach `rho`: `p_m, from, p_m + rho u_f, p_m + rho u_t,
/// to, p_m` (the third and fourth are joined by the arc of centre `p_m`).
pub fn waypoints(home: Point, from: Point, to: Point, rho: f64) -> [Point; 6] {
    let unit = |p: Point| {
        let d = p - home;
        let l = d.length();
        if l > 0.0 { d / l } else { Point::new(0.0, 1.0) }
    };
    [
        home,
        from,
        home + unit(from) * rho,
        home + unit(to) * rho,
        to,
        home,
    ]
}

/// The length of the motion at reach `rho`: `2 (d_f + d_t) - rho (2 - |theta_t - theta_f|)`.
pub fn motion_length(home: Point, from: Point, to: Point, rho: f64) -> f64 {
    let df = (from - home).length();
    let dt = (to - home).length();
    2.0 * (df + dt) - rho * (2.0 - turn_angle(home, from, to))
}

/// The executed reach given the free reach: `rho_free` when the turn is narrower than
/// [`WIDE_TURN`], else 0 (turning at home is then shorter).
pub fn executed_reach(home: Point, from: Point, to: Point, free_reach: f64) -> f64 {
    if turn_angle(home, from, to) < WIDE_TURN {
        free_reach
    } else {
        0.0
    }
}

/// How one action is executed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Execution {
    /// The executed reach `rho*` (the planner's free reach, or 0 for a wide turn).
    pub reach: f64,
    /// The six waypoints at that reach.
    pub waypoints: [Point; 6],
    /// The motion's length at that reach.
    pub length: f64,
    /// The same motion with full retrieval (`rho = 0`): `2 (d_f + d_t)`.
    pub full_length: f64,
    /// Whether the carried object's centre is inside the shelf at the turn
    /// (`p_m.y + rho* u_f.y > 0`).
    pub turns_inside: bool,
}

impl Execution {
    /// The reach and waypoints as a plan file carries them.
    pub fn motion(&self) -> Motion {
        Motion {
            reach: Some(self.reach),
            waypoints: Some(self.waypoints.to_vec()),
        }
    }
}

/// Written here, above the plan format, which knows nothing of execution.
impl PlanFile {
    /// The plan with each action's execution written beside it (`retrieval_reach` and
    /// `waypoints`; `executions` in the order of the actions).
    pub fn with_executions(mut self, executions: &[Execution]) -> Self {
        for (a, e) in self.actions.iter_mut().zip(executions) {
            a.retrieval_reach = Some(e.reach);
            a.waypoints = Some(e.waypoints.iter().map(|p| [p.x, p.y]).collect());
        }
        self
    }
}

/// The execution of one action at the arrangement `positions`, `angles` (the arrangement
/// before it), with the planner's predicate. A box turns inside the shelf only when the action
/// keeps the rigid grasp ([`TurnCase::grasp_kept`]); otherwise its reach is 0.
pub fn execute_action(
    scene: &Scene,
    positions: &[Point],
    angles: &[f64],
    action: &Action,
) -> Execution {
    let home = scene.home;
    let (from, to) = (action.from, action.to);
    let wide = turn_angle(home, from, to) >= WIDE_TURN;
    let reach = if wide || action.object >= scene.len() {
        0.0
    } else {
        let case = TurnCase {
            scene,
            arrangement: positions,
            angles,
            object: action.object,
            from,
            from_angle: action.from_angle,
            to,
            to_angle: action.to_angle,
        };
        if case.grasp_kept() {
            case.free_reach(Judge::Planner)
        } else {
            0.0
        }
    };
    let waypoints = waypoints(home, from, to, reach);
    Execution {
        reach,
        waypoints,
        length: motion_length(home, from, to, reach),
        full_length: motion_length(home, from, to, 0.0),
        turns_inside: waypoints[2].y > 0.0,
    }
}

/// The execution of every action of a plan, replaying the arrangement from the start: the
/// annotation every planner's plan gets after planning (the planners themselves are untouched).
/// Each action is executed as the judge reads it ([`Action::judged`]: from where the object
/// stands, to its goal exactly when the written `to` lies within `tol` of it). Actions naming
/// an object the scene does not have get reach 0 and do not move anything.
pub fn execute(scene: &Scene, actions: &[Action]) -> Vec<Execution> {
    let mut arrangement = scene.starts.clone();
    let mut angles = scene.start_angles.clone();
    actions
        .iter()
        .map(|a| {
            let a = a.judged(scene, &arrangement, &angles);
            let e = execute_action(scene, &arrangement, &angles, &a);
            if let Some(p) = arrangement.get_mut(a.object) {
                *p = a.to;
            }
            if let Some(p) = angles.get_mut(a.object) {
                *p = a.to_angle;
            }
            e
        })
        .collect()
}

/// Totals of a plan's executions.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExecutionTotals {
    /// Sum of the executed lengths.
    pub executed: f64,
    /// Sum of the full-retrieval lengths.
    pub full_retrieval: f64,
    /// Actions that turn inside the shelf.
    pub turns_inside: usize,
    /// Actions.
    pub actions: usize,
}

/// The totals of `executions`.
pub fn totals(executions: &[Execution]) -> ExecutionTotals {
    ExecutionTotals {
        executed: executions.iter().map(|e| e.length).sum(),
        full_retrieval: executions.iter().map(|e| e.full_length).sum(),
        turns_inside: executions.iter().filter(|e| e.turns_inside).count(),
        actions: executions.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_scenes::paper_floor;

    fn close(a: f64, b: f64, eps: f64) -> bool {
        (a - b).abs() <= eps
    }

    #[test]
    fn distance_to_a_quarter_turn_by_hand() {
        // Home at the origin, L = 5, h = 1, turn from 0 to pi/2.
        let turn = Turn {
            home: Point::new(0.0, 0.0),
            theta_lo: 0.0,
            span: std::f64::consts::FRAC_PI_2,
            half_width: 1.0,
        };
        let r = 26f64.sqrt();
        // On the bisector, beyond the far corners' circle: distance rho_q - sqrt(L^2 + h^2).
        let q = Point::new(10.0, 10.0) * (0.5f64).sqrt() * 0.5 * 2.0;
        assert!(close(turn.distance(q, 5.0), q.length() - r, 1e-12));
        // Inside the sector.
        assert_eq!(turn.distance(Point::new(2.0, 2.0), 5.0), 0.0);
        // Behind the start rectangle (below the x axis): distance to the band y >= -1.
        assert!(close(turn.distance(Point::new(3.0, -3.0), 5.0), 2.0, 1e-12));
        // Beyond the end rectangle's side (x < -1), within its length.
        assert!(close(turn.distance(Point::new(-4.0, 3.0), 5.0), 3.0, 1e-12));
    }

    #[test]
    fn waypoints_and_length_by_hand() {
        let home = Point::new(10.0, -2.0);
        let from = Point::new(10.0, 8.0); // d_f = 10, straight ahead
        let to = Point::new(16.0, 6.0); // d_t = 10, at angle atan2(8, 6)
        let w = waypoints(home, from, to, 5.0);
        assert_eq!(w[0], home);
        assert_eq!(w[5], home);
        assert!(close(w[2].x, 10.0, 1e-12) && close(w[2].y, 3.0, 1e-12));
        assert!(close(w[3].x, 13.0, 1e-12) && close(w[3].y, 2.0, 1e-12));
        let dtheta = std::f64::consts::FRAC_PI_2 - 8f64.atan2(6.0);
        assert!(close(
            motion_length(home, from, to, 5.0),
            40.0 - 5.0 * (2.0 - dtheta),
            1e-12
        ));
        // Retract 5, arc 5 dtheta, extend 5, out and back 10 each.
        assert!(close(
            motion_length(home, from, to, 5.0),
            10.0 + 5.0 + 5.0 * dtheta + 5.0 + 10.0,
            1e-12
        ));
    }

    fn case<'a>(s: &'a Scene, k: usize) -> TurnCase<'a> {
        TurnCase {
            scene: s,
            arrangement: &s.starts,
            angles: &[],
            object: k,
            from: s.starts[k],
            from_angle: 0.0,
            to: s.goals[k],
            to_angle: 0.0,
        }
    }

    #[test]
    fn a_turn_free_at_full_reach() {
        // a turns from (6, 10) to (14, 10); the only other disc is far behind the swept volume
        // (every point of it is within sqrt(13.65^2 + 4) = 13.8 of the home, b is 21.5 away).
        let s = paper_floor(
            r#"{"id": "a", "start": [6.0, 10.0], "goal": [14.0, 10.0]},
               {"id": "b", "start": [18.0, 18.0], "goal": [18.0, 18.0]}"#,
        );
        let c = case(&s, 0);
        let d = 160f64.sqrt();
        assert!(close(c.max_reach(), d, 1e-12));
        assert_eq!(c.free_reach(Judge::Validator), d);
        assert_eq!(c.free_reach(Judge::Planner), d);
        let e = execute(&s, &[Action::new(0, s.starts[0], s.goals[0])]);
        assert_eq!(e[0].reach, d);
        // Out d, in d, the arc d * dtheta: 2 d + d dtheta, dtheta = 2 atan(4 / 12).
        let dtheta = 2.0 * (4.0f64 / 12.0).atan();
        assert!(close(e[0].length, 2.0 * d + d * dtheta, 1e-9));
        assert!(close(e[0].full_length, 4.0 * d, 1e-12));
        assert!(e[0].turns_inside);
    }

    #[test]
    fn a_disc_between_the_tunnels_limits_the_reach() {
        // a turns from (4, 10) to (16, 10) through pi/2, where b stands at (10, 12), 14 from the
        // home, clear of both tunnels (perpendicular distance 84 / sqrt(180) = 6.26 > 3). The
        // far corners of R(theta, rho + 1) sweep the circle of radius sqrt((rho + 1)^2 + 4),
        // and their rays point at b inside the turn, so b's distance to the volume is
        // 14 - sqrt((rho + 1)^2 + 4). It blocks below 1 - tol: the judge's free reach is
        // sqrt((13 + tol)^2 - 4) - 1 = 11.8454...
        let s = paper_floor(
            r#"{"id": "a", "start": [4.0, 10.0], "goal": [16.0, 10.0]},
               {"id": "b", "start": [10.0, 12.0], "goal": [10.0, 12.0]}"#,
        );
        let c = case(&s, 0);
        let by_hand = ((13.0 + TOL) * (13.0 + TOL) - 4.0).sqrt() - 1.0;
        let judge = c.free_reach(Judge::Validator);
        assert!(close(judge, by_hand, 1e-9), "{judge} vs {by_hand}");
        let planner = c.free_reach(Judge::Planner);
        assert!(planner <= by_hand && planner >= by_hand - 1e-3, "{planner}");
        assert!(c.turn_free(planner, Judge::Validator));
        assert!(!c.turn_free(by_hand + 1e-6, Judge::Validator));
        assert!(!c.turn_free(planner, Judge::Planner) || planner + REACH_MARGIN <= by_hand);
        let e = execute(&s, &[Action::new(0, s.starts[0], s.goals[0])]);
        assert_eq!(e[0].reach, planner);
        assert!(e[0].turns_inside);
    }

    /// The one-object scene of the two obstacle cases: a turns from (4, 10) to (16, 10) through
    /// the straight-up direction, with `obstacle` between the two tunnels.
    fn around(obstacle: crate::obstacles::Obstacle) -> Scene {
        let mut s = paper_floor(r#"{"id": "a", "start": [4.0, 10.0], "goal": [16.0, 10.0]}"#);
        s.obstacles.push(obstacle);
        for p in [s.starts[0], s.goals[0]] {
            assert!(s.tunnel_clear_of_obstacles(&s.tunnel(p, 0), TOL));
        }
        s
    }

    fn one_move(s: &Scene) -> [Action; 1] {
        [Action::new(0, s.starts[0], s.goals[0])]
    }

    #[test]
    fn a_disc_obstacle_between_the_tunnels_limits_the_reach() {
        // As the disc b of the case above, now a fixed post: 14 from the home, radius 1, so the
        // judge's free reach is sqrt((13 + tol)^2 - 4) - 1 = 11.8454..., exactly.
        let s = around(crate::obstacles::Obstacle::disc(
            "post",
            Point::new(10.0, 12.0),
            1.0,
        ));
        let c = case(&s, 0);
        let by_hand = ((13.0 + TOL) * (13.0 + TOL) - 4.0).sqrt() - 1.0;
        let judge = c.free_reach(Judge::Validator);
        assert!(close(judge, by_hand, 1e-9), "{judge} vs {by_hand}");
        let planner = c.free_reach(Judge::Planner);
        assert!(planner <= by_hand && planner >= by_hand - 1e-3, "{planner}");
        assert!(c.turn_free(planner, Judge::Validator));
        assert!(!c.turn_free(by_hand + 1e-6, Judge::Validator));
        assert_eq!(
            c.blocking_obstacles(by_hand + 1e-6, Judge::Validator),
            vec![0]
        );
        assert!(c.blocking_obstacles(planner, Judge::Validator).is_empty());
        let e = execute(&s, &one_move(&s));
        assert_eq!(e[0].reach, planner);
        let motions = [e[0].motion()];
        assert!(crate::validate::validate_with_motions(&s, &one_move(&s), &motions).is_ok());
        // Without the post the turn is free at full reach.
        let mut bare = s.clone();
        bare.obstacles.clear();
        assert_eq!(case(&bare, 0).free_reach(Judge::Validator), c.max_reach());
    }

    #[test]
    fn a_box_obstacle_between_the_tunnels_limits_the_reach() {
        // An axis-aligned box [9, 11] x [11, 12], its near edge 13 straight ahead of the home.
        // The far corners of R(theta, L) (radius sqrt(L^2 + 4)) point straight up inside the
        // turn and poke into that edge by sqrt(L^2 + 4) - 13, the penetration depth (the other
        // separating directions need more): the box blocks beyond the same reach as the post,
        // rho = sqrt((13 + tol)^2 - 4) - 1. The judge may miss a depth of up to 2 tol, so its
        // reach lies in [that, sqrt((13 + 2 tol)^2 - 4) - 1].
        let s = around(crate::obstacles::Obstacle::boxed(
            "bracket",
            Point::new(10.0, 11.5),
            [1.0, 0.5],
            0.0,
        ));
        let c = case(&s, 0);
        let at = |depth: f64| ((13.0 + depth) * (13.0 + depth) - 4.0).sqrt() - 1.0;
        let judge = c.free_reach(Judge::Validator);
        assert!(
            judge >= at(TOL) - 1e-9 && judge <= at(2.0 * TOL) + 1e-9,
            "{judge} vs [{}, {}]",
            at(TOL),
            at(2.0 * TOL)
        );
        let planner = c.free_reach(Judge::Planner);
        assert!(planner <= at(TOL) && planner >= at(TOL) - 3e-3, "{planner}");
        assert!(c.turn_free(planner, Judge::Validator));
        assert!(!c.turn_free(at(2.0 * TOL) + 1e-6, Judge::Validator));
        // parry's contact agrees: some rectangle beyond the judge's reach is penetrated deeper
        // than tol, none at the planner's.
        let turn = c.turn();
        let o = &s.obstacles[0];
        let deepest = |rho: f64| {
            (0..=20_000)
                .map(|i| {
                    let theta = turn.theta_lo + turn.span * i as f64 / 20_000.0;
                    let t = turn.rectangle(theta, rho + 1.0);
                    let (shape, pose) = o.parry();
                    let (cuboid, tpose) = crate::obstacles::Rect::of_tunnel(&t).parry();
                    -crate::obstacles::parry_signed_distance(
                        &pose,
                        &shape,
                        &tpose,
                        &parry2d_f64::shape::SharedShape::new(cuboid),
                    )
                })
                .fold(f64::NEG_INFINITY, f64::max)
        };
        assert!(deepest(at(2.0 * TOL) + 1e-6) > TOL);
        assert!(deepest(planner) <= TOL);
        assert!(
            (deepest(at(0.01)) - 0.01).abs() < 1e-5,
            "{}",
            deepest(at(0.01))
        );
        // The judge names the box.
        let e = execute(&s, &one_move(&s));
        assert_eq!(e[0].reach, planner);
        let good = [e[0].motion()];
        assert!(crate::validate::validate_with_motions(&s, &one_move(&s), &good).is_ok());
        let too_far = [Motion {
            reach: Some(12.0),
            waypoints: None,
        }];
        let v = crate::validate::validate_with_motions(&s, &one_move(&s), &too_far)
            .expect_err("the box blocks the turn");
        assert_eq!(v.rule, crate::validate::Rule::RotationBlocked);
        assert_eq!(
            v.message,
            "step 0: turning \"a\" from (4, 10) towards (16, 10) at reach 12 sweeps through \
             obstacle \"bracket\""
        );
        assert_eq!(v.objects, vec![0]);
    }

    #[test]
    fn a_turn_blocked_at_every_reach_but_zero() {
        // a (radius 2) turns through 1.9 rad about pi/2; b (radius 0.2) stands at (10, 0.9),
        // 2.9 straight ahead of the home. Already at rho -> 0 the far corners of R(theta, 2)
        // sweep the circle of radius sqrt(2^2 + 2^2) = 2.828 towards b: distance 0.072 < 0.2.
        // Both tunnels clear b: its perpendicular distance is 2.9 sin(0.95) = 2.35 > 2.2.
        let (sn, cs) = 0.95f64.sin_cos();
        let (fx, fy) = (10.0 - 8.0 * sn, -2.0 + 8.0 * cs);
        let s = paper_floor(&format!(
            r#"{{"id": "a", "radius": 2.0, "start": [{fx}, {fy}], "goal": [{}, {fy}]}},
               {{"id": "b", "radius": 0.2, "start": [10.0, 0.9], "goal": [10.0, 0.9]}}"#,
            20.0 - fx
        ));
        let c = case(&s, 0);
        assert!(close(c.turn().span, 1.9, 1e-12));
        for k in 0..s.len() {
            let t = s.tunnel(s.starts[0], 0);
            assert!(k == 0 || !s.blocks(&t, k, s.starts[k], TOL));
        }
        assert!(c.free_reach(Judge::Validator) < 1e-9);
        assert_eq!(c.free_reach(Judge::Planner), 0.0);
        assert!(!c.turn_free(1e-6, Judge::Validator));
        assert!(c.turn_free(0.0, Judge::Validator));
        let e = execute(&s, &[Action::new(0, s.starts[0], s.goals[0])]);
        assert_eq!(e[0].reach, 0.0);
        assert_eq!(e[0].length, e[0].full_length);
        assert!(!e[0].turns_inside);
    }

    #[test]
    fn a_turn_wider_than_two_radians_is_executed_at_home() {
        // a turns from (2, 3) to (18, 3): 2 atan2(8, 5) = 2.02 rad; nothing else, so the turn is
        // free at full reach, yet the motion is shorter at home.
        let s = paper_floor(r#"{"id": "a", "start": [2.0, 3.0], "goal": [18.0, 3.0]}"#);
        let c = case(&s, 0);
        assert!(close(c.turn().span, 2.0 * 8f64.atan2(5.0), 1e-12));
        assert!(c.turn().span > WIDE_TURN);
        assert_eq!(c.free_reach(Judge::Validator), c.max_reach());
        let e = execute(&s, &[Action::new(0, s.starts[0], s.goals[0])]);
        assert_eq!(e[0].reach, 0.0);
        assert_eq!(e[0].length, e[0].full_length);
        assert!(motion_length(s.home, s.starts[0], s.goals[0], c.max_reach()) > e[0].full_length);
        assert_eq!(e[0].waypoints[2], s.home);
        assert_eq!(e[0].waypoints[3], s.home);
    }
}
