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

/// Rows of prototypes whose distances one pass computes together, sharing the loads of `y`.
const BLOCK: usize = 4;

/// `out[i] = sq_dist(y, w_i)` for every row `w_i` of the row-major `prototypes`, bit for bit:
/// each row keeps its own eight lane sums over the same chunks in the same order, and the
/// same final sum. Rows go [`BLOCK`] at a time so each chunk of `y` is loaded once for them.
/// On x86-64 CPUs with AVX the same code runs on 8-wide registers (chosen at run time; the
/// lanes and their order are the same, so are the bits).
///
/// # Panics
/// If `y.len() != dim` or `out` is shorter than the number of rows.
pub fn sq_dists(prototypes: &[f32], dim: usize, y: &[f32], out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX, checked just above.
        return unsafe { sq_dists_avx(prototypes, dim, y, out) };
    }
    sq_dists_portable(prototypes, dim, y, out)
}

/// [`sq_dists`] on the baseline instruction set (SSE2 on x86-64).
pub fn sq_dists_portable(prototypes: &[f32], dim: usize, y: &[f32], out: &mut [f32]) {
    sq_dists_body(prototypes, dim, y, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn sq_dists_avx(prototypes: &[f32], dim: usize, y: &[f32], out: &mut [f32]) {
    sq_dists_body(prototypes, dim, y, out)
}

#[inline(always)]
fn sq_dists_body(prototypes: &[f32], dim: usize, y: &[f32], out: &mut [f32]) {
    assert_eq!(y.len(), dim, "sq_dists: input of {} numbers, rows of {dim}", y.len());
    if dim == 0 {
        return;
    }
    let units = prototypes.len() / dim;
    let out = &mut out[..units];
    let (cy, ry) = y.as_chunks::<LANES>();
    let mut blocks = prototypes.chunks_exact(BLOCK * dim);
    let mut o = out.chunks_exact_mut(BLOCK);
    for (rows, d) in (&mut blocks).zip(&mut o) {
        let mut acc = [[0.0f32; LANES]; BLOCK];
        let split: [(&[[f32; LANES]], &[f32]); BLOCK] =
            std::array::from_fn(|u| rows[u * dim..(u + 1) * dim].as_chunks::<LANES>());
        let chunks: [&[[f32; LANES]]; BLOCK] = std::array::from_fn(|u| &split[u].0[..cy.len()]);
        for (c, x) in cy.iter().enumerate() {
            for u in 0..BLOCK {
                let w = &chunks[u][c];
                for k in 0..LANES {
                    let e = x[k] - w[k];
                    acc[u][k] += e * e;
                }
            }
        }
        for u in 0..BLOCK {
            let mut tail = 0.0f32;
            for (x, w) in ry.iter().zip(split[u].1) {
                let e = x - w;
                tail += e * e;
            }
            d[u] = acc[u].iter().sum::<f32>() + tail;
        }
    }
    for (w, d) in blocks.remainder().chunks_exact(dim).zip(o.into_remainder()) {
        *d = sq_dist(y, w);
    }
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

    /// Rows × dims around the block and lane widths, with awkward values (subnormals, huge,
    /// signed zeros) mixed in: every path gives `sq_dist`'s bits.
    #[test]
    fn sq_dists_match_sq_dist_bit_for_bit_on_every_path() {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            match s % 23 {
                0 => f32::from_bits((s >> 40) as u32 & 0x007f_ffff),
                1 => -0.0,
                2 => 3.0e18,
                _ => ((s >> 11) as f64 / (1u64 << 53) as f64 * 16.0 - 4.0) as f32,
            }
        };
        for dim in [1, 3, 7, 8, 9, 16, 17, 180] {
            for units in [0, 1, 3, 4, 5, 8, 11, 100] {
                let protos: Vec<f32> = (0..units * dim).map(|_| next()).collect();
                let y: Vec<f32> = (0..dim).map(|_| next()).collect();
                let want: Vec<u32> = protos.chunks_exact(dim).map(|w| sq_dist(&y, w).to_bits()).collect();
                let mut got = vec![f32::NAN; units + 2];
                sq_dists(&protos, dim, &y, &mut got);
                let mut portable = vec![f32::NAN; units + 2];
                sq_dists_portable(&protos, dim, &y, &mut portable);
                let bits = |v: &[f32]| v[..units].iter().map(|d| d.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&got), want, "dispatched path, {units} × {dim}");
                assert_eq!(bits(&portable), want, "portable path, {units} × {dim}");
                assert!(got[units..].iter().all(|d| d.is_nan()), "wrote past the rows");
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx") {
                    let mut avx = vec![f32::NAN; units];
                    // SAFETY: AVX checked just above.
                    unsafe { sq_dists_avx(&protos, dim, &y, &mut avx) };
                    assert_eq!(bits(&avx), want, "AVX path, {units} × {dim}");
                }
            }
        }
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
