//! Planners by name: the names the command line and the benchmark accept.

use crate::planner::Planner;
use crate::planners::birrt_mrs::BirrtMrs;
use crate::planners::ms_mcts::buffers::BufferParams;
use crate::planners::ms_mcts::{MsMcts, MsMctsConfig, StageOrder};
use crate::planners::optimal::{Optimal, OptimalParams};
use crate::planners::perts_cirs::PertsCirs;

/// The planner `msmcts plan` uses when none is named: the variant that wins the benchmark on
/// every metric (docs/BENCHMARKS.md); the paper's algorithm stays available as `ms-mcts`.
pub const DEFAULT_PLANNER: &str = "ms-mcts-fvs";

/// Every planner name, in the order the benchmark reports them.
pub const PLANNER_NAMES: &[&str] = &[
    "ms-mcts",
    "ms-mcts-discrete",
    "ms-mcts-random-order",
    "ms-mcts-no-postopt",
    "ms-mcts-restarts",
    "ms-mcts-fvs",
    "ms-mcts-fvs-exec",
    "ms-mcts-random-permutation",
    "optimal",
    "birrt-mrs",
    "perts-cirs",
];

/// The baselines of the paper's Table I, as the paper's authors implemented them.
pub const BASELINE_PLANNERS: &[&str] = &["birrt-mrs", "perts-cirs"];

/// What `msmcts bench` runs without `--planners`: `ms-mcts`, its ablations and its variants
/// (the MS-MCTS family; not `ms-mcts-random-permutation`, which only shows what a stage order
/// that ignores the goal dependency graph does). The baselines run only when named (or with
/// `--planners all`): their failures take the whole budget.
pub const BENCH_DEFAULT_PLANNERS: &[&str] = &[
    "ms-mcts",
    "ms-mcts-discrete",
    "ms-mcts-random-order",
    "ms-mcts-no-postopt",
    "ms-mcts-restarts",
    "ms-mcts-fvs",
    "ms-mcts-fvs-exec",
];

/// The ablations of the paper's Table II, with `ms-mcts` first.
pub const TABLE_II_PLANNERS: &[&str] = &[
    "ms-mcts",
    "ms-mcts-discrete",
    "ms-mcts-random-order",
    "ms-mcts-no-postopt",
];

/// The configuration behind an MS-MCTS planner name.
pub fn ms_mcts_config(name: &str) -> Option<MsMctsConfig> {
    let paper = MsMctsConfig::paper();
    Some(match name {
        "ms-mcts" => paper,
        "ms-mcts-discrete" => MsMctsConfig {
            buffers: BufferParams {
                sigma: 0.0,
                ..paper.buffers
            },
            ..paper
        },
        "ms-mcts-random-order" => MsMctsConfig {
            order: StageOrder::Random,
            ..paper
        },
        "ms-mcts-random-permutation" => MsMctsConfig {
            order: StageOrder::RandomPermutation,
            ..paper
        },
        "ms-mcts-no-postopt" => MsMctsConfig {
            post_optimise: false,
            ..paper
        },
        "ms-mcts-restarts" => MsMctsConfig {
            goal_first: true,
            step_cost: 20.0,
            restarts: 8,
            // The blocker chase and rollout scoring this variant was tuned with (before
            // `ms-mcts` followed Algorithm 2's per-pair proposals and left capped rollouts
            // unpenalised): with those two, its generated hard plans took 13.36 steps instead
            // of 13.19 (docs/BENCHMARKS.md, *Table II*).
            pair_proposals: false,
            cap_penalty: true,
            ..paper
        },
        "ms-mcts-fvs" => MsMctsConfig {
            tight_first: true,
            ..paper
        },
        "ms-mcts-fvs-exec" => MsMctsConfig {
            tight_first: true,
            exec_candidates: 8,
            ..paper
        },
        _ => return None,
    })
}

/// The planner called `name`, or `None` for an unknown name.
pub fn planner_by_name(name: &str) -> Option<Box<dyn Planner>> {
    match name {
        "birrt-mrs" => return Some(Box::new(BirrtMrs)),
        "perts-cirs" => return Some(Box::new(PertsCirs)),
        "optimal" => return Some(Box::new(Optimal::new(name, OptimalParams::default()))),
        _ => {}
    }
    ms_mcts_config(name).map(|c| Box::new(MsMcts::new(name, c)) as Box<dyn Planner>)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_name_is_registered_and_the_lists_nest() {
        for &name in PLANNER_NAMES {
            assert!(planner_by_name(name).is_some(), "{name}");
        }
        for &name in BENCH_DEFAULT_PLANNERS.iter().chain(TABLE_II_PLANNERS) {
            assert!(PLANNER_NAMES.contains(&name), "{name}");
        }
        assert!(!BENCH_DEFAULT_PLANNERS.contains(&"ms-mcts-random-permutation"));
        assert!(!TABLE_II_PLANNERS.contains(&"ms-mcts-random-permutation"));
    }
}
