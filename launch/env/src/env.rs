//! [`OptionsEnv`]: N robots, each step one high-level action per robot run to its end.
//!
//! Robot `i` is one trial of the navigation agent: reset with seed `s`, its world is
//! `World::new(map, sim, 0, s, &[0])` and its options' random stream
//! `stream(s, 0, Purpose::Agent)`, as `SlotAgent` builds them for run seed `s`, trial 0. Its
//! options live until its next reset with a seed; a reset without one is the trial's next
//! episode (the robot back at the start, the options as they learned). With
//! [`EnvConfig::options_file`] a reset with a seed starts the options from the file's tables
//! and ε clocks instead of untrained ones; the world and the random stream start afresh.
//!
//! Within a high-level action the order of every call is the navigation agent's
//! (`soda_agent`'s `nav.rs`): after each primitive step the reward, then the end of the
//! episode (the goal, or the timeout: the option is interrupted), else the option's next
//! step, whose `None` ends the high-level action where the next one starts.

use crate::EnvError;
use soda_agent::actions::{A0, MotorBasis};
use soda_agent::pair::PairLeg;
use soda_agent::pair::file::{load_options, save_options};
use soda_agent::sarsa::SmdpReturn;
use soda_agent::skill::Skill;
use soda_agent::{NavSkill, nav_reward};
use soda_perception::{FeatureMap, PerceptionSlot, load_model_expecting};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, SimConfig, Validate};
use soda_shared::msg::{BEAMS, FeatureFrame, MotorCommand, ResetKind, ScanFrame};
use soda_shared::seed::{Purpose, SodaRng, stream};
use soda_sim::{Map, World};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Whether the options' own learners (TF's and HC's Sarsa(λ)) learn as they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OptionLearning {
    /// They learn across the episodes of a seed, concurrently with the caller (§4.4).
    #[default]
    Learn,
    /// Their step size α is 0: no Q value ever changes. They still select ε-greedily, with
    /// ε decaying over their steps, so they draw as learning ones would. A reset with a seed
    /// starts them untrained, so frozen options are those that never learned.
    Frozen,
}

/// What an [`OptionsEnv`] is built with.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvConfig {
    /// The high-level actions: [`NavAgent::Options`] (the learned A¹ options),
    /// [`NavAgent::Macros`] (the earlier SODA's), or [`NavAgent::Primitive`] (one step each).
    pub options: NavAgent,
    pub learning: OptionLearning,
    /// gymnasium's next-step autoreset: the step after a robot's episode ends puts it back
    /// at the start and ignores its action. Without it an ended robot stays ended (its steps
    /// run nothing) until a reset.
    pub autoreset: bool,
    /// The task (`nav`: rewards, timeout, and the γ of `nav.sarsa` for the SMDP return) and
    /// the options (`tf`, `hc`).
    pub agent: AgentConfig,
    pub sim: SimConfig,
    /// Learned options to start every robot's from at each reset with a seed, instead of
    /// untrained ones: a file `soda experiment` wrote (`options/trial-<id>.opt`) or
    /// [`OptionsEnv::save_options`] did. Only with [`NavAgent::Options`]; the network must
    /// have the file's number of units. They then learn or stay frozen as `learning` says.
    pub options_file: Option<PathBuf>,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            options: NavAgent::Options,
            learning: OptionLearning::Learn,
            autoreset: false,
            agent: AgentConfig::default(),
            sim: SimConfig::default(),
            options_file: None,
        }
    }
}

/// One robot's high-level action, as its step ended (or its reset).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OptionStep {
    /// `Σ r_t`: the navigation rewards of the option's primitive steps.
    pub reward: f64,
    /// `Σ γ^t r_t`, t from 0: the SMDP return of the decision.
    pub discounted: f64,
    /// `γ^k`, as the SMDP update takes it (`powi`); 1 when nothing ran.
    pub gamma_k: f64,
    /// k: the option's primitive steps.
    pub steps: u32,
    /// Of those, the steps of the TF leg and of the HC leg (both 0 for primitives).
    pub tf_steps: u32,
    pub hc_steps: u32,
    /// The robot reached the goal.
    pub terminated: bool,
    /// The episode's primitive-step timeout ran out mid-option (the option was cut off).
    pub truncated: bool,
    /// This step was an autoreset: the action was ignored and the robot is at the start.
    pub reset: bool,
}

