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
use crate::index::Extent;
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

/// Maps with fewer walls are swept whole: culling would cost more than it saves.
const CULL_MIN_WALLS: usize = 256;
/// Radius of the first pass of a culled cast, m.
const NEAR: f64 = 0.7;
/// Slack on every "this cannot be nearer" test, m: far above the rounding of any range.
const MARGIN: f64 = 1e-6;
/// Beams per block of the first pass's bounds.
const BLOCK_BEAMS: usize = 6;
const BLOCKS: usize = BEAMS.div_ceil(BLOCK_BEAMS);

/// Per-world scratch for the sweep: which walls this scan has already swept, and the first
/// pass's ranges.
#[derive(Debug, Clone)]
pub struct LaserScratch {
    stamp: Vec<u32>,
    generation: u32,
    near: [f64; BEAMS],
}

impl LaserScratch {
    pub fn new(map: &Map) -> Self {
        Self { stamp: vec![0; map.walls().len()], generation: 0, near: [0.0; BEAMS] }
    }

    /// A fresh stamp: no wall carries it yet.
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
    ///
    /// On maps of many walls (grids from SLAM) most walls within range are hidden behind
    /// nearer ones. A first pass sweeps the walls within [`NEAR`] into bounds on the ranges;
    /// the second sweeps every wall in range in the usual order but skips each cell whose
    /// walls' extent, and each wall, is farther than the bound of every beam that can reach
    /// it. Such a wall is farther than the nearest wall of each of its beams (by [`MARGIN`],
    /// far above rounding), so it never gives a beam its range: whether a beam meets it or
    /// not, the ranges are those of the full sweep, bit for bit (`Laser::cast_full` is the
    /// reference the tests hold it to).
    pub fn cast(&self, map: &Map, pose: Pose2, scratch: &mut LaserScratch, out: &mut [f64; BEAMS]) {
        if map.walls().len() < CULL_MIN_WALLS {
            return self.cast_full(map, pose, scratch, out);
        }
        out.fill(self.max_range);
        let p = pose.position();
        let sc = pose.theta.sin_cos();
        let walls = map.walls();
        let max_sq = self.max_range * self.max_range;
        let g1 = scratch.next_generation();
        let LaserScratch { stamp, near, .. } = &mut *scratch;
        near.fill(self.max_range);
        map.wall_grid().for_each_near(p, NEAR.min(self.max_range), |w| {
            let w = w as usize;
            if stamp[w] != g1 {
                stamp[w] = g1;
                let (a, b) = walls[w];
                if point_segment_dist_sq(p, a, b) < max_sq {
                    self.sweep_wall(p, sc, a, b, near, None);
                }
            }
        });
        let mut bound = [0.0f64; BLOCKS];
        for (b, ranges) in bound.iter_mut().zip(near.chunks(BLOCK_BEAMS)) {
            *b = ranges.iter().fold(0.0f64, |m, &r| m.max(r)) + MARGIN;
        }
        let any = bound.iter().fold(0.0f64, |m, &b| m.max(b));
        let any_sq = any * any;
        let g2 = scratch.next_generation();
        let stamp = &mut scratch.stamp;
        map.wall_grid().for_each_cell_near(p, self.max_range, |extent, cell| {
            if self.out_of_reach(extent, p, sc, &bound, any) {
                return;
            }
            for &w in cell {
                let w = w as usize;
                if stamp[w] == g2 {
                    continue;
                }
                stamp[w] = g2;
                let (a, b) = walls[w];
                let d2 = point_segment_dist_sq(p, a, b);
                if d2 < max_sq && d2 < any_sq {
                    self.sweep_wall(p, sc, a, b, out, Some((d2, &bound)));
                }
            }
        });
    }

