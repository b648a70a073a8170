//! Every planner of the domain, one module each, all behind the one
//! [`Planner`](crate::planner::Planner) interface; they share the model (scene, geometry, plan)
//! and are judged by the same validator, which none of them calls to decide what to do.

pub mod baselines;
pub mod birrt_mrs;
pub mod check;
mod directions;
pub mod fvs;
pub mod ms_mcts;
pub mod optimal;
pub mod perts_cirs;
pub mod repair;
pub mod seeds;
