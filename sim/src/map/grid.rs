//! Occupancy grids in the ROS `map_server` convention, turned into wall segments.
//!
//! The YAML names an image (PGM or PNG, relative to the YAML file), the `resolution`
//! (m per pixel), the `origin` `[x, y, yaw]` of the lower-left pixel's corner, `negate`,
//! `occupied_thresh`, `free_thresh` and optionally `mode`. A pixel's value `v` (the mean of
//! its colour channels, 0–255; alpha is ignored) gives the occupancy probability
//! `p = (255 − v)/255`, or `p = v/255` if `negate`; in `raw` mode `p = v/100` for `v ≤ 100` and
//! unknown above. `p > occupied_thresh` is occupied, `p < free_thresh` free, anything
//! between unknown ([`UnknownCells`] decides; an obstacle by default, as a SLAM map's
//! unexplored space should be). `trinary` and `scale` classify alike here: only free versus
//! not free matters to a wall.
//!
//! Walls are the boundary edges between free and non-free cells (the image's outside counts
//! as non-free, so the map is closed), merged into maximal straight runs, or, with a
//! tolerance ([`OccupancyGrid::simplify`]), traced as polylines and simplified.

use crate::error::{At, MapError};
use crate::geom::P2;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// What the cells between the two thresholds are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UnknownCells {
    #[default]
    Obstacle,
    Free,
}

/// A classified grid: `free[iy * nx + ix]`, row 0 at the bottom (the image's last row).
#[derive(Debug, Clone)]
pub struct OccupancyGrid {
    /// World position of the lower-left corner of cell (0, 0).
    pub origin: P2,
    /// Cell side, m.
    pub h: f64,
    pub nx: usize,
    pub ny: usize,
    pub free: Vec<bool>,
    walls: Vec<(P2, P2)>,
    tolerance: f64,
}

impl OccupancyGrid {
    /// Builds a grid from per-cell freedom (row 0 at the bottom) and extracts its walls.
    pub fn new(origin: P2, h: f64, nx: usize, ny: usize, free: Vec<bool>) -> Self {
        assert_eq!(free.len(), nx * ny, "one flag per cell");
        let mut g = Self { origin, h, nx, ny, free, walls: Vec::new(), tolerance: 0.0 };
        g.walls = g.extract_walls();
        g
    }

    /// The boundary segments (computed once at construction).
    pub fn walls(&self) -> &[(P2, P2)] {
        &self.walls
    }

    /// How far the walls may lie from the cell edges they stand for, m: 0 unless
    /// [`OccupancyGrid::simplify`]d.
    pub(crate) fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The largest `tolerance` of [`OccupancyGrid::simplify`], in cells: beyond it the
    /// simplification smooths away what a robot meets, such as door frames.
    pub const MAX_TOLERANCE_CELLS: f64 = 2.0;

    /// Replaces the walls by the free cells' boundary traced as polylines and simplified
    /// within `tolerance` metres (Douglas–Peucker, `map::outline`): fewer, longer walls, each
    /// within `tolerance` of the cell edges it stands for. `0` keeps the cell edges' maximal
    /// runs.
    pub fn simplify(&mut self, tolerance: f64) {
        self.tolerance = tolerance;
        self.walls = if tolerance > 0.0 {
            super::outline::simplified_walls(self.origin, self.h, self.nx, self.ny, tolerance, |i, j| {
                self.free_cell(i, j)
            })
        } else {
            self.extract_walls()
        };
    }

    fn free_cell(&self, ix: i64, iy: i64) -> bool {
        ix >= 0
            && iy >= 0
            && (ix as usize) < self.nx
            && (iy as usize) < self.ny
            && self.free[iy as usize * self.nx + ix as usize]
    }

    /// Whether the cell containing `p` is free (outside the image: no).
    pub(crate) fn is_free_at(&self, p: P2) -> bool {
        let ix = ((p.x - self.origin.x) / self.h).floor() as i64;
        let iy = ((p.y - self.origin.y) / self.h).floor() as i64;
        self.free_cell(ix, iy)
    }

