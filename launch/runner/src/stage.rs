//! The three stages of a tick, each with its set-up: what one pipeline process runs, and
//! what [`crate::Slots`] chains in one thread.
//!
//! - [`SimStage`]: the world of S robots and its scans and poses (the sim process);
//! - [`PerceptionStage`]: one perception slot per robot, each model file loaded once, the
//!   trained networks saved at the end (the perception process);
//! - [`AgentStage`]: one agent per robot (the agent process).
//!
//! Each is built from a [`RunSpec`] and the slots it serves (`from_spec`), or from parts for
//! callers that bring their own perception slots (the route replay, the diagnostics). A
//! stage's per-tick method allocates nothing: its buffers are made once, here.

use crate::run::RunError;
use crate::spec::{self, PerceptionSpec, RunSpec};
use soda_agent::{AgentKind, SlotAgent};
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_shared::config::{AgentConfig, SimConfig};
use soda_shared::msg::{BEAMS, EpisodeRecord, FeatureFrame, MotorCommand, PoseFrame, ScanFrame};
use soda_sim::{Map, SimError, World};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

/// The sim stage: a world of S robots and the scans and poses of the current tick.
pub struct SimStage {
    world: World,
    scans: Vec<ScanFrame>,
    poses: Vec<PoseFrame>,
}

impl SimStage {
    /// A world of one robot per trial of `trials`, in slot order.
    pub fn new(map: Arc<Map>, sim: &SimConfig, run_id: u64, run_seed: u64, trials: &[u64]) -> Result<Self, RunError> {
        let world = World::new(map, sim, run_id, run_seed, trials)?;
        let n = trials.len();
        Ok(Self { world, scans: vec![ScanFrame::default(); n], poses: vec![PoseFrame::default(); n] })
    }

    /// The world of `slots` (a pipeline of `spec`) on `map` (the spec's map, opened).
    pub fn from_spec(spec: &RunSpec, map: Arc<Map>, slots: &[spec::SlotSpec]) -> Result<Self, RunError> {
        let trials: Vec<u64> = slots.iter().map(|s| s.trial).collect();
        Self::new(map, &spec.sim, spec.run_id, spec.seed, &trials)
    }

    /// Tick 0: every robot scanned where it starts.
    pub fn start(&mut self) {
        self.world.observe(&mut self.scans);
        self.world.write_poses(&mut self.poses);
    }

    /// Applies `Command[t]`: the scans and poses become those of tick t+1. A batch the world
    /// refuses changes nothing.
    pub fn step(&mut self, commands: &[MotorCommand]) -> Result<(), SimError> {
        self.world.try_step(commands, &mut self.scans)?;
        self.world.write_poses(&mut self.poses);
        Ok(())
    }

    /// The current tick.
    pub fn tick(&self) -> u64 {
        self.world.tick()
    }

    pub fn scans(&self) -> &[ScanFrame] {
        &self.scans
    }

    pub fn poses(&self) -> &[PoseFrame] {
        &self.poses
    }
}

/// The perception stage: one slot per robot, and where each training slot's network goes.
pub struct PerceptionStage {
    stage: soda_perception::PerceptionStage,
    /// Training slots: the slot index, its trial and the file its network is saved to.
    saves: Vec<(usize, u64, PathBuf)>,
}

impl PerceptionStage {
    /// Slots made by the caller; nothing is saved at the end.
    pub fn new(slots: Vec<PerceptionSlot>) -> Self {
        Self { stage: soda_perception::PerceptionStage::new(slots), saves: Vec::new() }
    }

    /// The slots of `slots` (a pipeline of `spec`): a fresh GNG for each training slot, a
    /// frozen feature map for each serving one. Each model file is read once, and a network
    /// of another dimension is refused here, not at the first scan.
    pub fn from_spec(spec: &RunSpec, slots: &[spec::SlotSpec]) -> Result<Self, RunError> {
        let mut models: BTreeMap<&PathBuf, FeatureMap> = BTreeMap::new();
        let mut out = Vec::with_capacity(slots.len());
        let mut saves = Vec::new();
        for (k, s) in slots.iter().enumerate() {
            out.push(match &s.perception {
                PerceptionSpec::Train { save_to } => {
                    saves.push((k, s.trial, save_to.clone()));
                    PerceptionSlot::train(spec.gng.clone())
                }
                PerceptionSpec::Serve { model } => {
                    if !models.contains_key(model) {
                        let g = soda_perception::load_model_expecting(model, BEAMS)
                            .map_err(|source| RunError::Network { trial: s.trial, source })?;
                        models.insert(model, FeatureMap::from_gng(&g));
                    }
                    PerceptionSlot::serve(models[model].clone())
                }
            });
        }
        Ok(Self { stage: soda_perception::PerceptionStage::new(out), saves })
    }

