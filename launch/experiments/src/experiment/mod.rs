//! The paper's four experiments (§4.2–4.4), each from one call: `tf`, `hc`,
//! `tmaze`, `aces`.
//!
//! An experiment runs in stages, each through the multi-process pipeline
//! ([`soda_pipeline::run::run_pipeline`]):
//!
//! 1. **babbling** trains the experiment's G networks (one slot each), saved in `gng/`;
//! 2. **units**: every trial of every agent and condition is one *unit*, one pipeline slot with
//!    its own global trial id (the key of all its random streams), so a unit's episodes
//!    depend only on the run seed and its id, never on which pipeline or slot ran it;
//! 3. **report**: figures (SVG + PNG) and `summary.md` from `episodes.csv`.
//!
//! Trial ids: babbling network `g` is trial `g`; unit `k` of the plan is trial `G + k`.
//!
//! `episodes.csv` gets one row per finished episode, flushed as it arrives. On `--resume` the
//! rows of complete units are kept, the rows of a partial unit are dropped and the unit is
//! rerun from its start (it is deterministic), so no row is lost or duplicated; networks already
//! saved are not babbled again. When all units are done the file is rewritten in plan order,
//! so two runs with the same seed give byte-identical files however they were interrupted.

mod hc;
mod nav;
pub mod overrides;
pub mod protocol;
pub mod rows;
mod tf;
pub mod trace;

use crate::plot::{PlotError, Written};
use soda_runner::results::{CsvWriter, ResultsError, read_rows};
use soda_runner::spec::{AgentSpec, ClockStart, PerceptionSpec, RunSpec, SlotSpec, SpecError};
pub use protocol::{Protocol, Scale};
use rows::ExpRow;
use serde::{Deserialize, Serialize};
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::EpisodeRecord;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The file names of an experiment folder.
pub const EPISODES: &str = "episodes.csv";
pub const MANIFEST: &str = "manifest.json";
pub const SUMMARY: &str = "summary.md";

/// Which experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// §4.2, Figs. 3–4: learned vs open-loop trajectory following from three T-maze places.
    Tf,
    /// §4.3, Fig. 5: learned vs hard-coded hill climbing on three features.
    Hc,
    /// §4.4, Figs. 6–7: T-maze navigation with primitives, macros and options.
    Tmaze,
    /// §4.4, Figs. 8–9: navigation on the ACES office floor, options vs primitives.
    Aces,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Tf => "tf",
            Kind::Hc => "hc",
            Kind::Tmaze => "tmaze",
            Kind::Aces => "aces",
        }
    }
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What went wrong, and where.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Results(#[from] ResultsError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error(transparent)]
    Spec(#[from] SpecError),
    #[error(transparent)]
    Model(#[from] soda_perception::ModelError),
    #[error(transparent)]
    Map(#[from] soda_sim::MapError),
    #[error("{out} already holds results of an experiment: pass --resume to continue them, or choose another --out")]
    Exists { out: PathBuf },
    #[error("{path}: cannot resume: {problem}; use another --out, or delete the folder to start over")]
    Mismatch { path: PathBuf, problem: String },
    #[error("pipeline stage `{stage}` (run folder {folder}): {message}")]
    Pipeline { stage: String, folder: PathBuf, message: String },
    #[error("{experiment}: {problem}; fix: {fix}")]
    Invalid { experiment: Kind, problem: String, fix: String },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ExperimentError + '_ {
    move |source| ExperimentError::Io { path: path.to_owned(), source }
}

/// How to run an experiment.
#[derive(Debug, Clone)]
pub struct Settings {
    pub kind: Kind,
    pub scale: Scale,
    /// The experiment folder.
    pub out: PathBuf,
    pub seed: u64,
    pub resume: bool,
    /// Pipelines side by side (a speed knob only: results do not depend on it).
    pub pipelines: usize,
    /// The command line, recorded in the manifest.
    pub command_line: Vec<String>,
    /// Show a progress bar.
    pub progress: bool,
    pub backend: Backend,
    /// `PATH=VALUE` changes to the scale's configuration ([`overrides`]), in order.
    pub sets: Vec<String>,
}

impl Settings {
    /// The `--set` flags, each with a leading space, for a command line that repeats the run.
    pub fn set_flags(&self) -> String {
        self.sets.iter().map(|s| format!(" --set {s}")).collect()
    }
}

/// How stages run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// The multi-process pipeline over iceoryx2 (what users run).
    Pipeline,
    /// The in-process reference runner, one thread per pipeline: the same numbers, for checks.
    InProcess,
}

/// Everything that fixes an experiment's results: compared with the manifest on `--resume`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    pub experiment: Kind,
    pub scale: Scale,
    pub seed: u64,
    pub map: String,
    pub sim: SimConfig,
    pub agent: AgentConfig,
    pub gng: GngParams,
    pub protocol: Protocol,
}

impl RunConfig {
    /// The paper's configuration of experiment `kind` at `scale`.
    pub fn new(kind: Kind, scale: Scale, seed: u64) -> Self {
        let mut sim = SimConfig::default();
        let mut agent = AgentConfig::default();
        let map = match kind {
            Kind::Aces => {
                // §4.4: 500 mm/s, 10 m position tiles, 30,000-step timeout.
                sim.forward_speed = 0.5;
                sim.tile_size = Some(10.0);
                agent.nav.timeout = 30_000;
                agent.nav.use_tile = true;
                "aces"
            }
            _ => "tmaze",
        };
        let protocol = Protocol::new(kind, scale);
        if let Some(t) = protocol.timeout_override {
            agent.nav.timeout = t;
        }
        agent.hc.max_steps = protocol.hc_max_steps;
        let mut gng = GngParams::soda_laser();
        if let Some(n) = protocol.max_units {
            gng.max_units = n;
        }
        Self { experiment: kind, scale, seed, map: map.into(), sim, agent, gng, protocol }
    }
}

/// One trial of one agent in one condition: one pipeline slot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    pub trial_id: u64,
    pub agent: String,
    pub condition: String,
    pub gng: u32,
    pub trial: u32,
    pub episodes: u32,
    pub spec: AgentSpec,
}

