//! Running a spec through the multi-process pipeline: the launcher's core.
//!
//! [`run_pipeline`] writes the spec into the run folder, removes what dead earlier runs left
//! in shared memory, starts three workers per pipeline (each pipeline in its own iceoryx2
//! domain), waits until every port is connected, starts the clocks, writes each finished
//! episode to `episodes.csv` (flushed at once) and hands it to the caller, supervises the
//! workers, and stops them all when one fails or a signal arrives.

use crate::ipc::{self, Ipc, IpcError, Receiver, signals};
use crate::progress::ProgressWriter;
use crate::worker::{Role, WorkerCommand, worker_command};
use crate::{cleanup, registry};
use iceoryx2::port::publisher::Publisher;
use iceoryx2::prelude::*;
use soda_runner::results::{CsvWriter, ResultsError};
use soda_runner::spec::{ClockStart, EPISODES_FILE, RunSpec, SPEC_FILE, SpecError};
use soda_shared::msg::{ClockControl, ClockOp, EpisodeRecord, FeatureFrame, MotorCommand, PoseFrame, ScanFrame};
use soda_shared::names::{PipelineNames, RunId};
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Why a pipeline run failed or stopped early; names the file, service or worker, and where
/// the rows so far are.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    #[error(transparent)]
    Spec(#[from] SpecError),
    #[error("cannot create run folder {dir}: {source}")]
    RunFolder { dir: PathBuf, source: std::io::Error },
    #[error("cannot locate the running executable to start the workers: {source}")]
    Executable { source: std::io::Error },
    #[error("cannot register the run (see `soda runs`): {source}")]
    Register { source: std::io::Error },
    #[error(transparent)]
    Ipc(#[from] IpcError),
    #[error(transparent)]
    Results(#[from] ResultsError),
    #[error("cannot create {path}: {source}")]
    Log { path: PathBuf, source: std::io::Error },
    #[error("cannot start {worker} ({program}): {source}")]
    Spawn { worker: &'static str, program: PathBuf, source: std::io::Error },
    /// A worker ended with an error or was killed; its log's last lines say why.
    #[error("{worker} {status}; its last words:\n{tail}\n(full log: {log})")]
    Worker { worker: String, status: String, tail: String, log: PathBuf },
    #[error("the workers did not connect within {timeout:?}; see the logs in {logs}")]
    Connect { timeout: Duration, logs: PathBuf },
    #[error("stopped by a signal before the run started")]
    SignalBeforeStart,
    #[error("while stopping after a signal: {source}")]
    WhileStopping { source: Box<PipelineError> },
    #[error("stopped by a signal after {episodes} episodes; the rows so far are in {csv}")]
    Signal { episodes: u64, csv: PathBuf },
    #[error(
        "the workers ended after {episodes} of {expected} episodes: the run was stopped (`soda ctl stop`) before every trial finished; the rows so far are in {csv}"
    )]
    Incomplete { episodes: u64, expected: u64, csv: PathBuf },
}

type Result<T, E = PipelineError> = std::result::Result<T, E>;

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub run_id: RunId,
    /// The run folder (holds `spec.json`, `episodes.csv`, `logs/`).
    pub out: PathBuf,
    /// Episode records received (and written to `episodes.csv`).
    pub episodes: u64,
    /// From the launcher's start to its return.
    pub wall: Duration,
    /// From the clocks' start (every worker connected) to the last worker's exit.
    pub running: Duration,
}

/// Where the launcher puts the workers' processes.
///
/// A pipeline's stages take turns (each waits for the one before, in lockstep), so one
/// pipeline keeps about one core busy. Left to the kernel, two pipelines' processes sometimes
/// share a core while another core idles, and a waking stage may land on a core other than the
/// one that woke it. Results do not depend on the placement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Placement {
    /// With two or more pipelines and cores: all three processes of pipeline `p` on core
    /// `p mod n` of the `n` cores the launcher may use, so that pipelines never compete while a
    /// core idles and each hand-over stays on its core.
    #[default]
    CorePerPipeline,
    /// Wherever the kernel schedules them.
    Free,
}

/// How long workers may take to connect before the run is given up.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(30);
/// How long a stopping worker may take before it is killed.
const STOP_GRACE: Duration = Duration::from_millis(1500);

