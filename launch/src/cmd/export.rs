//! `soda export scans|features`: a babbling walk's laser scans, or their features through a
//! frozen network, as a CSV or `.npy` table, to hold the GNG against another implementation.

use crate::cmd::args;
use crate::cmd::pipeline::Walk;
use anyhow::{Context, Result};
use soda_agent::BabbleKind;
use soda_runner::export::{self, Exported, Format};
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::BEAMS;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// Every scan of `soda babble`'s walk, one row per tick: r0..r179, the ranges in metres
    /// (beam 0 at -90°), then x, y, theta (radians) with --with-pose. `soda gng fit --header`
    /// reads the CSV as it is.
    Scans(ScansArgs),
    /// The primitive walk's scans through a frozen network, one row per tick: winner,
    /// top1..topK (K = min(units, 8), nearest first), `f0..f<units-1>` (each unit's activation),
    /// then x, y, theta with --with-pose. A missing unit is -1.
    Features(FeaturesArgs),
}

/// The walk and the file, shared by both.
#[derive(Debug, clap::Args)]
pub struct Common {
    /// A built-in map (`tmaze`, `aces`) or a map file.
    #[arg(long, default_value = "tmaze")]
    pub map: String,
    /// Primitive steps of the walk: the table has steps + 1 rows (row t is tick t).
    #[arg(long, value_parser = args::at_least_one_u64)]
    pub steps: u64,
    /// The run seed (as `soda babble --seed`; the robot is trial 0).
    #[arg(long, default_value_t = args::DEFAULT_SEED)]
    pub seed: u64,
    /// Simulator config (TOML; `soda config defaults sim`).
    #[arg(long)]
    pub sim_config: Option<PathBuf>,
    /// Agent config (TOML; `soda config defaults agent`): the walk's hold times.
    #[arg(long)]
    pub agent_config: Option<PathBuf>,
    /// Add the pose columns x, y (metres) and theta (radians).
    #[arg(long)]
    pub with_pose: bool,
    /// The table: FILE.csv (a header, then one line per tick) or FILE.npy (NumPy 1.0,
    /// little-endian f32, C order). Written whole or not at all.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct ScansArgs {
    #[command(flatten)]
    pub common: Common,
    /// The walk (as `soda babble --walk`).
    #[arg(long, value_enum, default_value_t = Walk::Primitive)]
    pub walk: Walk,
    /// GNG preset of the network the walk trains (`fritzke`, `soda-laser`; matters for the
    /// options walk only, which follows its winners) ...
    #[arg(long, default_value = "soda-laser", conflicts_with = "gng_config")]
    pub gng_preset: String,
    /// ... or a GNG config file (TOML; `soda config defaults gng`).
    #[arg(long)]
    pub gng_config: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct FeaturesArgs {
    #[command(flatten)]
    pub common: Common,
    /// The trained network (a model file, e.g. from `soda babble --out`).
    #[arg(long)]
    pub gng: PathBuf,
}

fn walk(c: &Common, kind: BabbleKind) -> Result<export::Walk> {
    let sim: SimConfig = soda_shared::config::load_or_default(c.sim_config.as_deref())?;
    let agent: AgentConfig = soda_shared::config::load_or_default(c.agent_config.as_deref())?;
    let map = Arc::new(soda_sim::Map::open(&c.map)?);
    Ok(export::Walk { map, sim, agent, kind, seed: c.seed, steps: c.steps })
}

pub fn run(a: Args) -> Result<()> {
    let done = match a.what {
        What::Scans(s) => {
            Format::of(&s.common.out)?;
            let gng = match &s.gng_config {
                Some(p) => soda_shared::config::load(p)?,
                None => GngParams::preset(&s.gng_preset)
                    .with_context(|| format!("unknown GNG preset `{}`: use fritzke or soda-laser", s.gng_preset))?,
            };
            let kind = match s.walk {
                Walk::Primitive => BabbleKind::Primitive,
                Walk::Options => BabbleKind::TfOptions,
            };
            let w = walk(&s.common, kind)?;
            export::export_scans(&w, gng, s.common.with_pose, &s.common.out)?
        }
        What::Features(f) => {
            Format::of(&f.common.out)?;
            let g = soda_perception::load_model_expecting(&f.gng, BEAMS)?;
            let w = walk(&f.common, BabbleKind::Primitive)?;
            export::export_features(&w, soda_perception::FeatureMap::from_gng(&g), f.common.with_pose, &f.common.out)?
        }
    };
    report(&done);
    Ok(())
}

fn report(e: &Exported) {
    let format = match e.format {
        Format::Csv => "CSV",
        Format::Npy => ".npy",
    };
    println!("wrote {} rows x {} columns ({format}) to {}", e.rows, e.columns.len(), e.path.display());
}
