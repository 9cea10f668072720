//! Maps: walls, a start pose, goal regions, named places; and the questions asked of them.
//!
//! Two file formats become the same geometry, a list of wall segments:
//! native TOML maps written by hand ([`native`]) and ROS `map_server` occupancy grids
//! ([`grid`]), whose occupied cells become the boundary edges between occupied and free
//! cells. A native map may take its walls from a grid and add poses and goals.
//!
//! *Free space* is what the robot can reach: the part of the plane inside the map's bounds
//! that is connected to the start pose without crossing a wall (for a grid map without a
//! start, every free cell). The walls must enclose it: a start whose surroundings reach the
//! edge of the map is an error. It is computed once, on a raster of cells (the grid's own cells,
//! or 0.1 m cells for a native map), by flooding from the start; a point is inside when it
//! sees, across no wall, the centre of a flooded cell among its 3 × 3 neighbourhood.

mod builtin;
pub mod grid;
pub mod native;
mod outline;
mod place;

pub use builtin::{BUILTIN_NAMES, builtin_files};
pub use place::{GoalFlag, MAP_FILE, PlaceError, Placement, StartPose, parse_goal, parse_start};

use crate::error::{At, MapError};
use crate::geom::{P2, Pose2, point_segment_dist_sq, segment_beyond_box, segment_segment_dist_sq, segments_intersect};
use crate::index::SegmentGrid;
use crate::sectors::{CellLists, SectorIndex};
use rand::{Rng, RngExt};
use std::collections::{BTreeMap, VecDeque};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Side of the free-space raster cells of a native map, m. Free-space sampling is exactly
/// uniform for robot radii of at least `cell/√2` (see [`Map::random_free_pose`]).
const NATIVE_RASTER: f64 = 0.1;
/// Side of the wall-index cells, m: a laser query (8 m) visits at most 7 × 7 of them. Of the
/// sides from 1.5 to 4 m, the fastest in time on the hand-drawn floor and on the real
/// building's grid, exact and simplified (`docs/speed.md`); smaller cells cull more
/// finely but cost more to visit than they save.
const INDEX_CELL: f64 = 3.0;

/// The widening of the collision tests' cheap rejection ([`segment_beyond_box`]), m: far above
/// the rounding of a squared distance, so a wall it passes over is farther than the radius in
/// floating point too, and the tests decide as the exact distances alone would.
const BEYOND: f64 = 1e-6;

/// A goal region.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Region {
    /// The closed rectangle `[min_x, max_x] × [min_y, max_y]`.
    Rect {
        /// West edge, m.
        min_x: f64,
        /// South edge, m.
        min_y: f64,
        /// East edge, m.
        max_x: f64,
        /// North edge, m.
        max_y: f64,
    },
    /// The closed disc of radius `r` about `(x, y)`.
    Circle {
        /// Centre, east, m.
        x: f64,
        /// Centre, north, m.
        y: f64,
        /// Radius, m.
        r: f64,
    },
}

impl Region {
    pub fn contains(&self, x: f64, y: f64) -> bool {
        match *self {
            Region::Rect { min_x, min_y, max_x, max_y } => x >= min_x && x <= max_x && y >= min_y && y <= max_y,
            Region::Circle { x: cx, y: cy, r } => (x - cx).powi(2) + (y - cy).powi(2) <= r * r,
        }
    }

    pub fn centre(&self) -> (f64, f64) {
        match *self {
            Region::Rect { min_x, min_y, max_x, max_y } => ((min_x + max_x) / 2.0, (min_y + max_y) / 2.0),
            Region::Circle { x, y, .. } => (x, y),
        }
    }

    pub fn area(&self) -> f64 {
        match *self {
            Region::Rect { min_x, min_y, max_x, max_y } => (max_x - min_x) * (max_y - min_y),
            Region::Circle { r, .. } => PI * r * r,
        }
    }
}

/// The cells of free space (see the module doc).
#[derive(Debug, Clone)]
struct Raster {
    origin: P2,
    h: f64,
    nx: usize,
    ny: usize,
    inside: Vec<bool>,
    /// Indices of the inside cells, for sampling.
    cells: Vec<u32>,
}

