//! `soda_rs.Gng`: the Growing Neural Gas of `soda-perception` on numpy arrays, with the
//! parameters, training order and model file of `soda gng fit`.

use crate::{SodaError, soda_err};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use soda_perception::{FeatureMap, Gng, epoch_order, load_model, read_csv, save_model, to_bytes};
use soda_shared::config::GngParams;
use soda_shared::msg::{FeatureFrame, MAX_TOP_N, NO_UNIT};
use soda_shared::seed::{self, Purpose};
use std::path::Path;

/// A GNG: its parameters, and its network once it has seen data.
#[pyclass(module = "soda_rs._native", name = "GngCore")]
pub struct GngCore {
    params: GngParams,
    gng: Option<Gng>,
}

fn err(msg: impl Into<String>) -> PyErr {
    SodaError::new_err(msg.into())
}

/// The features of many rows, row-major.
struct Frames {
    act: Vec<f32>,
    win: Vec<i64>,
    top: Vec<i64>,
    units: usize,
}

impl GngCore {
    fn net(&self) -> PyResult<&Gng> {
        self.gng.as_ref().ok_or_else(|| err("the GNG has no network yet; fix: fit or partial_fit it first"))
    }

    /// A network that gives features: at least two units.
    fn feature_map(&self, x: &PyReadonlyArray2<'_, f32>) -> PyResult<FeatureMap> {
        let g = self.net()?;
        check_width(x, g.dim())?;
        if g.units() < 2 {
            return Err(err(format!("the network has {} unit(s); fix: train it on at least two rows", g.units())));
        }
        Ok(FeatureMap::from_gng(g))
    }

    /// Features of every row, `n` Top-N units per row.
    fn frames(&self, x: &PyReadonlyArray2<'_, f32>, n: usize) -> PyResult<Frames> {
        let map = self.feature_map(x)?;
        let units = map.units();
        let x = x.as_array();
        let rows = x.nrows();
        let (mut act, mut win, mut top) =
            (Vec::with_capacity(rows * units), Vec::with_capacity(rows), Vec::with_capacity(rows * n));
        let mut f = FeatureFrame::default();
        let mut y = vec![0f32; map.dim()];
        for row in x.rows() {
            y.iter_mut().zip(row.iter()).for_each(|(a, b)| *a = *b);
            map.compute(&y, &mut f);
            act.extend_from_slice(&f.activations[..units]);
            win.push(i64::from(f.winner));
            top.extend(f.top_n[..n].iter().map(|&u| if u == NO_UNIT { -1 } else { i64::from(u) }));
        }
        Ok(Frames { act, win, top, units })
    }
}

fn check_width(x: &PyReadonlyArray2<'_, f32>, dim: usize) -> PyResult<()> {
    let cols = x.as_array().ncols();
    if cols != dim {
        return Err(err(format!(
            "an array of {cols} columns for a network of dimension {dim}; fix: rows of {dim} numbers"
        )));
    }
    Ok(())
}

/// Row-major copy of a 2-D array (any strides).
fn rows_of(x: &PyReadonlyArray2<'_, f32>) -> Vec<f32> {
    x.as_array().iter().copied().collect()
}

#[pymethods]
impl GngCore {
    /// `overrides`: `PATH=VALUE` strings as `soda gng fit --set` takes them.
    #[new]
    #[pyo3(signature = (preset="fritzke", overrides=Vec::new(), config=None))]
    fn new(preset: &str, overrides: Vec<String>, config: Option<&str>) -> PyResult<Self> {
        let params = GngParams::from_flags(preset, config.map(Path::new), &overrides).map_err(soda_err)?;
        Ok(Self { params, gng: None })
    }

    /// A saved model file.
    #[staticmethod]
    fn load(path: &str) -> PyResult<Self> {
        let g = load_model(Path::new(path)).map_err(soda_err)?;
        Ok(Self { params: g.params().clone(), gng: Some(g) })
    }

    /// Trains a fresh network on the rows of `x` as `soda gng fit` does: `epochs` passes, in
    /// row order, or shuffled with `seed` (stream `Gng` of trial 0).
    #[pyo3(signature = (x, epochs=1, shuffle=false, seed=1))]
    fn fit(
        &mut self,
        py: Python<'_>,
        x: PyReadonlyArray2<'_, f32>,
        epochs: usize,
        shuffle: bool,
        seed: u64,
    ) -> PyResult<()> {
        if epochs == 0 {
            return Err(err("epochs 0: fix: 1 or more passes"));
        }
        let dim = x.as_array().ncols();
        let rows = x.as_array().nrows();
        if rows == 0 {
            return Err(err("an array of no rows; fix: give it data"));
        }
        let data = rows_of(&x);
        let mut g = Gng::try_new(self.params.clone(), dim)
            .map_err(|i| err(format!("parameter `{}` {}; fix: {}", i.field, i.problem, i.fix)))?;
        py.detach(|| {
            let mut rng = shuffle.then(|| seed::stream(seed, 0, Purpose::Gng));
            let mut order = Vec::with_capacity(rows);
            for _ in 0..epochs {
                epoch_order(rows, rng.as_mut(), &mut order);
                for &r in &order {
                    g.train_one(&data[r * dim..(r + 1) * dim]);
                }
            }
        });
        self.gng = Some(g);
        Ok(())
    }

