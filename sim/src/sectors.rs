//! The walls a beam can meet from each small cell of the map, in each sector of directions,
//! nearest first: the laser's index on maps of many short walls (SLAM grids).
//!
//! The map is cut into square cells of side [`CELL`]; the directions into [`SECTORS`] equal
//! sectors of the full turn, sector `s` holding world angles `[s·w, (s+1)·w)`, `w = 2π/SECTORS`.
//! Cell `c`'s list for sector `s` holds every wall that some ray from a point of `c`, with a
//! direction in `s`, can meet within `range`, with `d`, a lower bound on the distance from any
//! point of `c` to the wall, sorted by `d`. A beam from `c` in `s` whose range is already at most
//! some wall's `d` can be lowered by no wall from that one on: so a scan walks each sector's
//! list only until its beams' ranges are all that short.
//!
//! Both tests are conservative, with margins far above rounding: the cell is widened by
//! [`MARGIN`] (a robot on its edge, by rounding, is in it), the sector by [`MARGIN`] rad (a beam on
//! its edge, by rounding, is in it), `range` likewise, and `d` lowered as the laser lowers its
//! bounds. A wall is kept if the directions from the cell to it overlap the sector and it comes
//! within `range` of the cell (both parts need not hold for the same pair of points: a superset
//! of the walls is still exact). The lists only pick which walls a scan sweeps, so a scan's
//! ranges do not depend on them.
//!
//! A cell's lists are built the first time a scan is cast from it (a robot visits a small part
//! of a building), once, whichever thread asks first.

use crate::geom::{P2, V2, box_segment_dist, wrap_angle};
use crate::index::SegmentGrid;
use std::f64::consts::{FRAC_1_SQRT_2, TAU};
use std::sync::OnceLock;

/// Cell side, m.
pub(crate) const CELL: f64 = 0.5;
/// Sectors of the full turn.
pub(crate) const SECTORS: usize = 32;
/// Widening of cells (m), sectors (rad) and range (m): far above any rounding of the cast.
const MARGIN: f64 = 1e-6;

/// The index over a map's bounds, for one laser range.
#[derive(Debug, Clone)]
pub(crate) struct SectorIndex {
    min: P2,
    nx: usize,
    ny: usize,
    range: f64,
    cells: Vec<OnceLock<CellLists>>,
}

/// One cell's lists: sector `s`'s entries are `entries[starts[s]..starts[s + 1]]`, nearest first.
#[derive(Debug, Clone)]
pub(crate) struct CellLists {
    starts: [u32; SECTORS + 1],
    entries: Vec<Entry>,
}

/// A wall of a sector's list, and a lower bound on its distance from every point of the cell
/// (rounded down to `f32`: eight bytes an entry).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Entry {
    pub bound: f32,
    pub wall: u32,
}

impl CellLists {
    /// Sector `s`'s entries, nearest first.
    #[inline(always)]
    pub fn sector(&self, s: usize) -> &[Entry] {
        &self.entries[self.starts[s] as usize..self.starts[s + 1] as usize]
    }
}

impl SectorIndex {
    /// An index over `min..max` for a laser of range `range`; no cell built yet.
    pub fn new(min: P2, max: P2, range: f64) -> Self {
        let nx = (((max.x - min.x) / CELL).ceil() as usize).max(1);
        let ny = (((max.y - min.y) / CELL).ceil() as usize).max(1);
        Self { min, nx, ny, range, cells: (0..nx * ny).map(|_| OnceLock::new()).collect() }
    }

    pub fn range(&self) -> f64 {
        self.range
    }

    /// The lists of the cell holding `p`, built now if this is the first ask; `None` outside
    /// the bounds.
    #[inline]
    pub fn lists(&self, p: P2, walls: &[(P2, P2)], grid: &SegmentGrid) -> Option<&CellLists> {
        let (fx, fy) = ((p.x - self.min.x) / CELL, (p.y - self.min.y) / CELL);
        if !(fx >= 0.0 && fy >= 0.0) {
            return None;
        }
        let (ix, iy) = (fx as usize, fy as usize);
        if ix >= self.nx || iy >= self.ny {
            return None;
        }
        Some(self.cells[iy * self.nx + ix].get_or_init(|| self.build(ix, iy, walls, grid)))
    }

