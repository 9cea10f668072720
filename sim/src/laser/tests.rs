use super::noise::{noise_stage, round_half_even, rounding_stage};
use super::*;
use crate::map::Map;
use rand::RngExt;
use soda_shared::config::NoiseStage;
use soda_shared::seed::{Purpose, stream};
use std::path::Path;

fn square(side: f64) -> Map {
    let text = format!("start = {{ x = 1, y = 1 }}\n[[walls]]\nrect = [[0, 0], [{side}, {side}]]\n");
    Map::from_toml_str(&text, Path::new("square.toml"), None).unwrap()
}

fn exact(map: &Map, pose: Pose2) -> [f64; BEAMS] {
    let laser = Laser::new(&LaserConfig::default());
    let mut scratch = LaserScratch::new(map);
    let mut out = [0.0; BEAMS];
    laser.cast(map, pose, &mut scratch, &mut out);
    out
}

/// Distance from `p` along `d` to the boundary of the box `[0, s]²` that contains `p`.
fn box_range(p: Pose2, beam: f64, s: f64) -> f64 {
    let (dy, dx) = (p.theta + beam).sin_cos();
    let mut t = f64::INFINITY;
    for (num, den) in [(s - p.x, dx), (-p.x, dx), (s - p.y, dy), (-p.y, dy)] {
        if den != 0.0 && num / den > 0.0 {
            t = t.min(num / den);
        }
    }
    t
}

#[test]
fn beams_are_spaced_as_stage_spaces_them() {
    let laser = Laser::new(&LaserConfig::default());
    assert!((laser.beam_angle(0) + PI / 2.0).abs() < 1e-15, "beam 0 points right");
    assert!((laser.beam_angle(BEAMS - 1) - PI / 2.0).abs() < 1e-14, "beam 179 points left");
    let step = laser.beam_angle(1) - laser.beam_angle(0);
    assert!((step - PI / 179.0).abs() < 1e-15, "fov/(n − 1) = 1.0056°");
}

#[test]
fn ranges_to_known_walls_are_exact() {
    let m = square(4.0);
    for pose in
        [Pose2::new(1.0, 2.0, 0.0), Pose2::new(3.1, 0.7, 1.0), Pose2::new(2.0, 2.0, -2.5), Pose2::new(0.5, 3.5, PI)]
    {
        let r = exact(&m, pose);
        let laser = Laser::new(&LaserConfig::default());
        for (k, &got) in r.iter().enumerate() {
            let want = box_range(pose, laser.beam_angle(k), 4.0).min(8.0);
            assert!((got - want).abs() < 1e-9, "pose {pose:?} beam {k}: {got} vs {want}");
        }
    }
    // Right and left beams at a wall 2 m away on each side.
    let r = exact(&m, Pose2::new(1.0, 2.0, 0.0));
    assert!((r[0] - 2.0).abs() < 1e-12 && (r[179] - 2.0).abs() < 1e-12);
}

#[test]
fn a_miss_reads_max_range() {
    let m = square(30.0);
    let r = exact(&m, Pose2::new(15.0, 15.0, 0.3));
    assert!(r.iter().all(|&x| x == 8.0), "{r:?}");
    // With noise on, misses stay exact.
    let laser = Laser::new(&LaserConfig::default());
    let mut out = [0.0f32; BEAMS];
    laser.add_noise(&r, &mut stream(1, 0, Purpose::Laser), &mut NoiseScratch::default(), &mut out);
    assert!(out.iter().all(|&x| x == 8.0));
    // A wall just beyond range is a miss, one just inside is a hit.
    let r = exact(&m, Pose2::new(8.0001, 15.0, PI));
    assert_eq!(r[89], 8.0);
    let r = exact(&m, Pose2::new(7.99, 15.0, PI));
    assert!(r[89] < 8.0);
}