impl OptionStep {
    const NOTHING: OptionStep = OptionStep {
        reward: 0.0,
        discounted: 0.0,
        gamma_k: 1.0,
        steps: 0,
        tf_steps: 0,
        hc_steps: 0,
        terminated: false,
        truncated: false,
        reset: false,
    };
}

/// What a robot senses where its last high-level action ended.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// The GNG winner (`soda_shared::msg::NO_UNIT` if none).
    pub winner: u16,
    /// Heading in eight 45° sectors, 0 = east, counter-clockwise.
    pub compass: u8,
    pub stall: bool,
    /// The position tile, where the map (or the sim config) has tiles.
    pub tile: Option<(u16, u16)>,
    /// The Top-N units, largest first (§3.2).
    pub top_n: &'a [u16],
    /// `f_i(y)` for every unit.
    pub activations: &'a [f32],
    /// The laser's ranges in metres, beam 0 at −90°.
    pub ranges: &'a [f32; BEAMS],
}

/// Loads a GNG model file as the features an [`OptionsEnv`] serves.
pub fn load_features(path: &Path) -> Result<FeatureMap, EnvError> {
    Ok(FeatureMap::from_gng(&load_model_expecting(path, BEAMS)?))
}

/// What every robot's steps read.
#[derive(Debug, Clone)]
struct Task {
    map: Arc<Map>,
    cfg: EnvConfig,
    basis: MotorBasis,
    /// What a reset with a seed starts the options from: untrained, or `cfg.options_file`'s.
    start: NavSkill,
}

/// One robot: its world, its perception, its options and its episode.
#[derive(Debug, Clone)]
struct Robot {
    world: Option<World>,
    scan: [ScanFrame; 1],
    frame: FeatureFrame,
    perception: PerceptionSlot,
    skill: NavSkill,
    rng: SodaRng,
    episode: u32,
    /// Primitive steps of the episode so far.
    steps: u64,
    /// The episode ended (terminated or truncated); `last` says how.
    ended: bool,
    last: OptionStep,
}

impl Robot {
    /// Back at the start: a new trial for a seed, else the trial's next episode.
    fn reset(&mut self, task: &Task, seed: Option<u64>, robot: usize) -> Result<(), EnvError> {
        match seed {
            Some(seed) => {
                let mut w = World::new(task.map.clone(), &task.cfg.sim, 0, seed, &[0])?;
                w.observe(&mut self.scan);
                self.world = Some(w);
                self.rng = stream(seed, 0, Purpose::Agent);
                self.skill = task.start.clone();
                self.episode = 0;
            }
            None => {
                let w = self.world.as_mut().ok_or(EnvError::NotReset { robot })?;
                self.episode += 1;
                let c =
                    MotorCommand { reset: ResetKind::Start as u8, episode: self.episode, ..MotorCommand::default() };
                w.try_step(&[c], &mut self.scan)?;
            }
        }
        self.perception.process(&self.scan[0], &mut self.frame);
        self.steps = 0;
        self.ended = false;
        self.last = OptionStep::NOTHING;
        Ok(())
    }

    /// Runs high-level action `o` from where the robot stands to its end, or to the end of
    /// the episode.
    fn run(&mut self, task: &Task, o: usize, robot: usize) -> Result<(), EnvError> {
        let Self { world, scan, frame, perception, skill, rng, episode, steps, ended, last } = self;
        let world = world.as_mut().ok_or(EnvError::NotReset { robot })?;
        let nav = &task.cfg.agent.nav;
        let mut out = OptionStep::NOTHING;
        let mut ret = SmdpReturn::new(nav.sarsa.gamma);
        skill.select(o);
        let mut action = skill.start(frame, rng);
        loop {
            match skill.running_leg() {
                Some(PairLeg::TfOption) => out.tf_steps += 1,
                Some(PairLeg::HillClimb) => out.hc_steps += 1,
                None => {}
            }
            let (v, omega) = task.basis.command(action);
            let c = MotorCommand { v, omega, episode: *episode, ..MotorCommand::default() };
            world.try_step(&[c], scan)?;
            perception.process(&scan[0], frame);
            *steps += 1;
            let r = nav_reward(frame, nav);
            out.reward += r;
            ret.push(r);
            let goal = frame.in_goal != 0;
            if goal || *steps >= nav.timeout {
                skill.interrupt(frame, rng);
                (out.terminated, out.truncated, *ended) = (goal, !goal, true);
                break;
            }
            match skill.step(frame, rng) {
                Some(a) => action = a,
                None => break,
            }
        }
        let (discounted, k) = ret.take();
        (out.discounted, out.steps, out.gamma_k) = (discounted, k, nav.sarsa.gamma.powi(k as i32));
        *last = out;
        Ok(())
    }

