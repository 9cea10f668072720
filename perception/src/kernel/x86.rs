//! The x86-64 kernels of [`super`]: SSE2 (the baseline), AVX with FMA, and AVX-512F for a
//! pair of inputs, each giving the bits of [`super::sq_dist`].

use super::{BLOCK, LANES, check, sq_dists_rows};
use std::arch::x86_64::*;

/// The last lane sums and the tail of row `w` (from `chunks · 8`), as [`super::sq_dist`] ends.
#[inline(always)]
fn finish(acc: [f32; LANES], y: &[f32], w: &[f32], chunks: usize) -> f32 {
    let mut tail = 0.0f32;
    for (x, v) in y[chunks * LANES..].iter().zip(&w[chunks * LANES..]) {
        let e = x - v;
        tail += e * e;
    }
    acc.iter().sum::<f32>() + tail
}

pub(super) fn sq_dists_sse2(prototypes: &[f32], dim: usize, y: &[f32], out: &mut [f32]) {
    let units = check(prototypes, dim, y, out);
    let chunks = dim / LANES;
    let blocks = units / BLOCK;
    for b in 0..blocks {
        let rows = &prototypes[b * BLOCK * dim..(b + 1) * BLOCK * dim];
        // SAFETY: SSE2 is part of x86-64.
        let zero = unsafe { _mm_setzero_ps() };
        let (mut lo, mut hi) = ([zero; BLOCK], [zero; BLOCK]);
        for c in 0..chunks {
            // SAFETY: `c·8 + 8 ≤ dim` = `y.len()`, and row `u` of `rows` holds `dim` numbers.
            unsafe {
                let yp = y.as_ptr().add(c * LANES);
                let (y0, y1) = (_mm_loadu_ps(yp), _mm_loadu_ps(yp.add(4)));
                for u in 0..BLOCK {
                    let wp = rows.as_ptr().add(u * dim + c * LANES);
                    let e0 = _mm_sub_ps(y0, _mm_loadu_ps(wp));
                    let e1 = _mm_sub_ps(y1, _mm_loadu_ps(wp.add(4)));
                    lo[u] = _mm_add_ps(lo[u], _mm_mul_ps(e0, e0));
                    hi[u] = _mm_add_ps(hi[u], _mm_mul_ps(e1, e1));
                }
            }
        }
        for u in 0..BLOCK {
            let mut acc = [0.0f32; LANES];
            // SAFETY: `acc` holds 8 numbers.
            unsafe {
                _mm_storeu_ps(acc.as_mut_ptr(), lo[u]);
                _mm_storeu_ps(acc.as_mut_ptr().add(4), hi[u]);
            }
            out[b * BLOCK + u] = finish(acc, y, &rows[u * dim..(u + 1) * dim], chunks);
        }
    }
    sq_dists_rows(prototypes, dim, y, out, blocks * BLOCK);
}

/// Whether the CPU has what [`sq_dists_avx`] and [`sq_dists_pair_avx`] need.
pub(super) fn has_avx_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx") && std::arch::is_x86_feature_detected!("fma")
}

/// # Safety
/// The CPU must have AVX and FMA.
#[target_feature(enable = "avx,fma")]
pub(super) unsafe fn sq_dists_avx(prototypes: &[f32], dim: usize, y: &[f32], out: &mut [f32]) {
    check(prototypes, dim, y, out);
    // SAFETY: the caller has AVX and FMA; the checks are done.
    let done = unsafe { avx_blocks::<8, 1>(prototypes, dim, [y], [out]) };
    sq_dists_rows(prototypes, dim, y, out, done);
}

/// # Safety
/// The CPU must have AVX and FMA.
#[target_feature(enable = "avx,fma")]
pub(super) unsafe fn sq_dists_pair_avx(prototypes: &[f32], dim: usize, ys: [&[f32]; 2], outs: [&mut [f32]; 2]) {
    // SAFETY: the caller has AVX and FMA.
    unsafe { pair::<false>(prototypes, dim, ys, outs) }
}

