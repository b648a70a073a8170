//! The plan judge (docs/MODEL.md, *Actions and plans* and *Metrics and lower bounds*): the rules an
//! action must keep, the metrics of a plan and its lower bounds.
//!
//! Everything here is written plainly, one rule after another, so that it can be read against
//! docs/MODEL.md line by line; planners must not share code with it beyond the geometric
//! predicates. Steps are numbered from 0 (the index of the action in the plan); a plan that ends
//! with an object away from its goal is reported at step `actions.len()`.

use std::fmt::Write as _;

use crate::body::{ANGLE_TOL, same_angle};
use crate::execution::{Judge, TurnCase};
use crate::geometry::{Point, TOL, same_position};
use crate::plan::{Action, Metrics, Motion, PlanFile, judged_actions};
use crate::scene::Scene;

/// The lower bounds, reported with the metrics, live in [`crate::bounds`]; these paths stay.
pub use crate::bounds::{
    FeedbackVertexBounds, LowerBounds, TIGHT_BOUND_SEARCH_NODES, feedback_vertex_bounds,
    lower_bounds, min_feedback_vertex_set, precedence_graph,
};

/// The rule an action (or the plan as a whole) breaks (docs/MODEL.md, *Actions and plans*).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Rule {
    /// Rule 1: `from` is not where the object stands.
    From,
    /// Rule 2: `to` is outside the floor or overlaps another object or an obstacle.
    To,
    /// Rule 3: the picking tunnel `T(from)` is blocked by an object or an obstacle (or crosses a
    /// wall when walls are checked).
    PickTunnel,
    /// Rule 4: the placing tunnel `T(to)` is blocked by an object or an obstacle (or crosses a
    /// wall when walls are checked).
    PlaceTunnel,
    /// The final arrangement leaves some object away from its goal.
    Goal,
    /// An action names an object the scene does not have.
    UnknownObject,
    /// The retrieval reach lies outside `[0, min(d_f, d_t)]` (docs/MODEL.md, *Execution*).
    ReachOutOfRange,
    /// The turn at the given reach sweeps through another object (or a wall, when checked).
    RotationBlocked,
    /// The waypoints are not the six points of the given reach.
    WaypointsMismatch,
    /// A box turns inside the shelf (reach above 0) without keeping its angle relative to the
    /// arm (docs/MODEL.md, *Movable boxes*).
    GraspAngle,
}

impl Rule {
    /// The rule's name as written in `validate`'s JSON report.
    pub fn as_str(&self) -> &'static str {
        match self {
            Rule::From => "from",
            Rule::To => "to",
            Rule::PickTunnel => "pick-tunnel",
            Rule::PlaceTunnel => "place-tunnel",
            Rule::Goal => "goal",
            Rule::UnknownObject => "unknown-object",
            Rule::ReachOutOfRange => "reach-out-of-range",
            Rule::RotationBlocked => "rotation-blocked",
            Rule::WaypointsMismatch => "waypoints-mismatch",
            Rule::GraspAngle => "grasp-angle",
        }
    }
}

impl std::fmt::Display for Rule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The first rule a plan breaks: where, which, between which objects, and a sentence saying so.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct Violation {
    /// Index of the offending action; `actions.len()` for [`Rule::Goal`].
    pub step: usize,
    /// The rule broken.
    pub rule: Rule,
    /// Indices of the objects involved: the moved object first, then those in its way (for
    /// [`Rule::Goal`], every object away from its goal; empty for [`Rule::UnknownObject`]).
    pub objects: Vec<usize>,
    /// A message naming the step, the object ids and what blocks what.
    pub message: String,
}

impl Violation {
    /// The report `validate` prints (docs/MODEL.md, *File formats*): `{"valid": false, "step": K,
    /// "rule": "...", "message": "..."}`.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "valid": false,
            "step": self.step,
            "rule": self.rule.as_str(),
            "message": self.message,
        })
    }
}

/// A number for a message: integers without decimals, others with at most 6 decimals.
fn num(v: f64) -> String {
    if v.is_finite() && (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round())
    } else if v.is_finite() {
        let s = format!("{v:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".into() } else { s.into() }
    } else {
        format!("{v}")
    }
}

/// A point for a message: `(x, y)`.
fn pt(p: Point) -> String {
    format!("({}, {})", num(p.x), num(p.y))
}

