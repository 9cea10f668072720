//! The robot and its world (paper §4.1).

use super::{Invalid, Validate, non_negative, positive};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Everything the simulator needs besides the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Radius of the robot's disc footprint, m. A Pioneer 2DX (0.44 × 0.38 m, Stage's
    /// `pioneer.inc`) fits a 0.2 m disc closely enough.
    pub robot_radius: f64,
    /// u¹, the forward motor basis, m/s: 250 mm/s in the T-maze, 500 mm/s in ACES (§4.1, §4.4).
    pub forward_speed: f64,
    /// u², the turning motor basis, degrees per second: 20°/s (§4.1).
    pub turn_rate_deg: f64,
    /// Duration of one tick, s: the robot takes commands 10 times a second (§4.1).
    pub tick_seconds: f64,
    /// The motors' noise (Eq. 6).
    pub motor_noise: MotorNoise,
    /// The laser rangefinder (§4.1).
    pub laser: LaserConfig,
    /// Side of the square position tiles given to the agent, m (ACES: 10 m, §4.4); none by default.
    pub tile_size: Option<f64>,
    /// Where the tiling starts, in tiles: the grid's lines lie at the walls' lower-left corner
    /// minus this fraction of a tile, on both axes (0 to 1, no unit). §4.4 gives only the
    /// tiles' size: 0 (the default) starts them at the corner.
    pub tile_shift: f64,
    /// What a drive whose swept disc would touch a wall does.
    pub collision: Collision,
}

/// The response to a colliding drive. Either way the step is flagged stalled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum Collision {
    /// The whole move is undone, turn included, as Stage reverts a colliding move
    /// (`model_position.cc`).
    #[default]
    Undo,
    /// The translation is undone and the turn kept, so a robot touching a wall can turn away
    /// even when Eq. 6's noise gives its pure turn some forward speed.
    KeepTurn,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            robot_radius: 0.2,
            forward_speed: 0.25,
            turn_rate_deg: 20.0,
            tick_seconds: 0.1,
            motor_noise: MotorNoise::default(),
            laser: LaserConfig::default(),
            tile_size: None,
            tile_shift: 0.0,
            collision: Collision::Undo,
        }
    }
}

impl SimConfig {
    /// The ACES building's robot (§4.4): 500 mm/s forward, 10 m position tiles.
    pub fn aces() -> Self {
        Self { forward_speed: 0.5, tile_size: Some(10.0), ..Self::default() }
    }

    /// u², rad/s.
    pub fn turn_rate(&self) -> f64 {
        self.turn_rate_deg.to_radians()
    }
}

impl Validate for SimConfig {
    fn validate(&self) -> Result<(), Invalid> {
        positive("robot_radius", self.robot_radius)?;
        positive("forward_speed", self.forward_speed)?;
        positive("turn_rate_deg", self.turn_rate_deg)?;
        positive("tick_seconds", self.tick_seconds)?;
        if let Some(t) = self.tile_size {
            positive("tile_size", t)?;
        }
        if !(0.0..1.0).contains(&self.tile_shift) {
            return Err(Invalid::new(
                "tile_shift",
                format!("is {}", self.tile_shift),
                "use a fraction of a tile from 0 (the default) up to, not including, 1 (half a tile: 0.5)",
            ));
        }
        self.motor_noise.validate()?;
        self.laser.validate()
    }
}

/// Eq. 6: `v̂ ~ N(v, k_vv|v| + k_vω|ω|)`, `ω̂ ~ N(ω, k_ωv|v| + k_ωω|ω|)`, the second argument a
/// standard deviation, in SI units (m/s, rad/s). The paper's constants are (0.1, 0.1, 0.2, 0.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct MotorNoise {
    /// Off gives exact motion (for tests).
    pub enabled: bool,
    /// k_vv: standard deviation of the forward speed per unit of |v|, (m/s)/(m/s), no unit: 0.1.
    pub k_vv: f64,
    /// k_vω: standard deviation of the forward speed per unit of |ω|, (m/s)/(rad/s) = m: 0.1.
    pub k_vw: f64,
    /// k_ωv: standard deviation of the turn rate per unit of |v|, (rad/s)/(m/s) = rad/m: 0.2.
    pub k_wv: f64,
    /// k_ωω: standard deviation of the turn rate per unit of |ω|, (rad/s)/(rad/s), no unit: 0.1.
    pub k_ww: f64,
}

impl Default for MotorNoise {
    fn default() -> Self {
        Self { enabled: true, k_vv: 0.1, k_vw: 0.1, k_wv: 0.2, k_ww: 0.1 }
    }
}

impl Validate for MotorNoise {
    fn validate(&self) -> Result<(), Invalid> {
        non_negative("motor_noise.k_vv", self.k_vv)?;
        non_negative("motor_noise.k_vw", self.k_vw)?;
        non_negative("motor_noise.k_wv", self.k_wv)?;
        non_negative("motor_noise.k_ww", self.k_ww)
    }
}

/// The laser rangefinder: 180 beams (fixed by the message layout) over `fov_deg`, spaced as
/// Stage spaces them, `fov / (n − 1)`, end beams at ±fov/2 (§4.1; Stage `model_ranger.cc`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct LaserConfig {
    /// Field of view, degrees: the forward semicircle.
    pub fov_deg: f64,
    /// Maximum range, m: 8000 mm; a miss reads this (§4.1).
    pub max_range: f64,
    /// "Alternately adding Gaussian error and rounding", applied per beam, in order (§4.1):
    /// each stage adds N(0, sigma) then rounds to a multiple of round_to, both in m.
    pub noise: Vec<NoiseStage>,
}

impl Default for LaserConfig {
    fn default() -> Self {
        Self {
            fov_deg: 180.0,
            max_range: 8.0,
            noise: vec![NoiseStage { sigma: 0.005, round_to: 0.001 }, NoiseStage { sigma: 0.01, round_to: 0.01 }],
        }
    }
}

impl Validate for LaserConfig {
    fn validate(&self) -> Result<(), Invalid> {
        positive("laser.fov_deg", self.fov_deg)?;
        if self.fov_deg > 360.0 {
            return Err(Invalid::new("laser.fov_deg", format!("is {}", self.fov_deg), "use at most 360"));
        }
        positive("laser.max_range", self.max_range)?;
        for (i, s) in self.noise.iter().enumerate() {
            non_negative(&format!("laser.noise[{i}].sigma"), s.sigma)?;
            non_negative(&format!("laser.noise[{i}].round_to"), s.round_to)?;
        }
        Ok(())
    }
}

/// One stage of laser noise: add `N(0, sigma)`, then round to a multiple of `round_to`
/// (0 means no rounding). Metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NoiseStage {
    /// Standard deviation of the Gaussian error added to each beam, m.
    pub sigma: f64,
    /// The beam is then rounded to a multiple of this, m (0: no rounding).
    pub round_to: f64,
}
