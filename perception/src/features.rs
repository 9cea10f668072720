//! Gaussian features, the winner and Top-N (paper §3.1, §3.2).
//!
//! `f_i(y) = exp(−‖y − w_i‖² / 2σ²)`, σ = `feature_width` × the mean edge length of the GNG graph.
//! The winner is `argmax_i f_i(y)`, the nearest prototype; `Topⁿ(y)` lists the indices of
//! the n largest features, largest first. Both are ranked by the squared distance, which
//! `f` decreases strictly with: the order is the order of `f`, and it stays informative
//! where far units' `f` underflow to the same 0. Equal distances rank the lower index first
//! ([`crate::rank`]).
//! A map whose σ is 0 (no edges) gives `f = 1` at a prototype and 0 elsewhere. The
//! exponential is [`exp_neg`](crate::kernel::exp_neg): portable bits, vectorised.

use crate::gng::Gng;
use crate::kernel::{exp_neg_scaled, sq_dists, sq_dists_pair};
use crate::rank::top_n;
use soda_shared::msg::{FeatureFrame, MAX_TOP_N, MAX_UNITS, NO_UNIT};
use std::sync::Arc;

/// A frozen network: contiguous prototypes and the kernel width σ.
///
/// Clones share the prototypes: the slots serving one network read one copy, which stays in
/// cache across them instead of one copy per slot.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureMap {
    /// Row-major `units × dim`.
    prototypes: Arc<[f32]>,
    dim: usize,
    sigma: f32,
}

/// Why a [`FeatureMap`] cannot be built from the given parts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FeatureMapError {
    #[error("{len} prototype numbers are not a whole number of rows of dimension {dim}")]
    Ragged { len: usize, dim: usize },
    #[error("{units} units exceed the feature frame's {max}; train with max_units ≤ {max}")]
    TooManyUnits { units: usize, max: usize },
    #[error("sigma {sigma} is not a finite number ≥ 0")]
    BadSigma { sigma: f32 },
    #[error("dimension 0: prototypes need at least one number")]
    ZeroDim,
}

impl FeatureMap {
    /// Freezes `g`: its prototypes and σ = [`Gng::feature_sigma`].
    pub fn from_gng(g: &Gng) -> FeatureMap {
        FeatureMap { prototypes: g.prototypes().into(), dim: g.dim(), sigma: g.feature_sigma() as f32 }
    }

    /// A map from row-major prototypes and a σ of your choosing.
    pub fn new(prototypes: Vec<f32>, dim: usize, sigma: f32) -> Result<FeatureMap, FeatureMapError> {
        if dim == 0 {
            return Err(FeatureMapError::ZeroDim);
        }
        if !prototypes.len().is_multiple_of(dim) {
            return Err(FeatureMapError::Ragged { len: prototypes.len(), dim });
        }
        if prototypes.len() / dim > MAX_UNITS {
            return Err(FeatureMapError::TooManyUnits { units: prototypes.len() / dim, max: MAX_UNITS });
        }
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(FeatureMapError::BadSigma { sigma });
        }
        Ok(FeatureMap { prototypes: prototypes.into(), dim, sigma })
    }

    pub fn units(&self) -> usize {
        self.prototypes.len() / self.dim
    }
    pub fn dim(&self) -> usize {
        self.dim
    }
    pub fn sigma(&self) -> f32 {
        self.sigma
    }
    pub fn prototype(&self, i: usize) -> &[f32] {
        &self.prototypes[i * self.dim..(i + 1) * self.dim]
    }

    /// Fills `out.units`, `winner`, `top_n`, `top_n_len` and `activations` for input `y`.
    /// Leaves the header fields alone. Allocation-free.
    ///
    /// # Panics
    /// If `y.len() != self.dim()`.
    pub fn compute(&self, y: &[f32], out: &mut FeatureFrame) {
        compute_features(&self.prototypes, self.dim, self.sigma, y, out);
    }

    /// [`FeatureMap::compute`] for two inputs, bit for bit, reading each prototype once for
    /// both ([`sq_dists_pair`]).
    ///
    /// # Panics
    /// If either input's length is not `self.dim()`.
    pub fn compute_pair(&self, ys: [&[f32]; 2], outs: [&mut FeatureFrame; 2]) {
        compute_features_pair(&self.prototypes, self.dim, self.sigma, ys, outs);
    }

    /// Whether `other` is a clone of this map (shares its prototypes).
    pub fn shares_prototypes(&self, other: &FeatureMap) -> bool {
        Arc::ptr_eq(&self.prototypes, &other.prototypes)
    }
}

