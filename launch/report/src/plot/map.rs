//! End points and routes over a map (Figs. 4, 7).

use super::{DrawError, FONT, Figure, PlotError, Written, colour, tick, write_figure};
use crate::draw::Project;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use soda_sim::Map;
use std::path::Path;
use std::sync::Arc;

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
    /// The map, drawn by [`crate::draw::draw_map_layers`] (walls, goals, tiles, places, start).
    pub map: Arc<Map>,
    pub point_sets: Vec<PointSet>,
    pub routes: Vec<Route>,
}

impl MapPanel {
    /// `map` with nothing over it yet.
    pub fn new(map: Arc<Map>, title: String) -> Self {
        Self { title, map, point_sets: Vec::new(), routes: Vec::new() }
    }
}

/// A chart's plotting area as a [`Project`]ion: world metres to the area's own pixels.
struct ChartFrame<'a, DB: DrawingBackend> {
    plot: &'a DrawingArea<DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    base: (i32, i32),
    /// Pixels per metre (the axes are to scale).
    k: f64,
}

impl<DB: DrawingBackend> Project for ChartFrame<'_, DB> {
    fn px(&self, x: f64, y: f64) -> (i32, i32) {
        let (u, v) = self.plot.map_coordinate(&(x, y));
        (u - self.base.0, v - self.base.1)
    }
    fn len(&self, metres: f64) -> i32 {
        (metres * self.k).round().max(1.0) as i32
    }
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
                let b = p.map.bounds();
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
        if let Some(p) = self.panels.iter().find(|p| p.map.walls().is_empty()) {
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
            let b = p.map.bounds();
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
            {
                let plot = chart.plotting_area();
                let frame = ChartFrame { plot, base: plot.get_base_pixel(), k };
                crate::draw::draw_map_layers(&plot.strip_coord_spec(), &p.map, &frame)?;
            }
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
