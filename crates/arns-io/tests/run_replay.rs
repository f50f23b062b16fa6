//! A run's own CSV replayed (`arns_io::replay::run`): contacts fed to a skin perception in
//! any order (ties, overflow, released slots taken over, a human reset) and recorded slot by
//! slot as the simulation records them give every patch's class again; the header and value
//! checks; the scenario JSON it reads.

use arns_core::skin::{Felt, PatchSpec, SkinContact, SkinPerception};
use arns_core::{ArnsConfig, Channel};
use arns_io::replay::run::{
    replay_run, run_output_header, RunReader, SkinSetup, DEFAULT_MAX_CONTACTS, FINGERTIP,
};
use arns_io::replay::{implied_joints, ReplayError};
use nalgebra::{DMatrix, Vector3};

/// A small deterministic generator (64-bit LCG, high bits).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self, n: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 33) % n
    }
}

fn setup(reset_at_s: Vec<f64>) -> SkinSetup {
    let arns = ArnsConfig::default();
    let mut soft = PatchSpec::of(&arns, 2);
    soft.tissue.robot_radius_m = Some(0.05);
    SkinSetup {
        patches: vec![
            ("arm".to_owned(), soft),
            ("tip".to_owned(), PatchSpec::of(&arns, 1)),
        ],
        arns,
        dt_s: 0.001,
        reset_at_s,
    }
}

/// A recorded step: t, T_AC, what every slot felt, each patch's class, the loudest spikes.
struct Step {
    t: f64,
    t_ac: f64,
    felt: Vec<Felt>,
    classes: Vec<u8>,
    loudest: [f64; 5],
}

/// Steps a skin perception on pseudo-random contacts (depths from a few values, so that new
/// contacts tie; more contacts than slots; keys that come back) handed over in random order,
/// and records each step as the simulation's CSV does.
fn simulate(setup: &SkinSetup, steps: usize, seed: u64) -> Vec<Step> {
    let specs: Vec<PatchSpec> = setup.patches.iter().map(|(_, p)| p.clone()).collect();
    let n = implied_joints(&setup.arns);
    let mut p = SkinPerception::new(&setup.arns, &specs, n, setup.dt_s).expect("perception");
    let j_c = DMatrix::zeros(3, n);
    let mut rng = Lcg(seed);
    let depths = [5e-4, 1e-3, 2e-3, 2e-3, 4e-3, 4e-3, 8e-3];
    let mut resets = setup.reset_at_s.clone();
    let mut out = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * setup.dt_s;
        let before = resets.len();
        resets.retain(|&at| at > t + 0.5 * setup.dt_s);
        if resets.len() < before {
            p.reset();
        }
        // Bursts of contact: touched in 3 of every 8 blocks of 40 steps.
        let touched = (k / 40) % 8 < 3;
        let mut contacts = Vec::new();
        if touched {
            for (patch, keys) in [(0usize, 5u64), (1, 3)] {
                let count = rng.next(4);
                for _ in 0..count {
                    let key = 1 + rng.next(keys);
                    if contacts
                        .iter()
                        .any(|c: &SkinContact<'_>| c.patch == patch && c.key == key)
                    {
                        continue;
                    }
                    contacts.push(SkinContact {
                        patch,
                        key,
                        depth_m: depths[rng.next(depths.len() as u64) as usize],
                        object_radius_m: 0.004 + 0.001 * key as f64,
                        u_c: Vector3::x(),
                        j_c: &j_c,
                    });
                }
            }
        }
        let t_ac = 1700.0 + rng.next(5) as f64;
        assert!(p.check(&contacts, t_ac).is_none());
        p.sense(&contacts, t_ac, true);
        let felt = p
            .patches()
            .iter()
            .flat_map(|q| q.slots())
            .map(|s| s.felt())
            .collect();
        let classes = p.patches().iter().map(|q| q.class().as_number()).collect();
        let (s, r_eff) = p.loudest();
        out.push(Step {
            t,
            t_ac,
            felt,
            classes,
            loudest: [
                s[Channel::R],
                r_eff,
                s[Channel::Rv],
                s[Channel::P],
                s[Channel::Xi],
            ],
        });
    }
    out
}

