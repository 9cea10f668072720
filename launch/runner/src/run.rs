//! The one tick loop: sim, perception and agents chained in one process.
//!
//! It is the reference the multi-process pipeline is checked against, so the order of
//! operations is fixed (`ARCHITECTURE.md`, "The tick"):
//!
//! ```text
//! world.observe(scans); world.write_poses(poses)                       (tick 0)
//! loop {
//!     for each slot k: perception[k].process(scan[k]) → feat[k];
//!                      agent[k].act(feat[k], pose[k]) → cmd[k] (+ record)
//!     watch the tick
//!     if every agent is done: break
//!     world.step(cmds, scans); world.write_poses(poses)
//! }
//! ```
//!
//! Same inputs, same seed: the same records in the same order, bit for bit. Everything that
//! steps slots in one process (the in-process runner, the route replay, the diagnostics, the
//! bench) goes through [`Slots::run`]; what differs is only what watches it ([`Watch`]).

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
    #[error(transparent)]
    Map(#[from] soda_sim::MapError),
    #[error("slot {slot}: {source}")]
    Agent { slot: usize, source: AgentError },
    #[error(transparent)]
    Model(#[from] soda_perception::ModelError),
    #[error(transparent)]
    Spec(#[from] crate::spec::SpecError),
    #[error("slot {slot} was to train a network but holds none; fix: give it `PerceptionSpec::Train`")]
    Untrained { slot: usize },
    #[error("an in-process pipeline thread panicked")]
    Panicked,
}

/// One slot of a run: which trial, what its agent does, what its perception does.
#[derive(Debug, Clone)]
pub struct SlotSpec {
    pub trial: u64,
    pub kind: AgentKind,
    pub perception: PerceptionSlot,
}

/// One tick as every agent has just acted on it: what a [`Watch`] may look at.
pub struct TickState<'a> {
    /// The tick just acted on (its scans, features and poses; the commands answer them).
    pub tick: u64,
    pub scans: &'a [ScanFrame],
    pub features: &'a [FeatureFrame],
    pub commands: &'a [MotorCommand],
    pub poses: &'a [PoseFrame],
    pub agents: &'a [SlotAgent],
}

/// What watches a run: every finished episode (in slot order within a tick), and every tick
/// once all agents have acted.
pub trait Watch {
    fn record(&mut self, _rec: &EpisodeRecord) {}
    fn tick(&mut self, _state: &TickState<'_>) {}
}

/// A closure over records as a [`Watch`] that ignores ticks.
pub struct Records<F>(pub F);

impl<F: FnMut(&EpisodeRecord)> Watch for Records<F> {
    fn record(&mut self, rec: &EpisodeRecord) {
        (self.0)(rec)
    }
}

/// A world and its slots, with the buffers of one tick: everything [`Slots::run`] steps.
pub struct Slots {
    world: World,
    perception: Vec<PerceptionSlot>,
    agents: Vec<SlotAgent>,
    scans: Vec<ScanFrame>,
    features: Vec<FeatureFrame>,
    commands: Vec<MotorCommand>,
    poses: Vec<PoseFrame>,
}

impl Slots {
    /// Builds the world and the agents of `slots`; each trial runs `episodes` episodes.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        map: Arc<Map>,
        sim: &SimConfig,
        agent: &AgentConfig,
        run_id: u64,
        run_seed: u64,
        slots: Vec<SlotSpec>,
        episodes: u32,
    ) -> Result<Self, RunError> {
        let trials: Vec<u64> = slots.iter().map(|s| s.trial).collect();
        let world = World::new(map, sim, run_id, run_seed, &trials)?;
        let mut agents = Vec::with_capacity(slots.len());
        let mut perception = Vec::with_capacity(slots.len());
        for (k, s) in slots.into_iter().enumerate() {
            let a = SlotAgent::try_new(s.kind, agent, sim, run_seed, s.trial, episodes)
                .map_err(|source| RunError::Agent { slot: k, source })?;
            agents.push(a);
            perception.push(s.perception);
        }
        let n = agents.len();
        Ok(Self {
            world,
            perception,
            agents,
            scans: vec![ScanFrame::default(); n],
            features: vec![FeatureFrame::default(); n],
            commands: vec![MotorCommand::default(); n],
            poses: vec![PoseFrame::default(); n],
        })
    }

    /// Steps every slot until every agent is done; returns the last tick stepped.
    pub fn run(&mut self, watch: &mut impl Watch) -> u64 {
        let Self { world, perception, agents, scans, features, commands, poses } = self;
        world.observe(scans);
        world.write_poses(poses);
        loop {
            for k in 0..agents.len() {
                perception[k].process(&scans[k], &mut features[k]);
                if let Some(rec) = agents[k].act(&features[k], &poses[k], &mut commands[k]) {
                    watch.record(&rec);
                }
            }
            watch.tick(&TickState { tick: world.tick(), scans, features, commands, poses, agents });
            if agents.iter().all(SlotAgent::done) {
                break;
            }
            world.step(commands, scans);
            world.write_poses(poses);
        }
        world.tick()
    }

    /// The perception slots (a training slot holds its network).
    pub fn perception(&self) -> &[PerceptionSlot] {
        &self.perception
    }

    /// The agents (their learned tables, their episode counters).
    pub fn agents(&self) -> &[SlotAgent] {
        &self.agents
    }
}

/// How a run ended.
#[derive(Debug)]
pub struct RunEnd {
    /// The perception slots as they ended (a babbling slot holds its trained network).
    pub perception: Vec<PerceptionSlot>,
    /// The last tick stepped.
    pub ticks: u64,
}

/// Runs every slot for `episodes` episodes in one world, handing each finished episode to
/// `on_record`, until every agent is done.
#[allow(clippy::too_many_arguments)]
pub fn run(
    map: Arc<Map>,
    sim: &SimConfig,
    agent: &AgentConfig,
    run_id: u64,
    run_seed: u64,
    slots: Vec<SlotSpec>,
    episodes: u32,
    on_record: impl FnMut(&EpisodeRecord),
) -> Result<RunEnd, RunError> {
    let mut s = Slots::new(map, sim, agent, run_id, run_seed, slots, episodes)?;
    let ticks = s.run(&mut Records(on_record));
    Ok(RunEnd { perception: s.perception, ticks })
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
    end.perception.into_iter().next().and_then(|p| p.gng().cloned()).ok_or(RunError::Untrained { slot: 0 })
}
