//! Post-optimisation (paper section IV-D): merge consecutive actions on one object, then merge
//! non-adjacent pairs on one object when every action in between stays valid.
//!
//! Every candidate plan is checked with the planners' own predicates and margins
//! ([`crate::planners::check::plan_ok`]: the planner margin for every position it chose), not
//! by the validator, which stays the independent judge of the result.

use crate::geometry::same_position;
use crate::plan::Action;
use crate::planners::check::plan_ok;
use crate::scene::Scene;

/// Step 1: `(o, a, b), (o, b, c)` becomes `(o, a, c)`, or nothing when `a = c` (for a box:
/// the same pose, position and angle). Always valid: the merged action picks through the first
/// action's picking tunnel and places through the second's placing tunnel, with every other
/// object where it was.
pub fn merge_consecutive(actions: &[Action]) -> Vec<Action> {
    let mut out: Vec<Action> = Vec::with_capacity(actions.len());
    for &a in actions {
        match out.last_mut() {
            Some(last) if last.object == a.object => {
                last.to = a.to;
                last.to_angle = a.to_angle;
                if same_position(last.from, last.to, 0.0) && last.from_angle == last.to_angle {
                    out.pop();
                }
            }
            _ => out.push(a),
        }
    }
    out
}

/// Step 2: for actions `t < u` on the same object with only other objects' actions between,
/// merge them into one move `(from_t, to_u)` when the whole plan stays valid: made at `t` (the
/// object goes straight to where `u` took it) or, failing that, at `u` (it stays where it was
/// until then); repeat until no pair merges. Consecutive merges (step 1) are applied after each
/// change. A candidate is kept when [`plan_ok`] accepts it. Once `stop` says so (checked before
/// every pair), the plan merged so far is returned.
pub fn merge_pairs(scene: &Scene, actions: &[Action], stop: &dyn Fn() -> bool) -> Vec<Action> {
    let mut plan = merge_consecutive(actions);
    'again: loop {
        for t in 0..plan.len() {
            if stop() {
                return plan;
            }
            let o = plan[t].object;
            let Some(u) = (t + 1..plan.len()).find(|&u| plan[u].object == o) else {
                continue;
            };
            if u == t + 1 {
                continue;
            }
            let early = {
                let mut c = plan.clone();
                c[t].to = plan[u].to;
                c[t].to_angle = plan[u].to_angle;
                c.remove(u);
                c
            };
            let late = {
                let mut c = plan.clone();
                c[u].from = plan[t].from;
                c[u].from_angle = plan[t].from_angle;
                c.remove(t);
                c
            };
            for candidate in [early, late] {
                let candidate = merge_consecutive(&candidate);
                if plan_ok(scene, &candidate) {
                    plan = candidate;
                    continue 'again;
                }
            }
        }
        return plan;
    }
}

