//! The navigation task of §4.4 for Python: `N` robots, each in its own one-slot [`World`]
//! (so robot `i` repeats a single environment reset with seed `s + i`, as
//! `gymnasium.vector` seeds its sub-environments), stepped together in Rust.
//!
//! A step drives every robot by one primitive action of `A⁰` and rewards it by the
//! navigation agents' own rule ([`nav_reward`]): the episode is terminated in a goal region
//! and truncated after `timeout` steps. With `autoreset`, a robot whose episode ended is put
//! back at the start by its next step, whose action is ignored (gymnasium's next-step mode).

use crate::{SodaError, soda_err};
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use soda_agent::actions::{A0, MotorBasis};
use soda_agent::nav_reward;
use soda_perception::{FeatureMap, PerceptionSlot, load_model_expecting};
use soda_shared::config::{NavConfig, SimConfig};
use soda_shared::msg::{BEAMS, FeatureFrame, MAX_TOP_N, MotorCommand, ResetKind, ScanFrame};
use soda_sim::{Map, World};
use std::path::Path;
use std::sync::Arc;

/// One robot: its world, its last frames and its episode's steps.
#[derive(Clone)]
struct Robot {
    world: Option<World>,
    scan: [ScanFrame; 1],
    frame: FeatureFrame,
    episode: u32,
    steps: u64,
    /// The episode ended on the last step; the next step resets (autoreset only).
    ended: bool,
}

/// The numbers of one step or reset, per robot, written in place.
#[derive(Clone)]
struct Out {
    ranges: Vec<f32>,
    stall: Vec<i64>,
    compass: Vec<i64>,
    tile: Vec<i64>,
    activations: Vec<f32>,
    winner: Vec<i64>,
    top_n: Vec<i64>,
    reward: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    pose: Vec<f64>,
    steps: Vec<i64>,
}

/// `N` robots in one map: the core of `soda_rs.NavEnv` (N = 1) and `soda_rs.NavVecEnv`.
#[pyclass(module = "soda_rs._native")]
#[derive(Clone)]
pub struct NavCore {
    map: Arc<Map>,
    sim: SimConfig,
    nav: NavConfig,
    basis: MotorBasis,
    perception: Option<PerceptionSlot>,
    units: usize,
    top_n: usize,
    tiles: Option<(u16, u16)>,
    autoreset: bool,
    robots: Vec<Robot>,
    out: Out,
}

impl NavCore {
    fn frame_of(&mut self, i: usize) {
        let r = &mut self.robots[i];
        match &mut self.perception {
            Some(p) => p.process(&r.scan[0], &mut r.frame),
            None => {
                let s = &r.scan[0];
                let f = &mut r.frame;
                (f.stall, f.compass, f.in_goal, f.tile) = (s.stall, s.compass, s.in_goal, s.tile);
            }
        }
    }

    /// Copies robot `i`'s observation into the output rows.
    fn write(&mut self, i: usize) {
        let r = &self.robots[i];
        let (s, f, o) = (&r.scan[0], &r.frame, &mut self.out);
        o.ranges[i * BEAMS..(i + 1) * BEAMS].copy_from_slice(&s.ranges);
        o.stall[i] = i64::from(s.stall);
        o.compass[i] = i64::from(s.compass);
        o.tile[2 * i] = i64::from(s.tile.x);
        o.tile[2 * i + 1] = i64::from(s.tile.y);
        if self.units > 0 {
            o.activations[i * self.units..(i + 1) * self.units].copy_from_slice(&f.activations[..self.units]);
            o.winner[i] = i64::from(f.winner);
            for k in 0..self.top_n {
                o.top_n[i * self.top_n + k] = i64::from(f.top_n[k]);
            }
        }
        let world = r.world.as_ref().expect("written after a reset");
        let p = world.pose(0);
        o.pose[3 * i..3 * i + 3].copy_from_slice(&[p.x, p.y, p.theta]);
        o.steps[i] = r.steps as i64;
    }