    /// One step of the caller's: the high-level action, or what an ended episode gives.
    fn step(&mut self, task: &Task, o: usize, robot: usize) -> Result<(), EnvError> {
        if !self.ended {
            return self.run(task, o, robot);
        }
        if task.cfg.autoreset {
            self.reset(task, None, robot)?;
            self.last.reset = true;
        } else {
            // Stays ended: nothing runs, and the step says again how the episode ended.
            let OptionStep { terminated, truncated, .. } = self.last;
            self.last = OptionStep { terminated, truncated, ..OptionStep::NOTHING };
        }
        Ok(())
    }
}

/// N robots in one map, each stepped one high-level action at a time (see the crate docs).
#[derive(Debug, Clone)]
pub struct OptionsEnv {
    task: Task,
    units: usize,
    robots: Vec<Robot>,
}

impl OptionsEnv {
    /// `num_envs` robots on `map`, serving `features`; none has a world until
    /// [`OptionsEnv::reset`].
    pub fn new(map: Arc<Map>, features: FeatureMap, num_envs: usize, cfg: EnvConfig) -> Result<Self, EnvError> {
        if num_envs == 0 {
            return Err(EnvError::NoRobots);
        }
        if features.units() < 2 {
            return Err(EnvError::Untrained { units: features.units() });
        }
        if features.dim() != BEAMS {
            return Err(EnvError::Dimension { dim: features.dim() });
        }
        cfg.agent.validate().map_err(EnvError::Config)?;
        // A world refuses a bad sim config or a start in a wall: say so now, not at reset.
        World::new(map.clone(), &cfg.sim, 0, 0, &[0])?;
        let mut options_cfg = cfg.agent.clone();
        if cfg.learning == OptionLearning::Frozen {
            options_cfg.tf.sarsa.alpha = 0.0;
            options_cfg.hc.sarsa.alpha = 0.0;
        }
        let start = match &cfg.options_file {
            None => NavSkill::new(cfg.options, &options_cfg),
            Some(path) if cfg.options != NavAgent::Options => {
                return Err(EnvError::OptionsKind { path: path.clone(), options: cfg.options });
            }
            Some(path) => {
                let saved = load_options(path, Some(features.units()))?;
                NavSkill::Options(saved.pair(&options_cfg.tf, &options_cfg.hc)?)
            }
        };
        let robot = Robot {
            world: None,
            scan: [ScanFrame::default()],
            frame: FeatureFrame::default(),
            perception: PerceptionSlot::serve(features.clone()),
            skill: start.clone(),
            rng: stream(0, 0, Purpose::Agent),
            episode: 0,
            steps: 0,
            ended: false,
            last: OptionStep::NOTHING,
        };
        let task = Task { basis: MotorBasis::from_sim(&cfg.sim), map, cfg, start };
        Ok(Self { task, units: features.units(), robots: vec![robot; num_envs] })
    }

    /// Every robot a new trial: robot `i` with seed `seed + i`, as `gymnasium.vector` seeds
    /// its sub-environments.
    pub fn reset(&mut self, seed: u64) -> Result<(), EnvError> {
        (0..self.robots.len()).try_for_each(|i| self.reset_robot(i, Some(seed.wrapping_add(i as u64))))
    }

    /// Robot `i` back at the start: a new trial (world, random stream, untrained options) for
    /// a seed, else its trial's next episode.
    ///
    /// # Panics
    /// If `i` is not a robot.
    pub fn reset_robot(&mut self, i: usize, seed: Option<u64>) -> Result<(), EnvError> {
        self.robots[i].reset(&self.task, seed, i)
    }