/// The sweep against two oracles on the ACES floor from 300 random free poses: a brute-force
/// cast of every beam at every wall solving the 2 × 2 system `[d  −e]·(t, s)ᵀ = a − o` with
/// nalgebra (f64: every beam to 1e-6 m), and parry2d's ray cast on the polyline of all walls
/// (f32: 99 % of beams to 1e-3 m; where a beam grazes a wall parry's f32 cast drifts, e.g. by
/// 8 mm at 1° incidence, which the exact value confirms).
#[test]
fn sweep_agrees_with_brute_force_and_parry() {
    use nalgebra::{Matrix2, Vector2};
    use parry2d::math::{Point, Vector};
    use parry2d::query::{Ray, RayCast};
    use parry2d::shape::Polyline;
    let m = Map::builtin("aces").unwrap();
    let mut verts = Vec::new();
    let mut idx = Vec::new();
    for (a, b) in m.walls() {
        idx.push([verts.len() as u32, verts.len() as u32 + 1]);
        verts.push(Point::new(a.x as f32, a.y as f32));
        verts.push(Point::new(b.x as f32, b.y as f32));
    }
    let poly = Polyline::new(verts, Some(idx));
    let laser = Laser::new(&LaserConfig::default());
    let mut scratch = LaserScratch::new(&m);
    let mut rng = stream(9, 0, Purpose::Reset);
    let mut out = [0.0; BEAMS];
    let mut hits = 0;
    let mut parry_far = 0;
    for _ in 0..300 {
        let pose = m.random_free_pose(&mut rng, 0.2);
        laser.cast(&m, pose, &mut scratch, &mut out);
        for (k, &got) in out.iter().enumerate() {
            let a = pose.theta + laser.beam_angle(k);
            let d = Vector2::new(a.cos(), a.sin());
            let brute = m
                .walls()
                .iter()
                .filter_map(|(p, q)| {
                    let e = q - p;
                    let ts = Matrix2::from_columns(&[d, -e]).lu().solve(&(p - pose.position()))?;
                    (ts.x >= 0.0 && (0.0..=1.0).contains(&ts.y)).then_some(ts.x)
                })
                .fold(8.0f64, f64::min);
            assert!((got - brute).abs() < 1e-6, "pose {pose:?} beam {k}: sweep {got}, brute force {brute}");
            let ray = Ray::new(Point::new(pose.x as f32, pose.y as f32), Vector::new(d.x as f32, d.y as f32));
            let parry = poly.cast_local_ray(&ray, 8.0, true).map_or(8.0, |t| t as f64);
            parry_far += ((got - parry).abs() >= 1e-3) as usize;
            hits += (brute < 8.0) as usize;
        }
    }
    assert!(hits > 300 * 90, "most beams hit something ({hits})");
    assert!(parry_far < 300 * BEAMS / 100, "{parry_far} beams differ from parry by 1 mm or more");
}

/// Two stages (σ 5 mm, round 1 mm; σ 10 mm, round 10 mm) on a true range of 2.0037 m over
/// 360 000 beams. Rounding a variable whose sd is at least its step adds q²/12 to the
/// variance and no measurable bias, so the sd should be √(5² + 1/12 + 10² + 100/12) mm =
/// 11.55 mm. The standard error of the mean is 0.019 mm, of the sd 0.014 mm.
#[test]
fn sensor_noise_matches_the_two_stage_model() {
    let laser = Laser::new(&LaserConfig::default());
    let mut rng = stream(4, 2, Purpose::Laser);
    let truth = [2.0037; BEAMS];
    let mut out = [0.0f32; BEAMS];
    let (mut s, mut s2, mut n) = (0.0, 0.0, 0usize);
    for _ in 0..2000 {
        laser.add_noise(&truth, &mut rng, &mut NoiseScratch::default(), &mut out);
        for &r in &out {
            let r = r as f64;
            // The last stage rounds to 10 mm.
            assert!(((r * 100.0).round() - r * 100.0).abs() < 1e-4, "{r} is not a multiple of 0.01");
            s += r;
            s2 += r * r;
            n += 1;
        }
    }
    let mean = s / n as f64;
    let sd = (s2 / n as f64 - mean * mean).sqrt();
    let want_sd = (25.0f64 + 1.0 / 12.0 + 100.0 + 100.0 / 12.0).sqrt() / 1000.0;
    assert!((mean - 2.0037).abs() < 1e-4, "mean {mean}");
    assert!((sd / want_sd - 1.0).abs() < 0.01, "sd {sd}, want {want_sd}");
}

