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
pub(crate) fn sq_dist(a: &[f32], b: &[f32]) -> f32 {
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
/// same final sum. On x86-64, rows go several at a time so each chunk of `y` is loaded once
/// for them: in SSE2, four rows of two 4-wide registers; on CPUs with AVX and FMA (chosen at
/// run time), eight rows of one 8-wide register, whose last sums are done across the eight rows
/// at once (lane `k` of every row in one register, so each row's sums keep their order).
///
/// # Panics
/// If `y.len() != dim`, `dim == 0` or `out` is shorter than the number of rows.
pub fn sq_dists(prototypes: &[f32], dim: usize, y: &[f32], out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if x86::has_avx_fma() {
        // SAFETY: the CPU has AVX and FMA, checked just above.
        return unsafe { x86::sq_dists_avx(prototypes, dim, y, out) };
    }
    sq_dists_portable(prototypes, dim, y, out)
}

/// [`sq_dists`] of two inputs against the same prototypes, bit for bit: `out0` for `y0`,
/// `out1` for `y1`, on the best [`Isa`] the CPU has. With AVX and FMA, each chunk of a
/// prototype is loaded once for both inputs (four rows × two inputs a pass), which halves the
/// bytes read per input: the prototypes of several networks do not stay in a core's L2 cache
/// together.
///
/// # Panics
/// As [`sq_dists`], for either input.
pub fn sq_dists_pair(prototypes: &[f32], dim: usize, ys: [&[f32]; 2], outs: [&mut [f32]; 2]) {
    pair_on(Isa::best(), prototypes, dim, ys, outs)
}

/// The code paths of [`sq_dists_pair`], each the same bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Isa {
    /// The baseline instruction set, one input at a time ([`sq_dists_portable`]).
    Portable,
    /// AVX and FMA: eight rows of one 8-wide register, both inputs a pass.
    AvxFma,
    /// AVX-512F: both inputs in one 16-wide register, a row's chunk broadcast to both halves.
    Avx512,
}

impl Isa {
    /// Every path, narrowest first.
    pub const ALL: [Isa; 3] = [Isa::Portable, Isa::AvxFma, Isa::Avx512];

