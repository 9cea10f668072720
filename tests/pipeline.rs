//! The multi-process pipeline: bit-identical to the in-process runner, observers change
//! nothing, the clock steps exactly and paces truly, and a killed worker stops the run
//! cleanly. Every test runs under its own run id (its own iceoryx2 domains) and checks that
//! no process and no shared-memory file of its run is left behind.

mod common;

use common::*;
use soda_launch::results::read_rows;
use soda_launch::run::run_pipeline;
use soda_launch::spec::EPISODES_FILE;
use soda_shared::msg::EpisodeRecord;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn pipeline_matches_the_in_process_runner_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let model = small_gng(dir.path(), 3000);
    // 8 trials of the three agents on 2 pipelines x 4 slots; the reference runs all 8 in one world.
    let spec = train_spec(&dir.path().join("run"), &model, 8, 2, 4, 3, 250);
    let mut streamed = Vec::new();
    let outcome = run_pipeline(&spec, |r| streamed.push(*r)).unwrap();
    assert_eq!(outcome.episodes, 24);
    let reference = in_process(&spec);
    assert_eq!(reference.len(), 24);
    assert_eq!(canonical(&streamed), canonical(&reference));
    // The CSV holds the same records, bit for bit.
    let rows = read_rows::<EpisodeRecord>(&outcome.out.join(EPISODES_FILE)).unwrap();
    assert_eq!(canonical(&rows), canonical(&reference));
    assert!(rows.iter().all(|r| r.run_id == outcome.run_id.0));
    assert_no_leftovers(outcome.run_id);
}

/// The cores a process may run on, from its `Cpus_allowed_list` ("0-1,3").
fn allowed_cores(pid: u32) -> Vec<usize> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let list = status.lines().find_map(|l| l.strip_prefix("Cpus_allowed_list:")).unwrap().trim();
    let mut cores = Vec::new();
    for part in list.split(',') {
        match part.split_once('-') {
            Some((a, b)) => cores.extend(a.parse::<usize>().unwrap()..=b.parse::<usize>().unwrap()),
            None => cores.push(part.parse().unwrap()),
        }
    }
    cores
}

/// The pid of each worker of pipeline `p` started with the spec file `spec_file`.
fn workers_of(spec_file: &std::path::Path, p: u32) -> Vec<u32> {
    let want = format!("--spec\0{}\0--pipeline\0{p}\0", spec_file.display());
    let mut pids = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else { continue };
        let Ok(cmd) = std::fs::read(format!("/proc/{pid}/cmdline")) else { continue };
        if String::from_utf8_lossy(&cmd).contains(&want) {
            pids.push(pid);
        }
    }
    pids
}

#[test]
fn each_pipeline_keeps_to_its_own_core_and_placement_changes_no_bit() {
    use soda_launch::run::{Placement, run_pipeline_placed};
    let dir = tempfile::tempdir().unwrap();
    let model = small_gng(dir.path(), 3000);
    let mut spec = train_spec(&dir.path().join("core"), &model, 6, 3, 2, 2, 300);
    // Paused until the workers' cores are read.
    spec.clock = soda_launch::spec::ClockStart::Paused;
    let mut free = spec.clone();
    free.out = dir.path().join("free");
    let spec_file = spec.out.join(soda_launch::spec::SPEC_FILE);
    let (run_id, run) = run_in_background(spec);
    let t0 = Instant::now();
    while (0..3).any(|p| workers_of(&spec_file, p).len() < 3) && t0.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(20));
    }
    let mine = allowed_cores(std::process::id());
    for p in 0..3u32 {
        let pids = workers_of(&spec_file, p);
        assert_eq!(pids.len(), 3, "pipeline {p}: the three workers");
        for pid in pids {
            let want = if mine.len() >= 2 { vec![mine[p as usize % mine.len()]] } else { mine.clone() };
            assert_eq!(allowed_cores(pid), want, "pipeline {p}, worker {pid}");
        }
    }
    for p in 0..3 {
        let t0 = Instant::now();
        while soda_launch::control::state(run_id, p, Duration::from_millis(100)).is_err()
            && t0.elapsed() < Duration::from_secs(20)
        {}
    }
    ctl(run_id, &["resume"]);
    let (outcome, pinned) = run.join().unwrap();
    assert_eq!(outcome.episodes, 12);
    assert_no_leftovers(outcome.run_id);
    free.clock = soda_launch::spec::ClockStart::Headless;
    let mut loose = Vec::new();
    let o = run_pipeline_placed(&free, "test", Placement::Free, |r| loose.push(*r)).unwrap();
    assert_no_leftovers(o.run_id);
    assert_eq!(canonical(&pinned), canonical(&loose));
    assert_eq!(canonical(&pinned), canonical(&in_process(&free)));
}