/// `"id" at (x, y)` for each listed object, joined with "and".
fn list_at(scene: &Scene, objs: &[usize], arrangement: &[Point]) -> String {
    let parts: Vec<String> = objs
        .iter()
        .map(|&j| format!("{:?} at {}", scene.ids[j], pt(arrangement[j])))
        .collect();
    parts.join(" and ")
}

/// Checks one action at `arrangement` (rules 1 to 4 of docs/MODEL.md, *Actions and plans*, in that
/// order), reporting it as step `step`. The arrangement is not changed.
///
/// Rule 1 compares the written `from` with the object's position (within `tol`); rules 2 to 4
/// then judge the action as [`Action::judged`] reads it: picked where the object stands in
/// `arrangement`, placed at its goal exactly when the written `to` lies within `tol` of it. So
/// the tolerance forgives rounding in a written position but never moves a tunnel.
pub fn check_action(
    scene: &Scene,
    arrangement: &[Point],
    angles: &[f64],
    step: usize,
    action: &Action,
) -> Result<(), Violation> {
    let k = action.object;
    if k >= scene.len() || k >= arrangement.len() {
        return Err(Violation {
            step,
            rule: Rule::UnknownObject,
            objects: Vec::new(),
            message: format!(
                "step {step}: unknown object index {k} (the scene has {} objects)",
                scene.len()
            ),
        });
    }
    let id = &scene.ids[k];
    // Rule 1: `from` is where the object stands.
    if !same_position(arrangement[k], action.from, TOL) {
        return Err(Violation {
            step,
            rule: Rule::From,
            objects: vec![k],
            message: format!(
                "step {step}: {id:?} is at {}, not at {}",
                pt(arrangement[k]),
                pt(action.from)
            ),
        });
    }
    // Rule 1 for a box: `from_angle` is its angle (modulo its symmetry).
    if let Some(half) = scene.shapes[k].half_extents() {
        let a = angles.get(k).copied().unwrap_or(0.0);
        if !same_angle(a, action.from_angle, half, ANGLE_TOL) {
            return Err(Violation {
                step,
                rule: Rule::From,
                objects: vec![k],
                message: format!(
                    "step {step}: box {id:?} stands at angle {}, not at from_angle {}",
                    num(a),
                    num(action.from_angle)
                ),
            });
        }
    }
    // Rules 2 to 4 at the poses the judge reads: where the object stands, and its goal
    // exactly for a `to` within `tol` of it (a `to_angle` within the angle tolerance of the
    // goal angle at the goal angle).
    let action = &action.judged(scene, arrangement, angles);
    let angle_of = |j: usize| angles.get(j).copied().unwrap_or(0.0);
    if scene.is_box(k) && !scene.inside_at(k, action.to, action.to_angle, TOL) {
        return Err(Violation {
            step,
            rule: Rule::To,
            objects: vec![k],
            message: format!(
                "step {step}: placing box {id:?} at {} with angle {} puts a corner outside the \
                 floor [0, {}] x [0, {}]",
                pt(action.to),
                num(action.to_angle),
                num(scene.width),
                num(scene.depth)
            ),
        });
    }
    // Rule 2: `to` is inside the floor and overlaps no other object.
    if !scene.is_box(k) && !scene.inside(k, action.to, TOL) {
        return Err(Violation {
            step,
            rule: Rule::To,
            objects: vec![k],
            message: format!(
                "step {step}: placing {id:?} at {} puts its disc of radius {} outside the floor \
                 [0, {}] x [0, {}]",
                pt(action.to),
                num(scene.radii[k]),
                num(scene.width),
                num(scene.depth)
            ),
        });
    }
    let overlapping: Vec<usize> = (0..scene.len())
        .filter(|&j| {
            j != k
                && scene.overlap_at(
                    k,
                    action.to,
                    action.to_angle,
                    j,
                    arrangement[j],
                    angle_of(j),
                    TOL,
                )
        })
        .collect();
    if !overlapping.is_empty() {
        let mut objects = vec![k];
        objects.extend(&overlapping);
        return Err(Violation {
            step,
            rule: Rule::To,
            objects,
            message: format!(
                "step {step}: placing {id:?} at {} overlaps {}",
                pt(action.to),
                list_at(scene, &overlapping, arrangement)
            ),
        });
    }
    if let Some(o) = scene.obstacle_overlapping_at(k, action.to, action.to_angle, TOL) {
        return Err(Violation {
            step,
            rule: Rule::To,
            objects: vec![k],
            message: format!(
                "step {step}: placing {id:?} at {} overlaps obstacle {:?}",
                pt(action.to),
                scene.obstacles[o].id
            ),
        });
    }
    // Rules 3 and 4: neither tunnel is blocked by an object other than o_k, or by an obstacle.
    for (rule, verb, p, a) in [
        (
            Rule::PickTunnel,
            "picking tunnel of",
            action.from,
            action.from_angle,
        ),
        (
            Rule::PlaceTunnel,
            "placing tunnel of",
            action.to,
            action.to_angle,
        ),
    ] {
        let dir = if rule == Rule::PickTunnel {
            "from"
        } else {
            "to"
        };
        let t = scene.tunnel_at(k, p, a);
        if let Some(wall) = scene.wall_crossed(&t, TOL) {
            return Err(Violation {
                step,
                rule,
                objects: vec![k],
                message: format!(
                    "step {step}: {verb} {id:?} {dir} {} crosses {wall} of the shelf",
                    pt(p)
                ),
            });
        }
        let blockers: Vec<usize> = scene
            .blockers_at(&t, arrangement, angles, Some(k), TOL)
            .collect();
        if !blockers.is_empty() {
            let mut objects = vec![k];
            objects.extend(&blockers);
            return Err(Violation {
                step,
                rule,
                objects,
                message: format!(
                    "step {step}: {verb} {id:?} {dir} {} is blocked by {}",
                    pt(p),
                    list_at(scene, &blockers, arrangement)
                ),
            });
        }
        if let Some(o) = scene.obstacle_blocking(&t, TOL) {
            return Err(Violation {
                step,
                rule,
                objects: vec![k],
                message: format!(
                    "step {step}: {verb} {id:?} {dir} {} is blocked by obstacle {:?}",
                    pt(p),
                    scene.obstacles[o].id
                ),
            });
        }
    }
    Ok(())
}