/// The features of `y` against row-major `prototypes` (at most [`MAX_UNITS`] of them).
pub(crate) fn compute_features(prototypes: &[f32], dim: usize, sigma: f32, y: &[f32], out: &mut FeatureFrame) {
    let units = begin(prototypes, dim, y, out);
    if units > 0 {
        sq_dists(prototypes, dim, y, &mut out.activations[..units]);
        rank_and_activate(units, sigma, out);
    }
}

/// [`compute_features`] of two inputs, the distances of both in one pass over the prototypes.
fn compute_features_pair(
    prototypes: &[f32],
    dim: usize,
    sigma: f32,
    [y0, y1]: [&[f32]; 2],
    [out0, out1]: [&mut FeatureFrame; 2],
) {
    let units = begin(prototypes, dim, y0, out0);
    begin(prototypes, dim, y1, out1);
    if units > 0 {
        sq_dists_pair(prototypes, dim, [y0, y1], [&mut out0.activations[..units], &mut out1.activations[..units]]);
        rank_and_activate(units, sigma, out0);
        rank_and_activate(units, sigma, out1);
    }
}

/// Checks `y`, fills `out`'s counts and clears what the features will not write; the number
/// of units.
fn begin(prototypes: &[f32], dim: usize, y: &[f32], out: &mut FeatureFrame) -> usize {
    assert_eq!(y.len(), dim, "feature input of {} numbers, prototypes of dimension {dim}", y.len());
    let units = prototypes.len() / dim;
    debug_assert!(units <= MAX_UNITS);
    out.units = units as u16;
    out.top_n_len = units.min(MAX_TOP_N) as u8;
    out.top_n = [NO_UNIT; MAX_TOP_N];
    out.activations[units..].fill(0.0);
    if units == 0 {
        out.winner = NO_UNIT;
    }
    units
}

