//! `soda babble` and `soda train`: one command starts a whole run through the pipeline.

use crate::run::{RunOutcome, run_pipeline};
use crate::spec::{AgentSpec, ClockStart, PerceptionSpec, RunSpec, SlotSpec};
use anyhow::{Context, Result, bail};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use std::path::{Path, PathBuf};

/// Options every run command shares.
#[derive(Debug, clap::Args)]
pub struct Common {
    /// A built-in map (`tmaze`, `aces`) or a map file.
    #[arg(long, default_value = "tmaze")]
    pub map: String,
    /// The run seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Pipelines side by side (default: the number of cores).
    #[arg(long)]
    pub pipelines: Option<usize>,
    /// Most slots (robots) per pipeline (default: all trials fit).
    #[arg(long)]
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
    /// Start paced at this real-time factor (1 = 10 ticks/s) instead of headless.
    #[arg(long)]
    pub rtf: Option<f32>,
    /// Start paused: nothing runs until `soda ctl RUN resume` or `step N`.
    #[arg(long)]
    pub paused: bool,
    /// Stop after this many ticks even if the agents are not done.
    #[arg(long)]
    pub max_ticks: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct BabbleArgs {
    #[command(flatten)]
    pub common: Common,
    /// Primitive steps of the random walk.
    #[arg(long)]
    pub steps: u64,
    /// Where to save the network (with `--gngs G` > 1: `GNG-0` .. `GNG-<G-1>`).
    #[arg(long)]
    pub out: PathBuf,
    /// How many networks to babble, one robot (trial) each.
    #[arg(long, default_value_t = 1)]
    pub gngs: usize,
    /// The walk.
    #[arg(long, value_enum, default_value_t = Walk::Primitive)]
    pub walk: Walk,
    /// GNG preset (`fritzke`, `soda-laser`) ...
    #[arg(long, default_value = "soda-laser")]
    pub gng_preset: String,
    /// ... or a GNG config file (TOML; `soda config defaults gng`).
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
    /// Trained networks; trial t uses network t mod (their number).
    #[arg(long, value_delimiter = ',', required = true)]
    pub gng: Vec<PathBuf>,
    /// Trials (robots), each with its own random streams.
    #[arg(long, default_value_t = 1)]
    pub trials: u64,
    /// Episodes per trial.
    #[arg(long)]
    pub episodes: u32,
    /// The run folder: spec.json, episodes.csv, logs/.
    #[arg(long)]
    pub out: PathBuf,
}

fn cores() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

fn configs(c: &Common) -> Result<(SimConfig, AgentConfig)> {
    let sim = match &c.sim_config {
        Some(p) => soda_shared::config::load(p)?,
        None => SimConfig::default(),
    };
    let agent = match &c.agent_config {
        Some(p) => soda_shared::config::load(p)?,
        None => AgentConfig::default(),
    };
    Ok((sim, agent))
}

fn clock_start(c: &Common) -> ClockStart {
    match (c.paused, c.rtf) {
        (true, _) => ClockStart::Paused,
        (false, Some(rtf)) if rtf > 0.0 => ClockStart::Paced { rtf },
        _ => ClockStart::Headless,
    }
}

/// The file network `k` of `g` is saved to.
pub fn gng_path(out: &Path, k: usize, g: usize) -> PathBuf {
    if g == 1 {
        out.to_owned()
    } else {
        let mut name = out.file_name().map(|n| n.to_os_string()).unwrap_or_default();
        name.push(format!("-{k}"));
        out.with_file_name(name)
    }
}

/// The spec of `soda babble`.
pub fn babble_spec(a: &BabbleArgs) -> Result<RunSpec> {
    if a.gngs == 0 {
        bail!("--gngs 0: babble at least one network");
    }
    let (sim, mut agent) = configs(&a.common)?;
    // A babbling walk is one episode of `steps` steps (the in-process `runner::babble` too).
    agent.nav.timeout = a.steps.max(1);
    let gng = match &a.gng_config {
        Some(p) => soda_shared::config::load(p)?,
        None => GngParams::preset(&a.gng_preset)
            .with_context(|| format!("unknown GNG preset `{}`: use fritzke or soda-laser", a.gng_preset))?,
    };
    let walk = match a.walk {
        Walk::Primitive => AgentSpec::BabblePrimitive,
        Walk::Options => AgentSpec::BabbleOptions,
    };
    let slots: Vec<SlotSpec> = (0..a.gngs)
        .map(|k| SlotSpec {
            trial: k as u64,
            agent: walk.clone(),
            perception: PerceptionSpec::Train { save_to: gng_path(&a.out, k, a.gngs) },
        })
        .collect();
    let mut run_dir = a.out.clone().into_os_string();
    run_dir.push(".run");
    Ok(RunSpec {
        run_id: 0,
        seed: a.common.seed,
        map: a.common.map.clone(),
        sim,
        agent,
        gng,
        episodes: 1,
        max_ticks: a.common.max_ticks,
        pipelines: RunSpec::layout(slots, a.common.pipelines.unwrap_or_else(cores), a.common.slots)?,
        out: PathBuf::from(run_dir),
        trace: a.common.trace.clone(),
        clock: clock_start(&a.common),
    })
}

/// The spec of `soda train`.
pub fn train_spec(a: &TrainArgs) -> Result<RunSpec> {
    let (sim, agent) = configs(&a.common)?;
    let kind = AgentSpec::Nav(a.agent);
    for g in &a.gng {
        if !g.exists() {
            bail!("network {} does not exist: babble one with `soda babble --out {}`", g.display(), g.display());
        }
    }
    let slots: Vec<SlotSpec> = (0..a.trials)
        .map(|t| SlotSpec {
            trial: t,
            agent: kind.clone(),
            perception: PerceptionSpec::Serve {
                model: std::path::absolute(&a.gng[t as usize % a.gng.len()]).unwrap_or_default(),
            },
        })
        .collect();
    Ok(RunSpec {
        run_id: 0,
        seed: a.common.seed,
        map: a.common.map.clone(),
        sim,
        agent,
        gng: GngParams::soda_laser(),
        episodes: a.episodes,
        max_ticks: a.common.max_ticks,
        pipelines: RunSpec::layout(slots, a.common.pipelines.unwrap_or_else(cores), a.common.slots)?,
        out: a.out.clone(),
        trace: a.common.trace.clone(),
        clock: clock_start(&a.common),
    })
}

/// Runs a spec with a progress bar of episodes on stderr.
pub fn run_with_progress(spec: &RunSpec, quiet: bool) -> Result<RunOutcome> {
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
    outcome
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
    let spec = babble_spec(&a)?;
    let o = run_with_progress(&spec, a.common.quiet)?;
    report(&o);
    for k in 0..a.gngs {
        eprintln!("network {}", gng_path(&a.out, k, a.gngs).display());
    }
    Ok(())
}

pub fn train(a: TrainArgs) -> Result<()> {
    let spec = train_spec(&a)?;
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
