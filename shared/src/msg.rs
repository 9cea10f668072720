//! The messages of the pipeline.
//!
//! Every message is `#[repr(C)]`, holds no pointer and no heap, and carries an explicit
//! versioned type name: a process built with a different layout is refused by iceoryx2
//! (`IncompatibleTypes`) instead of reading garbage. Change a layout, bump its version.
//!
//! A tick's worth of one kind of message travels as one sample: a [`BatchHeader`] user
//! header and a slice of `S` records, one per slot, in slot order.
//!
//! The tick protocol (`ARCHITECTURE.md`, "The tick"): `Scan[t]` is what each robot senses after `Command[t-1]`
//! was applied; `Features[t]` answers `Scan[t]`; `Command[t]` answers `Features[t]`.
//! `Scan[0]` follows the reset that every slot starts with.

use iceoryx2::prelude::*;

/// Beams of the laser rangefinder (paper §4.1: 180 readings over the forward semicircle).
pub const BEAMS: usize = 180;
/// Most GNG units a feature frame can carry. The paper's networks had under 100 units.
pub const MAX_UNITS: usize = 256;
/// Longest Top-N tuple a feature frame carries (the paper uses N = 3, 4 and 5).
pub const MAX_TOP_N: usize = 8;
/// Marks "no unit" in `winner` / `top_n` (a frame before the GNG has two units).
pub const NO_UNIT: u16 = u16::MAX;

/// The header of every batch: which run and tick the slice of records belongs to.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
#[type_name("soda::BatchHeader/v1")]
pub struct BatchHeader {
    pub run_id: u64,
    pub tick: u64,
    /// Index of the pipeline within its run.
    pub pipeline: u32,
    /// Number of records (slots) in the slice.
    pub slots: u32,
}

/// What the position tile looks like when the map asks for one (ACES: 10 m × 10 m squares).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
#[type_name("soda::Tile/v1")]
pub struct Tile {
    /// 1 if the map uses position tiles, else 0 (and `x`, `y` are 0).
    pub present: u8,
    pub _pad: u8,
    pub x: u16,
    pub y: u16,
}

/// The senses of one robot at one tick: sim → perception.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("soda::ScanFrame/v2")]
pub struct ScanFrame {
    pub run_id: u64,
    pub tick: u64,
    pub slot: u32,
    /// The episode this observation belongs to (set by the agent's reset commands).
    pub episode: u32,
    /// Ranges in metres, beam 0 at −90° (right), beam 179 at +90° (left).
    pub ranges: [f32; BEAMS],
    /// 1 if the last move collided and was undone.
    pub stall: u8,
    /// Heading in eight 45° sectors, 0 = east (sector centred on 0 rad), counter-clockwise.
    pub compass: u8,
    /// 1 if the robot is inside a goal region of the map.
    pub in_goal: u8,
    /// 1 if the slot was halted this tick ([`ResetKind::Halt`]): nothing moved or was sensed,
    /// `ranges` repeat the last scan, and perception need not look at it.
    pub halted: u8,
    pub tile: Tile,
    pub _pad2: [u8; 6],
}

impl Default for ScanFrame {
    fn default() -> Self {
        Self {
            run_id: 0,
            tick: 0,
            slot: 0,
            episode: 0,
            ranges: [0.0; BEAMS],
            stall: 0,
            compass: 0,
            in_goal: 0,
            halted: 0,
            tile: Tile::default(),
            _pad2: [0; 6],
        }
    }
}

/// The perceptual features of one scan: perception → agent.
///
/// It repeats the scan's non-laser senses so the agent needs only this stream.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("soda::FeatureFrame/v1")]
pub struct FeatureFrame {
    pub run_id: u64,
    pub tick: u64,
    pub slot: u32,
    pub episode: u32,
    /// Units in the network; `activations[units..]` are 0.
    pub units: u16,
    /// Index of the nearest prototype, or [`NO_UNIT`].
    pub winner: u16,
    /// Indices of the `top_n_len` largest features, largest first (§3.2).
    pub top_n: [u16; MAX_TOP_N],
    pub top_n_len: u8,
    pub stall: u8,
    pub compass: u8,
    pub in_goal: u8,
    pub tile: Tile,
    pub _pad: [u8; 2],
    /// `f_i(y) = exp(−‖y − w_i‖² / 2σ²)` for every unit i (§3.1).
    pub activations: [f32; MAX_UNITS],
}

impl Default for FeatureFrame {
    fn default() -> Self {
        Self {
            run_id: 0,
            tick: 0,
            slot: 0,
            episode: 0,
            units: 0,
            winner: NO_UNIT,
            top_n: [NO_UNIT; MAX_TOP_N],
            top_n_len: 0,
            stall: 0,
            compass: 0,
            in_goal: 0,
            tile: Tile::default(),
            _pad: [0; 2],
            activations: [0.0; MAX_UNITS],
        }
    }
}

