//! The scenario file's JSON Schema: `arns schema` prints the committed `scenario.schema.json`;
//! every embedded scenario file (bases included, as committed, with `extends`/`set`/`$schema`)
//! and its resolved form validate against it with an independent validator (Python's
//! `check-jsonschema`, from PyPI; scripts/test.sh installs it); and `docs/schema-coverage.md`
//! classifies every case of the reliability corpus as caught by the schema or only by
//! `arns validate` (or by neither, when the fault is not in the scenario file). The schema is never stricter than `arns validate`: whatever it rejects,
//! `validate` rejects too.
//!
//! After a change of the scenario types: `ARNS_UPDATE_DOCS=1 cargo test --release --test cli
//! schema::` rewrites `scenario.schema.json` and `docs/schema-coverage.md`.

use crate::common;
use crate::reliability;

use common::{run_in, stderr, stdout};

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::{json, Value};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn update() -> bool {
    std::env::var_os("ARNS_UPDATE_DOCS").is_some()
}

/// Compare `text` with the committed file `rel` (or write it with `ARNS_UPDATE_DOCS=1`).
fn write_or_check(rel: &str, text: &str) {
    let path = root().join(rel);
    if update() {
        std::fs::write(&path, text).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == text,
        "{rel} differs from what the program prints (first at {}): regenerate with \
         `ARNS_UPDATE_DOCS=1 cargo test --release --test cli schema::`",
        common::first_difference(&committed, text)
    );
}

/// `python3 -m check_jsonschema` (PyPI's check-jsonschema, run as a module so that no
/// console-script directory needs to be on PATH).
fn check_jsonschema_command() -> Command {
    let mut c = Command::new("python3");
    c.args(["-m", "check_jsonschema"]);
    c
}

/// Validate `files` against the committed `scenario.schema.json` with `check-jsonschema`
/// (one call); returns each invalid file's complaints (a file not in the map is valid).
fn check_jsonschema(files: &[PathBuf]) -> BTreeMap<PathBuf, Vec<String>> {
    let o = check_jsonschema_command()
        .arg("--schemafile")
        .arg(root().join("scenario.schema.json"))
        .args(["--output-format", "json"])
        .args(files)
        .output()
        .expect("check-jsonschema (PyPI; scripts/test.sh installs it)");
    let report: Value = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("check-jsonschema output: {e}\n{}", stderr(&o)));
    let mut out: BTreeMap<PathBuf, Vec<String>> = BTreeMap::new();
    for key in ["errors", "parse_errors"] {
        for e in report[key].as_array().into_iter().flatten() {
            let file = PathBuf::from(e["filename"].as_str().unwrap());
            let at = e["path"].as_str().unwrap_or("(not JSON)");
            let msg = e["message"].as_str().unwrap_or("");
            out.entry(file).or_default().push(format!("{at}: {msg}"));
        }
    }
    assert_eq!(
        o.status.success(),
        out.is_empty(),
        "exit status vs report: {}",
        stdout(&o)
    );
    out
}

/// Write `values` as files `NAME.json` into `dir` and validate them all; the names of the
/// invalid ones with their complaints.
fn check_values(dir: &Path, values: &[(String, Value)]) -> BTreeMap<String, Vec<String>> {
    let files: Vec<PathBuf> = values
        .iter()
        .map(|(name, v)| {
            let p = dir.join(format!("{name}.json"));
            std::fs::write(&p, serde_json::to_string_pretty(v).unwrap()).unwrap();
            p
        })
        .collect();
    check_jsonschema(&files)
        .into_iter()
        .map(|(p, e)| (p.file_stem().unwrap().to_string_lossy().into_owned(), e))
        .collect()
}

