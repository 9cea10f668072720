use super::*;
use crate::geom::point_segment_dist_sq;
use proptest::prelude::*;
use soda_shared::config::LaserConfig;
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::Path;

fn quiet() -> SimConfig {
    let mut c = SimConfig::default();
    c.motor_noise.enabled = false;
    c.laser = LaserConfig { noise: vec![], ..LaserConfig::default() };
    c
}

fn map_of(text: &str) -> Arc<Map> {
    Arc::new(Map::from_toml_str(text, Path::new("test.toml"), None).unwrap())
}

fn square() -> Arc<Map> {
    map_of("start = { x = 1, y = 1 }\n[[walls]]\nrect = [[0, 0], [4, 4]]\n")
}

fn drive(v: f64, omega: f64) -> MotorCommand {
    MotorCommand { v: v as f32, omega: omega as f32, ..MotorCommand::default() }
}

fn reset_to(x: f64, y: f64, theta: f64) -> MotorCommand {
    MotorCommand {
        reset: ResetKind::Pose as u8,
        reset_pose: [x as f32, y as f32, theta as f32],
        ..MotorCommand::default()
    }
}

fn scans(n: usize) -> Vec<ScanFrame> {
    vec![ScanFrame::default(); n]
}

fn step1(w: &mut World, c: MotorCommand) -> ScanFrame {
    let mut s = scans(1);
    w.step(&[c], &mut s);
    s[0]
}

/// Least distance from the robot's centre to any wall.
fn clearance(map: &Map, p: Pose2) -> f64 {
    map.walls().iter().map(|&(a, b)| point_segment_dist_sq(p.position(), a, b)).fold(f64::INFINITY, f64::min).sqrt()
}

#[test]
fn observe_is_scan_zero_at_the_start() {
    let map = Arc::new(Map::builtin("tmaze").unwrap());
    let mut w = World::new(map.clone(), &SimConfig::default(), 42, 7, &[0, 1, 2]).unwrap();
    assert_eq!(w.slots(), 3);
    let mut s = scans(3);
    w.observe(&mut s);
    assert_eq!(w.tick(), 0);
    for (k, f) in s.iter().enumerate() {
        assert_eq!((f.run_id, f.tick, f.slot, f.episode), (42, 0, k as u32, 0));
        assert_eq!((f.stall, f.compass, f.in_goal, f.tile.present), (0, 0, 0, 0));
        assert_eq!(w.pose(k), map.start);
        // Facing east from (1, 5): the right-hand beam sees the wall 1 m below, the left 1 m above.
        assert!(
            (f.ranges[0] - 1.0).abs() < 0.05 && (f.ranges[179] - 1.0).abs() < 0.05,
            "{} {}",
            f.ranges[0],
            f.ranges[179]
        );
    }
}

#[test]
fn collisions_stop_the_robot_and_raise_stall() {
    for v in [0.25, 0.5] {
        let mut w = World::new(square(), &quiet(), 1, 1, &[0]).unwrap();
        step1(&mut w, reset_to(3.0, 2.0, 0.0));
        let mut stalled_at = None;
        for t in 0..100 {
            let before = w.pose(0);
            let s = step1(&mut w, drive(v, 0.0));
            let after = w.pose(0);
            assert!(clearance(&w.map, after) > 0.2, "inside the wall at {after:?}");
            if s.stall == 1 {
                assert_eq!(before, after, "a stalled move is undone");
                stalled_at.get_or_insert(t);
            } else {
                assert!(stalled_at.is_none(), "stall only clears when the robot can move");
            }
        }
        assert!(stalled_at.is_some(), "never hit the wall at {v} m/s");
        // Stopped less than one step short of touching: 4 − 0.2 − v·dt ≤ x < 3.8.
        let x = w.pose(0).x;
        assert!(x < 3.8 && x >= 3.8 - v * 0.1 - 1e-9, "stopped at {x}");
        // Backing away clears the stall.
        let s = step1(&mut w, drive(-v, 0.0));
        assert_eq!(s.stall, 0);
        assert!(w.pose(0).x < x);
    }
}

