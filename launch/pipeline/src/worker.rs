//! The worker processes of a pipeline: each runs one stage of `soda_runner::stage` behind its
//! iceoryx2 ports (`soda worker sim|perception|agent --spec FILE --pipeline P`). Also what the
//! three share: arguments, logging and tracing, exit codes, and the lockstep checks of each
//! received batch.

use crate::clock::{Clock, ClockPort};
use crate::ipc::{self, IpcError, Received, Receiver, Sender, event, signals};
use soda_runner::RunError;
use soda_runner::spec::{RunSpec, SlotSpec, SpecError};
use soda_runner::stage::{AgentStage, PerceptionStage, SimStage};
use soda_shared::LockstepError;
use soda_shared::msg::{BatchHeader, EpisodeRecord, FeatureFrame, MotorCommand, PoseFrame, ScanFrame};
use soda_shared::names::{PipelineNames, RunId};
use std::ffi::OsString;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use tracing::info_span;

/// The three workers of a pipeline, in chain order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Role {
    /// The world of S robots, and the pipeline's clock.
    Sim,
    /// One perception slot per robot.
    Perception,
    /// One agent per robot; sends finished episodes to the launcher.
    Agent,
}

impl Role {
    pub const ALL: [Role; 3] = [Role::Sim, Role::Perception, Role::Agent];

    /// The worker's name in logs, errors, traces and iceoryx2 node names.
    pub fn name(self) -> &'static str {
        match self {
            Role::Sim => "soda-sim",
            Role::Perception => "soda-perception",
            Role::Agent => "soda-agent",
        }
    }

    /// The word that selects it on the command line.
    pub fn arg(self) -> &'static str {
        match self {
            Role::Sim => "sim",
            Role::Perception => "perception",
            Role::Agent => "agent",
        }
    }
}

/// `ROLE --spec FILE --pipeline P`: every worker's command line.
#[derive(Debug, clap::Args)]
pub struct WorkerArgs {
    /// Which worker to run.
    #[arg(value_enum)]
    pub role: Role,
    /// The run spec written by the launcher.
    #[arg(long)]
    pub spec: PathBuf,
    /// Which pipeline of the spec this process serves.
    #[arg(long)]
    pub pipeline: u32,
}

/// How the launcher starts a worker: `program args… ROLE --spec FILE --pipeline P`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WorkerCommand {
    pub program: PathBuf,
    pub args: Vec<OsString>,
}

impl WorkerCommand {
    /// A `soda` executable: `soda worker ROLE …`.
    pub fn soda(exe: impl Into<PathBuf>) -> Self {
        Self { program: exe.into(), args: vec!["worker".into()] }
    }
}

static WORKER_COMMAND: Mutex<Option<WorkerCommand>> = Mutex::new(None);

/// Sets how this process's launcher starts workers, for hosts other than `soda` itself: a
/// test binary names the built `soda`, the Python package its interpreter.
pub fn set_worker_command(c: WorkerCommand) {
    *WORKER_COMMAND.lock().unwrap_or_else(|e| e.into_inner()) = Some(c);
}

/// How workers are started: as set by [`set_worker_command`], else this very executable
/// (`soda worker …`).
pub(crate) fn worker_command() -> std::io::Result<WorkerCommand> {
    if let Some(c) = WORKER_COMMAND.lock().unwrap_or_else(|e| e.into_inner()).clone() {
        return Ok(c);
    }
    Ok(WorkerCommand::soda(std::env::current_exe()?))
}

