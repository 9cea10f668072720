//! The `soda` binary run as a user would, with wrong inputs: every number is checked at the edge
//! with a message naming the flag and its range, no command panics, and a refused command leaves
//! no file behind. Also: `--start`/`--goal` on a bare occupancy grid, the GNG flag names, the help
//! texts, and the action names of `soda observe`.

mod common;

use assert_cmd::Command;
use predicates::prelude::*;
use predicates::str::contains;
use std::path::{Path, PathBuf};

fn soda(dir: &Path) -> Command {
    let mut c = Command::cargo_bin("soda").unwrap();
    c.current_dir(dir);
    c
}

/// The names in `dir`, sorted (hidden temporary files included).
fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// `a` then `b`.
fn with<'a>(a: &[&'a str], b: &[&'a str]) -> Vec<&'a str> {
    [a, b].concat()
}

/// The help paragraph of `flag`: from it to the next flag.
fn flag_help<'h>(help: &'h str, flag: &str) -> &'h str {
    let start = help.find(&format!("  {flag} ")).unwrap_or_else(|| panic!("{flag} not in:\n{help}"));
    let rest = &help[start + 2..];
    let end = rest.find("\n  -").map_or(rest.len(), |e| e + 1);
    &rest[..end]
}

fn stderr_of(a: &assert_cmd::assert::Assert) -> String {
    String::from_utf8_lossy(&a.get_output().stderr).into_owned()
}

fn stdout_of(a: &assert_cmd::assert::Assert) -> String {
    String::from_utf8_lossy(&a.get_output().stdout).into_owned()
}

/// A binary PGM of `w × h` pixels.
fn write_pgm(path: &Path, w: usize, h: usize, px: impl Fn(usize, usize) -> u8) {
    let mut bytes = format!("P5\n{w} {h}\n255\n").into_bytes();
    for r in 0..h {
        for c in 0..w {
            bytes.push(px(c, r));
        }
    }
    std::fs::write(path, bytes).unwrap();
}

