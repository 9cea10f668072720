//! Maps from the command line, as a user meets them: `soda map render|check|import`, unknown
//! map names in every command, and `--start`/`--goal` on bare grids and built-in maps.

mod common;

use common::cli::*;
use predicates::prelude::*;
use predicates::str::contains;
use std::path::{Path, PathBuf};

// --- 1. soda map render: --width, the picture's format, never a partial file ---

#[test]
fn map_render_refuses_a_width_out_of_range_and_writes_nothing() {
    let d = tempfile::tempdir().unwrap();
    for w in ["100000", "0", "99", "8001", "-5"] {
        let a = soda(d.path()).args(["map", "render", "tmaze", "--out", "w.png", "--width", w]).assert().code(2);
        let e = stderr_of(&a);
        assert!(e.contains("'--width <WIDTH>'") && e.contains("100..=8000"), "--width {w}: {e}");
        assert!(files(d.path()).is_empty(), "--width {w} left {:?}", files(d.path()));
    }
    soda(d.path()).args(["map", "render", "tmaze", "--out", "w.png", "--width", "100"]).assert().success();
    assert!(std::fs::read(d.path().join("w.png")).unwrap().starts_with(b"\x89PNG\r\n\x1a\n"));
    assert_eq!(files(d.path()), ["w.png"], "no temporary file beside the picture");
}

#[test]
fn map_render_refuses_other_formats_folders_and_pictures_too_tall() {
    let d = tempfile::tempdir().unwrap();
    soda(d.path())
        .args(["map", "render", "tmaze", "--out", "w.gif"])
        .assert()
        .code(1)
        .stderr("error: --out w.gif: cannot write .gif pictures; fix: end the file name in .svg or .png\n");
    soda(d.path()).args(["map", "render", "tmaze", "--out", "w"]).assert().code(1).stderr(contains("no extension"));
    assert!(files(d.path()).is_empty());
    std::fs::create_dir(d.path().join("pic.svg")).unwrap();
    soda(d.path())
        .args(["map", "render", "tmaze", "--out", "pic.svg"])
        .assert()
        .code(1)
        .stderr(contains("is a folder"));
    // A corridor 1 m wide and 60 m long: 8000 px wide would make it 475,000 px tall.
    let tall = "start = { x = 0.5, y = 1, theta_deg = 90 }\n[[walls]]\nrect = [[0, 0], [1, 60]]\n";
    std::fs::write(d.path().join("tall.toml"), tall).unwrap();
    let a = soda(d.path()).args(["map", "render", "tall.toml", "--out", "t.png", "--width", "8000"]).assert().code(1);
    let e = stderr_of(&a);
    assert!(e.contains("px tall") && e.contains("--width"), "{e}");
    assert_eq!(files(d.path()), ["pic.svg", "tall.toml"]);
    // An unwritable folder: named, and nothing is left.
    soda(d.path())
        .args(["map", "render", "tmaze", "--out", "/proc/soda-no-such/t.svg"])
        .assert()
        .code(1)
        .stderr(contains("cannot create folder /proc/soda-no-such"));
}

// --- 4. unknown map names ---

#[test]
fn an_unknown_map_name_lists_the_builtins_in_every_command() {
    let d = tempfile::tempdir().unwrap();
    let model = common::small_gng(d.path(), 300);
    let model = model.to_str().unwrap();
    let runs: [&[&str]; 4] = [
        &["map", "check", "tmaz"],
        &["map", "render", "tmaz", "--out", "t.svg"],
        &["babble", "--map", "tmaz", "--steps", "5", "--out", "g.gng"],
        &["train", "--map", "tmaz", "--agent", "options", "--gng", model, "--episodes", "1", "--out", "run"],
    ];
    for args in runs {
        soda(d.path()).args(args).assert().code(1).stderr(
            "error: map tmaz: neither a built-in map nor a file; did you mean `tmaze`? fix: use a built-in map (tmaze, aces, aces3, aces3-traced) or the path of a map file (*.toml, or a map_server *.yaml or *.yml)\n",
        );
        assert_eq!(files(d.path()), ["small.gng"], "{args:?}");
    }
    soda(d.path())
        .args(["map", "check", "office"])
        .assert()
        .code(1)
        .stderr(contains(
            "neither a built-in map nor a file; fix: use a built-in map (tmaze, aces, aces3, aces3-traced)",
        ))
        .stderr(contains("did you mean").not());
}

// --- 6. --start and --goal ---

