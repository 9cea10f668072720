//! The laser rangefinder: 180 beams over the forward semicircle, and its noise (§4.1, in
//! `laser/noise.rs`: the stages, their draws, [`Laser::add_noise`]).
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
//! `walls nearby + beams × walls per beam`, all on fixed-size arrays. The walls are set up
//! four at a time (range test, frame change and both `atan2` in vector lanes, by selects
//! rather than branches), then swept one by one, each arc in whole chunks of four beams (the
//! beams a chunk adds lie beyond the arc's margin and miss). With a field of view of at
//! most 180° no beam points behind the robot, so a cell of the grid wholly behind it is passed
//! over before its walls are set up, and a wall wholly behind before its sweep.
//!
//! **Which walls.** On a SLAM grid (thousands of short walls) the walls come from the
//! robot's cell of the sector index (`sectors.rs`): for each sector of directions its beams
//! point into, the walls a beam from that cell in that sector can meet, nearest first, until
//! the next is at least as far as every range of the sector's beams. Elsewhere they come from
//! the map's wall grid, or, on a map of a few walls, are all of them.

use crate::geom::{P2, Pose2, RayWall, V2, fast_atan2, fast_atan2_lanes, point_segment_dist_sq};
use crate::map::Map;
use crate::sectors::{CellLists, SECTORS};
use soda_shared::config::LaserConfig;
use soda_shared::msg::BEAMS;
use std::f64::consts::{PI, TAU};
use std::ops::ControlFlow;

mod noise;
use noise::Draws;
pub use noise::NoiseScratch;

/// Bound on [`fast_atan2`]'s error (0.0016), with a margin, rad.
const ATAN_ERR: f64 = 0.0025;

/// A laser with its beam directions precomputed in the robot's frame.
#[derive(Debug, Clone)]
pub struct Laser {
    /// `cos β_k` and `sin β_k`, apart, so a wall's beams are swept in vector lanes.
    cos: [f64; BEAMS],
    sin: [f64; BEAMS],
    /// Whether the CPU has AVX (found once): the sweep then runs four beams a lane.
    avx: bool,
    first: f64,
    step: f64,
    /// `1 / step`: the beams of an arc come from a product, not a division (the arc's margin
    /// is far above the difference).
    inv_step: f64,
    max_range: f64,
    /// Whether every beam points ahead (`cos β_k ≥ 0`, a field of view of at most 180°): then
    /// nothing wholly behind the robot can meet a beam, and [`Self::cast`] passes it over.
    ahead_only: bool,
    /// `(σ, q, 1/q)` of each noise stage (`1/q` = 0 when `q` = 0: no rounding), and where its
    /// draws come from.
    noise: Vec<((f64, f64, f64), Draws)>,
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
    fn next_generation(&mut self) {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            // After 2³² passes the stamps wrap: clear them so no wall looks already swept.
            self.stamp.fill(0);
            self.generation = 1;
        }
    }
}

impl Laser {
    pub fn new(cfg: &LaserConfig) -> Self {
        let fov = cfg.fov_deg.to_radians();
        let first = -fov / 2.0;
        let step = fov / (BEAMS as f64 - 1.0);
        let beam = |k: usize| first + k as f64 * step;
        let (cos, sin) = (std::array::from_fn(|k| beam(k).cos()), std::array::from_fn(|k| beam(k).sin()));
        let noise = cfg.noise.iter().map(noise::stage).collect();
        let ahead_only = cos.iter().all(|&c| c >= 0.0);
        #[cfg(target_arch = "x86_64")]
        let avx = std::arch::is_x86_feature_detected!("avx");
        #[cfg(not(target_arch = "x86_64"))]
        let avx = false;
        Self { cos, sin, avx, first, step, inv_step: 1.0 / step, max_range: cfg.max_range, ahead_only, noise }
    }

    /// Angle of beam `k` from the heading, radians.
    pub fn beam_angle(&self, k: usize) -> f64 {
        self.first + k as f64 * self.step
    }

    pub fn max_range(&self) -> f64 {
        self.max_range
    }

