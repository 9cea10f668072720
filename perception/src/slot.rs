//! One slot of the perception stage: a scan in, a feature frame out.

use crate::features::{FeatureMap, compute_features};
use crate::gng::Gng;
use soda_shared::config::{GngParams, Invalid};
use soda_shared::msg::{BEAMS, FeatureFrame, MAX_TOP_N, NO_UNIT, ScanFrame};

/// What one slot of the pipeline does with its scans.
// One per slot, built once and never moved in a loop: boxing the network would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum PerceptionSlot {
    /// Babbling: every scan trains the slot's own GNG, then is featurised by it.
    Train { gng: Gng },
    /// A trained network: features only.
    Serve(FeatureMap),
}

impl PerceptionSlot {
    /// A slot training a fresh network on its scans ([`BEAMS`] wide).
    ///
    /// # Panics
    /// If `params` are invalid (see [`Gng::new`]).
    pub fn train(params: GngParams) -> Self {
        Self::Train { gng: Gng::new(params, BEAMS) }
    }

    /// [`PerceptionSlot::train`], returning what is wrong with the parameters.
    pub fn try_train(params: GngParams) -> Result<Self, Invalid> {
        Ok(Self::Train { gng: Gng::try_new(params, BEAMS)? })
    }

    /// A slot serving features from a frozen network.
    pub fn serve(map: FeatureMap) -> Self {
        Self::Serve(map)
    }

    /// Answers one scan.
    ///
    /// Copies `run_id, tick, slot, episode, stall, compass, in_goal, tile` from the scan. In
    /// `Train` the GNG first trains on `scan.ranges`, then the features are computed straight
    /// from the live network's storage (no copy into a [`FeatureMap`]: it changes every
    /// signal). A network of fewer than two units gives `units = 0`, `winner = NO_UNIT`.
    /// `Serve` only computes, and allocates nothing.
    ///
    /// # Panics
    /// In `Serve`, if the map's dimension is not [`BEAMS`].
    pub fn process(&mut self, scan: &ScanFrame, out: &mut FeatureFrame) {
        copy_header(scan, out);
        if scan.halted != 0 {
            // A halted slot (its agent is done): no training, no features; `out` keeps the last.
            return;
        }
        match self {
            Self::Train { gng } => {
                gng.train_one(&scan.ranges);
                if gng.units() < 2 {
                    out.units = 0;
                    out.winner = NO_UNIT;
                    out.top_n = [NO_UNIT; MAX_TOP_N];
                    out.top_n_len = 0;
                    out.activations.fill(0.0);
                } else {
                    let sigma = gng.feature_sigma() as f32;
                    compute_features(gng.prototypes(), gng.dim(), sigma, &scan.ranges, out);
                }
            }
            Self::Serve(map) => map.compute(&scan.ranges, out),
        }
    }

    /// The network being trained (`None` when serving).
    pub fn gng(&self) -> Option<&Gng> {
        match self {
            Self::Train { gng } => Some(gng),
            Self::Serve(_) => None,
        }
    }

    /// The map features come from when serving (`None` when training).
    pub fn map(&self) -> Option<&FeatureMap> {
        match self {
            Self::Train { .. } => None,
            Self::Serve(m) => Some(m),
        }
    }

    /// Freezes a training slot's network into a serving slot (a serving slot stays as it is).
    pub fn freeze(self) -> Self {
        match self {
            Self::Train { gng } => Self::Serve(FeatureMap::from_gng(&gng)),
            s => s,
        }
    }
}

/// The scan's fields a feature frame repeats.
fn copy_header(scan: &ScanFrame, out: &mut FeatureFrame) {
    out.run_id = scan.run_id;
    out.tick = scan.tick;
    out.slot = scan.slot;
    out.episode = scan.episode;
    out.stall = scan.stall;
    out.compass = scan.compass;
    out.in_goal = scan.in_goal;
    out.tile = scan.tile;
}

/// The perception slots of one pipeline, answering a tick's scans together: each slot's frame
/// is what [`PerceptionSlot::process`] gives it, bit for bit, but the serving slots of one
/// network go two at a time through [`FeatureMap::compute_pair`], which reads each prototype
/// once for both. Which slots pair up changes nothing but the speed.
#[derive(Debug, Clone)]
pub struct PerceptionStage {
    slots: Vec<PerceptionSlot>,
    /// The order slots are answered in: those serving one network side by side (networks in
    /// the order of their first slot, slots in index order within one).
    order: Vec<usize>,
}

