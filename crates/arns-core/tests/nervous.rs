//! Composed step: class IV passivity and fault handling.

mod common;

use arns_core::config::{ArnsConfig, PerJoint};
use arns_core::{Nervous, PainClass, RobotState, Stimulus};
use nalgebra::{DMatrix, Vector3};
use proptest::prelude::*;

fn spd(n: usize, vals: &[f64]) -> DMatrix<f64> {
    let b = DMatrix::from_fn(n, n, |i, j| vals[(i * n + j) % vals.len()]);
    &b.transpose() * &b + DMatrix::identity(n, n) * 0.05
}

proptest! {
    #[test]
    fn class_iv_torque_is_gravity_plus_dissipative_damping(
        qdot in prop::collection::vec(-5.0..5.0f64, 3),
        g in prop::collection::vec(-50.0..50.0f64, 3),
        vals in prop::collection::vec(-2.0..2.0f64, 9),
    ) {
        let mut cfg = ArnsConfig::default();
        cfg.control.torque_limit_nm = PerJoint::Uniform(1e6);
        let mut a = Nervous::new(&cfg, 3, &[0.0, 0.5, -0.5], 1e-3).unwrap();
        let m = spd(3, &vals);
        let jc = DMatrix::from_fn(3, 3, |i, j| vals[(i + 2 * j) % 9]);
        // δ = 5 mm → p = r(10 mm) ≈ 236.7 ≥ s3 = 120 → class IV.
        let o = a.step(
            &Stimulus { depth_m: 0.005, object_radius_m: 0.1, t_ac_counts: 0.0, u_c: Vector3::z(), contact_jacobian: &jc, in_contact: true },
            &RobotState { q: &[0.3, 0.2, 0.1], qdot: &qdot, mass: &m, gravity_torque: &g },
        );
        prop_assert_eq!(o.pain, PainClass::IV);
        let mut power = 0.0;
        for j in 0..3 {
            // τ − τ_G = −D q̇ with D = 10 (default).
            prop_assert!((o.tau[j] - g[j] + 10.0 * qdot[j]).abs() < 1e-12);
            power += (o.tau[j] - g[j]) * qdot[j];
        }
        prop_assert!(power <= 0.0);
        // Latched: a quiet step is still IV; reset leaves it.
        let quiet = Stimulus { depth_m: 0.0, object_radius_m: 0.1, t_ac_counts: 0.0, u_c: Vector3::z(), contact_jacobian: &jc, in_contact: false };
        let rs = RobotState { q: &[0.3, 0.2, 0.1], qdot: &qdot, mass: &m, gravity_torque: &g };
        prop_assert_eq!(a.step(&quiet, &rs).pain, PainClass::IV);
        a.reset();
        prop_assert_eq!(a.step(&quiet, &rs).pain, PainClass::I);
    }

    #[test]
    #[allow(clippy::nonminimal_bool)]
    fn arbitrary_f64_inputs_give_finite_torque_and_fault_when_invalid(
        depth in any::<f64>(),
        radius in prop_oneof![Just(0.1), any::<f64>()],
        t_ac in prop_oneof![Just(0.0), any::<f64>()],
        q in prop::collection::vec(prop_oneof![-1.0..1.0f64, any::<f64>()], 2),
        qdot in prop::collection::vec(prop_oneof![-1.0..1.0f64, any::<f64>()], 2),
        g in prop::collection::vec(prop_oneof![-1.0..1.0f64, any::<f64>()], 2),
        m01 in prop_oneof![Just(0.1), any::<f64>()],
        u in prop_oneof![Just(1.0), any::<f64>()],
    ) {
        let cfg = ArnsConfig::default();
        let mut a = Nervous::new(&cfg, 2, &[0.0, 0.0], 1e-3).unwrap();
        let m = DMatrix::from_row_slice(2, 2, &[1.0, m01, m01, 1.0]);
        let jc = DMatrix::from_row_slice(3, 2, &[1.0, 0.5, 0.0, 1.0, 0.0, 0.0]);
        let o = a.step(
            &Stimulus { depth_m: depth, object_radius_m: radius, t_ac_counts: t_ac, u_c: Vector3::new(u, 0.0, 0.0), contact_jacobian: &jc, in_contact: true },
            &RobotState { q: &q, qdot: &qdot, mass: &m, gravity_torque: &g },
        );
        for t in o.tau.iter() {
            prop_assert!(t.is_finite());
            prop_assert!(t.abs() <= 176.0);
        }
        let invalid = !(depth.is_finite() && depth >= 0.0)
            || !(radius.is_finite() && radius > 0.0)
            || !t_ac.is_finite()
            || q.iter().chain(&qdot).chain(&g).any(|v| !v.is_finite())
            || !m01.is_finite()
            || !(u.abs() >= 0.9 && u.abs() <= 1.1)
            || m01.abs() >= 1.0; // M = [[1, m], [m, 1]] is SPD iff |m| < 1
        prop_assert_eq!(o.fault.is_some(), invalid, "fault {:?}", o.fault);
        if invalid {
            prop_assert_eq!(o.pain, PainClass::IV);
        }
        for v in o.q_d.iter().chain(o.k_d.iter()).chain(o.tau_ff.iter()) {
            prop_assert!(v.is_finite());
        }
    }
}

