//! The experiment folders under a results folder (`soda results`): what each holds and how to
//! repeat it.
//!
//! A folder is an experiment folder if it holds `manifest.json`. It is *finished* when it also
//! holds `episodes.csv` and `summary.md` (the summary is written last), else *unfinished*, with
//! the rows it has so far. The results folder itself and the folders one and two levels below
//! it are looked at; an experiment folder's own subfolders (`gng/`, `runs/`) are not.
//!
//! The manifest is read loosely (only `config.experiment`, `config.scale`, `config.seed`, the
//! units' episodes and the command line), so manifests of older and newer versions list too;
//! a folder whose manifest cannot be read is listed with the reason.

use crate::experiment::{EPISODES, MANIFEST, SUMMARY};
use serde::Serialize;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// How deep below the results folder experiment folders are looked for.
pub const DEPTH: usize = 2;

/// Why a results folder cannot be listed.
#[derive(Debug, thiserror::Error)]
pub enum ListingError {
    #[error(
        "results folder {dir} does not exist: `soda experiment` writes into results/<experiment>-<scale>-seed<seed> by default; give the folder its --out went to"
    )]
    Missing { dir: PathBuf },
    #[error("{dir} is a file, not a folder of experiment results")]
    NotAFolder { dir: PathBuf },
    #[error("cannot read {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
}

/// One experiment folder.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Listed {
    pub folder: PathBuf,
    /// `tf`, `hc`, `tmaze`, `aces` (as the manifest says).
    pub experiment: Option<String>,
    pub scale: Option<String>,
    pub seed: Option<u64>,
    /// Rows of `episodes.csv` (0 when it is not there yet).
    pub rows: u64,
    /// The rows the plan will have: the sum of the units' episodes (`None` before the plan).
    pub planned_rows: Option<u64>,
    /// `episodes.csv` and `summary.md` are both there.
    pub finished: bool,
    /// The wall time of the invocation that finished it (`invocation.json`).
    pub wall_seconds: Option<f64>,
    /// The finishing invocation resumed an earlier one (its wall time is its own only).
    pub resumed: bool,
    /// Unfinished: how long its last invocation had run at its latest row (`invocation.json`).
    pub seen_seconds: Option<f64>,
    /// The command that repeats it (the summary's "Repeat with"), or, unfinished, the one that
    /// continues it.
    pub command: Option<String>,
    /// What could not be read, if anything.
    pub problem: Option<String>,
}

/// Every experiment folder in `dir` or up to [`DEPTH`] levels below it, in path order.
pub fn list(dir: &Path) -> Result<Vec<Listed>, ListingError> {
    let meta = std::fs::metadata(dir).map_err(|source| match source.kind() {
        std::io::ErrorKind::NotFound => ListingError::Missing { dir: dir.to_owned() },
        _ => ListingError::Io { path: dir.to_owned(), source },
    })?;
    if !meta.is_dir() {
        return Err(ListingError::NotAFolder { dir: dir.to_owned() });
    }
    let mut out = Vec::new();
    walk(dir, 0, &mut out)?;
    out.sort_by(|a, b| a.folder.cmp(&b.folder));
    Ok(out)
}

fn walk(dir: &Path, depth: usize, out: &mut Vec<Listed>) -> Result<(), ListingError> {
    if dir.join(MANIFEST).is_file() {
        out.push(read_folder(dir));
        return Ok(());
    }
    if depth == DEPTH {
        return Ok(());
    }
    let io = |source| ListingError::Io { path: dir.to_owned(), source };
    let mut subs: Vec<PathBuf> = Vec::new();
    for e in std::fs::read_dir(dir).map_err(io)? {
        let e = e.map_err(io)?;
        if e.file_type().map_err(io)?.is_dir() {
            subs.push(e.path());
        }
    }
    subs.sort();
    for s in subs {
        walk(&s, depth + 1, out)?;
    }
    Ok(())
}

