//! The `soda` binary run as a user would, with wrong inputs: every number is checked at the edge
//! with a message naming the flag and its range, no command panics, and a refused command leaves
//! no file behind. Also: the GNG flag names, the help texts, the action names of `soda observe`.
//! Map commands and `--start`/`--goal` are in `cli_maps.rs`.

mod common;

use common::cli::*;
use predicates::prelude::*;
use predicates::str::contains;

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
        assert!(e.contains(&format!("'{flag} <")) && e.contains("use 1 "), "{args:?}: {e}");
        assert!(files(d.path()).is_empty(), "{args:?} left {:?}", files(d.path()));
    }
    // Counts too large to allocate are refused before anything starts, naming the range.
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (with(&babble, &["--pipelines", "257"]), "use 1 to 256"),
        (with(&babble, &["--gngs", "100001"]), "use 1 to 100000"),
        (with(&train, &["--trials", "4000000000"]), "use 1 to 100000"),
        (with(&train, &["--slots", "100001"]), "use 1 to 100000"),
        (vec!["experiment", "hc", "--pipelines", "1000", "--out", "run"], "use 1 to 256"),
    ];
    for (args, range) in cases {
        let e = stderr_of(&soda(d.path()).args(&args).assert().code(2));
        assert!(e.contains(range) && e.contains("more than this command takes"), "{args:?}: {e}");
        assert!(files(d.path()).is_empty(), "{args:?} left {:?}", files(d.path()));
    }
    // The default stays one pipeline per core.
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let a = soda(d.path()).args(["babble", "--help"]).assert().success();
    assert!(stdout_of(&a).contains(&format!("[default: {cores}]")), "{}", stdout_of(&a));
}

#[test]
fn a_run_folder_that_holds_a_run_is_refused_and_left_as_it_was() {
    let d = tempfile::tempdir().unwrap();
    let model = common::small_gng(d.path(), 1500);
    let model = model.to_str().unwrap();
    let train = ["train", "--agent", "primitive", "--episodes", "1", "--max-ticks", "50", "--quiet", "--gng", model];
    soda(d.path()).args(train).args(["--out", "run"]).assert().success();
    let rows = std::fs::read(d.path().join("run/episodes.csv")).unwrap();
    let e = stderr_of(&soda(d.path()).args(train).args(["--out", "run"]).assert().code(1));
    assert!(e.contains("already holds a run") && e.contains("fix: pass another --out"), "{e}");
    assert_eq!(std::fs::read(d.path().join("run/episodes.csv")).unwrap(), rows, "no row appended");
    // babble's run folder is OUT.run.
    let babble = ["babble", "--steps", "20", "--quiet", "--out", "g.gng"];
    soda(d.path()).args(babble).assert().success();
    let e = stderr_of(&soda(d.path()).args(babble).assert().code(1));
    assert!(e.contains("g.gng.run") && e.contains("already holds a run"), "{e}");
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
    for want in ["--gng-config", "--set <PATH=VALUE>"] {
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
    // Watched from another folder than the relative `--out run` was given in: the run's spec is
    // still found, so the actions are named.
    let other = d.path().join("elsewhere");
    std::fs::create_dir(&other).unwrap();
    let a = soda(&other)
        .args(["observe", &run.to_string(), "--ticks", "30", "--every-ms", "5", "--print", "--jsonl", "o.jsonl"])
        .timeout(std::time::Duration::from_secs(60))
        .assert()
        .success();
    let printed: Vec<String> = stdout_of(&a).lines().map(str::to_owned).collect();
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(other.join("o.jsonl"))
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
        (
            with(&fit_("sq.csv", "n.gng"), &["--header", "--set", "lamda=3"]),
            1,
            "--set lamda: the config has no field `lamda`; fix: valid fields here: a_max, alpha, decay, ",
        ),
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
        (vec!["ctl", "", "pause"], 2, "`` is not a run id: give 1 to 16 hex digits"),
        (vec!["ctl", "zz", "stop"], 2, "`zz` is not a run id"),
        (vec!["runs", ""], 2, "`` is not a run id"),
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
