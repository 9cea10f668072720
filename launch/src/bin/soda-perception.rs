//! `soda-perception`: the perception worker of one pipeline.
//!
//! Per tick: wait for `Scan[t]`, compute `Features[t]` for every slot (training its GNG first
//! in `train` mode), publish. When the sim says the run is complete, save each trained
//! network (atomically) and tell the agent no more features will come.

use anyhow::{Context as _, Result, bail};
use soda_launch::ipc::{self, Received, Receiver, Sender, event, signals};
use soda_launch::spec::PerceptionSpec;
use soda_launch::worker::{self, Context};
use soda_perception::{FeatureMap, PerceptionSlot, PerceptionStage, save_model};
use soda_shared::msg::{BEAMS, FeatureFrame, ScanFrame};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;
use tracing::info_span;

fn main() -> ExitCode {
    worker::main("soda-perception", run)
}

fn run(cx: &Context) -> Result<()> {
    let spec = &cx.spec;
    let n = cx.slots;
    let quit = &signals::QUIT;

    // The library: one perception slot per robot; slots serving the same file share its load.
    let mut loaded: BTreeMap<PathBuf, FeatureMap> = BTreeMap::new();
    let mut slots = Vec::with_capacity(n);
    for s in &spec.pipelines[cx.pipeline as usize] {
        slots.push(match &s.perception {
            PerceptionSpec::Train { .. } => PerceptionSlot::train(spec.gng.clone()),
            PerceptionSpec::Serve { model } => {
                if !loaded.contains_key(model) {
                    // A network of another dimension is refused here, not at the first scan.
                    let g = soda_perception::load_model_expecting(model, BEAMS)
                        .with_context(|| format!("trial {}", s.trial))?;
                    loaded.insert(model.clone(), FeatureMap::from_gng(&g));
                }
                PerceptionSlot::serve(loaded[model].clone())
            }
        });
    }

    let mut stage = PerceptionStage::new(slots);

    // The ports: scans in, features out.
    let node = ipc::node(&cx.names, "soda-perception")?;
    let mut scan_in = Receiver::<ScanFrame>::batch(&node, &cx.names.scan(), 2)?;
    let feature_out = Sender::<FeatureFrame>::batch(&node, &cx.names.features(), n)?;

    let mut tick = 0u64;
    let complete = loop {
        let _tick = info_span!("tick", tick).entered();
        let scans = match info_span!("wait", on = "scan").in_scope(|| scan_in.wait("perception", quit))? {
            Received::Sample(s) => s,
            Received::Stop { complete } => break complete,
        };
        cx.check("perception", scans.user_header(), scans.payload(), tick, |s| (s.run_id, s.tick, s.slot))?;
        info_span!("process")
            .in_scope(|| feature_out.send_with(cx.header(tick), n, |out| stage.process(scans.payload(), out)))?;
        tick += 1;
    };

    if complete {
        for (s, slot) in spec.pipelines[cx.pipeline as usize].iter().zip(stage.slots()) {
            if let PerceptionSpec::Train { save_to } = &s.perception {
                let Some(g) = slot.gng() else { bail!("trial {}: a training slot has no network", s.trial) };
                save_model(save_to, g).with_context(|| format!("trial {}", s.trial))?;
            }
        }
    }
    feature_out.notify(if complete { event::STOP } else { event::ABORT })?;
    Ok(())
}
