//! One navigation trial's learned options as a file (`.opt`).
//!
//! Layout (all integers little-endian), as the GNG model file's (`soda_perception::model`):
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `SODAOPT\0` |
//! | 4 | format version ([`FORMAT_VERSION`]) |
//! | 4 | units of the network the options learned on |
//! | 8 | body length in bytes |
//! | 8 | FNV-1a 64 checksum of the body |
//! | … | body: bincode 2 (standard config) of the body below |
//!
//! The body holds, for every `TF_ij` and `HC_i` that ever ran, its Sarsa(λ) Q table (rows
//! sorted by state) and its count of primitive steps (the `t` of its `ε_t`), and the Top-N
//! widths its states were made with. Nothing per episode is kept: no eligibility traces, no
//! running decision, no HC window (a trial's options are saved between episodes, where none
//! is in flight). Nor the parameters: options loaded from a file learn (or not) with the
//! loader's. The bytes depend only on the tables' content, so one trial's file is the same
//! on every run. A change of the body's fields needs a new format version.

use super::{PairOption, slot_unit, unit_slot};
use crate::actions::A0;
use crate::options::TopKey;
use serde::{Deserialize, Serialize};
use soda_shared::config::{HcConfig, TfConfig};
use soda_shared::file::fnv1a64;
use soda_shared::msg::MAX_UNITS;
use std::path::{Path, PathBuf};

/// The first eight bytes of every options file.
pub const MAGIC: [u8; 8] = *b"SODAOPT\0";
/// The format this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;
const HEADER_LEN: usize = 8 + 4 + 4 + 8 + 8;
/// The largest body this build will decode.
pub const MAX_BODY: usize = 256 << 20;

/// Why an options file cannot be read, written or used. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum OptionsFileError {
    #[error("cannot read options {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("cannot write options {path}: {source}")]
    Write { path: PathBuf, source: std::io::Error },
    #[error(
        "options {path} is truncated: {found} bytes, {needed} needed; the copy or save was interrupted, save it again"
    )]
    Truncated { path: PathBuf, needed: u64, found: u64 },
    #[error("options {path} has {extra} bytes after its body: not a file this program wrote; save it again")]
    TrailingBytes { path: PathBuf, extra: u64 },
    #[error("{path} is not a SODA options file (it starts with {found:02x?}, not \"SODAOPT\\0\")")]
    BadMagic { path: PathBuf, found: Vec<u8> },
    #[error("options {path} has format version {found}, newer than this build's {supported}: update soda")]
    FutureVersion { path: PathBuf, found: u32, supported: u32 },
    #[error("options {path} has format version {found}, which no build of soda wrote")]
    UnknownVersion { path: PathBuf, found: u32 },
    #[error("options {path} is corrupted: checksum {computed:016x} of the body, {stored:016x} in the header")]
    Checksum { path: PathBuf, stored: u64, computed: u64 },
    #[error("options {path} declares a body of {len} bytes, more than the {max} allowed")]
    TooLarge { path: PathBuf, len: u64, max: u64 },
    #[error("options {path}: body does not decode ({message}); the file was written by a different build")]
    Decode { path: PathBuf, message: String },
    #[error(
        "options {path} were learned on a network of {found} units, this one has {expected}: use the network the \
         options were learned on (the run's gng/gng-<k>.gng)"
    )]
    WrongUnits { path: PathBuf, expected: usize, found: usize },
    #[error("options {path}: {field} {problem}; fix: {fix}")]
    Inconsistent { path: PathBuf, field: String, problem: String, fix: String },
}

/// One option's learner: its ε clock and its Q rows, sorted by state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct LearnerBody {
    steps: u64,
    rows: Vec<(TopKey, Vec<f64>)>,
}

/// The body of an options file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct OptionsBody {
    units: u32,
    tf_top_n: u32,
    hc_top_n: u32,
    /// `(i, unit_slot(j), TF_ij)` for every TF option that ran, in that order.
    tf: Vec<(u8, u16, LearnerBody)>,
    /// `(unit_slot(i), HC_i)` for every HC option that ran, in that order.
    hc: Vec<(u16, LearnerBody)>,
}

fn learner_body(l: &crate::sarsa::Sarsa<TopKey>) -> Option<LearnerBody> {
    (l.states() > 0 || l.steps() > 0).then(|| LearnerBody {
        steps: l.steps(),
        rows: l.sorted_table().into_iter().map(|(s, q)| (s, q.to_vec())).collect(),
    })
}

