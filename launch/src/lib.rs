//! The `soda` command: the pipeline over iceoryx2, the launcher, and every user-facing command.
//!
//! Only this crate knows about processes and shared memory; the libraries it drives
//! (`soda-sim`, `soda-perception`, `soda-agent`) are pure and deterministic.

pub mod cmd;
pub use soda_runner::{results, spec};
pub use soda_pipeline::{cleanup, clock, ipc, registry, run, worker};
pub use soda_experiments::{draw, experiment, plot, stats};
