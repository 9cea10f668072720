//! The one tick loop: sim, perception and agents chained in one process.
//!
//! It is the reference the multi-process pipeline is checked against, so the order of
//! operations is fixed (`ARCHITECTURE.md`, "The tick"):
//!
//! ```text
//! world.observe(scans); world.write_poses(poses)                       (tick 0)
//! loop {
//!     for each slot k: perception[k].process(scan[k]) → feat[k]     (PerceptionStage::process)
//!     for each slot k: agent[k].act(feat[k], pose[k]) → cmd[k] (+ record)
//!     watch the tick
//!     if every agent is done: break
//!     world.step(cmds, scans); world.write_poses(poses)
//! }
//! ```
//!
//! Same inputs, same seed: the same records in the same order, bit for bit. Everything that
//! steps slots in one process (the in-process runner, the route replay, the diagnostics, the
//! bench) goes through [`Slots::run`]; what differs is only what watches it ([`Watch`]).

use crate::spec::RunSpec;
use crate::stage::{AgentStage, PerceptionStage, SimStage};
use soda_agent::{AgentError, AgentKind, BabbleKind, SlotAgent};
use soda_perception::{Gng, PerceptionSlot};
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::{EpisodeRecord, FeatureFrame, MotorCommand, PoseFrame, ScanFrame};
use soda_sim::{Map, SimError};
use std::sync::Arc;
use std::time::{Duration, Instant};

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
    #[error("trial {trial}: {source}")]
    Network { trial: u64, source: soda_perception::ModelError },
    #[error(transparent)]
    Spec(#[from] crate::spec::SpecError),
    #[error("slot {slot} was to train a network but holds none; fix: give it `PerceptionSpec::Train`")]
    Untrained { slot: usize },
    #[error("trial {trial}: {source}")]
    Options { trial: u64, source: soda_agent::pair::file::OptionsFileError },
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
/// once all agents have acted; it may end the run early.
pub trait Watch {
    fn record(&mut self, _rec: &EpisodeRecord) {}
    fn tick(&mut self, _state: &TickState<'_>) {}
    /// Asked after each tick: `false` ends the run there, as if every agent were done.
    fn go_on(&self) -> bool {
        true
    }
}

/// A closure over records as a [`Watch`] that ignores ticks.
pub struct Records<F>(pub F);

impl<F: FnMut(&EpisodeRecord)> Watch for Records<F> {
    fn record(&mut self, rec: &EpisodeRecord) {
        (self.0)(rec)
    }
}

/// The three stages of one pipeline and the buffers between them: everything [`Slots::run`]
/// steps.
pub struct Slots {
    sim: SimStage,
    perception: PerceptionStage,
    agents: AgentStage,
    features: Vec<FeatureFrame>,
    commands: Vec<MotorCommand>,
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
        let sim_stage = SimStage::new(map, sim, run_id, run_seed, &trials)?;
        let agents = AgentStage::new(slots.iter().map(|s| (s.trial, s.kind)), agent, sim, run_seed, episodes)?;
        let perception = PerceptionStage::new(slots.into_iter().map(|s| s.perception).collect());
        Ok(Self::chain(sim_stage, perception, agents))
    }

    /// The stages of `slots` (a pipeline of `spec`, or any selection of its slots), as the
    /// pipeline's three processes build them.
    pub fn from_spec(spec: &RunSpec, map: Arc<Map>, slots: &[crate::spec::SlotSpec]) -> Result<Self, RunError> {
        let sim = SimStage::from_spec(spec, map, slots)?;
        let agents = AgentStage::from_spec(spec, slots)?;
        let perception = PerceptionStage::from_spec(spec, slots)?;
        Ok(Self::chain(sim, perception, agents))
    }

    /// Stages built by the caller, one slot each per robot in slot order.
    pub fn chain(sim: SimStage, perception: PerceptionStage, agents: AgentStage) -> Self {
        let n = agents.agents().len();
        Self {
            sim,
            perception,
            agents,
            features: vec![FeatureFrame::default(); n],
            commands: vec![MotorCommand::default(); n],
        }
    }

    /// Steps every slot until every agent is done; returns the last tick stepped.
    pub fn run(&mut self, watch: &mut impl Watch) -> u64 {
        self.run_inner::<false>(watch, &mut StageTimes::default())
    }

    /// [`Slots::run`], adding the time each stage took to `times` (a few clock reads a tick).
    pub fn run_timed(&mut self, watch: &mut impl Watch, times: &mut StageTimes) -> u64 {
        self.run_inner::<true>(watch, times)
    }

    // Every slot's perception, then every slot's agent: slot k's agent reads only slot k's
    // features, so the records are those of one pass slot by slot, in the same order.
    fn run_inner<const TIMED: bool>(&mut self, watch: &mut impl Watch, times: &mut StageTimes) -> u64 {
        let Self { sim, perception, agents, features, commands } = self;
        let lap = |clock: &mut Option<Instant>, into: &mut Duration| {
            if TIMED {
                let now = Instant::now();
                if let Some(t) = clock.replace(now) {
                    *into += now - t;
                }
            }
        };
        let mut clock = None;
        lap(&mut clock, &mut times.sim);
        sim.start();
        lap(&mut clock, &mut times.sim);
        loop {
            perception.process(sim.scans(), features);
            lap(&mut clock, &mut times.perception);
            agents.act(features, sim.poses(), commands, |_, rec| watch.record(&rec));
            watch.tick(&TickState {
                tick: sim.tick(),
                scans: sim.scans(),
                features,
                commands,
                poses: sim.poses(),
                agents: agents.agents(),
            });
            lap(&mut clock, &mut times.agent);
            if !watch.go_on() || agents.done() {
                break;
            }
            if let Err(e) = sim.step(commands) {
                // The agents make every command: one the world refuses is a bug here.
                panic!("World::step: {e}");
            }
            lap(&mut clock, &mut times.sim);
        }
        sim.tick()
    }

    /// Saves each training slot's network and, with `RunSpec::options_out`, each
    /// learned-options trial's options, for slots built by [`Slots::from_spec`].
    pub fn save(&self) -> Result<(), RunError> {
        self.perception.save()?;
        self.agents.save()
    }

    /// The perception slots (a training slot holds its network).
    pub fn perception(&self) -> &[PerceptionSlot] {
        self.perception.slots()
    }

    /// The agents (their learned tables, their episode counters).
    pub fn agents(&self) -> &[SlotAgent] {
        self.agents.agents()
    }
}

/// Wall time spent in each stage of the tick loop ([`Slots::run_timed`]); the agent's share
/// includes the watcher's.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    /// Moving the robots and scanning (the sim stage).
    pub sim: Duration,
    /// Features from the scans (the perception stage).
    pub perception: Duration,
    /// The agents acting on the features (the agent stage).
    pub agent: Duration,
}

impl std::ops::AddAssign for StageTimes {
    fn add_assign(&mut self, o: Self) {
        self.sim += o.sim;
        self.perception += o.perception;
        self.agent += o.agent;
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
    Ok(RunEnd { perception: s.perception.into_slots(), ticks })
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
    let cfg = crate::spec::babble_walk(agent, steps);
    let spec = SlotSpec { trial, kind: AgentKind::Babble(kind), perception: PerceptionSlot::train(gng) };
    let end = run(map, sim, &cfg, 0, run_seed, vec![spec], 1, |_| {})?;
    end.perception.into_iter().next().and_then(|p| p.gng().cloned()).ok_or(RunError::Untrained { slot: 0 })
}
