//! A fixed amount of in-process work for instruction-count profiles (not a timing bench):
//! 64 slots of one agent kind on one map, each trial one episode of `ticks` steps, serving a
//! 100-unit network babbled on that map first. The same arguments give the same work, so
//! callgrind's counts compare across versions.
//!
//! ```text
//! cargo bench -p soda-runner --bench profile_step --no-run
//! valgrind --tool=callgrind --toggle-collect='*measured*' \
//!     target/release/deps/profile_step-* primitive tmaze 300
//! ```
//!
//! Arguments: `primitive | macros | options`, a map (`tmaze`, `aces3`, ...), ticks (300).
//! Run through `cargo bench`, it does one tmaze run of each kind and prints the trial-steps.

use soda_agent::AgentKind;
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_runner::{Records, SlotSpec, Slots};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use std::sync::Arc;

const SLOTS: u64 = 64;

fn configs(map: &str) -> (SimConfig, AgentConfig) {
    if map.starts_with("aces") { (SimConfig::aces(), AgentConfig::aces()) } else { Default::default() }
}

/// A network of 100 units babbled on `map` (λ small so it gets there in a short walk).
fn network(map: &Arc<soda_sim::Map>, sim: &SimConfig, agent: &AgentConfig) -> FeatureMap {
    let gng = GngParams { lambda: 50, max_units: 100, ..GngParams::soda_laser() };
    let g = soda_runner::babble(map.clone(), sim, agent, gng, soda_agent::BabbleKind::Primitive, 1, 0, 10_000)
        .expect("babble");
    FeatureMap::from_gng(&g)
}

fn run(kind: NavAgent, map_name: &str, ticks: u64) -> u64 {
    let map = Arc::new(soda_sim::Map::open(map_name).expect("map"));
    let (sim, mut agent) = configs(map_name);
    let features = network(&map, &sim, &agent);
    agent.nav.timeout = ticks;
    let slots = (0..SLOTS)
        .map(|t| SlotSpec { trial: t, kind: AgentKind::Nav(kind), perception: PerceptionSlot::serve(features.clone()) })
        .collect();
    let world = Slots::new(map, &sim, &agent, 1, 1, slots, 1).expect("slots");
    measured(world)
}

/// The work counted: babbling runs the same tick loop, so the profile is collected on this
/// function only (`--toggle-collect='*measured*'`), not on `Slots::run`.
#[inline(never)]
fn measured(mut world: Slots) -> u64 {
    let mut steps = 0u64;
    world.run(&mut Records(|r: &soda_shared::msg::EpisodeRecord| steps += r.steps));
    steps
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let kind = |s: &str| match s {
        "primitive" => NavAgent::Primitive,
        "macros" => NavAgent::Macros,
        "options" => NavAgent::Options,
        other => panic!("agent kind {other:?}: use primitive, macros or options"),
    };
    if args.is_empty() {
        for k in NavAgent::ALL {
            println!("{k:?} tmaze: {} trial-steps", run(k, "tmaze", 300));
        }
        return;
    }
    let map = args.get(1).map_or("tmaze", String::as_str);
    let ticks = args.get(2).map_or(300, |t| t.parse().expect("ticks: a whole number"));
    println!("{} {map}: {} trial-steps", args[0], run(kind(&args[0]), map, ticks));
}
