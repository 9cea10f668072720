use super::*;
use proptest::prelude::*;

/// A grid of `nx × ny` cells from a flag per cell (row 0 at the bottom).
fn cells(nx: usize, ny: usize, free: &[bool]) -> impl Fn(i64, i64) -> bool + '_ {
    move |i, j| i >= 0 && j >= 0 && (i as usize) < nx && (j as usize) < ny && free[j as usize * nx + i as usize]
}

/// The boundary's unit edges, as lattice vertex pairs.
fn unit_edges(nx: usize, ny: usize, free: &impl Fn(i64, i64) -> bool) -> Vec<((i64, i64), (i64, i64))> {
    let mut out = Vec::new();
    for j in 0..=ny as i64 {
        for i in 0..=nx as i64 {
            if i < nx as i64 && free(i, j - 1) != free(i, j) {
                out.push(((i, j), (i + 1, j)));
            }
            if j < ny as i64 && free(i - 1, j) != free(i, j) {
                out.push(((i, j), (i, j + 1)));
            }
        }
    }
    out
}

fn dist(p: P2, (a, b): (P2, P2)) -> f64 {
    let (ab, ap) = (b - a, p - a);
    let t = (ap.dot(&ab) / ab.norm_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    (ap - ab * t).norm()
}

/// Free cells strictly below the diagonal of a `n × n` grid: a staircase of `n − 1` steps.
fn staircase(n: usize) -> Vec<bool> {
    (0..n * n).map(|c| c / n < c % n).collect()
}

#[test]
fn a_staircase_within_a_cell_becomes_one_wall() {
    let n = 10;
    let free = staircase(n);
    let walls = simplified_walls(P2::new(0.0, 0.0), 1.0, n, n, 1.0, cells(n, n, &free));
    assert_eq!(walls.len(), 3, "a triangle: the bottom, the right side and the diagonal: {walls:?}");
    assert!(
        walls.iter().any(|&(a, b)| dist(P2::new(1.0, 0.0), (a, b)) == 0.0 && dist(P2::new(10.0, 9.0), (a, b)) == 0.0),
        "the diagonal runs from the first step to the last: {walls:?}"
    );
    // The step corners off the diagonal are 1/√2 of a cell from it. Just under that, the
    // split comes at the first of them (ties go to the first), and the rest of the stairs lie
    // within 0.7 of a cell of the wall from there to the bottom.
    let under = simplified_walls(P2::new(0.0, 0.0), 1.0, n, n, 0.7, cells(n, n, &free));
    let corner = |x: f64, y: f64| P2::new(x, y);
    assert_eq!(
        under,
        [
            (corner(1.0, 0.0), corner(10.0, 0.0)),
            (corner(10.0, 0.0), corner(10.0, 9.0)),
            (corner(10.0, 9.0), corner(9.0, 9.0)),
            (corner(9.0, 9.0), corner(1.0, 0.0)),
        ]
    );
    // A lattice point off a wall between lattice points a and b is at least 1/|b − a| from
    // it (here ≥ 1/√162): a tolerance below that keeps every step, two walls each.
    let tight = simplified_walls(P2::new(0.0, 0.0), 1.0, n, n, 0.05, cells(n, n, &free));
    assert_eq!(tight.len(), 2 + 2 * (n - 1), "{tight:?}");
}

#[test]
fn walls_are_placed_on_the_grid_in_metres() {
    // One free cell of side 0.5 at (1, 2): its four edges, whatever the tolerance below a cell.
    let free = [true];
    let mut walls = simplified_walls(P2::new(1.0, 2.0), 0.5, 1, 1, 0.2, cells(1, 1, &free));
    walls.sort_by(|a, b| (a.0.x, a.0.y, a.1.x, a.1.y).partial_cmp(&(b.0.x, b.0.y, b.1.x, b.1.y)).unwrap());
    let corners: Vec<P2> = walls.iter().flat_map(|&(a, b)| [a, b]).collect();
    for c in [P2::new(1.0, 2.0), P2::new(1.5, 2.0), P2::new(1.5, 2.5), P2::new(1.0, 2.5)] {
        assert_eq!(corners.iter().filter(|&&p| p == c).count(), 2, "corner {c:?} ends two walls: {walls:?}");
    }
    assert_eq!(walls.len(), 4);
}

#[test]
fn cells_touching_at_a_corner_keep_their_four_walls_each() {
    // A checkerboard pair: the boundary meets itself at the shared corner (a 4-vertex).
    let free = [true, false, false, true];
    let walls = simplified_walls(P2::new(0.0, 0.0), 1.0, 2, 2, 0.5, cells(2, 2, &free));
    assert_eq!(walls.len(), 8, "{walls:?}");
}

/// Walls whose ends meet in pairs: every point is the end of an even number of walls.
fn closed(walls: &[(P2, P2)]) -> bool {
    let mut ends: Vec<(u64, u64)> =
        walls.iter().flat_map(|&(a, b)| [a, b]).map(|p| (p.x.to_bits(), p.y.to_bits())).collect();
    ends.sort_unstable();
    ends.chunk_by(|a, b| a == b).all(|run| run.len() % 2 == 0)
}

proptest! {
    /// On random grids: the walls are closed (no room opens), every wall ends on a vertex of
    /// the boundary, every unit edge lies within the tolerance of some wall, and there are
    /// never more walls than the cell edges' maximal runs would need unit edges.
    #[test]
    fn simplified_walls_stay_closed_and_within_the_tolerance(
        nx in 1usize..14,
        ny in 1usize..14,
        bits in proptest::collection::vec(any::<bool>(), 14 * 14),
        tolerance in 0.05f64..2.0,
    ) {
        let free = &bits[..nx * ny];
        let f = cells(nx, ny, free);
        let walls = simplified_walls(P2::new(-3.0, 2.0), 0.5, nx, ny, tolerance * 0.5, &f);
        let edges = unit_edges(nx, ny, &f);
        prop_assert!(closed(&walls), "{walls:?}");
        prop_assert!(walls.len() <= edges.len());
        let at = |(i, j): (i64, i64)| P2::new(-3.0 + i as f64 * 0.5, 2.0 + j as f64 * 0.5);
        let vertices: Vec<P2> = edges.iter().flat_map(|&(a, b)| [at(a), at(b)]).collect();
        for &(a, b) in &walls {
            prop_assert!(vertices.contains(&a) && vertices.contains(&b), "{a:?}–{b:?} ends off the boundary");
        }
        for &(a, b) in &edges {
            for p in [at(a), at(b), P2::from((at(a).coords + at(b).coords) / 2.0)] {
                let d = walls.iter().map(|&w| dist(p, w)).fold(f64::INFINITY, f64::min);
                prop_assert!(d <= tolerance * 0.5 + 1e-9, "{p:?} is {d} m from every wall");
            }
        }
    }
}
