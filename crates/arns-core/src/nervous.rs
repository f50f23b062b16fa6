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
//! depth of exactly 0 for [`Perception`]) there is no contact to check: its depth, radius,
//! u_c and J_c are not read.

use nalgebra::{DMatrix, DVector, Vector3};
use thiserror::Error;

use crate::config::{ArnsConfig, ConfigError};
use crate::control::PainController;
use crate::interpretation::{PainClass, ThermalClass};
use crate::skin::{Felt, Overflow, PatchSpec, Skin, SkinContact, SkinPerception};
use crate::spiking::SpikeState;

/// An input fault (see the module doc for the resulting safe state).
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum Fault {
    /// A stimulus value is out of range.
    #[error("stimulus.{field} = {value}: expected {expected}")]
    Stimulus {
        /// Field name.
        field: &'static str,
        /// Offending value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A robot-state value is not finite.
    #[error("robot.{field}[{index}] = {value}: expected finite")]
    RobotState {
        /// Field name.
        field: &'static str,
        /// Flat index.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// A slice or matrix has the wrong size.
    #[error("{field}: size {got}, expected {expected}")]
    Dimension {
        /// Field name.
        field: &'static str,
        /// Its element count.
        got: usize,
        /// Expected element count.
        expected: usize,
    },
    /// The mass matrix is not symmetric positive definite.
    #[error("robot.mass is not symmetric positive definite")]
    MassNotSpd,
}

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

/// The robot terms of one step.
#[derive(Debug, Clone, Copy)]
pub struct RobotState<'a> {
    /// Joint positions (rad; m for the 1-DoF rig), length n.
    pub q: &'a [f64],
    /// Joint velocities, length n.
    pub qdot: &'a [f64],
    /// n×n joint-space mass matrix M(q) (SPD).
    pub mass: &'a DMatrix<f64>,
    /// Gravity torque τ_G(q) in Nm, length n.
    pub gravity_torque: &'a [f64],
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

/// Output of [`Nervous::step`] (buffers preallocated, overwritten each step).
#[derive(Debug, Clone)]
pub struct Output {
    /// s = [p, r, r_v, ξ] (Eq. (14)).
    pub spikes: SpikeState,
    /// aRNs of the depth type firing in this step (Eq. (11)).
    pub r_eff: f64,
    /// Pain class.
    pub pain: PainClass,
    /// Thermal class.
    pub thermal: ThermalClass,
    /// Desired equilibrium q_d (pain adaptation + thermal retraction); frozen in class IV.
    pub q_d: DVector<f64>,
    /// Stiffness diagonal K_d (0 in class IV / safe state).
    pub k_d: DVector<f64>,
    /// Feed-forward torque τ_ff = τ_p + τ_comp (0 in class IV / safe state).
    pub tau_ff: DVector<f64>,
    /// Commanded torque after saturation, Nm.
    pub tau: DVector<f64>,
    /// Number of joints saturated in this step.
    pub saturated: u32,
    /// Input fault of this step, if any.
    pub fault: Option<Fault>,
    /// Class of each tissue patch ([`crate::skin::Skin`]'s patch order; one for the
    /// fingertip of [`Nervous`]); empty for a controller without patches.
    pub patch_classes: Vec<PainClass>,
    /// Contacts each patch could not feel ([`Overflow`]), in the same order.
    pub overflow: Vec<Overflow>,
    /// What each contact slot felt this step, patch by patch, slot by slot.
    pub felt: Vec<Felt>,
}

impl Output {
    /// An output at rest holding `q_d` with stiffness `k_d`: no spikes, class I, thermal
    /// normal, zero τ_ff and τ, nothing saturated, no fault. A controller's starting output
    /// (or one of its own, which then fills τ and what it records).
    pub fn at_rest(q_d: DVector<f64>, k_d: DVector<f64>) -> Self {
        let z = DVector::zeros(q_d.len());
        Output {
            spikes: SpikeState::ZERO,
            r_eff: 0.0,
            pain: PainClass::I,
            thermal: ThermalClass::Normal,
            q_d,
            k_d,
            tau_ff: z.clone(),
            tau: z,
            saturated: 0,
            fault: None,
            patch_classes: Vec::new(),
            overflow: Vec::new(),
            felt: Vec::new(),
        }
    }
}

/// The depth (≥ 0) and object radius (> 0) of a touch.
pub(crate) fn check_touch(depth_m: f64, radius_m: f64) -> Option<Fault> {
    if !(depth_m.is_finite() && depth_m >= 0.0) {
        return Some(Fault::Stimulus {
            field: "depth_m",
            value: depth_m,
            expected: "finite and >= 0",
        });
    }
    if !(radius_m.is_finite() && radius_m > 0.0) {
        return Some(Fault::Stimulus {
            field: "object_radius_m",
            value: radius_m,
            expected: "finite and > 0",
        });
    }
    None
}

/// The T_AC sample (finite).
pub(crate) fn check_t_ac(t_ac: f64) -> Option<Fault> {
    (!t_ac.is_finite()).then_some(Fault::Stimulus {
        field: "t_ac_counts",
        value: t_ac,
        expected: "finite",
    })
}

/// u_c (≈ unit) and J_c (finite) of a contact.
pub(crate) fn check_contact(u_c: &Vector3<f64>, j_c: &DMatrix<f64>) -> Option<Fault> {
    let norm = u_c.norm();
    if !(norm.is_finite() && (0.9..=1.1).contains(&norm)) {
        return Some(Fault::Stimulus {
            field: "u_c",
            value: norm,
            expected: "unit vector (norm in [0.9, 1.1]) while in contact",
        });
    }
    j_c.iter()
        .find(|v| !v.is_finite())
        .map(|&value| Fault::Stimulus {
            field: "contact_jacobian",
            value,
            expected: "finite",
        })
}

/// The robot-state checks of a step, in the order faults are reported: sizes (q, q̇, τ_G, M),
/// rows, then finiteness of q, q̇, τ_G, M.
pub(crate) fn check_robot_state(n: usize, robot: &RobotState<'_>) -> Option<Fault> {
    let dims = [
        ("robot.q", robot.q.len(), n),
        ("robot.qdot", robot.qdot.len(), n),
        ("robot.gravity_torque", robot.gravity_torque.len(), n),
        ("robot.mass", robot.mass.len(), n * n),
    ];
    for (field, got, expected) in dims {
        if got != expected {
            return Some(Fault::Dimension {
                field,
                got,
                expected,
            });
        }
    }
    if robot.mass.nrows() != n {
        return Some(Fault::Dimension {
            field: "robot.mass rows",
            got: robot.mass.nrows(),
            expected: n,
        });
    }
    let slices: [(&'static str, &[f64]); 4] = [
        ("q", robot.q),
        ("qdot", robot.qdot),
        ("gravity_torque", robot.gravity_torque),
        ("mass", robot.mass.as_slice()),
    ];
    for (field, xs) in slices {
        if let Some((index, &value)) = xs.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Some(Fault::RobotState {
                field,
                index,
                value,
            });
        }
    }
    None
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

    /// One control step T_s: returns the output (valid until the next call).
    pub fn step(&mut self, stim: &Stimulus<'_>, robot: &RobotState<'_>) -> &Output {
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
