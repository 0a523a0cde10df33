//! lanegame: adaptive robust level-k game-theoretic lane changing, run inside SUMO.
//!
//! The crate is layered so that the architecture is visible from the tree:
//!
//! - a pure decision core with no I/O and no hidden randomness:
//!   [`config`] (validated parameters), [`model`] (vehicle state, bicycle model,
//!   action set), [`geometry`] (oriented rectangles, separating-axis tests, road),
//!   [`game`] (reward, decision tree, level-k policies, belief update) and
//!   [`planner`] (nominal / adaptive / robust max-min decision);
//! - [`sim`]: the simulators the controller runs against, the kinematic
//!   backend and SUMO through libsumo ([`sim::sumo`] is the only place pyo3 appears; the
//!   Python package, `python/`, wraps the library from the other side);
//! - [`cosim`]: the control loop between them, written once against [`sim::Simulator`];
//! - [`experiment`]: scenario files, runs and their records; [`report`]: aggregates, tables, plots;
//! - the command line on top ([`cli`]); [`fuzz`]: hostile inputs for the loaders.

#![warn(missing_docs)]

pub mod cli;
pub mod config;
pub mod cosim;
pub mod error;
pub mod experiment;
pub mod fuzz;
pub mod game;
pub mod geometry;
pub mod model;
pub mod planner;
pub mod report;
pub mod sim;

pub use error::{Error, Result};
