//! Scenario runner: MuJoCo simulation with the aRNS in the loop, sensing, and recorders.
//!
//! Layout: `scenario` (files → validated config), `sense` (MuJoCo contacts → aRNS input),
//! `run` (the control loop), `record` (sinks: CSV, summary JSON, Rerun `.rrd`).

pub mod baseline;
pub mod catalog;
pub mod record;
pub mod replay;
pub mod run;
pub mod scenario;
pub mod script;
pub mod sense;
pub mod sweep;
pub mod thermal;