#[test]
fn map_check_tells_a_bare_grid_which_flags_and_commands_to_use() {
    let d = tempfile::tempdir().unwrap();
    bare_grid(d.path());
    let a = soda(d.path()).args(["map", "check", "room.yaml"]).assert().success();
    let e = stderr_of(&a);
    assert!(e.contains("pass --start X,Y,THETA_DEG to `soda babble`, `soda train` or `soda experiment`"), "{e}");
    assert!(e.contains("pass --goal X0,Y0,X1,Y1 (a rectangle) or --goal X,Y,R (a disc) to `soda train`"), "{e}");
    for cmd in ["babble", "train"] {
        let help = stdout_of(&soda(d.path()).args([cmd, "--help"]).assert().success());
        assert!(
            help.contains("--start <X,Y,THETA_DEG>") && help.contains("--goal <X0,Y0,X1,Y1|X,Y,R>"),
            "{cmd}: {help}"
        );
    }
    let a = soda(d.path()).args(["map", "check", "room.yaml", "--start", "2,1.5,0", "--goal", "3,1,3.5,2"]).assert();
    let out = stdout_of(&a.success());
    assert!(
        out.contains("start (2.00, 1.50) facing 0°") && out.contains("1 goal: rectangle [3, 3.5] × [1, 2]"),
        "{out}"
    );
}

#[test]
fn babble_and_train_run_on_a_bare_grid_given_a_start_and_a_goal() {
    let d = tempfile::tempdir().unwrap();
    bare_grid(d.path());
    let at = ["--map", "room.yaml", "--start", "2,1.5,0", "--pipelines", "1", "--quiet"];
    soda(d.path()).args(["babble", "--steps", "300", "--out", "g.gng"]).args(at).assert().success();
    let g = soda_perception::load_model(&d.path().join("g.gng")).unwrap();
    assert!(g.dim() == 180 && g.signals() >= 300, "{} {}", g.dim(), g.signals());
    let spec = soda_launch::spec::RunSpec::load(&d.path().join("g.gng.run/spec.json")).unwrap();
    let written = d.path().join("g.gng.run").join("map.toml");
    assert_eq!(PathBuf::from(&spec.map).canonicalize().unwrap(), written.canonicalize().unwrap());
    let m = soda_sim::Map::open(&spec.map).unwrap();
    assert!(m.has_start() && m.start.x == 2.0 && m.start.y == 1.5 && m.goals.is_empty());

    // Train needs both a start and a goal; refused before anything is written.
    let train = ["train", "--map", "room.yaml", "--agent", "options", "--gng", "g.gng", "--out", "run", "--quiet"];
    soda(d.path())
        .args(train)
        .args(["--episodes", "2"])
        .assert()
        .code(1)
        .stderr(contains("has no start pose; fix: pass --start X,Y,THETA_DEG"));
    soda(d.path())
        .args(train)
        .args(["--episodes", "2", "--start", "2,1.5,0"])
        .assert()
        .code(1)
        .stderr(contains("has no goal region").and(contains("--goal X0,Y0,X1,Y1")));
    soda(d.path())
        .args(train)
        .args(["--episodes", "2", "--start", "0.05,1.5,0", "--goal", "3,1,3.5,2"])
        .assert()
        .code(1)
        .stderr(contains("--start"));
    assert!(!d.path().join("run").exists(), "a refused run leaves no folder");
    soda(d.path())
        .args(train)
        .args(["--episodes", "2", "--trials", "2", "--pipelines", "1", "--start", "2,1.5,0", "--goal", "3,1,3.5,2"])
        .assert()
        .success();
    let rows = std::fs::read_to_string(d.path().join("run/episodes.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 2 * 2, "{rows}");
    assert!(d.path().join("run/map.toml").is_file());
}

#[test]
fn a_start_equal_to_the_maps_own_gives_the_same_network() {
    // The map written into the run folder is the same map: the run is the same, bit for bit.
    let d = tempfile::tempdir().unwrap();
    let run = ["babble", "--steps", "400", "--pipelines", "1", "--quiet", "--gng-preset", "fritzke"];
    soda(d.path()).args(run).args(["--out", "plain.gng"]).assert().success();
    soda(d.path()).args(run).args(["--out", "moved.gng", "--start", "1,5,0"]).assert().success();
    assert!(!d.path().join("plain.gng.run/map.toml").exists(), "no flag, no map file");
    assert!(d.path().join("moved.gng.run/map.toml").is_file());
    assert_eq!(std::fs::read(d.path().join("plain.gng")).unwrap(), std::fs::read(d.path().join("moved.gng")).unwrap());
    // The built-in grid map too: its embedded grid files go into the run folder beside the copy.
    let on_aces3 = [&run[..], &["--map", "aces3"]].concat();
    soda(d.path()).args(&on_aces3).args(["--out", "a.gng"]).assert().success();
    soda(d.path()).args(&on_aces3).args(["--out", "b.gng", "--start", "23.5,-18.6,180"]).assert().success();
    assert!(d.path().join("b.gng.run/aces3.pgm").is_file() && d.path().join("b.gng.run/map.toml").is_file());
    assert_eq!(std::fs::read(d.path().join("a.gng")).unwrap(), std::fs::read(d.path().join("b.gng")).unwrap());
}

/// The excerpt of the real ACES log the repository ships (`tests/data/`).
fn aces_excerpt() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/data/aces3-excerpt.log")
}

#[test]
fn map_import_makes_a_grid_that_loads_and_repeats_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let log = aces_excerpt();
    for out in ["a", "b"] {
        soda(dir.path())
            .args(["map", "import", log.to_str().unwrap(), "--out", out, "--name", "floor"])
            .assert()
            .success()
            .stdout(contains("40 scans").and(contains("wall segments")));
    }
    for f in ["floor.pgm", "floor.yaml"] {
        let a = std::fs::read(dir.path().join("a").join(f)).unwrap();
        assert_eq!(a, std::fs::read(dir.path().join("b").join(f)).unwrap(), "{f} repeats");
    }
    assert_eq!(files(&dir.path().join("a")), ["floor.pgm", "floor.yaml"], "no temporary file is left");
    // The grid is a map once it has a start: the first scan's pose (x, y, θ in degrees).
    let first = std::fs::read_to_string(&log).unwrap();
    let f: Vec<f64> = first
        .lines()
        .find(|l| l.starts_with("FLASER"))
        .unwrap()
        .split_whitespace()
        .skip(182)
        .take(3)
        .map(|t| t.parse().unwrap())
        .collect();
    let start = format!("{},{},{}", f[0], f[1], f[2].to_degrees());
    soda(dir.path())
        .args(["map", "check", "a/floor.yaml", "--start", &start])
        .assert()
        .success()
        .stdout(contains("wall segments").and(contains("free space")));
}

