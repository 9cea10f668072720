//! `soda ctl RUN pause|resume|step N|rtf X|stop` and `soda runs`: the live runs, what each is,
//! how long it has run, its episodes so far and an ETA.

use anyhow::{Result, anyhow, bail};
use soda_pipeline::control::{mode_name, send, state};
use soda_pipeline::progress::{self, human};
use soda_pipeline::registry;
use soda_shared::msg::{ClockControl, ClockOp, ClockState};
use soda_shared::names::RunId;
use std::time::Duration;

#[derive(Debug, clap::Args)]
pub struct CtlArgs {
    /// The run id (or a unique prefix of it, 1 to 16 hex digits), as `soda runs` lists it.
    #[arg(value_parser = super::args::run_id_prefix)]
    pub run: String,
    /// pause, resume, step N, rtf X (0: headless), stop.
    #[arg(num_args = 1..=2, required = true)]
    pub request: Vec<String>,
}

#[derive(Debug, clap::Args)]
pub struct RunsArgs {
    /// Only the runs whose id starts with this, 1 to 16 hex digits (the others are not looked at).
    #[arg(value_parser = super::args::run_id_prefix)]
    pub run: Option<String>,
    /// One JSON object per run (one array), for scripts.
    #[arg(long)]
    pub json: bool,
}

fn parse_request(run_id: u64, req: &[String]) -> Result<ClockControl> {
    let arg = |what: &str| req.get(1).ok_or_else(|| anyhow!("`{}` needs {what}", req[0]));
    Ok(match req[0].as_str() {
        "pause" => ClockControl::new(run_id, ClockOp::Pause, 0, 0.0),
        "resume" => ClockControl::new(run_id, ClockOp::Resume, 0, 0.0),
        "stop" => ClockControl::new(run_id, ClockOp::Stop, 0, 0.0),
        "step" => {
            let n: u64 =
                arg("a number of ticks")?.parse().map_err(|_| anyhow!("step N: N must be a whole number of ticks"))?;
            ClockControl::new(run_id, ClockOp::Step, n, 0.0)
        }
        "rtf" => {
            let x: f32 =
                arg("a real-time factor")?.parse().map_err(|_| anyhow!("rtf X: X must be a number (0 = headless)"))?;
            if !x.is_finite() || x < 0.0 {
                bail!("rtf X: X must be 0 (headless) or positive");
            }
            ClockControl::new(run_id, ClockOp::Rtf, 0, x)
        }
        other => bail!("unknown request `{other}`: use pause, resume, step N, rtf X or stop"),
    })
}

pub fn ctl(a: CtlArgs) -> Result<()> {
    let entry = registry::find(&a.run).map_err(|e| anyhow!(e))?;
    let run_id: RunId = entry.run_id.parse().map_err(|e: String| anyhow!(e))?;
    let c = parse_request(run_id.0, &a.request)?;
    send(run_id, entry.pipelines, c, Duration::from_secs(10))?;
    Ok(())
}

/// One live run as `soda runs` shows it.
#[derive(Debug, serde::Serialize)]
struct RunRow {
    run: String,
    pid: u32,
    /// `<experiment>/<stage>` or the command; `-` for a launcher older than labels.
    what: String,
    pipelines: u32,
    slots: u32,
    mode: &'static str,
    tick: Option<u64>,
    elapsed_s: u64,
    episodes: Option<u64>,
    expected: Option<u64>,
    eta_s: Option<u64>,
    out: std::path::PathBuf,
}

fn row(e: registry::RunEntry, now_ms: u64) -> Result<RunRow> {
    let run_id: RunId = e.run_id.parse().map_err(|e: String| anyhow!(e))?;
    let clocks: Vec<ClockState> =
        (0..e.pipelines).filter_map(|k| state(run_id, k, Duration::from_millis(200)).ok()).collect();
    let p = progress::read(&e.run_id);
    let (mode, tick) = mode_and_tick(&clocks, p.is_some_and(|p| p.episodes > 0));
    // A paused run makes no progress: no ETA from a rate it does not have now.
    let eta = match (p, mode) {
        (Some(p), "headless" | "paced") => p.eta(now_ms, tick),
        _ => None,
    };
    Ok(RunRow {
        what: if e.label.is_empty() { "-".into() } else { e.label.clone() },
        pid: e.pid,
        pipelines: e.pipelines,
        slots: e.slots.iter().sum(),
        mode,
        tick,
        elapsed_s: (now_ms / 1000).saturating_sub(e.started),
        episodes: p.map(|p| p.episodes),
        expected: p.map(|p| p.expected),
        eta_s: eta.map(|d| d.as_secs()),
        out: e.out,
        run: e.run_id,
    })
}

