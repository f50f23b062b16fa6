//! Scenario runner: MuJoCo simulation with the aRNS in the loop, sensing, and recorders.
//!
//! Layout: `scenario` (files → validated config), `compose` (`extends`/`set` of scenario
//! files), `schema` (their JSON Schema), `golden` (committed pain-class transitions), `prepare` (names resolved against the
//! model), `sense` (MuJoCo contacts → aRNS input), `controller` (the controller interface,
//! aRNS and baseline), `simulation` (one control step at a time), `run` (a scenario to its
//! end), `record` (sinks: CSV, summary JSON; the Rerun `.rrd` sink is the `arns-rerun`
//! crate). Sensor replay and atomic writes, which need no MuJoCo, are the `arns-io` crate.

pub mod baseline;
pub mod catalog;
pub mod compose;
pub mod controller;
pub mod golden;
pub mod prepare;
pub mod record;
pub mod run;
pub mod scenario;
pub mod schema;
pub mod script;
pub mod sense;
pub mod simulation;
pub mod sweep;
pub mod thermal;

pub use controller::{ContactStimulus, Controller, ControllerInput};
pub use simulation::{SimError, Simulation, Snapshot, Status, StepOutcome};
