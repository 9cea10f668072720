//! `soda_rs._native`: the Rust half of the `soda_rs` Python package (`launch/python/python/soda_rs`).
//!
//! - [`nav::NavCore`]: `N` robots of the navigation task stepped in Rust with the GIL released,
//!   numpy arrays out; the Gymnasium environments wrap it.
//! - [`options::OptionsCore`]: the same task over high-level actions (`soda_env::OptionsEnv`),
//!   one A¹ option per robot a step; `Options-v0` wraps it.
//! - [`gng::GngCore`]: the Growing Neural Gas with `soda gng fit`'s parameters and model file.
//! - `experiment`: `soda experiment` itself, from a typed request
//!   ([`soda_experiments::ExperimentRequest`]) as the CLI's flags make; its pipeline's workers
//!   are this interpreter running `soda_rs._worker` (`worker_main`).
//! - `load_episodes`: an experiment's `episodes.csv`, as numpy columns.
//!
//! Errors become `soda_rs.SodaError` with the CLI's one-line message.

pub mod gng;
pub mod nav;
pub mod options;

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use soda_experiments::ExperimentRequest;
use soda_experiments::experiment::rows::ExpRow;
use soda_experiments::experiment::{MAX_PIPELINES, shard};
use soda_pipeline::worker;
use soda_runner::results::{Row, read_rows};
use std::path::{Path, PathBuf};

pyo3::create_exception!(
    soda_rs,
    SodaError,
    pyo3::exceptions::PyException,
    "An error of SODA-rs, with the CLI's message."
);

/// An error as `soda` prints it (without its `error: `), as a Python exception.
pub(crate) fn soda_err(e: impl std::error::Error + 'static) -> PyErr {
    SodaError::new_err(soda_shared::error::one_line(&e))
}

/// One of a flag's names (`which`, `scale`, `backend`, `variants`), as the CLI takes it.
fn choice<T: clap::ValueEnum>(what: &str, name: &str) -> PyResult<T> {
    T::from_str(name, false).map_err(|_| {
        let names: Vec<String> = T::value_variants()
            .iter()
            .filter_map(T::to_possible_value)
            .filter(|v| !v.is_hide_set())
            .map(|v| v.get_name().to_owned())
            .collect();
        SodaError::new_err(format!("invalid value '{name}' for {what}; fix: use one of {}", names.join(", ")))
    })
}

/// A value a parser of the CLI's refuses, as clap words it.
fn parsed<T>(what: &str, text: &str, parse: impl Fn(&str) -> Result<T, String>) -> PyResult<T> {
    parse(text).map_err(|e| SodaError::new_err(format!("invalid value '{text}' for {what}: {e}")))
}

/// Runs `soda experiment WHICH` in this process, with the CLI's flags as arguments (`goals`,
/// `variants` and `sets` its repeated `--goal`, `--variant` and `--set`; `pipelines` none: one
/// per core). Returns the experiment folder. The GIL is released while it runs; the progress bar
/// goes to stderr as the CLI's does.
#[pyfunction]
#[pyo3(signature = (
    which, scale="quick", seed=1, out=None, *, backend="pipeline", resume=false, pipelines=None, map=None,
    start=None, goals=Vec::new(), variants=Vec::new(), sets=Vec::new(), shard=None, quiet=false
))]
#[allow(clippy::too_many_arguments)]
fn experiment(
    py: Python<'_>,
    which: &str,
    scale: &str,
    seed: u64,
    out: Option<PathBuf>,
    backend: &str,
    resume: bool,
    pipelines: Option<usize>,
    map: Option<String>,
    start: Option<String>,
    goals: Vec<String>,
    variants: Vec<String>,
    sets: Vec<String>,
    shard: Option<String>,
    quiet: bool,
) -> PyResult<PathBuf> {
    let mut r = ExperimentRequest::new(choice("the experiment", which)?, choice("scale", scale)?, seed);
    let s = &mut r.settings;
    if let Some(out) = out {
        s.out = out;
    }
    if let Some(p) = pipelines {
        if !(1..=MAX_PIPELINES).contains(&p) {
            return Err(SodaError::new_err(format!("pipelines {p}: fix: 1 to {MAX_PIPELINES}")));
        }
        s.pipelines = p;
    }
    s.backend = choice("backend", backend)?;
    s.resume = resume;
    s.shard = shard.map(|k| parsed("shard", &k, shard::parse_shard)).transpose()?;
    s.progress = !quiet;
    s.sets = sets;
    r.map = map;
    r.place.start = start.map(|t| parsed("start", &t, soda_sim::map::parse_start)).transpose()?;
    r.place.goals = goals.iter().map(|g| parsed("goal", g, soda_sim::map::parse_goal)).collect::<PyResult<_>>()?;
    r.variants = variants.iter().map(|v| choice("variant", v)).collect::<PyResult<_>>()?;
    py.detach(|| r.run().map(drop).map_err(|e| soda_shared::error::one_line(&e))).map_err(SodaError::new_err)?;
    Ok(r.settings.out)
}

/// The Rust in-process runner on the bench's run (`soda bench`): `slots` primitive-action
/// navigation agents over the network `model` in the T-maze, one pipeline (one thread),
/// `ticks` steps each. Returns (trial-steps, seconds).
#[pyfunction]
fn bench_in_process(py: Python<'_>, slots: u64, ticks: u64, model: &str, dir: &str) -> PyResult<(u64, f64)> {
    let primitive = [soda_shared::NavAgent::Primitive];
    let spec = soda_pipeline::bench::spec(Path::new(dir), "tmaze", Path::new(model), slots, 1, ticks, &primitive)
        .map_err(|e| SodaError::new_err(soda_shared::error::one_line(&e)))?;
    let (steps, t, _) = py
        .detach(|| soda_pipeline::bench::in_process(&spec).map_err(|e| soda_shared::error::one_line(&e)))
        .map_err(SodaError::new_err)?;
    Ok((steps, t.as_secs_f64()))
}

