//! The whole-arm skin's several-contact laws end to end on the planar 3-DoF chain
//! (models/chain3.xml): MuJoCo's contact solver, the harness's tissue sensor (one stimulus per
//! (patch, touching body); several MuJoCo points of one pair are one contact, the deepest
//! counts) and the `Skin` controller. crates/arns-core/tests/contacts.rs checks the same laws
//! on hand-made Jacobians without MuJoCo; here the depths, normals and Jacobians are MuJoCo's.
//!
//! - Contacts on two links superpose, and a contact on link 1 moves no distal joint.
//! - Two equal and opposite contacts cancel in q_d and τ_ff while K_d rises at twice the rate
//!   of either alone.
//! - A contact split into two coincident geoms is felt once.
//! - Press depths give the classes of the forearm pad's thresholds.
//!
//! **Replays.** A run's stimuli (`Simulation::contacts()` after each step) are fed into a
//! fresh skin controller of the same scenario (`ArnsController::with_skin`) with the robot held
//! at q_task at rest. q_d, K_d and the classes do not read the robot state (Eqs. (16)–(20)), so
//! replaying all of a run's stimuli gives the run's q_d, K_d and classes bit for bit (checked);
//! τ_ff differs from the run's by τ_comp (Eq. (24), class I only), which is 0 with q held. A
//! replay of some of a run's stimuli is that run's controller with the other contacts absent
//! and everything else (depths, points, Jacobians) as MuJoCo gave it.

use arns_core::{Channel, PainClass, RobotState};
use harness::controller::{ArnsController, ContactStimulus, Controller, ControllerInput, Output};
use harness::prepare::Prepared;
use harness::Simulation;
use nalgebra::DMatrix;
use serde_json::{json, Value};

mod common;

/// Patch indices: the scenario's patch map in name order, pad1, pad2, pad3.
const PAD1: usize = 0;
const PAD2: usize = 1;
const PAD3: usize = 2;
/// Time step, s (chain3's `timestep`).
const T_S: f64 = 1e-3;
/// K* and K_max of the skin scenarios' controller (scenarios/lwr4plus-touch.json), N·m/rad.
const K_REF: f64 = 500.0;
const K_MAX: f64 = 1000.0;
/// k_K on ξ of classes I, II, III (Table II as in scenarios/lwr4plus-touch.json), N·m/(rad·s).
const K_K_XI: [f64; 3] = [0.0, 6000.0, 8000.0];
/// Probe centre height above a pad's axis at first touch: pad radius 72 mm + probe radius
/// 20 mm (chain3's contact poses, models/README.md).
const CONTACT_Z_M: f64 = 0.092;
/// x of the probes' contact poses: the middle of each pad (0.06–0.24 m along links whose joints
/// are at x = 0, 0.3 and 0.6 m).
const PAD_X_M: [f64; 3] = [0.15, 0.45, 0.75];
/// Press depth (past first touch, mm) ↔ class on the forearm pad's tissue with a 20 mm ball
/// (docs/skin.md, "The LWR4+ pads"): II from 3.03 mm, III from 3.96 mm, IV from 7.8 mm.
const DEPTH_II_MM: f64 = 3.03;
const DEPTH_III_MM: f64 = 3.96;
const DEPTH_IV_MM: f64 = 7.8;

/// A press script: how far past first touch the probe goes and how fast it gets there.
#[derive(Clone, Copy)]
struct Press {
    depth_mm: f64,
    approach_s: f64,
}

/// 3.5 mm, between the II and III depths: class II. The 0.8 s cosine approach from the park
/// pose 0.3 m away enters the pad at about 0.13 m/s; the robot yields little before the reflex
/// (peak depth 3.45 mm on pad1, 3.28 mm on pad2).
const LIGHT: Press = Press {
    depth_mm: 3.5,
    approach_s: 0.8,
};
/// 5 mm in 0.3 s, between the III and IV depths: class III (peak depth 4.93 mm on pad1).
const STRIKE: Press = Press {
    depth_mm: 5.0,
    approach_s: 0.3,
};
/// 9 mm in 0.2 s, past the IV depth: class IV (peak depth 8.78 mm on pad1).
const CRUSH: Press = Press {
    depth_mm: 9.0,
    approach_s: 0.2,
};

