//! The tight step bound is a lower bound, whatever its node budget: never above the minimum
//! feedback vertex set of random graphs small enough to solve by brute force, never above the
//! steps of a plan the judge accepts, and the optimality gap every plan reports is the plan's
//! steps minus it (docs/MODEL.md, *Metrics and lower bounds*).

use std::time::Duration;

use proptest::prelude::*;
use rearrangement::generate::{SuiteParams, find_cycle, try_instance};
use rearrangement::planner::PlanOptions;
use rearrangement::registry::planner_by_name;
use rearrangement::validate::{feedback_vertex_bounds, lower_bounds, precedence_graph, validate};

/// Whether `graph` without the nodes of `removed` (a mask) has no cycle.
fn acyclic_without(graph: &[Vec<usize>], removed: u32) -> bool {
    let keep = |v: usize| removed >> v & 1 == 0;
    let sub: Vec<Vec<usize>> = (0..graph.len())
        .map(|v| {
            if keep(v) {
                graph[v].iter().copied().filter(|&w| keep(w)).collect()
            } else {
                Vec::new()
            }
        })
        .collect();
    find_cycle(&sub).is_none()
}

/// The minimum feedback vertex set by trying every node set.
fn brute_fvs(graph: &[Vec<usize>]) -> usize {
    let n = graph.len();
    (0u32..1 << n)
        .filter(|&m| acyclic_without(graph, m))
        .map(|m| m.count_ones() as usize)
        .min()
        .unwrap_or(n)
}

/// A random directed graph on `n` nodes: each ordered pair (loops included) an edge with
/// probability `p` percent, drawn from `bits`.
fn graph(n: usize, p: u32, bits: &[u32]) -> Vec<Vec<usize>> {
    let mut g = vec![Vec::new(); n];
    for v in 0..n {
        for w in 0..n {
            // Loops rarely: they force their node and would make the bound trivially tight.
            let q = if v == w { p / 8 } else { p };
            if bits[v * n + w] % 100 < q {
                g[v].push(w);
            }
        }
    }
    g
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// With any budget, the bound proven is at most the minimum and the set found is a feedback
    /// vertex set at least as large; a search that says it finished is exact; a larger budget
    /// never proves less.
    #[test]
    fn the_bound_never_exceeds_the_minimum(
        n in 0usize..=12,
        p in 10u32..90,
        bits in proptest::collection::vec(0u32..100, 144),
        budget in 0u64..64,
    ) {
        let g = graph(n, p, &bits);
        let exact = brute_fvs(&g);
        let b = feedback_vertex_bounds(&g, budget);
        prop_assert!(b.lower <= exact && exact <= b.set.len(), "{:?} vs {}", b, exact);
        let mask = b.set.iter().fold(0u32, |m, &v| m | 1 << v);
        prop_assert!(acyclic_without(&g, mask), "{:?} is not a feedback vertex set", b.set);
        if b.exact {
            prop_assert_eq!((b.lower, b.set.len()), (exact, exact));
        }
        let more = feedback_vertex_bounds(&g, budget * 4 + 1);
        prop_assert!(more.lower >= b.lower, "{:?} then {:?}", b, more);
        let full = feedback_vertex_bounds(&g, u64::MAX);
        prop_assert!(full.exact);
        prop_assert_eq!((full.lower, full.set.len()), (exact, exact));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3))]

    /// On scaled scenes of tens of objects, where the graph is too large for brute force, the
    /// bound (with any budget) stays at or below the steps of the plans the judge accepts, and
    /// the gap reported is steps minus the bound.
    #[test]
    fn plans_of_tens_of_objects_stay_at_or_above_the_bound(
        index in 0usize..1000,
        objects in 20usize..=28,
        budget in 0u64..3000,
    ) {
        let params = SuiteParams::scaled_density(objects, 8.0);
        let scene = try_instance(&params, objects, 7, index).expect("the suite generates");
        let options = PlanOptions {
            time_limit: Some(Duration::from_secs(30)),
            iterations: Some(2_000),
            anytime: false,
            cancel: None,
        };
        let planner = planner_by_name("ms-mcts-fvs").expect("ms-mcts-fvs");
        let planned = planner.plan(&scene, &options, 0);
        prop_assume!(planned.is_ok());
        let actions = planned.expect("planned").actions;
        let m = validate(&scene, &actions);
        prop_assert!(m.is_ok(), "{:?}", m.err());
        let m = m.expect("valid");
        let tight = lower_bounds(&scene).steps_tight;
        prop_assert_eq!(m.lower_bound_steps_tight, Some(tight));
        prop_assert_eq!(m.optimality_gap, Some(m.steps as i64 - tight as i64));
        prop_assert!(m.steps >= tight);
        let cut = feedback_vertex_bounds(&precedence_graph(&scene), budget);
        prop_assert!(m.lower_bound_steps + cut.lower <= tight);
    }
}
