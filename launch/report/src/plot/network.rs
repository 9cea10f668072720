//! A two-dimensional network over its data: units, edges and the input points (`soda gng show
//! --svg`), for holding our GNG against other implementations on 2-D test sets.

use plotters::prelude::*;
use std::path::Path;

/// A 2-D network: unit positions, edges between them (unit indices), the data it learned.
#[derive(Debug, Clone)]
pub struct Network2d {
    pub title: String,
    pub units: Vec<(f64, f64)>,
    pub edges: Vec<(usize, usize)>,
    pub data: Vec<(f64, f64)>,
}

/// What went wrong drawing a [`Network2d`].
#[derive(Debug, thiserror::Error)]
pub enum NetworkPlotError {
    #[error("{path}: nothing to draw (no units and no data)")]
    Empty { path: std::path::PathBuf },
    #[error("cannot draw {path}: {message}")]
    Draw { path: std::path::PathBuf, message: String },
}

/// Writes `net` as an 800 × 800 SVG at `path`: data grey, edges blue, units red.
pub fn network_svg(path: &Path, net: &Network2d) -> Result<(), NetworkPlotError> {
    let all = || net.units.iter().chain(&net.data);
    if all().next().is_none() {
        return Err(NetworkPlotError::Empty { path: path.to_owned() });
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in all() {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let pad = 0.05 * (x1 - x0).max(y1 - y0).max(1e-9);
    let draw = || -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let root = SVGBackend::new(path, (800, 800)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&net.title, (super::FONT, 18))
            .margin(16)
            .x_label_area_size(32)
            .y_label_area_size(48)
            .build_cartesian_2d((x0 - pad)..(x1 + pad), (y0 - pad)..(y1 + pad))?;
        chart.configure_mesh().disable_mesh().draw()?;
        chart.draw_series(net.data.iter().map(|&p| Circle::new(p, 1, RGBColor(170, 170, 170).filled())))?;
        chart.draw_series(
            net.edges.iter().map(|&(i, j)| PathElement::new(vec![net.units[i], net.units[j]], BLUE.stroke_width(1))),
        )?;
        chart.draw_series(net.units.iter().map(|&u| Circle::new(u, 3, RED.filled())))?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| NetworkPlotError::Draw { path: path.to_owned(), message: e.to_string() })
}
