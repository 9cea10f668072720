//! `--set PATH=VALUE`: change one field of an experiment's configuration before it runs.
//!
//! `PATH` is a dotted path into [`RunConfig`] exactly as `manifest.json` shows it under
//! `config` (`agent.hc.max_steps`, `gng.max_units`, `protocol.episodes`, `sim.forward_speed`).
//! `VALUE` is a TOML value (`50`, `0.25`, `true`, `"fritzke"`, `[3, 4]`); `none` or `null`
//! clears an optional field; anything that does not parse as TOML is taken as a string. The
//! changed configuration is checked as a whole (types, then the configs' own validation), so a
//! wrong path, type or value is refused before anything runs, with the field and the fix.
//!
//! The overrides apply after the scale has filled the configuration in (`RunConfig::new`), so
//! every field set here is the one the run uses. The protocol's old `hc_max_steps`,
//! `max_units` and `timeout_override` are gone: `--set` refuses them and names the field that
//! does the job (`agent.hc.max_steps`, `gng.max_units`, `agent.nav.timeout`).

use super::{ExperimentError, Kind, RunConfig};
use serde_json::Value;
use soda_shared::config::Validate;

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

/// `config` with every `PATH=VALUE` of `sets` applied, in order.
pub fn apply(config: RunConfig, sets: &[String]) -> Result<RunConfig, ExperimentError> {
    if sets.is_empty() {
        return Ok(config);
    }
    let kind = config.experiment;
    let bad = |problem: String, fix: String| ExperimentError::Invalid { experiment: kind, problem, fix };
    let mut tree = serde_json::to_value(&config).expect("a RunConfig serialises");
    for set in sets {
        let (path, raw) = set.split_once('=').ok_or_else(|| {
            bad(format!("--set {set:?} has no `=`"), "write --set PATH=VALUE, e.g. --set agent.hc.max_steps=100".into())
        })?;
        let path = path.trim();
        if let Some((_, flag)) = FLAGS.iter().find(|(f, _)| path == *f || path.starts_with(&format!("{f}."))) {
            return Err(bad(format!("--set {path} is not a config field to override"), format!("use {flag}")));
        }
        if let Some((_, instead)) = super::protocol::MOVED.iter().find(|(old, _)| *old == path) {
            return Err(bad(
                format!(
                    "--set {path}: the protocol has no such field any more (it was read before --set applied, so it did nothing)"
                ),
                format!("set `{instead}` instead, e.g. --set {instead}={}", raw.trim()),
            ));
        }
        let slot = field(&mut tree, path).map_err(|(problem, fix)| bad(format!("--set {path}: {problem}"), fix))?;
        *slot = value(raw.trim());
    }
    let changed: RunConfig = serde_json::from_value(tree).map_err(|e| {
        bad(
            format!("--set {}: {e}", sets.join(" --set ")),
            "give each field a value of its type, as manifest.json shows it".into(),
        )
    })?;
    validate(&changed).map_err(|i| bad(format!("--set: `{}` {}", i.field, i.problem), i.fix))?;
    Ok(changed)
}

/// The node at dotted `path`, which must already exist (so a typo is an error, not a new key).
fn field<'a>(tree: &'a mut Value, path: &str) -> Result<&'a mut Value, (String, String)> {
    let mut node = tree;
    let mut at = String::new();
    for key in path.split('.') {
        let Value::Object(map) = node else {
            return Err((format!("`{at}` is a value, not a table"), format!("set `{at}` itself")));
        };
        if !map.contains_key(key) {
            let known: Vec<&str> = map.keys().map(String::as_str).collect();
            let parent = if at.is_empty() { "the config".to_owned() } else { format!("`{at}`") };
            return Err((format!("{parent} has no field `{key}`"), format!("use one of: {}", known.join(", "))));
        }
        at = if at.is_empty() { key.to_owned() } else { format!("{at}.{key}") };
        node = map.get_mut(key).expect("checked");
    }
    Ok(node)
}

/// A TOML literal as JSON; `none`/`null` is JSON null; anything else is a string.
fn value(raw: &str) -> Value {
    if raw == "none" || raw == "null" {
        return Value::Null;
    }
    match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => {
            serde_json::to_value(t.remove("v").expect("parsed key v")).unwrap_or(Value::String(raw.to_owned()))
        }
        Err(_) => Value::String(raw.to_owned()),
    }
}

/// The meaning checks of the configs, and the protocol's counts.
fn validate(c: &RunConfig) -> Result<(), soda_shared::config::Invalid> {
    use soda_shared::config::Invalid;
    c.sim.validate().map_err(|i| Invalid { field: format!("sim.{}", i.field), ..i })?;
    c.agent.validate().map_err(|i| Invalid { field: format!("agent.{}", i.field), ..i })?;
    c.gng.validate().map_err(|i| Invalid { field: format!("gng.{}", i.field), ..i })?;
    let p = &c.protocol;
    let nav = matches!(c.experiment, Kind::Tmaze | Kind::Aces);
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
        assert!(e.contains("use --seed"), "{e}");
        let e = set(&["agent.hc.max_steps"]).unwrap_err();
        assert!(e.contains("no `=`"), "{e}");
        let e = set(&["map=aces"]).unwrap_err();
        assert!(e.contains("use --map"), "{e}");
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