/// What a run is doing, from the clocks of its pipelines that answered: the mode they share
/// (a request goes to every pipeline) and the furthest tick. A pipeline whose trials are all
/// done has no clock, so the others speak for the run; with none left, a run that has
/// recorded episodes is finishing (writing its figures, or between stages), else starting.
fn mode_and_tick(clocks: &[ClockState], any_episodes: bool) -> (&'static str, Option<u64>) {
    match clocks.iter().max_by_key(|s| s.tick) {
        Some(s) => (mode_name(s.mode), Some(s.tick)),
        None if any_episodes => ("finishing", None),
        None => ("starting", None),
    }
}

pub fn runs(a: RunsArgs) -> Result<()> {
    let now_ms = progress::now_ms();
    let wanted = |e: &registry::RunEntry| a.run.as_deref().is_none_or(|r| e.run_id.starts_with(r.trim()));
    let rows: Vec<RunRow> =
        registry::alive().into_iter().filter(wanted).map(|e| row(e, now_ms)).collect::<Result<_>>()?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    if rows.is_empty() {
        match &a.run {
            Some(r) => println!("no live run `{r}`"),
            None => println!("no runs alive"),
        }
        return Ok(());
    }
    let what_w = rows.iter().map(|r| r.what.len()).max().unwrap_or(0).max(4);
    println!(
        "{:<16}  {:>7}  {:<what_w$}  {:>9}  {:>5}  {:<8}  {:>9}  {:>8}  {:>13}  {:>7}  out",
        "run", "pid", "what", "pipelines", "slots", "mode", "tick", "elapsed", "episodes", "eta"
    );
    let or_dash = |v: Option<String>| v.unwrap_or_else(|| "-".into());
    for r in rows {
        println!(
            "{:<16}  {:>7}  {:<what_w$}  {:>9}  {:>5}  {:<8}  {:>9}  {:>8}  {:>13}  {:>7}  {}",
            r.run,
            r.pid,
            r.what,
            r.pipelines,
            r.slots,
            r.mode,
            or_dash(r.tick.map(|t| t.to_string())),
            human(Duration::from_secs(r.elapsed_s)),
            or_dash(r.episodes.zip(r.expected).map(|(d, t)| format!("{d}/{t}"))),
            or_dash(r.eta_s.map(|s| human(Duration::from_secs(s)))),
            r.out.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use soda_shared::msg::ClockMode;

    fn req(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn the_furthest_live_pipeline_speaks_for_the_run() {
        let clock = |mode: ClockMode, tick| ClockState { mode: mode as u8, tick, ..Default::default() };
        // Pipeline 0 is done (no clock), 1 and 2 still run.
        let live = [clock(ClockMode::Headless, 900), clock(ClockMode::Headless, 1200)];
        assert_eq!(mode_and_tick(&live, true), ("headless", Some(1200)));
        assert_eq!(mode_and_tick(&[clock(ClockMode::Paused, 7)], false), ("paused", Some(7)));
        assert_eq!(mode_and_tick(&[], true), ("finishing", None), "every pipeline done, episodes recorded");
        assert_eq!(mode_and_tick(&[], false), ("starting", None));
    }

    #[test]
    fn requests_parse_and_bad_ones_say_why() {
        assert_eq!(parse_request(1, &req("step 5")).unwrap().arg, 5);
        assert_eq!(parse_request(1, &req("step 5")).unwrap().op(), Ok(ClockOp::Step));
        assert_eq!(parse_request(1, &req("rtf 2.5")).unwrap().rtf, 2.5);
        assert_eq!(parse_request(1, &req("pause")).unwrap().op(), Ok(ClockOp::Pause));
        assert!(parse_request(1, &req("step")).unwrap_err().to_string().contains("needs"));
        assert!(parse_request(1, &req("rtf -1")).is_err());
        assert!(parse_request(1, &req("jump")).unwrap_err().to_string().contains("unknown request"));
    }
}