/// The pipeline's workers' names (their logs are `logs/p<P>-<name>.log`).
#[pyfunction]
fn worker_names() -> Vec<&'static str> {
    worker::Role::ALL.iter().map(|r| r.name()).collect()
}

/// Has this process's pipelines start their workers as `python -m soda_rs._worker ROLE …`
/// (`python` the interpreter given), so the package needs no other executable.
#[pyfunction]
fn use_python_workers(python: std::path::PathBuf) {
    worker::set_worker_command(worker::WorkerCommand {
        program: python,
        args: vec!["-m".into(), "soda_rs._worker".into()],
    });
}

/// One worker process of a pipeline (`soda worker`'s entry point): `args` are `ROLE --spec
/// FILE --pipeline P`. Returns the exit code. The GIL is released while it runs.
#[pyfunction]
fn worker_main(py: Python<'_>, args: Vec<String>) -> u8 {
    py.detach(|| worker::main_from(args.into_iter().map(Into::into)))
}

/// The built-in map names.
#[pyfunction]
fn builtin_maps() -> Vec<&'static str> {
    soda_sim::map::BUILTIN_NAMES.to_vec()
}

/// The folder of this crate's sources when it was built (the checkout's `launch/python`).
#[pyfunction]
fn source_dir() -> &'static str {
    env!("CARGO_MANIFEST_DIR")
}

/// An experiment folder's `episodes.csv` (or that file itself) as a dict of numpy arrays,
/// one per column: numbers as int64 / float64 / float32, labels as str.
#[pyfunction]
fn load_episodes<'py>(py: Python<'py>, folder: &str) -> PyResult<Bound<'py, PyDict>> {
    let p = Path::new(folder);
    let path = if p.is_dir() { p.join("episodes.csv") } else { p.to_owned() };
    if !path.is_file() {
        return Err(SodaError::new_err(format!(
            "{}: no such file; fix: give an experiment folder (soda experiment --out DIR) or its episodes.csv",
            path.display()
        )));
    }
    let rows: Vec<ExpRow> = read_rows(&path).map_err(soda_err)?;
    let d = PyDict::new(py);
    let h = ExpRow::HEADER;
    let strs = |f: fn(&ExpRow) -> String| -> PyResult<Bound<'py, PyAny>> {
        let list = PyList::new(py, rows.iter().map(f))?;
        py.import("numpy")?.call_method1("array", (list, "U"))
    };
    d.set_item(h[0], strs(|r| r.experiment.clone())?)?;
    d.set_item(h[1], strs(|r| r.agent.clone())?)?;
    d.set_item(h[2], strs(|r| r.condition.clone())?)?;
    let ints = |f: fn(&ExpRow) -> i64| rows.iter().map(f).collect::<Vec<i64>>().into_pyarray(py);
    d.set_item(h[3], ints(|r| i64::from(r.gng)))?;
    d.set_item(h[4], ints(|r| i64::from(r.trial)))?;
    d.set_item(h[5], ints(|r| r.trial_id as i64))?;
    d.set_item(h[6], ints(|r| i64::from(r.episode)))?;
    d.set_item(h[7], ints(|r| r.steps as i64))?;
    d.set_item(h[8], ints(|r| r.decisions as i64))?;
    d.set_item(h[9], rows.iter().map(|r| r.ret).collect::<Vec<f64>>().into_pyarray(py))?;
    d.set_item(
        h[10],
        strs(|r| match r.outcome {
            o if o == soda_shared::msg::Outcome::Goal as u8 => "goal".into(),
            o if o == soda_shared::msg::Outcome::Timeout as u8 => "timeout".into(),
            o => o.to_string(),
        })?,
    )?;
    let f32s = |f: fn(&ExpRow) -> f32| rows.iter().map(f).collect::<Vec<f32>>().into_pyarray(py);
    d.set_item(h[11], f32s(|r| r.end_pose[0]))?;
    d.set_item(h[12], f32s(|r| r.end_pose[1]))?;
    d.set_item(h[13], f32s(|r| r.end_pose[2]))?;
    d.set_item(h[14], f32s(|r| r.max_feature))?;
    Ok(d)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SodaError", m.py().get_type::<SodaError>())?;
    m.add_class::<nav::NavCore>()?;
    m.add_class::<options::OptionsCore>()?;
    m.add_class::<gng::GngCore>()?;
    m.add_function(wrap_pyfunction!(nav::simulate_scans, m)?)?;
    m.add_function(wrap_pyfunction!(experiment, m)?)?;
    m.add_function(wrap_pyfunction!(load_episodes, m)?)?;
    m.add_function(wrap_pyfunction!(worker_names, m)?)?;
    m.add_function(wrap_pyfunction!(use_python_workers, m)?)?;
    m.add_function(wrap_pyfunction!(worker_main, m)?)?;
    m.add_function(wrap_pyfunction!(bench_in_process, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_maps, m)?)?;
    m.add_function(wrap_pyfunction!(source_dir, m)?)?;
    m.add("MAX_TOP_N", soda_shared::msg::MAX_TOP_N)?;
    m.add("BEAMS", soda_shared::msg::BEAMS)?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
