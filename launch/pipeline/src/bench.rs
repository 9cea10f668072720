//! Throughput of the pipeline, measured in one run (`soda bench`):
//!
//! All on one map (the T-maze unless `--map` names another), with the T-maze's set-up:
//!
//! 1. single-slot lockstep ticks/s through the three worker processes (a primitive agent);
//! 2. trial-steps/s with S slots × P pipelines of a mix of agent kinds (primitive, macros and
//!    options in turn over the trials), with each pipeline on its own core (the default
//!    [`Placement`]) and with the kernel's placement;
//! 3. the in-process runner's trial-steps/s on the same trials (P threads, S slots each), and
//!    the microseconds per trial-step of each of its stages (summed over its threads);
//! 4. the floor: round trips/s of a bare three-process ring over the same transport.
//!
//! [`measure_maps`] (`soda bench --maps`) compares maps instead: run 3 alone on each, the maps in
//! turn, and each map's cost over the first's, round by round.
//!
//! Runs 2 and 3 are repeated (`repeats` times, the three runs in a rotating order), so that a
//! slow spell of a shared machine falls on all three alike; the headline figures are the medians, every repeat is
//! reported. Every agent serves one network babbled in-process first; trial-steps are counted
//! from the episode records (`steps`), time from the clocks' start to the last worker's exit.

use crate::ipc::{self, IpcError, Received, Receiver, Sender};
use crate::run::{PipelineError, Placement, run_pipeline_placed};
use iceoryx2::service::port_factory::PortFactory as _;
use soda_runner::RunError;
use soda_runner::spec::{Layout, RunSpec, Setting, SpecError};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use soda_shared::msg::{BatchHeader, MotorCommand};
use soda_shared::names::{PipelineNames, RunId};
use std::path::Path;
use std::process::Command;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A measurement that could not be made, or whose runs disagree; says which.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error("bench: no agent kinds")]
    NoAgents,
    #[error("bench --maps: name at least two maps to compare, got {got}")]
    TooFewMaps { got: usize },
    #[error(transparent)]
    Spec(#[from] SpecError),
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Map(#[from] soda_sim::MapError),
    #[error(transparent)]
    Model(#[from] soda_perception::ModelError),
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// The same trials ran a different number of steps: a fault, not noise.
    #[error("bench: {what} ran {steps} trial-steps, {want} in the first run")]
    Steps { what: String, steps: u64, want: u64 },
    #[error("the ring did not close within {timeout:?}: a ring process did not start")]
    RingOpen { timeout: Duration },
    #[error("ring: tick {got} for {want}")]
    RingTick { got: u64, want: u64 },
    #[error("cannot run a ring process ({exe}): {source}")]
    RingSpawn { exe: std::path::PathBuf, source: std::io::Error },
    #[error("a ring process failed ({status})")]
    RingFailed { status: std::process::ExitStatus },
    #[error("the ring's timer printed nothing")]
    RingSilent,
}

type Result<T, E = BenchError> = std::result::Result<T, E>;

/// What `soda bench` measured.
#[derive(Debug, serde::Serialize)]
pub struct Figures {
    /// The map every run drove on: a built-in name or a map file.
    pub map: String,
    pub single_slot_ticks_per_s: f64,
    /// The agent kinds of the batched runs, in turn over the trials.
    pub batched_agents: Vec<&'static str>,
    /// Through the pipeline, one core per pipeline: the median over the repeats.
    pub batched_trial_steps_per_s: f64,
    pub batched_slots: usize,
    pub batched_pipelines: usize,
    /// Wall microseconds per trial-step through the pipeline (all pipelines together).
    pub batched_us_per_trial_step: f64,
    /// Through the pipeline, placed by the kernel: the median over the repeats.
    pub batched_free_trial_steps_per_s: f64,
    /// The in-process runner: the median over the repeats.
    pub in_process_trial_steps_per_s: f64,
    /// Wall microseconds per trial-step of the in-process runner (all threads together).
    pub in_process_us_per_trial_step: f64,
    /// Microseconds of one thread per trial-step in each in-process stage, over every repeat.
    pub in_process_stage_us: StageUs,
    /// The medians' ratio, one core per pipeline.
    pub batched_over_in_process: f64,
    /// The medians' ratio, placed by the kernel.
    pub batched_free_over_in_process: f64,
    /// Trial-steps of each batched run (the same trials, so the same count in every run).
    pub batched_trial_steps: u64,
    /// Every repeat, in the order run.
    pub repeats: Vec<Repeat>,
    pub ring_round_trips_per_s: f64,
    pub ring_us_per_round: f64,
}

/// One repeat of the batched runs, trial-steps/s.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Repeat {
    pub pipeline: f64,
    pub pipeline_free: f64,
    pub in_process: f64,
}

/// The median of `v` (the mean of the middle two for an even count).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// Microseconds per trial-step of each stage.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct StageUs {
    pub sim: f64,
    pub perception: f64,
    pub agent: f64,
}

