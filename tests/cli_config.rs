//! The `soda` binary's config flags and their messages, run as a user runs them: exit codes,
//! what is printed, and that printed configs read back as the configs they show.

use assert_cmd::Command;
use predicates::prelude::*;
use soda_launch::experiment::{Kind, RunConfig, Scale};
use soda_shared::config::{AgentConfig, GngParams, GngPreset, SimConfig, load};
use std::path::Path;

fn soda() -> Command {
    Command::cargo_bin("soda").expect("the soda binary is built for the tests")
}

fn stdout_of(args: &[&str]) -> String {
    let out = soda().args(args).assert().success().get_output().stdout.clone();
    String::from_utf8(out).expect("utf-8 output")
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn config_defaults_print_every_field_commented_and_read_back_as_the_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let agent = stdout_of(&["config", "defaults", "agent"]);
    assert!(agent.contains("# max_steps = …  (unset:"), "the unset HC step limit is shown:\n{agent}");
    assert!(agent.contains("# Primitive steps before an episode times out"), "{agent}");
    let back: AgentConfig = load(&write(dir.path(), "a.toml", &agent)).unwrap();
    assert_eq!(back, AgentConfig::default());

    let sim = stdout_of(&["config", "defaults", "sim"]);
    assert!(sim.contains("# tile_size = …  (unset:") && sim.contains("[[laser.noise]]"), "{sim}");
    let back: SimConfig = load(&write(dir.path(), "s.toml", &sim)).unwrap();
    assert_eq!(back, SimConfig::default());

    let gng = stdout_of(&["config", "defaults", "gng"]);
    assert!(gng.contains("# error_threshold = …  (unset:") && gng.contains("lambda = 200"), "{gng}");
    let back: GngParams = load(&write(dir.path(), "g.toml", &gng)).unwrap();
    assert_eq!(back, GngParams::soda_laser(), "the default preset is the laser one");
    let fritzke = stdout_of(&["config", "defaults", "gng", "--gng-preset", "fritzke"]);
    let back: GngParams = load(&write(dir.path(), "f.toml", &fritzke)).unwrap();
    assert_eq!(back, GngParams::default());
}

