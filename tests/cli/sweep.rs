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
            // The variants' traces (vNNN.csv), not the tables (sweep*.csv).
            .filter(|p| p.extension().is_some_and(|x| x == "csv"))
            .filter(|p| {
                p.file_name()
                    .is_some_and(|n| n.as_encoded_bytes()[0] == b'v')
            })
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
    merged_failures_equal_the_unsharded_sweep(&dir, &models);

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

/// The same sweep in two shards, merged: the diverged variant's `.incomplete` trace is
/// carried over, the merge exits 1 naming it, and its files equal the unsharded run's.
fn merged_failures_equal_the_unsharded_sweep(dir: &Path, models: &str) {
    for k in 0..2 {
        let spec = format!("{k}/2");
        let a = [
            "sweep",
            "paper-fig7",
            "--set",
            models,
            "--set",
            "duration_s=0.2",
            "--out",
            "sh",
            "--shard",
            &spec,
        ];
        let o = arns(&a, dir);
        assert_eq!(
            o.status.code(),
            Some(if k == 0 { 0 } else { 1 }),
            "{}",
            stderr(&o)
        );
    }
    let o = arns(&["sweep-merge", "merged", "sh"], dir);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: v001 diverged"),
        "{}",
        stderr(&o)
    );
    assert_same_files(&dir.join("out"), &dir.join("merged"));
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

/// The variables `--shard auto` reads (and the Slurm ones it does not read but a real array
/// sets), removed from every emulated scheduler run so the test's own environment (CI inside
/// a Slurm job, say) cannot leak in.
const SCHEDULER_VARS: [&str; 8] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_JOB_ID",
    "JOB_COMPLETION_INDEX",
    "ARNS_SHARD_COUNT",
];

/// Scheduler variables of one emulated task.
type Env = Vec<(&'static str, String)>;

/// `arns ARGS` in `dir` with exactly the scheduler variables `vars`.
fn arns_env(args: &[&str], dir: &Path, vars: &[(&str, String)]) -> std::process::Output {
    let mut c = common::arns();
    c.args(args).current_dir(dir);
    for v in SCHEDULER_VARS {
        c.env_remove(v);
    }
    for (k, v) in vars {
        c.env(k, v);
    }
    c.output().expect("spawn arns")
}

/// The variables sbatch sets for task `id` of `--array=MIN-MAX:STEP` (COUNT tasks).
fn slurm_task(id: usize, min: usize, max: usize, step: usize) -> Vec<(&'static str, String)> {
    vec![
        ("SLURM_ARRAY_JOB_ID", "42".to_owned()),
        ("SLURM_ARRAY_TASK_ID", id.to_string()),
        ("SLURM_ARRAY_TASK_MIN", min.to_string()),
        ("SLURM_ARRAY_TASK_MAX", max.to_string()),
        ("SLURM_ARRAY_TASK_STEP", step.to_string()),
        (
            "SLURM_ARRAY_TASK_COUNT",
            ((max - min) / step + 1).to_string(),
        ),
    ]
}

/// 2 × 3 variants of Fig. 7's family, short enough for a test.
const CLUSTER_SETS: [&str; 6] = [
    "--set",
    "arns.control.classes[2].k_q.p=0.01,0.04",
    "--set",
    "arns.control.classes[2].q_recovery_accel_rad_per_s2=0.05,0.1,0.2",
    "--set",
    "duration_s=0.4",
];

/// `arns sweep paper-fig7 CLUSTER_SETS --jobs 1 --out OUT EXTRA…` under `vars`.
fn cluster_sweep(
    dir: &Path,
    out: &str,
    extra: &[&str],
    vars: &[(&str, String)],
) -> std::process::Output {
    let mut a = vec!["sweep", "paper-fig7", "--jobs", "1", "--out", out];
    a.extend(CLUSTER_SETS);
    a.extend(extra);
    arns_env(&a, dir, vars)
}

/// Every file of a directory, by name.
fn all_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            (p.file_name().unwrap().to_string_lossy().into_owned(), bytes)
        })
        .collect()
}