    /// Reads a CSV file as `soda gng fit --input` does (numbers, one vector a row).
    #[staticmethod]
    #[pyo3(signature = (path, header=false))]
    fn read_csv<'py>(py: Python<'py>, path: &str, header: bool) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let d = read_csv(Path::new(path), header).map_err(soda_err)?;
        let rows = d.rows();
        let data: Vec<f32> = (0..rows).flat_map(|r| d.row(r).to_vec()).collect();
        Ok(Array2::from_shape_vec((rows, d.dim), data).expect("shape").into_pyarray(py))
    }

    /// Goes on training the network (a fresh one first if there is none) on the rows of `x`,
    /// in order, one signal each.
    fn partial_fit(&mut self, py: Python<'_>, x: PyReadonlyArray2<'_, f32>) -> PyResult<()> {
        let dim = x.as_array().ncols();
        if self.gng.is_none() {
            let g = Gng::try_new(self.params.clone(), dim)
                .map_err(|i| err(format!("parameter `{}` {}; fix: {}", i.field, i.problem, i.fix)))?;
            self.gng = Some(g);
        }
        check_width(&x, self.net()?.dim())?;
        let data = rows_of(&x);
        let g = self.gng.as_mut().expect("made above");
        py.detach(|| data.chunks_exact(dim).for_each(|row| g.train_one(row)));
        Ok(())
    }

    /// `f_i(y)` of every row against every unit: (rows, units), float32.
    fn features<'py>(&self, py: Python<'py>, x: PyReadonlyArray2<'py, f32>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let Frames { act, units, .. } = self.frames(&x, 0)?;
        let rows = act.len() / units;
        Ok(Array2::from_shape_vec((rows, units), act).expect("shape").into_pyarray(py))
    }

    /// The nearest unit of every row: (rows,), int64.
    fn winner<'py>(&self, py: Python<'py>, x: PyReadonlyArray2<'py, f32>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let Frames { win, .. } = self.frames(&x, 0)?;
        Ok(win.into_pyarray(py))
    }

    /// The `n` largest features' units of every row, largest first: (rows, n), int64.
    #[pyo3(signature = (x, n=3))]
    fn top_n<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f32>,
        n: i64,
    ) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let units = self.net()?.units();
        if !(1..=MAX_TOP_N.min(units) as i64).contains(&n) {
            return Err(err(format!(
                "n {n}: fix: 1 to {} (the network's units, at most {MAX_TOP_N})",
                MAX_TOP_N.min(units)
            )));
        }
        let n = n as usize;
        let Frames { top, .. } = self.frames(&x, n)?;
        let rows = top.len() / n;
        Ok(Array2::from_shape_vec((rows, n), top).expect("shape").into_pyarray(py))
    }

    /// The mean squared distance of each row to its nearest unit.
    fn quantization_error(&self, x: PyReadonlyArray2<'_, f32>) -> PyResult<f64> {
        let g = self.net()?;
        check_width(&x, g.dim())?;
        g.quantization_error(&rows_of(&x)).ok_or_else(|| err("no rows, or no units"))
    }

    /// Writes the model file (the format of `soda gng fit --out`).
    fn save(&self, path: &str) -> PyResult<()> {
        save_model(Path::new(path), self.net()?).map_err(soda_err)
    }

    /// The bytes `save` writes.
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &to_bytes(self.net()?)))
    }

    /// The parameters as TOML (the format of `--gng-config`).
    fn params_toml(&self) -> PyResult<String> {
        toml_of(&self.params)
    }

    #[getter]
    fn fitted(&self) -> bool {
        self.gng.is_some()
    }
    #[getter]
    fn dim(&self) -> PyResult<usize> {
        Ok(self.net()?.dim())
    }
    #[getter]
    fn units(&self) -> PyResult<usize> {
        Ok(self.net()?.units())
    }
    #[getter]
    fn edges(&self) -> PyResult<usize> {
        Ok(self.net()?.edge_count())
    }
    #[getter]
    fn components(&self) -> PyResult<usize> {
        Ok(self.net()?.components())
    }
    #[getter]
    fn signals(&self) -> PyResult<u64> {
        Ok(self.net()?.signals())
    }
    /// σ, the features' width: `feature_width` × the mean edge length.
    #[getter]
    fn sigma(&self) -> PyResult<f64> {
        Ok(self.net()?.feature_sigma())
    }
    /// (units, dim), float32.
    #[getter]
    fn prototypes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let g = self.net()?;
        Ok(Array2::from_shape_vec((g.units(), g.dim()), g.prototypes().to_vec()).expect("shape").into_pyarray(py))
    }
    /// Edges as (i, j, age) rows.
    #[getter]
    fn edge_list<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let g = self.net()?;
        let e: Vec<i64> = g.edges().flat_map(|(i, j, a)| [i as i64, j as i64, i64::from(a)]).collect();
        let rows = e.len() / 3;
        Ok(Array2::from_shape_vec((rows, 3), e).expect("shape").into_pyarray(py))
    }
}

fn toml_of(p: &GngParams) -> PyResult<String> {
    toml::to_string(p).map_err(|e| err(e.to_string()))
}
