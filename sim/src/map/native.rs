//! The native map format: TOML written by hand.
//!
//! ```toml
//! name = "tmaze"
//! description = "..."                      # optional
//! start = { x = 1.0, y = 5.0, theta_deg = 0 }
//! tile_size = 10.0                          # optional: position tiles for the agent, m
//! grid = "floor.yaml"                       # optional: walls from a map_server grid (relative path)
//! unknown_cells = "obstacle"                # optional, with grid: or "free"
//! wall_tolerance = 0.1                      # optional, with grid: simplify its walls, m
//!
//! [[walls]]
//! polygon = [[0, 0], [10, 0], [10, 6], [0, 6]]   # closed
//! [[walls]]
//! polyline = [[2, 2], [3, 2], [3, 4]]            # open
//! [[walls]]
//! rect = [[4, 4], [5, 5]]                        # two opposite corners
//!
//! [[goals]]
//! rect = [[4, 0], [6, 1]]
//! [[goals]]
//! circle = { x = 5, y = 0.5, r = 0.5 }
//!
//! [places]
//! tf_stem = { x = 5, y = 3.4, theta_deg = -90 }
//! ```
//! Coordinates are metres, x east, y north; headings degrees counter-clockwise from east.
//! Unknown keys are errors. A native map must have a start.