/// The steps as a run's CSV: the columns shuffled among others the replay ignores.
fn run_csv(setup: &SkinSetup, steps: &[Step]) -> String {
    let mut names = vec!["pain_class".to_owned(), "t_ac".to_owned()];
    for (p, spec) in &setup.patches {
        for k in (0..spec.max_contacts).rev() {
            for c in ["felt_radius_m", "felt_key", "felt_depth_m"] {
                names.push(format!("{c}.{p}.{k}"));
            }
        }
        names.push(format!("pain_class.{p}"));
    }
    names.push("t".to_owned());
    let mut text = names.join(",") + "\n";
    for s in steps {
        let slot_of = |name: &str| {
            let mut k = 0;
            for (p, spec) in &setup.patches {
                for j in 0..spec.max_contacts {
                    if name.ends_with(&format!(".{p}.{j}")) {
                        return k;
                    }
                    k += 1;
                }
            }
            unreachable!("{name}")
        };
        let cells: Vec<String> = names
            .iter()
            .map(|n| match n.as_str() {
                "t" => format!("{:?}", s.t),
                "t_ac" => format!("{:?}", s.t_ac),
                n if n.starts_with("pain_class") => "9".to_owned(),
                n => {
                    let f = s.felt[slot_of(n)];
                    if n.starts_with("felt_key.") {
                        // Nothing felt: -1 as the simulation writes it, or empty.
                        let none = if s.t_ac > 1702.0 { "" } else { "-1" };
                        f.key.map_or(none.to_owned(), |k| k.to_string())
                    } else if n.starts_with("felt_depth_m.") {
                        format!("{:?}", f.depth_m)
                    } else {
                        format!("{:?}", f.object_radius_m)
                    }
                }
            })
            .collect();
        text += &(cells.join(",") + "\n");
    }
    text
}

/// A replayed step: each patch's class, the loudest spikes.
type Replayed = (Vec<u8>, [f64; 5]);

fn replay_text(text: &str, setup: &SkinSetup) -> Result<Vec<Replayed>, ReplayError> {
    let mut reader = RunReader::new(text.as_bytes(), "run.csv", setup)?;
    let mut rows = Vec::new();
    replay_run(&mut reader, setup, |rep, _, _| {
        let p = rep.perception();
        let classes = p.patches().iter().map(|q| q.class().as_number()).collect();
        let (s, r_eff) = p.loudest();
        rows.push((
            classes,
            [
                s[Channel::R],
                r_eff,
                s[Channel::Rv],
                s[Channel::P],
                s[Channel::Xi],
            ],
        ));
        Ok(())
    })?;
    Ok(rows)
}

fn assert_replays(setup: &SkinSetup, steps: &[Step]) {
    let rows = replay_text(&run_csv(setup, steps), setup).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rows.len(), steps.len());
    for (k, (s, (classes, loudest))) in steps.iter().zip(&rows).enumerate() {
        assert_eq!(&s.classes, classes, "patch classes at step {k}");
        assert_eq!(&s.loudest, loudest, "loudest spikes at step {k}");
    }
}

#[test]
fn run_replay_puts_contacts_in_any_order_into_the_same_slots_and_classes() {
    let setup = setup(Vec::new());
    for seed in 1..=4 {
        let steps = simulate(&setup, 2000, seed);
        // Non-trivial: both patches feel pain, two contacts share the arm at once.
        for p in 0..2 {
            assert!(
                steps.iter().any(|s| s.classes[p] > 1),
                "patch {p} felt pain"
            );
        }
        assert!(steps
            .iter()
            .any(|s| s.felt[0].key.is_some() && s.felt[1].key.is_some()));
        assert_replays(&setup, &steps);
    }
}

#[test]
fn run_replay_applies_a_human_reset_at_the_step_it_fired() {
    // During the first burst (steps 0..120), while the patches are in pain.
    let with = setup(vec![0.0604]);
    let steps = simulate(&with, 600, 7);
    assert_replays(&with, &steps);
    // Without the reset in the setup, the same CSV is not reproduced.
    let without = setup(Vec::new());
    let rows = replay_text(&run_csv(&with, &steps), &without).expect("replays");
    assert!(
        steps.iter().zip(&rows).any(|(s, (c, _))| &s.classes != c),
        "the reset changes some class"
    );
}

#[test]
fn run_replay_of_a_contact_moved_to_another_slot_is_an_error_naming_the_line() {
    let setup = setup(Vec::new());
    let mut steps = simulate(&setup, 300, 3);
    let k = steps
        .iter()
        .position(|s| s.felt[0].key.is_some() && s.felt[1].key.is_none())
        .expect("a step with one arm contact");
    steps[k].felt.swap(0, 1);
    let e = replay_text(&run_csv(&setup, &steps), &setup).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains(&format!("line {}", k + 2)) && text.contains("slot arm."),
        "{text}"
    );
}

fn header_error(text: &str) -> String {
    match replay_text(text, &setup(Vec::new())) {
        Err(e) => {
            assert!(e.is_bad_input());
            e.to_string()
        }
        Ok(_) => panic!("accepted: {text}"),
    }
}

