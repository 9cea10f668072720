//! A uniform grid of segment lists: which walls can be near a point.
//!
//! The bounds are cut into square cells of side `cell`; each cell lists every wall that
//! passes within it (a conservative test: the wall's distance to the cell centre is at most
//! the cell's half-diagonal). A query for the walls within `r` of `p` visits the cells that
//! overlap the disc's bounding box and skips those farther than `r` from `p`, so it returns
//! every wall within `r` (and some beyond it), possibly more than once. The lists are one
//! flat array (compressed rows), so a query touches no heap beyond reading.
//!
//! [`SegmentGrid::cells_nearest_first`] visits the cells around a point in order of a lower
//! bound on their distance, from a table of cell offsets sorted once, so a caller (the laser)
//! can stop when nothing farther can matter.

use crate::geom::{P2, point_segment_dist_sq};
use std::ops::ControlFlow;

#[derive(Debug, Clone)]
pub(crate) struct SegmentGrid {
    min: P2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Cell `c`'s walls are `items[starts[c]..starts[c + 1]]`, `c = iy·nx + ix`.
    starts: Vec<u32>,
    items: Vec<u32>,
    /// The offsets `(di, dj)` with `|di|, |dj| ≤ NEAREST_REACH / cell + 1`, by
    /// [`Offset::bound`], then by `(dj, di)`.
    nearest: Vec<Offset>,
    mean_walls: f64,
}

/// How far [`SegmentGrid::cells_nearest_first`] reaches, m; farther queries visit the cells
/// unsorted.
const NEAREST_REACH: f64 = 16.0;

/// A cell `(ix + di, iy + dj)` relative to the cell `(ix, iy)` of a point.
#[derive(Debug, Clone, Copy)]
struct Offset {
    di: i32,
    dj: i32,
    /// `cell·√(max(|di| − 1, 0)² + max(|dj| − 1, 0)²)`: no point of the cell is nearer than
    /// this to any point of the cell `(ix, iy)`.
    bound: f64,
}

/// One cell of [`SegmentGrid::cells_nearest_first`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct CellVisit<'a> {
    /// A lower bound on the distance from the query point to this cell and to every cell
    /// visited after it.
    pub bound: f64,
    /// The cell's corners, lowest and highest.
    pub min: P2,
    pub max: P2,
    /// Its walls.
    pub walls: &'a [u32],
}

impl SegmentGrid {
    /// Indexes `walls` over the rectangle `min..max` with cells of side `cell`.
    pub fn build(walls: &[(P2, P2)], min: P2, max: P2, cell: f64) -> Self {
        let nx = (((max.x - min.x) / cell).ceil() as usize).max(1);
        let ny = (((max.y - min.y) / cell).ceil() as usize).max(1);
        let half_diag_sq = cell * cell / 2.0;
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        for (i, &(a, b)) in walls.iter().enumerate() {
            let (x0, x1) = (a.x.min(b.x), a.x.max(b.x));
            let (y0, y1) = (a.y.min(b.y), a.y.max(b.y));
            let ix0 = Self::clamp_index((x0 - min.x) / cell, nx);
            let ix1 = Self::clamp_index((x1 - min.x) / cell, nx);
            let iy0 = Self::clamp_index((y0 - min.y) / cell, ny);
            let iy1 = Self::clamp_index((y1 - min.y) / cell, ny);
            for iy in iy0..=iy1 {
                for ix in ix0..=ix1 {
                    let c = P2::new(min.x + (ix as f64 + 0.5) * cell, min.y + (iy as f64 + 0.5) * cell);
                    if point_segment_dist_sq(c, a, b) <= half_diag_sq * (1.0 + 1e-9) {
                        lists[iy * nx + ix].push(i as u32);
                    }
                }
            }
        }
        let mut starts = Vec::with_capacity(nx * ny + 1);
        let mut items = Vec::new();
        starts.push(0);
        for l in &lists {
            items.extend_from_slice(l);
            starts.push(items.len() as u32);
        }
        let reach = (NEAREST_REACH / cell).ceil() as i32 + 1;
        let mut nearest = Vec::with_capacity(((2 * reach + 1) * (2 * reach + 1)) as usize);
        for dj in -reach..=reach {
            for di in -reach..=reach {
                let gap = |d: i32| (d.abs() - 1).max(0) as f64;
                let bound = cell * (gap(di) * gap(di) + gap(dj) * gap(dj)).sqrt();
                nearest.push(Offset { di, dj, bound });
            }
        }
        nearest.sort_by(|a, b| a.bound.total_cmp(&b.bound).then((a.dj, a.di).cmp(&(b.dj, b.di))));
        let filled = starts.windows(2).filter(|w| w[1] > w[0]).count();
        let mean_walls = if filled == 0 { 0.0 } else { items.len() as f64 / filled as f64 };
        Self { min, cell, nx, ny, starts, items, nearest, mean_walls }
    }

