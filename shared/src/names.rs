//! Service names and iceoryx2 domains, derived from one run id and pipeline index.
//!
//! Each pipeline lives in its own iceoryx2 domain (`config.global.prefix`), so P pipelines,
//! parallel runs and parallel tests never see each other's services or shared memory.
//! Service names also carry the run id, so a stale service of an earlier run with the same
//! prefix can never be mistaken for this run's.

use core::fmt;

/// Identifies one run of the launcher; printed as 16 hex digits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RunId(pub u64);

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:016x}", self.0)
    }
}

impl core::str::FromStr for RunId {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        u64::from_str_radix(s.trim(), 16)
            .map(RunId)
            .map_err(|_| format!("`{s}` is not a run id: expected up to 16 hex digits (see `soda runs`)"))
    }
}

/// Every prefix this project creates starts with this, so stale ones can be found and removed.
pub const PREFIX_ROOT: &str = "soda_";

/// The names of one pipeline's services.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PipelineNames {
    pub run_id: RunId,
    pub pipeline: u32,
}

impl PipelineNames {
    pub fn new(run_id: RunId, pipeline: u32) -> Self {
        Self { run_id, pipeline }
    }

    /// The iceoryx2 `config.global.prefix` of this pipeline's domain.
    ///
    /// iceoryx2 turns the prefix into file names; keep it short and filesystem-safe.
    pub fn domain_prefix(&self) -> String {
        format!("{PREFIX_ROOT}{}_{}_", self.run_id, self.pipeline)
    }

    fn service(&self, what: &str) -> String {
        format!("soda/{}/p{}/{what}", self.run_id, self.pipeline)
    }

    /// Scan frames, sim → perception.
    pub fn scan(&self) -> String {
        self.service("scan")
    }
    /// Feature frames, perception → agent.
    pub fn features(&self) -> String {
        self.service("features")
    }
    /// Motor commands, agent → sim.
    pub fn command(&self) -> String {
        self.service("command")
    }
    /// Ground-truth poses, sim → observers.
    pub fn pose(&self) -> String {
        self.service("pose")
    }
    /// Clock state, clock → everyone.
    pub fn clock(&self) -> String {
        self.service("clock")
    }
    /// Clock control requests, `soda ctl` → clock.
    pub fn clock_control(&self) -> String {
        self.service("clock-control")
    }
    /// Finished-episode records, agent → launcher.
    pub fn episodes(&self) -> String {
        self.service("episodes")
    }
    /// The event service paired with a data service, for wake-ups.
    pub fn event_of(data_service: &str) -> String {
        format!("{data_service}/event")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_differ_by_run_and_pipeline() {
        let a = PipelineNames::new(RunId(1), 0);
        let b = PipelineNames::new(RunId(1), 1);
        let c = PipelineNames::new(RunId(2), 0);
        assert_ne!(a.scan(), b.scan());
        assert_ne!(a.scan(), c.scan());
        assert_ne!(a.domain_prefix(), b.domain_prefix());
        assert_ne!(a.domain_prefix(), c.domain_prefix());
        assert!(a.domain_prefix().starts_with(PREFIX_ROOT));
        let all = [a.scan(), a.features(), a.command(), a.pose(), a.clock(), a.clock_control(), a.episodes()];
        for (i, x) in all.iter().enumerate() {
            for y in &all[i + 1..] {
                assert_ne!(x, y);
            }
        }
    }

    #[test]
    fn run_id_round_trips_through_text() {
        let id = RunId(0xdead_beef_0123_4567);
        assert_eq!(id.to_string().parse::<RunId>().unwrap(), id);
        assert!("xyz".parse::<RunId>().unwrap_err().contains("soda runs"));
    }
}
