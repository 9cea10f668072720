//! How far a live run has got: a small JSON file beside its registry entry
//! (`<registry>/<run>.progress`), rewritten by the launcher at most once a second, read by
//! `soda runs` for the episodes done, the elapsed time and an ETA.
//!
//! The launcher writes it from its supervising loop (which wakes every 10 ms or on an episode),
//! never from a worker, so no tick waits for it; it is written atomically (a temporary file,
//! then a rename), so a reader sees the old or the new state, never half of one. It lives in
//! the registry folder, not the run folder, so a run's results folder is the same with or
//! without it, and it goes when the registry entry goes. Writing it draws no random number and
//! reorders nothing: results do not depend on it.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// What `<run>.progress` holds. Every field has a default, so a reader never fails on a file
/// of an older or newer launcher.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Progress {
    /// Episode records received so far.
    pub episodes: u64,
    /// Episode records the run will have when complete (trials × episodes).
    pub expected: u64,
    /// Ticks the run will take, when known in advance: babbling walks are episodes of a fixed
    /// number of steps, so a babbling run's ETA comes from its clock's tick.
    pub ticks: Option<u64>,
    /// Unix milliseconds when the clocks started (every worker connected).
    pub running_since_ms: u64,
    /// Unix milliseconds of this write.
    pub updated_ms: u64,
}

/// The current time in Unix milliseconds.
pub fn now_ms() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_millis() as u64).unwrap_or(0)
}

/// The progress file of run `run_id` (16 hex digits) in the registry folder.
pub(crate) fn path_of(run_id: &str) -> PathBuf {
    crate::registry::dir().join(format!("{run_id}.progress"))
}

/// Reads run `run_id`'s progress; `None` if the launcher has not written it yet (or is older
/// than progress files) or it cannot be read.
pub fn read(run_id: &str) -> Option<Progress> {
    read_file(&path_of(run_id))
}

fn read_file(path: &Path) -> Option<Progress> {
    std::fs::read(path).ok().and_then(|b| serde_json::from_slice(&b).ok())
}

fn write_file(path: &Path, p: &Progress) -> std::io::Result<()> {
    let tmp = path.with_extension("progress.tmp");
    std::fs::write(&tmp, serde_json::to_vec(p).map_err(std::io::Error::other)?)?;
    std::fs::rename(tmp, path)
}

impl Progress {
    /// The time left, from the rate so far; `None` while nothing tells it yet.
    ///
    /// With `ticks` known and the clock's `tick` given, from ticks per second since the clocks
    /// started. Else from episodes per second: the rate up to the last write, less the time
    /// since then (never below 0). A complete run has 0 left.
    pub fn eta(&self, now_ms: u64, tick: Option<u64>) -> Option<Duration> {
        if let (Some(total), Some(t)) = (self.ticks, tick) {
            let running = now_ms.saturating_sub(self.running_since_ms);
            if t >= total {
                return Some(Duration::ZERO);
            }
            if t == 0 || running == 0 {
                return None;
            }
            let ms = (total - t) as f64 * running as f64 / t as f64;
            return Some(Duration::from_millis(ms.round() as u64));
        }
        if self.expected > 0 && self.episodes >= self.expected {
            return Some(Duration::ZERO);
        }
        let elapsed = self.updated_ms.saturating_sub(self.running_since_ms);
        if self.episodes == 0 || elapsed == 0 {
            return None;
        }
        let ms = (self.expected - self.episodes) as f64 * elapsed as f64 / self.episodes as f64;
        let since = now_ms.saturating_sub(self.updated_ms);
        Some(Duration::from_millis((ms.round() as u64).saturating_sub(since)))
    }
}

/// The launcher's writer: writes at once on [`ProgressWriter::start`], then on
/// [`ProgressWriter::update`] only when the count changed and a second has passed since the
/// last write. A write that fails is skipped (progress is for people; the run goes on).
#[derive(Debug)]
pub struct ProgressWriter {
    path: PathBuf,
    state: Progress,
    last_write: Instant,
    every: Duration,
}

impl ProgressWriter {
    /// Starts the progress of run `run_id` now (the clocks start): 0 of `expected` episodes.
    pub fn start(run_id: &str, expected: u64, ticks: Option<u64>) -> Self {
        Self::start_at(path_of(run_id), expected, ticks, Duration::from_secs(1))
    }