impl FeatureFrame {
    /// The Top-N tuple as a slice.
    pub fn top_n(&self) -> &[u16] {
        &self.top_n[..self.top_n_len as usize]
    }
    /// The activations of the units that exist.
    pub fn activations(&self) -> &[f32] {
        &self.activations[..self.units as usize]
    }
}

/// What the agent asks the simulator to do with a slot before the next tick.
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResetKind {
    /// Drive: apply `v`, `omega` for one tick.
    None = 0,
    /// Put the robot at the map's start pose (a new episode).
    Start = 1,
    /// Put the robot at `reset_pose`.
    Pose = 2,
    /// Put the robot at a uniformly random free pose.
    RandomFree = 3,
    /// The slot's agent is done: leave the robot where it is and do not simulate or sense it
    /// (no random numbers are drawn; its scan repeats the last one, marked `halted`). A
    /// pipeline steps every slot in lockstep until the last is done, so this keeps finished
    /// trials from costing ticks.
    Halt = 4,
}

impl ResetKind {
    pub fn from_u8(v: u8) -> Option<Self> {
        match v {
            0 => Some(Self::None),
            1 => Some(Self::Start),
            2 => Some(Self::Pose),
            3 => Some(Self::RandomFree),
            4 => Some(Self::Halt),
            _ => None,
        }
    }
}

/// One motor command for one slot: agent → sim.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("soda::MotorCommand/v2")]
pub struct MotorCommand {
    pub run_id: u64,
    /// The tick of the feature frame this command answers.
    pub tick: u64,
    pub slot: u32,
    /// The episode the robot is in after this command (a reset starts a new one).
    pub episode: u32,
    /// Linear velocity, m/s (before motor noise).
    pub v: f32,
    /// Angular velocity, rad/s, counter-clockwise positive (before motor noise).
    pub omega: f32,
    /// A [`ResetKind`] as `u8`.
    pub reset: u8,
    /// 1 if this command starts a new high-level decision (for route traces, Fig. 7).
    pub new_decision: u8,
    /// The agent's label of the action being executed (primitive index or option index).
    pub action: u16,
    /// Target pose for [`ResetKind::Pose`]: x, y (m), θ (rad).
    pub reset_pose: [f32; 3],
}

impl Default for MotorCommand {
    fn default() -> Self {
        Self {
            run_id: 0,
            tick: 0,
            slot: 0,
            episode: 0,
            v: 0.0,
            omega: 0.0,
            reset: ResetKind::None as u8,
            new_decision: 0,
            action: 0,
            reset_pose: [0.0; 3],
        }
    }
}

impl MotorCommand {
    pub fn reset_kind(&self) -> Option<ResetKind> {
        ResetKind::from_u8(self.reset)
    }
}

/// Ground truth for observers: where a robot really is (never seen by the agent).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("soda::PoseFrame/v1")]
pub struct PoseFrame {
    pub run_id: u64,
    pub tick: u64,
    pub slot: u32,
    pub episode: u32,
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub stall: u8,
    pub in_goal: u8,
    pub _pad: [u8; 6],
}

/// The clock's mode.
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClockMode {
    /// Grant ticks as fast as the chain can go.
    Headless = 0,
    /// Grant at 10 Hz × `rtf`.
    Paced = 1,
    /// Grant nothing more (a `step N` request still grants N).
    Paused = 2,
    /// The run is over; workers drain and exit.
    Stopped = 3,
}

impl ClockMode {
    pub fn from_u8(v: u8) -> Option<Self> {
        match v {
            0 => Some(Self::Headless),
            1 => Some(Self::Paced),
            2 => Some(Self::Paused),
            3 => Some(Self::Stopped),
            _ => None,
        }
    }
}

/// The clock's published state: how far the chain may run.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("soda::ClockState/v1")]
pub struct ClockState {
    pub run_id: u64,
    /// Headless: `u64::MAX`; paused: `tick` plus the ticks a `step N` still grants; paced or
    /// stopped: `tick` (a paced clock grants the next tick by time, not by this count).
    pub granted: u64,
    /// Ticks handed to the chain so far: the next tick the sim will publish.
    pub tick: u64,
    /// Simulated time of `tick`, nanoseconds (`tick × 100 ms`).
    pub sim_time_ns: u64,
    /// A [`ClockMode`] as `u8`.
    pub mode: u8,
    pub _pad: [u8; 3],
    /// Real-time factor when paced.
    pub rtf: f32,
}

/// What a [`ClockControl`] request asks of the clock.
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClockOp {
    /// Grant nothing more until resumed or stepped.
    Pause = 0,
    /// Grant again, headless or paced as before the pause.
    Resume = 1,
    /// Grant `arg` more ticks, then pause.
    Step = 2,
    /// Pace at 10 Hz × `rtf` (`rtf` ≤ 0: headless).
    Rtf = 3,
    /// End the run: workers drain and exit.
    Stop = 4,
}

impl TryFrom<u8> for ClockOp {
    /// The code that names no operation.
    type Error = u8;
    fn try_from(v: u8) -> Result<Self, u8> {
        Ok(match v {
            0 => Self::Pause,
            1 => Self::Resume,
            2 => Self::Step,
            3 => Self::Rtf,
            4 => Self::Stop,
            other => return Err(other),
        })
    }
}

