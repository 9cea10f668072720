//! A newcomer's commands through the built `soda`: `soda runs` (what each live run is, how long
//! it has run, its episodes and ETA), `soda results` (the experiment folders and how to repeat
//! them) and `soda export scans|features` (the babbling walk's laser data as CSV or `.npy`).
//!
//! Every run a test starts has its own run id (its own iceoryx2 domains) and is checked to leave
//! no process, registry entry, progress file or shared-memory file behind. Launchers register in
//! the ordinary registry (as in `pipeline.rs`), so every launcher's clean-up sees every live run;
//! only the `soda runs` calls that start nothing look at registries of their own.

mod common;

use assert_cmd::Command as Cli;
use common::*;
use predicates::prelude::*;
use serde_json::Value;
use soda_launch::spec::EPISODES_FILE;
use soda_shared::msg::BEAMS;
use soda_shared::names::RunId;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// `soda ARGS…` as an assert_cmd command.
fn soda_cli() -> Cli {
    Cli::new(soda())
}

// ---------------------------------------------------------------------------------------------
// soda runs

/// Run `run` as `soda runs RUN --json` gives it (asking for it alone: a test never attaches
/// to another test's runs, which would hold their domains open while they check them).
fn runs_json(run: RunId) -> Vec<Value> {
    let out = soda_cli().args(["runs", "--json", &run.to_string()]).output().unwrap();
    assert!(out.status.success(), "soda runs --json: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice::<Vec<Value>>(&out.stdout).unwrap()
}

/// Polls `soda runs --json` (at most `limit`) until run `run` is listed and `ok` holds for it.
fn wait_listed(run: RunId, limit: Duration, ok: impl Fn(&Value) -> bool) -> Value {
    let t0 = Instant::now();
    let mut last = None;
    while t0.elapsed() < limit {
        if let Some(r) = runs_json(run).into_iter().find(|r| r["run"] == run.to_string()) {
            if ok(&r) {
                return r;
            }
            last = Some(r);
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    panic!("run {run} was not listed as expected within {limit:?}; last seen: {last:?}");
}

/// The line of `soda runs` that shows run `run`.
fn runs_line(run: RunId) -> String {
    let out = soda_cli().arg("runs").arg(run.to_string()).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let header = text.lines().next().unwrap_or_default().to_owned();
    for col in ["run", "pid", "what", "mode", "tick", "elapsed", "episodes", "eta", "out"] {
        assert!(header.split_whitespace().any(|c| c == col), "no column {col} in `{header}`");
    }
    text.lines().find(|l| l.starts_with(&run.to_string())).unwrap_or_else(|| panic!("{run} not in:\n{text}")).to_owned()
}

fn ctl(run: RunId, req: &[&str]) {
    soda_cli().arg("ctl").arg(run.to_string()).args(req).assert().success();
}

/// Waits (at most 30 s) for a launcher to exit; returns its status and stderr.
fn finish(mut l: Launcher) -> (std::process::ExitStatus, String) {
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = l.try_wait().unwrap() {
            break s;
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "the launcher did not stop");
        std::thread::sleep(Duration::from_millis(10));
    };
    let mut err = String::new();
    if let Some(e) = l.stderr.as_mut() {
        std::io::Read::read_to_string(e, &mut err).unwrap();
    }
    (status, err)
}

/// Nothing of run `run` is left: no worker, no registry entry, no progress file, no shm file.
fn assert_gone(run: RunId, workers: &[(u32, String)]) {
    for (p, c) in workers {
        assert!(!exists(*p), "{c} ({p}) outlived the run");
    }
    let reg = soda_launch::registry::dir();
    assert!(!reg.join(format!("{run}.json")).exists(), "registry entry left");
    assert!(!reg.join(format!("{run}.progress")).exists(), "progress file left");
    assert_no_leftovers(run);
}

#[test]
fn runs_says_so_when_nothing_runs() {
    let reg = tempfile::tempdir().unwrap();
    soda_cli().arg("runs").env("SODA_RUNTIME_DIR", reg.path()).assert().success().stdout("no runs alive\n");
    soda_cli()
        .args(["runs", "--json"])
        .env("SODA_RUNTIME_DIR", reg.path())
        .assert()
        .success()
        .stdout(predicate::str::diff("[]\n"));
    soda_cli()
        .args(["runs", "00ab"])
        .env("SODA_RUNTIME_DIR", reg.path())
        .assert()
        .success()
        .stdout("no live run `00ab`\n");
}

#[test]
fn runs_reads_an_older_launchers_entry_and_prunes_a_dead_one() {
    let reg = tempfile::tempdir().unwrap();
    let run = soda_launch::run::fresh_run_id();
    // As launchers before labels and progress files wrote it; its pid (this test) is alive.
    let old = format!(
        r#"{{"run_id": "{run}", "pid": {}, "pipelines": 1, "slots": [3], "out": "/some/run", "map": "tmaze", "started": 1}}"#,
        std::process::id()
    );
    std::fs::write(reg.path().join(format!("{run}.json")), old).unwrap();
    // A run whose launcher is gone, with its progress file.
    let dead = soda_launch::run::fresh_run_id();
    let dead_entry = format!(
        r#"{{"run_id": "{dead}", "pid": {}, "pipelines": 1, "slots": [1], "out": "x", "map": "tmaze", "started": 1, "label": "train"}}"#,
        u32::MAX / 2
    );
    std::fs::write(reg.path().join(format!("{dead}.json")), dead_entry).unwrap();
    std::fs::write(reg.path().join(format!("{dead}.progress")), r#"{"episodes": 1}"#).unwrap();

    let out = soda_cli().arg("runs").env("SODA_RUNTIME_DIR", reg.path()).assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let line = text.lines().find(|l| l.starts_with(&run.to_string())).unwrap_or_else(|| panic!("{text}"));
    let cols: Vec<&str> = line.split_whitespace().collect();
    // run, pid, what, pipelines, slots, mode, tick, elapsed, episodes, eta, out
    assert_eq!(cols.len(), 11, "{line}");
    assert_eq!((cols[2], cols[4], cols[5], cols[6]), ("-", "3", "starting", "-"), "{line}");
    assert_eq!((cols[8], cols[9], cols[10]), ("-", "-", "/some/run"), "{line}");
    assert!(!text.contains(&dead.to_string()), "a dead run is listed:\n{text}");
    assert!(!reg.path().join(format!("{dead}.json")).exists(), "the dead entry stays");
    assert!(!reg.path().join(format!("{dead}.progress")).exists(), "the dead run's progress file stays");

    let json = soda_cli().args(["runs", "--json"]).env("SODA_RUNTIME_DIR", reg.path()).output().unwrap();
    let rows: Vec<Value> = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(rows.len(), 1);
    assert_eq!((&rows[0]["what"], &rows[0]["episodes"], &rows[0]["eta_s"]), (&"-".into(), &Value::Null, &Value::Null));
    assert_no_leftovers(run);
}

#[test]
fn runs_shows_a_babble_its_label_tick_and_an_eta_once_it_goes() {
    let dir = tempfile::tempdir().unwrap();
    let child = Command::new(soda())
        .args(["babble", "--quiet", "--pipelines", "1", "--steps", "2000000", "--paused", "--out"])
        .arg(dir.path().join("g.gng"))
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let launcher = Launcher(child);
    let run = wait_run_id(&dir.path().join("g.gng.run"));
    // The clock shows Paused from its start; the launcher writes the progress once every
    // worker is connected.
    let r = wait_listed(run, Duration::from_secs(30), |r| r["mode"] == "paused" && r["expected"].is_u64());
    assert_eq!(r["what"], "babble");
    assert_eq!((&r["episodes"], &r["expected"], &r["eta_s"]), (&0.into(), &1.into(), &Value::Null), "{r}");
    assert_eq!((&r["pipelines"], &r["slots"], &r["tick"]), (&1.into(), &1.into(), &0.into()));
    assert_eq!(r["pid"], launcher.id());
    let line = runs_line(run);
    assert!(line.contains(" babble ") && line.contains(" paused ") && line.contains(" 0/1 "), "{line}");

    // Going, a babbling run's ETA comes from its ticks: a walk is a fixed number of steps.
    ctl(run, &["resume"]);
    let r = wait_listed(run, Duration::from_secs(30), |r| r["mode"] == "headless" && r["eta_s"].is_u64());
    assert!(r["tick"].as_u64().unwrap() > 0, "{r}");
    let line = runs_line(run);
    let cols: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(cols[2], "babble", "{line}");
    assert!(cols[9].ends_with('s') || cols[9].ends_with('m'), "an ETA, not `{}`: {line}", cols[9]);

    let workers = children_of(launcher.id());
    ctl(run, &["stop"]);
    let (status, err) = finish(launcher);
    assert!(!status.success());
    assert!(err.contains("stopped"), "{err}");
    assert_gone(run, &workers);
}

#[test]
fn runs_shows_episodes_done_of_the_total_and_an_eta_from_their_rate() {
    let dir = tempfile::tempdir().unwrap();
    let model = small_gng(dir.path(), 3000);
    // Episodes of 30 steps: hundreds a second, 200,000 in all: the run lasts until stopped.
    let agent = dir.path().join("agent.toml");
    std::fs::write(&agent, toml::to_string(&short_agent(30)).unwrap()).unwrap();
    let out = dir.path().join("run");
    let child = Command::new(soda())
        .args(["train", "--quiet", "--agent", "primitive", "--trials", "2", "--pipelines", "1"])
        .args(["--episodes", "100000", "--agent-config"])
        .arg(&agent)
        .arg("--gng")
        .arg(&model)
        .arg("--out")
        .arg(&out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let launcher = Launcher(child);
    let run = wait_run_id(&out);
    let r = wait_listed(run, Duration::from_secs(60), |r| r["episodes"].as_u64().is_some_and(|e| e >= 10));
    assert_eq!((&r["what"], &r["expected"], &r["slots"]), (&"train".into(), &200_000.into(), &2.into()), "{r}");
    assert!(r["eta_s"].as_u64().is_some_and(|s| s > 0), "an ETA from the rate so far: {r}");
    assert_eq!(r["out"], out.to_str().unwrap());
    // The progress file trails the rows by at most a second's worth; it never runs ahead.
    let rows = soda_launch::results::read_rows::<soda_shared::msg::EpisodeRecord>(&out.join(EPISODES_FILE)).unwrap();
    assert!(rows.len() as u64 >= r["episodes"].as_u64().unwrap());
    let line = runs_line(run);
    let cols: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(cols[2], "train", "{line}");
    assert!(cols[8].ends_with("/200000") && !cols[8].starts_with("0/"), "{line}");
    assert_ne!(cols[9], "-", "{line}");

    let workers = children_of(launcher.id());
    ctl(run, &["stop"]);
    let (status, err) = finish(launcher);
    assert!(!status.success() && err.contains("stopped"), "{err}");
    assert_gone(run, &workers);
}

#[test]
fn an_experiment_stage_is_listed_as_experiment_slash_stage_and_its_folder_as_unfinished() {
    let dir = tempfile::tempdir().unwrap();
    let exp = dir.path().join("tf-long");
    // The test scale babbles for seconds; its long TF units stage lasts until stopped.
    let child = Command::new(soda())
        .args(["experiment", "tf", "--scale", "test", "--quiet", "--pipelines", "1", "--seed", "2"])
        .args(["--set", "protocol.episodes=1000000", "--out"])
        .arg(&exp)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let launcher = Launcher(child);
    // Babbling, then the macro runs (4 episodes each), then the long stage.
    let spec = exp.join("runs").join("units-1000000").join(soda_launch::spec::SPEC_FILE);
    let t0 = Instant::now();
    let run = loop {
        if let Ok(s) = soda_launch::spec::RunSpec::load(&spec)
            && s.run_id != 0
        {
            break RunId(s.run_id);
        }
        assert!(t0.elapsed() < Duration::from_secs(120), "the long stage did not start");
        std::thread::sleep(Duration::from_millis(20));
    };
    let r = wait_listed(run, Duration::from_secs(60), |r| r["episodes"].as_u64().is_some_and(|e| e > 0));
    assert_eq!(r["what"], "tf/units-1000000", "{r}");
    assert!(runs_line(run).contains(" tf/units-1000000 "));
    let workers = children_of(launcher.id());
    ctl(run, &["stop"]);
    let (status, err) = finish(launcher);
    assert!(!status.success());
    assert!(err.contains("--resume"), "{err}");
    assert_gone(run, &workers);

    // `soda results` lists the interrupted experiment, with its rows so far and how to go on.
    let rows = std::fs::read_to_string(exp.join(EPISODES_FILE)).unwrap().lines().count() - 1;
    let out = soda_cli().arg("results").arg(dir.path()).assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(text.contains(&format!("{}\n  tf scale test seed 2: {rows} of ", exp.display())), "{text}");
    assert!(text.contains("unfinished"), "{text}");
    let resume = format!(
        "continue: soda experiment tf --scale test --seed 2 --set protocol.episodes=1000000 --out {} --resume",
        exp.display()
    );
    assert!(text.contains(&resume), "{text}");
    assert!(text.ends_with("0 finished, 1 unfinished\n"), "{text}");
}

// ---------------------------------------------------------------------------------------------
// soda results

#[test]
fn results_says_so_when_the_folder_is_missing_or_empty() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("results");
    soda_cli()
        .arg("results")
        .arg(&missing)
        .assert()
        .failure()
        .code(1)
        .stderr(predicate::str::contains("does not exist").and(predicate::str::contains(missing.to_str().unwrap())));
    // The default folder is `results` in the working directory.
    soda_cli()
        .arg("results")
        .current_dir(dir.path())
        .assert()
        .failure()
        .stderr(predicate::str::contains("results folder results does not exist"));
    std::fs::create_dir_all(dir.path().join("results/empty")).unwrap();
    soda_cli()
        .arg("results")
        .current_dir(dir.path())
        .assert()
        .success()
        .stdout(predicate::str::starts_with("no experiment folders in results"));
    soda_cli().args(["results", "--json", "results"]).current_dir(dir.path()).assert().success().stdout("[]\n");
}

#[test]
fn results_lists_a_finished_experiment_with_rows_wall_time_and_the_command_to_repeat_it() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("results");
    let exp = root.join("tf-test-seed3");
    soda_cli()
        .args(["experiment", "tf", "--scale", "test", "--quiet", "--pipelines", "1", "--seed", "3", "--out"])
        .arg(&exp)
        .assert()
        .success();
    let rows = std::fs::read_to_string(exp.join(EPISODES_FILE)).unwrap().lines().count() - 1;
    let inv: Value = serde_json::from_str(&std::fs::read_to_string(exp.join("invocation.json")).unwrap()).unwrap();
    let wall = inv["invocations"][0]["wall_seconds"].as_f64().unwrap();
    let took = format!("{wall:.0}");
    // A second one, copied and cut short: no summary, half its rows.
    let part = root.join("older").join("tf-part");
    std::fs::create_dir_all(&part).unwrap();
    std::fs::copy(exp.join("manifest.json"), part.join("manifest.json")).unwrap();
    let csv = std::fs::read_to_string(exp.join(EPISODES_FILE)).unwrap();
    let half: Vec<&str> = csv.lines().take(1 + rows / 2).collect();
    std::fs::write(part.join(EPISODES_FILE), half.join("\n") + "\n").unwrap();

    let out = soda_cli().arg("results").arg(&root).assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let expected = format!(
        "{}\n  tf scale test seed 3: {} of {rows} rows, unfinished\n  continue: soda experiment tf --scale test --seed 3 --out {} --resume\n\
         {}\n  tf scale test seed 3: {rows} rows, finished in {took} s\n  repeat: soda experiment tf --scale test --seed 3\n\
         1 finished, 1 unfinished\n",
        part.display(),
        rows / 2,
        part.display(),
        exp.display(),
    );
    assert_eq!(text, expected);

    // Cut off after running 12 s: `soda results` says so (a killed run's `invocation.json`).
    let mut cut: Value = serde_json::from_str(&std::fs::read_to_string(exp.join("invocation.json")).unwrap()).unwrap();
    cut["invocations"][0]["wall_seconds"] = Value::Null;
    cut["invocations"][0]["seen_seconds"] = 12.4.into();
    std::fs::write(part.join("invocation.json"), cut.to_string()).unwrap();
    let out = soda_cli().arg("results").arg(&part).assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(
        text.contains(&format!(
            "{} of {rows} rows, unfinished (its last invocation had run 12 s at its latest row)\n",
            rows / 2
        )),
        "{text}"
    );
    std::fs::remove_file(part.join("invocation.json")).unwrap();

    let json = soda_cli().args(["results", "--json"]).arg(&root).output().unwrap();
    assert!(json.status.success());
    let all: Vec<Value> = serde_json::from_slice(&json.stdout).unwrap();
    let done = all.iter().find(|l| l["folder"] == exp.to_str().unwrap()).unwrap();
    assert_eq!((&done["experiment"], &done["scale"], &done["seed"]), (&"tf".into(), &"test".into(), &3.into()));
    assert_eq!((&done["rows"], &done["planned_rows"], &done["finished"]), (&rows.into(), &rows.into(), &true.into()));
    assert_eq!(done["wall_seconds"].as_f64().unwrap(), wall);
    assert_eq!(done["command"], "soda experiment tf --scale test --seed 3");
    assert_eq!(all.len(), 2);

    // The command repeats it: the same rows, manifest and summary, byte for byte (the wall time
    // is in invocation.json); the progress the launcher reports along the way changes nothing.
    let again = dir.path().join("again");
    soda_cli()
        .args(["experiment", "tf", "--scale", "test", "--quiet", "--pipelines", "2", "--seed", "3", "--out"])
        .arg(&again)
        .assert()
        .success();
    assert_eq!(std::fs::read(again.join(EPISODES_FILE)).unwrap(), std::fs::read(exp.join(EPISODES_FILE)).unwrap());
    for f in ["summary.md", "manifest.json"] {
        assert_eq!(std::fs::read(again.join(f)).unwrap(), std::fs::read(exp.join(f)).unwrap(), "{f}");
    }
    let listed = |p: &Path| {
        let o = soda_cli().args(["results", "--json"]).arg(p).output().unwrap();
        let mut v: Vec<Value> = serde_json::from_slice(&o.stdout).unwrap();
        v[0]["folder"] = Value::Null;
        v[0]["wall_seconds"] = Value::Null;
        v
    };
    assert_eq!(listed(&again), listed(&exp));
}

// ---------------------------------------------------------------------------------------------
// soda export

/// A `.npy` file read by the format's own rules (independently of the writer): the magic, the
/// version, the header dictionary, the 64-byte alignment, then rows × columns `<f4`.
fn read_npy(path: &Path) -> (usize, usize, Vec<f32>) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..6], b"\x93NUMPY", "magic");
    assert_eq!((b[6], b[7]), (1, 0), "format version 1.0");
    let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
    assert_eq!((10 + hlen) % 64, 0, "the data start 64-byte aligned");
    let header = std::str::from_utf8(&b[10..10 + hlen]).unwrap();
    assert!(header.ends_with('\n'), "{header:?}");
    let dict = header.trim_end();
    assert!(dict.starts_with('{') && dict.ends_with('}'), "{dict}");
    assert!(dict.contains("'descr': '<f4'"), "{dict}");
    assert!(dict.contains("'fortran_order': False"), "{dict}");
    let shape = dict.split("'shape': (").nth(1).unwrap().split(')').next().unwrap();
    let dims: Vec<usize> =
        shape.split(',').map(str::trim).filter(|s| !s.is_empty()).map(|s| s.parse().unwrap()).collect();
    assert_eq!(dims.len(), 2, "{dict}");
    let data = &b[10 + hlen..];
    assert_eq!(data.len(), dims[0] * dims[1] * 4, "{dict}");
    let values = data.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    (dims[0], dims[1], values)
}

