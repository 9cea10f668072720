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
    fn small_integers_are_exact() {
        assert_eq!(sq_dist(&[0.0, 0.0], &[3.0, 4.0]), 25.0);
        assert_eq!(sq_dist(&[], &[]), 0.0);
        let a = [1.0f32; 19];
        let b = [3.0f32; 19];
        assert_eq!(sq_dist(&a, &b), 76.0);
    }
}
