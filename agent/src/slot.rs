//! The per-slot agent: one robot's agent of any kind, behind one call per tick.
//!
//! [`SlotAgent::act`] answers one [`FeatureFrame`] with one [`MotorCommand`]. The pipeline's
//! agent process and the in-process runner both call it, so for one seed they give
//! bit-identical results. Every random number comes from
//! `seed::stream(run_seed, trial, Purpose::Agent)` (`Purpose::Babble` for babbling).
//!
//! Episodes: the first frame after a reset starts the episode and its first decision. Each
//! later frame is the result of the last command: one primitive step. When the kind's
//! episode ends (the `nav`, `babble` and `protocol` modules say when) the agent makes its
//! [`EpisodeRecord`] and commands the kind's reset with the next episode number. After
//! the last episode `done()` is true and every command is a `ResetKind::Halt`: the sim and
//! perception stop working on the slot.

use crate::actions::{Action, MotorBasis};
use crate::babble::{Babble, BabbleKind};
use crate::nav::{Nav, NavKey, NavSkill, ScriptedPolicy};
use crate::pair::PairOption;
use crate::protocol::{HcExperiment, HcProtocol, TfExperiment, TfProtocol};
use crate::sarsa::Sarsa;
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, Invalid, SimConfig, Validate};
use soda_shared::msg::{
    EpisodeRecord, FeatureFrame, MAX_TOP_N, MAX_UNITS, MotorCommand, Outcome, PoseFrame, ResetKind,
};
use soda_shared::seed::{Purpose, SodaRng, stream};

/// What a slot's agent does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AgentKind {
    /// Navigation (§4.4) over primitives, macro pairs or A¹ options.
    Nav(NavAgent),
    /// A random walk that trains the GNG (the caller's `PerceptionSlot::train`).
    Babble(BabbleKind),
    /// The TF experiment of §4.2.
    Tf(TfExperiment),
    /// The HC experiment of §4.3.
    Hc(HcExperiment),
}

/// A slot agent that cannot be built: which parameter, and the fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AgentError {
    #[error("agent config: field `{}` {}; fix: {}", .0.field, .0.problem, .0.fix)]
    Config(Invalid),
    #[error("TfExperiment: progress {0} is not an index of A⁰; fix: use 0 forward, 1 backward, 2 left, 3 right")]
    Progress(u8),
    #[error("HcExperiment: top_n {0} is out of range; fix: use 1 to {MAX_TOP_N}")]
    TopN(u8),
    #[error("HcExperiment: feature {0} is out of range; fix: use a unit index below {MAX_UNITS}")]
    Feature(u16),
}

/// Counters of the episode in flight, kept by the kind's agent.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Stats {
    pub(crate) steps: u64,
    pub(crate) decisions: u64,
    pub(crate) ret: f64,
    pub(crate) max_feature: f64,
}

/// What the kind's agent wants at this frame.
pub(crate) enum Tick {
    Drive {
        action: Action,
        label: u16,
        new_decision: bool,
    },
    /// Place the robot; not a step of any episode.
    Place(ResetKind, [f32; 3]),
    /// The episode ended at this frame; the next one starts after this reset.
    End(Outcome, ResetKind, [f32; 3]),
}

enum Brain {
    Nav(Box<Nav>),
    Babble(Box<Babble>),
    Tf(Box<TfProtocol>),
    Hc(Box<HcProtocol>),
}

/// One slot's agent. See the module docs for the episode loop.
pub struct SlotAgent {
    kind: AgentKind,
    brain: Brain,
    basis: MotorBasis,
    rng: SodaRng,
    trial: u64,
    episodes: u32,
    episode: u32,
    stats: Stats,
    done: bool,
    /// The units of the network the last frame came from.
    units: u16,
}

impl SlotAgent {
    /// Builds the agent of `trial`, which runs `episodes` episodes.
    ///
    /// # Panics
    /// With the [`AgentError`] message if the config or the kind is invalid; use
    /// [`SlotAgent::try_new`] to handle that.
    pub fn new(kind: AgentKind, cfg: &AgentConfig, sim: &SimConfig, run_seed: u64, trial: u64, episodes: u32) -> Self {
        Self::try_new(kind, cfg, sim, run_seed, trial, episodes).unwrap_or_else(|e| panic!("{e}"))
    }

    pub fn try_new(
        kind: AgentKind,
        cfg: &AgentConfig,
        sim: &SimConfig,
        run_seed: u64,
        trial: u64,
        episodes: u32,
    ) -> Result<Self, AgentError> {
        cfg.validate().map_err(AgentError::Config)?;
        let brain = match kind {
            AgentKind::Nav(agent) => Brain::Nav(Box::new(Nav::new(agent, cfg))),
            AgentKind::Babble(b) => Brain::Babble(Box::new(Babble::new(b, cfg))),
            AgentKind::Tf(x) => Brain::Tf(Box::new(TfProtocol::new(x, cfg)?)),
            AgentKind::Hc(x) => Brain::Hc(Box::new(HcProtocol::new(x, cfg)?)),
        };
        let purpose = if matches!(kind, AgentKind::Babble(_)) { Purpose::Babble } else { Purpose::Agent };
        Ok(Self {
            kind,
            brain,
            basis: MotorBasis::from_sim(sim),
            rng: stream(run_seed, trial, purpose),
            trial,
            episodes,
            episode: 0,
            stats: Stats::default(),
            done: episodes == 0,
            units: 0,
        })
    }

