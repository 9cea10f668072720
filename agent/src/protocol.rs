//! The option experiments of §4.2 (TF) and §4.3 (HC), which measure one option on its own
//! task: each episode places the robot and runs one option, learned or the earlier SODA's
//! macro, to termination.
//!
//! An episode's steps are the option's primitive steps and its return the sum of the
//! option's pseudo-rewards (Eq. 2 for TF, Eq. 5 for HC), for learned options and macros
//! alike. An episode is capped at `nav.timeout` steps (outcome `Timeout`; a learned option
//! is truncated); a finished option is outcome `Goal`. In the HC experiment a feature that
//! has not won after `nav.timeout` placements ends the episode as a `Timeout` of 0 steps.

use crate::actions::{A0, Action};
use crate::options::{HcMacro, HcOption, TfMacro, TfOption, feature, hc_pseudo_reward, tf_pseudo_reward};
use crate::pair::{option_label, slot_unit, unit_slot};
use crate::skill::Skill;
use crate::slot::{AgentError, Stats, Tick};
use soda_shared::config::{AgentConfig, HcConfig};
use soda_shared::msg::{FeatureFrame, MAX_TOP_N, MAX_UNITS, NO_UNIT, Outcome, ResetKind};
use soda_shared::seed::SodaRng;

/// §4.2: each episode, reset to `place` and run the TF option with progress action
/// `A⁰[progress]` of the winner there (learned, or the open-loop macro) to termination.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TfExperiment {
    /// x, y (m), θ (rad).
    pub place: [f32; 3],
    pub learned: bool,
    /// An index of A⁰.
    pub progress: u8,
}

/// §4.3: each episode, reset to random free poses until `feature` wins (those ticks are
/// not steps), then run `HC_feature` (learned over Top-`top_n`, or the macro) to
/// termination.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HcExperiment {
    pub feature: u16,
    pub learned: bool,
    pub top_n: u8,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Command the first placement.
    Place,
    /// Placed: the TF experiment starts its option at this frame; the HC experiment starts
    /// it if the feature wins, else places again.
    Placed,
    Running,
}

fn outcome(timeout: bool) -> Outcome {
    if timeout { Outcome::Timeout } else { Outcome::Goal }
}

/// The TF option the TF experiment runs: that of its progress action and the winner where
/// it starts.
#[derive(Debug, Clone)]
enum TfRunner {
    /// `TF_ij` for the one progress action `i` at `unit_slot(j)`, learning; the one running.
    Learned { tf_option: Vec<TfOption>, running: usize },
    /// The open-loop macro (its prototype is set at each start).
    Macro(TfMacro),
}