/// Why a worker stopped; [`main`] prints it to the log the launcher quotes.
#[derive(Debug, thiserror::Error)]
enum WorkerError {
    #[error(transparent)]
    Spec(#[from] SpecError),
    #[error("--pipeline {pipeline} but the spec has {pipelines} pipelines")]
    NoPipeline { pipeline: u32, pipelines: usize },
    #[error("cannot create trace folder {dir}: {source}")]
    TraceFolder { dir: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Map(#[from] soda_sim::MapError),
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Ipc(#[from] IpcError),
    #[error(transparent)]
    Lockstep(#[from] LockstepError),
    #[error("tick {tick}: {source}")]
    Step { tick: u64, source: soda_sim::SimError },
    #[error("agent: no pose for tick {tick} although its features arrived")]
    NoPose { tick: u64 },
}

/// A worker's view of its run.
pub struct Context {
    pub spec: RunSpec,
    pub pipeline: u32,
    pub names: PipelineNames,
    /// Slots of this pipeline.
    pub slots: usize,
}

impl Context {
    /// The slots of this pipeline, in slot order.
    pub(crate) fn slot_specs(&self) -> &[SlotSpec] {
        &self.spec.pipelines[self.pipeline as usize]
    }

    /// The batch header of tick `tick` of this pipeline.
    pub fn header(&self, tick: u64) -> BatchHeader {
        BatchHeader { run_id: self.spec.run_id, tick, pipeline: self.pipeline, slots: self.slots as u32 }
    }

    /// Checks a received batch: run, tick, slot count, and each record's run, tick and slot.
    pub fn check<T>(
        &self,
        stage: &'static str,
        h: &BatchHeader,
        records: &[T],
        tick: u64,
        fields: impl Fn(&T) -> (u64, u64, u32),
    ) -> Result<(), LockstepError> {
        crate::ipc::check_header(stage, h, self.spec.run_id, tick, self.slots)?;
        if records.len() != self.slots {
            return Err(LockstepError::Slots { stage, expected: self.slots as u32, got: records.len() as u32 });
        }
        for (i, r) in records.iter().enumerate() {
            let (run, t, slot) = fields(r);
            LockstepError::check_run(stage, self.spec.run_id, run)?;
            LockstepError::check_tick(stage, tick, t)?;
            if slot as usize != i {
                return Err(LockstepError::SlotOrder { stage, index: i as u32, got: slot });
            }
        }
        Ok(())
    }
}

/// Runs a worker: reads the spec, sets up logging (stderr, which the launcher keeps) and
/// Chrome tracing (`<trace>/p<P>-<name>.json` when the spec asks), runs the role's loop, and
/// turns an error into a message on stderr. Returns the exit code: 0, or 1 on an error.
pub fn main(args: &WorkerArgs) -> u8 {
    let name = args.role.name();
    let result = (|| -> Result<(), WorkerError> {
        let spec = RunSpec::load(&args.spec)?;
        let slots = spec
            .pipelines
            .get(args.pipeline as usize)
            .ok_or(WorkerError::NoPipeline { pipeline: args.pipeline, pipelines: spec.pipelines.len() })?
            .len();
        let names = PipelineNames::new(RunId(spec.run_id), args.pipeline);
        let _guard = init_tracing(&spec, args.pipeline, name)?;
        let cx = Context { spec, pipeline: args.pipeline, names, slots };
        crate::ipc::signals::install();
        match args.role {
            Role::Sim => sim(&cx),
            Role::Perception => perception(&cx),
            Role::Agent => agent(&cx),
        }
    })();
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("{name} (pipeline {}): error: {}", args.pipeline, soda_shared::error::one_line(&e));
            1
        }
    }
}

/// [`main`] from a command line `ROLE --spec FILE --pipeline P` (without a program name).
pub fn main_from(argv: impl IntoIterator<Item = OsString>) -> u8 {
    use clap::Parser;
    #[derive(clap::Parser)]
    #[command(name = "soda worker")]
    struct Cli {
        #[command(flatten)]
        args: WorkerArgs,
    }
    let argv = std::iter::once(OsString::from("soda worker")).chain(argv);
    match Cli::try_parse_from(argv) {
        Ok(c) => main(&c.args),
        Err(e) => {
            let _ = e.print();
            2
        }
    }
}

/// The sim worker. Per tick: wait for the clock's grant, publish `Pose[t]` and `Scan[t]`,
/// wait for `Command[t]`, step the world. Ends when the agent says every slot is done, when
/// the clock is stopped, or at the spec's `max_ticks`; then tells perception no more scans
/// will come.
fn sim(cx: &Context) -> Result<(), WorkerError> {
    let spec = &cx.spec;
    let n = cx.slots;
    let quit = &signals::QUIT;
    let mut stage = SimStage::from_spec(spec, Arc::new(soda_sim::Map::open(&spec.map)?), cx.slot_specs())?;

    // The ports: scans and poses out, commands in, the clock.
    let node = ipc::node(&cx.names, Role::Sim.name())?;
    let scan_out = Sender::<ScanFrame>::batch(&node, &cx.names.scan(), n)?;
    let pose_out = Sender::<PoseFrame>::batch(&node, &cx.names.pose(), n)?;
    let mut command_in = Receiver::<MotorCommand>::batch(&node, &cx.names.command(), 2)?;
    let mut clock = ClockPort::open(&node, &cx.names, Clock::new(spec.run_id, spec.sim.tick_seconds))?;

    stage.start();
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
        info_span!("publish").in_scope(|| -> Result<(), IpcError> {
            pose_out.send_with(cx.header(tick), n, |out| out.copy_from_slice(stage.poses()))?;
            scan_out.send_with(cx.header(tick), n, |out| out.copy_from_slice(stage.scans()))?;
            Ok(())
        })?;
        clock.published();

        let commands = match info_span!("wait", on = "command").in_scope(|| command_in.wait("sim", quit))? {
            Received::Sample(s) => s,
            // The agent's every slot is done: the run is complete.
            Received::Stop { complete } => break complete,
        };
        cx.check("sim", commands.user_header(), commands.payload(), tick, |c| (c.run_id, c.tick, c.slot))?;
        info_span!("step")
            .in_scope(|| stage.step(commands.payload()))
            .map_err(|source| WorkerError::Step { tick, source })?;
        tick += 1;
    };

    // No more scans: perception finishes (saving its networks if the run is complete).
    scan_out.notify(if complete { event::STOP } else { event::ABORT })?;
    clock.finish()?;
    Ok(())
}

/// The perception worker. Per tick: wait for `Scan[t]`, compute `Features[t]` of every slot
/// straight into the loaned sample, publish. When the sim says the run is complete, save the
/// trained networks and tell the agent no more features will come.
fn perception(cx: &Context) -> Result<(), WorkerError> {
    let n = cx.slots;
    let quit = &signals::QUIT;
    let mut stage = PerceptionStage::from_spec(&cx.spec, cx.slot_specs())?;

    // The ports: scans in, features out.
    let node = ipc::node(&cx.names, Role::Perception.name())?;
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
        stage.save()?;
    }
    feature_out.notify(if complete { event::STOP } else { event::ABORT })?;
    Ok(())
}

/// The agent worker. Per tick: wait for `Features[t]` (and take `Pose[t]`, sent before it),
/// let every slot's agent act, send the finished episodes to the launcher, then publish
/// `Command[t]`; once every slot is done, tell the sim instead (the in-process runner breaks
/// at the same point).
fn agent(cx: &Context) -> Result<(), WorkerError> {
    let n = cx.slots;
    let quit = &signals::QUIT;
    let mut agents = AgentStage::from_spec(&cx.spec, cx.slot_specs())?;
    let mut commands = vec![MotorCommand::default(); n];
    let mut finished: Vec<EpisodeRecord> = Vec::with_capacity(n);

    // The ports: features and poses in, commands and episodes out.
    let node = ipc::node(&cx.names, Role::Agent.name())?;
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
            return Err(WorkerError::NoPose { tick });
        };
        cx.check("agent", features.user_header(), features.payload(), tick, |f| (f.run_id, f.tick, f.slot))?;
        cx.check("agent", poses.user_header(), poses.payload(), tick, |p| (p.run_id, p.tick, p.slot))?;

