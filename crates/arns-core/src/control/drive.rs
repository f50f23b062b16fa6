//! What drives the controller in a step: its input ([`ControlInput`]), each contact's part
//! ([`ContactDrive`]) and the contact terms of Eqs. (17), (20) and (22) summed over contacts
//! (the parent module's "Several contacts").

use nalgebra::{DMatrix, Vector3};

use super::PainController;
use crate::interpretation::{PainClass, ThermalClass};
use crate::spiking::{Channel, SpikeState};

/// s as f_p reads it: r_v = |r_k − r_{k−1}| / T_s is the rate at t_k − T_s/2, so p, r and ξ
/// are taken at that instant too, as (s_k + s_{k−1}) / 2. Pairing r_k with that r_v instead
/// lags one behind the other by T_s/2 and moves the peak of f_p by O(T_s): 81.7, 82.1, 82.9,
/// 85.0 N at T_s = 0.05, 0.1, 0.2, 0.5 ms in paper-fig9, against 81.32, 81.33, 81.31, 80.97 N
/// paired.
pub fn paired_with_rate(s: &SpikeState, prev: &SpikeState) -> SpikeState {
    let mut m = SpikeState::ZERO;
    for c in [Channel::P, Channel::R, Channel::Xi] {
        m[c] = 0.5 * (s[c] + prev[c]);
    }
    m[Channel::Rv] = s[Channel::Rv];
    m
}

/// One contact's part of a controller step (see the module doc, "Several contacts").
#[derive(Debug, Clone, Copy)]
pub struct ContactDrive<'a> {
    /// The contact's spiking state s (Eq. (14)).
    pub s: SpikeState,
    /// Its s of the previous controller step: f_p pairs r_v with p, r and ξ at the same
    /// instant ([`paired_with_rate`]).
    pub s_prev: SpikeState,
    /// In contact (u_c and J_c valid).
    pub in_contact: bool,
    /// Unit contact direction u_c (world), force on the robot.
    pub u_c: Vector3<f64>,
    /// 3×n translational Jacobian of the contact point.
    pub j_c: &'a DMatrix<f64>,
}

/// Inputs of one controller step (validated by the caller).
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a> {
    /// The contacts (one for the paper's fingertip; none, or some out of contact, is fine).
    pub contacts: &'a [ContactDrive<'a>],
    /// Current pain class (I–III; IV is handled by [`PainController::passive_torque`]); it
    /// selects the gains of every contact.
    pub class: PainClass,
    /// Thermal class.
    pub thermal: ThermalClass,
    /// True on the step the thermal class turned Hot.
    pub thermal_entered: bool,
    /// Joint positions (rad / m).
    pub q: &'a [f64],
    /// Joint velocities.
    pub qdot: &'a [f64],
    /// Joint-space mass matrix.
    pub mass: &'a DMatrix<f64>,
    /// Gravity torque τ_G.
    pub gravity: &'a [f64],
}

impl PainController {
    /// The contacts' terms of this step into `dir`, `qdot_p` and `drive` (each contact
    /// through its own Jacobian: J_cᵀ u_c at its own point); returns Σ_c k_k·s_c over the
    /// engaged contacts (K̇_d, Eq. (19)). A contact is engaged while in contact with s ≠ 0.
    /// The first contact's terms are assigned, later ones added, so that one contact gives
    /// the single-contact laws bit for bit.
    pub(super) fn contact_terms<'c>(
        &mut self,
        ci: usize,
        contacts: impl Iterator<Item = ContactDrive<'c>>,
    ) -> f64 {
        let n = self.n;
        let g = &self.classes[ci];
        self.dir.fill(0.0);
        self.qdot_p.fill(0.0);
        self.drive.fill(0.0);
        let mut kk = 0.0;
        let mut first = true;
        for c in contacts.filter(|c| c.in_contact) {
            let engaged = !c.s.is_zero();
            let (kv, kt) = if engaged {
                let k = g.k_k.dot(&c.s);
                kk = if first { k } else { kk + k };
                (
                    g.k_q.dot(&c.s),
                    g.k_tau.dot(&paired_with_rate(&c.s, &c.s_prev)),
                )
            } else {
                (0.0, 0.0)
            };
            for j in 0..n {
                // J_cᵀ u_c: joint direction that moves the contact point along +u_c.
                let d: f64 = (0..3).map(|r| c.j_c[(r, j)] * c.u_c[r]).sum();
                if first {
                    self.dir[j] = d;
                } else {
                    self.dir[j] += d;
                }
                if engaged {
                    if first {
                        self.qdot_p[j] = kv * d;
                        self.drive[j] = kt * d;
                    } else {
                        self.qdot_p[j] += kv * d;
                        self.drive[j] += kt * d;
                    }
                }
            }
            first = false;
        }
        kk
    }
}
