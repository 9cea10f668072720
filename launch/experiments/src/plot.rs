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

use crate::stats::{CurvePoint, Summary};
use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::style::text_anchor;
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
pub fn write_figure(stem: &Path, fig: &impl Figure) -> Result<Written, PlotError> {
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
pub const PALETTE: [RGBColor; 5] =
    [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44), RGBColor(214, 39, 40), RGBColor(148, 103, 189)];

/// The colour of series `i`.
pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

const FONT: &str = "sans-serif";

/// An axis label with no needless digits: `10000`, `2.5`, `0.05`.
pub fn tick(v: f64) -> String {
    if v == v.round() && v.abs() < 1e15 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    }
}

// ---------------------------------------------------------------------------------------------
// Learning curves
// ---------------------------------------------------------------------------------------------

/// One agent's learning curve.
#[derive(Debug, Clone)]
pub struct Curve {
    pub label: String,
    pub points: Vec<CurvePoint>,
}

/// Steps per episode against episode, one line per curve with a shaded ±1 s.e. band.
#[derive(Debug, Clone)]
pub struct LearningCurves {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// A log-scaled y axis, like Fig. 6 (values ≤ 0 are clipped to the smallest positive one).
    pub log_y: bool,
    pub curves: Vec<Curve>,
}

/// Writes a [`LearningCurves`] figure.
pub fn learning_curves(stem: &Path, fig: &LearningCurves) -> Result<Written, PlotError> {
    write_figure(stem, fig)
}

impl LearningCurves {
    fn x_range(&self) -> (f64, f64) {
        let hi = self.curves.iter().flat_map(|c| c.points.iter()).map(|p| (p.first + p.width) as f64).fold(1.0, f64::max);
        (0.0, hi)
    }
    /// Smallest and largest y of any band.
    fn y_extent(&self) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for p in self.curves.iter().flat_map(|c| c.points.iter()) {
            let (a, b) = p.summary.band();
            if a.is_finite() && b.is_finite() {
                lo = lo.min(if self.log_y && a <= 0.0 { p.summary.mean } else { a });
                hi = hi.max(b);
            }
        }
        (lo, hi)
    }
}

impl Figure for LearningCurves {
    fn size(&self) -> (u32, u32) {
        (900, 560)
    }
    fn check(&self) -> Result<(), String> {
        if self.curves.iter().all(|c| c.points.is_empty()) {
            return Err("no learning-curve points (no episode finished)".into());
        }
        Ok(())
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let (x0, x1) = self.x_range();
        let (lo, hi) = self.y_extent();
        let mut builder = ChartBuilder::on(root);
        builder.caption(&self.title, (FONT, 24)).margin(16).x_label_area_size(48).y_label_area_size(72);
        if self.log_y {
            let floor = if lo > 0.0 { lo } else { hi.max(1.0) * 1e-3 };
            // A little room either side; at least a factor of 4 so the axis has ticks.
            let y0 = floor / 1.25;
            let y1 = (hi * 1.25).max(y0 * 4.0);
            let chart = builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale())?;
            draw_curves(root, chart, self, y0, &log_ticks(y0, y1))
        } else {
            let span = (hi - lo.min(0.0)).max(1e-9);
            let chart = builder.build_cartesian_2d(x0..x1, lo.min(0.0)..hi + 0.05 * span)?;
            draw_curves(root, chart, self, f64::NEG_INFINITY, &[])
        }
    }
}

/// The 1-2-5 values of each decade within `[lo, hi]`: log-axis labels even when the range
/// spans less than a decade (plotters labels only the powers of ten).
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut out = Vec::new();
    if !(lo > 0.0 && hi > lo) {
        return out;
    }
    for k in lo.log10().floor() as i32..=hi.log10().ceil() as i32 {
        for m in [1.0, 2.0, 5.0] {
            let v = m * 10f64.powi(k);
            if v >= lo && v <= hi {
                out.push(v);
            }
        }
    }
    out
}