    /// Edges where exactly one side is free, merged along each grid line into maximal runs.
    fn extract_walls(&self) -> Vec<(P2, P2)> {
        let (ox, oy, h) = (self.origin.x, self.origin.y, self.h);
        let mut out = Vec::new();
        // Horizontal lines y = oy + j·h, between rows j − 1 and j.
        for j in 0..=self.ny as i64 {
            let mut run: Option<i64> = None;
            for i in 0..=self.nx as i64 {
                let edge = i < self.nx as i64 && self.free_cell(i, j - 1) != self.free_cell(i, j);
                match (edge, run) {
                    (true, None) => run = Some(i),
                    (false, Some(s)) => {
                        let y = oy + j as f64 * h;
                        out.push((P2::new(ox + s as f64 * h, y), P2::new(ox + i as f64 * h, y)));
                        run = None;
                    }
                    _ => {}
                }
            }
        }
        // Vertical lines x = ox + i·h, between columns i − 1 and i.
        for i in 0..=self.nx as i64 {
            let mut run: Option<i64> = None;
            for j in 0..=self.ny as i64 {
                let edge = j < self.ny as i64 && self.free_cell(i - 1, j) != self.free_cell(i, j);
                match (edge, run) {
                    (true, None) => run = Some(j),
                    (false, Some(s)) => {
                        let x = ox + i as f64 * h;
                        out.push((P2::new(x, oy + s as f64 * h), P2::new(x, oy + j as f64 * h)));
                        run = None;
                    }
                    _ => {}
                }
            }
        }
        out
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapServerYaml {
    image: String,
    resolution: f64,
    origin: Vec<f64>,
    #[serde(default)]
    negate: Flag,
    occupied_thresh: f64,
    free_thresh: f64,
    #[serde(default)]
    mode: Option<String>,
}

/// map_server writes `negate` as 0/1; accept true/false too.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Flag {
    Bool(bool),
    Int(i64),
}

impl Default for Flag {
    fn default() -> Self {
        Flag::Int(0)
    }
}

/// The line (1-based) where `key:` starts a line of YAML text, for error messages.
fn key_line(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| l.trim_start().strip_prefix(key).is_some_and(|r| r.trim_start().starts_with(':')))
        .map(|i| i + 1)
}

/// Reads a map_server YAML file and its image.
pub(crate) fn load_yaml(path: &Path, unknown: UnknownCells) -> Result<OccupancyGrid, MapError> {
    let text = std::fs::read_to_string(path).map_err(|source| MapError::Read { path: path.to_owned(), source })?;
    parse_yaml(&text, path, unknown)
}

/// Parses map_server YAML text naming the file at `path` (its image is relative to it).
pub(crate) fn parse_yaml(text: &str, path: &Path, unknown: UnknownCells) -> Result<OccupancyGrid, MapError> {
    parse_yaml_with(text, path, unknown, None)
}

