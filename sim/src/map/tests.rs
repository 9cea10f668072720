use super::*;
use crate::error::MapError;
use builtin::edit_distance;
use soda_shared::seed::{Purpose, stream};
use std::path::Path;

fn toml_map(text: &str) -> Result<Map, MapError> {
    Map::from_toml_str(text, Path::new("test.toml"), None)
}

const SQUARE: &str = r#"
name = "square"
start = { x = 1, y = 1, theta_deg = 90 }
[[walls]]
rect = [[0, 0], [4, 4]]
"#;

/// Writes a binary PGM (P5), rows top first.
fn write_pgm(path: &Path, w: usize, h: usize, pixel: impl Fn(usize, usize) -> u8) {
    let mut bytes = format!("P5\n{w} {h}\n255\n").into_bytes();
    for row in 0..h {
        for col in 0..w {
            bytes.push(pixel(col, row));
        }
    }
    std::fs::write(path, bytes).unwrap();
}

const YAML: &str = "image: room.pgm\nresolution: 0.1\norigin: [-1.0, -2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

/// A 40 × 30 pixel grid at 0.1 m: a 1-pixel black border, white inside, a grey
/// (unknown, p = 0.5) 5 × 5 block at pixel columns 10..15, rows 10..15.
fn write_room(dir: &Path, yaml: &str) -> std::path::PathBuf {
    write_pgm(&dir.join("room.pgm"), 40, 30, |c, r| {
        if c == 0 || r == 0 || c == 39 || r == 29 {
            0
        } else if (10..15).contains(&c) && (10..15).contains(&r) {
            127
        } else {
            255
        }
    });
    let p = dir.join("room.yaml");
    std::fs::write(&p, yaml).unwrap();
    p
}

#[test]
fn builtin_tmaze_is_the_papers_t_room() {
    let m = Map::builtin("tmaze").unwrap();
    assert_eq!(m.bounds(), (0.0, 0.0, 10.0, 6.0));
    assert_eq!(m.walls().len(), 8);
    assert!(m.has_start());
    assert_eq!(m.start, Pose2::new(1.0, 5.0, 0.0));
    assert!(m.in_goal(5.0, 0.5) && !m.in_goal(5.0, 1.5));
    for name in ["tf_top_left", "tf_top_right", "tf_stem"] {
        let p = m.places[name];
        assert!(m.is_free(p.x, p.y, 0.2), "{name} is not free");
    }
    assert!(m.is_free(5.0, 2.0, 0.2), "stem");
    assert!(!m.is_free(2.0, 2.0, 0.0), "beside the stem is outside the T");
    assert!(!m.is_free(5.0, 5.9, 0.2), "touching the top wall");
    // Free area for the robot's centre: (10 − 0.4)(2 − 0.4) + (2 − 0.4)·4 = 21.76 m², to the raster.
    let a = m.free_area(0.2);
    assert!((a - 21.76).abs() < 0.3, "free area {a}");
    assert!(Map::builtin("nope").is_none());
}

#[test]
fn builtin_aces_is_a_closed_40m_floor_with_tiles() {
    let m = Map::builtin("aces").unwrap();
    assert_eq!(m.bounds(), (0.0, 0.0, 40.0, 40.0));
    assert_eq!(m.tile_size, Some(10.0));
    assert!(m.is_free(m.start.x, m.start.y, 0.2));
    // The lower-left goal is reachable free space; the inside of a solid block is not.
    assert!(m.in_goal(0.9, 0.9) && m.is_free(0.9, 0.9, 0.2));
    assert!(!m.is_free(15.0, 5.0, 0.0), "inside the south-west block, outside room A");
    assert!(m.is_free(8.5, 16.0, 0.2), "room A is reached through its door");
}

