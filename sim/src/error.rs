//! What can go wrong loading a map or building a world. Every message names the file (and
//! line, or field) and says how to fix it.

use std::fmt;
use std::path::{Path, PathBuf};

/// Where in a map file a problem is: the file and, when known, the line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct At {
    pub path: PathBuf,
    pub line: Option<usize>,
}

impl At {
    pub fn new(path: &Path, line: Option<usize>) -> Self {
        Self { path: path.to_owned(), line }
    }
}

impl fmt::Display for At {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{l}", self.path.display()),
            None => write!(f, "{}", self.path.display()),
        }
    }
}

/// A map that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    #[error("cannot read map {path}: {source}; fix: check the path (built-in maps: {builtins})", builtins = crate::map::BUILTIN_NAMES.join(", "))]
    Read { path: PathBuf, source: std::io::Error },
    /// The file name does not say which format it is.
    #[error("map {path}: unknown map format; fix: name native maps *.toml and map_server maps *.yaml or *.yml")]
    Format { path: PathBuf },
    /// TOML or YAML syntax, an unknown key or a wrongly typed value.
    #[error("map {at}: {message}")]
    Syntax { at: At, message: String },
    /// A value of the right type that cannot be used.
    #[error("map {at}: `{field}` {problem}; fix: {fix}")]
    Invalid { at: At, field: String, problem: String, fix: String },
    /// The occupancy image of a map_server map.
    #[error("map {at}: image {image}: {problem}; fix: {fix}")]
    Image { at: At, image: PathBuf, problem: String, fix: String },
}

impl MapError {
    pub(crate) fn invalid(
        at: At,
        field: impl Into<String>,
        problem: impl Into<String>,
        fix: impl Into<String>,
    ) -> Self {
        Self::Invalid { at, field: field.into(), problem: problem.into(), fix: fix.into() }
    }
}

/// A world that cannot be built or stepped as asked.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("sim config: `{field}` {problem}; fix: {fix}")]
    Config { field: String, problem: String, fix: String },
    #[error("a world needs at least one slot; fix: pass at least one trial")]
    NoSlots,
    #[error(
        "map `{map}`: the start pose ({x:.3}, {y:.3}) is not free for a robot of radius {radius} m; fix: move `start` at least {radius} m away from every wall"
    )]
    StartNotFree { map: String, x: f64, y: f64, radius: f64 },
    #[error("{what}: got {got} records for {slots} slots; fix: pass one record per slot, in slot order")]
    Slots { what: &'static str, got: usize, slots: usize },
    #[error(
        "command for slot {slot}: reset code {code} is not a ResetKind (0..=3); fix: build commands with ResetKind"
    )]
    ResetCode { slot: usize, code: u8 },
    #[error("command for slot {slot}: v = {v}, omega = {omega} is not finite; fix: send finite velocities")]
    NotFinite { slot: usize, v: f32, omega: f32 },
}