#[test]
fn the_committed_schema_is_what_arns_schema_prints() {
    let dir = common::scratch("schema");
    let o = run_in(&["schema"], dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    write_or_check("scenario.schema.json", &text);
    let schema: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        schema["$schema"],
        "https://json-schema.org/draft/2020-12/schema"
    );
    // Units and ranges in the descriptions; the rules it cannot express listed in it.
    let props = &schema["properties"];
    let dur = props["duration_s"]["description"].as_str().unwrap();
    assert!(dur.contains(", s") && dur.contains("Range: > 0."), "{dur}");
    let rules = schema["x-cross-field-rules"].as_array().unwrap();
    assert!(rules
        .iter()
        .any(|r| r.as_str().unwrap().contains("s1 < s2 < s3")));
    assert!(rules
        .iter()
        .any(|r| r.as_str().unwrap().contains("ρ1 ≤ ρ2 ≤ ρ3")));
    assert!(rules
        .iter()
        .any(|r| r.as_str().unwrap().contains("one entry per joint")));
    for key in ["$schema", "extends", "set", "abstract"] {
        assert!(props[key].is_object(), "no property {key}");
    }
}

#[test]
fn every_embedded_scenario_validates_as_committed_and_resolved() {
    // The schema itself is a valid draft 2020-12 schema.
    let o = check_jsonschema_command()
        .arg("--check-metaschema")
        .arg(root().join("scenario.schema.json"))
        .output()
        .expect("check-jsonschema");
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    // The committed files (bases included), with their `$schema`, `extends`, `set`.
    let names = common::CATALOG.all_scenario_names();
    assert!(
        names.len() > common::CATALOG.scenario_names().len(),
        "bases are embedded"
    );
    let files: Vec<PathBuf> = names
        .iter()
        .map(|n| root().join(format!("scenarios/{n}.json")))
        .collect();
    assert_eq!(check_jsonschema(&files), BTreeMap::new(), "committed files");
    // Their resolved forms (`arns show`).
    let dir = common::scratch("schema-valid");
    let shown: Vec<(String, Value)> = common::CATALOG
        .scenario_names()
        .into_iter()
        .map(|n| {
            let v = serde_json::to_value(&common::load(n).scenario).unwrap();
            (n.to_owned(), v)
        })
        .collect();
    assert_eq!(
        check_values(dir.path(), &shown),
        BTreeMap::new(),
        "arns show"
    );
    // And it rejects what it should: a complete file needs every required field, a file that
    // extends a base does not; unknown fields, bad ranges and bad `set` keys anywhere.
    let hot = serde_json::to_value(&common::load("hot-cup").scenario).unwrap();
    let edit = |f: &dyn Fn(&mut Value)| {
        let mut x = hot.clone();
        f(&mut x);
        x
    };
    let cases = [
        (
            "bad-no-name",
            edit(&|x| {
                x.as_object_mut().unwrap().remove("name");
            }),
        ),
        ("bad-duration", edit(&|x| x["duration_s"] = (-1.0).into())),
        (
            "bad-unknown",
            edit(&|x| x["arns"]["tissue"]["colour"] = "red".into()),
        ),
        (
            "bad-poisson",
            edit(&|x| x["arns"]["tissue"]["layers"][0]["poisson_ratio"] = 0.5.into()),
        ),
        (
            "bad-set-key",
            json!({"extends": "hot-cup", "set": {"a..b": 1}}),
        ),
        (
            "bad-abstract",
            json!({"extends": "hot-cup", "abstract": "yes"}),
        ),
        (
            "good-extends",
            json!({"extends": "hot-cup", "name": "x",
                   "set": {"arns.control.classes[1].k_k.xi": 60, "events[0].at_s": 0.5}}),
        ),
    ];
    let cases: Vec<(String, Value)> = cases.into_iter().map(|(n, v)| (n.to_owned(), v)).collect();
    let rejected = check_values(dir.path(), &cases);
    let names: Vec<&str> = rejected.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "bad-abstract",
            "bad-duration",
            "bad-no-name",
            "bad-poisson",
            "bad-set-key",
            "bad-unknown"
        ],
        "{rejected:#?}"
    );
}