/// A request to the clock (`soda ctl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("soda::ClockControl/v1")]
pub struct ClockControl {
    pub run_id: u64,
    /// A [`ClockOp`] as `u8`; read it with [`ClockControl::op`].
    pub op: u8,
    pub _pad: [u8; 3],
    /// The real-time factor of [`ClockOp::Rtf`].
    pub rtf: f32,
    /// The tick count of [`ClockOp::Step`].
    pub arg: u64,
}

impl ClockControl {
    /// A request of `op` to run `run_id`'s clock.
    pub fn new(run_id: u64, op: ClockOp, arg: u64, rtf: f32) -> Self {
        Self { run_id, op: op as u8, _pad: [0; 3], rtf, arg }
    }

    /// The operation asked for; `Err(code)` for a code no [`ClockOp`] has.
    pub fn op(&self) -> Result<ClockOp, u8> {
        ClockOp::try_from(self.op)
    }
}

/// How an episode ended.
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// The navigation goal was reached (or, for an option's own episode, it terminated).
    Goal = 0,
    /// The step limit ran out. Not a terminal state for learning.
    Timeout = 1,
}

/// One finished episode: agent → launcher, one row of `episodes.csv`.
///
/// The end pose is ground truth, recorded for the experiments' figures (TF end points);
/// the agent never learns from it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("soda::EpisodeRecord/v1")]
pub struct EpisodeRecord {
    pub run_id: u64,
    /// The trial this episode belongs to (trial ids are global across pipelines and slots).
    pub trial: u32,
    pub episode: u32,
    /// The slot and pipeline that ran it (for debugging only: results never depend on them).
    pub slot: u32,
    pub pipeline: u32,
    /// Primitive steps (ticks) the episode took.
    pub steps: u64,
    /// High-level decisions (= steps for the primitive agent).
    pub decisions: u64,
    /// Sum of the task's rewards over the episode.
    pub ret: f64,
    /// The tick at which the episode ended.
    pub end_tick: u64,
    /// Pose at the end: x, y (m), θ (rad).
    pub end_pose: [f32; 3],
    /// Largest feature value of the option's feature during the episode (HC experiment), else 0.
    pub max_feature: f32,
    /// An [`Outcome`] as `u8`.
    pub outcome: u8,
    pub _pad: [u8; 7],
}

/// Simulated duration of one tick (paper §4.1: commands at 10 Hz).
pub const TICK_SECONDS: f64 = 0.1;

#[cfg(test)]
mod tests {
    use super::*;
    use core::mem::{align_of, size_of};

    // The layouts are part of the wire contract: these sizes change only with a version bump.
    #[test]
    fn layouts_are_what_the_type_names_promise() {
        assert_eq!(size_of::<BatchHeader>(), 24);
        assert_eq!(size_of::<Tile>(), 6);
        // Explicit padding only: no byte of a message is uninitialised.
        assert_eq!(size_of::<ScanFrame>(), 8 + 8 + 4 + 4 + 4 * BEAMS + 4 + 6 + 6);
        assert_eq!(size_of::<FeatureFrame>(), 8 + 8 + 4 + 4 + 2 + 2 + 2 * MAX_TOP_N + 4 + 6 + 2 + 4 * MAX_UNITS);
        assert_eq!(size_of::<MotorCommand>(), 48);
        assert_eq!(align_of::<ScanFrame>(), 8);
        assert_eq!(size_of::<PoseFrame>(), 56);
        assert_eq!(size_of::<EpisodeRecord>(), 80);
    }

    #[test]
    fn reset_and_mode_codes_round_trip() {
        for k in [ResetKind::None, ResetKind::Start, ResetKind::Pose, ResetKind::RandomFree, ResetKind::Halt] {
            assert_eq!(ResetKind::from_u8(k as u8), Some(k));
        }
        assert_eq!(ResetKind::from_u8(9), None);
        for op in [ClockOp::Pause, ClockOp::Resume, ClockOp::Step, ClockOp::Rtf, ClockOp::Stop] {
            assert_eq!(ClockControl::new(1, op, 0, 0.0).op(), Ok(op));
        }
        assert_eq!(ClockOp::try_from(5), Err(5));
        for m in [ClockMode::Headless, ClockMode::Paced, ClockMode::Paused, ClockMode::Stopped] {
            assert_eq!(ClockMode::from_u8(m as u8), Some(m));
        }
    }

    #[test]
    fn feature_frame_slices_respect_lengths() {
        let mut f = FeatureFrame { units: 3, top_n_len: 2, ..Default::default() };
        f.top_n[0] = 2;
        f.top_n[1] = 0;
        f.activations[..3].copy_from_slice(&[0.1, 0.2, 0.9]);
        assert_eq!(f.top_n(), &[2, 0]);
        assert_eq!(f.activations(), &[0.1, 0.2, 0.9]);
    }
}
