//! Diagnostics for one navigation trial on the T-maze: where the robot spends its steps and
//! how long its decisions run, over the last episodes.
//!
//! `cargo run -p soda-agent --example nav_diag -- [babble_steps] [max_units] [seed] [trial] [episodes] [agent] [hc_max_steps]`

use soda_runner::babble;
use soda_agent::{AgentKind, BabbleKind, SlotAgent};
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::{FeatureFrame, MotorCommand, PoseFrame, ScanFrame};
use soda_sim::{Map, World};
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

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize, d: u64| a.get(i).map_or(d, |s| s.parse().expect("number"));
    let (babble_steps, max_units, seed, trial, episodes) = (num(0, 30_000), num(1, 35) as usize, num(2, 4), num(3, 0), num(4, 200) as u32);
    let kind = match a.get(5).map_or("options", String::as_str) {
        "macros" => AgentKind::Macros,
        "primitive" => AgentKind::Primitive,
        _ => AgentKind::Options,
    };
    let map = Arc::new(Map::builtin("tmaze").unwrap());
    let sim = SimConfig::default();
    let mut cfg = AgentConfig::default();
    cfg.hc.max_steps = a.get(6).map(|s| s.parse().expect("number")).filter(|&m| m > 0);
    let gng = babble(map.clone(), &sim, &cfg, GngParams { max_units, ..GngParams::soda_laser() }, BabbleKind::Primitive, seed, 1_000, babble_steps).unwrap();
    let fm = FeatureMap::from_gng(&gng);
    println!("sigma {:.3}", fm.sigma());
    let mut perception = PerceptionSlot::serve(fm);
    // Σ|Δf_w| and counts for turn and forward commands, w the winner before the step.
    let mut dturn = (0.0f64, 0u64);
    let mut dfwd = (0.0f64, 0u64);
    let mut prev: Option<(u16, f32, f32, f32)> = None;
    let mut world = World::new(map, &sim, 0, seed, &[trial]).unwrap();
    let mut agent = SlotAgent::new(kind, &cfg, &sim, seed, trial, episodes);
    let (mut scans, mut feats, mut cmds, mut poses) =
        (vec![ScanFrame::default()], vec![FeatureFrame::default()], vec![MotorCommand::default()], vec![PoseFrame::default()]);
    world.observe(&mut scans);
    world.write_poses(&mut poses);
    let watch = episodes.saturating_sub(10);
    let mut grid = [[0u64; 10]; 6];
    let mut durations: BTreeMap<u16, (u64, u64)> = BTreeMap::new(); // label → (decisions, steps)
    let mut winners: BTreeMap<u16, u64> = BTreeMap::new();
    let mut stalls = 0u64;
    let mut decision: Option<Decision> = None;
    loop {
        perception.process(&scans[0], &mut feats[0]);
        if let Some(r) = agent.act(&feats[0], &poses[0], &mut cmds[0]) {
            if r.episode >= watch {
                println!("episode {}: {} steps, {} decisions, outcome {}", r.episode, r.steps, r.decisions, r.outcome);
            }
        }
        if agent.done() {
            break;
        }
        if let Some((w, fw, v, om)) = prev {
            let d = (feats[0].activations[w as usize] - fw).abs() as f64;
            if v == 0.0 && om != 0.0 { dturn.0 += d; dturn.1 += 1; }
            if v != 0.0 && om == 0.0 { dfwd.0 += d; dfwd.1 += 1; }
        }
        let w = feats[0].winner;
        prev = (w != soda_shared::msg::NO_UNIT).then(|| (w, feats[0].activations[w as usize], cmds[0].v, cmds[0].omega));
        if agent.episode() >= watch {
            let p = &poses[0];
            grid[(p.y as usize).min(5)][(p.x as usize).min(9)] += 1;
            *winners.entry(feats[0].winner).or_default() += 1;
            stalls += feats[0].stall as u64;
            if cmds[0].new_decision != 0 {
                if let Some(d) = decision.take().filter(|d| d.steps >= 300) {
                    let (l, n, p0) = (d.label, d.steps, d.start);
                    println!(
                        "  long decision {l} (i {} j {}): {n} steps from ({:.2}, {:.2}, {:.0}°) to ({:.2}, {:.2}, {:.0}°); j won {}; mean |v| {:.3} |ω| {:.3}; pure A⁰ {}",
                        l % 4, l / 4, p0[0], p0[1], p0[2].to_degrees(), poses[0].x, poses[0].y, poses[0].theta.to_degrees(),
                        d.j_won, d.sum_v / n as f64, d.sum_omega / n as f64, d.pure
                    );
                }
                decision = Some(Decision { label: cmds[0].action, start: [poses[0].x, poses[0].y, poses[0].theta], ..Decision::default() });
                durations.entry(cmds[0].action).or_default().0 += 1;
            }
            if let Some(d) = decision.as_mut() {
                durations.entry(d.label).or_default().1 += 1;
                d.steps += 1;
                d.j_won += (feats[0].winner == d.label / 4) as u64;
                d.sum_v += cmds[0].v.abs() as f64;
                d.sum_omega += cmds[0].omega.abs() as f64;
                d.pure += (cmds[0].v == 0.0 || cmds[0].omega == 0.0) as u64;
            }
        }
        world.step(&cmds, &mut scans);
        world.write_poses(&mut poses);
    }
    println!("units {}, nav states {}", gng.units(), agent.nav_learner().map_or(0, |l| l.states()));
    println!("occupancy over the last 10 episodes (1 m cells, north up):");
    for row in grid.iter().rev() {
        println!("  {}", row.iter().map(|c| format!("{c:7}")).collect::<String>());
    }
    println!("stall steps {stalls}");
    println!("mean |Δf_winner| per step: turning {:.4} ({} steps), straight {:.4} ({} steps)", dturn.0 / dturn.1 as f64, dturn.1, dfwd.0 / dfwd.1 as f64, dfwd.1);
    let mut d: Vec<_> = durations.into_iter().collect();
    d.sort_by_key(|x| std::cmp::Reverse(x.1.1));
    println!("top labels by steps (label: decisions, steps):");
    for (l, (n, s)) in d.iter().take(12) {
        println!("  {l:5} (i {} j {}): {n:6} {s:8}", l % 4, l / 4);
    }
    let mut w: Vec<_> = winners.into_iter().collect();
    w.sort_by_key(|x| std::cmp::Reverse(x.1));
    println!("top winners: {:?}", &w[..w.len().min(10)]);
}
