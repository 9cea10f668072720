//! `soda babble` and `soda train`: one command starts a whole run through the pipeline.

use super::args::{
    DEFAULT_SEED, MAX_PIPELINES, MAX_ROBOTS, at_least_one, at_least_one_u64, default_pipelines, one_to, positive_f64,
};
use super::gng::GNG_PRESETS;
use super::output::one_line;
use crate::run::{RunOutcome, run_pipeline};
use crate::spec::{ClockStart, Layout, RunSpec, Setting};
use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use soda_agent::BabbleKind;
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, GngParams, Invalid, SimConfig, Validate, set};
use soda_sim::Placement;
use std::path::{Path, PathBuf};

/// Options every run command shares.
#[derive(Debug, clap::Args)]
pub struct Common {
    /// The map: a built-in name (tmaze, aces, aces3, aces3-traced) or the path of a .toml or map_server .yaml file.
    #[arg(long, default_value = "tmaze")]
    pub map: String,
    #[command(flatten)]
    pub place: Placement,
    /// The run seed: with the trial ids it fixes every random number of the run.
    #[arg(long, default_value_t = DEFAULT_SEED, allow_negative_numbers = true)]
    pub seed: u64,
    /// Pipelines side by side, 1 to 256 (default: one per core). A speed knob only: the results
    /// do not depend on it.
    #[arg(long, default_value_t = default_pipelines(), value_parser = one_to::<MAX_PIPELINES>, allow_negative_numbers = true)]
    pub pipelines: usize,
    /// Most slots (robots) per pipeline, 1 to 100000 (default: as many as it takes for every
    /// trial to fit in --pipelines).
    #[arg(long, value_parser = one_to::<MAX_ROBOTS>, allow_negative_numbers = true)]
    pub slots: Option<usize>,
    /// Simulator config (TOML; `soda config defaults sim`).
    #[arg(long)]
    pub sim_config: Option<PathBuf>,
    /// Agent config (TOML; `soda config defaults agent`).
    #[arg(long)]
    pub agent_config: Option<PathBuf>,
    /// Write Chrome trace JSON per process into this folder (`soda trace-report DIR`).
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Start paced at this real-time factor, greater than 0 (1 = 10 ticks/s), instead of headless.
    #[arg(long, value_parser = positive_f32, allow_negative_numbers = true, conflicts_with = "paused")]
    pub rtf: Option<f32>,
    /// Start paused: nothing runs until `soda ctl RUN resume` or `step N`.
    #[arg(long)]
    pub paused: bool,
    /// Stop after this many ticks (1 or more) even if the agents are not done.
    #[arg(long, value_parser = at_least_one_u64, allow_negative_numbers = true)]
    pub max_ticks: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Change one config field after the config files: a dotted path (`sim.…`, `agent.…`, and
    /// for babbling `gng.…`) and a TOML value, as `soda experiment --set` takes them
    /// (`--set sim.forward_speed=0.3`; `none` clears an optional field). Repeatable.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}

/// A finite `f32` > 0 (clap value parser): `--rtf 2`.
fn positive_f32(s: &str) -> Result<f32, String> {
    let v = positive_f64(s)? as f32;
    if !v.is_finite() || v <= 0.0 {
        return Err(format!("`{s}` is outside the range of a 32-bit float (about 1e-38 to 3e38)"));
    }
    Ok(v)
}

/// A whole number from 1 to `u32::MAX` (clap value parser): `--episodes 300`.
fn at_least_one_u32(s: &str) -> Result<u32, String> {
    let v = at_least_one(s)?;
    u32::try_from(v).map_err(|_| format!("`{s}` is too large: use 1 to {}", u32::MAX))
}

#[derive(Debug, clap::Args)]
pub struct BabbleArgs {
    #[command(flatten)]
    pub common: Common,
    /// Primitive steps of the random walk, 1 or more.
    #[arg(long, value_parser = at_least_one_u64, allow_negative_numbers = true)]
    pub steps: u64,
    /// Where to save the network. With --gngs 1 the file is OUT itself; with --gngs G > 1 the
    /// files are `OUT-0`, `OUT-1`, … `OUT-<G-1>` (the number goes after the whole name: g.gng-0).
    /// The run folder (spec.json, episodes.csv, logs/) is OUT.run.
    #[arg(long)]
    pub out: PathBuf,
    /// How many networks to babble (1 to 100000), one robot (trial) each, on its own random streams.
    #[arg(long, default_value_t = 1, value_parser = one_to::<MAX_ROBOTS>, allow_negative_numbers = true)]
    pub gngs: usize,
    /// The walk.
    #[arg(long, value_enum, default_value_t = Walk::Primitive)]
    pub walk: Walk,
    /// Starting GNG parameters. The default here is soda-laser (Provost's values, tuned to
    /// 180-beam laser scans in metres): babbling always learns laser scans. `soda gng fit`
    /// defaults to fritzke instead, because its CSV may hold any data.
    #[arg(long, default_value = "soda-laser", value_parser = clap::builder::PossibleValuesParser::new(GNG_PRESETS))]
    pub gng_preset: String,
    /// A GNG config file (TOML, as `soda config defaults gng` prints); the fields it leaves out
    /// come from `--gng-preset`.
    #[arg(long)]
    pub gng_config: Option<PathBuf>,
}

/// How a babbling robot walks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Walk {
    /// Random primitive actions A⁰, each held for a random number of ticks.
    Primitive,
    /// Random TF options of the current winner, learning them (the ACES variant, §4.4).
    Options,
}

#[derive(Debug, clap::Args)]
pub struct TrainArgs {
    #[command(flatten)]
    pub common: Common,
    /// The navigation agent.
    #[arg(long, value_enum)]
    pub agent: NavAgent,
    /// Trained networks (from `soda babble`), a comma list (a.gng,b.gng) or the flag repeated:
    /// trial t serves network t mod n, n the number of networks given.
    #[arg(long, value_delimiter = ',', required = true, value_name = "GNG[,GNG...]")]
    pub gng: Vec<PathBuf>,
    /// Trials (robots), 1 to 100000, each with its own random streams.
    #[arg(long, default_value_t = 1, value_parser = |s: &str| one_to::<MAX_ROBOTS>(s).map(|v| v as u64), allow_negative_numbers = true)]
    pub trials: u64,
    /// Episodes per trial, 1 or more.
    #[arg(long, value_parser = at_least_one_u32, allow_negative_numbers = true)]
    pub episodes: u32,
    /// The run folder: spec.json, episodes.csv, logs/ (and map.toml with --start or --goal).
    #[arg(long)]
    pub out: PathBuf,
}

/// The configs `--set` changes in a run: `sim.…`, `agent.…` and, where the run learns
/// networks, `gng.…`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Configs {
    sim: SimConfig,
    agent: AgentConfig,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gng: Option<GngParams>,
}

