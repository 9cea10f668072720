//! SODA's learning agents, as a pure, deterministic library (DESIGN §6).
//!
//! - [`sarsa`]: tabular Sarsa(λ) with replacing traces and SMDP updates, usable on any
//!   discrete MDP (see `examples/gridworld.rs`).

pub mod sarsa;