    /// A navigation agent over `agent`'s high-level actions whose every choice is
    /// `script`'s: nothing learns but the skills, and the agent's random stream feeds the
    /// skills alone. It holds an environment that runs the same skills for an outside
    /// policy (`soda-env`) to the numbers of this agent.
    pub fn scripted_nav(
        agent: NavAgent,
        script: ScriptedPolicy,
        cfg: &AgentConfig,
        sim: &SimConfig,
        run_seed: u64,
        trial: u64,
        episodes: u32,
    ) -> Result<Self, AgentError> {
        let mut a = Self::try_new(AgentKind::Nav(agent), cfg, sim, run_seed, trial, episodes)?;
        a.brain = Brain::Nav(Box::new(Nav::scripted(agent, cfg, script)));
        Ok(a)
    }

    pub fn kind(&self) -> AgentKind {
        self.kind
    }
    pub fn trial(&self) -> u64 {
        self.trial
    }
    /// The episode in flight (or, once done, the number of episodes run).
    pub fn episode(&self) -> u32 {
        self.episode
    }
    /// The trial is finished: `act` now only emits [`ResetKind::Halt`] commands.
    pub fn done(&self) -> bool {
        self.done
    }
    /// The navigation policy's learner (navigation kinds only).
    pub fn nav_learner(&self) -> Option<&Sarsa<NavKey>> {
        match &self.brain {
            Brain::Nav(n) => Some(n.learner()),
            _ => None,
        }
    }

    /// A navigation agent's learned A¹ options (the TF and HC tables, `NavAgent::Options`
    /// only), with the units of the network its last frame came from: what
    /// `pair::file::save_options` writes.
    pub fn learned_options(&self) -> Option<(&PairOption, usize)> {
        match &self.brain {
            Brain::Nav(n) => match n.skill() {
                NavSkill::Options(p) => Some((p, usize::from(self.units))),
                _ => None,
            },
            _ => None,
        }
    }

    /// Answers frame `f` with `cmd`; returns the record of an episode that ended at `f`.
    /// `pose` is ground truth, copied into the record's `end_pose` and never learned from.
    pub fn act(&mut self, f: &FeatureFrame, pose: &PoseFrame, cmd: &mut MotorCommand) -> Option<EpisodeRecord> {
        *cmd = MotorCommand {
            run_id: f.run_id,
            tick: f.tick,
            slot: f.slot,
            episode: self.episode,
            ..MotorCommand::default()
        };
        if self.done {
            cmd.reset = ResetKind::Halt as u8;
            return None;
        }
        self.units = f.units;
        let (st, rng) = (&mut self.stats, &mut self.rng);
        let t = match &mut self.brain {
            Brain::Nav(b) => b.tick(f, st, rng),
            Brain::Babble(b) => b.tick(f, st, rng),
            Brain::Tf(b) => b.tick(f, st, rng),
            Brain::Hc(b) => b.tick(f, st, rng),
        };
        match t {
            Tick::Drive { action, label, new_decision } => {
                let (v, omega) = self.basis.command(action);
                cmd.v = v;
                cmd.omega = omega;
                cmd.action = label;
                cmd.new_decision = new_decision as u8;
                None
            }
            Tick::Place(kind, pose) => {
                cmd.reset = kind as u8;
                cmd.reset_pose = pose;
                None
            }
            Tick::End(outcome, kind, reset_pose) => {
                let rec = self.record(f, pose, outcome);
                self.episode += 1;
                if self.episode >= self.episodes {
                    self.done = true;
                    cmd.reset = ResetKind::Halt as u8;
                } else {
                    cmd.episode = self.episode;
                    cmd.reset = kind as u8;
                    cmd.reset_pose = reset_pose;
                }
                Some(rec)
            }
        }
    }

    /// The record of the episode that ended at `f`; the next episode's counters start at 0.
    fn record(&mut self, f: &FeatureFrame, pose: &PoseFrame, outcome: Outcome) -> EpisodeRecord {
        let s = std::mem::take(&mut self.stats);
        EpisodeRecord {
            run_id: f.run_id,
            trial: self.trial as u32,
            episode: self.episode,
            slot: f.slot,
            pipeline: 0,
            steps: s.steps,
            decisions: s.decisions,
            ret: s.ret,
            end_tick: f.tick,
            end_pose: [pose.x as f32, pose.y as f32, pose.theta as f32],
            max_feature: s.max_feature as f32,
            outcome: outcome as u8,
            _pad: [0; 7],
        }
    }
}

#[cfg(test)]
mod tests;
