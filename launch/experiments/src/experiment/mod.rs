//! The paper's four experiments (§4.2–4.4), each from one call: `tf`, `hc`,
//! `tmaze`, `aces`.
//!
//! An experiment runs in stages, each through the multi-process pipeline
//! ([`soda_pipeline::run::run_pipeline`]):
//!
//! 1. **babbling** trains the experiment's G networks (one slot each), saved in `gng/`;
//! 2. **units**: every trial of every agent and condition is one *unit*, one pipeline slot with
//!    its own global trial id (the key of all its random streams), so a unit's episodes
//!    depend only on the run seed and its id, never on which pipeline or slot ran it; each
//!    learned-options trial's TF and HC options are saved at its end in
//!    `options/trial-<id>.opt` (`soda_agent::pair::file`);
//! 3. **report**: figures (SVG + PNG) and `summary.md` from `episodes.csv`.
//!
//! Trial ids: babbling network `g` is trial `g`; unit `k` of the plan is trial `G + k`.
//!
//! The map is the experiment's own or `--map`; `--start` and `--goal` ([`soda_sim::Placement`])
//! give a bare occupancy grid its start and goals. The manifest records all three under `config`;
//! the stages open `map.toml`, written into the folder with the overrides applied.
//!
//! `episodes.csv` gets one row per finished episode, flushed as it arrives. On `--resume` the
//! rows of complete units are kept, the rows of a partial unit are dropped and the unit is
//! rerun from its start (it is deterministic), so no row is lost or duplicated; networks already
//! saved are not babbled again. When all units are done the file is rewritten in plan order,
//! so two runs with the same seed give byte-identical files however they were interrupted.

pub mod deviation;
mod hc;
pub mod invocation;
mod manifest;
pub use manifest::Manifest;
mod nav;
pub mod overrides;
pub mod protocol;
mod request;
pub mod rows;
pub mod shard;
mod stages;
#[cfg(test)]
mod tests;
mod tf;
pub mod trace;
pub mod variant;

use crate::plot::{PlotError, Written};
pub use deviation::{Deviation, Stance};
pub use protocol::{Protocol, Scale};
pub use request::{ExperimentRequest, MAX_PIPELINES, default_pipelines};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
pub use shard::Shard;
use soda_runner::results::ResultsError;
use soda_runner::spec::{AgentSpec, SpecError};
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_sim::map::{PlaceError, Placement, Region, StartPose};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;
pub use variant::Variant;

/// The file names of an experiment folder.
pub const EPISODES: &str = "episodes.csv";
pub const MANIFEST: &str = "manifest.json";
pub const SUMMARY: &str = "summary.md";

/// Which experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// §4.2, Figs. 3–4: learned vs open-loop trajectory following from three T-maze places.
    Tf,
    /// §4.3, Fig. 5: learned vs hard-coded hill climbing on three features.
    Hc,
    /// §4.4, Figs. 6–7: T-maze navigation with primitives, macros and options.
    Tmaze,
    /// §4.4, Figs. 8–9: navigation in the ACES building (`aces3`), options vs primitives.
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
    #[error(transparent)]
    Place(#[from] PlaceError),
    #[error("{out} already holds results of an experiment: pass --resume to continue them, or choose another --out")]
    Exists { out: PathBuf },
    #[error(
        "--resume: the folder {out} {why}, so there is no run to resume; fix: drop --resume to start afresh there, \
         or pass the --out of the run to continue"
    )]
    NothingToResume { out: PathBuf, why: String },
    #[error("{path}: cannot resume: {problem}; use another --out, or delete the folder to start over")]
    Mismatch { path: PathBuf, problem: String },
    #[error("pipeline stage `{stage}` (run folder {folder}): {message}")]
    Pipeline { stage: String, folder: PathBuf, message: String },
    #[error("{experiment}: {problem}; fix: {fix}")]
    Invalid { experiment: Kind, problem: String, fix: String },
    /// A `--set` that cannot be applied, in the form every command prints.
    #[error(transparent)]
    Set(Box<soda_shared::config::SetError>),
    #[error("merge: shard {shard}: {problem}")]
    Merge { shard: PathBuf, problem: String },
    /// A stage that stopped, with how to go on: its finished rows are kept.
    #[error("{source}\nThe finished episodes are kept in {}; continue with: {resume}", episodes.display())]
    Stopped { source: Box<ExperimentError>, episodes: PathBuf, resume: String },
}

