//! `soda experiment tf|hc|tmaze|aces`: one of the paper's experiments, its figures and summary.

use crate::experiment::{self, Backend, Kind, Scale, Settings};
use anyhow::Result;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// tf (§4.2, Figs. 3–4), hc (§4.3, Figs. 2, 5), tmaze (§4.4, Figs. 6–7) or aces (§4.4, Fig. 9).
    pub which: Kind,
    /// quick (minutes on 2 cores) or paper (the paper's protocol: 10 networks × 5 trials, …).
    #[arg(long, value_enum, default_value = "quick")]
    pub scale: Scale,
    /// The experiment folder (default: `results/<experiment>-<scale>-seed<seed>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The run seed: with it the experiment repeats bit for bit.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Continue an interrupted run in --out: complete trials are kept, partial ones rerun.
    #[arg(long)]
    pub resume: bool,
    /// Pipelines side by side (speed only: results do not depend on it).
    #[arg(long, default_value_t = 2)]
    pub pipelines: usize,
    /// pipeline (the multi-process pipeline) or in-process (the reference runner: same numbers).
    #[arg(long, value_enum, default_value = "pipeline")]
    pub backend: Backend,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Change one config field before the run: a dotted path as manifest.json shows it under
    /// `config`, and a TOML value (e.g. `--set agent.hc.max_steps=100 --set protocol.episodes=500`;
    /// `none` clears an optional field). Repeatable; recorded in the manifest.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
}

pub fn run(args: Args) -> Result<()> {
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from(format!("results/{}-{}-seed{}", args.which, args.scale.name(), args.seed)));
    let settings = Settings {
        kind: args.which,
        scale: args.scale,
        out,
        seed: args.seed,
        resume: args.resume,
        pipelines: args.pipelines,
        command_line: std::env::args().collect(),
        progress: !args.quiet,
        backend: args.backend,
        sets: args.set,
    };
    let outcome = experiment::run(&settings).map_err(|e| match e {
        // An interrupted or failed stage keeps every finished row: say how to go on.
        experiment::ExperimentError::Pipeline { .. } => anyhow::anyhow!(
            "{e}\nThe finished episodes are kept in {}; continue with: soda experiment {} --scale {} --seed {}{} --out {} --resume",
            settings.out.join("episodes.csv").display(),
            settings.kind,
            settings.scale.name(),
            settings.seed,
            settings.set_flags(),
            settings.out.display()
        ),
        e => e.into(),
    })?;
    println!("{}", outcome.summary);
    println!(
        "Wrote {} rows, {} figures and summary.md to {}",
        outcome.rows,
        outcome.figures.len(),
        outcome.out.display()
    );
    for w in &outcome.figures {
        println!("  {}  {}", w.svg.display(), w.png.display());
    }
    Ok(())
}