/// The manifest: the config, the plan, and how to repeat the run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Manifest {
    pub config: RunConfig,
    pub command_line: Vec<String>,
    pub version: String,
    /// The commit the binary was built from, when the build could ask git.
    pub git_commit: Option<String>,
    /// The babbled networks, by index.
    pub networks: Vec<PathBuf>,
    /// Choices made from the networks (the HC experiment's features), as text.
    pub choices: BTreeMap<String, String>,
    pub units: Vec<Unit>,
}

/// What the stages hand the report.
pub struct Context<'a> {
    pub config: &'a RunConfig,
    pub out: &'a Path,
    pub units: &'a [Unit],
    pub networks: &'a [PathBuf],
    pub choices: &'a BTreeMap<String, String>,
}

/// A finished experiment.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub out: PathBuf,
    pub rows: usize,
    pub figures: Vec<Written>,
    /// The text of `summary.md`.
    pub summary: String,
    pub wall_seconds: f64,
}

/// Runs an experiment into `settings.out` (or resumes it) and writes its report.
pub fn run(settings: &Settings) -> Result<Outcome, ExperimentError> {
    let started = Instant::now();
    let config = overrides::apply(RunConfig::new(settings.kind, settings.scale, settings.seed), &settings.sets)?;
    let out = settings.out.as_path();
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let manifest_path = out.join(MANIFEST);
    let csv = out.join(EPISODES);
    if settings.resume {
        if manifest_path.exists() {
            let old = read_manifest(&manifest_path)?;
            check_same_config(&manifest_path, &old.config, &config)?;
        }
    } else if csv.exists() || manifest_path.exists() {
        return Err(ExperimentError::Exists { out: out.to_owned() });
    }
    let mut manifest = Manifest {
        config: config.clone(),
        command_line: settings.command_line.clone(),
        version: env!("CARGO_PKG_VERSION").into(),
        git_commit: option_env!("SODA_GIT_COMMIT").map(str::to_owned),
        networks: Vec::new(),
        choices: BTreeMap::new(),
        units: Vec::new(),
    };
    write_manifest(&manifest_path, &manifest)?;

    let networks = babble(&config, settings)?;
    manifest.networks = networks.clone();
    let (units, choices) = match config.experiment {
        Kind::Tf => (tf::plan(&config, &networks)?, BTreeMap::new()),
        Kind::Hc => hc::plan(&config, &networks)?,
        Kind::Tmaze | Kind::Aces => (nav::plan(&config, &networks), BTreeMap::new()),
    };
    manifest.units = units.clone();
    manifest.choices = choices.clone();
    write_manifest(&manifest_path, &manifest)?;

    run_units(&config, settings, &units, &csv)?;
    let rows = canonicalise(&csv, &units)?;

    let ctx = Context { config: &config, out, units: &units, networks: &networks, choices: &choices };
    let (figures, body) = match config.experiment {
        Kind::Tf => tf::report(&ctx, &rows)?,
        Kind::Hc => hc::report(&ctx, &rows)?,
        Kind::Tmaze | Kind::Aces => nav::report(&ctx, &rows)?,
    };
    let wall_seconds = started.elapsed().as_secs_f64();
    let summary = format!(
        "{body}\n---\nSeed {}, scale `{}`, {} rows in `{EPISODES}`; this invocation took {:.0} s of wall time{}.\n\
         Repeat with: `soda experiment {} --scale {} --seed {}{}`.\n",
        config.seed,
        config.scale.name(),
        rows.len(),
        wall_seconds,
        if settings.resume { " (resumed)" } else { "" },
        config.experiment,
        config.scale.name(),
        config.seed,
        settings.set_flags()
    );
    let path = out.join(SUMMARY);
    std::fs::write(&path, &summary).map_err(io_err(&path))?;
    Ok(Outcome { out: out.to_owned(), rows: rows.len(), figures, summary, wall_seconds })
}