#[test]
fn config_defaults_refuse_an_unknown_part_or_preset_naming_the_choices() {
    soda()
        .args(["config", "defaults", "robot"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("robot").and(predicate::str::contains("sim, gng, agent")));
    soda()
        .args(["config", "defaults", "gng", "--gng-preset", "plastk"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--gng-preset").and(predicate::str::contains("fritzke, soda-laser")));
}

/// A 6 m × 4 m room as a bare map_server grid (no start, no goal): a black border, white inside.
fn grid_room(dir: &Path) -> String {
    let (w, h) = (60usize, 40usize);
    let mut pgm = format!("P5 {w} {h} 255\n").into_bytes();
    for y in 0..h {
        for x in 0..w {
            pgm.push(if x == 0 || y == 0 || x == w - 1 || y == h - 1 { 0 } else { 255 });
        }
    }
    std::fs::write(dir.join("room.pgm"), pgm).unwrap();
    let yaml = "image: room.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    write(dir, "room.yaml", yaml).to_str().unwrap().to_owned()
}

#[test]
fn print_config_shows_the_resolved_config_reads_back_and_runs_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let never = out.to_str().unwrap();
    let text = stdout_of(&["experiment", "tmaze", "--print-config", "--out", never, "--set", "agent.hc.c_w=12"]);
    assert!(!out.exists(), "--print-config runs nothing and writes nothing");
    let back: RunConfig = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    let want = RunConfig::resolve(
        Kind::Tmaze,
        Scale::Quick,
        1,
        None,
        &soda_sim::Placement::default(),
        &["agent.hc.c_w=12".into()],
    )
    .unwrap();
    assert_eq!(back, want, "the printed config is the resolved one, --set included");
    // The scale's own changes and the fields unset by default are all there, with comments.
    for line in [
        "stall_terminates = true",
        "max_units = 35",
        "c_w = 12",
        "# tile_size = …  (unset:",
        "# max_steps = …  (unset:",
        "# error_threshold = …  (unset:",
    ] {
        assert!(text.contains(line), "no `{line}`:\n{text}");
    }
    assert!(text.contains("[agent.hc]\n") && text.contains("[gng]\n") && text.contains("[protocol]\n"), "{text}");
    assert!(text.contains("# Radius of the robot's disc footprint, m."), "meanings and units from the doc comments");
    // Where the paper's rule holds, the HC step limit is an unset option.
    let tf = stdout_of(&["experiment", "tf", "--print-config"]);
    assert!(tf.contains("# max_steps = …  (unset:"), "{tf}");
    // A bad --set is refused as it would be by a run: field and fix.
    soda()
        .args(["experiment", "tmaze", "--print-config", "--set", "gng.max_units=1"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("`gng.max_units` is 1").and(predicate::str::contains("use 2 to 256")));
}

#[test]
fn the_protocol_fields_that_did_nothing_are_refused_naming_the_field_to_set() {
    for (old, instead) in [
        ("protocol.hc_max_steps", "agent.hc.max_steps"),
        ("protocol.max_units", "gng.max_units"),
        ("protocol.timeout_override", "agent.nav.timeout"),
    ] {
        soda()
            .args(["experiment", "tmaze", "--print-config", "--set", &format!("{old}=60")])
            .assert()
            .code(1)
            .stderr(predicate::str::contains(old).and(predicate::str::contains(format!("set `{instead}` instead"))));
        let text = stdout_of(&["experiment", "tmaze", "--print-config", "--set", &format!("{instead}=60")]);
        let field = instead.rsplit('.').next().unwrap();
        assert!(text.contains(&format!("\n{field} = 60\n")), "{instead} takes effect:\n{text}");
    }
}

#[test]
fn resume_on_a_folder_without_a_run_is_refused_naming_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    soda().args(["experiment", "tmaze", "--resume", "--out", empty.to_str().unwrap()]).assert().code(1).stderr(
        predicate::str::contains(empty.to_str().unwrap())
            .and(predicate::str::contains("holds neither manifest.json nor episodes.csv"))
            .and(predicate::str::contains("drop --resume to start afresh")),
    );
    assert_eq!(std::fs::read_dir(&empty).unwrap().count(), 0, "nothing was started in it");
    let missing = dir.path().join("missing");
    soda()
        .args(["experiment", "tmaze", "--resume", "--out", missing.to_str().unwrap()])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("does not exist").and(predicate::str::contains("drop --resume")));
    assert!(!missing.exists());
}

#[test]
fn pipelines_seed_and_out_have_the_shared_defaults_and_say_them() {
    soda()
        .args(["experiment", "tmaze", "--pipelines", "0"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--pipelines").and(predicate::str::contains("use 1 to 256")));
    let help = stdout_of(&["experiment", "--help"]);
    let flat = help.split_whitespace().collect::<Vec<_>>().join(" ");
    for want in [
        "(default: `results/<experiment>-<scale>-seed<seed>`)",
        "[default: one per core]",
        "[default: 1]",
        "--start <X,Y,THETA_DEG>",
        "--goal <X0,Y0,X1,Y1|X,Y,R>",
        "--print-config",
    ] {
        assert!(flat.contains(want), "help lacks `{want}`:\n{help}");
    }
    let text = stdout_of(&["experiment", "hc", "--print-config"]);
    assert!(text.contains("\nseed = 1\n"), "the default seed is DEFAULT_SEED");
}

#[test]
fn a_bare_grid_runs_with_start_and_goal_flags_recorded_in_the_manifest() {
    let dir = tempfile::tempdir().unwrap();
    let map = grid_room(dir.path());
    let out = dir.path().join("run");
    let out_s = out.to_str().unwrap();
    let base = ["experiment", "tmaze", "--scale", "test", "--backend", "in-process", "--quiet", "--map", &map];
    // Without a start, then without a goal: refused, naming the flag to pass.
    soda()
        .args(base)
        .args(["--out", out_s])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("no start pose").and(predicate::str::contains("pass --start X,Y,THETA_DEG")));
    soda()
        .args(base)
        .args(["--start", "1,1,0", "--out", out_s])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("no goal region").and(predicate::str::contains("pass --goal X0,Y0,X1,Y1")));
    // Values that cannot be used: the flag and the fix.
    soda()
        .args(base)
        .args(["--start", "1,1", "--out", out_s])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--start").and(predicate::str::contains("fix: give X,Y,THETA_DEG")));
    soda()
        .args(base)
        .args(["--start", "1,1,0", "--goal", "4,1,4,2", "--out", out_s])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--goal").and(predicate::str::contains("no area")));
    soda()
        .args(base)
        .args(["--start", "0.15,1,0", "--goal", "4.5,2.5,5.5,3.5", "--out", out_s])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("--start (0.150, 1.000) is closer than the robot radius 0.2 m"));
    soda()
        .args(base)
        .args(["--start", "1,1,0", "--goal", "7,7,8,8", "--out", out_s])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("`--goal`").and(predicate::str::contains("outside free space")));
    // A built-in map takes the flags too, checked on its walls (1,1 is outside the T).
    soda()
        .args(["experiment", "tmaze", "--start", "1,1,0", "--out", out_s])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("builtin:tmaze").and(predicate::str::contains("`--start`")));
    assert!(!out.exists(), "no refused run leaves a folder");

    let flags = ["--start", "1,1,0", "--goal", "4.5,2.5,5.5,3.5", "--goal", "2,2,0.5", "--out", out_s];
    soda()
        .args(base)
        .args(flags)
        .assert()
        .success()
        .stdout(predicate::str::contains(format!("--map {map} --start 1,1,0 --goal 4.5,2.5,5.5,3.5 --goal 2,2,0.5")));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let c = &manifest["config"];
    assert_eq!(c["map"], serde_json::json!(map));
    assert_eq!(c["start"], serde_json::json!({ "x": 1.0, "y": 1.0, "theta_deg": 0.0 }));
    let rect = serde_json::json!({ "rect": { "min_x": 4.5, "min_y": 2.5, "max_x": 5.5, "max_y": 3.5 } });
    assert_eq!(c["goals"], serde_json::json!([rect, { "circle": { "x": 2.0, "y": 2.0, "r": 0.5 } }]));
    let m = soda_sim::Map::open(out.join("map.toml").to_str().unwrap()).unwrap();
    assert!(m.has_start() && m.in_goal(5.0, 3.0) && m.in_goal(2.2, 2.2), "the map the run's processes opened");
    assert_eq!(m.name, "room");
    // Resuming needs the same flags.
    soda().args(base).args(flags).arg("--resume").assert().success();
    soda()
        .args(base)
        .args(["--start", "1.5,1,0", "--goal", "4.5,2.5,5.5,3.5", "--goal", "2,2,0.5", "--out", out_s, "--resume"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("`start` differs"));
}

