//! Experiments on top of the control loop: scenario files, single runs and their
//! records, and (in later modules) comparisons and sweeps.

pub mod naming;
pub mod record;
pub mod run;
pub mod runner;
pub mod scenario;
pub mod study;
pub mod sweep;

pub use record::{RunRecord, RunStatus};
pub use run::{Backend, RunRequest, run};
pub use scenario::{LoadedScenario, Scenario, ScenarioKind};

/// The ego's vehicle id in every backend.
pub const EGO_ID: &str = "ego";
