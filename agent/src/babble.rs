//! The babbling walks (§2.1, §4.4) that move the robot while the GNG learns its features:
//! a random walk over `A⁰`, or random TF options of the current winner, learning them.
//!
//! An episode is `nav.timeout` primitive steps (outcome `Timeout`); nothing is rewarded.

use crate::actions::{A0, Action};
use crate::pair::{TfBank, option_label};
use crate::skill::Skill;
use crate::slot::{Stats, Tick};
use rand::RngExt;
use soda_shared::config::AgentConfig;
use soda_shared::msg::{FeatureFrame, NO_UNIT, Outcome, ResetKind};
use soda_shared::seed::SodaRng;

/// How babbling walks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BabbleKind {
    /// Hold a uniformly random member of A⁰ for a uniformly random number of ticks in
    /// `babble.min_hold..=babble.max_hold`; draw a new one at once on a stalled step.
    Primitive,
    /// ACES (§4.4): pick a uniformly random TF option of the current winner (a random
    /// progress action) and run it to termination (or, with `babble.stall_ends_option`, to a
    /// stalled step), learning; repeat. While the network has no winner yet, walk as
    /// `Primitive` does.
    TfOptions,
}

/// A babbling walk.
pub(crate) struct Babble {
    min_hold: u32,
    max_hold: u32,
    timeout: u64,
    /// The A⁰ index held, and for how many more ticks.
    held: usize,
    hold_left: u32,
    /// The TF options to run ([`BabbleKind::TfOptions`] only).
    tf_option: Option<TfBank>,
    /// The TF option running, `TF_ij` as `(i, j)`, if any.
    running: Option<(usize, u16)>,
    /// The next frame starts an episode.
    fresh: bool,
    /// `babble.stall_ends_option`.
    stall_ends_option: bool,
}

impl Babble {
    pub(crate) fn new(kind: BabbleKind, cfg: &AgentConfig) -> Self {
        Self {
            min_hold: cfg.babble.min_hold,
            max_hold: cfg.babble.max_hold,
            timeout: cfg.nav.timeout,
            held: 0,
            hold_left: 0,
            tf_option: match kind {
                BabbleKind::Primitive => None,
                BabbleKind::TfOptions => Some(TfBank::new(&cfg.tf)),
            },
            running: None,
            fresh: true,
            stall_ends_option: cfg.babble.stall_ends_option,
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
        if let Some(bank) = &mut self.tf_option
            && f.winner != NO_UNIT
        {
            let i = rng.random_range(0..A0.len());
            self.running = Some((i, f.winner));
            let action = bank.get_mut(i, f.winner).start(f, rng);
            return Tick::Drive { action, label: option_label(i, f.winner), new_decision: true };
        }
        let (action, new) = self.walk(f.stall != 0, rng);
        Tick::Drive { action, label: self.held as u16, new_decision: new }
    }

    pub(crate) fn tick(&mut self, f: &FeatureFrame, st: &mut Stats, rng: &mut SodaRng) -> Tick {
        if self.fresh {
            self.fresh = false;
            self.hold_left = 0;
            self.running = None;
            st.decisions += 1;
            return self.choose(f, rng);
        }
        st.steps += 1;
        if st.steps >= self.timeout {
            if let (Some(bank), Some((i, j))) = (&mut self.tf_option, self.running.take()) {
                bank.get_mut(i, j).interrupt(f, rng);
            }
            self.fresh = true;
            return Tick::End(Outcome::Timeout, ResetKind::Start, [0.0; 3]);
        }
        if let (Some(bank), Some((i, j))) = (&mut self.tf_option, self.running) {
            if self.stall_ends_option && f.stall != 0 {
                // Cut off, not terminated by Eq. 1: its learner bootstraps.
                bank.get_mut(i, j).interrupt(f, rng);
            } else if let Some(action) = bank.get_mut(i, j).step(f, rng) {
                return Tick::Drive { action, label: option_label(i, j), new_decision: false };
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
