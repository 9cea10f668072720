//! `soda observe RUN`: attach to a live run ([`soda_pipeline::observer`]), watch one robot,
//! detach at any time.

use crate::registry;
use anyhow::{Context, Result, anyhow};
use soda_pipeline::ipc;
use soda_pipeline::observer::Observer;
use soda_shared::names::RunId;
use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run id (or a unique prefix), as `soda runs` lists it.
    pub run: String,
    #[arg(long, default_value_t = 0)]
    pub pipeline: u32,
    #[arg(long, default_value_t = 0)]
    pub slot: u32,
    /// Print a line per observed tick (the default).
    #[arg(long)]
    pub print: bool,
    /// Write a JSON line per observed tick to this file.
    #[arg(long)]
    pub jsonl: Option<PathBuf>,
    /// Draw the robot's route over the map into this SVG when detaching.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Detach after this many observed ticks.
    #[arg(long)]
    pub ticks: Option<u64>,
    /// Detach after this many seconds.
    #[arg(long)]
    pub seconds: Option<f64>,
    /// How often to look, milliseconds.
    #[arg(long, default_value_t = 10)]
    pub every_ms: u64,
}

pub fn run(a: Args) -> Result<()> {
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
    if a.slot >= slots {
        anyhow::bail!("pipeline {} has {slots} slots; --slot {} does not exist", a.pipeline, a.slot);
    }
    let quit = ipc::signals::install();
    let mut obs = Observer::attach(run_id, a.pipeline, a.slot)?;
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
                let act = o.action.map_or("-".to_string(), |a| a.to_string());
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
                serde_json::to_writer(&mut *w, &o)?;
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
    eprintln!("observed {seen} ticks of pipeline {} slot {}; detached", a.pipeline, a.slot);
    Ok(())
}

fn draw_route(map: &str, route: &[(f64, f64)], path: &std::path::Path) -> Result<()> {
    use plotters::prelude::*;
    let map = soda_sim::Map::open(map)?;
    let size = crate::draw::picture_size(&map, 800);
    let area = SVGBackend::new(path, size).into_drawing_area();
    area.fill(&WHITE).map_err(|e| anyhow!("{e:?}"))?;
    let frame = crate::draw::draw_map(&area, &map).map_err(|e| anyhow!("{e:?}"))?;
    crate::draw::draw_path(&area, &frame, route, RGBColor(200, 30, 30)).map_err(|e| anyhow!("{e:?}"))?;
    area.present().map_err(|e| anyhow!("{e:?}"))?;
    Ok(())
}
