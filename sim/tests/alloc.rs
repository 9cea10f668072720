//! The per-tick path allocates nothing: a counting global allocator around warm
//! `World::step`s (driving, colliding, turning and every kind of reset) on the ACES floor.

use soda_shared::config::SimConfig;
use soda_shared::msg::{MotorCommand, ResetKind, ScanFrame};
use soda_sim::{Map, World};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn world_step_allocates_nothing() {
    let map = Arc::new(Map::builtin("aces").unwrap());
    let trials: Vec<u64> = (0..8).collect();
    let mut w = World::new(map, &SimConfig::default(), 1, 2, &trials).unwrap();
    let mut scans = vec![ScanFrame::default(); 8];
    let mut cmds = vec![MotorCommand::default(); 8];
    w.observe(&mut scans);
    let fill = |t: u64, cmds: &mut [MotorCommand]| {
        for (k, c) in cmds.iter_mut().enumerate() {
            *c = match (t + k as u64) % 50 {
                0 => MotorCommand { reset: ResetKind::RandomFree as u8, ..MotorCommand::default() },
                1 => MotorCommand { reset: ResetKind::Start as u8, ..MotorCommand::default() },
                2 => MotorCommand {
                    reset: ResetKind::Pose as u8,
                    reset_pose: [39.1, 10.0, 1.57],
                    ..MotorCommand::default()
                },
                3..=10 => MotorCommand { omega: 0.35, ..MotorCommand::default() },
                _ => MotorCommand { v: 0.5, ..MotorCommand::default() },
            };
        }
    };
    for t in 0..100 {
        fill(t, &mut cmds);
        w.step(&cmds, &mut scans);
    }
    ALLOCS.store(0, Ordering::SeqCst);
    COUNTING.store(true, Ordering::SeqCst);
    let mut stalls = 0;
    for t in 100..1100 {
        fill(t, &mut cmds);
        w.step(&cmds, &mut scans);
        stalls += scans.iter().filter(|s| s.stall == 1).count();
    }
    COUNTING.store(false, Ordering::SeqCst);
    assert!(stalls > 0, "the drive never collided: the test did not exercise the collision path");
    assert_eq!(ALLOCS.load(Ordering::SeqCst), 0, "World::step allocated");
}
