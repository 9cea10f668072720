//! Top-N: the indices of the `n` smallest of a slice of distances, smallest first.
//!
//! The order is `f32::total_cmp`'s, and equal distances rank the lower index first: the stable
//! order. Squared distances are never negative nor NaN, so for them this is the order of `<`;
//! the total order only makes every input rank the same way on every path.
//!
//! **Portable path.** A sorted insertion into the `n` kept so far, in index order. Which unit
//! enters and how far it moves depends on the data, so each entry is a branch the CPU cannot
//! predict (about `n ln(units/n)` entries).
//!
//! **AVX2 path, branch-free.** With every distance as an `i32` key ordered as `total_cmp`:
//! 1. the threshold `T`, the largest of the eight lane minima over the keys eight at a time:
//!    each lane holds at least one unit, so at least eight keys are `≤ T`, and every unit of
//!    the top eight is among the candidates `key ≤ T`;
//! 2. each candidate's rank, the number of candidates before it in the stable order (a
//!    smaller key, or the same key and a lower index), counted eight candidates a compare;
//! 3. the candidate of rank `r < n` goes to place `r`.
//!
//! Both give the same indices (a test compares them with a stable sort, ties and all). Many
//! equal keys could make the candidates many; past 32 (`MAX_CANDIDATES`) the AVX2 path takes the
//! portable one.

use soda_shared::msg::{MAX_TOP_N, NO_UNIT};

/// The most candidates the AVX2 path ranks (the work grows as their square).
const MAX_CANDIDATES: usize = 32;

/// `d`'s position in the total order of `f32`, as an `i32`: negative floats have their
/// magnitude bits flipped, so that signed integer order is `f32::total_cmp`'s.
#[inline(always)]
fn key(d: f32) -> i32 {
    let b = d.to_bits() as i32;
    b ^ (((b >> 31) as u32) >> 1) as i32
}

/// Writes the indices of the `min(d.len(), MAX_TOP_N)` smallest of `d` to `out`, smallest
/// first in the stable order, [`NO_UNIT`] after them; returns how many.
///
/// # Panics
/// If `d` has more than 65,535 entries (indices are `u16`).
pub fn top_n(d: &[f32], out: &mut [u16; MAX_TOP_N]) -> usize {
    assert!(d.len() < NO_UNIT as usize, "top_n: {} distances, indices are u16", d.len());
    #[cfg(target_arch = "x86_64")]
    if x86::has_avx2() {
        // SAFETY: the CPU has AVX2, POPCNT and BMI1, checked just above.
        return unsafe { x86::top_n_avx2(d, out) };
    }
    top_n_portable(d, out)
}

/// [`top_n`] by sorted insertion, on any CPU.
pub fn top_n_portable(d: &[f32], out: &mut [u16; MAX_TOP_N]) -> usize {
    let n = d.len().min(MAX_TOP_N);
    let mut best = [i32::MAX; MAX_TOP_N];
    *out = [NO_UNIT; MAX_TOP_N];
    // The first n fill the list; then a unit enters only below the n-th.
    for (i, &x) in d[..n].iter().enumerate() {
        insert(&mut best, out, i, i, key(x));
    }
    for (i, &x) in d.iter().enumerate().skip(n) {
        let k = key(x);
        if k < best[n - 1] {
            insert(&mut best, out, n - 1, i, k);
        }
    }
    n
}

