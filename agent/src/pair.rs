//! The high-level actions of the option-based navigation agents, as skills (§3.5, §4.4).
//!
//! One decision of such an agent is a pair run to the end: a TF option on progress action
//! `A⁰[i]` from the prototype `j` that wins where the decision starts, then, where it ends,
//! the HC option of the winner there. [`PairOption`] is the learned pair (the A¹ option
//! `TF_ij` then `HC`), [`MacroPair`] the earlier SODA's hard-coded one (`TfMacro` then
//! `HcMacro`). Both cover every winner, so the navigation policy has the same four choices
//! (one per `i`) in every state and picks one with `select` before each start.

use crate::actions::{A0, Action};
use crate::options::{HcMacro, HcOption, TfMacro, TfOption};
use crate::skill::Skill;
use soda_shared::config::{HcConfig, TfConfig};
use soda_shared::msg::{FeatureFrame, MAX_UNITS, NO_UNIT};
use soda_shared::seed::SodaRng;

pub mod file;

/// Where a prototype's options live: one slot per unit, plus one for [`NO_UNIT`].
pub(crate) fn unit_slot(j: u16) -> usize {
    (j as usize).min(MAX_UNITS)
}

/// The prototype whose options live in slot `n` (the inverse of [`unit_slot`]).
pub(crate) fn slot_unit(n: usize) -> u16 {
    if n == MAX_UNITS { NO_UNIT } else { n as u16 }
}

/// The label of TF_ij / the A¹ option on it, as `MotorCommand::action`: `i + 4·j`
/// (`j` = [`MAX_UNITS`] for "no unit").
pub fn option_label(progress: usize, prototype: u16) -> u16 {
    (progress + A0.len() * unit_slot(prototype)) as u16
}

/// `TF_ij` for every progress action `i ∈ A⁰` and every prototype `j` (and [`NO_UNIT`]).
#[derive(Debug, Clone)]
pub struct TfBank {
    /// `TF_ij` at `4·unit_slot(j) + i`.
    options: Vec<TfOption>,
}

impl TfBank {
    pub(crate) fn new(cfg: &TfConfig) -> Self {
        let n = A0.len();
        Self { options: (0..(MAX_UNITS + 1) * n).map(|k| TfOption::new(k % n, slot_unit(k / n), cfg)).collect() }
    }
    pub(crate) fn get(&self, progress: usize, prototype: u16) -> &TfOption {
        &self.options[A0.len() * unit_slot(prototype) + progress]
    }
    pub(crate) fn get_mut(&mut self, progress: usize, prototype: u16) -> &mut TfOption {
        &mut self.options[A0.len() * unit_slot(prototype) + progress]
    }
}

/// Which of a pair's two options a primitive step belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairLeg {
    /// The trajectory-following leg (`TF_ij` or the TF macro).
    TfOption,
    /// The hill-climbing leg (`HC_w` or the HC macro).
    HillClimb,
}

/// The part of a pair that is running.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Leg {
    Idle,
    TfOption { progress: usize, prototype: u16 },
    HillClimb(u16),
}

/// The A¹ option on progress action `A⁰[progress]` (§3.5): `TF_ij` from the winner `j`
/// where it starts, then `HC_w` of the winner `w` where `TF_ij` ends, as one skill.
///
/// It owns every `TF_ij` and every `HC_i`, which learn as they run, concurrently with the
/// policy above (§4.4). A cut-off pair ([`Skill::interrupt`]) truncates the option running.
#[derive(Debug, Clone)]
pub struct PairOption {
    tf_option: TfBank,
    /// `HC_i` at `unit_slot(i)`.
    hill_climb: Vec<HcOption>,
    progress: usize,
    leg: Leg,
}

