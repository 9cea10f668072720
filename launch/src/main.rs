//! `soda`: the one command users type.

use anyhow::Result;
use clap::{Parser, Subcommand};
use soda_launch::cmd;
use std::process::ExitCode;

/// The version with the commit the binary was built from.
const VERSION: &str = match soda_experiments::VERSION_LINE {
    Some(v) => v,
    None => env!("CARGO_PKG_VERSION"),
};

/// SODA (Self-Organizing Distinctive-state Abstraction): a robot learns its own laser features
/// and motor routines, then navigates with them (Provost, Kuipers and Miikkulainen, 2007).
#[derive(Debug, Parser)]
#[command(name = "soda", version = VERSION)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Config files: print the paper's defaults.
    Config(cmd::config::Args),
    /// The paper's experiments (tf, hc, tmaze, aces): episodes.csv, figures, summary.md.
    Experiment(cmd::experiment::Args),
    /// One experiment over a grid of config variants × seeds: sweep.csv, a figure, sweep.md.
    Sweep(cmd::sweep::Args),
    /// Growing Neural Gas on any CSV of vectors: fit, eval, show.
    Gng(cmd::gng::Args),
    /// Maps: check a map file and summarise it, render it to SVG/PNG, or import one from a laser log.
    Map(cmd::map::Args),
    /// Babble: a random walk through the pipeline while GNGs learn the scans; saves them.
    Babble(cmd::pipeline::BabbleArgs),
    /// Train navigation agents through the pipeline; one CSV row per episode.
    Train(cmd::pipeline::TrainArgs),
    /// Control a live run's clock: pause, resume, step N, rtf X, stop.
    Ctl(cmd::ctl::CtlArgs),
    /// The runs alive now.
    Runs(cmd::ctl::RunsArgs),
    /// The experiment folders under a results folder: finished or not, rows, wall time, how to repeat.
    Results(cmd::results::Args),
    /// A babbling walk's laser scans, or their features through a network, as CSV or .npy.
    Export(cmd::export::Args),
    /// Attach to a live run and watch one robot (lines, JSON lines, or its route as SVG).
    Observe(cmd::observe::Args),
    /// Serve a finished experiment folder to a browser: its figures, learning curves and summary.
    View(cmd::view::Args),
    /// Per process and stage: latency percentiles, waiting, share of a tick, from `--trace DIR`.
    TraceReport(cmd::trace_report::Args),
    /// Throughput: single slot, S slots x P pipelines, the in-process runner, the bare ring.
    Bench(cmd::bench::Args),
    /// One process of `soda bench`'s bare ring (internal).
    #[command(hide = true)]
    BenchRing(cmd::bench::RingArgs),
    /// One worker process of a pipeline, started by the launcher (internal).
    #[command(hide = true)]
    Worker(soda_launch::worker::WorkerArgs),
}

/// Runs the command; a user's error is one line (its causes after colons) and exit code 1,
/// never a backtrace: `RUST_BACKTRACE` is for bugs, and bugs panic.
fn main() -> ExitCode {
    let command = Cli::parse().command;
    // A worker reports its own errors (prefixed with its name and pipeline) in its log.
    if let Command::Worker(a) = &command {
        return ExitCode::from(soda_launch::worker::main(a));
    }
    match dispatch(command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", cmd::output::one_line(e));
            ExitCode::FAILURE
        }
    }
}

fn dispatch(command: Command) -> Result<()> {
    match command {
        Command::Config(a) => cmd::config::run(a),
        Command::Experiment(a) => cmd::experiment::run(a),
        Command::Sweep(a) => cmd::sweep::run(a),
        Command::Gng(a) => cmd::gng::run(a),
        Command::Babble(a) => cmd::pipeline::babble(a),
        Command::Train(a) => cmd::pipeline::train(a),
        Command::Ctl(a) => cmd::ctl::ctl(a),
        Command::Runs(a) => cmd::ctl::runs(a),
        Command::Results(a) => cmd::results::run(a),
        Command::Export(a) => cmd::export::run(a),
        Command::Observe(a) => cmd::observe::run(a),
        Command::View(a) => cmd::view::run(a),
        Command::TraceReport(a) => cmd::trace_report::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::BenchRing(a) => cmd::bench::ring(a),
        Command::Map(a) => cmd::map::run(a),
        Command::Worker(_) => unreachable!("dispatched in main"),
    }
}
