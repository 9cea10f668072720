//! The laser rangefinder: 180 beams over the forward semicircle, and its noise (§4.1).
//!
//! Beam `k` points at `β_k = −fov/2 + k·fov/(n − 1)` from the heading (Stage's spacing: beam 0
//! at −90°, the robot's right; beam 179 at +90°, its left), from the robot's centre. Its
//! exact range is the least `t` over the walls of [`RayWall`], or `max_range` if no wall is
//! nearer (a miss).
//!
//! **Segment sweep.** Rather than cast each beam against each wall, each wall within
//! `max_range` (found through the map's wall grid) is moved into the robot's frame; the
//! angles of its two ends bound the beams it can meet (the shorter arc between them, split
//! in two if it crosses the robot's back), and only those beams, the interval widened by
//! the error bound of [`fast_atan2`], are intersected with it. Each wall costs two
//! approximate `atan2` and one ray–segment solve per beam it subtends, so a scan costs about
//! `walls nearby + beams × walls per beam`, all on fixed-size arrays.
//!
//! **Noise** (§4.1, "alternately adding Gaussian error and rounding"): for each stage in
//! order, `r ← round(r + σ·z, q)` with `z ~ N(0, 1)` and `round(x, q) = q·⌊x·(1/q)⌉` (nearest,
//! ties to even; no rounding if `q = 0`), then `r` is clamped to `[0, max_range]`. Misses are exact: a miss reads
//! `max_range`, as Stage's does, and draws no noise.

use crate::geom::{P2, Pose2, RayWall, V2, fast_atan2, point_segment_dist_sq};
use crate::map::Map;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use soda_shared::config::{LaserConfig, NoiseStage};
use soda_shared::msg::BEAMS;
use std::f64::consts::PI;

/// Bound on [`fast_atan2`]'s error (0.0016), with a margin, rad.
const ATAN_ERR: f64 = 0.0025;

/// A laser with its beam directions precomputed in the robot's frame.
#[derive(Debug, Clone)]
pub struct Laser {
    /// `(cos β_k, sin β_k)`.
    dirs: [V2; BEAMS],
    first: f64,
    step: f64,
    max_range: f64,
    /// `(σ, q, 1/q)` of each noise stage (`1/q` = 0 when `q` = 0: no rounding).
    noise: Vec<(f64, f64, f64)>,
}

/// Per-world scratch for the sweep: which walls this scan has already swept.
#[derive(Debug, Clone)]
pub struct LaserScratch {
    stamp: Vec<u32>,
    generation: u32,
}

impl LaserScratch {
    pub fn new(map: &Map) -> Self {
        Self { stamp: vec![0; map.walls().len()], generation: 0 }
    }

    /// A fresh stamp for a scan: no wall carries it yet.
    fn next_generation(&mut self) -> u32 {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            // After 2³² passes the stamps wrap: clear them so no wall looks already swept.
            self.stamp.fill(0);
            self.generation = 1;
        }
        self.generation
    }
}

impl Laser {
    pub fn new(cfg: &LaserConfig) -> Self {
        let fov = cfg.fov_deg.to_radians();
        let first = -fov / 2.0;
        let step = fov / (BEAMS as f64 - 1.0);
        let mut dirs = [V2::zeros(); BEAMS];
        for (k, d) in dirs.iter_mut().enumerate() {
            let b = first + k as f64 * step;
            *d = V2::new(b.cos(), b.sin());
        }
        let noise = cfg
            .noise
            .iter()
            .map(|s: &NoiseStage| (s.sigma, s.round_to, if s.round_to > 0.0 { 1.0 / s.round_to } else { 0.0 }))
            .collect();
        Self { dirs, first, step, max_range: cfg.max_range, noise }
    }

    /// Angle of beam `k` from the heading, radians.
    pub fn beam_angle(&self, k: usize) -> f64 {
        self.first + k as f64 * self.step
    }

    pub fn max_range(&self) -> f64 {
        self.max_range
    }

    /// The exact ranges from `pose` (no noise), by the segment sweep.
    pub fn cast(&self, map: &Map, pose: Pose2, scratch: &mut LaserScratch, out: &mut [f64; BEAMS]) {
        out.fill(self.max_range);
        let generation = scratch.next_generation();
        let p = pose.position();
        let sc = pose.theta.sin_cos();
        let walls = map.walls();
        let max_sq = self.max_range * self.max_range;
        map.wall_grid().for_each_near(p, self.max_range, |w| {
            let w = w as usize;
            if scratch.stamp[w] == generation {
                return;
            }
            scratch.stamp[w] = generation;
            let (a, b) = walls[w];
            if point_segment_dist_sq(p, a, b) >= max_sq {
                return;
            }
            self.sweep_wall(p, sc, a, b, out);
        });
    }

