//! The manifest (`manifest.json`): what fixes a run's results, written before any stage and
//! compared on `--resume`, so a folder is never continued with another config.

use super::{Deviation, ExperimentError, RunConfig, Shard, Unit, io_err};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The manifest: the config, the plan, and how to repeat the run. It holds nothing of an
/// invocation (command line, host, wall time: `invocation.json`), so one command, run whole or
/// in shards and merged, gives it byte for byte.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Manifest {
    pub config: RunConfig,
    /// The `--set` flags the config came from, in order (for the summary's repeat line).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sets: Vec<String>,
    /// The share of the units this folder holds (`--shard K/N`); absent for a whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    pub version: String,
    /// [`soda_shared::RESULTS_VERSION`] of the build that made it (1 before it was recorded).
    #[serde(default = "results_version_1")]
    pub results_version: u32,
    /// The commit the binary was built from, when the build could ask git.
    pub git_commit: Option<String>,
    /// The babbled networks, by index, relative to the experiment folder.
    pub networks: Vec<PathBuf>,
    /// Choices made from the networks (the HC experiment's features), as text.
    pub choices: BTreeMap<String, String>,
    /// Every choice of ours in force for the run, beside what the paper says
    /// ([`RunConfig::deviations`]).
    #[serde(default)]
    pub deviations: Vec<Deviation>,
    pub units: Vec<Unit>,
}

fn results_version_1() -> u32 {
    1
}

pub(super) fn read_manifest(path: &Path) -> Result<Manifest, ExperimentError> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    serde_json::from_str(&text).map_err(|e| ExperimentError::Mismatch {
        path: path.to_owned(),
        problem: format!("the manifest does not parse ({e})"),
    })
}

pub(super) fn write_manifest(path: &Path, m: &Manifest) -> Result<(), ExperimentError> {
    let text =
        serde_json::to_string_pretty(m).map_err(|e| ExperimentError::Io { path: path.to_owned(), source: e.into() })?;
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text).map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// Refuses to resume a folder whose rows another results version made: the same seed now gives
/// other numbers, and the two would mix.
pub(super) fn check_same_results_version(path: &Path, old: u32) -> Result<(), ExperimentError> {
    let now = soda_shared::RESULTS_VERSION;
    if old == now {
        return Ok(());
    }
    Err(ExperimentError::Mismatch {
        path: path.to_owned(),
        problem: format!(
            "its rows are of results version {old} and this build makes version {now} (the same seed gives \
             other numbers)"
        ),
    })
}

/// Refuses to resume a folder made with another config, naming the first part that differs.
pub(super) fn check_same_config(path: &Path, old: &RunConfig, new: &RunConfig) -> Result<(), ExperimentError> {
    let a = serde_json::to_value(old).unwrap_or_default();
    let b = serde_json::to_value(new).unwrap_or_default();
    if a == b {
        return Ok(());
    }
    let what = first_difference(old, new);
    Err(ExperimentError::Mismatch {
        path: path.to_owned(),
        problem: format!(
            "its `{what}` differs from this command's (it was {}, now {})",
            short(a.get(&what)),
            short(b.get(&what))
        ),
    })
}

/// The first top-level field of the config in which `a` and `b` differ (`config` if none).
pub(super) fn first_difference(a: &RunConfig, b: &RunConfig) -> String {
    let a = serde_json::to_value(a).unwrap_or_default();
    let b = serde_json::to_value(b).unwrap_or_default();
    match (&a, &b) {
        (serde_json::Value::Object(x), serde_json::Value::Object(y)) => {
            x.keys().find(|k| x.get(*k) != y.get(*k)).cloned().unwrap_or_else(|| "config".into())
        }
        _ => "config".into(),
    }
}

fn short(v: Option<&serde_json::Value>) -> String {
    let s = v.map(|v| v.to_string()).unwrap_or_else(|| "absent".into());
    if s.len() > 80 { format!("{}…", &s[..s.char_indices().nth(80).map_or(s.len(), |(i, _)| i)]) } else { s }
}