    /// Cell `(ix, iy)`'s lists.
    fn build(&self, ix: usize, iy: usize, walls: &[(P2, P2)], grid: &SegmentGrid) -> CellLists {
        let lo = P2::new(self.min.x + ix as f64 * CELL - MARGIN, self.min.y + iy as f64 * CELL - MARGIN);
        let hi = P2::new(lo.x + CELL + 2.0 * MARGIN, lo.y + CELL + 2.0 * MARGIN);
        let centre = P2::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0);
        let reach = self.range + MARGIN;
        let mut near = Vec::new();
        grid.for_each_near(centre, reach + (CELL + 2.0 * MARGIN) * FRAC_1_SQRT_2 + 1e-3, |w| near.push(w));
        near.sort_unstable();
        near.dedup();
        let corners = [lo, P2::new(hi.x, lo.y), hi, P2::new(lo.x, hi.y)];
        let width = TAU / SECTORS as f64;
        let mut entries: Vec<(usize, f64, u32)> = Vec::new();
        for w in near {
            let (a, b) = walls[w as usize];
            let d = box_segment_dist(lo, hi, a, b);
            if d > reach {
                continue;
            }
            let bound = d * (1.0 - 1e-9) - 1e-9;
            let Some((from, to)) = directions(&corners, a, b, d) else {
                for s in 0..SECTORS {
                    entries.push((s, bound, w));
                }
                continue;
            };
            // Sectors overlapping [from, to] (to − from < 2π), counted from the sector of `from`.
            let first = (from / width).floor() as i64;
            let last = (to / width).floor() as i64;
            for s in first..=last.min(first + SECTORS as i64 - 1) {
                entries.push((s.rem_euclid(SECTORS as i64) as usize, bound, w));
            }
        }
        entries.sort_unstable_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)).then(x.2.cmp(&y.2)));
        let mut lists = CellLists { starts: [0; SECTORS + 1], entries: Vec::with_capacity(entries.len()) };
        let mut s = 0;
        for (i, &(sector, bound, w)) in entries.iter().enumerate() {
            while s < sector {
                s += 1;
                lists.starts[s] = i as u32;
            }
            lists.entries.push(Entry { bound: round_down(bound), wall: w });
        }
        while s < SECTORS {
            s += 1;
            lists.starts[s] = entries.len() as u32;
        }
        lists
    }
}

/// The greatest `f32` at most `x`.
fn round_down(x: f64) -> f32 {
    let r = x as f32;
    if (r as f64) <= x { r } else { r.next_down() }
}

/// The world angles `[from, to]` (rad, widened by [`MARGIN`]) of the directions from points of the
/// box with `corners` to points of the segment `[a, b]`, at distance `d` from it; `None` if the
/// segment touches the box (every direction). The directions `q − p` form the convex polygon
/// `[a, b] ⊕ (−box)`, whose vertices are among `e − corner`; away from the origin it subtends
/// less than a half turn, so its angles run from the least to the greatest of its vertices'
/// angles taken relative to any one of them.
fn directions(corners: &[P2; 4], a: P2, b: P2, d: f64) -> Option<(f64, f64)> {
    if d <= MARGIN {
        return None;
    }
    let vs: [V2; 8] = std::array::from_fn(|i| [a, b][i / 4] - corners[i % 4]);
    let reference = vs[0].y.atan2(vs[0].x);
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for v in &vs[1..] {
        let rel = wrap_angle(v.y.atan2(v.x) - reference);
        lo = lo.min(rel);
        hi = hi.max(rel);
    }
    let from = (reference + lo - MARGIN).rem_euclid(TAU);
    Some((from, from + (hi - lo) + 2.0 * MARGIN))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Every direction from a point of the box to a point of the wall lies in
        /// `[from, to]` (modulo a turn), and the interval is no wider than a half turn.
        #[test]
        fn directions_cover_every_direction_from_the_box_to_the_wall(
            x0 in -3.0f64..3.0, y0 in -3.0f64..3.0,
            ax in -6.0f64..6.0, ay in -6.0f64..6.0, bx in -6.0f64..6.0, by in -6.0f64..6.0,
        ) {
            let (lo, hi) = (P2::new(x0, y0), P2::new(x0 + CELL, y0 + CELL));
            let (a, b) = (P2::new(ax, ay), P2::new(bx, by));
            let d = box_segment_dist(lo, hi, a, b);
            let corners = [lo, P2::new(hi.x, lo.y), hi, P2::new(lo.x, hi.y)];
            match directions(&corners, a, b, d) {
                None => prop_assert!(d <= MARGIN),
                Some((from, to)) => {
                    prop_assert!((0.0..TAU).contains(&from) && to - from < std::f64::consts::PI + 3.0 * MARGIN);
                    for i in 0..25 {
                        for j in 0..=20 {
                            let p = P2::new(lo.x + CELL * (i % 5) as f64 / 4.0, lo.y + CELL * (i / 5) as f64 / 4.0);
                            let q = a + (b - a) * (j as f64 / 20.0);
                            let angle = (q.y - p.y).atan2(q.x - p.x);
                            prop_assert!((angle - from).rem_euclid(TAU) <= to - from, "{angle} not in [{from}, {to}]");
                        }
                    }
                }
            }
        }
    }
}
