//! A whole in-process trial-step (scan, features, agent) per agent kind on the T-maze: 64
//! slots of one kind serving a 100-unit network, in one thread (S 64 × P 1) and in two
//! (S 64 × P 2, one world per thread, as `soda bench`'s in-process runner). One iteration is
//! one tick of every slot; the throughput is in trial-steps. `cargo bench -p soda-runner
//! --bench trial_step`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use soda_agent::AgentKind;
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_runner::{SlotSpec, Slots, TickState, Watch};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_sim::Map;
use std::sync::Arc;
use std::time::{Duration, Instant};

const SLOTS: u64 = 64;

/// Ends the run after `left` ticks.
struct Ticks {
    left: u64,
}

impl Watch for Ticks {
    fn tick(&mut self, _: &TickState<'_>) {
        self.left = self.left.saturating_sub(1);
    }
    fn go_on(&self) -> bool {
        self.left > 0
    }
}

/// A network of 100 units babbled on `map` (λ small so it gets there in a short walk).
fn network(map: &Arc<Map>) -> FeatureMap {
    let gng = GngParams { lambda: 50, max_units: 100, ..GngParams::soda_laser() };
    let (sim, agent) = (SimConfig::default(), AgentConfig::default());
    let g = soda_runner::babble(map.clone(), &sim, &agent, gng, soda_agent::BabbleKind::Primitive, 1, 0, 10_000)
        .expect("babble");
    assert_eq!(g.units(), 100);
    FeatureMap::from_gng(&g)
}

/// One world of 64 slots of `kind`, trials `first..first + 64`.
fn world(map: &Arc<Map>, features: &FeatureMap, kind: NavAgent, first: u64) -> Slots {
    let slots = (first..first + SLOTS)
        .map(|t| SlotSpec { trial: t, kind: AgentKind::Nav(kind), perception: PerceptionSlot::serve(features.clone()) })
        .collect();
    Slots::new(map.clone(), &SimConfig::default(), &AgentConfig::default(), 1, 1, slots, 1000).expect("slots")
}

fn bench(c: &mut Criterion) {
    let map = Arc::new(Map::open("tmaze").unwrap());
    let features = network(&map);
    let mut g = c.benchmark_group("trial_step");
    for kind in NavAgent::ALL {
        for pipelines in [1u64, 2] {
            g.throughput(Throughput::Elements(SLOTS * pipelines));
            g.bench_function(format!("{}/tmaze/S64xP{pipelines}", kind.name()), |b| {
                b.iter_custom(|ticks| {
                    let mut worlds: Vec<Slots> =
                        (0..pipelines).map(|p| world(&map, &features, kind, p * SLOTS)).collect();
                    let t0 = Instant::now();
                    std::thread::scope(|s| {
                        for w in &mut worlds {
                            s.spawn(move || w.run(&mut Ticks { left: ticks }));
                        }
                    });
                    t0.elapsed()
                })
            });
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(Duration::from_secs(4)).sample_size(20);
    targets = bench
}
criterion_main!(benches);
