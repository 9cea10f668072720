//! Results as CSV: an appending writer with a fixed header that flushes every row, and a reader.
//!
//! A crash loses at most the row being written: the writer flushes each row as it is written,
//! and on reopening a file (for `--resume`) it checks the header and cuts a torn last line, so
//! appended rows always start on a line of their own. The reader skips a torn last line too.

use soda_shared::msg::EpisodeRecord;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    #[error("results file {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error(
        "results file {path} has header `{found}`, expected `{expected}`: it was written by another kind of run; use a new --out folder"
    )]
    Header { path: PathBuf, found: String, expected: String },
    #[error("results file {path}, line {line}: {problem}")]
    Row { path: PathBuf, line: usize, problem: String },
}

/// A row type with a fixed set of columns.
pub trait Row: Sized {
    /// Column names, in order.
    const HEADER: &'static [&'static str];
    /// Appends this row's fields, one per column, to `out`.
    fn write_fields(&self, out: &mut Vec<String>);
    /// Parses a row from its fields (one per column); the error says which field is wrong.
    fn from_fields(fields: &[&str]) -> Result<Self, String>;
}

/// Appends rows to a CSV file, one flushed write per row.
pub struct CsvWriter {
    path: PathBuf,
    file: File,
    fields: Vec<String>,
    line: String,
}

impl CsvWriter {
    /// Opens `path` for appending rows with `header`: creates it with the header, or checks the
    /// header of an existing file and cuts a torn last line.
    pub(crate) fn append(path: &Path, header: &[&str]) -> Result<Self, ResultsError> {
        let io = |source| ResultsError::Io { path: path.to_owned(), source };
        let expected = header.join(",");
        let mut file = OpenOptions::new().read(true).write(true).create(true).truncate(false).open(path).map_err(io)?;
        let mut text = String::new();
        file.read_to_string(&mut text).map_err(io)?;
        if text.is_empty() {
            file.write_all(format!("{expected}\n").as_bytes()).map_err(io)?;
        } else {
            let found = text.lines().next().unwrap_or("");
            if found != expected {
                return Err(ResultsError::Header { path: path.to_owned(), found: found.to_owned(), expected });
            }
            if !text.ends_with('\n') {
                // A row torn by a crash: drop it, the run that resumes rewrites it.
                let keep = text.rfind('\n').map_or(0, |i| i + 1);
                if keep == 0 {
                    return Err(ResultsError::Header { path: path.to_owned(), found: found.to_owned(), expected });
                }
                file.set_len(keep as u64).map_err(io)?;
            }
        }
        file.seek(SeekFrom::End(0)).map_err(io)?;
        Ok(Self { path: path.to_owned(), file, fields: Vec::with_capacity(header.len()), line: String::new() })
    }

    /// Opens `path` for rows of type `R`.
    pub fn append_rows<R: Row>(path: &Path) -> Result<Self, ResultsError> {
        Self::append(path, R::HEADER)
    }

    /// Writes one row and flushes it to the file.
    pub fn write<R: Row>(&mut self, row: &R) -> Result<(), ResultsError> {
        self.fields.clear();
        row.write_fields(&mut self.fields);
        self.write_fields()
    }

    /// Writes one row given as fields (quoted where needed) and flushes it.
    pub fn write_raw(&mut self, fields: &[String]) -> Result<(), ResultsError> {
        self.fields.clear();
        self.fields.extend_from_slice(fields);
        self.write_fields()
    }

    fn write_fields(&mut self) -> Result<(), ResultsError> {
        self.line.clear();
        for (i, f) in self.fields.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            if f.contains([',', '"', '\n']) {
                self.line.push('"');
                self.line.push_str(&f.replace('"', "\"\""));
                self.line.push('"');
            } else {
                self.line.push_str(f);
            }
        }
        self.line.push('\n');
        // One write per row: a crash leaves whole rows and at most one torn last line.
        self.file
            .write_all(self.line.as_bytes())
            .and_then(|_| self.file.flush())
            .map_err(|source| ResultsError::Io { path: self.path.clone(), source })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Splits one CSV line into fields (RFC 4180 quoting).
fn split_line(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Reads every complete row of a CSV file written by [`CsvWriter`] with `header`, as fields.
/// A torn last line (no newline) is skipped.
pub(crate) fn read_raw(path: &Path, header: &[&str]) -> Result<Vec<Vec<String>>, ResultsError> {
    let io = |source| ResultsError::Io { path: path.to_owned(), source };
    let mut reader = BufReader::new(File::open(path).map_err(io)?);
    let expected = header.join(",");
    let mut rows = Vec::new();
    let mut line = String::new();
    let mut n = 0usize;
    loop {
        line.clear();
        if reader.read_line(&mut line).map_err(io)? == 0 {
            break;
        }
        n += 1;
        let Some(body) = line.strip_suffix('\n') else { break };
        if n == 1 {
            if body != expected {
                return Err(ResultsError::Header { path: path.to_owned(), found: body.to_owned(), expected });
            }
            continue;
        }
        let fields = split_line(body);
        if fields.len() != header.len() {
            return Err(ResultsError::Row {
                path: path.to_owned(),
                line: n,
                problem: format!("{} fields, expected {}", fields.len(), header.len()),
            });
        }
        rows.push(fields);
    }
    Ok(rows)
}

/// Reads every complete row of type `R`.
pub fn read_rows<R: Row>(path: &Path) -> Result<Vec<R>, ResultsError> {
    read_raw(path, R::HEADER)?
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let refs: Vec<&str> = f.iter().map(String::as_str).collect();
            R::from_fields(&refs).map_err(|problem| ResultsError::Row { path: path.to_owned(), line: i + 2, problem })
        })
        .collect()
}

