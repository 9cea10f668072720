//! Records the code version for run manifests: `SODA_GIT_COMMIT` is the commit the binary was
//! built from, with `-dirty` when the work tree had uncommitted changes. Outside a git checkout
//! (a source tarball) it is left unset and manifests say `null`.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

fn main() {
    // Rebuild when HEAD moves or the index changes (a commit, a checkout, a staged edit).
    if let Some(dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        println!("cargo:rerun-if-changed={dir}/HEAD");
        println!("cargo:rerun-if-changed={dir}/index");
        if let Some(r) = git(&["symbolic-ref", "-q", "HEAD"]) {
            println!("cargo:rerun-if-changed={dir}/{r}");
        }
    }
    // And when any source of the workspace changes, so that `-dirty` is never stale (cargo
    // scans a directory's files' mtimes).
    // This crate's sources, its launch/ siblings', and the workspace's library crates and maps.
    for d in ["build.rs", "src", "../src", "../runner/src", "../pipeline/src"] {
        println!("cargo:rerun-if-changed={d}");
    }
    for d in ["shared/src", "sim/src", "perception/src", "agent/src", "maps"] {
        println!("cargo:rerun-if-changed=../../{d}");
    }
    if let Some(commit) = git(&["rev-parse", "HEAD"]) {
        let dirty = git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
        let commit = format!("{commit}{}", if dirty { "-dirty" } else { "" });
        println!("cargo:rustc-env=SODA_GIT_COMMIT={commit}");
        let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
        println!("cargo:rustc-env=SODA_VERSION_LINE={version} ({commit})");
    }
}
