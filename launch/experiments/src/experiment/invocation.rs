//! `invocation.json`: what records how a folder's results were made rather than what they are:
//! every command line that worked on it (the first run, each `--resume`, a merge), its host,
//! when it started and its wall time. Everything else in the folder (`episodes.csv`,
//! `manifest.json`, the figures, `summary.md`) depends only on the config, the seed and the code,
//! so two runs of one command, or a merge of its shards, give those files byte for byte.

use super::{ExperimentError, io_err};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The file name.
pub const INVOCATION: &str = "invocation.json";

/// One invocation of `soda experiment` on a folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Invocation {
    pub command_line: Vec<String>,
    /// The machine's host name.
    pub host: String,
    /// Seconds since the Unix epoch at its start.
    pub started_unix_s: u64,
    /// Its wall time, once it finished (`None`: it did not finish, or is running).
    pub wall_seconds: Option<f64>,
    /// While it runs: seconds from its start to its latest episode row, written with the first
    /// row and then at most once every [`SEEN_EVERY_S`], so an invocation that was cut off
    /// still tells how long it ran. Cleared when it finishes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seen_seconds: Option<f64>,
    /// It continued an earlier invocation's run (`--resume`).
    pub resumed: bool,
    /// `soda --version`'s line: the version and commit of the binary.
    pub version: String,
    /// For a merge: the shard folders merged, in the order given.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub merged_from: Vec<PathBuf>,
}

/// A folder's invocations, oldest first.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Invocations {
    pub invocations: Vec<Invocation>,
}

impl Invocation {
    /// An invocation starting now with `command_line`.
    pub fn now(command_line: &[String], resumed: bool) -> Self {
        Self {
            command_line: command_line.to_vec(),
            host: host_name(),
            started_unix_s: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
            wall_seconds: None,
            seen_seconds: None,
            resumed,
            version: crate::VERSION_LINE.unwrap_or(env!("CARGO_PKG_VERSION")).to_owned(),
            merged_from: Vec::new(),
        }
    }
}

/// Reads the folder's invocations (none if it has no file yet).
pub fn read(out: &Path) -> Result<Invocations, ExperimentError> {
    let path = out.join(INVOCATION);
    if !path.exists() {
        return Ok(Invocations::default());
    }
    let text = std::fs::read_to_string(&path).map_err(io_err(&path))?;
    serde_json::from_str(&text)
        .map_err(|e| ExperimentError::Mismatch { path: path.clone(), problem: format!("it does not parse ({e})") })
}

/// Appends `inv` to the folder's invocations (`fresh`: replaces them, as a merge does).
pub fn append(out: &Path, inv: Invocation, fresh: bool) -> Result<(), ExperimentError> {
    let mut all = if fresh { Invocations::default() } else { read(out)? };
    all.invocations.push(inv);
    write(out, &all)
}

/// Sets the wall time of the folder's last invocation.
pub fn finish(out: &Path, wall_seconds: f64) -> Result<(), ExperimentError> {
    update_last(out, |last| {
        last.wall_seconds = Some(wall_seconds);
        last.seen_seconds = None;
    })
}

/// The longest an invocation's [`Invocation::seen_seconds`] lags behind its rows, s.
pub const SEEN_EVERY_S: f64 = 60.0;

/// Records, in the folder's last invocation, that it was still running `seconds` after its start.
pub fn seen(out: &Path, seconds: f64) -> Result<(), ExperimentError> {
    update_last(out, |last| last.seen_seconds = Some(seconds))
}

/// Rewrites the folder's last invocation with `change` (nothing if it has none).
fn update_last(out: &Path, change: impl FnOnce(&mut Invocation)) -> Result<(), ExperimentError> {
    let mut all = read(out)?;
    if let Some(last) = all.invocations.last_mut() {
        change(last);
    }
    write(out, &all)
}

fn write(out: &Path, all: &Invocations) -> Result<(), ExperimentError> {
    let path = out.join(INVOCATION);
    let text =
        serde_json::to_string_pretty(all).map_err(|e| ExperimentError::Io { path: path.clone(), source: e.into() })?;
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text + "\n").map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, &path).map_err(io_err(&path))
}

/// The kernel's host name, or `unknown`.
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_owned())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invocations_append_finish_and_start_afresh() {
        let dir = tempfile::tempdir().unwrap();
        assert!(read(dir.path()).unwrap().invocations.is_empty());
        append(dir.path(), Invocation::now(&["soda".into(), "a".into()], false), false).unwrap();
        seen(dir.path(), 3.0).unwrap();
        assert_eq!(read(dir.path()).unwrap().invocations[0].seen_seconds, Some(3.0));
        finish(dir.path(), 12.5).unwrap();
        append(dir.path(), Invocation::now(&["soda".into(), "b".into()], true), false).unwrap();
        seen(dir.path(), 4.5).unwrap();
        let all = read(dir.path()).unwrap().invocations;
        assert_eq!(all.len(), 2);
        assert_eq!((all[0].wall_seconds, all[1].wall_seconds, all[1].resumed), (Some(12.5), None, true));
        assert_eq!((all[0].seen_seconds, all[1].seen_seconds), (None, Some(4.5)), "finishing clears it");
        let text = std::fs::read_to_string(dir.path().join(INVOCATION)).unwrap();
        assert_eq!(text.matches("seen_seconds").count(), 1, "no field for a finished invocation: {text}");
        assert!(!all[0].host.is_empty() && all[0].version.contains(env!("CARGO_PKG_VERSION")));
        append(dir.path(), Invocation::now(&["merge".into()], false), true).unwrap();
        assert_eq!(read(dir.path()).unwrap().invocations.len(), 1, "a merge writes its record afresh");
    }
}
