//! SODA's options (§3.3–3.5) and the hard-coded macros they replace (§2.1).
//!
//! All of them read only the [`FeatureFrame`]: the winner, the Top-N tuple, the feature
//! values `f_i(y)` and the stall bit.

use crate::actions::{A0, Action, TF_ACTIONS, hc_action, inverse, tf_actions};
use crate::sarsa::{End, Sarsa};
use crate::skill::Skill;
use soda_shared::config::{HcConfig, TfConfig};
use soda_shared::msg::{FeatureFrame, MAX_TOP_N, NO_UNIT};
use soda_shared::seed::SodaRng;

mod window;
pub use window::HcWindow;

/// A Top-N state (§3.2): the first n indices of the frame's Top-N, the rest [`NO_UNIT`].
pub type TopKey = [u16; MAX_TOP_N];

/// `Topⁿ(y)` of a frame as a hashable key.
pub(crate) fn top_key(f: &FeatureFrame, n: usize) -> TopKey {
    let mut k = [NO_UNIT; MAX_TOP_N];
    let m = n.min(f.top_n_len as usize);
    k[..m].copy_from_slice(&f.top_n[..m]);
    k
}

/// `f_i(y)`; 0 for a unit the frame does not have.
pub(crate) fn feature(f: &FeatureFrame, i: u16) -> f64 {
    if i < f.units { f.activations[i as usize] as f64 } else { 0.0 }
}

/// Eq. 1 (plus the stall rule of [`TfConfig::stall_terminates`]): does `TF_·j` end at `f`?
pub(crate) fn tf_terminates(f: &FeatureFrame, j: u16, stall_terminates: bool) -> bool {
    f.winner != j || (stall_terminates && f.stall != 0)
}

/// Eq. 2: `R^TF_ij(y) = f_j(y)` if not terminal, 0 if terminal. (The paper prints `f_i`;
/// the feature held high is the option's prototype j: i indexes the action.)
pub(crate) fn tf_pseudo_reward(f: &FeatureFrame, j: u16, terminal: bool) -> f64 {
    if terminal { 0.0 } else { feature(f, j) }
}

/// Eq. 5: `R^HC_i = c_R1 Δf_i − c_R2` if not terminal, `f_i(y)` if terminal.
pub(crate) fn hc_pseudo_reward(f_now: f64, delta: f64, terminal: bool, c_r1: f64, c_r2: f64) -> f64 {
    if terminal { f_now } else { c_r1 * delta - c_r2 }
}

/// The trajectory-following option `TF_ij` (§3.3): progress action `a_i`, prototype `j`.
///
/// I = {y : winner(y) = j}; β by Eq. 1; pseudo-reward Eq. 2; actions Eq. 3; its own
/// Sarsa(λ) over `Top^n` (n = `TfConfig::top_n`) with its own ε step counter.
#[derive(Debug, Clone)]
pub struct TfOption {
    pub progress: usize,
    pub prototype: u16,
    actions: [Action; TF_ACTIONS],
    top_n: usize,
    stall_terminates: bool,
    learner: Sarsa<TopKey>,
    /// Index into the action set of the action last taken.
    last: usize,
}

impl TfOption {
    pub(crate) fn new(progress: usize, prototype: u16, cfg: &TfConfig) -> Self {
        Self {
            progress,
            prototype,
            actions: tf_actions(progress, cfg.c_tf),
            top_n: cfg.top_n,
            stall_terminates: cfg.stall_terminates,
            learner: Sarsa::new(cfg.sarsa.clone(), TF_ACTIONS),
            last: 0,
        }
    }
    pub fn learner(&self) -> &Sarsa<TopKey> {
        &self.learner
    }
    pub(crate) fn learner_mut(&mut self) -> &mut Sarsa<TopKey> {
        &mut self.learner
    }
    /// The n of its `Top^n` states.
    pub(crate) fn top_n(&self) -> usize {
        self.top_n
    }
    /// The index in `A_ij^TF` of the action last taken (0 = the pure progress action).
    pub fn last_action(&self) -> usize {
        self.last
    }
}

