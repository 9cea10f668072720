//! Drawing maps, to scale, on any plotters backend (SVG, PNG): the one home of map drawing.
//!
//! [`draw_map_layers`] draws a map's position tiles, goal regions, walls, named places and
//! start pose through any world-to-pixel [`Project`]ion: a [`MapFrame`] fitted to a bare
//! picture ([`draw_map`], for `soda map render` and `soda observe`) or a chart's axes (the
//! experiments' figures, `plot::map_overlay`). Callers overlay end points ([`draw_points`]),
//! routes ([`draw_path`]), decision triangles ([`draw_triangle`]) and poses ([`draw_arrow`])
//! through the same projection.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use soda_sim::{Map, Pose2, Region};

/// A drawing-area error of backend `DB`.
pub type DrawResult<T, DB> = Result<T, DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

const FONT: &str = "sans-serif";
const GOAL: RGBColor = RGBColor(44, 160, 44);
const START: RGBColor = RGBColor(214, 39, 40);
const PLACE: RGBColor = RGBColor(31, 119, 180);

/// How world coordinates (m, y up) map to the area's pixels (y down), with equal scale on
/// both axes: `px = left + (x − min_x)·k`, `py = bottom − (y − min_y)·k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapFrame {
    /// Pixels per metre.
    pub k: f64,
    /// Pixel position of the world point `(min_x, min_y)`.
    pub left: f64,
    pub bottom: f64,
    pub bounds: (f64, f64, f64, f64),
}

/// World metres (y up) to an area's pixels (y down).
pub trait Project {
    /// The pixel of world point `(x, y)`.
    fn px(&self, x: f64, y: f64) -> (i32, i32);
    /// A length in metres as pixels (at least 1).
    fn len(&self, metres: f64) -> i32;
}

impl MapFrame {
    /// Fits `bounds` into a `w × h` pixel area, leaving `margin` pixels on every side and
    /// centring the map.
    pub fn fit(bounds: (f64, f64, f64, f64), (w, h): (u32, u32), margin: u32) -> Self {
        let (x0, y0, x1, y1) = bounds;
        let (mw, mh) = ((x1 - x0).max(1e-6), (y1 - y0).max(1e-6));
        let (aw, ah) = ((w as f64 - 2.0 * margin as f64).max(1.0), (h as f64 - 2.0 * margin as f64).max(1.0));
        let k = (aw / mw).min(ah / mh);
        let left = (w as f64 - mw * k) / 2.0;
        let bottom = h as f64 - (h as f64 - mh * k) / 2.0;
        Self { k, left, bottom, bounds }
    }
}

impl Project for MapFrame {
    fn px(&self, x: f64, y: f64) -> (i32, i32) {
        let (x0, y0, _, _) = self.bounds;
        ((self.left + (x - x0) * self.k).round() as i32, (self.bottom - (y - y0) * self.k).round() as i32)
    }

    fn len(&self, metres: f64) -> i32 {
        (metres * self.k).round().max(1.0) as i32
    }
}

/// The size of a picture `width` pixels wide that shows `map` to scale with a margin.
pub fn picture_size(map: &Map, width: u32) -> (u32, u32) {
    let (x0, y0, x1, y1) = map.bounds();
    let margin = 40.0;
    let k = (width as f64 - 2.0 * margin) / (x1 - x0);
    (width, ((y1 - y0) * k + 2.0 * margin + 30.0).round() as u32)
}

/// Draws `map` onto `area` (filled white) with a title, fitted with a 40 px margin
/// ([`draw_map_layers`]). Returns the frame for overlays.
pub fn draw_map<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, map: &Map) -> DrawResult<MapFrame, DB> {
    area.fill(&WHITE)?;
    let f = MapFrame::fit(map.bounds(), area.dim_in_pixel(), 40);
    let (x0, y0, x1, y1) = map.bounds();
    let title = format!("{}: {:.0} m × {:.0} m", map.name, x1 - x0, y1 - y0);
    area.draw(&Text::new(title, (10, 8), (FONT, 16).into_font().color(&BLACK)))?;
    draw_map_layers(area, map, &f)?;
    Ok(f)
}

/// Draws what a map holds through `f`: dashed position-tile lines if the map has tiles, goal
/// regions (green), walls (black), named places (blue circle, heading tick and label) and the
/// start pose (red arrow).
pub fn draw_map_layers<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &Map,
    f: &impl Project,
) -> DrawResult<(), DB> {
    let (x0, y0, x1, y1) = map.bounds();
    if let Some(t) = map.tile_size {
        let grey = RGBColor(180, 180, 180);
        let mut x = x0 + t;
        while x < x1 - 1e-9 {
            draw_dashed(area, f.px(x, y0), f.px(x, y1), grey)?;
            x += t;
        }
        let mut y = y0 + t;
        while y < y1 - 1e-9 {
            draw_dashed(area, f.px(x0, y), f.px(x1, y), grey)?;
            y += t;
        }
    }
    for g in &map.goals {
        match *g {
            Region::Rect { min_x, min_y, max_x, max_y } => {
                area.draw(&Rectangle::new([f.px(min_x, max_y), f.px(max_x, min_y)], GOAL.mix(0.3).filled()))?;
                area.draw(&Rectangle::new([f.px(min_x, max_y), f.px(max_x, min_y)], GOAL.stroke_width(1)))?;
            }
            Region::Circle { x, y, r } => {
                area.draw(&Circle::new(f.px(x, y), f.len(r), GOAL.mix(0.3).filled()))?;
                area.draw(&Circle::new(f.px(x, y), f.len(r), GOAL.stroke_width(1)))?;
            }
        }
    }
    for (a, b) in map.walls() {
        area.draw(&PathElement::new(vec![f.px(a.x, a.y), f.px(b.x, b.y)], BLACK.stroke_width(2)))?;
    }
    let mid_x = (x0 + x1) / 2.0;
    for (name, p) in &map.places {
        // Labels point inwards so they stay inside the picture.
        let (h, dx) = if p.x > mid_x { (HPos::Right, -9) } else { (HPos::Left, 9) };
        let label = (FONT, 13).into_font().color(&PLACE).pos(Pos::new(h, VPos::Center));
        let c = f.px(p.x, p.y);
        area.draw(&Circle::new(c, 6, PLACE.stroke_width(2)))?;
        let tip = (c.0 + (12.0 * p.theta.cos()).round() as i32, c.1 - (12.0 * p.theta.sin()).round() as i32);
        area.draw(&PathElement::new(vec![c, tip], PLACE.stroke_width(2)))?;
        area.draw(&Text::new(name.clone(), (c.0 + dx, c.1 + 12), label))?;
    }
    draw_arrow(area, f, map.start, f.len(0.8).max(24), START)
}

