//! Planar geometry: poses and the three segment queries everything else is built on.
//!
//! Every geometric question the simulator asks has its one home here:
//! [`point_segment_dist_sq`] (is a disc clear of a wall?), [`segment_segment_dist_sq`]
//! (is a swept disc, a capsule, clear of a wall?), [`segments_intersect`] (does a straight
//! path cross a wall?) and [`RayWall`] (where does a laser beam meet a wall?).
//! Everything is `f64`; walls are closed segments with no thickness.

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

/// A point of the world, metres.
pub type P2 = Point2<f64>;
/// A displacement, metres.
pub type V2 = Vector2<f64>;

/// A robot pose: position in metres, heading `theta` in radians counter-clockwise from +x (east).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose2 {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

impl Pose2 {
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }

    /// A pose whose heading is given in degrees (the unit maps are written in).
    pub fn from_degrees(x: f64, y: f64, theta_deg: f64) -> Self {
        Self { x, y, theta: wrap_angle(theta_deg.to_radians()) }
    }

    pub fn position(&self) -> P2 {
        P2::new(self.x, self.y)
    }

    /// Whether `other` is this pose to the bit (so `-0.0` is not `0.0`).
    pub(crate) fn same_bits(&self, other: Pose2) -> bool {
        (self.x.to_bits(), self.y.to_bits(), self.theta.to_bits())
            == (other.x.to_bits(), other.y.to_bits(), other.theta.to_bits())
    }
}

/// Wraps an angle into `(−π, π]`.
pub(crate) fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > -PI && a <= PI {
        return a;
    }
    let w = a - TAU * ((a + PI) / TAU).floor(); // in [−π, π)
    if w <= -PI { w + TAU } else { w }
}

