//! `soda_rs._native`: the Rust half of the `soda_rs` Python package (`launch/python/python/soda_rs`).
//!
//! - [`nav::NavCore`]: `N` robots of the navigation task stepped in Rust with the GIL released,
//!   numpy arrays out; the Gymnasium environments wrap it.
//! - [`gng::GngCore`]: the Growing Neural Gas with `soda gng fit`'s parameters and model file.
//! - `experiment`: `soda experiment` itself, its flags parsed by the CLI's own parser; its
//!   pipeline's workers are this interpreter running `soda_rs._worker` (`worker_main`).
//! - `load_episodes`: an experiment's `episodes.csv`, as numpy columns.
//!
//! Errors become `soda_rs.SodaError` with the CLI's one-line message.

pub mod gng;
pub mod nav;

use clap::{Args as _, FromArgMatches as _};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use soda_experiments::experiment::rows::ExpRow;
use soda_launch::cmd;
use soda_runner::results::{Row, read_rows};
use std::path::Path;

pyo3::create_exception!(
    soda_rs,
    SodaError,
    pyo3::exceptions::PyException,
    "An error of SODA-rs, with the CLI's message."
);

/// The CLI's one-line form of an error (its causes after colons).
pub(crate) fn one_line(e: anyhow::Error) -> anyhow::Error {
    cmd::output::one_line(e)
}

/// An error as `soda` prints it (without its `error: `), as a Python exception.
pub(crate) fn soda_err(e: anyhow::Error) -> PyErr {
    SodaError::new_err(one_line(e).to_string())
}

/// Runs `soda experiment ARGS...` in this process: `args` are the CLI's (e.g. `["tmaze",
/// "--scale", "quick", "--out", "out/tmaze"]`), parsed by its own parser. The GIL is released
/// while it runs; the progress bar goes to stderr as the CLI's does.
#[pyfunction]
fn experiment(py: Python<'_>, args: Vec<String>) -> PyResult<()> {
    let command = cmd::experiment::Args::augment_args(clap::Command::new("soda experiment").no_binary_name(true));
    let matches = command.try_get_matches_from(&args).map_err(clap_err)?;
    let parsed = cmd::experiment::Args::from_arg_matches(&matches).map_err(clap_err)?;
    py.detach(|| cmd::experiment::run(parsed)).map_err(soda_err)
}

/// A flag error as clap words it, without its `error: ` and `--help` lines.
fn clap_err(e: clap::Error) -> PyErr {
    let text = e.render().to_string();
    let text = text.trim_start_matches("error: ");
    let text = text.split("\n\nFor more information").next().unwrap_or(text);
    SodaError::new_err(text.trim_end().to_owned())
}

/// The Rust in-process runner on the bench's run (`soda bench`): `slots` primitive-action
/// navigation agents over the network `model` in the T-maze, one pipeline (one thread),
/// `ticks` steps each. Returns (trial-steps, seconds).
#[pyfunction]
fn bench_in_process(py: Python<'_>, slots: u64, ticks: u64, model: &str, dir: &str) -> PyResult<(u64, f64)> {
    let primitive = [soda_shared::NavAgent::Primitive];
    let spec = soda_pipeline::bench::spec(Path::new(dir), "tmaze", Path::new(model), slots, 1, ticks, &primitive)
        .map_err(soda_err)?;
    let (steps, t, _) = py.detach(|| soda_pipeline::bench::in_process(&spec)).map_err(soda_err)?;
    Ok((steps, t.as_secs_f64()))
}

/// The pipeline's workers' names (their logs are `logs/p<P>-<name>.log`).
#[pyfunction]
fn worker_names() -> Vec<&'static str> {
    soda_launch::worker::Role::ALL.iter().map(|r| r.name()).collect()
}

/// Has this process's pipelines start their workers as `python -m soda_rs._worker ROLE …`
/// (`python` the interpreter given), so the package needs no other executable.
#[pyfunction]
fn use_python_workers(python: std::path::PathBuf) {
    soda_launch::worker::set_worker_command(soda_launch::worker::WorkerCommand {
        program: python,
        args: vec!["-m".into(), "soda_rs._worker".into()],
    });
}

/// One worker process of a pipeline (`soda worker`'s entry point): `args` are `ROLE --spec
/// FILE --pipeline P`. Returns the exit code. The GIL is released while it runs.
#[pyfunction]
fn worker_main(py: Python<'_>, args: Vec<String>) -> u8 {
    py.detach(|| soda_launch::worker::main_from(args.into_iter().map(Into::into)))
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
    let rows: Vec<ExpRow> = read_rows(&path).map_err(|e| soda_err(e.into()))?;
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
