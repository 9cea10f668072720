//! Grouped bars with ±1 s.e. error bars, one panel per measure (Figs. 3, 5).

use super::{DrawError, FONT, Figure, PlotError, Written, colour, tick, write_figure};
use crate::stats::Summary;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor;
use std::path::Path;

/// One series of bars (one agent): a value per category, or `None` where it has no data.
#[derive(Debug, Clone)]
pub struct BarSeries {
    pub label: String,
    /// The colour, an index into [`super::PALETTE`].
    pub colour: usize,
    pub values: Vec<Option<Summary>>,
}

/// One panel: categories along x (start places, features), a group of bars in each.
#[derive(Debug, Clone)]
pub struct BarPanel {
    pub title: String,
    pub y_label: String,
    pub categories: Vec<String>,
    pub series: Vec<BarSeries>,
    /// The measure's largest possible value, if it has one (1 for a rate): no tick above it is
    /// labelled, and a dashed line marks it, so the legend's headroom does not read as values.
    pub bound: Option<f64>,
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
        .y_label_formatter(&|v| if p.bound.is_some_and(|b| *v > b * (1.0 + 1e-9)) { String::new() } else { tick(*v) })
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .draw()?;
    if let Some(b) = p.bound.filter(|&b| b < y1) {
        let dash = DashedLineSeries::new([(0.0, b), (ncat as f64, b)], 6, 4, BLACK.mix(0.5).stroke_width(1));
        chart.draw_series(dash)?;
    }
    let nser = p.series.len();
    // A group fills 80 % of its category's width; its bars share that equally.
    let bar_w = 0.8 / nser as f64;
    for (si, s) in p.series.iter().enumerate() {
        let col = colour(s.colour);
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
                vec![
                    (x - cap, lo.max(0.0)),
                    (x + cap, lo.max(0.0)),
                    (x, lo.max(0.0)),
                    (x, hi),
                    (x - cap, hi),
                    (x + cap, hi),
                ],
                BLACK.stroke_width(2),
            )
        }))?;
    }
    // Category names under their groups, in the label area the x axis would use.
    let base = area.get_base_pixel();
    let style = TextStyle::from((FONT, 16).into_font())
        .pos(text_anchor::Pos::new(text_anchor::HPos::Center, text_anchor::VPos::Top));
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
