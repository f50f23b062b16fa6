//! The streaming stimulus reader: the header's columns in any order, every row validated
//! (values, strictly increasing and uniform t), errors naming the file, line and column.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

use super::{
    ReplayError, Sample, DEFAULT_RADIUS_M, DEFAULT_T_AC_COUNTS, DT_TOLERANCE_S, INPUT_COLUMNS,
};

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
    input: R,
    file: String,
    buf: String,
    line: u64,
    layout: Layout,
    prev_t: Option<f64>,
    dt_s: Option<f64>,
    rows: u64,
    blank_at: Option<u64>,
    done: bool,
}

impl StimulusReader<BufReader<File>> {
    /// Opens a stimulus file and reads its header.
    pub fn open(path: &Path) -> Result<Self, ReplayError> {
        let file = path.display().to_string();
        let f = File::open(path).map_err(|source| ReplayError::Read {
            file: file.clone(),
            source,
        })?;
        Self::new(BufReader::with_capacity(1 << 16, f), &file)
    }
}

impl<R: BufRead> StimulusReader<R> {
    /// Reads the header from `input` (`file` names it in messages).
    pub fn new(mut input: R, file: &str) -> Result<Self, ReplayError> {
        let mut buf = String::new();
        let n = input
            .read_line(&mut buf)
            .map_err(|e| read_error(file, 1, e))?;
        let line_err = |message: String| ReplayError::Line {
            file: file.to_owned(),
            line: 1,
            message,
        };
        if n == 0 {
            return Err(line_err(
                "empty file: expected a header naming the columns (t, depth_m, and optionally radius_m, t_ac)"
                    .into(),
            ));
        }
        let header = buf.trim_end_matches(['\n', '\r']);
        let header = header.strip_prefix('\u{feff}').unwrap_or(header);
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_owned()).collect();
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
        Ok(Self {
            input,
            file: file.to_owned(),
            buf,
            line: 1,
            layout,
            prev_t: None,
            dt_s: None,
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
        self.dt_s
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
            self.buf.clear();
            let n = self
                .input
                .read_line(&mut self.buf)
                .map_err(|e| read_error(&self.file, self.line + 1, e))?;
            if n == 0 {
                self.done = true;
                return Ok(None);
            }
            self.line += 1;
            let text = self.buf.trim_end_matches(['\n', '\r']);
            if text.trim().is_empty() {
                self.blank_at.get_or_insert(self.line);
                continue;
            }
            if let Some(b) = self.blank_at {
                return Err(ReplayError::Line {
                    file: self.file.clone(),
                    line: b,
                    message: format!(
                        "blank line followed by data at line {}: expected one row per line",
                        self.line
                    ),
                });
            }
            return self.parse_row().map(Some);
        }
    }

    /// t strictly after the previous row's, at the uniform step T_s of the first two rows.
    fn check_time(&mut self, t: f64) -> Result<(), ReplayError> {
        if let Some(prev) = self.prev_t {
            if t <= prev {
                return Err(self.value_err(
                    "t",
                    format!(
                        "t = {t} s is not after the previous t = {prev} s, expected strictly increasing times"
                    ),
                ));
            }
            let step = t - prev;
            match self.dt_s {
                None => self.dt_s = Some(step),
                Some(dt) => {
                    if (step - dt).abs() > DT_TOLERANCE_S {
                        return Err(self.value_err(
                            "t",
                            format!(
                                "t = {t} s is {step} s after the previous t = {prev} s, expected the uniform step T_s = t[1] − t[0] = {dt} s (within {DT_TOLERANCE_S} s)"
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// The row's cells in input-column order (t, depth_m, radius_m, t_ac), or an error naming
    /// the missing or extra column.
    fn cells(&self) -> Result<[&str; 4], ReplayError> {
        let l = &self.layout;
        let text = self.buf.trim_end_matches(['\n', '\r']);
        let mut cells: [&str; 4] = [""; 4];
        let mut count = 0usize;
        let mut extra: Option<&str> = None;
        for (i, cell) in text.split(',').enumerate() {
            count += 1;
            if i < l.fields {
                // Map field i to its input column slot.
                let slot = if i == l.t {
                    0
                } else if i == l.depth {
                    1
                } else if Some(i) == l.radius {
                    2
                } else {
                    3
                };
                cells[slot] = cell.trim();
            } else if extra.is_none() {
                extra = Some(cell.trim());
            }
        }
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
                    extra.unwrap_or(""),
                    l.names[l.fields - 1]
                )
            };
            return Err(ReplayError::Line {
                file: self.file.clone(),
                line: self.line,
                message,
            });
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
        if depth < 0.0 {
            return Err(self.value_err(
                "depth_m",
                format!("{depth} m is negative, expected a penetration depth >= 0 m"),
            ));
        }
        let radius = match l.radius {
            Some(_) => {
                let r = number("radius_m", cells[2])?;
                if r <= 0.0 {
                    return Err(self.value_err(
                        "radius_m",
                        format!("{r} m, expected an object radius > 0 m"),
                    ));
                }
                r
            }
            None => DEFAULT_RADIUS_M,
        };
        let t_ac = match l.t_ac {
            Some(_) => number("t_ac", cells[3])?,
            None => DEFAULT_T_AC_COUNTS,
        };
        self.check_time(t)?;
        self.prev_t = Some(t);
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

fn read_error(file: &str, line: u64, e: std::io::Error) -> ReplayError {
    if e.kind() == std::io::ErrorKind::InvalidData {
        ReplayError::Line {
            file: file.to_owned(),
            line,
            message: "not valid UTF-8 text, expected a CSV text file".into(),
        }
    } else {
        ReplayError::Read {
            file: file.to_owned(),
            source: e,
        }
    }
}
