//! Parameter sweeps: families of runs of one scenario (the paper's Figs. 7 and 8).
//!
//! A sweep is a scenario plus *axes*, each a JSON path into the scenario's resolved JSON (the
//! output of `arns show`) and a list of values: `arns.control.classes[2].k_q.p=0.01,0.02`.
//! The variants are the cartesian product of the axes, in a stable order: the first axis
//! varies slowest, and variant `i` has the mixed-radix digits of `i` as its value indices.
//! Every variant is re-validated by [`crate::scenario::from_value`] before anything runs.
//!
//! [`run()`] executes the variants (or one shard of them, `index ≡ K (mod N)`) in parallel on a
//! rayon pool, each with its own MuJoCo `Model`/`Data` (loaded by [`Prepared::new`]), and
//! writes per variant `vNNN.csv` + `vNNN.summary.json` and one index, `sweep.json` (or
//! `sweep.shard-K-of-N.json`). Variants share nothing, so a variant's CSV is byte-identical
//! whatever the number of threads or shards. A variant that fails (diverges, MuJoCo error,
//! model that does not fit) does not stop the others; its status is in the index.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::Serialize;
use serde_json::Value;

use crate::catalog::{Catalog, Loaded};
use crate::prepare::Prepared;
use crate::record::csv::{with_suffix, CsvRecorder};
use crate::record::summary::{Peak, Transition};
use crate::run::{self, RunOptions};
use crate::scenario::{self, ScenarioError};
use crate::simulation::Status;

/// Most variants one sweep may have.
pub const MAX_VARIANTS: usize = 100_000;

/// Index file of an unsharded sweep.
pub const INDEX_FILE: &str = "sweep.json";

/// What can go wrong before any variant runs (bad input), or while writing the index.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A `--set` argument that cannot be parsed.
    #[error("--set {arg}: {message}")]
    BadSet { arg: String, message: String },
    /// A `--set` path that is not in the resolved scenario JSON.
    #[error(
        "{file}: --set path `{path}` does not exist in the resolved scenario (see `arns show`); \
         nearest existing prefix: {}: {detail}",
        if prefix.is_empty() { "(the top level)".to_owned() } else { format!("`{prefix}`") }
    )]
    NoSuchPath {
        file: String,
        path: String,
        prefix: String,
        detail: String,
    },
    /// Two axes set the same value (or one sets a value inside the other's).
    #[error(
        "--set paths `{first}` and `{second}` overlap; each value may be swept by one --set only"
    )]
    OverlappingPaths { first: String, second: String },
    /// The product of the axes is too large.
    #[error("the --set axes give {count} variants, more than the {MAX_VARIANTS} allowed")]
    TooManyVariants { count: String },
    /// A variant's scenario does not validate.
    #[error("variant {name} ({assignments})")]
    Variant {
        name: String,
        assignments: String,
        #[source]
        source: ScenarioError,
    },
    /// A `--shard` argument that is not `K/N` with 0 ≤ K < N.
    #[error("--shard {spec}: {message}")]
    BadShard { spec: String, message: String },
    /// The thread pool could not be built.
    #[error("cannot start {jobs} worker threads: {message}")]
    Threads { jobs: usize, message: String },
    /// Writing the index failed.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// One step of a JSON path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// An object key.
    Key(String),
    /// An array index.
    Index(usize),
}

/// A path into a JSON value: dot-separated keys and `[i]` array indices,
/// e.g. `arns.control.classes[1].k_q.p`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JsonPath {
    segments: Vec<Segment>,
}

fn render(segments: &[Segment]) -> String {
    let mut s = String::new();
    for seg in segments {
        match seg {
            Segment::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Segment::Index(i) => {
                let _ = write!(s, "[{i}]");
            }
        }
    }
    s
}

