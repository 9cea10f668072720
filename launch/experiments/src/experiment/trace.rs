//! Fig. 7's route trace: the ground-truth path of a learned options agent's last episode, with
//! a triangle where each high-level action began.
//!
//! The pipeline's agent keeps its learned tables in its own process, so the trace comes from a
//! replay: the unit's whole trial is run again in this process with the same library calls in
//! the order of `soda_runner::run` (observe; then per tick perceive, act, step), keyed by the
//! same trial id and seed. Results are bit-identical by contract, and the replay checks it:
//! every episode record it produces is compared with the pipeline's rows of that unit.

use super::rows::ExpRow;
use super::{ExperimentError, RunConfig, Unit};
use crate::plot::Route;
use soda_agent::{AgentKind, SlotAgent};
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_shared::msg::{EpisodeRecord, FeatureFrame, MotorCommand, PoseFrame, ResetKind, ScanFrame};
use soda_sim::{Map, World};
use std::path::Path;
use std::sync::Arc;

/// A replayed trial's last episode, and how the replay compared with the pipeline.
#[derive(Debug, Clone)]
pub struct Trace {
    pub route: Route,
    /// Primitive steps of the traced episode.
    pub steps: usize,
    /// `None` if every replayed record equals the pipeline's row; else the first episode that
    /// differs and how.
    pub mismatch: Option<String>,
}

fn same(rec: &EpisodeRecord, row: &ExpRow) -> bool {
    rec.episode == row.episode
        && rec.steps == row.steps
        && rec.decisions == row.decisions
        && rec.ret.to_bits() == row.ret.to_bits()
        && rec.outcome == row.outcome
        && rec.end_pose.map(f32::to_bits) == row.end_pose.map(f32::to_bits)
        && rec.max_feature.to_bits() == row.max_feature.to_bits()
}

/// Replays `unit` (a navigation unit) on `network` and traces its last episode.
pub fn replay(config: &RunConfig, unit: &Unit, network: &Path, rows: &[ExpRow]) -> Result<Trace, ExperimentError> {
    let map = Arc::new(Map::open(&config.map)?);
    let gng = soda_perception::load_model(network)?;
    let kind = match unit.agent.as_str() {
        "primitive" => AgentKind::Primitive,
        "macros" => AgentKind::Macros,
        _ => AgentKind::Options,
    };
    let bad = |message: String| ExperimentError::Pipeline { stage: "route trace".into(), folder: network.to_owned(), message };
    let mut world = World::new(map, &config.sim, 0, config.seed, &[unit.trial_id]).map_err(|e| bad(e.to_string()))?;
    let mut perception = PerceptionSlot::serve(FeatureMap::from_gng(&gng));
    let mut agent = SlotAgent::try_new(kind, &config.agent, &config.sim, config.seed, unit.trial_id, unit.episodes)
        .map_err(|e| bad(e.to_string()))?;
    let mut scans = [ScanFrame::default()];
    let mut feat = FeatureFrame::default();
    let mut cmds = [MotorCommand::default()];
    let mut poses = [PoseFrame::default()];
    let last = unit.episodes.saturating_sub(1);
    let mut route = Route { label: format!("{} agent, network {}, trial {}", unit.agent, unit.gng, unit.trial), path: Vec::new(), decisions: Vec::new() };
    let mut records = Vec::with_capacity(unit.episodes as usize);
    world.observe(&mut scans);
    world.write_poses(&mut poses);
    loop {
        let episode = agent.episode();
        perception.process(&scans[0], &mut feat);
        if let Some(rec) = agent.act(&feat, &poses[0], &mut cmds[0]) {
            records.push(rec);
        }
        let driving = cmds[0].reset_kind() == Some(ResetKind::None);
        if episode == last && driving && !agent.done() {
            let p = &poses[0];
            route.path.push((p.x, p.y));
            if cmds[0].new_decision == 1 {
                route.decisions.push((p.x, p.y, p.theta));
            }
        }
        if agent.done() {
            break;
        }
        world.step(&cmds, &mut scans);
        world.write_poses(&mut poses);
    }
    // The end of the path: where the last episode's record says the robot stopped.
    if let Some(r) = records.last() {
        route.path.push((f64::from(r.end_pose[0]), f64::from(r.end_pose[1])));
    }
    let mismatch = if records.len() != rows.len() {
        Some(format!("the replay recorded {} episodes, the pipeline {}", records.len(), rows.len()))
    } else {
        records.iter().zip(rows).find(|(a, b)| !same(a, b)).map(|(a, b)| {
            format!(
                "episode {}: replay {} steps, return {:?}; pipeline {} steps, return {:?}",
                a.episode, a.steps, a.ret, b.steps, b.ret
            )
        })
    };
    let steps = route.path.len().saturating_sub(1);
    Ok(Trace { route, steps, mismatch })
}