use super::grid::{self, UnknownCells};
use super::{Map, Parts, Region};
use crate::error::{At, MapError};
use crate::geom::{P2, Pose2};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use toml::Spanned;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: Option<String>,
    #[serde(default)]
    description: String,
    start: Option<Spanned<PoseSpec>>,
    tile_size: Option<Spanned<f64>>,
    grid: Option<Spanned<String>>,
    unknown_cells: Option<UnknownCells>,
    wall_tolerance: Option<Spanned<f64>>,
    #[serde(default)]
    walls: Vec<Spanned<WallSpec>>,
    #[serde(default)]
    goals: Vec<Spanned<GoalSpec>>,
    #[serde(default)]
    places: BTreeMap<String, Spanned<PoseSpec>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseSpec {
    x: f64,
    y: f64,
    #[serde(default)]
    theta_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WallSpec {
    polyline: Option<Vec<[f64; 2]>>,
    polygon: Option<Vec<[f64; 2]>>,
    rect: Option<[[f64; 2]; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GoalSpec {
    rect: Option<[[f64; 2]; 2]>,
    circle: Option<CircleSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CircleSpec {
    x: f64,
    y: f64,
    r: f64,
}

/// 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())].iter().filter(|&&b| b == b'\n').count() + 1
}

fn finite(vals: &[f64]) -> bool {
    vals.iter().all(|v| v.is_finite())
}

/// Where a native map's `grid` file and its image come from.
#[derive(Debug, Clone, Copy)]
pub enum GridFiles<'a> {
    /// Nowhere: a map that is not a file cannot name a grid.
    None,
    /// Files relative to this folder (the map file's).
    Dir(&'a Path),
    /// An embedded map's: the YAML text and the image's bytes.
    Embedded { yaml: &'a str, image: &'a [u8] },
}

/// Parses a native map. `path` names the text in errors; `files` resolves a `grid`.
pub fn parse(text: &str, path: &Path, files: GridFiles<'_>) -> Result<Map, MapError> {
    let f: File = toml::from_str(text).map_err(|e| MapError::Syntax {
        at: At::new(path, e.span().map(|s| line_of(text, s.start))),
        message: format!("{}; fix: see the native map format (keys: name, description, start, tile_size, grid, unknown_cells, wall_tolerance, walls, goals, places)", e.message().trim_end()),
    })?;
    let at = |span: std::ops::Range<usize>| At::new(path, Some(line_of(text, span.start)));

    let start = match &f.start {
        Some(s) => {
            let p = s.get_ref();
            if !finite(&[p.x, p.y, p.theta_deg]) {
                return Err(MapError::invalid(
                    at(s.span()),
                    "start",
                    "has a number that is not finite",
                    "write finite numbers",
                ));
            }
            Some((Pose2::from_degrees(p.x, p.y, p.theta_deg), Some(line_of(text, s.span().start))))
        }
        None => {
            return Err(MapError::invalid(
                At::new(path, None),
                "start",
                "is missing",
                "add `start = { x = ..., y = ..., theta_deg = ... }` (metres, metres, degrees from east)",
            ));
        }
    };

    let tile_size = match &f.tile_size {
        Some(t) if !(t.get_ref().is_finite() && *t.get_ref() > 0.0) => {
            return Err(MapError::invalid(
                at(t.span()),
                "tile_size",
                format!("is {}", t.get_ref()),
                "use a tile side in metres greater than 0, or remove the key",
            ));
        }
        Some(t) => Some(*t.get_ref()),
        None => None,
    };

    let mut walls = Vec::new();
    for (i, w) in f.walls.iter().enumerate() {
        let field = format!("walls[{i}]");
        let spec = w.get_ref();
        let kinds = spec.polyline.is_some() as u8 + spec.polygon.is_some() as u8 + spec.rect.is_some() as u8;
        if kinds != 1 {
            return Err(MapError::invalid(
                at(w.span()),
                field,
                format!("has {kinds} shapes"),
                "give exactly one of polyline, polygon or rect",
            ));
        }
        let (points, closed): (Vec<[f64; 2]>, bool) = if let Some(p) = &spec.polyline {
            if p.len() < 2 {
                return Err(MapError::invalid(
                    at(w.span()),
                    field,
                    format!("polyline has {} points", p.len()),
                    "give at least 2 points",
                ));
            }
            (p.clone(), false)
        } else if let Some(p) = &spec.polygon {
            if p.len() < 3 {
                return Err(MapError::invalid(
                    at(w.span()),
                    field,
                    format!("polygon has {} points", p.len()),
                    "give at least 3 points",
                ));
            }
            (p.clone(), true)
        } else {
            let [[x0, y0], [x1, y1]] = spec.rect.unwrap();
            if x0 == x1 || y0 == y1 {
                return Err(MapError::invalid(
                    at(w.span()),
                    field,
                    "rect has no area",
                    "give two opposite corners [[x0, y0], [x1, y1]]",
                ));
            }
            (vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]], true)
        };
        if !points.iter().all(|p| finite(p)) {
            return Err(MapError::invalid(
                at(w.span()),
                field,
                "has a coordinate that is not finite",
                "write finite numbers",
            ));
        }
        let n = points.len();
        let edges = if closed { n } else { n - 1 };
        for k in 0..edges {
            let (a, b) = (points[k], points[(k + 1) % n]);
            walls.push((P2::new(a[0], a[1]), P2::new(b[0], b[1])));
        }
    }

    let mut goals = Vec::new();
    for (i, g) in f.goals.iter().enumerate() {
        let field = format!("goals[{i}]");
        let spec = g.get_ref();
        let region = match (&spec.rect, &spec.circle) {
            (Some([[x0, y0], [x1, y1]]), None) => {
                if !finite(&[*x0, *y0, *x1, *y1]) || x0 == x1 || y0 == y1 {
                    return Err(MapError::invalid(
                        at(g.span()),
                        field,
                        "rect has no area or a coordinate that is not finite",
                        "give two opposite corners [[x0, y0], [x1, y1]]",
                    ));
                }
                Region::Rect { min_x: x0.min(*x1), min_y: y0.min(*y1), max_x: x0.max(*x1), max_y: y0.max(*y1) }
            }
            (None, Some(c)) => {
                if !finite(&[c.x, c.y, c.r]) || c.r <= 0.0 {
                    return Err(MapError::invalid(
                        at(g.span()),
                        field,
                        format!("circle has radius {}", c.r),
                        "use finite numbers and a radius greater than 0",
                    ));
                }
                Region::Circle { x: c.x, y: c.y, r: c.r }
            }
            _ => {
                return Err(MapError::invalid(
                    at(g.span()),
                    field,
                    "does not have exactly one shape",
                    "give exactly one of rect or circle",
                ));
            }
        };
        goals.push((region, Some(line_of(text, g.span().start))));
    }

    let mut places = BTreeMap::new();
    for (name, p) in &f.places {
        let q = p.get_ref();
        if !finite(&[q.x, q.y, q.theta_deg]) {
            return Err(MapError::invalid(
                at(p.span()),
                format!("places.{name}"),
                "has a number that is not finite",
                "write finite numbers",
            ));
        }
        places.insert(name.clone(), (Pose2::from_degrees(q.x, q.y, q.theta_deg), Some(line_of(text, p.span().start))));
    }

    let grid = match &f.grid {
        Some(g) => {
            let unknown = f.unknown_cells.unwrap_or_default();
            let mut cells = match files {
                GridFiles::None => {
                    return Err(MapError::invalid(
                        at(g.span()),
                        "grid",
                        "cannot be resolved for a map that is not a file",
                        "load the map from a file",
                    ));
                }
                GridFiles::Dir(dir) => grid::load_yaml(&dir.join(g.get_ref()), unknown)?,
                GridFiles::Embedded { yaml, image } => {
                    let at_yaml = path.with_file_name(g.get_ref());
                    grid::parse_yaml_with(yaml, &at_yaml, unknown, Some(image))?
                }
            };
            if let Some(t) = &f.wall_tolerance {
                let (tol, most) = (*t.get_ref(), grid::OccupancyGrid::MAX_TOLERANCE_CELLS * cells.h);
                if !(tol.is_finite() && (0.0..=most).contains(&tol)) {
                    return Err(MapError::invalid(
                        at(t.span()),
                        "wall_tolerance",
                        format!("is {tol}"),
                        format!(
                            "use metres from 0 (the cell edges themselves) to {most} ({} cells of {} m), or remove the key",
                            grid::OccupancyGrid::MAX_TOLERANCE_CELLS,
                            cells.h
                        ),
                    ));
                }
                cells.simplify(tol);
            }
            Some(cells)
        }
        None => {
            for (key, set) in
                [("unknown_cells", f.unknown_cells.is_some()), ("wall_tolerance", f.wall_tolerance.is_some())]
            {
                if set {
                    return Err(MapError::invalid(
                        At::new(path, None),
                        key,
                        "is set without a grid",
                        "remove it or add `grid = \"file.yaml\"`",
                    ));
                }
            }
            None
        }
    };

    let name = f.name.clone().unwrap_or_else(|| path.file_stem().and_then(|s| s.to_str()).unwrap_or("map").to_owned());
    Map::assemble(Parts {
        at_file: path.to_owned(),
        name,
        description: f.description,
        start,
        goals,
        places,
        tile_size,
        walls,
        grid,
    })
}