impl PerceptionStage {
    /// The stage of `slots` (slot `k` answers scan `k`); slots share a network when their maps
    /// are clones ([`FeatureMap::shares_prototypes`]).
    pub fn new(slots: Vec<PerceptionSlot>) -> Self {
        let network_of = |k: usize| match &slots[k] {
            PerceptionSlot::Serve(m) => {
                (0..k).find(|&j| slots[j].map().is_some_and(|o| o.shares_prototypes(m))).unwrap_or(k)
            }
            PerceptionSlot::Train { .. } => k,
        };
        let mut order: Vec<usize> = (0..slots.len()).collect();
        order.sort_by_cached_key(|&k| (network_of(k), k));
        Self { slots, order }
    }

    /// Answers `scans[k]` into `out[k]` for every slot `k`. Allocation-free.
    ///
    /// # Panics
    /// If `scans` or `out` do not hold one frame per slot; as [`PerceptionSlot::process`].
    pub fn process(&mut self, scans: &[ScanFrame], out: &mut [FeatureFrame]) {
        assert!(
            scans.len() == self.slots.len() && out.len() == self.slots.len(),
            "{} slots, {} scans, {} feature frames",
            self.slots.len(),
            scans.len(),
            out.len()
        );
        // A serving slot waiting for a partner of its network, the next slot in `order`.
        let mut waiting: Option<usize> = None;
        for &k in &self.order {
            let serving = scans[k].halted == 0 && matches!(self.slots[k], PerceptionSlot::Serve(_));
            if !serving {
                self.slots[k].process(&scans[k], &mut out[k]);
                continue;
            }
            let Some(j) = waiting.take() else {
                waiting = Some(k);
                continue;
            };
            match (&self.slots[j], &self.slots[k]) {
                (PerceptionSlot::Serve(map), PerceptionSlot::Serve(other)) if map.shares_prototypes(other) => {
                    let Ok([oj, ok]) = out.get_disjoint_mut([j, k]) else { unreachable!("slots {j} and {k} differ") };
                    copy_header(&scans[j], oj);
                    copy_header(&scans[k], ok);
                    map.compute_pair([&scans[j].ranges, &scans[k].ranges], [oj, ok]);
                }
                _ => {
                    self.slots[j].process(&scans[j], &mut out[j]);
                    waiting = Some(k);
                }
            }
        }
        if let Some(j) = waiting {
            self.slots[j].process(&scans[j], &mut out[j]);
        }
    }

    /// The slots, in index order.
    pub fn slots(&self) -> &[PerceptionSlot] {
        &self.slots
    }