/// A run of `trials` trials of `ticks` steps each (one episode) on `map` (a built-in name or
/// a map file), the agents' kinds taken in turn from `agents`, laid out over `pipelines`.
pub fn spec(
    dir: &Path,
    map: &str,
    model: &Path,
    trials: u64,
    pipelines: usize,
    ticks: u64,
    agents: &[NavAgent],
) -> Result<RunSpec> {
    if agents.is_empty() {
        return Err(BenchError::NoAgents);
    }
    let mut agent = AgentConfig::default();
    agent.nav.timeout = ticks;
    let setting = Setting { map: map.into(), seed: 1, sim: SimConfig::default(), agent, gng: GngParams::soda_laser() };
    let layout = Layout { pipelines, max_slots: None };
    Ok(RunSpec::train(setting, agents, &[model.to_owned()], trials, 1, layout, dir.to_owned())?)
}

/// Trial-steps and running time of a pipeline run with its workers placed by `placement`.
pub(crate) fn through_pipeline(spec: &RunSpec, placement: Placement) -> Result<(u64, Duration)> {
    let mut steps = 0u64;
    let o = run_pipeline_placed(spec, "bench", placement, |r| steps += r.steps)?;
    Ok((steps, o.running))
}

/// Trial-steps of the in-process runner (one thread per pipeline of the spec), its wall
/// time and the time of each stage summed over its threads.
pub fn in_process(spec: &RunSpec) -> Result<(u64, Duration, soda_runner::StageTimes)> {
    let t0 = Instant::now();
    let mut steps = 0u64;
    let times = soda_runner::run_spec_timed(spec, |r| steps += r.steps)?;
    Ok((steps, t0.elapsed(), times))
}

fn ring_names(run: RunId) -> PipelineNames {
    PipelineNames::new(run, 0)
}

fn ring_service(names: &PipelineNames, k: u32) -> String {
    format!("{}-ring{k}", names.scan())
}

/// The arguments of one ring process: role 0 starts each round and times them; 1 and 2 forward.
#[derive(Debug, Clone, Copy)]
pub struct Ring {
    pub run: RunId,
    pub role: u32,
    pub rounds: u64,
}

