//! A short navigation run (§4.4) in-process: babble a GNG, then run the primitive, macro and
//! options agents for a few trials each, and print the mean episode length (primitive
//! steps) of the first and last 10% of episodes, overall and by trial. For trying a
//! parameter quickly; `soda experiment` is the real experiment.
//!
//! With `SODA_MAP=aces` it is the ACES set-up of §4.4: 500 mm/s, 10 m position tiles, a
//! 30,000-step timeout and babbling over TF options.
//!
//! `cargo run -p soda-runner --example nav_short -- [trials] [episodes] [babble_steps] [seed] [agents] [max_units] [hc_max_steps] [macro_min_gain]`
//! (defaults 3, 300, 30000, 1, `primitive,macros,options`, 100, 0 = no limit, 0). With the paper's optimistic Q₀ = 0 the agents first explore
//! every ⟨state, option⟩ pair; on the T-maze the learned curves drop after about 200
//! episodes, so fewer episodes show mostly exploration.

use soda_agent::{AgentKind, BabbleKind};
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_runner::{SlotSpec, babble, run};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::Outcome;
use soda_sim::Map;
use std::sync::Arc;
use std::time::Instant;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let agents = if args.len() > 4 { args.remove(4) } else { "primitive,macros,options".to_string() };
    let macro_min_gain: f64 =
        if args.len() > 6 { args.remove(6).parse().expect("macro_min_gain is a number") } else { 0.0 };
    let args: Vec<u64> = args.iter().map(|a| a.parse().expect("numeric arguments")).collect();
    let trials = *args.first().unwrap_or(&3);
    let episodes = *args.get(1).unwrap_or(&300) as u32;
    let babble_steps = *args.get(2).unwrap_or(&30_000);
    let seed = *args.get(3).unwrap_or(&1);
    let max_units = *args.get(4).unwrap_or(&100) as usize;
    let hc_max_steps = *args.get(5).unwrap_or(&0) as u32;

    let aces = std::env::var("SODA_MAP").is_ok_and(|m| m == "aces");
    let map = Arc::new(Map::builtin(if aces { "aces" } else { "tmaze" }).expect("built-in map"));
    let (sim, mut cfg) =
        if aces { (SimConfig::aces(), AgentConfig::aces()) } else { (SimConfig::default(), AgentConfig::default()) };
    cfg.hc.max_steps = (hc_max_steps > 0).then_some(hc_max_steps);
    cfg.hc.macro_min_gain = macro_min_gain;
    let babble_kind = if aces { BabbleKind::TfOptions } else { BabbleKind::Primitive };
    let t0 = Instant::now();
    let gng = babble(
        map.clone(),
        &sim,
        &cfg,
        GngParams { max_units, ..GngParams::soda_laser() },
        babble_kind,
        seed,
        1_000,
        babble_steps,
    )
    .expect("babbling runs");
    println!("babbled {babble_steps} steps: {} units, {:.1} s", gng.units(), t0.elapsed().as_secs_f64());
    let features = FeatureMap::from_gng(&gng);

    let all = [
        ("primitive", AgentKind::Nav(NavAgent::Primitive)),
        ("macros", AgentKind::Nav(NavAgent::Macros)),
        ("options", AgentKind::Nav(NavAgent::Options)),
    ];
    for name in agents.split(',') {
        let kind = all.iter().find(|(n, _)| *n == name).unwrap_or_else(|| panic!("unknown agent {name:?}")).1;
        let t0 = Instant::now();
        let slots = (0..trials)
            .map(|t| SlotSpec { trial: t, kind, perception: PerceptionSlot::serve(features.clone()) })
            .collect();
        let mut steps: Vec<Vec<u64>> = vec![Vec::new(); trials as usize];
        let mut decisions = 0u64;
        let mut goals = 0u64;
        run(map.clone(), &sim, &cfg, 0, seed, slots, episodes, |r| {
            steps[r.trial as usize].push(r.steps);
            decisions += r.decisions;
            goals += (r.outcome == Outcome::Goal as u8) as u64;
        })
        .expect("run");
        let tenth = (episodes as usize / 10).max(1);
        let mean = |range: std::ops::Range<usize>| {
            let v: Vec<u64> = steps.iter().flat_map(|s| s[range.clone()].iter().copied()).collect();
            v.iter().sum::<u64>() as f64 / v.len() as f64
        };
        let n = episodes as usize;
        let total: u64 = steps.iter().flatten().sum();
        println!(
            "{name:>9}: first 10% {:8.1} steps, last 10% {:8.1} steps; goals {goals}/{}; {:.2} steps/decision; {:.1} s",
            mean(0..tenth),
            mean(n - tenth..n),
            trials * episodes as u64,
            total as f64 / decisions as f64,
            t0.elapsed().as_secs_f64()
        );
        let per_trial: Vec<String> =
            steps.iter().map(|s| format!("{:.0}", s[n - tenth..].iter().sum::<u64>() as f64 / tenth as f64)).collect();
        println!("{:>9}  last 10% by trial: {}", "", per_trial.join(" "));
    }
}
