//! `arns sweep`: families of runs (Figs. 7/8), sharding, failures and bad input.

use crate::common;

use common::{run_in as arns, stderr};

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;

fn read_json(p: &Path) -> Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Column `name` of a CSV trace.
fn column(csv: &Path, name: &str) -> Vec<f64> {
    let (header, rows) = common::read_csv_f64(csv);
    let col = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    rows.iter().map(|r| r[col]).collect()
}

/// Time of the last mechanical transition back to class I.
fn return_to_class_one(summary: &Value) -> Option<f64> {
    summary["transitions"]
        .as_array()
        .expect("transitions")
        .iter()
        .filter(|t| t["channel"] == "mechanical" && t["to"] == 1)
        .filter_map(|t| t["t"].as_f64())
        .next_back()
}

/// Fig. 7's family: k_q,III ∈ {0.01, 0.02, 0.04} m/s per count × q̈_r,III ∈ {0.001, 0.002}
/// m/s². The recovery accelerations are small enough that q_d's recovery (not the decay of ξ,
/// which alone holds class III until t ≈ 1.29 s) decides when the class returns to I, so
/// both parameters show in the class transitions; 4 s lets the slowest variant recover.
#[test]
fn fig7_family_differs_as_the_parameters_imply() {
    let dir_guard = common::scratch("sweep-fig7");
    let dir = dir_guard.path().to_path_buf();
    let o = arns(
        &[
            "sweep",
            "paper-fig7",
            "--set",
            "arns.control.classes[2].k_q.p=0.01,0.02,0.04",
            "--set",
            "arns.control.classes[2].q_recovery_accel_rad_per_s2=0.001,0.002",
            "--set",
            "duration_s=4",
            "--jobs",
            "2",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = dir.join("sweep-paper-fig7");
    let index = read_json(&out.join("sweep.json"));
    assert_eq!(index["scenario"], "paper-fig7");
    assert_eq!(index["variants_total"], 6);
    assert_eq!(index["axes"].as_array().unwrap().len(), 3);
    assert_eq!(index["axes"][0]["path"], "arns.control.classes[2].k_q.p");
    let vs = index["variants"].as_array().expect("variants");
    assert_eq!(vs.len(), 6);
    let kq = [0.01, 0.02, 0.04];
    let qr = [0.001, 0.002];
    // (min q_d, time q_d is back at 0, time of the return to class I) per (k_q, q̈_r).
    let mut m = BTreeMap::new();
    for (i, v) in vs.iter().enumerate() {
        let (a, b) = (i / 2, i % 2); // first --set varies slowest
        assert_eq!(v["index"], i);
        assert_eq!(v["name"], format!("v{i:03}"));
        assert_eq!(v["set"][0]["value"].as_f64(), Some(kq[a]), "{v}");
        assert_eq!(v["set"][1]["value"].as_f64(), Some(qr[b]), "{v}");
        assert_eq!(v["status"]["kind"], "completed", "{v}");
        assert_eq!(v["complete"], true);
        assert_eq!(v["csv"], format!("v{i:03}.csv"));
        let summary = read_json(&out.join(v["summary"].as_str().unwrap()));
        assert_eq!(summary["complete"], true);
        assert_eq!(summary["steps"], 40_000);
        assert_eq!(summary["transitions"], v["transitions"]);
        assert_eq!(summary["peak"], v["peak"]);
        let qd = column(&out.join(v["csv"].as_str().unwrap()), "qd_1");
        let t = column(&out.join(v["csv"].as_str().unwrap()), "t");
        let (kmin, min) = qd
            .iter()
            .copied()
            .enumerate()
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        let back = (kmin..qd.len())
            .find(|&k| qd[k] == 0.0)
            .map(|k| t[k])
            .unwrap_or_else(|| panic!("v{i:03}: q_d never recovers"));
        let class_one = return_to_class_one(&summary)
            .unwrap_or_else(|| panic!("v{i:03}: never back in class I: {summary}"));
        assert!(
            class_one >= back,
            "v{i:03}: class I at {class_one} before q_d at {back}"
        );
        m.insert((a, b), (min, back, class_one));
    }
    for b in 0..2 {
        for a in 0..2 {
            let (lo, hi) = (m[&(a, b)], m[&(a + 1, b)]);
            assert!(hi.0 < lo.0, "larger k_q must retract farther: {m:?}");
            assert!(
                hi.2 > lo.2,
                "larger k_q must return to class I later: {m:?}"
            );
        }
    }
    for a in 0..3 {
        let (slow, fast) = (m[&(a, 0)], m[&(a, 1)]);
        // q̈_r acts only after the retraction: same peak retraction.
        assert_eq!(slow.0, fast.0, "{m:?}");
        assert!(
            fast.1 < slow.1,
            "larger q̈_r must bring q_d back earlier: {m:?}"
        );
        assert!(
            fast.2 < slow.2,
            "larger q̈_r must return to class I earlier: {m:?}"
        );
    }
}

/// Shards are disjoint and their union is the whole sweep, byte for byte, whatever --jobs.
#[test]
fn shards_together_equal_the_whole_sweep() {
    let dir_guard = common::scratch("sweep-shards");
    let dir = dir_guard.path().to_path_buf();
    let sets = [
        "--set",
        "arns.control.classes[2].k_q.p=0.01,0.04",
        "--set",
        "arns.control.classes[2].q_recovery_accel_rad_per_s2=0.05,0.1,0.2",
        "--set",
        "duration_s=0.4",
    ];
    let mut whole = vec!["sweep", "paper-fig7", "--jobs", "2", "--out", "whole"];
    whole.extend(sets);
    let o = arns(&whole, &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for k in 0..2 {
        let spec = format!("{k}/2");
        let out = format!("shard{k}");
        let mut a = vec![
            "sweep",
            "paper-fig7",
            "--jobs",
            "1",
            "--out",
            &out,
            "--shard",
            &spec,
        ];
        a.extend(sets);
        let o = arns(&a, &dir);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(!dir.join(&out).join("sweep.json").exists());
    }
    let files = |sub: &str| -> BTreeMap<String, Vec<u8>> {
        std::fs::read_dir(dir.join(sub))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "csv"))
            .map(|p| {
                let bytes = std::fs::read(&p).unwrap();
                (p.file_name().unwrap().to_string_lossy().into_owned(), bytes)
            })
            .collect()
    };
    let w = files("whole");
    let (s0, s1) = (files("shard0"), files("shard1"));
    assert_eq!(w.len(), 6);
    assert_eq!(
        s0.keys().collect::<Vec<_>>(),
        ["v000.csv", "v002.csv", "v004.csv"]
    );
    assert_eq!(
        s1.keys().collect::<Vec<_>>(),
        ["v001.csv", "v003.csv", "v005.csv"]
    );
    let mut union = s0.clone();
    union.extend(s1.clone());
    assert_eq!(union.len(), s0.len() + s1.len(), "shards overlap");
    assert!(union == w, "the shards' CSVs differ from the whole sweep's");
    // The variants really differ (else the byte comparison proves little).
    assert_ne!(w["v000.csv"], w["v003.csv"]);

    let index = read_json(&dir.join("whole/sweep.json"));
    let mut merged = Vec::new();
    for k in 0..2 {
        let s = read_json(&dir.join(format!("shard{k}/sweep.shard-{k}-of-2.json")));
        assert_eq!(s["shard"]["index"], k);
        assert_eq!(s["shard"]["count"], 2);
        assert_eq!(s["variants_total"], 6);
        assert_eq!(s["axes"], index["axes"]);
        merged.extend(s["variants"].as_array().unwrap().iter().cloned());
    }
    merged.sort_by_key(|v| v["index"].as_u64());
    assert_eq!(Value::Array(merged), index["variants"]);
    assert_eq!(index["shard"], Value::Null);
}

/// A diverging variant and one that does not fit its model do not stop the others.
#[test]
fn failing_variants_are_marked_and_the_others_run() {
    let dir_guard = common::scratch("sweep-fail");
    let dir = dir_guard.path().to_path_buf();
    // The rig with a 1 µg robot: the impact's acceleration exceeds MuJoCo's limit (BADQACC).
    let (_, xml) = common::CATALOG
        .models
        .iter()
        .find(|(p, _)| *p == "one_dof.xml")
        .expect("embedded one_dof.xml");
    let xml = String::from_utf8(xml.to_vec()).unwrap();
    let light = r#"name="robot_shell" class="shell" mass="1e-9""#;
    let xml = xml.replace(r#"name="robot_shell" class="shell" mass="4.5""#, light);
    assert!(xml.contains(light));
    let unstable = dir.join("unstable.xml");
    std::fs::write(&unstable, xml).unwrap();
    // A bare name, and a path as a JSON string (safe whatever characters $TMPDIR holds).
    let path = Value::String(unstable.display().to_string());
    let models = format!("model=one_dof.xml,{path}");
    let o = arns(
        &[
            "sweep",
            "paper-fig7",
            "--set",
            &models,
            "--set",
            "duration_s=0.2",
            "--out",
            "out",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let index = read_json(&dir.join("out/sweep.json"));
    let v = &index["variants"];
    assert_eq!(v[0]["status"]["kind"], "completed", "{index}");
    assert!(dir.join("out/v000.csv").is_file());
    assert_eq!(v[1]["status"]["kind"], "diverged", "{index}");
    assert_eq!(v[1]["complete"], false);
    assert_eq!(v[1]["csv"], "v001.csv.incomplete");
    assert!(dir.join("out/v001.csv.incomplete").is_file());
    assert!(!dir.join("out/v001.csv").exists());
    assert!(stderr(&o).contains("v001"), "{}", stderr(&o));

    let args = "sweep paper-fig7 --set robot.joints[0]=robot_slider,no_such_joint \
                --set duration_s=0.05 --out out2";
    let o = arns(&args.split_whitespace().collect::<Vec<_>>(), &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let index = read_json(&dir.join("out2/sweep.json"));
    assert_eq!(index["variants"][0]["status"]["kind"], "completed");
    assert_eq!(index["variants"][1]["status"]["kind"], "invalid");
    let msg = index["variants"][1]["status"]["message"].as_str().unwrap();
    assert!(
        msg.contains("robot.joints[0]") && msg.contains("no_such_joint"),
        "{msg}"
    );
}

#[test]
fn bad_set_and_shard_exit_2_naming_the_problem() {
    let dir_guard = common::scratch("sweep-bad");
    let dir = dir_guard.path().to_path_buf();
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["--set", "arns.control.klasses[1].k_q.p=0.1"],
            &[
                "arns.control.klasses[1].k_q.p",
                "`arns.control`",
                "no key `klasses`",
            ],
        ),
        (
            &["--set", "arns.control.classes[7].k_q.p=0.1"],
            &[
                "arns.control.classes[7].k_q.p",
                "`arns.control.classes`",
                "3 element",
            ],
        ),
        (
            &["--set", "duration_s.x=1"],
            &["duration_s.x", "`duration_s`", "a number"],
        ),
        (&["--set", "nosuch=1"], &["nosuch", "(the top level)"]),
        (&["--set", "duration_s=abc"], &["duration_s", "abc"]),
        (&["--set", "duration_s=1,-1"], &["duration_s", "-1", "v001"]),
        (&["--set", "duration_s=[1,2"], &["duration_s", "unclosed"]),
        (
            &["--set", "duration_s=1,,2"],
            &["duration_s", "empty value"],
        ),
        (&["--set", "duration_s="], &["duration_s", "empty value"]),
        (&["--set", "duration_s"], &["duration_s", "JSON.PATH=VALUE"]),
        (
            &["--set", "arns..control=1"],
            &["arns..control", "empty key"],
        ),
        (
            &["--set", "duration_s=1", "--set", "duration_s=2"],
            &["duration_s", "overlap"],
        ),
        (
            &["--set", "duration_s=1", "--shard", "2/2"],
            &["--shard 2/2", "K must be less than N"],
        ),
        (
            &["--set", "duration_s=1", "--shard", "0/0"],
            &["--shard 0/0"],
        ),
        (
            &["--set", "duration_s=1", "--shard", "x"],
            &["--shard x", "K/N"],
        ),
        (
            &["--set", "duration_s=1", "--shard=-1/3"],
            &["--shard -1/3"],
        ),
        (&["--set", "duration_s=1", "--jobs", "0"], &["--jobs"]),
        (&[], &["--set"]),
    ];
    for (args, needles) in cases {
        let mut a = vec!["sweep", "paper-fig7", "--out", "out"];
        a.extend_from_slice(args);
        let o = arns(&a, &dir);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{a:?}: `{n}` not in: {err}");
        }
        assert!(
            !dir.join("out").exists(),
            "{a:?} created the output directory"
        );
    }
}