    /// The slots, in index order (a training slot holds its network).
    pub fn into_slots(self) -> Vec<PerceptionSlot> {
        self.slots
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use soda_shared::msg::Tile;

    fn scan(tick: u64, v: f32) -> ScanFrame {
        let mut s = ScanFrame {
            run_id: 0xabc,
            tick,
            slot: 3,
            episode: 9,
            stall: 1,
            compass: 5,
            in_goal: 1,
            tile: Tile { present: 1, _pad: 0, x: 4, y: 7 },
            ..Default::default()
        };
        for (k, r) in s.ranges.iter_mut().enumerate() {
            *r = v + (k as f32 * 0.05 + tick as f32).sin();
        }
        s
    }

    #[test]
    fn process_copies_the_header_fields() {
        for mut slot in [
            PerceptionSlot::train(GngParams::soda_laser()),
            PerceptionSlot::serve(FeatureMap::new(vec![0.5; 2 * BEAMS], BEAMS, 1.0).unwrap()),
        ] {
            let mut out = FeatureFrame::default();
            let s = scan(42, 2.0);
            slot.process(&s, &mut out);
            assert_eq!((out.run_id, out.tick, out.slot, out.episode), (0xabc, 42, 3, 9));
            assert_eq!((out.stall, out.compass, out.in_goal), (1, 5, 1));
            assert_eq!(out.tile, s.tile);
        }
    }

    /// Two networks interleaved, a training slot among them and slots halting on and off: the
    /// stage answers every slot as its own `process` does, whichever partner it gets.
    #[test]
    fn the_stage_answers_each_slot_as_the_slot_alone() {
        let net = |v: f32| {
            let protos: Vec<f32> = (0..9 * BEAMS).map(|k| v + ((k * 7919) % 113) as f32 / 40.0).collect();
            FeatureMap::new(protos, BEAMS, 1.5).unwrap()
        };
        let (a, b) = (net(0.5), net(1.0));
        let slots = vec![
            PerceptionSlot::serve(a.clone()),
            PerceptionSlot::serve(b.clone()),
            PerceptionSlot::train(GngParams::soda_laser()),
            PerceptionSlot::serve(a.clone()),
            PerceptionSlot::serve(b),
            PerceptionSlot::serve(a),
        ];
        let mut alone = slots.clone();
        let mut stage = PerceptionStage::new(slots);
        assert_eq!(stage.order, [0, 3, 5, 1, 4, 2], "one network's slots side by side");
        let (mut want, mut got) = (vec![FeatureFrame::default(); 6], vec![FeatureFrame::default(); 6]);
        for t in 0..40u64 {
            let scans: Vec<ScanFrame> = (0..6)
                .map(|k| {
                    let mut s = scan(t, 1.0 + 0.3 * k as f32);
                    s.slot = k as u32;
                    s.halted = u8::from((t + k) % 5 == 0 || (k == 3 && t > 30));
                    s
                })
                .collect();
            for ((slot, s), w) in alone.iter_mut().zip(&scans).zip(&mut want) {
                slot.process(s, w);
            }
            stage.process(&scans, &mut got);
            for k in 0..6 {
                let bits = |f: &FeatureFrame| f.activations.map(f32::to_bits);
                assert_eq!(bits(&got[k]), bits(&want[k]), "tick {t}, slot {k}");
                assert_eq!(got[k], want[k], "tick {t}, slot {k}");
            }
        }
        assert_eq!(stage.slots()[2].gng().unwrap().prototypes(), alone[2].gng().unwrap().prototypes());
    }

    #[test]
    fn a_halted_scan_is_neither_learned_nor_featured() {
        let mut slot = PerceptionSlot::train(GngParams::soda_laser());
        let mut out = FeatureFrame::default();
        for t in 0..50 {
            slot.process(&scan(t, 1.0 + 0.05 * t as f32), &mut out);
        }
        let (gng, before) = (slot.gng().unwrap().clone(), out);
        let mut halted = scan(50, 7.0);
        halted.halted = 1;
        slot.process(&halted, &mut out);
        assert_eq!(slot.gng().unwrap().prototypes(), gng.prototypes(), "no training on a halted scan");
        assert_eq!(slot.gng().unwrap().units(), gng.units());
        assert_eq!(
            (out.activations, out.winner, out.top_n),
            (before.activations, before.winner, before.top_n),
            "features kept"
        );
        assert_eq!(out.tick, 50, "the header is this tick's");
    }

    #[test]
    fn training_gives_no_features_until_two_units_then_matches_a_frozen_copy() {
        let mut slot = PerceptionSlot::train(GngParams { link_initial: true, ..GngParams::soda_laser() });
        let mut out = FeatureFrame::default();
        slot.process(&scan(0, 1.0), &mut out);
        assert_eq!((out.units, out.winner, out.top_n_len), (0, NO_UNIT, 0));
        for t in 1..500 {
            slot.process(&scan(t, 1.0 + (t % 3) as f32), &mut out);
        }
        assert_eq!(slot.gng().unwrap().signals(), 500);
        // The features of the last scan came from the network as trained on it.
        let frozen = FeatureMap::from_gng(slot.gng().unwrap());
        let mut again = FeatureFrame::default();
        frozen.compute(&scan(499, 1.0 + (499 % 3) as f32).ranges, &mut again);
        assert_eq!(again.activations, out.activations);
        assert_eq!(again.top_n(), out.top_n());
        assert!(out.units >= 2);
        assert_eq!(
            PerceptionSlot::try_train(GngParams { lambda: 0, ..GngParams::default() }).unwrap_err().field,
            "lambda"
        );
        let served = slot.freeze();
        assert!(served.gng().is_none() && served.map().is_some());
    }
}