#[test]
fn noise_off_is_exact_and_noise_clamps() {
    let quiet = Laser::new(&LaserConfig { noise: vec![], ..LaserConfig::default() });
    let mut rng = stream(1, 1, Purpose::Laser);
    let mut truth = [0.0; BEAMS];
    for (k, t) in truth.iter_mut().enumerate() {
        *t = 0.25 + k as f64 * 0.04;
    }
    let mut out = [0.0f32; BEAMS];
    quiet.add_noise(&truth, &mut rng, &mut NoiseScratch::default(), &mut out);
    for k in 0..BEAMS {
        assert_eq!(out[k], truth[k].min(8.0) as f32);
    }
    // A huge sigma pushes readings past both ends; they are clamped to [0, 8].
    let loud =
        Laser::new(&LaserConfig { noise: vec![NoiseStage { sigma: 20.0, round_to: 0.0 }], ..LaserConfig::default() });
    let mid = [4.0; BEAMS];
    loud.add_noise(&mid, &mut rng, &mut NoiseScratch::default(), &mut out);
    assert!(out.iter().all(|&r| (0.0..=8.0).contains(&r)));
    assert!(out.contains(&0.0) && out.contains(&8.0));
}

#[test]
fn rounding_is_to_nearest_with_ties_to_even() {
    for (x, want) in
        [(2.4, 2.0), (2.6, 3.0), (2.5, 2.0), (3.5, 4.0), (-2.5, -2.0), (-2.6, -3.0), (0.0, 0.0), (1e300, 1e300)]
    {
        assert_eq!(round_half_even(x), want, "{x}");
    }
    for i in -1000..1000 {
        let x = i as f64 * 0.37;
        assert!((round_half_even(x) - x).abs() <= 0.5);
        assert_eq!(round_half_even(x).fract(), 0.0);
    }
}

#[test]
fn floor_and_ceil_indices_are_the_clamped_floor_and_ceiling() {
    for x in
        [-3.5, -1.0, -0.5, -0.0, 0.0, 1e-300, 0.5, 1.0, 1.5, 2.0, 178.2, 179.0, 179.5, 1e9, f64::INFINITY, f64::NAN]
    {
        assert_eq!(floor_index(x, 179), (x.floor() as i64).clamp(0, 179) as usize, "floor {x}");
        assert_eq!(ceil_index(x, 179), (x.ceil() as i64).clamp(0, 179) as usize, "ceil {x}");
    }
    let mut rng = stream(3, 0, Purpose::Experiment);
    for _ in 0..100_000 {
        let x = (rng.random::<f64>() - 0.2) * 250.0;
        assert_eq!(floor_index(x, 179), (x.floor() as i64).clamp(0, 179) as usize, "floor {x}");
        assert_eq!(ceil_index(x, 179), (x.ceil() as i64).clamp(0, 179) as usize, "ceil {x}");
    }
}