fn read_manifest(path: &Path) -> Result<Manifest, ExperimentError> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    serde_json::from_str(&text)
        .map_err(|e| ExperimentError::Mismatch { path: path.to_owned(), problem: format!("the manifest does not parse ({e})") })
}

fn write_manifest(path: &Path, m: &Manifest) -> Result<(), ExperimentError> {
    let text = serde_json::to_string_pretty(m).map_err(|e| ExperimentError::Io { path: path.to_owned(), source: e.into() })?;
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text).map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// Refuses to resume a folder made with another config, naming the first part that differs.
fn check_same_config(path: &Path, old: &RunConfig, new: &RunConfig) -> Result<(), ExperimentError> {
    let a = serde_json::to_value(old).unwrap_or_default();
    let b = serde_json::to_value(new).unwrap_or_default();
    if a == b {
        return Ok(());
    }
    let what = match (&a, &b) {
        (serde_json::Value::Object(x), serde_json::Value::Object(y)) => {
            x.keys().find(|k| x.get(*k) != y.get(*k)).cloned().unwrap_or_else(|| "config".into())
        }
        _ => "config".into(),
    };
    Err(ExperimentError::Mismatch {
        path: path.to_owned(),
        problem: format!("its `{what}` differs from this command's (it was {}, now {})", short(a.get(&what)), short(b.get(&what))),
    })
}

fn short(v: Option<&serde_json::Value>) -> String {
    let s = v.map(|v| v.to_string()).unwrap_or_else(|| "absent".into());
    if s.len() > 80 { format!("{}…", &s[..s.char_indices().nth(80).map_or(s.len(), |(i, _)| i)]) } else { s }
}

/// The path of network `g`.
pub fn network_path(out: &Path, g: u32) -> PathBuf {
    out.join("gng").join(format!("gng-{g}.gng"))
}

/// Stage 1: babbles every network not yet saved; returns the paths of all.
fn babble(config: &RunConfig, settings: &Settings) -> Result<Vec<PathBuf>, ExperimentError> {
    let p = &config.protocol;
    let dir = settings.out.join("gng");
    std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
    let paths: Vec<PathBuf> = (0..p.networks).map(|g| network_path(&settings.out, g)).collect();
    let agent = if p.babble_options { AgentSpec::BabbleOptions } else { AgentSpec::BabblePrimitive };
    let slots: Vec<SlotSpec> = (0..p.networks)
        .filter(|&g| !paths[g as usize].exists())
        .map(|g| SlotSpec { trial: u64::from(g), agent: agent.clone(), perception: PerceptionSpec::Train { save_to: paths[g as usize].clone() } })
        .collect();
    if !slots.is_empty() {
        let bar = spinner(settings, format!("babbling {} network(s) for {} steps", slots.len(), p.babble_steps));
        // A babbling walk is one episode of `nav.timeout` steps.
        let mut agent = config.agent.clone();
        agent.nav.timeout = p.babble_steps;
        run_stage(config, &agent, settings, "babble", slots, 1, |_| {})?;
        bar.finish_and_clear();
        if let Some(missing) = paths.iter().find(|p| !p.exists()) {
            return Err(ExperimentError::Pipeline {
                stage: "babble".into(),
                folder: settings.out.join("runs").join("babble"),
                message: format!("the run ended without saving {}", missing.display()),
            });
        }
    }
    Ok(paths)
}

