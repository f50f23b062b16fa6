//! The control loop: `mj_step1` → sense → aRNS → joint torques → `mj_step2` → record.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use arns_core::spiking::Channel as SpikeChannel;
use arns_core::{Nervous, RobotState, Stimulus};
use mujoco::{Data, Model, ObjType, Warning};
use nalgebra::Vector3;
use serde::Serialize;

use crate::baseline::Baseline;
use crate::catalog::{Catalog, Loaded};
use crate::record::{Channel, ContactViz, Event, EventKind, Recorder, StepRecord};
use crate::scenario::{resolve_name, ControllerKind, Scenario, ScenarioError};
use crate::script::Script;
use crate::sense::TissueSensor;
use crate::thermal::ThermalSensor;

/// A scenario bound to its loaded model, everything name-resolved and validated.
#[derive(Debug)]
pub struct Prepared {
    pub scenario: Scenario,
    pub origin_name: String,
    pub model: Arc<Model>,
    pub joint_names: Vec<String>,
    qpos_adr: Vec<usize>,
    dof_adr: Vec<usize>,
    actuator_ids: Vec<usize>,
    keyframe: Option<usize>,
    q_task: Vec<f64>,
}

/// Failure to prepare a run: bad input (exit 2).
#[derive(Debug, thiserror::Error)]
pub enum PrepareError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

impl Prepared {
    /// Load the model and resolve the scenario against it.
    pub fn new(catalog: &Catalog, loaded: Loaded) -> Result<Self, PrepareError> {
        let file = loaded.origin.display_name();
        let path = catalog.resolve_model(&loaded)?;
        let mut model = Model::from_xml_file(&path).map_err(|e| {
            ScenarioError::new(
                &file,
                "model",
                // One line: MuJoCo's XML errors span several (error code, line number).
                format!(
                    "MuJoCo cannot load {}: {}",
                    path.display(),
                    e.to_string().trim().replace('\n', " ")
                ),
            )
        })?;
        let sc = loaded.scenario;
        model.set_timestep(sc.timestep_s);
        let model = Arc::new(model);
        let r = &sc.robot;
        let n = r.joints.len();
        let mut qpos_adr = Vec::with_capacity(n);
        let mut dof_adr = Vec::with_capacity(n);
        let mut actuator_ids = Vec::with_capacity(n);
        for (i, name) in r.joints.iter().enumerate() {
            let j = resolve_name(
                &model,
                ObjType::Joint,
                name,
                &file,
                format!("robot.joints[{i}]"),
            )?;
            qpos_adr.push(model.jnt_qposadr(j));
            dof_adr.push(model.jnt_dofadr(j));
        }
        for (i, name) in r.actuators.iter().enumerate() {
            let a = resolve_name(
                &model,
                ObjType::Actuator,
                name,
                &file,
                format!("robot.actuators[{i}]"),
            )?;
            actuator_ids.push(a);
        }
        let keyframe = match &r.keyframe {
            Some(k) => Some(resolve_name(
                &model,
                ObjType::Key,
                k,
                &file,
                "robot.keyframe",
            )?),
            None => None,
        };
        let q_task = match keyframe {
            Some(k) => qpos_adr.iter().map(|&a| model.key_qpos(k)[a]).collect(),
            None => vec![0.0; n],
        };
        // Resolve the event and tissue names now, so that a misspelt body, joint or geom is
        // bad input (exit 2, before any output file exists), not a failure at t = 0.
        Script::new(&sc, &model, &file)?;
        TissueSensor::new(
            &model,
            &r.tissue_geoms,
            dof_adr.clone(),
            r.default_object_radius_m,
            &file,
        )?;
        Ok(Self {
            joint_names: r.joints.clone(),
            scenario: sc,
            origin_name: file,
            model,
            qpos_adr,
            dof_adr,
            actuator_ids,
            keyframe,
            q_task,
        })
    }

    /// Number of controlled joints.
    pub fn n_joints(&self) -> usize {
        self.qpos_adr.len()
    }
}

/// The controller closing the loop (`Scenario::controller`).
enum Controller {
    Arns(Box<Nervous>),
    Baseline(Box<Baseline>),
}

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

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Status {
    Completed,
    /// NaN/∞ in state or torque, or MuJoCo's BADQACC warning.
    Diverged {
        t: f64,
        reason: String,
    },
    /// MuJoCo raised a fatal error (mju_error).
    Failed {
        t: f64,
        message: String,
    },
    /// Stopped by a signal (SIGINT = 2, SIGTERM = 15).
    Interrupted {
        t: f64,
        signal: i32,
    },
}