/// Draws the curves; `ticks`, if any, replace the y axis's own labels (log axes).
fn draw_curves<'a, DB, Y>(
    root: &DrawingArea<DB, Shift>,
    mut chart: ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
    fig: &LearningCurves,
    y_floor: f64,
    ticks: &[f64],
) -> Result<(), DrawError>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let own_labels = ticks.is_empty();
    chart
        .configure_mesh()
        .y_labels(if own_labels { 10 } else { 0 })
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .light_line_style(WHITE.mix(0.0))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| if own_labels { tick(*v) } else { String::new() })
        .draw()?;
    if !own_labels {
        let (x0, x1) = (chart.x_range().start, chart.x_range().end);
        chart.draw_series(ticks.iter().map(|&v| PathElement::new(vec![(x0, v), (x1, v)], BLACK.mix(0.15))))?;
        let base = root.get_base_pixel();
        let style = TextStyle::from((FONT, 16).into_font()).pos(text_anchor::Pos::new(text_anchor::HPos::Right, text_anchor::VPos::Center));
        for &v in ticks {
            let (px, py) = chart.backend_coord(&(x0, v));
            root.draw(&Text::new(tick(v), (px - base.0 - 8, py - base.1), style.clone()))?;
        }
    }
    for (i, c) in fig.curves.iter().enumerate() {
        let col = colour(i);
        let upper = c.points.iter().map(|p| (p.x(), p.summary.band().1.max(y_floor)));
        let lower = c.points.iter().rev().map(|p| (p.x(), p.summary.band().0.max(y_floor)));
        chart.draw_series(std::iter::once(Polygon::new(upper.chain(lower).collect::<Vec<_>>(), col.mix(0.25).filled())))?;
        chart
            .draw_series(LineSeries::new(c.points.iter().map(|p| (p.x(), p.summary.mean.max(y_floor))), col.stroke_width(2)))?
            .label(&c.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], col.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 16))
        .draw()?;
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Bar charts
// ---------------------------------------------------------------------------------------------

/// One series of bars (one agent): a value per category, or `None` where it has no data.
#[derive(Debug, Clone)]
pub struct BarSeries {
    pub label: String,
    pub values: Vec<Option<Summary>>,
}

/// One panel: categories along x (start places, features), a group of bars in each.
#[derive(Debug, Clone)]
pub struct BarPanel {
    pub title: String,
    pub y_label: String,
    pub categories: Vec<String>,
    pub series: Vec<BarSeries>,
}

/// Panels stacked top to bottom, bars with ±1 s.e. error bars.
#[derive(Debug, Clone)]
pub struct BarChart {
    pub title: String,
    pub panels: Vec<BarPanel>,
}

/// Writes a [`BarChart`].
pub fn bar_chart(stem: &Path, fig: &BarChart) -> Result<Written, PlotError> {
    write_figure(stem, fig)
}

impl Figure for BarChart {
    fn size(&self) -> (u32, u32) {
        (900, 60 + 380 * self.panels.len().max(1) as u32)
    }
    fn check(&self) -> Result<(), String> {
        if self.panels.is_empty() {
            return Err("no panels".into());
        }
        for p in &self.panels {
            if p.categories.is_empty() || p.series.is_empty() {
                return Err(format!("panel `{}` has no categories or no series", p.title));
            }
            if let Some(s) = p.series.iter().find(|s| s.values.len() != p.categories.len()) {
                return Err(format!(
                    "panel `{}`: series `{}` has {} values for {} categories",
                    p.title,
                    s.label,
                    s.values.len(),
                    p.categories.len()
                ));
            }
        }
        Ok(())
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let root = root.titled(&self.title, (FONT, 24))?;
        for (panel, area) in self.panels.iter().zip(root.split_evenly((self.panels.len(), 1))) {
            draw_bar_panel(&area, panel)?;
        }
        Ok(())
    }
}

