//! Shards: one experiment split over machines (`--shard K/N`), and the merge that puts the
//! shards back together (`soda experiment merge OUT SHARD…`) into the folder one unsharded run
//! of the same command writes, byte for byte.
//!
//! A unit's rows depend only on the run seed and its trial id (the crate's determinism), so
//! any split of the plan gives the same rows. Shard K of N holds the units at plan positions
//! `p` with `p mod N = K − 1`: dealt out in turn, so that each shard gets a share of every
//! agent and condition, and the shards take about as long. A shard babbles only the networks
//! its units use (and the plan needs); a network babbled by two shards is the same bytes,
//! which the merge checks.

use super::invocation::{self, Invocation};
use super::manifest::read_manifest;
use super::rows::ExpRow;
use super::{EPISODES, ExperimentError, MANIFEST, Manifest, Outcome, RunConfig, Unit, io_err};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use soda_runner::results::read_rows;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Shard `index` of `count` (1 ≤ index ≤ count).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct Shard {
    /// Which share, from 1.
    pub index: u32,
    /// How many shares.
    pub count: u32,
}

impl Shard {
    /// Whether the unit at plan position `position` is this shard's.
    pub fn holds(&self, position: usize) -> bool {
        position % self.count as usize == (self.index - 1) as usize
    }

    /// The units of `units` this shard holds, in plan order.
    pub fn units(&self, units: &[Unit]) -> Vec<Unit> {
        units.iter().enumerate().filter(|(p, _)| self.holds(*p)).map(|(_, u)| u.clone()).collect()
    }
}

impl std::fmt::Display for Shard {
    /// As `--shard` takes it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The most shards of one experiment.
pub const MAX_SHARDS: u32 = 10_000;

/// Parses `--shard K/N` (a clap value parser).
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    let form = "give K/N, shard K of N, with 1 ≤ K ≤ N, e.g. --shard 1/2";
    let (k, n) = s.split_once('/').ok_or_else(|| format!("`{s}` has no `/`; fix: {form}"))?;
    let whole =
        |t: &str| t.trim().parse::<u32>().map_err(|_| format!("`{t}` in `{s}` is not a whole number; fix: {form}"));
    let (index, count) = (whole(k)?, whole(n)?);
    if count == 0 || count > MAX_SHARDS {
        return Err(format!("`{s}`: N must be 1 to {MAX_SHARDS}; fix: {form}"));
    }
    if index == 0 || index > count {
        return Err(format!("`{s}`: K must be 1 to N = {count}; fix: {form}"));
    }
    Ok(Shard { index, count })
}

/// One shard folder read for a merge.
struct Part {
    dir: PathBuf,
    manifest: Manifest,
    shard: Shard,
}

fn bad(dir: &Path, problem: String) -> ExperimentError {
    ExperimentError::Merge { shard: dir.to_owned(), problem }
}