/// `soda bench`, small, on a map other than the default: every repeat of the batched runs (a
/// core per pipeline, placed by the kernel, in-process) ran the same trial-steps (the bench
/// refuses otherwise), and the figures it reports are the medians of the repeats it lists.
#[test]
fn bench_repeats_the_same_trials_and_reports_their_medians() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(soda())
        .args(["bench", "--json", "--map", "aces", "--slots", "3", "--pipelines", "2", "--ticks", "200"])
        .args(["--batch-ticks", "150"])
        .args(["--rounds", "200", "--repeats", "3", "--dir"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "soda bench: {}", String::from_utf8_lossy(&out.stderr));
    let f: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(f["map"], "aces");
    let steps = f["batched_trial_steps"].as_u64().unwrap();
    assert!(steps > 0 && steps <= 6 * 150, "{steps} trial-steps of 6 trials of at most 150");
    let repeats = f["repeats"].as_array().unwrap();
    assert_eq!(repeats.len(), 3);
    for (key, of) in [
        ("batched_trial_steps_per_s", "pipeline"),
        ("batched_free_trial_steps_per_s", "pipeline_free"),
        ("in_process_trial_steps_per_s", "in_process"),
    ] {
        let mut v: Vec<f64> = repeats.iter().map(|r| r[of].as_f64().unwrap()).collect();
        assert!(v.iter().all(|x| x.is_finite() && *x > 0.0), "{of}: {v:?}");
        v.sort_by(f64::total_cmp);
        assert_eq!(f[key].as_f64().unwrap(), v[1], "{key} is the median of the repeats' {of}");
    }
    let ratio = f["batched_over_in_process"].as_f64().unwrap();
    let want = f["batched_trial_steps_per_s"].as_f64().unwrap() / f["in_process_trial_steps_per_s"].as_f64().unwrap();
    assert!((ratio - want).abs() < 1e-12);
}

/// `soda bench --maps`: each map's in-process run in every round, the same trial-steps each
/// round, its cost over the first map's round by round (its rate over the first's, inverted) and
/// the medians; fewer than two maps is refused with what to do.
#[test]
fn bench_maps_compares_each_map_with_the_first_round_by_round() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(soda())
        .args(["bench", "--json", "--maps", "tmaze,aces", "--slots", "2", "--pipelines", "1"])
        .args(["--batch-ticks", "120", "--repeats", "3", "--dir"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "soda bench --maps: {}", String::from_utf8_lossy(&out.stderr));
    let f: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(f["maps"], serde_json::json!(["tmaze", "aces"]));
    for steps in f["trial_steps"].as_array().unwrap() {
        let steps = steps.as_u64().unwrap();
        assert!(steps > 0 && steps <= 2 * 120, "{steps} trial-steps of 2 trials of at most 120");
    }
    let rounds: Vec<Vec<f64>> = serde_json::from_value(f["rounds"].clone()).unwrap();
    let cost: Vec<Vec<f64>> = serde_json::from_value(f["cost_over_first"].clone()).unwrap();
    assert_eq!(rounds.len(), 3);
    for (r, rates) in rounds.iter().enumerate() {
        assert!(rates.len() == 2 && rates.iter().all(|x| x.is_finite() && *x > 0.0), "round {r}: {rates:?}");
        assert_eq!(cost[0][r], 1.0);
        // JSON's decimal text round-trips to within a few ulps, not always to the bit.
        assert!((cost[1][r] - rates[0] / rates[1]).abs() < 1e-12 * cost[1][r], "round {r}: {cost:?}");
    }
    let mut c = cost[1].clone();
    c.sort_by(f64::total_cmp);
    assert_eq!(f["median_cost_over_first"][1].as_f64().unwrap(), c[1]);
    let mut aces: Vec<f64> = rounds.iter().map(|r| r[1]).collect();
    aces.sort_by(f64::total_cmp);
    assert_eq!(f["trial_steps_per_s"][1].as_f64().unwrap(), aces[1]);
    assert!(f["stage_us"][1]["sim"].as_f64().unwrap() > 0.0);

    let out = Command::new(soda()).args(["bench", "--maps", "tmaze", "--dir"]).arg(dir.path()).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("at least two maps"), "{err}");
}