/// A fresh run id: time and pid mixed, never 0.
pub fn fresh_run_id() -> RunId {
    let t = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default().as_nanos() as u64;
    let x = soda_shared::seed::stream_seed(t, std::process::id() as u64, soda_shared::seed::Purpose::Experiment);
    RunId(x.max(1))
}

/// One supervised worker process.
struct Worker {
    name: String,
    child: Child,
    log: PathBuf,
    status: Option<ExitStatus>,
}

impl Worker {
    /// Reaps the child if it exited (a zombie still counts as alive until reaped).
    fn poll(&mut self) -> Option<ExitStatus> {
        if self.status.is_none()
            && let Ok(Some(s)) = self.child.try_wait()
        {
            self.status = Some(s);
        }
        self.status
    }

    fn signal(&self, sig: libc::c_int) {
        if self.status.is_none() {
            // SAFETY: sending a signal to our own child.
            unsafe { libc::kill(self.child.id() as libc::pid_t, sig) };
        }
    }

    /// The last lines the worker wrote to stderr.
    fn tail(&self) -> String {
        log_tail(&self.log, 12)
    }
}

/// The last `n` lines of a log file.
pub(crate) fn log_tail(path: &Path, n: usize) -> String {
    let Ok(mut f) = std::fs::File::open(path) else { return String::new() };
    let len = f.metadata().map(|m| m.len()).unwrap_or(0);
    let _ = f.seek(SeekFrom::Start(len.saturating_sub(8192)));
    let mut s = String::new();
    let _ = f.read_to_string(&mut s);
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

fn describe(s: ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (s.code(), s.signal()) {
        (Some(c), _) => format!("exited with code {c}"),
        (_, Some(sig)) => format!("was killed by signal {sig}"),
        _ => "ended".into(),
    }
}

/// The launcher's side of one pipeline: its node, the episode stream, the clock control.
struct PipelineEnd {
    names: PipelineNames,
    node: Node<Ipc>,
    episodes: Receiver<EpisodeRecord>,
    control: Publisher<Ipc, ClockControl, ()>,
    control_wake: iceoryx2::port::notifier::Notifier<Ipc>,
}

impl PipelineEnd {
    fn open(names: PipelineNames) -> Result<Self, IpcError> {
        let node = ipc::node(&names, "soda-launcher")?;
        let episodes = Receiver::<EpisodeRecord>::episodes(&node, &names.episodes())?;
        let control = ipc::value_service::<ClockControl>(&node, &names.clock_control(), 8)?
            .publisher_builder()
            .create()
            .map_err(|e| IpcError::port(&names.clock_control(), "clock control publisher", e))?;
        let control_wake = ipc::event_service(&node, &names.clock_control())?
            .notifier_builder()
            .create()
            .map_err(|e| IpcError::port(&names.clock_control(), "clock control notifier", e))?;
        Ok(Self { names, node, episodes, control, control_wake })
    }

    fn send(&self, c: ClockControl) -> Result<(), IpcError> {
        let service = || self.names.clock_control();
        self.control.send_copy(c).map_err(|e| IpcError::port(&service(), "clock control", e))?;
        self.control_wake.notify().map_err(|e| IpcError::port(&service(), "clock control notify", e))?;
        Ok(())
    }

    /// True when every worker of this pipeline has opened its ports.
    fn connected(&self) -> Result<bool, IpcError> {
        fn counts<T: std::fmt::Debug + ZeroCopySend + 'static>(
            node: &Node<Ipc>,
            name: &str,
        ) -> Result<(usize, usize), IpcError> {
            let f = ipc::batch_service::<T>(node, name)?;
            Ok((f.dynamic_config().number_of_publishers(), f.dynamic_config().number_of_subscribers()))
        }
        let n = &self.names;
        let streams = [
            counts::<ScanFrame>(&self.node, &n.scan())?,
            counts::<FeatureFrame>(&self.node, &n.features())?,
            counts::<MotorCommand>(&self.node, &n.command())?,
            counts::<PoseFrame>(&self.node, &n.pose())?,
        ];
        let ctl = ipc::value_service::<ClockControl>(&self.node, &n.clock_control(), 8)?
            .dynamic_config()
            .number_of_subscribers();
        let eps =
            ipc::episode_service::<EpisodeRecord>(&self.node, &n.episodes())?.dynamic_config().number_of_publishers();
        Ok(streams.iter().all(|&(p, s)| p >= 1 && s >= 1) && ctl >= 1 && eps >= 1)
    }
}