    /// `Features[t]` of every slot from `Scan[t]` (a training slot learns the scan first).
    pub fn process(&mut self, scans: &[ScanFrame], features: &mut [FeatureFrame]) {
        self.stage.process(scans, features);
    }

    /// Saves each training slot's network (atomically); for a run that completed.
    pub fn save(&self) -> Result<(), RunError> {
        for (k, trial, path) in &self.saves {
            let g = self.stage.slots()[*k].gng().ok_or(RunError::Untrained { slot: *k })?;
            soda_perception::save_model(path, g).map_err(|source| RunError::Network { trial: *trial, source })?;
        }
        Ok(())
    }

    /// The perception slots (a training slot holds its network).
    pub fn slots(&self) -> &[PerceptionSlot] {
        self.stage.slots()
    }

    pub fn into_slots(self) -> Vec<PerceptionSlot> {
        self.stage.into_slots()
    }
}

/// The agent stage: one learning agent per robot.
pub struct AgentStage {
    agents: Vec<SlotAgent>,
    /// Where the learned options are saved at the end (`RunSpec::options_out`).
    options_out: Option<PathBuf>,
}

impl AgentStage {
    /// One agent per `(trial, kind)`, in slot order; each trial runs `episodes` episodes.
    pub fn new(
        slots: impl IntoIterator<Item = (u64, AgentKind)>,
        agent: &AgentConfig,
        sim: &SimConfig,
        run_seed: u64,
        episodes: u32,
    ) -> Result<Self, RunError> {
        let agents = slots
            .into_iter()
            .enumerate()
            .map(|(k, (trial, kind))| {
                SlotAgent::try_new(kind, agent, sim, run_seed, trial, episodes)
                    .map_err(|source| RunError::Agent { slot: k, source })
            })
            .collect::<Result<_, _>>()?;
        Ok(Self { agents, options_out: None })
    }

    /// Agents built by the caller, in slot order (a scripted one, `SlotAgent::scripted_nav`).
    pub fn from_agents(agents: Vec<SlotAgent>) -> Self {
        Self { agents, options_out: None }
    }

    /// The agents of `slots` (a pipeline of `spec`).
    pub fn from_spec(spec: &RunSpec, slots: &[spec::SlotSpec]) -> Result<Self, RunError> {
        let kinds = slots.iter().map(|s| Ok((s.trial, s.agent.kind()?))).collect::<Result<Vec<_>, RunError>>()?;
        let stage = Self::new(kinds, &spec.agent, &spec.sim, spec.seed, spec.episodes)?;
        Ok(Self { options_out: spec.options_out.clone(), ..stage })
    }

    /// With `RunSpec::options_out`, saves each learned-options navigation trial's options
    /// (atomically) as `trial-<id>.opt` there; for a run that completed. Reads the tables
    /// only: nothing the run computed changes.
    pub fn save(&self) -> Result<(), RunError> {
        let Some(dir) = &self.options_out else { return Ok(()) };
        for a in &self.agents {
            if let Some((options, units)) = a.learned_options() {
                let path = spec::options_path(dir, a.trial());
                soda_agent::pair::file::save_options(&path, options, units)
                    .map_err(|source| RunError::Options { trial: a.trial(), source })?;
            }
        }
        Ok(())
    }

    /// Every slot acts on `Features[t]` (and `Pose[t]`, for its records) into `Command[t]`;
    /// each episode that ends goes to `on_record` with its slot, in slot order.
    pub fn act(
        &mut self,
        features: &[FeatureFrame],
        poses: &[PoseFrame],
        commands: &mut [MotorCommand],
        mut on_record: impl FnMut(usize, EpisodeRecord),
    ) {
        for (k, agent) in self.agents.iter_mut().enumerate() {
            if let Some(r) = agent.act(&features[k], &poses[k], &mut commands[k]) {
                on_record(k, r);
            }
        }
    }

    /// True once every slot's trial is over: `Command[t]` is then never applied.
    pub fn done(&self) -> bool {
        self.agents.iter().all(SlotAgent::done)
    }

    /// The agents (their learned tables, their episode counters).
    pub fn agents(&self) -> &[SlotAgent] {
        &self.agents
    }
}
