//! Occupancy grids from laser logs: `soda map import`, a SLAM-corrected CARMEN log to a ROS
//! `map_server` grid (PGM + YAML) that [`crate::Map::load`] opens.
//!
//! Every beam is traced through a grid of `resolution`-sized cells from its laser pose
//! (Amanatides and Woo's traversal): each cell it passes is *crossed*; the cell where it ends is
//! *hit*, unless the range is the sensor's maximum (a miss). A cell is then
//!
//! - **occupied** if `hits ≥ min_hits` and `hits / (hits + crossed) ≥ min_hit_ratio`: walls are hit
//!   from everywhere and rarely seen through. People walking by are hit a few times where many
//!   other beams pass, and one-off speckles are hit once, so both fall below the thresholds;
//! - **free** if it is not occupied and some beam crossed it;
//! - **unknown** otherwise (never seen; [`crate::Map::load`] treats unknown as obstacle).
//!
//! The grid is written in the `map_server` convention: image row 0 is the top (largest y),
//! occupied 0, free 254, unknown 205, `origin` the lower-left corner.

use crate::error::{At, MapError};
use std::fmt::Write as _;
use std::path::Path;

/// One laser scan of a log: the laser's pose (m, rad) and its ranges (m), beams evenly spread
/// over the forward 180° from right (−90°) to left (+90°).
#[derive(Debug, Clone, PartialEq)]
pub struct LogScan {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub ranges: Vec<f64>,
}

/// How a log becomes a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportParams {
    /// Cell side, m.
    pub resolution: f64,
    /// A range at or beyond this is a miss (no hit), m; CARMEN logs of a SICK laser say 50.
    pub max_range: f64,
    /// Beams are traced at most this far, m (a long miss would cross far cells it never saw well).
    pub trace_range: f64,
    /// Hits a cell needs to be occupied.
    pub min_hits: u32,
    /// `hits / (hits + crossed)` a cell needs to be occupied.
    pub min_hit_ratio: f64,
    /// Unknown border kept around what was seen, m.
    pub margin: f64,
    /// Trace beams that read the maximum range. They passed through glass or open doors into
    /// space the laser never saw the end of, and leave one-cell spikes of "free" space.
    pub trace_misses: bool,
    /// Free space is opened (eroded, then dilated) by a square of this many cells each side,
    /// which removes free strips narrower than `2·open_cells + 1` cells (no robot fits them).
    pub open_cells: usize,
}

impl Default for ImportParams {
    fn default() -> Self {
        Self {
            resolution: 0.1,
            max_range: 50.0,
            trace_range: 20.0,
            min_hits: 2,
            min_hit_ratio: 0.25,
            margin: 0.5,
            trace_misses: false,
            open_cells: 1,
        }
    }
}

/// Per-cell counts over a grid: `cells[iy * nx + ix]`, row 0 at the bottom.
#[derive(Debug, Clone)]
pub struct Counts {
    /// World position of the lower-left corner of cell (0, 0), m.
    pub origin: (f64, f64),
    pub resolution: f64,
    pub nx: usize,
    pub ny: usize,
    pub hits: Vec<u32>,
    pub crossed: Vec<u32>,
}

/// A cell's class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    Occupied,
    Free,
    Unknown,
}

impl Cell {
    /// Its `map_server` trinary pixel value.
    pub fn pixel(self) -> u8 {
        match self {
            Cell::Occupied => 0,
            Cell::Free => 254,
            Cell::Unknown => 205,
        }
    }
}

