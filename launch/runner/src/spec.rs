//! The run spec: everything a run's processes need, written once by the launcher into the run
//! folder (`spec.json`) and read by every worker (`--spec FILE --pipeline P`).
//!
//! A spec is complete: from it (and the map and model files it names) a run can be repeated
//! exactly. Trials are laid out over pipelines and slots by [`RunSpec::layout`]; results depend
//! only on the run seed and the trial ids, never on the layout (`soda_shared::seed`).

use serde::{Deserialize, Serialize};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, GngParams, SimConfig};
use std::path::{Path, PathBuf};

/// The file name of the spec inside a run folder.
pub const SPEC_FILE: &str = "spec.json";
/// The file trial `trial`'s learned options are saved to in [`RunSpec::options_out`].
pub fn options_path(dir: &Path, trial: u64) -> PathBuf {
    dir.join(format!("trial-{trial}.opt"))
}

/// The file name of the per-episode results inside a run folder.
pub const EPISODES_FILE: &str = "episodes.csv";

/// What one slot's agent does: `soda_agent::AgentKind` in a serialisable form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum AgentSpec {
    /// Navigation over primitives, macros or options (§4.4).
    Nav(NavAgent),
    /// A random walk over A⁰ while the GNG learns (babbling, §2.1).
    BabblePrimitive,
    /// A random walk over TF options of the current winner, learning them (the ACES variant, §4.4).
    BabbleOptions,
    /// §4.2: each episode resets to `place` (x, y m; θ rad) and runs the follow-forward TF option
    /// of the winner there (learned, or the open-loop macro), recording steps and end pose.
    TfExperiment { place: [f32; 3], learned: bool, progress: u16 },
    /// §4.3: each episode resets to a random free pose where `feature` wins and runs HC_feature
    /// (learned on Top-`top_n`, or the macro), recording steps and the highest feature value.
    HcExperiment { feature: u16, learned: bool, top_n: usize },
}

impl AgentSpec {
    /// The agent library's kind; an index too large for it is an error.
    pub fn kind(&self) -> Result<soda_agent::AgentKind, SpecError> {
        use soda_agent::{AgentKind as K, BabbleKind as B, HcExperiment, TfExperiment};
        let small = |what: &str, v: usize| {
            u8::try_from(v)
                .map_err(|_| invalid(format!("{what} {v} is out of range"), format!("use a {what} below 256")))
        };
        Ok(match *self {
            Self::Nav(a) => K::Nav(a),
            Self::BabblePrimitive => K::Babble(B::Primitive),
            Self::BabbleOptions => K::Babble(B::TfOptions),
            Self::TfExperiment { place, learned, progress } => {
                K::Tf(TfExperiment { place, learned, progress: small("progress action", progress as usize)? })
            }
            Self::HcExperiment { feature, learned, top_n } => {
                K::Hc(HcExperiment { feature, learned, top_n: small("top_n", top_n)? })
            }
        })
    }

    /// True for the babbling walks.
    pub fn babbles(&self) -> bool {
        matches!(self, Self::BabblePrimitive | Self::BabbleOptions)
    }
}

/// What one slot's perception does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PerceptionSpec {
    /// Learn a GNG online with the spec's `gng` parameters; save it here (atomically) at the end.
    Train { save_to: PathBuf },
    /// Compute features with the frozen network in this model file (several slots may share one).
    Serve { model: PathBuf },
}

/// One robot of a pipeline: the trial it serves and what its perception and agent do.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlotSpec {
    /// The global trial id: the key of every random stream of this robot.
    pub trial: u64,
    pub agent: AgentSpec,
    pub perception: PerceptionSpec,
}

/// How the clock starts once every worker is connected.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ClockStart {
    /// Grant ticks as fast as the chain goes.
    #[default]
    Headless,
    /// Grant at 10 Hz × `rtf`.
    Paced { rtf: f32 },
    /// Grant nothing until `soda ctl RUN resume` or `step N`.
    Paused,
}

