//! The paper's experiments, each one command: protocol, runs, statistics, figures, summary.
//!
//! - [`experiment`]: the four protocols (§4.2 TF, §4.3 HC, §4.4 T-maze and ACES), their
//!   scales, the run folder (`episodes.csv`, `manifest.json`, `summary.md`), resuming.
//! - [`stats`]: means, standard errors, learning curves, the tests the summaries quote.
//! - [`plot`]: the figures (learning curves, bar charts, polar prototypes, routes).
//! - [`draw`]: a map drawn into any plotters area, the one home of map drawing.
//!
//! Runs go through `soda-pipeline` or, for reference, `soda-runner`'s in-process loop.

/// The commit the binaries were built from (`-dirty` with uncommitted changes), when the
/// build could ask git; recorded in every manifest.
pub const GIT_COMMIT: Option<&str> = option_env!("SODA_GIT_COMMIT");

pub mod draw;
pub mod experiment;
pub mod plot;
pub mod stats;