impl From<soda_shared::config::SetError> for ExperimentError {
    fn from(e: soda_shared::config::SetError) -> Self {
        Self::Set(Box::new(e))
    }
}

pub(crate) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ExperimentError + '_ {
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
    /// The command line, recorded in `invocation.json`.
    pub command_line: Vec<String>,
    /// Run only this share of the units (`--shard K/N`), for a later merge.
    pub shard: Option<Shard>,
    /// Show a progress bar.
    pub progress: bool,
    pub backend: Backend,
    /// `PATH=VALUE` changes to the scale's configuration ([`overrides`]), in order.
    pub sets: Vec<String>,
}

impl Settings {
    /// The experiment folder when none is given: `results/<experiment>-<scale>-seed<seed>`.
    pub(crate) fn default_out(kind: Kind, scale: Scale, seed: u64) -> PathBuf {
        PathBuf::from(format!("results/{kind}-{}-seed{seed}", scale.name()))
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunConfig {
    /// The experiment (the first argument of `soda experiment`).
    pub experiment: Kind,
    /// Its size (`--scale`).
    pub scale: Scale,
    /// The run seed (`--seed`): every random stream comes from it and a trial id, so a run
    /// repeats bit for bit.
    pub seed: u64,
    /// The map (`--map`): a built-in name (`tmaze`, `aces`) or a map file (native .toml or
    /// map_server .yaml).
    pub map: String,
    /// `--start`: a start pose replacing the map's (x, y in m; heading in degrees
    /// counter-clockwise from east). A bare occupancy grid has none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<StartPose>,
    /// `--goal`: goal regions added to the map's (a rectangle's edges or a disc, m). Navigation
    /// needs a goal.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub goals: Vec<Region>,
    /// The robot and its world (§4.1).
    pub sim: SimConfig,
    /// The learners: navigation, TF and HC options, babbling (§4.2–4.4).
    pub agent: AgentConfig,
    /// The Growing Neural Gas that learns the scans (§2.1): the laser preset, with the scale's
    /// unit cap.
    pub gng: GngParams,
    /// The experiment's sizes at this scale.
    pub protocol: Protocol,
    /// `--variant`: the named departures from the paper in force, in the order applied (each
    /// is a bundle of `--set`s, applied before the command line's own; [`variant`]).
    #[serde(default)]
    pub variants: Vec<Variant>,
}

impl RunConfig {
    /// The paper's configuration of experiment `kind` at `scale`: its map and configs, with
    /// the changes the scale makes to them (before any `--set`).
    pub fn new(kind: Kind, scale: Scale, seed: u64) -> Self {
        let nav = matches!(kind, Kind::Tmaze | Kind::Aces);
        let (map, sim, mut agent) = match kind {
            // The real building's grid (`maps/README.md`); the hand-drawn `aces` is `--map aces`.
            Kind::Aces => ("aces3", SimConfig::aces(), AgentConfig::aces()),
            _ => ("tmaze", SimConfig::default(), AgentConfig::default()),
        };
        // Eq. 1 is a TF option's only termination: the stall rule (`TfConfig::stall_terminates`,
        // on by default in the agent) is the variant `tf-stall-ends`, on only where a scale
        // names it (`scale_variants`). A learned HC option ends only by Eq. 4 (`HcConfig::
        // max_steps` is none; the cap is the variant `hc-cap-50`). Why: `docs/deviations.md`.
        agent.tf.stall_terminates = false;
        // The test scale shortens navigation episodes to 400 steps.
        if nav && scale == Scale::Test {
            agent.nav.timeout = 400;
        }
        // The paper does not give its networks' size: the quick T-maze caps them at 35 units
        // (why: `Protocol::new`); everywhere else the preset's 100.
        let mut gng = GngParams::soda_laser();
        if (kind, scale) == (Kind::Tmaze, Scale::Quick) {
            gng.max_units = 35;
        }
        let protocol = Protocol::new(kind, scale);
        let c = Self {
            experiment: kind,
            scale,
            seed,
            map: map.into(),
            start: None,
            goals: Vec::new(),
            sim,
            agent,
            gng,
            protocol,
            variants: Vec::new(),
        };
        c.with_variants(Self::scale_variants(kind, scale)).expect("the scales' variants are valid --sets")
    }

    /// The variants a scale applies by default (`summary.md` and the README say so): the quick
    /// navigation runs end a TF option on a stall (`tf-stall-ends`). Measured on the quick T-maze
    /// (seed 1): with Eq. 1 alone, see `docs/deviations.md`.
    pub(crate) fn scale_variants(kind: Kind, scale: Scale) -> &'static [Variant] {
        match (kind, scale) {
            (Kind::Tmaze | Kind::Aces, Scale::Quick) => &[Variant::TfStallEnds],
            _ => &[],
        }
    }

    /// This config with `variants` applied after its own (each variant's `--set`s, in order),
    /// and recorded in [`RunConfig::variants`]. A variant already in force is not applied twice.
    pub(crate) fn with_variants(mut self, variants: &[Variant]) -> Result<Self, ExperimentError> {
        let mut new: Vec<Variant> = Vec::new();
        for &v in variants {
            if !self.variants.contains(&v) && !new.contains(&v) {
                new.push(v);
            }
        }
        let mut c = overrides::apply(self.clone(), &variant::sets_of(&new))?;
        self.variants.extend(new);
        c.variants = self.variants;
        Ok(c)
    }

    /// The choices of ours in force for this config, each beside what the paper says.
    pub fn deviations(&self) -> Vec<Deviation> {
        deviation::in_force(self)
    }

    /// The configuration a command line asks for: the scale's ([`RunConfig::new`]) on `map`
    /// (`None`: the experiment's own) with `--start`/`--goal`, then every `--set` in order.
    pub fn resolve(
        kind: Kind,
        scale: Scale,
        seed: u64,
        map: Option<&str>,
        site: &Placement,
        sets: &[String],
    ) -> Result<Self, ExperimentError> {
        Self::resolve_with_variants(kind, scale, seed, map, site, &[], sets)
    }

    /// [`RunConfig::resolve`] with `--variant`s: applied after the scale, before every `--set`.
    pub(crate) fn resolve_with_variants(
        kind: Kind,
        scale: Scale,
        seed: u64,
        map: Option<&str>,
        site: &Placement,
        variants: &[Variant],
        sets: &[String],
    ) -> Result<Self, ExperimentError> {
        let mut c = Self::new(kind, scale, seed);
        if let Some(m) = map {
            c.map = m.to_owned();
        }
        c.start = site.start;
        c.goals = site.goals.clone();
        overrides::apply(c.with_variants(variants)?, sets)
    }

    /// `--start` and `--goal` as a [`Placement`].
    pub fn placement(&self) -> Placement {
        Placement { start: self.start, goals: self.goals.clone() }
    }

    /// The flags after `soda experiment KIND` that give this config again (with `sets`, the
    /// `--set` flags it came from): `--scale S --seed N [--map M] [--start …] [--goal …]
    /// [--variant …] [--set …]`.
    pub fn repeat_flags(&self, sets: &[String]) -> String {
        let mut f = format!("--scale {} --seed {}", self.scale.name(), self.seed);
        let scale = Self::new(self.experiment, self.scale, self.seed);
        if self.map != scale.map {
            f.push_str(&format!(" --map {}", self.map));
        }
        f.push_str(&self.placement().flags());
        for v in self.variants.iter().filter(|v| !scale.variants.contains(v)) {
            f.push_str(&format!(" --variant {v}"));
        }
        for s in sets {
            f.push_str(&format!(" --set {s}"));
        }
        f
    }
}

/// Checks the map of `config` (with its `--start` and `--goal`) for this experiment: a start
/// that fits the robot, and for navigation a goal. Returns the map the stages open: the
/// config's own, or `out/map.toml` written with the overrides (when `write` is set).
fn check_map(config: &RunConfig, out: &Path, write: bool) -> Result<String, ExperimentError> {
    let site = config.placement();
    let map = site.open(&config.map)?;
    let bad = |problem: String, fix: String| ExperimentError::Invalid { experiment: config.experiment, problem, fix };
    let src = map.source.display();
    if !map.has_start() {
        return Err(bad(
            format!("map {src} has no start pose (a bare occupancy grid)"),
            "pass --start X,Y,THETA_DEG (m, m, degrees counter-clockwise from east), e.g. --start 1.0,2.0,0".into(),
        ));
    }
    let r = config.sim.robot_radius;
    if !map.is_free(map.start.x, map.start.y, r) {
        let what = if config.start.is_some() { "--start" } else { "the map's start" };
        return Err(bad(
            format!(
                "map {src}: {what} ({:.3}, {:.3}) is closer than the robot radius {r} m to a wall",
                map.start.x, map.start.y
            ),
            format!("move {what} at least {r} m from every wall"),
        ));
    }
    if matches!(config.experiment, Kind::Tmaze | Kind::Aces) && map.goals.is_empty() {
        return Err(bad(
            format!("map {src} has no goal region, so no navigation episode could reach one"),
            "pass --goal X0,Y0,X1,Y1 (two opposite corners, m) or --goal X,Y,R (a disc), or add a [[goals]] table to the map".into(),
        ));
    }
    if !write {
        return Ok(config.map.clone());
    }
    Ok(site.write(&config.map, out)?)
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

/// Runs an experiment into `settings.out` (or resumes it) and writes its report: the scale's
/// configuration with `settings.sets` applied, on the experiment's own map.
pub fn run(settings: &Settings) -> Result<Outcome, ExperimentError> {
    let config = overrides::apply(RunConfig::new(settings.kind, settings.scale, settings.seed), &settings.sets)?;
    run_config(settings, config)
}

/// Runs an experiment on a resolved `config` ([`RunConfig::resolve`]) into `settings.out`, or
/// resumes it. `settings.sets` only goes into the summary's repeat line; the experiment, scale
/// and seed must be the config's.
pub(crate) fn run_config(settings: &Settings, config: RunConfig) -> Result<Outcome, ExperimentError> {
    let started = Instant::now();
    if (settings.kind, settings.scale, settings.seed) != (config.experiment, config.scale, config.seed) {
        return Err(ExperimentError::Invalid {
            experiment: config.experiment,
            problem: format!(
                "the settings ask for {} --scale {} --seed {}, the config is {} --scale {} --seed {}",
                settings.kind,
                settings.scale.name(),
                settings.seed,
                config.experiment,
                config.scale.name(),
                config.seed
            ),
            fix: "resolve the config from the same experiment, scale and seed".into(),
        });
    }
    let out = settings.out.as_path();
    let manifest_path = out.join(MANIFEST);
    let csv = out.join(EPISODES);
    if settings.resume {
        if manifest_path.exists() {
            let old = read_manifest(&manifest_path)?;
            check_same_results_version(&manifest_path, old.results_version)?;
            check_same_config(&manifest_path, &old.config, &config)?;
            if old.shard != settings.shard {
                let name = |s: Option<Shard>| s.map_or("the whole run".to_owned(), |s| format!("shard {s}"));
                return Err(ExperimentError::Mismatch {
                    path: manifest_path,
                    problem: format!("it holds {}, this command asks for {}", name(old.shard), name(settings.shard)),
                });
            }
        } else if !csv.exists() {
            let why = if out.is_dir() {
                format!("holds neither {MANIFEST} nor {EPISODES}")
            } else {
                "does not exist".to_owned()
            };
            return Err(ExperimentError::NothingToResume { out: out.to_owned(), why });
        }
    } else if csv.exists() || manifest_path.exists() {
        return Err(ExperimentError::Exists { out: out.to_owned() });
    }
    check_map(&config, out, false)?;
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    invocation::append(out, invocation::Invocation::now(&settings.command_line, settings.resume), false)?;
    // The stages open the map with --start and --goal applied; the manifest keeps the config.
    let staged = RunConfig { map: check_map(&config, out, true)?, ..config.clone() };
    let g_count = config.protocol.networks;
    let mut manifest = Manifest {
        config: config.clone(),
        sets: settings.sets.clone(),
        shard: settings.shard,
        version: env!("CARGO_PKG_VERSION").into(),
        results_version: soda_shared::RESULTS_VERSION,
        git_commit: crate::GIT_COMMIT.map(str::to_owned),
        networks: (0..g_count).map(|g| network_path(Path::new(""), g)).collect(),
        choices: BTreeMap::new(),
        deviations: config.deviations(),
        units: Vec::new(),
    };
    write_manifest(&manifest_path, &manifest)?;

    // A whole run babbles every network; a shard those its units use (and the HC plan reads).
    let networks: Vec<PathBuf> = (0..g_count).map(|g| network_path(out, g)).collect();
    let plan_needs: Vec<u32> = if config.experiment == Kind::Hc { vec![0] } else { Vec::new() };
    babble(&staged, settings, &if settings.shard.is_some() { plan_needs } else { (0..g_count).collect() })?;
    let (units, choices) = match config.experiment {
        Kind::Tf => (tf::plan(&staged, &networks)?, BTreeMap::new()),
        Kind::Hc => hc::plan(&staged, &networks)?,
        Kind::Tmaze | Kind::Aces => (nav::plan(&staged, &networks), BTreeMap::new()),
    };
    manifest.units = units.clone();
    manifest.choices = choices;
    write_manifest(&manifest_path, &manifest)?;

    let Some(shard) = settings.shard else {
        run_units(&staged, settings, &units, &csv, started)?;
        let mut outcome = finish(&config, &staged, out, &manifest)?;
        outcome.wall_seconds = started.elapsed().as_secs_f64();
        invocation::finish(out, outcome.wall_seconds)?;
        return Ok(outcome);
    };
    let held = shard.units(&units);
    let mut used: Vec<u32> = held.iter().map(|u| u.gng).collect();
    used.sort_unstable();
    used.dedup();
    babble(&staged, settings, &used)?;
    run_units(&staged, settings, &held, &csv, started)?;
    let rows = canonicalise(&csv, &held)?;
    let summary = format!(
        "# Shard {shard} of `soda experiment {} {}`\n\nThis folder holds {} of the plan's {} units ({} rows in \
         `{EPISODES}`); the figures and the summary come from the merge of all {} shards:\n\
         `soda experiment merge OUT SHARD-1 … SHARD-{}`.\n",
        config.experiment,
        config.repeat_flags(&manifest.sets),
        held.len(),
        units.len(),
        rows.len(),
        shard.count,
        shard.count,
    );
    let path = out.join(SUMMARY);
    std::fs::write(&path, &summary).map_err(io_err(&path))?;
    let wall_seconds = started.elapsed().as_secs_f64();
    invocation::finish(out, wall_seconds)?;
    Ok(Outcome { out: out.to_owned(), rows: rows.len(), figures: Vec::new(), summary, wall_seconds })
}

/// The report of a folder whose units are all done: the rows in plan order, the figures and
/// `summary.md`. Depends only on the folder's rows and `manifest` (never on how or in how many
/// invocations or shards they were made), so a merge writes what a whole run writes.
/// `staged` is `config` on the map its stages open (`map.toml` with `--start`/`--goal`).
fn finish(config: &RunConfig, staged: &RunConfig, out: &Path, manifest: &Manifest) -> Result<Outcome, ExperimentError> {
    let csv = out.join(EPISODES);
    let units = &manifest.units;
    let rows = canonicalise(&csv, units)?;
    let networks: Vec<PathBuf> = (0..config.protocol.networks).map(|g| network_path(out, g)).collect();
    let ctx = Context { config: staged, out, units, networks: &networks, choices: &manifest.choices };
    let (figures, body) = match config.experiment {
        Kind::Tf => tf::report(&ctx, &rows)?,
        Kind::Hc => hc::report(&ctx, &rows)?,
        Kind::Tmaze | Kind::Aces => nav::report(&ctx, &rows)?,
    };
    let summary = format!(
        "{body}\n{}\n---\nSeed {}, scale `{}`, {} rows in `{EPISODES}`; how and when they were made: `invocation.json`.\n\
         Repeat with: `soda experiment {} {}`.\n",
        deviation::markdown(config, &manifest.deviations),
        config.seed,
        config.scale.name(),
        rows.len(),
        config.experiment,
        config.repeat_flags(&manifest.sets)
    );
    let path = out.join(SUMMARY);
    std::fs::write(&path, &summary).map_err(io_err(&path))?;
    Ok(Outcome { out: out.to_owned(), rows: rows.len(), figures, summary, wall_seconds: 0.0 })
}

use manifest::{check_same_config, check_same_results_version, read_manifest, write_manifest};
use stages::{babble, canonicalise, run_units};
pub use stages::{network_path, options_dir, rows_by_unit, split_complete};