#[test]
fn open_takes_builtins_then_paths() {
    assert_eq!(Map::open("tmaze").unwrap().name, "tmaze");
    let err = Map::open("/no/such/map.toml").unwrap_err().to_string();
    assert!(err.contains("/no/such/map.toml") && err.contains("tmaze"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("sq.toml");
    std::fs::write(&p, SQUARE).unwrap();
    assert_eq!(Map::open(p.to_str().unwrap()).unwrap().name, "square");
    let err = Map::load(&dir.path().join("sq.txt")).unwrap_err();
    assert!(matches!(err, MapError::Format { .. }), "{err}");
}

#[test]
fn an_unknown_name_lists_the_builtins_and_the_closest() {
    let err = Map::open("tmaz").unwrap_err().to_string();
    assert!(err.starts_with("map tmaz: "), "{err}");
    assert!(err.contains("neither a built-in map nor a file") && err.contains("did you mean `tmaze`?"), "{err}");
    assert!(err.contains("tmaze, aces"), "{err}");
    let err = Map::open("ACES").unwrap_err().to_string();
    assert!(err.contains("did you mean `aces`?"), "{err}");
    let err = Map::open("office").unwrap_err().to_string();
    assert!(err.contains("nor a file; fix: use a built-in map") && !err.contains("did you mean"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let err = Map::open(dir.path().to_str().unwrap()).unwrap_err().to_string();
    assert!(err.contains("a folder"), "{err}");
    assert_eq!(edit_distance("tmaz", "tmaze"), 1);
    assert_eq!(edit_distance("", "aces"), 4);
    assert_eq!(edit_distance("acse", "aces"), 2);
}

#[test]
fn is_free_means_disc_clear_and_inside() {
    let m = toml_map(SQUARE).unwrap();
    assert!(m.is_free(2.0, 2.0, 1.99));
    assert!(!m.is_free(2.0, 2.0, 2.0), "touching counts as not free");
    assert!(!m.is_free(0.1, 2.0, 0.2));
    assert!(!m.is_free(-1.0, 2.0, 0.0), "outside the bounds");
    assert!(m.is_free(3.95, 3.95, 0.0));
}

#[test]
fn random_free_poses_are_free_and_uniform() {
    let m = Map::builtin("tmaze").unwrap();
    let mut rng = stream(3, 0, Purpose::Reset);
    let n = 20_000;
    let mut in_stem = 0;
    let mut heading_east_half = 0;
    for _ in 0..n {
        let p = m.random_free_pose(&mut rng, 0.2);
        assert!(m.is_free(p.x, p.y, 0.2));
        assert!((-PI..PI).contains(&p.theta));
        if p.y < 4.0 - 0.2 {
            in_stem += 1;
        }
        if p.theta.cos() > 0.0 {
            heading_east_half += 1;
        }
    }
    // Free centres: stem below y = 3.8 is 1.6 × 3.8 = 6.08 m² of 21.76 m² (0.2794). Binomial
    // sd √(p(1−p)/n) = 0.0032; the tolerance is 5 sd.
    let f = in_stem as f64 / n as f64;
    assert!((f - 6.08 / 21.76).abs() < 0.016, "stem fraction {f}");
    let h = heading_east_half as f64 / n as f64;
    assert!((h - 0.5).abs() < 0.018, "headings {h}");
}

#[test]
fn a_start_and_a_goal_apply_or_are_refused() {
    let mut m = Map::builtin("tmaze").unwrap();
    let e = m.set_start(Pose2::new(2.0, 2.0, 0.0)).unwrap_err().to_string();
    assert!(e.contains("--start") && e.contains("inside the walls"), "beside the stem is outside the T: {e}");
    m.set_start(Pose2::new(5.0, 2.0, 0.0)).unwrap();
    assert_eq!(m.start.x, 5.0);
    m.add_goal(Region::Circle { x: 9.0, y: 5.0, r: 0.5 }).unwrap();
    assert!(m.in_goal(9.2, 5.0));
    assert!(m.add_goal(Region::Circle { x: 2.0, y: 2.0, r: 0.5 }).is_err());
}

#[test]
fn map_server_grid_loads_with_walls_on_cell_edges() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_room(dir.path(), YAML);
    let m = Map::load(&p).unwrap();
    assert_eq!(m.name, "room");
    assert!(!m.has_start(), "a bare grid has no start");
    // Image 40 × 30 px at 0.1 m from origin (−1, −2); the walls are the inner edges of the
    // one-pixel black border.
    let (x0, y0, x1, y1) = m.bounds();
    assert!(
        (x0 + 0.9).abs() < 1e-12 && (y0 + 1.9).abs() < 1e-12 && (x1 - 2.9).abs() < 1e-12 && (y1 - 0.9).abs() < 1e-12,
        "{:?}",
        m.bounds()
    );
    // Free inside is x in [−0.9, 2.9], y in [−1.9, 0.9]; the unknown block (an obstacle)
    // covers columns 10..15 → x in [0, 0.5] and rows 10..15 from the top → y in [−0.5, 0].
    assert!(m.is_free(-0.5, -1.5, 0.3));
    assert!(!m.is_free(0.25, -0.25, 0.0), "unknown is an obstacle");
    assert!(!m.is_free(-0.95, 0.0, 0.0), "the black border");
    assert!(m.is_free(m.start.x, m.start.y, 0.25), "placeholder start is free");
    // The outer boundary is four merged walls, the block four more.
    assert_eq!(m.walls().len(), 8, "{:?}", m.walls());
}

#[test]
fn unknown_cells_can_be_free_through_a_native_wrapper() {
    let dir = tempfile::tempdir().unwrap();
    write_room(dir.path(), YAML);
    let head = "name = \"wrapped\"\ngrid = \"room.yaml\"\nunknown_cells = \"free\"\nstart = { x = 0.25, y = -0.25, theta_deg = 0 }\n";
    let p = dir.path().join("wrapped.toml");
    std::fs::write(&p, format!("{head}[[goals]]\ncircle = {{ x = 2, y = 0, r = 0.3 }}\n")).unwrap();
    let m = Map::load(&p).unwrap();
    assert!(m.is_free(0.25, -0.25, 0.0), "unknown is free now");
    assert!(m.in_goal(2.0, 0.1));
    assert_eq!(m.walls().len(), 4, "only the outer boundary is left");
    // An added wall at x = 1.5 cuts the goal off from the start.
    std::fs::write(
        &p,
        format!("{head}[[walls]]\npolyline = [[1.5, -2], [1.5, 1]]\n[[goals]]\ncircle = {{ x = 2, y = 0, r = 0.3 }}\n"),
    )
    .unwrap();
    let e = Map::load(&p).unwrap_err().to_string();
    assert!(e.contains("wrapped.toml:7") && e.contains("goals[0]"), "{e}");
}

#[test]
fn a_wall_tolerance_simplifies_a_grids_walls_and_bad_ones_are_named() {
    let dir = tempfile::tempdir().unwrap();
    write_room(dir.path(), YAML);
    let p = dir.path().join("wrapped.toml");
    let head = "grid = \"room.yaml\"\nstart = { x = -0.5, y = -1.5, theta_deg = 0 }\n";
    std::fs::write(&p, format!("{head}wall_tolerance = 0.05\n")).unwrap();
    let m = Map::load(&p).unwrap();
    assert_eq!(m.walls().len(), 8, "rectangles stay four walls each: {:?}", m.walls());
    assert!(m.is_free(-0.5, -1.5, 0.3) && !m.is_free(0.25, -0.25, 0.0));
    for (value, problem) in [("-0.1", "is -0.1"), ("0.3", "is 0.3"), ("nan", "is NaN")] {
        std::fs::write(&p, format!("{head}wall_tolerance = {value}\n")).unwrap();
        let e = Map::load(&p).unwrap_err().to_string();
        assert!(
            e.contains("wrapped.toml:3")
                && e.contains("wall_tolerance")
                && e.contains(problem)
                && e.contains("to 0.2 (2 cells of 0.1 m)"),
            "{e}"
        );
    }
    let e = err_of(&format!("wall_tolerance = 0.1\n{SQUARE}"));
    assert!(e.contains("wall_tolerance") && e.contains("without a grid") && e.contains("fix"), "{e}");
}

#[test]
fn the_real_building_with_a_wall_tolerance_keeps_its_rooms_shut() {
    let exact = Map::builtin("aces3").unwrap();
    let m = Map::builtin("aces3-traced").unwrap();
    assert!(
        m.walls().len() * 2 < exact.walls().len(),
        "{} walls within a cell against {} cell-edge runs",
        m.walls().len(),
        exact.walls().len()
    );
    // The same free space to within the tolerance: a disc that clears the exact walls by
    // more than 0.1 m clears the simplified ones, and the flood from the start (which refuses
    // a map whose walls let it out) reached as much floor.
    let mut rng = stream(1, 0, Purpose::Reset);
    for _ in 0..2000 {
        let p = exact.random_free_pose(&mut rng, 0.3);
        assert!(m.is_free(p.x, p.y, 0.2), "{p:?} is free of the exact walls by 0.3 m");
    }
    let (a, b) = (exact.free_area(0.2), m.free_area(0.2));
    assert!((a - b).abs() < 0.02 * a, "free floor {a} m² exact, {b} m² simplified");
    // Free cells that a simplified wall cuts off from the start are not free space: the flood
    // tests the walls (cells of the grid alone it takes as they are).
    let (a, b) = (exact.free_area(0.0), m.free_area(0.0));
    assert!(b < a - 1.0, "free space {a} m² exact, {b} m² simplified");
    assert!(m.is_free(m.start.x, m.start.y, 0.2) && m.in_goal(-20.6, -37.6));
}

#[test]
fn a_start_outside_the_walls_is_refused() {
    let e = err_of(
        "start = { x = 2, y = 2 }\n[[walls]]\npolygon = [[0, 6], [10, 6], [10, 4], [6, 4], [6, 0], [4, 0], [4, 4], [0, 4]]\n",
    );
    assert!(e.contains("test.toml:1") && e.contains("not enclosed"), "{e}");
    let e = err_of("start = { x = 1, y = 1 }\n[[walls]]\npolyline = [[0, 0], [4, 0], [4, 4], [0, 4]]\n");
    assert!(e.contains("not enclosed"), "an unclosed room: {e}");
}

#[test]
fn free_space_is_what_the_start_reaches() {
    // A wall splitting the square: the far side is not free space.
    let text = format!("{SQUARE}[[walls]]\npolyline = [[2, 0], [2, 4]]\n");
    let m = toml_map(&text).unwrap();
    assert!(m.is_free(1.0, 3.0, 0.1));
    assert!(!m.is_free(3.0, 3.0, 0.1));
    let bad = format!("{text}[places]\nfar = {{ x = 3, y = 3 }}\n");
    let err = toml_map(&bad).unwrap_err().to_string();
    assert!(err.contains("places.far") && err.contains("test.toml:9"), "{err}");
}

fn err_of(text: &str) -> String {
    toml_map(text).unwrap_err().to_string()
}

#[test]
fn each_bad_native_map_names_line_field_and_fix() {
    let e = err_of("name = \"x\"\n[[walls]]\nrect = [[0, 0], [4, 4]]\n");
    assert!(e.contains("`start` is missing") && e.contains("fix"), "{e}");
    let e = err_of("start = { x = 9, y = 1 }\n[[walls]]\nrect = [[0, 0], [4, 4]]\n");
    assert!(e.contains("test.toml:1") && e.contains("`start`"), "{e}");
    let e = err_of("start = { x = 0, y = 1 }\n[[walls]]\nrect = [[0, 0], [4, 4]]\n");
    assert!(e.contains("on a wall"), "{e}");
    let e = err_of(&format!("{SQUARE}[[goals]]\nrect = [[5, 5], [6, 6]]\n"));
    assert!(e.contains("goals[0]") && e.contains("test.toml:6"), "{e}");
    let e = err_of(&format!("{SQUARE}colour = 3\n"));
    assert!(e.contains("colour") && e.contains("test.toml:6"), "{e}");
    let e = err_of(&format!("{SQUARE}[[walls]]\nrectangle = [[0, 0], [1, 1]]\n"));
    assert!(e.contains("rectangle") && e.contains("test.toml:7"), "{e}");
    let e = err_of("start = { x = 1, y = 1 \n");
    assert!(e.contains("test.toml:1"), "{e}");
    let e = err_of(&format!("{SQUARE}[[walls]]\npolyline = [[0, 0]]\n"));
    assert!(e.contains("walls[1]") && e.contains("at least 2"), "{e}");
    let e = err_of(&format!("{SQUARE}[[walls]]\npolyline = [[0, 0], [1, 1]]\nrect = [[0, 0], [1, 1]]\n"));
    assert!(e.contains("exactly one"), "{e}");
    let e = err_of(&format!("{SQUARE}tile_size = -1\n"));
    assert!(e.contains("tile_size") && e.contains("fix"), "{e}");
    let e = err_of("start = { x = 1, y = 1 }\n");
    assert!(e.contains("no walls"), "{e}");
    let e = err_of(&format!("{SQUARE}[[goals]]\ncircle = {{ x = 1, y = 1, r = 0 }}\n"));
    assert!(e.contains("goals[0]") && e.contains("radius"), "{e}");
}

#[test]
fn each_bad_grid_map_names_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let check = |yaml: &str, want: &[&str]| {
        let p = write_room(d, yaml);
        let e = Map::load(&p).unwrap_err().to_string();
        for w in want {
            assert!(e.contains(w), "`{w}` not in: {e}");
        }
        assert!(e.contains("room.yaml"), "{e}");
    };
    check(&YAML.replace("resolution: 0.1", "resolution: 0"), &["resolution", "room.yaml:2", "greater than 0"]);
    check(&YAML.replace("resolution: 0.1", "resolution: -0.1"), &["resolution"]);
    check(&YAML.replace("occupied_thresh: 0.65", "occupied_thresh: 1.5"), &["occupied_thresh", "[0, 1]"]);
    check(&YAML.replace("free_thresh: 0.196", "free_thresh: 0.7"), &["free_thresh", "not below"]);
    check(&YAML.replace("room.pgm", "missing.pgm"), &["missing.pgm", "cannot be opened", "room.yaml:1"]);
    check(&format!("{YAML}colour: red\n"), &["colour"]);
    check(&YAML.replace("[-1.0, -2.0, 0.0]", "[-1.0, -2.0, 0.5]"), &["yaw"]);
    check(&YAML.replace("negate: 0", "negate: 2"), &["negate"]);
    check(&format!("{YAML}mode: fancy\n"), &["mode", "trinary"]);
    check(&YAML.replace("resolution: 0.1\n", ""), &["resolution"]);
    // Not an image at all.
    std::fs::write(d.join("junk.pgm"), b"hello, world").unwrap();
    let p = d.join("junk.yaml");
    std::fs::write(&p, YAML.replace("room.pgm", "junk.pgm")).unwrap();
    let e = Map::load(&p).unwrap_err().to_string();
    assert!(e.contains("junk.pgm") && e.contains("image"), "{e}");
}

#[test]
fn negate_and_png_are_understood() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A negated PNG: value 255 is occupied. A free 10 × 10 square inside an occupied frame.
    let mut img = image::GrayImage::new(12, 12);
    for (x, y, p) in img.enumerate_pixels_mut() {
        p[0] = if x == 0 || y == 0 || x == 11 || y == 11 { 255 } else { 0 };
    }
    img.save(d.join("neg.png")).unwrap();
    let yaml = "image: neg.png\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 1\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n";
    std::fs::write(d.join("neg.yaml"), yaml).unwrap();
    let m = Map::load(&d.join("neg.yaml")).unwrap();
    assert!(m.is_free(3.0, 3.0, 2.0));
    assert!(!m.is_free(0.25, 3.0, 0.0));
    assert!((m.free_area(0.0) - 25.0).abs() < 1e-9, "{}", m.free_area(0.0));
}

#[test]
fn builtin_maps_equal_their_files() {
    for name in BUILTIN_NAMES {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../maps").join(format!("{name}.toml"));
        let a = Map::load(&path).unwrap();
        let b = Map::builtin(name).unwrap();
        assert_eq!(a.walls(), b.walls());
        assert_eq!((a.start, &a.goals, &a.places), (b.start, &b.goals, &b.places));
    }
}
