//! Non-monotone object rearrangement in a confined shelf open only at the front, and the
//! Multi-Stage MCTS planner (Ren & Qureshi) that solves it, running on the [`mcts`] engine.
//!
//! The model: a floor `[0, W] x [0, D]` open at `y = 0`, discs that a robot at `p_m` (in front of
//! the opening) picks and places through straight tunnels of width `w`, one object at a time. It
//! is written out in full in the repository's `docs/MODEL.md` (the scene, tunnels and tolerances,
//! the rules of actions and plans, metrics and lower bounds, file formats, exit statuses, the
//! benchmark suite, the planners and the command line); this crate's docs cite it by section name.
//!
//! Data flows down this list, one module per idea (a module uses only those above it):
//! - [`geometry`]: tunnels and the tolerance predicates (hand-written fast path, tested
//!   against parry2d);
//! - [`obstacles`]: static obstacles (discs, oriented boxes) and their collision tests
//!   (fast paths tested against parry2d);
//! - [`body`]: object shapes (discs and boxes) at a pose and their collision tests (disc fast
//!   paths unchanged, boxes by the separating-axis test, tested against parry2d);
//! - [`scene`]: instance files and the checked [`scene::Scene`];
//! - [`plan`]: actions, metrics, certificates and plan files;
//! - [`dependency`]: the goal dependency graph (which goals must be filled before which);
//! - [`bounds`]: lower bounds on every plan (the precedence graph, its minimum feedback vertex
//!   set and the tight step bound);
//! - [`execution`]: minimal retrieval: the swept volume of a turn, free and executed reach,
//!   waypoints and length of every action's motion;
//! - [`validate`]: the judge: rules and metrics, with the lower bounds;
//! - [`generate`]: the paper's benchmark suite, seeded;
//! - [`planner`]: the one [`planner::Planner`] interface;
//! - [`planners`]: every planner, one module each, all behind [`planner::Planner`]:
//!   - [`planners::ms_mcts`]: the paper's Multi-Stage MCTS, its ablations and variants, with
//!     [`planners::ms_mcts::topology`] (stage order, paper IV-B),
//!     [`planners::ms_mcts::buffers`] (buffer proposal, Algorithm 1),
//!     [`planners::ms_mcts::stage`] (the single-stage search as an engine domain, Algorithm 2,
//!     IV-C) and [`planners::ms_mcts::postopt`] (post-optimisation, IV-D);
//!   - [`planners::fvs`]: the constructive plan behind the variant `ms-mcts-fvs`;
//!   - [`planners::optimal`]: the certified planner `optimal` (IDA* over a candidate set);
//! - [`registry`]: planners by name, on top of every planner;
//! - [`run`]: a planner in a worker thread under a deadline, its plan checked and written;
//! - [`render`]: SVG scenes and storyboards.
//!
//! # Plan, check, report
//!
//! ```
//! use std::time::Duration;
//! use rearrangement::planner::PlanOptions;
//! use rearrangement::registry::planner_by_name;
//! use rearrangement::scene::Scene;
//! use rearrangement::validate::validate;
//!
//! // Two discs that each block the other's way to its goal (the two-disc swap of docs/MODEL.md).
//! let scene = Scene::from_json(r#"{
//!   "workspace": {"width": 20.0, "depth": 20.0},
//!   "robot": {"home": [10.0, -2.0], "path_width": 4.0},
//!   "object_radius": 1.0,
//!   "objects": [
//!     {"id": "a", "start": [5.0, 5.0], "goal": [15.0, 15.0]},
//!     {"id": "b", "start": [15.0, 5.0], "goal": [5.0, 15.0]}
//!   ]
//! }"#)?;
//! let planner = planner_by_name("ms-mcts").expect("registered");
//! let options = PlanOptions {
//!     time_limit: Some(Duration::from_secs(5)),
//!     iterations: Some(50_000), // with a fixed seed: the same plan on every machine
//!     anytime: false,
//!     cancel: None,
//! };
//! let planned = planner.plan(&scene, &options, 7)?;
//! let metrics = validate(&scene, &planned.actions)?; // never trust a plan unchecked
//! assert_eq!(metrics.lower_bound_steps_tight, Some(3));
//! assert!(metrics.steps >= 3);
//! println!("{} steps, relocation {:.2}", metrics.steps, metrics.relocation_distance);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod body;
pub mod bounds;
pub mod dependency;
pub mod execution;
pub mod generate;
pub mod geometry;
pub mod obstacles;
pub mod plan;
pub mod planner;
pub mod planners;
pub mod registry;
pub mod render;
pub mod run;
pub mod scene;
pub mod validate;

#[cfg(test)]
mod test_scenes;