/// Runs `spec` through the pipeline: one call starts every process, streams each finished
/// episode to `on_record` (after writing it to `<out>/episodes.csv`) and returns when the run
/// is over. Any worker failure, or SIGINT/SIGTERM, stops the whole run and is an error naming
/// the process and its last words.
///
/// `spec.run_id == 0` gets a fresh id; the spec actually run is saved as `<out>/spec.json`.
/// `soda runs` labels the run by what its slots do (`command_label`); a caller that knows
/// better names it with [`run_pipeline_labelled`].
pub fn run_pipeline(spec: &RunSpec, on_record: impl FnMut(&EpisodeRecord)) -> Result<RunOutcome> {
    run_pipeline_labelled(spec, command_label(spec), on_record)
}

/// The label of a run whose caller gave none: `babble` when every slot babbles, `train` when
/// every slot navigates, else `run`.
pub(crate) fn command_label(spec: &RunSpec) -> &'static str {
    use soda_runner::spec::AgentSpec;
    if spec.slots().all(|(_, _, s)| s.agent.babbles()) {
        "babble"
    } else if spec.slots().all(|(_, _, s)| matches!(s.agent, AgentSpec::Nav(_))) {
        "train"
    } else {
        "run"
    }
}

/// [`run_pipeline`], with the label `soda runs` shows for the run: `<experiment>/<stage>` for
/// a stage of an experiment, or the command.
pub fn run_pipeline_labelled(spec: &RunSpec, label: &str, on_record: impl FnMut(&EpisodeRecord)) -> Result<RunOutcome> {
    run_pipeline_placed(spec, label, Placement::default(), on_record)
}

/// [`run_pipeline_labelled`] with the workers placed by `placement` (the bench compares).
pub fn run_pipeline_placed(
    spec: &RunSpec,
    label: &str,
    placement: Placement,
    mut on_record: impl FnMut(&EpisodeRecord),
) -> Result<RunOutcome> {
    let started = Instant::now();
    let mut spec = spec.clone();
    if spec.run_id == 0 {
        spec.run_id = fresh_run_id().0;
    }
    spec.validate()?;
    let run_id = RunId(spec.run_id);
    std::fs::create_dir_all(spec.out.join("logs"))
        .map_err(|source| PipelineError::RunFolder { dir: spec.out.clone(), source })?;
    let spec_path = spec.out.join(SPEC_FILE);
    let quit = signals::install();
    let workers = worker_command().map_err(|source| PipelineError::Executable { source })?;

    cleanup::remove_dead_runs();
    let entry = registry::RunEntry {
        run_id: run_id.to_string(),
        pid: std::process::id(),
        pipelines: spec.pipelines.len() as u32,
        slots: spec.pipelines.iter().map(|p| p.len() as u32).collect(),
        // Absolute, so that `soda observe` and `soda runs` started from another folder find them.
        out: std::path::absolute(&spec.out).unwrap_or_else(|_| spec.out.clone()),
        map: if soda_sim::map::BUILTIN_NAMES.contains(&spec.map.as_str()) {
            spec.map.clone()
        } else {
            std::path::absolute(&spec.map).map_or_else(|_| spec.map.clone(), |p| p.to_string_lossy().into_owned())
        },
        started: std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default().as_secs(),
        label: label.to_owned(),
    };
    // Registered before the spec with its run id is written: whoever sees the spec (a test, a
    // script) finds the run in `soda runs`.
    registry::register(&entry).map_err(|source| PipelineError::Register { source })?;
    let result = spec
        .save(&spec_path)
        .map_err(PipelineError::from)
        .and_then(|()| launch_and_supervise(&spec, &spec_path, &workers, placement, quit, &mut on_record));
    registry::remove(&entry.run_id);
    let (episodes, running) = result?;
    Ok(RunOutcome { run_id, out: spec.out.clone(), episodes, wall: started.elapsed(), running })
}