#[test]
fn babbling_through_the_pipeline_gives_the_in_process_network() {
    let dir = tempfile::tempdir().unwrap();
    let (mut child, out) = babble(dir.path(), 1500, &["--gngs", "2", "--gng-preset", "fritzke"]);
    assert!(child.wait().unwrap().success());
    let run = wait_run_id(&out);
    let map = std::sync::Arc::new(soda_sim::Map::open("tmaze").unwrap());
    for k in 0..2u64 {
        let reference = soda_runner::babble(
            map.clone(),
            &soda_shared::config::SimConfig::default(),
            &soda_shared::config::AgentConfig::default(),
            soda_shared::config::GngParams::default(),
            soda_agent::BabbleKind::Primitive,
            1,
            k,
            1500,
        )
        .unwrap();
        let piped = soda_perception::load_model(&dir.path().join(format!("g.gng-{k}"))).unwrap();
        assert_eq!(soda_perception::to_bytes(&piped), soda_perception::to_bytes(&reference), "network {k}");
    }
    assert_no_leftovers(run);
}

#[test]
fn an_observer_attached_midway_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let model = small_gng(dir.path(), 3000);
    let spec = train_spec(&dir.path().join("run"), &model, 4, 2, 2, 6, 400);
    // Attach once the run is going, look for a while, detach, while the run goes on.
    let (run_id, run) = run_in_background(spec);
    let mut seen = 0;
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(20) && seen < 20 {
        if let Ok(mut obs) = soda_launch::observer::Observer::attach(run_id, 1, 1) {
            for _ in 0..400 {
                if obs.look().unwrap().is_some() {
                    seen += 1;
                }
                if seen >= 20 {
                    break;
                }
                std::thread::sleep(Duration::from_millis(1));
            }
        }
    }
    let (outcome, streamed) = run.join().unwrap();
    assert!(seen >= 20, "the observer saw only {seen} ticks");
    let spec = soda_launch::spec::RunSpec::load(&outcome.out.join(soda_launch::spec::SPEC_FILE)).unwrap();
    assert_eq!(canonical(&streamed), canonical(&in_process(&spec)));
    assert_no_leftovers(outcome.run_id);
}

/// Starts `soda babble` (one slot) with extra flags; returns the child and its run folder.
fn babble(dir: &std::path::Path, steps: u64, extra: &[&str]) -> (Launcher, std::path::PathBuf) {
    let out = dir.join("g.gng");
    let child = Command::new(soda())
        .args(["babble", "--quiet", "--pipelines", "1", "--steps", &steps.to_string(), "--out"])
        .arg(&out)
        .args(extra)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    (Launcher(child), dir.join("g.gng.run"))
}

