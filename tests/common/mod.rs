//! Helpers shared by the multi-process tests: networks babbled in-process, specs, process
//! and shared-memory checks.

#![allow(dead_code)]

pub mod cli;

use soda_launch::spec::{AgentSpec, ClockStart, PerceptionSpec, RunSpec, SlotSpec};
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::names::RunId;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub fn soda() -> &'static str {
    env!("CARGO_BIN_EXE_soda")
}

/// A launcher in this test binary starts its workers as the built `soda` (`soda worker …`):
/// the test binary itself has no `worker` subcommand.
pub fn use_built_soda() {
    soda_launch::worker::set_worker_command(soda_launch::worker::WorkerCommand::soda(soda()));
}

/// The command line of process `pid`, its arguments joined by NUL.
pub fn cmdline(pid: u32) -> String {
    String::from_utf8_lossy(&std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default()).into_owned()
}

/// Babbles a small network in-process and saves it: the pipeline tests serve it.
pub fn small_gng(dir: &Path, steps: u64) -> PathBuf {
    let map = Arc::new(soda_sim::Map::open("tmaze").unwrap());
    let params = GngParams { max_units: 20, ..GngParams::soda_laser() };
    let g = soda_runner::babble(
        map,
        &SimConfig::default(),
        &AgentConfig::default(),
        params,
        soda_agent::BabbleKind::Primitive,
        11,
        0,
        steps,
    )
    .unwrap();
    let p = dir.join("small.gng");
    soda_perception::save_model(&p, &g).unwrap();
    p
}

/// A short agent config: episodes time out quickly so runs stay small.
pub fn short_agent(timeout: u64) -> AgentConfig {
    let mut a = AgentConfig::default();
    a.nav.timeout = timeout;
    a
}

/// The agent kind of trial `t` in the mixed runs: primitive, macros, options in turn.
pub fn mixed_kind(t: u64) -> AgentSpec {
    AgentSpec::Nav(soda_shared::NavAgent::ALL[t as usize % 3])
}

/// A training spec over `trials` trials laid out on `pipelines` x `slots`.
pub fn train_spec(
    out: &Path,
    model: &Path,
    trials: u64,
    pipelines: usize,
    slots: usize,
    episodes: u32,
    timeout: u64,
) -> RunSpec {
    use_built_soda();
    let all = (0..trials)
        .map(|t| SlotSpec {
            trial: t,
            agent: mixed_kind(t),
            perception: PerceptionSpec::Serve { model: model.to_owned() },
        })
        .collect();
    RunSpec {
        run_id: 0,
        seed: 5,
        map: "tmaze".into(),
        sim: SimConfig::default(),
        agent: short_agent(timeout),
        gng: GngParams::soda_laser(),
        episodes,
        max_ticks: None,
        pipelines: RunSpec::layout(all, pipelines, Some(slots)).unwrap(),
        out: out.to_owned(),
        trace: None,
        clock: ClockStart::Headless,
        options_out: None,
    }
}

/// The records of the same trials from the in-process runner, in one world of all slots.
pub fn in_process(spec: &RunSpec) -> Vec<soda_shared::msg::EpisodeRecord> {
    let mut slots: Vec<_> = spec.slots().map(|(_, _, s)| s.clone()).collect();
    slots.sort_by_key(|s| s.trial);
    let one_world = RunSpec { run_id: 1, pipelines: vec![slots], ..spec.clone() };
    let mut out = Vec::new();
    soda_runner::run_spec(&one_world, |r| out.push(*r)).unwrap();
    out
}

/// A record with the fields that depend on the layout or the run id cleared.
pub fn layout_free(mut r: soda_shared::msg::EpisodeRecord) -> soda_shared::msg::EpisodeRecord {
    r.run_id = 0;
    r.slot = 0;
    r.pipeline = 0;
    r
}

/// Records sorted by (trial, episode), layout fields cleared.
pub fn canonical(v: &[soda_shared::msg::EpisodeRecord]) -> Vec<soda_shared::msg::EpisodeRecord> {
    let mut v: Vec<_> = v.iter().copied().map(layout_free).collect();
    v.sort_by_key(|r| (r.trial, r.episode));
    v
}

/// Pids of the live children of `parent` (from /proc).
pub fn children_of(parent: u32) -> Vec<(u32, String)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else { continue };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else { continue };
        // comm is in parentheses and may hold spaces: fields after the last ')'.
        let Some(close) = stat.rfind(')') else { continue };
        let comm = stat[stat.find('(').unwrap() + 1..close].to_string();
        let fields: Vec<&str> = stat[close + 2..].split_whitespace().collect();
        if fields.get(1).and_then(|p| p.parse::<u32>().ok()) == Some(parent) {
            out.push((pid, comm));
        }
    }
    out
}

/// A pipeline run of `spec` on a thread of its own, with the run id once its launcher wrote it;
/// joining gives the outcome and the records it streamed.
pub fn run_in_background(
    spec: RunSpec,
) -> (RunId, std::thread::JoinHandle<(soda_launch::run::RunOutcome, Vec<soda_shared::msg::EpisodeRecord>)>) {
    let out = spec.out.clone();
    let run = std::thread::spawn(move || {
        let mut v = Vec::new();
        let o = soda_launch::run::run_pipeline(&spec, |r| v.push(*r)).unwrap();
        (o, v)
    });
    (wait_run_id(&out), run)
}

/// True while a process exists (zombies included).
pub fn exists(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

/// The run id a launcher wrote into its run folder, once it has.
pub fn wait_run_id(out: &Path) -> RunId {
    let p = out.join(soda_launch::spec::SPEC_FILE);
    for _ in 0..2000 {
        if let Ok(s) = RunSpec::load(&p)
            && s.run_id != 0
        {
            return RunId(s.run_id);
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    panic!("no spec at {}", p.display());
}

/// Asserts that no file of the run is left in /dev/shm or under iceoryx2's folder.
pub fn assert_no_leftovers(run: RunId) {
    let left = soda_launch::cleanup::leftovers(run);
    assert!(left.is_empty(), "run {run} left files behind: {left:?}");
}

/// A launcher started by a test: stopped (SIGTERM, then reaped) if the test fails first.
pub struct Launcher(pub std::process::Child);

impl Drop for Launcher {
    fn drop(&mut self) {
        if let Ok(None) = self.0.try_wait() {
            // SAFETY: signalling our own child.
            unsafe { libc::kill(self.0.id() as i32, libc::SIGTERM) };
            let _ = self.0.wait();
        }
    }
}

impl std::ops::Deref for Launcher {
    type Target = std::process::Child;
    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

impl std::ops::DerefMut for Launcher {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut self.0
    }
}
