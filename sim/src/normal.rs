//! Standard normal draws in batches, for the laser's noise.
//!
//! **Box–Muller on one word a pair.** A word `x` of the stream gives two independent draws:
//! with `h` its high 32 bits and `l` its low 32,
//! `u = 1 − h·2⁻³²` ∈ `[2⁻³², 1]`, `ρ = √(−2 ln u)`, and an angle `θ = j·π/2 + φ` from the
//! quadrant `j = l >> 30` and `φ = (t + ½ − 2²⁹)·(π/2)·2⁻³⁰` ∈ `(−π/4, π/4)`, `t` the low 30
//! bits of `l`: `θ` is uniform over 2³² evenly spaced angles. Then `z₁ = ρ cos θ`,
//! `z₂ = ρ sin θ`, both `N(0, 1)` (Box and Muller 1958); 32-bit `u` caps `|z|` at 6.66.
//!
//! **The same bits everywhere.** `ln`, `sin` and `cos` are fdlibm's kernels (polynomials on a
//! reduced argument, within an ulp), written here with `+ − × ÷ √` and bit operations only:
//! IEEE arithmetic, which Rust never contracts to FMA, so every machine computes the same
//! bits, and the loop over a batch vectorises with no branch. On x86-64 CPUs with AVX2 (found
//! at run time) the same loop is compiled four lanes wide: the same operations, the same bits
//! ([`fill_portable`] is the baseline, and a test compares them).
//!
//! **Approximate draws, exact results.** [`approx`] computes the same formulas in f32 with
//! short Taylor polynomials, eight lanes wide on AVX2, within [`APPROX_ERR`] of the exact
//! draw. A consumer that only rounds (the laser's noise stages: `round(r + σz, q)`) uses the
//! approximate draw where the rounding is decided by it whatever the exact draw is within
//! that bound, and asks [`pair`] for the exact one elsewhere; its results are the exact bits.

use rand::Rng;

/// The number of draws in a batch (two per word of the stream).
pub const BATCH: usize = soda_shared::msg::BEAMS;
/// The number of stream words a batch takes.
pub const WORDS: usize = BATCH / 2;
const _: () = assert!(BATCH.is_multiple_of(2), "draws come in pairs");

/// Fills `out` with standard normal draws from `WORDS` words of `rng`: word `i` gives
/// `out[i]` (its `ρ cos θ`) and `out[WORDS + i]` (its `ρ sin θ`).
pub fn fill(rng: &mut impl Rng, out: &mut [f64; BATCH]) {
    transform_words(&draw_words(rng), out);
}

/// [`fill`] on the baseline instruction set.
pub fn fill_portable(rng: &mut impl Rng, out: &mut [f64; BATCH]) {
    transform(&draw_words(rng), out);
}

/// The words of one batch, in the order [`fill`] takes them.
#[inline(always)]
pub fn draw_words(rng: &mut impl Rng) -> [u64; WORDS] {
    std::array::from_fn(|_| rng.next_u64())
}

/// The exact draws of `words` ([`fill`]'s, without drawing the words).
pub(crate) fn transform_words(words: &[u64; WORDS], out: &mut [f64; BATCH]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { transform_avx2(words, out) };
    }
    transform(words, out);
}

/// A bound on `|approx − exact|` for every word, with a margin of twenty or more: the tests
/// bound the error from the worst radius and the worst angle, over all 2³² of each in
/// `approx_exhaustive` and a sample of them in `approx_is_within_its_bound`.
pub const APPROX_ERR: f64 = 1e-4;

