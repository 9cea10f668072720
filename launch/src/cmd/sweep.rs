//! `soda sweep EXPERIMENT --vary PATH=V1|V2|… --seeds N`: one experiment over a grid of config
//! variants × seeds ([`soda_experiments::sweep`]).

use crate::experiment::{Kind, Scale, Shard, shard};
use anyhow::Result;
use soda_experiments::sweep::{self, Sweep, SweepSettings, Vary};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// tf, hc, tmaze or aces, as `soda experiment` takes them.
    pub which: Kind,
    /// A config field and its values: PATH=V1|V2|… (a dotted path as --set takes it; each value
    /// TOML, so `--vary 'protocol.top_ns=[3,4]|[5]'` keeps arrays whole). Repeatable: the grid is
    /// every combination. Quote it in a shell: `|` is a pipe there.
    #[arg(long, value_name = "PATH=V1|V2|...", value_parser = sweep::parse_vary)]
    pub vary: Vec<Vary>,
    /// Seeds 1 to N for every variant (1 to 1000).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub seeds: u32,
    /// quick or paper, as `soda experiment` takes it.
    #[arg(long, value_enum, default_value = "quick")]
    pub scale: Scale,
    /// The map every cell runs on, as `soda experiment --map` takes it.
    #[arg(long, value_name = "MAP")]
    pub map: Option<String>,
    #[command(flatten)]
    pub place: soda_sim::Placement,
    /// A config change every cell takes before its variant's (as `soda experiment --set`).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// The sweep folder: sweep.json, sweep.csv, sweep.md, sweep.svg/.png, and one experiment
    /// folder per cell, `<variant>/seed-<s>`.
    #[arg(long)]
    pub out: PathBuf,
    /// Continue the sweep in --out: finished cells are kept, unfinished ones resumed.
    #[arg(long)]
    pub resume: bool,
    /// Run only share K of N of the cells (grid positions K−1, K−1+N, …). Shards may share one
    /// --out; the run without --shard that finds every cell finished writes the tables.
    #[arg(long, value_name = "K/N", value_parser = shard::parse_shard)]
    pub shard: Option<Shard>,
    #[command(flatten)]
    pub how: super::experiment::How,
}

pub fn run(a: Args) -> Result<()> {
    let settings = SweepSettings {
        sweep: Sweep {
            experiment: a.which,
            scale: a.scale,
            seeds: a.seeds,
            vary: a.vary,
            sets: a.set,
            map: a.map,
            start: a.place.start.map(|s| s.to_string()),
            goals: a.place.goals.iter().map(|g| soda_sim::map::GoalFlag(g).to_string()).collect(),
        },
        out: a.out,
        resume: a.resume,
        shard: a.shard,
        pipelines: a.how.pipelines,
        backend: a.how.backend,
        progress: !a.how.quiet,
        command_line: std::env::args().collect(),
    };
    let o = sweep::run(&settings)?;
    println!("Ran {} cell(s); {} were already finished.", o.ran, o.skipped);
    match o.tables {
        Some((csv, md, fig)) => {
            println!("{}", std::fs::read_to_string(&md)?);
            println!("Wrote {}, {}, {} and {}", csv.display(), md.display(), fig.svg.display(), fig.png.display());
        }
        None => println!(
            "{} cell(s) of other shards are not finished; once they are, run this command without --shard and with --resume for the tables.",
            o.waiting
        ),
    }
    Ok(())
}
