//! The squared Euclidean distance, written so the compiler vectorises it.
//!
//! A single running sum is a serial dependency chain the compiler may not reorder (float
//! addition is not associative), so it stays scalar. Eight independent lane sums over
//! chunks of eight break the chain; the lanes are then summed in one fixed order, so the
//! result is the same on every run and every machine (Rust never contracts to FMA).

const LANES: usize = 8;

/// `‖a − b‖² = Σ_k (a_k − b_k)²`, in f32 with eight lane accumulators.
///
/// `a` and `b` must have the same length (checked in debug builds).
#[inline]
pub fn sq_dist(a: &[f32], b: &[f32]) -> f32 {
    debug_assert_eq!(a.len(), b.len());
    let mut acc = [0.0f32; LANES];
    let (ca, ra) = a.as_chunks::<LANES>();
    let (cb, rb) = b.as_chunks::<LANES>();
    for (x, y) in ca.iter().zip(cb) {
        for k in 0..LANES {
            let d = x[k] - y[k];
            acc[k] += d * d;
        }
    }
    let mut tail = 0.0f32;
    for (x, y) in ra.iter().zip(rb) {
        let d = x - y;
        tail += d * d;
    }
    // Summing the lanes in index order is what lets LLVM keep them as two SSE registers;
    // a pairwise tree made it shuffle inside the loop (measured 1.6× slower).
    acc.iter().sum::<f32>() + tail
}

/// `‖a − b‖²` accumulated in f64: the reference for statistics (σ, quantization error).
pub fn sq_dist_f64(a: &[f32], b: &[f32]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(&x, &y)| (x as f64 - y as f64).powi(2)).sum()
}

/// `e^x` for `x ≤ 0`, in plain f32 arithmetic: no libm call, so it vectorises over a slice
/// and gives the same bits on every platform (libm `expf`s differ in the last bit).
///
/// Cody–Waite reduction `x = n ln2 + r`, `|r| ≤ ln2/2`, then the degree-7 Taylor polynomial
/// of `e^r` (truncation below 1e-8 relative) and `2^n` built in the exponent bits. The
/// round-to-nearest of `x log2 e` is the 1.5·2²³ trick, whose low mantissa bits are `n`.
/// Below −87 (where `2^n` would leave the normal range) the result is 0; the true value is
/// under 1.7e-38.
#[inline]
pub fn exp_neg(x: f32) -> f32 {
    const SHIFT: f32 = 12_582_912.0; // 1.5 · 2^23
    const LN2_HI: f32 = 0.693_145_75; // ln 2 to 16 bits, so n · LN2_HI is exact
    const LN2_LO: f32 = 1.428_606_8e-6;
    let xc = x.max(-87.0);
    let v = xc * std::f32::consts::LOG2_E + SHIFT;
    let n = v - SHIFT;
    let ni = (v.to_bits() as i32).wrapping_sub(SHIFT.to_bits() as i32);
    let r = (xc - n * LN2_HI) - n * LN2_LO;
    let p = 1.0
        + r * (1.0
            + r * (1.0 / 2.0
                + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0 + r * (1.0 / 720.0 + r * (1.0 / 5040.0)))))));
    let scale = f32::from_bits(((ni + 127) << 23) as u32);
    if x < -87.0 { 0.0 } else { p * scale }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_f64_on_every_length_around_the_lane_width() {
        for n in 0..40 {
            let a: Vec<f32> = (0..n).map(|i| (i as f32 * 0.37).sin()).collect();
            let b: Vec<f32> = (0..n).map(|i| (i as f32 * 0.11).cos()).collect();
            let fast = sq_dist(&a, &b) as f64;
            let exact = sq_dist_f64(&a, &b);
            assert!((fast - exact).abs() <= 1e-5 * exact.max(1.0), "n {n}: {fast} vs {exact}");
        }
    }

    #[test]
    fn exp_neg_matches_f64_exp() {
        let mut worst = 0.0f64;
        for k in 0..=200_000 {
            let x = -(k as f32) * 0.000_45; // 0 to −90
            let exact = (x as f64).exp();
            let got = exp_neg(x) as f64;
            if x >= -87.0 {
                worst = worst.max((got - exact).abs() / exact);
            } else {
                assert_eq!(got, 0.0);
            }
        }
        assert!(worst < 3e-7, "worst relative error {worst:e}");
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(-1000.0), 0.0);
        assert_eq!(exp_neg(f32::NEG_INFINITY), 0.0);
    }

    #[test]
    fn small_integers_are_exact() {
        assert_eq!(sq_dist(&[0.0, 0.0], &[3.0, 4.0]), 25.0);
        assert_eq!(sq_dist(&[], &[]), 0.0);
        let a = [1.0f32; 19];
        let b = [3.0f32; 19];
        assert_eq!(sq_dist(&a, &b), 76.0);
    }
}
