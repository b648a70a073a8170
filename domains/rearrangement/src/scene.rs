//! Instances as data (docs/MODEL.md, *File formats*) and the validated [`Scene`] the rest of the
//! crate uses (docs/MODEL.md, *Scene*).
//!
//! [`Instance`] is the JSON file as it is written: strict (unknown fields are errors).
//! [`Scene::from_instance`] checks every rule of docs/MODEL.md, *Scene* and *File formats*, and
//! names the first field that breaks one.

use serde::{Deserialize, Serialize};

use crate::body::{ANGLE_TOL, Body, ObjectShape, box_supports, same_angle};
use crate::geometry::{Point, TOL, Tunnel, Wall, discs_overlap, inside_floor};
use crate::obstacles::{Obstacle, ObstacleShape, obstacle_blocks_tunnel, obstacle_overlaps_disc};

/// Largest magnitude a number of an instance may have (docs/MODEL.md, *File formats*).
pub const MAX_MAGNITUDE: f64 = 1e6;

/// The floor `[0, width] x [0, depth]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Workspace {
    /// Extent along X (between the side walls).
    pub width: f64,
    /// Extent along Y (from the open front to the back wall).
    pub depth: f64,
}

/// The robot: its home in front of the opening and the width of its tunnels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// The gripper's home `p_m`; must have `y < 0`.
    pub home: [f64; 2],
    /// Width `w` of every tunnel; must be at least the largest object diameter.
    pub path_width: f64,
}

/// One object of an instance file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Unique, non-empty label.
    pub id: String,
    /// Centre in the start arrangement.
    pub start: [f64; 2],
    /// Centre in the goal arrangement.
    pub goal: [f64; 2],
    /// Radius of this object; overrides [`Instance::object_radius`] (discs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// `"disc"` (the default) or `"box"` (docs/MODEL.md, *Movable boxes*).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<String>,
    /// Half extents of a box along its own axes (boxes only, required there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_extents: Option<[f64; 2]>,
    /// Angle of a box at its start, radians counter-clockwise (boxes only, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_angle: Option<f64>,
    /// Angle of a box at its goal, radians counter-clockwise (boxes only, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_angle: Option<f64>,
}

/// One static obstacle of an instance file (docs/MODEL.md, *Static obstacles*): a disc
/// (`radius`) or an oriented box (`half_extents`, optional `angle` in radians, counter-clockwise,
/// default 0). Fields that do not belong to the shape are errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Unique, non-empty label (unique among the objects' ids too).
    pub id: String,
    /// `"disc"` or `"box"`.
    pub shape: String,
    /// Centre of the disc or of the box.
    pub center: [f64; 2],
    /// Radius of a disc.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Half extents of a box along its own axes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_extents: Option<[f64; 2]>,
    /// Rotation of a box in radians, counter-clockwise (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<f64>,
}

/// An instance file (docs/MODEL.md, *File formats*), exactly as serialised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instance {
    /// The floor.
    pub workspace: Workspace,
    /// The robot.
    pub robot: Robot,
    /// Radius of every object that does not carry its own.
    pub object_radius: f64,
    /// The objects, in file order.
    pub objects: Vec<ObjectSpec>,
    /// Static obstacles (optional; omitted when empty).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSpec>,
    /// Whether tunnels and turns are checked against the side and back walls (optional, default
    /// `false`, as in the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check_walls: Option<bool>,
    /// Height of the objects in the 3D simulation (optional; default three times the largest
    /// radius). The plane model does not use it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object_height: Option<f64>,
    /// Height of the shelf's ceiling in the 3D simulation (optional; default five times the
    /// largest radius; must exceed the object height). The plane model does not use it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shelf_height: Option<f64>,
}

/// Why an instance is bad input: the field (a JSON path such as `objects[2].start`) and the
/// problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {problem}")]
pub struct SceneError {
    /// JSON path of the offending field (`""` for the document itself).
    pub field: String,
    /// What is wrong with it.
    pub problem: String,
}

impl SceneError {
    /// A new error for `field`.
    pub fn new(field: impl Into<String>, problem: impl Into<String>) -> Self {
        SceneError {
            field: field.into(),
            problem: problem.into(),
        }
    }
}

/// Parses JSON text into `T`, naming the JSON path of the first offending field.
pub(crate) fn parse_json<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, SceneError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { String::new() } else { path };
        SceneError::new(field, e.into_inner().to_string())
    })
}

/// Reads `T` from a JSON value already in memory (a Python dict, say), naming the JSON path of
/// the first offending field. The problems read as those of [`parse_json`], without the line and
/// column that only text has.
pub(crate) fn parse_value<T: serde::de::DeserializeOwned>(
    value: serde_json::Value,
) -> Result<T, SceneError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { String::new() } else { path };
        SceneError::new(field, e.into_inner().to_string())
    })
}