impl Raster {
    fn centre(&self, ix: usize, iy: usize) -> P2 {
        P2::new(self.origin.x + (ix as f64 + 0.5) * self.h, self.origin.y + (iy as f64 + 0.5) * self.h)
    }
    fn cell_of(&self, p: P2) -> (i64, i64) {
        (((p.x - self.origin.x) / self.h).floor() as i64, ((p.y - self.origin.y) / self.h).floor() as i64)
    }
}

/// A map: walls, start, goals, named places. Build one with [`Map::open`], [`Map::load`] or
/// [`Map::builtin`].
#[derive(Debug, Clone)]
pub struct Map {
    pub name: String,
    pub description: String,
    /// The start pose. For a grid map without one (see [`Map::has_start`]) a placeholder: the
    /// first raster cell centre (from the bottom left) at least 0.25 m from every wall.
    pub start: Pose2,
    pub goals: Vec<Region>,
    pub places: BTreeMap<String, Pose2>,
    /// Side of the position tiles the agent may be given, m (ACES: 10).
    pub tile_size: Option<f64>,
    /// The file the map came from (`builtin:NAME` for embedded maps).
    pub source: PathBuf,
    start_given: bool,
    /// How many of `walls` (the first ones) come from the native file rather than a grid.
    native_walls: usize,
    walls: Vec<(P2, P2)>,
    bounds: (f64, f64, f64, f64),
    index: SegmentGrid,
    /// The laser's index on maps of many short walls, made by the first scan that asks.
    sectors: std::sync::OnceLock<SectorIndex>,
    grid: Option<grid::OccupancyGrid>,
    raster: Raster,
}

/// What the two file formats produce before the map is assembled and checked.
pub(crate) struct Parts {
    pub at_file: PathBuf,
    pub name: String,
    pub description: String,
    pub start: Option<(Pose2, Option<usize>)>,
    pub goals: Vec<(Region, Option<usize>)>,
    pub places: BTreeMap<String, (Pose2, Option<usize>)>,
    pub tile_size: Option<f64>,
    pub walls: Vec<(P2, P2)>,
    pub grid: Option<grid::OccupancyGrid>,
}

