//! `S` independent robots ("slots") in one map, stepped together (`ARCHITECTURE.md`, "The tick").
//!
//! Slot `k` serves trial `trials[k]` and draws from the streams
//! `seed::stream(run_seed, trials[k], Motor | Laser | Reset)`, so what a robot does depends
//! only on the run seed and its trial, never on which slot hosts it.
//!
//! A tick (`step`) per slot: apply the command — a reset ([`ResetKind`]) or a drive of
//! `(v, ω)` with Eq. 6 noise for one Euler step; a drive whose swept disc would touch a wall
//! is undone entirely (pose unchanged) and raises `stall`, as Stage does (or keeps only its
//! turn: [`Collision`]) — then set the
//! slot's episode to the command's, then scan where the robot now is: `Scan[tick]`. A robot
//! whose pose has not changed by a bit since its last scan (a stalled drive) is not cast again:
//! the exact ranges are a function of the pose, so its last ones are the same bits, and only
//! the noise is drawn anew.

use crate::error::SimError;
use crate::geom::Pose2;
use crate::laser::{Laser, LaserScratch, NoiseScratch};
use crate::map::Map;
use crate::motion::{compass_sector, euler, noisy_command};
use soda_shared::config::{Collision, SimConfig, Validate};
use soda_shared::msg::{BEAMS, MotorCommand, PoseFrame, ResetKind, ScanFrame, Tile};
use soda_shared::seed::{Purpose, SodaRng, stream};
use std::sync::Arc;

#[derive(Debug, Clone)]
struct Slot {
    pose: Pose2,
    episode: u32,
    stall: bool,
    motor: SodaRng,
    laser: SodaRng,
    reset: SodaRng,
    rejected_resets: u64,
    /// The exact ranges of its last scan and the pose they were cast from: a robot that did
    /// not move (a stalled drive, a reset to where it stands) reads them again, the same bits
    /// as a new cast, which is a function of the pose alone.
    exact: [f64; BEAMS],
    exact_from: Option<Pose2>,
}

/// The robots of one pipeline and the map they share.
#[derive(Debug, Clone)]
pub struct World {
    map: Arc<Map>,
    cfg: SimConfig,
    tile_size: Option<f64>,
    laser: Laser,
    scratch: LaserScratch,
    noise: NoiseScratch,
    run_id: u64,
    tick: u64,
    slots: Vec<Slot>,
}

impl World {
    /// A world of `trials.len()` slots, every one at `map.start`, tick 0, episode 0.
    ///
    /// Position tiles are reported if `cfg.tile_size` is set, else if the map sets one.
    pub fn new(map: Arc<Map>, cfg: &SimConfig, run_id: u64, run_seed: u64, trials: &[u64]) -> Result<World, SimError> {
        cfg.validate().map_err(|i| SimError::Config { field: i.field, problem: i.problem, fix: i.fix })?;
        if trials.is_empty() {
            return Err(SimError::NoSlots);
        }
        let start = map.start;
        if !map.is_free(start.x, start.y, cfg.robot_radius) {
            return Err(SimError::StartNotFree {
                map: map.name.clone(),
                x: start.x,
                y: start.y,
                radius: cfg.robot_radius,
            });
        }
        let slots = trials
            .iter()
            .map(|&t| Slot {
                pose: start,
                episode: 0,
                stall: false,
                motor: stream(run_seed, t, Purpose::Motor),
                laser: stream(run_seed, t, Purpose::Laser),
                reset: stream(run_seed, t, Purpose::Reset),
                rejected_resets: 0,
                exact: [0.0; BEAMS],
                exact_from: None,
            })
            .collect();
        Ok(World {
            laser: Laser::new(&cfg.laser),
            scratch: LaserScratch::new(&map),
            noise: NoiseScratch::default(),
            tile_size: cfg.tile_size.or(map.tile_size),
            map,
            cfg: cfg.clone(),
            run_id,
            tick: 0,
            slots,
        })
    }

    pub fn slots(&self) -> usize {
        self.slots.len()
    }

    pub fn tick(&self) -> u64 {
        self.tick
    }

    pub fn map(&self) -> &Arc<Map> {
        &self.map
    }

    pub fn laser(&self) -> &Laser {
        &self.laser
    }

    pub fn pose(&self, slot: usize) -> Pose2 {
        self.slots[slot].pose
    }

    /// How many `ResetKind::Pose` commands this slot refused because the pose was not free
    /// for the robot (the robot then stays where it is, stalled).
    pub fn rejected_resets(&self, slot: usize) -> u64 {
        self.slots[slot].rejected_resets
    }

    /// `Scan[0]`: every slot scans where it stands; nothing moves and the tick stays.
    ///
    /// # Panics
    /// If `scans.len()` is not the number of slots.
    pub fn observe(&mut self, scans: &mut [ScanFrame]) {
        assert_eq!(scans.len(), self.slots.len(), "observe: one ScanFrame per slot");
        for (k, s) in scans.iter_mut().enumerate() {
            self.scan(k, s);
        }
    }

    /// One tick: `tick += 1`, apply `commands[k]` to slot `k`, write `Scan[tick]` to `scans[k]`.
    ///
    /// # Panics
    /// On what [`World::try_step`] reports as an error.
    pub fn step(&mut self, commands: &[MotorCommand], scans: &mut [ScanFrame]) {
        if let Err(e) = self.try_step(commands, scans) {
            panic!("World::step: {e}");
        }
    }

