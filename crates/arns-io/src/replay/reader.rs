//! The streaming stimulus reader: the header's columns in any order, every row validated
//! (values, strictly increasing and uniform t), errors naming the file, line and column.
//!
//! Fields are split by the `csv` crate (RFC 4180: quoted fields, CRLF or LF line ends, a
//! leading UTF-8 BOM); cells are trimmed. A blank line ends the data: one followed by more rows
//! is an error, since a row lost in the middle of a log must not pass unnoticed.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use super::check::{check_depth, check_radius, TimeCheck};
use super::{ReplayError, Sample, DEFAULT_RADIUS_M, DEFAULT_T_AC_COUNTS, INPUT_COLUMNS};

/// Column positions of the input: `t`, `t_ac`, and per patch its depth and radius (the
/// unsuffixed `depth_m`, `radius_m` for the one patch of [`StimulusReader::new`],
/// `depth_m.<patch>`, `radius_m.<patch>` for [`StimulusReader::with_patches`]).
#[derive(Debug, Clone)]
struct Layout {
    names: Vec<String>,
    t: usize,
    depth: Vec<Option<usize>>,
    radius: Vec<Option<usize>>,
    t_ac: Option<usize>,
    /// Per patch: its depth and radius column names.
    patch_columns: Vec<[String; 2]>,
}

