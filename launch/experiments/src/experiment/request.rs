//! What one `soda experiment KIND …` asks for, typed: the command line's flags parse into it and
//! the Python package builds it directly, so both run the same code with the same errors.

use super::{ExperimentError, Kind, Outcome, RunConfig, Scale, Settings, Variant, run_config};
use soda_sim::Placement;

/// Most pipelines side by side (`--pipelines`): each is three processes and a shared-memory
/// domain, and more pipelines than cores only take turns.
pub const MAX_PIPELINES: usize = 256;

/// One experiment run: how it runs ([`Settings`]) and the config changes that make its
/// [`RunConfig`] (map, placement, variants; `settings.sets` last).
#[derive(Debug, Clone)]
pub struct ExperimentRequest {
    pub settings: Settings,
    /// `--map` (absent: the experiment's own).
    pub map: Option<String>,
    /// `--start` and `--goal`.
    pub place: Placement,
    /// `--variant`s, applied after the scale and before every `--set`.
    pub variants: Vec<Variant>,
}

impl ExperimentRequest {
    /// `soda experiment KIND --scale SCALE --seed SEED` with every other flag at its default.
    pub fn new(kind: Kind, scale: Scale, seed: u64) -> Self {
        Self {
            settings: Settings {
                kind,
                scale,
                out: Settings::default_out(kind, scale, seed),
                seed,
                resume: false,
                pipelines: default_pipelines(),
                command_line: std::env::args().collect(),
                shard: None,
                progress: true,
                backend: super::Backend::Pipeline,
                sets: Vec::new(),
            },
            map: None,
            place: Placement::default(),
            variants: Vec::new(),
        }
    }

    /// The configuration the request resolves to (the scale's, then the map, placement, variants and sets).
    pub fn config(&self) -> Result<RunConfig, ExperimentError> {
        let s = &self.settings;
        RunConfig::resolve_with_variants(
            s.kind,
            s.scale,
            s.seed,
            self.map.as_deref(),
            &self.place,
            &self.variants,
            &s.sets,
        )
    }

    /// Runs (or resumes) the experiment on its config ([`Self::config`]). A stage that stops
    /// keeps every finished row; its error says how to go on.
    pub fn run(&self) -> Result<Outcome, ExperimentError> {
        let s = &self.settings;
        let config = self.config()?;
        run_config(s, config.clone()).map_err(|e| match e {
            ExperimentError::Pipeline { .. } => ExperimentError::Stopped {
                episodes: s.out.join(super::EPISODES),
                resume: format!(
                    "soda experiment {} {} --out {} --resume",
                    s.kind,
                    config.repeat_flags(&s.sets),
                    s.out.display()
                ),
                source: Box::new(e),
            },
            e => e,
        })
    }
}

/// One pipeline per core: the default of `--pipelines` (a speed knob only; results do not depend
/// on it).
pub fn default_pipelines() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}
