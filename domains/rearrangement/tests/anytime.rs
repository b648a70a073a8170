//! `ms-mcts-fvs` with `--anytime` (docs/MODEL.md, *The planners*): with an iteration budget the
//! restarts are counted, so the same seed gives the same plan; the plan is never worse than the
//! first plan of the same seed, and the validator accepts it.

use proptest::prelude::*;
use rearrangement::generate::{SuiteParams, instance, paper_instance};
use rearrangement::planner::PlanOptions;
use rearrangement::planners::repair::RESTART_ITERATIONS;
use rearrangement::registry::planner_by_name;
use rearrangement::validate::validate;

fn anytime(iterations: u64) -> PlanOptions {
    PlanOptions {
        anytime: true,
        ..PlanOptions::iterations(iterations)
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// Three restarts on a scene of the paper's suite: valid, reproducible, never longer than
    /// the first plan.
    #[test]
    fn anytime_is_valid_reproducible_and_never_worse(
        objects in 4usize..=8,
        suite_seed in 0u64..1000,
        index in 0usize..80,
        seed in any::<u64>(),
    ) {
        let scene = paper_instance(objects, suite_seed, index);
        let planner = planner_by_name("ms-mcts-fvs").unwrap();
        let first = planner.plan(&scene, &PlanOptions::iterations(100_000), seed).unwrap();
        let a = planner.plan(&scene, &anytime(3 * RESTART_ITERATIONS), seed).unwrap();
        let m = validate(&scene, &a.actions).map_err(|v| TestCaseError::fail(v.to_string()))?;
        prop_assert!(m.steps <= first.actions.len(), "{} > {}", m.steps, first.actions.len());
        let b = planner.plan(&scene, &anytime(3 * RESTART_ITERATIONS), seed).unwrap();
        prop_assert_eq!(a.actions, b.actions);
    }
}

#[test]
fn anytime_beyond_sixteen_objects_searches_orders_reproducibly() {
    // 18 objects: the first restart is a search over event orders (planners/repair.rs).
    let scene = instance(&SuiteParams::scaled(18), 18, 0, 2);
    let planner = planner_by_name("ms-mcts-fvs").unwrap();
    let first = planner
        .plan(&scene, &PlanOptions::iterations(100_000), 1)
        .unwrap();
    validate(&scene, &first.actions).unwrap();
    let a = planner
        .plan(&scene, &anytime(RESTART_ITERATIONS), 1)
        .unwrap();
    let m = validate(&scene, &a.actions).unwrap();
    assert!(m.steps <= first.actions.len());
    let b = planner
        .plan(&scene, &anytime(RESTART_ITERATIONS), 1)
        .unwrap();
    assert_eq!(a.actions, b.actions);
}

#[test]
fn anytime_ruin_and_recreate_is_valid_reproducible_and_never_worse_at_24_objects() {
    // 24 objects at density 8: each restart of the budget starts with ruin and recreate of the
    // best plan so far (planners/repair.rs, `lns`).
    // (Measured: 42 steps first, 38 after one restart.)
    let scene = instance(&SuiteParams::scaled_density(24, 8.0), 24, 0, 2);
    let planner = planner_by_name("ms-mcts-fvs").unwrap();
    let first = planner
        .plan(&scene, &PlanOptions::iterations(8000), 0)
        .unwrap();
    let a = planner
        .plan(&scene, &anytime(RESTART_ITERATIONS), 0)
        .unwrap();
    let m = validate(&scene, &a.actions).unwrap();
    assert!(
        m.steps < first.actions.len(),
        "{} vs {}",
        m.steps,
        first.actions.len()
    );
    let b = planner
        .plan(&scene, &anytime(RESTART_ITERATIONS), 0)
        .unwrap();
    assert_eq!(a.actions, b.actions);
}

#[test]
fn anytime_beyond_sixteen_objects_redraws_at_every_other_restart() {
    // 26 objects at density 8, two restarts (measured): an event-order search at the second
    // restart too left 45 steps; redrawing the constructive plan there finds 42
    // (planners/repair.rs, `improve`).
    let scene = instance(&SuiteParams::scaled_density(26, 8.0), 26, 0, 13);
    let planner = planner_by_name("ms-mcts-fvs").unwrap();
    let a = planner
        .plan(&scene, &anytime(2 * RESTART_ITERATIONS), 0)
        .unwrap();
    let m = validate(&scene, &a.actions).unwrap();
    assert!(m.steps <= 42, "{} steps", m.steps);
    let b = planner
        .plan(&scene, &anytime(2 * RESTART_ITERATIONS), 0)
        .unwrap();
    assert_eq!(a.actions, b.actions);
}
