//! The ranking of plans (steps, then executed distance, then relocation) and the lower bound on
//! an action's executed length that the tie-break prunes by.

use crate::execution::{execute, motion_length, totals, turn_angle};
use crate::geometry::Point;
use crate::plan::Action;
use crate::scene::Scene;

/// The cost plans are ranked by: fewer steps first, then the smaller executed distance
/// (docs/MODEL.md, *Execution*: minimal retrieval, as [`crate::execution::execute`] computes
/// it), then the smaller relocation distance. This is the one place the ranking is defined; the
/// search prunes by `Cost::lower_bound` and [`move_lower_bound`], which bound both distances
/// from below.
pub fn plan_cost(scene: &Scene, actions: &[Action]) -> PlanCost {
    let executed = totals(&execute(scene, actions)).executed;
    PlanCost {
        steps: actions.len(),
        cost: Cost {
            executed,
            relocation: actions.iter().map(Action::distance).sum(),
        },
    }
}

/// A plan's rank (see [`plan_cost`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanCost {
    /// Actions.
    pub steps: usize,
    /// The distances that break ties among plans of equal steps.
    pub cost: Cost,
}

/// The two distances of a plan (or of part of one), executed first.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cost {
    /// Executed gripper distance (minimal retrieval).
    pub executed: f64,
    /// Relocation distance.
    pub relocation: f64,
}

/// Slack of the distance comparisons (floating-point sums in a different order).
pub(super) const COST_EPS: f64 = 1e-9;

impl Cost {
    /// Whether `self` ranks strictly before `other`: less executed distance, or the same
    /// (within `1e-9`) and less relocation.
    pub fn better_than(&self, other: &Cost) -> bool {
        self.executed < other.executed - COST_EPS
            || (self.executed <= other.executed + COST_EPS
                && self.relocation < other.relocation - COST_EPS)
    }

    /// Whether no plan whose distances are at least `self` (a lower bound) can rank strictly
    /// before `best`.
    pub(super) fn cannot_beat(&self, best: &Cost) -> bool {
        !self.better_than(best)
    }

    pub(super) fn plus(&self, other: &Cost) -> Cost {
        Cost {
            executed: self.executed + other.executed,
            relocation: self.relocation + other.relocation,
        }
    }
}

/// A lower bound on the executed length of any action of `scene` that moves an object from
/// `from` to `to`, whatever the arrangement: the motion at the largest reach it may turn at.
///
/// *Proof.* By docs/MODEL.md, *Execution*, the motion's length is
/// `2 (d_f + d_t) - rho (2 - dtheta)` ([`motion_length`]) with the executed reach `rho` equal to
/// 0 when the turn `dtheta` is at least [`crate::execution::WIDE_TURN`] (= 2), and otherwise
/// the free reach, which lies in `[0, min(d_f, d_t)]` ([`crate::execution::TurnCase::free_reach`]
/// never goes beyond `max_reach`). For `dtheta < 2` the factor `2 - dtheta` is positive, so
/// the length falls as `rho` grows and is smallest at `rho = min(d_f, d_t)`; for a wide turn
/// it is `2 (d_f + d_t)` whatever happens. The same function evaluated at a larger reach gives
/// a value no larger in floating point too (multiplication and subtraction are monotone), so
/// the bound holds for the computed lengths, not only the exact ones. A property test checks
/// it against [`execute`] on random plans.
pub fn move_lower_bound(scene: &Scene, from: Point, to: Point) -> f64 {
    let home = scene.home;
    let reach = if turn_angle(home, from, to) < crate::execution::WIDE_TURN {
        (from - home).length().min((to - home).length())
    } else {
        0.0
    };
    motion_length(home, from, to, reach)
}