impl Instance {
    /// Parses an instance from JSON text, naming the path of the first offending field.
    pub fn from_json(text: &str) -> Result<Instance, SceneError> {
        parse_json(text)
    }

    /// Reads an instance from a JSON value, naming the path of the first offending field.
    pub fn from_value(value: serde_json::Value) -> Result<Instance, SceneError> {
        parse_value(value)
    }

    /// Serialises the instance as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("an instance always serialises")
    }
}

/// A checked scene: the floor, the robot, and per-object radius, start and goal. Objects are
/// addressed by their index in the instance file.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Floor width (X).
    pub width: f64,
    /// Floor depth (Y).
    pub depth: f64,
    /// The robot's home `p_m`.
    pub home: Point,
    /// Tunnel width `w`.
    pub path_width: f64,
    /// Object labels.
    pub ids: Vec<String>,
    /// Object radii; for a box its circumradius `hypot(a, b)`, a bound only (the circumscribed
    /// disc), never its shape.
    pub radii: Vec<f64>,
    /// Object shapes (docs/MODEL.md, *Movable boxes*).
    pub shapes: Vec<ObjectShape>,
    /// Start angles (0 for discs).
    pub start_angles: Vec<f64>,
    /// Goal angles (0 for discs).
    pub goal_angles: Vec<f64>,
    /// Start centres.
    pub starts: Vec<Point>,
    /// Goal centres.
    pub goals: Vec<Point>,
    /// Whether tunnels and turns are also checked against the side and back walls (the
    /// instance's `check_walls`; off by default, as in the paper).
    pub check_walls: bool,
    /// Static obstacles (docs/MODEL.md, *Static obstacles*); usually empty.
    pub obstacles: Vec<Obstacle>,
    /// The instance's `object_height` and `shelf_height` as written (the 3D simulation's; the
    /// plane model ignores them), kept so that [`Scene::to_instance`] writes them back.
    pub heights: Heights,
}

/// The optional heights of an instance (docs/MODEL.md, *Simulation*), in scene units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Heights {
    /// `object_height`, when given.
    pub object: Option<f64>,
    /// `shelf_height`, when given.
    pub shelf: Option<f64>,
}

fn check_number(field: &str, v: f64) -> Result<(), SceneError> {
    if !v.is_finite() {
        return Err(SceneError::new(field, "must be a finite number"));
    }
    if v.abs() > MAX_MAGNITUDE {
        return Err(SceneError::new(
            field,
            format!("{v} is out of range (magnitude above {MAX_MAGNITUDE})"),
        ));
    }
    Ok(())
}

fn check_size(field: &str, v: f64) -> Result<(), SceneError> {
    check_number(field, v)?;
    if v <= 0.0 {
        return Err(SceneError::new(field, format!("must be positive, got {v}")));
    }
    Ok(())
}

fn check_point(field: &str, p: [f64; 2]) -> Result<Point, SceneError> {
    check_number(&format!("{field}[0]"), p[0])?;
    check_number(&format!("{field}[1]"), p[1])?;
    Ok(Point::new(p[0], p[1]))
}