/// Each stage takes one batch of draws, beam `k` the batch's `k`-th, hits and misses alike,
/// for any number of stages.
#[test]
fn each_stage_takes_one_batch_and_beam_k_its_kth_draw() {
    let stage = |sigma, round_to| NoiseStage { sigma, round_to };
    let mut dirty = NoiseScratch::default();
    for noise in [
        vec![stage(0.02, 0.0)],
        LaserConfig::default().noise,
        vec![stage(0.005, 0.001), stage(0.01, 0.0), stage(0.003, 0.002)],
    ] {
        let laser = Laser::new(&LaserConfig { noise: noise.clone(), ..LaserConfig::default() });
        let mut ranges = [0.0; BEAMS];
        for (k, r) in ranges.iter_mut().enumerate() {
            *r = if k % 7 == 0 { laser.max_range() } else { 0.01 + k as f64 * 0.0431 };
        }
        let (mut a, mut b) = (stream(5, 1, Purpose::Laser), stream(5, 1, Purpose::Laser));
        let mut got = [0.0f32; BEAMS];
        // A scratch left from other scans (and other stages) first: nothing of it may carry over.
        laser.add_noise(&[0.5; BEAMS], &mut stream(9, 9, Purpose::Laser), &mut dirty, &mut got);
        laser.add_noise(&ranges, &mut a, &mut dirty, &mut got);
        let batches: Vec<[f64; BEAMS]> = noise
            .iter()
            .map(|_| {
                let mut z = [0.0; BEAMS];
                crate::normal::fill(&mut b, &mut z);
                z
            })
            .collect();
        let want: [f32; BEAMS] = std::array::from_fn(|k| {
            if ranges[k] >= laser.max_range() {
                return laser.max_range() as f32;
            }
            let mut r = ranges[k];
            for (s, z) in noise.iter().zip(&batches) {
                r += s.sigma * z[k];
                if s.round_to > 0.0 {
                    r = round_half_even(r * (1.0 / s.round_to)) * s.round_to;
                }
            }
            r.clamp(0.0, laser.max_range()) as f32
        });
        assert_eq!(got.map(f32::to_bits), want.map(f32::to_bits), "{} stages", noise.len());
        assert_eq!(a.random::<u64>(), b.random::<u64>(), "the streams part ({} stages)", noise.len());
    }
}

/// Every wall met by every beam, in index order (no arcs, no culling): what [`Laser::cast`]
/// must equal bit for bit.
fn cast_every_wall(laser: &Laser, map: &Map, pose: Pose2) -> [f64; BEAMS] {
    let mut out = [laser.max_range(); BEAMS];
    let sc = pose.theta.sin_cos();
    for &(a, b) in map.walls() {
        let (la, lb) = (to_local(pose.position(), sc, a), to_local(pose.position(), sc, b));
        let wall = RayWall::new(la, lb);
        for (k, o) in out.iter_mut().enumerate() {
            *o = wall.lower(laser.dir(k), *o);
        }
    }
    out
}

/// The four casts (every wall without the index, the index's near walls, the culled one
/// passing cells over and stopping early, and the sectors' lists; all passing over what lies
/// behind the robot) give the bits of sweeping every wall, and [`Laser::cast`] takes the
/// sectors' lists on the SLAM grid only and the first on the T-maze only: on the hand-drawn maps, the SLAM grid and that grid
/// with its walls simplified (long walls that cross many cells), from random free poses and
/// from poses hard against a wall, looking every way; with the paper's 180° and with 270°,
/// where beams point behind and nothing is passed over for lying there.
#[test]
fn every_cast_gives_the_bits_of_sweeping_every_wall() {
    let maps = ["tmaze", "aces", "aces3", "aces3-traced"].map(|name| (name, Map::builtin(name).unwrap()));
    for (fov_deg, (name, m)) in [180.0, 270.0].into_iter().flat_map(|f| maps.iter().map(move |m| (f, m))) {
        let laser = Laser::new(&LaserConfig { fov_deg, ..LaserConfig::default() });
        assert_eq!(laser.ahead_only, fov_deg <= 180.0);
        let mut scratch = LaserScratch::new(m);
        let mut rng = stream(21, 0, Purpose::Reset);
        let mut out = [0.0; BEAMS];
        let mut hits = 0usize;
        for i in 0..2000 {
            let mut pose = m.random_free_pose(&mut rng, if i % 2 == 0 { 0.2 } else { 0.01 });
            pose.theta = (i as f64 * 0.61).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            let want = cast_every_wall(&laser, m, pose);
            laser.cast_culled(m, pose, &mut scratch, &mut out);
            assert_eq!(out.map(f64::to_bits), want.map(f64::to_bits), "culled, {fov_deg}°, {name} pose {pose:?}");
            laser.cast_swept(m, pose, &mut scratch, &mut out);
            assert_eq!(out.map(f64::to_bits), want.map(f64::to_bits), "swept, {fov_deg}°, {name} pose {pose:?}");
            laser.cast_all(m, pose, &mut out);
            assert_eq!(out.map(f64::to_bits), want.map(f64::to_bits), "all, {fov_deg}°, {name} pose {pose:?}");
            let lists = m.sector_lists(pose.position(), laser.max_range()).expect("a free pose is in the bounds");
            laser.cast_sectors(m, pose, lists, &mut scratch, &mut out);
            assert_eq!(out.map(f64::to_bits), want.map(f64::to_bits), "sectors, {fov_deg}°, {name} pose {pose:?}");
            hits += out.iter().filter(|&&r| r < laser.max_range()).count();
        }
        assert!(hits > 2000 * 60, "{name}: most beams hit something ({hits})");
        assert_eq!(m.wall_grid().mean_walls() >= super::CULL_WALLS as f64, name.starts_with("aces3"), "{name}");
        assert_eq!(m.walls().len() <= super::ALL_WALLS, *name == "tmaze", "{name}");
    }
}