/// Reads the `FLASER` scans of a CARMEN log; every other message is skipped. `path` names the
/// log in errors, which give the line.
pub fn parse_carmen(text: &str, path: &Path) -> Result<Vec<LogScan>, MapError> {
    let mut scans = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut f = line.split_ascii_whitespace();
        if f.next() != Some("FLASER") {
            continue;
        }
        let at = || At::new(path, Some(i + 1));
        let bad = |what: &str| {
            MapError::invalid(
                at(),
                "FLASER",
                what.to_owned(),
                "each FLASER line is `FLASER n r_1 … r_n x y theta odom_x odom_y odom_theta time host time`",
            )
        };
        let mut num = |what: &str| -> Result<f64, MapError> {
            let t = f.next().ok_or_else(|| bad(&format!("ends before its {what}")))?;
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(&format!("has `{t}` where its {what} should be a finite number")))
        };
        let n = num("beam count")?;
        if n < 2.0 || n.fract() != 0.0 || n > 10_000.0 {
            return Err(bad(&format!("has a beam count of {n}, not a whole number from 2 to 10000")));
        }
        let mut ranges = Vec::with_capacity(n as usize);
        for k in 0..n as usize {
            let r = num(&format!("range {}", k + 1))?;
            if r < 0.0 {
                return Err(bad(&format!("has a negative range {r} at beam {}", k + 1)));
            }
            ranges.push(r);
        }
        let (x, y, theta) = (num("laser x")?, num("laser y")?, num("laser theta")?);
        scans.push(LogScan { x, y, theta, ranges });
    }
    if scans.is_empty() {
        return Err(MapError::invalid(
            At::new(path, None),
            "FLASER",
            "the log has no FLASER lines",
            "give a CARMEN log with laser scans (FLASER messages)",
        ));
    }
    Ok(scans)
}

/// The direction of beam `k` of `n`: `θ − 90° + k · 180°/(n − 1)`.
fn beam_angle(theta: f64, k: usize, n: usize) -> f64 {
    theta - std::f64::consts::FRAC_PI_2 + k as f64 * std::f64::consts::PI / (n - 1) as f64
}

