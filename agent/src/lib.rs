//! SODA's learning agents (Provost, Kuipers & Miikkulainen), as a pure, deterministic
//! library: given the same frames and seed, every kind of agent gives the same commands.
//!
//! - [`sarsa`]: tabular Sarsa(λ) with replacing traces and SMDP updates, usable on any
//!   discrete MDP (see `examples/gridworld.rs`).
//! - [`actions`]: the primitive actions A⁰ in the motor basis and the TF action sets (Eq. 3).
//! - [`skill`]: the option interface ([`skill::Skill`]) and the SMDP policy over options.
//! - [`options`]: TF and HC options (§3.3–3.4) and the hard-coded macros they replace.
//! - [`pair`]: a TF option then an HC option as one high-level action (the A¹ options, §3.5).
//! - [`SlotAgent`]: one robot's agent of an [`AgentKind`]: navigation (§4.4), babbling,
//!   or the TF and HC experiments (§4.2, §4.3).

pub mod actions;
mod babble;
mod nav;
pub mod options;
pub mod pair;
mod protocol;
pub mod sarsa;
pub mod skill;
mod slot;
#[cfg(test)]
mod test_frames;

pub use babble::BabbleKind;
pub use nav::{NavKey, NavSkill, ScriptedPolicy, nav_reward};
pub use pair::option_label;
pub use protocol::{HcExperiment, TfExperiment};
pub use slot::{AgentError, AgentKind, SlotAgent};
