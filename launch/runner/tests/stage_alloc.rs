//! The stages' per-tick methods allocate nothing once set up: the sim stage's step and the
//! perception stage's process, built from a run spec as a pipeline process builds them.
//!
//! This test binary holds only this one test, so no other thread allocates meanwhile.

use soda_runner::spec::{Layout, RunSpec, Setting};
use soda_runner::stage::{AgentStage, PerceptionStage, SimStage};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::{FeatureFrame, MotorCommand};
use std::alloc::{GlobalAlloc, Layout as AllocLayout, System};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

struct Counting;
static ALLOCS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: AllocLayout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: AllocLayout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: AllocLayout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn sim_and_perception_stages_allocate_nothing_a_tick() {
    let dir = tempfile::tempdir().unwrap();
    let map = Arc::new(soda_sim::Map::open("tmaze").unwrap());
    let g = soda_runner::babble(
        map.clone(),
        &SimConfig::default(),
        &AgentConfig::default(),
        GngParams { max_units: 30, ..GngParams::soda_laser() },
        soda_agent::BabbleKind::Primitive,
        3,
        0,
        3000,
    )
    .unwrap();
    let model = dir.path().join("g.gng");
    soda_perception::save_model(&model, &g).unwrap();
    let setting = Setting {
        map: "tmaze".into(),
        seed: 3,
        sim: SimConfig::default(),
        agent: AgentConfig::default(),
        gng: GngParams::soda_laser(),
    };
    let layout = Layout { pipelines: 1, max_slots: None };
    let spec = RunSpec::train(setting, &NavAgent::ALL, &[model], 4, u32::MAX, layout, dir.path().into()).unwrap();
    let slots = &spec.pipelines[0];
    let mut sim = SimStage::from_spec(&spec, map, slots).unwrap();
    let mut perception = PerceptionStage::from_spec(&spec, slots).unwrap();
    let mut agents = AgentStage::from_spec(&spec, slots).unwrap();
    let mut features = vec![FeatureFrame::default(); slots.len()];
    let mut commands = vec![MotorCommand::default(); slots.len()];
    sim.start();
    let mut counted = 0;
    for tick in 0..6000 {
        let before = ALLOCS.load(Ordering::SeqCst);
        perception.process(sim.scans(), &mut features);
        let after = ALLOCS.load(Ordering::SeqCst);
        // The agents may grow a Sarsa row for a newly met state: not counted here.
        agents.act(&features, sim.poses(), &mut commands, |_, _| {});
        let before_step = ALLOCS.load(Ordering::SeqCst);
        sim.step(&commands).unwrap();
        let after_step = ALLOCS.load(Ordering::SeqCst);
        if tick >= 1000 {
            counted += (after - before) + (after_step - before_step);
        }
    }
    assert_eq!(counted, 0, "the sim and perception stages allocated {counted} times in 5000 warm ticks");
}
