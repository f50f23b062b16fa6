//! The scenario file's JSON Schema: `arns schema` prints the committed `scenario.schema.json`;
//! every embedded scenario file (bases included, as committed, with `extends`/`set`/`$schema`)
//! and its resolved form validate against it with an independent validator (the `jsonschema`
//! crate); and `docs/schema-coverage.md` classifies every case of the reliability corpus as
//! caught by the schema or only by `arns validate` (or by neither, when the fault is not in the
//! scenario file). The schema is never stricter than `arns validate`: whatever it rejects,
//! `validate` rejects too.
//!
//! After a change of the scenario types: `ARNS_UPDATE_DOCS=1 cargo test --release --test cli
//! schema::` rewrites `scenario.schema.json` and `docs/schema-coverage.md`.

use crate::common;
use crate::reliability;

use common::{run_in, stderr, stdout};

use std::path::{Path, PathBuf};

use serde_json::Value;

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

fn validator() -> jsonschema::Validator {
    let schema: Value = serde_json::from_slice(
        &std::fs::read(root().join("scenario.schema.json")).expect("scenario.schema.json"),
    )
    .unwrap();
    jsonschema::validator_for(&schema).expect("the schema compiles")
}

/// The schema's complaints about `instance` (empty: valid).
fn errors(v: &jsonschema::Validator, instance: &Value) -> Vec<String> {
    v.iter_errors(instance)
        .map(|e| format!("{}: {e}", e.instance_path()))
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
    let v = validator();
    let names = common::CATALOG.all_scenario_names();
    assert!(
        names.len() > common::CATALOG.scenario_names().len(),
        "bases are embedded"
    );
    for name in &names {
        let raw: Value =
            serde_json::from_slice(common::CATALOG.embedded_scenario(name).unwrap()).unwrap();
        assert_eq!(
            errors(&v, &raw),
            Vec::<String>::new(),
            "{name}.json as committed"
        );
    }
    for name in common::CATALOG.scenario_names() {
        let shown = serde_json::to_value(&common::load(name).scenario).unwrap();
        assert_eq!(errors(&v, &shown), Vec::<String>::new(), "arns show {name}");
    }
    // And it rejects what it should: a complete file needs every required field, a file that
    // extends a base does not; unknown fields, bad ranges and bad `set` keys anywhere.
    let shown = serde_json::to_value(&common::load("hot-cup").scenario).unwrap();
    let edit = |f: &dyn Fn(&mut Value)| {
        let mut x = shown.clone();
        f(&mut x);
        x
    };
    let bad = [
        edit(&|x| {
            x.as_object_mut().unwrap().remove("name");
        }),
        edit(&|x| x["duration_s"] = (-1.0).into()),
        edit(&|x| x["arns"]["tissue"]["colour"] = "red".into()),
        edit(&|x| x["arns"]["tissue"]["layers"][0]["poisson_ratio"] = 0.5.into()),
        serde_json::json!({"extends": "hot-cup", "set": {"a..b": 1}}),
        serde_json::json!({"extends": "hot-cup", "abstract": "yes"}),
    ];
    for (i, x) in bad.iter().enumerate() {
        assert!(!v.is_valid(x), "bad instance {i} accepted");
    }
    let good = serde_json::json!({"extends": "hot-cup", "name": "x",
        "set": {"arns.control.classes[1].k_k.xi": 60, "events[0].at_s": 0.5}});
    assert_eq!(errors(&v, &good), Vec::<String>::new());
}

/// How a case's scenario file fares.
fn classify(
    v: &jsonschema::Validator,
    dir: &Path,
    file: &str,
    text: &str,
) -> (&'static str, String) {
    let schema_says = match serde_json::from_str::<Value>(text) {
        Err(_) => Some("not JSON".to_owned()),
        Ok(x) => errors(v, &x).into_iter().next(),
    };
    let o = run_in(&["validate", file], dir);
    let validate_rejects = o.status.code() == Some(2);
    match schema_says {
        Some(why) => {
            assert!(
                validate_rejects,
                "{file}: the schema rejects it ({why}) but `arns validate` accepts it"
            );
            ("schema", why)
        }
        None if validate_rejects => (
            "validate only",
            stderr(&o).lines().next().unwrap_or("").to_owned(),
        ),
        None => ("neither", String::new()),
    }
}

#[test]
fn the_schema_coverage_table_classifies_every_reliability_case() {
    let v = validator();
    let scratch = common::scratch("schema-coverage");
    let mut rows = Vec::new();
    let (mut by_schema, mut by_validate) = (0, 0);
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
            .and_then(|a| c.files.iter().find(|(f, _)| f == a && f.ends_with(".json")));
        let class = match scenario {
            None => "no scenario file: command line".to_owned(),
            Some((file, text)) => match classify(&v, &dir, file, text) {
                ("schema", _) => {
                    by_schema += 1;
                    "schema".to_owned()
                }
                ("validate only", _) => {
                    by_validate += 1;
                    "`arns validate` only".to_owned()
                }
                _ => "neither: the scenario is valid, the fault is in an output path".to_owned(),
            },
        };
        rows.push(format!("| {} | {class} |", c.name));
    }
    // The corpus's run-time faults: valid files that fail while running (exit 1).
    for file in ["bad_ctrl.json", "diverge.json", "stack_overflow.json"] {
        let src = reliability::data_dir();
        let text = std::fs::read_to_string(src.join(file)).unwrap();
        let (class, why) = classify(&v, &src, file, &text);
        assert_eq!(class, "neither", "{file}: {why}");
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
         in `tests/data/reliability/`), checked against `scenario.schema.json` with the \
         `jsonschema` crate and with `arns validate`. **schema**: an editor or any JSON Schema \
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
