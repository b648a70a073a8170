//! Plans as data: relocation actions and the plan file of docs/MODEL.md, *File formats*.

use serde::{Deserialize, Serialize};

use crate::geometry::Point;
use crate::scene::{Scene, SceneError, parse_json, parse_value};

/// One relocation `(object, from, to)` (docs/MODEL.md, *Actions and plans*); `object` is an index
/// into the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Action {
    /// Index of the moved object in the scene.
    pub object: usize,
    /// Where it is picked.
    pub from: Point,
    /// Where it is placed.
    pub to: Point,
    /// The box's angle where it is picked (0 for a disc; docs/MODEL.md, *Movable boxes*).
    pub from_angle: f64,
    /// The box's angle where it is placed (0 for a disc).
    pub to_angle: f64,
}

impl Action {
    /// The action of a disc (both angles 0).
    #[inline]
    pub fn new(object: usize, from: Point, to: Point) -> Action {
        Action {
            object,
            from,
            to,
            from_angle: 0.0,
            to_angle: 0.0,
        }
    }

    /// The action of a box: from pose `(from, from_angle)` to pose `(to, to_angle)`.
    #[inline]
    pub fn posed(object: usize, from: Point, from_angle: f64, to: Point, to_angle: f64) -> Action {
        Action {
            object,
            from,
            to,
            from_angle,
            to_angle,
        }
    }

    /// `|to - from|`.
    pub fn distance(&self) -> f64 {
        (self.to - self.from).length()
    }

    /// The action as the judge reads it at the arrangement `positions`, `angles`
    /// (docs/MODEL.md, *Actions and plans*: the tolerance gives no shortcut): `from` and
    /// `from_angle` are the object's pose in the arrangement, never the written one, a `to`
    /// within `tol` of the object's own goal is that goal exactly, and a `to_angle` within
    /// [`crate::body::ANGLE_TOL`] of its goal angle is that angle ([`Scene::placed_angle`]; a
    /// disc's angles are 0). An action naming an object the scene does not have is returned as
    /// written.
    pub fn judged(&self, scene: &Scene, positions: &[Point], angles: &[f64]) -> Action {
        let k = self.object;
        if k >= scene.len() || k >= positions.len() {
            return *self;
        }
        Action {
            object: k,
            from: positions[k],
            to: scene.placed(k, self.to),
            from_angle: angles.get(k).copied().unwrap_or(0.0),
            to_angle: scene.placed_angle(k, self.to_angle),
        }
    }
}

/// Every action of a plan as the judge reads it ([`Action::judged`]), replaying the arrangement
/// from the start: what the rules, the metrics, the execution and the pictures are computed on.
/// Actions naming an object the scene does not have are kept as written and move nothing.
pub fn judged_actions(scene: &Scene, actions: &[Action]) -> Vec<Action> {
    let mut arrangement = scene.starts.clone();
    let mut angles = scene.start_angles.clone();
    actions
        .iter()
        .map(|a| {
            let j = a.judged(scene, &arrangement, &angles);
            if let Some(p) = arrangement.get_mut(j.object) {
                *p = j.to;
            }
            if let Some(p) = angles.get_mut(j.object) {
                *p = j.to_angle;
            }
            j
        })
        .collect()
}

/// An action as written in a plan file: the object by its id.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionSpec {
    /// The object's id.
    pub object: String,
    /// Pick position.
    pub from: [f64; 2],
    /// Place position.
    pub to: [f64; 2],
    /// A box's angle where it is picked (required for a box, an error on a disc's action;
    /// docs/MODEL.md, *Movable boxes*).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from_angle: Option<f64>,
    /// A box's angle where it is placed (required for a box, an error on a disc's action).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_angle: Option<f64>,
    /// The reach `rho*` at which the robot turns (docs/MODEL.md, *Execution*); optional when
    /// read, so that plans without it still validate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub retrieval_reach: Option<f64>,
    /// The six waypoints of the executed motion at that reach; optional when read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<Vec<[f64; 2]>>,
}

/// How a plan says one action is executed (docs/MODEL.md, *Execution*): the reach and the
/// waypoints as given, each optional.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Motion {
    /// The retrieval reach `rho*`, when given.
    pub reach: Option<f64>,
    /// The waypoints, when given (any number: the judge checks there are six).
    pub waypoints: Option<Vec<Point>>,
}

