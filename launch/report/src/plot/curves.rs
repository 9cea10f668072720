//! Learning curves: steps per episode, one line per agent with a ±1 s.e. band (Figs. 6, 9).

use super::{DrawError, FONT, Figure, PlotError, Written, colour, tick, write_figure};
use crate::stats::CurvePoint;
use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;
use plotters::style::text_anchor;
use std::path::Path;

/// One agent's learning curve.
#[derive(Debug, Clone)]
pub struct Curve {
    pub label: String,
    /// The colour, an index into [`super::PALETTE`].
    pub colour: usize,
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
        let hi =
            self.curves.iter().flat_map(|c| c.points.iter()).map(|p| (p.first + p.width) as f64).fold(1.0, f64::max);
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
/// spans less than a decade (plotters labels only the powers of ten). Where fewer than three
/// of those fall within it (a flat curve, every episode at the timeout), every 1…9 value.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo) {
        return Vec::new();
    }
    let within = |mantissas: &[f64]| {
        let mut out = Vec::new();
        for k in lo.log10().floor() as i32..=hi.log10().ceil() as i32 {
            for &m in mantissas {
                let v = m * 10f64.powi(k);
                if v >= lo && v <= hi {
                    out.push(v);
                }
            }
        }
        out
    };
    let ticks = within(&[1.0, 2.0, 5.0]);
    if ticks.len() >= 3 { ticks } else { within(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]) }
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
        let style = TextStyle::from((FONT, 16).into_font())
            .pos(text_anchor::Pos::new(text_anchor::HPos::Right, text_anchor::VPos::Center));
        for &v in ticks {
            let (px, py) = chart.backend_coord(&(x0, v));
            root.draw(&Text::new(tick(v), (px - base.0 - 8, py - base.1), style.clone()))?;
        }
    }
    for c in &fig.curves {
        let col = colour(c.colour);
        let upper = c.points.iter().map(|p| (p.x(), p.summary.band().1.max(y_floor)));
        let lower = c.points.iter().rev().map(|p| (p.x(), p.summary.band().0.max(y_floor)));
        chart.draw_series(std::iter::once(Polygon::new(
            upper.chain(lower).collect::<Vec<_>>(),
            col.mix(0.25).filled(),
        )))?;
        chart
            .draw_series(LineSeries::new(
                c.points.iter().map(|p| (p.x(), p.summary.mean.max(y_floor))),
                col.stroke_width(2),
            ))?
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
