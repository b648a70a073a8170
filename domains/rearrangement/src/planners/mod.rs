//! Every planner of the domain, one module each, all behind the one
//! [`Planner`](crate::planner::Planner) interface; they share the model (scene, geometry, plan)
//! and are judged by the same validator, which none of them calls to decide what to do.

pub mod fvs;
pub mod ms_mcts;
pub mod optimal;