/// A whole run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// The run id (`RunId`); 0 asks the launcher to make a fresh one.
    pub run_id: u64,
    /// The run seed: with the trial ids it fixes every random number of the run.
    pub seed: u64,
    /// A built-in map name (`tmaze`, `aces`) or a map file path.
    pub map: String,
    pub sim: SimConfig,
    pub agent: AgentConfig,
    /// GNG parameters for slots whose perception trains.
    pub gng: GngParams,
    /// Episodes each trial runs (a babbling walk is one episode: [`babble_walk`]).
    pub episodes: u32,
    /// Stop after this many ticks even if the agents are not done (a safety bound; none by default).
    pub max_ticks: Option<u64>,
    /// Slots of each pipeline, in slot order. Every pipeline runs in its own processes.
    pub pipelines: Vec<Vec<SlotSpec>>,
    /// The run folder: `spec.json`, `episodes.csv`, workers' logs.
    pub out: PathBuf,
    /// Write Chrome trace JSON per process into this folder.
    pub trace: Option<PathBuf>,
    pub clock: ClockStart,
    /// Save each learned-options navigation trial's options here at the end of a complete run,
    /// as `trial-<id>.opt` (`soda_agent::pair::file`); none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub options_out: Option<PathBuf>,
}

/// A spec that cannot run; says what and how to fix it.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    #[error("cannot read run spec {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("cannot write run spec {path}: {source}")]
    Write { path: PathBuf, source: std::io::Error },
    #[error("run spec {path}: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("run spec: {problem}; fix: {fix}")]
    Invalid { problem: String, fix: String },
}

fn invalid(problem: impl Into<String>, fix: impl Into<String>) -> SpecError {
    SpecError::Invalid { problem: problem.into(), fix: fix.into() }
}

/// The agent config of a babbling walk of `steps` primitive steps (at least 1): a walk is one
/// episode, and an episode ends at `nav.timeout` steps.
pub fn babble_walk(agent: &AgentConfig, steps: u64) -> AgentConfig {
    let mut agent = agent.clone();
    agent.nav.timeout = steps.max(1);
    agent
}

/// What a run is set on: the map, the run seed and the configs.
#[derive(Debug, Clone)]
pub struct Setting {
    /// A built-in map name or a map file path.
    pub map: String,
    pub seed: u64,
    pub sim: SimConfig,
    pub agent: AgentConfig,
    pub gng: GngParams,
}

/// How a run's trials are spread over pipelines ([`RunSpec::layout`]).
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// At most this many pipelines.
    pub pipelines: usize,
    /// At most this many slots a pipeline (none: as many as it takes).
    pub max_slots: Option<usize>,
}

impl RunSpec {
    /// A headless run of `slots` on `setting` with a fresh run id, no tick bound and no trace;
    /// every trial runs `episodes` episodes.
    fn headless(
        setting: Setting,
        episodes: u32,
        slots: Vec<SlotSpec>,
        layout: Layout,
        out: PathBuf,
    ) -> Result<Self, SpecError> {
        let Setting { map, seed, sim, agent, gng } = setting;
        Ok(Self {
            run_id: 0,
            seed,
            map,
            sim,
            agent,
            gng,
            episodes,
            max_ticks: None,
            pipelines: Self::layout(slots, layout.pipelines, layout.max_slots)?,
            out,
            trace: None,
            clock: ClockStart::Headless,
            options_out: None,
        })
    }

    /// Babbling: for each `(trial, file)` of `networks` a robot walks `steps` primitive steps
    /// (`walk` says how) while a fresh GNG learns its scans; the GNG is saved to `file`.
    pub fn babble(
        setting: Setting,
        walk: soda_agent::BabbleKind,
        steps: u64,
        networks: impl IntoIterator<Item = (u64, PathBuf)>,
        layout: Layout,
        out: PathBuf,
    ) -> Result<Self, SpecError> {
        let agent = match walk {
            soda_agent::BabbleKind::Primitive => AgentSpec::BabblePrimitive,
            soda_agent::BabbleKind::TfOptions => AgentSpec::BabbleOptions,
        };
        let slots = networks
            .into_iter()
            .map(|(trial, save_to)| SlotSpec {
                trial,
                agent: agent.clone(),
                perception: PerceptionSpec::Train { save_to },
            })
            .collect();
        let setting = Setting { agent: babble_walk(&setting.agent, steps), ..setting };
        Self::headless(setting, 1, slots, layout, out)
    }