/// Draws within [`APPROX_ERR`] of [`fill`]'s from the same `words`, in the same places:
/// the module's formulas in f32 (see [`approx_pair`]).
pub fn approx(words: &[u64; WORDS], out: &mut [f32; BATCH]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { approx_avx2(words, out) };
    }
    approx_lanes(words, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn approx_avx2(words: &[u64; WORDS], out: &mut [f32; BATCH]) {
    approx_lanes(words, out);
}

/// The words [`approx8`] and [`draw_approx8`] take at once: eight 32-bit lanes on AVX2.
const CHUNK: usize = 8;

/// [`approx`] compiled for the caller's instruction set, eight words at a time.
#[inline(always)]
pub(crate) fn approx_lanes(words: &[u64; WORDS], out: &mut [f32; BATCH]) {
    let (cos_half, sin_half) = out.split_at_mut(WORDS);
    let (chunks, tail) = words.as_chunks::<CHUNK>();
    for (i, w) in chunks.iter().enumerate() {
        let (c, s) = approx8(w);
        cos_half[i * CHUNK..][..CHUNK].copy_from_slice(&c);
        sin_half[i * CHUNK..][..CHUNK].copy_from_slice(&s);
    }
    let done = WORDS - tail.len();
    for (j, &x) in tail.iter().enumerate() {
        (cos_half[done + j], sin_half[done + j]) = approx_pair(x);
    }
}

/// [`approx_pair`] of each of eight words: their `ρ cos θ`, then their `ρ sin θ`. The halves
/// go apart first, so the arithmetic runs on 32-bit lanes only (mixed with the 64-bit words
/// it does not vectorise).
#[inline(always)]
fn approx8(w: &[u64; CHUNK]) -> ([f32; CHUNK], [f32; CHUNK]) {
    let h: [u32; CHUNK] = std::array::from_fn(|j| (w[j] >> 32) as u32);
    let l: [u32; CHUNK] = std::array::from_fn(|j| w[j] as u32);
    let (mut c, mut s) = ([0.0; CHUNK], [0.0; CHUNK]);
    for j in 0..CHUNK {
        (c[j], s[j]) = approx_halves(h[j], l[j]);
    }
    (c, s)
}

/// Draws eight words of `rng` into `w` and returns [`approx8`] of them. Called chunk after
/// chunk, the stream's integer work for one chunk can overlap the arithmetic of the one before
/// (the same words drawn first, then their draws, run one after the other).
#[inline(always)]
fn draw_approx8(rng: &mut impl Rng, w: &mut [u64; CHUNK]) -> ([f32; CHUNK], [f32; CHUNK]) {
    for x in w.iter_mut() {
        *x = rng.next_u64();
    }
    approx8(w)
}

/// [`draw_words`] into `words` and [`approx`] of them into `out`, chunk by chunk
/// (eight words at a time), AVX2 where the CPU has it.
pub fn draw_approx(rng: &mut impl Rng, words: &mut [u64; WORDS], out: &mut [f32; BATCH]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { draw_approx_avx2(rng, words, out) };
    }
    draw_approx_lanes(rng, words, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn draw_approx_avx2(rng: &mut impl Rng, words: &mut [u64; WORDS], out: &mut [f32; BATCH]) {
    draw_approx_lanes(rng, words, out);
}

/// [`draw_approx`] compiled for the caller's instruction set.
#[inline(always)]
pub(crate) fn draw_approx_lanes(rng: &mut impl Rng, words: &mut [u64; WORDS], out: &mut [f32; BATCH]) {
    let (cos_half, sin_half) = out.split_at_mut(WORDS);
    let (chunks, tail) = words.as_chunks_mut::<CHUNK>();
    for (i, w) in chunks.iter_mut().enumerate() {
        let (c, s) = draw_approx8(rng, w);
        cos_half[i * CHUNK..][..CHUNK].copy_from_slice(&c);
        sin_half[i * CHUNK..][..CHUNK].copy_from_slice(&s);
    }
    let done = WORDS - tail.len();
    for (j, x) in tail.iter_mut().enumerate() {
        *x = rng.next_u64();
        (cos_half[done + j], sin_half[done + j]) = approx_pair(*x);
    }
}

/// [`pair`] in f32, branch-free: `−ln u` as `−(k ln 2 + ln(1 + f))` with
/// `ln(1 + f) = 2 atanh(f / (2 + f))` to its `s⁷` term, where `f = −h·2⁻³²` near `u = 1`
/// (`h < 2²⁸`, so `u`'s rounding to f32 does not swamp a small `ln u`) and `u = 2ᵏ(1 + f)`,
/// `1 + f ∈ [√½, √2)`, elsewhere; `sin` and `cos` by Taylor to `φ⁹` and `φ⁸` on
/// `|φ| ≤ π/4`. Every step is within a few f32 ulps, so the draws are within about 10⁻⁶.
#[inline(always)]
pub fn approx_pair(x: u64) -> (f32, f32) {
    approx_halves((x >> 32) as u32, x as u32)
}

/// [`approx_pair`] of the word whose high half is `h` and low half `l`.
#[inline(always)]
fn approx_halves(h: u32, l: u32) -> (f32, f32) {
    const TWO_M32: f32 = 1.0 / 4_294_967_296.0;
    // Near 1 (ε = h·2⁻³² < 2⁻⁴), f = −ε; elsewhere u = (2³² − h)·2⁻³², its exponent and mantissa.
    // `h < 2²⁸` wherever `f_near` is used: a signed conversion (AVX2 has no unsigned one)
    // gives the same.
    let near = h < 1 << 28;
    let f_near = -((h as i32) as f32 * TWO_M32);
    let u = h.wrapping_neg() as f32 * TWO_M32;
    let bits = u.to_bits();
    let m = f32::from_bits((bits & 0x007F_FFFF) | 0x3F80_0000);
    let e = ((bits >> 23) as i32 - 127) as f32;
    let big = m > std::f32::consts::SQRT_2;
    let (m, e) = if big { (m * 0.5, e + 1.0) } else { (m, e) };
    let (f, k) = if near { (f_near, 0.0) } else { (m - 1.0, e) };
    let s = f / (2.0 + f);
    let z = s * s;
    let series = 1.0 + z * (1.0 / 3.0 + z * (1.0 / 5.0 + z * (1.0 / 7.0)));
    let ln_u = k * std::f32::consts::LN_2 + 2.0 * s * series;
    // `ln u ≤ 0`; `0 −` keeps ρ = +0 at u = 1 on every path (a `max` picks ±0 by width).
    let rho = (0.0 - 2.0 * ln_u).sqrt();
    // θ = j·π/2 + φ, φ = (t + ½ − 2²⁹)·(π/2)·2⁻³⁰ with t − 2²⁹ an exact i32.
    let j = l >> 30;
    let t = (l & 0x3FFF_FFFF) as i32 - (1 << 29);
    let phi = (t as f32 + 0.5) * (std::f32::consts::FRAC_PI_2 / 1_073_741_824.0);
    let q = phi * phi;
    let sin = phi * (1.0 + q * (-1.0 / 6.0 + q * (1.0 / 120.0 + q * (-1.0 / 5040.0 + q * (1.0 / 362_880.0)))));
    let cos = 1.0 + q * (-0.5 + q * (1.0 / 24.0 + q * (-1.0 / 720.0 + q * (1.0 / 40_320.0))));
    let swap = j & 1 == 1;
    let (a, b) = if swap { (sin, cos) } else { (cos, sin) };
    let neg_a = ((j ^ (j >> 1)) & 1) << 31;
    let neg_b = (j >> 1) << 31;
    (rho * f32::from_bits(a.to_bits() ^ neg_a), rho * f32::from_bits(b.to_bits() ^ neg_b))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn transform_avx2(words: &[u64; WORDS], out: &mut [f64; BATCH]) {
    transform(words, out);
}

#[inline(always)]
fn transform(words: &[u64; WORDS], out: &mut [f64; BATCH]) {
    let (cos_half, sin_half) = out.split_at_mut(WORDS);
    for ((&x, c), s) in words.iter().zip(cos_half).zip(sin_half) {
        (*c, *s) = pair(x);
    }
}

/// `2⁵²`: OR-ing an integer below it into this float's mantissa and subtracting it converts
/// the integer exactly, with no integer-to-float instruction (AVX2 has none for 64 bits).
const TWO_52: f64 = 4_503_599_627_370_496.0;
const TWO_52_BITS: u64 = 0x4330_0000_0000_0000;

/// The two draws of word `x` (the module's formulas), exactly.
#[inline(always)]
pub fn pair(x: u64) -> (f64, f64) {
    // 1 + h·2⁻³² is exact in [1, 2); 2 minus it is exact too (Sterbenz).
    let u = 2.0 - f64::from_bits(0x3FF0_0000_0000_0000 | ((x >> 32) << 20));
    let rho = (-2.0 * ln(u)).sqrt();
    let j = (x >> 30) & 3;
    let t = f64::from_bits(TWO_52_BITS | (x & 0x3FFF_FFFF)) - TWO_52;
    let phi = (t + (0.5 - 536_870_912.0)) * (std::f64::consts::FRAC_PI_2 / 1_073_741_824.0);
    let (sin, cos) = (sin_kernel(phi), cos_kernel(phi));
    // Quarter turns: j = 0 (c, s), 1 (−s, c), 2 (−c, −s), 3 (s, −c).
    let swap = j & 1 == 1;
    let (a, b) = if swap { (sin, cos) } else { (cos, sin) };
    let neg_a = ((j ^ (j >> 1)) & 1) << 63;
    let neg_b = (j >> 1) << 63;
    (rho * f64::from_bits(a.to_bits() ^ neg_a), rho * f64::from_bits(b.to_bits() ^ neg_b))
}

/// `ln u` for a positive normal `u` (fdlibm's `e_log.c`): `u = 2ᵏ·m` with `m` in
/// `[√½, √2)`, `f = m − 1`, `s = f / (2 + f)`, `ln m = f − (f²/2 − s(f²/2 + R(s²)))` with `R` a
/// minimax polynomial, and `k·ln 2` in two parts so its rounding does not swamp `ln m`.
#[inline(always)]
fn ln(u: f64) -> f64 {
    const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
    const LG1: f64 = f64::from_bits(0x3FE5_5555_5555_5593);
    const LG2: f64 = f64::from_bits(0x3FD9_9999_9997_FA04);
    const LG3: f64 = f64::from_bits(0x3FD2_4924_9422_9359);
    const LG4: f64 = f64::from_bits(0x3FCC_71C5_1D8E_78AF);
    const LG5: f64 = f64::from_bits(0x3FC7_4664_96CB_03DE);
    const LG6: f64 = f64::from_bits(0x3FC3_9A09_D078_C69F);
    const LG7: f64 = f64::from_bits(0x3FC2_F112_DF3E_5244);
    let bits = u.to_bits();
    let m = f64::from_bits((bits & 0x000F_FFFF_FFFF_FFFF) | 0x3FF0_0000_0000_0000);
    let k = f64::from_bits(TWO_52_BITS | (bits >> 52)) - (TWO_52 + 1023.0);
    let big = m > std::f64::consts::SQRT_2;
    let (m, k) = if big { (m * 0.5, k + 1.0) } else { (m, k) };
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    let hfsq = 0.5 * f * f;
    k * LN2_HI - ((hfsq - (s * (hfsq + r) + k * LN2_LO)) - f)
}

/// `sin x` for `|x| ≤ π/4` (fdlibm's `k_sin.c`): `x + x³·S(x²)`, `S` a minimax polynomial.
#[inline(always)]
fn sin_kernel(x: f64) -> f64 {
    const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
    const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
    const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
    const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
    const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
    const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
    let z = x * x;
    let v = z * x;
    let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    x + v * (S1 + z * r)
}

/// `cos x` for `|x| ≤ π/4` (fdlibm's `k_cos.c`): `1 − x²/2 + x⁴·C(x²)`, `C` a minimax
/// polynomial, with `1 − x²/2` summed so its rounding error is kept.
#[inline(always)]
fn cos_kernel(x: f64) -> f64 {
    const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
    const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
    const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
    const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
    const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
    const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    one_minus + (((1.0 - one_minus) - hz) + z * r)
}

#[cfg(test)]
mod tests;
