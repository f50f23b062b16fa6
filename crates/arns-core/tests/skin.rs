//! `Skin`: several tissue patches, per-contact perception pools, the robot class across
//! patches (crates/arns-core/src/skin.rs).

mod common;

use arns_core::config::{ArnsConfig, PerJoint};
use arns_core::skin::{PatchSpec, Skin, SkinContact};
use arns_core::{Channel, Nervous, PainClass, Perception, RobotState, Stimulus};
use nalgebra::{DMatrix, Vector3};

const DT: f64 = 1e-3;
const R_C: f64 = 0.1;

/// The 1-DoF rig (tests/common) with a faster τ_p recovery.
fn rig() -> ArnsConfig {
    let mut c = common::rig();
    for g in &mut c.control.classes[1..] {
        g.tau_recovery_accel_nm_per_s2 = PerJoint::Uniform(500.0);
    }
    c
}

fn patch(cfg: &ArnsConfig, max_contacts: usize) -> PatchSpec {
    PatchSpec {
        tissue: cfg.tissue.clone(),
        spiking: cfg.spiking.clone(),
        interpretation: cfg.interpretation.clone(),
        max_contacts,
    }
}

struct Robot {
    jc: DMatrix<f64>,
    m: DMatrix<f64>,
}

impl Robot {
    fn new() -> Self {
        Robot {
            jc: DMatrix::from_column_slice(3, 1, &[1.0, 0.0, 0.0]),
            m: DMatrix::from_element(1, 1, 4.5),
        }
    }
    fn state<'a>(&'a self, q: &'a [f64], qd: &'a [f64]) -> RobotState<'a> {
        RobotState {
            q,
            qdot: qd,
            mass: &self.m,
            gravity_torque: &[0.0],
        }
    }
    fn contact(&self, patch: usize, key: u64, depth_m: f64) -> SkinContact<'_> {
        SkinContact {
            patch,
            key,
            depth_m,
            object_radius_m: R_C,
            u_c: Vector3::x(),
            j_c: &self.jc,
        }
    }
}

/// A press profile (m): up to 3 mm and back, a pause, a second lighter press, a long rest.
fn depth_at(k: usize) -> f64 {
    let t = k as f64 * DT;
    let press = |t0: f64, dur: f64, peak: f64| {
        let x = (t - t0) / dur;
        if (0.0..=1.0).contains(&x) {
            peak * (std::f64::consts::PI * x).sin()
        } else {
            0.0
        }
    };
    press(0.1, 0.6, 3e-3) + press(1.2, 0.4, 1.2e-3)
}

#[test]
fn one_patch_and_one_contact_key_give_nervous_bit_for_bit() {
    // Slow recoveries: the controller is still adapted when s has returned to 0, so the
    // return to I waits for it (the robot graph's full-recovery condition is exercised).
    let mut cfg = rig();
    for g in &mut cfg.control.classes[1..] {
        g.q_recovery_accel_rad_per_s2 = PerJoint::Uniform(0.05);
        g.k_relax_accel_nm_per_rad_s2 = PerJoint::Uniform(200.0);
        g.tau_recovery_accel_nm_per_s2 = PerJoint::Uniform(20.0);
    }
    let robot = Robot::new();
    let mut nervous = Nervous::new(&cfg, 1, &[0.0], DT).unwrap();
    let mut skin = Skin::new(&cfg, &[patch(&cfg, 2)], &[0.0], DT).unwrap();
    let mut classes = std::collections::BTreeSet::new();
    // Close the loop on a point mass, so q and q̇ carry both controllers' history.
    let (mut q, mut qd) = (0.0_f64, 0.0_f64);
    let mut zero_s_before_i = 0;
    for k in 0..20_000 {
        let d = depth_at(k);
        let qs = [q];
        let qds = [qd];
        let out = nervous.step(
            &Stimulus {
                depth_m: d,
                object_radius_m: R_C,
                t_ac_counts: 0.0,
                u_c: Vector3::x(),
                contact_jacobian: &robot.jc,
                in_contact: d > 0.0,
            },
            &robot.state(&qs, &qds),
        );
        let contacts = [robot.contact(0, 42, d)];
        let n = if d > 0.0 { 1 } else { 0 };
        let tau = skin
            .step(&contacts[..n], 0.0, &robot.state(&qs, &qds))
            .tau
            .clone();
        assert_eq!(tau[0].to_bits(), out.tau[0].to_bits(), "τ at step {k}");
        assert_eq!(skin.class(), out.pain, "class at step {k}");
        let c = skin.controller();
        assert_eq!(
            c.q_d()[0].to_bits(),
            out.q_d[0].to_bits(),
            "q_d at step {k}"
        );
        assert_eq!(
            c.k_d()[0].to_bits(),
            out.k_d[0].to_bits(),
            "K_d at step {k}"
        );
        assert_eq!(
            c.tau_ff()[0].to_bits(),
            out.tau_ff[0].to_bits(),
            "τ_ff at {k}"
        );
        assert_eq!(
            skin.patches()[0].slots()[0].spikes(),
            out.spikes,
            "s at step {k}"
        );
        classes.insert(out.pain);
        if out.spikes.is_zero() && out.pain != PainClass::I {
            zero_s_before_i += 1;
        }
        qd += (tau[0] / 4.5) * DT;
        q += qd * DT;
    }
    assert!(
        classes.len() >= 3,
        "the profile visits several classes: {classes:?}"
    );
    assert!(
        zero_s_before_i > 100,
        "s = 0 while still in pain: {zero_s_before_i} steps"
    );
    assert_eq!(skin.class(), PainClass::I, "recovered by the end");
}