fn kind_of(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

impl JsonPath {
    /// Parse `a.b[1].c`. Keys are non-empty and contain none of `.[]=`; indices are decimal.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut segments = Vec::new();
        let bytes = text.as_bytes();
        let mut i = 0;
        let mut expect_key = true;
        if text.is_empty() {
            return Err("the JSON path is empty".to_owned());
        }
        while i < bytes.len() {
            match bytes[i] {
                b'[' => {
                    let close = text[i..]
                        .find(']')
                        .map(|j| i + j)
                        .ok_or_else(|| format!("unclosed `[` at character {}", i + 1))?;
                    let inner = &text[i + 1..close];
                    let idx: usize = inner.parse().map_err(|_| {
                        format!(
                            "`[{inner}]` at character {} is not an array index (a number ≥ 0)",
                            i + 1
                        )
                    })?;
                    if segments.is_empty() {
                        return Err("the path must start with a key".to_owned());
                    }
                    segments.push(Segment::Index(idx));
                    i = close + 1;
                    expect_key = false;
                }
                b'.' => {
                    if expect_key {
                        return Err(format!("empty key before `.` at character {}", i + 1));
                    }
                    i += 1;
                    expect_key = true;
                    if i == bytes.len() {
                        return Err("the path ends with `.`".to_owned());
                    }
                }
                b']' => return Err(format!("unmatched `]` at character {}", i + 1)),
                _ => {
                    if !expect_key {
                        return Err(format!(
                            "expected `.` or `[` at character {}, after `{}`",
                            i + 1,
                            &text[..i]
                        ));
                    }
                    let end = text[i..].find(['.', '[']).map_or(text.len(), |j| i + j);
                    let key = &text[i..end];
                    if key.contains(']') {
                        return Err(format!("unmatched `]` in key `{key}`"));
                    }
                    segments.push(Segment::Key(key.to_owned()));
                    i = end;
                    expect_key = false;
                }
            }
        }
        Ok(Self { segments })
    }

    /// The segments.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Whether `self` is `other` or lies inside it (or vice versa).
    pub fn overlaps(&self, other: &JsonPath) -> bool {
        let n = self.segments.len().min(other.segments.len());
        self.segments[..n] == other.segments[..n]
    }

    /// The value at this path, or (the nearest existing prefix, why the next step fails).
    pub fn lookup<'v>(&self, root: &'v Value) -> Result<&'v Value, (String, String)> {
        if let Some(v) = root.pointer(&self.pointer()) {
            return Ok(v);
        }
        // Not there: walk it to name the nearest prefix that exists and why the next step fails.
        let mut cur = root;
        for (depth, seg) in self.segments.iter().enumerate() {
            let prefix = render(&self.segments[..depth]);
            let here = if prefix.is_empty() {
                "the scenario".to_owned()
            } else {
                format!("`{prefix}`")
            };
            cur = match (seg, cur) {
                (Segment::Key(k), Value::Object(map)) => match map.get(k) {
                    Some(v) => v,
                    None => {
                        let keys: Vec<&str> = map.keys().map(String::as_str).collect();
                        return Err((
                            prefix,
                            format!("{here} has no key `{k}` (its keys: {})", keys.join(", ")),
                        ));
                    }
                },
                (Segment::Index(i), Value::Array(arr)) => match arr.get(*i) {
                    Some(v) => v,
                    None => {
                        return Err((
                            prefix,
                            format!(
                                "{here} has {} element(s), so index [{i}] is out of range",
                                arr.len()
                            ),
                        ))
                    }
                },
                (Segment::Key(k), other) => {
                    return Err((
                        prefix,
                        format!(
                            "{here} is {}, not an object, so it has no key `{k}`",
                            kind_of(other)
                        ),
                    ))
                }
                (Segment::Index(i), other) => {
                    return Err((
                        prefix,
                        format!(
                            "{here} is {}, not an array, so it has no index [{i}]",
                            kind_of(other)
                        ),
                    ))
                }
            };
        }
        Ok(cur)
    }

    /// The same path as a JSON pointer (RFC 6901: `/a/b/1/c`, `~` and `/` in keys escaped),
    /// for `serde_json::Value::pointer` / `pointer_mut`.
    pub fn pointer(&self) -> String {
        let mut p = String::new();
        for seg in &self.segments {
            p.push('/');
            match seg {
                Segment::Key(k) => p.push_str(&k.replace('~', "~0").replace('/', "~1")),
                Segment::Index(i) => {
                    let _ = write!(p, "{i}");
                }
            }
        }
        p
    }

    /// Replace the value at this path (which must exist; see [`JsonPath::lookup`]).
    fn set(&self, root: &mut Value, value: Value) -> bool {
        match root.pointer_mut(&self.pointer()) {
            Some(slot) => {
                *slot = value;
                true
            }
            None => false,
        }
    }
}

