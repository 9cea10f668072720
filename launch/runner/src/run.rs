//! The in-process runner: sim, perception and agent chained in one process.
//!
//! It is the reference the multi-process pipeline is checked against, so the order of
//! operations is fixed:
//!
//! ```text
//! world.observe(scans); world.write_poses(poses)                       (tick 0)
//! loop {
//!     for each slot k: perception[k].process(scan[k]) → feat[k];
//!                      agent[k].act(feat[k], pose[k]) → cmd[k] (+ record)
//!     if every agent is done: break
//!     world.step(cmds, scans); world.write_poses(poses)
//! }
//! ```
//!
//! Same inputs, same seed: the same records in the same order, bit for bit.

use soda_agent::{AgentError, AgentKind, BabbleKind, SlotAgent};
use soda_perception::{Gng, PerceptionSlot};
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::{EpisodeRecord, FeatureFrame, MotorCommand, PoseFrame, ScanFrame};
use soda_sim::{Map, SimError, World};
use std::sync::Arc;

/// A run that could not go on.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("slot {slot}: {source}")]
    Agent { slot: usize, source: AgentError },
    #[error("run: {slots} slots but {perception} perception slots; fix: give one perception slot per trial")]
    Slots { slots: usize, perception: usize },
}

/// One slot of a run: which trial, what its agent does, what its perception does.
#[derive(Debug, Clone)]
pub struct SlotSpec {
    pub trial: u64,
    pub kind: AgentKind,
    pub perception: PerceptionSlot,
}

/// How a run ended.
#[derive(Debug)]
pub struct RunEnd {
    /// The perception slots as they ended (a babbling slot holds its trained network).
    pub perception: Vec<PerceptionSlot>,
    /// The last tick stepped.
    pub ticks: u64,
}

/// Runs every slot for `episodes` episodes, calling `on_record` with each finished episode
/// (in slot order within a tick), until every agent is done.
#[allow(clippy::too_many_arguments)]
pub fn run(
    map: Arc<Map>,
    sim: &SimConfig,
    agent: &AgentConfig,
    run_id: u64,
    run_seed: u64,
    slots: Vec<SlotSpec>,
    episodes: u32,
    mut on_record: impl FnMut(&EpisodeRecord),
) -> Result<RunEnd, RunError> {
    let trials: Vec<u64> = slots.iter().map(|s| s.trial).collect();
    let mut world = World::new(map, sim, run_id, run_seed, &trials)?;
    let mut agents = Vec::with_capacity(slots.len());
    let mut perception = Vec::with_capacity(slots.len());
    for (k, s) in slots.into_iter().enumerate() {
        agents.push(
            SlotAgent::try_new(s.kind, agent, sim, run_seed, s.trial, episodes).map_err(|source| RunError::Agent { slot: k, source })?,
        );
        perception.push(s.perception);
    }
    let n = agents.len();
    let mut scans = vec![ScanFrame::default(); n];
    let mut feats = vec![FeatureFrame::default(); n];
    let mut cmds = vec![MotorCommand::default(); n];
    let mut poses = vec![PoseFrame::default(); n];

    world.observe(&mut scans);
    world.write_poses(&mut poses);
    loop {
        for k in 0..n {
            perception[k].process(&scans[k], &mut feats[k]);
            if let Some(rec) = agents[k].act(&feats[k], &poses[k], &mut cmds[k]) {
                on_record(&rec);
            }
        }
        if agents.iter().all(SlotAgent::done) {
            break;
        }
        world.step(&cmds, &mut scans);
        world.write_poses(&mut poses);
    }
    Ok(RunEnd { perception, ticks: world.tick() })
}

/// Babbles one robot for `steps` primitive steps (`steps + 1` scans, the first at the start
/// pose) while a fresh GNG trains on every scan; returns the network.
///
/// The walk is one episode of `steps` steps ([`BabbleKind`] says how it walks); its random
/// numbers come from `stream(run_seed, trial, Purpose::Babble)`.
#[allow(clippy::too_many_arguments)]
pub fn babble(
    map: Arc<Map>,
    sim: &SimConfig,
    agent: &AgentConfig,
    gng: GngParams,
    kind: BabbleKind,
    run_seed: u64,
    trial: u64,
    steps: u64,
) -> Result<Gng, RunError> {
    let mut cfg = agent.clone();
    cfg.nav.timeout = steps.max(1);
    let spec = SlotSpec { trial, kind: AgentKind::Babble(kind), perception: PerceptionSlot::train(gng) };
    let end = run(map, sim, &cfg, 0, run_seed, vec![spec], 1, |_| {})?;
    let slot = end.perception.into_iter().next().expect("one slot");
    Ok(slot.gng().expect("a training slot keeps its network").clone())
}
