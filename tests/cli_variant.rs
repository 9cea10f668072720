//! `soda experiment --variant NAME`, run as a user runs it: the help lists the variants, an
//! unknown name is refused with the known ones, and a run records its variants and the choices
//! of ours in force in `manifest.json` and `summary.md`, and refuses a `--resume` without them.

use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;

fn soda() -> Command {
    Command::cargo_bin("soda").expect("the soda binary is built for the tests")
}

#[test]
fn help_lists_every_variant_with_what_it_sets() {
    let out = soda().args(["experiment", "--help"]).assert().success().get_output().stdout.clone();
    let help = String::from_utf8(out).unwrap();
    for v in soda_launch::experiment::Variant::ALL {
        assert!(help.contains(&format!("- {}:", v.name())), "--help misses {v}:\n{help}");
        let field = v.sets()[0].split('=').next().unwrap().rsplit('.').next().unwrap();
        assert!(help.contains(field), "--help does not say that {v} sets {field}");
    }
}

#[test]
fn an_unknown_variant_is_refused_listing_the_known_ones() {
    soda().args(["experiment", "tmaze", "--variant", "hc-cap-5", "--print-config"]).assert().code(2).stderr(
        predicate::str::contains("'hc-cap-5'")
            .and(predicate::str::contains("--variant"))
            .and(predicate::str::contains("hc-cap-50, tf-stall-ends, trace-per-step, stall-reward-adds")),
    );
}

#[test]
fn a_variant_changes_the_printed_config_before_any_set() {
    let print = |extra: &[&str]| {
        let mut args = vec!["experiment", "tmaze", "--scale", "paper", "--print-config"];
        args.extend_from_slice(extra);
        String::from_utf8(soda().args(&args).assert().success().get_output().stdout.clone()).unwrap()
    };
    let paper = print(&[]);
    assert!(paper.contains("# max_steps = …  (unset:"), "paper scale has no HC cap:\n{paper}");
    let capped = print(&["--variant", "hc-cap-50"]);
    assert!(capped.contains("\nmax_steps = 50\n") && capped.contains("--variant hc-cap-50"), "{capped}");
    // A --set comes after the variant and wins.
    let reset = print(&["--variant", "hc-cap-50", "--set", "agent.hc.max_steps=70"]);
    assert!(reset.contains("\nmax_steps = 70\n"), "{reset}");
    soda()
        .args(["experiment", "tmaze", "--print-config", "--set", "variants=[]"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("use --variant"));
}

#[test]
fn a_run_records_its_variants_and_deviations_and_resume_compares_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let out_s = out.to_str().unwrap();
    let base = ["experiment", "tmaze", "--scale", "test", "--backend", "in-process", "--quiet", "--pipelines", "1"];
    soda()
        .args(base)
        .args(["--variant", "hc-cap-50", "--variant", "stall-reward-adds", "--out", out_s])
        .assert()
        .success();
    let manifest: Value = serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["config"]["variants"], serde_json::json!(["hc-cap-50", "stall-reward-adds"]));
    assert_eq!(manifest["config"]["agent"]["hc"]["max_steps"], 50);
    assert_eq!(manifest["config"]["agent"]["nav"]["reward_stall"], -7.0);
    let devs = manifest["deviations"].as_array().expect("a deviations list");
    let cap = devs.iter().find(|d| d["id"] == "hc_max_steps").expect("the HC cap is named");
    assert_eq!(cap["stance"], "contradicts");
    assert!(devs.iter().any(|d| d["id"] == "stall_reward" && d["ours"].as_str().unwrap().contains("-7")), "{devs:?}");
    for d in devs {
        for key in ["id", "fields", "paper", "ours", "stance"] {
            assert!(d[key].as_str().is_some_and(|s| !s.is_empty()), "{key} of {d}");
        }
    }
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(summary.contains("## Choices of ours in force"), "{summary}");
    assert!(summary.contains("`hc-cap-50` (`agent.hc.max_steps=50`)"), "{summary}");
    assert!(summary.contains("--variant hc-cap-50 --variant stall-reward-adds"), "the repeat line: {summary}");
    // Resuming without the variants is another config: refused, naming the field.
    soda()
        .args(base)
        .args(["--variant", "hc-cap-50", "--out", out_s, "--resume"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("cannot resume").and(predicate::str::contains("`agent`")));
    soda()
        .args(base)
        .args(["--variant", "hc-cap-50", "--variant", "stall-reward-adds", "--out", out_s, "--resume"])
        .assert()
        .success();
}