/// A patch with the forearm pad's tissue and thresholds (scenarios/lwr4plus-skin.json): three
/// Ecoflex 00-30 layers of 2, 4 and 6 mm (E 118 kPa, ν 0.49, the fingertip's receptor
/// densities × 0.0289), robot radius 72 mm (chain3's pads have the forearm pad's radius), a
/// rigid steel object; p thresholds 0.28929, 0.665367, 1.157161 (the II, III, IV depths).
fn pad(geom: &str) -> Value {
    let layer = |t: f64, rho: f64| {
        json!({"thickness_m": t, "youngs_modulus_pa": 118e3, "poisson_ratio": 0.49,
               "density_per_m3": rho})
    };
    json!({
        "geoms": [geom],
        "tissue": {
            "layers": [layer(0.002, 289290.1), layer(0.004, 303754.7), layer(0.006, 318219.2)],
            "effective_depth_factor": 2.0,
            "robot_radius_m": 0.072,
            "object_youngs_modulus_pa": 200e9,
            "object_poisson_ratio": 0.3
        },
        "interpretation": {
            "thresholds": [{"p": 0.28929}, {"p": 0.665367}, {"p": 1.157161}],
            "switch_channels": ["p"],
            "switch_rule": "any"
        },
        "max_contacts": 4
    })
}

/// Class II or III gains of scenarios/lwr4plus-touch.json, with k_τ of Eq. (25) from the pad's
/// maxima in a 5 mm press (r_max ≈ 0.45 counts, r_v,max ≈ 40 counts/s, measured on pad1 with
/// STRIKE) and f_p,max (N): the lwr4plus scenarios give k_τ = 0, and τ_ff needs a direction
/// term to check.
fn gains(k_q_p: f64, q_acc: f64, k_k_xi: f64, f_p_max_n: f64) -> Value {
    let k_tau = arns_core::control::k_tau_from_maxima(0.45, 40.0, f_p_max_n);
    json!({"k_q": {"p": k_q_p}, "q_recovery_accel_rad_per_s2": q_acc, "k_k": {"xi": k_k_xi},
           "k_relax_accel_nm_per_rad_s2": 20.0,
           "k_tau": {"r": k_tau[Channel::R], "r_v": k_tau[Channel::Rv]},
           "tau_recovery_accel_nm_per_s2": 50.0, "w_comp_nm_per_rad_s": 0.0})
}

/// The chain with a pad patch per link and the skin scenarios' aRNS (scenarios/lwr4plus-touch
/// .json: spiking, K* 500, K_max 1000 N·m/rad, Table II's k_q on p and k_K on ξ, W 10 in class
/// I; k_τ as [`gains`]; f_p,max 10 N in II and 20 N in III, the default's doubling), one torque
/// limit of 20 N·m (chain3's motor ctrlrange), 2 s of `events`.
fn scenario(events: &[Value]) -> String {
    let model = common::root().join("models/chain3.xml");
    json!({
        "name": "chain3",
        "description": "presses on the 3-DoF chain's skin pads",
        "model": model.canonicalize().expect("models/chain3.xml"),
        "duration_s": 2.0,
        "timestep_s": T_S,
        "robot": {
            "joints": ["chain_joint1", "chain_joint2", "chain_joint3"],
            "actuators": ["chain_motor1", "chain_motor2", "chain_motor3"],
            "keyframe": "home",
            "patches": {"pad1": pad("pad1"), "pad2": pad("pad2"), "pad3": pad("pad3")},
            "default_object_radius_m": 0.1
        },
        "arns": {
            "spiking": {"xi_growth_per_j": 450.0, "xi_decay_per_s2": 2.0, "stack_capacity": 65536},
            "control": {
                "k_ref_nm_per_rad": K_REF,
                "k_max_nm_per_rad": K_MAX,
                "damping_ratio": std::f64::consts::FRAC_1_SQRT_2,
                "classes": [
                    {"k_q": {}, "q_recovery_accel_rad_per_s2": 0.0, "k_k": {},
                     "k_relax_accel_nm_per_rad_s2": 0.0, "k_tau": {},
                     "tau_recovery_accel_nm_per_s2": 0.0, "w_comp_nm_per_rad_s": 10.0},
                    gains(2.0, 0.01, K_K_XI[1], 10.0),
                    gains(3.0, 0.005, K_K_XI[2], 20.0)
                ],
                "class_iv_damping_nm_s_per_rad": 10.0,
                "torque_limit_nm": 20.0
            }
        },
        "events": events
    })
    .to_string()
}

