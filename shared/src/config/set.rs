//! `--set PATH=VALUE`: one field of a config changed on the command line, the same way for every
//! command that takes it (`soda experiment`, `soda sweep`, `soda gng fit`, `soda babble`,
//! `soda train`) and for the Python package.
//!
//! `PATH` is a dotted path into the config as its serde form names the fields
//! (`agent.hc.max_steps`, `decay.subtract.beta`). `VALUE` is a TOML value (`50`, `0.25`, `true`,
//! `[3, 4]`, `"a b"`); `none` or `null` clears an optional field; text that is not TOML is a
//! string, so an enum's name needs no quotes. A path must name a field that is there, so a typo
//! is refused with the fields there to choose from. The one path to something not there is an
//! enum with data switching variant: `decay.subtract.beta=…` while `decay` is `multiply`.
//!
//! Each change is read back into the config's type at once, so a wrong type is refused naming
//! its path and the value the field has now. [`apply_valid`] also runs the config's own
//! [`Validate`] on the result.

use super::{Invalid, Validate};
use serde::{Serialize, de::DeserializeOwned};
use serde_json::{Map, Value};

/// Why a `--set` cannot be applied: what, where, and the fix, in the one format every command
/// prints.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetError {
    #[error("--set `{given}`: no `=`; fix: write --set PATH=VALUE, a dotted field path and a TOML value")]
    NoValue { given: String },
    /// `parent` is the dotted path of the table searched (empty: the top level).
    #[error("--set {path}: {} has no field `{key}`; fix: valid fields here: {}", table(parent), valid.join(", "))]
    NoField { path: String, parent: String, key: String, valid: Vec<String> },
    #[error("--set {path}: `{at}` is a value, not a table; fix: set `{at}` itself")]
    NotATable { path: String, at: String },
    /// `now` is the field's value before the change, as `--set` would write it.
    #[error("--set {path}={value}: {message}; fix: give `{path}` a value of its type{}", example(path, now))]
    Type { path: String, value: String, message: String, now: Option<String> },
    /// A path the caller does not take from `--set` (a field with a flag of its own, a field
    /// that moved).
    #[error("--set {path}: {problem}; fix: {fix}")]
    Refused { path: String, problem: String, fix: String },
    /// The changed config is well typed but unusable ([`Validate`]).
    #[error("--set: `{}` {}; fix: {}", .0.field, .0.problem, .0.fix)]
    Invalid(Invalid),
}

fn table(parent: &str) -> String {
    if parent.is_empty() { "the config".to_owned() } else { format!("`{parent}`") }
}

fn example(path: &str, now: &Option<String>) -> String {
    now.as_ref().map(|v| format!(", e.g. {path}={v} (its value now)")).unwrap_or_default()
}

/// `PATH=VALUE` split at its first `=`, both trimmed.
pub fn split(set: &str) -> Result<(&str, &str), SetError> {
    let (path, value) = set.split_once('=').ok_or_else(|| SetError::NoValue { given: set.to_owned() })?;
    Ok((path.trim(), value.trim()))
}

/// `config` with every `PATH=VALUE` of `sets` applied, in order.
pub fn apply<T, S>(config: &T, sets: &[S]) -> Result<T, SetError>
where
    T: Serialize + DeserializeOwned + Clone,
    S: AsRef<str>,
{
    apply_with(config, sets, |_, _| Ok(()))
}

/// [`apply`], then the config's own checks of meaning.
pub fn apply_valid<T, S>(config: &T, sets: &[S]) -> Result<T, SetError>
where
    T: Serialize + DeserializeOwned + Clone + Validate,
    S: AsRef<str>,
{
    let changed = apply(config, sets)?;
    changed.validate().map_err(SetError::Invalid)?;
    Ok(changed)
}

