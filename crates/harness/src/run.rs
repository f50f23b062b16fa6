//! A scenario run to its end: [`Simulation::step`] until `duration_s`, each step's record
//! and events fed to the recorders through one [`FanOut`], beside a [`SummaryRecorder`].

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::prepare::Prepared;
use crate::record::summary::{Summary, SummaryRecorder};
use crate::record::{FanOut, Recorder};
use crate::simulation::{Simulation, Status};

/// Runtime options.
#[derive(Debug, Default)]
pub struct RunOptions<'a> {
    /// Set to a signal number (non-zero) to stop at the next step.
    pub interrupt: Option<&'a AtomicUsize>,
}

/// Run a prepared scenario with its own controller, feeding every recorder. Recorders are
/// finished (complete or not) before returning; recorder I/O errors end the run with `Err`
/// (the first one; the others are dropped).
///
/// A start-up failure (MuJoCo, aRNS configuration) is a run that failed at t = 0; a MuJoCo
/// error or a divergence ends the run early: all are in [`Summary::status`], with the trace
/// up to there kept and marked incomplete.
pub fn run(
    prep: &Prepared,
    recorders: &mut [&mut dyn Recorder],
    opts: &RunOptions<'_>,
) -> std::io::Result<Summary> {
    let mut summary = SummaryRecorder::new(&prep.scenario);
    let mut sinks: Vec<&mut dyn Recorder> = Vec::with_capacity(recorders.len() + 1);
    sinks.extend(recorders.iter_mut().map(|r| &mut **r as &mut dyn Recorder));
    sinks.push(&mut summary);
    let mut fan = FanOut::new(sinks);
    let (status, warnings) = match Simulation::new(prep) {
        Ok(mut sim) => {
            let status = run_steps(&mut sim, &mut fan, prep.scenario.steps(), opts);
            (status, sim.mujoco_warnings())
        }
        Err(e) => (
            Status::Failed {
                t: 0.0,
                message: e.to_string(),
            },
            Vec::new(),
        ),
    };
    fan.finish(status == Status::Completed)?;
    Ok(summary.summary(status, warnings))
}

/// Step `sim` up to `steps` times into `fan`; returns how the run ended. Stops early on an
/// interrupt (checked before each step), a MuJoCo error, a divergence or a recorder error
/// (the run's error is then the recorder's, reported by [`FanOut::finish`]).
pub fn run_steps(
    sim: &mut Simulation,
    fan: &mut FanOut<'_>,
    steps: u64,
    opts: &RunOptions<'_>,
) -> Status {
    for _ in 0..steps {
        if let Some(status) = interrupted(sim, opts) {
            return status;
        }
        if !step_into(sim, fan) {
            break;
        }
    }
    sim.ended().cloned().unwrap_or(Status::Completed)
}

/// The interrupted status of `sim` if a signal has been raised.
fn interrupted(sim: &Simulation, opts: &RunOptions<'_>) -> Option<Status> {
    let signal = opts.interrupt.map_or(0, |f| f.load(Ordering::Relaxed));
    (signal != 0).then(|| Status::Interrupted {
        t: sim.time_s(),
        signal: signal as i32,
    })
}

/// One step of `sim` fed to `fan`; false when the run cannot go on (it ended, failed, or a
/// recorder failed).
fn step_into(sim: &mut Simulation, fan: &mut FanOut<'_>) -> bool {
    match sim.step() {
        Ok(outcome) => {
            fan.record_step(&outcome.record);
            for ev in outcome.events {
                fan.record_event(ev);
            }
            outcome.ended.is_none() && fan.is_ok()
        }
        Err(_) => false,
    }
}

/// One run of [`run_lockstep`]: the prepared scenario and its recorders.
pub type LockstepRun<'p, 'r> = (&'p Prepared, Vec<&'r mut dyn Recorder>);

/// Several prepared scenarios stepped in lockstep: step k of every run before step k + 1 of
/// any, each run into its own recorders and summary (in `runs` order), so that recorders
/// sharing one live stream see the runs advance together. A run that ends early (start-up
/// failure, MuJoCo error, divergence, recorder error) stops while the others go on; an
/// interrupt stops every run at the same step. Each run's recorders are finished and its
/// summary made as in [`run`]; the first recorder error is returned.
pub fn run_lockstep(
    runs: Vec<LockstepRun<'_, '_>>,
    opts: &RunOptions<'_>,
) -> std::io::Result<Vec<Summary>> {
    let mut summaries: Vec<SummaryRecorder> = runs
        .iter()
        .map(|(prep, _)| SummaryRecorder::new(&prep.scenario))
        .collect();
    let mut lanes = Vec::with_capacity(runs.len());
    for ((prep, recorders), summary) in runs.into_iter().zip(summaries.iter_mut()) {
        let mut sinks: Vec<&mut dyn Recorder> = Vec::with_capacity(recorders.len() + 1);
        sinks.extend(recorders.into_iter().map(|r| r as &mut dyn Recorder));
        sinks.push(summary);
        let (sim, status) = match Simulation::new(prep) {
            Ok(sim) => (Some(sim), None),
            Err(e) => (
                None,
                Some(Status::Failed {
                    t: 0.0,
                    message: e.to_string(),
                }),
            ),
        };
        lanes.push((sim, status, FanOut::new(sinks), prep.scenario.steps()));
    }
    let longest = lanes.iter().map(|l| l.3).max().unwrap_or(0);
    for k in 0..longest {
        let mut any = false;
        for (sim, status, fan, steps) in &mut lanes {
            let Some(sim) = sim.as_mut().filter(|_| status.is_none() && k < *steps) else {
                continue;
            };
            any = true;
            if let Some(s) = interrupted(sim, opts) {
                *status = Some(s);
            } else if !step_into(sim, fan) {
                *status = Some(sim.ended().cloned().unwrap_or(Status::Completed));
            }
        }
        if !any {
            break;
        }
    }
    let mut ends = Vec::with_capacity(lanes.len());
    let mut first_err = None;
    for (sim, status, fan, _) in lanes {
        let status = status
            .or_else(|| sim.as_ref().and_then(|s| s.ended().cloned()))
            .unwrap_or(Status::Completed);
        if let Err(e) = fan.finish(status == Status::Completed) {
            first_err.get_or_insert(e);
        }
        let warnings = sim.map(|s| s.mujoco_warnings()).unwrap_or_default();
        ends.push((status, warnings));
    }
    if let Some(e) = first_err {
        return Err(e);
    }
    Ok(summaries
        .into_iter()
        .zip(ends)
        .map(|(summary, (status, warnings))| summary.summary(status, warnings))
        .collect())
}