impl Skill<FeatureFrame> for TfOption {
    fn can_start(&self, f: &FeatureFrame) -> bool {
        f.winner == self.prototype
    }
    fn start(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Action {
        self.last = self.learner.begin(top_key(f, self.top_n), rng);
        self.actions[self.last]
    }
    fn step(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Option<Action> {
        let terminal = tf_terminates(f, self.prototype, self.stall_terminates);
        let r = tf_pseudo_reward(f, self.prototype, terminal);
        if terminal {
            self.learner.end(r, 1, End::Terminal, rng);
            return None;
        }
        self.last = self.learner.update(r, 1, top_key(f, self.top_n), rng);
        Some(self.actions[self.last])
    }
    fn interrupt(&mut self, f: &FeatureFrame, rng: &mut SodaRng) {
        let r = tf_pseudo_reward(f, self.prototype, false);
        self.learner.end(r, 1, End::Truncated(top_key(f, self.top_n)), rng);
    }
}

/// The hill-climbing option `HC_i` (§3.4): climb `f_i` to a local maximum.
///
/// I = {y : winner(y) = i}; β by Eq. 4 ([`HcWindow`]); pseudo-reward Eq. 5; actions `A⁰`;
/// its own Sarsa(λ) over `Top^n` (n = `HcConfig::top_n`).
#[derive(Debug, Clone)]
pub struct HcOption {
    pub feature: u16,
    cfg: HcConfig,
    learner: Sarsa<TopKey>,
    window: HcWindow,
    prev: f64,
    /// The largest `f_i` seen since `start`.
    pub max_feature: f64,
    last: usize,
    /// Steps since `start` (for `HcConfig::max_steps`).
    steps: u32,
}

impl HcOption {
    pub(crate) fn new(feature: u16, cfg: &HcConfig) -> Self {
        Self {
            feature,
            cfg: cfg.clone(),
            learner: Sarsa::new(cfg.sarsa.clone(), A0.len()),
            window: HcWindow::new(cfg.c_w, cfg.stop_rule, cfg.window_fill),
            prev: 0.0,
            max_feature: 0.0,
            last: 0,
            steps: 0,
        }
    }
    pub fn learner(&self) -> &Sarsa<TopKey> {
        &self.learner
    }
    pub(crate) fn learner_mut(&mut self) -> &mut Sarsa<TopKey> {
        &mut self.learner
    }
    /// The index in `A⁰` of the action last taken.
    pub fn last_action(&self) -> usize {
        self.last
    }
    /// The n of its `Top^n` states.
    pub(crate) fn top_n(&self) -> usize {
        self.cfg.top_n
    }
}

impl Skill<FeatureFrame> for HcOption {
    fn can_start(&self, f: &FeatureFrame) -> bool {
        f.winner == self.feature
    }
    fn start(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Action {
        self.window.clear();
        self.steps = 0;
        self.prev = feature(f, self.feature);
        self.max_feature = self.prev;
        self.last = self.learner.begin(top_key(f, self.cfg.top_n), rng);
        hc_action(self.last, self.cfg.forward_factor)
    }
    fn step(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Option<Action> {
        let now = feature(f, self.feature);
        let delta = now - self.prev;
        self.prev = now;
        self.max_feature = self.max_feature.max(now);
        self.window.push(delta);
        let terminal = self.window.terminates(self.cfg.c_stop) || (self.cfg.ends_outside && f.winner != self.feature);
        let r = hc_pseudo_reward(now, delta, terminal, self.cfg.c_r1, self.cfg.c_r2);
        if terminal {
            self.learner.end(r, 1, End::Terminal, rng);
            return None;
        }
        self.steps += 1;
        if self.cfg.max_steps.is_some_and(|m| self.steps >= m) {
            // Cut off, not terminated: the window says the climb is not over.
            self.learner.end(r, 1, End::Truncated(top_key(f, self.cfg.top_n)), rng);
            return None;
        }
        self.last = self.learner.update(r, 1, top_key(f, self.cfg.top_n), rng);
        Some(hc_action(self.last, self.cfg.forward_factor))
    }
    fn interrupt(&mut self, f: &FeatureFrame, rng: &mut SodaRng) {
        let now = feature(f, self.feature);
        let r = hc_pseudo_reward(now, now - self.prev, false, self.cfg.c_r1, self.cfg.c_r2);
        self.learner.end(r, 1, End::Truncated(top_key(f, self.cfg.top_n)), rng);
    }
}

/// The open-loop TF macro of the earlier SODA: repeat `a_i` until the winner stops being
/// `j` (and, like [`TfOption`], on a stall when `stall_terminates`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TfMacro {
    pub progress: usize,
    pub prototype: u16,
    pub stall_terminates: bool,
}

impl Skill<FeatureFrame> for TfMacro {
    fn can_start(&self, f: &FeatureFrame) -> bool {
        f.winner == self.prototype
    }
    fn start(&mut self, _: &FeatureFrame, _: &mut SodaRng) -> Action {
        A0[self.progress]
    }
    fn step(&mut self, f: &FeatureFrame, _: &mut SodaRng) -> Option<Action> {
        (!tf_terminates(f, self.prototype, self.stall_terminates)).then_some(A0[self.progress])
    }
    fn interrupt(&mut self, _: &FeatureFrame, _: &mut SodaRng) {}
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Probe {
    /// `A⁰[k]` was just taken: the frame shows its effect.
    Out(usize),
    /// Its inverse was just taken: the robot is back (up to motor noise).
    Back(usize),
    /// The best probe's action was just taken for real.
    Moved,
}

/// The hard-coded HC macro of the earlier SODA: sample the gradient of `f_i` by trying
/// actions, paying for every probe in real steps.
///
/// One round, from a frame with value `f₀`: for each `a_k ∈ A⁰` in order, take `a_k`
/// (1 step) and read `f_k`, then take its inverse (1 step) to return. If the best
/// `f_k − f₀` exceeds `HcConfig::macro_min_gain` (default 0: some probe improved f), take
/// that `a_k` once more (1 step) and start the next round from the frame it gives; else
/// terminate. A round costs 9 steps (8 when it ends the macro). Ties go to the lower index
/// of `A⁰`.
#[derive(Debug, Clone, PartialEq)]
pub struct HcMacro {
    pub feature: u16,
    pub min_gain: f64,
    f0: f64,
    probes: [f64; 4],
    phase: Probe,
    /// The largest `f_i` seen since `start`.
    pub max_feature: f64,
    /// `HcConfig::forward_factor` ([`hc_action`]).
    forward_factor: Option<f64>,
}

impl HcMacro {
    pub(crate) fn new(feature: u16, cfg: &HcConfig) -> Self {
        Self {
            feature,
            min_gain: cfg.macro_min_gain,
            f0: 0.0,
            probes: [0.0; 4],
            phase: Probe::Moved,
            max_feature: 0.0,
            forward_factor: cfg.forward_factor,
        }
    }
}

impl Skill<FeatureFrame> for HcMacro {
    fn can_start(&self, f: &FeatureFrame) -> bool {
        f.winner == self.feature
    }
    fn start(&mut self, f: &FeatureFrame, _: &mut SodaRng) -> Action {
        self.f0 = feature(f, self.feature);
        self.max_feature = self.f0;
        self.phase = Probe::Out(0);
        hc_action(0, self.forward_factor)
    }
    fn step(&mut self, f: &FeatureFrame, _: &mut SodaRng) -> Option<Action> {
        let now = feature(f, self.feature);
        self.max_feature = self.max_feature.max(now);
        match self.phase {
            Probe::Out(k) => {
                self.probes[k] = now;
                self.phase = Probe::Back(k);
                Some(hc_action(inverse(k), self.forward_factor))
            }
            Probe::Back(k) if k + 1 < A0.len() => {
                self.phase = Probe::Out(k + 1);
                Some(hc_action(k + 1, self.forward_factor))
            }
            Probe::Back(_) => {
                let mut best = 0;
                for k in 1..A0.len() {
                    if self.probes[k] > self.probes[best] {
                        best = k;
                    }
                }
                if self.probes[best] - self.f0 > self.min_gain {
                    self.phase = Probe::Moved;
                    Some(hc_action(best, self.forward_factor))
                } else {
                    None
                }
            }
            Probe::Moved => {
                self.f0 = now;
                self.phase = Probe::Out(0);
                Some(hc_action(0, self.forward_factor))
            }
        }
    }
    fn interrupt(&mut self, _: &FeatureFrame, _: &mut SodaRng) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actions::{BACKWARD, FORWARD, LEFT, RIGHT};
    use soda_shared::seed::{Purpose, stream};

    /// A frame with the given activations; winner and Top-N follow from them.
    fn frame(acts: &[f32], stall: bool) -> FeatureFrame {
        FeatureFrame { stall: stall as u8, ..crate::test_frames::from_activations(acts) }
    }

    #[test]
    fn tf_terminates_when_the_winner_changes_or_on_a_stall() {
        let mut tf = TfOption::new(FORWARD, 1, &TfConfig::default());
        let mut rng = stream(1, 0, Purpose::Agent);
        let start = frame(&[0.2, 0.9, 0.1], false);
        assert!(tf.can_start(&start));
        assert!(!tf.can_start(&frame(&[0.9, 0.2, 0.1], false)));
        tf.start(&start, &mut rng);
        assert!(tf.step(&frame(&[0.3, 0.8, 0.1], false), &mut rng).is_some());
        assert!(tf.step(&frame(&[0.3, 0.7, 0.6], false), &mut rng).is_some());
        assert!(tf.step(&frame(&[0.3, 0.5, 0.6], false), &mut rng).is_none(), "winner 2 ≠ 1");
        tf.start(&start, &mut rng);
        assert!(tf.step(&frame(&[0.2, 0.9, 0.1], true), &mut rng).is_none(), "stall");
        let no_stall = TfConfig { stall_terminates: false, ..TfConfig::default() };
        let mut tf = TfOption::new(FORWARD, 1, &no_stall);
        tf.start(&start, &mut rng);
        assert!(tf.step(&frame(&[0.2, 0.9, 0.1], true), &mut rng).is_some(), "Eq. 1 alone ignores stalls");
        let mut m = TfMacro { progress: LEFT, prototype: 1, stall_terminates: true };
        assert_eq!(m.start(&start, &mut rng), A0[LEFT]);
        assert_eq!(m.step(&frame(&[0.2, 0.8, 0.1], false), &mut rng), Some(A0[LEFT]));
        assert_eq!(m.step(&frame(&[0.9, 0.8, 0.1], false), &mut rng), None);
    }

    #[test]
    fn tf_pseudo_reward_is_eq2() {
        let f = frame(&[0.2, 0.9, 0.1], false);
        assert_eq!(tf_pseudo_reward(&f, 1, false), 0.9f32 as f64);
        assert_eq!(tf_pseudo_reward(&f, 1, true), 0.0);
        // The learner sees exactly these rewards: with α 0.1, γ 1, Q₀ 0, one non-terminal
        // step gives Q(s₀, a₀) = 0.1·(0.8 + Q₀ − Q₀).
        let cfg = TfConfig {
            sarsa: soda_shared::config::SarsaParams { lambda: 0.0, ..TfConfig::default().sarsa },
            ..TfConfig::default()
        };
        let mut tf = TfOption::new(FORWARD, 1, &cfg);
        let mut rng = stream(2, 0, Purpose::Agent);
        let s0 = frame(&[0.2, 0.9, 0.1], false);
        tf.start(&s0, &mut rng);
        let a0 = tf.last_action();
        tf.step(&frame(&[0.1, 0.8, 0.3], false), &mut rng).unwrap();
        let q = tf.learner().value(&top_key(&s0, 3), a0);
        assert!((q - 0.1 * 0.8f32 as f64).abs() < 1e-12, "{q}");
    }

    #[test]
    fn hc_option_ends_outside_its_neighbourhood_only_when_asked() {
        let mut rng = stream(4, 0, Purpose::Agent);
        for ends_outside in [false, true] {
            let cfg = HcConfig { ends_outside, ..HcConfig::default() };
            let mut hc = HcOption::new(0, &cfg);
            hc.start(&frame(&[0.50, 0.2], false), &mut rng);
            // Unit 1 wins now, with f_0 still climbing: Eq. 4 alone does not end the option.
            let out = hc.step(&frame(&[0.55, 0.9], false), &mut rng);
            assert_eq!(out.is_none(), ends_outside);
        }
    }

    #[test]
    fn hc_option_runs_the_window_and_pays_eq5() {
        let cfg = HcConfig { c_w: 2, ..HcConfig::default() };
        let mut hc = HcOption::new(0, &cfg);
        let mut rng = stream(4, 0, Purpose::Agent);
        hc.start(&frame(&[0.50, 0.2], false), &mut rng);
        assert!(hc.step(&frame(&[0.60, 0.2], false), &mut rng).is_some(), "window not full");
        assert!(hc.step(&frame(&[0.61, 0.2], false), &mut rng).is_some(), "mean (0.1 + 0.01)/2 ≥ c_stop");
        assert!(hc.step(&frame(&[0.612, 0.2], false), &mut rng).is_some(), "mean (0.01 + 0.002)/2 = 0.006");
        assert!(hc.step(&frame(&[0.613, 0.2], false), &mut rng).is_none(), "mean 0.0015 < 0.005");
        assert!((hc.max_feature - 0.613f32 as f64).abs() < 1e-12);
        // Eq. 5 by hand.
        assert!((hc_pseudo_reward(0.6, 0.1, false, 10.0, 0.001) - 0.999).abs() < 1e-12);
        assert_eq!(hc_pseudo_reward(0.6, 0.1, true, 10.0, 0.001), 0.6);
    }

    #[test]
    fn hc_max_steps_cuts_a_climb_off_as_a_truncation() {
        // f rises by 0.1 a step, so Eq. 4 never fires; the limit of 3 ends the option at the
        // third step, and the last pair bootstraps from Q₀ of the state it reached instead of
        // being paid the terminal f.
        let sarsa = soda_shared::config::SarsaParams { lambda: 0.0, ..HcConfig::default().sarsa };
        // Unit 0 wins throughout; the runner-up changes each frame, so every frame is a new
        // Top-4 state (and an untried one bootstraps from Q₀ = 1).
        let frames: Vec<FeatureFrame> = (0..6)
            .map(|k| {
                let mut a = [0.1f32; 6];
                a[0] = 0.3 + 0.1 * k as f32;
                a[1 + k % 5] = 0.25;
                frame(&a, false)
            })
            .collect();
        let mut rng = stream(7, 0, Purpose::Agent);
        let mut free = HcOption::new(0, &HcConfig { sarsa: sarsa.clone(), ..HcConfig::default() });
        free.start(&frames[0], &mut rng);
        assert!(frames[1..].iter().all(|f| free.step(f, &mut rng).is_some()), "no limit: Eq. 4 alone, still climbing");

        let mut hc = HcOption::new(0, &HcConfig { sarsa, max_steps: Some(3), ..HcConfig::default() });
        hc.start(&frames[0], &mut rng);
        assert!(hc.step(&frames[1], &mut rng).is_some());
        assert!(hc.step(&frames[2], &mut rng).is_some());
        let (s2, a2) = (top_key(&frames[2], 4), hc.last_action());
        assert!(hc.step(&frames[3], &mut rng).is_none(), "cut off at the third step");
        let delta = frames[3].activations[0] as f64 - frames[2].activations[0] as f64;
        let truncated = 1.0 + 0.1 * (10.0 * delta - 0.001 + 0.997 * 1.0 - 1.0);
        let q = hc.learner().value(&s2, a2);
        assert!((q - truncated).abs() < 1e-12, "bootstrapped: {q} vs {truncated}");
        assert!(!hc.learner().in_episode() && hc.learner().traces() == 0, "the option's episode is over");
        // The count restarts with the option.
        hc.start(&frames[0], &mut rng);
        assert!(hc.step(&frames[1], &mut rng).is_some() && hc.step(&frames[2], &mut rng).is_some());
        assert!(hc.step(&frames[3], &mut rng).is_none());
    }

    #[test]
    fn hc_option_learns_eq5_rewards() {
        // λ 0, α 0.1, γ 0.997, Q₀ 1: after one step of Δf = 0.1 the first pair moves by
        // α(c_R1·0.1 − c_R2 + γ·Q₀ − Q₀).
        let cfg = HcConfig {
            sarsa: soda_shared::config::SarsaParams { lambda: 0.0, ..HcConfig::default().sarsa },
            ..HcConfig::default()
        };
        let mut hc = HcOption::new(0, &cfg);
        let mut rng = stream(5, 0, Purpose::Agent);
        let s0 = frame(&[0.5, 0.2], false);
        hc.start(&s0, &mut rng);
        let a0 = hc.last_action();
        hc.step(&frame(&[0.6, 0.2], false), &mut rng);
        let delta = 0.6f32 as f64 - 0.5f32 as f64;
        let want = 1.0 + 0.1 * (10.0 * delta - 0.001 + 0.997 * 1.0 - 1.0);
        let q = hc.learner().value(&top_key(&s0, 4), a0);
        assert!((q - want).abs() < 1e-12, "{q} vs {want}");
    }

    #[test]
    fn hc_macro_probes_every_action_and_its_inverse() {
        let cfg = HcConfig { macro_min_gain: 0.005, ..HcConfig::default() };
        let mut m = HcMacro::new(0, &cfg);
        let mut rng = stream(6, 0, Purpose::Agent);
        let f = |v: f32| frame(&[v, 0.1], false);
        assert_eq!(m.start(&f(0.5), &mut rng), A0[FORWARD]);
        // Probe results: forward 0.52, backward 0.48, left 0.60, right 0.45.
        let mut seq = vec![];
        for v in [0.52, 0.5, 0.48, 0.5, 0.60, 0.5, 0.45, 0.5] {
            seq.push(m.step(&f(v), &mut rng).unwrap());
        }
        assert_eq!(
            seq,
            [A0[BACKWARD], A0[BACKWARD], A0[FORWARD], A0[LEFT], A0[RIGHT], A0[RIGHT], A0[LEFT], A0[LEFT]],
            "out, back for each of A⁰, then the best (left)"
        );
        // The next round starts from 0.6; no probe beats it by more than 0.005: stop.
        assert_eq!(m.step(&f(0.6), &mut rng), Some(A0[FORWARD]));
        for v in [0.601, 0.6, 0.59, 0.6, 0.603, 0.6, 0.58] {
            assert!(m.step(&f(v), &mut rng).is_some());
        }
        assert_eq!(m.step(&f(0.6), &mut rng), None);
        assert!((m.max_feature - 0.603f32 as f64).abs() < 1e-12);
        // With the default gain of 0, the same probes move left once more (0.603 > 0.6).
        let mut m = HcMacro::new(0, &HcConfig::default());
        m.start(&f(0.6), &mut rng);
        for v in [0.601, 0.6, 0.59, 0.6, 0.603, 0.6, 0.58] {
            assert!(m.step(&f(v), &mut rng).is_some());
        }
        assert_eq!(m.step(&f(0.6), &mut rng), Some(A0[LEFT]));
    }

    #[test]
    fn forward_factor_slows_only_the_forward_part_of_hc_actions() {
        let slow = HcConfig { forward_factor: Some(0.5), ..HcConfig::default() };
        let want = [0, 1, 2, 3].map(|k| hc_action(k, Some(0.5)));
        let mut rng = stream(7, 0, Purpose::Agent);
        let mut m = HcMacro::new(0, &slow);
        let f = |v: f32| frame(&[v, 0.1], false);
        let mut seq = vec![m.start(&f(0.5), &mut rng)];
        for v in [0.52, 0.5, 0.48, 0.5, 0.60, 0.5, 0.45, 0.5] {
            seq.push(m.step(&f(v), &mut rng).unwrap());
        }
        assert_eq!(
            seq,
            [
                want[FORWARD],
                want[BACKWARD],
                want[BACKWARD],
                want[FORWARD],
                want[LEFT],
                want[RIGHT],
                want[RIGHT],
                want[LEFT],
                want[LEFT]
            ],
            "the same probes as at full speed, with a¹ halved"
        );
        let mut hc = HcOption::new(0, &slow);
        let a = hc.start(&f(0.5), &mut rng);
        assert_eq!(a, want[hc.last_action()]);
        for v in [0.55, 0.61, 0.58] {
            if let Some(a) = hc.step(&f(v), &mut rng) {
                assert_eq!(a, want[hc.last_action()]);
            }
        }
    }

    #[test]
    fn top_key_takes_a_prefix() {
        let f = frame(&[0.1, 0.5, 0.3, 0.9], false);
        let k = top_key(&f, 3);
        assert_eq!(&k[..4], &[3, 1, 2, NO_UNIT]);
        assert_eq!(feature(&f, 7), 0.0);
    }
}
