//! The tight step bound's search budget against the suites the project benchmarks: how many
//! search nodes the exact minimum feedback vertex set needs, beside the budget the validator
//! gives it (docs/MODEL.md, *Metrics and lower bounds*). The numbers in docs/MODEL.md come from
//! `cargo test -p msmcts-rearrangement --test tight_bound_budget -- --ignored --nocapture`.

use rearrangement::generate::{SuiteParams, try_instance};
use rearrangement::scene::Scene;
use rearrangement::validate::{TIGHT_BOUND_SEARCH_NODES, feedback_vertex_bounds, precedence_graph};

/// The fewest search nodes with which the search finishes (it is deterministic, and a search
/// that finishes within a budget finishes within any larger one), or `None` beyond the
/// validator's budget.
fn nodes_needed(graph: &[Vec<usize>]) -> Option<u64> {
    if !feedback_vertex_bounds(graph, TIGHT_BOUND_SEARCH_NODES).exact {
        return None;
    }
    let (mut lo, mut hi) = (1, TIGHT_BOUND_SEARCH_NODES);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if feedback_vertex_bounds(graph, mid).exact {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    Some(lo)
}

fn most_needed(params: impl Fn(usize) -> SuiteParams, counts: &[usize], per_count: usize) -> u64 {
    let mut most = 0;
    for &n in counts {
        for i in 0..per_count {
            let scene = try_instance(&params(n), n, 0, i).expect("the suite generates");
            let needed = nodes_needed(&precedence_graph(&scene));
            assert!(
                needed.is_some(),
                "{n} objects, instance {i}: bound not exact"
            );
            most = most.max(needed.unwrap_or(0));
        }
    }
    most
}

/// The paper's suite (seed 0, 80 per count) and the scaled suite (seed 0, 20 per count, up to 32
/// objects, and at 40 and 60 objects at density 6 and 8) get the exact bound.
#[test]
#[ignore = "a sweep over 700 scenes; run with --ignored to reproduce docs/MODEL.md"]
fn the_benchmarked_suites_get_the_exact_bound() {
    let paper = most_needed(|_| SuiteParams::paper(), &[4, 5, 6, 7, 8], 80);
    println!("paper suite, 400 instances: at most {paper} search nodes");
    for counts in [&[9, 10, 11, 12, 13, 14, 15, 16][..], &[20], &[24], &[32]] {
        let most = most_needed(SuiteParams::scaled, counts, 20);
        println!("scaled suite, objects {counts:?}: at most {most} search nodes");
    }
    for density in [6.0, 8.0] {
        for n in [40, 60] {
            let most = most_needed(|n| SuiteParams::scaled_density(n, density), &[n], 20);
            println!("scaled suite, density {density}, {n} objects: at most {most} search nodes");
        }
    }
    // Any directory of instance files too, e.g. the authors' converted instances
    // (`MSMCTS_INSTANCES=authors`).
    if let Some(dir) = std::env::var_os("MSMCTS_INSTANCES") {
        let mut most = 0;
        let mut files = 0;
        for entry in std::fs::read_dir(&dir).expect("MSMCTS_INSTANCES is a directory") {
            let path = entry.expect("a directory entry").path();
            if path.extension().is_none_or(|x| x != "json") {
                continue;
            }
            let text = std::fs::read_to_string(&path).expect("readable");
            let scene = Scene::from_json(&text).expect("a valid instance");
            let needed = nodes_needed(&precedence_graph(&scene));
            assert!(needed.is_some(), "{}: bound not exact", path.display());
            most = most.max(needed.unwrap_or(0));
            files += 1;
        }
        println!(
            "{}: {files} instances, at most {most} search nodes",
            dir.to_string_lossy()
        );
    }
    println!("budget: {TIGHT_BOUND_SEARCH_NODES}");
}
