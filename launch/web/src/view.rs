//! What the page is sent, built from what an observer saw: pure, so it is tested here.

use serde::Serialize;
use soda_shared::msg::{FeatureFrame, MotorCommand, NO_UNIT, PoseFrame, ScanFrame};
use soda_sim::Map;
use soda_sim::map::Region;

/// Most trail points kept per robot (its current episode); older ones are thinned out.
pub const MAX_TRAIL: usize = 4000;
/// Most action starts kept per robot (its current episode).
pub const MAX_STARTS: usize = 1000;

/// The map as the page draws it: sent once.
#[derive(Debug, Serialize)]
pub struct MapView {
    pub name: String,
    /// min x, min y, max x, max y (m).
    pub bounds: [f64; 4],
    /// Each wall as x0, y0, x1, y1 (m).
    pub walls: Vec<[f64; 4]>,
    pub goals: Vec<Region>,
    /// x, y (m), θ (rad).
    pub start: [f64; 3],
}

impl MapView {
    pub fn of(map: &Map) -> Self {
        let (x0, y0, x1, y1) = map.bounds();
        Self {
            name: map.name.clone(),
            bounds: [x0, y0, x1, y1],
            walls: map.walls().iter().map(|(a, b)| [a.x, a.y, b.x, b.y]).collect(),
            goals: map.goals.clone(),
            start: [map.start.x, map.start.y, map.start.theta],
        }
    }
}

/// One robot of the pipeline, as fixed by the run spec.
#[derive(Debug, Clone, Serialize)]
pub struct RobotInfo {
    pub slot: u32,
    /// The trial it serves (`None` without a readable spec).
    pub trial: Option<u64>,
    /// Its agent kind, as the spec names it.
    pub agent: String,
    /// `serve` (a frozen network, whose prototypes the page is sent) or `train`.
    pub perception: &'static str,
}

/// The clock as the page shows it.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ClockView {
    pub mode: &'static str,
    /// Ticks handed to the chain so far.
    pub tick: u64,
    pub rtf: f32,
    /// Ticks per second of wall time, measured by the observer.
    pub rate: f64,
}

/// One robot in one frame.
#[derive(Debug, Clone, Serialize)]
pub struct RobotView {
    pub slot: u32,
    pub tick: u64,
    pub episode: u32,
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub stall: bool,
    pub in_goal: bool,
    /// The laser ranges (m) of the newest scan, beam 0 at −90°.
    pub ranges: Vec<f32>,
    pub scan_tick: Option<u64>,
    /// The tick of the features below.
    pub features_tick: Option<u64>,
    pub units: u16,
    pub winner: Option<u16>,
    /// The winner's activation f_j.
    pub activation: Option<f32>,
    /// Top-N: (unit, activation), largest first.
    pub top_n: Vec<(u16, f32)>,
    /// The winner's prototype (m per beam), for a frozen network.
    pub prototype: Option<Vec<f32>>,
    /// The name of the action the newest command runs.
    pub action: Option<String>,
}

/// One frame of the live page.
#[derive(Debug, Clone, Serialize)]
pub struct Frame {
    /// Counts frames the observer made (the page sees only some of them).
    pub seq: u64,
    pub clock: Option<ClockView>,
    pub robots: Vec<RobotView>,
    /// The run is over (or its launcher is gone): no more frames will come.
    pub ended: bool,
}

/// Where a high-level action began (as the paper's Fig. 7).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Start {
    pub tick: u64,
    pub x: f32,
    pub y: f32,
    pub action: String,
}

/// The current episode's trail and action starts of one robot.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Trail {
    pub episode: u32,
    pub points: Vec<[f32; 2]>,
    pub starts: Vec<Start>,
}

impl Trail {
    /// Adds the pose of a new tick; a new episode starts a new trail.
    pub fn push(&mut self, episode: u32, x: f64, y: f64) {
        if episode != self.episode {
            *self = Trail { episode, ..Trail::default() };
        }
        if self.points.len() >= MAX_TRAIL {
            // Keep every other point: the whole episode stays, at half the resolution.
            let mut k = 0;
            self.points.retain(|_| {
                k += 1;
                k % 2 == 0
            });
        }
        self.points.push([x as f32, y as f32]);
    }

