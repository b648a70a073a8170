//! Planners by name: the names the command line and the benchmark accept.

use crate::planner::Planner;
use crate::planners::ms_mcts::buffers::BufferParams;
use crate::planners::ms_mcts::{MsMcts, MsMctsConfig, StageOrder};
use crate::planners::optimal::{Optimal, OptimalParams};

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
    "optimal",
];

/// What `msmcts bench` runs without `--planners`: `ms-mcts`, its ablations and its variants.
pub const BENCH_DEFAULT_PLANNERS: &[&str] = PLANNER_NAMES;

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
        "ms-mcts-no-postopt" => MsMctsConfig {
            post_optimise: false,
            ..paper
        },
        "ms-mcts-restarts" => MsMctsConfig {
            goal_first: true,
            step_cost: 20.0,
            restarts: 8,
            ..paper
        },
        "ms-mcts-fvs" => MsMctsConfig {
            tight_first: true,
            ..paper
        },
        _ => return None,
    })
}

/// The planner called `name`, or `None` for an unknown name.
pub fn planner_by_name(name: &str) -> Option<Box<dyn Planner>> {
    if name == "optimal" {
        return Some(Box::new(Optimal::new(name, OptimalParams::default())));
    }
    ms_mcts_config(name).map(|c| Box::new(MsMcts::new(name, c)) as Box<dyn Planner>)
}
