//! Post-optimisation (paper section IV-D): merge consecutive actions on one object, then merge
//! non-adjacent pairs on one object when every action in between stays valid.
//!
//! Every candidate plan is checked by the validator itself, so post-optimisation can never turn
//! a valid plan into an invalid one.

use crate::geometry::same_position;
use crate::plan::Action;
use crate::scene::Scene;
use crate::validate::check_plan;

/// Step 1: `(o, a, b), (o, b, c)` becomes `(o, a, c)`, or nothing when `a = c`. Always valid:
/// the merged action picks through the first action's picking tunnel and places through the
/// second's placing tunnel, with every other object where it was.
pub fn merge_consecutive(actions: &[Action]) -> Vec<Action> {
    let mut out: Vec<Action> = Vec::with_capacity(actions.len());
    for &a in actions {
        match out.last_mut() {
            Some(last) if last.object == a.object => {
                last.to = a.to;
                if same_position(last.from, last.to, 0.0) {
                    out.pop();
                }
            }
            _ => out.push(a),
        }
    }
    out
}

/// Step 2: for actions `t < u` on the same object with only other objects' actions between,
/// replace `t` by `(from_t, to_u)` and drop `u` when the whole plan stays valid; repeat until no
/// pair merges. Consecutive merges (step 1) are applied after each change.
pub fn merge_pairs(scene: &Scene, actions: &[Action]) -> Vec<Action> {
    let mut plan = merge_consecutive(actions);
    'again: loop {
        for t in 0..plan.len() {
            let o = plan[t].object;
            let Some(u) = (t + 1..plan.len()).find(|&u| plan[u].object == o) else {
                continue;
            };
            if u == t + 1 {
                continue;
            }
            let mut candidate = plan.clone();
            candidate[t].to = plan[u].to;
            candidate.remove(u);
            let candidate = merge_consecutive(&candidate);
            if check_plan(scene, &candidate).is_ok() {
                plan = candidate;
                continue 'again;
            }
        }
        return plan;
    }
}

/// Both steps, in the paper's order.
pub fn post_optimise(scene: &Scene, actions: &[Action]) -> Vec<Action> {
    // `merge_pairs` starts with step 1.
    merge_pairs(scene, actions)
}
