//! What the three worker binaries share: arguments, logging and tracing, exit codes, and
//! the lockstep checks of each received batch.

use soda_runner::spec::RunSpec;
use soda_shared::LockstepError;
use soda_shared::msg::BatchHeader;
use soda_shared::names::{PipelineNames, RunId};
use std::path::PathBuf;
use std::process::ExitCode;

/// `--spec FILE --pipeline P`: every worker's command line.
#[derive(Debug, clap::Parser)]
pub struct WorkerArgs {
    /// The run spec written by the launcher.
    #[arg(long)]
    pub spec: PathBuf,
    /// Which pipeline of the spec this process serves.
    #[arg(long)]
    pub pipeline: u32,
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

/// Runs a worker's body: parses the arguments, reads the spec, sets up logging (stderr, which
/// the launcher keeps) and Chrome tracing (`<trace>/p<P>-<name>.json` when the spec asks),
/// and turns an error into a message on stderr and exit code 1.
pub fn main(name: &str, body: impl FnOnce(&Context) -> anyhow::Result<()>) -> ExitCode {
    use clap::Parser;
    let args = WorkerArgs::parse();
    let result = (|| -> anyhow::Result<()> {
        let spec = RunSpec::load(&args.spec)?;
        let slots = spec
            .pipelines
            .get(args.pipeline as usize)
            .ok_or_else(|| {
                anyhow::anyhow!("--pipeline {} but the spec has {} pipelines", args.pipeline, spec.pipelines.len())
            })?
            .len();
        let names = PipelineNames::new(RunId(spec.run_id), args.pipeline);
        let _guard = init_tracing(&spec, args.pipeline, name)?;
        let cx = Context { spec, pipeline: args.pipeline, names, slots };
        crate::ipc::signals::install();
        body(&cx)
    })();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{name} (pipeline {}): error: {e:#}", args.pipeline);
            ExitCode::FAILURE
        }
    }
}

/// Keeps the Chrome trace file open; flushes it when dropped.
pub struct TraceGuard(#[allow(dead_code)] Option<tracing_chrome::FlushGuard>);

/// Installs the subscriber: warnings to stderr; with `spec.trace`, every span to Chrome JSON.
pub fn init_tracing(spec: &RunSpec, pipeline: u32, name: &str) -> anyhow::Result<TraceGuard> {
    use tracing_subscriber::prelude::*;
    let warn = tracing_subscriber::filter::LevelFilter::WARN;
    match &spec.trace {
        Some(dir) => {
            std::fs::create_dir_all(dir)?;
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
