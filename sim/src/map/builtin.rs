//! The maps embedded in the library (`tmaze`, `aces`, `aces3`, `aces3-traced`), opening a map by
//! name or path, and the error for a name that is neither.

use super::{Map, native};
use crate::error::{At, MapError};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The maps embedded in the library.
pub const BUILTIN_NAMES: &[&str] = &["tmaze", "aces", "aces3", "aces3-traced"];
const TMAZE_TOML: &str = include_str!("../../../maps/tmaze.toml");
const ACES_TOML: &str = include_str!("../../../maps/aces.toml");
const ACES3_TOML: &str = include_str!("../../../maps/aces3.toml");
const ACES3_TRACED_TOML: &str = include_str!("../../../maps/aces3-traced.toml");
const ACES3_YAML: &str = include_str!("../../../maps/aces3.yaml");
const ACES3_PGM: &[u8] = include_bytes!("../../../maps/aces3.pgm");

/// The error for a map name that is neither built in nor a file (a `Syntax` error: the name is
/// what is wrong, and it has no line).
fn unknown_name(name: &str, is_dir: bool) -> MapError {
    let what =
        if is_dir { "a folder, neither a built-in map nor a map file" } else { "neither a built-in map nor a file" };
    let hint = closest_builtin(name).map_or("; fix:".to_owned(), |b| format!("; did you mean `{b}`? fix:"));
    MapError::Syntax {
        at: At::new(Path::new(name), None),
        message: format!(
            "{what}{hint} use a built-in map ({}) or the path of a map file (*.toml, or a map_server *.yaml or *.yml)",
            BUILTIN_NAMES.join(", ")
        ),
    }
}

/// The built-in name closest to `name`, if it is close: the same but for case, or at most 2 edits
/// (insertions, deletions, substitutions) away.
fn closest_builtin(name: &str) -> Option<&'static str> {
    let lower = name.to_lowercase();
    BUILTIN_NAMES
        .iter()
        .map(|b| (edit_distance(&lower, b), *b))
        .filter(|(d, _)| *d <= 2)
        .min_by_key(|(d, _)| *d)
        .map(|(_, b)| b)
}

/// Levenshtein distance, by characters.
pub(super) fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cost = usize::from(ca != *cb);
            let next = (row[j] + 1).min(row[j + 1] + 1).min(prev + cost);
            prev = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

impl Map {
    /// An embedded map: `tmaze` (the paper's Fig. 1), `aces` (an office floor after Fig. 8) or
    /// `aces3` (the real ACES building's third floor, a SLAM grid; see `maps/README.md`), or
    /// `aces3-traced` (the same grid, its walls traced within one cell).
    pub fn builtin(name: &str) -> Option<Map> {
        static CACHE: OnceLock<Vec<Map>> = OnceLock::new();
        let maps = CACHE.get_or_init(|| {
            let aces3 = native::GridFiles::Embedded { yaml: ACES3_YAML, image: ACES3_PGM };
            [
                ("tmaze", TMAZE_TOML, native::GridFiles::None),
                ("aces", ACES_TOML, native::GridFiles::None),
                ("aces3", ACES3_TOML, aces3),
                ("aces3-traced", ACES3_TRACED_TOML, aces3),
            ]
            .iter()
            .map(|&(n, text, files)| {
                let p = PathBuf::from(format!("builtin:{n}"));
                // The embedded maps are checked by this crate's tests.
                native::parse(text, &p, files).unwrap_or_else(|e| panic!("embedded map {n} is broken: {e}"))
            })
            .collect()
        });
        BUILTIN_NAMES.iter().position(|n| *n == name).map(|i| maps[i].clone())
    }

    /// A built-in map by name, else a map file by path. A name with no extension that is no
    /// file is taken for a mistyped built-in name: the error lists the built-in maps and names
    /// the closest one.
    pub fn open(name_or_path: &str) -> Result<Map, MapError> {
        if let Some(m) = Map::builtin(name_or_path) {
            return Ok(m);
        }
        let path = Path::new(name_or_path);
        if path.extension().is_none() && !path.is_file() {
            return Err(unknown_name(name_or_path, path.is_dir()));
        }
        Map::load(path)
    }
}

/// A file of a built-in map: its name in `maps/` and its bytes.
pub type File = (&'static str, &'static [u8]);

/// The files of built-in map `name` as they are in the repository's `maps/`, its native TOML
/// first, then (for a grid map) the grid's YAML and image; `None` for other names.
pub fn builtin_files(name: &str) -> Option<&'static [File]> {
    const TMAZE: &[File] = &[("tmaze.toml", TMAZE_TOML.as_bytes())];
    const ACES: &[File] = &[("aces.toml", ACES_TOML.as_bytes())];
    const ACES3: &[File] =
        &[("aces3.toml", ACES3_TOML.as_bytes()), ("aces3.yaml", ACES3_YAML.as_bytes()), ("aces3.pgm", ACES3_PGM)];
    const ACES3_TRACED: &[File] = &[
        ("aces3-traced.toml", ACES3_TRACED_TOML.as_bytes()),
        ("aces3.yaml", ACES3_YAML.as_bytes()),
        ("aces3.pgm", ACES3_PGM),
    ];
    match name {
        "tmaze" => Some(TMAZE),
        "aces" => Some(ACES),
        "aces3" => Some(ACES3),
        "aces3-traced" => Some(ACES3_TRACED),
        _ => None,
    }
}
