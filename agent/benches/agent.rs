//! The agent's per-tick cost: one Sarsa(λ) update, and `SlotAgent::act` for each kind of
//! navigation agent on a fixed cycle of synthetic feature frames (100 units, Top-8).

use criterion::{Criterion, criterion_group, criterion_main};
use soda_agent::sarsa::Sarsa;
use soda_agent::{AgentKind, SlotAgent};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, SarsaParams, SimConfig};
use soda_shared::msg::{FeatureFrame, MotorCommand, PoseFrame};
use soda_shared::seed::{Purpose, stream};
use std::hint::black_box;

/// 500 frames whose activations drift smoothly, so winners change every few frames.
fn frames() -> Vec<FeatureFrame> {
    (0..500u64)
        .map(|t| {
            let mut f =
                FeatureFrame { tick: t, units: 100, top_n_len: 8, compass: (t / 60 % 8) as u8, ..Default::default() };
            let c = (t as f32 * 0.05).sin() * 45.0 + 50.0;
            for i in 0..100 {
                f.activations[i] = (-((i as f32 - c) / 6.0).powi(2)).exp();
            }
            let mut idx: Vec<u16> = (0..100).collect();
            idx.sort_by(|&a, &b| f.activations[b as usize].total_cmp(&f.activations[a as usize]));
            f.top_n.copy_from_slice(&idx[..8]);
            f.winner = idx[0];
            f
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut rng = stream(1, 0, Purpose::Agent);
    let mut l: Sarsa<[u16; 3]> = Sarsa::new(SarsaParams::trajectory_following(), 3);
    l.begin([0, 1, 2], &mut rng);
    let mut s = 0u16;
    c.bench_function("sarsa_update_top3", |b| {
        b.iter(|| {
            s = (s + 1) % 300;
            black_box(l.update(0.5, 1, [s / 100, s % 7, s % 11], &mut rng))
        })
    });

    let fs = frames();
    let sim = SimConfig::default();
    let mut cfg = AgentConfig::default();
    cfg.nav.timeout = u64::MAX / 2;
    for (name, kind) in [
        ("act_primitive", AgentKind::Nav(NavAgent::Primitive)),
        ("act_macros", AgentKind::Nav(NavAgent::Macros)),
        ("act_options", AgentKind::Nav(NavAgent::Options)),
    ] {
        let mut a = SlotAgent::new(kind, &cfg, &sim, 1, 0, 1);
        let pose = PoseFrame::default();
        let mut cmd = MotorCommand::default();
        // Warm the tables so the timed loop measures steady-state ticks.
        for f in fs.iter().cycle().take(20_000) {
            a.act(f, &pose, &mut cmd);
        }
        let mut i = 0;
        c.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % fs.len();
                black_box(a.act(&fs[i], &pose, &mut cmd));
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