/// A bare map_server grid: a 4 m × 3 m room (0.1 m cells, a black border), no start, no goal.
fn bare_grid(dir: &Path) -> PathBuf {
    write_pgm(&dir.join("room.pgm"), 40, 30, |c, r| if c == 0 || r == 0 || c == 39 || r == 29 { 0 } else { 255 });
    let p = dir.join("room.yaml");
    std::fs::write(
        &p,
        "image: room.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    p
}

/// A CSV of `n` points of the unit square, with a header.
fn square_csv(dir: &Path, n: usize) -> PathBuf {
    let mut text = String::from("x,y\n");
    for i in 0..n {
        text += &format!("{},{}\n", (i * 7 % 13) as f32 / 13.0, (i * 5 % 11) as f32 / 11.0);
    }
    let p = dir.join("sq.csv");
    std::fs::write(&p, text).unwrap();
    p
}

/// Fits a small 2-D model in `dir` as `name` with `extra` flags; returns its bytes.
fn fit(dir: &Path, name: &str, extra: &[&str]) -> Vec<u8> {
    square_csv(dir, 60);
    soda(dir)
        .args(["gng", "fit", "--input", "sq.csv", "--header", "--out", name, "--epochs", "3"])
        .args(extra)
        .assert()
        .success();
    std::fs::read(dir.join(name)).unwrap()
}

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

// --- 2. counts of zero ---

#[test]
fn run_counts_of_zero_are_refused_with_the_flag_named() {
    let d = tempfile::tempdir().unwrap();
    let babble = ["babble", "--steps", "10", "--out", "g.gng"];
    let train = ["train", "--agent", "options", "--gng", "g.gng", "--episodes", "1", "--out", "run"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (with(&babble, &["--pipelines", "0"]), "--pipelines"),
        (with(&babble, &["--slots", "0"]), "--slots"),
        (with(&babble, &["--gngs", "0"]), "--gngs"),
        (with(&babble, &["--max-ticks", "0"]), "--max-ticks"),
        (vec!["babble", "--steps", "0", "--out", "g.gng"], "--steps"),
        (with(&train, &["--trials", "0"]), "--trials"),
        (with(&train, &["--pipelines", "0"]), "--pipelines"),
        (with(&train, &["--slots", "0"]), "--slots"),
        (vec!["train", "--agent", "options", "--gng", "g.gng", "--episodes", "0", "--out", "run"], "--episodes"),
    ];
    for (args, flag) in cases {
        let a = soda(d.path()).args(&args).assert().code(2);
        let e = stderr_of(&a);
        assert!(e.contains(&format!("'{flag} <")) && e.contains("use 1 or more"), "{args:?}: {e}");
        assert!(files(d.path()).is_empty(), "{args:?} left {:?}", files(d.path()));
    }
    // The default stays one pipeline per core.
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let a = soda(d.path()).args(["babble", "--help"]).assert().success();
    assert!(stdout_of(&a).contains(&format!("[default: {cores}]")), "{}", stdout_of(&a));
}

// --- 3. soda gng fit|eval|show ---

#[test]
fn gng_fit_refuses_zero_epochs_and_too_many_and_saves_nothing() {
    let d = tempfile::tempdir().unwrap();
    square_csv(d.path(), 5);
    let fit = ["gng", "fit", "--input", "sq.csv", "--header", "--out", "m.gng"];
    let a = soda(d.path()).args(fit).args(["--epochs", "0"]).assert().code(2);
    let e = stderr_of(&a);
    assert!(e.contains("'--epochs <EPOCHS>'") && e.contains("use 1 or more"), "{e}");
    // 5 rows × (2^64 − 1) epochs overflowed the signal count: a panic before.
    soda(d.path())
        .args(fit)
        .args(["--epochs", &u64::MAX.to_string()])
        .assert()
        .code(1)
        .stderr(contains("more signals than the network counts"));
    assert_eq!(files(d.path()), ["sq.csv"]);
}

#[test]
fn gng_show_draws_svg_only_and_checks_before_printing() {
    let d = tempfile::tempdir().unwrap();
    fit(d.path(), "m.gng", &["--set", "max_units=8", "--set", "lambda=20"]);
    let a = soda(d.path()).args(["gng", "show", "m.gng", "--svg", "r.png"]).assert().code(1);
    assert_eq!(stderr_of(&a), "error: --svg r.png: cannot write .png pictures; fix: end the file name in .svg\n");
    assert!(stdout_of(&a).is_empty(), "nothing printed before the refusal");
    soda(d.path())
        .args(["gng", "show", "m.gng", "--svg", "r.svg", "--input", "sq.csv", "--header"])
        .assert()
        .success()
        .stdout(contains("# drew r.svg"));
    assert!(std::fs::read_to_string(d.path().join("r.svg")).unwrap().starts_with("<svg"));
    assert_eq!(files(d.path()), ["m.gng", "r.svg", "sq.csv"]);
}

#[test]
fn gng_fit_takes_the_babble_flag_names_and_keeps_the_old_ones() {
    let d = tempfile::tempdir().unwrap();
    let new = fit(d.path(), "new.gng", &["--gng-preset", "soda-laser", "--set", "max_units=8", "--set", "lambda=20"]);
    let old = fit(d.path(), "old.gng", &["--preset", "soda-laser", "--param", "max_units=8", "--param", "lambda=20"]);
    assert_eq!(new, old);
    let fritzke = fit(d.path(), "f.gng", &["--set", "max_units=8", "--set", "lambda=20"]);
    assert_ne!(new, fritzke, "the presets differ");
    std::fs::write(d.path().join("g.toml"), "lambda = 0\n").unwrap();
    let bad = soda(d.path())
        .args(["gng", "fit", "--input", "sq.csv", "--header", "--out", "c.gng", "--gng-config", "g.toml"])
        .assert()
        .code(1);
    assert!(stderr_of(&bad).contains("config g.toml"), "{}", stderr_of(&bad));
    assert!(!d.path().join("c.gng").exists());
    soda(d.path())
        .args([
            "gng",
            "fit",
            "--input",
            "sq.csv",
            "--out",
            "x.gng",
            "--gng-preset",
            "fritzke",
            "--gng-config",
            "g.toml",
        ])
        .assert()
        .code(1)
        .stderr(contains("config g.toml"));
    // The seed defaults to 1 (it was 0): only --shuffle reads it.
    let shuffled = ["--shuffle", "--set", "max_units=8", "--set", "lambda=20"];
    let default = fit(d.path(), "s.gng", &shuffled);
    assert_eq!(default, fit(d.path(), "s1.gng", &with(&shuffled, &["--seed", "1"])));
    assert_ne!(default, fit(d.path(), "s0.gng", &with(&shuffled, &["--seed", "0"])));
    let help = stdout_of(&soda(d.path()).args(["gng", "fit", "--help"]).assert().success());
    for want in ["--gng-config", "--set <NAME=VALUE>"] {
        assert!(help.contains(want), "`{want}` not in gng fit --help:\n{help}");
    }
    let preset = flag_help(&help, "--gng-preset");
    assert!(preset.contains("[default: fritzke]") && preset.contains("any kind"), "{preset}");
    assert!(flag_help(&help, "--seed").contains("[default: 1]"), "{help}");
    assert!(!help.contains("--param") && !help.contains(" --preset") && !help.contains(" --config"), "{help}");
    let help = stdout_of(&soda(d.path()).args(["babble", "--help"]).assert().success());
    let preset = flag_help(&help, "--gng-preset");
    for want in ["[default: soda-laser]", "laser scans", "`soda gng fit` defaults to fritzke"] {
        assert!(preset.contains(want), "`{want}` not in babble --help --gng-preset:\n{preset}");
    }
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
            "error: map tmaz: neither a built-in map nor a file; did you mean `tmaze`? fix: use a built-in map (tmaze, aces, aces3) or the path of a map file (*.toml, or a map_server *.yaml or *.yml)\n",
        );
        assert_eq!(files(d.path()), ["small.gng"], "{args:?}");
    }
    soda(d.path())
        .args(["map", "check", "office"])
        .assert()
        .code(1)
        .stderr(contains("neither a built-in map nor a file; fix: use a built-in map (tmaze, aces, aces3)"))
        .stderr(contains("did you mean").not());
}