    /// The exact ranges from `pose` (no noise): the least hit over every wall within
    /// range, each wall swept over the beams of its arc. On a map of a few walls (the T-maze)
    /// every wall is set up, without the index; on one whose cells hold few walls (hand-drawn
    /// ones: long walls) every wall the index finds near enough is swept; on one whose cells
    /// hold many (SLAM grids: many short walls), the walls of the robot's cell's sector lists
    /// (or, outside the map's bounds, the index's cells nearest first, culled). All give the
    /// same bits (the least `t` does not depend on the order of the walls, and a test compares
    /// each with sweeping every wall).
    pub fn cast(&self, map: &Map, pose: Pose2, scratch: &mut LaserScratch, out: &mut [f64; BEAMS]) {
        if map.walls().len() <= ALL_WALLS {
            self.cast_all(map, pose, out);
        } else if map.wall_grid().mean_walls() >= CULL_WALLS as f64 {
            match map.sector_lists(pose.position(), self.max_range) {
                Some(lists) => self.cast_sectors(map, pose, lists, scratch, out),
                None => self.cast_culled(map, pose, scratch, out),
            }
        } else {
            self.cast_swept(map, pose, scratch, out);
        }
    }

    /// [`Self::cast`] on a map of at most [`ALL_WALLS`] walls: every wall once, in batches, with
    /// no index and no stamps (those within range are swept).
    fn cast_all(&self, map: &Map, pose: Pose2, out: &mut [f64; BEAMS]) {
        out.fill(self.max_range);
        let (p, sc) = (pose.position(), pose.theta.sin_cos());
        let n = map.walls().len();
        for first in (0..n).step_by(SETUP) {
            let len = (n - first).min(SETUP);
            let mut batch = Batch { walls: std::array::from_fn(|j| (first + j.min(len - 1)) as u32), len };
            self.sweep_batch(map, p, sc, &mut batch, out);
        }
    }

    /// [`Self::cast`] by sweeping every wall within range.
    fn cast_swept(&self, map: &Map, pose: Pose2, scratch: &mut LaserScratch, out: &mut [f64; BEAMS]) {
        out.fill(self.max_range);
        scratch.next_generation();
        let (p, sc) = (pose.position(), pose.theta.sin_cos());
        let mut batch = Batch::default();
        map.wall_grid().for_each_near(p, self.max_range, |w| {
            if batch.take(w, scratch) {
                self.sweep_batch(map, p, sc, &mut batch, out);
            }
        });
        self.sweep_batch(map, p, sc, &mut batch, out);
    }

    /// Sweeps the walls of `batch` that lie within range of `p`, and empties it. Their set-up
    /// (the range test, both ends in the robot's frame and their angles) is done for
    /// [`SETUP`] walls at once, four lanes wide on AVX; then each wall near enough and not
    /// wholly behind is swept over the beams of its arc.
    fn sweep_batch(&self, map: &Map, p: P2, sc: (f64, f64), batch: &mut Batch, out: &mut [f64; BEAMS]) {
        let n = std::mem::take(&mut batch.len);
        if n == 0 {
            return;
        }
        // Lanes past `n` repeat the first wall: set up, never swept.
        let mut ends = Ends::default();
        for j in 0..SETUP {
            let (a, b) = map.walls()[batch.walls[if j < n { j } else { 0 }] as usize];
            (ends.ax[j], ends.ay[j], ends.bx[j], ends.by[j]) = (a.x, a.y, b.x, b.y);
        }
        let range_sq = self.max_range * self.max_range;
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `avx` is set only where the CPU has AVX.
        let s = if self.avx { unsafe { set_up_avx(p, sc, range_sq, &ends) } } else { set_up(p, sc, range_sq, &ends) };
        #[cfg(not(target_arch = "x86_64"))]
        let s = set_up(p, sc, range_sq, &ends);
        for j in 0..n {
            if s.near[j] && !(self.ahead_only && s.lax[j].max(s.lbx[j]) < -BEHIND) {
                let (la, lb) = (V2::new(s.lax[j], s.lay[j]), V2::new(s.lbx[j], s.lby[j]));
                let wall = RayWall::new(la, lb);
                // The two parts by hand: a loop over the array's options costs a scan a sixth more.
                let [first, second] = self.arc(s.aa[j], s.ab[j]);
                if let Some((k0, k1)) = first {
                    self.sweep_beams(&wall, k0..=k1, out);
                }
                if let Some((k0, k1)) = second {
                    self.sweep_beams(&wall, k0..=k1, out);
                }
            }
        }
    }