/// What one experiment folder holds.
pub(crate) fn read_folder(dir: &Path) -> Listed {
    let mut l = Listed {
        folder: dir.to_owned(),
        experiment: None,
        scale: None,
        seed: None,
        rows: 0,
        planned_rows: None,
        finished: false,
        wall_seconds: None,
        resumed: false,
        seen_seconds: None,
        command: None,
        problem: None,
    };
    let mut problems = Vec::new();
    let mut sets: Vec<String> = Vec::new();
    let mut shard: Option<(u64, u64)> = None;
    let mut repeat: Option<String> = None;
    match read_json(&dir.join(MANIFEST)) {
        Ok(m) => {
            let config = &m["config"];
            l.experiment = config["experiment"].as_str().map(str::to_owned);
            l.scale = config["scale"].as_str().map(str::to_owned);
            l.seed = config["seed"].as_u64();
            l.planned_rows = m["units"]
                .as_array()
                .filter(|u| !u.is_empty())
                .map(|u| u.iter().filter_map(|u| u["episodes"].as_u64()).sum());
            let strings = |v: &Value| -> Vec<String> {
                v.as_array()
                    .map(|a| a.iter().filter_map(|v| v.as_str().map(str::to_owned)).collect())
                    .unwrap_or_default()
            };
            // `sets` since invocations moved to invocation.json; earlier, the command line.
            sets = if m["sets"].is_array() {
                strings(&m["sets"])
            } else {
                values_of(&strings(&m["command_line"]), "--set")
            };
            repeat = serde_json::from_value::<crate::experiment::RunConfig>(config.clone())
                .ok()
                .map(|c| c.repeat_flags(&sets));
            shard = m["shard"]["index"].as_u64().zip(m["shard"]["count"].as_u64());
        }
        Err(e) => problems.push(e),
    }
    let csv = dir.join(EPISODES);
    let has_csv = csv.is_file();
    if has_csv {
        match count_rows(&csv) {
            Ok(n) => l.rows = n,
            Err(e) => problems.push(format!("cannot read {}: {e}", csv.display())),
        }
    }
    let summary = dir.join(SUMMARY);
    if summary.is_file() && has_csv {
        l.finished = true;
        match std::fs::read_to_string(&summary) {
            Ok(text) => {
                let f = footer(&text);
                l.wall_seconds = f.wall_seconds;
                l.resumed = f.resumed;
                l.command = f.repeat;
            }
            Err(e) => problems.push(format!("cannot read {}: {e}", summary.display())),
        }
    } else if let (Some(exp), Some(scale), Some(seed)) = (&l.experiment, &l.scale, l.seed) {
        // The flags that give the config again: from the config itself (with its variants, map,
        // start and goals) where this build reads it, else the --set flags alone.
        let flags = repeat.unwrap_or_else(|| {
            format!("--scale {scale} --seed {seed}{}", sets.iter().map(|s| format!(" --set {s}")).collect::<String>())
        });
        let shard = shard.map_or(String::new(), |(k, n)| format!(" --shard {k}/{n}"));
        l.command = Some(format!("soda experiment {exp} {flags}{shard} --out {} --resume", dir.display()));
    }
    // The last invocation's wall time (folders before invocation.json: the summary's footer).
    if let Ok(inv) = read_json(&dir.join(crate::experiment::invocation::INVOCATION))
        && let Some(last) = inv["invocations"].as_array().and_then(|a| a.last())
    {
        l.wall_seconds = if l.finished { last["wall_seconds"].as_f64() } else { None };
        l.resumed = last["resumed"].as_bool().unwrap_or(false);
        l.seen_seconds = if l.finished { None } else { last["seen_seconds"].as_f64() };
    }
    if !problems.is_empty() {
        l.problem = Some(problems.join("; "));
    }
    l
}

fn read_json(path: &Path) -> Result<Value, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    serde_json::from_slice(&bytes).map_err(|e| format!("{} is not a manifest: {e}", path.display()))
}

