//! Diagnostics for one navigation trial on the T-maze: where the robot spends its steps and
//! how long its decisions run, over the last episodes.
//!
//! `cargo run -p soda-runner --example nav_diag -- [babble_steps] [max_units] [seed] [trial] [episodes] [agent] [hc_max_steps]`

use soda_agent::{AgentKind, BabbleKind};
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_runner::{SlotSpec, Slots, TickState, Watch, babble};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::{EpisodeRecord, NO_UNIT};
use soda_sim::Map;
use std::collections::BTreeMap;
use std::sync::Arc;

/// The decision in flight.
#[derive(Default)]
struct Decision {
    /// Its `MotorCommand::action`: `i + 4·j` for an option.
    label: u16,
    /// Where it started: x, y (m), θ (rad).
    start: [f64; 3],
    steps: u64,
    /// Steps on which its prototype j won.
    j_won: u64,
    sum_v: f64,
    sum_omega: f64,
    /// Steps of a pure A⁰ command (no forward or no turn): the HC phase or a turning TF.
    pure: u64,
}

/// What the diagnostics gather over the watched episodes.
#[derive(Default)]
struct Diag {
    watch: u32,
    /// Σ|Δf_w| and counts for turn and forward commands, w the winner before the step.
    dturn: (f64, u64),
    dfwd: (f64, u64),
    prev: Option<(u16, f32, f32, f32)>,
    grid: [[u64; 10]; 6],
    /// label → (decisions, steps)
    durations: BTreeMap<u16, (u64, u64)>,
    winners: BTreeMap<u16, u64>,
    stalls: u64,
    decision: Option<Decision>,
}

impl Watch for Diag {
    fn record(&mut self, r: &EpisodeRecord) {
        if r.episode >= self.watch {
            println!("episode {}: {} steps, {} decisions, outcome {}", r.episode, r.steps, r.decisions, r.outcome);
        }
    }

    fn tick(&mut self, t: &TickState<'_>) {
        let (agent, f, c, p) = (&t.agents[0], &t.features[0], &t.commands[0], &t.poses[0]);
        if agent.done() {
            return;
        }
        if let Some((w, fw, v, om)) = self.prev {
            let d = (f.activations[w as usize] - fw).abs() as f64;
            if v == 0.0 && om != 0.0 {
                self.dturn.0 += d;
                self.dturn.1 += 1;
            }
            if v != 0.0 && om == 0.0 {
                self.dfwd.0 += d;
                self.dfwd.1 += 1;
            }
        }
        let w = f.winner;
        self.prev = (w != NO_UNIT).then(|| (w, f.activations[w as usize], c.v, c.omega));
        if agent.episode() < self.watch {
            return;
        }
        self.grid[(p.y as usize).min(5)][(p.x as usize).min(9)] += 1;
        *self.winners.entry(f.winner).or_default() += 1;
        self.stalls += f.stall as u64;
        if c.new_decision != 0 {
            if let Some(d) = self.decision.take().filter(|d| d.steps >= 300) {
                let (l, n, p0) = (d.label, d.steps, d.start);
                println!(
                    "  long decision {l} (i {} j {}): {n} steps from ({:.2}, {:.2}, {:.0}°) to ({:.2}, {:.2}, {:.0}°); j won {}; mean |v| {:.3} |ω| {:.3}; pure A⁰ {}",
                    l % 4,
                    l / 4,
                    p0[0],
                    p0[1],
                    p0[2].to_degrees(),
                    p.x,
                    p.y,
                    p.theta.to_degrees(),
                    d.j_won,
                    d.sum_v / n as f64,
                    d.sum_omega / n as f64,
                    d.pure
                );
            }
            self.decision = Some(Decision { label: c.action, start: [p.x, p.y, p.theta], ..Decision::default() });
            self.durations.entry(c.action).or_default().0 += 1;
        }
        if let Some(d) = self.decision.as_mut() {
            self.durations.entry(d.label).or_default().1 += 1;
            d.steps += 1;
            d.j_won += (f.winner == d.label / 4) as u64;
            d.sum_v += c.v.abs() as f64;
            d.sum_omega += c.omega.abs() as f64;
            d.pure += (c.v == 0.0 || c.omega == 0.0) as u64;
        }
    }
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize, d: u64| a.get(i).map_or(d, |s| s.parse().expect("number"));
    let (babble_steps, max_units, seed, trial, episodes) =
        (num(0, 30_000), num(1, 35) as usize, num(2, 4), num(3, 0), num(4, 200) as u32);
    let kind: NavAgent = a.get(5).map_or("options", String::as_str).parse().expect("an agent");
    let map = Arc::new(Map::builtin("tmaze").unwrap());
    let sim = SimConfig::default();
    let mut cfg = AgentConfig::default();
    cfg.hc.max_steps = a.get(6).map(|s| s.parse().expect("number")).filter(|&m| m > 0);
    let gng_params = GngParams { max_units, ..GngParams::soda_laser() };
    let gng = babble(map.clone(), &sim, &cfg, gng_params, BabbleKind::Primitive, seed, 1_000, babble_steps).unwrap();
    let fm = FeatureMap::from_gng(&gng);
    println!("sigma {:.3}", fm.sigma());
    let slot = SlotSpec { trial, kind: AgentKind::Nav(kind), perception: PerceptionSlot::serve(fm) };
    let mut slots = Slots::new(map, &sim, &cfg, 0, seed, vec![slot], episodes).unwrap();
    let mut d = Diag { watch: episodes.saturating_sub(10), ..Diag::default() };
    slots.run(&mut d);
    let states = slots.agents()[0].nav_learner().map_or(0, |l| l.states());
    println!("units {}, nav states {states}", gng.units());
    println!("occupancy over the last 10 episodes (1 m cells, north up):");
    for row in d.grid.iter().rev() {
        println!("  {}", row.iter().map(|c| format!("{c:7}")).collect::<String>());
    }
    println!("stall steps {}", d.stalls);
    let (t, f) = (d.dturn, d.dfwd);
    println!(
        "mean |Δf_winner| per step: turning {:.4} ({} steps), straight {:.4} ({} steps)",
        t.0 / t.1 as f64,
        t.1,
        f.0 / f.1 as f64,
        f.1
    );
    let mut dur: Vec<_> = d.durations.into_iter().collect();
    dur.sort_by_key(|x| std::cmp::Reverse(x.1.1));
    println!("top labels by steps (label: decisions, steps):");
    for (l, (n, s)) in dur.iter().take(12) {
        println!("  {l:5} (i {} j {}): {n:6} {s:8}", l % 4, l / 4);
    }
    let mut w: Vec<_> = d.winners.into_iter().collect();
    w.sort_by_key(|x| std::cmp::Reverse(x.1));
    println!("top winners: {:?}", &w[..w.len().min(10)]);
}
