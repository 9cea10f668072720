//! A trained network as a file.
//!
//! Layout (all integers little-endian):
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `SODAGNG\0` |
//! | 4 | format version ([`FORMAT_VERSION`]) |
//! | 4 | input dimension |
//! | 8 | body length in bytes |
//! | 8 | FNV-1a 64 checksum of the body |
//! | … | body: bincode 2 (standard config) of the parameters, prototypes, errors, edges with ages, counters |
//!
//! The header is checked before the body is decoded, so each way a file can be wrong has
//! its own [`ModelError`]. The body layout follows [`GngParams`]: a change to its fields
//! needs a new format version. Only [`codec`] knows bincode.

use crate::gng::{Counters, Gng};
use serde::{Deserialize, Serialize};
use soda_shared::config::GngParams;
use std::path::{Path, PathBuf};

/// The first eight bytes of every model file.
pub const MAGIC: [u8; 8] = *b"SODAGNG\0";
/// The format this build writes and reads.
pub const FORMAT_VERSION: u32 = 2;
const HEADER_LEN: usize = 8 + 4 + 4 + 8 + 8;
/// The largest body this build will decode (a 256-unit, 100 000-wide network fits).
pub const MAX_BODY: usize = 256 << 20;

/// Why a model file cannot be read or written. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("cannot read model {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("cannot write model {path}: {source}")]
    Write { path: PathBuf, source: std::io::Error },
    #[error(
        "model {path} is truncated: {found} bytes, {needed} needed; the copy or save was interrupted, save it again"
    )]
    Truncated { path: PathBuf, needed: u64, found: u64 },
    #[error("model {path} has {extra} bytes after its body: not a file this program wrote; save it again")]
    TrailingBytes { path: PathBuf, extra: u64 },
    #[error("{path} is not a SODA GNG model (it starts with {found:02x?}, not \"SODAGNG\\0\")")]
    BadMagic { path: PathBuf, found: Vec<u8> },
    #[error("model {path} has format version {found}, newer than this build's {supported}: update soda")]
    FutureVersion { path: PathBuf, found: u32, supported: u32 },
    #[error(
        "model {path} has format version {found}, older than this build's {supported} (version 2 added the GNG \
         parameter feature_width): babble the network again with this build"
    )]
    OldVersion { path: PathBuf, found: u32, supported: u32 },
    #[error("model {path} has format version {found}, which no build of soda wrote")]
    UnknownVersion { path: PathBuf, found: u32 },
    #[error("model {path} is corrupted: checksum {computed:016x} of the body, {stored:016x} in the header")]
    Checksum { path: PathBuf, stored: u64, computed: u64 },
    #[error("model {path} is for inputs of dimension {found}, {expected} expected: use a network trained on this data")]
    WrongDim { path: PathBuf, expected: usize, found: usize },
    #[error("model {path} declares a body of {len} bytes, more than the {max} allowed")]
    TooLarge { path: PathBuf, len: u64, max: u64 },
    #[error("model {path}: body does not decode ({message}); the file was written by a different build")]
    Decode { path: PathBuf, message: String },
    #[error("model {path}: {field} {problem}; fix: {fix}")]
    Inconsistent { path: PathBuf, field: String, problem: String, fix: String },
}

/// The body of a model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct ModelBody {
    pub params: GngParams,
    pub dim: u64,
    pub prototypes: Vec<f32>,
    pub errors: Vec<f64>,
    pub edges: Vec<(u32, u32, u32)>,
    pub signals: u64,
    pub steps: u64,
    pub since_insert: u64,
    pub removed: u64,
}

impl ModelBody {
    pub(crate) fn from_gng(g: &Gng) -> Self {
        let c = g.counters();
        ModelBody {
            params: g.params().clone(),
            dim: g.dim() as u64,
            prototypes: g.prototypes().to_vec(),
            errors: (0..g.units()).map(|i| g.error(i)).collect(),
            edges: g.edges().map(|(i, j, a)| (i as u32, j as u32, a)).collect(),
            signals: c.signals,
            steps: c.steps,
            since_insert: c.since_insert,
            removed: c.removed,
        }
    }
}

/// The bincode codec, kept in one place so another format can replace it.
pub(crate) mod codec {
    use super::{MAX_BODY, ModelBody};

