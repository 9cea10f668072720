//! The web observer (`soda observe RUN --web`): attached mid-run it changes no result, a
//! browser that never reads does not hold it up, it and `soda view` refuse a foreign Host (DNS
//! rebinding), and headless Chromium shows the live T-maze run and drives its clock (pause,
//! step 5), and plays, pauses and scrubs `soda view`'s route replay.

#[path = "web/cdp.rs"]
mod cdp;
mod common;

use common::*;
use soda_launch::spec::ClockStart;
use soda_shared::names::RunId;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long a clock request may take to show: a liveness bound, not a timing. The lockstep
/// processes wait on one another, so on a loaded two-core machine (the suite's other tests,
/// chromium) a tick can take far longer than when idle.
const CONTROL_PATIENCE: Duration = Duration::from_secs(60);

/// A `soda observe RUN --web 127.0.0.1:0` process; SIGTERM and reaped when dropped.
struct WebObserver {
    child: Child,
    addr: String,
    /// What it writes to stderr after its first line (shown if the test fails).
    said: std::sync::Arc<std::sync::Mutex<String>>,
}

/// Keeps reading a child's stderr (so it never writes into a closed pipe) into a string.
fn collect(mut r: BufReader<std::process::ChildStderr>) -> std::sync::Arc<std::sync::Mutex<String>> {
    let said = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
    let into = said.clone();
    std::thread::spawn(move || {
        let mut line = String::new();
        while r.read_line(&mut line).is_ok_and(|n| n > 0) {
            into.lock().unwrap().push_str(&line);
            line.clear();
        }
    });
    said
}

impl WebObserver {
    fn start(run: RunId, extra: &[&str]) -> WebObserver {
        let mut c = Command::new(soda());
        c.args(["observe", &run.to_string(), "--web", "127.0.0.1:0"]).args(extra);
        Self::spawn(c)
    }

    /// `soda view DIR --web 127.0.0.1:0`, with `extra` flags.
    fn view(dir: &std::path::Path, extra: &[&str]) -> WebObserver {
        let mut c = Command::new(soda());
        c.arg("view").arg(dir).args(["--web", "127.0.0.1:0"]).args(extra);
        Self::spawn(c)
    }

    /// Starts `c` and waits for the address it serves on (its first line of stderr).
    fn spawn(mut c: Command) -> WebObserver {
        let mut child = c.stderr(Stdio::piped()).spawn().unwrap();
        let mut line = String::new();
        let mut stderr = BufReader::new(child.stderr.take().unwrap());
        stderr.read_line(&mut line).unwrap();
        let addr = line
            .split("http://")
            .nth(1)
            .and_then(|s| s.split('/').next())
            .unwrap_or_else(|| panic!("soda observe/view --web said: {line}"))
            .to_owned();
        WebObserver { child, addr, said: collect(stderr) }
    }