/// A rounding stage from the approximate draws gives the exact stage's bits, over scans whose
/// ranges fall anywhere between the rounding steps, and it does redo some beams exactly.
#[test]
fn rounding_stages_from_approximate_draws_give_the_exact_bits() {
    let mut rng = stream(11, 0, Purpose::Experiment);
    for (sigma, q) in [(0.005, 0.001), (0.01, 0.01), (0.05, 0.001), (0.003, 0.002), (0.0, 0.001)] {
        let stage = (sigma, q, 1.0 / q);
        let mut redone = 0;
        for _ in 0..3000 {
            let words: [u64; crate::normal::WORDS] = std::array::from_fn(|_| rng.random::<u64>());
            let start: [f64; BEAMS] = std::array::from_fn(|_| rng.random::<f64>() * 8.0);
            let (mut exact, mut z) = ([f64::NAN; BEAMS], [0.0; BEAMS]);
            crate::normal::transform_words(&words, &mut z);
            noise_stage(&start, &z, stage, &mut exact);
            let mut fast = [f64::NAN; BEAMS];
            let (mut approx, mut doubt) = ([f32::NAN; BEAMS], [7; BEAMS]);
            crate::normal::approx(&words, &mut approx);
            redone += rounding_stage(&start, &words, &approx, stage, &mut doubt, &mut fast);
            assert_eq!(fast.map(f64::to_bits), exact.map(f64::to_bits), "σ {sigma}, q {q}");
        }
        // About 2·(σ/q)·APPROX_ERR of the beams are in doubt.
        let want = 2.0 * sigma / q * crate::normal::APPROX_ERR * 3000.0 * BEAMS as f64;
        assert!(
            (redone as f64) >= want * 0.5 && (redone as f64) <= want * 2.0 + 1.0,
            "σ {sigma}, q {q}: {redone} redone, ~{want:.0} expected"
        );
    }
}