impl Status {
    /// The serialized `kind` tag: `completed`, `diverged`, `failed` or `interrupted`.
    pub fn kind(&self) -> &'static str {
        match self {
            Status::Completed => "completed",
            Status::Diverged { .. } => "diverged",
            Status::Failed { .. } => "failed",
            Status::Interrupted { .. } => "interrupted",
        }
    }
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

/// Runtime options.
#[derive(Debug, Default)]
pub struct RunOptions<'a> {
    /// Set to a signal number (non-zero) to stop at the next step.
    pub interrupt: Option<&'a AtomicUsize>,
}

fn error_status(t: f64, e: mujoco::Error) -> Status {
    Status::Failed {
        t,
        message: e.to_string(),
    }
}

/// Run a prepared scenario, feeding every recorder. Recorders are finished (complete or not)
/// before returning; recorder I/O errors end the run with `Err`.
pub fn run(
    prep: &Prepared,
    recorders: &mut [&mut dyn Recorder],
    opts: &RunOptions<'_>,
) -> std::io::Result<Summary> {
    let mut io_result = Ok(());
    let summary = run_inner(prep, recorders, opts, &mut io_result);
    let complete = summary.complete && io_result.is_ok();
    for r in recorders.iter_mut() {
        let res = r.finish(complete);
        if io_result.is_ok() {
            io_result = res;
        }
    }
    io_result.map(|()| summary)
}