    /// [`Self::cast`] over the wall grid's cells, nearest first. A cell is passed over when
    /// no beam that points into it has its range beyond the cell's distance, and the scan
    /// ends when no beam's does beyond the bound of the cells left. Either is exact: a beam's
    /// nearest hit lies in some cell's box, that cell lists the wall hit, and a beam whose
    /// range is already shorter than that box's distance cannot be lowered by it.
    fn cast_culled(&self, map: &Map, pose: Pose2, scratch: &mut LaserScratch, out: &mut [f64; BEAMS]) {
        out.fill(self.max_range);
        scratch.next_generation();
        let (p, sc) = (pose.position(), pose.theta.sin_cos());
        let mut ring = f64::NEG_INFINITY;
        // A beam that reached beyond the last ring: while it still reaches beyond the next,
        // the scan goes on without looking at the others.
        let mut long = 0;
        map.wall_grid().cells_nearest_first(p, self.max_range, |cell| {
            if cell.bound > ring {
                ring = cell.bound;
                let limit = below(cell.bound);
                if out[long] < limit {
                    match out.iter().position(|&r| r >= limit) {
                        Some(k) => long = k,
                        None => return ControlFlow::Break(()),
                    }
                }
            }
            if self.ahead_only && behind(p, sc, cell.min, cell.max) {
                return ControlFlow::Continue(());
            }
            if cell.walls.len() >= CULL_WALLS && !self.may_lower(p, sc, cell.min, cell.max, out) {
                return ControlFlow::Continue(());
            }
            // The cell's walls in batches, all swept before the next cell is judged.
            let mut batch = Batch::default();
            for &w in cell.walls {
                if batch.take(w, scratch) {
                    self.sweep_batch(map, p, sc, &mut batch, out);
                }
            }
            self.sweep_batch(map, p, sc, &mut batch, out);
            ControlFlow::Continue(())
        });
    }

    /// [`Self::cast`] over the walls of the robot's cell's sector lists (`sectors.rs`):
    /// for each sector its beams point into, in beam order, the sector's walls nearest first,
    /// until the next one's lower bound is at least every range of the sector's beams. Exact: a
    /// beam's nearest hit is a wall of its sector's list, and the walls past the stop are at
    /// least that far from every point of the cell.
    fn cast_sectors(
        &self,
        map: &Map,
        pose: Pose2,
        lists: &CellLists,
        scratch: &mut LaserScratch,
        out: &mut [f64; BEAMS],
    ) {
        out.fill(self.max_range);
        scratch.next_generation();
        let (p, sc) = (pose.position(), pose.theta.sin_cos());
        let width = TAU / SECTORS as f64;
        // Beam k's world angle is `a0 + k·step`; a beam within rounding of a sector's edge may
        // fall in either sector (the lists' margins cover it).
        let a0 = (pose.theta + self.first).rem_euclid(TAU);
        let mut s = (a0 / width) as usize;
        let mut k = 0;
        let mut batch = Batch::default();
        while k < BEAMS {
            let end = ((s + 1) as f64 * width - a0) * self.inv_step;
            let kb = ceil_index(end, BEAMS as i64).saturating_sub(1).clamp(k, BEAMS - 1);
            let reach = |out: &[f64; BEAMS]| out[k..=kb].iter().fold(0.0f64, |m, &r| m.max(r));
            let mut limit = reach(out);
            for e in lists.sector(s % SECTORS) {
                if e.bound as f64 >= limit {
                    break;
                }
                if batch.take(e.wall, scratch) {
                    self.sweep_batch(map, p, sc, &mut batch, out);
                    limit = reach(out);
                }
            }
            k = kb + 1;
            s += 1;
        }
        self.sweep_batch(map, p, sc, &mut batch, out);
    }

    /// Whether a wall in the box `min..max` could lower a range of `out`: whether some beam
    /// pointing into the box has its range beyond the box's distance from `p`. The beams
    /// that point into a box seen from outside are those of its two diagonals' arcs.
    #[inline(always)]
    fn may_lower(&self, p: P2, sc: (f64, f64), min: P2, max: P2, out: &[f64; BEAMS]) -> bool {
        let dx = (min.x - p.x).max(p.x - max.x).max(0.0);
        let dy = (min.y - p.y).max(p.y - max.y).max(0.0);
        if dx == 0.0 && dy == 0.0 {
            return true;
        }
        let limit = below((dx * dx + dy * dy).sqrt());
        let corner = |x: f64, y: f64| to_local(p, sc, P2::new(x, y));
        let diagonals = [(corner(min.x, min.y), corner(max.x, max.y)), (corner(max.x, min.y), corner(min.x, max.y))];
        diagonals.iter().any(|&(a, b)| {
            self.arc_beams(a, b).into_iter().flatten().any(|(k0, k1)| out[k0..=k1].iter().any(|&r| r >= limit))
        })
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
        Some((floor_index(from * self.inv_step, last), ceil_index(to * self.inv_step, last)))
    }

