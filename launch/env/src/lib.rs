//! SODA's navigation task over high-level actions (§3.5, §4.4), as an environment for an
//! outside learner: the pure, deterministic core that the `soda_rs` Python binding wraps as
//! `Options-v0`.
//!
//! [`OptionsEnv`] holds N robots in one map, each in its own one-slot `soda_sim::World`
//! with a perception slot serving one trained GNG. One [`OptionsEnv::step`] runs, for every
//! robot, the high-level action its caller chose (an index `i` of `A⁰`: the A¹ option
//! `TF_ij` then `HC`, the macro pair, or a primitive step; see `soda_agent::pair`) from the
//! winner where the robot stands to the option's end, and reports an [`OptionStep`]: the
//! navigation rewards of its primitive steps (`soda_agent::nav_reward`), their SMDP return
//! and `γ^k`, and whether the episode ended. The options learn as they run (§4.4) unless
//! [`OptionLearning::Frozen`]; what the caller learns over them is its own business.
//!
//! For one seed and one high-level policy the episodes are those of the Rust navigation
//! agent following that policy (`SlotAgent::scripted_nav`), bit for bit
//! (`tests/agent_equality.rs`).

mod config;
mod env;
mod error;

pub use config::{apply_sets, tile_grid};
pub use env::{EnvConfig, Observation, OptionLearning, OptionStep, OptionsEnv, load_features};
pub use error::EnvError;