impl Validate for Configs {
    fn validate(&self) -> Result<(), Invalid> {
        self.sim.validate().map_err(|i| i.under("sim"))?;
        self.agent.validate().map_err(|i| i.under("agent"))?;
        self.gng.as_ref().map_or(Ok(()), |g| g.validate().map_err(|i| i.under("gng")))
    }
}

/// The configs of a run (`gng`: the GNG's, for a run that learns networks): the files, then
/// every `--set`. Also refuses a `--trace` folder that is a file (every worker would fail to
/// create it, each with a bare "File exists").
fn configs(c: &Common, gng: Option<GngParams>) -> Result<Configs> {
    if let Some(t) = c.trace.as_ref().filter(|t| t.exists() && !t.is_dir()) {
        bail!("--trace {}: a file, not a folder; fix: name a folder for the trace files", t.display());
    }
    let sim: SimConfig = soda_shared::config::load_or_default(c.sim_config.as_deref())?;
    let agent: AgentConfig = soda_shared::config::load_or_default(c.agent_config.as_deref())?;
    Ok(set::apply_valid(&Configs { sim, agent, gng }, &c.set)?)
}

fn layout(c: &Common) -> Layout {
    Layout { pipelines: c.pipelines, max_slots: c.slots }
}

/// The options of `c` a constructed spec leaves at their defaults: the tick bound, the trace
/// folder and how the clock starts.
fn with_common(spec: RunSpec, c: &Common) -> RunSpec {
    RunSpec { max_ticks: c.max_ticks, trace: c.trace.clone(), clock: clock_start(c), ..spec }
}