/// [`apply`] where `check` sees each path and value first and may refuse it.
pub fn apply_with<T, S>(
    config: &T,
    sets: &[S],
    mut check: impl FnMut(&str, &str) -> Result<(), SetError>,
) -> Result<T, SetError>
where
    T: Serialize + DeserializeOwned + Clone,
    S: AsRef<str>,
{
    let mut out = config.clone();
    if sets.is_empty() {
        return Ok(out);
    }
    let mut tree = serde_json::to_value(config).expect("a config serialises to JSON");
    for set in sets {
        let (path, raw) = split(set.as_ref())?;
        check(path, raw)?;
        let before = tree.clone();
        let switched = assign(&mut tree, path, value(raw))?;
        match T::deserialize(&tree) {
            // A new variant must have taken the path: a struct that ignores unknown keys would
            // drop it silently.
            Ok(v) if switched && at(&serde_json::to_value(&v).expect("serialises"), path).is_none() => {
                return Err(missing(&before, path));
            }
            Ok(v) => out = v,
            Err(e) if switched => {
                return Err(SetError::Type {
                    path: path.to_owned(),
                    value: raw.to_owned(),
                    message: e.to_string(),
                    now: None,
                });
            }
            Err(e) => {
                return Err(SetError::Type {
                    path: path.to_owned(),
                    value: raw.to_owned(),
                    message: e.to_string(),
                    now: at(&before, path).map(written),
                });
            }
        }
    }
    Ok(out)
}

/// Puts `new` at dotted `path` of `tree`. Every key must be there, except below a one-key table
/// (an enum with data), which the rest of the path replaces whole; returns whether it did.
fn assign(tree: &mut Value, path: &str, new: Value) -> Result<bool, SetError> {
    let keys: Vec<&str> = path.split('.').collect();
    let mut node = tree;
    for (i, key) in keys.iter().enumerate() {
        let here = keys[..i].join(".");
        let Value::Object(map) = node else {
            return Err(SetError::NotATable { path: path.to_owned(), at: here });
        };
        if !map.contains_key(*key) {
            if map.len() == 1 && !key.is_empty() && keys[i..].iter().all(|k| !k.is_empty()) {
                let inner =
                    keys[i + 1..].iter().rev().fold(new, |v, k| Value::Object(Map::from_iter([(k.to_string(), v)])));
                map.clear();
                map.insert(key.to_string(), inner);
                return Ok(true);
            }
            return Err(no_field(path, &here, key, map));
        }
        node = map.get_mut(*key).expect("checked");
    }
    *node = new;
    Ok(false)
}

/// The error for a path whose first missing key is not in `tree`.
fn missing(tree: &Value, path: &str) -> SetError {
    let keys: Vec<&str> = path.split('.').collect();
    let mut node = tree;
    for (i, key) in keys.iter().enumerate() {
        match node {
            Value::Object(map) => match map.get(*key) {
                Some(next) => node = next,
                None => return no_field(path, &keys[..i].join("."), key, map),
            },
            _ => break,
        }
    }
    SetError::NotATable { path: path.to_owned(), at: keys[..keys.len() - 1].join(".") }
}

fn no_field(path: &str, parent: &str, key: &str, map: &Map<String, Value>) -> SetError {
    SetError::NoField {
        path: path.to_owned(),
        parent: parent.to_owned(),
        key: key.to_owned(),
        valid: map.keys().cloned().collect(),
    }
}

/// The node at dotted `path`, if there is one.
fn at<'a>(tree: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(tree, |node, key| node.get(key))
}

