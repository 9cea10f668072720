//! The per-slot agent: one robot's learner, episode loop and experiment protocol.
//!
//! [`SlotAgent::act`] answers one [`FeatureFrame`] with one [`MotorCommand`]. The pipeline's
//! agent process and the in-process runner both call it, so for one seed they give
//! bit-identical results. Every random number comes from
//! `seed::stream(run_seed, trial, Purpose::Agent)` (`Purpose::Babble` for babbling).
//!
//! Episodes (navigation agents): the first frame after a reset starts the episode and its
//! first decision. Each later frame is the result of the last command: it is one primitive
//! step, rewarded 0 if `in_goal`, else −6 if `stall`, else −1 (§4.4; `NavConfig`). The
//! episode ends at the goal (terminal: no bootstrap) or after `nav.timeout` steps (not
//! terminal: bootstrap, §4.4), then the agent commands a `ResetKind::Start` with the next
//! episode number. After the last episode `done()` is true and every command is a
//! `ResetKind::Halt`: the sim and perception stop working on the slot.
//!
//! The navigation state is `⟨stall, compass, winner⟩`, plus the tile when
//! `NavConfig::use_tile` and the frame has one.
//!
//! An option cut off by the end of a navigation episode (goal or timeout) is truncated for
//! its own learner (it bootstraps): the navigation goal is not part of the option's task.
//! Experiment and babbling episodes are also capped at `nav.timeout` primitive steps
//! (outcome `Timeout`); a finished option is outcome `Goal`. In the HC experiment, a feature
//! that has not won after `nav.timeout` placements ends the episode as a `Timeout` of 0 steps.

use crate::actions::{A0, Action, MotorBasis};
use crate::options::{HcMacro, HcOption, TfMacro, TfOption, feature, hc_pseudo_reward, tf_pseudo_reward};
use crate::sarsa::End;
use crate::skill::{Skill, SmdpPolicy};
use rand::RngExt;
use soda_shared::config::{AgentConfig, HcConfig, Invalid, NavConfig, SimConfig, Validate};
use soda_shared::msg::{
    EpisodeRecord, FeatureFrame, MAX_TOP_N, MAX_UNITS, MotorCommand, NO_UNIT, Outcome, PoseFrame, ResetKind,
};
use soda_shared::seed::{Purpose, SodaRng, stream};

/// What a slot's agent does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AgentKind {
    /// Navigation over the primitive actions A⁰.
    Primitive,
    /// Navigation over macro pairs: the open-loop TF macro, then the hard-coded HC macro.
    Macros,
    /// Navigation over the A¹ options (TF_ij, then the HC of the winner where TF ends),
    /// learned concurrently with the navigation policy (§3.5, §4.4).
    Options,
    /// A random walk that trains the GNG (the caller's `PerceptionSlot::train`).
    Babble(BabbleKind),
    /// §4.2: each episode, reset to `place` (x, y m, θ rad) and run the TF option with
    /// progress action `A⁰[progress]` of the winner there (learned, or the open-loop macro)
    /// to termination.
    TfExperiment {
        place: [f32; 3],
        learned: bool,
        progress: u8,
    },
    /// §4.3: each episode, reset to random free poses until `feature` wins (those ticks are
    /// not steps), then run `HC_feature` (learned over Top-`top_n`, or the macro) to
    /// termination.
    HcExperiment { feature: u16, learned: bool, top_n: u8 },
}

/// How babbling walks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BabbleKind {
    /// Hold a uniformly random member of A⁰ for a uniformly random number of ticks in
    /// `babble.min_hold..=babble.max_hold`; draw a new one at once on a stalled step.
    Primitive,
    /// ACES (§4.4): pick a uniformly random TF option of the current winner (a random
    /// progress action) and run it to termination, learning; repeat. While the network has
    /// no winner yet, walk as `Primitive` does.
    TfOptions,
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

/// Where a prototype's options live: one slot per unit, plus one for [`NO_UNIT`].
fn unit_slot(j: u16) -> usize {
    (j as usize).min(MAX_UNITS)
}

/// The label of TF_ij / the A¹ option on it, as `MotorCommand::action`: `i + 4·j`
/// (`j` = [`MAX_UNITS`] for "no unit").
pub fn option_label(progress: usize, prototype: u16) -> u16 {
    (progress + A0.len() * unit_slot(prototype)) as u16
}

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
        let tile = if use_tile && f.tile.present != 0 {
            (f.tile.x, f.tile.y)
        } else {
            (0, 0)
        };
        Self {
            stall: f.stall,
            compass: f.compass,
            winner: f.winner,
            tile,
        }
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

