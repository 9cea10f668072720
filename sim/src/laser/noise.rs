//! The laser's noise (§4.1, "alternately adding Gaussian error and rounding"): for each stage in
//! order, `r ← round(r + σ·z, q)` with `z ~ N(0, 1)` and `round(x, q) = q·⌊x·(1/q)⌉` (nearest,
//! ties to even; no rounding if `q = 0`), then `r` is clamped to `[0, max_range]`. Each stage
//! draws one batch of 180 `z` ([`normal::fill`]), beam `k` taking the batch's `k`-th, so a
//! scan always takes the same share of its stream and the arithmetic runs over all beams at
//! once. Misses are exact: a miss reads `max_range`, as Stage's does, and its draws go unused.
//! A stage that rounds takes its draws from [`normal::approx`], and from the exact formula only
//! for the beams whose rounding that leaves in doubt: the same bits, the draws at a third of
//! the cost.

use super::Laser;
use crate::normal;
use rand::Rng;
use soda_shared::config::NoiseStage;
use soda_shared::msg::BEAMS;

/// Where a noise stage takes its draws from, fixed by its `(σ, q)` when the laser is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Draws {
    /// [`rounding_stage`]: a stage that rounds, with `σ/q · APPROX_ERR ≤ MAX_SLACK`.
    Approx,
    /// [`noise_stage`] on the exact draws: a stage that does not round, or rounds too finely.
    Exact,
}

/// A stage's `(σ, q, 1/q)` (`1/q` = 0 when `q` = 0: no rounding) and where its draws come from.
pub(super) fn stage(s: &NoiseStage) -> ((f64, f64, f64), Draws) {
    let inv_q = if s.round_to > 0.0 { 1.0 / s.round_to } else { 0.0 };
    let rounds = s.round_to > 0.0 && s.sigma * inv_q * normal::APPROX_ERR <= MAX_SLACK;
    ((s.sigma, s.round_to, inv_q), if rounds { Draws::Approx } else { Draws::Exact })
}

impl Laser {
    /// Applies the noise stages to the hits of `ranges` and writes them as `f32`.
    pub fn add_noise(
        &self,
        ranges: &[f64; BEAMS],
        rng: &mut impl Rng,
        scratch: &mut NoiseScratch,
        out: &mut [f32; BEAMS],
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.add_noise_avx2(ranges, rng, scratch, out) };
        }
        self.add_noise_lanes(ranges, rng, scratch, out);
    }

    /// [`Self::add_noise`] compiled for AVX2: every loop four beams (or eight draws) a lane.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn add_noise_avx2(
        &self,
        ranges: &[f64; BEAMS],
        rng: &mut impl Rng,
        scratch: &mut NoiseScratch,
        out: &mut [f32; BEAMS],
    ) {
        self.add_noise_lanes(ranges, rng, scratch, out);
    }

    #[inline(always)]
    fn add_noise_lanes(
        &self,
        ranges: &[f64; BEAMS],
        rng: &mut impl Rng,
        scratch: &mut NoiseScratch,
        out: &mut [f32; BEAMS],
    ) {
        let NoiseScratch { words, z, exact, doubt, ranges: [a, b] } = scratch;
        // Each stage reads `r` and writes `next`; then they swap (the references, not the beams).
        let (mut r, mut next): (&[f64; BEAMS], &mut [f64; BEAMS]) = (ranges, a);
        let mut spare = b;
        for &(stage, draws) in &self.noise {
            match draws {
                Draws::Approx => {
                    normal::draw_approx_lanes(rng, words, z);
                    rounding_stage(r, words, z, stage, doubt, next);
                }
                Draws::Exact => {
                    for w in words.iter_mut() {
                        *w = rng.next_u64();
                    }
                    normal::transform_words(words, exact);
                    noise_stage(r, exact, stage, next);
                }
            }
            std::mem::swap(&mut next, &mut spare);
            r = &*spare;
        }
        let max = self.max_range;
        for k in 0..BEAMS {
            out[k] = if ranges[k] >= max { max as f32 } else { r[k].max(0.0).min(max) as f32 };
        }
    }
}