fn draw_bar_panel<DB>(area: &DrawingArea<DB, Shift>, p: &BarPanel) -> Result<(), DrawError>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
{
    let top = p
        .series
        .iter()
        .flat_map(|s| s.values.iter().flatten())
        .map(|v| v.mean + v.se)
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    // Headroom above the tallest bar keeps the legend clear of the bars.
    let y1 = if top > 0.0 { top * (1.2 + 0.1 * p.series.len() as f64) } else { 1.0 };
    let ncat = p.categories.len();
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FONT, 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(72)
        .build_cartesian_2d(0.0..ncat as f64, 0.0..y1)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_desc(&p.y_label)
        .light_line_style(WHITE.mix(0.0))
        .y_label_formatter(&|v| tick(*v))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .draw()?;
    let nser = p.series.len();
    // A group fills 80 % of its category's width; its bars share that equally.
    let bar_w = 0.8 / nser as f64;
    for (si, s) in p.series.iter().enumerate() {
        let col = colour(si);
        let left = |ci: usize| ci as f64 + 0.1 + si as f64 * bar_w;
        let bars = s.values.iter().enumerate().filter_map(|(ci, v)| v.map(|v| (ci, v)));
        chart
            .draw_series(bars.clone().map(|(ci, v)| {
                Rectangle::new([(left(ci), 0.0), (left(ci) + bar_w * 0.92, v.mean.max(0.0))], col.mix(0.8).filled())
            }))?
            .label(&s.label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], col.filled()));
        chart.draw_series(bars.map(|(ci, v)| {
            let (lo, hi) = v.band();
            let x = left(ci) + bar_w * 0.46;
            let cap = bar_w * 0.15;
            PathElement::new(
                vec![(x - cap, lo.max(0.0)), (x + cap, lo.max(0.0)), (x, lo.max(0.0)), (x, hi), (x - cap, hi), (x + cap, hi)],
                BLACK.stroke_width(2),
            )
        }))?;
    }
    // Category names under their groups, in the label area the x axis would use.
    let base = area.get_base_pixel();
    let style = TextStyle::from((FONT, 16).into_font()).pos(text_anchor::Pos::new(text_anchor::HPos::Center, text_anchor::VPos::Top));
    for (ci, name) in p.categories.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(ci as f64 + 0.5, 0.0));
        area.draw(&Text::new(name.clone(), (px - base.0, py - base.1 + 8), style.clone()))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 15))
        .draw()?;
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Polar prototypes (Fig. 2)
// ---------------------------------------------------------------------------------------------

/// One laser prototype: ranges in metres, beam 0 at −90° (right) to the last at +90° (left).
#[derive(Debug, Clone)]
pub struct Prototype {
    pub label: String,
    pub ranges: Vec<f32>,
}

/// Prototypes side by side, each in polar form with the robot at the origin facing up.
#[derive(Debug, Clone)]
pub struct PolarPrototypes {
    pub title: String,
    /// Radius of the boundary semicircle, m (the laser's maximum range, 8 m).
    pub max_range: f64,
    /// The laser's field of view, degrees (180).
    pub fov_deg: f64,
    pub prototypes: Vec<Prototype>,
}

/// Writes a [`PolarPrototypes`] figure.
pub fn polar_prototypes(stem: &Path, fig: &PolarPrototypes) -> Result<Written, PlotError> {
    write_figure(stem, fig)
}

/// The end of beam `k` of `n` at range `r`, robot frame with x right and y forward.
///
/// Beam `k` points `a_k = −fov/2 + k·fov/(n−1)` counter-clockwise from forward, so its end is
/// `(−r sin a_k, r cos a_k)`: beam 0 points right (+x), the last beam left (−x).
pub fn beam_end(k: usize, n: usize, r: f64, fov_deg: f64) -> (f64, f64) {
    let step = if n > 1 { fov_deg / (n - 1) as f64 } else { 0.0 };
    let a = (-fov_deg / 2.0 + k as f64 * step).to_radians();
    (-r * a.sin(), r * a.cos())
}

