//! Leftovers of dead processes in shared memory.
//!
//! A worker killed with SIGKILL leaves its iceoryx2 node and ports behind, both in `/dev/shm`
//! and in iceoryx2's folder under `/tmp/iceoryx2`. Deleting files from only one of the two
//! corrupts a service, so nothing here deletes files: it asks iceoryx2 to remove the stale
//! resources of each dead node (`Node::list` + `try_remove_stale_resources`), which removes
//! both halves together, and a service disappears with the last node that used it.

use crate::ipc::Ipc;
use iceoryx2::node::NodeState;
use iceoryx2::prelude::*;
use soda_shared::names::{PREFIX_ROOT, PipelineNames, RunId};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The two places iceoryx2 keeps files.
pub(crate) fn roots() -> [PathBuf; 2] {
    [PathBuf::from("/dev/shm"), PathBuf::from(Config::default().global.root_path().to_string())]
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else { return };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            walk(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// The iceoryx2 prefix a file name starts with, if it is one of ours: `soda_<run>_<p>_`.
fn prefix_of(name: &str) -> Option<(RunId, u32)> {
    let rest = name.strip_prefix(PREFIX_ROOT)?;
    let mut parts = rest.splitn(3, '_');
    let run = parts.next()?;
    let p = parts.next()?;
    if run.len() != 16 {
        return None;
    }
    Some((run.parse().ok()?, p.parse().ok()?))
}

/// Every file of ours in both places, with the run and pipeline it belongs to.
pub(crate) fn our_files() -> Vec<(RunId, u32, PathBuf)> {
    let mut files = Vec::new();
    for r in roots() {
        walk(&r, &mut files);
    }
    files
        .into_iter()
        .filter_map(|p| {
            let (run, pipe) = prefix_of(p.file_name()?.to_str()?)?;
            Some((run, pipe, p))
        })
        .collect()
}

/// Files of one run left in shared memory or under iceoryx2's folder.
pub fn leftovers(run: RunId) -> Vec<PathBuf> {
    our_files().into_iter().filter(|(r, _, _)| *r == run).map(|(_, _, p)| p).collect()
}

/// Removes the stale resources of every dead node in one pipeline's domain; returns how many
/// dead nodes were cleaned.
pub(crate) fn clean_domain(names: &PipelineNames) -> usize {
    let config = crate::ipc::domain_config(names);
    let mut dead = Vec::new();
    let _ = Node::<Ipc>::list(&config, |state| {
        if let NodeState::Dead(view) = state {
            dead.push(view);
        }
        CallbackProgression::Continue
    });
    dead.into_iter().filter(|v| v.clone().try_remove_stale_resources().is_ok()).count()
}

/// Retires a domain nobody uses any more: removes its dead nodes' resources and, once no
/// node is left at all, the domain's node-counter segment (iceoryx2 keeps it otherwise).
/// Returns true if the domain is gone.
pub fn retire_domain(names: &PipelineNames) -> bool {
    clean_domain(names);
    let config = crate::ipc::domain_config(names);
    let mut nodes = 0;
    let _ = Node::<Ipc>::list(&config, |_| {
        nodes += 1;
        CallbackProgression::Continue
    });
    if nodes > 0 {
        return false;
    }
    // iceoryx2 0.10 offers no public call that drops a domain's global management segment
    // (its node counter) once the domain is empty; its `testing` module's is the only one, so
    // it is used here and nowhere else. SAFETY: no node of this domain is left, and run ids
    // are never reused, so no process uses the domain.
    let _ = unsafe { iceoryx2::testing::remove_global_mgmt_segment::<Ipc>(&config) };
    true
}

/// Cleans the domains of every run whose launcher is no longer alive. Returns the number of
/// dead nodes removed.
pub(crate) fn remove_dead_runs() -> usize {
    let alive: BTreeSet<String> = crate::registry::alive().into_iter().map(|e| e.run_id).collect();
    let domains: BTreeSet<(RunId, u32)> = our_files().into_iter().map(|(r, p, _)| (r, p)).collect();
    domains
        .into_iter()
        .filter(|(r, _)| !alive.contains(&r.to_string()))
        .map(|(r, p)| {
            let names = PipelineNames::new(r, p);
            let n = clean_domain(&names);
            retire_domain(&names);
            n
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefixes_are_recognised_and_foreign_names_are_not() {
        let names = PipelineNames::new(RunId(0xabcdef), 3);
        let file = format!("{}something.service", names.domain_prefix());
        assert_eq!(prefix_of(&file), Some((RunId(0xabcdef), 3)));
        assert_eq!(prefix_of("iox2_12345.service"), None);
        assert_eq!(prefix_of("soda_notahexrun_0_x"), None);
    }
}