/// `body` presses `pad` from above (from below with `below`) by `p`: from 0.1 s, the approach,
/// a 0.5 s hold and the release back to the park pose.
fn press(body: &str, pad: usize, below: bool, p: Press) -> Value {
    let z = CONTACT_Z_M - p.depth_mm * 1e-3;
    let to = [PAD_X_M[pad], 0.0, if below { -z } else { z }];
    json!({"at_s": 0.1, "action": {"press": {"body": body, "to_m": to,
        "approach_s": p.approach_s, "hold_s": 0.5, "release_s": p.approach_s}}})
}

/// One step's controller output and input.
#[derive(Debug, Clone)]
struct Step {
    q_d: Vec<f64>,
    k_d: Vec<f64>,
    tau_ff: Vec<f64>,
    class: PainClass,
    patch_classes: Vec<PainClass>,
    t_ac: f64,
    /// The stimuli the controller got.
    stimuli: Vec<ContactStimulus>,
    /// Depths of MuJoCo's contact points with penetration (runs only).
    points: Vec<f64>,
    /// Σ ξ over the skin's slots in contact (replays only).
    xi_sum: f64,
}

impl Step {
    fn new(
        q_d: &[f64],
        k_d: &[f64],
        tau_ff: &[f64],
        class: PainClass,
        patches: &[PainClass],
    ) -> Self {
        Step {
            q_d: q_d.to_vec(),
            k_d: k_d.to_vec(),
            tau_ff: tau_ff.to_vec(),
            class,
            patch_classes: patches.to_vec(),
            t_ac: 0.0,
            stimuli: Vec::new(),
            points: Vec::new(),
            xi_sum: 0.0,
        }
    }
    fn from_output(o: &Output) -> Self {
        let v = |x: &nalgebra::DVector<f64>| x.iter().copied().collect::<Vec<_>>();
        Step::new(
            &v(&o.q_d),
            &v(&o.k_d),
            &v(&o.tau_ff),
            o.pain,
            &o.patch_classes,
        )
    }
    /// Deepest stimulus on `patch`, m (0 without one).
    fn depth(&self, patch: usize) -> f64 {
        self.stimuli
            .iter()
            .filter(|c| c.patch == patch)
            .map(|c| c.depth_m)
            .fold(0.0, f64::max)
    }
}

/// A closed-loop run: the prepared scenario, M(q_task) and every step.
struct Run {
    prep: Prepared,
    mass: DMatrix<f64>,
    steps: Vec<Step>,
}

fn run(events: &[Value]) -> Run {
    let prep = Prepared::from_json(&common::FILES, &scenario(events)).unwrap();
    let mut sim = Simulation::new(&prep).unwrap();
    let nv = sim.model().nv();
    let mut mass = vec![0.0; nv * nv];
    let mut steps = Vec::new();
    for k in 0..prep.scenario.steps() {
        let mut s = {
            let out = sim.step().unwrap();
            assert!(out.ended.is_none(), "the run ended at step {k}");
            let r = &out.record;
            let mut s = Step::new(r.q_d, r.k_d, r.tau_ff, r.pain_class, r.patch_classes);
            s.t_ac = r.t_ac;
            s
        };
        if k == 0 {
            // M at home, before anything touched (gravity is off: τ_G = 0).
            sim.data().full_mass_matrix(&mut mass);
        }
        s.stimuli = sim.contacts().to_vec();
        s.points = sim
            .data()
            .contacts()
            .map(|c| c.depth_m())
            .filter(|d| *d > 0.0)
            .collect();
        steps.push(s);
    }
    Run {
        prep,
        mass: DMatrix::from_row_slice(nv, nv, &mass),
        steps,
    }
}