/// Judges a plan (docs/MODEL.md, *Actions and plans*): the first rule it breaks, or its metrics
/// with every lower bound (`planning_time_s` is `None`).
pub fn validate(scene: &Scene, actions: &[Action]) -> Result<Metrics, Violation> {
    check_plan(scene, actions)?;
    Ok(metrics(scene, actions))
}

/// Checks how one action is executed (docs/MODEL.md, *Execution*), after rules 1 to 4 held, at
/// the arrangement before it and at the positions [`Action::judged`] reads (`from` where the
/// object stands, a `to` within `tol` of its goal at the goal): a reach outside
/// `[0, min(d_f, d_t)]` (up to `tol`) is [`Rule::ReachOutOfRange`]; a turn at that reach that is not free is [`Rule::RotationBlocked`]
/// (reach 0 always passes; a reach within `tol` above the range is judged at its end); waypoints
/// other than the six points of that reach (up to `tol` each; of reach 0 when no reach is given)
/// are [`Rule::WaypointsMismatch`].
pub fn check_motion(
    scene: &Scene,
    arrangement: &[Point],
    angles: &[f64],
    step: usize,
    action: &Action,
    motion: &Motion,
) -> Result<(), Violation> {
    let k = action.object;
    let id = &scene.ids[k];
    // `d_f`, `d_t`, the turn and the waypoints at the positions the judge reads.
    let action = &action.judged(scene, arrangement, angles);
    let home = scene.home;
    let d_f = (action.from - home).length();
    let d_t = (action.to - home).length();
    let max = d_f.min(d_t);
    let rho = motion.reach.unwrap_or(0.0);
    if let Some(rho) = motion.reach {
        if !(rho >= -TOL && rho <= max + TOL) {
            return Err(Violation {
                step,
                rule: Rule::ReachOutOfRange,
                objects: vec![k],
                message: format!(
                    "step {step}: retrieval reach {} of {id:?} is outside [0, {}] (the nearer of \
                     its pick and place distances from the home)",
                    num(rho),
                    num(max)
                ),
            });
        }
        let case = TurnCase {
            scene,
            arrangement,
            angles,
            object: k,
            from: action.from,
            from_angle: action.from_angle,
            to: action.to,
            to_angle: action.to_angle,
        };
        if rho > 0.0 && !case.grasp_kept() {
            return Err(Violation {
                step,
                rule: Rule::GraspAngle,
                objects: vec![k],
                message: format!(
                    "step {step}: box {id:?} turns at reach {} (inside the rigid grasp) from angle \
                     {} to angle {}, which does not keep its angle relative to the arm (turn at \
                     reach 0 to change it)",
                    num(rho),
                    num(action.from_angle),
                    num(action.to_angle)
                ),
            });
        }
        if !case.turn_free(rho.min(max), Judge::Validator) {
            let turn = case.turn();
            let blockers = case.blocking_objects(rho.min(max), Judge::Validator);
            let length = case.length_at(rho.min(max));
            let obstacles = case.blocking_obstacles(rho.min(max), Judge::Validator);
            let named: Vec<String> = obstacles
                .iter()
                .map(|&o| format!("obstacle {:?}", scene.obstacles[o].id))
                .collect();
            let what = match (blockers.is_empty(), named.is_empty()) {
                (true, true) => match scene
                    .check_walls
                    .then(|| turn.wall_hit_judge(length, scene.width, scene.depth, TOL))
                    .flatten()
                {
                    Some(wall) => format!("{wall} of the shelf"),
                    None => "a wall of the shelf".to_string(),
                },
                (false, true) => list_at(scene, &blockers, arrangement),
                (true, false) => named.join(" and "),
                (false, false) => format!(
                    "{} and {}",
                    list_at(scene, &blockers, arrangement),
                    named.join(" and ")
                ),
            };
            let mut objects = vec![k];
            objects.extend(&blockers);
            return Err(Violation {
                step,
                rule: Rule::RotationBlocked,
                objects,
                message: format!(
                    "step {step}: turning {id:?} from {} towards {} at reach {} sweeps through {what}",
                    pt(action.from),
                    pt(action.to),
                    num(rho)
                ),
            });
        }
    }
    if let Some(given) = &motion.waypoints {
        let unit = |p: Point| (p - home) / (p - home).length();
        let expected = [
            home,
            action.from,
            home + unit(action.from) * rho,
            home + unit(action.to) * rho,
            action.to,
            home,
        ];
        let bad = given.len() != 6
            || given
                .iter()
                .zip(&expected)
                .any(|(&g, &e)| !same_position(g, e, TOL));
        if bad {
            let listed: Vec<String> = expected.iter().map(|&p| pt(p)).collect();
            return Err(Violation {
                step,
                rule: Rule::WaypointsMismatch,
                objects: vec![k],
                message: format!(
                    "step {step}: the waypoints of {id:?} are not the six points of reach {}: \
                     expected {}",
                    num(rho),
                    listed.join(", ")
                ),
            });
        }
    }
    Ok(())
}