    /// Robot `i` back at the start: a new world for a seed, else a reset command in its world.
    fn reset_one(&mut self, i: usize, seed: Option<u64>) -> Result<(), String> {
        let r = &mut self.robots[i];
        match (seed, r.world.as_mut()) {
            (Some(seed), _) => {
                let mut w = World::new(self.map.clone(), &self.sim, 0, seed, &[0]).map_err(|e| e.to_string())?;
                w.observe(&mut r.scan);
                r.world = Some(w);
                r.episode = 0;
            }
            (None, Some(w)) => {
                r.episode += 1;
                let c = MotorCommand { reset: ResetKind::Start as u8, episode: r.episode, ..MotorCommand::default() };
                w.try_step(&[c], &mut r.scan).map_err(|e| e.to_string())?;
            }
            (None, None) => return Err(format!("robot {i} has never been reset with a seed; fix: reset(seed=...)")),
        }
        r.steps = 0;
        r.ended = false;
        self.frame_of(i);
        self.write(i);
        let o = &mut self.out;
        (o.reward[i], o.terminated[i], o.truncated[i]) = (0.0, false, false);
        Ok(())
    }

    /// One primitive step of robot `i` (or its reset, if its episode ended and autoreset is on).
    fn step_one(&mut self, i: usize, action: usize) -> Result<(), String> {
        if self.autoreset && self.robots[i].ended {
            return self.reset_one(i, None);
        }
        let r = &mut self.robots[i];
        let Some(w) = r.world.as_mut() else {
            return Err(format!("robot {i} has never been reset; fix: call reset(seed=...) before step"));
        };
        let (v, omega) = self.basis.command(A0[action]);
        let c = MotorCommand { v, omega, episode: r.episode, ..MotorCommand::default() };
        w.try_step(&[c], &mut r.scan).map_err(|e| e.to_string())?;
        r.steps += 1;
        self.frame_of(i);
        let r = &mut self.robots[i];
        let reward = nav_reward(&r.frame, &self.nav);
        let terminated = r.frame.in_goal != 0;
        let truncated = !terminated && r.steps >= self.nav.timeout;
        r.ended = terminated || truncated;
        self.write(i);
        let o = &mut self.out;
        (o.reward[i], o.terminated[i], o.truncated[i]) = (reward, terminated, truncated);
        Ok(())
    }

    fn observation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let n = self.robots.len();
        let o = &self.out;
        let d = PyDict::new(py);
        let shape = |rows: usize, cols: usize| (rows, cols);
        d.set_item(
            "ranges",
            Array2::from_shape_vec(shape(n, BEAMS), o.ranges.clone()).expect("shape").into_pyarray(py),
        )?;
        d.set_item("stall", o.stall.clone().into_pyarray(py))?;
        d.set_item("compass", o.compass.clone().into_pyarray(py))?;
        if self.tiles.is_some() {
            d.set_item("tile", Array2::from_shape_vec(shape(n, 2), o.tile.clone()).expect("shape").into_pyarray(py))?;
        }
        if self.units > 0 {
            let a = Array2::from_shape_vec(shape(n, self.units), o.activations.clone()).expect("shape");
            d.set_item("activations", a.into_pyarray(py))?;
            d.set_item("winner", o.winner.clone().into_pyarray(py))?;
            let t = Array2::from_shape_vec(shape(n, self.top_n), o.top_n.clone()).expect("shape");
            d.set_item("top_n", t.into_pyarray(py))?;
        }
        Ok(d)
    }

    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let n = self.robots.len();
        let d = PyDict::new(py);
        d.set_item("pose", Array2::from_shape_vec((n, 3), self.out.pose.clone()).expect("shape").into_pyarray(py))?;
        d.set_item("steps", self.out.steps.clone().into_pyarray(py))?;
        Ok(d)
    }
}

/// Why pickling a soda_rs environment is refused, and the fix.
pub(crate) const NO_PICKLE: &str = "a soda_rs environment cannot be pickled: its worlds live in Rust; fix: make a new one with the same arguments and reset(seed=...), or copy.deepcopy it within this process";

fn err(msg: String) -> PyErr {
    SodaError::new_err(msg)
}

