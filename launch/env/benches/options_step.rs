//! The vector form of the environment at N = 64 on the T-maze, serving a 100-unit network:
//! one iteration is one `OptionsEnv::step` of every robot (64 high-level actions, each run to
//! its end, autoreset on). Criterion's throughput is in high-level actions; the primitive
//! steps a second are printed after each group. `cargo bench -p soda-env --bench options_step`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use soda_env::{EnvConfig, OptionsEnv};
use soda_perception::FeatureMap;
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_sim::Map;
use std::sync::Arc;
use std::time::{Duration, Instant};

const ROBOTS: usize = 64;

/// A network of 100 units babbled on `map` (λ small so it gets there in a short walk), as
/// the runner's `trial_step` bench serves.
fn network(map: &Arc<Map>) -> FeatureMap {
    let gng = GngParams { lambda: 50, max_units: 100, ..GngParams::soda_laser() };
    let (sim, agent) = (SimConfig::default(), AgentConfig::default());
    let g = soda_runner::babble(map.clone(), &sim, &agent, gng, soda_agent::BabbleKind::Primitive, 1, 0, 10_000)
        .expect("babble");
    FeatureMap::from_gng(&g)
}

fn bench(c: &mut Criterion) {
    let map = Arc::new(Map::open("tmaze").unwrap());
    let features = network(&map);
    let mut g = c.benchmark_group("options_step");
    g.throughput(Throughput::Elements(ROBOTS as u64));
    for kind in [NavAgent::Options, NavAgent::Macros] {
        let cfg = EnvConfig { options: kind, autoreset: true, ..EnvConfig::default() };
        let mut env = OptionsEnv::new(map.clone(), features.clone(), ROBOTS, cfg).expect("env");
        env.reset(1).expect("reset");
        // A fixed cycle of choices, different across robots, so the options meet many states.
        let (mut t, mut actions) = (0usize, vec![0usize; ROBOTS]);
        let (mut primitive, mut options, mut spent) = (0u64, 0u64, Duration::ZERO);
        g.bench_function(format!("{}/tmaze/N{ROBOTS}", kind.name()), |b| {
            b.iter_custom(|iters| {
                let t0 = Instant::now();
                for _ in 0..iters {
                    for (i, a) in actions.iter_mut().enumerate() {
                        *a = (t / 3 + i) % 4;
                    }
                    env.step(&actions).expect("step");
                    t += 1;
                    primitive += (0..ROBOTS).map(|i| u64::from(env.outcome(i).steps)).sum::<u64>();
                }
                let dt = t0.elapsed();
                options += iters * ROBOTS as u64;
                spent += dt;
                dt
            })
        });
        let s = spent.as_secs_f64();
        println!(
            "{}: {:.0} options/s, {:.0} primitive steps/s ({:.1} steps per option) over {s:.1} s",
            kind.name(),
            options as f64 / s,
            primitive as f64 / s,
            primitive as f64 / options as f64
        );
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(Duration::from_secs(4)).sample_size(20);
    targets = bench
}
criterion_main!(benches);