/// Judges a plan together with how each action is executed (docs/MODEL.md, *Execution*):
/// every rule of [`validate`], then per action the rules of [`check_motion`] (`motions[i]`
/// belongs to action `i`; missing entries are actions without a reach, judged as before). The
/// metrics include `executed_gripper_distance`, computed from the given reaches, when every
/// action has one.
pub fn validate_with_motions(
    scene: &Scene,
    actions: &[Action],
    motions: &[Motion],
) -> Result<Metrics, Violation> {
    check_plan_with_motions(scene, actions, motions)?;
    let mut m = metrics(scene, actions);
    let actions = &judged_actions(scene, actions);
    let reaches: Option<Vec<f64>> = (0..actions.len())
        .map(|i| motions.get(i).and_then(|m| m.reach))
        .collect();
    if let Some(reaches) = reaches {
        let home = scene.home;
        let executed = actions
            .iter()
            .zip(&reaches)
            .map(|(a, &rho)| crate::execution::motion_length(home, a.from, a.to, rho))
            .fold(0.0, |s, d| s + d);
        m.executed_gripper_distance = Some(executed);
    }
    Ok(m)
}

/// The rules of [`validate`] without the metrics (and so without the lower bounds, whose tight
/// bound is a search): for callers that judge many candidate plans, such as post-optimisation.
pub fn check_plan(scene: &Scene, actions: &[Action]) -> Result<(), Violation> {
    check_plan_with_motions(scene, actions, &[])
}