/// Counters of the episode in flight.
#[derive(Debug, Clone, Copy, Default)]
struct Stats {
    steps: u64,
    decisions: u64,
    ret: f64,
    max_feature: f64,
}

/// What a brain wants at this frame.
enum Tick {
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

#[derive(Debug, Clone)]
enum Running {
    Nothing,
    Primitive,
    Tf { i: usize, j: u16 },
    Hc { w: u16 },
    TfMacro(TfMacro),
    HcMacro(HcMacro),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Level {
    Primitive,
    Macros,
    Options,
}

fn tf_bank(progress: impl Fn(usize) -> usize, per_unit: usize, cfg: &AgentConfig) -> Vec<TfOption> {
    (0..(MAX_UNITS + 1) * per_unit)
        .map(|n| {
            let j = (n / per_unit) as u16;
            TfOption::new(
                progress(n % per_unit),
                if j as usize == MAX_UNITS { NO_UNIT } else { j },
                &cfg.tf,
            )
        })
        .collect()
}

/// The navigation agents.
struct Nav {
    level: Level,
    policy: SmdpPolicy<NavKey>,
    nav: NavConfig,
    hc_cfg: HcConfig,
    stall_terminates: bool,
    /// TF_ij at `4·unit_slot(j) + i` (options only).
    tf: Vec<TfOption>,
    /// HC_i at `unit_slot(i)` (options only).
    hc: Vec<HcOption>,
    running: Running,
    label: u16,
    fresh: bool,
}

impl Nav {
    fn new(level: Level, cfg: &AgentConfig) -> Self {
        let (tf, hc) = if level == Level::Options {
            let hc = (0..=MAX_UNITS)
                .map(|i| HcOption::new(if i == MAX_UNITS { NO_UNIT } else { i as u16 }, &cfg.hc))
                .collect();
            (tf_bank(|i| i, A0.len(), cfg), hc)
        } else {
            (Vec::new(), Vec::new())
        };
        Self {
            level,
            policy: SmdpPolicy::new(cfg.nav.sarsa.clone(), A0.len()),
            nav: cfg.nav.clone(),
            hc_cfg: cfg.hc.clone(),
            stall_terminates: cfg.tf.stall_terminates,
            tf,
            hc,
            running: Running::Nothing,
            label: 0,
            fresh: true,
        }
    }

    fn key(&self, f: &FeatureFrame) -> NavKey {
        NavKey::of(f, self.nav.use_tile)
    }

    /// Starts high-level action `o` at `f`.
    fn launch(&mut self, o: usize, f: &FeatureFrame, rng: &mut SodaRng) -> Action {
        let j = f.winner;
        match self.level {
            Level::Primitive => {
                self.running = Running::Primitive;
                self.label = o as u16;
                A0[o]
            }
            Level::Options => {
                self.running = Running::Tf { i: o, j };
                self.label = option_label(o, j);
                self.tf[A0.len() * unit_slot(j) + o].start(f, rng)
            }
            Level::Macros => {
                let mut m = TfMacro {
                    progress: o,
                    prototype: j,
                    stall_terminates: self.stall_terminates,
                };
                let a = m.start(f, rng);
                self.running = Running::TfMacro(m);
                self.label = option_label(o, j);
                a
            }
        }
    }

