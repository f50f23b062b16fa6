//! End-to-end tests of the `arns` binary: run / list / validate / show, exit codes and the
//! messages for bad scenario files.

use crate::common;

use common::{run_in as run, stderr, stdout};

use std::path::Path;

#[test]
fn version_names_program_and_mujoco() {
    let o = run(&["--version"], Path::new("."));
    assert!(o.status.success());
    assert!(
        stdout(&o).contains(&format!(
            "arns {} (MuJoCo 2.2.2)",
            env!("CARGO_PKG_VERSION")
        )),
        "{}",
        stdout(&o)
    );
}

#[test]
fn list_shows_every_embedded_scenario_with_a_description() {
    let o = run(&["list"], Path::new("."));
    assert!(o.status.success());
    let out = stdout(&o);
    for name in common::CATALOG.scenario_names() {
        let line = out
            .lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("{name} missing:\n{out}"));
        assert!(
            line.len() > name.len() + 10 && !line.contains("invalid"),
            "{line}"
        );
    }
}

#[test]
fn show_prints_json_that_validates_and_runs_from_a_file() {
    let dir_guard = common::scratch("show");
    let dir = dir_guard.path().to_path_buf();
    let o = run(&["show", "cup-25c"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let v: serde_json::Value = serde_json::from_str(&text).expect("show prints JSON");
    assert_eq!(v["name"], "cup-25c");
    std::fs::write(dir.join("my.json"), &text).unwrap();
    let o = run(&["validate", "my.json"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("ok (7 joints"), "{}", stdout(&o));
    let o = run(
        &[&["run", "my.json"][..], &common::TRACE_AND_SUMMARY].concat(),
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s.json")).unwrap()).unwrap();
    assert_eq!(summary["scenario"], "cup-25c");
    assert_eq!(summary["complete"], true);
    let steps = summary["steps"].as_u64().unwrap();
    let csv = std::fs::read_to_string(dir.join("t.csv")).unwrap();
    assert_eq!(
        csv.lines().count() as u64,
        steps + 1,
        "one row per step plus the header"
    );
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .starts_with("t,depth_m,stress_pa,force_n,"));
    assert!(!dir.join("t.csv.partial").exists());
}

#[test]
fn run_prints_transitions_and_writes_summary_matching_the_schema() {
    let dir_guard = common::scratch("runsum");
    let dir = dir_guard.path().to_path_buf();
    let o = run(
        &["run", "paper-fig5", "--no-rrd", "--summary", "s.json"],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("pain    I → II"), "{out}");
    assert!(out.contains("peak depth 1.2"), "{out}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s.json")).unwrap()).unwrap();
    for key in ["scenario", "duration_s", "steps", "transitions", "peak"] {
        assert!(s.get(key).is_some(), "summary lacks {key}: {s}");
    }
    let t0 = &s["transitions"][0];
    assert_eq!(t0["channel"], "mechanical");
    assert_eq!((t0["from"].as_u64(), t0["to"].as_u64()), (Some(1), Some(2)));
    assert!(s["peak"]["depth_m"].as_f64().unwrap() > 1e-3);
}

/// Write a variant of an embedded scenario with one JSON edit, return its path.
fn variant(dir: &Path, file: &str, edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v = serde_json::to_value(&common::load("paper-fig5").scenario).unwrap();
    edit(&mut v);
    let path = dir.join(file);
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    path.display().to_string()
}

#[test]
fn bad_scenario_files_exit_2_naming_file_and_field() {
    let dir_guard = common::scratch("bad");
    let dir = dir_guard.path().to_path_buf();
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            variant(&dir, "unknown.json", |v| {
                v["arns"]["tissue"]["colour"] = "red".into()
            }),
            vec!["unknown.json", "arns.tissue", "unknown field `colour`"],
        ),
        (
            variant(&dir, "type.json", |v| v["duration_s"] = "long".into()),
            vec!["type.json", "duration_s", "invalid type"],
        ),
        (
            variant(&dir, "density.json", |v| {
                v["arns"]["tissue"]["layers"][1]["density_per_m3"] = (-1.0).into()
            }),
            vec!["density.json", "tissue.layers[1].density_per_m3", "-1"],
        ),
        (
            variant(&dir, "order.json", |v| {
                v["arns"]["interpretation"]["thresholds"][2]["p"] = 1.0.into()
            }),
            vec!["order.json", "thresholds", "1"],
        ),
        (
            variant(&dir, "model.json", |v| {
                v["model"] = "no_such_model.xml".into()
            }),
            vec!["model.json", "model", "no_such_model.xml"],
        ),
        (
            variant(&dir, "dt.json", |v| v["timestep_s"] = 0.0.into()),
            vec!["dt.json", "timestep_s", "0"],
        ),
        (
            variant(&dir, "late.json", |v| v["events"][0]["at_s"] = 99.0.into()),
            vec!["late.json", "events[0].at_s", "beyond duration_s"],
        ),
        (
            variant(&dir, "joint.json", |v| {
                v["robot"]["joints"][0] = "elbow".into()
            }),
            vec!["joint.json", "robot.joints[0]", "elbow"],
        ),
    ];
    std::fs::write(dir.join("syntax.json"), "{\n  \"name\": \"x\",\n  oops\n}").unwrap();
    let mut cases = cases;
    cases.push((
        dir.join("syntax.json").display().to_string(),
        vec!["syntax.json", "line 3", "column"],
    ));
    cases.push((
        dir.join("missing.json").display().to_string(),
        vec!["missing.json"],
    ));
    for (path, needles) in cases {
        for cmd in ["validate", "run"] {
            let o = run(
                &[cmd, &path, "--csv", "out.csv"][..if cmd == "run" { 4 } else { 2 }],
                &dir,
            );
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{cmd} {path}: {err}");
            for n in &needles {
                assert!(err.contains(n), "{cmd} {path}: message lacks {n:?}: {err}");
            }
            assert!(
                !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
                "{err}"
            );
            assert!(
                !dir.join("out.csv").exists() && !dir.join("out.csv.partial").exists(),
                "no output for bad input"
            );
        }
    }
}