/// The rules of [`validate_with_motions`] without the metrics: per action rules 1 to 4, then
/// (for the actions `motions` covers) the rules of [`check_motion`]; then the goal.
pub fn check_plan_with_motions(
    scene: &Scene,
    actions: &[Action],
    motions: &[Motion],
) -> Result<(), Violation> {
    let mut arrangement = scene.starts.clone();
    let mut angles = scene.start_angles.clone();
    for (step, a) in actions.iter().enumerate() {
        check_action(scene, &arrangement, &angles, step, a)?;
        if let Some(m) = motions.get(step) {
            check_motion(scene, &arrangement, &angles, step, a, m)?;
        }
        arrangement[a.object] = scene.placed(a.object, a.to);
        angles[a.object] = scene.placed_angle(a.object, a.to_angle);
    }
    let off: Vec<usize> = (0..scene.len())
        .filter(|&i| !scene.at_goal_pose(i, arrangement[i], angles[i]))
        .collect();
    if !off.is_empty() {
        let mut message = format!("after the last step (step {}):", actions.len());
        for (n, &i) in off.iter().enumerate() {
            let sep = if n == 0 { " " } else { "; " };
            if scene.is_box(i) {
                let _ = write!(
                    message,
                    "{sep}box {:?} is at {} with angle {}, not at its goal {} with angle {}",
                    scene.ids[i],
                    pt(arrangement[i]),
                    num(angles[i]),
                    pt(scene.goals[i]),
                    num(scene.goal_angles[i])
                );
            } else {
                let _ = write!(
                    message,
                    "{sep}{:?} is at {}, not at its goal {}",
                    scene.ids[i],
                    pt(arrangement[i]),
                    pt(scene.goals[i])
                );
            }
        }
        return Err(Violation {
            step: actions.len(),
            rule: Rule::Goal,
            objects: off,
            message,
        });
    }
    Ok(())
}

/// The metrics of a plan (docs/MODEL.md, *Metrics and lower bounds*) with every lower bound,
/// without checking it. Distances are those of the plan as the judge reads it
/// ([`judged_actions`]): from where each object stands to where it is placed.
pub fn metrics(scene: &Scene, actions: &[Action]) -> Metrics {
    let lb = lower_bounds(scene);
    let actions = &judged_actions(scene, actions);
    // Sums start at +0.0 (`f64`'s `Sum` starts at -0.0, which an empty plan would write as
    // `-0.0`).
    let relocation_distance = actions.iter().map(Action::distance).fold(0.0, |s, d| s + d);
    let gripper_distance: f64 = actions
        .iter()
        .map(|a| (a.from - scene.home).length() + (a.to - scene.home).length())
        .fold(0.0, |s, d| s + d);
    Metrics {
        steps: actions.len(),
        relocation_distance,
        gripper_distance,
        planning_time_s: None,
        lower_bound_steps: lb.steps,
        lower_bound_relocation: lb.relocation,
        lower_bound_steps_tight: Some(lb.steps_tight),
        lower_bound_steps_tight_exact: lb.steps_tight_exact,
        optimality_gap: Some(optimality_gap(actions.len(), lb.steps_tight)),
        executed_gripper_distance: None,
        full_retrieval_gripper_distance: Some(2.0 * gripper_distance),
    }
}

/// `steps - tight` as a signed count (docs/MODEL.md, *Metrics and lower bounds*); saturating,
/// so that no count overflows it.
pub fn optimality_gap(steps: usize, tight: usize) -> i64 {
    let signed = |c: usize| i64::try_from(c).unwrap_or(i64::MAX);
    signed(steps).saturating_sub(signed(tight))
}

/// Judges a plan file: object ids are resolved first (an unknown id is
/// [`Rule::UnknownObject`]), then [`validate`].
pub fn validate_plan_file(scene: &Scene, plan: &PlanFile) -> Result<Metrics, Violation> {
    let actions = plan.actions(scene).map_err(|e| Violation {
        step: e.step,
        rule: Rule::UnknownObject,
        objects: Vec::new(),
        message: e.to_string(),
    })?;
    validate_with_motions(scene, &actions, &plan.motions())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_plan_has_zero_distances_not_negative_zero() {
        let scene = crate::test_scenes::paper_floor(
            r#"{"id": "a", "start": [5.0, 5.0], "goal": [5.0, 5.0]}"#,
        );
        let m = validate(&scene, &[]).expect("an empty plan of a solved scene is valid");
        assert_eq!(m.relocation_distance.to_bits(), 0.0f64.to_bits());
        assert_eq!(m.gripper_distance.to_bits(), 0.0f64.to_bits());
    }

    #[test]
    fn numbers_in_messages() {
        assert_eq!(num(5.0), "5");
        assert_eq!(num(-2.0), "-2");
        assert_eq!(num(2.5), "2.5");
        assert_eq!(num(1.0 / 3.0), "0.333333");
        assert_eq!(pt(Point::new(5.0, 15.0)), "(5, 15)");
    }
}
