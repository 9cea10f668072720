//! An observer of a live run: attach to one pipeline, watch one robot, detach at any time.
//!
//! An observer subscribes to the pose and command streams with a buffer of one sample and
//! safe overflow, and polls them (it registers no listener the chain would have to wake):
//! the sim never waits for it, and a result never depends on whether one is attached. It
//! sees the newest tick at each look, so at high tick rates it samples the run.

use crate::ipc::{self, Ipc};
use anyhow::{Result, anyhow};
use iceoryx2::port::subscriber::Subscriber;
use soda_shared::msg::{BatchHeader, ClockMode, MotorCommand, PoseFrame};
use soda_shared::names::{PipelineNames, RunId};

/// One observed tick of one robot.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Observation {
    pub tick: u64,
    pub episode: u32,
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub stall: bool,
    pub in_goal: bool,
    /// The action label of the command answering this tick, when it was seen.
    pub action: Option<u16>,
    pub new_decision: Option<bool>,
}

/// An attached observer of one pipeline; dropping it detaches.
pub struct Observer {
    ports: Option<Ports>,
    names: PipelineNames,
    slot: usize,
    last_command: Option<(u64, MotorCommand)>,
    pub stopped: bool,
}

struct Ports {
    _node: iceoryx2::node::Node<Ipc>,
    pose: Subscriber<Ipc, [PoseFrame], BatchHeader>,
    command: Subscriber<Ipc, [MotorCommand], BatchHeader>,
    clock: Subscriber<Ipc, soda_shared::msg::ClockState, ()>,
}

impl Drop for Observer {
    fn drop(&mut self) {
        self.ports = None;
        // If the run ended while we watched, nothing of ours stays in shared memory.
        crate::cleanup::retire_domain(&self.names);
    }
}

impl Observer {
    pub fn attach(run_id: RunId, pipeline: u32, slot: u32) -> Result<Self> {
        let names = PipelineNames::new(run_id, pipeline);
        let node = ipc::node(&names, "soda-observer")?;
        let pose = ipc::batch_service::<PoseFrame>(&node, &names.pose())?
            .subscriber_builder()
            .buffer_size(1)
            .create()
            .map_err(|e| anyhow!("pose stream: {e:?}"))?;
        let command = ipc::batch_service::<MotorCommand>(&node, &names.command())?
            .subscriber_builder()
            .buffer_size(1)
            .create()
            .map_err(|e| anyhow!("command stream: {e:?}"))?;
        let clock = ipc::value_service::<soda_shared::msg::ClockState>(&node, &names.clock(), 1)?
            .subscriber_builder()
            .create()
            .map_err(|e| anyhow!("clock state: {e:?}"))?;
        Ok(Self {
            ports: Some(Ports { _node: node, pose, command, clock }),
            names,
            slot: slot as usize,
            last_command: None,
            stopped: false,
        })
    }

    /// The newest observation since the last look, if any.
    pub fn look(&mut self) -> Result<Option<Observation>> {
        let ports = self.ports.as_ref().expect("attached until dropped");
        while let Some(s) = ports.clock.receive().map_err(|e| anyhow!("clock state: {e:?}"))? {
            self.stopped |= s.payload().mode == ClockMode::Stopped as u8;
        }
        while let Some(c) = ports.command.receive().map_err(|e| anyhow!("command stream: {e:?}"))? {
            if let Some(cmd) = c.payload().get(self.slot) {
                self.last_command = Some((c.user_header().tick, *cmd));
            }
        }
        let mut newest = None;
        while let Some(p) = ports.pose.receive().map_err(|e| anyhow!("pose stream: {e:?}"))? {
            newest = p.payload().get(self.slot).copied();
        }
        Ok(newest.map(|p| {
            let cmd = self.last_command.filter(|(t, _)| *t == p.tick).map(|(_, c)| c);
            Observation {
                tick: p.tick,
                episode: p.episode,
                x: p.x,
                y: p.y,
                theta: p.theta,
                stall: p.stall != 0,
                in_goal: p.in_goal != 0,
                action: cmd.map(|c| c.action),
                new_decision: cmd.map(|c| c.new_decision != 0),
            }
        }))
    }
}