/// A value as `--set` takes it back: strings bare, `none` for null, else TOML.
fn written(v: &Value) -> String {
    match v {
        Value::Null => "none".to_owned(),
        Value::String(s) => s.clone(),
        other => toml::Value::try_from(other).map_or_else(|_| other.to_string(), |t| t.to_string()),
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Outer {
        steps: u64,
        rate: f64,
        name: String,
        cap: Option<u32>,
        inner: Inner,
        decay: Decay,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        on: bool,
        sizes: Vec<u32>,
    }

    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    #[serde(rename_all = "snake_case", deny_unknown_fields)]
    enum Decay {
        Multiply { d: f64 },
        Subtract { beta: f64 },
    }

    impl Validate for Outer {
        fn validate(&self) -> Result<(), Invalid> {
            if self.steps == 0 { Err(Invalid::new("steps", "is 0", "use at least 1")) } else { Ok(()) }
        }
    }

    fn base() -> Outer {
        Outer {
            steps: 10,
            rate: 0.5,
            name: "a".into(),
            cap: Some(3),
            inner: Inner { on: false, sizes: vec![1] },
            decay: Decay::Multiply { d: 0.9 },
        }
    }

    fn set(sets: &[&str]) -> Result<Outer, String> {
        apply_valid(&base(), sets).map_err(|e| e.to_string())
    }

    #[test]
    fn values_are_toml_and_paths_nest() {
        let c = set(&["steps=20", "rate = 1", "inner.on=true", "inner.sizes=[3, 4]"]).unwrap();
        assert_eq!((c.steps, c.rate, c.inner.on, c.inner.sizes), (20, 1.0, true, vec![3, 4]));
        assert_eq!(set(&[]).unwrap(), base(), "no --set: the config as given");
    }

    #[test]
    fn none_clears_an_optional_and_bare_text_is_a_string() {
        assert_eq!(set(&["cap=none"]).unwrap().cap, None);
        assert_eq!(set(&["cap=null", "cap=7"]).unwrap().cap, Some(7));
        assert_eq!(set(&["name=hello world"]).unwrap().name, "hello world");
        assert_eq!(set(&["name=\"5\""]).unwrap().name, "5", "quotes make a number a string");
    }

    #[test]
    fn an_enum_with_data_switches_variant_by_path() {
        assert_eq!(set(&["decay.subtract.beta=0.01"]).unwrap().decay, Decay::Subtract { beta: 0.01 });
        assert_eq!(set(&["decay.multiply.d=0.5"]).unwrap().decay, Decay::Multiply { d: 0.5 });
        assert_eq!(
            set(&["decay.subtrac.beta=1"]).unwrap_err(),
            "--set decay.subtrac.beta=1: unknown variant `subtrac`, expected `multiply` or `subtract`; \
             fix: give `decay.subtrac.beta` a value of its type"
        );
    }

    #[test]
    fn a_wrong_path_lists_the_fields_there() {
        assert_eq!(
            set(&["inner.of=true"]).unwrap_err(),
            "--set inner.of: `inner` has no field `of`; fix: valid fields here: on, sizes"
        );
        assert_eq!(
            set(&["step=1"]).unwrap_err(),
            "--set step: the config has no field `step`; fix: valid fields here: cap, decay, inner, name, rate, steps"
        );
        assert_eq!(
            set(&["steps.x=1"]).unwrap_err(),
            "--set steps.x: `steps` is a value, not a table; fix: set `steps` itself"
        );
    }

    #[test]
    fn a_wrong_type_names_the_path_and_the_value_now() {
        assert_eq!(
            set(&["steps=many"]).unwrap_err(),
            "--set steps=many: invalid type: string \"many\", expected u64; \
             fix: give `steps` a value of its type, e.g. steps=10 (its value now)"
        );
        assert_eq!(
            set(&["inner.sizes=3"]).unwrap_err(),
            "--set inner.sizes=3: invalid type: integer `3`, expected a sequence; \
             fix: give `inner.sizes` a value of its type, e.g. inner.sizes=[1] (its value now)"
        );
        let e = set(&["rate=none"]).unwrap_err();
        assert!(
            e.starts_with("--set rate=none: invalid type: null, expected f64;")
                && e.ends_with("rate=0.5 (its value now)"),
            "{e}"
        );
    }

    #[test]
    fn no_equals_refusals_and_meaning_checks_have_the_same_form() {
        assert_eq!(
            set(&["steps"]).unwrap_err(),
            "--set `steps`: no `=`; fix: write --set PATH=VALUE, a dotted field path and a TOML value"
        );
        assert_eq!(set(&["steps=0"]).unwrap_err(), "--set: `steps` is 0; fix: use at least 1");
        let refuse = |p: &str, _: &str| {
            if p == "name" {
                Err(SetError::Refused {
                    path: p.into(),
                    problem: "has a flag of its own".into(),
                    fix: "use --name".into(),
                })
            } else {
                Ok(())
            }
        };
        let e = apply_with(&base(), &["steps=2", "name=b"], refuse).unwrap_err().to_string();
        assert_eq!(e, "--set name: has a flag of its own; fix: use --name");
    }
}
