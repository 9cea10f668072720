//! Requests to a live run's clocks (`soda ctl`), and reading their state (`soda runs`).

use crate::ipc::{self, IpcError};
use soda_shared::msg::{ClockControl, ClockMode, ClockOp, ClockState};
use soda_shared::names::{PipelineNames, RunId};
use std::time::{Duration, Instant};

/// A request to a live run's clock that did not go through, or a state that did not come;
/// says which pipeline and why.
#[derive(Debug, thiserror::Error)]
pub enum ControlError {
    #[error("clock of pipeline {pipeline}: {source}")]
    Clock { pipeline: u32, source: IpcError },
    #[error("clock of pipeline {pipeline}: no clock state within {timeout:?}: is the run still starting?")]
    Starting { pipeline: u32, timeout: Duration },
    #[error("pipeline {pipeline} did not take the request within {timeout:?}")]
    NotTaken { pipeline: u32, timeout: Duration },
    #[error(
        "pipeline {pipeline} of run {run_id} published no clock state within {timeout:?}; is it still running (`soda runs`)?"
    )]
    Silent { pipeline: u32, run_id: RunId, timeout: Duration },
}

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
pub fn send(run_id: RunId, pipelines: u32, c: ClockControl, timeout: Duration) -> Result<(), ControlError> {
    for p in 0..pipelines {
        let names = PipelineNames::new(run_id, p);
        let r = send_one(&names, c, timeout);
        // If the run ended meanwhile, leave nothing of ours behind.
        crate::cleanup::retire_domain(&names);
        r?;
    }
    Ok(())
}

fn send_one(names: &PipelineNames, c: ClockControl, timeout: Duration) -> Result<(), ControlError> {
    let p = names.pipeline;
    let clock = |source: IpcError| ControlError::Clock { pipeline: p, source };
    {
        let node = ipc::node(names, "soda-ctl").map_err(clock)?;
        let (state_service, control_service) = (names.clock(), names.clock_control());
        let states = ipc::value_service::<ClockState>(&node, &state_service, 1)
            .map_err(clock)?
            .subscriber_builder()
            .create()
            .map_err(|e| clock(IpcError::port(&state_service, "subscriber", e)))?;
        let latest = |last: &mut Option<ClockState>| -> Result<(), ControlError> {
            while let Some(s) = states.receive().map_err(|e| clock(IpcError::port(&state_service, "receive", e)))? {
                *last = Some(*s.payload());
            }
            Ok(())
        };
        let publisher = ipc::value_service::<ClockControl>(&node, &control_service, 8)
            .map_err(clock)?
            .publisher_builder()
            .create()
            .map_err(|e| clock(IpcError::port(&control_service, "publisher", e)))?;
        let wake = ipc::event_service(&node, &control_service)
            .map_err(clock)?
            .notifier_builder()
            .create()
            .map_err(|e| clock(IpcError::port(&control_service, "notifier", e)))?;
        // The state before the request (the clock republishes it at least every 50 ms).
        let t0 = Instant::now();
        let mut before = None;
        while before.is_none() && t0.elapsed() < timeout {
            latest(&mut before)?;
            std::thread::sleep(Duration::from_millis(2));
        }
        let before = before.ok_or(ControlError::Starting { pipeline: p, timeout })?;
        publisher.send_copy(c).map_err(|e| clock(IpcError::port(&control_service, "send", e)))?;
        wake.notify().map_err(|e| clock(IpcError::port(&control_service, "notify", e)))?;
        let mut now = Some(before);
        while !reflects(&c, &before, now.as_ref().expect("set")) {
            if t0.elapsed() > timeout {
                return Err(ControlError::NotTaken { pipeline: p, timeout });
            }
            std::thread::sleep(Duration::from_millis(2));
            latest(&mut now)?;
        }
    }
    Ok(())
}

/// Reads the latest clock state of one pipeline (waits up to `timeout` for one).
pub fn state(run_id: RunId, pipeline: u32, timeout: Duration) -> Result<ClockState, ControlError> {
    let names = PipelineNames::new(run_id, pipeline);
    let r = state_of(&names, timeout);
    crate::cleanup::retire_domain(&names);
    r
}

fn state_of(names: &PipelineNames, timeout: Duration) -> Result<ClockState, ControlError> {
    let (run_id, pipeline) = (names.run_id, names.pipeline);
    let clock = |source: IpcError| ControlError::Clock { pipeline, source };
    let service = names.clock();
    let node = ipc::node(names, "soda-ctl").map_err(clock)?;
    let sub = ipc::value_service::<ClockState>(&node, &service, 1)
        .map_err(clock)?
        .subscriber_builder()
        .create()
        .map_err(|e| clock(IpcError::port(&service, "subscriber", e)))?;
    let t0 = Instant::now();
    let mut last = None;
    loop {
        while let Some(s) = sub.receive().map_err(|e| clock(IpcError::port(&service, "receive", e)))? {
            last = Some(*s.payload());
        }
        if let Some(s) = last {
            return Ok(s);
        }
        if t0.elapsed() > timeout {
            return Err(ControlError::Silent { pipeline, run_id, timeout });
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