/// The features of the GNG model file `path` (`gng=`), refused unless trained (2 units or more).
pub(crate) fn network(path: &str) -> Result<FeatureMap, String> {
    let g = load_model_expecting(Path::new(path), BEAMS).map_err(|e| soda_shared::error::one_line(&e))?;
    if g.units() < 2 {
        return Err(format!("{path}: the network has {} units; fix: a trained network", g.units()));
    }
    Ok(FeatureMap::from_gng(&g))
}

#[pymethods]
impl NavCore {
    /// A copy that goes on exactly as this one would: the worlds with their random streams,
    /// the network, the episodes' counts.
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Refused: the worlds' state (robots, random streams, the laser's caches) lives in Rust
    /// and has no stable serial form.
    fn __reduce__(&self) -> PyResult<()> {
        Err(pyo3::exceptions::PyTypeError::new_err(NO_PICKLE))
    }

    /// `map`: a built-in name or a map file; `gng`: a model file (`soda gng fit`, `soda babble`);
    /// `sim_config`: a TOML file as `soda config defaults sim` prints.
    #[new]
    #[pyo3(signature = (map, num_envs=1, gng=None, timeout=None, top_n=None, sim_config=None, autoreset=false))]
    fn new(
        map: &str,
        num_envs: usize,
        gng: Option<&str>,
        timeout: Option<i64>,
        top_n: Option<i64>,
        sim_config: Option<&str>,
        autoreset: bool,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(err("num_envs 0: fix: at least 1 robot".into()));
        }
        let map = Map::open(map).map_err(soda_err)?;
        let sim: SimConfig = soda_shared::config::load_or_default(sim_config.map(Path::new)).map_err(soda_err)?;
        let mut nav = NavConfig::default();
        if let Some(t) = timeout {
            if t < 1 {
                return Err(err(format!("timeout {t}: fix: at least 1 step")));
            }
            nav.timeout = t as u64;
        }
        let (perception, units) = match gng {
            Some(p) => {
                let features = network(p).map_err(err)?;
                let units = features.units();
                (Some(PerceptionSlot::serve(features)), units)
            }
            None => (None, 0),
        };
        // As the CLI's counts: one out of range is refused, never clamped or ignored.
        let top_n = match top_n {
            Some(t) if units == 0 => {
                return Err(err(format!("top_n {t} without a network: fix: pass gng=MODEL, or leave top_n out")));
            }
            Some(t) if !(1..=MAX_TOP_N.min(units) as i64).contains(&t) => {
                return Err(err(format!(
                    "top_n {t}: fix: 1 to {} (the network's units, at most {MAX_TOP_N})",
                    MAX_TOP_N.min(units)
                )));
            }
            Some(t) => t as usize,
            None => MAX_TOP_N.min(units),
        };
        let tiles = soda_env::tile_grid(&map, &sim);
        let robots = (0..num_envs)
            .map(|_| Robot {
                world: None,
                scan: [ScanFrame::default()],
                frame: FeatureFrame::default(),
                episode: 0,
                steps: 0,
                ended: false,
            })
            .collect();
        let n = num_envs;
        let out = Out {
            ranges: vec![0.0; n * BEAMS],
            stall: vec![0; n],
            compass: vec![0; n],
            tile: vec![0; 2 * n],
            activations: vec![0.0; n * units],
            winner: vec![0; n],
            top_n: vec![0; n * top_n],
            reward: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            pose: vec![0.0; 3 * n],
            steps: vec![0; n],
        };
        Ok(Self {
            basis: MotorBasis::from_sim(&sim),
            map: Arc::new(map),
            sim,
            nav,
            perception,
            units,
            top_n,
            tiles,
            autoreset,
            robots,
            out,
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.robots.len()
    }
    /// Network units (0 without a model).
    #[getter]
    fn units(&self) -> usize {
        self.units
    }
    #[getter]
    fn top_n(&self) -> usize {
        self.top_n
    }
    /// Tiles along x and y, or None where the map has no tiles.
    #[getter]
    fn tiles(&self) -> Option<(u16, u16)> {
        self.tiles
    }
    #[getter]
    fn max_range(&self) -> f64 {
        self.sim.laser.max_range
    }
    #[getter]
    fn timeout(&self) -> u64 {
        self.nav.timeout
    }
    #[getter]
    fn map_name(&self) -> String {
        self.map.name.clone()
    }
    /// (min_x, min_y, max_x, max_y) in metres.
    #[getter]
    fn bounds(&self) -> (f64, f64, f64, f64) {
        self.map.bounds()
    }
    /// The rewards of a step, a stall and the goal.
    #[getter]
    fn rewards(&self) -> (f64, f64, f64) {
        (self.nav.reward_step, self.nav.reward_stall, self.nav.reward_goal)
    }

    /// Resets the robots whose `mask` entry is true (all if no mask): a new world for each
    /// given seed, else the robot back at the start in its own world. Returns (obs, info).
    #[pyo3(signature = (seeds, mask=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
        mask: Option<Vec<bool>>,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
        let n = self.robots.len();
        if seeds.len() != n || mask.as_ref().is_some_and(|m| m.len() != n) {
            return Err(err(format!("reset: {} seeds for {n} robots; fix: one seed (or None) per robot", seeds.len())));
        }
        py.detach(|| -> Result<(), String> {
            for (i, seed) in seeds.iter().enumerate() {
                if mask.as_ref().is_none_or(|m| m[i]) {
                    self.reset_one(i, *seed)?;
                }
            }
            Ok(())
        })
        .map_err(err)?;
        Ok((self.observation(py)?, self.info(py)?))
    }

    /// One primitive action per robot (0 forward, 1 backward, 2 left, 3 right). Returns
    /// (obs, reward, terminated, truncated, info), every entry an array over the robots.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyDict>)>
    {
        let n = self.robots.len();
        let actions = actions.as_array();
        if actions.len() != n {
            return Err(err(format!("step: {} actions for {n} robots; fix: one action per robot", actions.len())));
        }
        if let Some((i, a)) = actions.iter().enumerate().find(|(_, a)| !(0..4).contains(*a)) {
            return Err(err(format!(
                "step: action {a} for robot {i}; fix: 0 (forward), 1 (backward), 2 (left) or 3 (right)"
            )));
        }
        let actions: Vec<usize> = actions.iter().map(|&a| a as usize).collect();
        py.detach(|| -> Result<(), String> {
            for (i, &a) in actions.iter().enumerate() {
                self.step_one(i, a)?;
            }
            Ok(())
        })
        .map_err(err)?;
        let o = &self.out;
        let reward = Array1::from(o.reward.clone()).into_pyarray(py).into_any();
        let terminated = Array1::from(o.terminated.clone()).into_pyarray(py).into_any();
        let truncated = Array1::from(o.truncated.clone()).into_pyarray(py).into_any();
        Ok((self.observation(py)?, reward, terminated, truncated, self.info(py)?))
    }
}