impl Layout {
    /// The columns of `header` for `patches` (`None`: the one unsuffixed patch).
    fn new(names: Vec<String>, patches: Option<&[&str]>) -> Result<Self, String> {
        let header = names.join(",");
        let patch_columns: Vec<[String; 2]> = match patches {
            None => vec![[INPUT_COLUMNS[1].to_owned(), INPUT_COLUMNS[2].to_owned()]],
            Some(ps) => ps
                .iter()
                .map(|p| [format!("depth_m.{p}"), format!("radius_m.{p}")])
                .collect(),
        };
        let expected = || {
            let mut all = vec!["t".to_owned()];
            all.extend(patch_columns.iter().flat_map(|c| c.iter().cloned()));
            all.push("t_ac".to_owned());
            all.join(", ")
        };
        let mut t = None;
        let mut t_ac = None;
        let mut depth = vec![None; patch_columns.len()];
        let mut radius = vec![None; patch_columns.len()];
        for (i, name) in names.iter().enumerate() {
            let slot = match name.as_str() {
                "t" => &mut t,
                "t_ac" => &mut t_ac,
                _ => {
                    let found = patch_columns
                        .iter()
                        .enumerate()
                        .find_map(|(p, c)| c.iter().position(|c| c == name).map(|k| (p, k)));
                    match found {
                        Some((p, 0)) => &mut depth[p],
                        Some((p, _)) => &mut radius[p],
                        None => {
                            return Err(format!(
                                "unknown column `{name}` (column {}): expected only {}",
                                i + 1,
                                expected()
                            ))
                        }
                    }
                }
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
        let required = if patches.is_none() {
            "t and depth_m are required".to_owned()
        } else {
            "t and at least one depth_m.<patch> are required".to_owned()
        };
        let Some(t) = t else {
            return Err(format!(
                "missing column `t` in the header `{header}`: {required}"
            ));
        };
        if depth.iter().all(Option::is_none) {
            let which = patch_columns
                .iter()
                .map(|c| format!("`{}`", c[0]))
                .collect::<Vec<_>>()
                .join(" or ");
            return Err(format!(
                "missing column {which} in the header `{header}`: {required}"
            ));
        }
        for (p, c) in patch_columns.iter().enumerate() {
            if radius[p].is_some() && depth[p].is_none() {
                return Err(format!(
                    "column `{}` without `{}`: a radius needs its depth column",
                    c[1], c[0]
                ));
            }
        }
        Ok(Layout {
            names,
            t,
            depth,
            radius,
            t_ac,
            patch_columns,
        })
    }
}

/// The rows of a replay input CSV, one record at a time: the `csv` crate's reader with line
/// numbers, the blank-line rule and the field-count and number checks that the stimulus and
/// the run readers share.
#[derive(Debug)]
pub(super) struct Lines<R> {
    input: csv::Reader<LineEnded<R>>,
    /// The file's name in messages.
    pub(super) file: String,
    /// The latest record read.
    pub(super) record: csv::StringRecord,
    /// The line number of the latest line read (1-based).
    pub(super) line: u64,
    /// The line a row would start on if no blank line came before it.
    next_line: u64,
    blank_at: Option<u64>,
    done: bool,
}

impl<R: Read> Lines<R> {
    /// Reads the header from `input` (`file` names it in messages); `empty` is the message for
    /// a file without one (nothing, or a blank first line).
    pub(super) fn new(
        input: R,
        file: &str,
        empty: &str,
    ) -> Result<(Self, Vec<String>), ReplayError> {
        let mut input = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .buffer_capacity(1 << 16)
            .from_reader(LineEnded::new(input));
        let mut record = csv::StringRecord::new();
        let found = input
            .read_record(&mut record)
            .map_err(|e| read_error(file, 1, e))?;
        if !found || record.iter().all(str::is_empty) {
            return Err(ReplayError::Line {
                file: file.to_owned(),
                line: 1,
                message: empty.to_owned(),
            });
        }
        let names: Vec<String> = record.iter().map(str::to_owned).collect();
        let next_line = input.position().line();
        let lines = Lines {
            input,
            file: file.to_owned(),
            record,
            line: 1,
            next_line,
            blank_at: None,
            done: false,
        };
        Ok((lines, names))
    }

    /// Reads the next data row into [`Lines::record`]; `Ok(false)` at the end of the file.
    /// Blank lines end the data: one followed by a row is an error naming the first blank.
    pub(super) fn next_record(&mut self) -> Result<bool, ReplayError> {
        loop {
            if self.done {
                return Ok(false);
            }
            let found = self
                .input
                .read_record(&mut self.record)
                .map_err(|e| read_error(&self.file, self.next_line, e))?;
            if !found {
                self.done = true;
                return Ok(false);
            }
            // The record's position is where reading began: the csv reader skips empty lines
            // before a row. Every row ends with a line end (`LineEnded`), so its own line is
            // the one before the reader's position.
            let start = self.record.position().map_or(self.next_line, |p| p.line());
            let after = self.input.position().line();
            let line = after - 1;
            self.next_line = after;
            self.line = line;
            if line > start {
                self.blank_at.get_or_insert(start);
            }
            // A line of spaces is one empty field.
            if self.record.len() == 1 && self.record[0].is_empty() {
                self.blank_at.get_or_insert(line);
                continue;
            }
            if let Some(b) = self.blank_at {
                return Err(ReplayError::Line {
                    file: self.file.clone(),
                    line: b,
                    message: format!(
                        "blank line followed by data at line {line}: expected one row per line"
                    ),
                });
            }
            return Ok(true);
        }
    }
}

impl<R> Lines<R> {
    /// An error in column `column` of the latest line.
    pub(super) fn value_err(&self, column: &str, message: String) -> ReplayError {
        ReplayError::Value {
            file: self.file.clone(),
            line: self.line,
            column: column.to_owned(),
            message,
        }
    }

    /// An error naming the missing or extra column when the latest record does not have one
    /// field per name of the header `names`.
    pub(super) fn check_fields(&self, names: &[String]) -> Result<(), ReplayError> {
        let fields = names.len();
        let count = self.record.len();
        if count == fields {
            return Ok(());
        }
        let message = if count < fields {
            format!(
                "{count} fields, expected {fields} ({}): column `{}` missing",
                names.join(","),
                names[count]
            )
        } else {
            format!(
                "{count} fields, expected {fields} ({}): extra field {} = `{}` after the last column `{}`",
                names.join(","),
                fields + 1,
                self.record.get(fields).unwrap_or(""),
                names[fields - 1]
            )
        };
        Err(ReplayError::Line {
            file: self.file.clone(),
            line: self.line,
            message,
        })
    }

    /// A finite number from the cell at `pos` (column `name`) of the latest record.
    pub(super) fn number(&self, name: &str, pos: usize) -> Result<f64, ReplayError> {
        let s = &self.record[pos];
        if s.is_empty() {
            return Err(self.value_err(name, "empty value, expected a finite number".into()));
        }
        let v: f64 = s.parse().map_err(|_| {
            self.value_err(
                name,
                format!("`{s}` is not a number, expected a finite number"),
            )
        })?;
        if !v.is_finite() {
            return Err(
                self.value_err(name, format!("{s} is not finite, expected a finite number"))
            );
        }
        Ok(v)
    }
}

/// Streaming stimulus reader: validates every row (values, monotone and uniform t).
#[derive(Debug)]
pub struct StimulusReader<R> {
    lines: Lines<R>,
    layout: Layout,
    times: TimeCheck,
    rows: u64,
}

impl StimulusReader<File> {
    /// Opens a stimulus file and reads its header.
    pub fn open(path: &Path) -> Result<Self, ReplayError> {
        Self::open_with(path, None)
    }

    /// Opens a stimulus file of several patches ([`StimulusReader::with_patches`]).
    pub fn open_patches(path: &Path, patches: &[&str]) -> Result<Self, ReplayError> {
        Self::open_with(path, Some(patches))
    }

    fn open_with(path: &Path, patches: Option<&[&str]>) -> Result<Self, ReplayError> {
        let file = path.display().to_string();
        let f = File::open(path).map_err(|source| ReplayError::Read {
            file: file.clone(),
            source,
        })?;
        Self::build(f, &file, patches)
    }
}

impl<R: Read> StimulusReader<R> {
    /// Reads the header from `input` (`file` names it in messages).
    pub fn new(input: R, file: &str) -> Result<Self, ReplayError> {
        Self::build(input, file, None)
    }

    /// Reads the header of a stimulus for several tissue patches (`patches`, by name):
    /// columns `t`, `t_ac` and per patch `depth_m.<patch>` and `radius_m.<patch>`. A patch
    /// without a depth column feels nothing (δ = 0); at least one depth column is needed.
    /// Read the rows with [`StimulusReader::next_row`].
    pub fn with_patches(input: R, file: &str, patches: &[&str]) -> Result<Self, ReplayError> {
        Self::build(input, file, Some(patches))
    }

    fn build(input: R, file: &str, patches: Option<&[&str]>) -> Result<Self, ReplayError> {
        let (lines, names) = Lines::new(
            input,
            file,
            "empty file: expected a header naming the columns (t, depth_m, and optionally radius_m, t_ac)",
        )?;
        let layout = Layout::new(names, patches).map_err(|message| ReplayError::Line {
            file: file.to_owned(),
            line: 1,
            message,
        })?;
        Ok(Self {
            lines,
            layout,
            times: TimeCheck::default(),
            rows: 0,
        })
    }

    /// The stimulus file's name.
    pub fn file(&self) -> &str {
        &self.lines.file
    }

    /// The step T_s = t₁ − t₀, once two rows have been read.
    pub fn dt_s(&self) -> Option<f64> {
        self.times.dt_s()
    }

    /// Data rows read so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// The line number of the latest line read (1-based).
    pub fn line(&self) -> u64 {
        self.lines.line
    }

    /// The next validated sample, `Ok(None)` at the end of the file (the one patch of
    /// [`StimulusReader::new`]; the first patch of [`StimulusReader::with_patches`]).
    pub fn next_sample(&mut self) -> Result<Option<Sample>, ReplayError> {
        let (mut depth, mut radius) = ([0.0], [0.0]);
        Ok(self
            .next_row(&mut depth, &mut radius)?
            .map(|(t_s, t_ac_counts)| Sample {
                t_s,
                depth_m: depth[0],
                radius_m: radius[0],
                t_ac_counts,
            }))
    }

    /// The patches that have a depth column (in the order given to the reader).
    pub fn has_depth(&self) -> Vec<bool> {
        self.layout.depth.iter().map(Option::is_some).collect()
    }

    /// The next validated row: each patch's depth and radius into `depth_m[i]`,
    /// `radius_m[i]` (0 m and [`DEFAULT_RADIUS_M`] without its columns; as many patches as
    /// the slices hold), and returns (t, T_AC); `Ok(None)` at the end of the file.
    pub fn next_row(
        &mut self,
        depth_m: &mut [f64],
        radius_m: &mut [f64],
    ) -> Result<Option<(f64, f64)>, ReplayError> {
        if !self.lines.next_record()? {
            return Ok(None);
        }
        self.parse_row(depth_m, radius_m).map(Some)
    }

    /// Checks in the order t, then per patch depth and radius, then t_ac, then the time step.
    fn parse_row(
        &mut self,
        depth_m: &mut [f64],
        radius_m: &mut [f64],
    ) -> Result<(f64, f64), ReplayError> {
        let (l, lines) = (&self.layout, &self.lines);
        lines.check_fields(&l.names)?;
        let t = lines.number("t", l.t)?;
        for p in 0..l.depth.len().min(depth_m.len()).min(radius_m.len()) {
            let [depth_name, radius_name] = &l.patch_columns[p];
            depth_m[p] = match l.depth[p] {
                Some(c) => {
                    let d = lines.number(depth_name, c)?;
                    check_depth(d).map_err(|m| lines.value_err(depth_name, m))?;
                    d
                }
                None => 0.0,
            };
            radius_m[p] = match l.radius[p] {
                Some(c) => {
                    let r = lines.number(radius_name, c)?;
                    check_radius(r).map_err(|m| lines.value_err(radius_name, m))?;
                    r
                }
                None => DEFAULT_RADIUS_M,
            };
        }
        let t_ac = match l.t_ac {
            Some(c) => lines.number("t_ac", c)?,
            None => DEFAULT_T_AC_COUNTS,
        };
        self.times.check(t).map_err(|m| lines.value_err("t", m))?;
        self.rows += 1;
        Ok((t, t_ac))
    }

    /// The error for a file that ends before the second data row.
    pub(super) fn too_short(&self) -> ReplayError {
        ReplayError::Value {
            file: self.lines.file.clone(),
            line: self.lines.line + 1,
            column: "t".into(),
            message: format!(
                "end of file after {} data row(s), expected at least 2 (the step T_s = t[1] − t[0] needs two)",
                self.rows
            ),
        }
    }
}

/// The input with a line end after its last byte if it has none, so that the last row ends
/// like every other and its line number follows from the reader's position.
#[derive(Debug)]
struct LineEnded<R> {
    inner: R,
    last: Option<u8>,
    done: bool,
}

impl<R> LineEnded<R> {
    fn new(inner: R) -> Self {
        LineEnded {
            inner,
            last: None,
            done: false,
        }
    }
}

impl<R: Read> Read for LineEnded<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.done || buf.is_empty() {
            return Ok(0);
        }
        let n = self.inner.read(buf)?;
        if n > 0 {
            self.last = Some(buf[n - 1]);
            return Ok(n);
        }
        self.done = true;
        match self.last {
            Some(b) if b != b'\n' => {
                buf[0] = b'\n';
                Ok(1)
            }
            _ => Ok(0),
        }
    }
}

fn read_error(file: &str, line: u64, e: csv::Error) -> ReplayError {
    let message = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Utf8 { pos, .. } => ReplayError::Line {
            file: file.to_owned(),
            line: pos.as_ref().map_or(line, csv::Position::line),
            message: "not valid UTF-8 text, expected a CSV text file".into(),
        },
        csv::ErrorKind::Io(source) => ReplayError::Read {
            file: file.to_owned(),
            source,
        },
        _ => ReplayError::Line {
            file: file.to_owned(),
            line,
            message,
        },
    }
}