    pub fn start(&mut self, s: Start) {
        if self.starts.len() < MAX_STARTS && self.starts.last().is_none_or(|l| l.tick != s.tick) {
            self.starts.push(s);
        }
    }
}

/// Rounds for the page: millimetres are plenty, and the frames stay small.
fn r3(v: f32) -> f32 {
    (v * 1000.0).round() / 1000.0
}

/// One robot's view from the newest records of its slot.
pub fn robot(
    pose: &PoseFrame,
    scan: Option<(u64, &ScanFrame)>,
    features: Option<(u64, &FeatureFrame)>,
    prototype: Option<&dyn Fn(usize) -> Option<Vec<f32>>>,
    action: Option<String>,
) -> RobotView {
    let (features_tick, f) = features.map_or((None, None), |(t, f)| (Some(t), Some(f)));
    let winner = f.map(|f| f.winner).filter(|&w| w != NO_UNIT && f.is_some_and(|f| (w as usize) < f.units as usize));
    RobotView {
        slot: pose.slot,
        tick: pose.tick,
        episode: pose.episode,
        x: (pose.x * 1e4).round() / 1e4,
        y: (pose.y * 1e4).round() / 1e4,
        theta: (pose.theta * 1e4).round() / 1e4,
        stall: pose.stall != 0,
        in_goal: pose.in_goal != 0,
        ranges: scan.map(|(_, s)| s.ranges.iter().map(|&r| r3(r)).collect()).unwrap_or_default(),
        scan_tick: scan.map(|(t, _)| t),
        features_tick,
        units: f.map_or(0, |f| f.units),
        winner,
        activation: winner.and_then(|w| f.map(|f| f.activations[w as usize])),
        top_n: f
            .map(|f| {
                f.top_n[..(f.top_n_len as usize).min(f.top_n.len())]
                    .iter()
                    .filter(|&&u| (u as usize) < f.units as usize)
                    .map(|&u| (u, r3(f.activations[u as usize])))
                    .collect()
            })
            .unwrap_or_default(),
        prototype: winner.and_then(|w| prototype.and_then(|p| p(w as usize))).map(|v| v.into_iter().map(r3).collect()),
        action,
    }
}

/// The action start that `command` marks, given the action of the command looked at before
/// it, drawn at `pose`, the robot's newest pose. The observer samples: at rates above its looks
/// it misses commands, so a start is also marked where it first sees a new action, as near to
/// where it began as the newest pose is.
pub(crate) fn start_of(
    command: &MotorCommand,
    before: Option<u16>,
    pose: &PoseFrame,
    name: impl FnOnce(u16) -> String,
) -> Option<Start> {
    let driving = command.reset == soda_shared::msg::ResetKind::None as u8;
    (driving && (command.new_decision != 0 || before != Some(command.action))).then(|| Start {
        tick: command.tick,
        x: pose.x as f32,
        y: pose.y as f32,
        action: name(command.action),
    })
}

/// The learning curve of one trial: (episode, steps, reached the goal) per finished episode.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Curve {
    pub trial: u32,
    pub points: Vec<(u32, u64, bool)>,
}