/// The metrics of a plan (docs/MODEL.md, *Metrics and lower bounds*), as written in plan files and
/// by `validate`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Number of actions.
    pub steps: usize,
    /// `sum |to - from|`.
    pub relocation_distance: f64,
    /// `sum (|from - p_m| + |to - p_m|)`.
    pub gripper_distance: f64,
    /// Planning time in seconds (absent where the plan was not timed, e.g. by `validate`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planning_time_s: Option<f64>,
    /// Objects whose start differs from their goal.
    pub lower_bound_steps: usize,
    /// `sum |start_i - goal_i|`.
    pub lower_bound_relocation: f64,
    /// Objects off their goal plus the minimum feedback vertex set of the precedence graph
    /// (docs/MODEL.md, *Metrics and lower bounds*).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower_bound_steps_tight: Option<usize>,
    /// Whether `lower_bound_steps_tight` is the exact minimum feedback vertex set bound (written
    /// only when it is not: the search has a node budget, and scenes of 40 or more objects can
    /// exceed it, which leaves a weaker bound that is still valid).
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub lower_bound_steps_tight_exact: bool,
    /// `steps - lower_bound_steps_tight` (docs/MODEL.md, *Metrics and lower bounds*): 0 proves
    /// the plan has the fewest steps possible. Absent without a tight bound.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimality_gap: Option<i64>,
    /// The length of the executed motions (docs/MODEL.md, *Execution*), when every action has
    /// a reach.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub executed_gripper_distance: Option<f64>,
    /// The same motions with full retrieval: `sum 2 (d_f + d_t)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub full_retrieval_gripper_distance: Option<f64>,
}

impl Default for Metrics {
    /// Zero everywhere, no tight bound (and so nothing inexact about it).
    fn default() -> Self {
        Metrics {
            steps: 0,
            relocation_distance: 0.0,
            gripper_distance: 0.0,
            planning_time_s: None,
            lower_bound_steps: 0,
            lower_bound_relocation: 0.0,
            lower_bound_steps_tight: None,
            lower_bound_steps_tight_exact: true,
            optimality_gap: None,
            executed_gripper_distance: None,
            full_retrieval_gripper_distance: None,
        }
    }
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

/// A plan file (docs/MODEL.md, *File formats*). Extra keys are accepted when reading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    /// Whether a plan was found.
    pub solved: bool,
    /// The actions, in order (empty when unsolved).
    pub actions: Vec<ActionSpec>,
    /// Metrics of the plan, when solved.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metrics: Option<Metrics>,
    /// Why no plan was found.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The planner that made it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planner: Option<String>,
    /// What a certifying planner (`optimal`) proved about the plan's steps: `"proven"`,
    /// `"proven-on-candidates"` or `"best-found"`; absent for other planners.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimality: Option<String>,
    /// The lower bound on steps the certificate reached (see
    /// [`Certificate::bound`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimality_bound: Option<usize>,
    /// Whether the tie-break among plans of the fewest steps (least distance) was searched to
    /// the end: `"proven-on-candidates"` or `"best-found"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimality_distance: Option<String>,
    /// The candidate set the certificate refers to: `"coarse"` or `"fine"` (`"coarse-poses"`,
    /// `"fine-poses"` on a scene with boxes; docs/MODEL.md,
    /// *The planners*, `optimal`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimality_candidates: Option<String>,
}

/// How far a plan's step count is proven minimal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Optimality {
    /// The plan meets a lower bound that holds for every plan: no plan has fewer steps.
    Proven,
    /// No plan with fewer steps exists over the planner's finite candidate set of buffers.
    ProvenOnCandidates,
    /// The budget ended before the planner could prove either.
    BestFound,
}

impl Optimality {
    /// The name written in plan files and the benchmark's tables.
    pub fn as_str(&self) -> &'static str {
        match self {
            Optimality::Proven => "proven",
            Optimality::ProvenOnCandidates => "proven-on-candidates",
            Optimality::BestFound => "best-found",
        }
    }
}

/// A certifying planner's statement about its plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Certificate {
    /// How far the step count is proven minimal.
    pub level: Optimality,
    /// The lower bound on steps reached: for every plan when `Proven`, over the candidate set
    /// otherwise (for `BestFound`, every shorter length that was ruled out).
    pub bound: usize,
    /// Whether, among plans of the fewest steps over the candidate set, the plan's distance was
    /// proven least too (the tie-break was searched to the end).
    pub distance_settled: bool,
    /// The candidate set `bound` and `distance_settled` refer to (a planner's own name for it,
    /// such as `optimal`'s `"coarse"` and `"fine"`).
    pub candidates: &'static str,
}

impl PlanFile {
    /// Parses a plan file, naming the path of the first offending field.
    pub fn from_json(text: &str) -> Result<PlanFile, SceneError> {
        parse_json(text)
    }

    /// Reads a plan file from a JSON value, naming the path of the first offending field.
    pub fn from_value(value: serde_json::Value) -> Result<PlanFile, SceneError> {
        parse_value(value)
    }

