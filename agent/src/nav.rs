//! The navigation agents of §4.4, the task that shows what the options are worth: one
//! Sarsa(λ) policy over four high-level actions, one per member of `A⁰`, each run as a
//! skill to its end: a primitive step, a macro pair or an A¹ option (`crate::pair`).
//!
//! The state is `⟨stall, compass, winner⟩`, plus the tile when `NavConfig::use_tile` and
//! the frame has one. Every primitive step is rewarded 0 if `in_goal`, else −6 if `stall`,
//! else −1. An episode ends at the goal (terminal: no bootstrap) or after `nav.timeout`
//! steps (not terminal: bootstrap). A skill cut off by the end of an episode is truncated
//! for its own learner (it bootstraps): the navigation goal is not part of its task.

use crate::actions::{A0, Action};
use crate::pair::{MacroPair, PairLeg, PairOption, option_label};
use crate::sarsa::{End, Sarsa};
use crate::skill::{OneStep, Skill, SmdpPolicy};
use crate::slot::{Stats, Tick};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, NavConfig};
use soda_shared::msg::{FeatureFrame, Outcome, ResetKind};
use soda_shared::seed::SodaRng;

/// The hashed navigation state of §4.4.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NavKey {
    pub stall: u8,
    pub compass: u8,
    pub winner: u16,
    /// The position tile, (0, 0) when tiles are not used.
    pub tile: (u16, u16),
}

impl NavKey {
    pub fn of(f: &FeatureFrame, use_tile: bool) -> Self {
        let tile = if use_tile && f.tile.present != 0 { (f.tile.x, f.tile.y) } else { (0, 0) };
        Self { stall: f.stall, compass: f.compass, winner: f.winner, tile }
    }
}

/// The task's reward for the step that led to `f` (§4.4).
pub fn nav_reward(f: &FeatureFrame, nav: &NavConfig) -> f64 {
    if f.in_goal != 0 {
        nav.reward_goal
    } else if f.stall != 0 {
        nav.reward_stall
    } else {
        nav.reward_step
    }
}

/// A fixed high-level policy: the index in `A⁰` of the high-level action to start at the
/// frame where a decision is made. It draws no random numbers, so a navigation agent that
/// follows one draws only its skills' (see `SlotAgent::scripted_nav`).
pub type ScriptedPolicy = fn(&FeatureFrame) -> usize;

/// A navigation agent's high-level actions: the skill that the policy's choice `o` starts.
#[derive(Debug, Clone)]
pub enum NavSkill {
    /// `A⁰[o]` for one step.
    Primitive(OneStep),
    Macros(MacroPair),
    Options(PairOption),
}

impl NavSkill {
    pub fn new(agent: NavAgent, cfg: &AgentConfig) -> Self {
        match agent {
            NavAgent::Primitive => Self::Primitive(OneStep(A0[0])),
            NavAgent::Macros => Self::Macros(MacroPair::new(&cfg.tf, &cfg.hc)),
            NavAgent::Options => Self::Options(PairOption::new(&cfg.tf, &cfg.hc)),
        }
    }
    /// Makes high-level action `o` (an index of `A⁰`) the one the next start runs.
    pub fn select(&mut self, o: usize) {
        match self {
            Self::Primitive(s) => *s = OneStep(A0[o]),
            Self::Macros(m) => m.select(o),
            Self::Options(p) => p.select(o),
        }
    }
    /// The leg of a pair whose action was returned last; `None` for a primitive, or between
    /// pairs.
    pub fn running_leg(&self) -> Option<PairLeg> {
        match self {
            Self::Primitive(_) => None,
            Self::Macros(m) => m.running_leg(),
            Self::Options(p) => p.running_leg(),
        }
    }
}

