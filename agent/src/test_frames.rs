//! Crafted feature frames for the unit tests.

use soda_shared::msg::{FeatureFrame, MAX_TOP_N, NO_UNIT};

/// A frame with the given activations; winner and Top-N follow from them (ties to the lower index).
pub(crate) fn from_activations(acts: &[f32]) -> FeatureFrame {
    let mut f = FeatureFrame { units: acts.len() as u16, ..Default::default() };
    f.activations[..acts.len()].copy_from_slice(acts);
    let mut idx: Vec<u16> = (0..acts.len() as u16).collect();
    idx.sort_by(|&a, &b| acts[b as usize].total_cmp(&acts[a as usize]).then(a.cmp(&b)));
    let n = idx.len().min(MAX_TOP_N);
    f.top_n[..n].copy_from_slice(&idx[..n]);
    f.top_n_len = n as u8;
    f.winner = idx.first().copied().unwrap_or(NO_UNIT);
    f
}