    /// Runs the current high-level action on; `None` when it has terminated at `f`.
    fn proceed(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Option<Action> {
        match &mut self.running {
            Running::Nothing | Running::Primitive => None,
            Running::Tf { i, j } => {
                let k = A0.len() * unit_slot(*j) + *i;
                if let Some(a) = self.tf[k].step(f, rng) {
                    return Some(a);
                }
                let w = f.winner;
                self.running = Running::Hc { w };
                Some(self.hc[unit_slot(w)].start(f, rng))
            }
            Running::Hc { w } => {
                let a = self.hc[unit_slot(*w)].step(f, rng);
                if a.is_none() {
                    self.running = Running::Nothing;
                }
                a
            }
            Running::TfMacro(m) => {
                if let Some(a) = m.step(f, rng) {
                    return Some(a);
                }
                let mut h = HcMacro::new(f.winner, &self.hc_cfg);
                let a = h.start(f, rng);
                self.running = Running::HcMacro(h);
                Some(a)
            }
            Running::HcMacro(h) => {
                let a = h.step(f, rng);
                if a.is_none() {
                    self.running = Running::Nothing;
                }
                a
            }
        }
    }

    fn interrupt(&mut self, f: &FeatureFrame, rng: &mut SodaRng) {
        match self.running {
            Running::Tf { i, j } => self.tf[A0.len() * unit_slot(j) + i].interrupt(f, rng),
            Running::Hc { w } => self.hc[unit_slot(w)].interrupt(f, rng),
            _ => {}
        }
        self.running = Running::Nothing;
    }

    fn tick(&mut self, f: &FeatureFrame, st: &mut Stats, rng: &mut SodaRng) -> Tick {
        if self.fresh {
            self.fresh = false;
            let o = self.policy.begin(self.key(f), rng);
            st.decisions += 1;
            let action = self.launch(o, f, rng);
            return Tick::Drive {
                action,
                label: self.label,
                new_decision: true,
            };
        }
        let r = nav_reward(f, &self.nav);
        st.steps += 1;
        st.ret += r;
        self.policy.reward(r);
        let goal = f.in_goal != 0;
        if goal || st.steps >= self.nav.timeout {
            self.interrupt(f, rng);
            self.policy.end(
                if goal {
                    End::Terminal
                } else {
                    End::Truncated(self.key(f))
                },
                rng,
            );
            self.fresh = true;
            let outcome = if goal { Outcome::Goal } else { Outcome::Timeout };
            return Tick::End(outcome, ResetKind::Start, [0.0; 3]);
        }
        if let Some(action) = self.proceed(f, rng) {
            return Tick::Drive {
                action,
                label: self.label,
                new_decision: false,
            };
        }
        let o = self.policy.decide(self.key(f), rng);
        st.decisions += 1;
        let action = self.launch(o, f, rng);
        Tick::Drive {
            action,
            label: self.label,
            new_decision: true,
        }
    }
}

/// The babbling walks.
struct Babble {
    kind: BabbleKind,
    min_hold: u32,
    max_hold: u32,
    timeout: u64,
    /// The A⁰ index held, and for how many more ticks.
    held: usize,
    hold_left: u32,
    tf: Vec<TfOption>,
    /// The TF option running (its index in `tf`), if any.
    running: Option<usize>,
    fresh: bool,
}

impl Babble {
    fn new(kind: BabbleKind, cfg: &AgentConfig) -> Self {
        Self {
            kind,
            min_hold: cfg.babble.min_hold,
            max_hold: cfg.babble.max_hold,
            timeout: cfg.nav.timeout,
            held: 0,
            hold_left: 0,
            tf: if kind == BabbleKind::TfOptions {
                tf_bank(|i| i, A0.len(), cfg)
            } else {
                Vec::new()
            },
            running: None,
            fresh: true,
        }
    }

    /// One tick of the primitive walk; `true` when a new primitive was drawn.
    fn walk(&mut self, stalled: bool, rng: &mut SodaRng) -> (Action, bool) {
        let new = stalled || self.hold_left == 0;
        if new {
            self.held = rng.random_range(0..A0.len());
            self.hold_left = rng.random_range(self.min_hold..=self.max_hold);
        }
        self.hold_left -= 1;
        (A0[self.held], new)
    }

