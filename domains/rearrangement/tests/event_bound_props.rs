//! The event bound (docs/MODEL.md, *Metrics and lower bounds*): the cheapest set of objects
//! moving twice or more whose event graph is acyclic. Exact, it equals the two-move bound that
//! enumerates every set; with any node budget it is at most the exact value and never less than
//! where it starts; and no plan the judge accepts, however often it moves objects, has fewer
//! steps than the tight bound that includes it.

use std::time::Duration;

use proptest::prelude::*;
use rearrangement::bounds::{EVENT_BOUND_SEARCH_NODES, event_set_bounds, off_goal_count};
use rearrangement::generate::{SuiteParams, instance, try_instance};
use rearrangement::planner::PlanOptions;
use rearrangement::planners::fvs::two_move_bound;
use rearrangement::registry::planner_by_name;
use rearrangement::validate::{feedback_vertex_bounds, lower_bounds, precedence_graph, validate};

#[test]
fn the_event_bound_lifts_the_tight_bound_where_the_two_move_bound_does() {
    // Scaled suite, 10 objects, density 8, instance 1: the minimum feedback vertex set has 3
    // objects, but every set of 3 or 4 leaves a cycle in the event graph (the two-move bound,
    // which enumerates all sets, says 5).
    let s = instance(&SuiteParams::scaled_density(10, 8.0), 10, 0, 1);
    let fvs = feedback_vertex_bounds(&precedence_graph(&s), u64::MAX);
    assert_eq!(fvs.lower, 3);
    let e = event_set_bounds(&s, fvs.lower, EVENT_BOUND_SEARCH_NODES).expect("10 objects");
    assert!(e.exact);
    assert_eq!(e.lower, 5);
    let lb = lower_bounds(&s);
    assert_eq!(lb.steps_tight, lb.steps + 5);
    assert_eq!(two_move_bound(&s), Some(lb.steps + 5));
    assert!(lb.steps_tight_exact);
}

#[test]
fn scenes_beyond_64_objects_keep_the_feedback_vertex_set_bound() {
    let s = instance(&SuiteParams::scaled_density(65, 6.0), 65, 0, 0);
    assert!(event_set_bounds(&s, 0, 10).is_none());
    let fvs = feedback_vertex_bounds(
        &precedence_graph(&s),
        rearrangement::validate::TIGHT_BOUND_SEARCH_NODES,
    );
    assert_eq!(lower_bounds(&s).steps_tight, off_goal_count(&s) + fvs.lower);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Exact, the event bound is the two-move bound (which tries every set); the set it returns
    /// has an acyclic event graph of that cost; with a node budget it proves no more, and no
    /// less than where it starts.
    #[test]
    fn the_search_agrees_with_enumeration(
        objects in 4usize..=13,
        dense in proptest::bool::ANY,
        index in 0usize..40,
        budget in 0u64..200,
    ) {
        let params = SuiteParams::scaled_density(objects, if dense { 8.0 } else { 6.0 });
        let scene = try_instance(&params, objects, 3, index).expect("the suite generates");
        let fvs = feedback_vertex_bounds(&precedence_graph(&scene), u64::MAX).lower;
        let exact = event_set_bounds(&scene, fvs, u64::MAX).expect("few objects");
        prop_assert!(exact.exact);
        prop_assert!(exact.lower >= fvs);
        let steps = off_goal_count(&scene);
        if steps == objects {
            // Every object away from its goal: each member costs one, as in the enumeration.
            prop_assert_eq!(two_move_bound(&scene), Some(steps + exact.lower));
            prop_assert_eq!(exact.set.as_ref().map(Vec::len), Some(exact.lower));
        }
        let cut = event_set_bounds(&scene, fvs, budget).expect("few objects");
        prop_assert!(cut.lower <= exact.lower && cut.lower >= fvs);
        prop_assert!(cut.nodes <= budget.max(1));
        if cut.exact {
            prop_assert_eq!(cut.lower, exact.lower);
        }
    }

    /// Plans that move objects three times or more (MS-MCTS, the baselines) are never shorter
    /// than the tight bound with the event bound in it.
    #[test]
    fn no_plan_beats_the_tight_bound(
        objects in 4usize..=9,
        index in 0usize..40,
        planner in prop::sample::select(vec!["ms-mcts", "birrt-mrs", "perts-cirs", "optimal"]),
    ) {
        let params = SuiteParams::scaled_density(objects, 8.0);
        let scene = try_instance(&params, objects, 5, index).expect("the suite generates");
        let options = PlanOptions {
            time_limit: Some(Duration::from_secs(20)),
            iterations: Some(4_000),
            anytime: false,
            cancel: None,
        };
        let planned = planner_by_name(planner).expect("known planner").plan(&scene, &options, 0);
        prop_assume!(planned.is_ok());
        let m = validate(&scene, &planned.expect("planned").actions);
        prop_assert!(m.is_ok(), "{:?}", m.err());
        let m = m.expect("valid");
        prop_assert!(m.steps >= lower_bounds(&scene).steps_tight);
    }
}
