//! `soda-sim`: the simulator worker of one pipeline, and its clock.
//!
//! Per tick: wait for the clock's grant, publish `Pose[t]` and `Scan[t]`, wait for
//! `Command[t]`, step the world. Ends when the agent says every slot is done, when the clock
//! is stopped, or at the spec's `max_ticks`; then tells perception no more scans will come.

use anyhow::{Context as _, Result};
use soda_launch::clock::{Clock, ClockPort};
use soda_launch::ipc::{self, Received, Receiver, Sender, event, signals};
use soda_launch::worker::{self, Context};
use soda_shared::msg::{MotorCommand, PoseFrame, ScanFrame};
use soda_sim::{Map, World};
use std::process::ExitCode;
use std::sync::Arc;
use tracing::info_span;

fn main() -> ExitCode {
    worker::main("soda-sim", run)
}

fn run(cx: &Context) -> Result<()> {
    let spec = &cx.spec;
    let n = cx.slots;
    let quit = &signals::QUIT;

    // The library: S robots in one world.
    let map = Arc::new(Map::open(&spec.map)?);
    let trials: Vec<u64> = spec.pipelines[cx.pipeline as usize].iter().map(|s| s.trial).collect();
    let mut world = World::new(map, &spec.sim, spec.run_id, spec.seed, &trials)?;
    let mut scans = vec![ScanFrame::default(); n];
    let mut poses = vec![PoseFrame::default(); n];

    // The ports: scans and poses out, commands in, the clock.
    let node = ipc::node(&cx.names, "soda-sim")?;
    let scan_out = Sender::<ScanFrame>::batch(&node, &cx.names.scan(), n)?;
    let pose_out = Sender::<PoseFrame>::batch(&node, &cx.names.pose(), n)?;
    let mut command_in = Receiver::<MotorCommand>::batch(&node, &cx.names.command(), 2)?;
    let mut clock = ClockPort::open(&node, &cx.names, Clock::new(spec.run_id, spec.sim.tick_seconds))?;

    // Scan[0]: every robot where it starts.
    world.observe(&mut scans);
    world.write_poses(&mut poses);
    let mut tick = 0u64;
    let complete = loop {
        let _tick = info_span!("tick", tick).entered();
        if spec.max_ticks == Some(tick) {
            break true;
        }
        let granted = info_span!("wait", on = "clock").in_scope(|| clock.wait_for_grant(quit))?;
        if !granted {
            break false;
        }
        info_span!("publish").in_scope(|| -> Result<()> {
            pose_out.send_with(cx.header(tick), n, |out| out.copy_from_slice(&poses))?;
            scan_out.send_with(cx.header(tick), n, |out| out.copy_from_slice(&scans))?;
            Ok(())
        })?;
        clock.published();

        let commands = match info_span!("wait", on = "command").in_scope(|| command_in.wait("sim", quit))? {
            Received::Sample(s) => s,
            // The agent's every slot is done: the run is complete.
            Received::Stop { complete } => break complete,
        };
        cx.check("sim", commands.user_header(), commands.payload(), tick, |c| (c.run_id, c.tick, c.slot))?;

        info_span!("step").in_scope(|| -> Result<()> {
            world.try_step(commands.payload(), &mut scans).with_context(|| format!("tick {tick}"))?;
            world.write_poses(&mut poses);
            Ok(())
        })?;
        tick += 1;
    };

    // No more scans: perception finishes (saving its networks if the run is complete).
    scan_out.notify(if complete { event::STOP } else { event::ABORT })?;
    clock.finish()?;
    Ok(())
}
