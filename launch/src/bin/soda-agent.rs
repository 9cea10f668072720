//! `soda-agent`: the agent worker of one pipeline.
//!
//! Per tick: wait for `Features[t]` (and take `Pose[t]`, sent before it), let every slot's
//! agent act, send the finished episodes to the launcher, then publish `Command[t]`; once
//! every slot is done, tell the sim instead (the in-process runner breaks at the same point).

use anyhow::{Result, bail};
use soda_agent::SlotAgent;
use soda_launch::ipc::{self, Received, Receiver, Sender, event, signals};
use soda_launch::worker::{self, Context};
use soda_shared::msg::{EpisodeRecord, FeatureFrame, MotorCommand, PoseFrame};
use std::process::ExitCode;
use tracing::info_span;

fn main() -> ExitCode {
    worker::main("soda-agent", run)
}

fn run(cx: &Context) -> Result<()> {
    let spec = &cx.spec;
    let n = cx.slots;
    let quit = &signals::QUIT;

    // The library: one learning agent per robot.
    let mut agents = Vec::with_capacity(n);
    for s in &spec.pipelines[cx.pipeline as usize] {
        agents.push(SlotAgent::try_new(s.agent.kind()?, &spec.agent, &spec.sim, spec.seed, s.trial, spec.episodes)?);
    }
    let mut commands = vec![MotorCommand::default(); n];
    let mut finished: Vec<EpisodeRecord> = Vec::with_capacity(n);

    // The ports: features and poses in, commands and episodes out.
    let node = ipc::node(&cx.names, "soda-agent")?;
    let mut feature_in = Receiver::<FeatureFrame>::batch(&node, &cx.names.features(), 2)?;
    let pose_in = Receiver::<PoseFrame>::batch(&node, &cx.names.pose(), 2)?;
    let command_out = Sender::<MotorCommand>::batch(&node, &cx.names.command(), n)?;
    let episode_out = Sender::<EpisodeRecord>::episodes(&node, &cx.names.episodes(), n)?;

    let mut tick = 0u64;
    loop {
        let _tick = info_span!("tick", tick).entered();
        let features = match info_span!("wait", on = "features").in_scope(|| feature_in.wait("agent", quit))? {
            Received::Sample(s) => s,
            // The run was stopped before every slot was done.
            Received::Stop { .. } => break,
        };
        // The sim publishes Pose[t] before Scan[t], so it is here before Features[t].
        let Some(poses) = pose_in.try_receive()? else {
            bail!("agent: no pose for tick {tick} although its features arrived")
        };
        cx.check("agent", features.user_header(), features.payload(), tick, |f| (f.run_id, f.tick, f.slot))?;
        cx.check("agent", poses.user_header(), poses.payload(), tick, |p| (p.run_id, p.tick, p.slot))?;

        info_span!("act").in_scope(|| {
            finished.clear();
            for (k, agent) in agents.iter_mut().enumerate() {
                if let Some(mut r) = agent.act(&features.payload()[k], &poses.payload()[k], &mut commands[k]) {
                    r.pipeline = cx.pipeline;
                    r.slot = k as u32;
                    finished.push(r);
                }
            }
        });
        info_span!("publish").in_scope(|| -> Result<()> {
            if !finished.is_empty() {
                episode_out.send_with(cx.header(tick), finished.len(), |out| out.copy_from_slice(&finished))?;
            }
            if agents.iter().all(SlotAgent::done) {
                return Ok(());
            }
            command_out.send_with(cx.header(tick), n, |out| out.copy_from_slice(&commands))?;
            Ok(())
        })?;
        if agents.iter().all(SlotAgent::done) {
            // Every trial is over: the sim steps no more.
            command_out.notify(event::STOP)?;
            break;
        }
        tick += 1;
    }
    Ok(())
}