/// Merges the shard folders `shards` of one experiment into `out`, which must not hold results.
/// Refuses, naming the shard and the difference, shards of different experiments (config, seed,
/// code version, plan), a shard missing or given twice, and a shard whose units are not all
/// complete. Writes `episodes.csv`, `manifest.json`, the figures and `summary.md` as an
/// unsharded run of the same command does, and `invocation.json` afresh.
pub fn merge(out: &Path, shards: &[PathBuf], command_line: &[String]) -> Result<Outcome, ExperimentError> {
    let started = Instant::now();
    let Some(first_dir) = shards.first() else {
        return Err(bad(out, "no shard folders were given; fix: list every shard's folder after OUT".into()));
    };
    let mut parts = Vec::with_capacity(shards.len());
    for dir in shards {
        let path = dir.join(MANIFEST);
        if !path.is_file() {
            return Err(bad(dir, format!("it has no {MANIFEST}; fix: pass the --out folder of a `--shard K/N` run")));
        }
        let manifest = read_manifest(&path)?;
        let Some(shard) = manifest.shard else {
            return Err(bad(dir, "it is an unsharded run, not a shard; fix: pass only `--shard K/N` folders".into()));
        };
        parts.push(Part { dir: dir.clone(), manifest, shard });
    }
    // One experiment: everything but the shard the same as the first shard's.
    let first = &parts[0];
    let count = first.shard.count;
    for p in &parts[1..] {
        let differs = |what: &str, a: String, b: String| {
            bad(&p.dir, format!("its {what} ({b}) differs from that of {} ({a})", first_dir.display()))
        };
        if p.manifest.config != first.manifest.config {
            let field = super::manifest::first_difference(&first.manifest.config, &p.manifest.config);
            return Err(differs("config", format!("`{field}` as there"), format!("`{field}`")));
        }
        let version = |m: &Manifest| {
            let commit = m.git_commit.as_deref().unwrap_or("(no commit)");
            format!("{} {commit}, results version {}", m.version, m.results_version)
        };
        if version(&p.manifest) != version(&first.manifest) {
            return Err(differs("code version", version(&first.manifest), version(&p.manifest)));
        }
        if p.manifest.units != first.manifest.units || p.manifest.choices != first.manifest.choices {
            return Err(differs("plan", "the plan there".into(), "another plan".into()));
        }
        if p.manifest.sets != first.manifest.sets {
            return Err(differs("--set flags", first.manifest.sets.join(" "), p.manifest.sets.join(" ")));
        }
    }
    // Every unit of the plan in exactly one shard. Shards of different counts may be mixed
    // (shard K/N is shards K, K + N, … of M·N), as long as they neither overlap nor leave a gap.
    let units = &first.manifest.units;
    for (position, u) in units.iter().enumerate() {
        let holders: Vec<&Part> = parts.iter().filter(|p| p.shard.holds(position)).collect();
        let unit = || format!("plan position {position}, unit trial {}", u.trial_id);
        match holders.as_slice() {
            [_] => {}
            [] => {
                let index = position as u32 % count + 1;
                return Err(bad(
                    first_dir,
                    format!(
                        "shard {index}/{count} is missing ({} is in no shard given); fix: run it \
                         (`--shard {index}/{count}`) and pass its folder",
                        unit()
                    ),
                ));
            }
            [a, b, ..] if a.shard == b.shard => {
                return Err(bad(
                    &b.dir,
                    format!("it is shard {}, as {} is; fix: pass each shard once", b.shard, a.dir.display()),
                ));
            }
            [a, b, ..] => {
                return Err(bad(
                    &b.dir,
                    format!(
                        "shard {} overlaps shard {} of {} (both hold {}); fix: pass each unit's shard once",
                        b.shard,
                        a.shard,
                        a.dir.display(),
                        unit()
                    ),
                ));
            }
        }
    }

    // Every shard's units complete, each row of a unit it holds.
    let mut rows: Vec<ExpRow> = Vec::new();
    for p in &parts {
        let held = p.shard.units(units);
        let csv = p.dir.join(EPISODES);
        let got = if csv.exists() { read_rows::<ExpRow>(&csv)? } else { Vec::new() };
        let (kept, pending) = super::split_complete(got, &held, &csv)?;
        if let Some(&i) = pending.first() {
            return Err(bad(
                &p.dir,
                format!(
                    "shard {} is not finished: unit trial {} ({} {}) and {} more lack episodes; fix: rerun it with --resume there",
                    p.shard,
                    held[i].trial_id,
                    held[i].agent,
                    held[i].condition,
                    pending.len() - 1
                ),
            ));
        }
        rows.extend(kept);
    }

    // The merged folder: the networks, then the rows in plan order and the report.
    let config: RunConfig = first.manifest.config.clone();
    if out.join(EPISODES).exists() || out.join(MANIFEST).exists() {
        return Err(ExperimentError::Exists { out: out.to_owned() });
    }
    std::fs::create_dir_all(out.join("gng")).map_err(io_err(out))?;
    for g in 0..config.protocol.networks {
        copy_network(out, g, &parts)?;
    }
    let manifest = Manifest { shard: None, ..first.manifest.clone() };
    super::manifest::write_manifest(&out.join(MANIFEST), &manifest)?;
    invocation::append(out, Invocation { merged_from: shards.to_vec(), ..Invocation::now(command_line, false) }, true)?;
    let csv = out.join(EPISODES);
    super::stages::rewrite(&csv, &rows)?;
    // The merged folder's stages never run, but its report opens the map as they would.
    let staged = RunConfig { map: super::check_map(&config, out, true)?, ..config.clone() };
    let mut outcome = super::finish(&config, &staged, out, &manifest)?;
    outcome.wall_seconds = started.elapsed().as_secs_f64();
    invocation::finish(out, outcome.wall_seconds)?;
    Ok(outcome)
}

