//! Fig. 7's route trace: the ground-truth path of a learned options agent's last episode, with
//! a triangle where each high-level action began.
//!
//! The pipeline's agent keeps its learned tables in its own process, so the trace comes from a
//! replay: the unit's whole trial is run again in this process with the same library calls in
//! `soda_runner::Slots::run`, the one tick loop, keyed by the
//! same trial id and seed. Results are bit-identical by contract, and the replay checks it:
//! every episode record it produces is compared with the pipeline's rows of that unit.

use super::rows::ExpRow;
use super::{ExperimentError, RunConfig, Unit};
use crate::plot::Route;
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_runner::{SlotSpec, Slots, TickState, Watch};
use soda_shared::msg::{EpisodeRecord, ResetKind};
use soda_sim::Map;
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

/// Records the route of the traced episode as the replay goes.
struct Tracer {
    last: u32,
    route: Route,
    records: Vec<EpisodeRecord>,
}

impl Watch for Tracer {
    fn record(&mut self, rec: &EpisodeRecord) {
        self.records.push(*rec);
    }
    fn tick(&mut self, t: &TickState<'_>) {
        let (agent, cmd, p) = (&t.agents[0], &t.commands[0], &t.poses[0]);
        // Driving (no reset) in the last episode: no episode ended at this tick.
        if agent.episode() == self.last && cmd.reset_kind() == Some(ResetKind::None) && !agent.done() {
            self.route.path.push((p.x, p.y));
            if cmd.new_decision == 1 {
                self.route.decisions.push((p.x, p.y, p.theta));
            }
        }
    }
}

/// Replays `unit` (a navigation unit) on `network` and traces its last episode.
pub fn replay(config: &RunConfig, unit: &Unit, network: &Path, rows: &[ExpRow]) -> Result<Trace, ExperimentError> {
    let map = Arc::new(Map::open(&config.map)?);
    let gng = soda_perception::load_model_expecting(network, soda_shared::msg::BEAMS)?;
    let bad = |message: String| ExperimentError::Pipeline {
        stage: "route trace".into(),
        folder: network.to_owned(),
        message,
    };
    let kind = unit.spec.kind()?;
    let slot = SlotSpec { trial: unit.trial_id, kind, perception: PerceptionSlot::serve(FeatureMap::from_gng(&gng)) };
    let mut slots = Slots::new(map, &config.sim, &config.agent, 0, config.seed, vec![slot], unit.episodes)
        .map_err(|e| bad(e.to_string()))?;
    let label = format!("{} agent, network {}, trial {}", unit.agent, unit.gng, unit.trial);
    let mut tracer = Tracer {
        last: unit.episodes.saturating_sub(1),
        route: Route { label, path: Vec::new(), decisions: Vec::new() },
        records: Vec::with_capacity(unit.episodes as usize),
    };
    slots.run(&mut tracer);
    let Tracer { mut route, records, .. } = tracer;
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
