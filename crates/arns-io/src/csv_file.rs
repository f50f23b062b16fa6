//! CSV files through the `csv` crate: [`CsvFile`] writes rows of pre-formatted fields (quoting
//! where a field needs it, `\n` line ends) into an [`AtomicFile`]; [`NumberTable`] reads a
//! table of numbers under a header (a trace this program wrote), errors naming file, line and
//! column.
//!
//! Floats are formatted by us, in Rust's shortest round-trip form (`{:?}`: `0.1`, `1e-7`,
//! `-0.0`), so a value read back is the same f64 bit for bit; the `csv` crate's own float
//! writer would print other digits. No field a trace writes needs quoting; a header or label
//! with a comma or quote would be quoted.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::atomic::AtomicFile;

/// A CSV file written row by row, named `PATH.partial` until committed.
#[derive(Debug)]
pub struct CsvFile {
    out: csv::Writer<AtomicFile>,
    field: String,
}

impl CsvFile {
    /// Creates `PATH.partial` and writes the header row.
    pub fn create<I, T>(path: &Path, header: I) -> std::io::Result<Self>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        let out = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .buffer_capacity(1 << 12)
            .from_writer(AtomicFile::create(path)?);
        let mut f = CsvFile {
            out,
            field: String::with_capacity(32),
        };
        f.out.write_record(header).map_err(into_io)?;
        Ok(f)
    }

    /// Appends float fields in shortest round-trip form.
    pub fn floats(&mut self, values: &[f64]) -> std::io::Result<()> {
        values
            .iter()
            .try_for_each(|v| self.field(format_args!("{v:?}")))
    }

    /// Appends integer fields.
    pub fn ints(&mut self, values: &[u64]) -> std::io::Result<()> {
        values
            .iter()
            .try_for_each(|v| self.field(format_args!("{v}")))
    }

    /// Appends signed integer fields.
    pub fn signed_ints(&mut self, values: &[i64]) -> std::io::Result<()> {
        values
            .iter()
            .try_for_each(|v| self.field(format_args!("{v}")))
    }

    fn field(&mut self, text: std::fmt::Arguments<'_>) -> std::io::Result<()> {
        self.field.clear();
        let _ = self.field.write_fmt(text);
        self.out.write_field(&self.field).map_err(into_io)
    }

    /// Ends the current row.
    pub fn end_row(&mut self) -> std::io::Result<()> {
        self.out.write_record(None::<&[u8]>).map_err(into_io)
    }

    /// Flushes and renames to `PATH` ([`AtomicFile::commit`]).
    pub fn commit(self) -> std::io::Result<PathBuf> {
        self.into_file()?.commit()
    }

    /// Flushes and renames to `PATH.incomplete` ([`AtomicFile::keep_incomplete`]).
    pub fn keep_incomplete(self) -> std::io::Result<PathBuf> {
        self.into_file()?.keep_incomplete()
    }

    /// Removes `PATH.partial` ([`AtomicFile::discard`]).
    pub fn discard(self) -> std::io::Result<()> {
        self.into_file()?.discard()
    }

    fn into_file(self) -> std::io::Result<AtomicFile> {
        self.out.into_inner().map_err(|e| e.into_error())
    }
}

/// Why a table of numbers could not be read: the file, then where (line, column) and what.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct TableError {
    /// The file.
    pub file: String,
    /// Where and what: `line 3: column `x`: `one` is not a number`.
    pub message: String,
}

/// A CSV table of numbers: its header and every row, parsed as f64.
#[derive(Debug, Clone, PartialEq)]
pub struct NumberTable {
    /// The file, as named in errors.
    pub file: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<f64>>,
}