    /// [`World::step`], refusing (before changing anything) a batch of the wrong length, an
    /// unknown reset code or a velocity that is not finite.
    pub fn try_step(&mut self, commands: &[MotorCommand], scans: &mut [ScanFrame]) -> Result<(), SimError> {
        let n = self.slots.len();
        if commands.len() != n {
            return Err(SimError::Slots { what: "commands", got: commands.len(), slots: n });
        }
        if scans.len() != n {
            return Err(SimError::Slots { what: "scans", got: scans.len(), slots: n });
        }
        for (k, c) in commands.iter().enumerate() {
            if c.reset_kind().is_none() {
                return Err(SimError::ResetCode { slot: k, code: c.reset });
            }
            if !(c.v.is_finite() && c.omega.is_finite()) {
                return Err(SimError::NotFinite { slot: k, v: c.v, omega: c.omega });
            }
        }
        self.tick += 1;
        for k in 0..n {
            if commands[k].reset_kind() == Some(ResetKind::Halt) {
                self.halt(k, &commands[k], &mut scans[k]);
                continue;
            }
            self.apply(k, &commands[k]);
            self.scan(k, &mut scans[k]);
        }
        Ok(())
    }

    /// [`ResetKind::Halt`]: nothing moves, nothing is sensed, no random number is drawn; the
    /// frame keeps its last readings and gets this tick's header and `halted = 1`.
    fn halt(&mut self, k: usize, c: &MotorCommand, out: &mut ScanFrame) {
        let slot = &mut self.slots[k];
        slot.stall = false;
        slot.episode = c.episode;
        self.header(k, out);
        out.halted = 1;
    }

    /// This tick's header and the slot's episode and stall bit.
    fn header(&self, k: usize, out: &mut ScanFrame) {
        let slot = &self.slots[k];
        out.run_id = self.run_id;
        out.tick = self.tick;
        out.slot = k as u32;
        out.episode = slot.episode;
        out.stall = slot.stall as u8;
    }

    fn apply(&mut self, k: usize, c: &MotorCommand) {
        let radius = self.cfg.robot_radius;
        let map = &*self.map;
        let slot = &mut self.slots[k];
        slot.stall = false;
        match c.reset_kind().expect("checked by try_step") {
            ResetKind::None => {
                let (v, w) = noisy_command(&self.cfg.motor_noise, c.v as f64, c.omega as f64, &mut slot.motor);
                let next = euler(slot.pose, v, w, self.cfg.tick_seconds);
                if map.path_is_free(slot.pose.position(), next.position(), radius) {
                    slot.pose = next;
                } else {
                    if self.cfg.collision == Collision::KeepTurn {
                        slot.pose.theta = next.theta;
                    }
                    slot.stall = true;
                }
            }
            ResetKind::Start => slot.pose = map.start,
            ResetKind::Pose => {
                let [x, y, t] = c.reset_pose.map(f64::from);
                if x.is_finite() && y.is_finite() && t.is_finite() && map.is_free(x, y, radius) {
                    slot.pose = Pose2::new(x, y, crate::geom::wrap_angle(t));
                } else {
                    tracing::warn!(slot = k, x, y, "reset pose is not free for the robot; the robot stays where it is");
                    slot.rejected_resets += 1;
                    slot.stall = true;
                }
            }
            ResetKind::RandomFree => slot.pose = map.random_free_pose(&mut slot.reset, radius),
            // `try_step` hands halted slots to `halt`.
            ResetKind::Halt => {}
        }
        slot.episode = c.episode;
    }

    fn scan(&mut self, k: usize, out: &mut ScanFrame) {
        let slot = &mut self.slots[k];
        let pose = slot.pose;
        if !slot.exact_from.is_some_and(|q| q.same_bits(pose)) {
            self.laser.cast(&self.map, pose, &mut self.scratch, &mut slot.exact);
            slot.exact_from = Some(pose);
        }
        self.laser.add_noise(&slot.exact, &mut slot.laser, &mut self.noise, &mut out.ranges);
        self.header(k, out);
        out.compass = compass_sector(pose.theta);
        out.in_goal = self.map.in_goal(pose.x, pose.y) as u8;
        out.tile = self.tile_of(pose);
        out.halted = 0;
    }

    /// The position tile: `⌊(x − min_x)/size + s⌋`, `⌊(y − min_y)/size + s⌋`, s = `tile_shift`.
    fn tile_of(&self, p: Pose2) -> Tile {
        match self.tile_size {
            None => Tile::default(),
            Some(size) => {
                let (x0, y0, _, _) = self.map.bounds();
                let s = self.cfg.tile_shift;
                let ix = ((p.x - x0) / size + s).floor().clamp(0.0, u16::MAX as f64) as u16;
                let iy = ((p.y - y0) / size + s).floor().clamp(0.0, u16::MAX as f64) as u16;
                Tile { present: 1, _pad: 0, x: ix, y: iy }
            }
        }
    }

    /// Ground truth for observers, one frame per slot.
    ///
    /// # Panics
    /// If `out.len()` is not the number of slots.
    pub fn write_poses(&self, out: &mut [PoseFrame]) {
        assert_eq!(out.len(), self.slots.len(), "write_poses: one PoseFrame per slot");
        for (k, (s, o)) in self.slots.iter().zip(out.iter_mut()).enumerate() {
            *o = PoseFrame {
                run_id: self.run_id,
                tick: self.tick,
                slot: k as u32,
                episode: s.episode,
                x: s.pose.x,
                y: s.pose.y,
                theta: s.pose.theta,
                stall: s.stall as u8,
                in_goal: self.map.in_goal(s.pose.x, s.pose.y) as u8,
                _pad: [0; 6],
            };
        }
    }
}

#[cfg(test)]
mod tests;
