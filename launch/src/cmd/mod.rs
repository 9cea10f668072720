//! One module per `soda` subcommand: its clap arguments and its `run`.

pub mod config;
pub mod experiment;
pub mod gng;
pub mod bench;
pub mod ctl;
pub mod observe;
pub mod pipeline;
pub mod trace_report;
pub mod map;