#[test]
fn fault_with_non_finite_gravity_gives_zero_torque() {
    let mut a = Nervous::new(&ArnsConfig::default(), 1, &[0.0], 1e-3).unwrap();
    let m = DMatrix::from_element(1, 1, 1.0);
    let jc = DMatrix::zeros(3, 1);
    let o = a.step(
        &common::no_contact(&jc),
        &RobotState {
            q: &[0.0],
            qdot: &[f64::NAN],
            mass: &m,
            gravity_torque: &[f64::INFINITY],
        },
    );
    assert_eq!(o.tau[0], 0.0);
    assert!(matches!(o.fault, Some(arns_core::Fault::RobotState { .. })));
}

#[test]
fn wrong_lengths_are_a_fault_not_a_panic() {
    let mut a = Nervous::new(&ArnsConfig::default(), 2, &[0.0, 0.0], 1e-3).unwrap();
    let m = DMatrix::identity(2, 2);
    let jc = DMatrix::zeros(3, 2);
    let o = a.step(
        &common::no_contact(&jc),
        &RobotState {
            q: &[0.0],
            qdot: &[0.0, 0.0],
            mass: &m,
            gravity_torque: &[1.0, 2.0],
        },
    );
    assert!(matches!(
        o.fault,
        Some(arns_core::Fault::Dimension {
            field: "robot.q",
            ..
        })
    ));
    assert_eq!(o.tau.as_slice(), &[1.0, 2.0]);
}

/// An indefinite or asymmetric mass matrix is reported as `Fault::MassNotSpd` in every class:
/// in I–III through √M, in the latched class IV (whose passive law uses no M) through the
/// cheaper SPD check; a valid M gives no fault in either.
#[test]
fn invalid_mass_is_reported_in_every_class() {
    let jc = DMatrix::from_fn(3, 2, |i, j| if i == j { 1.0 } else { 0.0 });
    let good = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0]);
    let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
    let asymmetric = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.4, 1.0]);
    let step = |a: &mut Nervous, depth: f64, m: &DMatrix<f64>| {
        a.step(
            &Stimulus {
                depth_m: depth,
                object_radius_m: 0.1,
                t_ac_counts: 0.0,
                u_c: Vector3::z(),
                contact_jacobian: &jc,
                in_contact: depth > 0.0,
            },
            &RobotState {
                q: &[0.0, 0.0],
                qdot: &[0.1, -0.2],
                mass: m,
                gravity_torque: &[1.0, 2.0],
            },
        )
        .clone()
    };
    for bad in [&indefinite, &asymmetric] {
        // Class I, no contact.
        let mut a = Nervous::new(&ArnsConfig::default(), 2, &[0.0, 0.0], 1e-3).unwrap();
        assert!(step(&mut a, 0.0, &good).fault.is_none());
        let o = step(&mut a, 0.0, bad);
        assert_eq!(
            o.fault,
            Some(arns_core::Fault::MassNotSpd),
            "class I: {o:?}"
        );
        // Class IV (δ = 5 mm), then the same while latched.
        let mut a = Nervous::new(&ArnsConfig::default(), 2, &[0.0, 0.0], 1e-3).unwrap();
        let o = step(&mut a, 0.005, &good);
        assert_eq!((o.pain, o.fault), (PainClass::IV, None));
        let o = step(&mut a, 0.0, bad);
        assert_eq!(o.pain, PainClass::IV);
        assert_eq!(
            o.fault,
            Some(arns_core::Fault::MassNotSpd),
            "class IV: {o:?}"
        );
        assert!(step(&mut a, 0.0, &good).fault.is_none());
    }
}

#[test]
fn a_depth_without_contact_is_a_fault_and_no_depth_without_contact_is_quiet() {
    let mut a = Nervous::new(&ArnsConfig::default(), 1, &[0.0], 1e-3).unwrap();
    let m = DMatrix::from_element(1, 1, 1.0);
    let jc = DMatrix::zeros(3, 1);
    let robot = RobotState {
        q: &[0.0],
        qdot: &[0.5],
        mass: &m,
        gravity_torque: &[2.0],
    };
    // Not in contact, depth 0: nothing to feel, class I, no fault.
    let o = a.step(&common::no_contact(&jc), &robot);
    assert!(o.fault.is_none());
    assert_eq!(o.pain, PainClass::I);
    // Not in contact, yet a depth: an inconsistent stimulus, the safe state.
    let mut stim = common::no_contact(&jc);
    stim.depth_m = 1e-3;
    let o = a.step(&stim, &robot);
    match o.fault {
        Some(arns_core::Fault::Stimulus { field, value, .. }) => {
            assert_eq!((field, value), ("depth_m", 1e-3));
        }
        other => panic!("expected a depth fault, got {other:?}"),
    }
    assert_eq!(o.pain, PainClass::IV);
    // Passive: τ = τ_G − D q̇ with D = 10 (default).
    assert!(
        (o.tau[0] - (2.0 - 10.0 * 0.5)).abs() < 1e-12,
        "{}",
        o.tau[0]
    );
}