const SLOTS: &str = "felt_key.arm.0,felt_depth_m.arm.0,felt_radius_m.arm.0,felt_key.arm.1,felt_depth_m.arm.1,felt_radius_m.arm.1,felt_key.tip.0,felt_depth_m.tip.0,felt_radius_m.tip.0";

/// Bad run CSVs and what their message must name.
fn bad_run_csvs() -> Vec<(String, &'static [&'static str])> {
    vec![
        (
            format!("t,t_ac,{SLOTS},felt_key.elbow.0\n"),
            &[
                "line 1",
                "felt_key.elbow.0",
                "column 12",
                "arm (k < 2), tip (k < 1)",
            ],
        ),
        (
            format!("t,t_ac,{SLOTS},felt_depth_m.tip.1\n"),
            &["felt_depth_m.tip.1", "not a contact slot"],
        ),
        (format!("t,{SLOTS}\n"), &["line 1", "missing column `t_ac`"]),
        (
            format!("t,t_ac,{}\n", SLOTS.replace(",felt_radius_m.arm.1", "")),
            &["missing column `felt_radius_m.arm.1`"],
        ),
        (
            format!("t,t_ac,t,{SLOTS}\n"),
            &["column `t` appears twice (columns 1 and 3)"],
        ),
        (
            format!("t,t_ac,{SLOTS}\n0.0,1700,x,0.001,0.005,,0,0,,0,0\n"),
            &["line 2", "`felt_key.arm.0`", "`x` is not a contact key"],
        ),
        (
            format!("t,t_ac,{SLOTS}\n0.0,1700,,0.001,0,,0,0,,0,0\n"),
            &[
                "line 2",
                "`felt_depth_m.arm.0`",
                "`0.001` without a contact",
            ],
        ),
        (
            format!("t,t_ac,{SLOTS}\n0.0,1700,-1,0,0.01,,0,0,,0,0\n"),
            &[
                "line 2",
                "`felt_radius_m.arm.0`",
                "`0.01` without a contact (`felt_key.arm.0` is `-1`)",
            ],
        ),
        (
            format!("t,t_ac,{SLOTS}\n0.0,1700,-2,0.001,0.005,,0,0,,0,0\n"),
            &["line 2", "`felt_key.arm.0`", "`-2` is not a contact key"],
        ),
        (
            format!("t,t_ac,{SLOTS}\n0.0,1700,3,-0.001,0.005,,0,0,,0,0\n"),
            &["line 2", "`felt_depth_m.arm.0`", "negative"],
        ),
        (
            format!("t,t_ac,{SLOTS}\n0.0,1700,3,0.001,0,,0,0,,0,0\n"),
            &[
                "line 2",
                "`felt_radius_m.arm.0`",
                "expected an object radius > 0",
            ],
        ),
        (
            format!("t,t_ac,{SLOTS}\n0.0,1700,3,0.001,0.005,3,0.001,0.005,,0,0\n"),
            &[
                "line 2",
                "`felt_key.arm.1`",
                "key 3 is also in `felt_key.arm.0`",
            ],
        ),
        (
            format!("t,t_ac,{SLOTS}\n0.0,1700,,0,0,,0,0,,0,0\n0.002,1700,,0,0,,0,0,,0,0\n"),
            &[
                "line 3",
                "column `t`",
                "not the scenario's timestep_s = 0.001 s",
            ],
        ),
        (
            format!("t,t_ac,{SLOTS}\n0.0,NaN,,0,0,,0,0,,0,0\n"),
            &["line 2", "column `t_ac`", "not finite"],
        ),
        (
            format!("t,t_ac,{SLOTS}\n0.0,1700,,0,0\n"),
            &[
                "line 2",
                "5 fields, expected 11",
                "column `felt_key.arm.1` missing",
            ],
        ),
        (
            format!("t,t_ac,{SLOTS}\n"),
            &["line 2", "before the first data row"],
        ),
        (String::new(), &["line 1", "empty file"]),
    ]
}

#[test]
fn run_replay_checks_header_and_values_naming_line_column_and_value() {
    let ok = format!(
        "t,t_ac,{SLOTS}\n0.0,1700,,0,0,-1,0,0,,0,0\n0.001,1700,4,0.001,0.005,-1,,,,0.0,0.0\n"
    );
    assert_eq!(replay_text(&ok, &setup(Vec::new())).expect("ok").len(), 2);
    for (text, wants) in bad_run_csvs() {
        let e = header_error(&text);
        assert!(e.starts_with("run.csv: "), "{e}");
        for w in wants {
            assert!(e.contains(w), "{text:?}: `{w}` not in: {e}");
        }
    }
}