/// Counts hits and crossings of every beam of `scans` over a grid that covers every pose and
/// every traced end point, with `p.margin` to spare.
pub fn count(scans: &[LogScan], p: &ImportParams) -> Counts {
    let reach = |s: &LogScan, k: usize| {
        let r = s.ranges[k].min(p.trace_range);
        let a = beam_angle(s.theta, k, s.ranges.len());
        (s.x + r * a.cos(), s.y + r * a.sin())
    };
    let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for s in scans {
        for k in 0..s.ranges.len() {
            let (ex, ey) = reach(s, k);
            for (x, y) in [(s.x, s.y), (ex, ey)] {
                (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            }
        }
    }
    let h = p.resolution;
    let origin = (((x0 - p.margin) / h).floor() * h, ((y0 - p.margin) / h).floor() * h);
    let nx = ((x1 + p.margin - origin.0) / h).ceil() as usize + 1;
    let ny = ((y1 + p.margin - origin.1) / h).ceil() as usize + 1;
    let mut c = Counts { origin, resolution: h, nx, ny, hits: vec![0; nx * ny], crossed: vec![0; nx * ny] };
    for s in scans {
        for k in 0..s.ranges.len() {
            let miss = s.ranges[k] >= p.max_range;
            if miss && !p.trace_misses {
                continue;
            }
            let hit = !miss && s.ranges[k] <= p.trace_range;
            c.trace((s.x, s.y), reach(s, k), hit);
        }
    }
    c
}

impl Counts {
    fn cell_of(&self, x: f64, y: f64) -> (i64, i64) {
        (((x - self.origin.0) / self.resolution).floor() as i64, ((y - self.origin.1) / self.resolution).floor() as i64)
    }

    fn index(&self, ix: i64, iy: i64) -> Option<usize> {
        (ix >= 0 && iy >= 0 && (ix as usize) < self.nx && (iy as usize) < self.ny)
            .then(|| iy as usize * self.nx + ix as usize)
    }

    /// Amanatides–Woo: steps cell by cell from `a` to `b`, crossing every cell before the last;
    /// the last is hit if `hit`, else crossed too.
    fn trace(&mut self, a: (f64, f64), b: (f64, f64), hit: bool) {
        let (mut ix, mut iy) = self.cell_of(a.0, a.1);
        let end = self.cell_of(b.0, b.1);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let h = self.resolution;
        let step = |d: f64| if d > 0.0 { 1 } else { -1 };
        let (sx, sy) = (step(dx), step(dy));
        // Parameter t along a→b (0..1) at the next vertical / horizontal cell boundary.
        let next = |i: i64, s: i64, o: f64, p: f64, d: f64| {
            if d == 0.0 {
                f64::INFINITY
            } else {
                let edge = o + (i + i64::from(s > 0)) as f64 * h;
                (edge - p) / d
            }
        };
        let mut tx = next(ix, sx, self.origin.0, a.0, dx);
        let mut ty = next(iy, sy, self.origin.1, a.1, dy);
        let dtx = if dx == 0.0 { f64::INFINITY } else { h / dx.abs() };
        let dty = if dy == 0.0 { f64::INFINITY } else { h / dy.abs() };
        let max_cells = self.nx + self.ny + 2;
        for _ in 0..max_cells {
            if (ix, iy) == end {
                break;
            }
            if let Some(i) = self.index(ix, iy) {
                self.crossed[i] += 1;
            }
            if tx < ty {
                ix += sx;
                tx += dtx;
            } else {
                iy += sy;
                ty += dty;
            }
            if tx > 1.0 && ty > 1.0 && (ix, iy) != end {
                // Rounding at the end: the segment is over.
                break;
            }
        }
        if let Some(i) = self.index(end.0, end.1) {
            if hit {
                self.hits[i] += 1;
            } else {
                self.crossed[i] += 1;
            }
        }
    }

    /// Each cell's class under `p`'s thresholds, row 0 at the bottom; free space opened by
    /// `p.open_cells` (what the opening removes becomes unknown).
    pub fn classify(&self, p: &ImportParams) -> Vec<Cell> {
        let mut cells: Vec<Cell> = self
            .hits
            .iter()
            .zip(&self.crossed)
            .map(|(&h, &c)| {
                let seen = h + c;
                if h >= p.min_hits && f64::from(h) >= p.min_hit_ratio * f64::from(seen) {
                    Cell::Occupied
                } else if c > 0 {
                    Cell::Free
                } else {
                    Cell::Unknown
                }
            })
            .collect();
        if p.open_cells > 0 {
            let free: Vec<bool> = cells.iter().map(|&c| c == Cell::Free).collect();
            let eroded = self.square(&free, p.open_cells, true);
            let opened = self.square(&eroded, p.open_cells, false);
            for (c, keep) in cells.iter_mut().zip(opened) {
                if *c == Cell::Free && !keep {
                    *c = Cell::Unknown;
                }
            }
        }
        cells
    }

    /// Erosion (`all`: every cell of the square set) or dilation (any cell set) of `mask` by a
    /// square of `r` cells each side; outside the grid counts as unset.
    fn square(&self, mask: &[bool], r: usize, all: bool) -> Vec<bool> {
        let (nx, ny, r) = (self.nx as i64, self.ny as i64, r as i64);
        let at = |x: i64, y: i64| x >= 0 && y >= 0 && x < nx && y < ny && mask[(y * nx + x) as usize];
        (0..ny)
            .flat_map(|y| (0..nx).map(move |x| (x, y)))
            .map(|(x, y)| {
                let mut it = (-r..=r).flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)));
                if all { it.all(|(dx, dy)| at(x + dx, y + dy)) } else { it.any(|(dx, dy)| at(x + dx, y + dy)) }
            })
            .collect()
    }
}

/// A classified grid, cropped to what was seen plus `margin`: `cells[iy * nx + ix]`, row 0 at
/// the bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// World position of the lower-left corner of cell (0, 0), m.
    pub origin: (f64, f64),
    pub resolution: f64,
    pub nx: usize,
    pub ny: usize,
    pub cells: Vec<Cell>,
}

