//! `soda observe RUN --web [ADDR]`: the live page of one pipeline ([`soda_web`]).

use super::observe::{Labels, action_name};
use crate::registry::RunEntry;
use crate::spec::{RunSpec, SPEC_FILE};
use anyhow::{Result, anyhow};
use soda_pipeline::ipc;
use soda_shared::names::RunId;
use std::net::SocketAddr;

/// The address `--web` serves on when given none.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8080";

/// Parses `--web ADDR` (IP:PORT).
pub(crate) fn parse_addr(s: &str) -> Result<SocketAddr, String> {
    s.trim().parse().map_err(|_| {
        format!("`{s}` is not an address; use IP:PORT, e.g. {DEFAULT_ADDR} (port 0 lets the system choose)")
    })
}

/// Serves the page of `pipeline` (every slot, or only `slot`) until Ctrl-C; `addr` is checked
/// ([`soda_web::check_addr`]); unless `public`, only to a loopback host name.
pub fn serve(entry: &RunEntry, pipeline: u32, slot: Option<u32>, addr: SocketAddr, public: bool) -> Result<()> {
    let run_id: RunId = entry.run_id.parse().map_err(|e: String| anyhow!(e))?;
    let spec = RunSpec::load(&entry.out.join(SPEC_FILE)).ok();
    let labels: Vec<Labels> = spec
        .as_ref()
        .and_then(|s| s.pipelines.get(pipeline as usize))
        .map(|v| v.iter().map(|k| Labels::of(&k.agent)).collect())
        .unwrap_or_default();
    let live = soda_web::Live {
        run_id,
        pipeline,
        pipelines: entry.pipelines,
        slot,
        launcher: entry.pid,
        out: entry.out.clone(),
        spec,
        map: soda_sim::Map::open(&entry.map)?,
        name_action: Box::new(move |slot, a| {
            action_name(a, labels.get(slot as usize).copied().unwrap_or(Labels::Unknown))
        }),
    };
    let quit = ipc::signals::install();
    soda_web::serve(live, addr, public, quit, |at| {
        eprintln!("serving run {} pipeline {pipeline} at http://{at}/ (Ctrl-C to stop)", entry.run_id);
    })?;
    eprintln!("web observer stopped");
    Ok(())
}
