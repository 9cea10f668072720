//! Laser scans (on the T-maze, the hand-drawn ACES floor and the real building's grid `aces3`),
//! world steps, and one noise stage's 180 normal draws by our batched Box–Muller against
//! rand_distr's ziggurat (what a cheaper sampler would save). `cargo bench -p soda-sim`.

use criterion::{Criterion, criterion_group, criterion_main};
use soda_shared::config::SimConfig;
use soda_shared::msg::{BEAMS, MotorCommand, ResetKind, ScanFrame};
use soda_shared::seed::{Purpose, stream};
use soda_sim::laser::{Laser, LaserScratch};
use soda_sim::{Map, Pose2, World};
use std::hint::black_box;
use std::sync::Arc;

/// 64 free poses of the map, the same every run.
fn poses(map: &Map) -> Vec<Pose2> {
    let mut rng = stream(1, 0, Purpose::Experiment);
    (0..64).map(|_| map.random_free_pose(&mut rng, 0.2)).collect()
}

fn scans(c: &mut Criterion) {
    let cfg = SimConfig::default();
    let laser = Laser::new(&cfg.laser);
    // The T-maze and the hand-drawn floor (tens of walls), and the real building's SLAM grid
    // (thousands of short walls).
    for name in ["tmaze", "aces", "aces3"] {
        let map = Map::builtin(name).unwrap();
        let ps = poses(&map);
        let mut scratch = LaserScratch::new(&map);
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
                laser.add_noise(&out, &mut rng, &mut noisy);
                black_box(&noisy);
            })
        });
    }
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

/// One laser noise stage's draws: [`soda_sim::normal::fill`] (AVX2 where the CPU has it, as the
/// laser uses it), its portable path, and as many draws from rand_distr's `StandardNormal`.
fn normals(c: &mut Criterion) {
    use rand_distr::Distribution;
    let mut out = [0.0f64; BEAMS];
    let mut rng = stream(1, 0, Purpose::Experiment);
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
