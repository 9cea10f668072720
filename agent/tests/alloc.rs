//! Once its tables have met every state, `SlotAgent::act` allocates nothing.

use soda_agent::{AgentKind, SlotAgent};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, SimConfig};
use soda_shared::msg::{FeatureFrame, MotorCommand, PoseFrame};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

struct Counting;
static ALLOCS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

/// A cycle of 50 frames over 10 units whose winner and Top-N change every few frames.
fn frames() -> Vec<FeatureFrame> {
    (0..50u64)
        .map(|t| {
            let mut f = FeatureFrame { tick: t, units: 10, top_n_len: 8, ..Default::default() };
            let c = (t as f32 * 0.25).sin() * 4.5 + 4.5;
            for i in 0..10 {
                f.activations[i] = (-((i as f32 - c) / 2.0).powi(2)).exp();
            }
            let mut idx: Vec<u16> = (0..10).collect();
            idx.sort_by(|&a, &b| f.activations[b as usize].total_cmp(&f.activations[a as usize]));
            f.top_n.copy_from_slice(&idx[..8]);
            f.winner = idx[0];
            f
        })
        .collect()
}

#[test]
fn act_allocates_nothing_once_warm() {
    let fs = frames();
    let sim = SimConfig::default();
    let mut cfg = AgentConfig::default();
    cfg.nav.timeout = 300;
    for kind in NavAgent::ALL.map(AgentKind::Nav) {
        let mut a = SlotAgent::new(kind, &cfg, &sim, 1, 0, u32::MAX);
        let (pose, mut cmd) = (PoseFrame::default(), MotorCommand::default());
        // Warm up until a full pass meets no new state (tables and trace lists stop growing).
        for f in fs.iter().cycle().take(200_000) {
            a.act(f, &pose, &mut cmd);
        }
        let before = ALLOCS.load(Ordering::Relaxed);
        for f in fs.iter().cycle().take(10_000) {
            a.act(f, &pose, &mut cmd);
        }
        let n = ALLOCS.load(Ordering::Relaxed) - before;
        assert_eq!(n, 0, "{kind:?}: {n} allocations in 10,000 warm ticks");
    }
}
