//! `soda ctl RUN pause|resume|step N|rtf X|stop` and `soda runs`.

use anyhow::{Result, anyhow, bail};
use soda_pipeline::control::{mode_name, send, state};
use soda_pipeline::registry;
use soda_shared::msg::{ClockControl, ClockOp};
use soda_shared::names::RunId;
use std::time::Duration;

#[derive(Debug, clap::Args)]
pub struct CtlArgs {
    /// The run id (or a unique prefix), as `soda runs` lists it.
    pub run: String,
    /// pause, resume, step N, rtf X (0: headless), stop.
    #[arg(num_args = 1..=2, required = true)]
    pub request: Vec<String>,
}

#[derive(Debug, clap::Args)]
pub struct RunsArgs {}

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

pub fn runs(_: RunsArgs) -> Result<()> {
    let all = registry::alive();
    if all.is_empty() {
        println!("no runs alive");
        return Ok(());
    }
    println!("{:<16}  {:>7}  {:>9}  {:>6}  {:<10}  {:>10}  out", "run", "pid", "pipelines", "slots", "mode", "tick");
    for e in all {
        let run_id: RunId = e.run_id.parse().map_err(|e: String| anyhow!(e))?;
        let (mode, tick) = match state(run_id, 0, Duration::from_millis(200)) {
            Ok(s) => (mode_name(s.mode), s.tick.to_string()),
            Err(_) => ("starting", "-".into()),
        };
        let slots: u32 = e.slots.iter().sum();
        println!(
            "{:<16}  {:>7}  {:>9}  {:>6}  {:<10}  {:>10}  {}",
            e.run_id,
            e.pid,
            e.pipelines,
            slots,
            mode,
            tick,
            e.out.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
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
