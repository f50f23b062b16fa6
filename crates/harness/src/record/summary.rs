//! [`SummaryRecorder`]: the `--summary` JSON of a run, built from the steps and events every
//! other sink receives (peaks, saturated steps, transitions, final classes).

use serde::Serialize;

use super::{Channel, Event, EventKind, Recorder, StepRecord};
use crate::scenario::Scenario;
use crate::simulation::Status;

/// One pain-class transition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Transition {
    /// Simulated time of the first step in the new class, s.
    pub t: f64,
    pub channel: Channel,
    pub from: u8,
    pub to: u8,
}

/// Peak values over the run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Peak {
    pub depth_m: f64,
    pub force_n: f64,
    pub stress_pa: f64,
}

/// What the run did: the `--summary` JSON.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub duration_s: f64,
    pub steps: u64,
    pub timestep_s: f64,
    pub complete: bool,
    pub status: Status,
    pub transitions: Vec<Transition>,
    pub peak: Peak,
    /// Steps in which at least one joint torque was saturated.
    pub saturated_steps: u64,
    /// MuJoCo warnings raised during the run (name, count).
    pub mujoco_warnings: Vec<(String, i32)>,
    pub final_pain_class: u8,
    pub final_thermal_class: u8,
}

/// A sink that accumulates a [`Summary`]; [`SummaryRecorder::summary`] completes it with how
/// the run ended.
#[derive(Debug, Clone)]
pub struct SummaryRecorder {
    summary: Summary,
}

impl SummaryRecorder {
    /// An empty summary of `scenario` (no steps, classes I and normal).
    pub fn new(scenario: &Scenario) -> Self {
        SummaryRecorder {
            summary: Summary {
                scenario: scenario.name.clone(),
                duration_s: scenario.duration_s,
                steps: 0,
                timestep_s: scenario.timestep_s,
                complete: false,
                status: Status::Completed,
                // Room for 1024 transitions before the list grows (an allocation in a step).
                transitions: Vec::with_capacity(1024),
                peak: Peak::default(),
                saturated_steps: 0,
                mujoco_warnings: Vec::new(),
                final_pain_class: 1,
                final_thermal_class: 1,
            },
        }
    }

    /// The summary so far, completed with the run's `status` and its MuJoCo warnings;
    /// `complete` is `status == Completed`.
    pub fn summary(&self, status: Status, mujoco_warnings: Vec<(String, i32)>) -> Summary {
        let mut s = self.summary.clone();
        s.complete = status == Status::Completed;
        s.status = status;
        s.mujoco_warnings = mujoco_warnings;
        s
    }
}

impl Recorder for SummaryRecorder {
    fn record_step(&mut self, r: &StepRecord<'_>) -> std::io::Result<()> {
        let s = &mut self.summary;
        s.peak.depth_m = s.peak.depth_m.max(r.depth_m);
        s.peak.force_n = s.peak.force_n.max(r.force_n);
        s.peak.stress_pa = s.peak.stress_pa.max(r.stress_pa);
        if r.saturated > 0 {
            s.saturated_steps += 1;
        }
        s.steps = r.step + 1;
        s.final_pain_class = r.pain_class;
        s.final_thermal_class = r.thermal_class;
        Ok(())
    }

    fn record_event(&mut self, ev: &Event) -> std::io::Result<()> {
        if let EventKind::Transition { channel, from, to } = ev.kind {
            self.summary.transitions.push(Transition {
                t: ev.t_s,
                channel,
                from,
                to,
            });
        }
        Ok(())
    }

    fn finish(&mut self, _complete: bool) -> std::io::Result<()> {
        Ok(())
    }
}