/// A log's scans as a grid: [`count`], [`Counts::classify`], then cropped to the cells seen.
pub fn import(scans: &[LogScan], p: &ImportParams) -> Grid {
    let c = count(scans, p);
    let cells = c.classify(p);
    let seen = |ix: usize, iy: usize| cells[iy * c.nx + ix] != Cell::Unknown;
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for iy in 0..c.ny {
        for ix in 0..c.nx {
            if seen(ix, iy) {
                (x0, y0, x1, y1) = (x0.min(ix), y0.min(iy), x1.max(ix), y1.max(iy));
            }
        }
    }
    if x0 == usize::MAX {
        return Grid { origin: c.origin, resolution: c.resolution, nx: c.nx, ny: c.ny, cells };
    }
    let m = (p.margin / c.resolution).ceil() as usize;
    let (x0, y0) = (x0.saturating_sub(m), y0.saturating_sub(m));
    let (x1, y1) = ((x1 + m).min(c.nx - 1), (y1 + m).min(c.ny - 1));
    let (nx, ny) = (x1 - x0 + 1, y1 - y0 + 1);
    let cropped = (y0..=y1).flat_map(|iy| (x0..=x1).map(move |ix| (ix, iy))).map(|(ix, iy)| cells[iy * c.nx + ix]);
    Grid {
        origin: (c.origin.0 + x0 as f64 * c.resolution, c.origin.1 + y0 as f64 * c.resolution),
        resolution: c.resolution,
        nx,
        ny,
        cells: cropped.collect(),
    }
}

impl Grid {
    /// The grid as a binary PGM (P5), image row 0 the top row of the world.
    pub fn pgm(&self) -> Vec<u8> {
        let mut out = format!("P5\n{} {}\n255\n", self.nx, self.ny).into_bytes();
        for iy in (0..self.ny).rev() {
            out.extend(self.cells[iy * self.nx..(iy + 1) * self.nx].iter().map(|c| c.pixel()));
        }
        out
    }

    /// The `map_server` YAML for `image` (a file name beside it), saying what it was made from.
    pub fn yaml(&self, image: &str, source: &str, p: &ImportParams) -> String {
        yaml_text(image, self.origin, self.resolution, source, p)
    }
}