    fn start_at(path: PathBuf, expected: u64, ticks: Option<u64>, every: Duration) -> Self {
        let now = now_ms();
        let state = Progress { episodes: 0, expected, ticks, running_since_ms: now, updated_ms: now };
        let _ = write_file(&path, &state);
        Self { path, state, last_write: Instant::now(), every }
    }

    /// Notes that `episodes` records have been received; rewrites the file if it is due.
    pub fn update(&mut self, episodes: u64) {
        if episodes == self.state.episodes || self.last_write.elapsed() < self.every {
            return;
        }
        self.state.episodes = episodes;
        self.state.updated_ms = now_ms();
        self.last_write = Instant::now();
        let _ = write_file(&self.path, &self.state);
    }

    /// The state as last written.
    pub fn state(&self) -> &Progress {
        &self.state
    }
}

/// A duration as people read it: `42s`, `3m05s`, `2h07m`.
pub fn human(d: Duration) -> String {
    let s = d.as_secs();
    match s {
        0..60 => format!("{s}s"),
        60..3600 => format!("{}m{:02}s", s / 60, s % 60),
        _ => format!("{}h{:02}m", s / 3600, (s % 3600) / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eta_from_episodes_per_second_so_far() {
        // 10 of 40 episodes in 20 s: 30 more take 60 s; 5 s after the write, 55 s are left.
        let p = Progress { episodes: 10, expected: 40, ticks: None, running_since_ms: 1_000, updated_ms: 21_000 };
        assert_eq!(p.eta(21_000, None), Some(Duration::from_secs(60)));
        assert_eq!(p.eta(26_000, Some(5)), Some(Duration::from_secs(55)));
        assert_eq!(p.eta(500_000, None), Some(Duration::ZERO), "never below 0");
        assert_eq!(Progress { episodes: 0, ..p }.eta(21_000, None), None, "no rate before the first episode");
        assert_eq!(Progress { episodes: 40, ..p }.eta(21_000, None), Some(Duration::ZERO));
    }

    #[test]
    fn eta_from_ticks_when_the_run_length_is_known() {
        // 250 of 1000 ticks in 5 s: 750 more take 15 s.
        let p = Progress { episodes: 0, expected: 1, ticks: Some(1000), running_since_ms: 0, updated_ms: 0 };
        assert_eq!(p.eta(5_000, Some(250)), Some(Duration::from_secs(15)));
        assert_eq!(p.eta(5_000, Some(0)), None);
        assert_eq!(p.eta(5_000, Some(1000)), Some(Duration::ZERO));
        // Without the clock's tick, the episodes are all there is (none yet: no ETA).
        assert_eq!(p.eta(5_000, None), None);
    }

    #[test]
    fn the_writer_writes_at_start_then_at_most_once_per_period() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.progress");
        let mut w = ProgressWriter::start_at(path.clone(), 9, None, Duration::from_millis(300));
        assert_eq!(read_file(&path).unwrap().episodes, 0);
        assert_eq!(read_file(&path).unwrap().expected, 9);
        w.update(3);
        assert_eq!(read_file(&path).unwrap().episodes, 0, "too soon after the last write");
        std::thread::sleep(Duration::from_millis(320));
        w.update(3);
        let p = read_file(&path).unwrap();
        assert_eq!(p.episodes, 3);
        assert!(p.updated_ms >= p.running_since_ms + 300);
        assert_eq!(w.state(), &p);
        assert!(!dir.path().join("r.progress.tmp").exists(), "the temporary file is renamed");
    }

    #[test]
    fn a_file_of_another_version_still_reads() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.progress");
        std::fs::write(&path, r#"{"episodes": 4, "something_new": [1, 2]}"#).unwrap();
        assert_eq!(read_file(&path), Some(Progress { episodes: 4, ..Progress::default() }));
        std::fs::write(&path, "{\"episo").unwrap();
        assert_eq!(read_file(&path), None);
    }

    #[test]
    fn durations_read_as_people_read_them() {
        assert_eq!(human(Duration::from_secs(42)), "42s");
        assert_eq!(human(Duration::from_secs(185)), "3m05s");
        assert_eq!(human(Duration::from_secs(2 * 3600 + 7 * 60 + 59)), "2h07m");
    }
}
