//! `soda config defaults`: print a config's defaults as complete, commented TOML, a starting
//! point for a config file.

use anyhow::Result;
use soda_shared::config::{AgentConfig, GngPreset, SimConfig, commented_toml};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

/// Which config.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Part {
    /// The simulator: robot, motors, laser (`--sim-config`).
    Sim,
    /// The Growing Neural Gas (`--gng-config`), from `--gng-preset`.
    Gng,
    /// The agents: navigation, TF and HC options, babbling (`--agent-config`).
    Agent,
}

#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// Print every field of the simulator's, the GNG's (`--gng-preset`) or the agents' config
    /// with its default, as TOML with the meaning and unit of each field above it; options that
    /// are unset by default are commented out. The output is a valid config file.
    Defaults {
        /// sim, gng or agent.
        #[arg(value_enum)]
        part: Part,
        /// The GNG preset whose values are printed.
        #[arg(long, value_enum, default_value_t = GngPreset::SodaLaser)]
        gng_preset: GngPreset,
    },
}

pub fn run(args: Args) -> Result<()> {
    match args.what {
        What::Defaults { part, gng_preset } => {
            print!("{}", defaults(part, gng_preset)?);
            Ok(())
        }
    }
}

/// The text `soda config defaults PART` prints.
pub fn defaults(part: Part, gng_preset: GngPreset) -> Result<String> {
    let (what, body) = match part {
        Part::Sim => ("the simulator (`--sim-config FILE`)".to_owned(), commented_toml(&SimConfig::default())?),
        Part::Gng => {
            (format!("the GNG, preset `{gng_preset}` (`--gng-config FILE`)"), commented_toml(&gng_preset.params())?)
        }
        Part::Agent => ("the agents (`--agent-config FILE`)".to_owned(), commented_toml(&AgentConfig::default())?),
    };
    Ok(format!(
        "# The default config of {what}:\n\
         # every field, with its meaning and unit above it. Options unset by default are\n\
         # commented out. A file may leave out any field.\n\
         #\n{body}"
    ))
}
