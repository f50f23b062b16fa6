//! [`RunReader`]: a run's CSV read row by row into what each contact slot felt, every field
//! checked (file, line, column, value).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Read;
use std::path::Path;

use arns_core::skin::Felt;

use super::{SkinSetup, FELT_COLUMNS, NO_KEY};
use crate::replay::check::{check_depth, check_radius, TimeCheck};
use crate::replay::reader::Lines;
use crate::replay::{ReplayError, Stats, DT_TOLERANCE_S};

/// Column positions of a run's CSV.
#[derive(Debug, Clone)]
struct RunLayout {
    names: Vec<String>,
    t: usize,
    t_ac: usize,
    /// Per slot (patch by patch): the positions of its key, depth and radius.
    slots: Vec<[usize; 3]>,
    /// Per slot: its three column names.
    slot_columns: Vec<[String; 3]>,
    /// Per slot: its patch index.
    patch_of: Vec<usize>,
}

impl RunLayout {
    fn new(names: Vec<String>, setup: &SkinSetup) -> Result<Self, String> {
        let slot_columns: Vec<[String; 3]> = setup
            .slot_names()
            .map(|(p, k)| FELT_COLUMNS.map(|c| format!("{c}.{p}.{k}")))
            .collect();
        let patch_of: Vec<usize> = setup
            .patches
            .iter()
            .enumerate()
            .flat_map(|(i, (_, p))| std::iter::repeat_n(i, p.max_contacts))
            .collect();
        let mut wanted: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
        for (s, cols) in slot_columns.iter().enumerate() {
            for (c, name) in cols.iter().enumerate() {
                wanted.insert(name.as_str(), (s, c));
            }
        }
        let mut t = None;
        let mut t_ac = None;
        let mut slots: Vec<[Option<usize>; 3]> = vec![[None; 3]; slot_columns.len()];
        for (i, name) in names.iter().enumerate() {
            let slot = match name.as_str() {
                "t" => &mut t,
                "t_ac" => &mut t_ac,
                n => match wanted.get(n) {
                    Some(&(s, c)) => &mut slots[s][c],
                    None if FELT_COLUMNS.iter().any(|c| n.starts_with(&format!("{c}."))) => {
                        return Err(format!(
                            "column `{name}` (column {}) is not a contact slot of the scenario, expected felt_key/felt_depth_m/felt_radius_m.<patch>.<k> of {}: is this the CSV of a run of this scenario?",
                            i + 1,
                            slots_text(setup)
                        ));
                    }
                    None => continue,
                },
            };
            if let Some(first) = *slot {
                return Err(format!(
                    "column `{name}` appears twice (columns {} and {})",
                    first + 1,
                    i + 1
                ));
            }
            *slot = Some(i);
        }
        let missing = |what: &str| {
            format!(
                "missing column `{what}`: a run's CSV (`arns run S --csv`) has t, t_ac and felt_key/felt_depth_m/felt_radius_m.<patch>.<k> of {}",
                slots_text(setup)
            )
        };
        let t = t.ok_or_else(|| missing("t"))?;
        let t_ac = t_ac.ok_or_else(|| missing("t_ac"))?;
        let slots = slots
            .iter()
            .zip(&slot_columns)
            .map(|(s, cols)| {
                let mut out = [0; 3];
                for c in 0..3 {
                    out[c] = s[c].ok_or_else(|| missing(&cols[c]))?;
                }
                Ok(out)
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(RunLayout {
            names,
            t,
            t_ac,
            slots,
            slot_columns,
            patch_of,
        })
    }
}

/// `fingertip (k < 2), forearm (k < 4)`: the scenario's patches and slot counts.
fn slots_text(setup: &SkinSetup) -> String {
    setup
        .patches
        .iter()
        .map(|(n, p)| format!("{n} (k < {})", p.max_contacts))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Streaming reader of a run's CSV: every row validated (values, strictly increasing t at
/// the scenario's step), what each contact slot felt.
#[derive(Debug)]
pub struct RunReader<R> {
    lines: Lines<R>,
    layout: RunLayout,
    times: TimeCheck,
    dt_s: f64,
    rows: u64,
}

impl RunReader<File> {
    /// Opens a run's CSV for the scenario `setup` and reads its header.
    pub fn open(path: &Path, setup: &SkinSetup) -> Result<Self, ReplayError> {
        let file = path.display().to_string();
        let f = File::open(path).map_err(|source| ReplayError::Read {
            file: file.clone(),
            source,
        })?;
        Self::new(f, &file, setup)
    }
}

impl<R: Read> RunReader<R> {
    /// Reads the header from `input` (`file` names it in messages).
    pub fn new(input: R, file: &str, setup: &SkinSetup) -> Result<Self, ReplayError> {
        let (lines, names) = Lines::new(
            input,
            file,
            "empty file: expected the header of a run's CSV (`arns run S --csv`)",
        )?;
        let layout = RunLayout::new(names, setup).map_err(|message| ReplayError::Line {
            file: file.to_owned(),
            line: 1,
            message,
        })?;
        Ok(RunReader {
            lines,
            layout,
            times: TimeCheck::default(),
            dt_s: setup.dt_s,
            rows: 0,
        })
    }

    /// The file's name.
    pub fn file(&self) -> &str {
        &self.lines.file
    }

    /// The line number of the latest line read (1-based).
    pub fn line(&self) -> u64 {
        self.lines.line
    }

    /// Data rows read so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// The contact slots of a row (the length of [`RunReader::next_row`]'s `felt`).
    pub fn slots(&self) -> usize {
        self.layout.slots.len()
    }

    /// The next validated row: what each slot felt into `felt` (patch by patch, slot by
    /// slot; [`RunReader::slots`] of them), and returns (t, T_AC); `Ok(None)` at the end.
    pub fn next_row(&mut self, felt: &mut [Felt]) -> Result<Option<(f64, f64)>, ReplayError> {
        if !self.lines.next_record()? {
            return Ok(None);
        }
        let (l, lines) = (&self.layout, &self.lines);
        lines.check_fields(&l.names)?;
        let t = lines.number("t", l.t)?;
        let t_ac = lines.number("t_ac", l.t_ac)?;
        for (s, (pos, cols)) in l.slots.iter().zip(&l.slot_columns).enumerate() {
            let Some(f) = felt.get_mut(s) else { break };
            *f = Self::slot(lines, pos, cols)?;
            if let Some(key) = f.key {
                let twin = (0..s)
                    .filter(|&o| l.patch_of[o] == l.patch_of[s])
                    .find(|&o| felt[o].key == Some(key));
                if let Some(o) = twin {
                    return Err(lines.value_err(
                        &cols[0],
                        format!(
                            "key {key} is also in `{}`: expected each contact in one slot of its patch",
                            l.slot_columns[o][0]
                        ),
                    ));
                }
            }
        }
        self.times.check(t).map_err(|m| lines.value_err("t", m))?;
        if let Some(dt) = self.times.dt_s() {
            if self.rows == 1 && (dt - self.dt_s).abs() > DT_TOLERANCE_S {
                return Err(lines.value_err(
                    "t",
                    format!(
                        "the run's step t[1] − t[0] = {dt} s is not the scenario's timestep_s = {} s (within {DT_TOLERANCE_S} s): expected the CSV of a run of this scenario",
                        self.dt_s
                    ),
                ));
            }
        }
        self.rows += 1;
        Ok(Some((t, t_ac)))
    }

    /// One slot's cells: a key (integer ≥ 0) with its depth (≥ 0) and radius (> 0), or no
    /// contact (key -1 or empty) with depth and radius 0 (or empty).
    fn slot(lines: &Lines<R>, pos: &[usize; 3], cols: &[String; 3]) -> Result<Felt, ReplayError> {
        let key = &lines.record[pos[0]];
        if key.is_empty() || key == NO_KEY {
            for c in 1..3 {
                let v = &lines.record[pos[c]];
                if !v.is_empty() && v.parse::<f64>().ok() != Some(0.0) {
                    return Err(lines.value_err(
                        &cols[c],
                        format!(
                            "`{v}` without a contact (`{}` is `{key}`), expected 0 or an empty field",
                            cols[0]
                        ),
                    ));
                }
            }
            return Ok(Felt::default());
        }
        let key: u64 = key.parse().map_err(|_| {
            lines.value_err(
                &cols[0],
                format!("`{key}` is not a contact key, expected an integer >= 0 (the touching body's id), or -1 or an empty field (no contact)"),
            )
        })?;
        let depth_m = lines.number(&cols[1], pos[1])?;
        check_depth(depth_m).map_err(|m| lines.value_err(&cols[1], m))?;
        let object_radius_m = lines.number(&cols[2], pos[2])?;
        check_radius(object_radius_m).map_err(|m| lines.value_err(&cols[2], m))?;
        Ok(Felt {
            key: Some(key),
            depth_m,
            object_radius_m,
        })
    }

    /// The error for a file without data rows.
    /// What a read of the whole file found: its rows and first and last t (`first` None: no
    /// row, an error).
    pub(super) fn stats(
        &self,
        setup: &SkinSetup,
        first: Option<f64>,
        last: f64,
    ) -> Result<Stats, ReplayError> {
        let Some(first) = first else {
            return Err(self.empty());
        };
        Ok(Stats {
            rows: self.rows(),
            dt_s: setup.dt_s,
            t_first_s: first,
            t_last_s: last,
        })
    }

    pub(super) fn empty(&self) -> ReplayError {
        ReplayError::Value {
            file: self.lines.file.clone(),
            line: self.lines.line + 1,
            column: "t".into(),
            message: "end of file before the first data row, expected at least one step".into(),
        }
    }
}