impl Scene {
    /// Checks an instance against docs/MODEL.md, *Scene* and *File formats*.
    pub fn from_instance(inst: &Instance) -> Result<Scene, SceneError> {
        check_size("workspace.width", inst.workspace.width)?;
        check_size("workspace.depth", inst.workspace.depth)?;
        let home = check_point("robot.home", inst.robot.home)?;
        if home.y >= 0.0 {
            return Err(SceneError::new(
                "robot.home",
                format!(
                    "the home must be in front of the opening (y < 0), got y = {}",
                    home.y
                ),
            ));
        }
        check_size("robot.path_width", inst.robot.path_width)?;
        check_size("object_radius", inst.object_radius)?;
        let n = inst.objects.len();
        let mut scene = Scene {
            width: inst.workspace.width,
            depth: inst.workspace.depth,
            home,
            path_width: inst.robot.path_width,
            ids: Vec::with_capacity(n),
            radii: Vec::with_capacity(n),
            shapes: Vec::with_capacity(n),
            start_angles: Vec::with_capacity(n),
            goal_angles: Vec::with_capacity(n),
            starts: Vec::with_capacity(n),
            goals: Vec::with_capacity(n),
            check_walls: inst.check_walls.unwrap_or(false),
            obstacles: Vec::new(),
            heights: Heights::default(),
        };
        let mut seen = std::collections::HashMap::new();
        for (i, o) in inst.objects.iter().enumerate() {
            let f = format!("objects[{i}]");
            if o.id.is_empty() {
                return Err(SceneError::new(format!("{f}.id"), "must not be empty"));
            }
            if let Some(j) = seen.insert(o.id.as_str(), i) {
                return Err(SceneError::new(
                    format!("{f}.id"),
                    format!("duplicate id {:?} (also objects[{j}])", o.id),
                ));
            }
            let (shape, r, start_angle, goal_angle) =
                check_object_shape(&f, o, inst.object_radius)?;
            let start = check_point(&format!("{f}.start"), o.start)?;
            let goal = check_point(&format!("{f}.goal"), o.goal)?;
            scene.ids.push(o.id.clone());
            scene.radii.push(r);
            scene.shapes.push(shape);
            scene.start_angles.push(start_angle);
            scene.goal_angles.push(goal_angle);
            scene.starts.push(start);
            scene.goals.push(goal);
        }
        // The path width rule concerns discs only: a box wider than the arm widens its own
        // tunnel (docs/MODEL.md, *Movable boxes*).
        let r_max = (0..n)
            .filter(|&i| !scene.is_box(i))
            .map(|i| scene.radii[i])
            .fold(0.0, f64::max);
        if scene.path_width < 2.0 * r_max - TOL {
            return Err(SceneError::new(
                "robot.path_width",
                format!(
                    "{} is below the largest object diameter {}",
                    scene.path_width,
                    2.0 * r_max
                ),
            ));
        }
        for (name, pts, angles) in [
            ("start", &scene.starts, &scene.start_angles),
            ("goal", &scene.goals, &scene.goal_angles),
        ] {
            for i in 0..n {
                if scene.is_box(i) {
                    check_box_pose(&scene, name, pts, angles, i)?;
                } else if !inside_floor(pts[i], scene.radii[i], scene.width, scene.depth, TOL) {
                    return Err(SceneError::new(
                        format!("objects[{i}].{name}"),
                        format!(
                            "disc of radius {} at ({}, {}) is not inside the floor [0, {}] x [0, {}]",
                            scene.radii[i], pts[i].x, pts[i].y, scene.width, scene.depth
                        ),
                    ));
                }
                for j in 0..i {
                    if scene.overlap_at(i, pts[i], angles[i], j, pts[j], angles[j], TOL) {
                        return Err(SceneError::new(
                            format!("objects[{i}].{name}"),
                            format!("overlaps the {name} of objects[{j}] ({:?})", scene.ids[j]),
                        ));
                    }
                }
            }
        }
        scene.obstacles = check_obstacles(inst, &scene, &seen)?;
        let r_all = scene.radii.iter().copied().fold(0.0, f64::max);
        scene.heights = check_heights(inst, r_all)?;
        scene.snap_starts_to_goals();
        Ok(scene)
    }

    /// Parses and checks an instance from JSON text.
    pub fn from_json(text: &str) -> Result<Scene, SceneError> {
        Scene::from_instance(&Instance::from_json(text)?)
    }

    /// The instance this scene was made from (radii written per object only where they differ
    /// from the most common radius).
    pub fn to_instance(&self) -> Instance {
        // The most common radius of a disc: the first disc's (a box's circumradius is no radius).
        let base = (0..self.len())
            .find(|&i| !self.is_box(i))
            .or(if self.is_empty() { None } else { Some(0) })
            .map_or(1.0, |i| self.radii[i]);
        Instance {
            workspace: Workspace {
                width: self.width,
                depth: self.depth,
            },
            robot: Robot {
                home: [self.home.x, self.home.y],
                path_width: self.path_width,
            },
            object_radius: base,
            objects: (0..self.len())
                .map(|i| match self.shapes[i] {
                    ObjectShape::Disc => ObjectSpec {
                        id: self.ids[i].clone(),
                        start: [self.starts[i].x, self.starts[i].y],
                        goal: [self.goals[i].x, self.goals[i].y],
                        radius: (self.radii[i] != base).then_some(self.radii[i]),
                        shape: None,
                        half_extents: None,
                        start_angle: None,
                        goal_angle: None,
                    },
                    ObjectShape::Box { half_extents } => ObjectSpec {
                        id: self.ids[i].clone(),
                        start: [self.starts[i].x, self.starts[i].y],
                        goal: [self.goals[i].x, self.goals[i].y],
                        radius: None,
                        shape: Some("box".to_string()),
                        half_extents: Some(half_extents),
                        start_angle: Some(self.start_angles[i]),
                        goal_angle: Some(self.goal_angles[i]),
                    },
                })
                .collect(),
            obstacles: self.obstacles.iter().map(obstacle_spec).collect(),
            check_walls: self.check_walls.then_some(true),
            object_height: self.heights.object,
            shelf_height: self.heights.shelf,
        }
    }

    /// Number of objects.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether the scene has no objects.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Index of the object labelled `id`.
    pub fn index_of(&self, id: &str) -> Option<usize> {
        self.ids.iter().position(|x| x == id)
    }

    /// The tunnel `T(p)` for reaching `p` with object `i` (docs/MODEL.md, *Tunnels and
    /// tolerances*).
    pub fn tunnel(&self, p: Point, i: usize) -> Tunnel {
        Tunnel::new(self.home, p, self.radii[i], self.path_width)
    }