/// The Rust simulator alone, for checking the environment: a one-slot [`World`] with run seed
/// `seed`, driven by `actions` (indices into `A⁰`); returns the `len + 1` scans.
#[pyfunction]
pub fn simulate_scans<'py>(
    py: Python<'py>,
    map: &str,
    seed: u64,
    actions: Vec<usize>,
) -> PyResult<Bound<'py, numpy::PyArray2<f32>>> {
    let map = Map::open(map).map_err(soda_err)?;
    let sim = SimConfig::default();
    let basis = MotorBasis::from_sim(&sim);
    let mut world = World::new(Arc::new(map), &sim, 0, seed, &[0]).map_err(|e| err(e.to_string()))?;
    let mut scan = [ScanFrame::default()];
    let mut rows = Vec::with_capacity((actions.len() + 1) * BEAMS);
    world.observe(&mut scan);
    rows.extend_from_slice(&scan[0].ranges);
    for &a in &actions {
        let Some(&action) = A0.get(a) else {
            return Err(err(format!("action {a}: fix: 0 to 3")));
        };
        let (v, omega) = basis.command(action);
        world.step(&[MotorCommand { v, omega, ..MotorCommand::default() }], &mut scan);
        rows.extend_from_slice(&scan[0].ranges);
    }
    Ok(Array2::from_shape_vec((actions.len() + 1, BEAMS), rows).expect("shape").into_pyarray(py))
}