    /// The beams that can meet the segment from `la` to `lb` (in the robot's frame): those
    /// of the shorter arc between its ends' angles, in two parts if it runs through the
    /// robot's back (±π).
    #[inline(always)]
    fn arc_beams(&self, la: V2, lb: V2) -> [Option<(usize, usize)>; 2] {
        self.arc(fast_atan2(la.y, la.x), fast_atan2(lb.y, lb.x))
    }

    /// [`Self::arc_beams`] from the ends' angles `aa` and `ab`.
    #[inline(always)]
    fn arc(&self, aa: f64, ab: f64) -> [Option<(usize, usize)>; 2] {
        let (lo, hi) = if aa <= ab { (aa, ab) } else { (ab, aa) };
        if hi - lo <= PI { [self.beams(lo, hi), None] } else { [self.beams(hi, PI), self.beams(-PI, lo)] }
    }

    /// Lowers the ranges of beams `ks` where `wall` is nearer.
    #[inline(always)]
    fn sweep_beams(&self, wall: &RayWall, ks: std::ops::RangeInclusive<usize>, out: &mut [f64; BEAMS]) {
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: `avx` is set only where the CPU has AVX.
            return unsafe { lower_chunks_avx(wall, *ks.start(), *ks.end(), &self.cos, &self.sin, out) };
        }
        wall.lower_each(&self.cos[ks.clone()], &self.sin[ks.clone()], &mut out[ks]);
    }

    /// The direction of beam `k`, a unit vector in the robot's frame.
    pub fn dir(&self, k: usize) -> V2 {
        V2::new(self.cos[k], self.sin[k])
    }
}

/// The walls [`Laser::sweep_batch`] sets up at once: four f64 lanes on AVX.
const SETUP: usize = 4;

/// Walls waiting to be swept, each taken once a scan.
#[derive(Debug, Default)]
struct Batch {
    walls: [u32; SETUP],
    len: usize,
}

impl Batch {
    /// Adds wall `w` unless this scan has already taken it (its stamp); whether the batch is
    /// now full.
    #[inline(always)]
    fn take(&mut self, w: u32, scratch: &mut LaserScratch) -> bool {
        let stamp = &mut scratch.stamp[w as usize];
        if *stamp != scratch.generation {
            *stamp = scratch.generation;
            self.walls[self.len] = w;
            self.len += 1;
        }
        self.len == SETUP
    }
}

/// The ends `a` and `b` of [`SETUP`] walls, by coordinate, so each is one vector.
#[derive(Debug, Default)]
struct Ends {
    ax: [f64; SETUP],
    ay: [f64; SETUP],
    bx: [f64; SETUP],
    by: [f64; SETUP],
}

/// What [`set_up`] finds of each wall: whether it comes within range, its ends `la`, `lb` in
/// the robot's frame, and their angles there ([`fast_atan2`]'s, by its select form).
#[derive(Debug, Default)]
struct SetUp {
    near: [bool; SETUP],
    lax: [f64; SETUP],
    lay: [f64; SETUP],
    lbx: [f64; SETUP],
    lby: [f64; SETUP],
    aa: [f64; SETUP],
    ab: [f64; SETUP],
}

/// Each wall's [`SetUp`], lane by lane: the same operations as one wall at a time, so the
/// same bits at any width.
#[inline(always)]
fn set_up(p: P2, sc: (f64, f64), range_sq: f64, e: &Ends) -> SetUp {
    let mut s = SetUp::default();
    for j in 0..SETUP {
        let (a, b) = (P2::new(e.ax[j], e.ay[j]), P2::new(e.bx[j], e.by[j]));
        s.near[j] = point_segment_dist_sq(p, a, b) < range_sq;
        let (la, lb) = (to_local(p, sc, a), to_local(p, sc, b));
        (s.lax[j], s.lay[j], s.lbx[j], s.lby[j]) = (la.x, la.y, lb.x, lb.y);
        s.aa[j] = fast_atan2_lanes(la.y, la.x);
        s.ab[j] = fast_atan2_lanes(lb.y, lb.x);
    }
    s
}

/// [`set_up`] compiled for AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn set_up_avx(p: P2, sc: (f64, f64), range_sq: f64, e: &Ends) -> SetUp {
    set_up(p, sc, range_sq, e)
}

