//! Short versions of the TF (§4.2) and HC (§4.3) experiments on the T-maze: a GNG babbled
//! in-process, then learned options against the macros. Prints mean steps per block of
//! episodes (TF: and the spread of end points; HC: and the mean maximum feature).
//!
//! `cargo run -p soda-runner --example option_experiments -- [episodes] [babble_steps] [seed]`
//! (defaults 400, 30000, 1).

use soda_agent::{AgentKind, BabbleKind, HcExperiment, TfExperiment};
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_runner::{SlotSpec, babble, run};
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::{EpisodeRecord, FeatureFrame, ScanFrame};
use soda_sim::{Map, World};
use std::sync::Arc;

fn blocks(recs: &[EpisodeRecord], block: usize, f: impl Fn(&[EpisodeRecord]) -> String) -> String {
    recs.chunks(block).map(f).collect::<Vec<_>>().join(" | ")
}

fn spread(r: &[EpisodeRecord]) -> f64 {
    // Mean distance between end points (the paper's "average inter-point distance").
    let (mut s, mut n) = (0.0, 0);
    for i in 0..r.len() {
        for j in i + 1..r.len() {
            let (a, b) = (r[i].end_pose, r[j].end_pose);
            s += ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt() as f64;
            n += 1;
        }
    }
    if n == 0 { 0.0 } else { s / n as f64 }
}

fn main() {
    let args: Vec<u64> = std::env::args().skip(1).map(|a| a.parse().expect("numeric arguments")).collect();
    let episodes = *args.first().unwrap_or(&400) as u32;
    let babble_steps = *args.get(1).unwrap_or(&30_000);
    let seed = *args.get(2).unwrap_or(&1);
    let map = Arc::new(Map::builtin("tmaze").expect("built-in T-maze"));
    let sim = SimConfig::default();
    let cfg = AgentConfig::default();
    let gng =
        babble(map.clone(), &sim, &cfg, GngParams::soda_laser(), BabbleKind::Primitive, seed, 1_000, babble_steps)
            .expect("babble");
    let features = FeatureMap::from_gng(&gng);
    println!("GNG: {} units after {babble_steps} babbling steps", gng.units());
    let block = (episodes as usize / 5).max(1);

    for (name, pose) in map.places.iter() {
        let place = [pose.x as f32, pose.y as f32, pose.theta as f32];
        for learned in [false, true] {
            let kind = AgentKind::Tf(TfExperiment { place, learned, progress: 0 });
            let mut recs = vec![];
            let slots = vec![SlotSpec { trial: 0, kind, perception: PerceptionSlot::serve(features.clone()) }];
            run(map.clone(), &sim, &cfg, 0, seed, slots, episodes, |r| recs.push(*r)).expect("run");
            let line = blocks(&recs, block, |b| {
                format!("{:6.1} st {:4.2} m", b.iter().map(|r| r.steps as f64).sum::<f64>() / b.len() as f64, spread(b))
            });
            println!("TF {name:<13} {:<7}: {line}", if learned { "learned" } else { "macro" });
        }
    }

    // Three features that win at the TF places (the paper's were hand-picked from Fig. 2).
    let mut world = World::new(map.clone(), &sim, 0, seed, &[0]).expect("world");
    let mut scan = [ScanFrame::default()];
    let mut frame = FeatureFrame::default();
    world.observe(&mut scan);
    features.compute(&scan[0].ranges, &mut frame);
    let mut picked = vec![frame.winner];
    for pose in map.places.values() {
        let mut c =
            [soda_shared::msg::MotorCommand { reset: soda_shared::msg::ResetKind::Pose as u8, ..Default::default() }];
        c[0].reset_pose = [pose.x as f32, pose.y as f32, pose.theta as f32];
        world.step(&c, &mut scan);
        features.compute(&scan[0].ranges, &mut frame);
        if !picked.contains(&frame.winner) {
            picked.push(frame.winner);
        }
    }
    picked.truncate(3);
    for feature in picked {
        for learned in [false, true] {
            let kind = AgentKind::Hc(HcExperiment { feature, learned, top_n: 4 });
            let mut recs = vec![];
            let slots = vec![SlotSpec { trial: 0, kind, perception: PerceptionSlot::serve(features.clone()) }];
            run(map.clone(), &sim, &cfg, 0, seed, slots, episodes, |r| recs.push(*r)).expect("run");
            let line = blocks(&recs, block, |b| {
                let n = b.len() as f64;
                format!(
                    "{:6.1} st max f {:.3}",
                    b.iter().map(|r| r.steps as f64).sum::<f64>() / n,
                    b.iter().map(|r| r.max_feature as f64).sum::<f64>() / n
                )
            });
            println!("HC feature {feature:<3} {:<7}: {line}", if learned { "learned" } else { "macro" });
        }
    }
}