/// A CSV file with a header: the column names and the numbers, row-major.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f32>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse::<f32>().unwrap()).collect()).collect();
    (header, rows)
}

fn export(args: &[&str], out: &Path) -> String {
    let o = soda_cli().arg("export").args(args).arg("--out").arg(out).assert().success();
    String::from_utf8(o.get_output().stdout.clone()).unwrap()
}

#[test]
fn export_scans_as_csv_and_npy_hold_the_same_numbers_and_repeat_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let said = export(&["scans", "--steps", "200", "--seed", "3"], &d.join("a.csv"));
    assert_eq!(said, format!("wrote 201 rows x 180 columns (CSV) to {}\n", d.join("a.csv").display()));
    export(&["scans", "--steps", "200", "--seed", "3"], &d.join("b.csv"));
    export(&["scans", "--steps", "200", "--seed", "3"], &d.join("a.npy"));
    export(&["scans", "--steps", "200", "--seed", "3"], &d.join("b.npy"));
    export(&["scans", "--steps", "200", "--seed", "3", "--with-pose"], &d.join("p.npy"));
    export(&["scans", "--steps", "200", "--seed", "3", "--with-pose"], &d.join("p.csv"));
    export(&["scans", "--steps", "200", "--seed", "4"], &d.join("other.npy"));
    let bytes = |n: &str| std::fs::read(d.join(n)).unwrap();
    assert_eq!(bytes("a.csv"), bytes("b.csv"), "same seed, same CSV bytes");
    assert_eq!(bytes("a.npy"), bytes("b.npy"), "same seed, same .npy bytes");
    assert_ne!(bytes("a.npy"), bytes("other.npy"), "another seed, another walk");

    let (header, rows) = read_csv(&d.join("a.csv"));
    assert_eq!(header, (0..BEAMS).map(|b| format!("r{b}")).collect::<Vec<_>>());
    assert_eq!(rows.len(), 201);
    assert!(rows.iter().all(|r| r.len() == BEAMS && r.iter().all(|v| v.is_finite() && *v > 0.0)));
    let (n, c, values) = read_npy(&d.join("a.npy"));
    assert_eq!((n, c), (201, BEAMS));
    assert_eq!(values, rows.concat(), "the CSV text reads back to the .npy's bits");
    assert!(rows.windows(2).any(|w| w[0] != w[1]), "the robot moves");

    // With the pose: the same ranges, then x, y, theta.
    let (pn, pc, pv) = read_npy(&d.join("p.npy"));
    assert_eq!((pn, pc), (201, BEAMS + 3));
    let (ph, prows) = read_csv(&d.join("p.csv"));
    assert_eq!(&ph[BEAMS..], ["x", "y", "theta"]);
    assert_eq!(pv, prows.concat());
    for (t, r) in prows.iter().enumerate() {
        assert_eq!(&r[..BEAMS], &rows[t][..], "tick {t}");
    }
    let start = soda_sim::Map::open("tmaze").unwrap().start;
    assert_eq!(&prows[0][BEAMS..BEAMS + 2], &[start.x as f32, start.y as f32]);
    assert!(prows.iter().all(|r| r[BEAMS + 2].abs() <= std::f32::consts::PI * 2.0), "theta in radians");
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 7, "no temporary file left");
}