    /// Stops it as Ctrl-C would; it must exit cleanly.
    fn stop(mut self) {
        // SAFETY: signalling our own child.
        unsafe { libc::kill(self.child.id() as i32, libc::SIGTERM) };
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(10) {
            if let Some(s) = self.child.try_wait().unwrap() {
                assert!(s.success(), "soda observe --web exited with {s}");
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        panic!("soda observe --web did not stop within 10 s of SIGTERM");
    }
}

impl Drop for WebObserver {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("soda observe/view --web said: {}", self.said.lock().unwrap());
        }
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// One HTTP/1.1 request to `addr` with the header `Host: host`; the answer's head and body.
fn request(addr: &str, host: &str, method: &str, path: &str, body: &str) -> (String, String) {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    write!(
        s,
        "{method} {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).unwrap();
    let (head, body) = out.split_once("\r\n\r\n").unwrap();
    (head.to_owned(), body.to_owned())
}

/// One HTTP/1.1 request as a browser on this machine sends it; the body of the answer (which
/// must be 200).
fn http(addr: &str, method: &str, path: &str, body: &str) -> String {
    let (head, body) = request(addr, addr, method, path, body);
    assert!(head.starts_with("HTTP/1.1 200"), "{method} {path}: {head}\n{body}");
    body
}

/// A page reached under another name than loopback's (as after DNS rebinding) is refused with
/// 403 and the fix; under `127.0.0.1` and `localhost` it is answered.
fn assert_host_checked(addr: &str, method: &str, path: &str, body: &str) {
    let port = addr.rsplit(':').next().unwrap();
    for host in ["rebind.example".to_owned(), format!("rebind.example:{port}")] {
        let (head, why) = request(addr, &host, method, path, body);
        assert!(head.starts_with("HTTP/1.1 403"), "{method} {path} with Host {host}: {head}\n{why}");
        assert!(why.contains(&format!("Host `{host}` is not a loopback name")), "{why}");
        assert!(why.contains(&format!("fix: open http://127.0.0.1:{port}/")) && why.contains("--public"), "{why}");
    }
    for host in [format!("127.0.0.1:{port}"), format!("localhost:{port}")] {
        let (head, why) = request(addr, &host, "GET", "/", "");
        assert!(head.starts_with("HTTP/1.1 200"), "GET / with Host {host}: {head}\n{why}");
    }
}

/// Opens the event stream (read from with [`frames`]).
fn events(addr: &str) -> BufReader<TcpStream> {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    write!(s, "GET /api/events HTTP/1.1\r\nHost: {addr}\r\n\r\n").unwrap();
    BufReader::new(s)
}

/// The next `n` frames of an event stream that show robots. Fails, rather than waits on the
/// stream's keep-alives for ever, if the run ends first or a minute passes.
fn frames(stream: BufReader<TcpStream>, n: usize) -> Vec<serde_json::Value> {
    let t0 = Instant::now();
    let mut out = Vec::new();
    for line in stream.lines() {
        let line = line.unwrap();
        assert!(t0.elapsed() < Duration::from_secs(60), "{} of {n} frames with robots in 60 s", out.len());
        if let Some(data) = line.strip_prefix("data: ") {
            let v: serde_json::Value = serde_json::from_str(data).unwrap();
            // Frames before the first tick seen carry only the clock.
            if v["robots"].as_array().is_some_and(|r| !r.is_empty()) {
                out.push(v.clone());
            }
            if out.len() == n {
                break;
            }
            assert!(v["ended"] != true, "the run ended after {} of {n} frames with robots", out.len());
        }
    }
    out
}

#[test]
fn web_flags_are_checked_before_anything_is_served() {
    let run = |args: &[&str]| {
        let o = Command::new(soda()).arg("observe").arg("0000000000000000").args(args).output().unwrap();
        (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (code, err) = run(&["--web", "0.0.0.0:8080"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("0.0.0.0:8080: not a loopback address") && err.contains("--public"), "{err}");
    let (code, err) = run(&["--web", "localhost"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("`localhost` is not an address; use IP:PORT"), "{err}");
    let (code, err) = run(&["--public"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--web"), "{err}");
    let (code, err) = run(&["--web", "--print"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("drop --print"), "{err}");
    // A loopback address passes the checks and then needs a live run.
    let (code, err) = run(&["--web", "127.0.0.1:0"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("no live run"), "{err}");
}

#[test]
fn a_web_observer_attached_midway_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let model = small_gng(dir.path(), 3000);
    let mut spec = train_spec(&dir.path().join("run"), &model, 4, 2, 2, 6, 400);
    // Start paused, so the observer surely attaches mid-run: 60 ticks first, the rest after.
    spec.clock = ClockStart::Paused;
    let (run_id, run) = run_in_background(spec);
    let t0 = Instant::now();
    while soda_launch::control::state(run_id, 1, Duration::from_millis(100)).is_err() {
        assert!(t0.elapsed() < Duration::from_secs(30), "the run's clock never came up");
    }
    let step = soda_shared::msg::ClockControl::new(run_id.0, soda_shared::msg::ClockOp::Step, 60, 0.0);
    soda_launch::control::send(run_id, 2, step, CONTROL_PATIENCE).unwrap();
    // Paced after the resume (500 ticks a second, a few seconds for the rest): headless, a
    // quiet machine runs it out between two of the observer's frames.
    let pace = soda_shared::msg::ClockControl::new(run_id.0, soda_shared::msg::ClockOp::Rtf, 0, 50.0);
    soda_launch::control::send(run_id, 2, pace, CONTROL_PATIENCE).unwrap();
    let web = WebObserver::start(run_id, &["--pipeline", "1"]);
    let info: serde_json::Value = serde_json::from_str(&http(&web.addr, "GET", "/api/info", "")).unwrap();
    assert_eq!(info["robots"].as_array().unwrap().len(), 2, "{info}");
    // The clock buttons are what a rebinding site would press: refused under its name.
    assert_host_checked(&web.addr, "POST", "/api/ctl", r#"{"op":"resume"}"#);
    // A browser that asks for the stream and never reads it.
    let mut stuck = TcpStream::connect(&web.addr).unwrap();
    write!(stuck, "GET /api/events HTTP/1.1\r\nHost: {}\r\n\r\n", web.addr).unwrap();
    // The page's resume button: the run goes on to its end with the observer attached, watched
    // from before the button (a short run may end within a few frames).
    let stream = events(&web.addr);
    assert!(http(&web.addr, "POST", "/api/ctl", r#"{"op":"resume"}"#).contains("ok"));
    let seen = frames(stream, 3);
    assert_eq!(seen.len(), 3);
    assert!(seen.iter().all(|f| f["robots"].as_array().is_some_and(|r| r.len() == 2)), "{:?}", seen[0]);
    let (outcome, streamed) = run.join().unwrap();
    web.stop();
    drop(stuck);
    let spec = soda_launch::spec::RunSpec::load(&outcome.out.join(soda_launch::spec::SPEC_FILE)).unwrap();
    assert_eq!(canonical(&streamed), canonical(&in_process(&spec)));
    assert_no_leftovers(outcome.run_id);
}

/// Waits (at most `secs`) until the page's state satisfies `ok`; returns the last state.
fn wait_page(
    b: &mut cdp::Browser,
    secs: u64,
    what: &str,
    ok: impl Fn(&serde_json::Value) -> bool,
) -> serde_json::Value {
    let t0 = Instant::now();
    loop {
        let s = b.eval("JSON.stringify(window.soda || null)");
        let v: serde_json::Value = serde_json::from_str(s.as_str().unwrap_or("null")).unwrap();
        if ok(&v) {
            return v;
        }
        if t0.elapsed() > Duration::from_secs(secs) {
            let shown = b.eval("document.getElementById('error').textContent");
            panic!("the page never showed {what} within {secs} s: {v}; its error line: {shown}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn headless_chromium_shows_the_live_tmaze_and_its_buttons_drive_the_clock() {
    let Some(chromium) = cdp::find() else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but no chromium was found: .ci/run installs Debian's `chromium`; set $CHROMIUM to another binary"
        );
        // Straight to stderr: the test harness would swallow eprintln! of a passing test.
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED headless_chromium_…: no chromium on PATH (install Debian's `chromium`, or set $CHROMIUM); under CI this fails"
        );
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = small_gng(dir.path(), 3000);
    let out = dir.path().join("run");
    // Two option agents on the T-maze, headless at first.
    let launcher = Launcher(
        Command::new(soda())
            .args(["train", "--quiet", "--agent", "options", "--trials", "2", "--pipelines", "1"])
            .args(["--episodes", "100000", "--gng"])
            .arg(&model)
            .arg("--out")
            .arg(&out)
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let run = wait_run_id(&out);
    // The spec is written before the run is registered: wait for its clock, which comes later.
    let t0 = Instant::now();
    while soda_launch::control::state(run, 0, Duration::from_millis(100)).is_err() {
        assert!(t0.elapsed() < Duration::from_secs(30), "the run's clock never came up");
    }
    let web = WebObserver::start(run, &[]);
    let (w, h) = (1400, 860);
    let mut b = cdp::Browser::start(&chromium, w, h);
    b.open(&format!("http://{}/", web.addr), w, h);
    // The robots move: both are drawn, with a scan and a prototype, and the tick advances.
    let first = wait_page(&mut b, 30, "two robots with a scan", |v| {
        v["robots"] == 2 && v["scanDrawn"] == true && v["protoDrawn"] == true && v["tick"].is_u64()
    });
    let moved = wait_page(&mut b, 30, "the tick advancing", |v| v["tick"].as_u64() > first["tick"].as_u64());
    assert!(moved["frames"].as_u64().unwrap() >= 2);
    // Some episodes for the learning curve, then the rtf button: 20 × real time, every tick seen.
    let csv = out.join(soda_launch::spec::EPISODES_FILE);
    let t0 = Instant::now();
    while soda_launch::results::read_rows::<soda_shared::msg::EpisodeRecord>(&csv).map_or(0, |r| r.len()) < 10 {
        assert!(t0.elapsed() < Duration::from_secs(300), "fewer than 10 episodes in 300 s");
        std::thread::sleep(Duration::from_millis(100));
    }
    b.eval("document.getElementById('rtf-x').value = '20'; document.getElementById('rtf').click()");
    wait_page(&mut b, 15, "the paced mode", |v| v["mode"] == "paced");
    // Let the trail and its action starts build up for the picture.
    std::thread::sleep(Duration::from_secs(4));
    let png = b.screenshot();
    assert!(png.starts_with(b"\x89PNG"), "not a PNG");
    let shot = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("web-tmaze.png");
    std::fs::write(&shot, &png).unwrap();
    eprintln!("screenshot: {}", shot.display());
    // Pause stops the tick.
    b.eval("document.getElementById('pause').click()");
    let paused = wait_page(&mut b, 15, "the paused mode", |v| v["mode"] == "paused");
    std::thread::sleep(Duration::from_millis(800));
    let t1 = wait_page(&mut b, 5, "a tick", |v| v["tick"].is_u64())["tick"].as_u64().unwrap();
    std::thread::sleep(Duration::from_millis(800));
    let still = wait_page(&mut b, 5, "a tick", |v| v["tick"].is_u64());
    assert_eq!(still["tick"].as_u64(), Some(t1), "the tick moved while paused ({paused})");
    // Step 5 moves it by exactly 5.
    b.eval("document.getElementById('step-n').value = '5'; document.getElementById('step').click()");
    wait_page(&mut b, 15, "5 more ticks", |v| v["tick"].as_u64() == Some(t1 + 5));
    std::thread::sleep(Duration::from_millis(800));
    let after = wait_page(&mut b, 5, "a tick", |v| v["tick"].is_u64());
    assert_eq!(after["tick"].as_u64(), Some(t1 + 5), "step 5 did not stop after 5 ticks");
    // No error was shown on the page.
    assert_eq!(b.eval("document.getElementById('error').textContent"), "");
    drop(b);
    web.stop();
    soda_launch::control::send(
        run,
        1,
        soda_shared::msg::ClockControl::new(run.0, soda_shared::msg::ClockOp::Stop, 0, 0.0),
        CONTROL_PATIENCE,
    )
    .unwrap();
    let mut launcher = launcher;
    let t0 = Instant::now();
    while launcher.0.try_wait().unwrap().is_none() {
        assert!(t0.elapsed() < Duration::from_secs(20), "the run did not stop");
        std::thread::sleep(Duration::from_millis(50));
    }
    assert_no_leftovers(run);
}

#[test]
fn soda_view_serves_a_finished_folder_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let exp = dir.path().join("tmaze");
    std::fs::create_dir_all(exp.join("gng")).unwrap();
    let head = "experiment,agent,condition,gng,trial,trial_id,episode,steps,decisions,return,outcome,end_x,end_y,end_theta,max_feature";
    let mut csv = format!("{head}\n");
    for (agent, t) in [("options", 0), ("options", 1), ("primitive", 0)] {
        for e in 0..5 {
            csv += &format!("tmaze,{agent},-,0,{t},{t},{e},{},1,-1,timeout,1,5,0,0\n", 1000 - 100 * e);
        }
    }
    std::fs::write(exp.join("episodes.csv"), csv).unwrap();
    let summary = "# tmaze\n\n| agent | steps |\n|---|---|\n| options | 800 |\n";
    std::fs::write(exp.join("summary.md"), summary).unwrap();
    let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><rect width="40" height="20" fill="red"/></svg>"#;
    std::fs::write(exp.join("fig6_learning_curves.svg"), svg).unwrap();
    std::fs::write(exp.join("gng/gng-0.gng"), "not served").unwrap();
    // A route as `soda experiment tmaze` writes it: 200 steps east along a corridor, three actions.
    let poses: Vec<[f64; 3]> =
        (0..=ROUTE_STEPS).map(|k| [0.5 + 3.0 * k as f64 / ROUTE_STEPS as f64, 1.0, 0.0]).collect();
    let route = serde_json::json!({
        "label": "options agent, network 0, trial 0",
        "steps": ROUTE_STEPS,
        "map": {
            "name": "corridor",
            "bounds": [0.0, 0.0, 4.0, 2.0],
            "walls": [[0.0, 0.0, 4.0, 0.0], [4.0, 0.0, 4.0, 2.0], [4.0, 2.0, 0.0, 2.0], [0.0, 2.0, 0.0, 0.0]],
            "goals": [{ "rect": { "min_x": 3.4, "min_y": 0.5, "max_x": 3.9, "max_y": 1.5 } }],
            "start": [0.5, 1.0, 0.0],
        },
        "poses": poses,
        "starts": [
            { "step": 0, "action": "TF(i=forward, j=1)" },
            { "step": 80, "action": "TF(i=forward, j=4)" },
            { "step": 150, "action": "TF(i=left, j=2)" },
        ],
    });
    std::fs::write(exp.join("fig7_route.json"), route.to_string()).unwrap();
    let web = WebObserver::view(&exp, &[]);
    let files: serde_json::Value = serde_json::from_str(&http(&web.addr, "GET", "/api/files", "")).unwrap();
    assert_eq!(
        files["files"],
        serde_json::json!(["episodes.csv", "fig6_learning_curves.svg", "fig7_route.json", "summary.md"])
    );
    assert!(http(&web.addr, "GET", "/files/fig6_learning_curves.svg", "").contains("<svg"));
    // Nothing outside the listing: not a subfolder's file, not a path out of the folder.
    for path in ["/files/gng%2Fgng-0.gng", "/files/..%2F..%2Fetc%2Fpasswd", "/files/nope.svg"] {
        let (head, body) = request(&web.addr, &web.addr, "GET", path, "");
        assert!(head.starts_with("HTTP/1.1 404"), "{path}: {head}\n{body}");
    }
    assert_host_checked(&web.addr, "GET", "/files/summary.md", "");
    // The summary's Markdown arrives as HTML, its table a table.
    let html = http(&web.addr, "GET", "/api/summary", "");
    assert!(html.contains("<h1>tmaze</h1>") && html.contains("<table>") && html.contains("<td>options</td>"), "{html}");
    assert_host_checked(&web.addr, "GET", "/api/summary", "");
    // With --public any name is answered.
    let public = WebObserver::view(&exp, &["--public"]);
    let (head, body) = request(&public.addr, "rebind.example", "GET", "/files/summary.md", "");
    assert!(head.starts_with("HTTP/1.1 200") && body == summary, "{head}\n{body}");
    public.stop();
    if let Some(chromium) = cdp::find() {
        let mut b = cdp::Browser::start(&chromium, 1200, 800);
        b.open(&format!("http://{}/", web.addr), 1200, 800);
        let t0 = Instant::now();
        let state = loop {
            let s = b.eval("JSON.stringify(window.sodaView || null)");
            let v: serde_json::Value = serde_json::from_str(s.as_str().unwrap_or("null")).unwrap();
            if v["figuresLoaded"] == 1 && v["curves"] == 2 {
                break v;
            }
            assert!(t0.elapsed() < Duration::from_secs(20), "the folder page never showed its figure and curves: {v}");
            std::thread::sleep(Duration::from_millis(100));
        };
        assert_eq!(state["rows"], 15);
        assert_eq!(state["summaryTables"], 1, "{state}");
        assert_eq!(b.eval("document.querySelector('#summary td').textContent"), "options");
        // Steps from 600 to 1000 on a log axis of 100 to 1000 ticked 1-2-5; episodes 0 to 4.
        assert_eq!(state["axis"]["y"], "log", "{state}");
        assert_eq!(state["axis"]["yTicks"], serde_json::json!(["100", "200", "500", "1k"]), "{state}");
        assert_eq!(state["axis"]["xTicks"], serde_json::json!(["0", "1", "2", "3", "4"]), "{state}");
        check_replay(&mut b, &poses);
        std::fs::write(std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("web-view.png"), b.screenshot()).unwrap();
    }
    web.stop();
}

/// Steps of the test folder's route.
const ROUTE_STEPS: usize = 200;

/// The folder page's replay of the test route: it loads at step 0, play moves the robot along the
/// route showing each action start it passes, pause stops it, and the slider puts it anywhere.
fn check_replay(b: &mut cdp::Browser, poses: &[[f64; 3]]) {
    let wait = |b: &mut cdp::Browser, what: &str, ok: &dyn Fn(&serde_json::Value) -> bool| {
        let t0 = Instant::now();
        loop {
            let v: serde_json::Value =
                serde_json::from_str(b.eval("JSON.stringify(window.sodaView.replay)").as_str().unwrap()).unwrap();
            if ok(&v) {
                return v;
            }
            assert!(t0.elapsed() < Duration::from_secs(20), "the replay never showed {what}: {v}");
            std::thread::sleep(Duration::from_millis(50));
        }
    };
    let r = wait(b, "the route loaded", &|v| v["steps"] == ROUTE_STEPS && v["draws"].as_u64() > Some(0));
    assert_eq!((r["frame"].as_u64(), r["playing"].as_bool()), (Some(0), Some(false)), "{r}");
    assert_eq!((r["x"].as_f64(), r["startsShown"].as_u64()), (Some(poses[0][0]), Some(1)), "{r}");
    b.eval("document.getElementById('play').click()");
    let first = wait(b, "the robot moving", &|v| v["playing"] == true && v["frame"].as_u64() > Some(0));
    let later = wait(b, "the robot moving on", &|v| v["frame"].as_u64() > first["frame"].as_u64());
    let k = later["frame"].as_u64().unwrap() as usize;
    assert!(
        later["x"].as_f64().unwrap() > poses[0][0] && (later["x"].as_f64().unwrap() - poses[k][0]).abs() < 1e-9,
        "{later}"
    );
    // Pause: the frame stays where it is.
    b.eval("document.getElementById('play').click()");
    let paused = wait(b, "pause", &|v| v["playing"] == false);
    std::thread::sleep(Duration::from_millis(600));
    let still = wait(b, "a frame", &|v| v["frame"].is_u64());
    assert_eq!(still["frame"], paused["frame"], "the replay moved while paused");
    // The slider: past the second action start and before the third.
    b.eval("{ const s = document.getElementById('scrub'); s.value = '120'; s.dispatchEvent(new Event('input')); }");
    let at = wait(b, "step 120", &|v| v["frame"] == 120);
    assert_eq!((at["x"].as_f64(), at["startsShown"].as_u64()), (Some(poses[120][0]), Some(2)), "{at}");
    assert_eq!(at["action"], "TF(i=forward, j=4)");
    // Played from there, it runs to the end, shows all three starts and stops by itself.
    b.eval("document.getElementById('play').click()");
    let end = wait(b, "the route's end", &|v| v["frame"] == ROUTE_STEPS && v["playing"] == false);
    assert_eq!((end["x"].as_f64(), end["startsShown"].as_u64()), (Some(poses[ROUTE_STEPS][0]), Some(3)), "{end}");
}