    const CONFIG: bincode::config::Configuration<
        bincode::config::LittleEndian,
        bincode::config::Varint,
        bincode::config::Limit<MAX_BODY>,
    > = bincode::config::standard().with_limit::<MAX_BODY>();

    pub(crate) fn encode(body: &ModelBody) -> Result<Vec<u8>, String> {
        bincode::serde::encode_to_vec(body, CONFIG).map_err(|e| e.to_string())
    }

    /// Decodes a whole body; bytes left over are an error.
    pub fn decode(bytes: &[u8]) -> Result<ModelBody, String> {
        let (body, used) = bincode::serde::decode_from_slice(bytes, CONFIG).map_err(|e| e.to_string())?;
        if used != bytes.len() {
            return Err(format!("{} bytes left after the body", bytes.len() - used));
        }
        Ok(body)
    }
}

pub use soda_shared::file::fnv1a64;

/// Encodes a network as the bytes of a model file.
pub fn to_bytes(g: &Gng) -> Vec<u8> {
    let body = ModelBody::from_gng(g);
    // Encoding plain data into a Vec cannot fail short of the size limit, which a network of
    // at most 256 units of any sane width stays under.
    let body = codec::encode(&body).expect("GNG model body exceeds the encoder's size limit");
    let mut out = Vec::with_capacity(HEADER_LEN + body.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(g.dim() as u32).to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a64(&body).to_le_bytes());
    out.extend_from_slice(&body);
    out
}

/// Decodes a model file's bytes; `path` names the file in errors.
pub fn from_bytes(bytes: &[u8], path: &Path, expect_dim: Option<usize>) -> Result<Gng, ModelError> {
    let p = || path.to_owned();
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        // A short prefix of the magic is a truncated model, anything else a foreign file.
        if bytes.len() < MAGIC.len() && MAGIC.starts_with(bytes) {
            return Err(ModelError::Truncated { path: p(), needed: HEADER_LEN as u64, found: bytes.len() as u64 });
        }
        return Err(ModelError::BadMagic { path: p(), found: bytes[..bytes.len().min(8)].to_vec() });
    }
    if bytes.len() < HEADER_LEN {
        return Err(ModelError::Truncated { path: p(), needed: HEADER_LEN as u64, found: bytes.len() as u64 });
    }
    let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().unwrap());
    let version = u32_at(8);
    if version > FORMAT_VERSION {
        return Err(ModelError::FutureVersion { path: p(), found: version, supported: FORMAT_VERSION });
    }
    if version == 0 {
        return Err(ModelError::UnknownVersion { path: p(), found: version });
    }
    if version < FORMAT_VERSION {
        return Err(ModelError::OldVersion { path: p(), found: version, supported: FORMAT_VERSION });
    }
    let dim = u32_at(12) as usize;
    if let Some(expected) = expect_dim
        && expected != dim
    {
        return Err(ModelError::WrongDim { path: p(), expected, found: dim });
    }
    let len = u64_at(16);
    if len > MAX_BODY as u64 {
        return Err(ModelError::TooLarge { path: p(), len, max: MAX_BODY as u64 });
    }
    let have = (bytes.len() - HEADER_LEN) as u64;
    if have < len {
        return Err(ModelError::Truncated { path: p(), needed: HEADER_LEN as u64 + len, found: bytes.len() as u64 });
    }
    if have > len {
        return Err(ModelError::TrailingBytes { path: p(), extra: have - len });
    }
    let body = &bytes[HEADER_LEN..];
    let stored = u64_at(24);
    let computed = fnv1a64(body);
    if stored != computed {
        return Err(ModelError::Checksum { path: p(), stored, computed });
    }
    let b = codec::decode(body).map_err(|message| ModelError::Decode { path: p(), message })?;
    if b.dim != dim as u64 {
        return Err(ModelError::Inconsistent {
            path: p(),
            field: "dim".into(),
            problem: format!("is {} in the body and {dim} in the header", b.dim),
            fix: "save the network again".into(),
        });
    }
    let counters = Counters { signals: b.signals, steps: b.steps, since_insert: b.since_insert, removed: b.removed };
    Gng::from_parts(b.params, dim, b.prototypes, b.errors, &b.edges, counters).map_err(|i| ModelError::Inconsistent {
        path: p(),
        field: i.field,
        problem: i.problem,
        fix: i.fix,
    })
}