#[test]
fn exported_scans_are_the_ones_soda_babble_trains_its_network_on() {
    let dir = tempfile::tempdir().unwrap();
    let gng = dir.path().join("g.gng");
    let child = Command::new(soda())
        .args(["babble", "--quiet", "--pipelines", "1", "--steps", "400", "--seed", "5", "--out"])
        .arg(&gng)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let launcher = Launcher(child);
    let run = wait_run_id(&dir.path().join("g.gng.run"));
    let (status, err) = finish(launcher);
    assert!(status.success(), "{err}");
    assert_gone(run, &[]);
    let npy = dir.path().join("s.npy");
    export(&["scans", "--steps", "400", "--seed", "5"], &npy);
    // Train a fresh network on the exported rows in order, as babbling trains on the scans.
    let (n, c, values) = read_npy(&npy);
    assert_eq!((n, c), (401, BEAMS));
    let mut g = soda_perception::Gng::new(soda_shared::config::GngParams::soda_laser(), BEAMS);
    for row in values.chunks_exact(BEAMS) {
        g.train_one(row);
    }
    let babbled = soda_perception::load_model(&gng).unwrap();
    assert_eq!(soda_perception::to_bytes(&g), soda_perception::to_bytes(&babbled), "the same scans in the same order");
    // And through the commands alone: `soda gng fit` on the CSV gives babbling's model file.
    let csv = dir.path().join("s.csv");
    export(&["scans", "--steps", "400", "--seed", "5"], &csv);
    let fitted = dir.path().join("fit.gng");
    soda_cli()
        .args(["gng", "fit", "--header", "--preset", "soda-laser", "--input"])
        .arg(&csv)
        .arg("--out")
        .arg(&fitted)
        .assert()
        .success();
    assert_eq!(std::fs::read(&fitted).unwrap(), std::fs::read(&gng).unwrap());
}

