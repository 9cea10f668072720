//! Options ("skills": `Option` is taken) and the SMDP policy that chooses among them (§2.2).
//!
//! A [`Skill`] is the tuple ⟨I, π, β⟩ of Sutton, Precup and Singh (1999) plus, when its
//! policy is learned, a pseudo-reward R and its own action set: `can_start` is the
//! initiation set, `start`/`step` run π and apply β (which may look at a window of recent
//! observations, as HC's does), and a learned skill updates its own table as it runs.
//!
//! [`SmdpPolicy`] is the level above: a Sarsa(λ) learner whose actions are skills. It adds
//! up the task's rewards of each step as `R = Σ γ^i r_i` and, when the running skill
//! terminates after k steps, makes one SMDP update with `(R, k)`. A skill that always
//! lasts one step makes this exactly flat Sarsa(λ) (tested below).

use crate::actions::Action;
use crate::sarsa::{End, Sarsa, SmdpReturn};
use soda_shared::config::SarsaParams;
use soda_shared::seed::SodaRng;
use std::hash::Hash;

/// An option over observations `O` whose primitive actions are motor [`Action`]s.
pub trait Skill<O> {
    /// The initiation set: may the skill start at `obs`?
    fn can_start(&self, obs: &O) -> bool;
    /// Starts at `obs` (which must be in the initiation set) and returns the first action.
    fn start(&mut self, obs: &O, rng: &mut SodaRng) -> Action;
    /// `obs` followed the last action. Returns the next action, or `None` if the skill
    /// terminates at `obs` (then `obs` is where the caller's next decision is made).
    fn step(&mut self, obs: &O, rng: &mut SodaRng) -> Option<Action>;
    /// The caller stopped the skill at `obs` (its episode ended). This is not a termination
    /// of the skill's own task: a learned skill bootstraps from `obs` (a truncation).
    fn interrupt(&mut self, obs: &O, rng: &mut SodaRng);
}

/// A skill that takes one fixed action and terminates: a primitive action as an option.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneStep(pub Action);

impl<O> Skill<O> for OneStep {
    fn can_start(&self, _: &O) -> bool {
        true
    }
    fn start(&mut self, _: &O, _: &mut SodaRng) -> Action {
        self.0
    }
    fn step(&mut self, _: &O, _: &mut SodaRng) -> Option<Action> {
        None
    }
    fn interrupt(&mut self, _: &O, _: &mut SodaRng) {}
}

/// A Sarsa(λ) policy over skills (or over primitives, as one-step skills): the SMDP level.
///
/// Use: [`begin`](Self::begin) at an episode's first state, [`reward`](Self::reward) after
/// every primitive step, [`decide`](Self::decide) when the running skill terminates, and
/// [`end`](Self::end) when the episode ends (goal or timeout), whether or not a skill was
/// mid-way.
#[derive(Debug, Clone)]
pub struct SmdpPolicy<S> {
    learner: Sarsa<S>,
    ret: SmdpReturn,
    current: Option<usize>,
}