impl Figure for PolarPrototypes {
    fn size(&self) -> (u32, u32) {
        let n = self.prototypes.len().max(1) as u32;
        (n * 420, 330)
    }
    fn check(&self) -> Result<(), String> {
        if self.prototypes.is_empty() {
            return Err("no prototypes".into());
        }
        if let Some(p) = self.prototypes.iter().find(|p| p.ranges.len() < 2) {
            return Err(format!("prototype `{}` has {} ranges: need at least 2", p.label, p.ranges.len()));
        }
        Ok(())
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let root = root.titled(&self.title, (FONT, 22))?;
        let r = self.max_range;
        for (i, (p, area)) in self.prototypes.iter().zip(root.split_evenly((1, self.prototypes.len()))).enumerate() {
            let mut chart = ChartBuilder::on(&area)
                .caption(&p.label, (FONT, 18))
                .margin(10)
                .x_label_area_size(28)
                .y_label_area_size(36)
                .build_cartesian_2d(-r * 1.05..r * 1.05, -0.05 * r..r * 1.05)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(5)
                .y_labels(3)
                .label_style((FONT, 13))
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .x_desc("m")
                .axis_desc_style((FONT, 13))
                .draw()?;
            // The boundary: the laser's maximum range over its field of view.
            let arc: Vec<(f64, f64)> = (0..=90).map(|k| beam_end(k, 91, r, self.fov_deg)).collect();
            chart.draw_series(std::iter::once(PathElement::new(arc, BLACK.mix(0.5).stroke_width(1))))?;
            let n = p.ranges.len();
            let pts: Vec<(f64, f64)> = p.ranges.iter().enumerate().map(|(k, &d)| beam_end(k, n, f64::from(d), self.fov_deg)).collect();
            let col = colour(i);
            let mut fan = Vec::with_capacity(n + 1);
            fan.push((0.0, 0.0));
            fan.extend_from_slice(&pts);
            chart.draw_series(std::iter::once(Polygon::new(fan, col.mix(0.2).filled())))?;
            chart.draw_series(std::iter::once(PathElement::new(pts, col.stroke_width(2))))?;
            // The robot, facing up.
            chart.draw_series(std::iter::once(TriangleMarker::new((0.0, 0.0), 7, BLACK.filled())))?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Map overlays (Figs. 4, 7)
// ---------------------------------------------------------------------------------------------

/// A set of points drawn in one colour with one label.
#[derive(Debug, Clone)]
pub struct PointSet {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// A route: the robot's path, with a triangle pointing along the heading at the start of each
/// high-level action (Fig. 7).
#[derive(Debug, Clone)]
pub struct Route {
    pub label: String,
    pub path: Vec<(f64, f64)>,
    /// `(x, y, θ)` where each action started.
    pub decisions: Vec<(f64, f64, f64)>,
}

/// One map with what is drawn over it.
#[derive(Debug, Clone)]
pub struct MapPanel {
    pub title: String,
    /// Wall segments, m.
    pub walls: Vec<[(f64, f64); 2]>,
    /// `(min_x, min_y, max_x, max_y)` of the map, m.
    pub bounds: (f64, f64, f64, f64),
    /// Start places, drawn as open circles.
    pub places: Vec<(f64, f64)>,
    /// Goal regions, drawn as shaded rectangles `(min_x, min_y, max_x, max_y)`.
    pub goals: Vec<(f64, f64, f64, f64)>,
    pub point_sets: Vec<PointSet>,
    pub routes: Vec<Route>,
}

/// Map panels stacked top to bottom, each drawn to scale (1 m is as long across as up).
#[derive(Debug, Clone)]
pub struct MapOverlay {
    pub title: String,
    pub panels: Vec<MapPanel>,
}

/// Writes a [`MapOverlay`].
pub fn map_overlay(stem: &Path, fig: &MapOverlay) -> Result<Written, PlotError> {
    write_figure(stem, fig)
}

/// Pixels per metre of a map panel so the larger side of the map is about 860 px.
fn map_scale(b: (f64, f64, f64, f64)) -> f64 {
    let w = (b.2 - b.0).max(1e-3);
    let h = (b.3 - b.1).max(1e-3);
    (860.0 / w).min(700.0 / h)
}

impl MapOverlay {
    fn panel_height(&self) -> u32 {
        self.panels
            .iter()
            .map(|p| {
                let b = p.bounds;
                ((b.3 - b.1) * map_scale(b)) as u32 + 110
            })
            .max()
            .unwrap_or(300)
    }
}

impl Figure for MapOverlay {
    fn size(&self) -> (u32, u32) {
        (960, 50 + self.panel_height() * self.panels.len().max(1) as u32)
    }
    fn check(&self) -> Result<(), String> {
        if self.panels.is_empty() {
            return Err("no panels".into());
        }
        if let Some(p) = self.panels.iter().find(|p| p.walls.is_empty()) {
            return Err(format!("panel `{}` has no walls", p.title));
        }
        Ok(())
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let root = root.titled(&self.title, (FONT, 24))?;
        for (p, area) in self.panels.iter().zip(root.split_evenly((self.panels.len(), 1))) {
            let b = p.bounds;
            let k = map_scale(b);
            // Margins that keep the axes to scale: the plot is exactly k px per metre.
            let (aw, ah) = area.dim_in_pixel();
            let pw = ((b.2 - b.0) * k) as u32;
            let ph = ((b.3 - b.1) * k) as u32;
            let side = aw.saturating_sub(pw + 60) / 2;
            let extra = ah.saturating_sub(ph + 80);
            let area = area.margin(extra / 2, extra - extra / 2, side, side);
            let pad = 0.02 * (b.2 - b.0).max(b.3 - b.1);
            let mut chart = ChartBuilder::on(&area)
                .caption(&p.title, (FONT, 18))
                .x_label_area_size(30)
                .y_label_area_size(30)
                .build_cartesian_2d(b.0 - pad..b.2 + pad, b.1 - pad..b.3 + pad)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .label_style((FONT, 13))
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .draw()?;
            chart.draw_series(
                p.goals.iter().map(|g| Rectangle::new([(g.0, g.1), (g.2, g.3)], RGBColor(44, 160, 44).mix(0.2).filled())),
            )?;
            chart.draw_series(p.walls.iter().map(|w| PathElement::new(vec![w[0], w[1]], BLACK.stroke_width(2))))?;
            for (i, set) in p.point_sets.iter().enumerate() {
                let col = colour(i);
                chart
                    .draw_series(set.points.iter().map(|&q| Cross::new(q, 4, col.stroke_width(2))))?
                    .label(&set.label)
                    .legend(move |(x, y)| Cross::new((x + 6, y), 4, col.stroke_width(2)));
            }
            for (i, r) in p.routes.iter().enumerate() {
                let col = colour(p.point_sets.len() + i);
                chart
                    .draw_series(std::iter::once(PathElement::new(r.path.clone(), col.stroke_width(2))))?
                    .label(&r.label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
                // A triangle per decision, its tip along the heading; sized in metres so it
                // scales with the map.
                let s = 0.009 * (b.2 - b.0).max(b.3 - b.1);
                chart.draw_series(r.decisions.iter().map(|&(x, y, th)| {
                    let pt = |a: f64, d: f64| (x + d * (th + a).cos(), y + d * (th + a).sin());
                    Polygon::new(vec![pt(0.0, 1.3 * s), pt(2.4, 0.9 * s), pt(-2.4, 0.9 * s)], BLACK.filled())
                }))?;
            }
            chart.draw_series(p.places.iter().map(|&q| Circle::new(q, 7, BLACK.stroke_width(2))))?;
            if !p.point_sets.is_empty() || !p.routes.is_empty() {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::LowerRight)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font((FONT, 14))
                    .draw()?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::{learning_curve, summarize};

    /// A valid SVG ends with `</svg>`; a valid PNG decodes to the figure's size.
    fn check_written(w: &Written, size: (u32, u32)) {
        // `SODA_PLOT_KEEP=DIR` keeps a copy of each test figure, to look at.
        if let Ok(d) = std::env::var("SODA_PLOT_KEEP") {
            std::fs::copy(&w.png, std::path::Path::new(&d).join(w.png.file_name().unwrap())).unwrap();
        }
        let svg = std::fs::read_to_string(&w.svg).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{}", &svg[..svg.len().min(200)]);
        assert!(svg.contains("<text"), "the SVG has no text: fonts missing?");
        let bytes = std::fs::read(&w.png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        // IHDR: width and height, big-endian, at bytes 16..24.
        let wd = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let ht = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((wd, ht), size);
        // A blank image compresses to almost nothing; a drawn one does not.
        assert!(bytes.len() > 5_000, "png of {} bytes", bytes.len());
    }

    fn curves(log_y: bool) -> LearningCurves {
        let a: Vec<Vec<f64>> = (0..5).map(|t| (0..200).map(|e| 3000.0 / (1.0 + e as f64 * 0.1) + t as f64 * 20.0).collect()).collect();
        let b: Vec<Vec<f64>> = (0..5).map(|t| (0..200).map(|e| 800.0 / (1.0 + e as f64 * 0.3) + 30.0 + t as f64).collect()).collect();
        LearningCurves {
            title: "Test curves".into(),
            x_label: "episode".into(),
            y_label: "steps per episode".into(),
            log_y,
            curves: vec![
                Curve { label: "primitive".into(), points: learning_curve(&a, 10) },
                Curve { label: "options".into(), points: learning_curve(&b, 10) },
            ],
        }
    }

    #[test]
    fn learning_curves_write_svg_and_png() {
        let dir = tempfile::tempdir().unwrap();
        for log_y in [false, true] {
            let fig = curves(log_y);
            let w = learning_curves(&dir.path().join(format!("curves-{log_y}")), &fig).unwrap();
            check_written(&w, fig.size());
        }
    }

    #[test]
    fn empty_figures_are_refused_before_any_file_is_made() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("empty");
        let fig = LearningCurves { curves: vec![], ..curves(false) };
        let err = learning_curves(&stem, &fig).unwrap_err();
        assert!(matches!(err, PlotError::NoData { .. }), "{err}");
        assert!(!stem.with_extension("svg").exists());
        let bad = BarChart {
            title: "x".into(),
            panels: vec![BarPanel {
                title: "p".into(),
                y_label: "y".into(),
                categories: vec!["a".into(), "b".into()],
                series: vec![BarSeries { label: "s".into(), values: vec![None] }],
            }],
        };
        let msg = bar_chart(&stem, &bad).unwrap_err().to_string();
        assert!(msg.contains("1 values for 2 categories"), "{msg}");
    }

    #[test]
    fn bar_chart_writes_svg_and_png() {
        let dir = tempfile::tempdir().unwrap();
        let s = |xs: &[f64]| summarize(xs);
        let fig = BarChart {
            title: "Trajectory following".into(),
            panels: vec![
                BarPanel {
                    title: "Run length".into(),
                    y_label: "steps".into(),
                    categories: vec!["top left".into(), "top right".into(), "stem".into()],
                    series: vec![
                        BarSeries { label: "open-loop macro".into(), values: vec![s(&[10.0, 14.0]), s(&[12.0, 20.0]), s(&[30.0, 34.0])] },
                        BarSeries { label: "learned option".into(), values: vec![s(&[40.0, 44.0]), None, s(&[35.0, 39.0])] },
                    ],
                },
                BarPanel {
                    title: "End-point spread".into(),
                    y_label: "mean distance (m)".into(),
                    categories: vec!["a".into()],
                    series: vec![BarSeries { label: "x".into(), values: vec![s(&[1.0, 1.5, 0.5])] }],
                },
            ],
        };
        let w = bar_chart(&dir.path().join("sub/bars"), &fig).unwrap();
        check_written(&w, fig.size());
    }

    fn tmaze_walls() -> Vec<[(f64, f64); 2]> {
        let poly = [(0.0, 6.0), (10.0, 6.0), (10.0, 4.0), (6.0, 4.0), (6.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)];
        (0..poly.len()).map(|i| [poly[i], poly[(i + 1) % poly.len()]]).collect()
    }

    #[test]
    fn map_overlay_writes_svg_and_png() {
        let dir = tempfile::tempdir().unwrap();
        let base = MapPanel {
            title: "end points".into(),
            walls: tmaze_walls(),
            bounds: (0.0, 0.0, 10.0, 6.0),
            places: vec![(0.6, 5.0), (9.4, 5.0), (5.0, 3.4)],
            goals: vec![(4.0, 0.0, 6.0, 1.0)],
            point_sets: vec![
                PointSet { label: "from top left".into(), points: (0..20).map(|i| (3.0 + 0.1 * i as f64, 5.0 + 0.02 * i as f64)).collect() },
                PointSet { label: "from stem".into(), points: vec![(5.0, 1.0), (5.2, 1.1)] },
            ],
            routes: vec![],
        };
        let route = MapPanel {
            title: "route".into(),
            point_sets: vec![],
            routes: vec![Route {
                label: "options agent".into(),
                path: vec![(1.0, 5.0), (3.0, 5.0), (5.0, 5.0), (5.0, 3.0), (5.0, 0.5)],
                decisions: vec![(1.0, 5.0, 0.0), (5.0, 5.0, -std::f64::consts::FRAC_PI_2)],
            }],
            ..base.clone()
        };
        let fig = MapOverlay { title: "Overlay".into(), panels: vec![base, route] };
        let w = map_overlay(&dir.path().join("overlay"), &fig).unwrap();
        check_written(&w, fig.size());
    }

    #[test]
    fn log_ticks_are_one_two_five_within_range() {
        assert_eq!(log_ticks(1500.0, 12_000.0), vec![2000.0, 5000.0, 10_000.0]);
        assert_eq!(log_ticks(0.9, 25.0), vec![1.0, 2.0, 5.0, 10.0, 20.0]);
        assert!(log_ticks(0.0, 10.0).is_empty());
    }

    #[test]
    fn ticks_drop_needless_digits() {
        assert_eq!(tick(10000.0), "10000");
        assert_eq!(tick(2.5), "2.5");
        assert_eq!(tick(0.05), "0.05");
        assert_eq!(tick(-5.0), "-5");
    }

    #[test]
    fn beams_span_right_to_left_through_forward() {
        let (x, y) = beam_end(0, 180, 2.0, 180.0);
        assert!((x - 2.0).abs() < 1e-12 && y.abs() < 1e-12);
        let (x, y) = beam_end(179, 180, 2.0, 180.0);
        assert!((x + 2.0).abs() < 1e-12 && y.abs() < 1e-12);
        // The middle of an odd fan points straight ahead.
        let (x, y) = beam_end(45, 91, 3.0, 180.0);
        assert!(x.abs() < 1e-12 && (y - 3.0).abs() < 1e-12);
    }

    #[test]
    fn polar_prototypes_write_svg_and_png() {
        let dir = tempfile::tempdir().unwrap();
        // A corridor seen end-on: walls 1 m either side, open ahead.
        let corridor: Vec<f32> = (0..180)
            .map(|k| {
                let a = (-90.0 + k as f64 * 180.0 / 179.0f64).to_radians();
                (1.0 / a.sin().abs().max(1e-3)).min(8.0) as f32
            })
            .collect();
        let fig = PolarPrototypes {
            title: "Prototypes".into(),
            max_range: 8.0,
            fov_deg: 180.0,
            prototypes: vec![
                Prototype { label: "corridor".into(), ranges: corridor },
                Prototype { label: "open".into(), ranges: vec![8.0; 180] },
            ],
        };
        let w = polar_prototypes(&dir.path().join("polar"), &fig).unwrap();
        check_written(&w, fig.size());
    }
}