/// One process of the bare ring (`soda bench-ring`); role 0 prints the seconds the rounds took.
pub fn ring(a: Ring) -> Result<()> {
    let run = a.run;
    let names = ring_names(run);
    let node = ipc::node(&names, &format!("ring{}", a.role))?;
    let out = Sender::<MotorCommand>::batch(&node, &ring_service(&names, (a.role + 1) % 3), 1)?;
    let mut inp = Receiver::<MotorCommand>::batch(&node, &ring_service(&names, a.role), 2)?;
    let quit = ipc::signals::install();
    // Wait until the ring is closed: our successor subscribed.
    let t0 = Instant::now();
    while ipc::batch_service::<MotorCommand>(&node, &ring_service(&names, (a.role + 1) % 3))?
        .dynamic_config()
        .number_of_subscribers()
        == 0
    {
        let timeout = Duration::from_secs(20);
        if t0.elapsed() >= timeout {
            return Err(BenchError::RingOpen { timeout });
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    std::thread::sleep(Duration::from_millis(100));
    let header = |tick| BatchHeader { run_id: run.0, tick, pipeline: 0, slots: 1 };
    let t0 = Instant::now();
    for tick in 0..a.rounds {
        if a.role == 0 {
            out.send_with(header(tick), 1, |m| m[0].tick = tick)?;
        }
        let s = match inp.wait("ring", quit)? {
            Received::Sample(s) => s,
            Received::Stop { .. } => break,
        };
        if s.user_header().tick != tick {
            return Err(BenchError::RingTick { got: s.user_header().tick, want: tick });
        }
        drop(s);
        if a.role != 0 {
            out.send_with(header(tick), 1, |m| m[0].tick = tick)?;
        }
    }
    if a.role == 0 {
        println!("{}", t0.elapsed().as_secs_f64());
    }
    Ok(())
}

/// Round trips a second of a bare ring of three `exe bench-ring` processes over the same
/// transport: the floor of any lockstep chain.
pub(crate) fn bare_ring(exe: &Path, rounds: u64) -> Result<f64> {
    let run = crate::run::fresh_run_id();
    let mut children = Vec::new();
    for role in [1u32, 2, 0] {
        children.push(
            Command::new(exe)
                .args([
                    "bench-ring",
                    "--run",
                    &run.to_string(),
                    "--role",
                    &role.to_string(),
                    "--rounds",
                    &rounds.to_string(),
                ])
                .stdout(std::process::Stdio::piped())
                .spawn()
                .map_err(|source| BenchError::RingSpawn { exe: exe.to_owned(), source })?,
        );
    }
    let mut secs = None;
    for c in children {
        let o = c.wait_with_output().map_err(|source| BenchError::RingSpawn { exe: exe.to_owned(), source })?;
        if !o.status.success() {
            return Err(BenchError::RingFailed { status: o.status });
        }
        if let Ok(s) = String::from_utf8_lossy(&o.stdout).trim().parse::<f64>() {
            secs = Some(s);
        }
    }
    crate::cleanup::retire_domain(&ring_names(run));
    let secs = secs.ok_or(BenchError::RingSilent)?;
    Ok(rounds as f64 / secs)
}

/// The agent kinds of the batched runs, in turn over the trials.
pub const MIX: [NavAgent; 3] = NavAgent::ALL;

/// The map and sizes of the bench's runs.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The map: a built-in name or a map file.
    pub map: String,
    /// Slots per pipeline of the batched run.
    pub slots: usize,
    /// Pipelines of the batched run.
    pub pipelines: usize,
    /// Ticks of the single-slot run.
    pub ticks: u64,
    /// Ticks of the batched runs.
    pub batch_ticks: u64,
    /// Round trips of the bare ring.
    pub rounds: u64,
    /// Repeats of the batched runs (at least 1).
    pub repeats: usize,
}

/// Babbles the network every agent on `map` serves (in process, 20,000 steps) and saves it
/// as `dir/file`.
fn babble_model(map: &str, dir: &Path, file: &str) -> Result<std::path::PathBuf> {
    let opened = Arc::new(soda_sim::Map::open(map)?);
    eprintln!("babbling a network in-process on {map} (20,000 steps) ...");
    let g = soda_runner::babble(
        opened,
        &SimConfig::default(),
        &AgentConfig::default(),
        GngParams::soda_laser(),
        soda_agent::BabbleKind::Primitive,
        1,
        0,
        20_000,
    )?;
    let model = dir.join(file);
    soda_perception::save_model(&model, &g)?;
    eprintln!("network: {} units", g.units());
    Ok(model)
}

/// Runs the four measurements in `dir` (scratch); `exe` is the `soda` binary (for the ring).
pub fn measure(plan: &Plan, dir: &Path, exe: &Path) -> Result<Figures> {
    let model = babble_model(&plan.map, dir, "bench.gng")?;

    eprintln!("single slot, {} ticks ...", plan.ticks);
    let single_spec = spec(&dir.join("single"), &plan.map, &model, 1, 1, plan.ticks, &[NavAgent::Primitive])?;
    let (steps, t) = through_pipeline(&single_spec, Placement::default())?;
    let single = steps as f64 / t.as_secs_f64();

    let trials = (plan.slots * plan.pipelines) as u64;
    let names: Vec<&'static str> = MIX.iter().map(|k| k.name()).collect();
    // Each run in its own folder: a pipeline run appends to its folder's episodes.csv.
    let batched_spec =
        |name: String| spec(&dir.join(name), &plan.map, &model, trials, plan.pipelines, plan.batch_ticks, &MIX);
    let mut repeats = Vec::new();
    let mut times = soda_runner::StageTimes::default();
    let mut batched_steps = None;
    let n_repeats = plan.repeats.max(1);
    // The same trials each time: any other count is a fault, not noise.
    let mut same = |what: &str, steps: u64| -> Result<()> {
        let want = *batched_steps.get_or_insert(steps);
        if steps != want {
            return Err(BenchError::Steps { what: what.to_owned(), steps, want });
        }
        Ok(())
    };
    for r in 1..=n_repeats {
        eprintln!(
            "repeat {r}/{n_repeats}: {} slots x {} pipelines of {}, {} ticks, per core / kernel-placed / in-process ...",
            plan.slots,
            plan.pipelines,
            names.join(", "),
            plan.batch_ticks
        );
        // The three runs in a rotating order, so that none is always first (or last) in a repeat.
        let mut rates = [0.0; 3];
        for k in (0..3).map(|i| (i + r - 1) % 3) {
            let (steps, t) = match k {
                0 => through_pipeline(&batched_spec(format!("batched-{r}-core"))?, Placement::CorePerPipeline)?,
                1 => through_pipeline(&batched_spec(format!("batched-{r}-free"))?, Placement::Free)?,
                _ => {
                    let (steps, t, st) = in_process(&batched_spec(format!("batched-{r}-in-process"))?)?;
                    times += st;
                    (steps, t)
                }
            };
            same(
                ["the pipeline (a core per pipeline)", "the pipeline (placed by the kernel)", "the in-process runner"]
                    [k],
                steps,
            )?;
            rates[k] = steps as f64 / t.as_secs_f64();
        }
        repeats.push(Repeat { pipeline: rates[0], pipeline_free: rates[1], in_process: rates[2] });
    }
    let batched_steps = batched_steps.unwrap_or(0);
    let all_steps = batched_steps as f64 * repeats.len() as f64;
    let us = |d: Duration| d.as_secs_f64() * 1e6 / all_steps;
    let batched = median(repeats.iter().map(|r| r.pipeline).collect());
    let free = median(repeats.iter().map(|r| r.pipeline_free).collect());
    let inproc = median(repeats.iter().map(|r| r.in_process).collect());

    eprintln!("bare three-process ring, {} rounds ...", plan.rounds);
    let ring = bare_ring(exe, plan.rounds)?;

    let f = Figures {
        map: plan.map.clone(),
        single_slot_ticks_per_s: single,
        batched_agents: names,
        batched_trial_steps_per_s: batched,
        batched_slots: plan.slots,
        batched_pipelines: plan.pipelines,
        batched_us_per_trial_step: 1e6 / batched,
        batched_free_trial_steps_per_s: free,
        in_process_trial_steps_per_s: inproc,
        in_process_us_per_trial_step: 1e6 / inproc,
        in_process_stage_us: StageUs { sim: us(times.sim), perception: us(times.perception), agent: us(times.agent) },
        batched_over_in_process: batched / inproc,
        batched_free_over_in_process: free / inproc,
        batched_trial_steps: batched_steps,
        repeats,
        ring_round_trips_per_s: ring,
        ring_us_per_round: 1e6 / ring,
    };
    Ok(f)
}

/// What `soda bench --maps` measured: the in-process runner's batched run (the mix) on each map,
/// the maps in turn, round after round.
#[derive(Debug, serde::Serialize)]
pub struct MapFigures {
    /// The maps, in the order given: the first is the one the others are compared with.
    pub maps: Vec<String>,
    pub batched_agents: Vec<&'static str>,
    pub batched_slots: usize,
    pub batched_pipelines: usize,
    /// Trial-steps of each map's run (the same in every round).
    pub trial_steps: Vec<u64>,
    /// In-process trial-steps/s, `rounds[r][m]` for map `m` in round `r`.
    pub rounds: Vec<Vec<f64>>,
    /// Each map's median over the rounds.
    pub trial_steps_per_s: Vec<f64>,
    /// Each map's cost a trial-step over the first map's (the first's rate over this one's),
    /// round by round: runs of one round are seconds apart, so the host's drift mostly cancels.
    pub cost_over_first: Vec<Vec<f64>>,
    /// The median of each map's `cost_over_first`.
    pub median_cost_over_first: Vec<f64>,
    /// Microseconds of one thread a trial-step in each stage, each map over every round.
    pub stage_us: Vec<StageUs>,
}

/// `soda bench --maps`: for each map a network babbled on it, then `plan.repeats` rounds of the
/// in-process batched run (`plan.slots` × `plan.pipelines` trials of the mix, `plan.batch_ticks`
/// steps) on every map, the first map of a round rotating. `plan.map` is not used.
pub fn measure_maps(maps: &[String], plan: &Plan, dir: &Path) -> Result<MapFigures> {
    if maps.len() < 2 {
        return Err(BenchError::TooFewMaps { got: maps.len() });
    }
    let models = maps
        .iter()
        .enumerate()
        .map(|(m, map)| babble_model(map, dir, &format!("bench-{m}.gng")))
        .collect::<Result<Vec<_>>>()?;
    let trials = (plan.slots * plan.pipelines) as u64;
    let n = maps.len();
    let mut rounds = Vec::new();
    let mut steps_of: Vec<Option<u64>> = vec![None; n];
    let mut times = vec![soda_runner::StageTimes::default(); n];
    for r in 0..plan.repeats.max(1) {
        eprintln!("round {}/{}: in-process on {} ...", r + 1, plan.repeats.max(1), maps.join(", "));
        let mut rates = vec![0.0; n];
        for m in (0..n).map(|i| (i + r) % n) {
            let run_dir = dir.join(format!("maps-{r}-{m}"));
            let s = spec(&run_dir, &maps[m], &models[m], trials, plan.pipelines, plan.batch_ticks, &MIX)?;
            let (steps, t, st) = in_process(&s)?;
            let want = *steps_of[m].get_or_insert(steps);
            if steps != want {
                return Err(BenchError::Steps { what: format!("{} in round {}", maps[m], r + 1), steps, want });
            }
            times[m] += st;
            rates[m] = steps as f64 / t.as_secs_f64();
        }
        rounds.push(rates);
    }
    let trial_steps: Vec<u64> = steps_of.into_iter().map(|s| s.unwrap_or(0)).collect();
    let cost_over_first: Vec<Vec<f64>> = (0..n).map(|m| rounds.iter().map(|r| r[0] / r[m]).collect()).collect();
    let stage_us = (0..n)
        .map(|m| {
            let all = trial_steps[m] as f64 * rounds.len() as f64;
            let us = |d: Duration| d.as_secs_f64() * 1e6 / all;
            StageUs { sim: us(times[m].sim), perception: us(times[m].perception), agent: us(times[m].agent) }
        })
        .collect();
    Ok(MapFigures {
        maps: maps.to_vec(),
        batched_agents: MIX.iter().map(|k| k.name()).collect(),
        batched_slots: plan.slots,
        batched_pipelines: plan.pipelines,
        trial_steps,
        trial_steps_per_s: (0..n).map(|m| median(rounds.iter().map(|r| r[m]).collect())).collect(),
        median_cost_over_first: cost_over_first.iter().map(|c| median(c.clone())).collect(),
        cost_over_first,
        rounds,
        stage_us,
    })
}
