//! Fig. 7's route trace: the ground-truth path of a learned options agent's last episode, with
//! a triangle where each high-level action began.
//!
//! The pipeline's agent keeps its learned tables in its own process, so the trace comes from a
//! replay: the unit's whole trial is run again in this process with the same library calls in
//! `soda_runner::Slots::run`, the one tick loop, keyed by the
//! same trial id and seed. Results are bit-identical by contract, and the replay checks it:
//! every episode record it produces is compared with the pipeline's rows of that unit.
//!
//! The route is also written as data, [`ROUTE_FILE`], for `soda view`'s animated replay.

use super::rows::ExpRow;
use super::{ExperimentError, RunConfig, Unit};
use crate::plot::Route;
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_runner::{SlotSpec, Slots, TickState, Watch};
use soda_shared::msg::{EpisodeRecord, ResetKind};
use soda_sim::Map;
use std::path::Path;
use std::sync::Arc;

/// The traced route as data (the map, every pose, each action's start), beside `fig7_route.svg`.
pub const ROUTE_FILE: &str = "fig7_route.json";

/// A replayed trial's last episode, and how the replay compared with the pipeline.
#[derive(Debug, Clone)]
pub struct Trace {
    pub route: Route,
    /// The pose (x, y in m, θ in rad) at each step of the episode, then where it ended: the
    /// route's path with headings.
    pub poses: Vec<(f64, f64, f64)>,
    /// Where each high-level action began: the index in `poses`, and its label
    /// (`MotorCommand::action`).
    pub starts: Vec<(usize, u16)>,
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
    poses: Vec<(f64, f64, f64)>,
    starts: Vec<(usize, u16)>,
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
            if cmd.new_decision == 1 {
                self.starts.push((self.poses.len(), cmd.action));
            }
            self.poses.push((p.x, p.y, p.theta));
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
        poses: Vec::new(),
        starts: Vec::new(),
        records: Vec::with_capacity(unit.episodes as usize),
    };
    slots.run(&mut tracer);
    let Tracer { mut poses, starts, records, .. } = tracer;
    // The end of the path: where the last episode's record says the robot stopped.
    if let Some(r) = records.last() {
        poses.push((f64::from(r.end_pose[0]), f64::from(r.end_pose[1]), f64::from(r.end_pose[2])));
    }
    let route = Route {
        label,
        path: poses.iter().map(|&(x, y, _)| (x, y)).collect(),
        decisions: starts.iter().map(|&(k, _)| poses[k]).collect(),
    };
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
    Ok(Trace { route, poses, starts, steps, mismatch })
}

/// The name of an options agent's action label, as `soda observe` names it:
/// `TF(i=forward, j=12)` (the A¹ option that starts with TF on `A⁰[i]` from prototype `j`).
pub(crate) fn option_name(label: u16) -> String {
    use soda_agent::actions::A0_NAMES;
    let (i, j) = (label as usize % A0_NAMES.len(), label as usize / A0_NAMES.len());
    match j {
        j if j == soda_shared::msg::MAX_UNITS => format!("TF(i={}, j=none)", A0_NAMES[i]),
        j if j > soda_shared::msg::MAX_UNITS => format!("{label} (not an option label)"),
        j => format!("TF(i={}, j={j})", A0_NAMES[i]),
    }
}

/// [`ROUTE_FILE`]'s content: the map as the web page draws it, the route's poses (rounded to
/// 0.1 mm and 0.0001 rad, far below a step) and where each action began, with its name.
pub(crate) fn route_json(trace: &Trace, map: &Map) -> serde_json::Value {
    let r4 = |v: f64| (v * 1e4).round() / 1e4;
    let (x0, y0, x1, y1) = map.bounds();
    serde_json::json!({
        "label": trace.route.label,
        "steps": trace.steps,
        "map": {
            "name": map.name,
            "bounds": [x0, y0, x1, y1],
            "walls": map.walls().iter().map(|(a, b)| [r4(a.x), r4(a.y), r4(b.x), r4(b.y)]).collect::<Vec<_>>(),
            "goals": map.goals,
            "start": [map.start.x, map.start.y, map.start.theta],
        },
        "poses": trace.poses.iter().map(|&(x, y, t)| [r4(x), r4(y), r4(t)]).collect::<Vec<_>>(),
        "starts": trace
            .starts
            .iter()
            .map(|&(step, label)| serde_json::json!({ "step": step, "action": option_name(label) }))
            .collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_are_named_as_soda_observe_names_them() {
        use soda_agent::pair::option_label;
        assert_eq!(option_name(option_label(2, 12)), "TF(i=left, j=12)");
        assert_eq!(option_name(option_label(0, soda_shared::msg::NO_UNIT)), "TF(i=forward, j=none)");
        assert!(option_name(u16::MAX).contains("not an option label"));
    }

    #[test]
    fn the_route_file_holds_the_map_every_pose_and_each_start() {
        let map = Map::builtin("tmaze").unwrap();
        let poses = vec![(1.0, 2.0, 0.5), (1.123456, 2.0, 0.5), (1.2, 2.1, 0.6)];
        let trace = Trace {
            route: Route { label: "options agent".into(), path: Vec::new(), decisions: Vec::new() },
            poses,
            starts: vec![(0, soda_agent::pair::option_label(1, 3))],
            steps: 2,
            mismatch: None,
        };
        let v = route_json(&trace, &map);
        assert_eq!(v["steps"], 2);
        assert_eq!(v["poses"][1], serde_json::json!([1.1235, 2.0, 0.5]));
        assert_eq!(v["starts"], serde_json::json!([{ "step": 0, "action": "TF(i=backward, j=3)" }]));
        assert_eq!(v["map"]["walls"].as_array().unwrap().len(), map.walls().len());
        assert_eq!(v["map"]["goals"].as_array().unwrap().len(), map.goals.len());
    }
}
