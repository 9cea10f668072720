//! A whole [`RunSpec`] in this process: the reference backend that `soda experiment
//! --backend in-process`, `soda bench` and the pipeline tests hold the pipeline against.
//!
//! Each pipeline of the spec is one world stepped by [`Slots::run`] in a thread of its own, as
//! the pipeline steps it in three processes of its own; records are handed on as they come.

use crate::run::{Records, RunError, Slots, StageTimes};
use crate::spec::{self, RunSpec};
use soda_shared::msg::EpisodeRecord;
use soda_sim::Map;
use std::sync::Arc;

/// Runs `slots` in one world to the end; saves what training slots learned.
pub fn run_slots(
    spec: &RunSpec,
    map: Arc<Map>,
    slots: &[spec::SlotSpec],
    on_record: impl FnMut(&EpisodeRecord),
) -> Result<u64, RunError> {
    run_slots_timed(spec, map, slots, on_record, &mut StageTimes::default())
}

/// [`run_slots`], adding each stage's time to `times`.
pub(crate) fn run_slots_timed(
    spec: &RunSpec,
    map: Arc<Map>,
    slots: &[spec::SlotSpec],
    on_record: impl FnMut(&EpisodeRecord),
    times: &mut StageTimes,
) -> Result<u64, RunError> {
    let mut stages = Slots::from_spec(spec, map, slots)?;
    let ticks = stages.run_timed(&mut Records(on_record), times);
    stages.save()?;
    Ok(ticks)
}

/// Runs every pipeline of `spec` in a thread of its own; `on_record` sees each finished
/// episode as it arrives (in order within a pipeline, interleaved across pipelines).
pub fn run_spec(spec: &RunSpec, on_record: impl FnMut(&EpisodeRecord)) -> Result<(), RunError> {
    run_spec_timed(spec, on_record).map(|_| ())
}

/// [`run_spec`], returning the time each stage took, summed over the pipelines' threads.
pub fn run_spec_timed(spec: &RunSpec, mut on_record: impl FnMut(&EpisodeRecord)) -> Result<StageTimes, RunError> {
    let map = Arc::new(Map::open(&spec.map)?);
    let (tx, rx) = std::sync::mpsc::channel::<EpisodeRecord>();
    std::thread::scope(|scope| {
        let handles: Vec<_> = spec
            .pipelines
            .iter()
            .map(|slots| {
                let tx = tx.clone();
                let map = map.clone();
                scope.spawn(move || {
                    let mut times = StageTimes::default();
                    run_slots_timed(
                        spec,
                        map,
                        slots,
                        |r| {
                            let _ = tx.send(*r);
                        },
                        &mut times,
                    )
                    .map(|_| times)
                })
            })
            .collect();
        drop(tx);
        for r in rx {
            on_record(&r);
        }
        let mut total = StageTimes::default();
        for h in handles {
            total += h.join().map_err(|_| RunError::Panicked)??;
        }
        Ok(total)
    })
}
