//! The web observer: `soda observe RUN --web` serves a page that watches a live run.
//!
//! One thread polls a [`PipelineObserver`] (buffers of one sample, no listener: the chain never
//! waits for it) and puts each new frame, as JSON, into a latest-value channel
//! (`tokio::sync::watch`). Each browser's server-sent-event stream sends whatever frame is newest
//! when its socket can take one, so a slow browser drops frames and never slows the observer,
//! let alone the run. The page itself (`static/`) is plain HTML and JavaScript inside the binary.

pub mod folder;
pub mod host;
pub mod view;

use axum::extract::State;
use axum::http::{StatusCode, header};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use futures_util::Stream;
use soda_perception::Gng;
use soda_pipeline::control;
use soda_pipeline::observer::PipelineObserver;
use soda_runner::spec::{EPISODES_FILE, PerceptionSpec, RunSpec};
use soda_shared::msg::{ClockControl, ClockOp, EpisodeRecord};
use soda_shared::names::RunId;
use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::watch;
use view::{ClockView, Frame, MapView, RobotInfo, Trail};

/// How often the observer thread looks at the run.
const LOOK_EVERY: Duration = Duration::from_millis(25);

/// Something the web observer cannot do; says what and how to fix it.
#[derive(Debug, thiserror::Error)]
pub enum WebError {
    #[error(
        "--web {addr}: not a loopback address, so anyone who can reach it could pause or step the run; fix: use 127.0.0.1:PORT, or add --public to serve it anyway"
    )]
    NotLoopback { addr: SocketAddr },
    #[error("--web {addr}: cannot listen there: {source}; fix: pick another port (0 lets the system choose)")]
    Bind { addr: SocketAddr, source: std::io::Error },
    #[error("model {path}: {message}")]
    Model { path: PathBuf, message: String },
    #[error("{dir}: cannot read the folder: {source}; fix: name an experiment folder (`soda results` lists them)")]
    Folder { dir: PathBuf, source: std::io::Error },
    #[error("web server: {0}")]
    Io(#[from] std::io::Error),
    /// Attaching to the run or reading its streams.
    #[error(transparent)]
    Ipc(#[from] soda_pipeline::ipc::IpcError),
    /// The thread that holds the observer's ports died or panicked.
    #[error("{0}")]
    Observer(&'static str),
}

/// Refuses a non-loopback address unless `public`.
pub fn check_addr(addr: SocketAddr, public: bool) -> Result<(), WebError> {
    if addr.ip().is_loopback() || public { Ok(()) } else { Err(WebError::NotLoopback { addr }) }
}

/// What the page watches: one pipeline of a live run.
pub struct Live {
    pub run_id: RunId,
    pub pipeline: u32,
    /// Pipelines of the run: the clock buttons act on all of them, as `soda ctl` does.
    pub pipelines: u32,
    /// Only this slot, or every slot of the pipeline.
    pub slot: Option<u32>,
    /// The launcher's pid: once it is gone, the run is over.
    pub launcher: u32,
    pub out: PathBuf,
    pub spec: Option<RunSpec>,
    pub map: soda_sim::Map,
    /// The name of action label `a` of slot `slot` (`soda observe`'s names).
    pub name_action: Box<dyn Fn(u32, u16) -> String + Send + Sync>,
}

#[derive(Clone)]
struct App {
    frames: watch::Receiver<Arc<str>>,
    map: Arc<str>,
    info: Arc<str>,
    trails: Arc<Mutex<BTreeMap<u32, Trail>>>,
    episodes: PathBuf,
    run_id: RunId,
    pipelines: u32,
}

/// Serves `live` on `addr` until `quit` is set; `on_listen` is told the address it listens on.
/// Unless `public`, only requests to a loopback host name are answered ([`host`]).
pub fn serve(
    live: Live,
    addr: SocketAddr,
    public: bool,
    quit: &'static AtomicBool,
    on_listen: impl FnOnce(SocketAddr),
) -> Result<(), WebError> {
    let robots = robots_of(&live);
    let prototypes = prototypes_of(&live, &robots)?;
    let info = serde_json::json!({
        "run": live.run_id.to_string(),
        "pipeline": live.pipeline,
        "pipelines": live.pipelines,
        "out": live.out,
        "robots": robots,
    });
    let (tx, rx) = watch::channel::<Arc<str>>(Arc::from("{}"));
    let trails = Arc::new(Mutex::new(BTreeMap::new()));
    let app = App {
        frames: rx,
        map: Arc::from(serde_json::to_string(&MapView::of(&live.map)).expect("maps serialise")),
        info: Arc::from(info.to_string()),
        trails: trails.clone(),
        episodes: live.out.join(EPISODES_FILE),
        run_id: live.run_id,
        pipelines: live.pipelines,
    };
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build()?;
    let listener =
        rt.block_on(tokio::net::TcpListener::bind(addr)).map_err(|source| WebError::Bind { addr, source })?;
    // iceoryx2 ports stay on the thread that opened them.
    let (attached_tx, attached) = std::sync::mpsc::channel();
    let watcher = std::thread::spawn(move || {
        let observer = match PipelineObserver::attach(live.run_id, live.pipeline) {
            Ok(o) => {
                let _ = attached_tx.send(Ok(()));
                o
            }
            Err(e) => {
                let _ = attached_tx.send(Err(WebError::Ipc(e)));
                return Ok(());
            }
        };
        let r = watch_run(observer, live, prototypes, tx, trails, quit);
        if r.is_err() {
            // Stop serving a page that can no longer change, and say why.
            quit.store(true, Ordering::Relaxed);
        }
        r
    });
    attached.recv().map_err(|_| WebError::Observer("the observer thread died"))??;
    let at = listener.local_addr()?;
    let app = host::guarded(router(app), host::Hosts::new(public, at));
    on_listen(at);
    let served = rt.block_on(async move {
        use std::future::IntoFuture;
        let server = axum::serve(listener, app).with_graceful_shutdown(until(quit));
        // Event streams end once the watcher drops its channel; a browser that is stuck must
        // still not keep us from exiting.
        tokio::select! {
            r = server.into_future() => r,
            _ = async { until(quit).await; tokio::time::sleep(Duration::from_secs(2)).await } => Ok(()),
        }
    });
    let watched = watcher.join().map_err(|_| WebError::Observer("the observer thread panicked"))?;
    served?;
    watched
}

pub(crate) async fn until(quit: &'static AtomicBool) {
    while !quit.load(Ordering::Relaxed) {
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// `static/canvas.js`, what both pages draw with.
pub(crate) async fn canvas_js() -> impl axum::response::IntoResponse {
    ([(header::CONTENT_TYPE, "text/javascript")], include_str!("../static/canvas.js"))
}

fn router(app: App) -> Router {
    Router::new()
        .route("/", get(|| async { Html(include_str!("../static/index.html")) }))
        .route(
            "/app.js",
            get(|| async { ([(header::CONTENT_TYPE, "text/javascript")], include_str!("../static/app.js")) }),
        )
        .route("/canvas.js", get(canvas_js))
        .route("/api/map", get(|State(a): State<App>| async move { json(a.map.to_string()) }))
        .route("/api/info", get(|State(a): State<App>| async move { json(a.info.to_string()) }))
        .route("/api/trails", get(trails))
        .route("/api/curve", get(curve))
        .route("/api/events", get(events))
        .route("/api/ctl", post(ctl))
        .with_state(app)
}

fn json(body: String) -> Response {
    ([(header::CONTENT_TYPE, "application/json"), (header::CACHE_CONTROL, "no-store")], body).into_response()
}

async fn trails(State(a): State<App>) -> Response {
    let body = serde_json::to_string(&*a.trails.lock().expect("no panics under the lock")).expect("trails serialise");
    json(body)
}

async fn curve(State(a): State<App>) -> Response {
    let path = a.episodes.clone();
    let rows = tokio::task::spawn_blocking(move || soda_runner::results::read_rows::<EpisodeRecord>(&path)).await;
    match rows {
        Ok(Ok(rows)) => json(serde_json::to_string(&view::curves(&rows)).expect("curves serialise")),
        // No rows yet (or a torn file while it is written): an empty curve, asked again later.
        _ => json("[]".into()),
    }
}

async fn events(State(a): State<App>) -> Sse<impl Stream<Item = Result<Event, std::convert::Infallible>>> {
    use futures_util::StreamExt;
    let frames = tokio_stream::wrappers::WatchStream::new(a.frames);
    Sse::new(frames.map(|f| Ok(Event::default().data(&*f)))).keep_alive(KeepAlive::default())
}

/// A clock request from the page's buttons.
#[derive(Debug, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "op")]
pub enum CtlRequest {
    Pause,
    Resume,
    Step { n: u64 },
    Rtf { rtf: f32 },
}

impl CtlRequest {
    /// The clock request, or why the page's values are wrong.
    pub fn control(&self, run_id: RunId) -> Result<ClockControl, String> {
        Ok(match *self {
            Self::Pause => ClockControl::new(run_id.0, ClockOp::Pause, 0, 0.0),
            Self::Resume => ClockControl::new(run_id.0, ClockOp::Resume, 0, 0.0),
            Self::Step { n: 0 } => return Err("step N: N must be 1 or more".into()),
            Self::Step { n } => ClockControl::new(run_id.0, ClockOp::Step, n, 0.0),
            Self::Rtf { rtf } if !rtf.is_finite() || rtf < 0.0 => {
                return Err("rtf X: X must be 0 (headless) or positive".into());
            }
            Self::Rtf { rtf } => ClockControl::new(run_id.0, ClockOp::Rtf, 0, rtf),
        })
    }
}

async fn ctl(State(a): State<App>, Json(req): Json<CtlRequest>) -> Response {
    let c = match req.control(a.run_id) {
        Ok(c) => c,
        Err(e) => return (StatusCode::BAD_REQUEST, Json(serde_json::json!({ "error": e }))).into_response(),
    };
    let (run, pipelines) = (a.run_id, a.pipelines);
    match tokio::task::spawn_blocking(move || control::send(run, pipelines, c, Duration::from_secs(10))).await {
        Ok(Ok(())) => Json(serde_json::json!({ "ok": true })).into_response(),
        Ok(Err(e)) => {
            let error = soda_shared::error::one_line(&e);
            (StatusCode::CONFLICT, Json(serde_json::json!({ "error": error }))).into_response()
        }
        Err(e) => {
            (StatusCode::INTERNAL_SERVER_ERROR, Json(serde_json::json!({ "error": e.to_string() }))).into_response()
        }
    }
}

fn robots_of(live: &Live) -> Vec<RobotInfo> {
    let slots = live.spec.as_ref().and_then(|s| s.pipelines.get(live.pipeline as usize));
    let n = slots.map_or(live.slot.map_or(0, |s| s + 1), |v| v.len() as u32);
    (0..n)
        .filter(|k| live.slot.is_none_or(|s| s == *k))
        .map(|k| {
            let s = slots.and_then(|v| v.get(k as usize));
            RobotInfo {
                slot: k,
                trial: s.map(|s| s.trial),
                agent: s.map_or("?".into(), |s| agent_name(&s.agent)),
                perception: match s.map(|s| &s.perception) {
                    Some(PerceptionSpec::Serve { .. }) => "serve",
                    _ => "train",
                },
            }
        })
        .collect()
}

/// The spec's name of an agent: `nav_options`, `babble_primitive`, `tf_experiment`, ...
fn agent_name(a: &soda_runner::spec::AgentSpec) -> String {
    let v = serde_json::to_value(a).unwrap_or_default();
    match v {
        serde_json::Value::String(s) => s,
        serde_json::Value::Object(m) => m
            .iter()
            .next()
            .map(|(k, v)| match v.as_str() {
                Some(inner) => format!("{k}_{inner}"),
                None => k.clone(),
            })
            .unwrap_or_default(),
        _ => "?".into(),
    }
}

/// The frozen network of each serving slot (each file loaded once). A training slot's network
/// lives in the perception process and is not published, so its prototypes are not shown.
fn prototypes_of(live: &Live, robots: &[RobotInfo]) -> Result<BTreeMap<u32, Arc<Gng>>, WebError> {
    let mut files: BTreeMap<PathBuf, Arc<Gng>> = BTreeMap::new();
    let mut out = BTreeMap::new();
    let Some(slots) = live.spec.as_ref().and_then(|s| s.pipelines.get(live.pipeline as usize)) else {
        return Ok(out);
    };
    for r in robots {
        if let Some(PerceptionSpec::Serve { model }) = slots.get(r.slot as usize).map(|s| &s.perception) {
            let g = match files.get(model) {
                Some(g) => g.clone(),
                None => {
                    let g = Arc::new(
                        soda_perception::load_model(model)
                            .map_err(|e| WebError::Model { path: model.clone(), message: e.to_string() })?,
                    );
                    files.insert(model.clone(), g.clone());
                    g
                }
            };
            out.insert(r.slot, g);
        }
    }
    Ok(out)
}

/// The observer thread: looks every [`LOOK_EVERY`], publishes a frame per new tick, keeps the
/// trails. It detaches once the run is over, and returns when `quit` is set.
fn watch_run(
    mut obs: PipelineObserver,
    live: Live,
    prototypes: BTreeMap<u32, Arc<Gng>>,
    tx: watch::Sender<Arc<str>>,
    trails: Arc<Mutex<BTreeMap<u32, Trail>>>,
    quit: &'static AtomicBool,
) -> Result<(), WebError> {
    let mut seq = 0u64;
    let mut rate = Rate::default();
    // Per slot, the tick and action of the last command looked at.
    let mut last_command: BTreeMap<u32, (u64, u16)> = BTreeMap::new();
    let wanted = |slot: u32| live.slot.is_none_or(|s| s == slot);
    let mut ended = false;
    let mut last_clock = None;
    while !quit.load(Ordering::Relaxed) && !ended {
        let fresh = obs.look()?;
        ended = obs.stopped || !soda_pipeline::registry::pid_alive(live.launcher);
        let clock = obs.clock.map(|c| ClockView {
            mode: control::mode_name(c.mode),
            tick: c.tick,
            rtf: c.rtf,
            rate: rate.update(c.tick, Instant::now()),
        });
        let clock_changed = clock.as_ref().map(|c| (c.mode, c.tick, c.rtf, c.rate)) != last_clock;
        if !fresh && !clock_changed && !ended {
            // Paused, or slower than we look: nothing new to send.
            std::thread::sleep(LOOK_EVERY);
            continue;
        }
        last_clock = clock.as_ref().map(|c| (c.mode, c.tick, c.rtf, c.rate));
        seq += 1;
        let mut robots = Vec::new();
        {
            let mut trails = trails.lock().expect("no panics under the lock");
            for p in obs.poses.records.iter().filter(|p| wanted(p.slot)) {
                let k = p.slot as usize;
                let trail = trails.entry(p.slot).or_default();
                if fresh {
                    trail.push(p.episode, p.x, p.y);
                }
                if let Some(c) = obs.commands.records.get(k).filter(|c| c.slot == p.slot) {
                    let before = last_command.get(&p.slot).copied();
                    if before.is_none_or(|(t, _)| c.tick > t) {
                        if let Some(s) = view::start_of(c, before.map(|b| b.1), p, |a| (live.name_action)(p.slot, a)) {
                            trail.start(s);
                        }
                        last_command.insert(p.slot, (c.tick, c.action));
                    }
                }
                let scan = obs.scans.tick.zip(obs.scans.records.get(k));
                let features = obs.features.tick.zip(obs.features.records.get(k));
                let proto = prototypes.get(&p.slot).map(|g| {
                    let g = g.clone();
                    move |u: usize| (u < g.units()).then(|| g.prototype(u).to_vec())
                });
                let action = obs.commands.records.get(k).map(|c| (live.name_action)(p.slot, c.action));
                let proto_ref = proto.as_ref().map(|f| f as &dyn Fn(usize) -> Option<Vec<f32>>);
                robots.push(view::robot(p, scan, features, proto_ref, action));
            }
        }
        publish(&tx, &Frame { seq, clock, robots, ended });
        std::thread::sleep(LOOK_EVERY);
    }
    // Detach now: the page keeps the last frame until the server stops.
    drop(obs);
    while !quit.load(Ordering::Relaxed) {
        std::thread::sleep(Duration::from_millis(100));
    }
    Ok(())
}

fn publish(tx: &watch::Sender<Arc<str>>, f: &Frame) {
    let s = serde_json::to_string(f).expect("frames serialise");
    // No browser attached is fine: the value waits for the next one.
    tx.send_replace(Arc::from(s));
}

/// Ticks per second, over windows of at least half a second.
#[derive(Default)]
struct Rate {
    anchor: Option<(u64, Instant)>,
    rate: f64,
}

impl Rate {
    fn update(&mut self, tick: u64, now: Instant) -> f64 {
        match self.anchor {
            None => self.anchor = Some((tick, now)),
            Some((t0, i0)) if now.duration_since(i0) >= Duration::from_millis(500) => {
                let r = tick.saturating_sub(t0) as f64 / now.duration_since(i0).as_secs_f64();
                self.rate = r;
                self.anchor = Some((tick, now));
            }
            Some(_) => {}
        }
        self.rate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_loopback_unless_public() {
        let lo: SocketAddr = "127.0.0.1:8080".parse().unwrap();
        let any: SocketAddr = "0.0.0.0:8080".parse().unwrap();
        assert!(check_addr(lo, false).is_ok());
        assert!(check_addr("[::1]:80".parse().unwrap(), false).is_ok());
        let e = check_addr(any, false).unwrap_err().to_string();
        assert!(e.contains("--public") && e.contains("0.0.0.0:8080"), "{e}");
        assert!(check_addr(any, true).is_ok());
    }

    #[test]
    fn page_requests_become_clock_requests_and_bad_ones_say_why() {
        let r = |s: &str| serde_json::from_str::<CtlRequest>(s).unwrap().control(RunId(9));
        assert_eq!(r(r#"{"op":"step","n":5}"#).unwrap().arg, 5);
        assert_eq!(r(r#"{"op":"pause"}"#).unwrap().op(), Ok(ClockOp::Pause));
        assert_eq!(r(r#"{"op":"rtf","rtf":2.5}"#).unwrap().rtf, 2.5);
        assert_eq!(r(r#"{"op":"resume"}"#).unwrap().run_id, 9);
        assert!(r(r#"{"op":"step","n":0}"#).unwrap_err().contains("1 or more"));
        assert!(r(r#"{"op":"rtf","rtf":-1}"#).is_err());
        assert!(serde_json::from_str::<CtlRequest>(r#"{"op":"jump"}"#).is_err());
    }

    #[test]
    fn agents_are_named_as_the_spec_names_them() {
        use soda_runner::spec::AgentSpec;
        assert_eq!(agent_name(&AgentSpec::Nav(soda_shared::NavAgent::Options)), "nav_options");
        assert_eq!(agent_name(&AgentSpec::BabblePrimitive), "babble_primitive");
        let hc = AgentSpec::HcExperiment { feature: 1, learned: true, top_n: 3 };
        assert_eq!(agent_name(&hc), "hc_experiment");
    }

    #[test]
    fn the_rate_is_ticks_per_second_of_wall_time() {
        let mut r = Rate::default();
        let t0 = Instant::now();
        assert_eq!(r.update(100, t0), 0.0);
        assert_eq!(r.update(150, t0 + Duration::from_millis(100)), 0.0);
        assert_eq!(r.update(200, t0 + Duration::from_secs(1)), 100.0);
    }
}