    /// The exact ranges from `pose` by sweeping every wall within range (no culling).
    pub fn cast_full(&self, map: &Map, pose: Pose2, scratch: &mut LaserScratch, out: &mut [f64; BEAMS]) {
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
            self.sweep_wall(p, sc, a, b, out, None);
        });
    }

    /// The beams from `from` to `to` (radians from the heading, `from ≤ to`), widened by the
    /// bound on [`fast_atan2`]'s error so no beam a wall there meets is left out.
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
    /// With `cull = Some((d2, bound))` (`d2` the wall's squared distance from `p`), beams whose
    /// block's bound the wall is not nearer than are left alone: it cannot give them a range.
    #[inline(always)]
    fn sweep_wall(
        &self,
        p: P2,
        (s, c): (f64, f64),
        a: P2,
        b: P2,
        out: &mut [f64; BEAMS],
        cull: Option<(f64, &[f64; BLOCKS])>,
    ) {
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
            self.sweep_beams(&wall, lo, hi, out, cull);
        } else {
            // The shorter arc runs through the robot's back (±π).
            self.sweep_beams(&wall, hi, PI, out, cull);
            self.sweep_beams(&wall, -PI, lo, out, cull);
        }
    }

    /// The beams from `from` to `to` that meet `wall` nearer than their range now (see
    /// [`Laser::sweep_wall`] for `cull`).
    #[inline(always)]
    fn sweep_beams(
        &self,
        wall: &RayWall,
        from: f64,
        to: f64,
        out: &mut [f64; BEAMS],
        cull: Option<(f64, &[f64; BLOCKS])>,
    ) {
        let Some((k0, k1)) = self.beams(from, to) else { return };
        if let Some((d2, bound)) = cull {
            let r = bound[k0 / BLOCK_BEAMS..=k1 / BLOCK_BEAMS].iter().fold(0.0f64, |m, &b| m.max(b));
            if d2 >= r * r {
                return;
            }
        }
        for (d, o) in self.dirs[k0..=k1].iter().zip(&mut out[k0..=k1]) {
            if let Some(t) = wall.nearer(*d, *o) {
                *o = t;
            }
        }
    }

    /// Whether everything in `e` is farther than the bound of every beam that can reach it
    /// (`bound` per block of beams, `any` their largest).
    #[inline]
    fn out_of_reach(&self, e: &Extent, p: P2, (s, c): (f64, f64), bound: &[f64; BLOCKS], any: f64) -> bool {
        let d2 = e.dist_sq(p);
        if d2 == 0.0 {
            return false;
        }
        if d2 >= any * any {
            return true;
        }
        let angle = |x: f64, y: f64| {
            let (dx, dy) = (x - p.x, y - p.y);
            fast_atan2(-s * dx + c * dy, c * dx + s * dy)
        };
        // A box without `p` spans less than π around the direction of its centre: the corners'
        // angles from that direction bound the arc (near π the arc is in doubt: keep the box).
        let mid = angle((e.x0 + e.x1) / 2.0, (e.y0 + e.y1) / 2.0);
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for (x, y) in [(e.x0, e.y0), (e.x1, e.y0), (e.x0, e.y1), (e.x1, e.y1)] {
            let rel = crate::geom::wrap_angle(angle(x, y) - mid);
            lo = lo.min(rel);
            hi = hi.max(rel);
        }
        if hi - lo >= PI - 4.0 * ATAN_ERR {
            return false;
        }
        let reach = |from: f64, to: f64| {
            self.beams(from, to).map_or(0.0, |(k0, k1)| {
                bound[k0 / BLOCK_BEAMS..=k1 / BLOCK_BEAMS].iter().fold(0.0f64, |m, &b| m.max(b))
            })
        };
        // The arc `mid + [lo, hi]` may run past ±π: the beams there are a turn away.
        let (lo, hi) = (mid + lo, mid + hi);
        let r = reach(lo, hi).max(reach(lo + 2.0 * PI, hi + 2.0 * PI)).max(reach(lo - 2.0 * PI, hi - 2.0 * PI));
        d2 >= r * r
    }

    /// Applies the noise stages to the hits of `ranges` and writes them as `f32`.
    pub fn add_noise(&self, ranges: &[f64; BEAMS], rng: &mut impl Rng, out: &mut [f32; BEAMS]) {
        for (o, &r) in out.iter_mut().zip(ranges) {
            if r >= self.max_range {
                *o = self.max_range as f32;
                continue;
            }
            let mut r = r;
            for &(sigma, q, inv_q) in &self.noise {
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