/// Copies network `g` into `out` from a shard that babbled it; every shard that did must hold
/// the same bytes.
fn copy_network(out: &Path, g: u32, parts: &[Part]) -> Result<(), ExperimentError> {
    let dest = super::network_path(out, g);
    let mut have: Option<(Vec<u8>, &Path)> = None;
    for p in parts {
        let src = super::network_path(&p.dir, g);
        if !src.is_file() {
            continue;
        }
        let bytes = std::fs::read(&src).map_err(io_err(&src))?;
        match &have {
            None => have = Some((bytes, &p.dir)),
            Some((b, from)) if *b != bytes => {
                return Err(bad(
                    &p.dir,
                    format!("its network {} differs from that of {}", src.display(), from.display()),
                ));
            }
            Some(_) => {}
        }
    }
    let Some((bytes, _)) = have else {
        return Err(bad(out, format!("no shard holds network {g} (gng/gng-{g}.gng); fix: pass every shard's folder")));
    };
    std::fs::write(&dest, bytes).map_err(io_err(&dest))
}

#[cfg(test)]
mod tests {
    use super::super::{Backend, Kind, Scale, Settings, run};
    use super::*;
    use std::collections::BTreeMap;

    fn settings(kind: Kind, out: &Path, shard: Option<Shard>, seed: u64) -> Settings {
        Settings {
            kind,
            scale: Scale::Test,
            out: out.to_owned(),
            seed,
            resume: false,
            pipelines: 1,
            command_line: vec!["test".into()],
            shard,
            progress: false,
            backend: Backend::InProcess,
            sets: vec![],
        }
    }

