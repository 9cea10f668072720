//! The Serve path allocates nothing: a counting global allocator watches `process`, one slot's
//! and a whole stage's.
//!
//! This test binary holds only this one test, so no other thread allocates meanwhile.

use soda_perception::{FeatureMap, Gng, PerceptionSlot, PerceptionStage};
use soda_shared::config::GngParams;
use soda_shared::msg::{BEAMS, FeatureFrame, ScanFrame};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

struct Counting;
static ALLOCS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn scan(t: u64) -> ScanFrame {
    let mut s = ScanFrame { tick: t, ..Default::default() };
    for (k, r) in s.ranges.iter_mut().enumerate() {
        *r = 2.0 + ((k as u64 * 7 + t * 13) % 50) as f32 / 10.0;
    }
    s
}

#[test]
fn serve_and_train_steps_do_not_allocate() {
    let mut g = Gng::new(GngParams { lambda: 20, ..GngParams::soda_laser() }, BEAMS);
    for t in 0..3000 {
        g.train_one(&scan(t).ranges);
    }
    assert!(g.units() > 50, "{}", g.units());
    let mut slot = PerceptionSlot::serve(FeatureMap::from_gng(&g));
    let scans: Vec<ScanFrame> = (0..200).map(scan).collect();
    let mut out = FeatureFrame::default();
    let before = ALLOCS.load(Ordering::SeqCst);
    for s in &scans {
        slot.process(s, &mut out);
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "Serve allocated {} times in 200 scans", after - before);
    assert!(out.units > 50 && out.top_n_len == 8);

    // A stage of five slots serving one network (two pairs and a single) and one training.
    let map = FeatureMap::from_gng(&g);
    let mut slots = vec![PerceptionSlot::serve(map); 5];
    slots.push(PerceptionSlot::Train { gng: g.clone() });
    let mut stage = PerceptionStage::new(slots);
    let mut frames = vec![FeatureFrame::default(); 6];
    let before = ALLOCS.load(Ordering::SeqCst);
    for w in scans.windows(6) {
        stage.process(w, &mut frames);
    }
    assert_eq!(ALLOCS.load(Ordering::SeqCst) - before, 0, "the stage allocated");
    assert!(frames.iter().all(|f| f.units > 50));

    // The training step allocates nothing either (storage is sized for max_units up front).
    let mut train = PerceptionSlot::Train { gng: g };
    let before = ALLOCS.load(Ordering::SeqCst);
    for s in &scans {
        train.process(s, &mut out);
    }
    assert_eq!(ALLOCS.load(Ordering::SeqCst) - before, 0, "Train allocated");
}