/// Runs one stage's slots. The one place that knows how a stage is executed.
fn run_stage(
    config: &RunConfig,
    agent: &AgentConfig,
    settings: &Settings,
    stage: &str,
    slots: Vec<SlotSpec>,
    episodes: u32,
    on_record: impl FnMut(&EpisodeRecord),
) -> Result<(), ExperimentError> {
    let folder = settings.out.join("runs").join(stage);
    // The stage folder is scratch: its own episodes.csv would otherwise keep an interrupted
    // attempt's rows beside the rerun's.
    if folder.exists() {
        std::fs::remove_dir_all(&folder).map_err(io_err(&folder))?;
    }
    let spec = RunSpec {
        run_id: 0,
        seed: config.seed,
        map: config.map.clone(),
        sim: config.sim.clone(),
        agent: agent.clone(),
        gng: config.gng.clone(),
        episodes,
        max_ticks: None,
        pipelines: RunSpec::layout(slots, settings.pipelines.max(1), None)?,
        out: folder.clone(),
        trace: None,
        clock: ClockStart::Headless,
    };
    let failed = |message: String| ExperimentError::Pipeline { stage: stage.into(), folder: folder.clone(), message };
    match settings.backend {
        Backend::Pipeline => soda_pipeline::run::run_pipeline(&spec, on_record).map(|_| ()).map_err(|e| failed(format!("{e:#}"))),
        Backend::InProcess => soda_runner::run_spec(&spec, on_record).map_err(|e| failed(e.to_string())),
    }
}

/// Splits the rows already on disk into those of complete units (kept) and the units to
/// (re)run. A unit is complete when it has exactly episodes `0..episodes`, each once, with
/// its labels. Rows of no unit of the plan are an error: the file belongs to another plan.
pub fn split_complete(rows: Vec<ExpRow>, units: &[Unit], path: &Path) -> Result<(Vec<ExpRow>, Vec<usize>), ExperimentError> {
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
            && rs.iter().enumerate().all(|(e, r)| r.episode as usize == e && r.agent == u.agent && r.condition == u.condition);
        if complete {
            kept.extend(rs);
        } else {
            pending.push(i);
        }
    }
    Ok((kept, pending))
}