    /// Serialises the plan as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a plan always serialises")
    }

    /// Resolves object ids against `scene`. An unknown id is reported by index so that `validate`
    /// can answer it as a rule violation (docs/MODEL.md, *Exit statuses*), not bad input.
    pub fn actions(&self, scene: &Scene) -> Result<Vec<Action>, UnknownObject> {
        self.actions
            .iter()
            .enumerate()
            .map(|(step, a)| {
                let object = scene.index_of(&a.object).ok_or_else(|| UnknownObject {
                    step,
                    id: a.object.clone(),
                })?;
                Ok(Action::posed(
                    object,
                    Point::new(a.from[0], a.from[1]),
                    a.from_angle.unwrap_or(0.0),
                    Point::new(a.to[0], a.to[1]),
                    a.to_angle.unwrap_or(0.0),
                ))
            })
            .collect()
    }

    /// Checks the angles of the actions against the objects' shapes (docs/MODEL.md, *Movable
    /// boxes*): an action of a box needs `from_angle` and `to_angle` (finite numbers), an action
    /// of a disc may carry neither. Names the first offending field (`actions[2].to_angle`).
    /// Actions naming an unknown object are left to the judge.
    pub fn check_angles(&self, scene: &Scene) -> Result<(), SceneError> {
        for (k, a) in self.actions.iter().enumerate() {
            let Some(i) = scene.index_of(&a.object) else {
                continue;
            };
            for (name, v) in [("from_angle", a.from_angle), ("to_angle", a.to_angle)] {
                let field = format!("actions[{k}].{name}");
                match (scene.is_box(i), v) {
                    (true, None) => {
                        return Err(SceneError::new(
                            field,
                            format!("missing field (an action of box {:?} needs it)", a.object),
                        ));
                    }
                    (true, Some(v)) if !v.is_finite() => {
                        return Err(SceneError::new(field, "must be a finite number"));
                    }
                    (false, Some(_)) => {
                        return Err(SceneError::new(
                            field,
                            format!("not a field of an action of disc {:?}", a.object),
                        ));
                    }
                    _ => {}
                }
            }
        }
        Ok(())
    }

    /// The plan file of a solved plan.
    pub fn solved(scene: &Scene, actions: &[Action], metrics: Metrics, planner: &str) -> Self {
        PlanFile {
            solved: true,
            actions: actions
                .iter()
                .map(|a| ActionSpec {
                    object: scene.ids[a.object].clone(),
                    from: [a.from.x, a.from.y],
                    to: [a.to.x, a.to.y],
                    from_angle: scene.is_box(a.object).then_some(a.from_angle),
                    to_angle: scene.is_box(a.object).then_some(a.to_angle),
                    retrieval_reach: None,
                    waypoints: None,
                })
                .collect(),
            metrics: Some(metrics),
            reason: None,
            planner: Some(planner.to_string()),
            optimality: None,
            optimality_bound: None,
            optimality_distance: None,
            optimality_candidates: None,
        }
    }

    /// This plan file with a certifying planner's statement (nothing changes for `None`).
    pub fn with_certificate(mut self, certificate: Option<Certificate>) -> Self {
        if let Some(c) = certificate {
            self.optimality = Some(c.level.as_str().to_string());
            self.optimality_bound = Some(c.bound);
            self.optimality_distance = Some(
                if c.distance_settled {
                    "proven-on-candidates"
                } else {
                    "best-found"
                }
                .to_string(),
            );
            self.optimality_candidates = Some(c.candidates.to_string());
        }
        self
    }

    /// The motion of each action as the file gives it.
    pub fn motions(&self) -> Vec<Motion> {
        self.actions
            .iter()
            .map(|a| Motion {
                reach: a.retrieval_reach,
                waypoints: a
                    .waypoints
                    .as_ref()
                    .map(|w| w.iter().map(|p| Point::new(p[0], p[1])).collect()),
            })
            .collect()
    }

    /// The plan file of a failure.
    pub fn unsolved(reason: &str, planner: &str) -> Self {
        PlanFile {
            solved: false,
            actions: Vec::new(),
            metrics: None,
            reason: Some(reason.to_string()),
            planner: Some(planner.to_string()),
            optimality: None,
            optimality_bound: None,
            optimality_distance: None,
            optimality_candidates: None,
        }
    }
}

/// A plan action naming an object the scene does not have.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("step {step}: unknown object {id:?}")]
pub struct UnknownObject {
    /// Index of the action.
    pub step: usize,
    /// The id it names.
    pub id: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inexact_flag_is_written_only_when_the_tight_bound_is_not_exact() {
        let exact = Metrics {
            steps: 3,
            lower_bound_steps: 2,
            lower_bound_steps_tight: Some(3),
            ..Metrics::default()
        };
        let json = serde_json::to_string(&exact).unwrap();
        assert!(!json.contains("exact"), "{json}");
        let back: Metrics = serde_json::from_str(&json).unwrap();
        assert_eq!(back, exact);
        assert!(back.lower_bound_steps_tight_exact, "absent means exact");
        let inexact = Metrics {
            lower_bound_steps_tight_exact: false,
            ..exact
        };
        let json = serde_json::to_string(&inexact).unwrap();
        assert!(
            json.contains(r#""lower_bound_steps_tight_exact":false"#),
            "{json}"
        );
        assert_eq!(serde_json::from_str::<Metrics>(&json).unwrap(), inexact);
    }
}
