//! The contracts every SODA process agrees on.
//!
//! Three workers (simulator, perception, agent) and any number of observers exchange the
//! [`msg`] types over iceoryx2 services named by [`names`]. They read one [`config`] whose
//! defaults are the paper's values, and draw every random number from the streams of
//! [`seed`], so one run seed reproduces a run bit for bit however its trials are laid out.
//! Nothing here does I/O beyond reading and writing config files.

pub mod config;
pub mod error;
pub mod kind;
pub mod msg;
pub mod names;
pub mod seed;

pub use error::{ConfigError, LockstepError};
pub use kind::NavAgent;
