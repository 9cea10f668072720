//! A babbling walk's laser scans, or their features through a frozen network, written as a
//! table: to hold the GNG against another implementation on the same laser data.
//!
//! The walk is `soda babble`'s, in this process through [`Slots::run`]: one robot (trial 0) of
//! run seed `seed` walks `steps` primitive steps, so the table has `steps + 1` rows, row t
//! being tick t (the first scan is at the start pose, before any step). [`export_scans`]
//! trains a GNG on the scans as babbling does (so a walk over TF options walks as it would
//! there); the table holds the scans, whatever the network learns. [`export_features`]
//! serves a frozen network instead, so only the primitive walk (which ignores the features)
//! is `soda babble`'s walk there.
//!
//! Columns, every value an `f32` (what the messages carry):
//!
//! - scans: `r0 … r179`, the 180 ranges in metres (beam 0 at −90°, beam 179 at +90°);
//! - features: `winner`, `top1 … topK` (the K = min(units, 8) nearest units, nearest first),
//!   `f0 … f<units−1>` (each unit's activation, §3.1); a missing unit is −1;
//! - with the pose: `x`, `y` (metres) and `theta` (radians) at the end.
//!
//! The file's extension decides its format: `.csv` (a header line, then one line per row,
//! each number in the shortest form that reads back to the same `f32`), or `.npy` (NumPy
//! format 1.0: little-endian `<f4`, C order, shape `(rows, columns)`). The table is written
//! to a temporary file beside the target and renamed onto it once complete, so an error leaves
//! no partial file. The same walk, network and flags give the same bytes.

use crate::run::{RunError, SlotSpec, Slots, TickState, Watch};
use soda_agent::{AgentKind, BabbleKind};
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::{BEAMS, MAX_TOP_N, NO_UNIT};
use soda_sim::Map;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Why a table could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("{path}: the extension decides the format: use .csv (text with a header) or .npy (NumPy)")]
    Format { path: PathBuf },
    #[error("--steps 0: the walk needs at least 1 step")]
    NoSteps,
    #[error("cannot write {path}: the folder {folder} does not exist")]
    NoFolder { path: PathBuf, folder: PathBuf },
    #[error("cannot write {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("gng.{field} {problem}; fix: {fix}")]
    Gng { field: String, problem: String, fix: String },
    #[error("the walk gave {got} rows, not the {expected} its {steps} steps make")]
    Rows { got: u64, expected: u64, steps: u64 },
    #[error(transparent)]
    Run(#[from] RunError),
}

/// A table's file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Csv,
    Npy,
}

impl Format {
    /// The format of `path`, by its extension (`.csv` or `.npy`, any case).
    pub fn of(path: &Path) -> Result<Format, ExportError> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("csv") => Ok(Format::Csv),
            Some("npy") => Ok(Format::Npy),
            _ => Err(ExportError::Format { path: path.to_owned() }),
        }
    }
}