/// The run's stimuli that `keep` accepts, replayed with the robot held at q_task at rest (see
/// the module doc).
fn replay(run: &Run, keep: impl Fn(&ContactStimulus) -> bool) -> Vec<Step> {
    let sc = &run.prep.scenario;
    let specs: Vec<_> = sc
        .robot
        .patches
        .values()
        .map(|p| p.spec(&sc.arns))
        .collect();
    let q = run.prep.q_task().to_vec();
    let mut ctrl = ArnsController::with_skin(&sc.arns, &specs, &q, T_S).unwrap();
    let zero = vec![0.0; q.len()];
    let robot = RobotState {
        q: &q,
        qdot: &zero,
        mass: &run.mass,
        gravity_torque: &zero,
    };
    let mut out = Vec::with_capacity(run.steps.len());
    for (k, s) in run.steps.iter().enumerate() {
        let stimuli: Vec<ContactStimulus> = s.stimuli.iter().filter(|c| keep(c)).cloned().collect();
        let input = ControllerInput::new(k as f64 * T_S, robot, &stimuli, s.t_ac);
        let mut step = Step::from_output(ctrl.step(&input));
        let skin = ctrl.skin();
        step.xi_sum = skin
            .patches()
            .iter()
            .flat_map(|p| p.slots())
            .filter(|slot| slot.in_contact())
            .map(|slot| slot.spikes()[Channel::Xi])
            .sum();
        step.stimuli = stimuli;
        out.push(step);
    }
    out
}

fn all(_: &ContactStimulus) -> bool {
    true
}

/// A replay of all of a run's stimuli is the run's controller: q_d, K_d and classes bit for bit.
fn assert_replay_is_the_run(run: &Run, replayed: &[Step]) {
    for (k, (r, p)) in run.steps.iter().zip(replayed).enumerate() {
        assert_eq!((&r.q_d, &r.k_d), (&p.q_d, &p.k_d), "step {k}");
        assert_eq!(
            (r.class, &r.patch_classes),
            (p.class, &p.patch_classes),
            "step {k}"
        );
    }
}

/// First step at which `f` holds, if any.
fn first(steps: &[Step], f: impl Fn(&Step) -> bool) -> Option<usize> {
    steps.iter().position(f)
}

/// The steps before any of `replays` reaches K_max: Eq. (19)'s clamp is the end of the K_d
/// law's linear range.
fn below_k_max(replays: &[&[Step]]) -> usize {
    let n = replays[0].len();
    (0..n)
        .find(|&k| replays.iter().any(|r| r[k].k_d.iter().any(|&v| v >= K_MAX)))
        .unwrap_or(n)
}

/// The increments of q_d, K_d and τ_ff of a step, from q_task (0: chain3's home), K* and 0.
fn increments(s: &Step) -> [Vec<f64>; 3] {
    [
        s.q_d.clone(),
        s.k_d.iter().map(|k| k - K_REF).collect(),
        s.tau_ff.clone(),
    ]
}

/// Over the steps `0..until` where the three share the robot class (it selects the gains of
/// every contact): the largest |Δ(c) − (Δ(a) + Δ(b))| of each of q_d, K_d and τ_ff, relative
/// to the largest |Δ(a) + Δ(b)| (q_task is 0).
fn superposition_error(c: &[Step], a: &[Step], b: &[Step], until: usize) -> [f64; 3] {
    let mut err = [0.0_f64; 3];
    let mut size = [0.0_f64; 3];
    for k in (0..until).filter(|&k| a[k].class == c[k].class && b[k].class == c[k].class) {
        let (ic, ia, ib) = (increments(&c[k]), increments(&a[k]), increments(&b[k]));
        for q in 0..3 {
            for j in 0..3 {
                let sum = ia[q][j] + ib[q][j];
                err[q] = err[q].max((ic[q][j] - sum).abs());
                size[q] = size[q].max(sum.abs());
            }
        }
    }
    assert!(
        size.iter().all(|s| *s > 0.0),
        "nothing to compare: {size:?}"
    );
    [0, 1, 2].map(|q| err[q] / size[q])
}

