//! Where the simulator, perception and the agents meet, in one process.
//!
//! - [`spec`]: a run described completely (map, configs, seed, slots), the file every worker of
//!   the pipeline reads and the in-process runner takes.
//! - [`run`]: the one tick loop over a world and its slots, the in-process runner and babbling.
//! - [`results`]: episode rows as flushed, resumable CSV.
//!
//! The libraries below (`soda-sim`, `soda-perception`, `soda-agent`) know nothing of each
//! other; this crate chains them in the order the pipeline keeps across processes, so a run
//! here and a run through the pipeline give the same bytes.

pub mod results;
pub mod run;
pub mod spec;

pub use run::{RunEnd, RunError, SlotSpec, babble, run};