fn launch_and_supervise(
    spec: &RunSpec,
    spec_path: &Path,
    command: &WorkerCommand,
    placement: Placement,
    quit: &std::sync::atomic::AtomicBool,
    on_record: &mut dyn FnMut(&EpisodeRecord),
) -> Result<(u64, Duration)> {
    let run_id = RunId(spec.run_id);
    let ends: Vec<PipelineEnd> = (0..spec.pipelines.len() as u32)
        .map(|p| PipelineEnd::open(PipelineNames::new(run_id, p)))
        .collect::<Result<_, IpcError>>()?;
    let mut csv = CsvWriter::append_rows::<EpisodeRecord>(&spec.out.join(EPISODES_FILE))?;
    let mut workers = Vec::new();
    let spawned = spawn_all(spec, spec_path, command, placement, &mut workers);
    let outcome = spawned.and_then(|_| supervise(spec, &ends, &mut workers, &mut csv, quit, on_record));
    // Whatever happened, no worker outlives the launcher, and nothing of the run stays in
    // shared memory.
    stop_all(&mut workers);
    let names: Vec<PipelineNames> = ends.iter().map(|e| e.names.clone()).collect();
    drop(ends);
    for n in &names {
        cleanup::retire_domain(n);
    }
    outcome
}

/// The cores this process may run on, in order (empty if the kernel does not say).
fn allowed_cores() -> Vec<usize> {
    // SAFETY: cpu_set_t is plain bits; sched_getaffinity writes at most its size.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return Vec::new();
        }
        (0..libc::CPU_SETSIZE as usize).filter(|&c| libc::CPU_ISSET(c, &set)).collect()
    }
}

/// The core set of each pipeline's workers under `placement` (`None`: the launcher's own).
fn core_sets(placement: Placement, pipelines: usize) -> Vec<Option<libc::cpu_set_t>> {
    if placement == Placement::Free || pipelines < 2 {
        return vec![None; pipelines];
    }
    let cores = allowed_cores();
    if cores.len() < 2 {
        return vec![None; pipelines];
    }
    (0..pipelines)
        .map(|p| {
            // SAFETY: as above.
            let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
            unsafe { libc::CPU_SET(cores[p % cores.len()], &mut set) };
            Some(set)
        })
        .collect()
}

fn spawn_all(
    spec: &RunSpec,
    spec_path: &Path,
    command: &WorkerCommand,
    placement: Placement,
    workers: &mut Vec<Worker>,
) -> Result<()> {
    use std::os::unix::process::CommandExt;
    let sets = core_sets(placement, spec.pipelines.len());
    for (p, set) in sets.into_iter().enumerate() {
        for role in Role::ALL {
            let w = role.name();
            let log = spec.out.join("logs").join(format!("p{p}-{w}.log"));
            let file =
                std::fs::File::create(&log).map_err(|source| PipelineError::Log { path: log.clone(), source })?;
            let mut cmd = Command::new(&command.program);
            cmd.args(&command.args).arg(role.arg()).arg("--spec").arg(spec_path).arg("--pipeline").arg(p.to_string());
            cmd.stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::from(file));
            // SAFETY: only async-signal-safe calls between fork and exec.
            unsafe {
                cmd.pre_exec(move || {
                    // Own process group: a terminal's Ctrl-C reaches the launcher only, which
                    // stops the workers in order. If the launcher dies, the kernel stops them.
                    libc::setpgid(0, 0);
                    libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
                    // A refused core set (a container's limits, say) only costs speed.
                    if let Some(set) = &set {
                        libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), set);
                    }
                    Ok(())
                });
            }
            let child = cmd.spawn().map_err(|source| PipelineError::Spawn {
                worker: w,
                program: command.program.clone(),
                source,
            })?;
            workers.push(Worker { name: format!("{w} (pipeline {p})"), child, log, status: None });
        }
    }
    Ok(())
}

/// Checks every worker: an error names the first one that failed and its last stderr lines.
fn check_workers(workers: &mut [Worker]) -> Result<bool> {
    let mut all_done = true;
    for w in workers.iter_mut() {
        match w.poll() {
            Some(s) if !s.success() => {
                return Err(PipelineError::Worker {
                    worker: w.name.clone(),
                    status: describe(s),
                    tail: w.tail(),
                    log: w.log.clone(),
                });
            }
            Some(_) => {}
            None => all_done = false,
        }
    }
    Ok(all_done)
}

/// Writes and hands on every episode record waiting at the pipelines' ends; whether there was any.
fn drain_episodes(
    ends: &[PipelineEnd],
    csv: &mut CsvWriter,
    on_record: &mut dyn FnMut(&EpisodeRecord),
    received: &mut u64,
) -> Result<bool> {
    let mut got = false;
    for e in ends {
        while let Some(s) = e.episodes.try_receive()? {
            for r in s.payload() {
                csv.write(r)?;
                *received += 1;
                on_record(r);
            }
            got = true;
        }
    }
    Ok(got)
}