/// # Safety
/// The CPU must have AVX-512F.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn sq_dists_pair_avx512(prototypes: &[f32], dim: usize, ys: [&[f32]; 2], outs: [&mut [f32]; 2]) {
    // SAFETY: the caller has AVX-512F (and so AVX and FMA).
    unsafe { pair::<true>(prototypes, dim, ys, outs) }
}

/// Both inputs' distances: the 16-lane blocks of eight rows if `WIDE`, then blocks of four
/// rows, then row by row.
///
/// # Safety
/// The CPU must have AVX and FMA, and AVX-512F if `WIDE`.
#[inline(always)]
unsafe fn pair<const WIDE: bool>(prototypes: &[f32], dim: usize, [y0, y1]: [&[f32]; 2], [out0, out1]: [&mut [f32]; 2]) {
    check(prototypes, dim, y0, out0);
    check(prototypes, dim, y1, out1);
    // SAFETY: the caller's CPU has what each path needs; the checks are done, and hold for
    // the rows after those done and their outputs.
    unsafe {
        let mut done = 0;
        if WIDE {
            done = avx512_pair_blocks(prototypes, dim, [y0, y1], [&mut *out0, &mut *out1]);
        }
        done += avx_blocks::<4, 2>(&prototypes[done * dim..], dim, [y0, y1], [&mut out0[done..], &mut out1[done..]]);
        sq_dists_rows(prototypes, dim, y0, out0, done);
        sq_dists_rows(prototypes, dim, y1, out1, done);
    }
}

/// Blocks of `R` rows against `Y` inputs (`R · Y` = 8): one 8-lane accumulator per row and
/// input, register `u + R·j` for row `u` and input `j`. At a block's end the eight
/// accumulators are transposed, so register `k` holds lane `k` of every (row, input), and
/// the lane sums run `((a₀ + a₁) + a₂) + … + a₇` across all eight at once: `sq_dist`'s
/// order (its `sum` starts from −0, and −0 + a₀ = a₀). The tail past the last whole chunk
/// comes from each row's last eight numbers, transposed the same way, summed from +0 in
/// index order as `sq_dist` does. Returns the rows done: the whole blocks (none if
/// `dim < 8`, where the last eight numbers are not a row's own).
///
/// Each number costs a subtraction, a product and an addition. Half the subtractions run
/// as `fma(w, −1, y)`: `w·(−1)` is exact, so its one rounding is that of `y − w`, the
/// same bits (signed zeros included), but on the multiply units. On CPUs whose adds and
/// multiplies have units of their own (AMD's), that shares the work out evenly, where
/// plain subtractions would leave the adders two thirds of it.
///
/// # Safety
/// The CPU must have AVX and FMA; [`check`] has passed for every input and output.
#[target_feature(enable = "avx,fma")]
unsafe fn avx_blocks<const R: usize, const Y: usize>(
    prototypes: &[f32],
    dim: usize,
    ys: [&[f32]; Y],
    mut outs: [&mut [f32]; Y],
) -> usize {
    const { assert!(R * Y == LANES && Y <= 2) };
    // Hidden from the optimiser, which would fold `fma(w, −1, y)` back into `y − w`.
    let minus_one = std::hint::black_box(_mm256_set1_ps(-1.0));
    let blocks = whole_blocks(prototypes, dim, R);
    let done = blocks.len() * R;
    for (b, rows) in blocks.enumerate() {
        let mut acc = [_mm256_setzero_ps(); LANES];
        // SAFETY: `c·8 + 8 ≤ dim` = every input's length, each of the `R` rows of `rows`
        // holds `dim ≥ 8` numbers, and each output holds the block's `R` rows.
        unsafe {
            for c in 0..dim / LANES {
                let yv: [__m256; Y] = std::array::from_fn(|j| _mm256_loadu_ps(ys[j].as_ptr().add(c * LANES)));
                for u in 0..R {
                    let w = _mm256_loadu_ps(rows.as_ptr().add(u * dim + c * LANES));
                    for j in 0..Y {
                        let e = if (u + R * j).is_multiple_of(2) {
                            _mm256_fmadd_ps(w, minus_one, yv[j])
                        } else {
                            _mm256_sub_ps(yv[j], w)
                        };
                        acc[u + R * j] = _mm256_add_ps(acc[u + R * j], _mm256_mul_ps(e, e));
                    }
                }
            }
            finish_block::<R, Y>(acc, rows, dim, &ys, &mut outs, b);
        }
    }
    done
}

