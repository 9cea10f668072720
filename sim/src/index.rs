//! A uniform grid of segment lists: which walls can be near a point.
//!
//! The bounds are cut into square cells of side `cell`; each cell lists every wall that
//! passes within it (a conservative test: the wall's distance to the cell centre is at most
//! the cell's half-diagonal). A query for the walls within `r` of `p` visits the cells that
//! overlap the disc's bounding box and skips those farther than `r` from `p`, so it returns
//! every wall within `r` (and some beyond it), possibly more than once. The lists are one
//! flat array (compressed rows), so a query touches no heap beyond reading.

use crate::geom::{P2, point_segment_dist_sq};

#[derive(Debug, Clone)]
pub(crate) struct SegmentGrid {
    min: P2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Cell `c`'s walls are `items[starts[c]..starts[c + 1]]`, `c = iy·nx + ix`.
    starts: Vec<u32>,
    items: Vec<u32>,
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
        Self { min, cell, nx, ny, starts, items }
    }

    fn clamp_index(f: f64, n: usize) -> usize {
        if f <= 0.0 { 0 } else { (f as usize).min(n - 1) }
    }

    /// Calls `f` with the index of every wall within `r` of `p` (and perhaps some farther
    /// ones, and perhaps one wall several times).
    #[inline]
    pub fn for_each_near(&self, p: P2, r: f64, mut f: impl FnMut(u32)) {
        let fx0 = (p.x - r - self.min.x) / self.cell;
        let fx1 = (p.x + r - self.min.x) / self.cell;
        let fy0 = (p.y - r - self.min.y) / self.cell;
        let fy1 = (p.y + r - self.min.y) / self.cell;
        if fx1 < 0.0 || fy1 < 0.0 || fx0 >= self.nx as f64 || fy0 >= self.ny as f64 {
            return;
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
                if dx * dx + dy * dy > r_sq {
                    continue;
                }
                let c = iy * self.nx + ix;
                for &w in &self.items[self.starts[c] as usize..self.starts[c + 1] as usize] {
                    f(w);
                }
            }
        }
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
    }
}
