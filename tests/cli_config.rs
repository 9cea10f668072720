//! The `soda` binary's config flags and their messages, run as a user runs them: exit codes,
//! what is printed, and that printed configs read back as the configs they show.

use assert_cmd::Command;
use predicates::prelude::*;
use soda_shared::config::{AgentConfig, GngParams, SimConfig, load};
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