/// The curves of every trial in `episodes.csv` rows, by trial.
pub fn curves(rows: &[soda_shared::msg::EpisodeRecord]) -> Vec<Curve> {
    let mut by: std::collections::BTreeMap<u32, Vec<(u32, u64, bool)>> = Default::default();
    for r in rows {
        by.entry(r.trial).or_default().push((r.episode, r.steps, r.outcome == soda_shared::msg::Outcome::Goal as u8));
    }
    by.into_iter()
        .map(|(trial, mut points)| {
            points.sort_by_key(|p| p.0);
            Curve { trial, points }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(tick: u64, episode: u32) -> PoseFrame {
        PoseFrame { tick, episode, slot: 1, x: 1.0, y: 2.0, ..PoseFrame::default() }
    }

    #[test]
    fn a_robot_view_names_the_winner_its_activation_and_the_top_n() {
        let mut f = FeatureFrame { units: 3, winner: 2, top_n_len: 2, ..FeatureFrame::default() };
        f.top_n[0] = 2;
        f.top_n[1] = 0;
        f.activations[2] = 0.91234;
        f.activations[0] = 0.5;
        let s = ScanFrame { ranges: [1.5; soda_shared::msg::BEAMS], ..ScanFrame::default() };
        let proto = |u: usize| Some(vec![u as f32; 3]);
        let v = robot(&pose(7, 0), Some((7, &s)), Some((6, &f)), Some(&proto), Some("forward".into()));
        assert_eq!(v.winner, Some(2));
        assert_eq!(v.activation, Some(0.91234));
        assert_eq!(v.top_n, vec![(2, 0.912), (0, 0.5)]);
        assert_eq!(v.prototype, Some(vec![2.0; 3]));
        assert_eq!(v.ranges.len(), soda_shared::msg::BEAMS);
        assert_eq!((v.scan_tick, v.features_tick), (Some(7), Some(6)));
        // No unit wins: no activation, no prototype.
        f.winner = NO_UNIT;
        let v = robot(&pose(7, 0), None, Some((7, &f)), Some(&proto), None);
        assert_eq!((v.winner, v.activation, v.prototype), (None, None, None));
        assert!(v.ranges.is_empty());
    }

    #[test]
    fn a_trail_restarts_with_each_episode_and_stays_bounded() {
        let mut t = Trail::default();
        t.push(0, 0.0, 0.0);
        t.push(0, 1.0, 0.0);
        t.start(Start { tick: 1, x: 1.0, y: 0.0, action: "TF".into() });
        t.start(Start { tick: 1, x: 1.0, y: 0.0, action: "TF".into() });
        assert_eq!((t.points.len(), t.starts.len()), (2, 1));
        t.push(1, 5.0, 5.0);
        assert_eq!((t.episode, t.points.len(), t.starts.len()), (1, 1, 0));
        for k in 0..3 * MAX_TRAIL {
            t.push(1, k as f64, 0.0);
        }
        assert!(t.points.len() <= MAX_TRAIL);
        assert_eq!(t.points.last(), Some(&[(3 * MAX_TRAIL - 1) as f32, 0.0]));
    }

    #[test]
    fn a_start_is_a_new_decision_or_a_new_action_and_never_a_reset() {
        let c = MotorCommand { tick: 4, slot: 1, new_decision: 1, action: 3, ..MotorCommand::default() };
        let name = |a: u16| format!("a{a}");
        let s = start_of(&c, Some(3), &pose(5, 0), name).unwrap();
        assert_eq!((s.tick, s.x, s.y, s.action.as_str()), (4, 1.0, 2.0, "a3"));
        let same = MotorCommand { new_decision: 0, ..c };
        assert_eq!(start_of(&same, Some(3), &pose(5, 0), name), None);
        // A decision the observer missed: the action it sees has changed.
        assert!(start_of(&same, Some(2), &pose(5, 0), name).is_some());
        assert!(start_of(&same, None, &pose(5, 0), name).is_some());
        let reset = MotorCommand { reset: soda_shared::msg::ResetKind::Start as u8, ..c };
        assert_eq!(start_of(&reset, Some(2), &pose(5, 0), name), None);
    }

    #[test]
    fn curves_group_rows_by_trial_in_episode_order() {
        let row = |trial, episode, steps, outcome| soda_shared::msg::EpisodeRecord {
            trial,
            episode,
            steps,
            outcome,
            ..Default::default()
        };
        let c = curves(&[row(1, 1, 30, 0), row(0, 0, 50, 1), row(1, 0, 40, 0)]);
        assert_eq!(c.len(), 2);
        assert_eq!(c[0], Curve { trial: 0, points: vec![(0, 50, false)] });
        assert_eq!(c[1].points, vec![(0, 40, true), (1, 30, true)]);
    }
}