#[test]
fn unwritable_output_is_detected_before_the_simulation() {
    let dir_guard = common::scratch("unwritable");
    let dir = dir_guard.path().to_path_buf();
    let o = run(
        &[
            "run",
            "paper-fig5",
            "--no-rrd",
            "--csv",
            "no/such/dir/t.csv",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--csv") && stderr(&o).contains("does not exist"),
        "{}",
        stderr(&o)
    );
    assert!(
        !stdout(&o).contains("steps of"),
        "must fail before simulating"
    );
}

#[test]
fn unknown_embedded_name_lists_the_available_ones() {
    let o = run(&["run", "finger-pres", "--no-rrd"], Path::new("."));
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("finger-press"), "{}", stderr(&o));
}

#[test]
fn show_lists_the_patches_as_the_model_resolves_them() {
    let dir_guard = common::scratch("show-patches");
    let dir = dir_guard.path().to_path_buf();
    // ur5e-skin selects its pads by body and geom group: the listing names the geoms.
    let o = run(&["show", "ur5e-forearm-bump"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 3, "{err}");
    assert!(
        lines[0].starts_with("patch fingertip: 1 geom: fingertip (body fingertip"),
        "{err}"
    );
    assert_eq!(
        lines[1],
        "patch forearm: 1 geom: ur_forearm_pad (body ur_link3, group 1, Capsule, r 72.0 mm); \
         E* 155.3 kPa; up to 4 contacts"
    );
    assert!(
        lines[2].starts_with("patch upperarm: 1 geom: ur_upperarm_pad (body ur_link2, group 1"),
        "{err}"
    );
    // stdout stays a scenario that loads.
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("show prints JSON");
    assert_eq!(v["robot"]["patches"]["forearm"]["bodies"][0], "ur_link3");
    // The fingertip form lists nothing.
    let o = run(&["show", "finger-press"], &dir);
    assert!(
        o.status.success() && stderr(&o).is_empty(),
        "{}",
        stderr(&o)
    );
}

/// `arns show X | head`: a reader that closes the pipe early is not an error (exit 0, no
/// panic), for every command whose output is made to be piped.
#[test]
fn a_closed_stdout_pipe_is_not_an_error() {
    for args in [&["show", "finger-press"][..], &["schema"], &["list"]] {
        let mut child = common::arns()
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("arns");
        // Closed before the program writes anything.
        drop(child.stdout.take());
        let o = child.wait_with_output().expect("arns");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
