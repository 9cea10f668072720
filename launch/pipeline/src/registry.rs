//! The runs alive now: one small JSON file per run under a runtime folder, holding the
//! launcher's pid, so `soda runs`, `soda ctl` and `soda observe` can find a run by its id,
//! and a new launcher can tell a dead run's leftovers from a live run's files.

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunEntry {
    /// The run id, 16 hex digits.
    pub run_id: String,
    pub pid: u32,
    pub pipelines: u32,
    pub slots: Vec<u32>,
    pub out: PathBuf,
    pub map: String,
    /// Unix seconds.
    pub started: u64,
    /// What the run is: `<experiment>/<stage>` for a stage of `soda experiment` (e.g.
    /// `tmaze/units-300`), else the command (`babble`, `train`). Empty in the entries of
    /// launchers older than labels.
    #[serde(default)]
    pub label: String,
}

/// The registry folder: `$SODA_RUNTIME_DIR`, else `$XDG_RUNTIME_DIR/soda`, else `/tmp/soda-runs-<uid>`.
pub fn dir() -> PathBuf {
    if let Some(d) = std::env::var_os("SODA_RUNTIME_DIR") {
        return PathBuf::from(d);
    }
    if let Some(d) = std::env::var_os("XDG_RUNTIME_DIR") {
        return PathBuf::from(d).join("soda");
    }
    // SAFETY: getuid cannot fail.
    PathBuf::from(format!("/tmp/soda-runs-{}", unsafe { libc::getuid() }))
}

/// True if a process with this pid exists (a zombie counts: it still holds its slot).
pub fn pid_alive(pid: u32) -> bool {
    // SAFETY: signal 0 only checks for existence and permission.
    pid != 0
        && (unsafe { libc::kill(pid as libc::pid_t, 0) } == 0
            || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM))
}

fn path_of(run_id: &str) -> PathBuf {
    dir().join(format!("{run_id}.json"))
}

/// Registers a run; the entry is removed by [`remove`] (and pruned if the launcher died).
pub fn register(e: &RunEntry) -> std::io::Result<()> {
    std::fs::create_dir_all(dir())?;
    let p = path_of(&e.run_id);
    let tmp = p.with_extension("json.tmp");
    std::fs::write(&tmp, serde_json::to_vec_pretty(e).map_err(std::io::Error::other)?)?;
    std::fs::rename(tmp, p)
}

/// Removes a run's entry and its progress file.
pub fn remove(run_id: &str) {
    let _ = std::fs::remove_file(path_of(run_id));
    let _ = std::fs::remove_file(crate::progress::path_of(run_id));
}

/// The runs whose launcher is alive; entries of dead launchers are deleted on the way.
pub fn alive() -> Vec<RunEntry> {
    let mut out = Vec::new();
    let Ok(rd) = std::fs::read_dir(dir()) else { return out };
    for f in rd.flatten() {
        let p = f.path();
        if p.extension().and_then(|e| e.to_str()) != Some("json") {
            continue;
        }
        let entry: Option<RunEntry> = std::fs::read(&p).ok().and_then(|b| serde_json::from_slice(&b).ok());
        match entry {
            Some(e) if pid_alive(e.pid) => out.push(e),
            _ => {
                let _ = std::fs::remove_file(&p);
                if let Some(stem) = p.file_stem() {
                    let _ = std::fs::remove_file(p.with_file_name(stem).with_extension("progress"));
                }
            }
        }
    }
    out.sort_by_key(|e| e.started);
    out
}

/// Finds a live run by its id (or a unique prefix of it).
pub fn find(run: &str) -> Result<RunEntry, String> {
    if run.trim().is_empty() {
        return Err(
            "an empty run id would match any run; give 1 to 16 hex digits of one, as `soda runs` lists them".into()
        );
    }
    let all = alive();
    let hits: Vec<_> = all.iter().filter(|e| e.run_id.starts_with(run.trim())).collect();
    match hits.as_slice() {
        [one] => Ok((*one).clone()),
        [] => Err(format!("no live run `{run}`; `soda runs` lists the runs alive now")),
        _ => Err(format!("`{run}` matches {} runs; give more digits (see `soda runs`)", hits.len())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_entry_without_a_label_still_reads() {
        // As launchers before labels wrote them.
        let old = r#"{"run_id": "00000000000000ab", "pid": 7, "pipelines": 1, "slots": [2],
                      "out": "o", "map": "tmaze", "started": 5}"#;
        let e: RunEntry = serde_json::from_str(old).unwrap();
        assert_eq!((e.label.as_str(), e.started, e.slots.as_slice()), ("", 5, &[2][..]));
        let back: RunEntry = serde_json::from_slice(&serde_json::to_vec(&e).unwrap()).unwrap();
        assert_eq!(back, e);
    }

    #[test]
    fn own_pid_is_alive_and_a_free_pid_is_not() {
        assert!(pid_alive(std::process::id()));
        assert!(!pid_alive(0));
        // Beyond the kernel's pid_max: never a process.
        assert!(!pid_alive(u32::MAX / 2));
    }
}