#[test]
fn turning_beside_a_wall() {
    let mut w = World::new(square(), &quiet(), 1, 1, &[0]).unwrap();
    step1(&mut w, reset_to(3.79, 2.0, 0.0));
    // A disc turns freely in place.
    for _ in 0..40 {
        let s = step1(&mut w, drive(0.0, 20f64.to_radians()));
        assert_eq!(s.stall, 0);
    }
    // Turning while driving into the wall: the whole move, heading included, is undone (Stage).
    step1(&mut w, reset_to(3.79, 2.0, 0.0));
    let before = w.pose(0);
    let s = step1(&mut w, drive(0.25, 0.5));
    assert_eq!(s.stall, 1);
    assert_eq!(w.pose(0), before);
    // Sliding along the wall, parallel to it, is free.
    step1(&mut w, reset_to(3.79, 2.0, FRAC_PI_2));
    for _ in 0..10 {
        assert_eq!(step1(&mut w, drive(0.5, 0.0)).stall, 0);
    }
    assert!((w.pose(0).y - 2.5).abs() < 1e-9);
}

/// A 1 cm robot at 1 m/s moves 0.1 m a tick, five times its diameter: a check of the end
/// pose alone would jump it over a thin wall 5 cm ahead. The swept test must not.
#[test]
fn no_tunnelling_through_a_thin_wall_at_1_m_per_s() {
    let map = map_of(
        "start = { x = 1, y = 1 }\n[[walls]]\nrect = [[0, 0], [4, 4]]\n[[walls]]\npolyline = [[2, 0], [2, 4]]\n",
    );
    let mut cfg = quiet();
    cfg.robot_radius = 0.01;
    let mut w = World::new(map.clone(), &cfg, 1, 1, &[0]).unwrap();
    step1(&mut w, reset_to(1.95, 2.0, 0.0));
    let s = step1(&mut w, drive(1.0, 0.0));
    assert_eq!(s.stall, 1);
    assert_eq!(w.pose(0).x, 1.95f32 as f64);
    // At an angle too.
    step1(&mut w, reset_to(1.96, 1.0, 0.3));
    assert_eq!(step1(&mut w, drive(1.0, 0.0)).stall, 1);
    assert!(w.pose(0).x < 2.0);
}

#[test]
fn resets_put_the_robot_where_asked() {
    let map = Arc::new(Map::builtin("tmaze").unwrap());
    let mut w = World::new(map.clone(), &SimConfig::default(), 1, 5, &[0]).unwrap();
    step1(&mut w, drive(0.25, 0.1));
    assert_ne!(w.pose(0), map.start);
    let s = step1(&mut w, MotorCommand { reset: ResetKind::Start as u8, episode: 1, ..MotorCommand::default() });
    assert_eq!(w.pose(0), map.start);
    assert_eq!((s.episode, s.stall, s.tick), (1, 0, 2));
    step1(&mut w, reset_to(5.0, 2.0, -FRAC_PI_2));
    assert_eq!(w.pose(0), Pose2::new(5.0, 2.0, (-FRAC_PI_2) as f32 as f64));
    // A pose in a wall is refused: the robot stays, stalled.
    let s = step1(&mut w, reset_to(2.0, 2.0, 0.0));
    assert_eq!((s.stall, w.rejected_resets(0)), (1, 1));
    assert_eq!(w.pose(0).x, 5.0);
    let mut seen = Vec::new();
    for _ in 0..50 {
        step1(&mut w, MotorCommand { reset: ResetKind::RandomFree as u8, ..MotorCommand::default() });
        let p = w.pose(0);
        assert!(map.is_free(p.x, p.y, 0.2));
        seen.push(p);
    }
    seen.dedup();
    assert_eq!(seen.len(), 50, "random poses differ");
}