/// [`RayWall::lower_each`] over beams `k0..=k1` in whole chunks of four beams, each one
/// [`RayWall::lower4`]: two chunks for an arc of at most eight beams (one at its start, one
/// ending at its end), four for one of at most [`LONG_ARC`], else a run from its start and one
/// ending at its end. Chunks may overlap (lowering a beam twice by one wall changes nothing),
/// and an arc of fewer than four beams is widened to four (beams beyond the arc's margin miss
/// the wall).
///
/// A chunk that overlaps another of the same wall is loaded before that one is stored, so
/// both hold the same lowered ranges: a load that overlaps an earlier store in part must wait
/// for the store to reach the cache, where one wholly inside it would be forwarded.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn lower_chunks_avx(
    wall: &RayWall,
    k0: usize,
    k1: usize,
    cos: &[f64; BEAMS],
    sin: &[f64; BEAMS],
    out: &mut [f64; BEAMS],
) {
    use std::arch::x86_64::{__m256d, _mm256_loadu_pd, _mm256_storeu_pd};
    assert!(k0 <= k1 && k1 < BEAMS);
    let (c, s, o) = (cos.as_ptr(), sin.as_ptr(), out.as_mut_ptr());
    // SAFETY: the CPU has AVX (the caller's promise), and every chunk lies within the three
    // arrays: `first` starts at most at `BEAMS − 4` by its `min`, `last` (`k1 − 3`, or `first`)
    // too as `k1 < BEAMS`, and every other chunk starts below `last`.
    unsafe {
        let lower = |k: usize, best: __m256d| wall.lower4(_mm256_loadu_pd(c.add(k)), _mm256_loadu_pd(s.add(k)), best);
        let last = k1.max(3) - 3;
        if k1 < k0 + 8 {
            let first = k0.min(BEAMS - 4);
            let last = last.max(first);
            let (a, b) = (_mm256_loadu_pd(o.add(first)), _mm256_loadu_pd(o.add(last)));
            let (a, b) = (lower(first, a), lower(last, b));
            _mm256_storeu_pd(o.add(first), a);
            _mm256_storeu_pd(o.add(last), b);
        } else if k1 < k0 + LONG_ARC {
            let ks = [k0, (k0 + 4).min(last), (k0 + 8).min(last), last];
            let r = ks.map(|k| _mm256_loadu_pd(o.add(k)));
            let r: [__m256d; 4] = std::array::from_fn(|i| lower(ks[i], r[i]));
            for (k, r) in ks.into_iter().zip(r) {
                _mm256_storeu_pd(o.add(k), r);
            }
        } else {
            let tail = _mm256_loadu_pd(o.add(last));
            let mut k = k0;
            while k < last {
                _mm256_storeu_pd(o.add(k), lower(k, _mm256_loadu_pd(o.add(k))));
                k += 4;
            }
            _mm256_storeu_pd(o.add(last), lower(last, tail));
        }
    }
}

/// Arcs of at most this many beams are swept in a fixed number of chunks of four (two or four,
/// [`lower_chunks_avx`]), with no loop: the SLAM grid's short walls mostly subtend a few beams.
const LONG_ARC: usize = 16;

/// Cells with fewer walls are swept without asking [`Laser::may_lower`] first: sweeping a
/// wall or two costs less than the question. Maps whose cells hold fewer on average are
/// swept whole: there, ordering and culling cost more than they save.
const CULL_WALLS: usize = 3;

/// Maps of at most this many walls are swept whole, without the index: visiting its cells
/// costs more than the few walls they would pass over (the T-maze has 8).
const ALL_WALLS: usize = 16;

/// How far behind the robot (local `x`, m) a wall or a cell must lie for [`Laser::cast`] to pass
/// it over when every beam points ahead: far above the rounding of the ray solve, so a beam
/// at ±90° (`cos β` ≈ 6·10⁻¹⁷, not 0) cannot meet it in floating point either.
const BEHIND: f64 = 1e-6;

/// Whether the box `min..max` lies wholly behind a robot at `p` with heading sine and cosine
/// `(s, c)`, by more than [`BEHIND`]: the box's greatest local `x`,
/// `max_x (x − p.x)·c + max_y (y − p.y)·s`, each term at one of the box's two edges.
#[inline(always)]
fn behind(p: P2, (s, c): (f64, f64), min: P2, max: P2) -> bool {
    let fx = ((min.x - p.x) * c).max((max.x - p.x) * c);
    let fy = ((min.y - p.y) * s).max((max.y - p.y) * s);
    fx + fy < -BEHIND
}

/// `q` in the frame of a robot at `p` with heading sine and cosine `(s, c)`: rotated by −θ.
#[inline(always)]
fn to_local(p: P2, (s, c): (f64, f64), q: P2) -> V2 {
    let d = q - p;
    V2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
}

/// A distance `d` less a margin far above the rounding of ranges and distances, so a range
/// compared with it is shorter than every hit at distance `d` or more.
#[inline(always)]
fn below(d: f64) -> f64 {
    d * (1.0 - 1e-9) - 1e-9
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

#[cfg(test)]
mod tests;
