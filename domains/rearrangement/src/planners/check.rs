//! The planners' own check of an action and of a plan: the four rules of an action
//! (docs/MODEL.md, *Actions and plans*) written with the shared geometric predicates, judged
//! with the planner's margins (docs/MODEL.md, *Tunnels and tolerances*): a predicate between
//! positions the instance fixes (starts and goals) uses [`TOL`], one that involves a position
//! the planner chose (a buffer) uses the stricter [`BUFFER_TOL`].
//!
//! Post-optimisation and the constructive schedule decide with this check, never with the
//! validator's verdict: the validator stays the independent judge, and a plan the planners
//! accept here keeps the margin everywhere the planner chose a position, so the judge accepts
//! it with room to spare.

use crate::body::{ANGLE_TOL, ObjectShape, same_angle};
use crate::geometry::{BUFFER_TOL, Point, TOL, same_position};
use crate::plan::Action;
use crate::scene::Scene;

/// Whether object `i` at `p` stands at a position the planner chose: neither its start nor its
/// goal.
pub fn chosen_position(scene: &Scene, i: usize, p: Point) -> bool {
    !same_position(p, scene.starts[i], TOL) && !same_position(p, scene.goals[i], TOL)
}

/// Whether object `i` at pose `(p, a)` stands at a pose the planner chose: neither its start
/// pose nor its goal pose (for a disc exactly [`chosen_position`]; a box at its start position
/// turned to another angle stands at a chosen pose).
pub fn chosen_pose(scene: &Scene, i: usize, p: Point, a: f64) -> bool {
    match scene.shapes.get(i) {
        Some(ObjectShape::Box { half_extents }) => {
            let at_start = same_position(p, scene.starts[i], TOL)
                && same_angle(a, scene.start_angles[i], *half_extents, ANGLE_TOL);
            !at_start && !scene.at_goal_pose(i, p, a)
        }
        _ => chosen_position(scene, i, p),
    }
}

/// The tolerance of a predicate between two positions: [`BUFFER_TOL`] when either was chosen by
/// the planner, [`TOL`] when the instance fixes both.
fn tol(chosen_a: bool, chosen_b: bool) -> f64 {
    if chosen_a || chosen_b {
        BUFFER_TOL
    } else {
        TOL
    }
}

/// Whether `action` can be made in the arrangement `pos` (angles `ang`, 0 for discs), where
/// `chosen[j]` says that object `j` stands at a pose the planner chose and `to_chosen` that
/// the action's target pose is one: the object is where the action says (rule 1, its angle too
/// for a box); its shape at the target lies inside the floor and overlaps no other object and no
/// obstacle (rule 2); its picking tunnel and its placing tunnel (each at the box's angle there)
/// cross no wall, no obstacle and no other object (rules 3 and 4). Rules 2 to 4 are judged at
/// the poses [`Action::judged`] reads, as the judge does. On a scene of discs every predicate
/// is the disc one, with the same floats as before boxes existed.
pub fn action_ok(
    scene: &Scene,
    pos: &[Point],
    ang: &[f64],
    chosen: &[bool],
    action: &Action,
    to_chosen: bool,
) -> bool {
    let k = action.object;
    if k >= scene.len() || k >= pos.len() || !same_position(pos[k], action.from, TOL) {
        return false;
    }
    if let Some(ObjectShape::Box { half_extents }) = scene.shapes.get(k)
        && !same_angle(ang[k], action.from_angle, *half_extents, ANGLE_TOL)
    {
        return false;
    }
    // The poses the judge reads (docs/MODEL.md, *Tunnels and tolerances*): picked where the
    // object stands, placed at its goal exactly when `to` lies within `tol` of it.
    let action = &action.judged(scene, pos, ang);
    let to_tol = tol(to_chosen, false);
    if !scene.inside_at(k, action.to, action.to_angle, to_tol) {
        return false;
    }
    let from_chosen = chosen[k];
    let pick = scene.tunnel_at(k, action.from, action.from_angle);
    let place = scene.tunnel_at(k, action.to, action.to_angle);
    if !scene.tunnel_clear_of_walls(&pick, tol(from_chosen, false))
        || !scene.tunnel_clear_of_walls(&place, to_tol)
    {
        return false;
    }
    // Static obstacles (docs/MODEL.md, *Static obstacles*): neither tunnel may be blocked by
    // one, and the disc at `to` may overlap none.
    if scene
        .obstacle_overlapping_at(k, action.to, action.to_angle, to_tol)
        .is_some()
        || !scene.tunnel_clear_of_obstacles(&pick, tol(from_chosen, false))
        || !scene.tunnel_clear_of_obstacles(&place, to_tol)
    {
        return false;
    }
    (0..scene.len()).filter(|&j| j != k).all(|j| {
        let (q, aj) = (pos[j], ang[j]);
        let (to, ta) = (action.to, action.to_angle);
        !scene.overlap_at(k, to, ta, j, q, aj, tol(to_chosen, chosen[j]))
            && !scene.blocks_at(&pick, j, q, aj, tol(from_chosen, chosen[j]))
            && !scene.blocks_at(&place, j, q, aj, tol(to_chosen, chosen[j]))
    })
}