/// The reach of each contact: a pad1 contact's Jacobian has zero columns for joints 2 and 3 (a
/// contact on link 1 cannot be moved by distal joints), a pad2 contact's for joint 3; run (a)
/// (pad1 alone) keeps q_d of joints 2 and 3 at q_task, run (c) (pads 1 and 2) that of joint 3.
fn assert_reach(a: &Run, c: &Run) {
    let mut both = 0;
    for (k, s) in c.steps.iter().enumerate() {
        assert!(
            s.stimuli.len() <= 2,
            "step {k}: {} stimuli",
            s.stimuli.len()
        );
        if s.stimuli.len() == 2 {
            assert_ne!(s.stimuli[0].patch, s.stimuli[1].patch, "step {k}");
            both += 1;
        }
    }
    assert!(both > 50, "both pads touched for {both} steps");
    for s in a.steps.iter().chain(&c.steps) {
        for st in &s.stimuli {
            let j = &st.jacobian;
            let reach = match st.patch {
                PAD1 => 1,
                PAD2 => 2,
                other => panic!("a stimulus on patch {other}"),
            };
            for col in 0..3 {
                let norm = j.column(col).norm();
                if col < reach {
                    assert!(norm > 0.1, "patch {} column {col}: {norm}", st.patch);
                } else {
                    assert_eq!(norm, 0.0, "patch {} column {col}", st.patch);
                }
            }
        }
    }
    let q_task = a.prep.q_task();
    for s in &a.steps {
        assert_eq!(&s.q_d[1..], &q_task[1..], "run (a): q_d of joints 2 and 3");
    }
    for s in &c.steps {
        assert_eq!(s.q_d[2], q_task[2], "run (c): q_d of joint 3");
    }
    let retracted = a.steps.iter().map(|s| s.q_d[0].abs()).fold(0.0, f64::max);
    assert!(retracted > 0.01, "joint 1 retracted by {retracted} rad");
}

#[test]
fn contacts_on_two_links_superpose_and_a_link_1_contact_moves_no_distal_joint() {
    let p1 = press("probe1", PAD1, false, LIGHT);
    let p2 = press("probe2", PAD2, false, LIGHT);
    let (a, b) = (
        run(std::slice::from_ref(&p1)),
        run(std::slice::from_ref(&p2)),
    );
    let c = run(&[p1, p2]);
    assert_reach(&a, &c);
    let (ra, rb, rc) = (replay(&a, all), replay(&b, all), replay(&c, all));
    for (r, x) in [(&a, &ra), (&b, &rb), (&c, &rc)] {
        assert_replay_is_the_run(r, x);
    }
    // The controller's law on MuJoCo's stimuli: run (c)'s pad1 and pad2 contacts replayed
    // alone and together, up to K_max (while both touch: the recovery after a contact ends
    // is not a sum). The robot class selects every contact's gains, so the sum holds where
    // the three replays share it (they do: both pads enter II at the same step of (c)).
    let (c1, c2) = (
        replay(&c, |s| s.patch == PAD1),
        replay(&c, |s| s.patch == PAD2),
    );
    let until = below_k_max(&[&c1, &c2, &rc]);
    for k in 0..until {
        assert_eq!(
            (c1[k].class, c2[k].class),
            (rc[k].class, rc[k].class),
            "step {k}"
        );
    }
    let exact = superposition_error(&rc, &c1, &c2, until);
    // q̇_d and K̇_d are sums (Eqs. (18), (19)): rounding only. τ_p's peak-hold acts on the
    // sum of the drives (control/mod.rs, "τ_p hand-off"), which is the sum of the peak-holds
    // only while every drive grows: measured 0.14 % of τ_ff's peak.
    assert!(exact[0] < 1e-12 && exact[1] < 1e-12, "{exact:?}");
    assert!(exact[2] < 0.01, "{exact:?}");
    // Across runs: (c) against (a) + (b), up to K_max (the controller's first 15 ms in class
    // II; q has moved by at most 6e-4 rad, 0.3 mm at pad2). Each contact of (c) is a little
    // shallower than alone (the other contact's force and retraction turn joint 1 too: pad1
    // is 0.3 % shallower at II's onset), and (a) enters II one step before (c) (that step is
    // left out, its increments stay in the later ones). Measured: q_d 3.2 %, K_d 4.2 %, τ_ff
    // 1.4 %; bounds 5, 6 and 3 %. Against a contact left out of the sum, or a max instead of
    // the sum, joint 1 would be off by a third or more.
    let until = below_k_max(&[&ra, &rb, &rc]);
    let runs = superposition_error(&rc, &ra, &rb, until);
    assert!(
        runs[0] < 0.05 && runs[1] < 0.06 && runs[2] < 0.03,
        "{runs:?}"
    );
    // The light press is class II on both pads (3.03 mm < peak < 3.96 mm).
    for (r, pad) in [(&a, PAD1), (&b, PAD2)] {
        let peak = r.steps.iter().map(|s| s.depth(pad)).fold(0.0, f64::max) * 1e3;
        assert!(
            (DEPTH_II_MM..DEPTH_III_MM).contains(&peak),
            "pad {pad}: {peak} mm"
        );
        let class = r.steps.iter().map(|s| s.class).max();
        assert_eq!(class, Some(PainClass::II), "pad {pad}");
    }
}

