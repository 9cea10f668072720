//! Requests to a live run's clocks (`soda ctl`), and reading their state (`soda runs`).

use crate::ipc;
use anyhow::{Result, anyhow, bail};
use soda_shared::msg::{ClockControl, ClockMode, ClockOp, ClockState};
use soda_shared::names::{PipelineNames, RunId};
use std::time::{Duration, Instant};

/// True once a clock state shows that request `c` took effect (`before`: the state before).
fn reflects(c: &ClockControl, before: &ClockState, now: &ClockState) -> bool {
    let mode = ClockMode::from_u8(now.mode);
    match c.op() {
        Ok(ClockOp::Pause) => mode == Some(ClockMode::Paused),
        Ok(ClockOp::Resume) => mode != Some(ClockMode::Paused),
        Ok(ClockOp::Step) => {
            now.granted >= before.granted.saturating_add(c.arg).min(before.tick + c.arg)
                || now.tick >= before.tick + c.arg
        }
        Ok(ClockOp::Rtf) => (c.rtf <= 0.0 && now.rtf == 0.0) || now.rtf == c.rtf,
        Ok(ClockOp::Stop) => mode == Some(ClockMode::Stopped),
        _ => true,
    }
}

/// Sends one request to the clock of every pipeline of a run, and waits (up to `timeout`)
/// until each clock shows it took effect. The publisher must live until the sim has read
/// the request: a sample of a publisher that is gone before the subscriber connected to it
/// is never delivered.
pub fn send(run_id: RunId, pipelines: u32, c: ClockControl, timeout: Duration) -> Result<()> {
    for p in 0..pipelines {
        let names = PipelineNames::new(run_id, p);
        let r = send_one(&names, c, timeout);
        // If the run ended meanwhile, leave nothing of ours behind.
        crate::cleanup::retire_domain(&names);
        r?;
    }
    Ok(())
}

fn send_one(names: &PipelineNames, c: ClockControl, timeout: Duration) -> Result<()> {
    let p = names.pipeline;
    {
        let node = ipc::node(names, "soda-ctl")?;
        let err = |e: String| anyhow!("clock of pipeline {p}: {e}");
        let states = ipc::value_service::<ClockState>(&node, &names.clock(), 1)?
            .subscriber_builder()
            .create()
            .map_err(|e| err(format!("{e:?}")))?;
        let latest = |last: &mut Option<ClockState>| -> Result<()> {
            while let Some(s) = states.receive().map_err(|e| err(format!("{e:?}")))? {
                *last = Some(*s.payload());
            }
            Ok(())
        };
        let publisher = ipc::value_service::<ClockControl>(&node, &names.clock_control(), 8)?
            .publisher_builder()
            .create()
            .map_err(|e| err(format!("{e:?}")))?;
        let wake = ipc::event_service(&node, &names.clock_control())?
            .notifier_builder()
            .create()
            .map_err(|e| err(format!("{e:?}")))?;
        // The state before the request (the clock republishes it at least every 50 ms).
        let t0 = Instant::now();
        let mut before = None;
        while before.is_none() && t0.elapsed() < timeout {
            latest(&mut before)?;
            std::thread::sleep(Duration::from_millis(2));
        }
        let before =
            before.ok_or_else(|| err(format!("no clock state within {timeout:?}: is the run still starting?")))?;
        publisher.send_copy(c).map_err(|e| err(format!("{e:?}")))?;
        wake.notify().map_err(|e| err(format!("{e:?}")))?;
        let mut now = Some(before);
        while !reflects(&c, &before, now.as_ref().expect("set")) {
            if t0.elapsed() > timeout {
                bail!("pipeline {p} did not take the request within {timeout:?}");
            }
            std::thread::sleep(Duration::from_millis(2));
            latest(&mut now)?;
        }
    }
    Ok(())
}

/// Reads the latest clock state of one pipeline (waits up to `timeout` for one).
pub fn state(run_id: RunId, pipeline: u32, timeout: Duration) -> Result<ClockState> {
    let names = PipelineNames::new(run_id, pipeline);
    let r = state_of(&names, timeout);
    crate::cleanup::retire_domain(&names);
    r
}

fn state_of(names: &PipelineNames, timeout: Duration) -> Result<ClockState> {
    let (run_id, pipeline) = (names.run_id, names.pipeline);
    let node = ipc::node(names, "soda-ctl")?;
    let sub = ipc::value_service::<ClockState>(&node, &names.clock(), 1)?
        .subscriber_builder()
        .create()
        .map_err(|e| anyhow!("clock state of pipeline {pipeline}: {e:?}"))?;
    let t0 = Instant::now();
    let mut last = None;
    loop {
        while let Some(s) = sub.receive().map_err(|e| anyhow!("clock state: {e:?}"))? {
            last = Some(*s.payload());
        }
        if let Some(s) = last {
            return Ok(s);
        }
        if t0.elapsed() > timeout {
            bail!("pipeline {pipeline} of run {run_id} published no clock state within {timeout:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The name of a `ClockState::mode`.
pub fn mode_name(m: u8) -> &'static str {
    match ClockMode::from_u8(m) {
        Some(ClockMode::Headless) => "headless",
        Some(ClockMode::Paced) => "paced",
        Some(ClockMode::Paused) => "paused",
        Some(ClockMode::Stopped) => "stopped",
        None => "?",
    }
}