#[test]
fn export_features_gives_the_walks_scans_through_the_frozen_network() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let model = small_gng(d, 2000);
    let gng = model.to_str().unwrap();
    export(&["scans", "--steps", "150", "--seed", "2"], &d.join("s.npy"));
    let said = export(&["features", "--gng", gng, "--steps", "150", "--seed", "2"], &d.join("f.npy"));
    export(&["features", "--gng", gng, "--steps", "150", "--seed", "2"], &d.join("f2.npy"));
    export(&["features", "--gng", gng, "--steps", "150", "--seed", "2", "--with-pose"], &d.join("f.csv"));
    assert_eq!(std::fs::read(d.join("f.npy")).unwrap(), std::fs::read(d.join("f2.npy")).unwrap(), "same bytes");

    let net = soda_perception::FeatureMap::from_gng(&soda_perception::load_model(&model).unwrap());
    let units = net.units();
    let k = units.min(soda_shared::msg::MAX_TOP_N);
    let cols = 1 + k + units;
    assert!(said.starts_with(&format!("wrote 151 rows x {cols} columns (.npy)")), "{said}");
    let (_, _, scans) = read_npy(&d.join("s.npy"));
    let (n, c, feats) = read_npy(&d.join("f.npy"));
    assert_eq!((n, c), (151, cols));
    for (t, (scan, got)) in scans.chunks_exact(BEAMS).zip(feats.chunks_exact(cols)).enumerate() {
        let mut f = soda_shared::msg::FeatureFrame::default();
        net.compute(scan, &mut f);
        let want: Vec<f32> = std::iter::once(f32::from(f.winner))
            .chain(f.top_n[..k].iter().map(|&u| f32::from(u)))
            .chain(f.activations[..units].iter().copied())
            .collect();
        assert_eq!(got, &want[..], "tick {t}");
    }
    let (header, rows) = read_csv(&d.join("f.csv"));
    assert_eq!(header[..3], ["winner", "top1", "top2"]);
    assert_eq!(header[1 + k], "f0");
    assert_eq!(header[cols..], ["x", "y", "theta"]);
    for (t, r) in rows.iter().enumerate() {
        assert_eq!(&r[..cols], &feats[t * cols..(t + 1) * cols], "tick {t}: CSV and .npy agree");
    }
}

