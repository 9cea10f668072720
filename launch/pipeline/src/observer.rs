//! An observer of a live run: attach to one pipeline, watch one robot, detach at any time.
//!
//! An observer subscribes to the pose and command streams with a buffer of one sample and
//! safe overflow, and polls them (it registers no listener the chain would have to wake):
//! the sim never waits for it, and a result never depends on whether one is attached. It
//! sees the newest tick at each look, so at high tick rates it samples the run.

use crate::ipc::{self, Ipc, IpcError};
use iceoryx2::port::subscriber::Subscriber;
use soda_shared::msg::{BatchHeader, ClockMode, ClockState, FeatureFrame, MotorCommand, PoseFrame, ScanFrame};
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
    /// Attaches to robot `slot` of pipeline `pipeline` of a live run.
    pub fn attach(run_id: RunId, pipeline: u32, slot: u32) -> Result<Self, IpcError> {
        let names = PipelineNames::new(run_id, pipeline);
        let node = ipc::node(&names, "soda-observer")?;
        let pose = ipc::batch_service::<PoseFrame>(&node, &names.pose())?
            .subscriber_builder()
            .buffer_size(1)
            .create()
            .map_err(|e| IpcError::port(&names.pose(), "pose stream subscriber", e))?;
        let command = ipc::batch_service::<MotorCommand>(&node, &names.command())?
            .subscriber_builder()
            .buffer_size(1)
            .create()
            .map_err(|e| IpcError::port(&names.command(), "command stream subscriber", e))?;
        let clock = ipc::value_service::<soda_shared::msg::ClockState>(&node, &names.clock(), 1)?
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::port(&names.clock(), "clock state subscriber", e))?;
        Ok(Self {
            ports: Some(Ports { _node: node, pose, command, clock }),
            names,
            slot: slot as usize,
            last_command: None,
            stopped: false,
        })
    }

    /// The newest observation since the last look, if any.
    pub fn look(&mut self) -> Result<Option<Observation>, IpcError> {
        let ports = self.ports.as_ref().expect("attached until dropped");
        let names = &self.names;
        while let Some(s) = ports.clock.receive().map_err(|e| IpcError::port(&names.clock(), "clock state", e))? {
            self.stopped |= s.payload().mode == ClockMode::Stopped as u8;
        }
        while let Some(c) =
            ports.command.receive().map_err(|e| IpcError::port(&names.command(), "command stream", e))?
        {
            if let Some(cmd) = c.payload().get(self.slot) {
                self.last_command = Some((c.user_header().tick, *cmd));
            }
        }
        let mut newest = None;
        while let Some(p) = ports.pose.receive().map_err(|e| IpcError::port(&names.pose(), "pose stream", e))? {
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

/// The newest batch of one stream that an observer has seen, with its tick.
#[derive(Debug, Clone, Default)]
pub struct Latest<T> {
    /// The tick of `records`; `None` before the first sample.
    pub tick: Option<u64>,
    /// One record per slot, in slot order.
    pub records: Vec<T>,
}

impl<T: Copy + std::fmt::Debug + iceoryx2::prelude::ZeroCopySend + 'static> Latest<T> {
    /// Keeps the newest sample of `sub` (the service `service`); true if there was one.
    fn take_newest(&mut self, sub: &Subscriber<Ipc, [T], BatchHeader>, service: &str) -> Result<bool, IpcError> {
        let mut fresh = false;
        while let Some(s) = sub.receive().map_err(|e| IpcError::port(service, "receive", e))? {
            self.tick = Some(s.user_header().tick);
            self.records.clear();
            self.records.extend_from_slice(s.payload());
            fresh = true;
        }
        Ok(fresh)
    }
}

/// An attached observer of every slot of one pipeline, for the web page: it also reads the
/// scans and the features, with the same buffer of one sample, safe overflow and polling as
/// [`Observer`], so it too can never hold the chain back. Each stream keeps its own newest
/// tick: features and commands of tick t arrive after its pose and scan. Dropping it detaches.
pub struct PipelineObserver {
    ports: Option<WidePorts>,
    names: PipelineNames,
    pub poses: Latest<PoseFrame>,
    pub scans: Latest<ScanFrame>,
    pub features: Latest<FeatureFrame>,
    pub commands: Latest<MotorCommand>,
    /// The newest clock state seen.
    pub clock: Option<ClockState>,
    pub stopped: bool,
}

struct WidePorts {
    _node: iceoryx2::node::Node<Ipc>,
    pose: Subscriber<Ipc, [PoseFrame], BatchHeader>,
    scan: Subscriber<Ipc, [ScanFrame], BatchHeader>,
    features: Subscriber<Ipc, [FeatureFrame], BatchHeader>,
    command: Subscriber<Ipc, [MotorCommand], BatchHeader>,
    clock: Subscriber<Ipc, ClockState, ()>,
}

impl Drop for PipelineObserver {
    fn drop(&mut self) {
        self.ports = None;
        crate::cleanup::retire_domain(&self.names);
    }
}

impl PipelineObserver {
    /// Attaches to every slot of pipeline `pipeline` of a live run.
    pub fn attach(run_id: RunId, pipeline: u32) -> Result<Self, IpcError> {
        let names = PipelineNames::new(run_id, pipeline);
        let node = ipc::node(&names, "soda-web-observer")?;
        macro_rules! batch {
            ($t:ty, $name:expr) => {
                ipc::batch_service::<$t>(&node, &$name)?
                    .subscriber_builder()
                    .buffer_size(1)
                    .create()
                    .map_err(|e| IpcError::port(&$name, "subscriber", e))?
            };
        }
        let pose = batch!(PoseFrame, names.pose());
        let scan = batch!(ScanFrame, names.scan());
        let features = batch!(FeatureFrame, names.features());
        let command = batch!(MotorCommand, names.command());
        let clock = ipc::value_service::<ClockState>(&node, &names.clock(), 1)?
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::port(&names.clock(), "subscriber", e))?;
        Ok(Self {
            ports: Some(WidePorts { _node: node, pose, scan, features, command, clock }),
            names,
            poses: Latest::default(),
            scans: Latest::default(),
            features: Latest::default(),
            commands: Latest::default(),
            clock: None,
            stopped: false,
        })
    }

    /// Takes the newest sample of every stream since the last look; true if a new pose came.
    pub fn look(&mut self) -> Result<bool, IpcError> {
        let ports = self.ports.as_ref().expect("attached until dropped");
        let names = &self.names;
        while let Some(s) = ports.clock.receive().map_err(|e| IpcError::port(&names.clock(), "receive", e))? {
            self.stopped |= s.payload().mode == ClockMode::Stopped as u8;
            self.clock = Some(*s.payload());
        }
        self.commands.take_newest(&ports.command, &names.command())?;
        self.features.take_newest(&ports.features, &names.features())?;
        self.scans.take_newest(&ports.scan, &names.scan())?;
        self.poses.take_newest(&ports.pose, &names.pose())
    }
}
