//! Simulators the controller runs against.

pub mod sumo;