#[test]
fn a_partial_gng_file_from_the_laser_defaults_is_completed_from_the_laser_preset() {
    let dir = tempfile::tempdir().unwrap();
    let full = stdout_of(&["config", "defaults", "gng", "--gng-preset", "soda-laser"]);
    // Keep one key of the printed defaults, changed: the rest comes from the preset chosen.
    let part: String =
        full.lines().filter(|l| l.starts_with('#') || l.starts_with("max_units")).collect::<Vec<_>>().join("\n");
    let p = write(dir.path(), "g.toml", &part.replace("max_units = 100", "max_units = 40"));
    let laser = GngPreset::SodaLaser.params();
    assert_eq!(GngParams::load_over(&p, &laser).unwrap(), GngParams { max_units: 40, ..laser });
    let fritzke: GngParams = load(&p).unwrap();
    assert_eq!(fritzke, GngParams { max_units: 40, ..GngParams::default() }, "what serde(default) alone gives");
    let bad = write(dir.path(), "bad.toml", "max_units = 40\nlamda = 3\n");
    let e = GngParams::load_over(&bad, &laser).unwrap_err().to_string();
    assert!(e.contains("bad.toml") && e.contains("lamda"), "{e}");
}

#[test]
fn printed_defaults_used_as_config_files_change_nothing_and_bad_files_name_line_field_and_fix() {
    let dir = tempfile::tempdir().unwrap();
    let agent = write(dir.path(), "a.toml", &stdout_of(&["config", "defaults", "agent"]));
    let sim = write(dir.path(), "s.toml", &stdout_of(&["config", "defaults", "sim"]));
    let babble = |out: &Path, extra: &[&Path]| {
        let mut c = soda();
        c.args(["babble", "--map", "tmaze", "--steps", "300", "--pipelines", "1", "--quiet", "--out"]).arg(out);
        for (flag, file) in ["--agent-config", "--sim-config"].iter().zip(extra) {
            c.arg(flag).arg(file);
        }
        c.assert().success();
        std::fs::read(out).unwrap()
    };
    let plain = babble(&dir.path().join("plain.gng"), &[]);
    let with = babble(&dir.path().join("with.gng"), &[&agent, &sim]);
    assert!(plain == with, "a network babbled with the printed defaults as config files is the same bytes");

    let bad = write(dir.path(), "bad.toml", "robot_radius = 0.2\nrobot_radiu = 3\n");
    soda()
        .args(["babble", "--map", "tmaze", "--steps", "300", "--out"])
        .arg(dir.path().join("bad.gng"))
        .arg("--sim-config")
        .arg(&bad)
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("bad.toml: line 2 (`robot_radiu = 3`): unknown field `robot_radiu`")
                .and(predicate::str::contains("fix: "))
                .and(predicate::str::contains("\n").count(1)),
        );
    let invalid = write(dir.path(), "neg.toml", "[laser]\nmax_range = -8\n");
    soda()
        .args(["babble", "--map", "tmaze", "--steps", "300", "--out"])
        .arg(dir.path().join("neg.gng"))
        .arg("--sim-config")
        .arg(&invalid)
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "neg.toml: field `laser.max_range` is -8; fix: use a finite number greater than 0",
        ));
}