/// The walk to export: `soda babble`'s for one robot.
#[derive(Debug, Clone)]
pub struct Walk {
    pub map: Arc<Map>,
    pub sim: SimConfig,
    /// Run as a babbling walk of `steps` steps (`spec::babble_walk`).
    pub agent: AgentConfig,
    pub kind: BabbleKind,
    /// The run seed (trial 0's streams).
    pub seed: u64,
    /// Primitive steps; the table has `steps + 1` rows.
    pub steps: u64,
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Exported {
    pub path: PathBuf,
    pub format: Format,
    pub rows: u64,
    /// The column names, in order.
    pub columns: Vec<String>,
}

/// Writes every scan of `walk` (with the pose, if asked) to `out`; the walk's GNG trains with
/// `gng` as in babbling.
pub fn export_scans(walk: &Walk, gng: GngParams, with_pose: bool, out: &Path) -> Result<Exported, ExportError> {
    let perception = PerceptionSlot::try_train(gng).map_err(|i| ExportError::Gng {
        field: i.field,
        problem: i.problem,
        fix: i.fix,
    })?;
    let mut columns: Vec<String> = (0..BEAMS).map(|b| format!("r{b}")).collect();
    pose_columns(&mut columns, with_pose);
    export(walk, perception, columns, out, move |st, row| {
        row.extend_from_slice(&st.scans[0].ranges);
        pose(st, row, with_pose);
    })
}

/// Writes, for every tick of `walk`, the winner, the Top-K and every unit's activation
/// through the frozen `network` (with the pose, if asked) to `out`.
pub fn export_features(walk: &Walk, network: FeatureMap, with_pose: bool, out: &Path) -> Result<Exported, ExportError> {
    let units = network.units();
    let k = units.min(MAX_TOP_N);
    let mut columns = vec!["winner".to_owned()];
    columns.extend((1..=k).map(|i| format!("top{i}")));
    columns.extend((0..units).map(|i| format!("f{i}")));
    pose_columns(&mut columns, with_pose);
    let unit = |u: u16| if u == NO_UNIT { -1.0 } else { f32::from(u) };
    export(walk, PerceptionSlot::serve(network), columns, out, move |st, row| {
        let f = &st.features[0];
        row.push(unit(f.winner));
        row.extend(f.top_n[..k].iter().map(|&u| unit(u)));
        row.extend_from_slice(&f.activations[..units]);
        pose(st, row, with_pose);
    })
}

fn pose_columns(columns: &mut Vec<String>, with_pose: bool) {
    if with_pose {
        columns.extend(["x", "y", "theta"].map(String::from));
    }
}

fn pose(st: &TickState<'_>, row: &mut Vec<f32>, with_pose: bool) {
    if with_pose {
        let p = &st.poses[0];
        row.extend([p.x as f32, p.y as f32, p.theta as f32]);
    }
}

/// Runs the walk with `perception`, writing `fill`'s row of every tick to a temporary file,
/// renamed onto `out` once complete.
fn export(
    walk: &Walk,
    perception: PerceptionSlot,
    columns: Vec<String>,
    out: &Path,
    fill: impl Fn(&TickState<'_>, &mut Vec<f32>),
) -> Result<Exported, ExportError> {
    let format = Format::of(out)?;
    if walk.steps == 0 {
        return Err(ExportError::NoSteps);
    }
    let expected = walk.steps.checked_add(1).ok_or(ExportError::NoSteps)?;
    let folder = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    };
    if !folder.is_dir() {
        return Err(ExportError::NoFolder { path: out.to_owned(), folder });
    }
    let agent = crate::spec::babble_walk(&walk.agent, walk.steps);
    let slot = SlotSpec { trial: 0, kind: AgentKind::Babble(walk.kind), perception };
    let mut slots = Slots::new(walk.map.clone(), &walk.sim, &agent, 0, walk.seed, vec![slot], 1)?;

    let tmp = TempFile::create(out)?;
    let io = |source| ExportError::Io { path: tmp.path.clone(), source };
    let mut sink =
        Sink::new(format, BufWriter::new(tmp.file.try_clone().map_err(io)?), &columns, expected).map_err(io)?;
    let mut rec = Recorder { sink: &mut sink, fill, row: Vec::with_capacity(columns.len()), rows: 0, error: None };
    slots.run(&mut rec);
    let (rows, error) = (rec.rows, rec.error.take());
    if let Some(e) = error {
        return Err(io(e));
    }
    if rows != expected {
        return Err(ExportError::Rows { got: rows, expected, steps: walk.steps });
    }
    sink.finish().map_err(io)?;
    tmp.persist(out)?;
    Ok(Exported { path: out.to_owned(), format, rows, columns })
}

/// Watches every tick: one row each.
struct Recorder<'s, F> {
    sink: &'s mut Sink,
    fill: F,
    row: Vec<f32>,
    rows: u64,
    error: Option<std::io::Error>,
}