/// Saves `g` atomically: a temporary file in the same directory, fsync, rename, fsync of the
/// directory. A reader sees the old file or the new one, never half of one.
pub fn save_model(path: &Path, g: &Gng) -> Result<(), ModelError> {
    soda_shared::file::write_atomic(path, &to_bytes(g)).map_err(|(path, source)| ModelError::Write { path, source })
}

/// Loads a model file of any input dimension.
pub fn load_model(path: &Path) -> Result<Gng, ModelError> {
    let bytes = std::fs::read(path).map_err(|source| ModelError::Read { path: path.to_owned(), source })?;
    from_bytes(&bytes, path, None)
}

/// Loads a model file, refusing one trained on inputs of another dimension.
pub fn load_model_expecting(path: &Path, dim: usize) -> Result<Gng, ModelError> {
    let bytes = std::fs::read(path).map_err(|source| ModelError::Read { path: path.to_owned(), source })?;
    from_bytes(&bytes, path, Some(dim))
}

#[cfg(test)]
mod tests {
    use super::*;
    use soda_shared::config::{Decay, ErrorMeasure};

    fn trained(dim: usize) -> Gng {
        let params = GngParams {
            lambda: 20,
            error: ErrorMeasure::Plain,
            decay: Decay::Subtract { beta: 0.01 },
            error_threshold: Some(1e-9),
            ..GngParams::default()
        };
        let mut g = Gng::new(params, dim);
        for t in 0..700u32 {
            let x: Vec<f32> = (0..dim).map(|k| ((t * 31 + k as u32 * 17) % 53) as f32 / 7.0).collect();
            g.train_one(&x);
        }
        assert!(g.units() > 5 && g.edge_count() > 5);
        g
    }

    fn tmp() -> tempfile::TempDir {
        tempfile::tempdir().unwrap()
    }

    #[test]
    fn round_trip_is_exact() {
        let d = tmp();
        let path = d.path().join("net.gng");
        let g = trained(5);
        save_model(&path, &g).unwrap();
        let back = load_model(&path).unwrap();
        assert_eq!(back, g);
        assert_eq!(load_model_expecting(&path, 5).unwrap(), g);
        // Training continues identically from the loaded copy.
        let (mut a, mut b) = (g, back);
        for t in 0..300u32 {
            let x: Vec<f32> = (0..5).map(|k| ((t * 13 + k) % 11) as f32).collect();
            a.train_one(&x);
            b.train_one(&x);
        }
        assert_eq!(a, b);
        // No temporary file is left behind.
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }

    fn write(d: &tempfile::TempDir, bytes: &[u8]) -> PathBuf {
        let p = d.path().join("bad.gng");
        std::fs::write(&p, bytes).unwrap();
        p
    }

