//! The contracts every SODA process agrees on.
//!
//! Three workers (simulator, perception, agent) and any number of observers exchange the
//! [`msg`] types over iceoryx2 services named by [`names`]. They read one [`config`] whose
//! defaults are the paper's values, and draw every random number from the streams of
//! [`seed`], so one run seed reproduces a run bit for bit however its trials are laid out.
//! Nothing here does I/O beyond reading and writing config files.

pub mod config;
pub mod error;
pub mod file;
pub mod kind;
pub mod msg;
pub mod names;
pub mod seed;

pub use error::{ConfigError, LockstepError};

/// The version of what a seed produces. It goes up with every change that alters the results'
/// bits on purpose (a sampler, a default), so no folder is resumed across the change and mixes
/// two kinds of numbers. 1: the founding code; 2: the laser noise drawn in batches by
/// Box–Muller; 3: Eq. 4 read as the window's signed mean change, the features' σ half the
/// mean edge length.
pub const RESULTS_VERSION: u32 = 3;
pub use kind::NavAgent;