impl<F: Fn(&TickState<'_>, &mut Vec<f32>)> Watch for Recorder<'_, F> {
    fn tick(&mut self, st: &TickState<'_>) {
        if self.error.is_some() {
            return;
        }
        self.row.clear();
        (self.fill)(st, &mut self.row);
        match self.sink.row(&self.row) {
            Ok(()) => self.rows += 1,
            Err(e) => self.error = Some(e),
        }
    }
}

/// Where rows go, in the file's format.
enum Sink {
    Csv { w: BufWriter<File>, line: String },
    Npy { w: BufWriter<File>, bytes: Vec<u8> },
}

impl Sink {
    fn new(format: Format, mut w: BufWriter<File>, columns: &[String], rows: u64) -> std::io::Result<Sink> {
        Ok(match format {
            Format::Csv => {
                writeln!(w, "{}", columns.join(","))?;
                Sink::Csv { w, line: String::new() }
            }
            Format::Npy => {
                w.write_all(&npy_header(rows, columns.len())?)?;
                Sink::Npy { w, bytes: Vec::new() }
            }
        })
    }

    fn row(&mut self, values: &[f32]) -> std::io::Result<()> {
        use std::fmt::Write as _;
        match self {
            Sink::Csv { w, line } => {
                line.clear();
                for (i, v) in values.iter().enumerate() {
                    if i > 0 {
                        line.push(',');
                    }
                    // `{}` of an f32: the shortest text that parses back to the same bits.
                    let _ = write!(line, "{v}");
                }
                line.push('\n');
                w.write_all(line.as_bytes())
            }
            Sink::Npy { w, bytes } => {
                bytes.clear();
                bytes.extend(values.iter().flat_map(|v| v.to_le_bytes()));
                w.write_all(bytes)
            }
        }
    }

    fn finish(self) -> std::io::Result<()> {
        let w = match self {
            Sink::Csv { w, .. } | Sink::Npy { w, .. } => w,
        };
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()
    }
}

/// The header of a NumPy format 1.0 file of a C-order `rows × columns` array of little-endian
/// `f32`: magic, version, header length, the header dictionary padded with spaces and ended by
/// a newline so that the data start at a multiple of 64 bytes.
pub(crate) fn npy_header(rows: u64, columns: usize) -> std::io::Result<Vec<u8>> {
    let dict = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({rows}, {columns}), }}");
    let unpadded = 6 + 2 + 2 + dict.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    let len = u16::try_from(dict.len() + pad + 1)
        .map_err(|_| std::io::Error::other("the .npy header does not fit format 1.0"))?;
    let mut h = Vec::with_capacity(unpadded + pad);
    h.extend_from_slice(b"\x93NUMPY\x01\x00");
    h.extend_from_slice(&len.to_le_bytes());
    h.extend_from_slice(dict.as_bytes());
    h.resize(h.len() + pad, b' ');
    h.push(b'\n');
    Ok(h)
}

/// A temporary file beside the target; removed unless persisted.
struct TempFile {
    path: PathBuf,
    file: File,
    kept: bool,
}

impl TempFile {
    fn create(target: &Path) -> Result<TempFile, ExportError> {
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let path = target.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
        let file = File::create(&path).map_err(|source| ExportError::Io { path: path.clone(), source })?;
        Ok(TempFile { path, file, kept: false })
    }