impl std::fmt::Display for JsonPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&render(&self.segments))
    }
}

impl Serialize for JsonPath {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// Split `v1,v2,...` at the commas that are outside brackets, braces and JSON strings.
fn split_values(list: &str) -> Result<Vec<&str>, String> {
    let mut out = Vec::new();
    let (mut depth, mut in_str, mut escaped, mut start) = (0i32, false, false, 0usize);
    for (i, c) in list.char_indices() {
        if in_str {
            match (escaped, c) {
                (true, _) => escaped = false,
                (false, '\\') => escaped = true,
                (false, '"') => in_str = false,
                _ => {}
            }
            continue;
        }
        match c {
            '"' => in_str = true,
            '[' | '{' => depth += 1,
            ']' | '}' => {
                depth -= 1;
                if depth < 0 {
                    return Err(format!("unmatched `{c}` at character {}", i + 1));
                }
            }
            ',' if depth == 0 => {
                out.push(&list[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    if in_str {
        return Err("unterminated JSON string".to_owned());
    }
    if depth != 0 {
        return Err("unclosed `[` or `{`".to_owned());
    }
    out.push(&list[start..]);
    Ok(out)
}

/// Parse one value: JSON (`0.01`, `-2e3`, `true`, `null`, `"text"`, `[0.1,0.2]`,
/// `{"p":1}`); a token that is not JSON and contains no JSON punctuation (`"[]{}:`) is taken
/// as a bare string (`one_dof.xml`), so the shell needs no quotes around plain names.
fn parse_value(token: &str) -> Result<Value, String> {
    let t = token.trim();
    if t.is_empty() {
        return Err("empty value (two commas in a row, or a trailing comma?)".to_owned());
    }
    match serde_json::from_str::<Value>(t) {
        Ok(v) => Ok(v),
        Err(e) => {
            if t.chars()
                .any(|c| matches!(c, '"' | '[' | ']' | '{' | '}' | ':'))
            {
                Err(format!("`{t}` is not valid JSON: {e}"))
            } else {
                Ok(Value::String(t.to_owned()))
            }
        }
    }
}

/// One swept parameter: a JSON path and its values, in the order given.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    pub path: JsonPath,
    pub values: Vec<Value>,
}

impl Axis {
    /// Parse `JSON.PATH=v1,v2,...` (each value JSON, or a bare word without JSON punctuation taken as a string).
    pub fn parse(arg: &str) -> Result<Self, SweepError> {
        let bad = |message: String| SweepError::BadSet {
            arg: arg.to_owned(),
            message,
        };
        let (path, list) = arg
            .split_once('=')
            .ok_or_else(|| bad("expected JSON.PATH=VALUE[,VALUE...]".to_owned()))?;
        let path = JsonPath::parse(path.trim()).map_err(|m| bad(format!("path `{path}`: {m}")))?;
        let values = split_values(list)
            .map_err(|m| bad(format!("values of `{path}`: {m}")))?
            .into_iter()
            .map(parse_value)
            .collect::<Result<Vec<_>, _>>()
            .map_err(|m| bad(format!("values of `{path}`: {m}")))?;
        Ok(Self { path, values })
    }
}

/// One value set in one variant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Assignment {
    pub path: String,
    pub value: Value,
}

/// One member of the family.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Position in the cartesian product (0-based).
    pub index: usize,
    /// File stem: `v000`, `v001`, … (at least three digits, more for large sweeps).
    pub name: String,
    /// The values set, one per axis, in axis order.
    pub set: Vec<Assignment>,
    /// The validated scenario (same origin as the base, so model paths resolve the same).
    pub loaded: Loaded,
}

impl Variant {
    /// `path=value, path=value` for messages.
    pub fn describe(&self) -> String {
        self.set
            .iter()
            .map(|a| format!("{}={}", a.path, a.value))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A scenario expanded into its variants.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The base scenario's `name`.
    pub scenario: String,
    /// Where it came from (file or embedded name), as in messages.
    pub source: String,
    pub axes: Vec<Axis>,
    pub variants: Vec<Variant>,
}

impl Plan {
    /// Check the axes against the base scenario's resolved JSON and build (and validate)
    /// every variant. Errors are bad input.
    pub fn new(base: &Loaded, axes: Vec<Axis>) -> Result<Self, SweepError> {
        let file = base.origin.display_name();
        let root = serde_json::to_value(&base.scenario).map_err(|e| SweepError::Variant {
            name: "base".to_owned(),
            assignments: String::new(),
            source: ScenarioError {
                file: file.clone(),
                path: String::new(),
                message: format!("cannot serialize the scenario: {e}"),
            },
        })?;
        for axis in &axes {
            if let Err((prefix, detail)) = axis.path.lookup(&root) {
                return Err(SweepError::NoSuchPath {
                    file: file.clone(),
                    path: axis.path.to_string(),
                    prefix,
                    detail,
                });
            }
        }
        for (i, a) in axes.iter().enumerate() {
            for b in &axes[i + 1..] {
                if a.path.overlaps(&b.path) {
                    return Err(SweepError::OverlappingPaths {
                        first: a.path.to_string(),
                        second: b.path.to_string(),
                    });
                }
            }
        }
        let mut count: usize = 1;
        for a in &axes {
            count = count
                .checked_mul(a.values.len())
                .filter(|&c| c <= MAX_VARIANTS)
                .ok_or_else(|| SweepError::TooManyVariants {
                    count: axes
                        .iter()
                        .map(|a| a.values.len().to_string())
                        .collect::<Vec<_>>()
                        .join(" × "),
                })?;
        }
        let width = (count.saturating_sub(1)).to_string().len().max(3);
        let mut variants = Vec::with_capacity(count);
        for index in 0..count {
            // Mixed radix, last axis fastest.
            let mut digits = vec![0usize; axes.len()];
            let mut rest = index;
            for (d, a) in digits.iter_mut().zip(&axes).rev() {
                *d = rest % a.values.len();
                rest /= a.values.len();
            }
            let mut value = root.clone();
            let mut set = Vec::with_capacity(axes.len());
            for (a, &d) in axes.iter().zip(&digits) {
                let v = a.values[d].clone();
                // The path was checked above and earlier sets cannot remove it (no overlap).
                let _ = a.path.set(&mut value, v.clone());
                set.push(Assignment {
                    path: a.path.to_string(),
                    value: v,
                });
            }
            let name = format!("v{index:0width$}");
            let scenario = scenario::from_value(value, &file).map_err(|source| {
                let assignments = set
                    .iter()
                    .map(|a| format!("--set {}={}", a.path, a.value))
                    .collect::<Vec<_>>()
                    .join(" ");
                SweepError::Variant {
                    name: name.clone(),
                    assignments,
                    source,
                }
            })?;
            variants.push(Variant {
                index,
                name,
                set,
                loaded: Loaded {
                    scenario,
                    origin: base.origin.clone(),
                },
            });
        }
        Ok(Self {
            scenario: base.scenario.name.clone(),
            source: file,
            axes,
            variants,
        })
    }
}

/// One shard of a sweep: the variants with `index % count == index_of_shard`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Shard {
    /// K, 0 ≤ K < N.
    pub index: usize,
    /// N ≥ 1.
    pub count: usize,
}

impl Shard {
    /// Parse `K/N`.
    pub fn parse(spec: &str) -> Result<Self, SweepError> {
        let bad = |message: &str| SweepError::BadShard {
            spec: spec.to_owned(),
            message: message.to_owned(),
        };
        let (k, n) = spec
            .split_once('/')
            .ok_or_else(|| bad("expected K/N (e.g. 0/4) with 0 ≤ K < N"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| bad("K is not a whole number ≥ 0 (expected K/N with 0 ≤ K < N)"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number ≥ 1 (expected K/N with 0 ≤ K < N)"))?;
        if n == 0 {
            return Err(bad("N must be at least 1"));
        }
        if k >= n {
            return Err(bad("K must be less than N (shards are numbered 0 … N−1)"));
        }
        Ok(Self { index: k, count: n })
    }

    /// Whether variant `i` belongs to this shard.
    pub fn includes(&self, i: usize) -> bool {
        i % self.count == self.index
    }

    /// `sweep.shard-K-of-N.json`.
    pub fn index_file(&self) -> String {
        format!("sweep.shard-{}-of-{}.json", self.index, self.count)
    }
}

/// How a variant ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum VariantStatus {
    /// Not started: the sweep was interrupted first.
    NotRun { signal: i32 },
    /// The variant does not fit its model (bad joint/actuator/geom name, model not loadable).
    Invalid { message: String },
    /// Its trace or summary could not be written.
    IoError { message: String },
    /// It ran: how the run ended, serialized as [`Status`] itself (same `kind` tags:
    /// `completed`, `diverged`, `failed`, `interrupted`).
    #[serde(untagged)]
    Ran(Status),
}

impl VariantStatus {
    /// The variant ran to its end.
    pub const COMPLETED: VariantStatus = VariantStatus::Ran(Status::Completed);

    /// One-line description for the terminal.
    pub fn describe(&self) -> String {
        match self {
            Self::Ran(Status::Completed) => "completed".to_owned(),
            Self::Ran(Status::Diverged { t, reason }) => {
                format!("diverged at t = {t:.4} s: {reason}")
            }
            Self::Ran(Status::Failed { t, message }) => {
                format!("failed at t = {t:.4} s: {message}")
            }
            Self::Ran(Status::Interrupted { t, signal }) => {
                format!("interrupted by signal {signal} at t = {t:.4} s")
            }
            Self::NotRun { signal } => format!("not run (interrupted by signal {signal})"),
            Self::Invalid { message } => format!("invalid: {message}"),
            Self::IoError { message } => format!("I/O error: {message}"),
        }
    }
}

/// One variant in the index.
#[derive(Debug, Clone, Serialize)]
pub struct VariantEntry {
    pub index: usize,
    pub name: String,
    /// The values set (one per axis, in axis order).
    pub set: Vec<Assignment>,
    pub status: VariantStatus,
    /// Summary JSON, relative to the index's directory (absent when not written).
    pub summary: Option<String>,
    /// CSV trace, relative to the index's directory (`vNNN.csv.incomplete` when the run
    /// ended early; absent when not written).
    pub csv: Option<String>,
    pub complete: bool,
    pub transitions: Vec<Transition>,
    /// Peak depth/force/stress (absent when the variant did not run).
    pub peak: Option<Peak>,
}

/// The sweep index (`sweep.json`, or `sweep.shard-K-of-N.json` for one shard). Contains
/// nothing that depends on the number of threads, so it is deterministic too.
#[derive(Debug, Clone, Serialize)]
pub struct SweepIndex {
    /// The base scenario's name.
    pub scenario: String,
    /// The scenario file or embedded name.
    pub source: String,
    pub axes: Vec<Axis>,
    /// Variants in the whole sweep (all shards).
    pub variants_total: usize,
    /// Present when this index covers one shard only.
    pub shard: Option<Shard>,
    /// This index's variants, by index.
    pub variants: Vec<VariantEntry>,
}

impl SweepIndex {
    /// Interrupted (a signal), invalid (bad input), failed (runtime) and I/O-error counts.
    pub fn first_signal(&self) -> Option<i32> {
        self.variants.iter().find_map(|v| match v.status {
            VariantStatus::Ran(Status::Interrupted { signal, .. })
            | VariantStatus::NotRun { signal } => Some(signal),
            _ => None,
        })
    }

    /// Whether any variant did not fit its model.
    pub fn any_invalid(&self) -> bool {
        self.variants
            .iter()
            .any(|v| matches!(v.status, VariantStatus::Invalid { .. }))
    }

    /// Whether any variant did not complete.
    pub fn any_failed(&self) -> bool {
        self.variants
            .iter()
            .any(|v| v.status != VariantStatus::COMPLETED)
    }
}

/// Options of [`run()`].
pub struct SweepOptions<'a> {
    /// Worker threads (≥ 1).
    pub jobs: usize,
    /// Output directory (must exist).
    pub out_dir: &'a Path,
    /// Run only this shard.
    pub shard: Option<Shard>,
    /// Set to a signal number to stop: running variants stop at their next step, the
    /// others are not started.
    pub interrupt: Option<&'a AtomicUsize>,
    /// Called (from a worker thread) as each variant finishes.
    pub on_done: Option<&'a (dyn Fn(&VariantEntry) + Sync)>,
}

impl std::fmt::Debug for SweepOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SweepOptions")
            .field("jobs", &self.jobs)
            .field("out_dir", &self.out_dir)
            .field("shard", &self.shard)
            .finish_non_exhaustive()
    }
}

fn remove_if_present(path: &Path) -> std::io::Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    }
}