        info_span!("act").in_scope(|| {
            finished.clear();
            agents.act(features.payload(), poses.payload(), &mut commands, |k, mut r| {
                r.pipeline = cx.pipeline;
                r.slot = k as u32;
                finished.push(r);
            });
        });
        let done = agents.done();
        info_span!("publish").in_scope(|| -> Result<(), IpcError> {
            if !finished.is_empty() {
                episode_out.send_with(cx.header(tick), finished.len(), |out| out.copy_from_slice(&finished))?;
            }
            if !done {
                command_out.send_with(cx.header(tick), n, |out| out.copy_from_slice(&commands))?;
            }
            Ok(())
        })?;
        if done {
            // Every trial is over: the sim steps no more.
            command_out.notify(event::STOP)?;
            agents.save()?;
            break;
        }
        tick += 1;
    }
    Ok(())
}

/// Keeps the Chrome trace file open; flushes it when dropped.
pub struct TraceGuard(#[allow(dead_code)] Option<tracing_chrome::FlushGuard>);

/// Installs the subscriber: warnings to stderr; with `spec.trace`, every span to Chrome JSON.
fn init_tracing(spec: &RunSpec, pipeline: u32, name: &str) -> Result<TraceGuard, WorkerError> {
    use tracing_subscriber::prelude::*;
    let warn = tracing_subscriber::filter::LevelFilter::WARN;
    match &spec.trace {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|source| WorkerError::TraceFolder { dir: dir.clone(), source })?;
            let (chrome, guard) = tracing_chrome::ChromeLayerBuilder::new()
                .file(dir.join(format!("p{pipeline}-{name}.json")))
                .include_args(true)
                .build();
            tracing_subscriber::registry()
                .with(chrome)
                .with(tracing_subscriber::fmt::layer().with_writer(std::io::stderr).with_filter(warn))
                .init();
            Ok(TraceGuard(Some(guard)))
        }
        None => {
            tracing_subscriber::registry()
                .with(tracing_subscriber::fmt::layer().with_writer(std::io::stderr).with_filter(warn))
                .init();
            Ok(TraceGuard(None))
        }
    }
}