    /// Whether the disc of object `i` at `p` lies inside the floor (within `tol`).
    pub fn inside(&self, i: usize, p: Point, tol: f64) -> bool {
        inside_floor(p, self.radii[i], self.width, self.depth, tol)
    }

    /// Whether the tunnel may be used at all: always, unless [`Scene::check_walls`] is on and the
    /// tunnel crosses a side or the back wall.
    pub fn tunnel_clear_of_walls(&self, t: &Tunnel, tol: f64) -> bool {
        self.wall_crossed(t, tol).is_none()
    }

    /// The wall that the tunnel crosses by more than `tol` when [`Scene::check_walls`] is on
    /// (`None` when it is off or the tunnel is clear).
    pub fn wall_crossed(&self, t: &Tunnel, tol: f64) -> Option<Wall> {
        if self.check_walls {
            t.wall_crossed(self.width, self.depth, tol)
        } else {
            None
        }
    }

    /// Whether disc `j` at `q` blocks the tunnel `t` (docs/MODEL.md, *Tunnels and tolerances*;
    /// tolerance `tol`).
    pub fn blocks(&self, t: &Tunnel, j: usize, q: Point, tol: f64) -> bool {
        t.blocked_by(q, self.radii[j], tol)
    }

    /// Objects of `arrangement` (other than `except`) that block tunnel `t`.
    pub fn blockers<'a>(
        &'a self,
        t: &'a Tunnel,
        arrangement: &'a [Point],
        except: Option<usize>,
        tol: f64,
    ) -> impl Iterator<Item = usize> + 'a {
        arrangement
            .iter()
            .enumerate()
            .filter(move |&(j, &q)| Some(j) != except && t.blocked_by(q, self.radii[j], tol))
            .map(|(j, _)| j)
    }

    /// Whether object `i` is a box.
    #[inline]
    pub fn is_box(&self, i: usize) -> bool {
        matches!(self.shapes.get(i), Some(ObjectShape::Box { .. }))
    }

    /// Whether the scene has a box.
    pub fn has_boxes(&self) -> bool {
        self.shapes
            .iter()
            .any(|s| matches!(s, ObjectShape::Box { .. }))
    }

    /// Object `i`'s shape at centre `p` and angle `angle` (a disc ignores the angle).
    #[inline]
    pub fn body(&self, i: usize, p: Point, angle: f64) -> Body {
        match self.shapes.get(i) {
            Some(ObjectShape::Box { half_extents }) => Body::boxed(p, *half_extents, angle),
            _ => Body::disc(p, self.radii[i]),
        }
    }

    /// The tunnel for reaching `p` with object `i` at angle `angle` (docs/MODEL.md, *Movable
    /// boxes*): for a disc exactly [`Scene::tunnel`]; for a box of supports `(e_perp, e_par)`
    /// ([`box_supports`]) along the tunnel's direction, length `|p - p_m| + e_par` and half width
    /// `max(w/2, e_perp)`.
    #[inline]
    pub fn tunnel_at(&self, i: usize, p: Point, angle: f64) -> Tunnel {
        match self.shapes.get(i) {
            Some(ObjectShape::Box { half_extents }) => {
                let d = p - self.home;
                // The direction angle as the tunnel has it (along +Y for a target at the home).
                let theta = if d.length_squared() > 0.0 {
                    d.y.atan2(d.x)
                } else {
                    std::f64::consts::FRAC_PI_2
                };
                let (e_perp, e_par) = box_supports(*half_extents, angle, theta);
                Tunnel::posed(self.home, p, e_perp, e_par, self.path_width)
            }
            _ => self.tunnel(p, i),
        }
    }

    /// Whether object `j` at `q` with angle `angle_j` blocks the tunnel `t` (tolerance `tol`):
    /// for a disc exactly [`Scene::blocks`].
    #[inline]
    pub fn blocks_at(&self, t: &Tunnel, j: usize, q: Point, angle_j: f64, tol: f64) -> bool {
        if self.is_box(j) {
            self.body(j, q, angle_j).blocks_tunnel(t, tol)
        } else {
            t.blocked_by(q, self.radii[j], tol)
        }
    }

    /// Objects of the arrangement `positions`, `angles` (other than `except`) that block tunnel
    /// `t`: [`Scene::blockers`] with poses.
    pub fn blockers_at<'a>(
        &'a self,
        t: &'a Tunnel,
        positions: &'a [Point],
        angles: &'a [f64],
        except: Option<usize>,
        tol: f64,
    ) -> impl Iterator<Item = usize> + 'a {
        positions
            .iter()
            .enumerate()
            .filter(move |&(j, &q)| {
                Some(j) != except
                    && self.blocks_at(t, j, q, angles.get(j).copied().unwrap_or(0.0), tol)
            })
            .map(|(j, _)| j)
    }

    /// Whether object `i` at pose `(p, a)` and object `j` at pose `(q, b)` overlap deeper than
    /// `tol`: for two discs exactly [`discs_overlap`].
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn overlap_at(
        &self,
        i: usize,
        p: Point,
        a: f64,
        j: usize,
        q: Point,
        b: f64,
        tol: f64,
    ) -> bool {
        if !self.is_box(i) && !self.is_box(j) {
            discs_overlap(p, self.radii[i], q, self.radii[j], tol)
        } else {
            self.body(i, p, a).overlaps(&self.body(j, q, b), tol)
        }
    }

    /// Whether object `i` at pose `(p, a)` lies inside the floor (within `tol`): for a disc
    /// exactly [`Scene::inside`].
    #[inline]
    pub fn inside_at(&self, i: usize, p: Point, a: f64, tol: f64) -> bool {
        if self.is_box(i) {
            self.body(i, p, a).inside_floor(self.width, self.depth, tol)
        } else {
            self.inside(i, p, tol)
        }
    }

    /// The first obstacle (by index) that object `i` at pose `(p, a)` overlaps: for a disc
    /// exactly [`Scene::obstacle_overlapping`].
    pub fn obstacle_overlapping_at(&self, i: usize, p: Point, a: f64, tol: f64) -> Option<usize> {
        if self.is_box(i) {
            let b = self.body(i, p, a);
            self.obstacles
                .iter()
                .position(|o| b.overlaps_obstacle(o, tol))
        } else {
            self.obstacle_overlapping(p, self.radii[i], tol)
        }
    }
}

