//! The stages of an experiment: babbling the networks, running the units (resumably,
//! appending rows as episodes finish), and putting the rows in plan order.

use super::rows::ExpRow;
use super::{Backend, ExperimentError, RunConfig, Settings, Unit, invocation, io_err};
use soda_agent::BabbleKind;
use soda_runner::results::{CsvWriter, read_rows};
use soda_runner::spec::{AgentSpec, Layout, PerceptionSpec, RunSpec, Setting, SlotSpec};
use soda_shared::NavAgent;
use soda_shared::msg::EpisodeRecord;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The path of network `g`.
pub fn network_path(out: &Path, g: u32) -> PathBuf {
    out.join("gng").join(format!("gng-{g}.gng"))
}

/// Where each learned-options trial's options are saved at its end: `options/trial-<id>.opt`
/// (`soda_runner::spec::options_path`), `<id>` the unit's trial id.
pub fn options_dir(out: &Path) -> PathBuf {
    out.join("options")
}

/// Stage 1: babbles the networks `which` that are not yet saved.
pub(super) fn babble(config: &RunConfig, settings: &Settings, which: &[u32]) -> Result<(), ExperimentError> {
    let p = &config.protocol;
    let dir = settings.out.join("gng");
    std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
    let missing: Vec<u32> = which.iter().copied().filter(|&g| !network_path(&settings.out, g).exists()).collect();
    if missing.is_empty() {
        return Ok(());
    }
    let walk = if p.babble_options { BabbleKind::TfOptions } else { BabbleKind::Primitive };
    let bar = spinner(settings, format!("babbling {} network(s) for {} steps", missing.len(), p.babble_steps));
    let networks = missing.iter().map(|&g| (u64::from(g), network_path(&settings.out, g)));
    let spec = RunSpec::babble(
        setting(config),
        walk,
        p.babble_steps,
        networks,
        Layout { pipelines: settings.pipelines.max(1), max_slots: None },
        stage_folder(settings, "babble"),
    )?;
    run_stage(config, settings, "babble", &spec, |_| {})?;
    bar.finish_and_clear();
    if let Some(g) = missing.iter().find(|&&g| !network_path(&settings.out, g).exists()) {
        return Err(ExperimentError::Pipeline {
            stage: "babble".into(),
            folder: settings.out.join("runs").join("babble"),
            message: format!("the run ended without saving {}", network_path(&settings.out, *g).display()),
        });
    }
    Ok(())
}

/// What every stage of the experiment is set on.
fn setting(config: &RunConfig) -> Setting {
    Setting {
        map: config.map.clone(),
        seed: config.seed,
        sim: config.sim.clone(),
        agent: config.agent.clone(),
        gng: config.gng.clone(),
    }
}

fn stage_folder(settings: &Settings, stage: &str) -> PathBuf {
    settings.out.join("runs").join(stage)
}

/// Runs one stage's spec. The one place that knows how a stage is executed.
fn run_stage(
    config: &RunConfig,
    settings: &Settings,
    stage: &str,
    spec: &RunSpec,
    on_record: impl FnMut(&EpisodeRecord),
) -> Result<(), ExperimentError> {
    let folder = spec.out.clone();
    // The stage folder is scratch: its own episodes.csv would otherwise keep an interrupted
    // attempt's rows beside the rerun's.
    if folder.exists() {
        std::fs::remove_dir_all(&folder).map_err(io_err(&folder))?;
    }
    let failed = |message: String| ExperimentError::Pipeline { stage: stage.into(), folder: folder.clone(), message };
    match settings.backend {
        Backend::Pipeline => {
            // `soda runs` shows the stage as `<experiment>/<stage>`.
            let label = format!("{}/{stage}", config.experiment.name());
            soda_pipeline::run::run_pipeline_labelled(spec, &label, on_record)
                .map(|_| ())
                .map_err(|e| failed(soda_shared::error::one_line(&e)))
        }
        Backend::InProcess => soda_runner::run_spec(spec, on_record).map_err(|e| failed(e.to_string())),
    }
}

/// Splits the rows already on disk into those of complete units (kept) and the units to
/// (re)run. A unit is complete when it has exactly episodes `0..episodes`, each once, with
/// its labels. Rows of no unit of the plan are an error: the file belongs to another plan.
pub fn split_complete(
    rows: Vec<ExpRow>,
    units: &[Unit],
    path: &Path,
) -> Result<(Vec<ExpRow>, Vec<usize>), ExperimentError> {
    let index: HashMap<u64, usize> = units.iter().enumerate().map(|(i, u)| (u.trial_id, i)).collect();
    let mut by_unit: Vec<Vec<ExpRow>> = vec![Vec::new(); units.len()];
    for r in rows {
        let Some(&i) = index.get(&r.trial_id) else {
            return Err(ExperimentError::Mismatch {
                path: path.to_owned(),
                problem: format!("it has rows of trial id {}, which this experiment's plan does not have", r.trial_id),
            });
        };
        by_unit[i].push(r);
    }
    let mut kept = Vec::new();
    let mut pending = Vec::new();
    for (i, (u, mut rs)) in units.iter().zip(by_unit).enumerate() {
        rs.sort_by_key(|r| r.episode);
        let complete = rs.len() == u.episodes as usize
            && rs
                .iter()
                .enumerate()
                .all(|(e, r)| r.episode as usize == e && r.agent == u.agent && r.condition == u.condition);
        if complete {
            kept.extend(rs);
        } else {
            pending.push(i);
        }
    }
    Ok((kept, pending))
}