impl PairOption {
    pub fn new(tf: &TfConfig, hc: &HcConfig) -> Self {
        Self {
            tf_option: TfBank::new(tf),
            hill_climb: (0..=MAX_UNITS).map(|n| HcOption::new(slot_unit(n), hc)).collect(),
            progress: 0,
            leg: Leg::Idle,
        }
    }
    /// Chooses the progress action of the pair the next [`Skill::start`] runs.
    pub fn select(&mut self, progress: usize) {
        self.progress = progress;
    }
    pub fn tf_option(&self, progress: usize, prototype: u16) -> &TfOption {
        self.tf_option.get(progress, prototype)
    }
    pub fn hill_climb(&self, feature: u16) -> &HcOption {
        &self.hill_climb[unit_slot(feature)]
    }
    /// The leg whose action was returned last, or `None` between pairs.
    pub fn running_leg(&self) -> Option<PairLeg> {
        match self.leg {
            Leg::Idle => None,
            Leg::TfOption { .. } => Some(PairLeg::TfOption),
            Leg::HillClimb(_) => Some(PairLeg::HillClimb),
        }
    }
}

impl Skill<FeatureFrame> for PairOption {
    /// Every state: there is a `TF_ij` for every winner, and one for no winner.
    fn can_start(&self, _: &FeatureFrame) -> bool {
        true
    }
    fn start(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Action {
        let (progress, prototype) = (self.progress, f.winner);
        self.leg = Leg::TfOption { progress, prototype };
        self.tf_option.get_mut(progress, prototype).start(f, rng)
    }
    fn step(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Option<Action> {
        match self.leg {
            Leg::Idle => None,
            Leg::TfOption { progress, prototype } => {
                if let Some(a) = self.tf_option.get_mut(progress, prototype).step(f, rng) {
                    return Some(a);
                }
                self.leg = Leg::HillClimb(f.winner);
                Some(self.hill_climb[unit_slot(f.winner)].start(f, rng))
            }
            Leg::HillClimb(w) => {
                let a = self.hill_climb[unit_slot(w)].step(f, rng);
                if a.is_none() {
                    self.leg = Leg::Idle;
                }
                a
            }
        }
    }
    fn interrupt(&mut self, f: &FeatureFrame, rng: &mut SodaRng) {
        match self.leg {
            Leg::Idle => {}
            Leg::TfOption { progress, prototype } => self.tf_option.get_mut(progress, prototype).interrupt(f, rng),
            Leg::HillClimb(w) => self.hill_climb[unit_slot(w)].interrupt(f, rng),
        }
        self.leg = Leg::Idle;
    }
}

/// The part of a macro pair that is running.
#[derive(Debug, Clone, PartialEq)]
enum MacroLeg {
    Idle,
    TfMacro(TfMacro),
    HcMacro(HcMacro),
}

/// The earlier SODA's high-level action on `A⁰[progress]`: the open-loop [`TfMacro`] from
/// the winner where it starts, then the probing [`HcMacro`] of the winner where the TF
/// macro ends, as one skill. Nothing is learned.
#[derive(Debug, Clone, PartialEq)]
pub struct MacroPair {
    progress: usize,
    stall_terminates: bool,
    hc: HcConfig,
    leg: MacroLeg,
}

impl MacroPair {
    pub fn new(tf: &TfConfig, hc: &HcConfig) -> Self {
        Self { progress: 0, stall_terminates: tf.stall_terminates, hc: hc.clone(), leg: MacroLeg::Idle }
    }
    /// Chooses the progress action of the pair the next [`Skill::start`] runs.
    pub fn select(&mut self, progress: usize) {
        self.progress = progress;
    }
    /// The leg whose action was returned last, or `None` between pairs.
    pub fn running_leg(&self) -> Option<PairLeg> {
        match self.leg {
            MacroLeg::Idle => None,
            MacroLeg::TfMacro(_) => Some(PairLeg::TfOption),
            MacroLeg::HcMacro(_) => Some(PairLeg::HillClimb),
        }
    }
}

impl Skill<FeatureFrame> for MacroPair {
    /// Every state, as for [`PairOption`].
    fn can_start(&self, _: &FeatureFrame) -> bool {
        true
    }
    fn start(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Action {
        let mut m = TfMacro { progress: self.progress, prototype: f.winner, stall_terminates: self.stall_terminates };
        let a = m.start(f, rng);
        self.leg = MacroLeg::TfMacro(m);
        a
    }
    fn step(&mut self, f: &FeatureFrame, rng: &mut SodaRng) -> Option<Action> {
        match &mut self.leg {
            MacroLeg::Idle => None,
            MacroLeg::TfMacro(m) => {
                if let Some(a) = m.step(f, rng) {
                    return Some(a);
                }
                let mut h = HcMacro::new(f.winner, &self.hc);
                let a = h.start(f, rng);
                self.leg = MacroLeg::HcMacro(h);
                Some(a)
            }
            MacroLeg::HcMacro(h) => {
                let a = h.step(f, rng);
                if a.is_none() {
                    self.leg = MacroLeg::Idle;
                }
                a
            }
        }
    }
    fn interrupt(&mut self, _: &FeatureFrame, _: &mut SodaRng) {
        self.leg = MacroLeg::Idle;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use soda_shared::seed::{Purpose, stream};

    fn frame(acts: &[f32]) -> FeatureFrame {
        crate::test_frames::from_activations(acts)
    }

    #[test]
    fn a_pair_option_runs_tf_then_the_hill_climb_of_the_winner_where_tf_ends() {
        let hc = HcConfig { c_w: 2, ..HcConfig::default() };
        let mut p = PairOption::new(&TfConfig::default(), &hc);
        let mut rng = stream(2, 0, Purpose::Agent);
        p.select(3);
        assert_eq!(p.running_leg(), None);
        p.start(&frame(&[0.2, 0.9, 0.1]), &mut rng);
        assert!(p.step(&frame(&[0.2, 0.8, 0.1]), &mut rng).is_some(), "TF_31 runs while 1 wins");
        assert_eq!(p.running_leg(), Some(PairLeg::TfOption));
        assert!(p.step(&frame(&[0.2, 0.3, 0.6]), &mut rng).is_some(), "TF_31 ends; HC_2 starts");
        assert_eq!(p.running_leg(), Some(PairLeg::HillClimb));
        assert!(p.step(&frame(&[0.2, 0.3, 0.6]), &mut rng).is_some(), "window 1 of 2");
        assert!(p.step(&frame(&[0.2, 0.3, 0.6]), &mut rng).is_none(), "flat: Eq. 4 ends HC_2 and the pair");
        assert_eq!(p.running_leg(), None);
        assert_eq!(p.tf_option(3, 1).learner().steps(), 2, "TF_31 learned from its two steps");
        assert_eq!(p.hill_climb(2).learner().steps(), 2);
        assert_eq!(p.tf_option(0, 1).learner().steps(), 0, "no other TF ran");
    }

    #[test]
    fn a_macro_pair_follows_then_probes() {
        let mut m = MacroPair::new(&TfConfig::default(), &HcConfig::default());
        let mut rng = stream(2, 0, Purpose::Agent);
        m.select(2);
        assert_eq!(m.start(&frame(&[0.2, 0.9]), &mut rng), A0[2]);
        assert_eq!(m.step(&frame(&[0.3, 0.8]), &mut rng), Some(A0[2]), "the TF macro repeats A⁰[2]");
        assert_eq!(m.running_leg(), Some(PairLeg::TfOption));
        assert_eq!(m.step(&frame(&[0.8, 0.3]), &mut rng), Some(A0[0]), "0 wins: HC macro of 0 probes A⁰[0]");
        assert_eq!(m.running_leg(), Some(PairLeg::HillClimb));
        m.interrupt(&frame(&[0.8, 0.3]), &mut rng);
        assert_eq!(m.step(&frame(&[0.8, 0.3]), &mut rng), None, "cut off: nothing runs");
    }

    #[test]
    fn labels_put_no_unit_in_the_last_slot() {
        assert_eq!(option_label(2, 5), 22);
        assert_eq!(option_label(1, NO_UNIT), (1 + 4 * MAX_UNITS) as u16);
        assert_eq!(slot_unit(unit_slot(NO_UNIT)), NO_UNIT);
    }
}