impl Scene {
    /// Puts every object whose start lies within [`TOL`] of its goal exactly at its goal
    /// (docs/MODEL.md, *Tunnels and tolerances*: the tolerance gives no shortcut): such an
    /// object is at its goal from the start, and it stands there, in everyone's way, not at the
    /// written start. [`Scene::from_instance`] does it on loading; code that builds a scene by
    /// hand calls it too (the generator does).
    pub fn snap_starts_to_goals(&mut self) {
        for i in 0..self.starts.len() {
            if !self.is_box(i) {
                if crate::geometry::same_position(self.starts[i], self.goals[i], TOL) {
                    self.starts[i] = self.goals[i];
                }
            } else if self.at_goal_pose(i, self.starts[i], self.start_angles[i]) {
                // A box's pose snaps as a whole: position and angle.
                self.starts[i] = self.goals[i];
                self.start_angles[i] = self.goal_angles[i];
            }
        }
    }

    /// The angle object `i` has when an action places it at angle `angle`: its goal angle exactly
    /// when `angle` is the same within [`ANGLE_TOL`] ([`same_angle`], modulo the box's symmetry),
    /// else `angle`. A disc has no angle: always its goal angle, 0.
    pub fn placed_angle(&self, i: usize, angle: f64) -> f64 {
        match self.shapes.get(i) {
            Some(ObjectShape::Box { half_extents }) => {
                if same_angle(angle, self.goal_angles[i], *half_extents, ANGLE_TOL) {
                    self.goal_angles[i]
                } else {
                    angle
                }
            }
            _ => self.goal_angles.get(i).copied().unwrap_or(0.0),
        }
    }

    /// Whether object `i` at `p` with angle `a` stands at its goal pose: the position within
    /// [`TOL`] and, for a box, the angle within [`ANGLE_TOL`] modulo its symmetry.
    pub fn at_goal_pose(&self, i: usize, p: Point, a: f64) -> bool {
        crate::geometry::same_position(p, self.goals[i], TOL)
            && match self.shapes.get(i) {
                Some(ObjectShape::Box { half_extents }) => {
                    same_angle(a, self.goal_angles[i], *half_extents, ANGLE_TOL)
                }
                _ => true,
            }
    }

    /// Where object `i` stands when an action places it at `p`: its goal exactly when `p` lies
    /// within [`TOL`] of it, else `p` (docs/MODEL.md, *Actions and plans*).
    pub fn placed(&self, i: usize, p: Point) -> Point {
        if crate::geometry::same_position(p, self.goals[i], TOL) {
            self.goals[i]
        } else {
            p
        }
    }
}

