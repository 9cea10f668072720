//! The `soda` command (and its hidden `soda worker`, the pipeline's processes): parsing and
//! dispatch only.
//!
//! Each subcommand ([`cmd`]) parses its flags and calls a library: `soda-experiments` for the
//! experiments and figures, `soda-pipeline` for runs, clocks and observers, `soda-runner` for
//! specs and the in-process reference, `soda-sim` and `soda-perception` for maps and networks.

pub mod cmd;
pub use soda_experiments::{draw, experiment, plot, stats};
pub use soda_pipeline::{cleanup, clock, control, ipc, observer, registry, run, trace, worker};
pub use soda_runner::{results, spec};