#[test]
fn goal_compass_tile_and_episode_are_reported() {
    let map = Arc::new(Map::builtin("tmaze").unwrap());
    let mut w = World::new(map, &quiet(), 1, 1, &[0]).unwrap();
    let s = step1(&mut w, MotorCommand { episode: 9, ..reset_to(5.0, 0.5, PI) });
    assert_eq!((s.in_goal, s.compass, s.episode), (1, 4, 9));
    let s = step1(&mut w, reset_to(5.0, 1.5, -FRAC_PI_2));
    assert_eq!((s.in_goal, s.compass, s.episode), (0, 6, 0));
    // Ninety degrees at 20°/s is 45 ticks: the compass passes from south through east.
    let mut seen = Vec::new();
    for _ in 0..45 {
        seen.push(step1(&mut w, drive(0.0, 20f64.to_radians())).compass);
    }
    seen.dedup();
    assert_eq!(seen, vec![6, 7, 0]);
    let aces = Arc::new(Map::builtin("aces").unwrap());
    let mut w = World::new(aces, &quiet(), 1, 1, &[0]).unwrap();
    let mut s = scans(1);
    w.observe(&mut s);
    assert_eq!((s[0].tile.present, s[0].tile.x, s[0].tile.y), (1, 3, 2));
    let s = step1(&mut w, reset_to(0.9, 0.9, 0.0));
    assert_eq!((s.tile.x, s.tile.y, s.in_goal), (0, 0, 1));
}

/// Commands that depend on the tick and the trial only (not on the slot).
fn command_script(t: u64, trials: &[u64]) -> Vec<MotorCommand> {
    trials
        .iter()
        .map(|&trial| match (t + trial) % 23 {
            0 => MotorCommand { reset: ResetKind::RandomFree as u8, ..MotorCommand::default() },
            1..=5 => drive(0.0, 0.35),
            6..=8 => drive(0.0, -0.35),
            _ => drive(0.5, 0.02),
        })
        .collect()
}

fn run(trials: &[u64], ticks: u64) -> (Vec<Vec<ScanFrame>>, Vec<Pose2>) {
    let map = Arc::new(Map::builtin("aces").unwrap());
    let mut w = World::new(map, &SimConfig::default(), 3, 11, trials).unwrap();
    let mut s = scans(trials.len());
    let mut all = Vec::new();
    w.observe(&mut s);
    all.push(s.clone());
    for t in 0..ticks {
        w.step(&command_script(t, trials), &mut s);
        all.push(s.clone());
    }
    (all, (0..trials.len()).map(|k| w.pose(k)).collect())
}

#[test]
fn same_seed_gives_bit_identical_scans() {
    let (a, pa) = run(&[0, 1, 2, 3], 200);
    let (b, pb) = run(&[0, 1, 2, 3], 200);
    assert_eq!(pa, pb);
    for (x, y) in a.iter().zip(&b) {
        for (f, g) in x.iter().zip(y) {
            assert_eq!(f.ranges.map(f32::to_bits), g.ranges.map(f32::to_bits));
            assert_eq!(f, g);
        }
    }
}

#[test]
fn slots_are_independent_and_keyed_by_trial() {
    let (a, pa) = run(&[5], 100);
    let (b, _) = run(&[28], 100); // 28 ≡ 5 (mod 23): the same commands, another trial's noise.
    let (c, pc) = run(&[3, 5], 100);
    let differing = a.iter().zip(&b).filter(|(x, y)| x[0].ranges != y[0].ranges).count();
    assert!(differing > 90, "different trials draw different noise ({differing} of 101 scans differ)");
    // Trial 5 gives the same run in slot 0 of one world and slot 1 of another.
    for (x, y) in a.iter().zip(&c) {
        assert_eq!(x[0].ranges, y[1].ranges);
        assert_eq!((x[0].stall, x[0].compass, x[0].episode), (y[1].stall, y[1].compass, y[1].episode));
    }
    assert_eq!(pa[0], pc[1]);
    assert_ne!(c[0][0].ranges, c[0][1].ranges, "slots of one world differ");
}