/// The smallest depth (0.05 mm grid) whose instantaneous level is `class`.
fn depth_for(cfg: &ArnsConfig, class: PainClass) -> f64 {
    (1..400)
        .map(|i| i as f64 * 5e-5)
        .find(|&d| {
            let mut p = Perception::new(cfg, 1, DT).unwrap();
            p.step(d, R_C, 0.0).pain == class
        })
        .expect("the rig's tissue reaches the class")
}

#[test]
fn one_patch_in_iii_and_another_in_ii_hold_the_robot_at_iii_until_both_recover() {
    let cfg = rig();
    let robot = Robot::new();
    let (d2, d3) = (
        depth_for(&cfg, PainClass::II),
        depth_for(&cfg, PainClass::III),
    );
    let mut skin = Skin::new(&cfg, &[patch(&cfg, 1), patch(&cfg, 1)], &[0.0], DT).unwrap();
    let step = |skin: &mut Skin, contacts: &[SkinContact<'_>]| {
        skin.step(contacts, 0.0, &robot.state(&[0.0], &[0.0]));
        (
            skin.patches()[0].class(),
            skin.patches()[1].class(),
            skin.class(),
        )
    };
    let both = [robot.contact(0, 1, d3), robot.contact(1, 2, d2)];
    for _ in 0..50 {
        step(&mut skin, &both);
    }
    assert_eq!(
        step(&mut skin, &both),
        (PainClass::III, PainClass::II, PainClass::III)
    );
    // Patch 0 is released and recovers; patch 1 still hurts: the robot stays III.
    let only_b = [robot.contact(1, 2, d2)];
    let mut patch0_back = false;
    for _ in 0..3000 {
        let (a, b, r) = step(&mut skin, &only_b);
        patch0_back |= a == PainClass::I;
        assert_eq!(b, PainClass::II);
        assert_eq!(r, PainClass::III, "robot class while patch 1 is in II");
    }
    assert!(patch0_back, "patch 0 recovered to I on its own");
    // Both released: back to I once every s is 0 and the controller has recovered.
    let mut back = None;
    for k in 0..20_000 {
        if step(&mut skin, &[]).2 == PainClass::I {
            back = Some(k);
            break;
        }
    }
    assert!(
        back.is_some(),
        "the robot returns to I after both patches recovered"
    );
}

#[test]
fn class_iv_on_any_patch_latches_the_robot() {
    let cfg = rig();
    let robot = Robot::new();
    let d4 = depth_for(&cfg, PainClass::IV);
    let mut skin = Skin::new(&cfg, &[patch(&cfg, 1), patch(&cfg, 1)], &[0.0], DT).unwrap();
    skin.step(
        &[robot.contact(1, 9, d4)],
        0.0,
        &robot.state(&[0.0], &[0.0]),
    );
    assert_eq!(skin.class(), PainClass::IV);
    for _ in 0..5000 {
        skin.step(&[], 0.0, &robot.state(&[0.0], &[0.0]));
    }
    assert_eq!(skin.class(), PainClass::IV, "latched");
    assert_eq!(skin.controller().k_d()[0], 0.0, "passive: no stiffness");
    skin.reset();
    skin.step(&[], 0.0, &robot.state(&[0.0], &[0.0]));
    assert_eq!(skin.class(), PainClass::I);
}

