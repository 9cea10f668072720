//! Timing analysis of a traced run: per process and stage, latency percentiles from the
//! Chrome trace JSON files a `--trace DIR` run writes, the time spent waiting, and each
//! stage's share of a tick.

use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A trace folder or file that cannot be read; says which and what to do.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    #[error("cannot read trace folder {dir}: {source}")]
    Folder { dir: PathBuf, source: std::io::Error },
    #[error("no trace files (*.json) in {dir}: run with --trace {dir}")]
    Empty { dir: PathBuf },
    /// Neither a whole JSON array nor one cut short by a crash.
    #[error("not a Chrome trace JSON array: {source}")]
    NotTrace { source: serde_json::Error },
}

/// Durations of one stage, microseconds.
#[derive(Debug, Default, Clone)]
pub struct Stage {
    pub durations: Vec<f64>,
}

impl Stage {
    pub fn total(&self) -> f64 {
        self.durations.iter().sum()
    }
    /// The `q`-quantile (nearest rank) of the durations.
    pub(crate) fn quantile(&self, q: f64) -> f64 {
        let mut v = self.durations.clone();
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            return 0.0;
        }
        let rank = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
        v[rank - 1]
    }
}

/// Parses a Chrome trace (an array of events; a file cut short by a crash is closed first)
/// into stages: span name, with the `on` argument of wait spans (`wait:command`).
pub fn parse(text: &str) -> Result<BTreeMap<String, Stage>, TraceError> {
    let events: Vec<Value> = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(_) => {
            let t = text.trim_end().trim_end_matches(',');
            serde_json::from_str(&format!("{t}]")).map_err(|source| TraceError::NotTrace { source })?
        }
    };
    let mut open: BTreeMap<u64, Vec<(String, f64)>> = BTreeMap::new();
    let mut stages: BTreeMap<String, Stage> = BTreeMap::new();
    for e in &events {
        let (Some(ph), Some(ts)) = (e["ph"].as_str(), e["ts"].as_f64()) else { continue };
        let tid = e["tid"].as_u64().unwrap_or(0);
        let mut name = e["name"].as_str().unwrap_or("?").to_string();
        if let Some(on) = e["args"]["on"].as_str() {
            // tracing records a &str field in Debug form, quoted.
            name = format!("{name}:{}", on.trim_matches('"'));
        }
        match ph {
            "B" => open.entry(tid).or_default().push((name, ts)),
            "E" => {
                if let Some((n, t0)) = open.entry(tid).or_default().pop() {
                    stages.entry(n).or_default().durations.push(ts - t0);
                }
            }
            "X" => {
                let dur = e["dur"].as_f64().unwrap_or(0.0);
                stages.entry(name).or_default().durations.push(dur);
            }
            _ => {}
        }
    }
    Ok(stages)
}

/// The report of one process as text.
pub fn report(process: &str, stages: &BTreeMap<String, Stage>) -> String {
    let tick_total = stages.get("tick").map(Stage::total).unwrap_or(0.0);
    let waiting: f64 = stages.iter().filter(|(n, _)| n.starts_with("wait")).map(|(_, s)| s.total()).sum();
    let mut out = format!(
        "{process}: {} ticks, {:.1} ms in ticks, {:.1} ms waiting ({:.0}% of tick time)\n",
        stages.get("tick").map_or(0, |s| s.durations.len()),
        tick_total / 1e3,
        waiting / 1e3,
        if tick_total > 0.0 { 100.0 * waiting / tick_total } else { 0.0 }
    );
    out += &format!(
        "  {:<18} {:>8} {:>9} {:>9} {:>9} {:>10} {:>7}\n",
        "stage", "count", "p50 µs", "p95 µs", "p99 µs", "total ms", "share"
    );
    for (name, s) in stages {
        let share = if tick_total > 0.0 && name != "tick" {
            format!("{:.1}%", 100.0 * s.total() / tick_total)
        } else {
            "".into()
        };
        out += &format!(
            "  {:<18} {:>8} {:>9.1} {:>9.1} {:>9.1} {:>10.1} {:>7}\n",
            name,
            s.durations.len(),
            s.quantile(0.5),
            s.quantile(0.95),
            s.quantile(0.99),
            s.total() / 1e3,
            share
        );
    }
    out
}

/// The trace files (`*.json`) of a `--trace DIR` run, in name order; none is an error.
pub fn trace_files(dir: &Path) -> Result<Vec<PathBuf>, TraceError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|source| TraceError::Folder { dir: dir.to_owned(), source })?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("json"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(TraceError::Empty { dir: dir.to_owned() });
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRACE: &str = r#"[
{"ph":"B","pid":1,"tid":1,"ts":0.0,"name":"tick"},
{"ph":"B","pid":1,"tid":1,"ts":1.0,"name":"wait","args":{"on":"\"scan\""}},
{"ph":"E","pid":1,"tid":1,"ts":7.0,"name":"wait"},
{"ph":"B","pid":1,"tid":1,"ts":7.0,"name":"process"},
{"ph":"E","pid":1,"tid":1,"ts":9.0,"name":"process"},
{"ph":"E","pid":1,"tid":1,"ts":10.0,"name":"tick"},
{"ph":"B","pid":1,"tid":1,"ts":10.0,"name":"tick"},
{"ph":"B","pid":1,"tid":1,"ts":10.0,"name":"wait","args":{"on":"scan"}},
"#;

    #[test]
    fn spans_pair_up_and_a_torn_file_is_read() {
        let s = parse(TRACE).unwrap();
        assert_eq!(s["tick"].durations, vec![10.0]);
        assert_eq!(s["wait:scan"].durations, vec![6.0]);
        assert_eq!(s["process"].durations, vec![2.0]);
        let r = report("p0-soda-perception", &s);
        assert!(r.contains("60% of tick time"), "{r}");
    }

    #[test]
    fn quantiles_are_nearest_rank() {
        let s = Stage { durations: (1..=100).map(f64::from).collect() };
        assert_eq!(s.quantile(0.5), 50.0);
        assert_eq!(s.quantile(0.95), 95.0);
        assert_eq!(s.quantile(0.99), 99.0);
    }
}