impl NumberTable {
    /// Reads `path`: a header, then rows of numbers as long as the header.
    pub fn read(path: &Path) -> Result<Self, TableError> {
        let file = path.display().to_string();
        let mut rd = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_path(path)
            .map_err(|e| table_error(&file, &e))?;
        let mut records = rd.records();
        let header: Vec<String> = match records.next() {
            Some(r) => r.map_err(|e| table_error(&file, &e))?,
            None => {
                return Err(TableError {
                    file,
                    message: "line 1: empty file, expected a header".into(),
                })
            }
        }
        .iter()
        .map(str::to_owned)
        .collect();
        let mut rows = Vec::new();
        for r in records {
            let r = r.map_err(|e| table_error(&file, &e))?;
            let line = r.position().map_or(0, csv::Position::line);
            let row = r
                .iter()
                .zip(&header)
                .map(|(cell, name)| {
                    cell.parse::<f64>().map_err(|_| TableError {
                        file: file.clone(),
                        message: format!("line {line}: column `{name}`: `{cell}` is not a number"),
                    })
                })
                .collect::<Result<Vec<f64>, _>>()?;
            rows.push(row);
        }
        Ok(NumberTable { file, header, rows })
    }

    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Result<usize, TableError> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| TableError {
                file: self.file.clone(),
                message: format!("no column `{name}` in the header"),
            })
    }
}

/// `N fields, the header has M` for a row of another length than the header.
fn unequal_lengths(e: &csv::Error) -> Option<String> {
    match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => Some(format!("{len} fields, the header has {expected_len}")),
        _ => None,
    }
}

fn table_error(file: &str, e: &csv::Error) -> TableError {
    let at = e
        .position()
        .map_or_else(String::new, |p| format!("line {}: ", p.line()));
    let what = unequal_lengths(e).unwrap_or_else(|| e.to_string());
    TableError {
        file: file.to_owned(),
        message: format!("{at}{what}"),
    }
}

fn into_io(e: csv::Error) -> std::io::Error {
    if let Some(what) = unequal_lengths(&e) {
        return std::io::Error::other(format!("CSV row with {what}"));
    }
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => std::io::Error::other(format!("CSV: {other:?}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_keep_their_round_trip_form_and_odd_fields_are_quoted() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        let mut f = CsvFile::create(&path, ["t", "a,b", "say \"hi\"", "d", "n"]).unwrap();
        f.floats(&[0.1, 1e-7, -0.0, 1.0 / 3.0]).unwrap();
        f.ints(&[42]).unwrap();
        f.end_row().unwrap();
        assert!(!path.exists(), "not under its name before commit");
        assert_eq!(f.commit().unwrap(), path);
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text,
            "t,\"a,b\",\"say \"\"hi\"\"\",d,n\n0.1,1e-7,-0.0,0.3333333333333333,42\n"
        );
    }

    #[test]
    fn a_row_of_another_length_than_the_header_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let mut f = CsvFile::create(&dir.path().join("t.csv"), ["a", "b"]).unwrap();
        f.floats(&[1.0]).unwrap();
        let e = f.end_row().unwrap_err().to_string();
        assert_eq!(e, "CSV row with 1 fields, the header has 2");
    }

    #[test]
    fn number_tables_read_back_what_was_written_and_name_bad_cells() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        let mut f = CsvFile::create(&path, ["t", "x"]).unwrap();
        for row in [[0.0, 0.1], [0.001, 1e-300]] {
            f.floats(&row).unwrap();
            f.end_row().unwrap();
        }
        f.commit().unwrap();
        let table = NumberTable::read(&path).unwrap();
        assert_eq!(table.header, ["t", "x"]);
        assert_eq!(table.rows, [[0.0, 0.1], [0.001, 1e-300]]);
        assert_eq!(table.column("x").unwrap(), 1);
        let e = table.column("y").unwrap_err().to_string();
        assert!(e.ends_with("no column `y` in the header"), "{e}");

        std::fs::write(&path, "t,x\n0,1\n0.001,one\n").unwrap();
        let e = NumberTable::read(&path).unwrap_err().to_string();
        assert!(
            e.ends_with("line 3: column `x`: `one` is not a number"),
            "{e}"
        );
        std::fs::write(&path, "t,x\n0,1\n0.001\n").unwrap();
        let e = NumberTable::read(&path).unwrap_err().to_string();
        assert!(e.ends_with("line 3: 1 fields, the header has 2"), "{e}");
    }
}