#[test]
fn a_full_pool_feels_the_deepest_new_contacts_and_counts_the_rest() {
    let cfg = rig();
    let robot = Robot::new();
    let mut skin = Skin::new(&cfg, &[patch(&cfg, 2)], &[0.0], DT).unwrap();
    let three = [
        robot.contact(0, 1, 1e-3),
        robot.contact(0, 2, 3e-3),
        robot.contact(0, 3, 2e-3),
    ];
    skin.step(&three, 0.0, &robot.state(&[0.0], &[0.0]));
    let keys: Vec<_> = skin.patches()[0].slots().iter().map(|s| s.key()).collect();
    assert_eq!(keys, [Some(2), Some(3)], "the two deepest");
    let o = skin.overflow(0);
    assert_eq!((o.now, o.contacts, o.steps), (1, 1, 1), "key 1 not felt");
    assert_eq!(skin.drives(), 2);
    // Held contacts keep their slots even when a new one is deeper.
    let deeper = [
        robot.contact(0, 2, 3e-3),
        robot.contact(0, 3, 2e-3),
        robot.contact(0, 4, 4e-3),
    ];
    skin.step(&deeper, 0.0, &robot.state(&[0.0], &[0.0]));
    let keys: Vec<_> = skin.patches()[0].slots().iter().map(|s| s.key()).collect();
    assert_eq!(keys, [Some(2), Some(3)]);
    let o = skin.overflow(0);
    assert_eq!(
        (o.now, o.contacts, o.steps),
        (1, 2, 2),
        "key 4, a second contact"
    );
    // The same key unfelt again in the next step is the same contact, one more step.
    skin.step(&deeper, 0.0, &robot.state(&[0.0], &[0.0]));
    let o = skin.overflow(0);
    assert_eq!((o.now, o.contacts, o.steps), (1, 2, 3));
    assert_eq!(skin.output().overflow[0], o, "the output carries it");
    // Key 4 leaves and comes back: a new run of unfelt steps, a new contact.
    skin.step(&three[1..], 0.0, &robot.state(&[0.0], &[0.0]));
    assert_eq!(skin.overflow(0).now, 0);
    skin.step(&deeper, 0.0, &robot.state(&[0.0], &[0.0]));
    let o = skin.overflow(0);
    assert_eq!((o.now, o.contacts, o.steps), (1, 3, 4));
}

#[test]
fn a_new_contact_on_a_full_patch_takes_over_a_released_slot_and_its_memory() {
    let cfg = rig();
    let robot = Robot::new();
    let mut skin = Skin::new(&cfg, &[patch(&cfg, 1)], &[0.0], DT).unwrap();
    let mut one = Nervous::new(&cfg, 1, &[0.0], DT).unwrap();
    let stim = |d: f64| Stimulus {
        depth_m: d,
        object_radius_m: R_C,
        t_ac_counts: 0.0,
        u_c: Vector3::x(),
        contact_jacobian: &robot.jc,
        in_contact: d > 0.0,
    };
    for _ in 0..200 {
        skin.step(
            &[robot.contact(0, 7, 2e-3)],
            0.0,
            &robot.state(&[0.0], &[0.0]),
        );
        one.step(&stim(2e-3), &robot.state(&[0.0], &[0.0]));
    }
    skin.step(&[], 0.0, &robot.state(&[0.0], &[0.0]));
    one.step(&stim(0.0), &robot.state(&[0.0], &[0.0]));
    let xi = skin.patches()[0].slots()[0].spikes()[Channel::Xi];
    assert!(xi > 0.0, "released, still decaying");
    // Another body touches: the one slot is released, so the new contact takes it over and
    // goes on from its memory, as the single fingertip's one encoder does.
    skin.step(
        &[robot.contact(0, 8, 1e-3)],
        0.0,
        &robot.state(&[0.0], &[0.0]),
    );
    let o = one.step(&stim(1e-3), &robot.state(&[0.0], &[0.0]));
    let slot = &skin.patches()[0].slots()[0];
    assert_eq!(slot.key(), Some(8));
    assert!(slot.in_contact());
    assert_eq!(slot.spikes(), o.spikes, "the memory goes on");
    assert_eq!(skin.overflow(0), Default::default(), "nothing unfelt");
    // Two at once on one slot: the held one stays, the other is not felt.
    skin.step(
        &[robot.contact(0, 8, 1e-3), robot.contact(0, 9, 3e-3)],
        0.0,
        &robot.state(&[0.0], &[0.0]),
    );
    assert_eq!(skin.patches()[0].slots()[0].key(), Some(8));
    assert_eq!(skin.overflow(0).contacts, 1);
}