/// Parses map_server YAML text whose image is `image` (the bytes of an embedded map), or the
/// file it names relative to `path` when `image` is `None`.
pub(crate) fn parse_yaml_with(
    text: &str,
    path: &Path,
    unknown: UnknownCells,
    image: Option<&[u8]>,
) -> Result<OccupancyGrid, MapError> {
    let y: MapServerYaml = serde_saphyr::from_str(text).map_err(|e| {
        let line = e.location().map(|l| l.line() as usize);
        MapError::Syntax { at: At::new(path, line), message: format!("{e}; fix: a map_server YAML has image, resolution, origin, negate, occupied_thresh, free_thresh and optionally mode") }
    })?;
    let at = |key: &str| At::new(path, key_line(text, key));
    if !(y.resolution.is_finite() && y.resolution > 0.0) {
        return Err(MapError::invalid(
            at("resolution"),
            "resolution",
            format!("is {}", y.resolution),
            "give the cell size in metres per pixel, greater than 0 (e.g. 0.05)",
        ));
    }
    if y.origin.len() != 3 || y.origin.iter().any(|v| !v.is_finite()) {
        return Err(MapError::invalid(
            at("origin"),
            "origin",
            format!("is {:?}", y.origin),
            "write three finite numbers [x, y, yaw]",
        ));
    }
    if y.origin[2] != 0.0 {
        return Err(MapError::invalid(
            at("origin"),
            "origin",
            format!("has yaw {}", y.origin[2]),
            "rotate the image so the map is axis-aligned and set yaw to 0",
        ));
    }
    for (key, v) in [("occupied_thresh", y.occupied_thresh), ("free_thresh", y.free_thresh)] {
        if !(0.0..=1.0).contains(&v) {
            return Err(MapError::invalid(
                at(key),
                key,
                format!("is {v}, outside [0, 1]"),
                "use a probability from 0 to 1 (map_server's usual values: occupied 0.65, free 0.196)",
            ));
        }
    }
    if y.free_thresh >= y.occupied_thresh {
        return Err(MapError::invalid(
            at("free_thresh"),
            "free_thresh",
            format!("{} is not below occupied_thresh {}", y.free_thresh, y.occupied_thresh),
            "make free_thresh smaller than occupied_thresh",
        ));
    }
    let negate = match y.negate {
        Flag::Bool(b) => b,
        Flag::Int(0) => false,
        Flag::Int(1) => true,
        Flag::Int(n) => return Err(MapError::invalid(at("negate"), "negate", format!("is {n}"), "use 0 or 1")),
    };
    let raw = match y.mode.as_deref() {
        None | Some("trinary") | Some("scale") => false,
        Some("raw") => true,
        Some(m) => return Err(MapError::invalid(at("mode"), "mode", format!("is `{m}`"), "use trinary, scale or raw")),
    };
    let image_path: PathBuf = path.parent().unwrap_or(Path::new("")).join(&y.image);
    let img_at = at("image");
    let decoded = match image {
        Some(bytes) => image::load_from_memory(bytes),
        None => image::ImageReader::open(&image_path)
            .map_err(|e| MapError::Image {
                at: img_at.clone(),
                image: image_path.clone(),
                problem: format!("cannot be opened: {e}"),
                fix: "check `image`, a path relative to the YAML file".into(),
            })?
            .with_guessed_format()
            .map_err(|e| MapError::Image {
                at: img_at.clone(),
                image: image_path.clone(),
                problem: format!("cannot be read: {e}"),
                fix: "check the file".into(),
            })?
            .decode(),
    };
    let img = decoded
        .map_err(|e| MapError::Image {
            at: img_at.clone(),
            image: image_path.clone(),
            problem: format!("is not a readable image: {e}"),
            fix: "use a PGM or PNG occupancy image".into(),
        })?
        .to_rgb8();
    let (nx, ny) = (img.width() as usize, img.height() as usize);
    if nx == 0 || ny == 0 {
        return Err(MapError::Image {
            at: img_at,
            image: image_path,
            problem: "is empty".into(),
            fix: "use an image with at least one pixel".into(),
        });
    }
    let mut free = vec![false; nx * ny];
    for (px, py, rgb) in img.enumerate_pixels() {
        let v = (rgb[0] as f64 + rgb[1] as f64 + rgb[2] as f64) / 3.0;
        let p = if raw {
            if v > 100.0 { None } else { Some(v / 100.0) }
        } else if negate {
            Some(v / 255.0)
        } else {
            Some((255.0 - v) / 255.0)
        };
        let is_free = match p {
            Some(p) if p > y.occupied_thresh => false,
            Some(p) if p < y.free_thresh => true,
            _ => unknown == UnknownCells::Free,
        };
        // Image row 0 is the top of the map.
        let iy = ny - 1 - py as usize;
        free[iy * nx + px as usize] = is_free;
    }
    Ok(OccupancyGrid::new(P2::new(y.origin[0], y.origin[1]), y.resolution, nx, ny, free))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_free_cell_is_a_closed_square() {
        let g = OccupancyGrid::new(P2::new(1.0, 2.0), 0.5, 1, 1, vec![true]);
        let mut w = g.walls().to_vec();
        w.sort_by(|a, b| (a.0.x, a.0.y, a.1.x, a.1.y).partial_cmp(&(b.0.x, b.0.y, b.1.x, b.1.y)).unwrap());
        assert_eq!(
            w,
            vec![
                (P2::new(1.0, 2.0), P2::new(1.0, 2.5)),
                (P2::new(1.0, 2.0), P2::new(1.5, 2.0)),
                (P2::new(1.0, 2.5), P2::new(1.5, 2.5)),
                (P2::new(1.5, 2.0), P2::new(1.5, 2.5)),
            ]
        );
    }

    #[test]
    fn runs_are_merged_into_maximal_segments() {
        // A 4 × 3 free room inside a one-cell border of obstacles: four walls, one per side.
        let (nx, ny) = (6, 5);
        let free: Vec<bool> = (0..nx * ny)
            .map(|c| {
                let (x, y) = (c % nx, c / nx);
                x > 0 && x < nx - 1 && y > 0 && y < ny - 1
            })
            .collect();
        let g = OccupancyGrid::new(P2::new(0.0, 0.0), 1.0, nx, ny, free);
        assert_eq!(g.walls().len(), 4, "{:?}", g.walls());
        assert!(g.walls().contains(&(P2::new(1.0, 1.0), P2::new(5.0, 1.0))));
        assert!(g.walls().contains(&(P2::new(1.0, 1.0), P2::new(1.0, 4.0))));
    }

    #[test]
    fn key_lines_are_found() {
        let t = "image: a.pgm\n  resolution : 0.1\norigin: [0, 0, 0]\n";
        assert_eq!(key_line(t, "resolution"), Some(2));
        assert_eq!(key_line(t, "origin"), Some(3));
        assert_eq!(key_line(t, "negate"), None);
    }
}