fn supervise(
    spec: &RunSpec,
    ends: &[PipelineEnd],
    workers: &mut [Worker],
    csv: &mut CsvWriter,
    quit: &std::sync::atomic::AtomicBool,
    on_record: &mut dyn FnMut(&EpisodeRecord),
) -> Result<(u64, Duration)> {
    use std::sync::atomic::Ordering;
    // 1. Wait until every port of every pipeline is connected, then start the clocks.
    let t0 = Instant::now();
    loop {
        check_workers(workers)?;
        if quit.load(Ordering::Relaxed) {
            return Err(PipelineError::SignalBeforeStart);
        }
        let mut ready = true;
        for e in ends {
            ready &= e.connected()?;
        }
        if ready {
            break;
        }
        if t0.elapsed() > CONNECT_TIMEOUT {
            return Err(PipelineError::Connect { timeout: CONNECT_TIMEOUT, logs: spec.out.join("logs") });
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    for e in ends {
        let id = spec.run_id;
        match spec.clock {
            ClockStart::Headless => e.send(ClockControl::new(id, ClockOp::Resume, 0, 0.0))?,
            ClockStart::Paced { rtf } => {
                e.send(ClockControl::new(id, ClockOp::Rtf, 0, rtf))?;
                e.send(ClockControl::new(id, ClockOp::Resume, 0, 0.0))?;
            }
            ClockStart::Paused => {}
        }
    }
    // 2. Collect episodes until every worker has finished; `soda runs` reads the progress.
    let clocks_started = Instant::now();
    let mut progress =
        ProgressWriter::start(&RunId(spec.run_id).to_string(), spec.expected_episodes(), known_ticks(spec));
    let mut received = 0u64;
    let mut stopping = false;
    loop {
        let got = drain_episodes(ends, csv, on_record, &mut received)?;
        progress.update(received);
        if got {
            continue;
        }
        let done = match check_workers(workers) {
            Ok(d) => d,
            Err(e) if stopping => return Err(PipelineError::WhileStopping { source: Box::new(e) }),
            Err(e) => return Err(e),
        };
        if done {
            // A worker may have sent its last episodes between the drain above and its exit.
            drain_episodes(ends, csv, on_record, &mut received)?;
            progress.update(received);
            break;
        }
        if quit.load(Ordering::Relaxed) && !stopping {
            stopping = true;
            for e in ends {
                let _ = e.send(ClockControl::new(spec.run_id, ClockOp::Stop, 0, 0.0));
            }
        }
        // Sleep on the first pipeline's episode events; others are drained on every wake-up.
        let _ = ends[0].episodes.listener.timed_wait(|_| (), Duration::from_millis(10));
    }
    if stopping {
        return Err(PipelineError::Signal { episodes: received, csv: csv.path().to_owned() });
    }
    let expected = spec.expected_episodes();
    if received < expected && spec.max_ticks.is_none() {
        return Err(PipelineError::Incomplete { episodes: received, expected, csv: csv.path().to_owned() });
    }
    Ok((received, clocks_started.elapsed()))
}

/// The ticks a run will take, when its length is fixed in advance: a babbling walk is an
/// episode of exactly `nav.timeout` steps (bounded by `max_ticks`). Other agents end their
/// episodes when they reach a goal, so their runs' lengths are not known.
fn known_ticks(spec: &RunSpec) -> Option<u64> {
    if !spec.slots().all(|(_, _, s)| s.agent.babbles()) {
        return None;
    }
    let walk = u64::from(spec.episodes).saturating_mul(spec.agent.nav.timeout);
    Some(spec.max_ticks.map_or(walk, |m| m.min(walk)))
}

/// Stops every worker still running: SIGTERM, then SIGKILL after a grace period; reaps all.
fn stop_all(workers: &mut [Worker]) {
    for w in workers.iter_mut() {
        if w.poll().is_none() {
            w.signal(libc::SIGTERM);
        }
    }
    let t0 = Instant::now();
    while workers.iter_mut().any(|w| w.poll().is_none()) && t0.elapsed() < STOP_GRACE {
        std::thread::sleep(Duration::from_millis(5));
    }
    for w in workers.iter_mut() {
        if w.poll().is_none() {
            w.signal(libc::SIGKILL);
            let _ = w.child.wait();
        }
    }
}
