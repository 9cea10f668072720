//! `soda experiment … --slurm DIR`: the experiment as a Slurm job array of shards and a merge
//! job that waits for all of them (`afterok`), as readable sbatch scripts in DIR; `--submit`
//! also hands them to `sbatch`. Slurm does the scheduling: these are only its input.
//!
//! DIR gets `shards.sbatch` (array task K runs `--shard K/N` into `DIR/shard-K`, resuming that
//! folder when it already holds a run, so a failed task is resubmitted alone with
//! `sbatch --array=K DIR/shards.sbatch`), `merge.sbatch` (`soda experiment merge OUT DIR/shard-*`)
//! and `submit.sh`, which submits both. The scripts call this `soda` by its absolute path: the
//! cluster's nodes must see it, and DIR, at the same paths (a shared file system).

use crate::experiment::RunConfig;
use anyhow::{Context, Result, bail};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, Default, clap::Args)]
pub struct SlurmArgs {
    /// Write a Slurm job array of --shards shards and a merge job into this folder instead of
    /// running (see `submit.sh` there); the merged folder is --out.
    #[arg(long, value_name = "DIR")]
    pub slurm: Option<PathBuf>,
    /// With --slurm: how many shards (array tasks), 1 to 10000.
    #[arg(long, default_value_t = 2, requires = "slurm", value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub shards: u32,
    /// With --slurm: the partition (`#SBATCH --partition`) [default: the cluster's].
    #[arg(long, requires = "slurm")]
    pub partition: Option<String>,
    /// With --slurm: each shard's time limit (`#SBATCH --time`, e.g. 2:00:00) [default: the
    /// partition's].
    #[arg(long, requires = "slurm")]
    pub time: Option<String>,
    /// With --slurm: cores per shard (`#SBATCH --cpus-per-task`); each shard runs one pipeline a core.
    #[arg(long, default_value_t = 2, requires = "slurm", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub cpus_per_task: u32,
    /// With --slurm: also submit the jobs with `sbatch` and print their ids.
    #[arg(long, requires = "slurm")]
    pub submit: bool,
}

/// The three files, as text.
#[derive(Debug, PartialEq)]
pub struct Scripts {
    pub shards: String,
    pub merge: String,
    pub submit: String,
}

/// `s` quoted for a POSIX shell (as is when it needs no quoting).
fn sh(s: &str) -> String {
    let plain = !s.is_empty() && s.bytes().all(|b| b.is_ascii_alphanumeric() || b"-_./,:=+@%".contains(&b));
    if plain { s.to_owned() } else { format!("'{}'", s.replace('\'', "'\\''")) }
}

/// A Slurm option value: one line, no shell or `#SBATCH` syntax in it.
fn option(flag: &str, v: &str) -> Result<String> {
    if v.is_empty() || v.chars().any(|c| c.is_whitespace() || c.is_control() || "'\"\\$`#".contains(c)) {
        bail!("{flag} `{v}`: not a Slurm value (no spaces, quotes or shell characters); fix: e.g. {flag} 2:00:00");
    }
    Ok(v.to_owned())
}

/// The scripts for `config` (with its `--set` flags `sets`) split `a.shards` ways, run by `soda`,
/// the shards in `dir`, merged into `out` (all absolute).
pub(crate) fn scripts(
    a: &SlurmArgs,
    soda: &Path,
    dir: &Path,
    config: &RunConfig,
    sets: &[String],
    out: &Path,
) -> Result<Scripts> {
    let n = a.shards;
    let kind = config.experiment;
    let q = |p: &Path| sh(&p.to_string_lossy());
    let flags: Vec<String> = config.repeat_flags(sets).split(' ').map(sh).collect();
    let mut head = String::new();
    if let Some(p) = &a.partition {
        writeln!(head, "#SBATCH --partition={}", option("--partition", p)?)?;
    }
    if let Some(t) = &a.time {
        writeln!(head, "#SBATCH --time={}", option("--time", t)?)?;
    }
    let logs = dir.join("logs");
    let shards = format!(
        "#!/bin/bash\n\
         # Shard K of {n} of `soda experiment {kind} {repeat}`: written by soda --slurm.\n\
         # Array task K runs into {dir}/shard-K and resumes it when it already holds a run, so a\n\
         # failed task is resubmitted alone: sbatch --array=K {shards_file}\n\
         #SBATCH --job-name=soda-{kind}\n\
         #SBATCH --array=1-{n}\n\
         #SBATCH --cpus-per-task={c}\n\
         {head}\
         #SBATCH --output={logs}/shard-%a.out\n\
         set -euo pipefail\n\
         K=\"$SLURM_ARRAY_TASK_ID\"\n\
         OUT={dir}/shard-\"$K\"\n\
         RESUME=()\n\
         if [ -e \"$OUT/manifest.json\" ]; then RESUME=(--resume); fi\n\
         exec {soda} experiment {kind} {flags} --shard \"$K/{n}\" --pipelines {c} --quiet --out \"$OUT\" \"${{RESUME[@]}}\"\n",
        repeat = config.repeat_flags(sets),
        dir = q(dir),
        shards_file = q(&dir.join("shards.sbatch")),
        c = a.cpus_per_task,
        logs = q(&logs),
        soda = q(soda),
        flags = flags.join(" "),
    );
    let shard_dirs: Vec<String> = (1..=n).map(|k| q(&dir.join(format!("shard-{k}")))).collect();
    let merge = format!(
        "#!/bin/bash\n\
         # The merge of the {n} shards of `soda experiment {kind} {repeat}` into {out}:\n\
         # written by soda --slurm; submitted to run after every shard succeeded (afterok).\n\
         #SBATCH --job-name=soda-{kind}-merge\n\
         #SBATCH --cpus-per-task=1\n\
         {head}\
         #SBATCH --output={logs}/merge.out\n\
         set -euo pipefail\n\
         exec {soda} experiment merge {out} {shards}\n",
        repeat = config.repeat_flags(sets),
        out = q(out),
        logs = q(&logs),
        soda = q(soda),
        shards = shard_dirs.join(" "),
    );
    let submit = format!(
        "#!/bin/sh\n\
         # Submits the shards as a job array, then the merge to run after all of them succeed.\n\
         set -eu\n\
         ARRAY=$(sbatch --parsable {shards_file})\n\
         ARRAY=${{ARRAY%%;*}}\n\
         MERGE=$(sbatch --parsable --dependency=afterok:\"$ARRAY\" {merge_file})\n\
         echo \"shards: job $ARRAY (array 1-{n}); merge: job ${{MERGE%%;*}} (after every shard succeeds)\"\n",
        shards_file = q(&dir.join("shards.sbatch")),
        merge_file = q(&dir.join("merge.sbatch")),
    );
    Ok(Scripts { shards, merge, submit })
}