impl OptionsBody {
    fn from_pair(p: &PairOption, units: usize) -> Self {
        let mut tf = Vec::new();
        for slot in 0..=MAX_UNITS {
            for i in 0..A0.len() {
                if let Some(b) = learner_body(p.tf_option(i, slot_unit(slot)).learner()) {
                    tf.push((i as u8, slot as u16, b));
                }
            }
        }
        let hc = (0..=MAX_UNITS)
            .filter_map(|slot| learner_body(p.hill_climb(slot_unit(slot)).learner()).map(|b| (slot as u16, b)))
            .collect();
        OptionsBody {
            units: units as u32,
            tf_top_n: p.tf_option.options[0].top_n() as u32,
            hc_top_n: p.hill_climb[0].top_n() as u32,
            tf,
            hc,
        }
    }
}

mod codec {
    use super::{MAX_BODY, OptionsBody};

    const CONFIG: bincode::config::Configuration<
        bincode::config::LittleEndian,
        bincode::config::Varint,
        bincode::config::Limit<MAX_BODY>,
    > = bincode::config::standard().with_limit::<MAX_BODY>();

    pub(super) fn encode(body: &OptionsBody) -> Result<Vec<u8>, String> {
        bincode::serde::encode_to_vec(body, CONFIG).map_err(|e| e.to_string())
    }

    /// Decodes a whole body; bytes left over are an error.
    pub(super) fn decode(bytes: &[u8]) -> Result<OptionsBody, String> {
        let (body, used) = bincode::serde::decode_from_slice(bytes, CONFIG).map_err(|e| e.to_string())?;
        if used != bytes.len() {
            return Err(format!("{} bytes left after the body", bytes.len() - used));
        }
        Ok(body)
    }
}

/// Options read from a file, to start a [`PairOption`] from ([`SavedOptions::pair`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SavedOptions {
    path: PathBuf,
    body: OptionsBody,
}

impl SavedOptions {
    /// The file they were read from.
    pub fn path(&self) -> &Path {
        &self.path
    }
    /// The units of the network they learned on.
    pub fn units(&self) -> usize {
        self.body.units as usize
    }
    /// `(TF options, HC options)` that had run when they were saved.
    pub fn learned(&self) -> (usize, usize) {
        (self.body.tf.len(), self.body.hc.len())
    }

    /// A pair built from `tf` and `hc` (the parameters it learns with from now on) whose
    /// options hold the saved tables and ε clocks. Refused if `tf.top_n` or `hc.top_n` is
    /// not the one the options' states were made with.
    pub fn pair(&self, tf: &TfConfig, hc: &HcConfig) -> Result<PairOption, OptionsFileError> {
        let b = &self.body;
        let bad = |field: &str, problem: String, fix: String| OptionsFileError::Inconsistent {
            path: self.path.clone(),
            field: field.into(),
            problem,
            fix,
        };
        for (field, file, cfg) in [("tf.top_n", b.tf_top_n, tf.top_n), ("hc.top_n", b.hc_top_n, hc.top_n)] {
            if file as usize != cfg {
                return Err(bad(
                    field,
                    format!("is {cfg} here; the options' states were made with {file}"),
                    format!("set agent.{field}={file}"),
                ));
            }
        }
        let mut p = PairOption::new(tf, hc);
        let width = |what: String, n: usize| {
            bad(&what, format!("has a Q row of {n} actions"), "save the options again with this build".into())
        };
        for (i, slot, l) in &b.tf {
            if *i as usize >= A0.len() || *slot as usize > MAX_UNITS {
                return Err(bad("tf", format!("names TF_{i},{slot}, which no network has"), "save it again".into()));
            }
            p.tf_option
                .get_mut(*i as usize, slot_unit(*slot as usize))
                .learner_mut()
                .restore(l.steps, &l.rows)
                .map_err(|n| width(format!("TF_{i},{slot}"), n))?;
        }
        for (slot, l) in &b.hc {
            if *slot as usize > MAX_UNITS {
                return Err(bad("hc", format!("names HC_{slot}, which no network has"), "save it again".into()));
            }
            p.hill_climb[*slot as usize]
                .learner_mut()
                .restore(l.steps, &l.rows)
                .map_err(|n| width(format!("HC_{slot}"), n))?;
        }
        debug_assert_eq!(unit_slot(slot_unit(MAX_UNITS)), MAX_UNITS);
        Ok(p)
    }
}

/// Encodes `p`'s options, learned on a network of `units` units, as the bytes of a file.
pub fn to_bytes(p: &PairOption, units: usize) -> Vec<u8> {
    // Plain data into a Vec fails only past the size limit, which 1028 tables stay far under.
    let body = codec::encode(&OptionsBody::from_pair(p, units)).expect("options body exceeds the encoder's limit");
    let mut out = Vec::with_capacity(HEADER_LEN + body.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(units as u32).to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a64(&body).to_le_bytes());
    out.extend_from_slice(&body);
    out
}