    /// One high-level action per robot (an index of `A⁰`: 0 forward, 1 backward, 2 left,
    /// 3 right), each run to its end; [`OptionsEnv::outcome`] says how each went. A batch of
    /// the wrong length or with an unknown action is refused before any robot moves.
    pub fn step(&mut self, actions: &[usize]) -> Result<(), EnvError> {
        let n = self.robots.len();
        if actions.len() != n {
            return Err(EnvError::Count { what: "step: actions", got: actions.len(), robots: n });
        }
        if let Some((robot, &action)) = actions.iter().enumerate().find(|(_, a)| **a >= A0.len()) {
            return Err(EnvError::Action { robot, action });
        }
        if let Some(robot) = self.robots.iter().position(|r| r.world.is_none()) {
            return Err(EnvError::NotReset { robot });
        }
        let Self { task, robots, .. } = self;
        robots.iter_mut().zip(actions).enumerate().try_for_each(|(i, (r, &o))| r.step(task, o, i))
    }

    /// How robot `i`'s last step (or reset) went.
    pub fn outcome(&self, i: usize) -> &OptionStep {
        &self.robots[i].last
    }

    /// What robot `i` senses now.
    pub fn observation(&self, i: usize) -> Observation<'_> {
        let (f, s) = (&self.robots[i].frame, &self.robots[i].scan[0]);
        Observation {
            winner: f.winner,
            compass: f.compass,
            stall: f.stall != 0,
            tile: (f.tile.present != 0).then_some((f.tile.x, f.tile.y)),
            top_n: &f.top_n[..f.top_n_len as usize],
            activations: &f.activations[..f.units as usize],
            ranges: &s.ranges,
        }
    }

    /// Robot `i`'s whole feature frame (what a navigation agent's state is made of).
    pub fn frame(&self, i: usize) -> &FeatureFrame {
        &self.robots[i].frame
    }

    /// Robot `i`'s pose (x, y in metres, θ in radians): ground truth, for logging only.
    pub fn pose(&self, i: usize) -> Option<[f64; 3]> {
        self.robots[i].world.as_ref().map(|w| {
            let p = w.pose(0);
            [p.x, p.y, p.theta]
        })
    }

    /// Robot `i`'s episode (0 after a reset with a seed) and its primitive steps so far.
    pub fn episode(&self, i: usize) -> (u32, u64) {
        (self.robots[i].episode, self.robots[i].steps)
    }

    /// Robot `i`'s high-level actions (its learned options' tables, for inspection).
    pub fn options(&self, i: usize) -> &NavSkill {
        &self.robots[i].skill
    }

    /// Saves robot `i`'s learned options (`soda_agent::pair::file`), as a trial of
    /// `soda experiment` saves them, for [`EnvConfig::options_file`]. What is saved: every
    /// option's Q table and ε clock. Not saved: the robot's world and random stream, which a
    /// reset with a seed starts afresh, and anything of an episode in flight (traces).
    ///
    /// # Panics
    /// If `i` is not a robot.
    pub fn save_options(&self, i: usize, path: &Path) -> Result<(), EnvError> {
        match &self.robots[i].skill {
            NavSkill::Options(p) => Ok(save_options(path, p, self.units)?),
            _ => Err(EnvError::OptionsKind { path: path.to_owned(), options: self.task.cfg.options }),
        }
    }

    pub fn num_envs(&self) -> usize {
        self.robots.len()
    }
    /// The network's units.
    pub fn units(&self) -> usize {
        self.units
    }
    pub fn config(&self) -> &EnvConfig {
        &self.task.cfg
    }
    pub fn map(&self) -> &Arc<Map> {
        &self.task.map
    }
    /// The tile grid ([`crate::tile_grid`]): where `Observation::tile` is `Some`, within it.
    pub fn tiles(&self) -> Option<(u16, u16)> {
        crate::tile_grid(&self.task.map, &self.task.cfg.sim)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Six prototypes of constant range, 0.5 m to 4 m: the winner follows the mean range.
    fn features() -> FeatureMap {
        let rows: Vec<f32> =
            [0.5f32, 1.0, 1.5, 2.0, 3.0, 4.0].iter().flat_map(|&r| std::iter::repeat_n(r, BEAMS)).collect();
        FeatureMap::new(rows, BEAMS, 5.0).unwrap()
    }

    fn env(n: usize, options: NavAgent, timeout: u64, autoreset: bool) -> OptionsEnv {
        let mut cfg = EnvConfig { options, autoreset, ..EnvConfig::default() };
        cfg.agent.nav.timeout = timeout;
        OptionsEnv::new(Arc::new(Map::builtin("tmaze").unwrap()), features(), n, cfg).unwrap()
    }

    /// `steps` steps of a fixed cycle of actions: every robot's outcomes and poses.
    fn trace(e: &mut OptionsEnv, steps: usize) -> Vec<Vec<(OptionStep, Option<[f64; 3]>)>> {
        let n = e.num_envs();
        let mut out = vec![vec![]; n];
        for t in 0..steps {
            e.step(&vec![t % 4; n]).unwrap();
            for (i, o) in out.iter_mut().enumerate() {
                o.push((*e.outcome(i), e.pose(i)));
            }
        }
        out
    }

    #[test]
    fn what_cannot_be_built_is_refused_with_the_fix() {
        let map = Arc::new(Map::builtin("tmaze").unwrap());
        let cfg = EnvConfig::default;
        let err = |r: Result<OptionsEnv, EnvError>| r.unwrap_err().to_string();
        assert!(err(OptionsEnv::new(map.clone(), features(), 0, cfg())).contains("at least 1 robot"));
        let one = FeatureMap::new(vec![1.0; BEAMS], BEAMS, 5.0).unwrap();
        assert!(err(OptionsEnv::new(map.clone(), one, 1, cfg())).contains("1 units"));
        let narrow = FeatureMap::new(vec![1.0; 8], 4, 5.0).unwrap();
        assert!(err(OptionsEnv::new(map.clone(), narrow, 1, cfg())).contains("4 numbers"));
        let mut bad = cfg();
        bad.agent.tf.sarsa.alpha = 2.0;
        assert!(err(OptionsEnv::new(map, features(), 1, bad)).contains("alpha"));
    }

    #[test]
    fn refused_steps_move_nothing() {
        let mut e = env(2, NavAgent::Options, 100, false);
        assert!(matches!(e.step(&[0, 0]), Err(EnvError::NotReset { robot: 0 })));
        e.reset(3).unwrap();
        let before = (e.pose(0), e.pose(1));
        assert!(matches!(e.step(&[0]), Err(EnvError::Count { got: 1, robots: 2, .. })));
        assert!(matches!(e.step(&[0, 4]), Err(EnvError::Action { robot: 1, action: 4 })));
        assert_eq!((e.pose(0), e.pose(1)), before);
        assert!(e.step(&[0, 3]).is_ok());
    }

    #[test]
    fn a_reset_with_a_seed_repeats_the_trial_bit_for_bit() {
        let mut e = env(2, NavAgent::Options, 10_000, false);
        e.reset(8).unwrap();
        let first = trace(&mut e, 40);
        let mut copy = e.clone();
        assert_eq!(trace(&mut e, 10), trace(&mut copy, 10), "a clone goes on as the original");
        e.reset(8).unwrap();
        assert_eq!(trace(&mut e, 40), first, "the options start over with the seed");
        let mut fresh = env(2, NavAgent::Options, 10_000, false);
        fresh.reset(8).unwrap();
        assert_eq!(trace(&mut fresh, 40), first);
        let mut alone = env(1, NavAgent::Options, 10_000, false);
        alone.reset_robot(0, Some(9)).unwrap();
        assert_eq!(trace(&mut alone, 40)[0], first[1], "robot 1 is seed 8 + 1, alone or beside robot 0");
    }

    #[test]
    fn an_ended_episode_stays_ended_or_autoresets_on_the_next_step() {
        for autoreset in [false, true] {
            let mut e = env(1, NavAgent::Macros, 30, autoreset);
            e.reset(1).unwrap();
            let mut total = 0;
            while !e.outcome(0).truncated {
                e.step(&[0]).unwrap();
                total += e.outcome(0).steps;
            }
            assert_eq!((total, e.episode(0)), (30, (0, 30)), "the timeout cuts the last option off");
            e.step(&[0]).unwrap();
            let o = *e.outcome(0);
            assert_eq!(o.steps, 0);
            if autoreset {
                assert!(o.reset && !o.truncated);
                assert_eq!(e.episode(0), (1, 0));
                assert_eq!(e.pose(0).unwrap()[..2], [1.0, 5.0], "back at the start");
                e.step(&[0]).unwrap();
                assert!(e.outcome(0).steps > 0, "the next step runs its action");
            } else {
                assert!(!o.reset && o.truncated, "still ended: {o:?}");
                assert_eq!(e.episode(0), (0, 30));
                e.reset_robot(0, None).unwrap();
                assert_eq!(e.episode(0), (1, 0));
            }
        }
    }

    #[test]
    fn frozen_options_keep_their_initial_values() {
        let mut cfg = EnvConfig { learning: OptionLearning::Frozen, ..EnvConfig::default() };
        cfg.agent.nav.timeout = 200;
        let q0 = (cfg.agent.tf.sarsa.q0, cfg.agent.hc.sarsa.q0);
        let mut e = OptionsEnv::new(Arc::new(Map::builtin("tmaze").unwrap()), features(), 1, cfg).unwrap();
        e.reset(2).unwrap();
        let steps: u32 = trace(&mut e, 20)[0].iter().map(|(o, _)| o.steps).sum();
        assert!(steps > 20);
        let NavSkill::Options(p) = e.options(0) else { panic!("learned options") };
        let mut met = 0;
        for j in 0..6 {
            for i in 0..A0.len() {
                for (_, q) in p.tf_option(i, j).learner().table() {
                    met += 1;
                    assert!(q.iter().all(|&v| v == q0.0), "TF_{i}{j}: {q:?}");
                }
            }
            for (_, q) in p.hill_climb(j).learner().table() {
                assert!(q.iter().all(|&v| v == q0.1), "HC_{j}: {q:?}");
            }
        }
        assert!(met > 0, "the options ran");
    }

    /// Options saved after some episodes, loaded in a fresh env: its next trial is the one the
    /// original robot's options would give on a new world and random stream of the same seed.
    /// The file restores the options' tables and ε clocks; the world and the random stream are
    /// not in it (a reset with a seed starts them afresh), so the original is put on the same
    /// fresh world and stream, keeping its options, to compare.
    #[test]
    fn options_from_a_file_go_on_as_the_originals() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trial-0.opt");
        let mut e = env(1, NavAgent::Options, 150, true);
        e.reset(5).unwrap();
        trace(&mut e, 60);
        e.save_options(0, &path).unwrap();
        let mut cfg = EnvConfig { options_file: Some(path.clone()), ..e.config().clone() };
        let mut loaded = OptionsEnv::new(e.map().clone(), features(), 1, cfg.clone()).unwrap();
        loaded.reset(11).unwrap();
        let skill = e.robots[0].skill.clone();
        let mut original = e.clone();
        original.reset(11).unwrap();
        original.robots[0].skill = skill;
        assert_eq!(trace(&mut loaded, 80), trace(&mut original, 80));
        let (a, b) = (dir.path().join("a.opt"), dir.path().join("b.opt"));
        loaded.save_options(0, &a).unwrap();
        original.save_options(0, &b).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap(), "the same tables after");
        cfg.options = NavAgent::Macros;
        let err = OptionsEnv::new(e.map().clone(), features(), 1, cfg).unwrap_err().to_string();
        assert!(err.contains("trial-0.opt") && err.contains("fix: use the learned options"), "{err}");
        let narrow = FeatureMap::new(vec![1.0; 3 * BEAMS], BEAMS, 5.0).unwrap();
        let cfg = EnvConfig { options_file: Some(path.clone()), ..EnvConfig::default() };
        let err = OptionsEnv::new(Arc::new(Map::builtin("tmaze").unwrap()), narrow, 1, cfg).unwrap_err().to_string();
        assert!(err.contains("network of 6 units, this one has 3"), "{err}");
    }
}