    /// Whether this CPU can run the path.
    pub fn available(self) -> bool {
        match self {
            Isa::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Isa::AvxFma => x86::has_avx_fma(),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest path this CPU can run.
    pub fn best() -> Isa {
        Isa::ALL.into_iter().rev().find(|p| p.available()).unwrap_or(Isa::Portable)
    }
}

/// [`sq_dists_pair`] on a given path (a bench or a test compares them).
///
/// # Panics
/// As [`sq_dists`]; and if the CPU cannot run `path` ([`Isa::available`]).
pub fn sq_dists_pair_on(
    path: Isa,
    prototypes: &[f32],
    dim: usize,
    [y0, y1]: [&[f32]; 2],
    [out0, out1]: [&mut [f32]; 2],
) {
    assert!(path.available(), "sq_dists_pair_on: this CPU cannot run {path:?}");
    pair_on(path, prototypes, dim, [y0, y1], [out0, out1])
}

/// [`sq_dists_pair`] on `path`, which the CPU must be able to run ([`Isa::available`]).
fn pair_on(path: Isa, prototypes: &[f32], dim: usize, [y0, y1]: [&[f32]; 2], [out0, out1]: [&mut [f32]; 2]) {
    match path {
        // SAFETY: the caller checked that the CPU has AVX-512F.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { x86::sq_dists_pair_avx512(prototypes, dim, [y0, y1], [out0, out1]) },
        // SAFETY: the caller checked that the CPU has AVX and FMA.
        #[cfg(target_arch = "x86_64")]
        Isa::AvxFma => unsafe { x86::sq_dists_pair_avx(prototypes, dim, [y0, y1], [out0, out1]) },
        _ => {
            sq_dists_portable(prototypes, dim, y0, out0);
            sq_dists_portable(prototypes, dim, y1, out1);
        }
    }
}

/// [`sq_dists`] on the baseline instruction set (SSE2 on x86-64; elsewhere row by row).
pub fn sq_dists_portable(prototypes: &[f32], dim: usize, y: &[f32], out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    x86::sq_dists_sse2(prototypes, dim, y, out);
    #[cfg(not(target_arch = "x86_64"))]
    sq_dists_rows(prototypes, dim, y, out, 0);
}

/// Rows `from..` one at a time by [`sq_dist`]; checks the arguments.
fn sq_dists_rows(prototypes: &[f32], dim: usize, y: &[f32], out: &mut [f32], from: usize) {
    let units = check(prototypes, dim, y, out);
    for i in from..units {
        out[i] = sq_dist(y, &prototypes[i * dim..(i + 1) * dim]);
    }
}

/// The number of rows, after checking what the kernels' raw reads rely on.
fn check(prototypes: &[f32], dim: usize, y: &[f32], out: &[f32]) -> usize {
    assert!(dim > 0, "sq_dists: rows of dimension 0");
    assert_eq!(y.len(), dim, "sq_dists: input of {} numbers, rows of {dim}", y.len());
    let units = prototypes.len() / dim;
    assert!(out.len() >= units, "sq_dists: {} outputs for {units} rows", out.len());
    units
}

#[cfg(target_arch = "x86_64")]
mod x86;

/// `‖a − b‖²` accumulated in f64: the reference for statistics (σ, quantization error).
pub(crate) fn sq_dist_f64(a: &[f32], b: &[f32]) -> f64 {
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
pub(crate) fn exp_neg(x: f32) -> f32 {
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

/// `x[i] ← exp_neg(x[i] · scale)` for every `i`: eight lanes wide on CPUs with AVX2 (found
/// at run time), the same lane-wise operations, so the same bits as four lanes or one.
pub(crate) fn exp_neg_scaled(x: &mut [f32], scale: f32) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { exp_neg_scaled_avx2(x, scale) };
    }
    exp_neg_scaled_lanes(x, scale);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn exp_neg_scaled_avx2(x: &mut [f32], scale: f32) {
    exp_neg_scaled_lanes(x, scale);
}

#[inline(always)]
fn exp_neg_scaled_lanes(x: &mut [f32], scale: f32) {
    for a in x.iter_mut() {
        *a = exp_neg(*a * scale);
    }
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
    fn exp_neg_scaled_is_exp_neg_of_each_bit_for_bit() {
        // Lengths around the lane widths, values from 0 past the cut-off at −87.
        for n in [0, 1, 3, 4, 7, 8, 9, 15, 16, 17, 100, 256] {
            let x: Vec<f32> = (0..n).map(|i| i as f32 * 0.917).collect();
            let mut got = x.clone();
            exp_neg_scaled(&mut got, -1.03);
            let want: Vec<u32> = x.iter().map(|&v| exp_neg(v * -1.03).to_bits()).collect();
            assert_eq!(got.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), want, "{n} values");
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
        for dim in [1, 3, 7, 8, 9, 15, 16, 17, 180] {
            for units in [0, 1, 3, 4, 5, 7, 8, 9, 11, 12, 16, 17, 100] {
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
                // A pair: `y` and a second input, against the same rows.
                let y1: Vec<f32> = (0..dim).map(|_| next()).collect();
                let want1: Vec<u32> = protos.chunks_exact(dim).map(|w| sq_dist(&y1, w).to_bits()).collect();
                let (mut p0, mut p1) = (vec![f32::NAN; units + 2], vec![f32::NAN; units + 2]);
                sq_dists_pair(&protos, dim, [&y, &y1], [&mut p0, &mut p1]);
                assert_eq!((bits(&p0), bits(&p1)), (want.clone(), want1.clone()), "pair, {units} × {dim}");
                assert!(p0[units..].iter().chain(&p1[units..]).all(|d| d.is_nan()), "pair wrote past the rows");
                #[cfg(target_arch = "x86_64")]
                if x86::has_avx_fma() {
                    let mut avx = vec![f32::NAN; units];
                    // SAFETY: AVX and FMA checked just above.
                    unsafe { x86::sq_dists_avx(&protos, dim, &y, &mut avx) };
                    assert_eq!(bits(&avx), want, "AVX path, {units} × {dim}");
                }
                for path in Isa::ALL.into_iter().filter(|p| p.available()) {
                    let (mut a0, mut a1) = (vec![f32::NAN; units], vec![f32::NAN; units]);
                    sq_dists_pair_on(path, &protos, dim, [&y, &y1], [&mut a0, &mut a1]);
                    assert_eq!((bits(&a0), bits(&a1)), (want.clone(), want1.clone()), "{path:?} pair, {units} × {dim}");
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
