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

/// Column positions of the input.
#[derive(Debug, Clone)]
struct Layout {
    fields: usize,
    names: Vec<String>,
    t: usize,
    depth: usize,
    radius: Option<usize>,
    t_ac: Option<usize>,
}

/// Streaming stimulus reader: validates every row (values, monotone and uniform t).
#[derive(Debug)]
pub struct StimulusReader<R> {
    input: csv::Reader<LineEnded<R>>,
    file: String,
    record: csv::StringRecord,
    line: u64,
    /// The line a row would start on if no blank line came before it.
    next_line: u64,
    layout: Layout,
    times: TimeCheck,
    rows: u64,
    blank_at: Option<u64>,
    done: bool,
}

impl StimulusReader<File> {
    /// Opens a stimulus file and reads its header.
    pub fn open(path: &Path) -> Result<Self, ReplayError> {
        let file = path.display().to_string();
        let f = File::open(path).map_err(|source| ReplayError::Read {
            file: file.clone(),
            source,
        })?;
        Self::new(f, &file)
    }
}

impl<R: Read> StimulusReader<R> {
    /// Reads the header from `input` (`file` names it in messages).
    pub fn new(input: R, file: &str) -> Result<Self, ReplayError> {
        let mut input = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .buffer_capacity(1 << 16)
            .from_reader(LineEnded::new(input));
        let mut record = csv::StringRecord::new();
        let line_err = |message: String| ReplayError::Line {
            file: file.to_owned(),
            line: 1,
            message,
        };
        let found = input
            .read_record(&mut record)
            .map_err(|e| read_error(file, 1, e))?;
        if !found || record.iter().all(str::is_empty) {
            return Err(line_err(
                "empty file: expected a header naming the columns (t, depth_m, and optionally radius_m, t_ac)"
                    .into(),
            ));
        }
        let header = record.iter().collect::<Vec<_>>().join(",");
        let names: Vec<String> = record.iter().map(str::to_owned).collect();
        let mut pos: [Option<usize>; 4] = [None; 4];
        for (i, name) in names.iter().enumerate() {
            let Some(c) = INPUT_COLUMNS.iter().position(|c| c == name) else {
                return Err(line_err(format!(
                    "unknown column `{name}` (column {}): expected only t, depth_m, radius_m, t_ac",
                    i + 1
                )));
            };
            if let Some(first) = pos[c] {
                return Err(line_err(format!(
                    "column `{name}` appears twice (columns {} and {})",
                    first + 1,
                    i + 1
                )));
            }
            pos[c] = Some(i);
        }
        let need = |c: usize| {
            pos[c].ok_or_else(|| {
                line_err(format!(
                    "missing column `{}` in the header `{header}`: t and depth_m are required",
                    INPUT_COLUMNS[c]
                ))
            })
        };
        let layout = Layout {
            fields: names.len(),
            t: need(0)?,
            depth: need(1)?,
            radius: pos[2],
            t_ac: pos[3],
            names,
        };
        let next_line = input.position().line();
        Ok(Self {
            input,
            file: file.to_owned(),
            record,
            line: 1,
            next_line,
            layout,
            times: TimeCheck::default(),
            rows: 0,
            blank_at: None,
            done: false,
        })
    }

    /// The stimulus file's name.
    pub fn file(&self) -> &str {
        &self.file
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
        self.line
    }

    fn value_err(&self, column: &str, message: String) -> ReplayError {
        ReplayError::Value {
            file: self.file.clone(),
            line: self.line,
            column: column.to_owned(),
            message,
        }
    }

    /// The next validated sample, `Ok(None)` at the end of the file.
    pub fn next_sample(&mut self) -> Result<Option<Sample>, ReplayError> {
        loop {
            if self.done {
                return Ok(None);
            }
            let found = self
                .input
                .read_record(&mut self.record)
                .map_err(|e| read_error(&self.file, self.next_line, e))?;
            if !found {
                self.done = true;
                return Ok(None);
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
            return self.parse_row().map(Some);
        }
    }

    /// The row's cells in input-column order (t, depth_m, radius_m, t_ac), or an error naming
    /// the missing or extra column.
    fn cells(&self) -> Result<[&str; 4], ReplayError> {
        let l = &self.layout;
        let count = self.record.len();
        if count != l.fields {
            let message = if count < l.fields {
                format!(
                    "{count} fields, expected {} ({}): column `{}` missing",
                    l.fields,
                    l.names.join(","),
                    l.names[count]
                )
            } else {
                format!(
                    "{count} fields, expected {} ({}): extra field {} = `{}` after the last column `{}`",
                    l.fields,
                    l.names.join(","),
                    l.fields + 1,
                    self.record.get(l.fields).unwrap_or(""),
                    l.names[l.fields - 1]
                )
            };
            return Err(ReplayError::Line {
                file: self.file.clone(),
                line: self.line,
                message,
            });
        }
        let mut cells: [&str; 4] = [""; 4];
        cells[0] = &self.record[l.t];
        cells[1] = &self.record[l.depth];
        if let Some(c) = l.radius {
            cells[2] = &self.record[c];
        }
        if let Some(c) = l.t_ac {
            cells[3] = &self.record[c];
        }
        Ok(cells)
    }

    fn parse_row(&mut self) -> Result<Sample, ReplayError> {
        let cells = self.cells()?;
        let l = &self.layout;
        let number = |name: &str, s: &str| -> Result<f64, ReplayError> {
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
        };
        let t = number("t", cells[0])?;
        let depth = number("depth_m", cells[1])?;
        check_depth(depth).map_err(|m| self.value_err("depth_m", m))?;
        let radius = match l.radius {
            Some(_) => {
                let r = number("radius_m", cells[2])?;
                check_radius(r).map_err(|m| self.value_err("radius_m", m))?;
                r
            }
            None => DEFAULT_RADIUS_M,
        };
        let t_ac = match l.t_ac {
            Some(_) => number("t_ac", cells[3])?,
            None => DEFAULT_T_AC_COUNTS,
        };
        self.times.check(t).map_err(|m| self.value_err("t", m))?;
        self.rows += 1;
        Ok(Sample {
            t_s: t,
            depth_m: depth,
            radius_m: radius,
            t_ac_counts: t_ac,
        })
    }

    /// The error for a file that ends before the second data row.
    pub(super) fn too_short(&self) -> ReplayError {
        ReplayError::Value {
            file: self.file.clone(),
            line: self.line + 1,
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