    fn choose(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Tick {
        if self.kind == BabbleKind::TfOptions && f.winner != NO_UNIT {
            let i = rng.random_range(0..A0.len());
            let k = A0.len() * unit_slot(f.winner) + i;
            self.running = Some(k);
            let action = self.tf[k].start(f, rng);
            return Tick::Drive {
                action,
                label: option_label(i, f.winner),
                new_decision: true,
            };
        }
        let (action, new) = self.walk(f.stall != 0, rng);
        Tick::Drive {
            action,
            label: self.held as u16,
            new_decision: new,
        }
    }

    fn tick(&mut self, f: &FeatureFrame, st: &mut Stats, rng: &mut SodaRng) -> Tick {
        if self.fresh {
            self.fresh = false;
            self.hold_left = 0;
            self.running = None;
            st.decisions += 1;
            return self.choose(f, rng);
        }
        st.steps += 1;
        if st.steps >= self.timeout {
            if let Some(k) = self.running.take() {
                self.tf[k].interrupt(f, rng);
            }
            self.fresh = true;
            return Tick::End(Outcome::Timeout, ResetKind::Start, [0.0; 3]);
        }
        if let Some(k) = self.running {
            if let Some(action) = self.tf[k].step(f, rng) {
                let t = &self.tf[k];
                return Tick::Drive {
                    action,
                    label: option_label(t.progress, t.prototype),
                    new_decision: false,
                };
            }
            self.running = None;
        }
        let t = self.choose(f, rng);
        if let Tick::Drive { new_decision: true, .. } = t {
            st.decisions += 1;
        }
        t
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Command the episode's placement.
    Place,
    /// HC: placed; start if the feature wins, else place again.
    Seek,
    /// Placed: this frame starts the option.
    Fresh,
    Running,
}

/// The TF and HC experiment protocols (§4.2, §4.3).
struct Experiment {
    tf_mode: bool,
    learned: bool,
    place: [f32; 3],
    progress: usize,
    feature: u16,
    timeout: u64,
    hc_cfg: HcConfig,
    stall_terminates: bool,
    /// TF_{progress, j} at `unit_slot(j)`.
    tf: Vec<TfOption>,
    hc: Option<HcOption>,
    running: Running,
    phase: Phase,
    /// The running option's prototype (TF) and previous feature value (HC).
    proto: u16,
    prev: f64,
    seeks: u64,
}

impl Experiment {
    fn reset(&self) -> (ResetKind, [f32; 3]) {
        if self.tf_mode {
            (ResetKind::Pose, self.place)
        } else {
            (ResetKind::RandomFree, [0.0; 3])
        }
    }

    fn start(&mut self, f: &FeatureFrame, st: &mut Stats, rng: &mut SodaRng) -> Tick {
        self.phase = Phase::Running;
        st.decisions = 1;
        let j = f.winner;
        self.proto = j;
        let (action, label) = if self.tf_mode {
            let a = if self.learned {
                self.running = Running::Tf { i: self.progress, j };
                self.tf[unit_slot(j)].start(f, rng)
            } else {
                let mut m = TfMacro {
                    progress: self.progress,
                    prototype: j,
                    stall_terminates: self.stall_terminates,
                };
                let a = m.start(f, rng);
                self.running = Running::TfMacro(m);
                a
            };
            (a, option_label(self.progress, j))
        } else {
            self.prev = feature(f, self.feature);
            st.max_feature = self.prev;
            let a = if self.learned {
                self.running = Running::Hc { w: self.feature };
                self.hc.as_mut().expect("HC experiment has its option").start(f, rng)
            } else {
                let mut m = HcMacro::new(self.feature, &self.hc_cfg);
                let a = m.start(f, rng);
                self.running = Running::HcMacro(m);
                a
            };
            (a, self.feature)
        };
        Tick::Drive {
            action,
            label,
            new_decision: true,
        }
    }

    fn tick(&mut self, f: &FeatureFrame, st: &mut Stats, rng: &mut SodaRng) -> Tick {
        match self.phase {
            Phase::Place => {
                self.phase = if self.tf_mode { Phase::Fresh } else { Phase::Seek };
                self.seeks = 0;
                let (k, p) = self.reset();
                return Tick::Place(k, p);
            }
            Phase::Seek => {
                if f.winner == self.feature {
                    return self.start(f, st, rng);
                }
                self.seeks += 1;
                if self.seeks >= self.timeout {
                    // The feature won nowhere we looked: give up on this episode.
                    self.phase = Phase::Seek;
                    self.seeks = 0;
                    return Tick::End(Outcome::Timeout, ResetKind::RandomFree, [0.0; 3]);
                }
                return Tick::Place(ResetKind::RandomFree, [0.0; 3]);
            }
            Phase::Fresh => return self.start(f, st, rng),
            Phase::Running => {}
        }
        st.steps += 1;
        let timeout = st.steps >= self.timeout;
        let next = if timeout {
            match self.running {
                Running::Tf { j, .. } => self.tf[unit_slot(j)].interrupt(f, rng),
                Running::Hc { .. } => self.hc.as_mut().expect("HC option").interrupt(f, rng),
                _ => {}
            }
            None
        } else {
            match &mut self.running {
                Running::Tf { j, .. } => self.tf[unit_slot(*j)].step(f, rng),
                Running::Hc { .. } => self.hc.as_mut().expect("HC option").step(f, rng),
                Running::TfMacro(m) => m.step(f, rng),
                Running::HcMacro(m) => m.step(f, rng),
                Running::Nothing | Running::Primitive => None,
            }
        };
        let terminal = next.is_none() && !timeout;
        // The option's pseudo-rewards, for learned options and macros alike (Eqs. 2, 5).
        if self.tf_mode {
            st.ret += tf_pseudo_reward(f, self.proto, terminal);
        } else {
            let now = feature(f, self.feature);
            st.ret += hc_pseudo_reward(now, now - self.prev, terminal, self.hc_cfg.c_r1, self.hc_cfg.c_r2);
            self.prev = now;
            st.max_feature = st.max_feature.max(now);
        }
        match next {
            Some(action) => {
                let label = if self.tf_mode {
                    option_label(self.progress, self.proto)
                } else {
                    self.feature
                };
                Tick::Drive {
                    action,
                    label,
                    new_decision: false,
                }
            }
            None => {
                self.running = Running::Nothing;
                self.phase = if self.tf_mode { Phase::Fresh } else { Phase::Seek };
                self.seeks = 0;
                let (k, p) = self.reset();
                Tick::End(if timeout { Outcome::Timeout } else { Outcome::Goal }, k, p)
            }
        }
    }
}

enum Brain {
    Nav(Box<Nav>),
    Babble(Box<Babble>),
    Experiment(Box<Experiment>),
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
            AgentKind::Primitive => Brain::Nav(Box::new(Nav::new(Level::Primitive, cfg))),
            AgentKind::Macros => Brain::Nav(Box::new(Nav::new(Level::Macros, cfg))),
            AgentKind::Options => Brain::Nav(Box::new(Nav::new(Level::Options, cfg))),
            AgentKind::Babble(b) => Brain::Babble(Box::new(Babble::new(b, cfg))),
            AgentKind::TfExperiment {
                place,
                learned,
                progress,
            } => {
                if progress as usize >= A0.len() {
                    return Err(AgentError::Progress(progress));
                }
                let p = progress as usize;
                Brain::Experiment(Box::new(Experiment {
                    tf_mode: true,
                    learned,
                    place,
                    progress: p,
                    feature: 0,
                    timeout: cfg.nav.timeout,
                    hc_cfg: cfg.hc.clone(),
                    stall_terminates: cfg.tf.stall_terminates,
                    tf: if learned { tf_bank(|_| p, 1, cfg) } else { Vec::new() },
                    hc: None,
                    running: Running::Nothing,
                    phase: Phase::Place,
                    proto: NO_UNIT,
                    prev: 0.0,
                    seeks: 0,
                }))
            }
            AgentKind::HcExperiment {
                feature,
                learned,
                top_n,
            } => {
                if top_n == 0 || top_n as usize > MAX_TOP_N {
                    return Err(AgentError::TopN(top_n));
                }
                if feature as usize >= MAX_UNITS {
                    return Err(AgentError::Feature(feature));
                }
                let hc_cfg = HcConfig {
                    top_n: top_n as usize,
                    ..cfg.hc.clone()
                };
                Brain::Experiment(Box::new(Experiment {
                    tf_mode: false,
                    learned,
                    place: [0.0; 3],
                    progress: 0,
                    feature,
                    timeout: cfg.nav.timeout,
                    hc: learned.then(|| HcOption::new(feature, &hc_cfg)),
                    hc_cfg,
                    stall_terminates: cfg.tf.stall_terminates,
                    tf: Vec::new(),
                    running: Running::Nothing,
                    phase: Phase::Place,
                    proto: feature,
                    prev: 0.0,
                    seeks: 0,
                }))
            }
        };
        let purpose = if matches!(kind, AgentKind::Babble(_)) {
            Purpose::Babble
        } else {
            Purpose::Agent
        };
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
        })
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
    pub fn nav_learner(&self) -> Option<&crate::sarsa::Sarsa<NavKey>> {
        match &self.brain {
            Brain::Nav(n) => Some(n.policy.learner()),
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
        let st = &mut self.stats;
        let t = match &mut self.brain {
            Brain::Nav(b) => b.tick(f, st, &mut self.rng),
            Brain::Babble(b) => b.tick(f, st, &mut self.rng),
            Brain::Experiment(b) => b.tick(f, st, &mut self.rng),
        };
        match t {
            Tick::Drive {
                action,
                label,
                new_decision,
            } => {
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
                let s = std::mem::take(&mut self.stats);
                let rec = EpisodeRecord {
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
                };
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
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(tick: u64, acts: &[f32]) -> FeatureFrame {
        FeatureFrame {
            tick,
            run_id: 7,
            slot: 2,
            ..crate::test_frames::from_activations(acts)
        }
    }

    fn cfg(timeout: u64) -> AgentConfig {
        let mut c = AgentConfig::default();
        c.nav.timeout = timeout;
        c
    }

    #[test]
    fn episodes_time_out_reset_to_start_and_the_trial_ends_halted() {
        let sim = SimConfig::default();
        let mut a = SlotAgent::new(AgentKind::Primitive, &cfg(5), &sim, 1, 0, 2);
        let pose = PoseFrame {
            x: 1.5,
            y: 2.5,
            theta: 0.25,
            ..Default::default()
        };
        let mut cmd = MotorCommand::default();
        let mut records = vec![];
        let mut t = 0;
        while !a.done() {
            let f = frame(t, &[0.9, 0.1]);
            if let Some(r) = a.act(&f, &pose, &mut cmd) {
                records.push((r, cmd));
            } else {
                assert_eq!(cmd.reset, ResetKind::None as u8);
                assert!(cmd.v != 0.0 || cmd.omega != 0.0, "a primitive always moves");
                assert_eq!(cmd.new_decision, 1, "every primitive step is a decision");
                assert!(cmd.action < 4);
            }
            assert_eq!((cmd.run_id, cmd.tick, cmd.slot), (7, t, 2));
            t += 1;
            assert!(t < 100);
        }
        // Episode 0: frames 0..=5 (5 steps), reset at 5; episode 1: frames 6..=11.
        assert_eq!(records.len(), 2);
        let (r0, c0) = records[0];
        assert_eq!(
            (r0.episode, r0.steps, r0.decisions, r0.end_tick, r0.outcome),
            (0, 5, 5, 5, Outcome::Timeout as u8)
        );
        assert_eq!(r0.ret, -5.0);
        assert_eq!(r0.end_pose, [1.5, 2.5, 0.25]);
        assert_eq!((c0.reset, c0.episode), (ResetKind::Start as u8, 1));
        let (r1, c1) = records[1];
        assert_eq!((r1.episode, r1.end_tick), (1, 11));
        assert_eq!(
            (c1.reset, c1.v, c1.omega, c1.episode),
            (ResetKind::Halt as u8, 0.0, 0.0, 1),
            "done: halt"
        );
        a.act(&frame(12, &[0.9, 0.1]), &pose, &mut cmd);
        assert_eq!(
            (cmd.v, cmd.omega, cmd.reset, cmd.new_decision),
            (0.0, 0.0, ResetKind::Halt as u8, 0)
        );
    }

    #[test]
    fn the_goal_is_terminal_and_stalls_cost_six() {
        let sim = SimConfig::default();
        let mut a = SlotAgent::new(AgentKind::Primitive, &cfg(100), &sim, 1, 0, 1);
        let pose = PoseFrame::default();
        let mut cmd = MotorCommand::default();
        assert!(a.act(&frame(0, &[0.9, 0.1]), &pose, &mut cmd).is_none());
        assert!(a.act(&frame(1, &[0.9, 0.1]), &pose, &mut cmd).is_none());
        let stalled = FeatureFrame {
            stall: 1,
            ..frame(2, &[0.9, 0.1])
        };
        assert!(a.act(&stalled, &pose, &mut cmd).is_none());
        let goal = FeatureFrame {
            in_goal: 1,
            ..frame(3, &[0.9, 0.1])
        };
        let r = a.act(&goal, &pose, &mut cmd).expect("the goal ends the episode");
        assert_eq!((r.steps, r.outcome, r.ret), (3, Outcome::Goal as u8, -1.0 - 6.0 + 0.0));
        assert!(a.done());
        // The last update was terminal: Q of the pair taken at frame 2 moved by α(0 − 0)·1 = 0,
        // and the stalled state's key carries stall = 1.
        let l = a.nav_learner().unwrap();
        assert_eq!(l.steps(), 3);
        assert!(l.q_values(&NavKey::of(&stalled, false)).is_some());
    }

    #[test]
    fn options_run_tf_then_the_winners_hc_as_one_decision() {
        let sim = SimConfig::default();
        let mut c = cfg(1000);
        c.hc.c_w = 3;
        let mut a = SlotAgent::new(AgentKind::Options, &c, &sim, 5, 0, 1);
        let pose = PoseFrame::default();
        let mut cmd = MotorCommand::default();
        a.act(&frame(0, &[0.2, 0.9, 0.1]), &pose, &mut cmd);
        assert_eq!(cmd.new_decision, 1);
        let first = cmd.action;
        assert_eq!(first / 4, 1, "an option of prototype 1");
        // TF_i1 runs while 1 wins ...
        a.act(&frame(1, &[0.2, 0.8, 0.1]), &pose, &mut cmd);
        assert_eq!((cmd.new_decision, cmd.action), (0, first));
        // ... ends when 2 wins; HC_2 starts within the same decision and runs c_w = 3 steps
        // on a flat feature before Eq. 4 ends it.
        for t in 2..5 {
            a.act(&frame(t, &[0.2, 0.3, 0.6]), &pose, &mut cmd);
            assert_eq!(cmd.new_decision, 0, "tick {t}");
        }
        a.act(&frame(5, &[0.2, 0.3, 0.6]), &pose, &mut cmd);
        assert_eq!(cmd.new_decision, 1, "HC_2 terminated: a new decision");
        assert_eq!(cmd.action / 4, 2);
        let l = a.nav_learner().unwrap();
        assert_eq!(l.steps(), 5, "one SMDP update of k = 5");
    }

    #[test]
    fn macros_run_the_open_loop_tf_then_the_probing_hc() {
        let sim = SimConfig::default();
        let mut a = SlotAgent::new(AgentKind::Macros, &cfg(1000), &sim, 8, 0, 1);
        let pose = PoseFrame::default();
        let mut cmd = MotorCommand::default();
        let basis = MotorBasis::from_sim(&sim);
        a.act(&frame(0, &[0.2, 0.9]), &pose, &mut cmd);
        let i = (cmd.action % 4) as usize;
        assert_eq!((cmd.new_decision, cmd.action / 4), (1, 1));
        assert_eq!(
            (cmd.v, cmd.omega),
            basis.command(A0[i]),
            "the macro repeats a pure A⁰ action"
        );
        a.act(&frame(1, &[0.3, 0.8]), &pose, &mut cmd);
        assert_eq!(
            (cmd.v, cmd.omega, cmd.new_decision),
            (basis.command(A0[i]).0, basis.command(A0[i]).1, 0)
        );
        // Prototype 0 wins: the HC macro of 0 starts probing with A⁰[0], then its inverse.
        a.act(&frame(2, &[0.8, 0.3]), &pose, &mut cmd);
        assert_eq!(((cmd.v, cmd.omega), cmd.new_decision), (basis.command(A0[0]), 0));
        a.act(&frame(3, &[0.8, 0.3]), &pose, &mut cmd);
        assert_eq!((cmd.v, cmd.omega), basis.command(A0[1]));
        // Flat everywhere: after the 8 probe steps the macro stops and a new decision starts.
        for t in 4..10 {
            a.act(&frame(t, &[0.8, 0.3]), &pose, &mut cmd);
            assert_eq!(cmd.new_decision, 0, "tick {t}");
        }
        a.act(&frame(10, &[0.8, 0.3]), &pose, &mut cmd);
        assert_eq!((cmd.new_decision, cmd.action / 4), (1, 0));
        assert_eq!(a.nav_learner().unwrap().steps(), 10);
    }

    #[test]
    fn hc_experiment_seeks_its_feature_with_uncounted_resets() {
        let sim = SimConfig::default();
        let mut c = cfg(1000);
        c.hc.c_w = 2;
        let kind = AgentKind::HcExperiment {
            feature: 1,
            learned: true,
            top_n: 4,
        };
        let mut a = SlotAgent::new(kind, &c, &sim, 3, 0, 2);
        let pose = PoseFrame::default();
        let mut cmd = MotorCommand::default();
        a.act(&frame(0, &[0.9, 0.2]), &pose, &mut cmd);
        assert_eq!(
            cmd.reset,
            ResetKind::RandomFree as u8,
            "every episode starts at a random pose"
        );
        a.act(&frame(1, &[0.9, 0.2]), &pose, &mut cmd);
        assert_eq!(
            cmd.reset,
            ResetKind::RandomFree as u8,
            "feature 1 does not win: try again"
        );
        a.act(&frame(2, &[0.2, 0.5]), &pose, &mut cmd);
        assert_eq!((cmd.reset, cmd.new_decision), (ResetKind::None as u8, 1));
        assert!(a.act(&frame(3, &[0.2, 0.7]), &pose, &mut cmd).is_none());
        assert!(
            a.act(&frame(4, &[0.2, 0.701]), &pose, &mut cmd).is_none(),
            "window (0.2, 0.001): mean ≥ c_stop"
        );
        let r = a.act(&frame(5, &[0.2, 0.702]), &pose, &mut cmd).expect("Eq. 4 ends it");
        assert_eq!((r.steps, r.decisions, r.outcome), (3, 1, Outcome::Goal as u8));
        assert_eq!(r.max_feature, 0.702);
        let d1 = 0.7f32 as f64 - 0.5f32 as f64;
        let d2 = 0.701f32 as f64 - 0.7f32 as f64;
        let want = (10.0 * d1 - 0.001) + (10.0 * d2 - 0.001) + 0.702f32 as f64;
        assert!((r.ret - want).abs() < 1e-9, "{} vs {want}", r.ret);
        assert_eq!((cmd.reset, cmd.episode), (ResetKind::RandomFree as u8, 1));
    }

    #[test]
    fn tf_experiment_places_then_follows_until_the_winner_changes() {
        let sim = SimConfig::default();
        for learned in [false, true] {
            let kind = AgentKind::TfExperiment {
                place: [0.6, 5.0, 0.0],
                learned,
                progress: 0,
            };
            let mut a = SlotAgent::new(kind, &cfg(1000), &sim, 3, 0, 1);
            let pose = PoseFrame::default();
            let mut cmd = MotorCommand::default();
            a.act(&frame(0, &[0.1, 0.9]), &pose, &mut cmd);
            assert_eq!((cmd.reset, cmd.reset_pose), (ResetKind::Pose as u8, [0.6, 5.0, 0.0]));
            a.act(&frame(1, &[0.1, 0.9]), &pose, &mut cmd);
            assert_eq!(cmd.v, 0.25, "forward at u¹ (corrections only turn)");
            assert_eq!(cmd.new_decision, 1);
            if !learned {
                assert_eq!(cmd.omega, 0.0, "the macro never corrects");
            }
            assert!(a.act(&frame(2, &[0.2, 0.8]), &pose, &mut cmd).is_none());
            let r = a
                .act(&frame(3, &[0.8, 0.3]), &pose, &mut cmd)
                .expect("prototype 1 lost");
            assert_eq!(r.steps, 2);
            assert!(
                (r.ret - 0.8f32 as f64).abs() < 1e-12,
                "Eq. 2: f_j, then 0 at termination"
            );
            assert!(a.done());
        }
    }

    #[test]
    fn babbling_holds_actions_and_redraws_on_a_stall() {
        let sim = SimConfig::default();
        let mut c = cfg(10_000);
        c.babble = soda_shared::config::BabbleConfig {
            min_hold: 50,
            max_hold: 50,
        };
        let mut a = SlotAgent::new(AgentKind::Babble(BabbleKind::Primitive), &c, &sim, 3, 0, 1);
        let pose = PoseFrame::default();
        let mut cmd = MotorCommand::default();
        a.act(&frame(0, &[]), &pose, &mut cmd);
        let held = cmd.action;
        for t in 1..50 {
            a.act(&frame(t, &[]), &pose, &mut cmd);
            assert_eq!((cmd.action, cmd.new_decision), (held, 0));
        }
        a.act(&frame(50, &[]), &pose, &mut cmd);
        assert_eq!(cmd.new_decision, 1, "the hold ran out");
        a.act(
            &FeatureFrame {
                stall: 1,
                ..frame(51, &[])
            },
            &pose,
            &mut cmd,
        );
        assert_eq!(cmd.new_decision, 1, "a stall redraws at once");
    }

    #[test]
    fn same_seed_same_commands() {
        let sim = SimConfig::default();
        let run = |seed| {
            let mut a = SlotAgent::new(AgentKind::Options, &cfg(50), &sim, seed, 4, 3);
            let mut out = vec![];
            let mut cmd = MotorCommand::default();
            for t in 0..200u64 {
                let x = (t % 17) as f32 / 17.0;
                a.act(&frame(t, &[x, 1.0 - x, 0.5]), &PoseFrame::default(), &mut cmd);
                out.push((cmd.v.to_bits(), cmd.omega.to_bits(), cmd.action, cmd.reset));
            }
            out
        };
        assert_eq!(run(9), run(9));
        assert_ne!(run(9), run(10));
    }

    #[test]
    fn bad_kinds_are_refused_with_the_fix() {
        let sim = SimConfig::default();
        let e = SlotAgent::try_new(
            AgentKind::TfExperiment {
                place: [0.0; 3],
                learned: true,
                progress: 4,
            },
            &cfg(9),
            &sim,
            0,
            0,
            1,
        )
        .err()
        .unwrap();
        assert!(e.to_string().contains("fix"), "{e}");
        let e = SlotAgent::try_new(
            AgentKind::HcExperiment {
                feature: 0,
                learned: true,
                top_n: 9,
            },
            &cfg(9),
            &sim,
            0,
            0,
            1,
        )
        .err()
        .unwrap();
        assert!(matches!(e, AgentError::TopN(9)));
        let e = SlotAgent::try_new(AgentKind::Primitive, &cfg(0), &sim, 0, 0, 1)
            .err()
            .unwrap();
        assert!(e.to_string().contains("nav.timeout"), "{e}");
    }
}
