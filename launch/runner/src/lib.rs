//! Where the simulator, perception and the agents meet, in one process.
//!
//! - [`spec`]: a run described completely (map, configs, seed, slots), the file every worker of
//!   the pipeline reads and the in-process runner takes.
//! - [`stage`]: the three stages of a tick (sim, perception, agent), each with its set-up: one
//!   per pipeline process, or chained in one thread.
//! - [`mod@run`]: the stages chained in one thread ([`Slots::run`]), babbling.
//! - [`in_process`]: a whole run spec in this process, one thread per pipeline.
//! - [`results`]: episode rows as flushed, resumable CSV.
//! - [`export`]: a babbling walk's scans, or their features, as a CSV or `.npy` table.
//!
//! The libraries below (`soda-sim`, `soda-perception`, `soda-agent`) know nothing of each
//! other; this crate chains them in the order the pipeline keeps across processes, so a run
//! here and a run through the pipeline give the same bytes.

pub mod export;
pub mod in_process;
pub mod results;
pub mod run;
pub mod spec;
pub mod stage;

pub use in_process::{run_spec, run_spec_timed};
pub use run::{Records, RunEnd, RunError, SlotSpec, Slots, StageTimes, TickState, Watch, babble, run};