fn clock_start(c: &Common) -> ClockStart {
    match (c.paused, c.rtf) {
        (true, _) => ClockStart::Paused,
        (false, Some(rtf)) if rtf > 0.0 => ClockStart::Paced { rtf },
        _ => ClockStart::Headless,
    }
}

/// The file network `k` of `g` is saved to: `out` itself if `g` is 1, else `out` with `-k`
/// appended to its file name.
pub(crate) fn gng_path(out: &Path, k: usize, g: usize) -> PathBuf {
    if g == 1 {
        out.to_owned()
    } else {
        let mut name = out.file_name().map(|n| n.to_os_string()).unwrap_or_default();
        name.push(format!("-{k}"));
        out.with_file_name(name)
    }
}

/// A run ready to start: its spec, and the map changed by `--start`/`--goal` that goes into its
/// run folder first ([`Placement::write`]).
#[derive(Debug)]
pub struct Prepared {
    pub spec: RunSpec,
    pub place: Placement,
}

impl Prepared {
    /// Checks the spec, then writes the changed map (if any) into the run folder and names it in
    /// the spec: nothing is written for a run that cannot start. A folder that already holds a
    /// run's rows is refused: the new rows would be appended to the old.
    pub fn finish(mut self) -> Result<RunSpec> {
        self.spec.validate()?;
        let rows = self.spec.out.join(crate::spec::EPISODES_FILE);
        if rows.exists() {
            bail!(
                "the run folder {} already holds a run ({}); fix: pass another --out, or delete that folder first",
                self.spec.out.display(),
                rows.display()
            );
        }
        self.spec.map = self.place.write(&self.spec.map, &self.spec.out)?;
        Ok(self.spec)
    }
}

/// The spec of `soda babble`.
pub(crate) fn babble_spec(a: &BabbleArgs) -> Result<Prepared> {
    if a.gngs == 0 {
        bail!("--gngs 0: babble at least one network");
    }
    let gng = GngParams::from_flags(&a.gng_preset, a.gng_config.as_deref(), &[] as &[&str])?;
    let Configs { sim, agent, gng } = configs(&a.common, Some(gng))?;
    let gng = gng.expect("given");
    for k in 0..a.gngs {
        let p = gng_path(&a.out, k, a.gngs);
        if p.is_dir() || p.file_name().is_none() {
            bail!("--out {}: {} is a folder; fix: name the network file to write", a.out.display(), p.display());
        }
    }
    let placed = a.common.place.open(&a.common.map)?;
    if !placed.has_start() {
        eprintln!(
            "note: map {} has no start pose; the robots start at ({:.2}, {:.2}); pass --start X,Y,THETA_DEG to choose",
            a.common.map, placed.start.x, placed.start.y
        );
    }
    let walk = match a.walk {
        Walk::Primitive => BabbleKind::Primitive,
        Walk::Options => BabbleKind::TfOptions,
    };
    let networks = (0..a.gngs).map(|k| (k as u64, gng_path(&a.out, k, a.gngs)));
    let mut run_dir = a.out.clone().into_os_string();
    run_dir.push(".run");
    let setting = Setting { map: a.common.map.clone(), seed: a.common.seed, sim, agent, gng };
    let spec = RunSpec::babble(setting, walk, a.steps, networks, layout(&a.common), PathBuf::from(run_dir))?;
    Ok(Prepared { spec: with_common(spec, &a.common), place: a.common.place.clone() })
}