/// Decodes an options file's bytes; `path` names the file in errors. With `expect_units`,
/// options learned on a network of another size are refused.
pub fn from_bytes(bytes: &[u8], path: &Path, expect_units: Option<usize>) -> Result<SavedOptions, OptionsFileError> {
    let p = || path.to_owned();
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        if bytes.len() < MAGIC.len() && MAGIC.starts_with(bytes) {
            return Err(OptionsFileError::Truncated {
                path: p(),
                needed: HEADER_LEN as u64,
                found: bytes.len() as u64,
            });
        }
        return Err(OptionsFileError::BadMagic { path: p(), found: bytes[..bytes.len().min(8)].to_vec() });
    }
    if bytes.len() < HEADER_LEN {
        return Err(OptionsFileError::Truncated { path: p(), needed: HEADER_LEN as u64, found: bytes.len() as u64 });
    }
    let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().unwrap());
    let version = u32_at(8);
    if version > FORMAT_VERSION {
        return Err(OptionsFileError::FutureVersion { path: p(), found: version, supported: FORMAT_VERSION });
    }
    if version < FORMAT_VERSION {
        return Err(OptionsFileError::UnknownVersion { path: p(), found: version });
    }
    let units = u32_at(12) as usize;
    if let Some(expected) = expect_units
        && expected != units
    {
        return Err(OptionsFileError::WrongUnits { path: p(), expected, found: units });
    }
    let len = u64_at(16);
    if len > MAX_BODY as u64 {
        return Err(OptionsFileError::TooLarge { path: p(), len, max: MAX_BODY as u64 });
    }
    let have = (bytes.len() - HEADER_LEN) as u64;
    if have < len {
        return Err(OptionsFileError::Truncated {
            path: p(),
            needed: HEADER_LEN as u64 + len,
            found: bytes.len() as u64,
        });
    }
    if have > len {
        return Err(OptionsFileError::TrailingBytes { path: p(), extra: have - len });
    }
    let body = &bytes[HEADER_LEN..];
    let (stored, computed) = (u64_at(24), fnv1a64(body));
    if stored != computed {
        return Err(OptionsFileError::Checksum { path: p(), stored, computed });
    }
    let body = codec::decode(body).map_err(|message| OptionsFileError::Decode { path: p(), message })?;
    if body.units as usize != units {
        return Err(OptionsFileError::Inconsistent {
            path: p(),
            field: "units".into(),
            problem: format!("is {} in the body and {units} in the header", body.units),
            fix: "save the options again".into(),
        });
    }
    Ok(SavedOptions { path: p(), body })
}

/// Saves `p`'s options, learned on a network of `units` units, atomically (see
/// `soda_shared::file::write_atomic`).
pub fn save_options(path: &Path, p: &PairOption, units: usize) -> Result<(), OptionsFileError> {
    soda_shared::file::write_atomic(path, &to_bytes(p, units))
        .map_err(|(path, source)| OptionsFileError::Write { path, source })
}