// --- 5. float flags ---

#[test]
fn negative_and_non_finite_numbers_reach_the_validator() {
    let d = tempfile::tempdir().unwrap();
    for r in [["--radius", "-1"], ["--radius=-1", ""], ["--radius", "nan"], ["--radius", "inf"], ["--radius", "0"]] {
        let a =
            soda(d.path()).args(["map", "check", "tmaze"]).args(r.iter().filter(|s| !s.is_empty())).assert().code(2);
        let e = stderr_of(&a);
        assert!(
            e.contains("for '--radius <RADIUS>'") && e.contains("must be a finite number greater than 0"),
            "{r:?}: {e}"
        );
        assert!(!e.contains("tip:"), "{r:?}: a clap tip instead of the range: {e}");
    }
    // Every numeric flag takes a negative number to its own check, not to clap's `-- -1` tip.
    let negative: [&[&str]; 6] = [
        &["babble", "--out", "g.gng", "--steps", "-1"],
        &["babble", "--steps", "5", "--out", "g.gng", "--pipelines", "-1"],
        &["train", "--agent", "options", "--gng", "g.gng", "--out", "r", "--episodes", "-3"],
        &["gng", "fit", "--input", "x.csv", "--out", "m.gng", "--epochs", "-1"],
        &["gng", "fit", "--input", "x.csv", "--out", "m.gng", "--seed", "-1"],
        &["observe", "0000000000000000", "--ticks", "-1"],
    ];
    for args in negative {
        let a = soda(d.path()).args(args).assert().code(2);
        let e = stderr_of(&a);
        assert!(e.contains("invalid value '-") && !e.contains("tip:"), "{args:?}: {e}");
    }
    let cases: [&[&str]; 3] = [
        &["babble", "--steps", "5", "--out", "g.gng", "--rtf", "-2"],
        &["babble", "--steps", "5", "--out", "g.gng", "--rtf", "0"],
        &["observe", "0000000000000000", "--seconds", "-1"],
    ];
    for args in cases {
        let a = soda(d.path()).args(args).assert().code(2);
        assert!(stderr_of(&a).contains("must be a finite number greater than 0"), "{args:?}: {}", stderr_of(&a));
    }
    soda(d.path())
        .args(["observe", "0000000000000000", "--every-ms", "0"])
        .assert()
        .code(2)
        .stderr(contains("'--every-ms <EVERY_MS>'").and(contains("1..=60000")));
    assert!(files(d.path()).is_empty());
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

// --- 8. help texts ---

#[test]
fn help_texts_say_how_networks_are_named_and_shared() {
    let d = tempfile::tempdir().unwrap();
    let help = stdout_of(&soda(d.path()).args(["train", "--help"]).assert().success());
    assert!(help.contains("a comma list") && help.contains("trial t serves network t mod n"), "{help}");
    let help = stdout_of(&soda(d.path()).args(["babble", "--help"]).assert().success());
    assert!(
        help.contains("`OUT-0`, `OUT-1`, … `OUT-<G-1>`") && help.contains("g.gng-0") && help.contains("OUT.run"),
        "{help}"
    );
    // The names the help gives are the names written.
    soda(d.path()).args(["babble", "--steps", "50", "--gngs", "2", "--out", "g.gng", "--quiet"]).assert().success();
    assert_eq!(files(d.path()), ["g.gng-0", "g.gng-1", "g.gng.run"]);
}

// --- 9. soda observe names actions ---

#[test]
fn observe_names_actions_and_keeps_the_numbers_in_json_lines() {
    let d = tempfile::tempdir().unwrap();
    let model = common::small_gng(d.path(), 1500);
    let launcher = std::process::Command::new(common::soda())
        .current_dir(d.path())
        .args(["train", "--agent", "options", "--episodes", "1000", "--pipelines", "1", "--rtf", "4", "--quiet"])
        .args(["--out", "run", "--gng"])
        .arg(&model)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut launcher = common::Launcher(launcher);
    let run = common::wait_run_id(&d.path().join("run"));
    let a = soda(d.path())
        .args(["observe", &run.to_string(), "--ticks", "30", "--every-ms", "5", "--print", "--jsonl", "o.jsonl"])
        .timeout(std::time::Duration::from_secs(60))
        .assert()
        .success();
    let printed: Vec<String> = stdout_of(&a).lines().map(str::to_owned).collect();
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(d.path().join("o.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!((printed.len(), lines.len()), (30, 30));
    let mut named = 0;
    for (p, v) in printed.iter().zip(&lines) {
        let shown = p.split("action ").nth(1).unwrap().split("  ").next().unwrap();
        match v["action"].as_u64() {
            None => assert!(v["action_name"].is_null() && shown == "-", "{p} / {v}"),
            Some(n) => {
                // An options agent labels TF_ij as i + 4·j.
                let (i, j) = (n as usize % 4, n as usize / 4);
                let dirs = ["forward", "backward", "left", "right"];
                let j = if j == 256 { "none".to_owned() } else { j.to_string() };
                let want = format!("TF(i={}, j={j})", dirs[i]);
                assert_eq!(v["action_name"], want.as_str(), "{v}");
                assert_eq!(shown, want, "{p}");
                named += 1;
            }
        }
    }
    assert!(named > 0, "no command seen in 30 ticks: {printed:?}");
    // SIGTERM: the launcher stops its workers and cleans up.
    unsafe { libc::kill(launcher.id() as i32, libc::SIGTERM) };
    assert!(!launcher.wait().unwrap().success());
    common::assert_no_leftovers(run);
}

// --- 10. wrong inputs: one clear line each, never a panic, no file left ---

#[test]
fn wrong_inputs_get_one_clear_line_each() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    fit(p, "m.gng", &["--set", "max_units=8", "--set", "lambda=20"]);
    std::fs::write(p.join("empty.csv"), "").unwrap();
    std::fs::write(p.join("ragged.csv"), "1,2\n3\n").unwrap();
    std::fs::write(p.join("three.csv"), "1,2,3\n").unwrap();
    std::fs::write(p.join("empty.gng"), "").unwrap();
    std::fs::write(p.join("empty.toml"), "").unwrap();
    std::fs::write(p.join("afile"), "x").unwrap();
    std::fs::create_dir(p.join("adir")).unwrap();
    let before = files(p);
    let sq = std::fs::read(p.join("sq.csv")).unwrap();
    let fit_ = |input: &'static str, out: &'static str| vec!["gng", "fit", "--input", input, "--out", out];
    let train =
        |gng: &'static str| vec!["train", "--agent", "options", "--episodes", "1", "--out", "run", "--gng", gng];
    let cases: Vec<(Vec<&str>, i32, &str)> = vec![
        (fit_("empty.csv", "n.gng"), 1, "empty.csv: no rows of numbers"),
        (fit_("ragged.csv", "n.gng"), 1, "ragged.csv:2: 1 columns, but line 1 has 2"),
        (fit_("adir", "n.gng"), 1, "cannot read adir: Is a directory"),
        (fit_("missing.csv", "n.gng"), 1, "cannot read missing.csv: No such file or directory"),
        (with(&fit_("sq.csv", "adir"), &["--header"]), 1, "--out adir: a folder"),
        (with(&fit_("sq.csv", "sq.csv"), &["--header"]), 1, "--out sq.csv is the --input file"),
        (with(&fit_("sq.csv", "afile/n.gng"), &["--header"]), 1, "afile is a file, not a folder"),
        (with(&fit_("sq.csv", "n.gng"), &["--header", "--set", "lamda=3"]), 1, "no GNG parameter `lamda`"),
        (vec!["gng", "eval", "--model", "sq.csv", "--input", "sq.csv"], 1, "sq.csv is not a SODA GNG model"),
        (vec!["gng", "eval", "--model", "m.gng", "--input", "three.csv"], 1, "three.csv has 3 columns"),
        (vec!["gng", "eval", "--model", "adir", "--input", "sq.csv"], 1, "cannot read model adir: Is a directory"),
        (vec!["gng", "show", "empty.gng"], 1, "model empty.gng is truncated"),
        (vec!["map", "check", "missing.toml"], 1, "cannot read map missing.toml: No such file or directory"),
        (vec!["map", "check", "empty.toml"], 1, "`start` is missing"),
        (vec!["map", "check", "sq.csv"], 1, "map sq.csv: unknown map format"),
        (vec!["map", "check", "adir"], 1, "map adir: a folder, neither a built-in map nor a map file"),
        (train("adir"), 1, "--gng adir: cannot read model adir: Is a directory"),
        (train("sq.csv"), 1, "--gng sq.csv: sq.csv is not a SODA GNG model"),
        (train("m.gng"), 1, "model m.gng is for inputs of dimension 2, 180 expected"),
        (train("missing.gng"), 1, "--gng missing.gng: no such file; fix: babble one"),
        (vec!["babble", "--steps", "5", "--out", "adir"], 1, "--out adir: adir is a folder"),
        (vec!["babble", "--steps", "5", "--out", "g.gng", "--start", "2,2,0"], 1, "`--start` is not inside the walls"),
        (vec!["babble", "--steps", "5", "--out", "g.gng", "--goal", "1,2"], 2, "has 2 numbers, not 4 or 3"),
        (
            vec!["babble", "--steps", "5", "--out", "g.gng", "--trace", "afile"],
            1,
            "--trace afile: a file, not a folder",
        ),
        (vec!["observe", ""], 2, "`` is not a run id"),
        (vec!["observe", "0000000000000000", "--jsonl", "adir"], 1, "--jsonl adir: a folder"),
        (vec!["observe", "0000000000000000"], 1, "no live run `0000000000000000`"),
        (vec!["observe", "0000000000000000", "--svg", "route.png"], 1, "--svg route.png: cannot write .png pictures"),
    ];
    for (args, code, want) in cases {
        let a = soda(p).args(&args).assert().code(code);
        let e = stderr_of(&a);
        assert!(e.contains(want), "{args:?}: `{want}` not in: {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
        assert!(e.matches("(os error").count() <= 1, "{args:?}: the cause twice: {e}");
        if code == 1 {
            assert_eq!(e.lines().count(), 1, "{args:?}: not one line: {e}");
        }
        assert_eq!(files(p), before, "{args:?} left a file");
    }
    assert_eq!(std::fs::read(p.join("sq.csv")).unwrap(), sq, "the input is untouched");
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

#[test]
fn a_partial_gng_config_is_completed_from_the_chosen_preset() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("part.toml"), "lambda = 50\n").unwrap();
    let laser = fit(dir.path(), "laser.gng", &["--gng-preset", "soda-laser", "--gng-config", "part.toml"]);
    let fritzke = fit(dir.path(), "fritzke.gng", &["--gng-preset", "fritzke", "--gng-config", "part.toml"]);
    assert_ne!(laser, fritzke, "the preset fills what the file leaves out");
    let shown = |m: &str| stdout_of(&soda(dir.path()).args(["gng", "show", m]).assert().success());
    let (l, f) = (shown("laser.gng"), shown("fritzke.gng"));
    assert!(l.contains("lambda = 50") && l.contains("epsilon_b = 0.05"), "{l}");
    assert!(f.contains("lambda = 50") && f.contains("epsilon_b = 0.2"), "{f}");
    std::fs::write(dir.path().join("typo.toml"), "lambdaa = 50\n").unwrap();
    let a = soda(dir.path())
        .args(["gng", "fit", "--input", "sq.csv", "--header", "--out", "x.gng", "--gng-config", "typo.toml"])
        .assert()
        .code(1);
    assert!(stderr_of(&a).contains("lambdaa"), "{}", stderr_of(&a));
    assert!(!dir.path().join("x.gng").exists());
}
