//! FeatureMap::compute (one input, and two sharing the network), the pair's distances on each
//! code path this CPU has, and one online GNG step, at the paper's scale: 100 units of 180 beams.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use soda_perception::{FeatureMap, Gng, PerceptionSlot, kernel};
use soda_shared::config::GngParams;
use soda_shared::msg::{BEAMS, FeatureFrame, ScanFrame};
use soda_shared::seed::SodaRng;
use std::hint::black_box;

/// Scan-like vectors: a smooth range profile with noise, 0.1–8 m.
fn scans(n: usize, seed: u64) -> Vec<Vec<f32>> {
    let mut rng = SodaRng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let (a, b) = (rng.random_range(0.5f32..4.0), rng.random_range(0.0f32..std::f32::consts::TAU));
            (0..BEAMS)
                .map(|k| (a + 2.0 * ((k as f32) * 0.035 + b).sin() + rng.random_range(-0.05f32..0.05)).clamp(0.1, 8.0))
                .collect()
        })
        .collect()
}

/// A network grown to exactly 100 units (λ small so it gets there quickly).
fn network() -> Gng {
    let mut g = Gng::new(GngParams { lambda: 20, max_units: 100, ..GngParams::soda_laser() }, BEAMS);
    for s in scans(4000, 1).iter().cycle().take(6000) {
        g.train_one(s);
    }
    assert_eq!(g.units(), 100);
    g
}

/// The prototypes of `map`, row-major.
fn g_prototypes(map: &FeatureMap) -> Vec<f32> {
    (0..map.units()).flat_map(|i| map.prototype(i).to_vec()).collect()
}

fn bench(c: &mut Criterion) {
    let g = network();
    let map = FeatureMap::from_gng(&g);
    let inputs = scans(64, 2);
    let mut out = FeatureFrame::default();
    let mut i = 0;
    c.bench_function("feature_map_compute_100x180", |b| {
        b.iter(|| {
            i = (i + 1) % inputs.len();
            map.compute(black_box(&inputs[i]), &mut out);
            black_box(out.winner)
        })
    });
    let mut two = [FeatureFrame::default(); 2];
    let mut pair = c.benchmark_group("feature_map_compute_pair_100x180");
    pair.throughput(Throughput::Elements(2));
    let mut j = 0;
    pair.bench_function("two_inputs", |b| {
        b.iter(|| {
            j = (j + 2) % inputs.len();
            let [o0, o1] = &mut two;
            map.compute_pair(black_box([&inputs[j], &inputs[j + 1]]), [o0, o1]);
            black_box(two[1].winner)
        })
    });
    pair.finish();
    // The pair's squared distances alone, on each path (the same bits on all).
    let protos = g_prototypes(&map);
    let mut paths = c.benchmark_group("sq_dists_pair_100x180");
    paths.throughput(Throughput::Elements(2));
    let (mut d0, mut d1) = (vec![0.0f32; map.units()], vec![0.0f32; map.units()]);
    for path in kernel::Isa::ALL.into_iter().filter(|p| p.available()) {
        paths.bench_function(format!("{path:?}"), |b| {
            b.iter(|| {
                j = (j + 2) % inputs.len();
                kernel::sq_dists_pair_on(
                    path,
                    &protos,
                    BEAMS,
                    black_box([&inputs[j], &inputs[j + 1]]),
                    [&mut d0, &mut d1],
                );
                black_box(d1[0])
            })
        });
    }
    paths.finish();
    // Top-N alone, on the squared distances of the same inputs to the same network.
    let dists: Vec<Vec<f32>> = inputs
        .iter()
        .map(|y| {
            let mut d = vec![0.0; map.units()];
            soda_perception::kernel::sq_dists(&g_prototypes(&map), BEAMS, y, &mut d);
            d
        })
        .collect();
    let mut best = [0u16; soda_shared::msg::MAX_TOP_N];
    let mut top = c.benchmark_group("top_n_100");
    for (name, f) in [
        ("dispatched", soda_perception::rank::top_n as fn(&[f32], &mut [u16; soda_shared::msg::MAX_TOP_N]) -> usize),
        ("portable", soda_perception::rank::top_n_portable),
    ] {
        let mut k = 0;
        top.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % dists.len();
                black_box(f(black_box(&dists[k]), &mut best))
            })
        });
    }
    top.finish();
    let mut g = g;
    c.bench_function("gng_train_one_100x180", |b| {
        b.iter(|| {
            i = (i + 1) % inputs.len();
            g.train_one(black_box(&inputs[i]));
        })
    });
    assert_eq!(g.units(), 100);
    // A babbling slot: train on the scan, then features from the live network (σ recomputed).
    let mut slot = PerceptionSlot::Train { gng: g };
    let frames: Vec<ScanFrame> = inputs
        .iter()
        .map(|r| {
            let mut s = ScanFrame::default();
            s.ranges.copy_from_slice(r);
            s
        })
        .collect();
    c.bench_function("perception_slot_train_process_100x180", |b| {
        b.iter(|| {
            i = (i + 1) % frames.len();
            slot.process(black_box(&frames[i]), &mut out);
            black_box(out.winner)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