/// The whole blocks of `r` rows of `prototypes`, none if `dim < 8` (the tail's last eight
/// numbers would not be a row's own).
#[inline(always)]
fn whole_blocks(prototypes: &[f32], dim: usize, r: usize) -> std::slice::ChunksExact<'_, f32> {
    let rows = if dim < LANES { &prototypes[..0] } else { prototypes };
    rows.chunks_exact(r * dim.max(1))
}

/// The end of block `b` of `R` rows (in `rows`) against `Y` inputs, from its
/// accumulators (register `u + R·j` for row `u` and input `j`): the transposed lane sums
/// and the tail, as [`avx_blocks`] describes, stored to `outs`.
///
/// # Safety
/// As [`avx_blocks`], whose checks it relies on; only called from functions with AVX.
#[inline(always)]
unsafe fn finish_block<const R: usize, const Y: usize>(
    acc: [__m256; LANES],
    rows: &[f32],
    dim: usize,
    ys: &[&[f32]; Y],
    outs: &mut [&mut [f32]; Y],
    b: usize,
) {
    let rem = dim % LANES;
    // SAFETY: each of the `R` rows of `rows` holds `dim ≥ 8` numbers, and each output
    // holds the block's `R` rows (the caller's checks).
    unsafe {
        let t = transpose(acc);
        let mut sum = t[0];
        for tk in &t[1..] {
            sum = _mm256_add_ps(sum, *tk);
        }
        let mut tail = _mm256_setzero_ps();
        if rem > 0 {
            let last = dim - LANES;
            let w = transpose(std::array::from_fn(|r| _mm256_loadu_ps(rows.as_ptr().add((r % R) * dim + last))));
            for (k, wk) in w.iter().enumerate().skip(LANES - rem) {
                let e = _mm256_sub_ps(spread(ys, last + k), *wk);
                tail = _mm256_add_ps(tail, _mm256_mul_ps(e, e));
            }
        }
        let d = _mm256_add_ps(sum, tail);
        // Lanes `R·j ..` are input `j`'s rows of this block.
        match Y {
            1 => _mm256_storeu_ps(outs[0][b * R..(b + 1) * R].as_mut_ptr(), d),
            _ => {
                _mm_storeu_ps(outs[0][b * R..(b + 1) * R].as_mut_ptr(), _mm256_castps256_ps128(d));
                _mm_storeu_ps(outs[Y - 1][b * R..(b + 1) * R].as_mut_ptr(), _mm256_extractf128_ps::<1>(d));
            }
        }
    }
}