/// Data rows of a CSV file with a header: its non-empty lines less one.
fn count_rows(path: &Path) -> std::io::Result<u64> {
    use std::io::Read;
    let mut f = std::fs::File::open(path)?;
    let mut buf = vec![0u8; 1 << 16];
    let (mut lines, mut in_line) = (0u64, false);
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        for &b in &buf[..n] {
            if b == b'\n' {
                lines += u64::from(in_line);
                in_line = false;
            } else if b != b'\r' {
                in_line = true;
            }
        }
    }
    lines += u64::from(in_line);
    Ok(lines.saturating_sub(1))
}

/// What the last lines of a `summary.md` say.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Footer {
    pub wall_seconds: Option<f64>,
    pub resumed: bool,
    pub repeat: Option<String>,
}

/// Reads "this invocation took N s of wall time" and "Repeat with: `…`" from a summary.
pub(crate) fn footer(summary: &str) -> Footer {
    let mut f = Footer::default();
    let took = "this invocation took ";
    if let Some(at) = summary.rfind(took) {
        let rest = &summary[at + took.len()..];
        f.wall_seconds = rest.split_whitespace().next().and_then(|n| n.parse().ok());
        f.resumed = rest.lines().next().is_some_and(|l| l.contains("(resumed)"));
    }
    let repeat = "Repeat with: `";
    if let Some(at) = summary.rfind(repeat) {
        let rest = &summary[at + repeat.len()..];
        f.repeat = rest.find('`').map(|end| rest[..end].to_owned());
    }
    f
}