/// Starts `soda train` of 2 primitive trials over 100,000 episodes: a run that lasts until
/// the test stops it.
fn endless_train(model: &std::path::Path, out: &std::path::Path, pipelines: &str, stderr: Stdio) -> Launcher {
    let child = Command::new(soda())
        .args([
            "train",
            "--quiet",
            "--agent",
            "primitive",
            "--trials",
            "2",
            "--pipelines",
            pipelines,
            "--episodes",
            "100000",
        ])
        .arg("--gng")
        .arg(model)
        .arg("--out")
        .arg(out)
        .stderr(stderr)
        .spawn()
        .unwrap();
    Launcher(child)
}

/// Waits (at most 60 s) until `csv` holds `n` rows; returns the rows it holds then.
fn wait_rows(csv: &std::path::Path, n: usize) -> Vec<EpisodeRecord> {
    let t0 = Instant::now();
    while read_rows::<EpisodeRecord>(csv).map(|r| r.len()).unwrap_or(0) < n && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    read_rows::<EpisodeRecord>(csv).unwrap_or_default()
}

fn ctl(run: soda_shared::names::RunId, req: &[&str]) {
    let s = Command::new(soda()).arg("ctl").arg(run.to_string()).args(req).status().unwrap();
    assert!(s.success(), "soda ctl {req:?} failed");
}

fn state(run: soda_shared::names::RunId) -> soda_shared::msg::ClockState {
    soda_launch::control::state(run, 0, Duration::from_secs(5)).unwrap()
}

#[test]
fn paused_step_n_advances_exactly_n_ticks() {
    let dir = tempfile::tempdir().unwrap();
    let (mut child, out) = babble(dir.path(), 1_000_000, &["--paused"]);
    let run = wait_run_id(&out);
    // Wait until the clock is up, then check nothing moves while paused.
    let t0 = Instant::now();
    while soda_launch::control::state(run, 0, Duration::from_millis(100)).is_err()
        && t0.elapsed() < Duration::from_secs(20)
    {}
    std::thread::sleep(Duration::from_millis(200));
    assert_eq!(state(run).tick, 0);
    for (n, total) in [(5u64, 5u64), (1, 6), (37, 43)] {
        ctl(run, &["step", &n.to_string()]);
        let t0 = Instant::now();
        while state(run).tick < total && t0.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(5));
        }
        // Give it time to overrun, if it would.
        std::thread::sleep(Duration::from_millis(200));
        let s = state(run);
        assert_eq!(s.tick, total, "after step {n}");
        assert_eq!(s.mode, soda_shared::msg::ClockMode::Paused as u8);
    }
    ctl(run, &["stop"]);
    let status = child.wait().unwrap();
    // Stopped before the walk finished: an error exit that says so.
    assert!(!status.success());
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(err.contains("stopped"), "{err}");
    assert_no_leftovers(run);
}

#[test]
fn paced_at_rtf_1_n_ticks_take_at_least_n_tenths_of_a_second() {
    let dir = tempfile::tempdir().unwrap();
    // 12 steps = 13 scans, each granted one period after the last: at least 1.3 s.
    let t0 = Instant::now();
    let (mut child, out) = babble(dir.path(), 12, &["--rtf", "1"]);
    let run = wait_run_id(&out);
    // Watch the poses: Pose[k] is published the moment tick k is granted. A look that starts
    // at s and finds tick a newest means a+1 was granted after s; one that ends at e with b
    // means b was granted before e. Paced, b - (a+1) ticks need at least (b-a-1) x 100 ms.
    let mut samples = Vec::new();
    let mut obs = None;
    while child.try_wait().unwrap().is_none() {
        if obs.is_none() {
            obs = soda_launch::observer::Observer::attach(run, 0, 0).ok();
        }
        if let Some(o) = obs.as_mut() {
            let start = Instant::now();
            if let Some(seen) = o.look().unwrap() {
                samples.push((start, Instant::now(), seen.tick));
            }
        }
        std::thread::sleep(Duration::from_millis(7));
    }
    drop(obs);
    let took = t0.elapsed();
    assert!(child.wait().unwrap().success());
    eprintln!("13 paced ticks took {took:?}; {} looks", samples.len());
    assert!(took >= Duration::from_millis(1300), "{took:?}");
    assert!(samples.len() >= 5, "too few looks at the run");
    for (i, &(start, _, a)) in samples.iter().enumerate() {
        for &(_, end, b) in &samples[i + 1..] {
            let gone = b.saturating_sub(a + 1);
            assert!(gone as f64 * 0.1 <= (end - start).as_secs_f64(), "{gone} ticks in {:?}", end - start);
        }
    }
    assert_no_leftovers(run);
}

