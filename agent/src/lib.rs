//! SODA's learning agents, as a pure, deterministic library (DESIGN §6).
//!
//! - [`sarsa`]: tabular Sarsa(λ) with replacing traces and SMDP updates, usable on any
//!   discrete MDP (see `examples/gridworld.rs`).
//! - [`actions`]: the primitive actions A⁰ in the motor basis and the TF action sets (Eq. 3).
//! - [`skill`]: the option interface ([`skill::Skill`]) and the SMDP policy over options.
//! - [`options`]: TF and HC options (§3.3–3.4) and the hard-coded macros they replace.
//! - [`slot`]: [`SlotAgent`], one robot's agent (navigation, babbling, experiments).

pub mod actions;
pub mod options;
pub mod sarsa;
pub mod skill;
pub mod slot;
#[cfg(test)]
mod test_frames;

pub use slot::{AgentError, AgentKind, BabbleKind, SlotAgent};