#[test]
fn export_refuses_bad_input_with_a_message_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let refuse = |args: &[&str], out: PathBuf, says: &str| {
        soda_cli()
            .arg("export")
            .args(args)
            .arg("--out")
            .arg(&out)
            .assert()
            .failure()
            .stderr(predicate::str::contains(says));
        assert!(!out.exists(), "{} written", out.display());
    };
    refuse(&["scans", "--steps", "0"], d.join("s.csv"), "0 is not allowed");
    refuse(&["scans", "--steps", "-3"], d.join("s.csv"), "--steps");
    refuse(&["scans", "--steps", "ten"], d.join("s.csv"), "not a whole number");
    refuse(&["scans", "--steps", "5"], d.join("s.txt"), "the extension decides the format: use .csv");
    refuse(&["scans", "--steps", "5"], d.join("s"), "use .csv (text with a header) or .npy");
    refuse(&["scans", "--steps", "5"], d.join("no/such/s.npy"), "does not exist");
    refuse(&["scans", "--steps", "5", "--map", "atlantis"], d.join("s.npy"), "atlantis");
    refuse(&["scans", "--steps", "5", "--gng-preset", "nope"], d.join("s.npy"), "unknown GNG preset `nope`");
    refuse(&["features", "--steps", "5", "--gng", "missing.gng"], d.join("f.npy"), "missing.gng");
    std::fs::write(d.join("junk.gng"), b"not a model").unwrap();
    refuse(&["features", "--steps", "5", "--gng", d.join("junk.gng").to_str().unwrap()], d.join("f.csv"), "junk.gng");
    refuse(&["features", "--steps", "5"], d.join("f.csv"), "--gng");
    let left: Vec<_> = std::fs::read_dir(d).unwrap().flatten().map(|e| e.file_name()).collect();
    assert_eq!(left, vec![std::ffi::OsString::from("junk.gng")], "nothing but the junk model");
}
