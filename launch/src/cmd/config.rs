//! `soda config defaults`: print the paper's defaults as TOML, a starting point for a config file.

use anyhow::Result;
use soda_shared::config::{AgentConfig, GngParams, SimConfig};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// Print the default config of the simulator, the GNG (`--gng-preset`) or the agents.
    Defaults {
        /// sim, gng or agent.
        #[arg(value_parser = ["sim", "gng", "agent"])]
        part: String,
        /// The GNG preset: fritzke or soda-laser.
        #[arg(long, default_value = "soda-laser")]
        gng_preset: String,
    },
}

pub fn run(args: Args) -> Result<()> {
    match args.what {
        What::Defaults { part, gng_preset } => {
            let text = match part.as_str() {
                "sim" => toml::to_string_pretty(&SimConfig::default())?,
                "gng" => {
                    let p = GngParams::preset(&gng_preset).ok_or_else(|| {
                        anyhow::anyhow!("unknown GNG preset `{gng_preset}`: use fritzke or soda-laser")
                    })?;
                    toml::to_string_pretty(&p)?
                }
                _ => toml::to_string_pretty(&AgentConfig::default())?,
            };
            print!("{text}");
            Ok(())
        }
    }
}
