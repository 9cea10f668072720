//! Laser scans (on the T-maze, the hand-drawn ACES floor, the real building's grid `aces3` and
//! `aces3-traced`, its walls traced within a cell), from scattered poses and along walks, world
//! steps, and one noise stage's 180 normal draws by our batched Box–Muller against rand_distr's
//! ziggurat (what a cheaper sampler would save). `cargo bench -p soda-sim`.

use criterion::{Criterion, criterion_group, criterion_main};
use soda_shared::config::SimConfig;
use soda_shared::msg::{BEAMS, MotorCommand, ResetKind, ScanFrame};
use soda_shared::seed::{Purpose, stream};
use soda_sim::laser::{Laser, LaserScratch, NoiseScratch};
use soda_sim::{Map, Pose2, World};
use std::hint::black_box;
use std::sync::Arc;

/// 64 free poses of the map, the same every run.
fn poses(map: &Map) -> Vec<Pose2> {
    let mut rng = stream(1, 0, Purpose::Experiment);
    (0..64).map(|_| map.random_free_pose(&mut rng, 0.2)).collect()
}

/// The T-maze and the hand-drawn floor (tens of walls), and the real building's SLAM grid
/// (thousands of short walls, or, traced within a cell, a third as many).
fn maps() -> Vec<(&'static str, Map)> {
    ["tmaze", "aces", "aces3", "aces3-traced"].map(|n| (n, Map::builtin(n).unwrap())).into()
}

fn scans(c: &mut Criterion) {
    let cfg = SimConfig::default();
    let laser = Laser::new(&cfg.laser);
    for (name, map) in maps() {
        let ps = poses(&map);
        let mut scratch = LaserScratch::new(&map);
        let mut noise = NoiseScratch::default();
        let mut out = [0.0; BEAMS];
        let mut i = 0;
        c.bench_function(&format!("scan_exact/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % ps.len();
                laser.cast(&map, black_box(ps[i]), &mut scratch, &mut out);
                black_box(&out);
            })
        });
        let mut rng = stream(1, 0, Purpose::Laser);
        let mut noisy = [0.0f32; BEAMS];
        c.bench_function(&format!("scan_noisy/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % ps.len();
                laser.cast(&map, black_box(ps[i]), &mut scratch, &mut out);
                laser.add_noise(&out, &mut rng, &mut noise, &mut noisy);
                black_box(&noisy);
            })
        });
        let walked = walks(&map);
        c.bench_function(&format!("scan_walk/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % walked.len();
                laser.cast(&map, black_box(walked[i]), &mut scratch, &mut out);
                black_box(&out);
            })
        });
    }
}

/// 40 walks of 50 ticks from free poses: 5 cm a tick, turning 0.1 rad a tick every other 10
/// ticks, turning on the spot where the way ahead is blocked. A robot's scans are this close.
fn walks(map: &Map) -> Vec<Pose2> {
    let mut rng = stream(1, 0, Purpose::Experiment);
    let mut out = Vec::new();
    for _ in 0..40 {
        let mut pose = map.random_free_pose(&mut rng, 0.2);
        for t in 0..50 {
            let turn = if (t / 10) % 2 == 0 { 0.0 } else { 0.1 };
            let next =
                Pose2::new(pose.x + 0.05 * pose.theta.cos(), pose.y + 0.05 * pose.theta.sin(), pose.theta + turn);
            pose = if map.is_free(next.x, next.y, 0.2) { next } else { Pose2::new(pose.x, pose.y, pose.theta + 0.3) };
            out.push(pose);
        }
    }
    out
}

fn step(c: &mut Criterion) {
    let map = Arc::new(Map::builtin("tmaze").unwrap());
    let trials: Vec<u64> = (0..64).collect();
    let mut w = World::new(map, &SimConfig::default(), 1, 1, &trials).unwrap();
    let mut s = vec![ScanFrame::default(); 64];
    w.observe(&mut s);
    let mut t = 0u64;
    // Mostly driving and turning, with a random reset every 200 ticks per slot.
    let mut cmds = vec![MotorCommand::default(); 64];
    c.bench_function("world_step/tmaze/64_slots", |b| {
        b.iter(|| {
            t += 1;
            for (k, m) in cmds.iter_mut().enumerate() {
                let phase = (t + k as u64 * 3) % 200;
                *m = match phase {
                    0 => MotorCommand { reset: ResetKind::RandomFree as u8, ..MotorCommand::default() },
                    1..=20 => MotorCommand { omega: 0.35, ..MotorCommand::default() },
                    _ => MotorCommand { v: 0.25, ..MotorCommand::default() },
                };
            }
            w.step(&cmds, &mut s);
            black_box(&s);
        })
    });
}

/// One laser noise stage's draws: [`soda_sim::normal::approx`] (what a rounding stage takes
/// first), the exact [`soda_sim::normal::fill`] (AVX2 where the CPU has it) and its portable
/// path, and as many draws from rand_distr's `StandardNormal`.
fn normals(c: &mut Criterion) {
    use rand_distr::Distribution;
    let mut out = [0.0f64; BEAMS];
    let mut rng = stream(1, 0, Purpose::Experiment);
    let mut approx = [0.0f32; BEAMS];
    c.bench_function("normal_180/approx", |b| {
        b.iter(|| {
            soda_sim::normal::approx(&soda_sim::normal::draw_words(&mut rng), &mut approx);
            black_box(&approx);
        })
    });
    c.bench_function("normal_180/words", |b| b.iter(|| black_box(soda_sim::normal::draw_words(&mut rng))));
    let words = soda_sim::normal::draw_words(&mut rng);
    c.bench_function("normal_180/approx_only", |b| {
        b.iter(|| {
            soda_sim::normal::approx(black_box(&words), &mut approx);
            black_box(&approx);
        })
    });
    let mut drawn = [0u64; soda_sim::normal::WORDS];
    c.bench_function("normal_180/draw_approx", |b| {
        b.iter(|| {
            soda_sim::normal::draw_approx(&mut rng, &mut drawn, &mut approx);
            black_box(&approx);
        })
    });
    c.bench_function("normal_180/box_muller", |b| {
        b.iter(|| {
            soda_sim::normal::fill(&mut rng, &mut out);
            black_box(&out);
        })
    });
    c.bench_function("normal_180/box_muller_portable", |b| {
        b.iter(|| {
            soda_sim::normal::fill_portable(&mut rng, &mut out);
            black_box(&out);
        })
    });
    c.bench_function("normal_180/ziggurat", |b| {
        b.iter(|| {
            for o in out.iter_mut() {
                *o = rand_distr::StandardNormal.sample(&mut rng);
            }
            black_box(&out);
        })
    });
}

criterion_group!(benches, scans, step, normals);
criterion_main!(benches);
