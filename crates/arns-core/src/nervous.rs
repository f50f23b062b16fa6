//! The paper's single contact: tissue → spiking → interpretation → control.
//!
//! [`Perception`] is tissue + spiking + interpretation (for sensor replay, no controller);
//! [`Nervous`] is Perception + [`PainController`]. Both are
//! the skin pipeline of [`crate::skin`] with one patch of one contact slot (the fingertip):
//! this module keeps the paper's one-stimulus interface ([`Stimulus`]), the input checks
//! every pipeline shares, and the [`Output`] of a step.
//!
//! # Safe state on faults
//! Every input is checked before use ([`Skin::step`](crate::skin::Skin::step)): a
//! non-finite or out-of-range value (depth < 0, radius ≤ 0, non-finite q, q̇, τ_G, M or
//! T_AC, a wrong length, u_c not ≈ unit, M not SPD) yields `Output::fault = Some(..)` for
//! that step, does not touch the spiking or adaptation state, **latches pain class IV** (a
//! nervous system that cannot feel must not act; leave it with [`Nervous::reset`]) and
//! commands the passive torque τ = τ_G − D_IV q̇ with finite fallbacks (non-finite or
//! missing τ_G,j / q̇_j count as 0, so with a non-finite τ_G and q̇ the torque is 0).
//! Torques are always finite and saturated. Without contact (`in_contact` false, or a
//! depth of exactly 0 for [`Perception`]) there is no contact to check: its radius, u_c and
//! J_c are not read, and its depth must be 0 (a depth while not in contact is a fault).

use nalgebra::{DMatrix, Vector3};

use crate::config::{ArnsConfig, ConfigError};
use crate::control::PainController;
use crate::interpretation::{PainClass, ThermalClass};
use crate::skin::{PatchSpec, Skin, SkinContact, SkinPerception};
use crate::spiking::SpikeState;
pub use crate::step::{Fault, Output, RobotState};

/// The contact stimulus of one step.
#[derive(Debug, Clone, Copy)]
pub struct Stimulus<'a> {
    /// Penetration depth δ ≥ 0 in m (0 when not in contact).
    pub depth_m: f64,
    /// Object radius r_c > 0 in m.
    pub object_radius_m: f64,
    /// BioTac T_AC sample in counts.
    pub t_ac_counts: f64,
    /// Unit contact direction (world): force ON the robot, from the object into the robot.
    pub u_c: Vector3<f64>,
    /// 3×n translational Jacobian of the robot's contact point (world).
    pub contact_jacobian: &'a DMatrix<f64>,
    /// Whether the robot is in contact (u_c, J_c meaningful).
    pub in_contact: bool,
}

/// Output of [`Perception::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerceptionOutput {
    /// s = [p, r, r_v, ξ] (Eq. (14)).
    pub spikes: SpikeState,
    /// aRNs of the depth type firing in this step (Eq. (11)).
    pub r_eff: f64,
    /// Pain class.
    pub pain: PainClass,
    /// Thermal class.
    pub thermal: ThermalClass,
    /// Input fault of this step, if any.
    pub fault: Option<Fault>,
}

/// Tissue + spiking + interpretation, no control (for sensor replay): one patch of one
/// contact slot of [`SkinPerception`].
///
/// Without a controller, "full recovery" for the return to class I means s = 0; the thermal
/// class recovers on its own hold timer.
#[derive(Debug, Clone)]
pub struct Perception {
    skin: SkinPerception,
    /// J_c of the replayed contact (perception does not read it).
    no_jacobian: DMatrix<f64>,
}

/// The contact of a one-slot stimulus (key 0: one contact, whatever touches).
fn one_contact<'a>(
    depth_m: f64,
    object_radius_m: f64,
    u_c: Vector3<f64>,
    j_c: &'a DMatrix<f64>,
) -> SkinContact<'a> {
    SkinContact {
        patch: 0,
        key: 0,
        depth_m,
        object_radius_m,
        u_c,
        j_c,
    }
}

impl Perception {
    /// Validates `cfg` (for `n_joints`) and builds a quiet perception with step `dt_s` (s).
    pub fn new(cfg: &ArnsConfig, n_joints: usize, dt_s: f64) -> Result<Self, ConfigError> {
        // The patch is `cfg`'s own: its errors are `cfg`'s, with their paths.
        let skin = SkinPerception::new(cfg, &[PatchSpec::of(cfg, 1)], n_joints, dt_s)?;
        Ok(Perception {
            skin,
            no_jacobian: DMatrix::zeros(3, n_joints),
        })
    }

