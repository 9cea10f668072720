//! `--set PATH=VALUE` on an experiment: [`soda_shared::config::set`] over [`RunConfig`], with
//! what is particular to experiments.
//!
//! `PATH` is a dotted path into [`RunConfig`] exactly as `manifest.json` shows it under
//! `config` (`agent.hc.max_steps`, `gng.max_units`, `protocol.episodes`, `sim.forward_speed`).
//! The fields that have flags of their own (`seed`, `map`, …) are refused naming the flag. The
//! changed configuration is checked as a whole (the configs' own validation and the protocol's
//! counts), so a wrong path, type or value is refused before anything runs.
//!
//! The overrides apply after the scale has filled the configuration in (`RunConfig::new`), so
//! every field set here is the one the run uses. The protocol's old `hc_max_steps`,
//! `max_units` and `timeout_override` are gone: `--set` refuses them and names the field that
//! does the job (`agent.hc.max_steps`, `gng.max_units`, `agent.nav.timeout`).

use super::{ExperimentError, Kind, RunConfig};
use soda_shared::config::set::{self, SetError};
use soda_shared::config::{Invalid, Validate};

/// Fields that have their own flags.
const FLAGS: [(&str, &str); 7] = [
    ("experiment", "the first argument"),
    ("scale", "--scale"),
    ("seed", "--seed"),
    ("map", "--map"),
    ("start", "--start"),
    ("goals", "--goal"),
    ("variants", "--variant"),
];

/// `config` with every `PATH=VALUE` of `sets` applied, in order ([`soda_shared::config::set`]),
/// then checked as a whole.
pub fn apply(config: RunConfig, sets: &[String]) -> Result<RunConfig, ExperimentError> {
    if sets.is_empty() {
        return Ok(config);
    }
    let changed = set::apply_with(&config, sets, refuse)?;
    changed.validate().map_err(SetError::Invalid)?;
    Ok(changed)
}

/// Refuses the fields that have flags, and the protocol's old fields, naming what to use.
fn refuse(path: &str, value: &str) -> Result<(), SetError> {
    let refused = |problem: String, fix: String| Err(SetError::Refused { path: path.to_owned(), problem, fix });
    if let Some((_, flag)) = FLAGS.iter().find(|(f, _)| path == *f || path.starts_with(&format!("{f}."))) {
        return refused("not a config field to override".into(), format!("use {flag}"));
    }
    if let Some((_, instead)) = super::protocol::MOVED.iter().find(|(old, _)| *old == path) {
        return refused(
            "the protocol has no such field any more (it was read before --set applied, so it did nothing)".into(),
            format!("set `{instead}` instead, e.g. --set {instead}={value}"),
        );
    }
    Ok(())
}

/// The meaning checks of the configs, and the protocol's counts.
impl Validate for RunConfig {
    fn validate(&self) -> Result<(), Invalid> {
        self.sim.validate().map_err(|i| i.under("sim"))?;
        self.agent.validate().map_err(|i| i.under("agent"))?;
        self.gng.validate().map_err(|i| i.under("gng"))?;
        let p = &self.protocol;
        let nav = matches!(self.experiment, Kind::Tmaze | Kind::Aces);
        for (f, n, needed) in [
            ("networks", u64::from(p.networks), true),
            ("episodes", u64::from(p.episodes), true),
            ("trials", u64::from(p.trials), nav),
            ("babble_steps", p.babble_steps, true),
            ("curve_window", p.curve_window as u64, nav),
        ] {
            if needed && n == 0 {
                return Err(Invalid::new(format!("protocol.{f}"), "is 0", "use at least 1"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::Scale;

    fn quick() -> RunConfig {
        RunConfig::new(Kind::Tmaze, Scale::Quick, 1)
    }
    fn set(v: &[&str]) -> Result<RunConfig, String> {
        apply(quick(), &v.iter().map(|s| s.to_string()).collect::<Vec<_>>()).map_err(|e| e.to_string())
    }

    #[test]
    fn sets_numbers_options_and_nested_fields() {
        let c = set(&["agent.hc.max_steps=80", "gng.max_units=20", "protocol.episodes=12", "sim.forward_speed=0.3"])
            .unwrap();
        assert_eq!(c.agent.hc.max_steps, Some(80));
        assert_eq!((c.gng.max_units, c.protocol.episodes, c.sim.forward_speed), (20, 12, 0.3));
        assert_eq!(set(&["agent.hc.max_steps=none"]).unwrap().agent.hc.max_steps, None, "none clears an option");
        assert_eq!(
            set(&["agent.nav.sarsa.trace_decay=per_step"]).unwrap().agent.nav.sarsa.trace_decay,
            soda_shared::config::TraceDecay::PerStep
        );
        let mut want = quick();
        want.agent.tf.stall_terminates = false;
        assert_eq!(set(&["agent.tf.stall_terminates = false"]).unwrap().agent.tf, want.agent.tf);
        assert_eq!(set(&[]).unwrap().protocol, quick().protocol, "no --set: the scale's config");
    }

    #[test]
    fn bad_paths_types_and_values_name_the_field_and_the_fix() {
        let e = set(&["agent.hc.max_step=80"]).unwrap_err();
        assert!(e.contains("`agent.hc` has no field `max_step`") && e.contains("max_steps"), "{e}");
        let e = set(&["agent.hc.c_stop.x=1"]).unwrap_err();
        assert!(e.contains("`agent.hc.c_stop` is a value"), "{e}");
        let e = set(&["gng.max_units=many"]).unwrap_err();
        assert!(e.contains("gng.max_units") && e.contains("invalid type"), "{e}");
        let e = set(&["agent.hc.max_steps=0"]).unwrap_err();
        assert!(e.contains("`agent.hc.max_steps` is 0"), "{e}");
        let e = set(&["protocol.trials=0"]).unwrap_err();
        assert!(e.contains("protocol.trials") && e.contains("at least 1"), "{e}");
        let e = set(&["seed=4"]).unwrap_err();
        assert_eq!(e, "--set seed: not a config field to override; fix: use --seed");
        let e = set(&["agent.hc.max_steps"]).unwrap_err();
        assert!(e.contains("no `=`"), "{e}");
        let e = set(&["map=aces"]).unwrap_err();
        assert_eq!(e, "--set map: not a config field to override; fix: use --map");
        let e = set(&["protocol.trials=0"]).unwrap_err();
        assert_eq!(e, "--set: `protocol.trials` is 0; fix: use at least 1");
    }

    #[test]
    fn the_protocol_fields_that_did_nothing_are_refused_naming_the_field_to_use() {
        for (old, instead) in crate::experiment::protocol::MOVED {
            let e = set(&[&format!("{old}=60")]).unwrap_err();
            assert!(e.contains(old) && e.contains(&format!("--set {instead}=60")), "{e}");
        }
        // The fields named instead do change the run.
        let c = set(&["agent.hc.max_steps=60", "gng.max_units=60", "agent.nav.timeout=60"]).unwrap();
        assert_eq!((c.agent.hc.max_steps, c.gng.max_units, c.agent.nav.timeout), (Some(60), 60, 60));
    }
}
