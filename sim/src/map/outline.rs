//! A grid's walls with fewer segments: the boundary between free and non-free cells traced as
//! polylines, each simplified by Douglas–Peucker within a tolerance.
//!
//! **Tracing.** The boundary is made of unit cell edges whose two sides differ. At a vertex of
//! the cell lattice an even number of them meet: 2 (the boundary passes through) or 4 (two
//! cells touching at a corner only). Polylines run from 4-vertex to 4-vertex, and what is left
//! are closed loops; every unit edge lies on exactly one polyline, so a simplified polyline
//! still joins its ends and a loop stays closed: the walls keep every room shut.
//!
//! **Douglas–Peucker** (Douglas and Peucker 1973). A polyline `p₀ … pₙ` becomes `[p₀, pₙ]` if
//! every `pₖ` lies within `ε` of the segment `[p₀, pₙ]`; otherwise it splits at the farthest
//! `pₖ` (the first, on a tie) and both halves are simplified again. The distance is to the
//! segment, not its line, so a spike that doubles back is kept. A loop is first split at its
//! first vertex and the vertex farthest from it. Every kept vertex is a lattice vertex of the
//! boundary and every unit edge lies within `ε` of the wall that replaced it.
//!
//! **Exactly the same on every machine.** Vertices are integer lattice coordinates; a
//! distance test compares `cross² ≤ ε²·|b − a|²` (or the squared distance to an end) with
//! `ε` in cells, on integers that `f64` holds exactly, so which vertices are kept depends on
//! no rounding but that of `ε²`.

use crate::geom::P2;

/// Lattice directions, a bit each: east, north, west, south.
const E: u8 = 1;
const N: u8 = 2;
const W: u8 = 4;
const S: u8 = 8;
const DIRS: [u8; 4] = [E, N, W, S];

fn opposite(d: u8) -> u8 {
    match d {
        E => W,
        N => S,
        W => E,
        _ => N,
    }
}

/// The cell lattice's vertices `(i, j)`, `0 ≤ i ≤ nx`, `0 ≤ j ≤ ny`, each with the boundary's
/// unit edges that leave it (a bit per direction).
struct Lattice {
    nx: usize,
    edges: Vec<u8>,
}

impl Lattice {
    fn new(nx: usize, ny: usize, free: impl Fn(i64, i64) -> bool) -> Self {
        let mut l = Self { nx, edges: vec![0; (nx + 1) * (ny + 1)] };
        for j in 0..=ny {
            for i in 0..=nx {
                let (ii, jj) = (i as i64, j as i64);
                // The edge east of (i, j) separates cells (i, j − 1) and (i, j).
                if i < nx && free(ii, jj - 1) != free(ii, jj) {
                    l.link(i, j, E);
                }
                // The edge north of (i, j) separates cells (i − 1, j) and (i, j).
                if j < ny && free(ii - 1, jj) != free(ii, jj) {
                    l.link(i, j, N);
                }
            }
        }
        l
    }

    fn id(&self, i: usize, j: usize) -> usize {
        j * (self.nx + 1) + i
    }

    fn step(&self, (i, j): (usize, usize), d: u8) -> (usize, usize) {
        match d {
            E => (i + 1, j),
            N => (i, j + 1),
            W => (i - 1, j),
            _ => (i, j - 1),
        }
    }

    fn link(&mut self, i: usize, j: usize, d: u8) {
        let w = self.step((i, j), d);
        let (a, b) = (self.id(i, j), self.id(w.0, w.1));
        self.edges[a] |= d;
        self.edges[b] |= opposite(d);
    }

    /// Walks the boundary from `start` leaving by `d`, removing each edge it takes, until a
    /// vertex where 4 edges met (`hubs`) or a vertex with no edge left (a loop's start).
    fn walk(&mut self, start: (usize, usize), mut d: u8, hubs: &[bool]) -> Vec<(i64, i64)> {
        let mut v = start;
        let mut out = vec![(v.0 as i64, v.1 as i64)];
        loop {
            let w = self.step(v, d);
            let (a, b) = (self.id(v.0, v.1), self.id(w.0, w.1));
            self.edges[a] &= !d;
            self.edges[b] &= !opposite(d);
            out.push((w.0 as i64, w.1 as i64));
            v = w;
            let left = self.edges[b];
            if hubs[b] || left == 0 {
                return out;
            }
            d = left & left.wrapping_neg();
        }
    }
}

