//! The loop state of a simulation: everything that changes from step to step apart from
//! MuJoCo's data and the controller, and the per-step work on it (robot state, contact
//! stimuli, divergence check, the step record).

use arns_core::spiking::Channel as SpikeChannel;
use mujoco::{Data, Warning};

use super::events::EventTracker;
use super::{SimError, Status};
use crate::controller::{ContactStimulus, Output};
use crate::prepare::Prepared;
use crate::record::{ContactViz, EventKind, PatchReading, SkinContactViz, StepRecord};
use crate::script::{Fired, Script};
use crate::sense::{ContactSample, TissueSensor};
use crate::thermal::ThermalSensor;

/// MuJoCo warnings that end a run as diverged, with what they mean.
pub(super) const DIVERGENCE_WARNINGS: [(Warning, &str); 4] = [
    (
        Warning::BadQacc,
        "mjWARN_BADQACC (unstable or NaN acceleration; MuJoCo reset the state)",
    ),
    (
        Warning::BadQvel,
        "mjWARN_BADQVEL (NaN or huge velocity; MuJoCo reset the state)",
    ),
    (
        Warning::BadQpos,
        "mjWARN_BADQPOS (NaN or huge position; MuJoCo reset the state)",
    ),
    (
        Warning::BadCtrl,
        "mjWARN_BADCTRL (joint torque beyond 1e10, MuJoCo zeroed it)",
    ),
];

/// Everything that changes from step to step, apart from MuJoCo's data and the controller.
#[derive(Debug, Clone)]
pub(super) struct LoopState {
    pub(super) k: u64,
    pub(super) script: Script,
    pub(super) fired: Fired,
    pub(super) thermal: ThermalSensor,
    pub(super) q: Vec<f64>,
    pub(super) qdot: Vec<f64>,
    pub(super) sample: ContactSample,
    /// Preallocated stimuli (one per patch); the first `n_contacts` are this step's.
    pub(super) contacts: Vec<ContactStimulus>,
    pub(super) n_contacts: usize,
    /// Normal force (N) and stress (Pa) measured at the end of the previous step.
    pub(super) measured: (f64, f64),
    pub(super) force_in_world: [f64; 3],
    /// With `robot.patches`: each patch's reading and each felt contact's measurement after
    /// this step's `mj_step2` (the first `n_skin`; the next step's previous contacts).
    pub(super) patch_readings: Vec<PatchReading>,
    pub(super) skin_contacts: Vec<SkinContactViz>,
    pub(super) n_skin: usize,
    pub(super) t_ac: f64,
    pub(super) events: EventTracker,
    pub(super) divergence_counts: [i32; 4],
    pub(super) ended: Option<Status>,
}

/// Every vector of a controller's output has one entry per joint.
pub(super) fn check_output(out: &Output, n: usize) -> Result<(), SimError> {
    let lens = [
        ("tau", out.tau.len()),
        ("q_d", out.q_d.len()),
        ("k_d", out.k_d.len()),
        ("tau_ff", out.tau_ff.len()),
    ];
    match lens.into_iter().find(|&(_, len)| len != n) {
        Some((field, got)) => Err(SimError::ControllerOutput {
            field,
            got,
            expected: n,
        }),
        None => Ok(()),
    }
}

impl LoopState {
    pub(super) fn read_robot(&mut self, data: &Data, prep: &Prepared) {
        let (qpos, qvel) = (data.qpos(), data.qvel());
        for i in 0..self.q.len() {
            self.q[i] = qpos[prep.qpos_adr[i]];
            self.qdot[i] = qvel[prep.dof_adr[i]];
        }
    }

    /// This step's stimuli from the sensor's sample (one patch: at most one stimulus).
    pub(super) fn fill_contacts(&mut self, sensor: &TissueSensor, dt: f64) {
        let s = &self.sample;
        let c = &mut self.contacts[0];
        let prev_depth = if self.n_contacts > 0 { c.depth_m } else { 0.0 };
        if !s.in_contact {
            self.n_contacts = 0;
            return;
        }
        c.depth_m = s.depth_m;
        c.depth_rate_m_per_s = (s.depth_m - prev_depth) / dt;
        (c.force_n, c.stress_pa) = self.measured;
        c.object_radius_m = s.object_radius_m;
        c.hertz_radius_m = s.hertz_radius_m;
        c.point_in_world = s.point_in_world;
        c.normal = s.u_c;
        c.jacobian.copy_from(&sensor.jacobian);
        c.object_body = s.object_body;
        self.n_contacts = 1;
    }