/// From the squared distances in `out.activations[..units]`: the winner, Top-N and the
/// features in their place.
fn rank_and_activate(units: usize, sigma: f32, out: &mut FeatureFrame) {
    let d2 = &mut out.activations[..units];
    let mut best = [NO_UNIT; MAX_TOP_N];
    let n = top_n(d2, &mut best);
    if sigma > 0.0 {
        exp_neg_scaled(d2, -1.0 / (2.0 * sigma * sigma));
    } else {
        for a in d2.iter_mut() {
            *a = if *a == 0.0 { 1.0 } else { 0.0 };
        }
    }
    out.winner = best[0];
    out.top_n[..n].copy_from_slice(&best[..n]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use soda_shared::config::GngParams;

    fn frame() -> FeatureFrame {
        FeatureFrame::default()
    }

    #[test]
    fn features_match_a_direct_f64_computation() {
        let dim = 13;
        let protos: Vec<f32> = (0..20 * dim).map(|k| ((k * 7919) % 101) as f32 / 50.0).collect();
        let sigma = 0.9f32;
        let map = FeatureMap::new(protos.clone(), dim, sigma).unwrap();
        let y: Vec<f32> = (0..dim).map(|k| (k as f32 * 0.3).sin()).collect();
        let mut out = frame();
        map.compute(&y, &mut out);
        assert_eq!(out.units, 20);
        for i in 0..20 {
            let d2: f64 = (0..dim).map(|k| (y[k] as f64 - protos[i * dim + k] as f64).powi(2)).sum();
            let f = (-d2 / (2.0 * (sigma as f64).powi(2))).exp();
            assert!((out.activations[i] as f64 - f).abs() < 1e-5, "unit {i}: {} vs {f}", out.activations[i]);
        }
        assert!(out.activations[20..].iter().all(|&a| a == 0.0));
    }

    #[test]
    fn winner_is_largest_and_top_n_is_sorted() {
        let dim = 3;
        let protos: Vec<f32> = (0..30 * dim).map(|k| ((k * 31) % 17) as f32 / 4.0).collect();
        let map = FeatureMap::new(protos, dim, 1.5).unwrap();
        let mut out = frame();
        for t in 0..50 {
            let y = [t as f32 / 10.0, (t % 7) as f32 / 2.0, 1.0];
            map.compute(&y, &mut out);
            let acts = out.activations();
            let max = acts.iter().cloned().fold(f32::MIN, f32::max);
            assert_eq!(acts[out.winner as usize], max);
            assert_eq!(out.top_n_len as usize, MAX_TOP_N);
            assert_eq!(out.top_n()[0], out.winner);
            for w in out.top_n().windows(2) {
                assert!(acts[w[0] as usize] >= acts[w[1] as usize]);
            }
            // No unit outside the tuple beats the last one inside it.
            let last = acts[*out.top_n().last().unwrap() as usize];
            for (i, &a) in acts.iter().enumerate() {
                if !out.top_n().contains(&(i as u16)) {
                    assert!(a <= last, "unit {i} with {a} left out of {:?}", out.top_n());
                }
            }
        }
    }

    /// A pair gives each input what it gets alone, whatever the frames held before, for
    /// networks around the kernels' block sizes and with tied units.
    #[test]
    fn a_pair_computes_what_each_input_computes_alone() {
        for units in [1, 2, 5, 8, 13, 100] {
            let dim = 180;
            let mut protos: Vec<f32> = (0..units * dim).map(|k| ((k * 7919) % 997) as f32 / 125.0).collect();
            if units > 3 {
                let (a, b) = protos.split_at_mut(3 * dim);
                b[..dim].copy_from_slice(&a[dim..2 * dim]);
            }
            let map = FeatureMap::new(protos, dim, 2.5).unwrap();
            let inputs: Vec<Vec<f32>> =
                (0..4).map(|i| (0..dim).map(|k| ((k * 31 + i * 17) % 89) as f32 / 11.0).collect()).collect();
            for (y0, y1) in [(&inputs[0], &inputs[1]), (&inputs[2], &inputs[2]), (&inputs[3], &inputs[0])] {
                let (mut a0, mut a1) = (frame(), frame());
                map.compute(y0, &mut a0);
                map.compute(y1, &mut a1);
                let (mut p0, mut p1) = (frame(), frame());
                p0.activations.fill(7.0);
                p1.top_n = [3; MAX_TOP_N];
                map.compute_pair([y0, y1], [&mut p0, &mut p1]);
                let bits = |f: &FeatureFrame| f.activations.map(f32::to_bits);
                assert_eq!((bits(&p0), bits(&p1)), (bits(&a0), bits(&a1)), "{units} units");
                assert_eq!((p0, p1), (a0, a1), "{units} units");
            }
        }
    }

    #[test]
    fn ties_rank_the_lower_index_first() {
        // Units 3, 1 and 4 coincide: equal distances from any input.
        let protos = vec![9.0, 9.0, 0.0, 0.0, 5.0, 5.0, 0.0, 0.0, 0.0, 0.0];
        let map = FeatureMap::new(protos, 2, 1.0).unwrap();
        let mut out = frame();
        map.compute(&[0.5, 0.0], &mut out);
        assert_eq!(out.top_n(), &[1, 3, 4, 2, 0]);
        assert_eq!(out.winner, 1);
    }

    /// Top-N from distances with many ties: the first n of the indices sorted by distance,
    /// ties by index.
    #[test]
    fn top_n_is_the_stable_order_of_the_distances() {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        for units in [1, 7, 8, 9, 15, 16, 17, 23, 40, 100, MAX_UNITS] {
            for round in 0..200 {
                let mut out = frame();
                out.units = units as u16;
                for d in &mut out.activations[..units] {
                    s ^= s << 13;
                    s ^= s >> 7;
                    s ^= s << 17;
                    // Few distinct values: many ties.
                    *d = ((s >> 40) % 6) as f32 + if round % 2 == 0 { 0.0 } else { (units as f32) / 8.0 };
                }
                let d2: Vec<f32> = out.activations[..units].to_vec();
                rank_and_activate(units, 1.0, &mut out);
                let mut order: Vec<usize> = (0..units).collect();
                order.sort_by(|&a, &b| d2[a].total_cmp(&d2[b]));
                let n = units.min(MAX_TOP_N);
                let want: Vec<u16> = order[..n].iter().map(|&i| i as u16).collect();
                assert_eq!(&out.top_n[..n], &want[..], "{units} units, round {round}: {d2:?}");
                assert_eq!(out.winner, want[0]);
            }
        }
    }

    #[test]
    fn top_n_is_as_long_as_the_network_when_small() {
        let map = FeatureMap::new(vec![0.0, 1.0, 2.0], 1, 1.0).unwrap();
        let mut out = frame();
        out.activations.fill(7.0);
        map.compute(&[1.9], &mut out);
        assert_eq!(out.top_n(), &[2, 1, 0]);
        assert_eq!(out.top_n[3..], [NO_UNIT; MAX_TOP_N - 3]);
        assert!(out.activations[3..].iter().all(|&a| a == 0.0), "stale activations kept");
    }

    #[test]
    fn zero_sigma_is_a_nearest_indicator() {
        let map = FeatureMap::new(vec![0.0, 1.0], 1, 0.0).unwrap();
        let mut out = frame();
        map.compute(&[1.0], &mut out);
        assert_eq!(out.activations(), &[0.0, 1.0]);
        map.compute(&[0.4], &mut out);
        assert_eq!(out.activations(), &[0.0, 0.0]);
        assert_eq!(out.winner, 0);
    }

    #[test]
    fn sigma_is_the_feature_width_times_the_mean_edge_length() {
        let mut g = Gng::new(GngParams { link_initial: true, feature_width: 1.0, ..GngParams::default() }, 2);
        g.train_one(&[0.0, 0.0]);
        g.train_one(&[3.0, 4.0]);
        assert_eq!(FeatureMap::from_gng(&g).sigma(), 5.0);
        // Train a while, then compare with the edges' lengths summed by hand.
        for t in 0..2000u32 {
            let x = [(t * 37 % 101) as f32 / 10.0, (t * 53 % 97) as f32 / 10.0];
            g.train_one(&x);
        }
        let edges: Vec<_> = g.edges().collect();
        assert!(edges.len() > 10);
        let mean = edges
            .iter()
            .map(|&(i, j, _)| {
                let (a, b) = (g.prototype(i), g.prototype(j));
                ((a[0] as f64 - b[0] as f64).powi(2) + (a[1] as f64 - b[1] as f64).powi(2)).sqrt()
            })
            .sum::<f64>()
            / edges.len() as f64;
        let map = FeatureMap::from_gng(&g);
        assert!((map.sigma() as f64 - mean).abs() < 1e-6 * mean);
        assert_eq!(map.units(), g.units());
        assert_eq!(map.prototype(3), g.prototype(3));
        let mut half = Gng::new(GngParams { link_initial: true, feature_width: 0.5, ..GngParams::default() }, 2);
        half.train_one(&[0.0, 0.0]);
        half.train_one(&[3.0, 4.0]);
        assert_eq!(FeatureMap::from_gng(&half).sigma(), 2.5, "PLASTK's width: half the mean edge length");
    }

    #[test]
    fn bad_parts_are_refused() {
        assert_eq!(FeatureMap::new(vec![0.0; 5], 2, 1.0), Err(FeatureMapError::Ragged { len: 5, dim: 2 }));
        assert!(matches!(FeatureMap::new(vec![0.0; 257], 1, 1.0), Err(FeatureMapError::TooManyUnits { .. })));
        assert!(matches!(FeatureMap::new(vec![0.0; 2], 1, f32::NAN), Err(FeatureMapError::BadSigma { .. })));
        assert_eq!(FeatureMap::new(vec![], 0, 1.0), Err(FeatureMapError::ZeroDim));
    }
}
