//! Planners by name: the names the command line and the benchmark accept.

use crate::planner::Planner;
use crate::planners::birrt_mrs::BirrtMrs;
use crate::planners::ms_mcts::buffers::BufferParams;
use crate::planners::ms_mcts::{MAX_THREADS, MsMcts, MsMctsConfig, StageOrder};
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
        "ms-mcts-fvs" => MsMctsConfig::fvs(),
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

/// Why a number of search threads is refused for a planner (see [`check_threads`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ThreadsError {
    /// Not in `1..=MAX_THREADS`.
    #[error("must be between 1 and {MAX_THREADS}, got {0}")]
    OutOfRange(usize),
    /// More than one thread for a planner that plans on one thread.
    #[error(
        "{planner} plans on one thread; more than one thread applies to the MS-MCTS family only \
         (the planners built on its stage searches: {family})",
        family = threaded_planners().join(", ")
    )]
    SingleThreaded {
        /// The planner's name.
        planner: String,
    },
}

/// Whether the planner called `name` can search with several threads: the MS-MCTS family
/// (`ms-mcts`, its ablations and variants, `ms-mcts-fvs` included), whose stage searches then
/// run as lockstep parallel searches. `optimal` and the baselines plan on one thread.
pub fn supports_threads(name: &str) -> bool {
    ms_mcts_config(name).is_some()
}

/// The registered planners that [`supports_threads`], in the order of [`PLANNER_NAMES`].
pub fn threaded_planners() -> Vec<&'static str> {
    PLANNER_NAMES
        .iter()
        .copied()
        .filter(|n| supports_threads(n))
        .collect()
}

/// Checks a number of search threads for the planner called `name`: `1..=MAX_THREADS`, and 1
/// only for a planner that does not [`supports_threads`].
pub fn check_threads(name: &str, threads: usize) -> Result<(), ThreadsError> {
    if threads == 0 || threads > MAX_THREADS {
        return Err(ThreadsError::OutOfRange(threads));
    }
    if threads > 1 && !supports_threads(name) {
        return Err(ThreadsError::SingleThreaded {
            planner: name.to_string(),
        });
    }
    Ok(())
}

/// The planner called `name` with every stage search run by `threads` trees on as many threads
/// ([`MsMcts::with_threads`]), or `None` for an unknown name. A planner outside the MS-MCTS
/// family is returned as it is (one thread): call [`check_threads`] first to refuse it.
pub fn planner_with_threads(name: &str, threads: usize) -> Option<Box<dyn Planner>> {
    match ms_mcts_config(name) {
        Some(c) => Some(Box::new(MsMcts::new(name, c).with_threads(threads))),
        None => planner_by_name(name),
    }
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

    #[test]
    fn threads_are_checked_by_range_and_family() {
        assert_eq!(check_threads("ms-mcts", 1), Ok(()));
        assert_eq!(check_threads("ms-mcts-fvs", MAX_THREADS), Ok(()));
        assert_eq!(check_threads("birrt-mrs", 1), Ok(()));
        assert_eq!(
            check_threads("ms-mcts", 0),
            Err(ThreadsError::OutOfRange(0))
        );
        assert_eq!(
            check_threads("ms-mcts", MAX_THREADS + 1),
            Err(ThreadsError::OutOfRange(MAX_THREADS + 1))
        );
        let e = check_threads("optimal", 2).unwrap_err();
        assert_eq!(
            e.to_string(),
            "optimal plans on one thread; more than one thread applies to the MS-MCTS family \
             only (the planners built on its stage searches: ms-mcts, ms-mcts-discrete, \
             ms-mcts-random-order, ms-mcts-no-postopt, ms-mcts-restarts, ms-mcts-fvs, \
             ms-mcts-fvs-exec, ms-mcts-random-permutation)"
        );
        assert!(check_threads("perts-cirs", 2).is_err());
        for &name in PLANNER_NAMES {
            assert_eq!(planner_with_threads(name, 2).unwrap().name(), name);
        }
        assert!(planner_with_threads("nope", 2).is_none());
    }
}