/// The boundary of the free cells of an `nx × ny` grid as polylines of lattice vertices (a
/// loop's last vertex is its first), in a fixed order: first those leaving 4-vertices, then
/// the loops, each from its lowest vertex (rows from the bottom, then columns).
fn trace(nx: usize, ny: usize, free: impl Fn(i64, i64) -> bool) -> Vec<Vec<(i64, i64)>> {
    let mut l = Lattice::new(nx, ny, free);
    let hubs: Vec<bool> = l.edges.iter().map(|&e| e.count_ones() == 4).collect();
    let mut out = Vec::new();
    for pass_hubs in [true, false] {
        for j in 0..=ny {
            for i in 0..=nx {
                let v = l.id(i, j);
                if hubs[v] != pass_hubs {
                    continue;
                }
                for d in DIRS {
                    if l.edges[v] & d != 0 {
                        out.push(l.walk((i, j), d, &hubs));
                    }
                }
            }
        }
    }
    out
}

/// Whether `p` lies within `eps` of segment `[a, b]`: `eps2 = eps²`, all in cells.
fn near(p: (i64, i64), a: (i64, i64), b: (i64, i64), eps2: f64) -> bool {
    let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
    let (px, py) = ((p.0 - a.0) as f64, (p.1 - a.1) as f64);
    let len2 = dx * dx + dy * dy;
    let dot = px * dx + py * dy;
    if dot <= 0.0 || len2 == 0.0 {
        return px * px + py * py <= eps2;
    }
    if dot >= len2 {
        let (qx, qy) = ((p.0 - b.0) as f64, (p.1 - b.1) as f64);
        return qx * qx + qy * qy <= eps2;
    }
    let cross = dx * py - dy * px;
    cross * cross <= eps2 * len2
}

/// Squared distance of `p` from segment `[a, b]`, scaled by `|b − a|²` where the foot falls
/// inside (so that it compares between points of one segment without a division).
fn far_key(p: (i64, i64), a: (i64, i64), b: (i64, i64)) -> f64 {
    let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
    let (px, py) = ((p.0 - a.0) as f64, (p.1 - a.1) as f64);
    let len2 = dx * dx + dy * dy;
    let dot = px * dx + py * dy;
    if dot <= 0.0 || len2 == 0.0 {
        (px * px + py * py) * len2.max(1.0)
    } else if dot >= len2 {
        let (qx, qy) = ((p.0 - b.0) as f64, (p.1 - b.1) as f64);
        (qx * qx + qy * qy) * len2
    } else {
        let cross = dx * py - dy * px;
        cross * cross
    }
}

/// Douglas–Peucker over `pts[first..=last]`: marks the vertices kept in `keep`.
fn douglas_peucker(pts: &[(i64, i64)], first: usize, last: usize, eps2: f64, keep: &mut [bool]) {
    keep[first] = true;
    keep[last] = true;
    let mut todo = vec![(first, last)];
    while let Some((s, e)) = todo.pop() {
        let (a, b) = (pts[s], pts[e]);
        if (s + 1..e).all(|k| near(pts[k], a, b, eps2)) {
            continue;
        }
        let mut far = s + 1;
        for k in s + 2..e {
            if far_key(pts[k], a, b) > far_key(pts[far], a, b) {
                far = k;
            }
        }
        keep[far] = true;
        todo.push((far, e));
        todo.push((s, far));
    }
}

/// The walls of an `nx × ny` grid of cells of side `h` whose lower-left corner is `origin`,
/// `free(i, j)` saying whether cell `(i, j)` is free: the boundary of the free cells, each
/// polyline simplified within `tolerance` metres (`> 0`).
pub(crate) fn simplified_walls(
    origin: P2,
    h: f64,
    nx: usize,
    ny: usize,
    tolerance: f64,
    free: impl Fn(i64, i64) -> bool,
) -> Vec<(P2, P2)> {
    let eps = tolerance / h;
    let eps2 = eps * eps;
    let at = |(i, j): (i64, i64)| P2::new(origin.x + i as f64 * h, origin.y + j as f64 * h);
    let mut walls = Vec::new();
    for pts in trace(nx, ny, free) {
        let last = pts.len() - 1;
        let mut keep = vec![false; pts.len()];
        if pts[0] == pts[last] {
            let far = (1..last).fold(1, |f, k| {
                let d = |q: (i64, i64)| (q.0 - pts[0].0).pow(2) + (q.1 - pts[0].1).pow(2);
                if d(pts[k]) > d(pts[f]) { k } else { f }
            });
            douglas_peucker(&pts, 0, far, eps2, &mut keep);
            douglas_peucker(&pts, far, last, eps2, &mut keep);
        } else {
            douglas_peucker(&pts, 0, last, eps2, &mut keep);
        }
        let kept: Vec<(i64, i64)> = pts.iter().zip(&keep).filter(|&(_, &k)| k).map(|(&p, _)| p).collect();
        walls.extend(kept.windows(2).map(|w| (at(w[0]), at(w[1]))));
    }
    walls
}

#[cfg(test)]
mod tests;