    /// The beams from `from` to `to` (radians from the heading, `from ≤ to`), widened by the
    /// bound on [`fast_atan2`]'s error so no beam the wall meets is skipped.
    #[inline(always)]
    fn beams(&self, from: f64, to: f64) -> Option<(usize, usize)> {
        let last = BEAMS as i64 - 1;
        let (from, to) = (from - ATAN_ERR - self.first, to + ATAN_ERR - self.first);
        if to < 0.0 || from > last as f64 * self.step {
            return None;
        }
        Some((floor_index(from / self.step, last), ceil_index(to / self.step, last)))
    }

    /// Lowers `out`'s ranges where the wall `a b` is nearer (`sc` = sin, cos of the heading).
    #[inline(always)]
    fn sweep_wall(&self, p: P2, (s, c): (f64, f64), a: P2, b: P2, out: &mut [f64; BEAMS]) {
        // Into the robot's frame: rotate by −θ.
        let to_local = |q: P2| {
            let d = q - p;
            V2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
        };
        let (la, lb) = (to_local(a), to_local(b));
        let wall = RayWall::new(la, lb - la);
        let aa = fast_atan2(la.y, la.x);
        let ab = fast_atan2(lb.y, lb.x);
        let (lo, hi) = if aa <= ab { (aa, ab) } else { (ab, aa) };
        if hi - lo <= PI {
            self.sweep_beams(&wall, lo, hi, out);
        } else {
            // The shorter arc runs through the robot's back (±π).
            self.sweep_beams(&wall, hi, PI, out);
            self.sweep_beams(&wall, -PI, lo, out);
        }
    }

    /// The beams from `from` to `to` that meet `wall` nearer than their range now.
    #[inline(always)]
    fn sweep_beams(&self, wall: &RayWall, from: f64, to: f64, out: &mut [f64; BEAMS]) {
        let Some((k0, k1)) = self.beams(from, to) else { return };
        for (d, o) in self.dirs[k0..=k1].iter().zip(&mut out[k0..=k1]) {
            if let Some(t) = wall.nearer(*d, *o) {
                *o = t;
            }
        }
    }

    /// Applies the noise stages to the hits of `ranges` and writes them as `f32`.
    pub fn add_noise(&self, ranges: &[f64; BEAMS], rng: &mut impl Rng, out: &mut [f32; BEAMS]) {
        // The usual one or two stages as fixed-size arrays, so the stage loop unrolls: the
        // same draws and the same operations in the same order as the general loop.
        match self.noise[..] {
            [a] => self.noise_stages(&[a], ranges, rng, out),
            [a, b] => self.noise_stages(&[a, b], ranges, rng, out),
            _ => self.noise_stages(&self.noise[..], ranges, rng, out),
        }
    }

    #[inline(always)]
    fn noise_stages<S: AsRef<[(f64, f64, f64)]> + ?Sized>(
        &self,
        stages: &S,
        ranges: &[f64; BEAMS],
        rng: &mut impl Rng,
        out: &mut [f32; BEAMS],
    ) {
        let stages = stages.as_ref();
        for (o, &r) in out.iter_mut().zip(ranges) {
            if r >= self.max_range {
                *o = self.max_range as f32;
                continue;
            }
            let mut r = r;
            for &(sigma, q, inv_q) in stages {
                let z: f64 = StandardNormal.sample(rng);
                r += sigma * z;
                if q > 0.0 {
                    r = round_half_even(r * inv_q) * q;
                }
            }
            *o = r.clamp(0.0, self.max_range) as f32;
        }
    }
}

/// `⌊x⌋` clamped to `0..=last`. `f64::floor` is a libm call on baseline x86-64; for `x > 0`
/// truncation is the floor, and every `x ≤ 0` (and NaN) clamps to 0 as the floor does.
#[inline(always)]
fn floor_index(x: f64, last: i64) -> usize {
    if x > 0.0 { (x as i64).min(last) as usize } else { 0 }
}

/// `⌈x⌉` clamped to `0..=last`, as [`floor_index`] without the libm call.
#[inline(always)]
fn ceil_index(x: f64, last: i64) -> usize {
    if x > 0.0 {
        let t = x as i64;
        (if (t as f64) < x { t.saturating_add(1) } else { t }).min(last) as usize
    } else {
        0
    }
}

/// Rounds to the nearest integer, ties to even, for `|x| < 2⁵¹`: adding and subtracting
/// 1.5·2⁵² leaves no fraction bits (IEEE round-to-nearest-even does the rounding). `f64::round`
/// is a libm call on baseline x86-64; this is two additions. Larger `|x|` (ranges of
/// 10¹³ steps) are already integers.
#[inline(always)]
fn round_half_even(x: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
    if x.abs() < 2_251_799_813_685_248.0 { (x + MAGIC) - MAGIC } else { x }
}

#[cfg(test)]
mod tests;
