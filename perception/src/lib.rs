//! SODA's perception, as a pure, deterministic library (paper §2.1, §3.1, §3.2).
//!
//! - [`Gng`]: a Growing Neural Gas trained online on laser scans (or any vectors), every
//!   disputed implementation choice a field of [`GngParams`](soda_shared::config::GngParams).
//! - [`FeatureMap`]: a frozen network giving Gaussian features `f_i(y)`, the winner and
//!   Top-N into a [`FeatureFrame`](soda_shared::msg::FeatureFrame), without allocating.
//! - [`PerceptionSlot`]: one pipeline slot, training or serving; [`PerceptionStage`]: a
//!   pipeline's slots answering a tick together.
//! - [`save_model`] / [`load_model`]: a network as a checksummed, versioned file.
//! - [`read_csv`]: vectors from a CSV file, for training on standard data.
//!
//! The same inputs in the same order give bit-identical networks and features.

mod csv;
mod features;
mod gng;
pub mod kernel;
mod model;
pub mod rank;
mod slot;

pub use csv::{CsvError, Dataset, parse_csv, read_csv};
pub use features::{FeatureMap, FeatureMapError};
pub use gng::{Counters, Gng, MAX_DIM, epoch_order};
pub use model::{
    FORMAT_VERSION, MAGIC, ModelError, fnv1a64, from_bytes, load_model, load_model_expecting, save_model, to_bytes,
};
pub use slot::{PerceptionSlot, PerceptionStage};