#[test]
fn map_import_names_the_bad_line_and_refuses_bad_thresholds() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(aces_excerpt()).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let broken = lines[5].replacen(" 0.", " x.", 1);
    lines[5] = &broken;
    std::fs::write(dir.path().join("bad.log"), lines.join("\n")).unwrap();
    let a = soda(dir.path()).args(["map", "import", "bad.log", "--out", "m"]).assert().code(1);
    let err = stderr_of(&a);
    assert!(err.contains("bad.log:6") && err.contains("`x."), "{err}");
    assert!(!dir.path().join("m").exists(), "nothing is written for a bad log");
    std::fs::write(dir.path().join("odom.log"), "ODOM 0 0 0 0 0 0 1 host 1\n").unwrap();
    let a = soda(dir.path()).args(["map", "import", "odom.log", "--out", "m"]).assert().code(1);
    assert!(stderr_of(&a).contains("no FLASER lines"));
    let log = aces_excerpt();
    let a = soda(dir.path())
        .args(["map", "import", log.to_str().unwrap(), "--out", "m", "--min-hit-ratio", "2"])
        .assert()
        .code(2);
    assert!(stderr_of(&a).contains("at most 1"), "{}", stderr_of(&a));
    let a = soda(dir.path()).args(["map", "import", "missing.log", "--out", "m"]).assert().code(1);
    assert!(stderr_of(&a).contains("cannot read log missing.log"));
}

/// `soda map check` on a grid map shows its bounds as the grid's cell sides add up, not with the
/// rounding of the sums (-47.2, not -47.199999999999996), and takes the traced grid by name.
#[test]
fn map_check_shows_a_grids_bounds_to_the_micrometre() {
    let dir = tempfile::tempdir().unwrap();
    soda(dir.path())
        .args(["map", "check", "aces3-traced"])
        .assert()
        .success()
        .stdout(contains("1202 wall segments; bounds [-26.1, 30.3] × [-47.2, 8.9] m (56.4 m × 56.1 m)"));
}