impl<S: Copy + Eq + Hash> SmdpPolicy<S> {
    pub fn new(params: SarsaParams, n_skills: usize) -> Self {
        let gamma = params.gamma;
        Self { learner: Sarsa::new(params, n_skills), ret: SmdpReturn::new(gamma), current: None }
    }
    pub fn learner(&self) -> &Sarsa<S> {
        &self.learner
    }
    /// The skill being run, if any.
    pub fn current(&self) -> Option<usize> {
        self.current
    }
    /// Steps of the running decision so far.
    pub fn k(&self) -> u32 {
        self.ret.k()
    }
    /// Starts an episode at `s`; returns the first skill.
    pub fn begin(&mut self, s: S, rng: &mut SodaRng) -> usize {
        self.ret.take();
        let a = self.learner.begin(s, rng);
        self.current = Some(a);
        a
    }
    /// The task's reward for one primitive step.
    pub fn reward(&mut self, r: f64) {
        self.ret.push(r);
    }
    /// The running skill terminated in `s` (not the end of the episode): one SMDP update,
    /// and the next skill.
    ///
    /// # Panics
    /// If no step was rewarded since the last decision.
    pub fn decide(&mut self, s: S, rng: &mut SodaRng) -> usize {
        let (r, k) = self.ret.take();
        let a = self.learner.update(r, k, s, rng);
        self.current = Some(a);
        a
    }
    /// The episode ended: at a terminal state, or cut off in a state (a timeout).
    pub fn end(&mut self, end: End<S>, rng: &mut SodaRng) {
        let (r, k) = self.ret.take();
        self.current = None;
        if k == 0 {
            // Nothing was done since the last decision: nothing to learn.
            self.learner.abandon();
            return;
        }
        self.learner.end(r, k, end, rng);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actions::A0;
    use soda_shared::seed::{Purpose, stream};

    /// A 4 × 4 grid, goal at (3, 3), walls bump (reward −6 like a stall), else −1.
    fn grid_move(s: (i8, i8), a: Action) -> ((i8, i8), f64) {
        let (dx, dy) = (a.forward as i8, a.turn as i8);
        let n = (s.0 + dx, s.1 + dy);
        if !(0..4).contains(&n.0) || !(0..4).contains(&n.1) { (s, -6.0) } else { (n, -1.0) }
    }

    fn params() -> SarsaParams {
        SarsaParams { gamma: 0.95, epsilon_0: 0.3, epsilon_inf: 0.05, half_life: 300.0, ..SarsaParams::navigation() }
    }

    #[test]
    fn one_step_skills_reduce_exactly_to_flat_sarsa() {
        const EPISODES: usize = 60;
        // Flat Sarsa(λ) over A⁰.
        let mut flat: Sarsa<(i8, i8)> = Sarsa::new(params(), 4);
        let mut rng = stream(11, 0, Purpose::Agent);
        let mut flat_steps = vec![];
        for _ in 0..EPISODES {
            let mut s = (0, 0);
            let mut a = flat.begin(s, &mut rng);
            let mut n = 0;
            loop {
                let (s2, r) = grid_move(s, A0[a]);
                n += 1;
                s = s2;
                if s == (3, 3) {
                    flat.end(0.0, 1, End::Terminal, &mut rng);
                    break;
                }
                if n == 200 {
                    flat.end(r, 1, End::Truncated(s), &mut rng);
                    break;
                }
                a = flat.update(r, 1, s, &mut rng);
            }
            flat_steps.push(n);
        }

        // The same MDP through the option machinery with one-step skills.
        let mut skills: Vec<OneStep> = A0.iter().map(|&a| OneStep(a)).collect();
        let mut pol: SmdpPolicy<(i8, i8)> = SmdpPolicy::new(params(), 4);
        let mut rng = stream(11, 0, Purpose::Agent);
        let mut opt_steps = vec![];
        for _ in 0..EPISODES {
            let mut s = (0, 0);
            let mut o = pol.begin(s, &mut rng);
            let mut act = Some(skills[o].start(&s, &mut rng));
            let mut n = 0;
            loop {
                let (s2, r) = grid_move(s, act.take().unwrap());
                n += 1;
                s = s2;
                if s == (3, 3) {
                    pol.reward(0.0);
                    pol.end(End::Terminal, &mut rng);
                    break;
                }
                pol.reward(r);
                if n == 200 {
                    skills[o].interrupt(&s, &mut rng);
                    pol.end(End::Truncated(s), &mut rng);
                    break;
                }
                act = skills[o].step(&s, &mut rng);
                if act.is_none() {
                    o = pol.decide(s, &mut rng);
                    act = Some(skills[o].start(&s, &mut rng));
                }
            }
            opt_steps.push(n);
        }
        assert_eq!(flat_steps, opt_steps);
        assert!(flat_steps[EPISODES - 1] < 30, "the grid is learned: {flat_steps:?}");
        let mut a: Vec<_> = flat.table().map(|(s, q)| (*s, q.to_vec())).collect();
        let mut b: Vec<_> = pol.learner().table().map(|(s, q)| (*s, q.to_vec())).collect();
        a.sort_by_key(|x| x.0);
        b.sort_by_key(|x| x.0);
        assert_eq!(a, b, "bit-identical Q tables");
    }
}