/// MuJoCo warnings that end a run as diverged, with what they mean.
const DIVERGENCE_WARNINGS: [(Warning, &str); 4] = [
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

/// Everything a run needs, built before the first step (a failure here is a runtime failure
/// at t = 0; name errors were already reported as bad input by [`Prepared::new`]).
fn start(prep: &Prepared) -> Result<(Data, Controller, TissueSensor, Script), Status> {
    let sc = &prep.scenario;
    let failed = |message: String| Status::Failed { t: 0.0, message };
    let mut data = Data::new(prep.model.clone()).map_err(|e| error_status(0.0, e))?;
    if let Some(k) = prep.keyframe {
        data.reset_to_keyframe(k)
            .map_err(|e| error_status(0.0, e))?;
    }
    // The controller in the loop; the baseline reads the force measured in the previous step.
    let controller = match sc.controller {
        ControllerKind::Arns => {
            let nervous = Nervous::new(&sc.arns, prep.n_joints(), &prep.q_task, sc.timestep_s)
                .map_err(|e| failed(format!("aRNS configuration: {e}")))?;
            Controller::Arns(Box::new(nervous))
        }
        ControllerKind::Baseline(cfg) => Controller::Baseline(Box::new(Baseline::new(
            &cfg,
            &sc.arns,
            &prep.q_task,
            sc.timestep_s,
        ))),
    };
    let sensor = TissueSensor::new(
        &prep.model,
        &sc.robot.tissue_geoms,
        prep.dof_adr.clone(),
        sc.robot.default_object_radius_m,
        &prep.origin_name,
    )
    .map_err(|e| failed(e.to_string()))?;
    let script =
        Script::new(sc, &prep.model, &prep.origin_name).map_err(|e| failed(e.to_string()))?;
    Ok((data, controller, sensor, script))
}

fn run_inner(
    prep: &Prepared,
    recorders: &mut [&mut dyn Recorder],
    opts: &RunOptions<'_>,
    io_result: &mut std::io::Result<()>,
) -> Summary {
    let sc = &prep.scenario;
    let dt = sc.timestep_s;
    let n = prep.n_joints();
    let steps = sc.steps();
    let mut summary = Summary {
        scenario: sc.name.clone(),
        duration_s: sc.duration_s,
        steps: 0,
        timestep_s: dt,
        complete: false,
        status: Status::Completed,
        // Room for 1024 transitions before the list grows (an allocation in a step).
        transitions: Vec::with_capacity(1024),
        peak: Peak::default(),
        saturated_steps: 0,
        mujoco_warnings: Vec::new(),
        final_pain_class: 1,
        final_thermal_class: 1,
    };
    let (mut data, mut controller, mut sensor, mut script) = match start(prep) {
        Ok(parts) => parts,
        Err(status) => {
            summary.status = status;
            return summary;
        }
    };
    let e_star = arns_core::tissue::Tissue::new(&sc.arns.tissue).effective_modulus_pa();
    let mut thermal = ThermalSensor::new(sc.thermal_sensor, dt);
    let ambient = sc.thermal_sensor.ambient_celsius;

    let mut q = vec![0.0; n];
    let mut qdot = vec![0.0; n];
    // Everything the loop may need per step is made here, so that steps allocate nothing
    // (events included, unless a recorder copies them): the fired-label list has room for
    // every scripted event, the contact notes are shared strings.
    let mut fired = script.fired();
    let contact_begins: Arc<str> = Arc::from("tissue contact begins");
    let contact_lost: Arc<str> = Arc::from("contact lost");
    let mut prev_pain = 1u8;
    let mut prev_thermal = 1u8;
    let mut prev_contact = false;
    let mut prev_fault = false;
    let mut divergence_counts = DIVERGENCE_WARNINGS.map(|(w, _)| data.warning_count(w));
    let mut measured_force_n = 0.0_f64;

    let emit = |recorders: &mut [&mut dyn Recorder], io: &mut std::io::Result<()>, ev: Event| {
        for r in recorders.iter_mut() {
            if let Err(e) = r.record_event(&ev) {
                if io.is_ok() {
                    *io = Err(e);
                }
            }
        }
    };

    for k in 0..steps {
        let t = k as f64 * dt;
        if let Some(flag) = opts.interrupt {
            let sig = flag.load(Ordering::Relaxed);
            if sig != 0 {
                summary.status = Status::Interrupted {
                    t,
                    signal: sig as i32,
                };
                break;
            }
        }
        script.apply(t, dt, &mut data, &mut fired);
        if fired.reset {
            match &mut controller {
                Controller::Arns(nv) => nv.reset(),
                Controller::Baseline(b) => b.reset(),
            }
        }
        if let Err(e) = data.step1() {
            summary.status = error_status(t, e);
            break;
        }
        let sample = match sensor.sample(&data) {
            Ok(s) => s,
            Err(e) => {
                summary.status = error_status(t, e);
                break;
            }
        };
        let qpos = data.qpos();
        let qvel = data.qvel();
        for i in 0..n {
            q[i] = qpos[prep.qpos_adr[i]];
            qdot[i] = qvel[prep.dof_adr[i]];
        }
        let touching = sample
            .in_contact
            .then(|| script.temperature_of(sample.object_body).unwrap_or(ambient));
        let t_ac = thermal.step(touching);
        let stim = Stimulus {
            depth_m: sample.depth_m,
            object_radius_m: sample.object_radius_m,
            t_ac_counts: t_ac,
            u_c: Vector3::from(sample.u_c),
            contact_jacobian: &sensor.jacobian,
            in_contact: sample.in_contact,
        };
        let robot = RobotState {
            q: &q,
            qdot: &qdot,
            mass: &sensor.mass,
            gravity_torque: &sensor.gravity,
        };
        let out = match &mut controller {
            Controller::Arns(nv) => nv.step(&stim, &robot),
            Controller::Baseline(b) => b.step(&stim, &robot, measured_force_n),
        };
        let tau_finite = out.tau.iter().all(|x| x.is_finite());
        {
            let ctrl = data.ctrl_mut();
            for i in 0..n {
                ctrl[prep.actuator_ids[i]] = if tau_finite { out.tau[i] } else { 0.0 };
            }
        }
        if let Err(e) = data.step2() {
            summary.status = error_status(t, e);
            break;
        }
        let (force_n, stress_pa, force_w) = sensor.forces(&data, &sample, e_star);
        measured_force_n = force_n;
        summary.peak.depth_m = summary.peak.depth_m.max(sample.depth_m);
        summary.peak.force_n = summary.peak.force_n.max(force_n);
        summary.peak.stress_pa = summary.peak.stress_pa.max(stress_pa);
        if out.saturated > 0 {
            summary.saturated_steps += 1;
        }
        let pain = out.pain.as_number();
        let thermal_class = out.thermal.as_number();
        let s = &out.spikes;
        let rec = StepRecord {
            step: k,
            t_s: t,
            depth_m: sample.depth_m,
            force_n,
            stress_pa,
            t_ac,
            p_sigma: s[SpikeChannel::P],
            r_delta: s[SpikeChannel::R],
            r_eff: out.r_eff,
            r_v: s[SpikeChannel::Rv],
            xi: s[SpikeChannel::Xi],
            pain_class: pain,
            thermal_class,
            q: &q,
            q_d: out.q_d.as_slice(),
            k_d: out.k_d.as_slice(),
            tau_ff: out.tau_ff.as_slice(),
            tau: out.tau.as_slice(),
            saturated: out.saturated,
            contact: sample.in_contact.then_some(ContactViz {
                point_in_world: sample.point_in_world,
                force_in_world: force_w,
            }),
            xpos: data.xpos(),
            xquat: data.xquat(),
        };
        for r in recorders.iter_mut() {
            if let Err(e) = r.record_step(&rec) {
                if io_result.is_ok() {
                    *io_result = Err(e);
                }
            }
        }
        summary.steps = k + 1;
        for label in fired.labels.drain(..) {
            emit(
                recorders,
                io_result,
                Event {
                    step: k,
                    t_s: t,
                    kind: EventKind::Note(label),
                },
            );
        }
        if sample.in_contact != prev_contact {
            let text = if sample.in_contact {
                &contact_begins
            } else {
                &contact_lost
            };
            emit(
                recorders,
                io_result,
                Event {
                    step: k,
                    t_s: t,
                    kind: EventKind::Note(Arc::clone(text)),
                },
            );
            prev_contact = sample.in_contact;
        }
        for (channel, prev, now) in [
            (Channel::Mechanical, &mut prev_pain, pain),
            (Channel::Thermal, &mut prev_thermal, thermal_class),
        ] {
            if now != *prev {
                let tr = Transition {
                    t,
                    channel,
                    from: *prev,
                    to: now,
                };
                summary.transitions.push(tr);
                emit(
                    recorders,
                    io_result,
                    Event {
                        step: k,
                        t_s: t,
                        kind: EventKind::Transition {
                            channel,
                            from: *prev,
                            to: now,
                        },
                    },
                );
                *prev = now;
            }
        }
        // An input fault puts the aRNS in its safe state (latched class IV, passive torque);
        // log the first step of each faulty stretch.
        let fault_now = out.fault.is_some();
        if fault_now && !prev_fault {
            if let Some(fault) = &out.fault {
                emit(
                    recorders,
                    io_result,
                    Event {
                        step: k,
                        t_s: t,
                        kind: EventKind::Warning(format!("aRNS input fault, safe state: {fault}")),
                    },
                );
            }
        }
        prev_fault = fault_now;
        summary.final_pain_class = pain;
        summary.final_thermal_class = thermal_class;
        if io_result.is_err() {
            break;
        }
        // Divergence: a MuJoCo warning that means the simulated state or the commanded law
        // is no longer the one integrated (BADQACC/BADQVEL/BADQPOS: MuJoCo reset the state
        // after an unstable or non-finite value; BADCTRL: a torque beyond 1e10, so MuJoCo
        // zeroed every ctrl), or any non-finite state/torque.
        let raised = DIVERGENCE_WARNINGS
            .iter()
            .zip(&mut divergence_counts)
            .find_map(|((w, what), count)| {
                let now = data.warning_count(*w);
                let was = std::mem::replace(count, now);
                (now > was).then_some(*what)
            });
        let state_finite = data.qpos().iter().chain(data.qvel()).all(|x| x.is_finite());
        if raised.is_some() || !state_finite || !tau_finite {
            let reason = match raised {
                Some(what) => format!("MuJoCo reported {what}"),
                None if !tau_finite => "non-finite joint torque".to_owned(),
                None => "non-finite joint position or velocity".to_owned(),
            };
            emit(
                recorders,
                io_result,
                Event {
                    step: k,
                    t_s: t,
                    kind: EventKind::Warning(format!("diverged: {reason}")),
                },
            );
            summary.status = Status::Diverged { t, reason };
            break;
        }
    }
    summary.mujoco_warnings = data
        .warnings()
        .into_iter()
        .map(|(w, c)| (format!("{w:?}"), c))
        .filter(|(_, c)| *c > 0)
        .collect();
    summary.complete = summary.status == Status::Completed;
    summary
}