/// Puts unit `i` of key `k` into the sorted list, from place `at` up past every kept entry
/// whose key is larger: strict `<`, so an equal key ranks after the lower index.
#[inline(always)]
fn insert(best: &mut [i32; MAX_TOP_N], idx: &mut [u16; MAX_TOP_N], mut at: usize, i: usize, k: i32) {
    while at > 0 && k < best[at - 1] {
        best[at] = best[at - 1];
        idx[at] = idx[at - 1];
        at -= 1;
    }
    best[at] = k;
    idx[at] = i as u16;
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{MAX_CANDIDATES, key, top_n_portable};
    use soda_shared::msg::{MAX_TOP_N, NO_UNIT};
    use std::arch::x86_64::*;

    /// Keys of up to this many units stay on the stack; more take the portable path.
    const MAX_KEYS: usize = soda_shared::msg::MAX_UNITS;

    /// Whether the CPU has what [`top_n_avx2`] needs (every CPU with AVX2 has the other two).
    pub(super) fn has_avx2() -> bool {
        is_x86_feature_detected!("avx2") && is_x86_feature_detected!("popcnt") && is_x86_feature_detected!("bmi1")
    }

    /// [`super::top_n`] on AVX2 (module docs, steps 1–3).
    ///
    /// # Safety
    /// The CPU must have AVX2, POPCNT and BMI1.
    #[target_feature(enable = "avx2,popcnt,bmi1")]
    pub(super) unsafe fn top_n_avx2(d: &[f32], out: &mut [u16; MAX_TOP_N]) -> usize {
        // SAFETY: the caller's CPU has what `ranked` needs.
        if unsafe { ranked(d, out) } { MAX_TOP_N } else { top_n_portable(d, out) }
    }

    /// Steps 1–3 for `MAX_TOP_N < d.len() ≤ MAX_KEYS` with at most [`MAX_CANDIDATES`]
    /// candidates; `false` (and `out` unspecified) otherwise.
    ///
    /// # Safety
    /// The CPU must have AVX2, POPCNT and BMI1.
    #[target_feature(enable = "avx2,popcnt,bmi1")]
    pub(super) unsafe fn ranked(d: &[f32], out: &mut [u16; MAX_TOP_N]) -> bool {
        let units = d.len();
        if units <= MAX_TOP_N || units > MAX_KEYS {
            return false;
        }
        let regs = units.div_ceil(8);
        // The last register's lanes past `units` hold the largest key, which changes no minimum.
        let mut keys = [i32::MAX; MAX_KEYS];
        for (k, &x) in keys.iter_mut().zip(d) {
            *k = key(x);
        }
        // 1. T, the largest lane minimum (units > 8: every lane has a unit of its own).
        // SAFETY: `regs · 8 ≤ MAX_KEYS`, the length of `keys`.
        let mut lane_min = unsafe { load(&keys, 0) };
        for r in 1..regs {
            // SAFETY: as above.
            lane_min = _mm256_min_epi32(lane_min, unsafe { load(&keys, r) });
        }
        let t = _mm256_set1_epi32(hmax(lane_min));
        // The candidates, keys ≤ T, in index order (the padded lanes left out: T may be the
        // largest key).
        let mut masks = [0u64; MAX_KEYS / 64];
        for r in 0..regs {
            // SAFETY: as above.
            let above = _mm256_cmpgt_epi32(unsafe { load(&keys, r) }, t);
            let bits = !(_mm256_movemask_ps(_mm256_castsi256_ps(above)) as u32) & 0xFF;
            masks[r / 8] |= (bits as u64) << (8 * (r % 8));
        }
        if !units.is_multiple_of(64) {
            masks[units / 64] &= (1u64 << (units % 64)) - 1;
        }
        let count: usize = masks.iter().map(|m| m.count_ones() as usize).sum();
        if count > MAX_CANDIDATES {
            return false;
        }
        let mut cand_k = [i32::MAX; MAX_CANDIDATES + 8];
        let mut cand_i = [NO_UNIT; MAX_CANDIDATES + 8];
        let mut c = 0;
        for (w, &m) in masks.iter().enumerate().take(units.div_ceil(64)) {
            let mut bits = m;
            while bits != 0 {
                let i = 64 * w + bits.trailing_zeros() as usize;
                cand_k[c] = keys[i];
                cand_i[c] = i as u16;
                c += 1;
                bits &= bits - 1;
            }
        }
        // 2. and 3. Each candidate's rank among them (the padding's largest keys come after
        // every candidate, so they count for none); ranks past the top go to a spare place.
        let mut place = [NO_UNIT; MAX_TOP_N + 1];
        let mut ranks = [0i32; MAX_CANDIDATES + 8];
        for q in 0..count.div_ceil(8) {
            // Eight candidates a register, each compared with every candidate `j` in turn.
            // SAFETY: `8q + 8 ≤ MAX_CANDIDATES + 8`, the length of `cand_k`.
            let kc = unsafe { load(&cand_k, q) };
            let pc = _mm256_add_epi32(lanes(), _mm256_set1_epi32(8 * q as i32));
            let mut rank = _mm256_setzero_si256();
            for (j, &k) in cand_k[..count].iter().enumerate() {
                let (kj, pj) = (_mm256_set1_epi32(k), _mm256_set1_epi32(j as i32));
                let tie_before = _mm256_and_si256(_mm256_cmpeq_epi32(kc, kj), _mm256_cmpgt_epi32(pc, pj));
                // A true compare is −1: subtracting it counts one.
                rank = _mm256_sub_epi32(rank, _mm256_or_si256(_mm256_cmpgt_epi32(kc, kj), tie_before));
            }
            // SAFETY: as `load`.
            unsafe { _mm256_storeu_si256(ranks.as_mut_ptr().add(8 * q).cast(), rank) };
        }
        for c in 0..count {
            place[(ranks[c] as usize).min(MAX_TOP_N)] = cand_i[c];
        }
        out.copy_from_slice(&place[..MAX_TOP_N]);
        true
    }

    /// Keys `8r .. 8r + 8` of `keys`.
    ///
    /// # Safety
    /// The CPU must have AVX; `8r + 8 ≤ keys.len()`.
    #[inline(always)]
    unsafe fn load(keys: &[i32], r: usize) -> __m256i {
        debug_assert!(8 * r + 8 <= keys.len());
        // SAFETY: the caller's.
        unsafe { _mm256_loadu_si256(keys.as_ptr().add(8 * r).cast()) }
    }

    /// `0, 1, …, 7`.
    #[inline(always)]
    fn lanes() -> __m256i {
        // SAFETY: only called from AVX2 functions (inlined into them).
        unsafe { _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7) }
    }

    /// The largest of the eight lanes.
    #[inline(always)]
    fn hmax(v: __m256i) -> i32 {
        // SAFETY: only called from AVX2 functions (inlined into them).
        unsafe {
            let m = _mm_max_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256::<1>(v));
            let m = _mm_max_epi32(m, _mm_shuffle_epi32::<0b01_00_11_10>(m));
            let m = _mm_max_epi32(m, _mm_shuffle_epi32::<0b10_11_00_01>(m));
            _mm_cvtsi128_si32(m)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stable order by `total_cmp`, the definition.
    fn sorted(d: &[f32]) -> Vec<u16> {
        let mut order: Vec<usize> = (0..d.len()).collect();
        order.sort_by(|&a, &b| d[a].total_cmp(&d[b]));
        let mut want: Vec<u16> = order.iter().take(MAX_TOP_N).map(|&i| i as u16).collect();
        want.resize(MAX_TOP_N, NO_UNIT);
        want
    }

    #[test]
    fn every_path_gives_the_stable_order() {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let (mut ranked, mut eligible) = (0, 0);
        for units in [0, 1, 7, 8, 9, 15, 16, 17, 23, 40, 100, 255, 256, 300] {
            for round in 0..300 {
                let d: Vec<f32> = (0..units)
                    .map(|_| {
                        let x = next();
                        match round % 4 {
                            // Few distinct values: many ties.
                            0 => (x >> 40) as f32 % 6.0,
                            // Spread values, now and then a tie with a neighbour's.
                            1 => (x >> 41) as f32 / 1e6,
                            // The odd value of any sign, zero of either sign, infinities, NaN.
                            2 => match x % 11 {
                                0 => -0.0,
                                1 => f32::INFINITY,
                                2 => f32::NAN,
                                3 => -f32::NAN,
                                4 => -1.5,
                                _ => (x >> 44) as f32 / 64.0,
                            },
                            _ => f32::from_bits((x >> 32) as u32 & 0x7F80_0000 | 0x0040_0000),
                        }
                    })
                    .collect();
                let want = sorted(&d);
                let mut got = [0u16; MAX_TOP_N];
                assert_eq!(top_n(&d, &mut got), units.min(MAX_TOP_N));
                assert_eq!(got.to_vec(), want, "dispatched, {units} units, round {round}: {d:?}");
                let mut portable = [0u16; MAX_TOP_N];
                top_n_portable(&d, &mut portable);
                assert_eq!(portable.to_vec(), want, "portable, {units} units, round {round}");
                eligible += (MAX_TOP_N < units && units <= soda_shared::msg::MAX_UNITS) as usize;
                #[cfg(target_arch = "x86_64")]
                if x86::has_avx2() {
                    let mut avx = [0u16; MAX_TOP_N];
                    // SAFETY: checked just above.
                    if unsafe { x86::ranked(&d, &mut avx) } {
                        assert_eq!(avx.to_vec(), want, "ranked, {units} units, round {round}");
                        ranked += 1;
                    }
                }
            }
        }
        // On a CPU with AVX2, the branch-free path ranked most of what it could (not the rounds
        // of few distinct values, whose ties make too many candidates).
        #[cfg(target_arch = "x86_64")]
        if x86::has_avx2() {
            assert!(2 * ranked > eligible, "the branch-free path ranked {ranked} of {eligible}");
        }
    }
}
