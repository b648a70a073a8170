//! Placeholder lib
pub mod geometry;
pub mod plan;
pub mod planner;
pub mod scene;