    fn clamp_index(f: f64, n: usize) -> usize {
        if f <= 0.0 { 0 } else { (f as usize).min(n - 1) }
    }

    /// Calls `f` with the index of every wall within `r` of `p` (and perhaps some farther
    /// ones, and perhaps one wall several times).
    #[inline]
    pub(crate) fn for_each_near(&self, p: P2, r: f64, mut f: impl FnMut(u32)) {
        let _ = self.cells_near(p, r, |ix, iy| {
            let c = iy * self.nx + ix;
            for &w in &self.items[self.starts[c] as usize..self.starts[c + 1] as usize] {
                f(w);
            }
            ControlFlow::Continue(())
        });
    }

    /// The mean number of walls listed in a non-empty cell (0 for a grid with none).
    pub(crate) fn mean_walls(&self) -> f64 {
        self.mean_walls
    }

    /// Calls `f` with every non-empty cell within `r` of `p`, in order of
    /// [`CellVisit::bound`], until `f` breaks. Every wall within `r` of `p` is in one of them.
    /// If `r` is beyond the table's reach, the cells come unsorted, each with bound 0.
    pub(crate) fn cells_nearest_first(&self, p: P2, r: f64, mut f: impl FnMut(CellVisit<'_>) -> ControlFlow<()>) {
        let visit = |ix: usize, iy: usize, bound: f64| {
            let c = iy * self.nx + ix;
            let walls = &self.items[self.starts[c] as usize..self.starts[c + 1] as usize];
            let min = P2::new(self.min.x + ix as f64 * self.cell, self.min.y + iy as f64 * self.cell);
            CellVisit { bound, min, max: P2::new(min.x + self.cell, min.y + self.cell), walls }
        };
        if r > NEAREST_REACH {
            let _ = self.cells_near(p, r, |ix, iy| {
                let v = visit(ix, iy, 0.0);
                if v.walls.is_empty() { ControlFlow::Continue(()) } else { f(v) }
            });
            return;
        }
        // The point's cell, unclamped: a point outside the bounds still orders its cells right.
        let cx = ((p.x - self.min.x) / self.cell).floor() as i64;
        let cy = ((p.y - self.min.y) / self.cell).floor() as i64;
        for o in &self.nearest {
            if o.bound > r {
                return;
            }
            let (ix, iy) = (cx + o.di as i64, cy + o.dj as i64);
            if ix < 0 || iy < 0 || ix >= self.nx as i64 || iy >= self.ny as i64 {
                continue;
            }
            let v = visit(ix as usize, iy as usize, o.bound);
            if !v.walls.is_empty() && f(v).is_break() {
                return;
            }
        }
    }

    /// Calls `f` with every cell `(ix, iy)` whose box is within `r` of `p`, until it breaks.
    fn cells_near(&self, p: P2, r: f64, mut f: impl FnMut(usize, usize) -> ControlFlow<()>) -> ControlFlow<()> {
        let fx0 = (p.x - r - self.min.x) / self.cell;
        let fx1 = (p.x + r - self.min.x) / self.cell;
        let fy0 = (p.y - r - self.min.y) / self.cell;
        let fy1 = (p.y + r - self.min.y) / self.cell;
        if fx1 < 0.0 || fy1 < 0.0 || fx0 >= self.nx as f64 || fy0 >= self.ny as f64 {
            return ControlFlow::Continue(());
        }
        let ix0 = Self::clamp_index(fx0, self.nx);
        let ix1 = Self::clamp_index(fx1, self.nx);
        let iy0 = Self::clamp_index(fy0, self.ny);
        let iy1 = Self::clamp_index(fy1, self.ny);
        let r_sq = r * r;
        for iy in iy0..=iy1 {
            // Distance from p to the cell's box, by axis: 0 when p is within the slab.
            let by0 = self.min.y + iy as f64 * self.cell;
            let dy = (by0 - p.y).max(p.y - (by0 + self.cell)).max(0.0);
            for ix in ix0..=ix1 {
                let bx0 = self.min.x + ix as f64 * self.cell;
                let dx = (bx0 - p.x).max(p.x - (bx0 + self.cell)).max(0.0);
                if dx * dx + dy * dy <= r_sq {
                    f(ix, iy)?;
                }
            }
        }
        ControlFlow::Continue(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        // The index may return extra walls but must never miss one within the radius.
        #[test]
        fn never_misses_a_near_wall(
            walls in prop::collection::vec((0.0f64..20.0, 0.0f64..20.0, 0.0f64..20.0, 0.0f64..20.0), 1..40),
            px in -2.0f64..22.0, py in -2.0f64..22.0, r in 0.0f64..9.0, cell in 0.3f64..4.0,
        ) {
            let walls: Vec<(P2, P2)> = walls.into_iter().map(|(a, b, c, d)| (P2::new(a, b), P2::new(c, d))).collect();
            let g = SegmentGrid::build(&walls, P2::new(0.0, 0.0), P2::new(20.0, 20.0), cell);
            let mut seen = vec![false; walls.len()];
            g.for_each_near(P2::new(px, py), r, |w| seen[w as usize] = true);
            for (i, &(a, b)) in walls.iter().enumerate() {
                if point_segment_dist_sq(P2::new(px, py), a, b) <= r * r {
                    prop_assert!(seen[i], "wall {i} within {r} of ({px}, {py}) was missed");
                }
            }
        }

        // Nearest first: every wall within the radius comes in some cell, the bounds never
        // fall, and no cell is nearer than its bound.
        #[test]
        fn nearest_first_misses_nothing_and_keeps_its_bounds(
            walls in prop::collection::vec((0.0f64..20.0, 0.0f64..20.0, 0.0f64..20.0, 0.0f64..20.0), 1..40),
            px in -2.0f64..22.0, py in -2.0f64..22.0, r in 0.0f64..18.0, cell in 0.3f64..4.0,
        ) {
            let walls: Vec<(P2, P2)> = walls.into_iter().map(|(a, b, c, d)| (P2::new(a, b), P2::new(c, d))).collect();
            let g = SegmentGrid::build(&walls, P2::new(0.0, 0.0), P2::new(20.0, 20.0), cell);
            let p = P2::new(px, py);
            let mut seen = vec![false; walls.len()];
            let mut last = 0.0f64;
            let mut ok = Ok(());
            g.cells_nearest_first(p, r, |v| {
                let dx = (v.min.x - p.x).max(p.x - v.max.x).max(0.0);
                let dy = (v.min.y - p.y).max(p.y - v.max.y).max(0.0);
                if v.bound < last || v.bound > (dx * dx + dy * dy).sqrt() + 1e-12 || v.bound > r {
                    ok = Err(format!("bound {} after {last}, box at {}", v.bound, (dx * dx + dy * dy).sqrt()));
                }
                last = v.bound;
                for &w in v.walls {
                    seen[w as usize] = true;
                }
                ControlFlow::Continue(())
            });
            prop_assert!(ok.is_ok(), "{:?}", ok);
            for (i, &(a, b)) in walls.iter().enumerate() {
                if point_segment_dist_sq(p, a, b) <= r * r {
                    prop_assert!(seen[i], "wall {i} within {r} of ({px}, {py}) was missed");
                }
            }
        }
    }
}