/// Rewrites `path` with exactly `rows` (atomically: a temporary file, then a rename).
pub(super) fn rewrite(path: &Path, rows: &[ExpRow]) -> Result<(), ExperimentError> {
    let tmp = path.with_extension("csv.tmp");
    if tmp.exists() {
        std::fs::remove_file(&tmp).map_err(io_err(&tmp))?;
    }
    let mut w = CsvWriter::append_rows::<ExpRow>(&tmp)?;
    for r in rows {
        w.write(r)?;
    }
    drop(w);
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// Stage 2: runs every unit without a complete set of rows, appending rows as episodes finish.
///
/// `started` is when this invocation began: its `seen_seconds` in `invocation.json` follow the rows.
pub(super) fn run_units(
    config: &RunConfig,
    settings: &Settings,
    units: &[Unit],
    csv: &Path,
    started: Instant,
) -> Result<(), ExperimentError> {
    let existing = if csv.exists() { read_rows::<ExpRow>(csv)? } else { Vec::new() };
    let had = existing.len();
    let (kept, pending) = split_complete(existing, units, csv)?;
    if kept.len() != had || !csv.exists() {
        rewrite(csv, &kept)?;
    }
    if pending.is_empty() {
        return Ok(());
    }
    let total: u64 = pending.iter().map(|&i| u64::from(units[i].episodes)).sum();
    let bar = progress(settings, total, units.len(), units.len() - pending.len());
    let mut writer = CsvWriter::append_rows::<ExpRow>(csv)?;
    // Units with the same episode count share one run (a run has one episode count).
    let mut groups: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for &i in &pending {
        groups.entry(units[i].episodes).or_default().push(i);
    }
    let index: HashMap<u64, usize> = units.iter().enumerate().map(|(i, u)| (u.trial_id, i)).collect();
    let mut done_units = units.len() - pending.len();
    let mut seen_at: Option<Instant> = None;
    for (episodes, members) in groups {
        let slots: Vec<SlotSpec> = members
            .iter()
            .map(|&i| {
                let u = &units[i];
                SlotSpec {
                    trial: u.trial_id,
                    agent: u.spec.clone(),
                    perception: PerceptionSpec::Serve { model: network_path(&settings.out, u.gng) },
                }
            })
            .collect();
        let mut failure: Option<ExperimentError> = None;
        let stage = format!("units-{episodes}");
        let learned = slots.iter().any(|s| s.agent == AgentSpec::Nav(NavAgent::Options));
        let mut spec = RunSpec::experiment(
            setting(config),
            slots,
            episodes,
            settings.pipelines.max(1),
            stage_folder(settings, &stage),
        )?;
        if learned {
            let dir = options_dir(&settings.out);
            std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
            spec.options_out = Some(dir);
        }
        run_stage(config, settings, &stage, &spec, |rec| {
            if failure.is_some() {
                return;
            }
            let Some(u) = index.get(&u64::from(rec.trial)).map(|&i| &units[i]) else {
                failure = Some(ExperimentError::Pipeline {
                    stage: stage.clone(),
                    folder: settings.out.join("runs").join(&stage),
                    message: format!("an episode record of trial {}, which no unit has", rec.trial),
                });
                return;
            };
            let row = ExpRow::from_record(config.experiment.name(), &u.agent, &u.condition, u.gng, u.trial, rec);
            if let Err(e) = writer.write(&row) {
                failure = Some(e.into());
                return;
            }
            if seen_at.is_none_or(|t| t.elapsed().as_secs_f64() >= invocation::SEEN_EVERY_S) {
                seen_at = Some(Instant::now());
                if let Err(e) = invocation::seen(&settings.out, started.elapsed().as_secs_f64()) {
                    failure = Some(e);
                    return;
                }
            }
            bar.inc(1);
            if rec.episode + 1 == u.episodes {
                done_units += 1;
                bar.set_message(format!("trials {done_units}/{}", units.len()));
            }
        })?;
        if let Some(e) = failure {
            return Err(e);
        }
    }
    bar.finish_and_clear();
    Ok(())
}

/// Stage 2's end: checks every unit is complete and rewrites the file in plan order.
pub(super) fn canonicalise(csv: &Path, units: &[Unit]) -> Result<Vec<ExpRow>, ExperimentError> {
    let rows = read_rows::<ExpRow>(csv)?;
    let (kept, pending) = split_complete(rows, units, csv)?;
    if let Some(&i) = pending.first() {
        let u = &units[i];
        return Err(ExperimentError::Pipeline {
            stage: format!("units-{}", u.episodes),
            folder: csv.parent().unwrap_or(Path::new(".")).join("runs"),
            message: format!(
                "the run ended but unit {} ({} {} gng {} trial {}) has not all its {} episodes: rerun with --resume",
                u.trial_id, u.agent, u.condition, u.gng, u.trial, u.episodes
            ),
        });
    }
    let order: HashMap<u64, usize> = units.iter().enumerate().map(|(i, u)| (u.trial_id, i)).collect();
    let mut rows = kept;
    rows.sort_by_key(|r| (order[&r.trial_id], r.episode));
    rewrite(csv, &rows)?;
    Ok(rows)
}

fn progress(settings: &Settings, total: u64, units: usize, done: usize) -> indicatif::ProgressBar {
    if !settings.progress {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} episodes, {elapsed} elapsed, ETA {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_message(format!("trials {done}/{units}"));
    bar
}

fn spinner(settings: &Settings, message: String) -> indicatif::ProgressBar {
    if !settings.progress {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_message(message);
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// The rows of each unit, in plan order (rows are in plan order once every unit is complete).
pub fn rows_by_unit<'r>(rows: &'r [ExpRow], units: &[Unit]) -> Vec<&'r [ExpRow]> {
    let mut out = Vec::with_capacity(units.len());
    let mut at = 0;
    for u in units {
        let n = rows[at..].iter().take_while(|r| r.trial_id == u.trial_id).count();
        out.push(&rows[at..at + n]);
        at += n;
    }
    out
}