/// The shape of object `f` (a JSON path such as `objects[2]`), its radius (a box's circumradius)
/// and its start and goal angles, with every field checked against its shape (docs/MODEL.md,
/// *Movable boxes*): `radius` is a disc's, `half_extents`, `start_angle` and `goal_angle` a box's.
fn check_object_shape(
    f: &str,
    o: &ObjectSpec,
    default_radius: f64,
) -> Result<(ObjectShape, f64, f64, f64), SceneError> {
    let not_of = |field: &str, shape: &str| {
        SceneError::new(
            format!("{f}.{field}"),
            format!("not a field of a {shape} (see the object's shape)"),
        )
    };
    match o.shape.as_deref().unwrap_or("disc") {
        "disc" => {
            if o.half_extents.is_some() {
                return Err(not_of("half_extents", "disc"));
            }
            if o.start_angle.is_some() {
                return Err(not_of("start_angle", "disc"));
            }
            if o.goal_angle.is_some() {
                return Err(not_of("goal_angle", "disc"));
            }
            let r = match o.radius {
                Some(r) => {
                    check_size(&format!("{f}.radius"), r)?;
                    r
                }
                None => default_radius,
            };
            Ok((ObjectShape::Disc, r, 0.0, 0.0))
        }
        "box" => {
            if o.radius.is_some() {
                return Err(not_of("radius", "box"));
            }
            let Some(half) = o.half_extents else {
                return Err(SceneError::new(
                    format!("{f}.half_extents"),
                    "missing field (a box needs half_extents)",
                ));
            };
            check_size(&format!("{f}.half_extents[0]"), half[0])?;
            check_size(&format!("{f}.half_extents[1]"), half[1])?;
            let start_angle = o.start_angle.unwrap_or(0.0);
            check_number(&format!("{f}.start_angle"), start_angle)?;
            let goal_angle = o.goal_angle.unwrap_or(0.0);
            check_number(&format!("{f}.goal_angle"), goal_angle)?;
            Ok((
                ObjectShape::Box { half_extents: half },
                half[0].hypot(half[1]),
                start_angle,
                goal_angle,
            ))
        }
        other => Err(SceneError::new(
            format!("{f}.shape"),
            format!("unknown shape {other:?} (expected \"disc\" or \"box\")"),
        )),
    }
}

/// Checks that box `i` at its `name` pose (`"start"` or `"goal"`) lies inside the floor (its four
/// corners within `tol`).
fn check_box_pose(
    scene: &Scene,
    name: &str,
    pts: &[Point],
    angles: &[f64],
    i: usize,
) -> Result<(), SceneError> {
    if !scene.inside_at(i, pts[i], angles[i], TOL) {
        return Err(SceneError::new(
            format!("objects[{i}].{name}"),
            format!(
                "box at ({}, {}) with angle {} is not inside the floor [0, {}] x [0, {}]",
                pts[i].x, pts[i].y, angles[i], scene.width, scene.depth
            ),
        ));
    }
    Ok(())
}

/// Checks the optional heights of the simulation (docs/MODEL.md, *Simulation*): positive, and
/// the shelf (given or by default `5 r_max`) higher than the objects (given or `3 r_max`).
fn check_heights(inst: &Instance, r_max: f64) -> Result<Heights, SceneError> {
    if let Some(h) = inst.object_height {
        check_size("object_height", h)?;
    }
    if let Some(h) = inst.shelf_height {
        check_size("shelf_height", h)?;
    }
    // Without objects the defaults follow `object_radius`.
    let r_max = if inst.objects.is_empty() {
        inst.object_radius
    } else {
        r_max
    };
    let object = inst.object_height.unwrap_or(3.0 * r_max);
    let shelf = inst.shelf_height.unwrap_or(5.0 * r_max);
    if (inst.object_height.is_some() || inst.shelf_height.is_some()) && shelf <= object {
        let field = if inst.shelf_height.is_some() {
            "shelf_height"
        } else {
            "object_height"
        };
        return Err(SceneError::new(
            field,
            format!("the shelf height {shelf} must exceed the object height {object}"),
        ));
    }
    Ok(Heights {
        object: inst.object_height,
        shelf: inst.shelf_height,
    })
}

/// The file form of an obstacle.
fn obstacle_spec(o: &Obstacle) -> ObstacleSpec {
    let (radius, half_extents, angle) = match o.shape() {
        ObstacleShape::Disc { radius } => (Some(radius), None, None),
        ObstacleShape::Box {
            half_extents,
            angle,
        } => (None, Some(half_extents), (angle != 0.0).then_some(angle)),
    };
    ObstacleSpec {
        id: o.id.clone(),
        shape: o.shape_name().to_string(),
        center: [o.center.x, o.center.y],
        radius,
        half_extents,
        angle,
    }
}

