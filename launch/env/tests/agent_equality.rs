//! For one seed and one high-level policy, the environment's episodes are those of the Rust
//! navigation agent following that policy (`SlotAgent::scripted_nav`, stepped by the one
//! tick loop `Slots::run`), bit for bit: steps, decisions, return, outcome and end pose.
//!
//! The policy is a fixed function of the frame where each decision is made, so it draws no
//! random numbers: the agent's stream feeds only its options, as the environment's does.

use soda_agent::{ScriptedPolicy, SlotAgent};
use soda_env::{EnvConfig, OptionsEnv};
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_runner::stage::{AgentStage, PerceptionStage, SimStage};
use soda_runner::{Records, Slots, babble};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::{EpisodeRecord, FeatureFrame, Outcome};
use soda_sim::{Map, Region};
use std::sync::{Arc, OnceLock};

const SEED: u64 = 21;
const ROBOTS: usize = 2;
const EPISODES: u32 = 3;

fn tmaze() -> Arc<Map> {
    Arc::new(Map::builtin("tmaze").expect("built-in T-maze"))
}

/// The T-maze with its goal moved to the top corridor, 2.5 m east of the start: where a
/// policy that heads east ends episodes at the goal.
fn tmaze_near_goal() -> Arc<Map> {
    let mut map = Map::builtin("tmaze").expect("built-in T-maze");
    map.goals.clear();
    map.add_goal(Region::Rect { min_x: 3.5, min_y: 4.0, max_x: 4.5, max_y: 6.0 }).expect("a free goal");
    Arc::new(map)
}

/// A small network for every test: 3,000 babbling steps, at most 30 units.
fn features() -> &'static FeatureMap {
    static F: OnceLock<FeatureMap> = OnceLock::new();
    F.get_or_init(|| {
        let gng = GngParams { lambda: 50, max_units: 30, ..GngParams::soda_laser() };
        let (sim, agent) = (SimConfig::default(), AgentConfig::default());
        let g =
            babble(tmaze(), &sim, &agent, gng, soda_agent::BabbleKind::Primitive, SEED, 999, 3_000).expect("babbling");
        FeatureMap::from_gng(&g)
    })
}

/// A high-level policy: back off a stall, else a choice that varies with winner and heading.
fn wander(f: &FeatureFrame) -> usize {
    if f.stall != 0 { 1 } else { (f.winner as usize * 7 + f.compass as usize * 3) % 4 }
}

/// A high-level policy that heads east: forward when facing east, else turn towards east.
fn east(f: &FeatureFrame) -> usize {
    match f.compass {
        0 => 0,
        1..=3 => 3,
        _ => 2,
    }
}

/// A task: the map and the policy followed on it.
#[derive(Clone, Copy)]
struct Task {
    map: fn() -> Arc<Map>,
    policy: ScriptedPolicy,
}

fn agent_cfg() -> AgentConfig {
    let mut cfg = AgentConfig::default();
    cfg.nav.timeout = 400;
    cfg
}

/// What the two sides report of one episode.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Episode {
    steps: u64,
    decisions: u64,
    ret: f64,
    outcome: u8,
    end_pose: [f32; 3],
}

fn agent_episodes(task: Task, kind: NavAgent, seed: u64) -> Vec<Episode> {
    let sim = SimConfig::default();
    let agent = SlotAgent::scripted_nav(kind, task.policy, &agent_cfg(), &sim, seed, 0, EPISODES).expect("agent");
    let mut slots = Slots::chain(
        SimStage::new((task.map)(), &sim, 0, seed, &[0]).expect("world"),
        PerceptionStage::new(vec![PerceptionSlot::serve(features().clone())]),
        AgentStage::from_agents(vec![agent]),
    );
    let mut out = vec![];
    slots.run(&mut Records(|r: &EpisodeRecord| {
        out.push(Episode {
            steps: r.steps,
            decisions: r.decisions,
            ret: r.ret,
            outcome: r.outcome,
            end_pose: r.end_pose,
        })
    }));
    out
}

/// Every robot's first `EPISODES` episodes in the environment; `autoreset` or resets by hand.
fn env_episodes(task: Task, kind: NavAgent, autoreset: bool) -> Vec<Vec<Episode>> {
    let cfg = EnvConfig { options: kind, autoreset, agent: agent_cfg(), ..EnvConfig::default() };
    let mut env = OptionsEnv::new((task.map)(), features().clone(), ROBOTS, cfg).expect("env");
    env.reset(SEED).expect("reset");
    let mut done: Vec<Vec<Episode>> = vec![vec![]; ROBOTS];
    let mut running = [Episode::default(); ROBOTS];
    while done.iter().any(|d| d.len() < EPISODES as usize) {
        let actions: Vec<usize> = (0..ROBOTS).map(|i| (task.policy)(env.frame(i))).collect();
        env.step(&actions).expect("step");
        for i in 0..ROBOTS {
            let o = *env.outcome(i);
            if o.reset {
                continue;
            }
            assert!(o.steps >= 1, "robot {i}: a high-level action takes a step: {o:?}");
            assert_eq!(o.gamma_k, env.config().agent.nav.sarsa.gamma.powi(o.steps as i32));
            assert!(o.reward <= o.discounted && o.discounted <= 0.0, "discounting shrinks costs: {o:?}");
            match kind {
                NavAgent::Primitive => assert_eq!((o.steps, o.tf_steps, o.hc_steps), (1, 0, 0)),
                _ => assert_eq!(o.tf_steps + o.hc_steps, o.steps, "{o:?}"),
            }
            let e = &mut running[i];
            (e.steps, e.decisions, e.ret) = (e.steps + o.steps as u64, e.decisions + 1, e.ret + o.reward);
            if o.terminated || o.truncated {
                e.outcome = if o.terminated { Outcome::Goal } else { Outcome::Timeout } as u8;
                e.end_pose = env.pose(i).expect("reset").map(|x| x as f32);
                assert_eq!(env.episode(i).1, e.steps);
                if done[i].len() < EPISODES as usize {
                    done[i].push(*e);
                }
                running[i] = Episode::default();
                if !autoreset {
                    env.reset_robot(i, None).expect("next episode");
                }
            }
        }
    }
    done
}

/// Checks the two sides agree; returns the outcomes of the environment's episodes.
fn check(task: Task, kind: NavAgent, autoreset: bool) -> Vec<u8> {
    let env = env_episodes(task, kind, autoreset);
    for (i, got) in env.iter().enumerate() {
        let want = agent_episodes(task, kind, SEED + i as u64);
        assert_eq!(got, &want, "{kind}, robot {i} (seed {})", SEED + i as u64);
    }
    env.iter().flatten().map(|e| e.outcome).collect()
}

const WANDER: Task = Task { map: tmaze, policy: wander };
const EAST: Task = Task { map: tmaze_near_goal, policy: east };

#[test]
fn learned_options_give_the_agents_episodes() {
    check(WANDER, NavAgent::Options, true);
    let outcomes = check(EAST, NavAgent::Options, false);
    assert!(outcomes.contains(&(Outcome::Goal as u8)), "heading east reaches the goal: {outcomes:?}");
}

#[test]
fn macro_pairs_give_the_agents_episodes() {
    check(WANDER, NavAgent::Macros, false);
    let outcomes = check(EAST, NavAgent::Macros, true);
    assert!(outcomes.contains(&(Outcome::Goal as u8)), "heading east reaches the goal: {outcomes:?}");
}

#[test]
fn primitives_give_the_agents_episodes() {
    check(WANDER, NavAgent::Primitive, true);
    check(EAST, NavAgent::Primitive, false);
}
