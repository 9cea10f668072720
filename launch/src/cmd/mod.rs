//! One module per `soda` subcommand: its clap arguments and its `run`.

pub mod config;
pub mod experiment;
pub mod gng;
pub mod pipeline;
pub mod map;
