//! Laser prototypes in polar form, the robot at the origin facing up (Fig. 2).

use super::{DrawError, FONT, Figure, PlotError, Written, colour, tick, write_figure};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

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
            let pts: Vec<(f64, f64)> =
                p.ranges.iter().enumerate().map(|(k, &d)| beam_end(k, n, f64::from(d), self.fov_deg)).collect();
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
