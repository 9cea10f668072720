//! The learner on a user's own MDP: a 6 × 6 gridworld with a wall, solved by flat
//! Sarsa(λ) over four moves and by Sarsa(λ) over "run until blocked" options, through the
//! same [`SmdpPolicy`] the SODA agents use. Prints both learning curves (steps per
//! episode, averaged over blocks of 10 episodes).
//!
//! `cargo run -p soda-agent --example gridworld`

use soda_agent::actions::{A0, Action};
use soda_agent::sarsa::{End, Sarsa};
use soda_agent::skill::{Skill, SmdpPolicy};
use soda_shared::config::SarsaParams;
use soda_shared::seed::{Purpose, SodaRng, stream};

const W: i32 = 6;
const GOAL: (i32, i32) = (5, 5);
const TIMEOUT: u32 = 500;
const EPISODES: usize = 200;

/// A wall at x = 3 for y < 4; moving into it or off the grid leaves the agent in place.
fn blocked(p: (i32, i32)) -> bool {
    !(0..W).contains(&p.0) || !(0..W).contains(&p.1) || (p.0 == 3 && p.1 < 4)
}

/// A⁰ read as grid moves: forward = east, backward = west, left = north, right = south.
fn apply(p: (i32, i32), a: Action) -> ((i32, i32), bool) {
    let n = (p.0 + a.forward as i32, p.1 + a.turn as i32);
    if blocked(n) { (p, true) } else { (n, false) }
}

fn reward(p: (i32, i32), bump: bool) -> f64 {
    if p == GOAL {
        0.0
    } else if bump {
        -2.0
    } else {
        -1.0
    }
}

/// An option: repeat one move until the next one would bump (or the goal is reached).
struct RunUntilBlocked(Action);

impl Skill<(i32, i32)> for RunUntilBlocked {
    fn can_start(&self, _: &(i32, i32)) -> bool {
        true
    }
    fn start(&mut self, _: &(i32, i32), _: &mut SodaRng) -> Action {
        self.0
    }
    fn step(&mut self, p: &(i32, i32), _: &mut SodaRng) -> Option<Action> {
        let (_, bump) = apply(*p, self.0);
        (!bump && *p != GOAL).then_some(self.0)
    }
    fn interrupt(&mut self, _: &(i32, i32), _: &mut SodaRng) {}
}

fn params() -> SarsaParams {
    SarsaParams { epsilon_0: 0.2, epsilon_inf: 0.01, half_life: 2_000.0, ..SarsaParams::navigation() }
}

fn flat(rng: &mut SodaRng) -> Vec<u32> {
    let mut l: Sarsa<(i32, i32)> = Sarsa::new(params(), A0.len());
    (0..EPISODES)
        .map(|_| {
            let mut p = (0, 0);
            let mut a = l.begin(p, rng);
            for t in 1..=TIMEOUT {
                let (n, bump) = apply(p, A0[a]);
                p = n;
                if p == GOAL {
                    l.end(reward(p, bump), 1, End::Terminal, rng);
                    return t;
                }
                if t == TIMEOUT {
                    l.end(reward(p, bump), 1, End::Truncated(p), rng);
                    break;
                }
                a = l.update(reward(p, bump), 1, p, rng);
            }
            TIMEOUT
        })
        .collect()
}

fn with_options(rng: &mut SodaRng) -> Vec<u32> {
    let mut skills: Vec<RunUntilBlocked> = A0.iter().map(|&a| RunUntilBlocked(a)).collect();
    let mut pol: SmdpPolicy<(i32, i32)> = SmdpPolicy::new(params(), skills.len());
    (0..EPISODES)
        .map(|_| {
            let mut p = (0, 0);
            let mut o = pol.begin(p, rng);
            let mut a = skills[o].start(&p, rng);
            for t in 1..=TIMEOUT {
                let (n, bump) = apply(p, a);
                p = n;
                pol.reward(reward(p, bump));
                if p == GOAL || t == TIMEOUT {
                    skills[o].interrupt(&p, rng);
                    pol.end(if p == GOAL { End::Terminal } else { End::Truncated(p) }, rng);
                    return t;
                }
                a = match skills[o].step(&p, rng) {
                    Some(a) => a,
                    None => {
                        o = pol.decide(p, rng);
                        skills[o].start(&p, rng)
                    }
                };
            }
            TIMEOUT
        })
        .collect()
}

fn main() {
    let a = flat(&mut stream(1, 0, Purpose::Agent));
    let b = with_options(&mut stream(1, 0, Purpose::Agent));
    println!("episodes   flat Sarsa(λ)   options (SMDP Sarsa(λ))");
    for k in 0..EPISODES / 10 {
        let mean = |v: &[u32]| v[k * 10..k * 10 + 10].iter().sum::<u32>() as f64 / 10.0;
        println!("{:>3}-{:<3}    {:>8.1}        {:>8.1}", k * 10, k * 10 + 9, mean(&a), mean(&b));
    }
    println!("shortest path: 10 steps");
}