/// Paced fast, many ticks fall due within a microsecond of the clock's look; iceoryx2 would
/// read such a wait as "no timeout" and block the clock for good (`clock::listener_timeout`).
/// At 1000 × real time (a tick due every 100 µs) 20,000 ticks give hundreds of such looks.
#[test]
fn a_clock_paced_fast_never_blocks_on_a_tick_due_within_a_microsecond() {
    let dir = tempfile::tempdir().unwrap();
    let (mut child, out) = babble(dir.path(), 20_000, &["--rtf", "1000"]);
    let run = wait_run_id(&out);
    let t0 = Instant::now();
    while child.0.try_wait().unwrap().is_none() {
        assert!(t0.elapsed() < Duration::from_secs(120), "the paced run hung (its clock blocked on a tick)");
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(child.0.wait().unwrap().success());
    eprintln!("20,000 ticks at rtf 1000 took {:?}", t0.elapsed());
    assert_no_leftovers(run);
}

#[test]
fn killing_any_worker_stops_the_run_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let model = small_gng(dir.path(), 3000);
    for role in soda_launch::worker::Role::ALL {
        let victim = role.name();
        let out = dir.path().join(format!("run-{victim}"));
        let mut launcher = endless_train(&model, &out, "1", Stdio::piped());
        let run = wait_run_id(&out);
        // Let some episodes finish (primitive agents time out after 10,000 steps).
        let csv = out.join(EPISODES_FILE);
        let before = wait_rows(&csv, 2);
        assert!(before.len() >= 2, "no episodes finished before the kill");
        let workers = children_of(launcher.id());
        let (pid, _) = *workers
            .iter()
            .find(|(p, _)| cmdline(*p).contains(&format!("\0worker\0{}\0", role.arg())))
            .expect("the victim runs");
        let killed = Instant::now();
        // SAFETY: a plain kill of a child of our child.
        unsafe { libc::kill(pid as i32, libc::SIGKILL) };
        let status = loop {
            if let Some(s) = launcher.try_wait().unwrap() {
                break s;
            }
            assert!(killed.elapsed() < Duration::from_secs(10), "the launcher did not stop after {victim} was killed");
            std::thread::sleep(Duration::from_millis(2));
        };
        let latency = killed.elapsed();
        eprintln!("{victim} killed: the launcher stopped the run in {latency:?}");
        assert!(!status.success());
        let mut err = String::new();
        std::io::Read::read_to_string(launcher.stderr.as_mut().unwrap(), &mut err).unwrap();
        assert!(err.contains(victim) && err.contains("signal 9"), "the error does not name the dead worker: {err}");
        for (p, c) in &workers {
            assert!(!exists(*p), "{c} ({p}) outlived the run");
        }
        assert_no_leftovers(run);
        // Every completed episode's row is intact, and none was lost.
        let after = read_rows::<EpisodeRecord>(&csv).unwrap();
        assert!(after.len() >= before.len());
        assert_eq!(&after[..before.len()], &before[..]);
    }
}