    /// The tissue model.
    pub fn tissue(&self) -> &crate::tissue::Tissue {
        self.skin.patches()[0].tissue()
    }

    /// The spike encoder (stack inspection).
    pub fn encoder(&self) -> &crate::spiking::SpikeEncoder {
        self.skin.patches()[0].slots()[0].encoder()
    }

    /// The skin perception it runs (one patch, one slot).
    pub fn skin(&self) -> &SkinPerception {
        &self.skin
    }

    /// One step from a depth (m; a depth of exactly 0 is no contact), an object radius (m)
    /// and a T_AC sample (counts).
    pub fn step(
        &mut self,
        depth_m: f64,
        object_radius_m: f64,
        t_ac_counts: f64,
    ) -> PerceptionOutput {
        let c = one_contact(depth_m, object_radius_m, Vector3::x(), &self.no_jacobian);
        let contact = (depth_m != 0.0).then_some(c);
        let fault = self.skin.check(contact, t_ac_counts);
        let pain = match fault {
            Some(_) => {
                self.skin.force_severe();
                self.skin.class()
            }
            None => self.skin.sense(contact, t_ac_counts, true),
        };
        let (spikes, r_eff) = self.skin.loudest();
        PerceptionOutput {
            spikes,
            r_eff,
            pain,
            thermal: self.skin.thermal(),
            fault,
        }
    }

    /// Human reset of the pain class (IV → I) and of the thermal class.
    pub fn reset(&mut self) {
        self.skin.reset();
    }
}

/// The full aRNS of one contact: a [`Skin`] of one patch with one slot.
#[derive(Debug, Clone)]
pub struct Nervous {
    cfg: ArnsConfig,
    skin: Skin,
}

impl Nervous {
    /// Validates `cfg` for `n_joints`, checks `q_task` (length n, finite) and `dt_s` (> 0),
    /// and builds an aRNS at rest holding `q_task`.
    pub fn new(
        cfg: &ArnsConfig,
        n_joints: usize,
        q_task: &[f64],
        dt_s: f64,
    ) -> Result<Self, ConfigError> {
        cfg.validate(n_joints)?;
        if q_task.len() != n_joints {
            return Err(ConfigError::Length {
                path: "q_task".into(),
                got: q_task.len(),
                expected: n_joints,
            });
        }
        let skin = Skin::new(cfg, &[PatchSpec::of(cfg, 1)], q_task, dt_s)?;
        Ok(Nervous {
            cfg: cfg.clone(),
            skin,
        })
    }

    /// The configuration it was built with.
    pub fn config(&self) -> &ArnsConfig {
        &self.cfg
    }

    /// The output of the latest step.
    pub fn output(&self) -> &Output {
        self.skin.output()
    }

    /// The controller (state inspection).
    pub fn controller(&self) -> &PainController {
        self.skin.controller()
    }

    /// The skin it runs (one patch, one slot; state inspection).
    pub fn skin(&self) -> &Skin {
        &self.skin
    }

    /// The spike encoder of its one contact slot (stack inspection).
    pub fn encoder(&self) -> &crate::spiking::SpikeEncoder {
        self.skin.patches()[0].slots()[0].encoder()
    }

    /// Human reset (leaves class IV): class I, adaptations back at the task, thermal Normal.
    /// The tissue/spiking memory (ξ, ΔR) is physical and kept.
    pub fn reset(&mut self) {
        self.skin.reset();
    }

    /// One control step T_s: returns the output (valid until the next call). Without
    /// contact the depth must be 0 (a depth without contact is an input fault).
    pub fn step(&mut self, stim: &Stimulus<'_>, robot: &RobotState<'_>) -> &Output {
        if !stim.in_contact && stim.depth_m != 0.0 {
            // An invalid depth is reported as such; a valid one without contact is a
            // contradiction of the stimulus.
            let valid = stim.depth_m.is_finite() && stim.depth_m >= 0.0;
            let fault = Fault::Stimulus {
                field: "depth_m",
                value: stim.depth_m,
                expected: if valid {
                    "0 while in_contact is false"
                } else {
                    "finite and >= 0"
                },
            };
            return self.skin.step_faulty(robot, fault);
        }
        let c = one_contact(
            stim.depth_m,
            stim.object_radius_m,
            stim.u_c,
            stim.contact_jacobian,
        );
        self.skin
            .step(stim.in_contact.then_some(c), stim.t_ac_counts, robot)
    }
}