/// Largest |q_d − q_task| and |τ_ff| of a run.
fn direction_terms(run: &Run) -> (f64, f64) {
    let q_task = run.prep.q_task();
    let max = |f: &dyn Fn(&Step) -> f64| run.steps.iter().map(f).fold(0.0, f64::max);
    (
        max(&|s| {
            s.q_d
                .iter()
                .zip(q_task)
                .map(|(q, t)| (q - t).abs())
                .fold(0.0, f64::max)
        }),
        max(&|s| s.tau_ff.iter().map(|t| t.abs()).fold(0.0, f64::max)),
    )
}

/// Mean K_d rate (of joint 1; K̇_d is one scalar for every joint) from the first class-II step
/// to the last step below K_max, N·m/(rad·step), and that first step.
fn k_d_rate(steps: &[Step]) -> (f64, usize) {
    let onset = first(steps, |s| s.class >= PainClass::II).expect("class II");
    let clamp = first(steps, |s| s.k_d[0] >= K_MAX).expect("K_max");
    (
        (steps[clamp - 1].k_d[0] - K_REF) / (clamp - onset) as f64,
        onset,
    )
}

#[test]
fn equal_and_opposite_contacts_cancel_in_q_d_and_tau_ff_while_k_d_rises_twice_as_fast() {
    let top = press("probe3_top", PAD3, false, LIGHT);
    let bottom = press("probe3_bottom", PAD3, true, LIGHT);
    let single = run(std::slice::from_ref(&top));
    let pair = run(&[top, bottom]);
    // Both probes touch pad3 together, with opposite directions u_c (−z from above).
    let mut both = 0;
    for s in pair.steps.iter().filter(|s| !s.stimuli.is_empty()) {
        assert_eq!(s.stimuli.len(), 2);
        assert!(s.stimuli.iter().all(|c| c.patch == PAD3));
        let (u, v) = (s.stimuli[0].normal, s.stimuli[1].normal);
        assert!(
            (u[2] + v[2]).abs() < 1e-12 && u[2].abs() > 0.999,
            "{u:?} {v:?}"
        );
        both += 1;
    }
    assert!(both > 50, "{both} steps");
    // Direction terms: one probe retracts q_d by up to 0.0121 rad and pushes with τ_ff up
    // to 2.30 N·m; the pair's cancel (gravity is off and the presses are mirror images:
    // measured q_d exactly q_task, |τ_ff| ≤ 2.4e-21 N·m). Bound: 1e-9 of the single probe's.
    let (dq1, tau1) = direction_terms(&single);
    let (dq2, tau2) = direction_terms(&pair);
    assert!(dq1 > 0.005 && tau1 > 1.0, "{dq1} {tau1}");
    assert!(dq2 <= 1e-9 * dq1 && tau2 <= 1e-9 * tau1, "{dq2} {tau2}");
    // K_d: Eq. (19) summed over contacts, K̇_d = Σ_c k_K·ξ_c: every step's increment of the
    // pair's replay is T_s·k_K·(ξ_top + ξ_bottom) of its slots, and twice that of the top
    // contact replayed alone (the two contacts are mirror images).
    let rp = replay(&pair, all);
    assert_replay_is_the_run(&pair, &rp);
    let top_body = pair
        .steps
        .iter()
        .flat_map(|s| &s.stimuli)
        .find(|c| c.normal[2] < 0.0);
    let top_body = top_body.expect("the top probe touches").object_body;
    let rt = replay(&pair, |c| c.object_body == top_body);
    let (rate, onset) = k_d_rate(&rp);
    let until = below_k_max(&[&rp]);
    for k in onset..until {
        let dk = rp[k].k_d[0] - rp[k - 1].k_d[0];
        let law = T_S * K_K_XI[rp[k].class.index()] * rp[k].xi_sum;
        assert!((dk - law).abs() <= 1e-9 * law, "step {k}: {dk} vs {law}");
        let dk_top = rt[k].k_d[0] - rt[k - 1].k_d[0];
        assert!(
            (dk - 2.0 * dk_top).abs() <= 1e-9 * dk,
            "step {k}: {dk} vs 2 × {dk_top}"
        );
    }
    // Against one probe in closed loop, which retreats and so is shallower: the pair's K_d
    // rises at least twice as fast from class II to K_max (measured 34.3 against 14.9
    // N·m/rad per step, 2.30 times).
    let (rate1, _) = k_d_rate(&replay(&single, all));
    assert!(rate >= 2.0 * rate1, "{rate} vs {rate1} N·m/(rad·step)");
}