/// An arrow `length_px` long from the pose's position along its heading, with a dot at its tail.
pub fn draw_arrow<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    f: &impl Project,
    pose: Pose2,
    length_px: i32,
    colour: RGBColor,
) -> DrawResult<(), DB> {
    let c = f.px(pose.x, pose.y);
    let l = length_px as f64;
    let (s, co) = pose.theta.sin_cos();
    let at = |d: f64, side: f64| (c.0 + (d * co - side * s).round() as i32, c.1 - (d * s + side * co).round() as i32);
    area.draw(&Circle::new(c, 4, colour.filled()))?;
    area.draw(&PathElement::new(vec![c, at(l, 0.0)], colour.stroke_width(3)))?;
    area.draw(&Polygon::new(vec![at(l + 0.35 * l, 0.0), at(l, 0.25 * l), at(l, -0.25 * l)], colour.filled()))?;
    Ok(())
}

/// Crosses at world points, e.g. trajectory end points (Fig. 4).
pub fn draw_points<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    f: &impl Project,
    points: &[(f64, f64)],
    colour: RGBColor,
) -> DrawResult<(), DB> {
    for &(x, y) in points {
        area.draw(&Cross::new(f.px(x, y), 4, colour.stroke_width(2)))?;
    }
    Ok(())
}

/// A polyline through world points, e.g. a route (Fig. 7).
pub fn draw_path<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    f: &impl Project,
    path: &[(f64, f64)],
    colour: RGBColor,
) -> DrawResult<(), DB> {
    area.draw(&PathElement::new(path.iter().map(|&(x, y)| f.px(x, y)).collect::<Vec<_>>(), colour.stroke_width(2)))
}

/// A filled triangle at a pose pointing along its heading, `size_px` from centre to tip
/// (the start of a high-level action in Fig. 7).
pub fn draw_triangle<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    f: &impl Project,
    pose: Pose2,
    size_px: i32,
    colour: RGBColor,
) -> DrawResult<(), DB> {
    let c = f.px(pose.x, pose.y);
    let r = size_px as f64;
    let pt = |a: f64, d: f64| {
        (c.0 + (d * (pose.theta + a).cos()).round() as i32, c.1 - (d * (pose.theta + a).sin()).round() as i32)
    };
    area.draw(&Polygon::new(vec![pt(0.0, r), pt(2.4, 0.7 * r), pt(-2.4, 0.7 * r)], colour.filled()))
}

fn draw_dashed<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    a: (i32, i32),
    b: (i32, i32),
    colour: RGBColor,
) -> DrawResult<(), DB> {
    let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
    let len = (dx * dx + dy * dy).sqrt();
    let dash = 8.0;
    let mut s = 0.0;
    while s < len {
        let e = (s + dash).min(len);
        let p = |t: f64| (a.0 + (dx * t / len).round() as i32, a.1 + (dy * t / len).round() as i32);
        area.draw(&PathElement::new(vec![p(s), p(e)], colour.stroke_width(1)))?;
        s += 2.0 * dash;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_keeps_scale_and_flips_y() {
        let f = MapFrame::fit((0.0, 0.0, 10.0, 6.0), (1040, 1000), 20);
        assert_eq!(f.k, 100.0);
        assert_eq!(f.px(0.0, 0.0), (20, 800));
        assert_eq!(f.px(10.0, 6.0), (1020, 200));
        assert_eq!(f.len(0.5), 50);
    }

    #[test]
    fn tmaze_renders_to_svg_with_every_element() {
        let map = Map::builtin("tmaze").unwrap();
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, picture_size(&map, 800)).into_drawing_area();
            let f = draw_map(&root, &map).unwrap();
            draw_points(&root, &f, &[(5.0, 3.0)], RGBColor(0, 0, 0)).unwrap();
            draw_path(&root, &f, &[(1.0, 5.0), (5.0, 5.0), (5.0, 0.5)], RGBColor(0, 0, 255)).unwrap();
            draw_triangle(&root, &f, Pose2::new(5.0, 5.0, -1.57), 8, RGBColor(0, 0, 0)).unwrap();
            root.present().unwrap();
        }
        assert!(svg.ends_with("</svg>\n") || svg.trim_end().ends_with("</svg>"));
        for name in ["tf_top_left", "tf_top_right", "tf_stem", "tmaze"] {
            assert!(svg.contains(name), "{name} missing from the picture");
        }
        // Eight walls and the path are polylines.
        assert!(svg.matches("<polyline").count() >= 9);
    }
}