/// [`avx_blocks`] of two inputs with 16-lane registers, blocks of eight rows: input 0's
/// chunk in the low half of one register and input 1's in the high half, each row's chunk
/// broadcast to both halves, so one subtraction, product and addition serve both inputs.
/// Each (row, input) keeps its own eight lane sums in its half, over the same chunks in the
/// same order; the halves then end as [`finish_block`] ends eight rows of one input. Half
/// the subtractions are `fma(w, −1, y)`, as in [`avx_blocks`]. Returns the rows done.
///
/// # Safety
/// The CPU must have AVX-512F; [`check`] has passed for both inputs and outputs.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn avx512_pair_blocks(
    prototypes: &[f32],
    dim: usize,
    ys: [&[f32]; 2],
    mut outs: [&mut [f32]; 2],
) -> usize {
    const R: usize = LANES;
    // As in `avx_blocks`, hidden from the optimiser.
    let minus_one = std::hint::black_box(_mm512_set1_ps(-1.0));
    let blocks = whole_blocks(prototypes, dim, R);
    let done = blocks.len() * R;
    for (b, rows) in blocks.enumerate() {
        let mut acc = [_mm512_setzero_ps(); R];
        // SAFETY: as in `avx_blocks`, for both inputs.
        unsafe {
            for c in 0..dim / LANES {
                let y0 = _mm256_castps_pd(_mm256_loadu_ps(ys[0].as_ptr().add(c * LANES)));
                let y1 = _mm256_castps_pd(_mm256_loadu_ps(ys[1].as_ptr().add(c * LANES)));
                let y = _mm512_castpd_ps(_mm512_insertf64x4::<1>(_mm512_castpd256_pd512(y0), y1));
                for (u, a) in acc.iter_mut().enumerate() {
                    let w = _mm256_loadu_pd(rows.as_ptr().add(u * dim + c * LANES).cast());
                    let w = _mm512_castpd_ps(_mm512_broadcast_f64x4(w));
                    let e = if u.is_multiple_of(2) { _mm512_fmadd_ps(w, minus_one, y) } else { _mm512_sub_ps(y, w) };
                    *a = _mm512_add_ps(*a, _mm512_mul_ps(e, e));
                }
            }
            let half = |j: usize| -> [__m256; LANES] {
                std::array::from_fn(|u| {
                    let a = _mm512_castps_pd(acc[u]);
                    _mm256_castpd_ps(if j == 0 { _mm512_castpd512_pd256(a) } else { _mm512_extractf64x4_pd::<1>(a) })
                })
            };
            let [o0, o1] = &mut outs;
            finish_block::<R, 1>(half(0), rows, dim, &[ys[0]], &mut [&mut **o0], b);
            finish_block::<R, 1>(half(1), rows, dim, &[ys[1]], &mut [&mut **o1], b);
        }
    }
    done
}

/// Number `i` of each input over its lanes: lane `r` is `ys[r / R][i]` (`Y` is 1 or 2).
#[inline(always)]
fn spread<const Y: usize>(ys: &[&[f32]; Y], i: usize) -> __m256 {
    // SAFETY: only called from AVX functions (inlined into them).
    unsafe {
        match Y {
            1 => _mm256_broadcast_ss(&ys[0][i]),
            _ => _mm256_insertf128_ps::<1>(
                _mm256_castps128_ps256(_mm_broadcast_ss(&ys[0][i])),
                _mm_broadcast_ss(&ys[Y - 1][i]),
            ),
        }
    }
}

/// The 8 × 8 transpose: lane `r` of result `k` is lane `k` of `a[r]`.
#[inline(always)]
fn transpose(a: [__m256; LANES]) -> [__m256; LANES] {
    // SAFETY: only called from AVX functions (inlined into them).
    unsafe {
        let lo = |x, y| _mm256_unpacklo_ps(x, y);
        let hi = |x, y| _mm256_unpackhi_ps(x, y);
        let (t0, t1, t2, t3) = (lo(a[0], a[1]), hi(a[0], a[1]), lo(a[2], a[3]), hi(a[2], a[3]));
        let (t4, t5, t6, t7) = (lo(a[4], a[5]), hi(a[4], a[5]), lo(a[6], a[7]), hi(a[6], a[7]));
        let (s0, s1) = (_mm256_shuffle_ps::<0x44>(t0, t2), _mm256_shuffle_ps::<0xEE>(t0, t2));
        let (s2, s3) = (_mm256_shuffle_ps::<0x44>(t1, t3), _mm256_shuffle_ps::<0xEE>(t1, t3));
        let (s4, s5) = (_mm256_shuffle_ps::<0x44>(t4, t6), _mm256_shuffle_ps::<0xEE>(t4, t6));
        let (s6, s7) = (_mm256_shuffle_ps::<0x44>(t5, t7), _mm256_shuffle_ps::<0xEE>(t5, t7));
        let (p, q) = (_mm256_permute2f128_ps::<0x20>, _mm256_permute2f128_ps::<0x31>);
        [p(s0, s4), p(s1, s5), p(s2, s6), p(s3, s7), q(s0, s4), q(s1, s5), q(s2, s6), q(s3, s7)]
    }
}