/// Checks the obstacles of an instance against the objects already checked in `scene`
/// (docs/MODEL.md, *Static obstacles*): ids, shapes and sizes, inside the floor, overlapping no
/// start and no goal (obstacles may overlap each other).
fn check_obstacles(
    inst: &Instance,
    scene: &Scene,
    object_ids: &std::collections::HashMap<&str, usize>,
) -> Result<Vec<Obstacle>, SceneError> {
    let mut out: Vec<Obstacle> = Vec::with_capacity(inst.obstacles.len());
    let mut seen = std::collections::HashMap::new();
    for (i, o) in inst.obstacles.iter().enumerate() {
        let f = format!("obstacles[{i}]");
        if o.id.is_empty() {
            return Err(SceneError::new(format!("{f}.id"), "must not be empty"));
        }
        if let Some(j) = object_ids.get(o.id.as_str()) {
            return Err(SceneError::new(
                format!("{f}.id"),
                format!("duplicate id {:?} (also objects[{j}])", o.id),
            ));
        }
        if let Some(j) = seen.insert(o.id.as_str(), i) {
            return Err(SceneError::new(
                format!("{f}.id"),
                format!("duplicate id {:?} (also obstacles[{j}])", o.id),
            ));
        }
        let center = check_point(&format!("{f}.center"), o.center)?;
        let not_of = |field: &str, shape: &str| {
            SceneError::new(
                format!("{f}.{field}"),
                format!("unknown field for a {shape} obstacle"),
            )
        };
        let shape = match o.shape.as_str() {
            "disc" => {
                if o.half_extents.is_some() {
                    return Err(not_of("half_extents", "disc"));
                }
                if o.angle.is_some() {
                    return Err(not_of("angle", "disc"));
                }
                let Some(radius) = o.radius else {
                    return Err(SceneError::new(
                        format!("{f}.radius"),
                        "missing field (a disc obstacle needs a radius)",
                    ));
                };
                check_size(&format!("{f}.radius"), radius)?;
                ObstacleShape::Disc { radius }
            }
            "box" => {
                if o.radius.is_some() {
                    return Err(not_of("radius", "box"));
                }
                let Some(half_extents) = o.half_extents else {
                    return Err(SceneError::new(
                        format!("{f}.half_extents"),
                        "missing field (a box obstacle needs half_extents)",
                    ));
                };
                check_size(&format!("{f}.half_extents[0]"), half_extents[0])?;
                check_size(&format!("{f}.half_extents[1]"), half_extents[1])?;
                let angle = o.angle.unwrap_or(0.0);
                check_number(&format!("{f}.angle"), angle)?;
                ObstacleShape::Box {
                    half_extents,
                    angle,
                }
            }
            other => {
                return Err(SceneError::new(
                    format!("{f}.shape"),
                    format!("unknown shape {other:?} (expected \"disc\" or \"box\")"),
                ));
            }
        };
        let ob = Obstacle::new(o.id.clone(), center, shape);
        if !ob.inside_floor(scene.width, scene.depth, TOL) {
            return Err(SceneError::new(
                format!("{f}.center"),
                format!(
                    "the {} at ({}, {}) is not inside the floor [0, {}] x [0, {}]",
                    ob.shape_name(),
                    center.x,
                    center.y,
                    scene.width,
                    scene.depth
                ),
            ));
        }
        for (name, pts) in [("start", &scene.starts), ("goal", &scene.goals)] {
            let angles = if name == "start" {
                &scene.start_angles
            } else {
                &scene.goal_angles
            };
            if let Some(j) = (0..scene.len())
                .find(|&j| scene.body(j, pts[j], angles[j]).overlaps_obstacle(&ob, TOL))
            {
                return Err(SceneError::new(
                    format!("{f}.center"),
                    format!(
                        "the {} overlaps the {name} of objects[{j}] ({:?})",
                        ob.shape_name(),
                        scene.ids[j]
                    ),
                ));
            }
        }
        // Obstacles may overlap each other (a fixture made of several shapes): each is judged
        // on its own wherever obstacles are checked.
        out.push(ob);
    }
    Ok(out)
}

impl Scene {
    /// The static obstacles (docs/MODEL.md, *Static obstacles*).
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Whether no obstacle blocks the tunnel `t` (tolerance `tol`); `true` at once when the
    /// scene has none.
    #[inline]
    pub fn tunnel_clear_of_obstacles(&self, t: &Tunnel, tol: f64) -> bool {
        self.obstacles.is_empty() || self.obstacle_blocking(t, tol).is_none()
    }

    /// Whether a disc of radius `r` at `p` overlaps no obstacle (tolerance `tol`); `true` at
    /// once when the scene has none.
    #[inline]
    pub fn disc_clear_of_obstacles(&self, p: Point, r: f64, tol: f64) -> bool {
        self.obstacles.is_empty() || self.obstacle_overlapping(p, r, tol).is_none()
    }

    /// The first obstacle (by index) that blocks tunnel `t`.
    pub fn obstacle_blocking(&self, t: &Tunnel, tol: f64) -> Option<usize> {
        self.obstacles
            .iter()
            .position(|o| obstacle_blocks_tunnel(o, t, tol))
    }

    /// The first obstacle (by index) that a disc of radius `r` at `p` overlaps.
    pub fn obstacle_overlapping(&self, p: Point, r: f64, tol: f64) -> Option<usize> {
        self.obstacles
            .iter()
            .position(|o| obstacle_overlaps_disc(o, p, r, tol))
    }

    /// What never moves and blocks the tunnel `t` (tolerance [`TOL`]): the first obstacle (by
    /// index) that does, else the wall it crosses when the scene checks walls.
    pub fn static_blocker(&self, t: &Tunnel) -> Option<StaticBlocker> {
        if let Some(k) = self.obstacle_blocking(t, TOL) {
            return Some(StaticBlocker::Obstacle(k));
        }
        self.wall_crossed(t, TOL).map(StaticBlocker::Wall)
    }