fn file_name(p: &Path) -> Option<String> {
    p.file_name().map(|n| n.to_string_lossy().into_owned())
}

fn run_variant(
    catalog: &Catalog,
    v: &Variant,
    out_dir: &Path,
    interrupt: Option<&AtomicUsize>,
) -> VariantEntry {
    let mut entry = VariantEntry {
        index: v.index,
        name: v.name.clone(),
        set: v.set.clone(),
        status: VariantStatus::COMPLETED,
        summary: None,
        csv: None,
        complete: false,
        transitions: Vec::new(),
        peak: None,
    };
    let csv_path = out_dir.join(format!("{}.csv", v.name));
    let summary_path = out_dir.join(format!("{}.summary.json", v.name));
    // Leftovers of an earlier sweep into the same directory must not pass for this one's.
    for p in [
        csv_path.clone(),
        with_suffix(&csv_path, arns_io::atomic::PARTIAL),
        with_suffix(&csv_path, arns_io::atomic::INCOMPLETE),
        summary_path.clone(),
    ] {
        if let Err(e) = remove_if_present(&p) {
            entry.status = VariantStatus::IoError {
                message: format!("cannot remove stale {}: {e}", p.display()),
            };
            return entry;
        }
    }
    if let Some(sig) = interrupt
        .map(|f| f.load(Ordering::Relaxed))
        .filter(|&s| s != 0)
    {
        entry.status = VariantStatus::NotRun { signal: sig as i32 };
        return entry;
    }
    let prep = match Prepared::new(catalog, v.loaded.clone()) {
        Ok(p) => p,
        Err(e) => {
            entry.status = VariantStatus::Invalid {
                message: e.to_string(),
            };
            return entry;
        }
    };
    let mut csv = match CsvRecorder::create(&csv_path, prep.n_joints()) {
        Ok(c) => c,
        Err(e) => {
            entry.status = VariantStatus::IoError {
                message: format!("{}: {e}", csv_path.display()),
            };
            return entry;
        }
    };
    let opts = RunOptions { interrupt };
    let result = run::run(&prep, &mut [&mut csv], &opts);
    entry.csv = file_name(csv.final_path());
    let summary = match result {
        Ok(s) => s,
        Err(e) => {
            entry.status = VariantStatus::IoError {
                message: format!("writing {}: {e}", csv_path.display()),
            };
            return entry;
        }
    };
    entry.status = VariantStatus::Ran(summary.status.clone());
    entry.complete = summary.complete;
    entry.transitions = summary.transitions.clone();
    entry.peak = Some(summary.peak);
    let written = serde_json::to_string_pretty(&summary)
        .map_err(std::io::Error::other)
        .and_then(|text| arns_io::atomic::write(&summary_path, (text + "\n").as_bytes()));
    match written {
        Ok(()) => entry.summary = file_name(&summary_path),
        Err(e) => {
            entry.status = VariantStatus::IoError {
                message: format!("{}: {e}", summary_path.display()),
            };
            entry.complete = false;
        }
    }
    entry
}

