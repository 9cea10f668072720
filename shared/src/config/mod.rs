//! Configuration: serde structs whose defaults are the paper's values.
//!
//! Every field says where in the paper (or, where the paper is silent, why we chose it) its default comes from. Files are
//! TOML; an unknown key is an error (`deny_unknown_fields`), so a typo never silently
//! falls back to a default. Every run saves the config it used next to its results.

mod agent;
mod gng;
mod print;
pub mod set;
mod sim;

pub use agent::*;
pub use gng::*;
pub use print::{PrintError, commented_toml};
pub use set::SetError;
pub use sim::*;

use crate::error::ConfigError;
use serde::{Serialize, de::DeserializeOwned};
use std::path::Path;

/// A config value that is well typed but unusable: which field, what is wrong, how to fix.
#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    pub field: String,
    pub problem: String,
    pub fix: String,
}

impl Invalid {
    pub fn new(field: impl Into<String>, problem: impl Into<String>, fix: impl Into<String>) -> Self {
        Self { field: field.into(), problem: problem.into(), fix: fix.into() }
    }

    /// The same problem with its field named from a config that holds this one under `part`.
    pub fn under(self, part: &str) -> Self {
        Self { field: format!("{part}.{}", self.field), ..self }
    }
}

/// Checks of meaning that types cannot express. Field names are dotted TOML paths.
pub trait Validate {
    fn validate(&self) -> Result<(), Invalid>;
}

/// Fails unless `value` is finite and > 0.
pub fn positive(field: &str, value: f64) -> Result<(), Invalid> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Invalid::new(field, format!("is {value}"), "use a finite number greater than 0"))
    }
}

/// Fails unless `value` is finite and ≥ 0.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<(), Invalid> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Invalid::new(field, format!("is {value}"), "use a finite number of at least 0"))
    }
}

/// Fails unless `lo ≤ value ≤ hi`.
pub fn within(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), Invalid> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(Invalid::new(field, format!("is {value}"), format!("use a number from {lo} to {hi}")))
    }
}

/// Parses TOML text; `path` only names the source in errors.
pub fn from_toml_str<T: DeserializeOwned + Validate>(text: &str, path: &Path) -> Result<T, ConfigError> {
    let value: T = toml::from_str(text).map_err(|e| parse_error(text, path, &e))?;
    checked(value, path)
}

/// A TOML error in `text` as one line: the line and its text, what is wrong (naming the key),
/// and the fix.
fn parse_error(text: &str, path: &Path, e: &toml::de::Error) -> ConfigError {
    let at = e
        .span()
        .map(|s| {
            let start = s.start.min(text.len());
            let number = text.as_bytes()[..start].iter().filter(|&&b| b == b'\n').count() + 1;
            let line = text.lines().nth(number - 1).unwrap_or("").trim();
            format!("line {number} (`{line}`): ")
        })
        .unwrap_or_default();
    ConfigError::Parse {
        path: path.to_owned(),
        message: format!(
            "{at}{}; fix: write only fields that `soda config defaults sim|gng|agent` prints, each with a value \
             of the type shown there",
            e.message().trim_end()
        ),
    }
}

/// `value` if it validates, else the error naming `path`, the field and the fix.
fn checked<T: Validate>(value: T, path: &Path) -> Result<T, ConfigError> {
    value.validate().map_err(|i| ConfigError::Invalid {
        path: path.to_owned(),
        field: i.field,
        problem: i.problem,
        fix: i.fix,
    })?;
    Ok(value)
}

/// Reads and validates a TOML config file.
pub fn load<T: DeserializeOwned + Validate>(path: &Path) -> Result<T, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read { path: path.to_owned(), source })?;
    from_toml_str(&text, path)
}

/// [`load`] from `path` when one is given, else the paper's defaults (`T::default()`): what a
/// `--sim-config`-style flag means.
pub fn load_or_default<T: DeserializeOwned + Validate + Default>(path: Option<&Path>) -> Result<T, ConfigError> {
    path.map_or_else(|| Ok(T::default()), load)
}

/// Writes a config as TOML (atomically: a temporary file, then a rename).
pub fn save<T: Serialize>(path: &Path, value: &T) -> Result<(), ConfigError> {
    let text = toml::to_string_pretty(value)
        .map_err(|e| ConfigError::Parse { path: path.to_owned(), message: e.to_string() })?;
    let tmp = path.with_extension("toml.tmp");
    std::fs::write(&tmp, text).map_err(|source| ConfigError::Write { path: tmp.clone(), source })?;
    std::fs::rename(&tmp, path).map_err(|source| ConfigError::Write { path: path.to_owned(), source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_keys_are_errors_that_name_the_key() {
        let err = from_toml_str::<SimConfig>("robot_radius = 0.2\nrobot_radiu = 3\n", Path::new("x.toml")).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("x.toml") && msg.contains("line 2 (`robot_radiu = 3`)"), "{msg}");
        assert!(msg.contains("unknown field `robot_radiu`") && msg.contains("fix: "), "{msg}");
        assert!(!msg.contains('\n'), "one line: {msg}");
        let msg =
            from_toml_str::<AgentConfig>("[nav]\ntimeout = \"long\"\n", Path::new("a.toml")).unwrap_err().to_string();
        assert!(msg.contains("a.toml") && msg.contains("`timeout = \"long\"`") && msg.contains("fix: "), "{msg}");
    }

    #[test]
    fn invalid_values_name_field_and_fix() {
        let err = from_toml_str::<SimConfig>("robot_radius = -1.0\n", Path::new("s.toml")).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("robot_radius") && msg.contains("fix"), "{msg}");
    }

    #[test]
    fn defaults_survive_a_save_and_load() {
        let dir = std::env::temp_dir().join(format!("soda-shared-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("sim.toml");
        save(&p, &SimConfig::default()).unwrap();
        let back: SimConfig = load(&p).unwrap();
        assert_eq!(back, SimConfig::default());
        let p = dir.join("nav.toml");
        save(&p, &AgentConfig::default()).unwrap();
        let back: AgentConfig = load(&p).unwrap();
        assert_eq!(back, AgentConfig::default());
        let p = dir.join("gng.toml");
        save(&p, &GngParams::soda_laser()).unwrap();
        let back: GngParams = load(&p).unwrap();
        assert_eq!(back, GngParams::soda_laser());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
