//! One module per `soda` subcommand: its clap arguments and its `run`.

pub mod args;
pub mod bench;
pub mod config;
pub mod ctl;
pub mod experiment;
pub mod export;
pub mod gng;
pub mod map;
pub mod map_import;
pub mod observe;
pub mod output;
pub mod pipeline;
pub mod results;
pub mod slurm;
pub mod sweep;
pub mod trace_report;
pub mod view;
pub mod web;