    fn persist(mut self, target: &Path) -> Result<(), ExportError> {
        std::fs::rename(&self.path, target).map_err(|source| ExportError::Io { path: target.to_owned(), source })?;
        self.kept = true;
        Ok(())
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.kept {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk(steps: u64) -> Walk {
        Walk {
            map: Arc::new(Map::open("tmaze").unwrap()),
            sim: SimConfig::default(),
            agent: AgentConfig::default(),
            kind: BabbleKind::Primitive,
            seed: 4,
            steps,
        }
    }

    #[test]
    fn the_npy_header_is_format_1_0_and_aligned_to_64() {
        for (rows, cols) in [(1u64, 1usize), (301, 183), (123_456_789, 180)] {
            let h = npy_header(rows, cols).unwrap();
            assert_eq!(&h[..8], b"\x93NUMPY\x01\x00");
            assert_eq!(h.len() % 64, 0);
            assert_eq!(u16::from_le_bytes([h[8], h[9]]) as usize, h.len() - 10);
            assert_eq!(*h.last().unwrap(), b'\n');
            let text = std::str::from_utf8(&h[10..]).unwrap();
            assert!(
                text.starts_with(&format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({rows}, {cols}), }}")),
                "{text}"
            );
        }
    }

    #[test]
    fn formats_go_by_the_extension() {
        assert_eq!(Format::of(Path::new("a/b.csv")).unwrap(), Format::Csv);
        assert_eq!(Format::of(Path::new("b.NPY")).unwrap(), Format::Npy);
        for bad in ["b.txt", "b", "b.csv.gz"] {
            assert!(matches!(Format::of(Path::new(bad)), Err(ExportError::Format { .. })), "{bad}");
        }
    }

    /// The scans as `soda_runner::babble` sees them: the reference walk, its GNG training.
    fn reference_scans(w: &Walk) -> Vec<[f32; BEAMS]> {
        struct Scans(Vec<[f32; BEAMS]>);
        impl Watch for Scans {
            fn tick(&mut self, st: &TickState<'_>) {
                self.0.push(st.scans[0].ranges);
            }
        }
        let agent = crate::spec::babble_walk(&w.agent, w.steps);
        let slot = SlotSpec {
            trial: 0,
            kind: AgentKind::Babble(w.kind),
            perception: PerceptionSlot::train(GngParams::soda_laser()),
        };
        let mut s = Slots::new(w.map.clone(), &w.sim, &agent, 7, w.seed, vec![slot], 1).unwrap();
        let mut scans = Scans(Vec::new());
        s.run(&mut scans);
        scans.0
    }

    #[test]
    fn scans_are_the_babbling_walks_and_features_follow_them() {
        let dir = tempfile::tempdir().unwrap();
        let w = walk(60);
        let out = dir.path().join("s.npy");
        let e = export_scans(&w, GngParams::soda_laser(), true, &out).unwrap();
        assert_eq!((e.rows, e.columns.len(), e.format), (61, BEAMS + 3, Format::Npy));
        let bytes = std::fs::read(&out).unwrap();
        let h = npy_header(61, BEAMS + 3).unwrap();
        assert_eq!(&bytes[..h.len()], &h[..]);
        let data: Vec<f32> =
            bytes[h.len()..].chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
        assert_eq!(data.len(), 61 * (BEAMS + 3));
        let reference = reference_scans(&w);
        assert_eq!(reference.len(), 61);
        for (t, r) in reference.iter().enumerate() {
            assert_eq!(&data[t * (BEAMS + 3)..t * (BEAMS + 3) + BEAMS], &r[..], "tick {t}");
        }
        // The first pose is the map's start.
        assert_eq!(data[BEAMS], w.map.start.x as f32);

        // Features: the same walk's scans through a frozen network.
        let net = FeatureMap::new(reference[..3].concat(), BEAMS, 2.0).unwrap();
        let csv = dir.path().join("f.csv");
        let e = export_features(&w, net.clone(), false, &csv).unwrap();
        assert_eq!(e.columns[..5], ["winner", "top1", "top2", "top3", "f0"].map(String::from));
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), "winner,top1,top2,top3,f0,f1,f2");
        for (t, line) in lines.enumerate() {
            let got: Vec<f32> = line.split(',').map(|v| v.parse().unwrap()).collect();
            let mut f = soda_shared::msg::FeatureFrame::default();
            net.compute(&reference[t], &mut f);
            let want: Vec<f32> = std::iter::once(f32::from(f.winner))
                .chain(f.top_n[..3].iter().map(|&u| f32::from(u)))
                .chain(f.activations[..3].iter().copied())
                .collect();
            assert_eq!(got, want, "tick {t}");
        }
        assert_eq!(text.lines().count(), 62);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2, "no temporary file left");
    }

    #[test]
    fn errors_leave_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("s.csv");
        assert!(matches!(export_scans(&walk(0), GngParams::soda_laser(), false, &out), Err(ExportError::NoSteps)));
        let bad = GngParams { lambda: 0, ..GngParams::soda_laser() };
        assert!(export_scans(&walk(5), bad, false, &out).unwrap_err().to_string().contains("gng.lambda"));
        let missing = dir.path().join("no/s.csv");
        assert!(matches!(
            export_scans(&walk(5), GngParams::soda_laser(), false, &missing),
            Err(ExportError::NoFolder { .. })
        ));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
