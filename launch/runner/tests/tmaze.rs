//! Short in-process runs on the T-maze with a GNG babbled in-process.

use soda_agent::{AgentKind, BabbleKind, HcExperiment, TfExperiment};
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_runner::{SlotSpec, babble, run};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::EpisodeRecord;
use soda_sim::Map;
use std::path::Path;
use std::sync::{Arc, OnceLock};

const SEED: u64 = 5;

fn tmaze() -> Arc<Map> {
    Arc::new(Map::builtin("tmaze").expect("built-in T-maze"))
}

/// One network for every test: 20,000 babbling steps.
fn features() -> &'static FeatureMap {
    static F: OnceLock<FeatureMap> = OnceLock::new();
    F.get_or_init(|| {
        let g = babble(
            tmaze(),
            &SimConfig::default(),
            &AgentConfig::default(),
            GngParams::soda_laser(),
            BabbleKind::Primitive,
            SEED,
            999,
            20_000,
        )
        .expect("babbling");
        assert!(g.units() > 20, "babbling grew only {} units", g.units());
        FeatureMap::from_gng(&g)
    })
}

fn run_records(map: Arc<Map>, cfg: &AgentConfig, kinds: &[(u64, AgentKind)], episodes: u32) -> Vec<EpisodeRecord> {
    let slots = kinds
        .iter()
        .map(|&(trial, kind)| SlotSpec { trial, kind, perception: PerceptionSlot::serve(features().clone()) })
        .collect();
    let mut out = vec![];
    run(map, &SimConfig::default(), cfg, 1, SEED, slots, episodes, |r| out.push(*r)).expect("run");
    out
}

/// The T-maze's walls and start with a goal 2.5 m east of the start, across the top
/// corridor, so that learning shows within a few dozen short episodes.
fn tmaze_near_goal() -> Arc<Map> {
    let text = r#"
name = "tmaze-near-goal"
description = "The T-maze with a goal 2.5 m east of the start (a short test task)."
start = { x = 1.0, y = 5.0, theta_deg = 0 }
[[walls]]
polygon = [[0, 6], [10, 6], [10, 4], [6, 4], [6, 0], [4, 0], [4, 4], [0, 4]]
[[goals]]
rect = [[3.5, 4], [4.5, 6]]
"#;
    Arc::new(Map::from_toml_str(text, Path::new("tmaze-near-goal.toml"), None).expect("test map"))
}

fn mean_steps(r: &[EpisodeRecord]) -> f64 {
    r.iter().map(|r| r.steps as f64).sum::<f64>() / r.len() as f64
}

#[test]
fn options_agent_episodes_get_shorter() {
    let mut cfg = AgentConfig::default();
    cfg.nav.timeout = 3_000;
    let recs = run_records(
        tmaze_near_goal(),
        &cfg,
        &[(0, AgentKind::Nav(NavAgent::Options)), (1, AgentKind::Nav(NavAgent::Options))],
        60,
    );
    let (mut first, mut last) = (vec![], vec![]);
    for r in &recs {
        if r.episode < 15 {
            first.push(*r);
        } else if r.episode >= 45 {
            last.push(*r);
        }
    }
    let (a, b) = (mean_steps(&first), mean_steps(&last));
    let curve: Vec<String> = (0..6)
        .map(|k| {
            let blk: Vec<EpisodeRecord> = recs.iter().filter(|r| r.episode / 10 == k).copied().collect();
            format!("{:.0}", mean_steps(&blk))
        })
        .collect();
    eprintln!("mean steps per 10 episodes: {curve:?}");
    assert!(b < 0.5 * a, "mean steps: first 15 episodes {a:.0}, last 15 {b:.0}; per 10: {curve:?}");
}

#[test]
fn same_seed_same_records_whatever_the_slot_layout() {
    let mut cfg = AgentConfig::default();
    cfg.nav.timeout = 1_500;
    let kinds = [
        (3, AgentKind::Nav(NavAgent::Options)),
        (4, AgentKind::Nav(NavAgent::Macros)),
        (5, AgentKind::Nav(NavAgent::Primitive)),
    ];
    let a = run_records(tmaze(), &cfg, &kinds, 3);
    let b = run_records(tmaze(), &cfg, &kinds, 3);
    assert_eq!(a, b);
    assert_eq!(a.len(), 9);
    // Trial 4 alone in its world gives the records it gave beside the others.
    let alone = run_records(tmaze(), &cfg, &[(4, AgentKind::Nav(NavAgent::Macros))], 3);
    let mut beside: Vec<EpisodeRecord> = a.iter().filter(|r| r.trial == 4).copied().collect();
    for r in beside.iter_mut() {
        r.slot = 0;
    }
    assert_eq!(alone, beside);
}

#[test]
fn tf_and_hc_experiments_run_their_protocols() {
    let map = tmaze();
    let place = map.places["tf_top_left"];
    let cfg = AgentConfig::default();
    let tf = AgentKind::Tf(TfExperiment {
        place: [place.x as f32, place.y as f32, place.theta as f32],
        learned: true,
        progress: 0,
    });
    let recs = run_records(map.clone(), &cfg, &[(0, tf)], 20);
    assert_eq!(recs.len(), 20);
    for r in &recs {
        assert!(r.steps >= 1 && r.decisions == 1, "{r:?}");
        assert!(r.end_pose[0] >= place.x as f32 - 0.5, "follow forward goes east: {r:?}");
    }
    // HC on whatever wins at the start pose: reached from random poses, climbs at least c_w steps.
    let mut probe = soda_shared::msg::FeatureFrame::default();
    let mut world = soda_sim::World::new(map.clone(), &SimConfig::default(), 0, SEED, &[0]).unwrap();
    let mut scan = [soda_shared::msg::ScanFrame::default()];
    world.observe(&mut scan);
    features().compute(&scan[0].ranges, &mut probe);
    let hc = AgentKind::Hc(HcExperiment { feature: probe.winner, learned: true, top_n: 4 });
    let recs = run_records(map, &cfg, &[(0, hc)], 10);
    assert_eq!(recs.len(), 10);
    for r in &recs {
        assert!(r.steps >= cfg.hc.c_w as u64 || r.outcome == 1, "{r:?}");
        assert!(r.max_feature > 0.0);
    }
}

#[test]
fn babbling_over_tf_options_trains_a_network_on_every_scan() {
    let (sim, cfg) = (SimConfig::default(), AgentConfig::default());
    let g =
        babble(tmaze(), &sim, &cfg, GngParams::soda_laser(), BabbleKind::TfOptions, SEED, 7, 5_000).expect("babbling");
    assert_eq!(g.signals(), 5_001, "one signal per scan: Scan[0] and one per step");
    assert!(g.units() > 10, "{} units", g.units());
    let again = babble(tmaze(), &sim, &cfg, GngParams::soda_laser(), BabbleKind::TfOptions, SEED, 7, 5_000).unwrap();
    assert_eq!(g.prototypes(), again.prototypes(), "same seed, same network");
}
