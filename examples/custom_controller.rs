//! A controller of one's own in the loop: a joint impedance that goes compliant when the
//! fingertip is pushed too hard, run on the embedded `finger-press` scenario.
//!
//! `ComplianceReflex` holds the task pose with τ = K (q_task − q) − D q̇ + τ_G, a diagonal
//! damping D_jj = 2 ζ √(K_j M_jj) (M_jj the joint's own inertia from the mass matrix),
//! saturated at the scenario's torque limits. Its reflex: when a contact's measured normal
//! force exceeds `threshold_n`, the stiffness drops to `relaxed_fraction`·K until the force
//! has stayed at or below the threshold for `hold_s`. It has no spikes or pain classes, so
//! the trace keeps them at 0 and class I; the stiffness it uses is recorded as K_d.
//!
//! Run: `cargo run --release --example custom_controller`

use arns::CATALOG;
use arns_core::Output;
use harness::controller::{Controller, ControllerInput};
use harness::prepare::Prepared;
use harness::Simulation;
use nalgebra::DVector;

/// The reflex's parameters.
#[derive(Debug, Clone, Copy)]
pub struct ReflexParams {
    /// Nominal joint stiffness K, N·m/rad.
    pub stiffness_nm_per_rad: f64,
    /// Damping ratio ζ of the diagonal damping.
    pub damping_ratio: f64,
    /// Contact normal force above which the reflex fires, N.
    pub threshold_n: f64,
    /// Stiffness while relaxed, as a fraction of K.
    pub relaxed_fraction: f64,
    /// Time the force must stay at or below the threshold before K returns, s.
    pub hold_s: f64,
}

/// Joint impedance with a compliance reflex (see the file's doc).
#[derive(Debug, Clone)]
pub struct ComplianceReflex {
    params: ReflexParams,
    q_task: Vec<f64>,
    tau_limit: Vec<f64>,
    /// Time of the latest step with the force above the threshold, while relaxed.
    relaxed_since_last_push: Option<f64>,
    /// Rising edges of the reflex so far.
    pub firings: u32,
    out: Output,
}

impl ComplianceReflex {
    /// At rest holding `q_task`; `tau_limit` per joint, N·m.
    pub fn new(params: ReflexParams, q_task: &[f64], tau_limit: &[f64]) -> Self {
        let n = q_task.len();
        ComplianceReflex {
            params,
            q_task: q_task.to_vec(),
            tau_limit: tau_limit.to_vec(),
            relaxed_since_last_push: None,
            firings: 0,
            out: Output::at_rest(
                DVector::from_column_slice(q_task),
                DVector::from_element(n, params.stiffness_nm_per_rad),
            ),
        }
    }

    /// Whether the reflex holds the arm compliant now.
    pub fn relaxed(&self) -> bool {
        self.relaxed_since_last_push.is_some()
    }
}

impl Controller for ComplianceReflex {
    fn step(&mut self, input: &ControllerInput<'_>) -> &Output {
        let p = self.params;
        let pushed = input.contacts.iter().any(|c| c.force_n > p.threshold_n);
        match (pushed, self.relaxed_since_last_push) {
            (true, None) => {
                self.firings += 1;
                self.relaxed_since_last_push = Some(input.t_s);
            }
            (true, Some(_)) => self.relaxed_since_last_push = Some(input.t_s),
            (false, Some(t)) if input.t_s - t >= p.hold_s => self.relaxed_since_last_push = None,
            _ => {}
        }
        let k = if self.relaxed() {
            p.relaxed_fraction * p.stiffness_nm_per_rad
        } else {
            p.stiffness_nm_per_rad
        };
        self.out.saturated = 0;
        for j in 0..self.q_task.len() {
            let d = 2.0 * p.damping_ratio * (k * input.mass[(j, j)]).sqrt();
            let tau =
                k * (self.q_task[j] - input.q[j]) - d * input.qdot[j] + input.gravity_torque[j];
            let limit = self.tau_limit[j];
            if tau.abs() > limit {
                self.out.saturated += 1;
            }
            self.out.tau[j] = tau.clamp(-limit, limit);
            self.out.k_d[j] = k;
        }
        &self.out
    }
}

/// The reflex with a 5 N threshold (the baseline reflex's default, between the fingertip's
/// light and moderate pain forces), the aRNS's nominal stiffness and damping ratio, 20 %
/// stiffness while relaxed, 0.5 s hold.
pub fn reflex_for(prep: &Prepared) -> ComplianceReflex {
    let c = &prep.scenario.arns.control;
    let params = ReflexParams {
        stiffness_nm_per_rad: c.k_ref_nm_per_rad.get(0),
        damping_ratio: c.damping_ratio,
        threshold_n: 5.0,
        relaxed_fraction: 0.2,
        hold_s: 0.5,
    };
    let limits: Vec<f64> = (0..prep.n_joints())
        .map(|j| c.torque_limit_nm.get(j))
        .collect();
    ComplianceReflex::new(params, prep.q_task(), &limits)
}

fn main() -> anyhow::Result<()> {
    let prep = Prepared::load(&CATALOG, "finger-press")?;
    let mut sim = Simulation::with_controller(&prep, Box::new(reflex_for(&prep)))?;
    let (mut peak_force, mut was_relaxed) = (0.0_f64, false);
    for _ in 0..prep.scenario.steps() {
        let out = sim.step()?;
        let r = out.record;
        peak_force = peak_force.max(r.force_n);
        let relaxed = r.k_d[0] < prep.scenario.arns.control.k_ref_nm_per_rad.get(0);
        if relaxed != was_relaxed {
            let what = if relaxed { "relaxes" } else { "stiffens again" };
            println!(
                "t = {:7.3} s  reflex {what} (force {:.2} N)",
                r.t_s, r.force_n
            );
            was_relaxed = relaxed;
        }
    }
    println!(
        "finger-press with ComplianceReflex: {} steps, peak normal force {peak_force:.2} N",
        sim.steps_done()
    );
    Ok(())
}
