//! What can go wrong building or driving an [`crate::OptionsEnv`], and the fix.

use soda_shared::NavAgent;
use soda_shared::config::Invalid;
use soda_shared::msg::BEAMS;
use std::path::PathBuf;

/// An environment that cannot be built, or a call it refuses (refused calls change nothing).
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    #[error("num_envs 0; fix: at least 1 robot")]
    NoRobots,
    #[error("the network has {units} units; fix: a trained network (`soda babble`, `soda gng fit`) of at least 2")]
    Untrained { units: usize },
    #[error(
        "the network's prototypes have {dim} numbers, the laser {BEAMS} beams; fix: a network babbled on this laser"
    )]
    Dimension { dim: usize },
    #[error("config: field `{}` {}; fix: {}", .0.field, .0.problem, .0.fix)]
    Config(Invalid),
    #[error(transparent)]
    Sim(#[from] soda_sim::SimError),
    #[error(transparent)]
    Model(#[from] soda_perception::ModelError),
    #[error(transparent)]
    Options(#[from] soda_agent::pair::file::OptionsFileError),
    #[error(
        "options file {path}: the high-level actions are {options:?}, which learn nothing; fix: use the learned \
         options (NavAgent::Options, options=\"learned\") with an options file"
    )]
    OptionsKind { path: PathBuf, options: NavAgent },
    #[error("{what}: {got} for {robots} robots; fix: one per robot")]
    Count { what: &'static str, got: usize, robots: usize },
    #[error(
        "robot {robot}: action {action} is not a high-level action; fix: 0 (forward), 1 (backward), 2 (left) or 3 (right)"
    )]
    Action { robot: usize, action: usize },
    #[error("robot {robot} has never been reset with a seed; fix: reset with a seed before stepping")]
    NotReset { robot: usize },
}