/// How a scenario file that the schema judged fares with `arns validate` (run in `dir`).
fn classify(schema_says: Option<&Vec<String>>, dir: &Path, file: &str) -> &'static str {
    let o = run_in(&["validate", file], dir);
    let validate_rejects = o.status.code() == Some(2);
    match schema_says {
        Some(why) => {
            assert!(
                validate_rejects,
                "{file}: the schema rejects it ({why:?}) but `arns validate` accepts it"
            );
            "schema"
        }
        None if validate_rejects => "validate only",
        None => "neither",
    }
}

#[test]
fn the_schema_coverage_table_classifies_every_reliability_case() {
    let scratch = common::scratch("schema-coverage");
    // Every case's files in its own directory; the scenario file of those that have one.
    let mut cases = Vec::new();
    for c in reliability::cases() {
        let dir = scratch.path().join(c.name);
        std::fs::create_dir_all(&dir).unwrap();
        for (f, text) in &c.files {
            std::fs::write(dir.join(f), text).unwrap();
        }
        let scenario = c
            .args
            .get(1)
            .filter(|_| matches!(c.args[0].as_str(), "run" | "validate" | "show" | "check"))
            .filter(|a| a.ends_with(".json") && c.files.iter().any(|(f, _)| f == *a))
            .cloned();
        cases.push((c.name, dir, scenario));
    }
    let files: Vec<PathBuf> = cases
        .iter()
        .filter_map(|(_, d, s)| s.as_ref().map(|s| d.join(s)))
        .collect();
    let verdicts = check_jsonschema(&files);
    let mut rows = Vec::new();
    let (mut by_schema, mut by_validate) = (0, 0);
    for (name, dir, scenario) in &cases {
        let class = match scenario {
            None => {
                "not in a scenario file (command line, scenario argument, output path)".to_owned()
            }
            Some(file) => match classify(verdicts.get(&dir.join(file)), dir, file) {
                "schema" => {
                    by_schema += 1;
                    "schema".to_owned()
                }
                "validate only" => {
                    by_validate += 1;
                    "`arns validate` only".to_owned()
                }
                _ => "neither: the scenario is valid, the fault is in an output path".to_owned(),
            },
        };
        rows.push(format!("| {name} | {class} |"));
    }
    // The corpus's run-time faults: valid files that fail while running (exit 1).
    let src = reliability::data_dir();
    for file in ["bad_ctrl.json", "diverge.json", "stack_overflow.json"] {
        let verdict = check_jsonschema(&[src.join(file)]);
        assert_eq!(
            classify(verdict.values().next(), &src, file),
            "neither",
            "{file}"
        );
        rows.push(format!(
            "| tests/data/reliability/{file} | neither: valid, fails at run time (exit 1) |"
        ));
    }
    assert!(
        by_schema >= 10 && by_validate >= 10,
        "{by_schema} / {by_validate}"
    );
    let doc = format!(
        "# Which bad scenario files the JSON Schema catches\n\n\
         <!-- Generated by `ARNS_UPDATE_DOCS=1 cargo test --release --test cli schema::` \
         (tests/cli/schema.rs); do not edit. -->\n\n\
         Every case of the reliability corpus (the bad-input cases of `tests/cli/reliability.rs`, \
         listed with their messages in [reliability.md](reliability.md), and the run-time faults \
         in `tests/data/reliability/`), checked against `scenario.schema.json` with \
         `check-jsonschema` and with `arns validate`. **schema**: an editor or any JSON Schema \
         validator already rejects the file; **`arns validate` only**: the file is valid by \
         the schema, the fault is a rule between fields or against the model \
         (`arns schema` lists them under `x-cross-field-rules`). The schema is never stricter \
         than `arns validate` (the test checks that too). {by_schema} cases are caught by the \
         schema, {by_validate} only by `arns validate`.\n\n\
         | case | caught by |\n|---|---|\n{}\n",
        rows.join("\n")
    );
    write_or_check("docs/schema-coverage.md", &doc);
}
