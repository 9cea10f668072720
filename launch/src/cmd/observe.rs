//! `soda observe RUN`: attach to a live run ([`soda_pipeline::observer`]), watch one robot,
//! detach at any time.

use super::args::{at_least_one_u64, positive_f64, run_id_prefix};
use super::output::{one_line, picture_format, write_whole};
use crate::registry;
use crate::spec::{AgentSpec, RunSpec, SPEC_FILE};
use anyhow::{Context, Result, anyhow};
use soda_agent::actions::A0_NAMES;
use soda_pipeline::ipc;
use soda_pipeline::observer::{Observation, Observer};
use soda_shared::NavAgent;
use soda_shared::msg::MAX_UNITS;
use soda_shared::names::RunId;
use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run id (or a unique prefix of it, 1 to 16 hex digits), as `soda runs` lists it.
    #[arg(value_parser = run_id_prefix)]
    pub run: String,
    /// The pipeline to watch (0-based, as `soda runs` counts them).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    pub pipeline: u32,
    /// The robot (slot) of that pipeline to watch (0-based; default 0, or with --web every slot).
    #[arg(long, allow_negative_numbers = true)]
    pub slot: Option<u32>,
    /// Print a line per observed tick (the default). Actions are named: a primitive action
    /// (forward, backward, left, right), TF(i=…, j=…) for the TF option on progress action i from
    /// prototype j (j=none: no unit wins), macro(i=…, j=…), HC(j=…).
    #[arg(long)]
    pub print: bool,
    /// Write a JSON line per observed tick to this file: `action` is the agent's number, and
    /// `action_name` its name as --print shows it.
    #[arg(long)]
    pub jsonl: Option<PathBuf>,
    /// Draw the robot's route over the map into this SVG when detaching (its name must end in .svg).
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Detach after this many observed ticks (1 or more).
    #[arg(long, value_parser = at_least_one_u64, allow_negative_numbers = true)]
    pub ticks: Option<u64>,
    /// Detach after this many seconds (greater than 0).
    #[arg(long, value_parser = positive_f64, allow_negative_numbers = true)]
    pub seconds: Option<f64>,
    /// Serve a live page of the pipeline at this address instead (default 127.0.0.1:8080): the map,
    /// every robot with its laser, the scan and winning prototype, action starts, the learning
    /// curve and clock buttons. Open it in a browser; Ctrl-C stops serving.
    #[arg(long, num_args = 0..=1, default_missing_value = super::web::DEFAULT_ADDR, value_parser = super::web::parse_addr, value_name = "ADDR")]
    pub web: Option<std::net::SocketAddr>,
    /// Let --web listen on an address other than loopback, and answer any Host name (anyone who
    /// reaches it can pause the run).
    #[arg(long, requires = "web")]
    pub public: bool,
    /// How often to look, milliseconds (1 to 60000).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=60_000), allow_negative_numbers = true)]
    pub every_ms: u64,
}

/// What a slot's action labels (`MotorCommand::action`) mean: it depends on its agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Labels {
    /// The index in A⁰ (navigation over primitives, the primitive babbling walk).
    Primitive,
    /// `i + 4·j`: the TF option (alone, or the A¹ option that starts with it) on progress action
    /// `A⁰[i]` from prototype `j` (`soda_agent::option_label`; `j` = `MAX_UNITS` for no unit).
    Tf,
    /// `i + 4·j`, the hard-coded macro pair on `A⁰[i]` from prototype `j`.
    Macro,
    /// The babbling walk over TF options: a TF label while a unit wins, an A⁰ index otherwise;
    /// below 4 the two cannot be told apart.
    TfOrPrimitive,
    /// The feature (unit) whose HC option runs (the HC experiment).
    Hc,
    /// The agent is not known (no readable spec): every reading is given.
    Unknown,
}

impl Labels {
    pub fn of(agent: &AgentSpec) -> Self {
        match agent {
            AgentSpec::Nav(NavAgent::Primitive) | AgentSpec::BabblePrimitive => Self::Primitive,
            AgentSpec::Nav(NavAgent::Options) | AgentSpec::TfExperiment { .. } => Self::Tf,
            AgentSpec::Nav(NavAgent::Macros) => Self::Macro,
            AgentSpec::BabbleOptions => Self::TfOrPrimitive,
            AgentSpec::HcExperiment { .. } => Self::Hc,
        }
    }