    /// How a reason names a static blocker: `obstacle "post"` or `the left wall`.
    pub fn describe_static(&self, b: StaticBlocker) -> String {
        match b {
            StaticBlocker::Obstacle(k) => format!("obstacle {:?}", self.obstacles[k].id),
            StaticBlocker::Wall(w) => w.to_string(),
        }
    }

    /// The objects that can never move (docs/MODEL.md, *Static obstacles*): an object at its
    /// goal whose tunnel an obstacle, a checked wall, or an object that can never move blocks;
    /// found by applying the rule until nothing changes. For each, what blocks it first: a
    /// static blocker (`Err`) or an object (`Ok(j)`). Empty when the scene has no obstacles and
    /// does not check walls.
    pub fn immovable_objects(&self) -> Vec<Option<Result<usize, StaticBlocker>>> {
        let n = self.len();
        let mut stuck: Vec<Option<Result<usize, StaticBlocker>>> = vec![None; n];
        if self.obstacles.is_empty() && !self.check_walls {
            return stuck;
        }
        let at_goal: Vec<bool> = (0..n)
            .map(|i| self.at_goal_pose(i, self.starts[i], self.start_angles[i]))
            .collect();
        let mut changed = true;
        while changed {
            changed = false;
            for i in 0..n {
                if !at_goal[i] || stuck[i].is_some() {
                    continue;
                }
                let t = self.tunnel_at(i, self.starts[i], self.start_angles[i]);
                let by = match self.static_blocker(&t) {
                    Some(b) => Some(Err(b)),
                    None => (0..n)
                        .find(|&j| {
                            j != i
                                && stuck[j].is_some()
                                && self.blocks_at(&t, j, self.starts[j], self.start_angles[j], TOL)
                        })
                        .map(Ok),
                };
                if by.is_some() {
                    stuck[i] = by;
                    changed = true;
                }
            }
        }
        stuck
    }

    /// Why no plan can exist because of the obstacles or the checked walls, or `None`
    /// (docs/MODEL.md, *Static obstacles*): an object away from its goal whose picking tunnel at
    /// its start or placing tunnel at its goal an obstacle or a checked wall blocks, or an
    /// object that can never move (see [`Scene::immovable_objects`]) blocks. The reason names
    /// the object and what blocks it. Cheap, and `None` at once without obstacles and wall
    /// checks: every planner calls it before planning.
    pub fn obstacle_infeasibility(&self) -> Option<String> {
        if self.obstacles.is_empty() && !self.check_walls {
            return None;
        }
        let stuck = self.immovable_objects();
        // "object "b", which stands at its goal and can never move: its tunnel is blocked by
        // object "c", whose tunnel is blocked by obstacle "post"".
        let describe = |j: usize| -> String {
            let mut s = format!(
                "object {:?}, which stands at its goal and can never move: its tunnel is blocked by",
                self.ids[j]
            );
            let mut j = j;
            for _ in 0..self.len() {
                match stuck[j] {
                    Some(Ok(next)) => {
                        s.push_str(&format!(
                            " object {:?}, whose tunnel is blocked by",
                            self.ids[next]
                        ));
                        j = next;
                    }
                    Some(Err(b)) => {
                        s.push(' ');
                        s.push_str(&self.describe_static(b));
                        break;
                    }
                    None => break,
                }
            }
            s
        };
        for i in 0..self.len() {
            if stuck[i].is_some() || self.at_goal_pose(i, self.starts[i], self.start_angles[i]) {
                continue;
            }
            for (what, p, a) in [
                (
                    "can never be picked: its picking tunnel at its start",
                    self.starts[i],
                    self.start_angles[i],
                ),
                (
                    "can never reach its goal: its placing tunnel at its goal",
                    self.goals[i],
                    self.goal_angles[i],
                ),
            ] {
                let t = self.tunnel_at(i, p, a);
                if let Some(b) = self.static_blocker(&t) {
                    let verb = match b {
                        StaticBlocker::Obstacle(_) => "is blocked by",
                        StaticBlocker::Wall(_) => "crosses",
                    };
                    return Some(format!(
                        "object {:?} {what} ({}, {}) {verb} {}",
                        self.ids[i],
                        p.x,
                        p.y,
                        self.describe_static(b)
                    ));
                }
                if let Some(j) = (0..self.len()).find(|&j| {
                    j != i
                        && stuck[j].is_some()
                        && self.blocks_at(&t, j, self.starts[j], self.start_angles[j], TOL)
                }) {
                    return Some(format!(
                        "object {:?} {what} ({}, {}) is blocked by {}",
                        self.ids[i],
                        p.x,
                        p.y,
                        describe(j)
                    ));
                }
            }
        }
        None
    }
}

/// Something that never moves and may block a tunnel: a static obstacle (by index) or a wall
/// the scene checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StaticBlocker {
    /// The obstacle of this index.
    Obstacle(usize),
    /// A checked wall.
    Wall(Wall),
}