/// Writes the scripts into `dir` and, with `--submit`, submits them.
pub fn write(a: &SlurmArgs, dir: &Path, config: &RunConfig, sets: &[String], out: &Path) -> Result<()> {
    let abs = |p: &Path| std::path::absolute(p).with_context(|| format!("cannot make {} absolute", p.display()));
    let (dir, out) = (abs(dir)?, abs(out)?);
    let soda = std::env::current_exe().context("cannot find this soda binary's path")?;
    let s = scripts(a, &soda, &dir, config, sets, &out)?;
    std::fs::create_dir_all(dir.join("logs"))
        .with_context(|| format!("--slurm {}: cannot create it", dir.display()))?;
    for (name, text, mode) in
        [("shards.sbatch", &s.shards, 0o644), ("merge.sbatch", &s.merge, 0o644), ("submit.sh", &s.submit, 0o755)]
    {
        let p = dir.join(name);
        std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))?;
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(mode))
            .with_context(|| format!("cannot make {} executable", p.display()))?;
    }
    println!(
        "Wrote {0}/shards.sbatch, {0}/merge.sbatch and {0}/submit.sh ({1} shards, merged into {2})",
        dir.display(),
        a.shards,
        out.display()
    );
    if !a.submit {
        println!("Submit with: {}", sh(&dir.join("submit.sh").to_string_lossy()));
        return Ok(());
    }
    let sbatch = |args: &[&str]| -> Result<String> {
        let o = std::process::Command::new("sbatch").args(args).output().with_context(|| {
            "cannot run sbatch: is Slurm's client installed here? fix: install it, or run submit.sh on the cluster's login node"
        })?;
        if !o.status.success() {
            bail!("sbatch {}: {}", args.join(" "), String::from_utf8_lossy(&o.stderr).trim());
        }
        let id = String::from_utf8_lossy(&o.stdout).trim().to_owned();
        Ok(id.split(';').next().unwrap_or("").to_owned())
    };
    let shards_file = dir.join("shards.sbatch");
    let array = sbatch(&["--parsable", &shards_file.to_string_lossy()])?;
    let merge_file = dir.join("merge.sbatch");
    let merge = sbatch(&["--parsable", &format!("--dependency=afterok:{array}"), &merge_file.to_string_lossy()])?;
    println!("Submitted: shards job {array} (array 1-{}), merge job {merge} (after every shard succeeds)", a.shards);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::{Kind, Scale};

    #[test]
    fn the_scripts_name_every_shard_and_quote_what_needs_it() {
        let config = RunConfig::new(Kind::Tmaze, Scale::Quick, 4);
        let a = SlurmArgs {
            shards: 3,
            partition: Some("short".into()),
            time: Some("1:00:00".into()),
            cpus_per_task: 2,
            ..Default::default()
        };
        let s = scripts(
            &a,
            Path::new("/opt/soda/soda"),
            Path::new("/scratch/my run"),
            &config,
            &["protocol.episodes=5".into()],
            Path::new("/r/out"),
        )
        .unwrap();
        for want in [
            "#SBATCH --array=1-3",
            "#SBATCH --partition=short",
            "#SBATCH --time=1:00:00",
            "#SBATCH --cpus-per-task=2",
            "OUT='/scratch/my run'/shard-\"$K\"",
            "exec /opt/soda/soda experiment tmaze --scale quick --seed 4 --set protocol.episodes=5 --shard \"$K/3\" --pipelines 2",
        ] {
            assert!(s.shards.contains(want), "`{want}` not in:\n{}", s.shards);
        }
        assert!(
            s.merge.contains("exec /opt/soda/soda experiment merge /r/out '/scratch/my run/shard-1' '/scratch/my run/shard-2' '/scratch/my run/shard-3'"),
            "{}",
            s.merge
        );
        assert!(s.submit.contains("--dependency=afterok:\"$ARRAY\""), "{}", s.submit);
        assert_eq!(sh("it's"), "'it'\\''s'");
        let bad = SlurmArgs { time: Some("1:00 #x".into()), ..a };
        let e = scripts(&bad, Path::new("/s"), Path::new("/d"), &config, &[], Path::new("/o")).unwrap_err().to_string();
        assert!(e.contains("--time `1:00 #x`: not a Slurm value"), "{e}");
    }
}
