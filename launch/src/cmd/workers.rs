//! `cargo run --bin soda` builds `soda` alone, so its worker binaries would be missing on a fresh
//! checkout, or stale after an edit (a stale worker runs old code silently, unless its message
//! layout changed). When `soda` itself runs under cargo, it first builds the package's other
//! binaries in the same profile; cargo makes that a no-op when they are fresh.

use anyhow::{Context, Result, bail};
use std::process::Command;

/// Builds the worker binaries beside `soda` when `soda` was started by `cargo run` (cargo is
/// its parent; a test that runs `soda` under `cargo test` is not, and its workers are built).
pub fn build_under_cargo() -> Result<()> {
    let (Some(cargo), Some(manifest)) = (std::env::var_os("CARGO"), std::env::var_os("CARGO_MANIFEST_DIR")) else {
        return Ok(());
    };
    let parent = std::fs::read_link(format!("/proc/{}/exe", std::os::unix::process::parent_id()));
    if parent.ok() != std::fs::canonicalize(&cargo).ok() {
        return Ok(());
    }
    let exe = std::env::current_exe().context("cannot locate the running executable")?;
    if exe.file_stem().and_then(|s| s.to_str()) != Some("soda") {
        return Ok(());
    }
    // target/<profile>/soda: the profile is the folder's name (`debug` is cargo's `dev`).
    let profile = match exe.parent().and_then(|d| d.file_name()).and_then(|n| n.to_str()) {
        Some("debug") => "dev".to_owned(),
        Some(p) => p.to_owned(),
        None => return Ok(()),
    };
    let status = Command::new(cargo)
        .args(["build", "--quiet", "--package", "soda-launch", "--bins", "--profile", &profile, "--manifest-path"])
        .arg(std::path::Path::new(&manifest).join("Cargo.toml"))
        .status()
        .context("cannot run cargo to build the worker binaries")?;
    if !status.success() {
        bail!("building the worker binaries failed ({status}); fix the build, or run `cargo build -p soda-launch`");
    }
    Ok(())
}