    /// The files a merge must give as a whole run does: rows, manifest, summary, figures, networks.
    fn report_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
        let mut files = BTreeMap::new();
        for sub in ["", "gng"] {
            for e in std::fs::read_dir(dir.join(sub)).unwrap().flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if e.path().is_file() && name != invocation::INVOCATION {
                    files.insert(format!("{sub}/{name}"), std::fs::read(e.path()).unwrap());
                }
            }
        }
        files
    }

    #[test]
    fn shards_merged_give_the_whole_runs_files_byte_for_byte() {
        let dir = tempfile::tempdir().unwrap();
        for kind in [Kind::Tmaze, Kind::Tf, Kind::Hc, Kind::Aces] {
            let at = |name: &str| dir.path().join(format!("{kind}-{name}"));
            run(&settings(kind, &at("whole"), None, 3)).unwrap();
            let (s1, s2) = (Some(Shard { index: 1, count: 2 }), Some(Shard { index: 2, count: 2 }));
            let o2 = run(&settings(kind, &at("2"), s2, 3)).unwrap();
            let o1 = run(&settings(kind, &at("1"), s1, 3)).unwrap();
            assert!(o1.figures.is_empty() && o1.summary.contains("Shard 1/2"), "{kind}: a shard draws no figures");
            assert!(o1.rows > 0 && o2.rows > 0, "{kind}: each shard holds some units");
            let merged = merge(&at("merged"), &[at("2"), at("1")], &["merge".into()]).unwrap();
            assert_eq!(merged.rows, o1.rows + o2.rows);
            let (want, got) = (report_files(&at("whole")), report_files(&at("merged")));
            assert_eq!(want.keys().collect::<Vec<_>>(), got.keys().collect::<Vec<_>>(), "{kind}: the same files");
            for (name, bytes) in &want {
                assert!(got[name] == *bytes, "{kind}: {name} differs between the whole run and the merge");
            }
            let inv = invocation::read(&at("merged")).unwrap().invocations;
            assert_eq!((inv.len(), inv[0].merged_from.len()), (1, 2), "{kind}: the merge's own record");
        }
    }

    #[test]
    fn a_merge_refuses_shards_that_do_not_make_one_experiment() {
        let dir = tempfile::tempdir().unwrap();
        let at = |name: &str| dir.path().join(name);
        let shard = |index, count| Some(Shard { index, count });
        run(&settings(Kind::Tf, &at("1"), shard(1, 2), 3)).unwrap();
        run(&settings(Kind::Tf, &at("2"), shard(2, 2), 3)).unwrap();
        run(&settings(Kind::Tf, &at("2-seed4"), shard(2, 2), 4)).unwrap();
        run(&settings(Kind::Tf, &at("2-of-3"), shard(2, 3), 3)).unwrap();
        run(&settings(Kind::Tf, &at("whole"), None, 3)).unwrap();
        // Shard 2 cut short: its last unit lacks episodes.
        std::fs::create_dir_all(at("2-cut/gng")).unwrap();
        for f in [MANIFEST, "gng/gng-0.gng"] {
            std::fs::copy(at("2").join(f), at("2-cut").join(f)).unwrap();
        }
        let rows = std::fs::read_to_string(at("2").join(EPISODES)).unwrap();
        let cut: Vec<&str> = rows.lines().collect();
        std::fs::write(at("2-cut").join(EPISODES), cut[..cut.len() - 1].join("\n") + "\n").unwrap();

        let refused = |shards: &[&str], want: &[&str]| {
            let out = at(&format!("out-{}", shards.join("+")));
            let dirs: Vec<PathBuf> = shards.iter().map(|s| at(s)).collect();
            let e = merge(&out, &dirs, &[]).unwrap_err().to_string();
            for w in want {
                assert!(e.contains(w), "{shards:?}: `{w}` not in: {e}");
            }
            assert!(!out.join(MANIFEST).exists(), "{shards:?}: a refused merge writes no manifest");
        };
        refused(&["1"], &["shard 2/2 is missing", "fix: run it (`--shard 2/2`)"]);
        refused(&["1", "1"], &["it is shard 1/2, as", "fix: pass each shard once"]);
        refused(&["1", "2-seed4"], &["2-seed4", "config", "`seed`"]);
        // Shard 2/3 holds positions 1, 4, …: position 3 is in neither, 4 in both.
        refused(&["1", "2-of-3"], &["shard 2/2 is missing", "plan position 3", "fix: run it (`--shard 2/2`)"]);
        refused(&["1", "2", "2-of-3"], &["2-of-3", "shard 2/3 overlaps shard 2/2", "plan position 1"]);
        refused(&["1", "2-cut"], &["2-cut", "shard 2/2 is not finished", "fix: rerun it with --resume there"]);
        refused(&["1", "whole"], &["whole", "an unsharded run, not a shard"]);
        refused(&["1", "nowhere"], &["nowhere", "no manifest.json"]);
        merge(&at("ok"), &[at("1"), at("2")], &[]).unwrap();
        let e = merge(&at("ok"), &[at("1"), at("2")], &[]).unwrap_err().to_string();
        assert!(e.contains("already holds results"), "{e}");
    }

    /// Shard K/N is shards K, K + N, … of M·N: a run split one way, then the rest another,
    /// merges to the whole run's bytes.
    #[test]
    fn shards_of_different_counts_merge_when_they_cover_the_plan_once() {
        let dir = tempfile::tempdir().unwrap();
        let at = |name: &str| dir.path().join(name);
        run(&settings(Kind::Tf, &at("whole"), None, 3)).unwrap();
        let pieces = [(1, 2), (2, 4), (4, 4)];
        for (index, count) in pieces {
            let o = run(&settings(Kind::Tf, &at(&format!("{index}-of-{count}")), Some(Shard { index, count }), 3));
            assert!(o.unwrap().rows > 0, "shard {index}/{count} holds some units");
        }
        let dirs: Vec<PathBuf> = pieces.iter().map(|(i, c)| at(&format!("{i}-of-{c}"))).collect();
        merge(&at("merged"), &dirs, &["merge".into()]).unwrap();
        let (want, got) = (report_files(&at("whole")), report_files(&at("merged")));
        assert_eq!(want.keys().collect::<Vec<_>>(), got.keys().collect::<Vec<_>>());
        for (name, bytes) in &want {
            assert!(got[name] == *bytes, "{name} differs between the whole run and the mixed merge");
        }
    }

    #[test]
    fn shards_parse_and_deal_the_plan_out_in_turn() {
        assert_eq!(parse_shard("2/3").unwrap(), Shard { index: 2, count: 3 });
        assert_eq!(parse_shard("2/3").unwrap().to_string(), "2/3");
        for (bad, want) in [
            ("3", "has no `/`"),
            ("0/2", "K must be 1 to N = 2"),
            ("3/2", "K must be 1 to N = 2"),
            ("1/0", "N must be 1 to 10000"),
            ("a/2", "`a` in `a/2` is not a whole number"),
        ] {
            let e = parse_shard(bad).unwrap_err();
            assert!(e.contains(want) && e.contains("fix: give K/N"), "{bad}: {e}");
        }
        let shards: Vec<Shard> = (1..=3).map(|index| Shard { index, count: 3 }).collect();
        for p in 0..10 {
            assert_eq!(shards.iter().filter(|s| s.holds(p)).count(), 1, "position {p} is in exactly one shard");
        }
        assert!(shards[0].holds(0) && shards[1].holds(1) && shards[2].holds(2) && shards[0].holds(3));
    }
}