#[test]
fn a_contact_split_into_two_coincident_halves_is_felt_once() {
    let one = run(&[press("probe2", PAD2, false, LIGHT)]);
    let split = run(&[press("probe2_split", PAD2, false, LIGHT)]);
    // MuJoCo makes two points of the two coincident spheres, at one depth; the sensor hands
    // the controller one stimulus of that depth.
    let mut touching = 0;
    for (k, s) in split.steps.iter().enumerate() {
        if s.points.is_empty() {
            assert!(s.stimuli.is_empty(), "step {k}");
            continue;
        }
        assert_eq!(s.points.len(), 2, "step {k}: MuJoCo's points");
        assert_eq!(s.points[0], s.points[1], "step {k}: coincident points");
        assert_eq!(s.stimuli.len(), 1, "step {k}: stimuli");
        assert_eq!(s.stimuli[0].depth_m, s.points[0], "step {k}");
        touching += 1;
    }
    assert!(touching > 50, "{touching} steps");
    assert_eq!(one.steps.iter().map(|s| s.points.len()).max(), Some(1));
    // The closed loops are not bit-equal: MuJoCo's solver makes two soft constraints of the
    // two points, which together carry more force at a depth than one (about 22 % more
    // during the approach), so pad2 yields a little more and the split press is slightly
    // shallower (3.274 against 3.284 mm at its peak); class II starts 1 ms later. Felt twice,
    // the contact would double q̇_d, K̇_d and τ_p (Eqs. (18), (19), (23) sum over contacts).
    assert_eq!(transitions(&split).len(), transitions(&one).len());
    for ((k1, c1), (k2, c2)) in transitions(&one).into_iter().zip(transitions(&split)) {
        assert!(
            c1 == c2 && k1.abs_diff(k2) <= 2,
            "{c1:?} at step {k1} vs {c2:?} at {k2}"
        );
    }
    // q_d, K_d and τ_ff step by step, each split step against the nearest of the one-geom
    // run's within 1 ms (the class onset's shift): measured 0.9 % of q_d's peak retraction,
    // 0.3 % of K_d's rise and 0.8 % of τ_ff's peak; bounds 2 %, 1 % and 2 %.
    let err = shifted_difference(&one.steps, &split.steps);
    let (dq, tau) = direction_terms(&one);
    assert!(dq > 0.005 && tau > 0.5, "one geom: {dq} rad, {tau} N·m");
    let rel = [err[0] / dq, err[1] / (K_MAX - K_REF), err[2] / tau];
    assert!(rel[0] < 0.02 && rel[1] < 0.01 && rel[2] < 0.02, "{rel:?}");
}