/// The scalar cross product `a × b = a.x b.y − a.y b.x` (twice the signed area of the triangle 0, a, b).
#[inline(always)]
pub fn cross(a: V2, b: V2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Squared distance from `p` to the closed segment `[a, b]`.
///
/// With `e = b − a`, the closest point is `a + t*·e`, `t* = clamp((p − a)·e / |e|², 0, 1)`;
/// a degenerate segment (`|e| = 0`) is the point `a`.
#[inline]
pub fn point_segment_dist_sq(p: P2, a: P2, b: P2) -> f64 {
    let e = b - a;
    let ap = p - a;
    let ee = e.norm_squared();
    let t = if ee > 0.0 { (ap.dot(&e) / ee).clamp(0.0, 1.0) } else { 0.0 };
    (ap - e * t).norm_squared()
}

/// Distance from the closed axis-aligned box `lo..hi` to the closed segment `[a, b]`.
///
/// Zero if the segment meets the box: clipped to the slabs `lo.x ≤ x ≤ hi.x` and
/// `lo.y ≤ y ≤ hi.y` (Liang–Barsky), some part of `a + t·(b − a)`, `t ∈ [0, 1]`, remains. Else
/// two disjoint convex polygons are nearest at a vertex of one: the least of the ends'
/// distances to the box (`|max(lo − e, 0, e − hi)|`) and the corners' distances to the segment.
pub(crate) fn box_segment_dist(lo: P2, hi: P2, a: P2, b: P2) -> f64 {
    let e = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (o, d, l, h) in [(a.x, e.x, lo.x, hi.x), (a.y, e.y, lo.y, hi.y)] {
        if d == 0.0 {
            if o < l || o > h {
                t0 = 1.0;
                t1 = 0.0;
            }
        } else {
            let (u, v) = ((l - o) / d, (h - o) / d);
            t0 = t0.max(u.min(v));
            t1 = t1.min(u.max(v));
        }
    }
    if t0 <= t1 {
        return 0.0;
    }
    let to_box = |q: P2| V2::new((lo.x - q.x).max(0.0).max(q.x - hi.x), (lo.y - q.y).max(0.0).max(q.y - hi.y)).norm();
    let corners = [lo, P2::new(hi.x, lo.y), hi, P2::new(lo.x, hi.y)];
    corners.iter().map(|&c| point_segment_dist_sq(c, a, b).sqrt()).fold(to_box(a).min(to_box(b)), f64::min)
}

/// Whether the segment `[a, b]` lies more than `r` from every point of the box `lo..hi`, by a
/// test on the axes alone: its bounding box and `lo..hi`, each widened by `r`, are disjoint in `x`
/// or in `y`. A gap along one axis bounds the Euclidean distance below (`|u − v| ≥ |u.x −
/// v.x|`), so a `true` is sure; a `false` decides nothing. Four comparisons: the cheap rejection
/// before an exact distance.
#[inline(always)]
pub(crate) fn segment_beyond_box(a: P2, b: P2, lo: P2, hi: P2, r: f64) -> bool {
    a.x.max(b.x) < lo.x - r || a.x.min(b.x) > hi.x + r || a.y.max(b.y) < lo.y - r || a.y.min(b.y) > hi.y + r
}

/// Whether the closed segments `[p, q]` and `[a, b]` share a point.
///
/// Orientation test: with `o(u, v, w) = sign((v − u) × (w − u))`, proper crossings have
/// `o(p,q,a) ≠ o(p,q,b)` and `o(a,b,p) ≠ o(a,b,q)`; a zero orientation means a collinear
/// endpoint, which touches iff it lies within the other segment's bounding box.
pub fn segments_intersect(p: P2, q: P2, a: P2, b: P2) -> bool {
    let d1 = cross(q - p, a - p);
    let d2 = cross(q - p, b - p);
    let d3 = cross(b - a, p - a);
    let d4 = cross(b - a, q - a);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    let within =
        |u: P2, v: P2, w: P2| w.x >= u.x.min(v.x) && w.x <= u.x.max(v.x) && w.y >= u.y.min(v.y) && w.y <= u.y.max(v.y);
    (d1 == 0.0 && within(p, q, a))
        || (d2 == 0.0 && within(p, q, b))
        || (d3 == 0.0 && within(a, b, p))
        || (d4 == 0.0 && within(a, b, q))
}

/// Squared distance between the closed segments `[p, q]` and `[a, b]`.
///
/// Zero if they intersect; otherwise the minimum is attained at an endpoint of one of them,
/// so it is the least of the four endpoint-to-segment distances. A disc of radius `r` swept
/// from `p` to `q` (a capsule) touches the wall `[a, b]` iff this is `≤ r²`.
pub fn segment_segment_dist_sq(p: P2, q: P2, a: P2, b: P2) -> f64 {
    if segments_intersect(p, q, a, b) {
        return 0.0;
    }
    point_segment_dist_sq(p, a, b)
        .min(point_segment_dist_sq(q, a, b))
        .min(point_segment_dist_sq(a, p, q))
        .min(point_segment_dist_sq(b, p, q))
}

/// A wall from `a` to `b`, `a + s·e` with `e = b − a`, `s ∈ [0, 1]`, prepared for many rays
/// `o + t·d` (`t ≥ 0`) from one origin `o` (`a` and `b` given as `a − o` and `b − o`).
///
/// Solving `t·d = a + s·e` by crossing with `e` and with `d`: `t = (a × e) / (d × e)` and
/// `s = (a × d) / (d × e)`. The numerator `n = a × e` is the same for every ray, so the wall
/// is oriented (its ends swapped if need be) to make `n > 0`; then a ray meets it iff
/// `d × e > 0` and `0 ≤ s ≤ 1`, at `t = n / (d × e)`, nearer than `best` iff `t < best`.
/// `0 ≤ s ≤ 1` is tested as `a × d ≥ 0 ≥ b × d` (`1 − s = −(b × d) / (d × e)`): on which
/// side of the ray each end lies, computed from that end alone, so two walls that share an end
/// agree on its side to the bit and no ray slips between them through the corner (with
/// `s ≤ 1` tested as `a × d ≤ d × e`, rounding could put the end on one side for one wall and
/// on the other for the other). Comparing the rounded `t` itself makes the least `t` over a
/// set of walls the same in whatever order they come; dividing for every ray and selecting,
/// with no branch, lets a sweep over many rays run in vector lanes. A ray parallel to the wall
/// (`d × e = 0`) misses it (a beam grazing along a wall meets the walls at its ends), and so
/// does every ray when `o` is on the wall's line (`n = 0`).
#[derive(Debug, Clone, Copy)]
pub struct RayWall {
    a: V2,
    b: V2,
    e: V2,
    n: f64,
}

impl RayWall {
    /// The wall from `a − o` to `b − o`.
    #[inline(always)]
    pub fn new(a: V2, b: V2) -> Self {
        let e = b - a;
        let n = cross(a, e);
        if n < 0.0 { Self { a: b, b: a, e: -e, n: -n } } else { Self { a, b, e, n } }
    }

    /// `best`, or the distance along `d` (a unit vector) to the wall where that is less.
    #[inline(always)]
    pub fn lower(&self, d: V2, best: f64) -> f64 {
        let den = cross(d, self.e);
        let (sa, sb) = (cross(self.a, d), cross(self.b, d));
        let t = self.n / den;
        // `&`, not `&&`: every test evaluated, so the choice is a select.
        if (self.n > 0.0) & (den > 0.0) & (sa >= 0.0) & (sb <= 0.0) & (t < best) { t } else { best }
    }

    /// [`Self::lower`] of four rays `(c[i], s[i])` with `best[i]`, in AVX lanes: the same IEEE
    /// operations in the same order lane by lane (no fused multiply-add), so the same bits.
    /// Written with intrinsics so the laser's chunks of four compile to one vector each,
    /// whatever the loop around them.
    ///
    /// # Safety
    /// The CPU must have AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    #[inline]
    pub unsafe fn lower4(
        &self,
        c: std::arch::x86_64::__m256d,
        s: std::arch::x86_64::__m256d,
        best: std::arch::x86_64::__m256d,
    ) -> std::arch::x86_64::__m256d {
        use std::arch::x86_64::*;
        let (ex, ey) = (_mm256_set1_pd(self.e.x), _mm256_set1_pd(self.e.y));
        let (ax, ay) = (_mm256_set1_pd(self.a.x), _mm256_set1_pd(self.a.y));
        let (bx, by) = (_mm256_set1_pd(self.b.x), _mm256_set1_pd(self.b.y));
        let (n, zero) = (_mm256_set1_pd(self.n), _mm256_setzero_pd());
        // den = d × e = d.x e.y − d.y e.x; sa = a × d = a.x d.y − a.y d.x, sb = b × d; t = n / den.
        let den = _mm256_sub_pd(_mm256_mul_pd(c, ey), _mm256_mul_pd(s, ex));
        let sa = _mm256_sub_pd(_mm256_mul_pd(ax, s), _mm256_mul_pd(ay, c));
        let sb = _mm256_sub_pd(_mm256_mul_pd(bx, s), _mm256_mul_pd(by, c));
        let t = _mm256_div_pd(n, den);
        // Ordered, non-signalling comparisons: false on NaN, as `>`, `>=`, `<=` and `<` are.
        let hit = _mm256_and_pd(
            _mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(n, zero), _mm256_cmp_pd::<_CMP_GT_OQ>(den, zero)),
            _mm256_and_pd(
                _mm256_and_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(sa, zero), _mm256_cmp_pd::<_CMP_LE_OQ>(sb, zero)),
                _mm256_cmp_pd::<_CMP_LT_OQ>(t, best),
            ),
        );
        _mm256_blendv_pd(best, t, hit)
    }

    /// [`Self::lower`] of every beam `k` with direction `(cos[k], sin[k])`, into `out[k]`.
    /// Lane-wise IEEE operations and selects, so the loop vectorises to any width with the
    /// same bits.
    #[inline(always)]
    pub(crate) fn lower_each(&self, cos: &[f64], sin: &[f64], out: &mut [f64]) {
        for ((&c, &s), o) in cos.iter().zip(sin).zip(out) {
            *o = self.lower(V2::new(c, s), *o);
        }
    }
}