#[test]
fn a_halted_slot_stands_still_unsensed_and_leaves_the_others_alone() {
    // Slot 1 (trial 3) halts from tick 40 on; slot 0 (trial 5) must run exactly as alone.
    let (alone, p_alone) = run(&[5], 100);
    let map = Arc::new(Map::builtin("aces").unwrap());
    let mut w = World::new(map, &SimConfig::default(), 3, 11, &[5, 3]).unwrap();
    let mut s = scans(2);
    w.observe(&mut s);
    let mut at_halt = None;
    for t in 0..100 {
        let mut c = command_script(t, &[5, 3]);
        if t >= 40 {
            c[1] = MotorCommand { reset: ResetKind::Halt as u8, episode: 7, ..MotorCommand::default() };
        }
        if t == 40 {
            at_halt = Some((w.pose(1), s[1]));
        }
        w.step(&c, &mut s);
        assert_eq!(s[0], alone[t as usize + 1][0], "tick {t}: slot 0 is unaffected");
        if t >= 40 {
            let (pose, last) = at_halt.unwrap();
            assert_eq!(w.pose(1), pose, "tick {t}: a halted robot does not move");
            assert_eq!(s[1].ranges, last.ranges, "tick {t}: no new readings");
            assert_eq!((s[1].halted, s[1].tick, s[1].episode, s[1].stall), (1, t + 1, 7, 0));
        } else {
            assert_eq!(s[1].halted, 0);
        }
    }
    assert_eq!(w.pose(0), p_alone[0]);
}

#[test]
fn bad_batches_and_configs_are_refused() {
    let map = square();
    assert!(matches!(World::new(map.clone(), &quiet(), 1, 1, &[]), Err(SimError::NoSlots)));
    let mut big = quiet();
    big.robot_radius = 1.5;
    assert!(matches!(World::new(map.clone(), &big, 1, 1, &[0]), Err(SimError::StartNotFree { .. })));
    let mut bad = quiet();
    bad.tick_seconds = 0.0;
    assert!(matches!(World::new(map.clone(), &bad, 1, 1, &[0]), Err(SimError::Config { .. })));
    let mut w = World::new(map, &quiet(), 1, 1, &[0, 1]).unwrap();
    let mut s = scans(2);
    assert!(matches!(w.try_step(&[drive(0.1, 0.0)], &mut s), Err(SimError::Slots { .. })));
    let bad_reset = MotorCommand { reset: 7, ..MotorCommand::default() };
    assert!(matches!(w.try_step(&[drive(0.1, 0.0), bad_reset], &mut s), Err(SimError::ResetCode { slot: 1, code: 7 })));
    assert!(matches!(
        w.try_step(&[drive(f64::NAN, 0.0), drive(0.0, 0.0)], &mut s),
        Err(SimError::NotFinite { slot: 0, .. })
    ));
    assert_eq!(w.tick(), 0, "refused batches change nothing");
}

#[test]
fn poses_are_written_for_observers() {
    let mut w = World::new(square(), &quiet(), 77, 1, &[0, 1]).unwrap();
    let mut s = scans(2);
    w.step(&[drive(0.25, 0.0), reset_to(2.0, 3.0, 1.0)], &mut s);
    let mut out = vec![PoseFrame::default(); 2];
    w.write_poses(&mut out);
    assert_eq!((out[0].run_id, out[0].tick, out[0].slot), (77, 1, 0));
    assert!((out[0].x - 1.025).abs() < 1e-12 && out[0].y == 1.0);
    assert_eq!((out[1].slot, out[1].x, out[1].y), (1, 2.0, 3.0));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
    /// Whatever it is told, with noise on, the robot never ends touching a wall.
    #[test]
    fn the_robot_is_never_inside_a_wall(seed in 0u64..1_000_000, cmds in prop::collection::vec((-1.0f64..1.0, -2.0f64..2.0, 1u32..15), 1..30)) {
        let map = Arc::new(Map::builtin("tmaze").unwrap());
        let mut w = World::new(map.clone(), &SimConfig::default(), 1, seed, &[0]).unwrap();
        for (v, omega, repeat) in cmds {
            for _ in 0..repeat {
                step1(&mut w, drive(v, omega));
                let p = w.pose(0);
                prop_assert!(map.is_free(p.x, p.y, 0.2), "inside a wall at {:?}", p);
            }
        }
    }
}

