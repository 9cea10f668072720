//! The navigation task of §4.4 over high-level actions for Python: [`soda_env::OptionsEnv`]'s
//! `N` robots, each step one A¹ option (or macro pair, or primitive) per robot run to its end
//! in Rust with the GIL released, numpy arrays out. The core of `soda_rs.OptionsEnv`
//! (`N` = 1) and `soda_rs.OptionsVecEnv`.
//!
//! Bad arguments are `ValueError`s naming the argument and the fix; a step before any reset is
//! a `SodaError`, as in `NavCore`.

use crate::SodaError;
use crate::nav::{NO_PICKLE, network};
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use soda_env::{EnvConfig, EnvError, OptionLearning, OptionsEnv, apply_sets};
use soda_shared::NavAgent;
use soda_shared::config::{AgentConfig, SimConfig};
use soda_shared::error::one_line;
use soda_shared::msg::BEAMS;
use soda_sim::Map;
use std::path::Path;
use std::sync::Arc;

fn value_err(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// A refused call as Python sees it: a wrong argument is a `ValueError`, the rest `SodaError`.
fn env_err(e: EnvError) -> PyErr {
    match e {
        EnvError::NotReset { .. } | EnvError::Sim(_) => SodaError::new_err(one_line(&e)),
        _ => value_err(one_line(&e)),
    }
}

/// The names `options=` takes, and the high-level actions each gives.
const KINDS: [(&str, NavAgent); 3] =
    [("learned", NavAgent::Options), ("macros", NavAgent::Macros), ("primitive", NavAgent::Primitive)];

/// Every robot's numbers after a step or reset, written in place, then copied out to numpy.
#[derive(Clone)]
struct Out {
    winner: Vec<i64>,
    compass: Vec<i64>,
    stall: Vec<i64>,
    tile: Vec<i64>,
    activations: Vec<f32>,
    ranges: Vec<f32>,
    reward: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    steps: Vec<i64>,
    discounted: Vec<f64>,
    gamma_k: Vec<f64>,
    tf_steps: Vec<i64>,
    hc_steps: Vec<i64>,
    episode_steps: Vec<i64>,
    pose: Vec<f64>,
}

/// `N` robots of the navigation task stepped one high-level action at a time.
#[pyclass(module = "soda_rs._native")]
#[derive(Clone)]
pub struct OptionsCore {
    env: OptionsEnv,
    kind: &'static str,
    tiles: Option<(u16, u16)>,
    /// The observation carries the features and the laser ranges where the option ended.
    activations: bool,
    ranges: bool,
    out: Out,
}

impl OptionsCore {
    /// Copies robot `i`'s observation and outcome into the output rows.
    fn write(&mut self, i: usize) {
        let (units, o) = (self.env.units(), &mut self.out);
        let obs = self.env.observation(i);
        o.winner[i] = i64::from(obs.winner);
        o.compass[i] = i64::from(obs.compass);
        o.stall[i] = i64::from(obs.stall);
        let (tx, ty) = obs.tile.unwrap_or((0, 0));
        (o.tile[2 * i], o.tile[2 * i + 1]) = (i64::from(tx), i64::from(ty));
        if self.activations {
            o.activations[i * units..(i + 1) * units].copy_from_slice(obs.activations);
        }
        if self.ranges {
            o.ranges[i * BEAMS..(i + 1) * BEAMS].copy_from_slice(obs.ranges);
        }
        let s = self.env.outcome(i);
        (o.reward[i], o.terminated[i], o.truncated[i]) = (s.reward, s.terminated, s.truncated);
        (o.steps[i], o.discounted[i], o.gamma_k[i]) = (i64::from(s.steps), s.discounted, s.gamma_k);
        (o.tf_steps[i], o.hc_steps[i]) = (i64::from(s.tf_steps), i64::from(s.hc_steps));
        o.episode_steps[i] = self.env.episode(i).1 as i64;
        o.pose[3 * i..3 * i + 3].copy_from_slice(&self.env.pose(i).unwrap_or_default());
    }

    fn observation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (n, o) = (self.env.num_envs(), &self.out);
        let d = PyDict::new(py);
        d.set_item("winner", o.winner.clone().into_pyarray(py))?;
        d.set_item("compass", o.compass.clone().into_pyarray(py))?;
        d.set_item("stall", o.stall.clone().into_pyarray(py))?;
        if self.tiles.is_some() {
            d.set_item("tile", rows(py, &o.tile, n, 2)?)?;
        }
        if self.activations {
            d.set_item("activations", rows(py, &o.activations, n, self.env.units())?)?;
        }
        if self.ranges {
            d.set_item("ranges", rows(py, &o.ranges, n, BEAMS)?)?;
        }
        Ok(d)
    }

    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (n, o) = (self.env.num_envs(), &self.out);
        let d = PyDict::new(py);
        d.set_item("steps", o.steps.clone().into_pyarray(py))?;
        d.set_item("discounted", o.discounted.clone().into_pyarray(py))?;
        d.set_item("gamma_k", o.gamma_k.clone().into_pyarray(py))?;
        d.set_item("tf_steps", o.tf_steps.clone().into_pyarray(py))?;
        d.set_item("hc_steps", o.hc_steps.clone().into_pyarray(py))?;
        d.set_item("episode_steps", o.episode_steps.clone().into_pyarray(py))?;
        d.set_item("pose", rows(py, &o.pose, n, 3)?)?;
        Ok(d)
    }
}