/// Run the plan's variants (or one shard) on `opts.jobs` threads, write their files and the
/// index into `opts.out_dir`, and return the index. Variant failures are in the index;
/// `Err` only when the pool cannot start or the index cannot be written.
pub fn run(
    catalog: &Catalog,
    plan: &Plan,
    opts: &SweepOptions<'_>,
) -> Result<SweepIndex, SweepError> {
    let jobs = opts.jobs.max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("arns-sweep-{i}"))
        .build()
        .map_err(|e| SweepError::Threads {
            jobs,
            message: e.to_string(),
        })?;
    // Write the embedded models once, here: concurrent first-time writes from several
    // threads of one process would share one staging directory. A failure here shows up
    // again, per variant, in `Prepared::new`.
    let _ = catalog.materialize_models();
    let selected: Vec<&Variant> = plan
        .variants
        .iter()
        .filter(|v| opts.shard.is_none_or(|s| s.includes(v.index)))
        .collect();
    let out_dir = opts.out_dir;
    let entries: Vec<VariantEntry> = pool.install(|| {
        selected
            .par_iter()
            .with_max_len(1)
            .map(|v| {
                let e = run_variant(catalog, v, out_dir, opts.interrupt);
                if let Some(cb) = opts.on_done {
                    cb(&e);
                }
                e
            })
            .collect()
    });
    let index = SweepIndex {
        scenario: plan.scenario.clone(),
        source: plan.source.clone(),
        axes: plan.axes.clone(),
        variants_total: plan.variants.len(),
        shard: opts.shard,
        variants: entries,
    };
    let name = opts
        .shard
        .map_or_else(|| INDEX_FILE.to_owned(), |s| s.index_file());
    let path = out_dir.join(name);
    let io = |source| SweepError::Io {
        path: path.clone(),
        source,
    };
    let text = serde_json::to_string_pretty(&index).map_err(|e| io(std::io::Error::other(e)))?;
    arns_io::atomic::write(&path, (text + "\n").as_bytes()).map_err(io)?;
    Ok(index)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn paths_become_json_pointers() {
        let p = JsonPath::parse("arns.control.classes[1].k_q.p").unwrap();
        assert_eq!(p.pointer(), "/arns/control/classes/1/k_q/p");
        let odd = JsonPath::parse("a/b.c~d[0]").unwrap();
        assert_eq!(odd.pointer(), "/a~1b/c~0d/0");
        let v: Value = serde_json::json!({"a/b": {"c~d": [7]}});
        assert_eq!(odd.lookup(&v), Ok(&serde_json::json!(7)));
    }

    #[test]
    fn paths_parse_and_render() {
        let p = JsonPath::parse("arns.control.classes[1].k_q.p").unwrap();
        assert_eq!(p.segments().len(), 6);
        assert_eq!(p.segments()[3], Segment::Index(1));
        assert_eq!(p.to_string(), "arns.control.classes[1].k_q.p");
        let m = JsonPath::parse("a[0][2].b").unwrap();
        assert_eq!(m.to_string(), "a[0][2].b");
        for bad in [
            "", ".a", "a.", "a..b", "a[x]", "a[1", "a]", "[0]", "a[0]b", "a[-1]",
        ] {
            assert!(JsonPath::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn lookup_names_the_nearest_prefix() {
        let v = json!({"a": {"b": [1, 2], "c": 3}});
        let e = JsonPath::parse("a.x.y").unwrap().lookup(&v).unwrap_err();
        assert_eq!(e.0, "a");
        assert!(
            e.1.contains("no key `x`") && e.1.contains("b, c"),
            "{}",
            e.1
        );
        let e = JsonPath::parse("a.b[5]").unwrap().lookup(&v).unwrap_err();
        assert_eq!(e.0, "a.b");
        assert!(e.1.contains("2 element"), "{}", e.1);
        let e = JsonPath::parse("a.c.d").unwrap().lookup(&v).unwrap_err();
        assert_eq!(e.0, "a.c");
        assert!(e.1.contains("a number"), "{}", e.1);
        assert_eq!(
            JsonPath::parse("a.b[1]").unwrap().lookup(&v).unwrap(),
            &json!(2)
        );
    }

    #[test]
    fn values_split_outside_brackets_and_strings() {
        let a = Axis::parse(r#"x=0.01, 2e-3,[1,2],{"p":1,"r":2},"a,b",one_dof.xml,null"#).unwrap();
        assert_eq!(
            a.values,
            vec![
                json!(0.01),
                json!(2e-3),
                json!([1, 2]),
                json!({"p": 1, "r": 2}),
                json!("a,b"),
                json!("one_dof.xml"),
                Value::Null
            ]
        );
        for bad in [
            "x", "x=", "x=1,,2", "x=1,", "x=[1,2", "x=\"a", "x=1]", "x={a}", "..=1",
        ] {
            assert!(Axis::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn shards_parse_and_partition() {
        let s = Shard::parse("1/4").unwrap();
        assert_eq!((s.index, s.count), (1, 4));
        assert!(s.includes(5) && !s.includes(4));
        assert_eq!(s.index_file(), "sweep.shard-1-of-4.json");
        for bad in ["", "1", "4/4", "5/4", "0/0", "-1/2", "a/2", "1/b", "1/2/3"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn overlap() {
        let a = JsonPath::parse("a.b").unwrap();
        assert!(a.overlaps(&JsonPath::parse("a.b.c").unwrap()));
        assert!(a.overlaps(&JsonPath::parse("a.b").unwrap()));
        assert!(!a.overlaps(&JsonPath::parse("a.c").unwrap()));
    }
}
