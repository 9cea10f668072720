//! The paper's experiments, each one command: protocol, runs, statistics, figures, summary.
//!
//! - [`experiment`]: the four protocols (§4.2 TF, §4.3 HC, §4.4 T-maze and ACES), their
//!   scales, the run folder (`episodes.csv`, `manifest.json`, `summary.md`), resuming.
//! - [`listing`]: the experiment folders under a results folder, finished or not (`soda results`).
//!
//! Statistics and figures come from `soda-report`. Runs go through `soda-pipeline` or, for
//! reference, `soda-runner`'s in-process loop.

/// The commit the binaries were built from (`-dirty` with uncommitted changes), when the
/// build could ask git; recorded in every manifest.
pub const GIT_COMMIT: Option<&str> = option_env!("SODA_GIT_COMMIT");

/// `soda --version`: the package version and the commit, when the build could ask git.
pub const VERSION_LINE: Option<&str> = option_env!("SODA_VERSION_LINE");

pub mod experiment;
pub mod listing;
pub mod sweep;
pub use experiment::ExperimentRequest;
pub use soda_report::{draw, plot, stats};