/// Rewrites `path` with exactly `rows` (atomically: a temporary file, then a rename).
fn rewrite(path: &Path, rows: &[ExpRow]) -> Result<(), ExperimentError> {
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
fn run_units(config: &RunConfig, settings: &Settings, units: &[Unit], csv: &Path) -> Result<(), ExperimentError> {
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
        run_stage(config, &config.agent, settings, &stage, slots, episodes, |rec| {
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
fn canonicalise(csv: &Path, units: &[Unit]) -> Result<Vec<ExpRow>, ExperimentError> {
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

/// The rows of each unit, in plan order (rows are in plan order after [`canonicalise`]).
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

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(id: u64, episodes: u32) -> Unit {
        Unit { trial_id: id, agent: "options".into(), condition: "-".into(), gng: 0, trial: id as u32, episodes, spec: AgentSpec::Nav(soda_shared::NavAgent::Options) }
    }

    fn row(id: u64, episode: u32) -> ExpRow {
        ExpRow {
            experiment: "tmaze".into(),
            agent: "options".into(),
            condition: "-".into(),
            gng: 0,
            trial: id as u32,
            trial_id: id,
            episode,
            steps: 10 + episode as u64,
            decisions: 2,
            ret: -1.0,
            outcome: 0,
            end_pose: [0.0; 3],
            max_feature: 0.0,
        }
    }

    #[test]
    fn complete_units_are_kept_and_partial_ones_rerun() {
        let units = [unit(3, 2), unit(4, 2), unit(5, 2)];
        // Unit 3 complete (out of order), unit 4 has one episode, unit 5 none.
        let rows = vec![row(3, 1), row(4, 0), row(3, 0)];
        let (kept, pending) = split_complete(rows, &units, Path::new("e.csv")).unwrap();
        assert_eq!(kept, vec![row(3, 0), row(3, 1)]);
        assert_eq!(pending, vec![1, 2]);
        // A duplicated episode makes a unit partial.
        let (kept, pending) = split_complete(vec![row(3, 0), row(3, 0)], &units[..1], Path::new("e.csv")).unwrap();
        assert!(kept.is_empty());
        assert_eq!(pending, vec![0]);
    }

    #[test]
    fn rows_of_another_plan_are_refused() {
        let err = split_complete(vec![row(9, 0)], &[unit(3, 1)], Path::new("e.csv")).unwrap_err().to_string();
        assert!(err.contains("trial id 9") && err.contains("--out"), "{err}");
    }

    #[test]
    fn canonical_order_follows_the_plan() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(EPISODES);
        let units = [unit(7, 2), unit(2, 1)];
        rewrite(&p, &[row(2, 0), row(7, 1), row(7, 0)]).unwrap();
        let rows = canonicalise(&p, &units).unwrap();
        assert_eq!(rows, vec![row(7, 0), row(7, 1), row(2, 0)]);
        assert_eq!(read_rows::<ExpRow>(&p).unwrap(), rows);
        let by = rows_by_unit(&rows, &units);
        assert_eq!((by[0].len(), by[1].len()), (2, 1));
        // An incomplete unit at the end is an error that says how to go on.
        rewrite(&p, &[row(7, 0)]).unwrap();
        assert!(canonicalise(&p, &units).unwrap_err().to_string().contains("--resume"));
    }

    #[test]
    fn resuming_with_another_config_names_what_differs() {
        let a = RunConfig::new(Kind::Tmaze, Scale::Test, 1);
        let b = RunConfig::new(Kind::Tmaze, Scale::Test, 2);
        check_same_config(Path::new("m.json"), &a, &a).unwrap();
        let err = check_same_config(Path::new("m.json"), &a, &b).unwrap_err().to_string();
        assert!(err.contains("`seed`") && err.contains("it was 1, now 2"), "{err}");
    }

    fn settings(kind: Kind, out: &Path) -> Settings {
        Settings {
            kind,
            scale: Scale::Test,
            out: out.to_owned(),
            seed: 3,
            resume: false,
            pipelines: 2,
            command_line: vec![],
            progress: false,
            backend: Backend::InProcess,
            sets: vec![],
        }
    }

    #[test]
    fn every_experiment_runs_in_process_at_test_scale() {
        let dir = tempfile::tempdir().unwrap();
        for kind in [Kind::Tmaze, Kind::Tf, Kind::Hc, Kind::Aces] {
            let out = dir.path().join(kind.name());
            let o = run(&settings(kind, &out)).unwrap_or_else(|e| panic!("{kind}: {e}"));
            let m = read_manifest(&out.join(MANIFEST)).unwrap();
            assert_eq!(o.rows as u32, m.units.iter().map(|u| u.episodes).sum::<u32>(), "{kind}");
            assert!(out.join(SUMMARY).exists() && !o.figures.is_empty(), "{kind}");
            if std::env::var_os("SODA_EXPERIMENT_KEEP").is_some() {
                let keep = std::path::PathBuf::from("/tmp/soda-exp-keep").join(kind.name());
                let _ = std::fs::create_dir_all(&keep);
                for e in std::fs::read_dir(&out).unwrap().flatten() {
                    if e.path().is_file() {
                        std::fs::copy(e.path(), keep.join(e.file_name())).unwrap();
                    }
                }
            }
        }
    }

    #[test]
    fn set_changes_the_run_and_is_recorded_and_checked_on_resume() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("tmaze");
        let sets = vec!["protocol.episodes=2".to_owned(), "agent.hc.max_steps=7".to_owned()];
        let o = run(&Settings { sets: sets.clone(), ..settings(Kind::Tmaze, &out) }).unwrap();
        let m = read_manifest(&out.join(MANIFEST)).unwrap();
        assert_eq!((m.config.protocol.episodes, m.config.agent.hc.max_steps), (2, Some(7)));
        assert!(m.units.iter().all(|u| u.episodes == 2));
        assert_eq!(o.rows as u32, 2 * m.units.len() as u32);
        assert!(o.summary.contains("--set protocol.episodes=2 --set agent.hc.max_steps=7"), "the repeat line has the --set flags");
        // Resuming without the same --set is refused, naming the difference.
        let e = run(&Settings { resume: true, ..settings(Kind::Tmaze, &out) }).unwrap_err().to_string();
        assert!(e.contains("differs"), "{e}");
        run(&Settings { resume: true, sets, ..settings(Kind::Tmaze, &out) }).unwrap();
    }

    #[test]
    fn aces_uses_the_papers_changes() {
        let c = RunConfig::new(Kind::Aces, Scale::Paper, 0);
        assert_eq!((c.sim.forward_speed, c.sim.tile_size, c.agent.nav.timeout, c.agent.nav.use_tile), (0.5, Some(10.0), 30_000, true));
        assert_eq!(c.map, "aces");
        let t = RunConfig::new(Kind::Tmaze, Scale::Paper, 0);
        assert_eq!((t.sim.forward_speed, t.agent.nav.timeout, t.map.as_str()), (0.25, 10_000, "tmaze"));
    }
}