fn yaml_text(image: &str, origin: (f64, f64), resolution: f64, source: &str, p: &ImportParams) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Made by `soda map import` from {source}:");
    let _ = writeln!(
        s,
        "# a cell is occupied when hit at least {} times and in at least {:.0} % of the beams that reached it.",
        p.min_hits,
        100.0 * p.min_hit_ratio
    );
    let _ = writeln!(s, "image: {image}");
    let _ = writeln!(s, "resolution: {resolution}");
    let _ = writeln!(s, "origin: [{:.3}, {:.3}, 0.0]", origin.0, origin.1);
    let _ = writeln!(s, "negate: 0");
    let _ = writeln!(s, "occupied_thresh: 0.65");
    let _ = writeln!(s, "free_thresh: 0.196");
    let _ = writeln!(s, "mode: trinary");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A robot at the centre of a 4 m × 4 m square room facing +x, ranges to its walls.
    fn room_scan(x: f64, y: f64, theta: f64) -> LogScan {
        let ranges = (0..180)
            .map(|k| {
                let a = beam_angle(theta, k, 180);
                let (c, s) = (a.cos(), a.sin());
                let tx = if c > 1e-12 {
                    (2.0 - x) / c
                } else if c < -1e-12 {
                    (-2.0 - x) / c
                } else {
                    f64::INFINITY
                };
                let ty = if s > 1e-12 {
                    (2.0 - y) / s
                } else if s < -1e-12 {
                    (-2.0 - y) / s
                } else {
                    f64::INFINITY
                };
                tx.min(ty)
            })
            .collect();
        LogScan { x, y, theta, ranges }
    }

    fn carmen_line(s: &LogScan) -> String {
        let r: Vec<String> = s.ranges.iter().map(|r| format!("{r:.3}")).collect();
        format!("FLASER {} {} {} {} {} 0 0 0 1.0 host 1.0", s.ranges.len(), r.join(" "), s.x, s.y, s.theta)
    }

    #[test]
    fn a_log_parses_and_bad_lines_name_their_line() {
        let s = room_scan(0.0, 0.0, 0.0);
        let text = format!("# comment\nODOM 0 0 0 0 0 0 1 host 1\n{}\n", carmen_line(&s));
        let scans = parse_carmen(&text, Path::new("a.log")).unwrap();
        assert_eq!(scans.len(), 1);
        assert_eq!(scans[0].ranges.len(), 180);
        let e = parse_carmen("PARAM a b\nFLASER 3 1.0 2.0\n", Path::new("b.log")).unwrap_err().to_string();
        assert!(e.contains("b.log:2") && e.contains("ends before"), "{e}");
        let e = parse_carmen("FLASER 2 1.0 x 0 0 0\n", Path::new("c.log")).unwrap_err().to_string();
        assert!(e.contains("c.log:1") && e.contains("`x`"), "{e}");
        let e = parse_carmen("ODOM 1 2 3\n", Path::new("d.log")).unwrap_err().to_string();
        assert!(e.contains("no FLASER"), "{e}");
    }

    #[test]
    fn a_room_seen_from_inside_has_walls_where_beams_end_and_free_space_inside() {
        let scans: Vec<LogScan> =
            (0..8).map(|i| room_scan(-0.5 + 0.15 * i as f64, 0.3 - 0.1 * i as f64, 0.8 * i as f64)).collect();
        let p = ImportParams { margin: 0.3, ..ImportParams::default() };
        let c = count(&scans, &p);
        let cells = c.classify(&p);
        let at = |x: f64, y: f64| {
            let (ix, iy) = c.cell_of(x, y);
            cells[c.index(ix, iy).unwrap()]
        };
        assert_eq!(at(0.0, 0.0), Cell::Free);
        assert_eq!(at(1.0, -1.0), Cell::Free);
        // The walls at ±2 m: the cell just inside or on the line is occupied somewhere along it.
        let wall = |y: f64| [1.95, 2.0, 2.05].iter().any(|&x| at(x, y) == Cell::Occupied);
        assert!(wall(0.0) && wall(1.0) && wall(-1.0));
        assert_eq!(at(2.25, 0.0), Cell::Unknown, "nothing is seen behind a wall");
        // Round trip through map_server: the grid loads as a map whose free space is the room.
        let dir = tempfile::tempdir().unwrap();
        let g = import(&scans, &p);
        let seen = |cs: &[Cell]| cs.iter().filter(|&&c| c != Cell::Unknown).count();
        assert_eq!(seen(&g.cells), seen(&cells), "the crop keeps every cell seen");
        assert!(g.nx <= c.nx && g.ny <= c.ny);
        std::fs::write(dir.path().join("room.pgm"), g.pgm()).unwrap();
        std::fs::write(dir.path().join("room.yaml"), g.yaml("room.pgm", "a test", &p)).unwrap();
        let map = crate::Map::load(&dir.path().join("room.yaml")).unwrap();
        let (x0, y0, x1, y1) = map.bounds();
        assert!(x0 > -2.2 && x1 < 2.2 && y0 > -2.2 && y1 < 2.2, "{:?}", map.bounds());
    }

    #[test]
    fn a_passer_by_hit_once_among_many_crossings_is_not_a_wall() {
        // Twenty scans from the left looking through the cell at the origin ...
        let mut scans: Vec<LogScan> = (0..20).map(|i| room_scan(-1.9 + 0.09 * i as f64, 0.0, 0.0)).collect();
        // ... and one that sees a "person" there, 1 m ahead: its middle beams end early.
        let mut person = room_scan(-1.0, 0.0, 0.0);
        for r in &mut person.ranges[85..95] {
            *r = 1.0;
        }
        scans.push(person);
        let p = ImportParams::default();
        let c = count(&scans, &p);
        let cells = c.classify(&p);
        let (ix, iy) = c.cell_of(0.0, 0.0);
        assert_eq!(cells[c.index(ix, iy).unwrap()], Cell::Free);
    }
}
