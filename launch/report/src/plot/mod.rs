//! The experiments' figures, each written as an SVG and a PNG side by side.
//!
//! - [`learning_curves`]: steps per episode, one line per agent with a ±1 s.e. band, linear or
//!   log y (Figs. 6, 9);
//! - [`bar_chart`]: grouped bars with ±1 s.e. error bars, one panel per measure (Figs. 3, 5);
//! - [`polar_prototypes`]: laser prototypes in polar form, robot at the origin facing up, the
//!   8 m semicircle of the laser's range (Fig. 2);
//! - [`map_overlay`]: end points and routes over a map's walls (Figs. 4, 7).
//!
//! A figure is described once by a [`Figure`] and drawn on any plotters backend, so the SVG
//! and the PNG are the same picture.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// What went wrong while writing a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("cannot create the folder of figure {path}: {source}")]
    Folder { path: PathBuf, source: std::io::Error },
    /// Drawing or encoding failed; `message` is the backend's reason (often a missing font:
    /// install DejaVu fonts, e.g. `apt-get install fonts-dejavu-core`).
    #[error("cannot draw figure {path}: {message}")]
    Draw { path: PathBuf, message: String },
    /// The figure was given nothing to show.
    #[error("figure {path}: {problem}")]
    NoData { path: PathBuf, problem: String },
}

/// The files a figure was written to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Written {
    pub svg: PathBuf,
    pub png: PathBuf,
}

/// A drawing error of any backend.
pub type DrawError = Box<dyn std::error::Error + Send + Sync>;

/// A picture that can be drawn on any backend.
pub trait Figure {
    /// Size in pixels (the SVG uses the same units).
    fn size(&self) -> (u32, u32);
    /// Checked before any file is created: `Err(problem)` if there is nothing to draw.
    fn check(&self) -> Result<(), String> {
        Ok(())
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static;
}

/// Writes `fig` to `stem.svg` and `stem.png` (the folder is created if needed).
pub(crate) fn write_figure(stem: &Path, fig: &impl Figure) -> Result<Written, PlotError> {
    fig.check().map_err(|problem| PlotError::NoData { path: stem.to_owned(), problem })?;
    if let Some(dir) = stem.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| PlotError::Folder { path: dir.to_owned(), source })?;
    }
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let size = fig.size();
    let draw_err = |path: &Path, e: DrawError| PlotError::Draw { path: path.to_owned(), message: e.to_string() };
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        fig.draw(&root).and_then(|()| root.present().map_err(Into::into)).map_err(|e| draw_err(&svg, e))?;
    }
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        fig.draw(&root).and_then(|()| root.present().map_err(Into::into)).map_err(|e| draw_err(&png, e))?;
    }
    Ok(Written { svg, png })
}

/// Series colours, chosen to stay distinguishable in print and for common colour blindness
/// (the first five of Tableau 10).
pub const PALETTE: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
];

/// The colour of series `i`.
pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

pub(crate) const FONT: &str = "sans-serif";

/// An axis label with no needless digits: `10000`, `2.5`, `0.05`.
pub fn tick(v: f64) -> String {
    if v == v.round() && v.abs() < 1e15 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    }
}
mod bars;
mod curves;
mod map;
mod network;
mod polar;
#[cfg(test)]
mod tests;

pub use bars::{BarChart, BarPanel, BarSeries, bar_chart};
pub use curves::{Curve, LearningCurves, learning_curves, log_ticks};
pub use map::{MapOverlay, MapPanel, PointSet, Route, map_overlay};
pub use network::{Network2d, NetworkPlotError, network_svg};
pub use polar::{PolarPrototypes, Prototype, beam_end, polar_prototypes};