    #[test]
    fn each_kind_of_bad_file_has_its_own_error() {
        let d = tmp();
        let good = to_bytes(&trained(3));

        let p = write(&d, &good[..good.len() - 3]);
        let e = load_model(&p).unwrap_err();
        assert!(matches!(e, ModelError::Truncated { .. }), "{e}");
        assert!(e.to_string().contains("bad.gng"), "{e}");
        let p = write(&d, &good[..10]);
        assert!(matches!(load_model(&p), Err(ModelError::Truncated { .. })));
        let p = write(&d, &good[..4]);
        assert!(matches!(load_model(&p), Err(ModelError::Truncated { .. })));

        let mut c = good.clone();
        let last = c.len() - 1;
        c[last] ^= 0x40;
        let p = write(&d, &c);
        assert!(matches!(load_model(&p), Err(ModelError::Checksum { .. })));

        let p = write(&d, b"x,y\n1,2\n3,4\n5,6\n7,8\n9,10\n11,12\n");
        assert!(matches!(load_model(&p), Err(ModelError::BadMagic { .. })));
        let p = write(&d, b"");
        assert!(matches!(load_model(&p), Err(ModelError::Truncated { .. })));

        let mut f = good.clone();
        f[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
        let p = write(&d, &f);
        assert!(matches!(load_model(&p), Err(ModelError::FutureVersion { found: 3, supported: 2, .. })));
        f[8..12].copy_from_slice(&1u32.to_le_bytes());
        let p = write(&d, &f);
        let e = load_model(&p).unwrap_err();
        assert!(matches!(e, ModelError::OldVersion { found: 1, supported: 2, .. }), "{e}");
        assert!(e.to_string().contains("babble the network again"), "{e}");
        f[8..12].copy_from_slice(&0u32.to_le_bytes());
        let p = write(&d, &f);
        assert!(matches!(load_model(&p), Err(ModelError::UnknownVersion { .. })));

        let p = write(&d, &good);
        let e = load_model_expecting(&p, 180).unwrap_err();
        assert!(matches!(e, ModelError::WrongDim { expected: 180, found: 3, .. }), "{e}");

        let mut t = good.clone();
        t.push(0);
        let p = write(&d, &t);
        assert!(matches!(load_model(&p), Err(ModelError::TrailingBytes { extra: 1, .. })));

        let mut h = good.clone();
        h[16..24].copy_from_slice(&u64::MAX.to_le_bytes());
        let p = write(&d, &h);
        assert!(matches!(load_model(&p), Err(ModelError::TooLarge { .. })));

        // A consistent but absurdly wide network is refused before anything is allocated.
        let wide = ModelBody { dim: u32::MAX as u64, ..ModelBody::from_gng(&Gng::new(GngParams::default(), 3)) };
        let e = from_bytes(&with_body(&wide), Path::new("wide.gng"), None).unwrap_err();
        assert!(matches!(e, ModelError::Inconsistent { .. }), "{e}");

        // A header that disagrees with its body (the checksum covers the body only).
        let mut w = good.clone();
        w[12..16].copy_from_slice(&4u32.to_le_bytes());
        let p = write(&d, &w);
        assert!(matches!(load_model(&p), Err(ModelError::Inconsistent { .. })));

        let p = d.path().join("missing.gng");
        assert!(matches!(load_model(&p), Err(ModelError::Read { .. })));
    }

    fn with_body(body: &ModelBody) -> Vec<u8> {
        let b = codec::encode(body).unwrap();
        let mut out = Vec::new();
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(body.dim as u32).to_le_bytes());
        out.extend_from_slice(&(b.len() as u64).to_le_bytes());
        out.extend_from_slice(&fnv1a64(&b).to_le_bytes());
        out.extend_from_slice(&b);
        out
    }

    #[test]
    fn a_checksummed_but_impossible_network_is_refused() {
        let d = tmp();
        let ok = ModelBody {
            params: GngParams::default(),
            dim: 2,
            prototypes: vec![0.0, 0.0, 1.0, 1.0],
            errors: vec![0.0, 0.0],
            edges: vec![(0, 1, 0)],
            signals: 3,
            steps: 1,
            since_insert: 0,
            removed: 0,
        };
        assert!(load_model(&write(&d, &with_body(&ok))).is_ok());
        for bad in [
            ModelBody { edges: vec![(0, 2, 0)], ..ok.clone() },
            ModelBody { edges: vec![(1, 1, 0)], ..ok.clone() },
            ModelBody { edges: vec![(0, 1, 0), (1, 0, 3)], ..ok.clone() },
            ModelBody { prototypes: vec![0.0; 3], ..ok.clone() },
            ModelBody { prototypes: vec![0.0, f32::NAN, 1.0, 1.0], ..ok.clone() },
            ModelBody { params: GngParams { lambda: 0, ..GngParams::default() }, ..ok.clone() },
        ] {
            let e = load_model(&write(&d, &with_body(&bad))).unwrap_err();
            assert!(matches!(e, ModelError::Inconsistent { .. }), "{e}");
        }
        // Garbage that passes the checksum still fails cleanly.
        let mut g = with_body(&ok);
        g.truncate(HEADER_LEN);
        g.extend_from_slice(&[0xff; 5]);
        g[16..24].copy_from_slice(&5u64.to_le_bytes());
        let sum = fnv1a64(&[0xff; 5]);
        g[24..32].copy_from_slice(&sum.to_le_bytes());
        assert!(matches!(load_model(&write(&d, &g)), Err(ModelError::Decode { .. })));
    }

    #[test]
    fn fnv1a64_matches_the_published_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