/// `v` as an `n × cols` numpy array.
fn rows<'py, T: numpy::Element + Clone>(
    py: Python<'py>,
    v: &[T],
    n: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(Array2::from_shape_vec((n, cols), v.to_vec()).expect("shape").into_pyarray(py).into_any())
}

#[pymethods]
impl OptionsCore {
    /// A copy that goes on exactly as this one would: worlds, random streams, the options'
    /// tables and the episodes' counts.
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Refused: the worlds and the options' learners live in Rust with no stable serial form.
    fn __reduce__(&self) -> PyResult<()> {
        Err(PyTypeError::new_err(NO_PICKLE))
    }

    /// `map`: a built-in name or a map file; `gng`: a model file; `options`: `learned` (A¹),
    /// `macros` or `primitive`; `frozen`: the options do not learn; `sets`: `PATH=VALUE`
    /// overrides of `agent.…` and `sim.…`, applied after `sim_config` and `timeout`.
    #[new]
    #[pyo3(signature = (
        map, gng, num_envs=1, options="learned", frozen=false, autoreset=false, timeout=None,
        sim_config=None, sets=Vec::new(), activations=false, ranges=false, options_file=None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        map: &str,
        gng: &str,
        num_envs: usize,
        options: &str,
        frozen: bool,
        autoreset: bool,
        timeout: Option<i64>,
        sim_config: Option<&str>,
        sets: Vec<String>,
        activations: bool,
        ranges: bool,
        options_file: Option<&str>,
    ) -> PyResult<Self> {
        let Some(&(kind, agent_kind)) = KINDS.iter().find(|(name, _)| *name == options) else {
            return Err(value_err(format!(
                "options {options:?}: fix: \"learned\" (the A1 options), \"macros\" (the open-loop pairs) or \"primitive\""
            )));
        };
        let map = Map::open(map).map_err(|e| value_err(format!("map: {}", one_line(&e))))?;
        let features = network(gng).map_err(|e| match e.contains("fix:") {
            true => value_err(format!("gng: {e}")),
            false => {
                value_err(format!("gng: {e}; fix: a GNG model file (soda babble, soda gng fit, soda_rs.Gng.save)"))
            }
        })?;
        let sim: SimConfig = soda_shared::config::load_or_default(sim_config.map(Path::new))
            .map_err(|e| value_err(format!("sim_config: {}", one_line(&e))))?;
        let mut agent = AgentConfig::default();
        if let Some(t) = timeout {
            if t < 1 {
                return Err(value_err(format!("timeout {t}: fix: at least 1 step")));
            }
            agent.nav.timeout = t as u64;
        }
        let (agent, sim) = apply_sets(&agent, &sim, &sets).map_err(|e| value_err(format!("sets: {e}")))?;
        let learning = if frozen { OptionLearning::Frozen } else { OptionLearning::Learn };
        let options_file = options_file.map(std::path::PathBuf::from);
        let cfg = EnvConfig { options: agent_kind, learning, autoreset, agent, sim, options_file };
        let env = OptionsEnv::new(Arc::new(map), features, num_envs, cfg).map_err(env_err)?;
        let (n, units) = (num_envs, env.units());
        let out = Out {
            winner: vec![0; n],
            compass: vec![0; n],
            stall: vec![0; n],
            tile: vec![0; 2 * n],
            activations: vec![0.0; if activations { n * units } else { 0 }],
            ranges: vec![0.0; if ranges { n * BEAMS } else { 0 }],
            reward: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            steps: vec![0; n],
            discounted: vec![0.0; n],
            gamma_k: vec![1.0; n],
            tf_steps: vec![0; n],
            hc_steps: vec![0; n],
            episode_steps: vec![0; n],
            pose: vec![0.0; 3 * n],
        };
        Ok(Self { tiles: env.tiles(), env, kind, activations, ranges, out })
    }

    /// Saves robot `robot`'s learned options to `path`, for a later `options_file=`.
    fn save_options(&self, robot: usize, path: &str) -> PyResult<()> {
        if robot >= self.env.num_envs() {
            return Err(value_err(format!("robot {robot}: fix: one of 0 to {}", self.env.num_envs() - 1)));
        }
        self.env.save_options(robot, Path::new(path)).map_err(env_err)
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.env.num_envs()
    }
    /// The network's units.
    #[getter]
    fn units(&self) -> usize {
        self.env.units()
    }
    /// Tiles along x and y, or None where the map has no tiles.
    #[getter]
    fn tiles(&self) -> Option<(u16, u16)> {
        self.tiles
    }
    #[getter]
    fn max_range(&self) -> f64 {
        self.env.config().sim.laser.max_range
    }
    /// Primitive steps before an episode is truncated.
    #[getter]
    fn timeout(&self) -> u64 {
        self.env.config().agent.nav.timeout
    }
    /// γ per primitive step of `agent.nav.sarsa`, the discount of `discounted` and `gamma_k`.
    #[getter]
    fn gamma(&self) -> f64 {
        self.env.config().agent.nav.sarsa.gamma
    }
    /// `learned`, `macros` or `primitive`.
    #[getter]
    fn options(&self) -> &'static str {
        self.kind
    }
    #[getter]
    fn frozen(&self) -> bool {
        self.env.config().learning == OptionLearning::Frozen
    }
    #[getter]
    fn has_activations(&self) -> bool {
        self.activations
    }
    #[getter]
    fn has_ranges(&self) -> bool {
        self.ranges
    }
    #[getter]
    fn map_name(&self) -> String {
        self.env.map().name.clone()
    }
    /// The rewards of a step, a stall and the goal.
    #[getter]
    fn rewards(&self) -> (f64, f64, f64) {
        let nav = &self.env.config().agent.nav;
        (nav.reward_step, nav.reward_stall, nav.reward_goal)
    }

    /// Resets the robots whose `mask` entry is true (all if no mask): a new trial (world,
    /// random streams, untrained options) for each given seed, else the trial's next episode.
    /// Returns (obs, info).
    #[pyo3(signature = (seeds, mask=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
        mask: Option<Vec<bool>>,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
        let n = self.env.num_envs();
        if seeds.len() != n || mask.as_ref().is_some_and(|m| m.len() != n) {
            return Err(value_err(format!(
                "reset: {} seeds for {n} robots; fix: one seed (or None) per robot",
                seeds.len()
            )));
        }
        let chosen: Vec<usize> = (0..n).filter(|&i| mask.as_ref().is_none_or(|m| m[i])).collect();
        py.detach(|| chosen.iter().try_for_each(|&i| self.env.reset_robot(i, seeds[i]))).map_err(env_err)?;
        for i in chosen {
            self.write(i);
        }
        Ok((self.observation(py)?, self.info(py)?))
    }

    /// One high-level action per robot (0 forward, 1 backward, 2 left, 3 right), each run to
    /// its end. Returns (obs, reward, terminated, truncated, info), arrays over the robots.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: numpy::PyReadonlyArray1<'py, i64>,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyDict>)>
    {
        let actions = actions.as_array();
        if let Some((robot, a)) = actions.iter().enumerate().find(|(_, a)| **a < 0) {
            return Err(value_err(format!(
                "robot {robot}: action {a}; fix: 0 (forward), 1 (backward), 2 (left) or 3 (right)"
            )));
        }
        let actions: Vec<usize> = actions.iter().map(|&a| a as usize).collect();
        py.detach(|| self.env.step(&actions)).map_err(env_err)?;
        for i in 0..self.env.num_envs() {
            self.write(i);
        }
        let o = &self.out;
        let reward = o.reward.clone().into_pyarray(py).into_any();
        let terminated = o.terminated.clone().into_pyarray(py).into_any();
        let truncated = o.truncated.clone().into_pyarray(py).into_any();
        Ok((self.observation(py)?, reward, terminated, truncated, self.info(py)?))
    }
}