/// The chunked sweep of an arc lowers exactly the beams the plain sweep of the arc does, to
/// the bit: every arc of 1 to 37 beams, and some longer ones up to the whole scan, at either
/// end of the scan and in the middle. Each wall reaches half a beam past its arc's first and
/// last beams, so, as in a cast (where the arc is the wall's own, widened), the beams a chunk
/// adds beyond the arc miss it.
#[cfg(target_arch = "x86_64")]
#[test]
fn chunks_of_four_lower_what_the_plain_sweep_lowers() {
    if !std::arch::is_x86_feature_detected!("avx") {
        return;
    }
    let laser = Laser::new(&LaserConfig::default());
    let at = |angle: f64, r: f64| V2::new(r * angle.cos(), r * angle.sin());
    let half = laser.step / 2.0;
    let (mut arcs, mut lowered) = (0, 0);
    for len in (1..=2 * LONG_ARC + 5).chain([47, 90, 177, 178, 179, BEAMS]) {
        let ends = (0..3).filter_map(|d| BEAMS.checked_sub(len + d));
        for k0 in [0, 1, 2, 3, 57, 90].into_iter().chain(ends).filter(|k0| k0 + len <= BEAMS) {
            let k1 = k0 + len - 1;
            let (a, b) = (at(laser.beam_angle(k0) - half, 3.0), at(laser.beam_angle(k1) + half, 2.5));
            let wall = RayWall::new(a, b);
            let start: [f64; BEAMS] = std::array::from_fn(|k| 4.0 + (k % 7) as f64 * 0.5);
            let mut plain = start;
            wall.lower_each(&laser.cos[k0..=k1], &laser.sin[k0..=k1], &mut plain[k0..=k1]);
            let mut chunked = start;
            // SAFETY: the CPU has AVX (checked above).
            unsafe { lower_chunks_avx(&wall, k0, k1, &laser.cos, &laser.sin, &mut chunked) };
            let differ = (0..BEAMS).find(|&k| chunked[k].to_bits() != plain[k].to_bits());
            assert_eq!(differ, None, "beams {k0}..={k1}: the first beam that differs");
            arcs += 1;
            // A wall across the whole field (len 180) runs behind the robot: it lowers no beam.
            lowered += usize::from((k0..=k1).all(|k| plain[k] < start[k]) || len == BEAMS);
        }
    }
    assert_eq!(lowered, arcs, "every wall lowers every beam of its arc");
    assert_eq!(arcs, 370, "arcs tried");
}

/// Beams aimed at the ends of `aces3`'s walls, from random free poses (half of them hard
/// against a wall): none slips through a corner (where the two walls there lie on either side
/// of the beam, it stops at the end or nearer), and the culled cast gives the bits of sweeping
/// every wall, as does [`Laser::cast`] (the sectors' lists). With an end's side of the beam taken from the solve (`a × d ≤ d × e`) rather
/// than from the end itself, such beams slipped between the two walls of a corner, by metres.
#[test]
fn beams_through_the_walls_ends_stop_there() {
    let m = Map::builtin("aces3").unwrap();
    let laser = Laser::new(&LaserConfig::default());
    let mut scratch = LaserScratch::new(&m);
    let mut rng = stream(5, 0, Purpose::Reset);
    let mut out = [0.0; BEAMS];
    let ends: Vec<P2> = m.walls().iter().flat_map(|&(a, b)| [a, b]).collect();
    let mut entered = 0;
    for i in 0..4000 {
        let mut pose = m.random_free_pose(&mut rng, if i % 2 == 0 { 0.2 } else { 0.01 });
        let p = pose.position();
        let near: Vec<&P2> = ends.iter().filter(|e| (**e - p).norm() < 6.0).collect();
        let (v, k) = (near[i % near.len()], (i * 37) % BEAMS);
        // Beam k through the end `v`, to within rounding.
        pose.theta = (v.y - p.y).atan2(v.x - p.x) - laser.beam_angle(k);
        let want = cast_every_wall(&laser, &m, pose);
        // Where the walls at the end lie on either side of the beam (it enters the corner, not
        // grazes it), the beam stops there or nearer.
        let heading = pose.theta + laser.beam_angle(k);
        let d = V2::new(heading.cos(), heading.sin());
        let sides: Vec<f64> = m
            .walls()
            .iter()
            .filter_map(|&(a, b)| {
                if a == *v {
                    Some(b)
                } else if b == *v {
                    Some(a)
                } else {
                    None
                }
            })
            .map(|other| crate::geom::cross(d, other - p))
            .collect();
        let to_end = (v - p).norm();
        if sides.iter().any(|&c| c > 1e-6) && sides.iter().any(|&c| c < -1e-6) {
            entered += 1;
            assert!(
                want[k] <= to_end * (1.0 + 1e-12),
                "pose {pose:?}: beam {k} went {} past the end {v}",
                want[k] - to_end
            );
        }
        laser.cast_culled(&m, pose, &mut scratch, &mut out);
        let differ = (0..BEAMS).find(|&j| out[j].to_bits() != want[j].to_bits());
        assert_eq!(differ, None, "culled, pose {pose:?}, beam {k} at {v}: the first beam that differs");
        laser.cast(&m, pose, &mut scratch, &mut out);
        let differ = (0..BEAMS).find(|&j| out[j].to_bits() != want[j].to_bits());
        assert_eq!(differ, None, "sectors, pose {pose:?}, beam {k} at {v}: the first beam that differs");
    }
    assert!(entered > 400, "{entered} beams entered a corner");
}

