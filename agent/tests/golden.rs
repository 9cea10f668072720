//! The bit contract: every kind of agent, driven over the same synthetic frames, gives the
//! same commands, records and navigation Q table as the code this hash was recorded from.
//! A refactor must leave it unchanged; a deliberate change of behaviour records a new one.
//!
//! `SODA_GOLDEN_DUMP=path cargo test -p soda-agent --test golden` writes every hashed line,
//! to find where two versions part.

use soda_agent::{AgentKind, BabbleKind, HcExperiment, SlotAgent, TfExperiment};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, BabbleConfig, SimConfig};
use soda_shared::msg::{EpisodeRecord, FeatureFrame, MAX_TOP_N, MotorCommand, NO_UNIT, PoseFrame};
use std::fmt::Write as _;

/// FNV-1a, 64 bits: stable across platforms and Rust versions.
fn fnv(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

/// xorshift64*: the frames' own noise, independent of the agent's rng.
fn noise(s: &mut u64) -> u64 {
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    s.wrapping_mul(0x2545_f491_4f6c_dd1d)
}

/// Frame `t`: a bump of activation moving over 12 units (winners change every few frames)
/// with noise; now and then a stall, the goal, no network (no winner) or fewer units.
fn frame(t: u64, s: &mut u64) -> FeatureFrame {
    let r = noise(s);
    let units = match r % 29 {
        0 => 0,
        1..=3 => 9,
        _ => 12,
    };
    let mut f = FeatureFrame { tick: t, run_id: 5, slot: 1, units, ..Default::default() };
    // Alternately drifting and holding still for 20 frames (where HC's Eq. 4 can fire).
    let held = if (t / 120).is_multiple_of(2) { t } else { t / 20 * 20 };
    let c = (held as f32 * 0.04).sin() * 6.0 + 5.5;
    for i in 0..units as usize {
        let jitter = ((r >> (i * 4)) & 15) as f32 / 10_000.0;
        f.activations[i] = (-((i as f32 - c) / 2.5).powi(2)).exp() + jitter;
    }
    let mut idx: Vec<u16> = (0..units).collect();
    idx.sort_by(|&a, &b| f.activations[b as usize].total_cmp(&f.activations[a as usize]).then(a.cmp(&b)));
    let n = idx.len().min(MAX_TOP_N);
    f.top_n[..n].copy_from_slice(&idx[..n]);
    f.top_n_len = n as u8;
    f.winner = idx.first().copied().unwrap_or(NO_UNIT);
    f.stall = ((r >> 50).is_multiple_of(11) && !t.is_multiple_of(3)) as u8;
    f.in_goal = (r >> 40).is_multiple_of(97) as u8;
    f.compass = ((t / 40) % 8) as u8;
    f.tile.present = !(r >> 56).is_multiple_of(4) as u8;
    f.tile.x = ((t / 30) % 5) as u16;
    f.tile.y = ((r >> 33) % 3) as u16;
    f
}

fn configs() -> [AgentConfig; 2] {
    let mut a = AgentConfig::default();
    a.nav.timeout = 80;
    let mut b = AgentConfig::default();
    b.nav.timeout = 25;
    b.nav.use_tile = true;
    b.tf.stall_terminates = false;
    b.hc.c_w = 3;
    b.hc.max_steps = Some(5);
    b.hc.macro_min_gain = 0.01;
    b.babble = BabbleConfig { min_hold: 2, max_hold: 6, ..Default::default() };
    [a, b]
}

fn kinds() -> Vec<AgentKind> {
    let tf = |place, learned, progress| AgentKind::Tf(TfExperiment { place, learned, progress });
    let hc = |feature, learned, top_n| AgentKind::Hc(HcExperiment { feature, learned, top_n });
    let mut kinds = NavAgent::ALL.map(AgentKind::Nav).to_vec();
    kinds.extend([AgentKind::Babble(BabbleKind::Primitive), AgentKind::Babble(BabbleKind::TfOptions)]);
    kinds.extend([tf([0.5, 1.5, 0.25], true, 0), tf([2.0, 1.0, -1.0], true, 2), tf([0.5, 1.5, 0.25], false, 1)]);
    kinds.extend([hc(4, true, 4), hc(10, true, 2), hc(4, false, 4), hc(11, false, 3)]);
    kinds
}

fn record_line(r: &EpisodeRecord) -> String {
    let p = r.end_pose.map(f32::to_bits);
    format!(
        "rec {} {} {} {} {} {} {} {:x} {} {:?} {:x} {}",
        r.run_id,
        r.trial,
        r.episode,
        r.slot,
        r.pipeline,
        r.steps,
        r.decisions,
        r.ret.to_bits(),
        r.end_tick,
        p,
        r.max_feature.to_bits(),
        r.outcome
    )
}

/// Every command, record and the final navigation Q table of each (config, kind, seed).
fn lines() -> Vec<String> {
    let sim = SimConfig::default();
    let mut out = vec![];
    for (c, cfg) in configs().iter().enumerate() {
        for (k, kind) in kinds().into_iter().enumerate() {
            // Seed 1 finishes its trial (then halts); seed 2 runs on to the last frame.
            for (seed, episodes) in [(1u64, 30), (2, 5000)] {
                out.push(format!("run {c} {k} {seed}"));
                let mut a = SlotAgent::new(kind, cfg, &sim, seed, 3, episodes);
                let mut s = 0x9e37_79b9_7f4a_7c15 ^ seed;
                let mut cmd = MotorCommand::default();
                for t in 0..3000u64 {
                    let f = frame(t, &mut s);
                    let pose =
                        PoseFrame { x: t as f64 * 0.01, y: 1.0, theta: -(t as f64) * 0.003, ..Default::default() };
                    let rec = a.act(&f, &pose, &mut cmd);
                    let mut l = String::new();
                    let rp = cmd.reset_pose.map(f32::to_bits);
                    write!(
                        l,
                        "{t} {} {} {} {} {:x} {:x} {} {} {} {:?}",
                        cmd.run_id,
                        cmd.tick,
                        cmd.slot,
                        cmd.episode,
                        cmd.v.to_bits(),
                        cmd.omega.to_bits(),
                        cmd.action,
                        cmd.reset,
                        cmd.new_decision,
                        rp
                    )
                    .unwrap();
                    out.push(l);
                    if let Some(r) = rec {
                        out.push(record_line(&r));
                    }
                }
                out.push(format!("end {} {} {}", a.done(), a.episode(), a.trial()));
                if let Some(l) = a.nav_learner() {
                    let mut q: Vec<_> =
                        l.table().map(|(k, row)| (*k, row.iter().map(|v| v.to_bits()).collect::<Vec<_>>())).collect();
                    q.sort();
                    out.push(format!("steps {} states {}", l.steps(), l.states()));
                    out.extend(q.iter().map(|(k, row)| format!("q {k:?} {row:x?}")));
                }
            }
        }
    }
    out
}

#[test]
fn every_kind_gives_the_recorded_bits() {
    let lines = lines();
    if let Some(path) = std::env::var_os("SODA_GOLDEN_DUMP") {
        std::fs::write(path, lines.join("\n") + "\n").unwrap();
    }
    let h = lines.iter().fold(0xcbf2_9ce4_8422_2325, |h, l| fnv(fnv(h, l.as_bytes()), b"\n"));
    assert_eq!(h, 0x72c5_7239_300b_985d, "the agents' bits changed: {h:#018x}");
}