/// The pain-class transitions of a run (step, class entered).
fn transitions(r: &Run) -> Vec<(usize, PainClass)> {
    let mut out = Vec::new();
    let mut last = PainClass::I;
    for (k, s) in r.steps.iter().enumerate() {
        if s.class != last {
            out.push((k, s.class));
            last = s.class;
        }
    }
    out
}

/// The largest difference of each of q_d, K_d and τ_ff between every step of `b` and the
/// nearest of `a`'s steps k − 1, k, k + 1.
fn shifted_difference(a: &[Step], b: &[Step]) -> [f64; 3] {
    let mut err = [0.0_f64; 3];
    for (k, s) in b.iter().enumerate() {
        let ib = increments(s);
        let near: Vec<[Vec<f64>; 3]> = a[k.saturating_sub(1)..(k + 2).min(a.len())]
            .iter()
            .map(increments)
            .collect();
        for q in 0..3 {
            for j in 0..3 {
                let d = near
                    .iter()
                    .map(|ia| (ia[q][j] - ib[q][j]).abs())
                    .fold(f64::INFINITY, f64::min);
                err[q] = err[q].max(d);
            }
        }
    }
    err
}

#[test]
fn press_depths_give_the_classes_of_the_forearm_thresholds() {
    for (p, class, depths) in [
        (LIGHT, PainClass::II, DEPTH_II_MM..DEPTH_III_MM),
        (STRIKE, PainClass::III, DEPTH_III_MM..DEPTH_IV_MM),
        // Up to the pad's thickness, 12 mm.
        (CRUSH, PainClass::IV, DEPTH_IV_MM..12.0),
    ] {
        let r = run(&[press("probe1", PAD1, false, p)]);
        let peak = r.steps.iter().map(|s| s.depth(PAD1)).fold(0.0, f64::max) * 1e3;
        let robot = r.steps.iter().map(|s| s.class).max();
        let pads: Vec<PainClass> = (0..3)
            .map(|i| r.steps.iter().map(|s| s.patch_classes[i]).max().unwrap())
            .collect();
        assert!(
            depths.contains(&peak),
            "{} mm press: peak {peak} mm",
            p.depth_mm
        );
        assert_eq!(robot, Some(class), "{} mm press", p.depth_mm);
        assert_eq!(
            pads,
            [class, PainClass::I, PainClass::I],
            "{} mm press",
            p.depth_mm
        );
        // Each class begins at the step the press crosses its depth (within 0.05 mm, the
        // thresholds' depths being rounded and computed for a slow press): the light press
        // enters II at 3.023 mm; the strike enters II at 3.12 and III at 3.98 mm, the crush
        // IV at 7.97 mm, their depths growing by up to 0.66 mm per step.
        for (k, c) in transitions(&r).into_iter().filter(|t| t.1 > PainClass::I) {
            let threshold = [DEPTH_II_MM, DEPTH_III_MM, DEPTH_IV_MM][c.index() - 1];
            let (before, at) = (
                r.steps[k - 1].depth(PAD1) * 1e3,
                r.steps[k].depth(PAD1) * 1e3,
            );
            assert!(
                before - 0.05 < threshold && threshold <= at + 0.05,
                "{} mm press: {c:?} at step {k}, from {before} to {at} mm",
                p.depth_mm
            );
        }
    }
}