#[test]
fn sigterm_to_the_launcher_stops_the_run_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let model = small_gng(dir.path(), 3000);
    let out = dir.path().join("run");
    let mut launcher = endless_train(&model, &out, "2", Stdio::piped());
    let run = wait_run_id(&out);
    let csv = out.join(EPISODES_FILE);
    wait_rows(&csv, 1);
    let workers = children_of(launcher.id());
    assert_eq!(workers.len(), 6, "{workers:?}");
    // SAFETY: signalling our own child.
    unsafe { libc::kill(launcher.id() as i32, libc::SIGTERM) };
    let status = launcher.wait().unwrap();
    assert!(!status.success());
    let mut err = String::new();
    std::io::Read::read_to_string(launcher.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(err.contains("stopped by a signal"), "{err}");
    for (p, c) in &workers {
        assert!(!exists(*p), "{c} ({p}) outlived the run");
    }
    assert!(!read_rows::<EpisodeRecord>(&csv).unwrap().is_empty());
    assert_no_leftovers(run);
}

#[test]
fn a_new_run_removes_what_a_dead_run_left_behind() {
    let dir = tempfile::tempdir().unwrap();
    let model = small_gng(dir.path(), 3000);
    let out = dir.path().join("dead");
    let mut launcher = endless_train(&model, &out, "2", Stdio::null());
    let dead = wait_run_id(&out);
    let csv = out.join(EPISODES_FILE);
    wait_rows(&csv, 1);
    // Everything dies at once, nothing cleans: freeze the launcher, kill all.
    let workers = children_of(launcher.id());
    // SAFETY: signalling our own child and its children.
    unsafe {
        libc::kill(launcher.id() as i32, libc::SIGSTOP);
        for (p, _) in &workers {
            libc::kill(*p as i32, libc::SIGKILL);
        }
        libc::kill(launcher.id() as i32, libc::SIGKILL);
    }
    let t0 = Instant::now();
    while workers.iter().any(|(p, _)| exists(*p)) && t0.elapsed() < Duration::from_secs(5) {
        std::thread::sleep(Duration::from_millis(5));
    }
    // Unreaped, the launcher is a zombie and its run still counts as alive, so no concurrent
    // test's launcher cleans it up before we have looked.
    assert!(!soda_launch::cleanup::leftovers(dead).is_empty(), "the dead run should have left files");
    launcher.wait().unwrap();
    // The next run cleans them up on start.
    let spec = train_spec(&dir.path().join("next"), &model, 1, 1, 1, 1, 20);
    let o = run_pipeline(&spec, |_| {}).unwrap();
    assert_no_leftovers(dead);
    assert_no_leftovers(o.run_id);
}

#[test]
fn a_worker_with_another_message_layout_is_refused() {
    use iceoryx2::prelude::*;
    // A scan of another layout under the same service name, as a stale binary would build.
    #[repr(C)]
    #[derive(Debug, Clone, Copy, Default, ZeroCopySend)]
    #[type_name("soda::ScanFrame/v0")]
    struct OldScan {
        tick: u64,
        ranges: [f32; 32],
    }
    let dir = tempfile::tempdir().unwrap();
    let model = small_gng(dir.path(), 500);
    let mut spec = train_spec(&dir.path().join("run"), &model, 1, 1, 1, 1, 10);
    spec.run_id = soda_launch::run::fresh_run_id().0;
    std::fs::create_dir_all(&spec.out).unwrap();
    let spec_path = spec.out.join("spec.json");
    spec.save(&spec_path).unwrap();
    let names = soda_shared::names::PipelineNames::new(soda_shared::names::RunId(spec.run_id), 0);
    let node = soda_launch::ipc::node(&names, "old-sim").unwrap();
    let old = soda_launch::ipc::batch_service::<OldScan>(&node, &names.scan()).unwrap();
    let out = Command::new(soda())
        .args(["worker", "perception", "--spec"])
        .arg(&spec_path)
        .args(["--pipeline", "0"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("different message layout") && err.contains(&names.scan()), "{err}");
    drop(old);
    drop(node);
    for p in 0..1 {
        soda_launch::cleanup::retire_domain(&soda_shared::names::PipelineNames::new(names.run_id, p));
    }
    assert_no_leftovers(names.run_id);
}