/// Both steps, in the paper's order; `stop` as for [`merge_pairs`].
pub fn post_optimise(scene: &Scene, actions: &[Action], stop: &dyn Fn() -> bool) -> Vec<Action> {
    // `merge_pairs` starts with step 1.
    merge_pairs(scene, actions, stop)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Point;
    use crate::test_scenes::paper_floor;
    use crate::validate::{check_plan, validate};

    fn act(object: usize, from: (f64, f64), to: (f64, f64)) -> Action {
        Action::new(object, Point::new(from.0, from.1), Point::new(to.0, to.1))
    }

    #[test]
    fn consecutive_moves_merge_and_round_trips_vanish() {
        let plan = [
            act(0, (1.0, 1.0), (2.0, 2.0)),
            act(0, (2.0, 2.0), (3.0, 3.0)),
            act(1, (5.0, 5.0), (6.0, 6.0)),
            act(1, (6.0, 6.0), (5.0, 5.0)),
            act(0, (3.0, 3.0), (4.0, 4.0)),
        ];
        // 0's two moves merge; 1's round trip vanishes, which makes 0's moves adjacent again.
        assert_eq!(
            merge_consecutive(&plan),
            vec![act(0, (1.0, 1.0), (4.0, 4.0))]
        );
        assert_eq!(
            merge_consecutive(&plan[..3]),
            vec![
                act(0, (1.0, 1.0), (3.0, 3.0)),
                act(1, (5.0, 5.0), (6.0, 6.0))
            ]
        );
    }

    #[test]
    fn a_detour_merges_early_when_the_target_is_in_nobodys_way() {
        // `a` detours to (3, 8) and later goes to its goal (17, 5), far from `c`'s way up the
        // middle: moving straight to the goal at once is valid.
        let s = paper_floor(
            r#"{"id": "a", "start": [3.0, 3.0], "goal": [17.0, 5.0]},
               {"id": "c", "start": [10.0, 10.0], "goal": [10.0, 15.0]}"#,
        );
        let plan = [
            act(0, (3.0, 3.0), (3.0, 8.0)),
            act(1, (10.0, 10.0), (10.0, 15.0)),
            act(0, (3.0, 8.0), (17.0, 5.0)),
        ];
        validate(&s, &plan).unwrap();
        let merged = post_optimise(&s, &plan, &|| false);
        assert_eq!(
            merged,
            vec![
                act(0, (3.0, 3.0), (17.0, 5.0)),
                act(1, (10.0, 10.0), (10.0, 15.0))
            ]
        );
        validate(&s, &merged).unwrap();
    }

    #[test]
    fn a_detour_merges_late_when_the_target_is_in_the_way_until_then() {
        // `a`'s goal (9, 5) is in `c`'s picking tunnel: `a` cannot go there before `c` has
        // moved, but it can stay at its start until then and go in one move.
        let s = paper_floor(
            r#"{"id": "a", "start": [3.0, 3.0], "goal": [9.0, 5.0]},
               {"id": "c", "start": [10.0, 10.0], "goal": [10.0, 15.0]}"#,
        );
        let plan = [
            act(0, (3.0, 3.0), (3.0, 8.0)),
            act(1, (10.0, 10.0), (10.0, 15.0)),
            act(0, (3.0, 8.0), (9.0, 5.0)),
        ];
        validate(&s, &plan).unwrap();
        let early = [
            act(0, (3.0, 3.0), (9.0, 5.0)),
            act(1, (10.0, 10.0), (10.0, 15.0)),
        ];
        assert!(
            check_plan(&s, &early).is_err(),
            "the early merge is invalid"
        );
        let merged = post_optimise(&s, &plan, &|| false);
        assert_eq!(
            merged,
            vec![
                act(1, (10.0, 10.0), (10.0, 15.0)),
                act(0, (3.0, 3.0), (9.0, 5.0))
            ]
        );
        validate(&s, &merged).unwrap();
    }

    #[test]
    fn a_needed_detour_stays() {
        // `a` stands in `c`'s picking tunnel and its goal is in it too: it must wait aside.
        let s = paper_floor(
            r#"{"id": "a", "start": [10.0, 4.0], "goal": [9.0, 6.0]},
               {"id": "c", "start": [10.0, 10.0], "goal": [16.0, 15.0]}"#,
        );
        let plan = [
            act(0, (10.0, 4.0), (3.0, 4.0)),
            act(1, (10.0, 10.0), (16.0, 15.0)),
            act(0, (3.0, 4.0), (9.0, 6.0)),
        ];
        validate(&s, &plan).unwrap();
        assert_eq!(post_optimise(&s, &plan, &|| false), plan.to_vec());
    }

    #[test]
    fn a_merge_the_judge_accepts_but_the_margin_refuses_is_not_made() {
        // `a` waits in a buffer B1 = (3, 4) while `c` leaves, shifts to a second buffer B2,
        // and goes to its goal once `d` (in its goal tunnel) has left. Merging its first two
        // moves (start straight to B2) would leave `a` at B2 while `c` leaves: B2 is 1.0004
        // from `c`'s picking tunnel (x in [8, 12]), which the judge (1e-4) accepts but the
        // planner margin (1e-3) refuses. `a` then waits at B1 instead.
        let s = paper_floor(
            r#"{"id": "a", "start": [10.0, 4.0], "goal": [18.0, 3.0]},
               {"id": "c", "start": [10.0, 10.0], "goal": [3.0, 16.0]},
               {"id": "d", "start": [16.0, 1.75], "goal": [6.0, 8.0]}"#,
        );
        let b2 = (13.0 + 4e-4, 5.0);
        let plan = [
            act(0, (10.0, 4.0), (3.0, 4.0)),
            act(1, (10.0, 10.0), (3.0, 16.0)),
            act(0, (3.0, 4.0), b2),
            act(2, (16.0, 1.75), (6.0, 8.0)),
            act(0, b2, (18.0, 3.0)),
        ];
        validate(&s, &plan).unwrap();
        assert!(plan_ok(&s, &plan));
        let early = [
            act(0, (10.0, 4.0), b2),
            act(1, (10.0, 10.0), (3.0, 16.0)),
            act(2, (16.0, 1.75), (6.0, 8.0)),
            act(0, b2, (18.0, 3.0)),
        ];
        check_plan(&s, &early).expect("the judge accepts the merge");
        assert!(!plan_ok(&s, &early), "the planner margin refuses it");
        let merged = post_optimise(&s, &plan, &|| false);
        assert_eq!(
            merged,
            vec![
                act(0, (10.0, 4.0), (3.0, 4.0)),
                act(1, (10.0, 10.0), (3.0, 16.0)),
                act(2, (16.0, 1.75), (6.0, 8.0)),
                act(0, (3.0, 4.0), (18.0, 3.0)),
            ]
        );
        assert!(plan_ok(&s, &merged));
        validate(&s, &merged).unwrap();
    }

    #[test]
    fn a_stop_request_returns_the_plan_merged_so_far() {
        let s = paper_floor(
            r#"{"id": "a", "start": [3.0, 3.0], "goal": [17.0, 5.0]},
               {"id": "c", "start": [10.0, 10.0], "goal": [10.0, 15.0]}"#,
        );
        let plan = [
            act(0, (3.0, 3.0), (3.0, 8.0)),
            act(1, (10.0, 10.0), (10.0, 15.0)),
            act(0, (3.0, 8.0), (17.0, 5.0)),
        ];
        assert_eq!(post_optimise(&s, &plan, &|| true), plan.to_vec());
    }
}