    /// After `mj_step2` with `robot.patches`: each contact's and patch's force and stress.
    /// The record's leading force and stress are the first patch's ([`LoopState::record`]
    /// takes its contact from `skin_contacts`).
    pub(super) fn measure_skin(&mut self, sensor: &TissueSensor, data: &Data) {
        let n = self.n_contacts;
        if self.skin_contacts.len() < n {
            // More (patch, body) pairs than the pools hold: only in such a step.
            self.skin_contacts.resize(n, SkinContactViz::default());
        }
        sensor.patch_forces(
            data,
            &self.contacts[..n],
            &mut self.skin_contacts[..n],
            &mut self.patch_readings,
        );
        self.n_skin = n;
        let first = self.patch_readings.first().copied().unwrap_or_default();
        self.measured = (first.force_n, first.stress_pa);
    }

    /// Divergence: a MuJoCo warning that means the simulated state or the commanded law is
    /// no longer the one integrated (BADQACC/BADQVEL/BADQPOS: MuJoCo reset the state after an
    /// unstable or non-finite value; BADCTRL: a torque beyond 1e10, so MuJoCo zeroed every
    /// ctrl), or any non-finite state/torque.
    pub(super) fn check_divergence(&mut self, data: &Data, k: u64, t: f64, tau_finite: bool) {
        let raised = DIVERGENCE_WARNINGS
            .iter()
            .zip(&mut self.divergence_counts)
            .find_map(|((w, what), count)| {
                let now = data.warning_count(*w);
                let was = std::mem::replace(count, now);
                (now > was).then_some(*what)
            });
        let state_finite = data.qpos().iter().chain(data.qvel()).all(|x| x.is_finite());
        if raised.is_none() && state_finite && tau_finite {
            return;
        }
        let reason = match raised {
            Some(what) => format!("MuJoCo reported {what}"),
            None if !tau_finite => "non-finite joint torque".to_owned(),
            None => "non-finite joint position or velocity".to_owned(),
        };
        let text = format!("diverged: {reason}");
        self.events.push(k, t, EventKind::Warning(text));
        self.ended = Some(Status::Diverged { t, reason });
    }

    pub(super) fn record<'a>(
        &'a self,
        k: u64,
        t: f64,
        out: &'a Output,
        data: &'a Data,
    ) -> StepRecord<'a> {
        let s = &out.spikes;
        let (force_n, stress_pa) = self.measured;
        let skin = !self.patch_readings.is_empty();
        let skin_contacts = &self.skin_contacts[..self.n_skin];
        let contact = if skin {
            // The first patch's deepest contact (the list is deepest first).
            skin_contacts
                .iter()
                .find(|c| c.patch == 0)
                .map(|c| ContactViz {
                    point_in_world: c.point_in_world,
                    force_in_world: c.force_in_world,
                })
        } else {
            self.sample.in_contact.then_some(ContactViz {
                point_in_world: self.sample.point_in_world,
                force_in_world: self.force_in_world,
            })
        };
        StepRecord {
            step: k,
            t_s: t,
            depth_m: if skin {
                self.patch_readings[0].depth_m
            } else {
                self.sample.depth_m
            },
            force_n,
            stress_pa,
            t_ac: self.t_ac,
            p_sigma: s[SpikeChannel::P],
            r_delta: s[SpikeChannel::R],
            r_eff: out.r_eff,
            r_v: s[SpikeChannel::Rv],
            xi: s[SpikeChannel::Xi],
            pain_class: out.pain,
            patch_classes: &out.patch_classes,
            patches: &self.patch_readings,
            skin_contacts,
            thermal_class: out.thermal,
            q: &self.q,
            q_d: out.q_d.as_slice(),
            k_d: out.k_d.as_slice(),
            tau_ff: out.tau_ff.as_slice(),
            tau: out.tau.as_slice(),
            saturated: out.saturated,
            contact,
            xpos: data.xpos(),
            xquat: data.xquat(),
        }
    }
}
