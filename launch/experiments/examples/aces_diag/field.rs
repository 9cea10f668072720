//! The geodesic distance to the goal, for the route length and each episode's nearest approach.

use soda_sim::Map;
use std::collections::BinaryHeap;

/// Geodesic distance (m) to the goal over a grid of free robot positions.
pub struct Field {
    x0: f64,
    y0: f64,
    h: f64,
    nx: usize,
    ny: usize,
    dist: Vec<f32>,
}

impl Field {
    pub fn new(map: &Map, clearance: f64, h: f64) -> Self {
        let (x0, y0, x1, y1) = map.bounds();
        let (nx, ny) = (((x1 - x0) / h).ceil() as usize, ((y1 - y0) / h).ceil() as usize);
        let centre = |i: usize| (x0 + ((i % nx) as f64 + 0.5) * h, y0 + ((i / nx) as f64 + 0.5) * h);
        let free: Vec<bool> = (0..nx * ny)
            .map(|i| {
                let (x, y) = centre(i);
                map.is_free(x, y, clearance)
            })
            .collect();
        let mut dist = vec![f32::INFINITY; nx * ny];
        let mut heap = BinaryHeap::new();
        for i in 0..nx * ny {
            let (x, y) = centre(i);
            if free[i] && map.in_goal(x, y) {
                dist[i] = 0.0;
                heap.push((std::cmp::Reverse(0u64), i));
            }
        }
        // Dijkstra in millimetres (integer keys), 8-connected.
        while let Some((std::cmp::Reverse(d), i)) = heap.pop() {
            if (d as f32) / 1000.0 > dist[i] + 1e-6 {
                continue;
            }
            let (ix, iy) = ((i % nx) as i64, (i / nx) as i64);
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)] {
                let (jx, jy) = (ix + dx, iy + dy);
                if jx < 0 || jy < 0 || jx >= nx as i64 || jy >= ny as i64 {
                    continue;
                }
                let j = jy as usize * nx + jx as usize;
                if !free[j] {
                    continue;
                }
                let step = if dx != 0 && dy != 0 { 1414 } else { 1000 } as u64 * (h * 1000.0) as u64 / 1000;
                let nd = d + step;
                if (nd as f32) / 1000.0 < dist[j] {
                    dist[j] = nd as f32 / 1000.0;
                    heap.push((std::cmp::Reverse(nd), j));
                }
            }
        }
        Self { x0, y0, h, nx, ny, dist }
    }
    /// The distance at (x, y): of its cell, else of the nearest reachable cell within 0.5 m.
    pub fn at(&self, x: f64, y: f64) -> f32 {
        let (cx, cy) = (((x - self.x0) / self.h).floor() as i64, ((y - self.y0) / self.h).floor() as i64);
        let mut best = f32::INFINITY;
        let r = (0.5 / self.h).ceil() as i64;
        for ring in 0..=r {
            for dy in -ring..=ring {
                for dx in -ring..=ring {
                    if dx.abs().max(dy.abs()) != ring {
                        continue;
                    }
                    let (jx, jy) = (cx + dx, cy + dy);
                    if jx < 0 || jy < 0 || jx >= self.nx as i64 || jy >= self.ny as i64 {
                        continue;
                    }
                    best = best.min(self.dist[jy as usize * self.nx + jx as usize]);
                }
            }
            if best.is_finite() {
                return best;
            }
        }
        best
    }
}