    /// Training navigation agents: trials `0..trials`, trial t running `agents[t mod a]` on the
    /// network `models[t mod m]`, each for `episodes` episodes.
    #[allow(clippy::too_many_arguments)]
    pub fn train(
        setting: Setting,
        agents: &[NavAgent],
        models: &[PathBuf],
        trials: u64,
        episodes: u32,
        layout: Layout,
        out: PathBuf,
    ) -> Result<Self, SpecError> {
        if agents.is_empty() || models.is_empty() {
            return Err(invalid("no agent kind or no network", "name at least one of each"));
        }
        let slots = (0..trials)
            .map(|t| SlotSpec {
                trial: t,
                agent: AgentSpec::Nav(agents[t as usize % agents.len()]),
                perception: PerceptionSpec::Serve { model: models[t as usize % models.len()].clone() },
            })
            .collect();
        Self::headless(setting, episodes, slots, layout, out)
    }

    /// One stage of an experiment: its `slots` (units with their trial ids, agents and
    /// networks) over at most `pipelines` pipelines, each trial `episodes` episodes.
    pub fn experiment(
        setting: Setting,
        slots: Vec<SlotSpec>,
        episodes: u32,
        pipelines: usize,
        out: PathBuf,
    ) -> Result<Self, SpecError> {
        Self::headless(setting, episodes, slots, Layout { pipelines, max_slots: None }, out)
    }

    /// Spreads `slots` over at most `pipelines` pipelines of at most `max_slots` slots each,
    /// round-robin, so that the pipelines carry equal loads. Returns the layout, or an error if
    /// the slots do not fit.
    pub fn layout(
        slots: Vec<SlotSpec>,
        pipelines: usize,
        max_slots: Option<usize>,
    ) -> Result<Vec<Vec<SlotSpec>>, SpecError> {
        if slots.is_empty() {
            return Err(invalid("no trials to run", "ask for at least one trial"));
        }
        if pipelines == 0 {
            return Err(invalid("0 pipelines", "use --pipelines 1 or more"));
        }
        let needed = match max_slots {
            Some(0) => return Err(invalid("0 slots per pipeline", "use --slots 1 or more")),
            Some(s) => slots.len().div_ceil(s),
            None => 1,
        };
        let p = pipelines.min(slots.len()).max(needed);
        if p > pipelines {
            return Err(invalid(
                format!(
                    "{} trials do not fit in {pipelines} pipelines of {} slots",
                    slots.len(),
                    max_slots.unwrap_or(0)
                ),
                "raise --slots or --pipelines",
            ));
        }
        let mut out: Vec<Vec<SlotSpec>> = (0..p).map(|_| Vec::new()).collect();
        for (i, s) in slots.into_iter().enumerate() {
            out[i % p].push(s);
        }
        Ok(out)
    }

    /// Every slot of the run, with its pipeline and slot index.
    pub fn slots(&self) -> impl Iterator<Item = (u32, u32, &SlotSpec)> {
        self.pipelines
            .iter()
            .enumerate()
            .flat_map(|(p, v)| v.iter().enumerate().map(move |(k, s)| (p as u32, k as u32, s)))
    }

    /// The number of slots (trials) in the run.
    pub fn trials(&self) -> usize {
        self.pipelines.iter().map(Vec::len).sum()
    }

    /// Episodes the whole run will record.
    pub fn expected_episodes(&self) -> u64 {
        self.trials() as u64 * self.episodes as u64
    }

    /// Checks what the types cannot: unique trials, slot counts, message capacities.
    pub fn validate(&self) -> Result<(), SpecError> {
        use soda_shared::config::Validate;
        let bad =
            |i: soda_shared::config::Invalid, part: &str| invalid(format!("{part}.{} {}", i.field, i.problem), i.fix);
        self.sim.validate().map_err(|i| bad(i, "sim"))?;
        self.agent.validate().map_err(|i| bad(i, "agent"))?;
        self.gng.validate().map_err(|i| bad(i, "gng"))?;
        if self.pipelines.is_empty() || self.pipelines.iter().any(Vec::is_empty) {
            return Err(invalid("a pipeline without slots", "give every pipeline at least one slot"));
        }
        let mut seen = std::collections::BTreeSet::new();
        for (p, k, s) in self.slots() {
            if !seen.insert(s.trial) {
                return Err(invalid(
                    format!("trial {} appears twice (again at pipeline {p}, slot {k})", s.trial),
                    "give every slot its own trial id: trials key the random streams",
                ));
            }
            if s.trial > u32::MAX as u64 {
                return Err(invalid(
                    format!("trial {} does not fit an episode record", s.trial),
                    "use trial ids below 2^32",
                ));
            }
        }
        for (_, _, s) in self.slots() {
            s.agent.kind()?;
        }
        if self.episodes == 0 {
            return Err(invalid("0 episodes", "run at least one episode per trial"));
        }
        Ok(())
    }