impl Skill<FeatureFrame> for TfRunner {
    fn can_start(&self, _: &FeatureFrame) -> bool {
        true
    }
    fn start(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Action {
        match self {
            Self::Learned { tf_option, running } => {
                *running = unit_slot(f.winner);
                tf_option[*running].start(f, rng)
            }
            Self::Macro(m) => {
                m.prototype = f.winner;
                m.start(f, rng)
            }
        }
    }
    fn step(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Option<Action> {
        match self {
            Self::Learned { tf_option, running } => tf_option[*running].step(f, rng),
            Self::Macro(m) => m.step(f, rng),
        }
    }
    fn interrupt(&mut self, f: &FeatureFrame, rng: &mut SodaRng) {
        match self {
            Self::Learned { tf_option, running } => tf_option[*running].interrupt(f, rng),
            Self::Macro(m) => m.interrupt(f, rng),
        }
    }
}

/// The TF experiment of §4.2.
pub(crate) struct TfProtocol {
    place: [f32; 3],
    progress: usize,
    timeout: u64,
    tf: TfRunner,
    phase: Phase,
    /// The prototype `j` of the running option.
    prototype: u16,
}

impl TfProtocol {
    pub(crate) fn new(x: TfExperiment, cfg: &AgentConfig) -> Result<Self, AgentError> {
        let progress = x.progress as usize;
        if progress >= A0.len() {
            return Err(AgentError::Progress(x.progress));
        }
        let tf = if x.learned {
            let tf_option = (0..=MAX_UNITS).map(|n| TfOption::new(progress, slot_unit(n), &cfg.tf)).collect();
            TfRunner::Learned { tf_option, running: 0 }
        } else {
            TfRunner::Macro(TfMacro { progress, prototype: NO_UNIT, stall_terminates: cfg.tf.stall_terminates })
        };
        Ok(Self { place: x.place, progress, timeout: cfg.nav.timeout, tf, phase: Phase::Place, prototype: NO_UNIT })
    }

    fn start(&mut self, f: &FeatureFrame, st: &mut Stats, rng: &mut SodaRng) -> Tick {
        self.phase = Phase::Running;
        st.decisions = 1;
        self.prototype = f.winner;
        let action = self.tf.start(f, rng);
        Tick::Drive { action, label: option_label(self.progress, self.prototype), new_decision: true }
    }

    pub(crate) fn tick(&mut self, f: &FeatureFrame, st: &mut Stats, rng: &mut SodaRng) -> Tick {
        match self.phase {
            Phase::Place => {
                self.phase = Phase::Placed;
                return Tick::Place(ResetKind::Pose, self.place);
            }
            Phase::Placed => return self.start(f, st, rng),
            Phase::Running => {}
        }
        st.steps += 1;
        let timeout = st.steps >= self.timeout;
        let next = if timeout {
            self.tf.interrupt(f, rng);
            None
        } else {
            self.tf.step(f, rng)
        };
        st.ret += tf_pseudo_reward(f, self.prototype, next.is_none() && !timeout);
        match next {
            Some(action) => {
                Tick::Drive { action, label: option_label(self.progress, self.prototype), new_decision: false }
            }
            None => {
                self.phase = Phase::Placed;
                Tick::End(outcome(timeout), ResetKind::Pose, self.place)
            }
        }
    }
}

/// The HC option the HC experiment runs.
#[derive(Debug, Clone)]
enum HcRunner {
    Learned(Box<HcOption>),
    /// The probing macro (each start resets it).
    Macro(HcMacro),
}

impl Skill<FeatureFrame> for HcRunner {
    fn can_start(&self, f: &FeatureFrame) -> bool {
        match self {
            Self::Learned(h) => h.can_start(f),
            Self::Macro(m) => m.can_start(f),
        }
    }
    fn start(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Action {
        match self {
            Self::Learned(h) => h.start(f, rng),
            Self::Macro(m) => m.start(f, rng),
        }
    }
    fn step(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Option<Action> {
        match self {
            Self::Learned(h) => h.step(f, rng),
            Self::Macro(m) => m.step(f, rng),
        }
    }
    fn interrupt(&mut self, f: &FeatureFrame, rng: &mut SodaRng) {
        match self {
            Self::Learned(h) => h.interrupt(f, rng),
            Self::Macro(m) => m.interrupt(f, rng),
        }
    }
}

/// The HC experiment of §4.3.
pub(crate) struct HcProtocol {
    feature: u16,
    timeout: u64,
    /// Eq. 5's weights.
    c_r1: f64,
    c_r2: f64,
    hc: HcRunner,
    phase: Phase,
    /// `f_feature` at the last frame of the running option.
    prev: f64,
    /// Placements since the episode's last reset where the feature did not win.
    seeks: u64,
}

impl HcProtocol {
    pub(crate) fn new(x: HcExperiment, cfg: &AgentConfig) -> Result<Self, AgentError> {
        if x.top_n == 0 || x.top_n as usize > MAX_TOP_N {
            return Err(AgentError::TopN(x.top_n));
        }
        if x.feature as usize >= MAX_UNITS {
            return Err(AgentError::Feature(x.feature));
        }
        let hc_cfg = HcConfig { top_n: x.top_n as usize, ..cfg.hc.clone() };
        let hc = if x.learned {
            HcRunner::Learned(Box::new(HcOption::new(x.feature, &hc_cfg)))
        } else {
            HcRunner::Macro(HcMacro::new(x.feature, &hc_cfg))
        };
        Ok(Self {
            feature: x.feature,
            timeout: cfg.nav.timeout,
            c_r1: hc_cfg.c_r1,
            c_r2: hc_cfg.c_r2,
            hc,
            phase: Phase::Place,
            prev: 0.0,
            seeks: 0,
        })
    }

    fn start(&mut self, f: &FeatureFrame, st: &mut Stats, rng: &mut SodaRng) -> Tick {
        self.phase = Phase::Running;
        st.decisions = 1;
        self.prev = feature(f, self.feature);
        st.max_feature = self.prev;
        let action = self.hc.start(f, rng);
        Tick::Drive { action, label: self.feature, new_decision: true }
    }

    pub(crate) fn tick(&mut self, f: &FeatureFrame, st: &mut Stats, rng: &mut SodaRng) -> Tick {
        match self.phase {
            Phase::Place => {
                self.phase = Phase::Placed;
                self.seeks = 0;
                return Tick::Place(ResetKind::RandomFree, [0.0; 3]);
            }
            Phase::Placed => {
                if self.hc.can_start(f) {
                    return self.start(f, st, rng);
                }
                self.seeks += 1;
                if self.seeks >= self.timeout {
                    // The feature won nowhere we looked: give up on this episode.
                    self.seeks = 0;
                    return Tick::End(Outcome::Timeout, ResetKind::RandomFree, [0.0; 3]);
                }
                return Tick::Place(ResetKind::RandomFree, [0.0; 3]);
            }
            Phase::Running => {}
        }
        st.steps += 1;
        let timeout = st.steps >= self.timeout;
        let next = if timeout {
            self.hc.interrupt(f, rng);
            None
        } else {
            self.hc.step(f, rng)
        };
        let now = feature(f, self.feature);
        st.ret += hc_pseudo_reward(now, now - self.prev, next.is_none() && !timeout, self.c_r1, self.c_r2);
        self.prev = now;
        st.max_feature = st.max_feature.max(now);
        match next {
            Some(action) => Tick::Drive { action, label: self.feature, new_decision: false },
            None => {
                self.phase = Phase::Placed;
                self.seeks = 0;
                Tick::End(outcome(timeout), ResetKind::RandomFree, [0.0; 3])
            }
        }
    }
}