#[test]
fn a_released_contact_keeps_its_slot_until_quiet_and_a_new_one_takes_another() {
    let cfg = rig();
    let robot = Robot::new();
    let mut skin = Skin::new(&cfg, &[patch(&cfg, 2)], &[0.0], DT).unwrap();
    for _ in 0..200 {
        skin.step(
            &[robot.contact(0, 7, 2e-3)],
            0.0,
            &robot.state(&[0.0], &[0.0]),
        );
    }
    // Released: its state (ξ) still decays in its slot.
    skin.step(&[], 0.0, &robot.state(&[0.0], &[0.0]));
    let slot = &skin.patches()[0].slots()[0];
    assert_eq!(slot.key(), Some(7));
    assert!(!slot.in_contact());
    assert!(slot.spikes()[Channel::Xi] > 0.0, "ξ outlives the contact");
    skin.step(
        &[robot.contact(0, 8, 1e-3)],
        0.0,
        &robot.state(&[0.0], &[0.0]),
    );
    let keys: Vec<_> = skin.patches()[0].slots().iter().map(|s| s.key()).collect();
    assert_eq!(keys, [Some(7), Some(8)]);
    for _ in 0..5000 {
        skin.step(&[], 0.0, &robot.state(&[0.0], &[0.0]));
    }
    let keys: Vec<_> = skin.patches()[0].slots().iter().map(|s| s.key()).collect();
    assert_eq!(keys, [None, None], "quiet slots are free again");
}

#[test]
fn a_contact_sliding_onto_another_patch_is_a_new_contact_there_and_decays_on_the_first() {
    let cfg = rig();
    let robot = Robot::new();
    let pair = [patch(&cfg, 2), patch(&cfg, 2)];
    let mut skin = Skin::new(&cfg, &pair, &[0.0], DT).unwrap();
    let state = |q: &'static [f64]| robot.state(q, &[0.0]);
    let d = depth_for(&cfg, PainClass::II);
    // One body (key 7) presses patch 0, then slides across the border onto patch 1.
    for _ in 0..200 {
        skin.step(&[robot.contact(0, 7, d)], 0.0, &state(&[0.0]));
    }
    assert_eq!(skin.patches()[0].class(), PainClass::II);
    skin.step(&[robot.contact(1, 7, d)], 0.0, &state(&[0.0]));
    let (first, second) = (&skin.patches()[0], &skin.patches()[1]);
    // On patch 0 the key keeps its slot out of contact while its state decays; patch 1 has
    // it as a contact of its own from the first step there.
    assert_eq!(first.slots()[0].key(), Some(7));
    assert!(!first.slots()[0].in_contact());
    assert_eq!(second.slots()[0].key(), Some(7));
    assert!(second.slots()[0].in_contact());
    // Exactly one drive reaches the controller: the slide does not double the contact.
    assert_eq!(skin.drives(), 1);
    // The robot stays in II throughout; patch 0 returns to I once its slot is quiet.
    assert_eq!(skin.class(), PainClass::II);
    for _ in 0..200 {
        skin.step(&[robot.contact(1, 7, d)], 0.0, &state(&[0.0]));
        assert_eq!(skin.class(), PainClass::II);
    }
    assert_eq!(skin.patches()[1].class(), PainClass::II);
    for _ in 0..5000 {
        skin.step(&[robot.contact(1, 7, d)], 0.0, &state(&[0.0]));
    }
    assert_eq!(skin.patches()[0].class(), PainClass::I);
    assert_eq!(
        skin.patches()[0].slots()[0].key(),
        None,
        "its slot is free again"
    );
    assert_eq!(skin.class(), PainClass::II, "patch 1 still hurts");
}

#[test]
fn bad_contacts_and_configs_are_refused() {
    let cfg = rig();
    let robot = Robot::new();
    let mut bad = patch(&cfg, 0);
    let e = Skin::new(&cfg, &[bad.clone()], &[0.0], DT).unwrap_err();
    assert!(e.to_string().contains("patches[0].max_contacts"), "{e}");
    bad.max_contacts = 1;
    bad.tissue.layers[1].thickness_m = -1.0;
    let e = Skin::new(&cfg, &[patch(&cfg, 1), bad], &[0.0], DT).unwrap_err();
    assert!(
        e.to_string().starts_with("patches[1].tissue.layers[1]"),
        "{e}"
    );
    assert!(Skin::new(&cfg, &[], &[0.0], DT).is_err());
    let mut skin = Skin::new(&cfg, &[patch(&cfg, 1)], &[0.0], DT).unwrap();
    skin.step(
        &[robot.contact(3, 1, 1e-3)],
        0.0,
        &robot.state(&[0.0], &[0.0]),
    );
    assert!(skin.fault().is_some(), "unknown patch");
    assert_eq!(skin.class(), PainClass::IV, "a fault latches IV");
    let mut skin = Skin::new(&cfg, &[patch(&cfg, 1)], &[0.0], DT).unwrap();
    skin.step(
        &[robot.contact(0, 1, f64::NAN)],
        0.0,
        &robot.state(&[0.0], &[0.0]),
    );
    assert!(skin.fault().is_some(), "NaN depth");
    assert!(skin.controller().tau()[0].is_finite());
}