    /// Writes the spec as pretty JSON, atomically (temporary file, then rename).
    pub fn save(&self, path: &Path) -> Result<(), SpecError> {
        let text = serde_json::to_string_pretty(self)
            .map_err(|e| SpecError::Parse { path: path.to_owned(), message: e.to_string() })?;
        let tmp = path.with_extension("json.tmp");
        std::fs::write(&tmp, text).map_err(|source| SpecError::Write { path: tmp.clone(), source })?;
        std::fs::rename(&tmp, path).map_err(|source| SpecError::Write { path: path.to_owned(), source })
    }

    /// Reads and validates a spec file.
    pub fn load(path: &Path) -> Result<Self, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|source| SpecError::Read { path: path.to_owned(), source })?;
        let spec: Self = serde_json::from_str(&text)
            .map_err(|e| SpecError::Parse { path: path.to_owned(), message: e.to_string() })?;
        spec.validate()?;
        Ok(spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slot(trial: u64) -> SlotSpec {
        SlotSpec {
            trial,
            agent: AgentSpec::Nav(NavAgent::Options),
            perception: PerceptionSpec::Serve { model: "g.gng".into() },
        }
    }

    fn spec(pipelines: Vec<Vec<SlotSpec>>) -> RunSpec {
        RunSpec {
            run_id: 7,
            seed: 1,
            map: "tmaze".into(),
            sim: SimConfig::default(),
            agent: AgentConfig::default(),
            gng: GngParams::soda_laser(),
            episodes: 3,
            max_ticks: None,
            pipelines,
            out: "out".into(),
            trace: None,
            clock: ClockStart::Headless,
            options_out: None,
        }
    }

    #[test]
    fn layout_spreads_round_robin_and_respects_capacity() {
        let l = RunSpec::layout((0..5).map(slot).collect(), 2, None).unwrap();
        let trials: Vec<Vec<u64>> = l.iter().map(|p| p.iter().map(|s| s.trial).collect()).collect();
        assert_eq!(trials, vec![vec![0, 2, 4], vec![1, 3]]);
        // More pipelines than trials: one trial each.
        assert_eq!(RunSpec::layout((0..2).map(slot).collect(), 8, None).unwrap().len(), 2);
        // Capacity: 5 trials of at most 2 slots need 3 pipelines.
        assert!(RunSpec::layout((0..5).map(slot).collect(), 2, Some(2)).is_err());
        assert_eq!(RunSpec::layout((0..5).map(slot).collect(), 3, Some(2)).unwrap().len(), 3);
    }

    #[test]
    fn duplicate_trials_are_refused() {
        let err = spec(vec![vec![slot(1)], vec![slot(1)]]).validate().unwrap_err().to_string();
        assert!(err.contains("trial 1 appears twice"), "{err}");
        spec(vec![vec![slot(1)], vec![slot(2)]]).validate().unwrap();
    }

    #[test]
    fn zero_episodes_are_refused() {
        let mut s = spec(vec![vec![slot(0)]]);
        s.episodes = 0;
        assert!(s.validate().unwrap_err().to_string().contains("0 episodes"));
    }

    #[test]
    fn spec_round_trips_through_its_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(SPEC_FILE);
        let s = spec(RunSpec::layout((0..4).map(slot).collect(), 2, None).unwrap());
        s.save(&p).unwrap();
        assert_eq!(RunSpec::load(&p).unwrap(), s);
        assert_eq!(s.expected_episodes(), 12);
    }
}