impl Map {
    /// Loads a native `.toml` map or a map_server `.yaml`/`.yml` occupancy grid.
    pub fn load(path: &Path) -> Result<Map, MapError> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        match ext.as_str() {
            "toml" => {
                let text =
                    std::fs::read_to_string(path).map_err(|source| MapError::Read { path: path.to_owned(), source })?;
                native::parse(&text, path, native::GridFiles::Dir(path.parent().unwrap_or(Path::new(""))))
            }
            "yaml" | "yml" => {
                let g = grid::load_yaml(path, grid::UnknownCells::Obstacle)?;
                let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("grid").to_owned();
                Map::assemble(Parts {
                    at_file: path.to_owned(),
                    name,
                    description: String::new(),
                    start: None,
                    goals: Vec::new(),
                    places: BTreeMap::new(),
                    tile_size: None,
                    walls: Vec::new(),
                    grid: Some(g),
                })
            }
            _ => Err(MapError::Format { path: path.to_owned() }),
        }
    }

    /// Parses native TOML text; `path` names it in errors, `dir` resolves a relative `grid`.
    pub fn from_toml_str(text: &str, path: &Path, dir: Option<&Path>) -> Result<Map, MapError> {
        native::parse(text, path, dir.map_or(native::GridFiles::None, native::GridFiles::Dir))
    }

    pub(crate) fn assemble(p: Parts) -> Result<Map, MapError> {
        let at = |line| At::new(&p.at_file, line);
        let mut walls = p.walls;
        walls.retain(|(a, b)| a != b);
        let native_walls = walls.len();
        if let Some(g) = &p.grid {
            walls.extend(g.walls());
        }
        if walls.is_empty() {
            return Err(MapError::invalid(
                at(None),
                "walls",
                "is empty: the map has no walls",
                "add at least one `[[walls]]` entry (or a `grid` with occupied cells)",
            ));
        }
        let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        for (a, b) in &walls {
            for q in [a, b] {
                x0 = x0.min(q.x);
                y0 = y0.min(q.y);
                x1 = x1.max(q.x);
                y1 = y1.max(q.y);
            }
        }
        let index = SegmentGrid::build(&walls, P2::new(x0, y0), P2::new(x1, y1), INDEX_CELL);
        let raster = Raster { origin: P2::new(x0, y0), h: 1.0, nx: 0, ny: 0, inside: Vec::new(), cells: Vec::new() };
        let mut map = Map {
            name: p.name,
            description: p.description,
            start: Pose2::default(),
            goals: p.goals.iter().map(|g| g.0).collect(),
            places: p.places.iter().map(|(k, v)| (k.clone(), v.0)).collect(),
            tile_size: p.tile_size,
            source: p.at_file.clone(),
            start_given: p.start.is_some(),
            native_walls,
            walls,
            bounds: (x0, y0, x1, y1),
            index,
            sectors: std::sync::OnceLock::new(),
            grid: p.grid,
            raster,
        };
        if let Some((s, line)) = p.start {
            if !map.point_is_clear(s.position()) {
                return Err(MapError::invalid(
                    at(line),
                    "start",
                    format!("({:.3}, {:.3}) is on a wall or outside the map", s.x, s.y),
                    "move the start pose into free space",
                ));
            }
            map.start = s;
        }
        let start_line = p.start.and_then(|s| s.1);
        map.raster = match map.flood(map.walls_cross_cells()) {
            Ok(r) if !r.cells.is_empty() => r,
            Ok(_) => {
                return Err(MapError::invalid(
                    at(None),
                    "walls",
                    "enclose no free space",
                    "check the walls (or the grid's thresholds)",
                ));
            }
            Err(()) => {
                return Err(MapError::invalid(
                    at(start_line),
                    "start",
                    "is not enclosed by walls: free space around it reaches the edge of the map",
                    "close the walls around the start, or move the start inside them",
                ));
            }
        };
        if !map.start_given {
            map.start = map.placeholder_start();
        }
        let fix_free = "move it into the free space the start pose can reach";
        for (i, (g, line)) in p.goals.iter().enumerate() {
            let (cx, cy) = g.centre();
            if !map.is_free(cx, cy, 0.0) {
                return Err(MapError::invalid(
                    at(*line),
                    format!("goals[{i}]"),
                    format!("has its centre ({cx:.3}, {cy:.3}) outside free space"),
                    fix_free,
                ));
            }
        }
        for (name, (q, line)) in &p.places {
            if !map.is_free(q.x, q.y, 0.0) {
                return Err(MapError::invalid(
                    at(*line),
                    format!("places.{name}"),
                    format!("({:.3}, {:.3}) is not in free space", q.x, q.y),
                    fix_free,
                ));
            }
        }
        Ok(map)
    }

    /// Whether the map file gave a start pose (a bare grid map does not).
    pub fn has_start(&self) -> bool {
        self.start_given
    }

    /// Sets the start pose (a `--start` override) and recomputes free space from it.
    pub(crate) fn set_start(&mut self, start: Pose2) -> Result<(), MapError> {
        if !self.point_is_clear(start.position()) {
            return Err(MapError::invalid(
                At::new(&self.source, None),
                "--start",
                format!("({:.3}, {:.3}) is on a wall or outside the map", start.x, start.y),
                "pick a start pose in free space",
            ));
        }
        let saved = (self.start, self.start_given);
        self.start = start;
        self.start_given = true;
        match self.flood(self.walls_cross_cells()) {
            Ok(r) if !r.cells.is_empty() => self.raster = r,
            _ => {
                (self.start, self.start_given) = saved;
                return Err(MapError::invalid(
                    At::new(&self.source, None),
                    "--start",
                    "is not inside the walls",
                    "pick a start pose in the map's free space",
                ));
            }
        }
        Ok(())
    }

    /// Adds a goal region (a `--goal` override); its centre must be in free space.
    pub fn add_goal(&mut self, goal: Region) -> Result<(), MapError> {
        let (cx, cy) = goal.centre();
        if !self.is_free(cx, cy, 0.0) {
            return Err(MapError::invalid(
                At::new(&self.source, None),
                "--goal",
                format!("has its centre ({cx:.3}, {cy:.3}) outside free space"),
                "pick a goal in the free space the start can reach",
            ));
        }
        self.goals.push(goal);
        Ok(())
    }

    /// Whether `(x, y)` lies in a goal region.
    pub fn in_goal(&self, x: f64, y: f64) -> bool {
        self.goals.iter().any(|g| g.contains(x, y))
    }

    /// `min_x, min_y, max_x, max_y` of the walls.
    pub fn bounds(&self) -> (f64, f64, f64, f64) {
        self.bounds
    }

    /// The wall segments.
    pub fn walls(&self) -> &[(P2, P2)] {
        &self.walls
    }

    /// Whether a disc of radius `radius` about `(x, y)` lies inside the bounds, in free space,
    /// and touches no wall: `dist((x, y), wall) > radius` for every wall.
    pub fn is_free(&self, x: f64, y: f64, radius: f64) -> bool {
        let p = P2::new(x, y);
        let (x0, y0, x1, y1) = self.bounds;
        if !(x - radius >= x0 && x + radius <= x1 && y - radius >= y0 && y + radius <= y1) {
            return false;
        }
        self.clear_of_walls(p, radius) && self.inside(p)
    }

    /// Whether a disc of radius `radius` moved in a straight line from `a` to `b` touches no
    /// wall and ends inside the bounds: the capsule test, `dist([a, b], wall) > radius` for
    /// every wall (see [`segment_segment_dist_sq`]). Exact at any speed, so nothing tunnels.
    pub(crate) fn path_is_free(&self, a: P2, b: P2, radius: f64) -> bool {
        let (x0, y0, x1, y1) = self.bounds;
        if !(b.x - radius >= x0 && b.x + radius <= x1 && b.y - radius >= y0 && b.y + radius <= y1) {
            return false;
        }
        let mid = P2::new((a.x + b.x) / 2.0, (a.y + b.y) / 2.0);
        let reach = (b - a).norm() / 2.0 + radius;
        let r_sq = radius * radius;
        let (lo, hi) = (P2::new(a.x.min(b.x), a.y.min(b.y)), P2::new(a.x.max(b.x), a.y.max(b.y)));
        let mut free = true;
        self.index.for_each_near(mid, reach, |w| {
            let (p, q) = self.walls[w as usize];
            if free && !segment_beyond_box(p, q, lo, hi, radius + BEYOND) && segment_segment_dist_sq(a, b, p, q) <= r_sq
            {
                free = false;
            }
        });
        free
    }

    /// A pose drawn uniformly from the free space of a disc of radius `radius`, heading
    /// uniform in `[−π, π)`.
    ///
    /// Rejection sampling: a free-space raster cell uniformly, a point uniformly in it, kept
    /// if [`Map::is_free`]. Every cell has the same area, so the kept points are uniform over
    /// the free space the cells cover; that is all of it when `radius ≥ h/√2` (h the cell
    /// side), because a free point whose cell centre is not inside is within `h/√2` of a wall.
    ///
    /// # Panics
    /// If no free point is found in a million tries (no room for the disc).
    pub fn random_free_pose(&self, rng: &mut impl Rng, radius: f64) -> Pose2 {
        let r = &self.raster;
        for _ in 0..1_000_000 {
            let c = r.cells[rng.random_range(0..r.cells.len())] as usize;
            let (ix, iy) = (c % r.nx, c / r.nx);
            let x = r.origin.x + (ix as f64 + rng.random::<f64>()) * r.h;
            let y = r.origin.y + (iy as f64 + rng.random::<f64>()) * r.h;
            if self.is_free(x, y, radius) {
                let theta = rng.random_range(-PI..PI);
                return Pose2::new(x, y, theta);
            }
        }
        panic!("map `{}`: no free pose for a disc of radius {radius} m in a million tries", self.name)
    }

    /// The area, m², of the free space where a disc of radius `radius` can stand, to the
    /// raster's resolution (free cell centres × cell area).
    pub fn free_area(&self, radius: f64) -> f64 {
        let r = &self.raster;
        let n = r.cells.iter().filter(|&&c| {
            let c = c as usize;
            let p = r.centre(c % r.nx, c / r.nx);
            let (x0, y0, x1, y1) = self.bounds;
            p.x - radius >= x0
                && p.x + radius <= x1
                && p.y - radius >= y0
                && p.y + radius <= y1
                && self.clear_of_walls(p, radius)
        });
        n.count() as f64 * r.h * r.h
    }

    pub(crate) fn wall_grid(&self) -> &SegmentGrid {
        &self.index
    }

    /// The walls a beam of range `range` can meet from `p`'s cell, by sector
    /// (`sectors.rs`); `None` outside the map's bounds, or if the index was made for
    /// another range (the first laser to ask sets it).
    pub(crate) fn sector_lists(&self, p: P2, range: f64) -> Option<&CellLists> {
        let (x0, y0, x1, y1) = self.bounds;
        let index = self.sectors.get_or_init(|| SectorIndex::new(P2::new(x0, y0), P2::new(x1, y1), range));
        if index.range() != range {
            return None;
        }
        index.lists(p, &self.walls, &self.index)
    }

    /// No wall within `radius` (`dist > radius`).
    fn clear_of_walls(&self, p: P2, radius: f64) -> bool {
        let r_sq = radius * radius;
        let mut clear = true;
        self.index.for_each_near(p, radius, |w| {
            let (a, b) = self.walls[w as usize];
            if clear && !segment_beyond_box(a, b, p, p, radius + BEYOND) && point_segment_dist_sq(p, a, b) <= r_sq {
                clear = false;
            }
        });
        clear
    }

    /// Inside the bounds and on no wall.
    fn point_is_clear(&self, p: P2) -> bool {
        let (x0, y0, x1, y1) = self.bounds;
        p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1 && self.clear_of_walls(p, 0.0)
    }

    /// Whether the straight path `a → b` crosses no wall.
    fn sees(&self, a: P2, b: P2) -> bool {
        let mid = P2::new((a.x + b.x) / 2.0, (a.y + b.y) / 2.0);
        let mut clear = true;
        self.index.for_each_near(mid, (b - a).norm() / 2.0, |w| {
            let (p, q) = self.walls[w as usize];
            if clear && segments_intersect(a, b, p, q) {
                clear = false;
            }
        });
        clear
    }

    /// In free space: sees a flooded cell centre of its 3 × 3 neighbourhood across no wall.
    fn inside(&self, p: P2) -> bool {
        let r = &self.raster;
        let (cx, cy) = r.cell_of(p);
        for iy in cy - 1..=cy + 1 {
            for ix in cx - 1..=cx + 1 {
                if ix < 0 || iy < 0 || ix >= r.nx as i64 || iy >= r.ny as i64 {
                    continue;
                }
                let (ix, iy) = (ix as usize, iy as usize);
                if r.inside[iy * r.nx + ix] && self.sees(p, r.centre(ix, iy)) {
                    return true;
                }
            }
        }
        false
    }

    /// Whether a wall may cross a raster cell's neighbours (so the flood must test the walls):
    /// yes unless every wall is a grid's cell edge (a grid alone, not simplified).
    fn walls_cross_cells(&self) -> bool {
        self.native_walls > 0 || self.grid.as_ref().is_none_or(|g| g.tolerance() > 0.0)
    }

    /// Floods free space over the raster from the start (or marks every free grid cell).
    /// `test_walls`: whether a step between neighbouring cells must be tested against the
    /// walls ([`Map::walls_cross_cells`]; not between free cells of a grid with no other walls
    /// and no simplification: its walls lie between free and blocked cells only). The raster has a ring of cells outside the
    /// bounds; if the flood reaches it the walls do not enclose the start (`Err`).
    fn flood(&self, test_walls: bool) -> Result<Raster, ()> {
        let (x0, y0, x1, y1) = self.bounds;
        let (origin, h) = match &self.grid {
            Some(g) => {
                // Align with the grid's cells, one cell beyond every wall.
                let kx = ((g.origin.x - x0) / g.h).ceil().max(0.0) + 1.0;
                let ky = ((g.origin.y - y0) / g.h).ceil().max(0.0) + 1.0;
                (P2::new(g.origin.x - kx * g.h, g.origin.y - ky * g.h), g.h)
            }
            None => {
                let h = NATIVE_RASTER.min((x1 - x0).min(y1 - y0) / 20.0);
                (P2::new(x0 - h, y0 - h), h)
            }
        };
        let nx = (((x1 - origin.x) / h).floor() as usize) + 2;
        let ny = (((y1 - origin.y) / h).floor() as usize) + 2;
        let mut r = Raster { origin, h, nx, ny, inside: vec![false; nx * ny], cells: Vec::new() };
        let centre =
            move |ix: usize, iy: usize| P2::new(origin.x + (ix as f64 + 0.5) * h, origin.y + (iy as f64 + 0.5) * h);
        // Whether a cell may be inside at all: a free grid cell, or any cell of a native map.
        let open = |ix: usize, iy: usize| -> bool { self.grid.as_ref().is_none_or(|g| g.is_free_at(centre(ix, iy))) };
        let mut queue = VecDeque::new();
        if self.start_given {
            let s = self.start.position();
            let (cx, cy) = r.cell_of(s);
            for iy in cy - 1..=cy + 1 {
                for ix in cx - 1..=cx + 1 {
                    if ix >= 0 && iy >= 0 && (ix as usize) < nx && (iy as usize) < ny {
                        let (ix, iy) = (ix as usize, iy as usize);
                        if open(ix, iy) && self.sees(s, centre(ix, iy)) && !r.inside[iy * nx + ix] {
                            r.inside[iy * nx + ix] = true;
                            queue.push_back((ix, iy));
                        }
                    }
                }
            }
        } else {
            for iy in 0..ny {
                for ix in 0..nx {
                    if open(ix, iy) {
                        r.inside[iy * nx + ix] = true;
                        queue.push_back((ix, iy));
                    }
                }
            }
        }
        while let Some((ix, iy)) = queue.pop_front() {
            let c = centre(ix, iy);
            let neighbours = [(ix.wrapping_sub(1), iy), (ix + 1, iy), (ix, iy.wrapping_sub(1)), (ix, iy + 1)];
            for (jx, jy) in neighbours {
                if jx >= nx || jy >= ny || r.inside[jy * nx + jx] || !open(jx, jy) {
                    continue;
                }
                if test_walls && !self.sees(c, centre(jx, jy)) {
                    continue;
                }
                r.inside[jy * nx + jx] = true;
                queue.push_back((jx, jy));
            }
        }
        let ring = |c: usize| {
            let (ix, iy) = (c % nx, c / nx);
            ix == 0 || iy == 0 || ix == nx - 1 || iy == ny - 1
        };
        if (0..nx * ny).any(|c| r.inside[c] && ring(c)) {
            return Err(());
        }
        r.cells = (0..nx * ny).filter(|&c| r.inside[c]).map(|c| c as u32).collect();
        Ok(r)
    }

    fn placeholder_start(&self) -> Pose2 {
        let r = &self.raster;
        let pick = r
            .cells
            .iter()
            .map(|&c| r.centre(c as usize % r.nx, c as usize / r.nx))
            .find(|p| self.clear_of_walls(*p, 0.25))
            .unwrap_or_else(|| r.centre(r.cells[0] as usize % r.nx, r.cells[0] as usize / r.nx));
        Pose2::new(pick.x, pick.y, 0.0)
    }
}

#[cfg(test)]
mod tests;
