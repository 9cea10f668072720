//! `soda experiment tf|hc|tmaze|aces`: one of the paper's experiments, its figures and summary.

use crate::cmd::args::{DEFAULT_SEED, MAX_PIPELINES, default_pipelines, one_to};
use crate::experiment::{self, Backend, ExperimentRequest, Kind, RunConfig, Scale, Shard, Variant, shard};
use anyhow::Result;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    pub merge: Option<Merge>,
    /// tf (§4.2, Figs. 3–4), hc (§4.3, Figs. 2, 5), tmaze (§4.4, Figs. 6–7) or aces (§4.4, Fig. 9).
    #[arg(required = true)]
    pub which: Option<Kind>,
    /// quick (minutes on 2 cores) or paper (the paper's protocol: 10 networks × 5 trials, …).
    #[arg(long, value_enum, default_value = "quick")]
    pub scale: Scale,
    /// The experiment folder (default: `results/<experiment>-<scale>-seed<seed>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The run seed: with it the experiment repeats bit for bit.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Continue an interrupted run in --out: complete trials are kept, partial ones rerun.
    #[arg(long)]
    pub resume: bool,
    #[command(flatten)]
    pub how: How,
    /// The map: a built-in name (tmaze, aces, aces3, aces3-traced) or a map file (native .toml, or a map_server
    /// .yaml, which needs --start and, for navigation, --goal) [default: the experiment's own:
    /// aces3 for aces, else tmaze]. Recorded in manifest.json as `config.map`.
    #[arg(long, value_name = "MAP")]
    pub map: Option<String>,
    #[command(flatten)]
    pub place: soda_sim::Placement,
    /// Change one config field before the run: a dotted path as manifest.json shows it under
    /// `config`, and a TOML value (e.g. `--set agent.hc.max_steps=100 --set protocol.episodes=500`;
    /// `none` clears an optional field). Repeatable; recorded in the manifest.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// A named departure from the paper's protocol, a documented bundle of --set changes applied
    /// before any --set (repeatable; recorded in manifest.json as `config.variants` and named in
    /// summary.md). `--scale paper` without a variant carries nothing the paper contradicts.
    #[arg(long = "variant", value_enum, value_name = "NAME")]
    pub variant: Vec<Variant>,
    /// Print the resolved config (the scale's, with --map, --start, --goal, every --variant and --set) as
    /// commented TOML, every field with its meaning and unit, and exit without running.
    #[arg(long)]
    pub print_config: bool,
    /// Run only share K of N of the units (1 ≤ K ≤ N), into --out, for `soda experiment merge`:
    /// the shards of one command, merged, give the files one whole run gives, byte for byte.
    #[arg(long, value_name = "K/N", value_parser = shard::parse_shard, conflicts_with = "slurm")]
    pub shard: Option<Shard>,
    #[command(flatten)]
    pub slurm: super::slurm::SlurmArgs,
}

/// How experiments run, for `soda experiment` and `soda sweep`: speed and display only, never
/// the results.
#[derive(Debug, clap::Args)]
pub struct How {
    /// Pipelines side by side, 1 to 256 (speed only: results do not depend on it)
    /// [default: one per core].
    #[arg(long, value_parser = one_to::<MAX_PIPELINES>, default_value_t = default_pipelines(), hide_default_value = true)]
    pub pipelines: usize,
    /// pipeline (the multi-process pipeline) or in-process (the reference runner: same numbers).
    #[arg(long, value_enum, default_value = "pipeline")]
    pub backend: Backend,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, clap::Subcommand)]
pub enum Merge {
    /// Merge the shard folders of one experiment (`--shard K/N` runs) into OUT: episodes.csv,
    /// manifest.json, the figures and summary.md as one whole run writes them. Shards of different
    /// counts may be mixed (K/N is K, K+N, … of M·N). Refuses shards of different experiments, a
    /// unit in no shard or in two, and unfinished shards.
    Merge {
        /// The merged experiment folder (must not hold results).
        out: PathBuf,
        /// Every shard's folder, each once, in any order.
        #[arg(required = true, num_args = 1..)]
        shards: Vec<PathBuf>,
    },
}

pub fn run(mut args: Args) -> Result<()> {
    if let Some(Merge::Merge { out, shards }) = &args.merge {
        let outcome = experiment::shard::merge(out, shards, &std::env::args().collect::<Vec<_>>())?;
        return report(&outcome);
    }
    let (print, slurm) = (args.print_config, std::mem::take(&mut args.slurm));
    let request = args.request();
    if print {
        print!("{}", print_config(&request.config()?, &request.settings.sets)?);
        return Ok(());
    }
    if let Some(dir) = &slurm.slurm {
        return super::slurm::write(&slurm, dir, &request.config()?, &request.settings.sets, &request.settings.out);
    }
    report(&request.run()?)
}

impl Args {
    /// The run these flags ask for.
    fn request(self) -> ExperimentRequest {
        let which = self.which.expect("clap requires KIND without a subcommand");
        let mut r = ExperimentRequest::new(which, self.scale, self.seed);
        let s = &mut r.settings;
        if let Some(out) = self.out {
            s.out = out;
        }
        s.resume = self.resume;
        s.pipelines = self.how.pipelines;
        s.shard = self.shard;
        s.progress = !self.how.quiet;
        s.backend = self.how.backend;
        s.sets = self.set;
        r.map = self.map;
        r.place = self.place;
        r.variants = self.variant;
        r
    }
}

/// Prints what a run or a merge wrote.
fn report(outcome: &experiment::Outcome) -> Result<()> {
    println!("{}", outcome.summary);
    println!(
        "Wrote {} rows, {} figures and summary.md to {} in {:.0} s",
        outcome.rows,
        outcome.figures.len(),
        outcome.out.display(),
        outcome.wall_seconds
    );
    for w in &outcome.figures {
        println!("  {}  {}", w.svg.display(), w.png.display());
    }
    Ok(())
}

/// The text of `--print-config`.
fn print_config(config: &RunConfig, sets: &[String]) -> Result<String> {
    Ok(format!(
        "# The resolved config of `soda experiment {} {}`:\n\
         # the scale's, then every --variant, then every --set. Every field is shown, with its meaning and unit above it;\n\
         # options that are unset are commented out. Nothing was run.\n#\n{}",
        config.experiment,
        config.repeat_flags(sets),
        soda_shared::config::commented_toml(config)?
    ))
}