impl Skill<FeatureFrame> for NavSkill {
    fn can_start(&self, f: &FeatureFrame) -> bool {
        match self {
            Self::Primitive(s) => s.can_start(f),
            Self::Macros(m) => m.can_start(f),
            Self::Options(p) => p.can_start(f),
        }
    }
    fn start(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Action {
        match self {
            Self::Primitive(s) => s.start(f, rng),
            Self::Macros(m) => m.start(f, rng),
            Self::Options(p) => p.start(f, rng),
        }
    }
    fn step(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Option<Action> {
        match self {
            Self::Primitive(s) => s.step(f, rng),
            Self::Macros(m) => m.step(f, rng),
            Self::Options(p) => p.step(f, rng),
        }
    }
    fn interrupt(&mut self, f: &FeatureFrame, rng: &mut SodaRng) {
        match self {
            Self::Primitive(s) => s.interrupt(f, rng),
            Self::Macros(m) => m.interrupt(f, rng),
            Self::Options(p) => p.interrupt(f, rng),
        }
    }
}

/// A navigation agent: the policy, and the skill it runs.
pub(crate) struct Nav {
    agent: NavAgent,
    policy: SmdpPolicy<NavKey>,
    /// Chooses in place of `policy`, which then neither learns nor draws.
    script: Option<ScriptedPolicy>,
    nav: NavConfig,
    skill: NavSkill,
    /// The running decision's `MotorCommand::action`.
    label: u16,
    /// The next frame starts an episode.
    fresh: bool,
}

impl Nav {
    pub(crate) fn new(agent: NavAgent, cfg: &AgentConfig) -> Self {
        Self {
            agent,
            policy: SmdpPolicy::new(cfg.nav.sarsa.clone(), A0.len()),
            nav: cfg.nav.clone(),
            script: None,
            skill: NavSkill::new(agent, cfg),
            label: 0,
            fresh: true,
        }
    }

    /// A navigation agent whose choices are `script`'s.
    pub(crate) fn scripted(agent: NavAgent, cfg: &AgentConfig, script: ScriptedPolicy) -> Self {
        Self { script: Some(script), ..Self::new(agent, cfg) }
    }

    pub(crate) fn learner(&self) -> &Sarsa<NavKey> {
        self.policy.learner()
    }

    pub(crate) fn skill(&self) -> &NavSkill {
        &self.skill
    }

    fn key(&self, f: &FeatureFrame) -> NavKey {
        NavKey::of(f, self.nav.use_tile)
    }

    /// Starts high-level action `o` at `f`: a new decision.
    fn launch(&mut self, o: usize, f: &FeatureFrame, st: &mut Stats, rng: &mut SodaRng) -> Tick {
        st.decisions += 1;
        self.label = match self.agent {
            NavAgent::Primitive => o as u16,
            NavAgent::Macros | NavAgent::Options => option_label(o, f.winner),
        };
        self.skill.select(o);
        let action = self.skill.start(f, rng);
        Tick::Drive { action, label: self.label, new_decision: true }
    }

    pub(crate) fn tick(&mut self, f: &FeatureFrame, st: &mut Stats, rng: &mut SodaRng) -> Tick {
        if self.fresh {
            self.fresh = false;
            let o = match self.script {
                Some(script) => scripted_choice(script, f),
                None => self.policy.begin(self.key(f), rng),
            };
            return self.launch(o, f, st, rng);
        }
        let r = nav_reward(f, &self.nav);
        st.steps += 1;
        st.ret += r;
        let learned = self.script.is_none();
        if learned {
            self.policy.reward(r);
        }
        let goal = f.in_goal != 0;
        if goal || st.steps >= self.nav.timeout {
            self.skill.interrupt(f, rng);
            if learned {
                self.policy.end(if goal { End::Terminal } else { End::Truncated(self.key(f)) }, rng);
            }
            self.fresh = true;
            let outcome = if goal { Outcome::Goal } else { Outcome::Timeout };
            return Tick::End(outcome, ResetKind::Start, [0.0; 3]);
        }
        if let Some(action) = self.skill.step(f, rng) {
            return Tick::Drive { action, label: self.label, new_decision: false };
        }
        let o = match self.script {
            Some(script) => scripted_choice(script, f),
            None => self.policy.decide(self.key(f), rng),
        };
        self.launch(o, f, st, rng)
    }
}

/// `script`'s choice at `f`.
///
/// # Panics
/// If it is not an index of `A⁰`: a bug in the script.
fn scripted_choice(script: ScriptedPolicy, f: &FeatureFrame) -> usize {
    let o = script(f);
    assert!(o < A0.len(), "scripted policy chose {o}: not an index of A⁰ (0 to {})", A0.len() - 1);
    o
}