/// [`Laser::add_noise`]'s working arrays, kept from scan to scan (per world) so a scan
/// neither fills nor copies them before it writes them.
#[derive(Debug, Clone)]
pub struct NoiseScratch {
    words: [u64; normal::WORDS],
    z: [f32; BEAMS],
    exact: [f64; BEAMS],
    doubt: [u64; BEAMS],
    ranges: [[f64; BEAMS]; 2],
}

impl Default for NoiseScratch {
    fn default() -> Self {
        NoiseScratch {
            words: [0; normal::WORDS],
            z: [0.0; BEAMS],
            exact: [0.0; BEAMS],
            doubt: [0; BEAMS],
            ranges: [[0.0; BEAMS]; 2],
        }
    }
}

/// The largest `σ/q · APPROX_ERR` for which a stage takes the approximate draws: there about
/// 2 % of its beams are in doubt and redone, beyond it ever more.
const MAX_SLACK: f64 = 0.01;

/// A stage that rounds (`q > 0`), with [`noise_stage`]'s bits: `x = (r + σz)/q` from the
/// approximate draw `z` of each beam ([`normal::approx`] of `words`); where every `x` within the draw's
/// error of it rounds to the same integer `n` (`x` is monotone in `z`, so it suffices that
/// `|x − n| < ½ − slack`, the slack covering `σ/q · APPROX_ERR` and the f64 roundings), `n`
/// is the exact stage's integer and `out ← n·q`. Elsewhere the beam is redone with its exact
/// draw ([`normal::pair`]). Returns the number redone.
#[inline(always)]
pub(super) fn rounding_stage(
    r: &[f64; BEAMS],
    words: &[u64; normal::WORDS],
    z: &[f32; BEAMS],
    stage: (f64, f64, f64),
    doubt: &mut [u64; BEAMS],
    out: &mut [f64; BEAMS],
) -> usize {
    let (sigma, q, inv_q) = stage;
    let sure = 0.5 - sigma * inv_q * normal::APPROX_ERR;
    let mut any = 0;
    for k in 0..BEAMS {
        let x = (r[k] + sigma * z[k] as f64) * inv_q;
        let n = round_half_even(x);
        doubt[k] = ((x - n).abs() + x.abs() * 1e-15 >= sure) as u64;
        any |= doubt[k];
        out[k] = n * q;
    }
    if any == 0 {
        return 0;
    }
    let mut redone = 0;
    for (k, _) in doubt.iter().enumerate().filter(|(_, d)| **d != 0) {
        let (c, s) = normal::pair(words[k % normal::WORDS]);
        let z = if k < normal::WORDS { c } else { s };
        out[k] = round_half_even((r[k] + sigma * z) * inv_q) * q;
        redone += 1;
    }
    redone
}

/// One noise stage `(σ, q, 1/q)` over every beam: `out ← round(r + σ·z, q)`, or `r + σ·z` if
/// `q = 0`. Lane-wise IEEE additions, products and selects, so any vector width gives the
/// same bits.
#[inline(always)]
pub(super) fn noise_stage(
    r: &[f64; BEAMS],
    z: &[f64; BEAMS],
    (sigma, q, inv_q): (f64, f64, f64),
    out: &mut [f64; BEAMS],
) {
    if q > 0.0 {
        for k in 0..BEAMS {
            out[k] = round_half_even((r[k] + sigma * z[k]) * inv_q) * q;
        }
    } else {
        for k in 0..BEAMS {
            out[k] = r[k] + sigma * z[k];
        }
    }
}

/// Rounds to the nearest integer, ties to even, for `|x| < 2⁵¹`: adding and subtracting
/// 1.5·2⁵² leaves no fraction bits (IEEE round-to-nearest-even does the rounding). `f64::round`
/// is a libm call on baseline x86-64; this is two additions, and a select rather than a branch
/// so a loop of it vectorises. Larger `|x|` (ranges of 10¹³ steps) are already integers.
#[inline(always)]
pub(super) fn round_half_even(x: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵²
    let rounded = (x + MAGIC) - MAGIC;
    if x.abs() < 2_251_799_813_685_248.0 { rounded } else { x }
}