/// On `aces3`, from poses on the sector index's cell edges and corners (and free poses), with
/// headings that put a beam on a sector's edge: each beam's nearest wall is in the lists of the
/// sectors on both sides of the beam (so in whichever the cast puts it in), no nearer than its
/// list's bound, and [`Laser::cast`] gives the bits of sweeping every wall.
#[test]
fn each_beams_nearest_wall_is_in_its_sectors_lists() {
    use crate::sectors::{CELL, SECTORS};
    use std::f64::consts::TAU;
    let m = Map::builtin("aces3").unwrap();
    let laser = Laser::new(&LaserConfig::default());
    let mut scratch = LaserScratch::new(&m);
    let mut rng = stream(8, 0, Purpose::Reset);
    let (x0, y0, _, _) = m.bounds();
    let width = TAU / SECTORS as f64;
    let sector = |a: f64| ((a.rem_euclid(TAU) / width) as usize) % SECTORS;
    let (mut poses, mut checked) = (0, 0);
    for i in 0..600 {
        let mut pose = m.random_free_pose(&mut rng, 0.2);
        // On a vertical edge, a horizontal one, or a corner of the index's cells.
        let snap = |v: f64, o: f64| o + ((v - o) / CELL).round() * CELL;
        match i % 4 {
            0 => pose.x = snap(pose.x, x0),
            1 => pose.y = snap(pose.y, y0),
            2 => (pose.x, pose.y) = (snap(pose.x, x0), snap(pose.y, y0)),
            _ => {}
        }
        if !m.is_free(pose.x, pose.y, 0.05) {
            continue;
        }
        // Beam j exactly on the start of sector s, by the beam angles' own arithmetic.
        let (j, s) = ((i * 53) % BEAMS, (i * 7) % SECTORS);
        pose.theta = s as f64 * width - laser.beam_angle(j);
        poses += 1;
        let want = cast_every_wall(&laser, &m, pose);
        let mut out = [0.0; BEAMS];
        laser.cast(&m, pose, &mut scratch, &mut out);
        assert_eq!(out.map(f64::to_bits), want.map(f64::to_bits), "pose {pose:?}");
        let lists = m.sector_lists(pose.position(), laser.max_range()).unwrap();
        let sc = pose.theta.sin_cos();
        let local: Vec<RayWall> = m
            .walls()
            .iter()
            .map(|&(a, b)| RayWall::new(to_local(pose.position(), sc, a), to_local(pose.position(), sc, b)))
            .collect();
        for k in (0..BEAMS).filter(|&k| want[k] < laser.max_range()) {
            let a = pose.theta + laser.beam_angle(k);
            for side in [sector(a - 1e-9), sector(a + 1e-9)] {
                let listed = lists.sector(side).iter().any(|e| {
                    let t = local[e.wall as usize].lower(laser.dir(k), laser.max_range());
                    t.to_bits() == want[k].to_bits() && e.bound as f64 <= want[k]
                });
                assert!(listed, "pose {pose:?}, beam {k} ({} m): its wall is not in sector {side}'s list", want[k]);
                checked += 1;
            }
        }
    }
    assert!(poses > 400 && checked > poses * 200, "{poses} poses, {checked} beams checked");
}