#[test]
fn run_replay_output_header_has_the_lead_the_patch_classes_and_every_slot() {
    let h = run_output_header(&setup(Vec::new()));
    assert_eq!(
        h[..11].join(","),
        "t,t_ac,r_delta,r_eff,r_v,p_sigma,xi,pain_class,thermal_class,pain_class.arm,pain_class.tip"
    );
    assert_eq!(h.len(), 11 + 3 * 5);
    assert_eq!(h[11], "r_delta.arm.0");
    assert_eq!(h[25], "xi.tip.0");
}

// ---------------------------------------------------------------- the scenario JSON

fn scenario(robot: &str, events: &str) -> String {
    format!(
        r#"{{"name": "x", "model": "m.xml", "duration_s": 1.0, "timestep_s": 0.002,
            "controller": "arns", "robot": {robot}, "arns": {{}}, "events": {events}}}"#
    )
}

#[test]
fn run_replay_scenario_json_gives_patches_step_and_resets() {
    let arns = ArnsConfig::default();
    // robot.tissue_geoms: the one fingertip patch, one slot, `arns`'s own tissue.
    let s = SkinSetup::from_scenario_json(
        &scenario(
            r#"{"joints": ["j"], "tissue_geoms": ["tip"]}"#,
            r#"[{"at_s": 0.5, "action": {"reset": null}}, {"at_s": 0.7, "action": "reset"},
                {"at_s": 0.1, "action": {"note": {"text": "reset"}}}]"#,
        ),
        "s.json",
    )
    .expect("fingertip");
    assert_eq!(
        s,
        SkinSetup {
            reset_at_s: vec![0.5, 0.7],
            ..SkinSetup::fingertip(arns.clone(), 0.002)
        }
    );
    assert_eq!(s.patch_names(), [FINGERTIP]);
    // robot.patches: name order, each patch's own sections, `arns`'s where it gives none.
    let mut tissue = arns.tissue.clone();
    tissue.robot_radius_m = Some(0.07);
    let tissue = serde_json::to_string(&tissue).expect("json");
    let s = SkinSetup::from_scenario_json(
        &scenario(
            &format!(
                r#"{{"patches": {{"z": {{"geoms": ["a"], "max_contacts": 3}},
                                 "b": {{"bodies": ["l"], "group": 1, "tissue": {tissue}}}}}}}"#
            ),
            "[]",
        ),
        "s.json",
    )
    .expect("skin");
    assert_eq!(s.patch_names(), ["b", "z"]);
    assert_eq!(s.patches[0].1.max_contacts, DEFAULT_MAX_CONTACTS);
    assert_eq!(s.patches[0].1.tissue.robot_radius_m, Some(0.07));
    assert_eq!(s.patches[0].1.spiking, arns.spiking);
    assert_eq!(s.patches[1].1, PatchSpec::of(&arns, 3));
    assert_eq!(s.slots(), 7);
    assert!(s.reset_at_s.is_empty());
}

#[test]
fn run_replay_bad_scenarios_name_the_file_and_the_json_path() {
    let bad = |text: &str| {
        SkinSetup::from_scenario_json(text, "s.json")
            .unwrap_err()
            .to_string()
    };
    let e = bad(&scenario(
        r#"{"patches": {"a": {"max_contacts": 0}}}"#,
        "[]",
    ));
    assert!(
        e.starts_with("s.json: at `robot.patches.a.max_contacts`"),
        "{e}"
    );
    let e = bad(&scenario(
        r#"{"patches": {"a": {"tissue": {"robot_radius_m": "big"}}}}"#,
        "[]",
    ));
    assert!(
        e.contains("at `robot.patches.a.tissue.robot_radius_m`"),
        "{e}"
    );
    let e = bad(&scenario("{}", r#"[{"at_s": -1, "action": "reset"}]"#));
    assert!(e.contains("at `events[0].at_s`"), "{e}");
    let e = bad(&scenario("{}", "[]").replace("0.002", "0"));
    assert!(e.contains("at `timestep_s`"), "{e}");
    let e = bad(r#"{"extends": "base", "timestep_s": 0.001, "robot": {}, "arns": {}}"#);
    assert!(e.contains("at `extends`") && e.contains("arns show"), "{e}");
    let e = bad(r#"{"timestep_s": 0.001, "robot": {}}"#);
    assert!(e.contains("missing field `arns`"), "{e}");
    let e = bad("{");
    assert!(e.starts_with("s.json: invalid JSON"), "{e}");
}
