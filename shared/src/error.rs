//! Errors every crate can meet: a bad config file, a broken lockstep.

use std::path::PathBuf;

/// A config file that cannot be used. Each variant names the file and says how to fix it.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read config {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("cannot write config {path}: {source}")]
    Write { path: PathBuf, source: std::io::Error },
    /// TOML syntax, an unknown key or a wrongly typed value; `message` names the key and line.
    #[error("config {path}: {message}")]
    Parse { path: PathBuf, message: String },
    /// A value of the right type that makes no sense (a negative rate, an empty window…).
    #[error("config {path}: field `{field}` {problem}; fix: {fix}")]
    Invalid { path: PathBuf, field: String, problem: String, fix: String },
}

/// An error and its causes as one line, each cause after a colon and only once: several errors
/// already carry their cause in their message (`cannot read X: No such file…`) and also return
/// it as their `source`. What `soda` prints after `error: `, and the Python package's message.
pub fn one_line(e: &(dyn std::error::Error + 'static)) -> String {
    let mut msg = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !msg.contains(&text) {
            msg.push_str(": ");
            msg.push_str(&text);
        }
        cause = c.source();
    }
    msg
}

/// A violation of the lockstep invariants (`ARCHITECTURE.md`, "The tick"). Always a hard error.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LockstepError {
    #[error("{stage}: expected tick {expected}, got tick {got}: a tick was {kind}")]
    Tick { stage: &'static str, expected: u64, got: u64, kind: &'static str },
    #[error(
        "{stage}: message of run {got:016x} on a service of run {expected:016x}: a stale or foreign process is publishing"
    )]
    ForeignRun { stage: &'static str, expected: u64, got: u64 },
    #[error("{stage}: batch of {got} slots, expected {expected}: the processes disagree on --slots")]
    Slots { stage: &'static str, expected: u32, got: u32 },
    #[error("{stage}: record {index} of the batch is for slot {got}: records must be in slot order")]
    SlotOrder { stage: &'static str, index: u32, got: u32 },
}

impl LockstepError {
    /// Checks that `got` is the tick `expected` that comes next.
    pub fn check_tick(stage: &'static str, expected: u64, got: u64) -> Result<(), Self> {
        use core::cmp::Ordering::*;
        match got.cmp(&expected) {
            Equal => Ok(()),
            Less => Err(Self::Tick { stage, expected, got, kind: "duplicated or replayed" }),
            Greater => Err(Self::Tick { stage, expected, got, kind: "skipped (missing)" }),
        }
    }

    /// Checks that a message belongs to this run.
    pub fn check_run(stage: &'static str, expected: u64, got: u64) -> Result<(), Self> {
        if expected == got { Ok(()) } else { Err(Self::ForeignRun { stage, expected, got }) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_checks_name_the_fault() {
        assert!(LockstepError::check_tick("agent", 5, 5).is_ok());
        let dup = LockstepError::check_tick("agent", 5, 4).unwrap_err().to_string();
        assert!(dup.contains("duplicated"), "{dup}");
        let gap = LockstepError::check_tick("agent", 5, 7).unwrap_err().to_string();
        assert!(gap.contains("missing"), "{gap}");
        assert!(LockstepError::check_run("sim", 1, 2).unwrap_err().to_string().contains("foreign"));
    }
}