    /// The agent of `pipeline`/`slot` in the run folder's spec, if it can be read.
    fn from_run(out: &std::path::Path, pipeline: u32, slot: u32) -> Self {
        RunSpec::load(&out.join(SPEC_FILE))
            .ok()
            .and_then(|s| s.pipelines.get(pipeline as usize)?.get(slot as usize).map(|k| Self::of(&k.agent)))
            .unwrap_or(Self::Unknown)
    }
}

/// The name of action label `a` under `labels`: `forward`, `TF(i=left, j=12)`, `HC(j=3)`, ...
pub fn action_name(a: u16, labels: Labels) -> String {
    let primitive = |a: u16| A0_NAMES.get(a as usize).map(|n| n.to_string());
    let pair = |what: &str| {
        let (i, j) = (a as usize % A0_NAMES.len(), a as usize / A0_NAMES.len());
        let j = match j {
            j if j == MAX_UNITS => "none".to_owned(),
            j if j > MAX_UNITS => return None,
            j => j.to_string(),
        };
        Some(format!("{what}(i={}, j={j})", A0_NAMES[i]))
    };
    let name = match labels {
        Labels::Primitive => primitive(a),
        Labels::Tf => pair("TF"),
        Labels::Macro => pair("macro"),
        Labels::Hc => (a as usize <= MAX_UNITS).then(|| format!("HC(j={a})")),
        Labels::TfOrPrimitive => match (primitive(a), pair("TF")) {
            (Some(p), Some(t)) => Some(format!("{p}|{t}")),
            (p, t) => p.or(t),
        },
        Labels::Unknown => {
            let all: Vec<String> =
                [primitive(a), pair("TF"), Some(format!("HC(j={a})"))].into_iter().flatten().collect();
            Some(all.join("|"))
        }
    };
    name.unwrap_or_else(|| format!("{a} (not a label of this agent)"))
}

/// One JSON line: the observation as the observer gives it, and the action's name.
#[derive(serde::Serialize)]
struct Line<'a> {
    #[serde(flatten)]
    observation: &'a Observation,
    action_name: Option<String>,
}

pub fn run(a: Args) -> Result<()> {
    observe(a).map_err(one_line)
}

fn observe(a: Args) -> Result<()> {
    if let Some(addr) = a.web {
        soda_web::check_addr(addr, a.public)?;
        if a.print || a.jsonl.is_some() || a.svg.is_some() || a.ticks.is_some() || a.seconds.is_some() {
            anyhow::bail!("--web serves a page until Ctrl-C; fix: drop --print, --jsonl, --svg, --ticks and --seconds");
        }
    }
    if let Some(svg) = &a.svg {
        picture_format(svg, &["svg"], "--svg")?;
    }
    if let Some(p) = a.jsonl.as_ref().filter(|p| p.is_dir()) {
        anyhow::bail!("--jsonl {}: a folder; fix: name the file to write", p.display());
    }
    let entry = registry::find(&a.run).map_err(|e| anyhow!(e))?;
    let run_id: RunId = entry.run_id.parse().map_err(|e: String| anyhow!(e))?;
    if a.pipeline >= entry.pipelines {
        anyhow::bail!(
            "run {} has {} pipelines; --pipeline {} does not exist",
            entry.run_id,
            entry.pipelines,
            a.pipeline
        );
    }
    let slots = entry.slots.get(a.pipeline as usize).copied().unwrap_or(0);
    if let Some(s) = a.slot.filter(|&s| s >= slots) {
        anyhow::bail!("pipeline {} has {slots} slots; --slot {s} does not exist", a.pipeline);
    }
    if let Some(addr) = a.web {
        return super::web::serve(&entry, a.pipeline, a.slot, addr, a.public);
    }
    let slot = a.slot.unwrap_or(0);
    let labels = Labels::from_run(&entry.out, a.pipeline, slot);
    let quit = ipc::signals::install();
    let mut obs = Observer::attach(run_id, a.pipeline, slot)?;
    let mut jsonl = match &a.jsonl {
        Some(p) => Some(std::io::BufWriter::new(
            std::fs::File::create(p).with_context(|| format!("cannot create {}", p.display()))?,
        )),
        None => None,
    };
    let print = a.print || (a.jsonl.is_none() && a.svg.is_none());
    let mut route: Vec<(f64, f64)> = Vec::new();
    let mut seen = 0u64;
    let t0 = Instant::now();
    while !quit.load(std::sync::atomic::Ordering::Relaxed) && !obs.stopped && registry::pid_alive(entry.pid) {
        if let Some(o) = obs.look()? {
            seen += 1;
            if print {
                let act = o.action.map_or("-".to_string(), |a| action_name(a, labels));
                println!(
                    "tick {:>8}  episode {:>5}  x {:>7.3}  y {:>7.3}  θ {:>6.3}  action {act}{}{}",
                    o.tick,
                    o.episode,
                    o.x,
                    o.y,
                    o.theta,
                    if o.stall { "  stall" } else { "" },
                    if o.in_goal { "  goal" } else { "" }
                );
            }
            if let Some(w) = jsonl.as_mut() {
                let line = Line { observation: &o, action_name: o.action.map(|a| action_name(a, labels)) };
                serde_json::to_writer(&mut *w, &line)?;
                w.write_all(b"\n")?;
            }
            route.push((o.x, o.y));
            if a.ticks.is_some_and(|n| seen >= n) {
                break;
            }
        }
        if a.seconds.is_some_and(|s| t0.elapsed().as_secs_f64() >= s) {
            break;
        }
        std::thread::sleep(Duration::from_millis(a.every_ms));
    }
    if let Some(mut w) = jsonl {
        w.flush()?;
    }
    if let Some(svg) = &a.svg {
        draw_route(&entry.map, &route, svg)?;
    }
    eprintln!("observed {seen} ticks of pipeline {} slot {slot}; detached", a.pipeline);
    Ok(())
}