/// The values of `flag` in a command line (`--set X` or `--set=X`), in order.
fn values_of(args: &[String], flag: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut it = args.iter();
    let joined = format!("{flag}=");
    while let Some(a) = it.next() {
        if a == flag {
            if let Some(v) = it.next() {
                out.push(v.clone());
            }
        } else if let Some(v) = a.strip_prefix(&joined) {
            out.push(v.to_owned());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const SUMMARY_TEXT: &str = "# T-maze\n\nbody\n---\nSeed 3, scale `quick`, 12 rows in `episodes.csv`; this invocation took 375 s of wall time (resumed).\nRepeat with: `soda experiment tmaze --scale quick --seed 3 --set protocol.episodes=4`.\n";

    fn manifest(units: &[u32]) -> String {
        let units: Vec<String> = units.iter().map(|e| format!("{{\"trial_id\": 1, \"episodes\": {e}}}")).collect();
        format!(
            "{{\"config\": {{\"experiment\": \"tmaze\", \"scale\": \"quick\", \"seed\": 3, \"new_field\": 1}}, \
             \"command_line\": [\"soda\", \"experiment\", \"tmaze\", \"--set\", \"protocol.episodes=4\", \"--set=seed=9\"], \
             \"units\": [{}]}}",
            units.join(", ")
        )
    }

    #[test]
    fn the_footer_gives_wall_time_and_the_repeat_command() {
        let f = footer(SUMMARY_TEXT);
        assert_eq!(f.wall_seconds, Some(375.0));
        assert!(f.resumed);
        assert_eq!(f.repeat.as_deref(), Some("soda experiment tmaze --scale quick --seed 3 --set protocol.episodes=4"));
        assert_eq!(footer("no footer"), Footer::default());
        assert!(!footer("this invocation took 8 s of wall time.\n").resumed);
    }

    #[test]
    fn finished_unfinished_and_broken_folders_list_with_what_they_hold() {
        let root = tempfile::tempdir().unwrap();
        let done = root.path().join("a/done");
        let part = root.path().join("b");
        let broken = root.path().join("c");
        let deep = root.path().join("x/y/z");
        for d in [&done, &part, &broken, &deep] {
            std::fs::create_dir_all(d).unwrap();
        }
        std::fs::write(done.join(MANIFEST), manifest(&[3, 3, 6])).unwrap();
        std::fs::write(done.join(EPISODES), "h\n1\n2\n3\n\n4\r\n5").unwrap();
        std::fs::write(done.join(SUMMARY), SUMMARY_TEXT).unwrap();
        // The stage folders of a finished experiment are not experiments.
        std::fs::create_dir_all(done.join("runs/babble")).unwrap();
        std::fs::write(part.join(MANIFEST), manifest(&[])).unwrap();
        std::fs::write(part.join(EPISODES), "h\n1\n").unwrap();
        std::fs::write(broken.join(MANIFEST), "{not json").unwrap();
        // Three levels down: too deep.
        std::fs::write(deep.join(MANIFEST), manifest(&[1])).unwrap();

        let all = list(root.path()).unwrap();
        assert_eq!(all.iter().map(|l| l.folder.clone()).collect::<Vec<_>>(), vec![done.clone(), part.clone(), broken]);
        let d = &all[0];
        assert_eq!((d.experiment.as_deref(), d.scale.as_deref(), d.seed), (Some("tmaze"), Some("quick"), Some(3)));
        assert_eq!((d.rows, d.planned_rows, d.finished, d.wall_seconds), (5, Some(12), true, Some(375.0)));
        assert!(d.command.as_deref().unwrap().starts_with("soda experiment tmaze --scale quick --seed 3"));
        assert_eq!(d.problem, None);
        let p = &all[1];
        assert_eq!((p.rows, p.planned_rows, p.finished, p.wall_seconds), (1, None, false, None));
        assert_eq!(
            p.command.as_deref(),
            Some(
                format!(
                    "soda experiment tmaze --scale quick --seed 3 --set protocol.episodes=4 --set seed=9 --out {} --resume",
                    part.display()
                )
                .as_str()
            )
        );
        let b = &all[2];
        assert!(b.problem.as_deref().unwrap().contains("is not a manifest"), "{b:?}");
        assert_eq!((b.experiment.as_ref(), b.command.as_ref(), b.finished), (None, None, false));

        // Since invocation.json: the wall time is read there, the --set flags from the manifest.
        let shard = root.path().join("d");
        std::fs::create_dir_all(&shard).unwrap();
        let m = "{\"config\": {\"experiment\": \"hc\", \"scale\": \"paper\", \"seed\": 2}, \"sets\": [\"protocol.episodes=5\"], \
                 \"shard\": {\"index\": 2, \"count\": 3}, \"units\": []}";
        std::fs::write(shard.join(MANIFEST), m).unwrap();
        std::fs::write(shard.join(EPISODES), "h\n").unwrap();
        let inv = "{\"invocations\": [{\"wall_seconds\": 9.0, \"resumed\": false}, {\"wall_seconds\": null, \"resumed\": true}]}";
        std::fs::write(shard.join("invocation.json"), inv).unwrap();
        let s = &list(&shard).unwrap()[0];
        assert_eq!((s.finished, s.wall_seconds, s.resumed), (false, None, true));
        let want = format!(
            "soda experiment hc --scale paper --seed 2 --set protocol.episodes=5 --shard 2/3 --out {} --resume",
            shard.display()
        );
        assert_eq!(s.command.as_deref(), Some(want.as_str()));
        std::fs::write(shard.join(SUMMARY), "# Shard\n").unwrap();
        let inv = "{\"invocations\": [{\"wall_seconds\": 9.0, \"resumed\": false}, {\"wall_seconds\": 4.5, \"resumed\": true}]}";
        std::fs::write(shard.join("invocation.json"), inv).unwrap();
        let s = &list(&shard).unwrap()[0];
        assert_eq!((s.finished, s.wall_seconds, s.resumed), (true, Some(4.5), true));

        // The experiment folder itself lists as itself.
        assert_eq!(list(&done).unwrap(), vec![d.clone()]);
        assert!(matches!(list(&root.path().join("nope")), Err(ListingError::Missing { .. })));
        assert!(matches!(list(&done.join(MANIFEST)), Err(ListingError::NotAFolder { .. })));
    }
}