/// `episodes.csv` of a pipeline run: one [`EpisodeRecord`] a row. Floats are written in
/// Rust's shortest round-trip form, so reading a row back gives the same bits.
impl Row for EpisodeRecord {
    const HEADER: &'static [&'static str] = &[
        "run_id",
        "trial",
        "episode",
        "slot",
        "pipeline",
        "steps",
        "decisions",
        "return",
        "end_tick",
        "end_x",
        "end_y",
        "end_theta",
        "max_feature",
        "outcome",
    ];

    fn write_fields(&self, out: &mut Vec<String>) {
        out.extend([
            format!("{:016x}", self.run_id),
            self.trial.to_string(),
            self.episode.to_string(),
            self.slot.to_string(),
            self.pipeline.to_string(),
            self.steps.to_string(),
            self.decisions.to_string(),
            format!("{:?}", self.ret),
            self.end_tick.to_string(),
            format!("{:?}", self.end_pose[0]),
            format!("{:?}", self.end_pose[1]),
            format!("{:?}", self.end_pose[2]),
            format!("{:?}", self.max_feature),
            match self.outcome {
                0 => "goal".to_owned(),
                1 => "timeout".to_owned(),
                o => o.to_string(),
            },
        ]);
    }

    fn from_fields(f: &[&str]) -> Result<Self, String> {
        fn num<T: std::str::FromStr>(f: &[&str], i: usize) -> Result<T, String> {
            f[i].parse().map_err(|_| format!("column `{}` is `{}`, not a number", EpisodeRecord::HEADER[i], f[i]))
        }
        Ok(Self {
            run_id: u64::from_str_radix(f[0], 16)
                .map_err(|_| format!("column `run_id` is `{}`, not a run id", f[0]))?,
            trial: num(f, 1)?,
            episode: num(f, 2)?,
            slot: num(f, 3)?,
            pipeline: num(f, 4)?,
            steps: num(f, 5)?,
            decisions: num(f, 6)?,
            ret: num(f, 7)?,
            end_tick: num(f, 8)?,
            end_pose: [num(f, 9)?, num(f, 10)?, num(f, 11)?],
            max_feature: num(f, 12)?,
            outcome: match f[13] {
                "goal" => 0,
                "timeout" => 1,
                o => o.parse().map_err(|_| format!("column `outcome` is `{o}`: use goal or timeout"))?,
            },
            _pad: [0; 7],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(trial: u32, episode: u32) -> EpisodeRecord {
        EpisodeRecord {
            run_id: 0xabc,
            trial,
            episode,
            steps: 120,
            decisions: 9,
            ret: -131.5,
            end_tick: 4000,
            end_pose: [1.25, -0.1, std::f32::consts::PI],
            max_feature: 0.1 + 0.2,
            outcome: 1,
            ..Default::default()
        }
    }

    #[test]
    fn records_round_trip_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e.csv");
        let mut w = CsvWriter::append_rows::<EpisodeRecord>(&p).unwrap();
        let rows = [rec(0, 0), rec(0, 1), rec(3, 0)];
        for r in &rows {
            w.write(r).unwrap();
        }
        assert_eq!(read_rows::<EpisodeRecord>(&p).unwrap(), rows);
    }

    #[test]
    fn reopening_appends_and_cuts_a_torn_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e.csv");
        CsvWriter::append_rows::<EpisodeRecord>(&p).unwrap().write(&rec(0, 0)).unwrap();
        // A crash in the middle of a row.
        OpenOptions::new().append(true).open(&p).unwrap().write_all(b"0000000000000abc,0,1,0,0,12").unwrap();
        assert_eq!(read_rows::<EpisodeRecord>(&p).unwrap(), [rec(0, 0)]);
        CsvWriter::append_rows::<EpisodeRecord>(&p).unwrap().write(&rec(0, 1)).unwrap();
        assert_eq!(read_rows::<EpisodeRecord>(&p).unwrap(), [rec(0, 0), rec(0, 1)]);
    }

    #[test]
    fn a_foreign_header_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e.csv");
        std::fs::write(&p, "a,b\n1,2\n").unwrap();
        let err = CsvWriter::append_rows::<EpisodeRecord>(&p).err().unwrap().to_string();
        assert!(err.contains("another kind of run"), "{err}");
        assert!(read_rows::<EpisodeRecord>(&p).is_err());
    }

    #[test]
    fn quoting_survives_commas_and_quotes() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("q.csv");
        let mut w = CsvWriter::append(&p, &["a", "b"]).unwrap();
        w.write_raw(&["x,y".into(), "say \"hi\"".into()]).unwrap();
        assert_eq!(read_raw(&p, &["a", "b"]).unwrap(), vec![vec!["x,y".to_string(), "say \"hi\"".to_string()]]);
    }

    #[test]
    fn a_bad_field_names_its_line_and_column() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e.csv");
        CsvWriter::append_rows::<EpisodeRecord>(&p).unwrap().write(&rec(0, 0)).unwrap();
        let text = std::fs::read_to_string(&p).unwrap().replace(",120,", ",lots,");
        std::fs::write(&p, text).unwrap();
        let err = read_rows::<EpisodeRecord>(&p).unwrap_err().to_string();
        assert!(err.contains("line 2") && err.contains("`steps`"), "{err}");
    }
}
