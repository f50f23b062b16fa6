//! A user's own controller in a `Simulation`: the compliance reflex of
//! `examples/custom_controller.rs` fires at its threshold (the first step whose measured
//! contact force, the previous step's solver force, exceeds 5 N), stays compliant while
//! pushed, and stiffens again `hold_s` after the force fell back.

#[allow(dead_code)]
#[path = "../examples/custom_controller.rs"]
mod example;

use arns::CATALOG;
use harness::prepare::Prepared;
use harness::Simulation;

#[test]
fn compliance_reflex_fires_at_its_threshold_and_recovers_after_its_hold() {
    let prep = Prepared::load(&CATALOG, "finger-press").expect("finger-press");
    let k_nominal = prep.scenario.arns.control.k_ref_nm_per_rad.get(0);
    let reflex = example::reflex_for(&prep);
    let mut sim = Simulation::with_controller(&prep, Box::new(reflex)).expect("simulation");
    // (step, t, force_n, k_d of joint 1) of the first 12 s: the light and moderate presses.
    let mut rows = Vec::new();
    while sim.time_s() < 12.0 {
        let r = sim.step().expect("step").record;
        rows.push((r.step, r.t_s, r.force_n, r.k_d[0]));
    }
    let relaxed = |row: &(u64, f64, f64, f64)| row.3 < k_nominal;
    let first_relaxed = rows.iter().position(relaxed).expect("the reflex must fire");
    assert!(first_relaxed > 0);
    // The controller sees the force measured at the end of the previous step.
    let trigger = rows[first_relaxed - 1].2;
    assert!(trigger > 5.0, "fired on a measured force of {trigger} N");
    assert!(
        rows[..first_relaxed - 1].iter().all(|r| r.2 <= 5.0),
        "a force above 5 N before step {first_relaxed} did not fire it"
    );
    assert!(
        (rows[first_relaxed].3 - 0.2 * k_nominal).abs() < 1e-12,
        "relaxed stiffness {} N·m/rad",
        rows[first_relaxed].3
    );
    // Stiff again 0.5 s after the last step whose measured force was above 5 N.
    let back = first_relaxed
        + rows[first_relaxed..]
            .iter()
            .position(|r| !relaxed(r))
            .expect("the reflex must recover");
    let last_push = rows[..back]
        .iter()
        .rposition(|r| r.2 > 5.0)
        .expect("a push before recovery");
    let held = rows[back].1 - rows[last_push + 1].1;
    assert!(
        (0.5 - 1e-9..0.5 + 1e-3 + 1e-9).contains(&held),
        "recovered {held} s after the last push, expected the 0.5 s hold (within one step)"
    );
}