/// Whether `actions`, made from the start arrangement, each pass [`action_ok`] and leave every
/// object at its goal; a position counts as chosen by the planner when [`chosen_position`]
/// says so.
pub fn plan_ok(scene: &Scene, actions: &[Action]) -> bool {
    let n = scene.len();
    let mut pos = scene.starts.clone();
    let mut ang = scene.start_angles.clone();
    let mut chosen = vec![false; n];
    for a in actions {
        if a.object >= n {
            return false;
        }
        let to_chosen = chosen_pose(scene, a.object, a.to, a.to_angle);
        if !action_ok(scene, &pos, &ang, &chosen, a, to_chosen) {
            return false;
        }
        pos[a.object] = scene.placed(a.object, a.to);
        ang[a.object] = scene.placed_angle(a.object, a.to_angle);
        chosen[a.object] = to_chosen;
    }
    (0..n).all(|i| scene.at_goal_pose(i, pos[i], ang[i]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_scenes::paper_floor;
    use crate::validate::check_action;

    #[test]
    fn a_buffer_within_the_judges_tolerance_but_not_the_margin_is_refused() {
        // `c`'s picking tunnel from (10, 10) covers x in [8, 12]; a unit disc at x = 13 + 4e-4
        // is 1.0004 from it: the judge (1e-4) lets `c` pass, the planner margin (1e-3) does not.
        let s = paper_floor(
            r#"{"id": "a", "start": [3.0, 3.0], "goal": [17.0, 12.0]},
               {"id": "c", "start": [10.0, 10.0], "goal": [4.0, 14.0]}"#,
        );
        let buffer = Point::new(13.0 + 4e-4, 5.0);
        let pos = vec![buffer, s.starts[1]];
        let c_moves = Action::new(1, s.starts[1], s.goals[1]);
        assert!(
            check_action(&s, &pos, &[0.0; 2], 0, &c_moves).is_ok(),
            "the judge accepts"
        );
        assert!(!action_ok(
            &s,
            &pos,
            &[0.0; 2],
            &[true, false],
            &c_moves,
            false
        ));
        // The same disc at a fixed position is judged with the judge's tolerance.
        assert!(action_ok(
            &s,
            &pos,
            &[0.0; 2],
            &[false, false],
            &c_moves,
            false
        ));
        // Placing into a buffer that near another object's tunnel is refused too.
        let a_moves = Action::new(0, s.starts[0], buffer);
        let start = s.starts.clone();
        assert!(check_action(&s, &start, &[0.0; 2], 0, &a_moves).is_ok());
        assert!(action_ok(
            &s,
            &start,
            &[0.0; 2],
            &[false, false],
            &a_moves,
            true
        ));
        assert!(
            !action_ok(
                &s,
                &[s.starts[0], Point::new(buffer.x + 2.0 + 4e-4, 5.0)],
                &[0.0; 2],
                &[false, false],
                &a_moves,
                true
            ),
            "a buffer overlapping another disc by less than the judge's tolerance"
        );
    }

    #[test]
    fn an_obstacle_in_a_tunnel_or_on_the_target_refuses_the_action() {
        // A post at (10, 10) stands in the placing tunnel of `a` from home (10, -2) to (10, 15),
        // and far from the straight way to (3, 12).
        let s = Scene::from_json(
            r#"{"workspace": {"width": 20.0, "depth": 20.0},
                "robot": {"home": [10.0, -2.0], "path_width": 4.0},
                "object_radius": 1.0,
                "objects": [{"id": "a", "start": [16.0, 4.0], "goal": [10.0, 15.0]}],
                "obstacles": [{"id": "post", "shape": "disc", "center": [10.0, 10.0], "radius": 0.5}]}"#,
        )
        .expect("valid scene");
        let start = s.starts.clone();
        let to_goal = Action::new(0, s.starts[0], s.goals[0]);
        assert!(!action_ok(&s, &start, &[0.0], &[false], &to_goal, false));
        let aside = Action::new(0, s.starts[0], Point::new(3.0, 12.0));
        assert!(action_ok(&s, &start, &[0.0], &[false], &aside, true));
        // A buffer on the post itself overlaps it.
        let onto = Action::new(0, s.starts[0], Point::new(10.0, 11.2));
        assert!(!action_ok(&s, &start, &[0.0], &[false], &onto, true));
    }
}