fn assert_same_files(whole: &Path, merged: &Path) {
    let (w, m) = (all_files(whole), all_files(merged));
    assert_eq!(
        w.keys().collect::<Vec<_>>(),
        m.keys().collect::<Vec<_>>(),
        "{} vs {}",
        whole.display(),
        merged.display()
    );
    for (name, bytes) in &w {
        assert!(
            m[name] == *bytes,
            "{name} differs: {}",
            common::first_difference(
                &String::from_utf8_lossy(bytes),
                &String::from_utf8_lossy(&m[name])
            )
        );
    }
}

/// The unsharded sweep's index: provenance, plan hash, and a table whose rows are its
/// variants.
fn check_index_and_table(whole: &Path) {
    let index = read_json(&whole.join("sweep.json"));
    let hash = index["plan_hash"].as_str().expect("plan_hash");
    assert_eq!(hash.len(), 64, "{hash}");
    assert!(hash.bytes().all(|b| b.is_ascii_hexdigit()), "{hash}");
    let p = &index["provenance"];
    assert_eq!(p["program"], "arns");
    assert_eq!(p["program_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(p["mujoco_version"], "2.2.2");
    if let Some(rev) = p["git_revision"].as_str() {
        assert!(
            rev.len() >= 40 && rev.bytes().all(|b| b.is_ascii_hexdigit()),
            "{rev}"
        );
    }
    let (header, rows) = common::read_csv(&whole.join("sweep.csv"));
    assert_eq!(header[2], "set:arns.control.classes[2].k_q.p");
    assert_eq!(header[4], "set:duration_s");
    assert_eq!(rows.len(), 6);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (row, v) in rows.iter().zip(index["variants"].as_array().unwrap()) {
        assert_eq!(row[1], v["name"].as_str().unwrap());
        assert_eq!(row[2].parse::<f64>().ok(), v["set"][0]["value"].as_f64());
        assert_eq!(row[col("status")], "completed");
        let peak: f64 = row[col("peak_force_n")].parse().unwrap();
        assert_eq!(Some(peak), v["peak"]["force_n"].as_f64());
        let first_iii = v["transitions"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["channel"] == "mechanical" && t["to"] == 3)
            .and_then(|t| t["t"].as_f64());
        assert_eq!(
            row[col("first_III_s")].parse::<f64>().ok(),
            first_iii,
            "{row:?}"
        );
    }
}

/// Shards run under emulated Slurm (`--array=2-8:3`, a shared --out) and Kubernetes (two
/// pods, separate dirs) variables, merged, equal the unsharded sweep byte for byte: every
/// CSV, summary, the index and the table. Re-running a complete shard runs nothing.
#[test]
fn auto_shards_merged_equal_the_unsharded_sweep() {
    let dir_guard = common::scratch("sweep-cluster");
    let dir = dir_guard.path().to_path_buf();
    let o = cluster_sweep(&dir, "whole", &[], &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    check_index_and_table(&dir.join("whole"));
    for id in [2, 5, 8] {
        let o = cluster_sweep(
            &dir,
            "slurm",
            &["--shard", "auto"],
            &slurm_task(id, 2, 8, 3),
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let k = (id - 2) / 3;
        assert!(dir
            .join(format!("slurm/sweep.shard-{k}-of-3.json"))
            .is_file());
        assert!(dir
            .join(format!("slurm/sweep.shard-{k}-of-3.csv"))
            .is_file());
    }
    let k8s = |k: usize| vec![("JOB_COMPLETION_INDEX", k.to_string())];
    let o = cluster_sweep(
        &dir,
        "k8s-0",
        &["--shard", "auto", "--shard-count", "2"],
        &k8s(0),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mut vars = k8s(1);
    vars.push(("ARNS_SHARD_COUNT", "2".to_owned()));
    let o = cluster_sweep(&dir, "k8s-1", &["--shard", "auto"], &vars);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));

    let o = arns(&["sweep-merge", "merged-slurm", "slurm"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(common::stdout(&o).contains("3 shards, 6 variants (6 completed), 12 files copied"));
    assert_same_files(&dir.join("whole"), &dir.join("merged-slurm"));
    let o = arns(&["sweep-merge", "merged-k8s", "k8s-0", "k8s-1"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_same_files(&dir.join("whole"), &dir.join("merged-k8s"));
    // Merging into a shard directory itself copies nothing and writes the same index.
    let o = arns(&["sweep-merge", "slurm", "slurm"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        common::stdout(&o).contains("0 files copied"),
        "{}",
        common::stdout(&o)
    );
    assert_eq!(
        std::fs::read(dir.join("slurm/sweep.json")).unwrap(),
        std::fs::read(dir.join("whole/sweep.json")).unwrap()
    );

    resume_skips_complete_variants(&dir);
    merge_refusals(&dir);
}

fn mtime(p: &Path) -> std::time::SystemTime {
    std::fs::metadata(p).unwrap().modified().unwrap()
}

/// Shard 1/3 of the Slurm run again: complete, so nothing runs and nothing changes; with
/// one trace removed, only that variant runs; --rerun runs both.
fn resume_skips_complete_variants(dir: &Path) {
    let task = slurm_task(5, 2, 8, 3);
    let shard = dir.join("slurm/sweep.shard-1-of-3.json");
    let before = (
        std::fs::read(&shard).unwrap(),
        mtime(&dir.join("slurm/v001.csv")),
    );
    let o = cluster_sweep(dir, "slurm", &["--shard", "auto"], &task);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = common::stdout(&o);
    assert!(
        out.contains("2 of 2 variants were already complete"),
        "{out}"
    );
    assert!(out.contains("nothing to do"), "{out}");
    assert_eq!(std::fs::read(&shard).unwrap(), before.0);
    assert_eq!(mtime(&dir.join("slurm/v001.csv")), before.1);

    std::fs::remove_file(dir.join("slurm/v004.csv")).unwrap();
    let o = cluster_sweep(dir, "slurm", &["--shard", "auto"], &task);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = common::stdout(&o);
    assert!(
        out.contains("1 of 2 variants were already complete"),
        "{out}"
    );
    assert_eq!(std::fs::read(&shard).unwrap(), before.0);
    assert_eq!(
        std::fs::read(dir.join("slurm/v004.csv")).unwrap(),
        std::fs::read(dir.join("whole/v004.csv")).unwrap()
    );
    assert_eq!(mtime(&dir.join("slurm/v001.csv")), before.1);

    let o = cluster_sweep(dir, "slurm", &["--shard", "auto", "--rerun"], &task);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!common::stdout(&o).contains("already complete"));
    assert_eq!(std::fs::read(&shard).unwrap(), before.0);
}

/// Missing, duplicate and foreign shards: exit 2, the files named, nothing written.
fn merge_refusals(dir: &Path) {
    let o = cluster_sweep(
        dir,
        "other",
        &["--shard", "0/2", "--set", "model=one_dof.xml"],
        &[],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let cases: &[(&[&str], &[&str])] = &[
        (&["k8s-0"], &["missing", "sweep.shard-1-of-2.json", "k8s-0"]),
        (
            &["k8s-0", "k8s-1", "k8s-1"],
            &["shard 1/2 twice", "k8s-1/sweep.shard-1-of-2.json"],
        ),
        (
            &["k8s-1", "other"],
            &[
                "other/sweep.shard-0-of-2.json",
                "plan_hash",
                "another sweep",
            ],
        ),
        (
            &["k8s-0", "slurm"],
            &["slurm/sweep.shard-0-of-3.json", "shard.count"],
        ),
        (&["whole"], &["no shard index", "whole"]),
        (&["nosuchdir"], &["nosuchdir", "cannot read"]),
    ];
    for (dirs, needles) in cases {
        let mut a = vec!["sweep-merge", "refused"];
        a.extend_from_slice(dirs);
        let o = arns(&a, dir);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{a:?}: `{n}` not in: {err}");
        }
        assert!(!dir.join("refused").exists(), "{a:?} wrote its output");
    }
    // A shard whose trace is gone.
    std::fs::remove_file(dir.join("k8s-1/v003.csv")).unwrap();
    let o = arns(&["sweep-merge", "refused", "k8s-0", "k8s-1"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("v003.csv is missing"), "{}", stderr(&o));
    assert!(!dir.join("refused").exists());
}

/// `--shard auto` without usable variables: exit 2 naming them, nothing written.
#[test]
fn auto_shard_without_usable_variables_exits_2_naming_them() {
    let dir_guard = common::scratch("sweep-auto-bad");
    let dir = dir_guard.path().to_path_buf();
    let k8s = |k: &str| vec![("JOB_COMPLETION_INDEX", k.to_owned())];
    let cases: Vec<(Env, Vec<&str>, Vec<&str>)> = vec![
        (
            vec![],
            vec![],
            vec![
                "SLURM_ARRAY_TASK_ID",
                "JOB_COMPLETION_INDEX",
                "ARNS_SHARD_COUNT",
            ],
        ),
        // sbatch --array=1,3,7, task 3.
        (
            slurm_task(3, 1, 7, 1)
                .into_iter()
                .map(|(k, v)| {
                    (
                        k,
                        if k == "SLURM_ARRAY_TASK_COUNT" {
                            "3".to_owned()
                        } else {
                            v
                        },
                    )
                })
                .collect(),
            vec![],
            vec![
                "list-style",
                "SLURM_ARRAY_TASK_MAX=7",
                "SLURM_ARRAY_TASK_COUNT=3",
            ],
        ),
        // 8 tasks for 6 variants.
        (
            slurm_task(0, 0, 7, 1),
            vec![],
            vec!["8 shards", "SLURM_ARRAY_TASK_COUNT", "6 variant"],
        ),
        (
            k8s("0"),
            vec![],
            vec![
                "JOB_COMPLETION_INDEX=0",
                "--shard-count",
                "ARNS_SHARD_COUNT",
            ],
        ),
        (
            k8s("2"),
            vec!["--shard-count", "2"],
            vec!["JOB_COMPLETION_INDEX=2"],
        ),
        (
            k8s("0"),
            vec!["--shard-count", "7"],
            vec!["7 shards", "JOB_COMPLETION_INDEX"],
        ),
    ];
    for (vars, extra, needles) in cases {
        let mut a = vec!["--shard", "auto"];
        a.extend(extra);
        let o = cluster_sweep(&dir, "out", &a, &vars);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{vars:?}: {err}");
        assert!(err.contains("--shard auto"), "{err}");
        for n in needles {
            assert!(err.contains(n), "{vars:?}: `{n}` not in: {err}");
        }
        assert!(
            !dir.join("out").exists(),
            "{vars:?} created the output directory"
        );
    }
}

/// A sweep stopped by SIGTERM (a preempted job) keeps its completed variant; the re-run
/// reuses it, runs the rest, and ends with the files of an uninterrupted sweep.
#[test]
fn a_terminated_sweep_resumes_where_it_stopped() {
    let dir_guard = common::scratch("sweep-resume");
    let dir = dir_guard.path().to_path_buf();
    let args = [
        "sweep",
        "paper-fig7",
        "--set",
        "duration_s=0.2,30",
        "--jobs",
        "1",
        "--out",
        "out",
    ];
    let child = common::spawn_in(&args, &dir);
    let start = std::time::Instant::now();
    while !(dir.join("out/v000.summary.json").is_file()
        && dir.join("out/v001.csv.partial").is_file())
    {
        assert!(
            start.elapsed().as_secs() < 60,
            "the sweep never reached v001"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let k = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(k.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(143), "{}", stderr(&o));
    let index = read_json(&dir.join("out/sweep.json"));
    assert_eq!(index["variants"][0]["status"]["kind"], "completed");
    assert_eq!(index["variants"][1]["status"]["kind"], "interrupted");
    let v000 = mtime(&dir.join("out/v000.csv"));

    let o = arns(&args, &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = common::stdout(&o);
    assert!(
        out.contains("1 of 2 variants were already complete"),
        "{out}"
    );
    assert_eq!(mtime(&dir.join("out/v000.csv")), v000);
    assert!(!dir.join("out/v001.csv.incomplete").exists());

    let mut fresh = args.to_vec();
    fresh[7] = "fresh";
    let o = arns(&fresh, &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_same_files(&dir.join("fresh"), &dir.join("out"));
}