fn draw_route(map: &str, route: &[(f64, f64)], path: &std::path::Path) -> Result<()> {
    use plotters::prelude::*;
    let map = soda_sim::Map::open(map)?;
    let size = crate::draw::picture_size(&map, 800);
    let fail = |e: String| anyhow!("--svg {}: cannot draw: {e}", path.display());
    write_whole(path, |tmp| {
        let area = SVGBackend::new(tmp, size).into_drawing_area();
        area.fill(&WHITE).map_err(|e| fail(format!("{e:?}")))?;
        let frame = crate::draw::draw_map(&area, &map).map_err(|e| fail(format!("{e:?}")))?;
        crate::draw::draw_path(&area, &frame, route, RGBColor(200, 30, 30)).map_err(|e| fail(format!("{e:?}")))?;
        area.present().map_err(|e| fail(format!("{e:?}")))?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use soda_agent::option_label;
    use soda_shared::msg::NO_UNIT;

    #[test]
    fn actions_are_named_by_what_the_agent_labels() {
        // A⁰ in its order: forward, backward, left, right.
        let names: Vec<String> = (0..4).map(|a| action_name(a, Labels::Primitive)).collect();
        assert_eq!(names, ["forward", "backward", "left", "right"]);
        assert_eq!(action_name(option_label(2, 12), Labels::Tf), "TF(i=left, j=12)");
        assert_eq!(action_name(option_label(0, NO_UNIT), Labels::Tf), "TF(i=forward, j=none)");
        assert_eq!(action_name(option_label(3, 0), Labels::Macro), "macro(i=right, j=0)");
        assert_eq!(action_name(7, Labels::Hc), "HC(j=7)");
        assert_eq!(action_name(1, Labels::TfOrPrimitive), "backward|TF(i=backward, j=0)");
        assert_eq!(action_name(option_label(1, 9), Labels::TfOrPrimitive), "TF(i=backward, j=9)");
        assert_eq!(action_name(5, Labels::Unknown), "TF(i=backward, j=1)|HC(j=5)");
        assert_eq!(action_name(9, Labels::Primitive), "9 (not a label of this agent)");
        assert_eq!(action_name(u16::MAX, Labels::Tf), "65535 (not a label of this agent)");
        assert_eq!(Labels::of(&AgentSpec::Nav(NavAgent::Options)), Labels::Tf);
        assert_eq!(Labels::of(&AgentSpec::BabblePrimitive), Labels::Primitive);
    }

    #[test]
    fn json_lines_keep_the_number_and_add_the_name() {
        let o = Observation {
            tick: 3,
            episode: 0,
            x: 1.0,
            y: 5.0,
            theta: 0.0,
            stall: false,
            in_goal: false,
            action: Some(option_label(0, 4)),
            new_decision: Some(true),
        };
        let line = Line { observation: &o, action_name: o.action.map(|a| action_name(a, Labels::Tf)) };
        let v: serde_json::Value = serde_json::from_str(&serde_json::to_string(&line).unwrap()).unwrap();
        assert_eq!(v["action"], 16);
        assert_eq!(v["action_name"], "TF(i=forward, j=4)");
        assert_eq!(v["tick"], 3);
    }
}