/// The spec of `soda train`.
pub fn train_spec(a: &TrainArgs) -> Result<Prepared> {
    let Configs { sim, agent, .. } = configs(&a.common, None)?;
    let mut models = Vec::with_capacity(a.gng.len());
    for g in &a.gng {
        if g.as_os_str().is_empty() {
            bail!("--gng has an empty name; fix: list the networks as a.gng,b.gng without empty entries");
        }
        if !g.exists() {
            bail!("--gng {}: no such file; fix: babble one with `soda babble --out {}`", g.display(), g.display());
        }
        // A network the perception worker would refuse is refused here, before any process starts.
        soda_perception::load_model_expecting(g, soda_shared::msg::BEAMS)
            .with_context(|| format!("--gng {}", g.display()))?;
        models.push(std::path::absolute(g).with_context(|| format!("--gng {}", g.display()))?);
    }
    let placed = a.common.place.open(&a.common.map)?;
    if !placed.has_start() {
        bail!(
            "map {} has no start pose; fix: pass --start X,Y,THETA_DEG (metres, metres, degrees from east)",
            a.common.map
        );
    }
    if placed.goals.is_empty() {
        bail!(
            "map {} has no goal region, and navigation runs to a goal; fix: pass --goal X0,Y0,X1,Y1 (a rectangle) or --goal X,Y,R (a disc)",
            a.common.map
        );
    }
    let setting = Setting { map: a.common.map.clone(), seed: a.common.seed, sim, agent, gng: GngParams::soda_laser() };
    let spec = RunSpec::train(setting, &[a.agent], &models, a.trials, a.episodes, layout(&a.common), a.out.clone())?;
    Ok(Prepared { spec: with_common(spec, &a.common), place: a.common.place.clone() })
}

/// Runs a spec with a progress bar of episodes on stderr.
pub(crate) fn run_with_progress(spec: &RunSpec, quiet: bool) -> Result<RunOutcome> {
    let mut spec = spec.clone();
    if spec.run_id == 0 {
        spec.run_id = crate::run::fresh_run_id().0;
    }
    let spec = &spec;
    eprintln!(
        "run {:016x}: {} trials on {} pipelines; `soda ctl {:016x} pause|resume|step N|rtf X|stop`",
        spec.run_id,
        spec.trials(),
        spec.pipelines.len(),
        spec.run_id
    );
    let total = spec.expected_episodes();
    let bar = if quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(total) };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} episodes, ETA {eta} {msg}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    let outcome = run_pipeline(spec, |_| bar.inc(1));
    bar.finish_and_clear();
    Ok(outcome?)
}

fn report(o: &RunOutcome) {
    eprintln!(
        "run {}: {} episodes in {:.1} s; results in {}",
        o.run_id,
        o.episodes,
        o.wall.as_secs_f64(),
        o.out.display()
    );
}

pub fn babble(a: BabbleArgs) -> Result<()> {
    run_babble(a).map_err(one_line)
}

fn run_babble(a: BabbleArgs) -> Result<()> {
    let spec = babble_spec(&a)?.finish()?;
    let o = run_with_progress(&spec, a.common.quiet)?;
    report(&o);
    for k in 0..a.gngs {
        eprintln!("network {}", gng_path(&a.out, k, a.gngs).display());
    }
    Ok(())
}

pub fn train(a: TrainArgs) -> Result<()> {
    run_train(a).map_err(one_line)
}

fn run_train(a: TrainArgs) -> Result<()> {
    let spec = train_spec(&a)?.finish()?;
    let o = run_with_progress(&spec, a.common.quiet)?;
    report(&o);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn network_files_are_numbered_only_when_several() {
        assert_eq!(gng_path(Path::new("d/g.gng"), 0, 1), PathBuf::from("d/g.gng"));
        assert_eq!(gng_path(Path::new("d/g.gng"), 2, 3), PathBuf::from("d/g.gng-2"));
    }
}