/// Open-loop driving at 500 mm/s down ACES's 36 m south hallway (1.8 m wide) from its west
/// end, motor noise on: the heading random walk (sd 0.01 rad a tick) drifts the robot into a
/// wall long before the far end. In the T-maze's 2 m top corridor at 250 mm/s, a 9 m run
/// succeeds far more often (measured with run seed 17: 1 of 40 in ACES, 37 of 40 in the
/// T-maze). That contrast is what the ACES experiment relies on.
#[test]
fn aces_hallways_defeat_open_loop_driving() {
    let run = |map: &str, from: (f64, f64), to_x: f64, v: f64| -> usize {
        let map = Arc::new(Map::builtin(map).unwrap());
        let trials: Vec<u64> = (0..40).collect();
        let mut w = World::new(map, &SimConfig::default(), 1, 17, &trials).unwrap();
        let mut s = scans(40);
        w.step(&vec![reset_to(from.0, from.1, 0.0); 40], &mut s);
        // A run succeeds if it reaches `to_x` before its first stall.
        let (mut stalled, mut arrived) = ([false; 40], [false; 40]);
        for _ in 0..2000 {
            w.step(&vec![drive(v, 0.0); 40], &mut s);
            for k in 0..40 {
                stalled[k] |= s[k].stall == 1;
                arrived[k] |= !stalled[k] && w.pose(k).x >= to_x;
            }
        }
        arrived.iter().filter(|&&a| a).count()
    };
    let aces = run("aces", (2.0, 0.9), 36.0, 0.5);
    let tmaze = run("tmaze", (0.6, 5.0), 9.0, 0.25);
    assert!(aces <= 2, "{aces} of 40 open-loop runs got down the 36 m hallway");
    assert!(tmaze >= aces + 8, "T-maze top corridor: {tmaze} of 40 runs got 8.4 m, ACES {aces}");
}

/// A robot that stalls (or is reset to where it stands) reads its last exact ranges again:
/// the bits a new cast from its pose gives, on the real building's grid, moving or not.
#[test]
fn a_robot_that_does_not_move_reads_the_ranges_a_new_cast_gives() {
    let map = Arc::new(Map::builtin("aces3").unwrap());
    let mut w = World::new(map.clone(), &SimConfig::default(), 1, 1, &[0]).unwrap();
    let mut scratch = LaserScratch::new(&map);
    let mut fresh = [0.0; BEAMS];
    let (mut stalls, mut moves) = (0, 0);
    for t in 0..600u64 {
        let here = w.pose(0);
        let c = match t % 150 {
            0..100 => drive(0.5, 0.0),
            100..110 => reset_to(here.x, here.y, here.theta),
            _ => drive(0.0, 1.0),
        };
        let s = step1(&mut w, c);
        if s.stall == 1 {
            stalls += 1
        } else {
            moves += 1
        }
        let slot = &w.slots[0];
        assert!(slot.exact_from.is_some_and(|q| q.same_bits(slot.pose)), "tick {t}: ranges of another pose");
        w.laser.cast(&map, slot.pose, &mut scratch, &mut fresh);
        assert_eq!(slot.exact.map(f64::to_bits), fresh.map(f64::to_bits), "tick {t}");
    }
    assert!(stalls > 50 && moves > 50, "{stalls} stalled ticks, {moves} others");
}