/// Loads an options file; with `expect_units`, refuses options of a network of another size.
pub fn load_options(path: &Path, expect_units: Option<usize>) -> Result<SavedOptions, OptionsFileError> {
    let bytes = std::fs::read(path).map_err(|source| OptionsFileError::Read { path: path.to_owned(), source })?;
    from_bytes(&bytes, path, expect_units)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skill::Skill;
    use soda_shared::msg::FeatureFrame;
    use soda_shared::seed::{Purpose, stream};

    fn frame(acts: &[f32]) -> FeatureFrame {
        crate::test_frames::from_activations(acts)
    }

    /// A pair whose options ran: several TF and HC options with tables and ε clocks.
    fn trained() -> PairOption {
        let (tf, hc) = (TfConfig::default(), HcConfig { c_w: 2, ..HcConfig::default() });
        let mut p = PairOption::new(&tf, &hc);
        let mut rng = stream(4, 0, Purpose::Agent);
        let mut s = 7u64;
        for round in 0..60 {
            p.select(round % 4);
            let mut acts = [0.1f32; 6];
            acts[round % 6] = 0.9;
            p.start(&frame(&acts), &mut rng);
            for _ in 0..12 {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                acts[(s >> 33) as usize % 6] += 0.3;
                if p.step(&frame(&acts), &mut rng).is_none() {
                    break;
                }
            }
            p.interrupt(&frame(&acts), &mut rng);
        }
        p
    }

    fn path() -> &'static Path {
        Path::new("trial-3.opt")
    }

    /// Every learner's ε clock and rows, in slot order.
    type Tables = Vec<(u64, Vec<(TopKey, Vec<f64>)>)>;

    fn tables(p: &PairOption) -> Tables {
        let mut out = vec![];
        for slot in 0..=MAX_UNITS {
            let u = slot_unit(slot);
            let ls = (0..4).map(|i| p.tf_option(i, u).learner()).chain([p.hill_climb(u).learner()]);
            for l in ls {
                out.push((l.steps(), l.sorted_table().into_iter().map(|(s, q)| (s, q.to_vec())).collect()));
            }
        }
        out
    }

    #[test]
    fn a_round_trip_is_exact_and_the_bytes_depend_only_on_the_tables() {
        let p = trained();
        let bytes = to_bytes(&p, 6);
        let saved = from_bytes(&bytes, path(), Some(6)).unwrap();
        assert_eq!(saved.units(), 6);
        let (tf, hc) = saved.learned();
        assert!(tf > 3 && hc > 1, "options ran: {tf} TF, {hc} HC");
        let back = saved.pair(&TfConfig::default(), &HcConfig { c_w: 2, ..HcConfig::default() }).unwrap();
        assert_eq!(tables(&back), tables(&p));
        assert_eq!(to_bytes(&back, 6), bytes, "restored rows in another arena order give the same bytes");
        assert_eq!(to_bytes(&trained(), 6), bytes);
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("trial-0.opt");
        save_options(&f, &p, 6).unwrap();
        assert_eq!(std::fs::read(&f).unwrap(), bytes);
        assert_eq!(
            tables(&load_options(&f, None).unwrap().pair(&TfConfig::default(), &HcConfig::default()).unwrap()),
            tables(&p)
        );
    }

    #[test]
    fn restored_options_go_on_as_the_originals() {
        let hc = HcConfig { c_w: 2, ..HcConfig::default() };
        let mut a = trained();
        let mut b = from_bytes(&to_bytes(&a, 6), path(), None).unwrap().pair(&TfConfig::default(), &hc).unwrap();
        let (mut ra, mut rb) = (stream(9, 1, Purpose::Agent), stream(9, 1, Purpose::Agent));
        for round in 0..20 {
            let mut acts = [0.2f32; 6];
            acts[(round * 5) % 6] = 0.8;
            a.select(round % 4);
            b.select(round % 4);
            assert_eq!(a.start(&frame(&acts), &mut ra), b.start(&frame(&acts), &mut rb));
            for k in 0..8 {
                acts[k % 6] += 0.25;
                assert_eq!(a.step(&frame(&acts), &mut ra), b.step(&frame(&acts), &mut rb));
            }
            a.interrupt(&frame(&acts), &mut ra);
            b.interrupt(&frame(&acts), &mut rb);
        }
        assert_eq!(tables(&a), tables(&b));
    }

    fn err(bytes: &[u8]) -> String {
        from_bytes(bytes, path(), Some(6)).unwrap_err().to_string()
    }

    #[test]
    fn each_way_a_file_is_wrong_is_refused_with_its_message() {
        let good = to_bytes(&trained(), 6);
        let e = err(&good[..good.len() - 3]);
        assert!(e.contains("trial-3.opt is truncated") && e.contains("save it again"), "{e}");
        assert!(err(&good[..5]).contains("truncated"));
        let e = err(b"SODAGNG\0 and then some bytes of a network");
        assert!(e.contains("trial-3.opt is not a SODA options file"), "{e}");
        let mut v = good.clone();
        v[8..12].copy_from_slice(&2u32.to_le_bytes());
        let e = err(&v);
        assert!(e.contains("format version 2, newer than this build's 1: update soda"), "{e}");
        v[8..12].copy_from_slice(&0u32.to_le_bytes());
        assert!(err(&v).contains("format version 0, which no build of soda wrote"));
        let mut v = good.clone();
        *v.last_mut().unwrap() ^= 1;
        let e = err(&v);
        assert!(e.contains("trial-3.opt is corrupted: checksum"), "{e}");
        let mut v = good.clone();
        v.push(0);
        assert!(err(&v).contains("1 bytes after its body"));
        let e = from_bytes(&good, path(), Some(35)).unwrap_err().to_string();
        assert!(e.contains("network of 6 units, this one has 35") && e.contains("gng/gng-<k>.gng"), "{e}");
        let saved = from_bytes(&good, path(), None).unwrap();
        let e = saved.pair(&TfConfig { top_n: 2, ..TfConfig::default() }, &HcConfig::default()).unwrap_err();
        assert!(e.to_string().contains("set agent.tf.top_n="), "{e}");
        let e = load_options(Path::new("/nonexistent/x.opt"), None).unwrap_err().to_string();
        assert!(e.contains("cannot read options /nonexistent/x.opt"), "{e}");
    }
}