/// `atan2(y, x)` to within 0.0016 rad, in `[−π, π]`, on the same side of the branch cut as
/// the exact value (the sign of the result is the sign of `y`).
///
/// Used only to choose which laser beams a wall can meet, with a one-beam margin (beams are
/// 0.0175 rad apart), so it never decides a range. atan z ≈ π/4·z − z(|z| − 1)(0.2447 + 0.0663|z|)
/// on `|z| ≤ 1` (Rajan et al., IEEE Signal Processing Magazine 2006), extended by octant symmetry.
#[inline(always)]
pub fn fast_atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    let ax = x.abs();
    let ay = y.abs();
    if ax == 0.0 && ay == 0.0 {
        return 0.0;
    }
    let (z, swap) = if ay <= ax { (ay / ax, false) } else { (ax / ay, true) };
    let mut a = FRAC_PI_4 * z - z * (z - 1.0) * (0.2447 + 0.0663 * z);
    if swap {
        a = FRAC_PI_2 - a;
    }
    if x < 0.0 {
        a = PI - a;
    }
    if y < 0.0 { -a } else { a }
}

/// [`fast_atan2`] by selects instead of branches, the same bits: one division, the smaller of
/// `|x|` and `|y|` over the larger (the quotient `fast_atan2` takes in either branch), and
/// every case's value computed and picked, so a loop over it vectorises.
#[inline(always)]
pub(crate) fn fast_atan2_lanes(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let z = if swap { ax } else { ay } / if swap { ay } else { ax };
    let a = FRAC_PI_4 * z - z * (z - 1.0) * (0.2447 + 0.0663 * z);
    let a = if swap { FRAC_PI_2 - a } else { a };
    let a = if x < 0.0 { PI - a } else { a };
    let a = if y < 0.0 { -a } else { a };
    if ax == 0.0 && ay == 0.0 { 0.0 } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    #[test]
    fn wrap_angle_lands_in_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(2.5 * PI) - 0.5 * PI).abs() < 1e-12);
        assert!((wrap_angle(-2.5 * PI) + 0.5 * PI).abs() < 1e-12);
    }

    #[test]
    fn fast_atan2_by_selects_has_its_bits_on_the_axes_and_diagonals() {
        let v = [0.0, -0.0, 1.0, -1.0, 2.5, -2.5, 1e-300, -1e-300, f64::MIN_POSITIVE / 4.0, 1e300];
        for y in v {
            for x in v {
                assert_eq!(fast_atan2_lanes(y, x).to_bits(), fast_atan2(y, x).to_bits(), "atan2({y}, {x})");
            }
        }
    }

    #[test]
    fn point_segment_distance_at_interior_end_and_degenerate() {
        let a = P2::new(0.0, 0.0);
        let b = P2::new(2.0, 0.0);
        assert_eq!(point_segment_dist_sq(P2::new(1.0, 3.0), a, b), 9.0);
        assert_eq!(point_segment_dist_sq(P2::new(5.0, 4.0), a, b), 9.0 + 16.0);
        assert_eq!(point_segment_dist_sq(P2::new(-1.0, 0.0), a, a), 1.0);
    }

    #[test]
    fn intersection_cases() {
        let o = P2::new(0.0, 0.0);
        assert!(segments_intersect(o, P2::new(2.0, 2.0), P2::new(0.0, 2.0), P2::new(2.0, 0.0)));
        assert!(!segments_intersect(o, P2::new(1.0, 0.0), P2::new(0.0, 1.0), P2::new(1.0, 1.0)));
        // Touching at an endpoint, and collinear overlap, count.
        assert!(segments_intersect(o, P2::new(1.0, 0.0), P2::new(1.0, 0.0), P2::new(1.0, 5.0)));
        assert!(segments_intersect(o, P2::new(2.0, 0.0), P2::new(1.0, 0.0), P2::new(3.0, 0.0)));
        assert!(!segments_intersect(o, P2::new(1.0, 0.0), P2::new(2.0, 0.0), P2::new(3.0, 0.0)));
    }

    #[test]
    fn capsule_distance_of_parallel_and_crossing_segments() {
        let d = segment_segment_dist_sq(P2::new(0.0, 0.0), P2::new(4.0, 0.0), P2::new(1.0, 0.5), P2::new(3.0, 0.5));
        assert!((d - 0.25).abs() < 1e-15);
        let d = segment_segment_dist_sq(P2::new(0.0, -1.0), P2::new(0.0, 1.0), P2::new(-1.0, 0.0), P2::new(1.0, 0.0));
        assert_eq!(d, 0.0);
    }

    #[test]
    fn ray_hits_perpendicular_wall_at_its_distance() {
        let x = V2::new(1.0, 0.0);
        // Either orientation of the wall gives the same answer.
        for (a, b) in [(V2::new(3.0, -1.0), V2::new(3.0, 1.0)), (V2::new(3.0, 1.0), V2::new(3.0, -1.0))] {
            let wall = RayWall::new(a, b);
            assert_eq!(wall.lower(x, 8.0), 3.0);
            assert_eq!(wall.lower(x, 2.5), 2.5, "not nearer than the best so far");
            assert_eq!(wall.lower(-x, 8.0), 8.0, "behind");
            assert_eq!(wall.lower(V2::new(0.0, 1.0), 8.0), 8.0, "parallel");
        }
        assert_eq!(RayWall::new(V2::new(3.0, 1.0), V2::new(3.0, 3.0)).lower(x, 8.0), 8.0, "passes beside the end");
        assert_eq!(RayWall::new(V2::new(3.0, 0.0), V2::new(5.0, 0.0)).lower(x, 8.0), 8.0, "along the wall's line");
        // Hitting an end exactly counts.
        assert_eq!(RayWall::new(V2::new(3.0, 0.0), V2::new(3.0, 2.0)).lower(x, 8.0), 3.0);
    }

    /// [`RayWall::lower4`]'s lanes, bit for bit against [`RayWall::lower`] on the same rays.
    #[cfg(target_arch = "x86_64")]
    fn lower4_lanes(wall: &RayWall, d: [V2; 4], best: [f64; 4]) -> [f64; 4] {
        use std::arch::x86_64::*;
        let mut out = [0.0; 4];
        // SAFETY: called only where the CPU has AVX.
        unsafe {
            let c = _mm256_loadu_pd(d.map(|d| d.x).as_ptr());
            let s = _mm256_loadu_pd(d.map(|d| d.y).as_ptr());
            _mm256_storeu_pd(out.as_mut_ptr(), wall.lower4(c, s, _mm256_loadu_pd(best.as_ptr())));
        }
        out
    }

    #[cfg(target_arch = "x86_64")]
    fn assert_lower4_is_lower(wall: &RayWall, d: [V2; 4], best: [f64; 4]) {
        let lanes = lower4_lanes(wall, d, best);
        for i in 0..4 {
            assert_eq!(
                lanes[i].to_bits(),
                wall.lower(d[i], best[i]).to_bits(),
                "{wall:?}, ray {:?}, best {}",
                d[i],
                best[i]
            );
        }
    }

    /// The cases where a test decides: a ray parallel to the wall (`d × e = 0`), the origin on
    /// the wall's line (`n = 0`), a ray through either end (`a × d = 0` or `b × d = 0`), a hit at
    /// exactly the best so far, a degenerate wall, and NaN and infinite bests.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn lower4_gives_the_bits_of_lower_at_the_edges() {
        if !std::arch::is_x86_feature_detected!("avx") {
            return;
        }
        let (x, y) = (V2::new(1.0, 0.0), V2::new(0.0, 1.0));
        let diag = V2::new(1.0, 1.0).normalize();
        let walls = [
            RayWall::new(V2::new(3.0, -1.0), V2::new(3.0, 1.0)),
            RayWall::new(V2::new(3.0, 1.0), V2::new(3.0, -1.0)),
            RayWall::new(V2::new(3.0, 0.0), V2::new(5.0, 0.0)),
            RayWall::new(V2::new(3.0, 0.0), V2::new(3.0, 2.0)),
            RayWall::new(V2::new(3.0, 3.0), V2::new(3.0, 3.0)),
            RayWall::new(V2::new(1.0, 0.0), V2::new(1.0, 1.0)),
        ];
        let rays = [
            [x, y, -x, -y],
            [diag, -diag, x, diag],
            [V2::new(3.0, 1.0).normalize(), V2::new(3.0, -1.0).normalize(), y, x],
        ];
        let bests = [[8.0; 4], [3.0, 2.5, 0.0, -1.0], [f64::NAN, f64::INFINITY, 3.0_f64.hypot(1.0), 1.0]];
        for wall in &walls {
            for d in rays {
                for best in bests {
                    assert_lower4_is_lower(wall, d, best);
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    proptest! {
        #[test]
        fn lower4_gives_the_bits_of_lower(
            ax in -9.0f64..9.0, ay in -9.0f64..9.0, bx in -9.0f64..9.0, by in -9.0f64..9.0,
            a in prop::array::uniform4(-3.2f64..3.2), best in prop::array::uniform4(0.0f64..10.0),
        ) {
            if std::arch::is_x86_feature_detected!("avx") {
                let wall = RayWall::new(V2::new(ax, ay), V2::new(bx, by));
                assert_lower4_is_lower(&wall, a.map(|a| V2::new(a.cos(), a.sin())), best);
            }
        }
    }

    proptest! {
        #[test]
        fn fast_atan2_is_close_and_keeps_its_side(y in -10.0f64..10.0, x in -10.0f64..10.0) {
            let exact = y.atan2(x);
            let approx = fast_atan2(y, x);
            prop_assert!((exact - approx).abs() < 0.0016, "{y} {x}: {exact} vs {approx}");
            prop_assert!(y == 0.0 || approx.signum() == y.signum());
            prop_assert_eq!(fast_atan2_lanes(y, x).to_bits(), approx.to_bits());
        }

        #[test]
        fn box_segment_distance_is_the_least_over_the_boxs_edges(
            x0 in -2.0f64..2.0, y0 in -2.0f64..2.0, w in 0.0f64..2.0, h in 0.0f64..2.0,
            ax in -4.0f64..4.0, ay in -4.0f64..4.0, bx in -4.0f64..4.0, by in -4.0f64..4.0,
            flat in 0u8..3,
        ) {
            // Some segments axis-parallel, to take Liang–Barsky's parallel branch.
            let (ay, bx) = match flat { 1 => (by, bx), 2 => (ay, ax), _ => (ay, bx) };
            let (lo, hi, a, b) = (P2::new(x0, y0), P2::new(x0 + w, y0 + h), P2::new(ax, ay), P2::new(bx, by));
            let inside = |q: P2| (lo.x..=hi.x).contains(&q.x) && (lo.y..=hi.y).contains(&q.y);
            let c = [lo, P2::new(hi.x, lo.y), hi, P2::new(lo.x, hi.y)];
            let expected = if inside(a) || inside(b) {
                0.0
            } else {
                (0..4).map(|i| segment_segment_dist_sq(a, b, c[i], c[(i + 1) % 4]).sqrt()).fold(f64::INFINITY, f64::min)
            };
            let d = box_segment_dist(lo, hi, a, b);
            prop_assert!((d - expected).abs() <= 1e-12, "{d} vs {expected}");
        }

        #[test]
        fn a_segment_beyond_a_box_is_farther_than_r_from_all_of_it(
            x0 in -2.0f64..2.0, y0 in -2.0f64..2.0, w in 0.0f64..1.0, h in 0.0f64..1.0,
            ax in -4.0f64..4.0, ay in -4.0f64..4.0, bx in -4.0f64..4.0, by in -4.0f64..4.0,
            r in 0.0f64..1.0,
        ) {
            let (lo, hi, a, b) = (P2::new(x0, y0), P2::new(x0 + w, y0 + h), P2::new(ax, ay), P2::new(bx, by));
            if segment_beyond_box(a, b, lo, hi, r) {
                prop_assert!(box_segment_dist(lo, hi, a, b) > r);
            }
            // Touching the box (an end inside it) is never beyond it.
            prop_assert!(!segment_beyond_box(lo, b, lo, hi, r));
        }

        #[test]
        fn capsule_distance_matches_dense_sampling(
            px in -2.0f64..2.0, py in -2.0f64..2.0, qx in -2.0f64..2.0, qy in -2.0f64..2.0,
            ax in -2.0f64..2.0, ay in -2.0f64..2.0, bx in -2.0f64..2.0, by in -2.0f64..2.0,
        ) {
            let (p, q, a, b) = (P2::new(px, py), P2::new(qx, qy), P2::new(ax, ay), P2::new(bx, by));
            let d = segment_segment_dist_sq(p, q, a, b).sqrt();
            // Sampling [p, q] densely can only overestimate the true minimum, by at most half a step.
            let n = 2000;
            let step = (q - p).norm() / n as f64;
            let sampled = (0..=n)
                .map(|i| point_segment_dist_sq(p + (q - p) * (i as f64 / n as f64), a, b).sqrt())
                .fold(f64::INFINITY, f64::min);
            prop_assert!(d <= sampled + 1e-12);
            prop_assert!(sampled - d <= step / 2.0 + 1e-9, "exact {d} sampled {sampled}");
        }
    }
}
