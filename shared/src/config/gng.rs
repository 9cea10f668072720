//! Growing Neural Gas parameters (Fritzke 1995; paper §2.1).
//!
//! Every choice that published GNGs disagree on is a field here, so two implementations can
//! be compared like for like. `Default` is Fritzke's paper; [`GngParams::soda_laser`] holds
//! the values of Provost's own toolkit (PLASTK `vq/gng.py`) used on laser scans.

use super::set::{self, SetError};
use super::{Invalid, Validate, checked, parse_error, positive, within};
use crate::error::ConfigError;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The parameters of a Growing Neural Gas: Fritzke's by default, every disputed choice a field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct GngParams {
    /// ε_b: how far the winner moves toward the signal, a fraction of the distance (no unit).
    pub epsilon_b: f64,
    /// ε_n: how far the winner's topological neighbours move, a fraction of the distance (no unit).
    pub epsilon_n: f64,
    /// λ: a unit is inserted every λ signals (input vectors; one per babbling step).
    pub lambda: u64,
    /// α: error reduction of q and f at an insertion, a factor (no unit).
    pub alpha: f64,
    /// a_max: edges older than this are removed; an edge's age counts the signals one of
    /// its ends won, signals.
    pub a_max: u32,
    /// How all errors decay after each signal: a factor d or a fraction β per signal (no unit).
    pub decay: Decay,
    /// What is added to the winner's error.
    pub error: ErrorMeasure,
    /// Order of ageing the winner's edges and refreshing the s1–s2 edge.
    pub edge_order: EdgeOrder,
    /// Update the edges (age, refresh or create s1–s2) before moving s1's neighbours, so a
    /// newly linked s2 also moves by ε_n. Fritzke: no (step 5 moves, step 6 links).
    pub move_new_s2: bool,
    /// Which edge ages count as too old.
    pub edge_removal: EdgeRemoval,
    /// Link the two initial units with an edge of age 0. Fritzke: no (C starts empty; the
    /// first signal links them).
    pub link_initial: bool,
    /// The error a newly inserted unit starts with.
    pub new_unit_error: NewUnitError,
    /// What counts signals toward the next insertion.
    pub insertion_counter: InsertionCounter,
    /// Remove units left without edges (Fritzke: yes).
    pub remove_isolated: bool,
    /// Stop inserting at this many units (prototypes).
    pub max_units: usize,
    /// Stop inserting while the mean error per unit is below this (PLASTK's rule); none: never.
    /// In the error's unit: m² for laser scans with the squared error, m with the plain one.
    pub error_threshold: Option<f64>,
    /// σ of the Gaussian features f = exp(−d²/2σ²), as a multiple of the network's mean edge
    /// length (no unit). Not in the paper ("based on the distance to the prototype", §2.1);
    /// PLASTK's Gaussian activations take half the mean edge length (`gaussian(x, radii/2)`):
    /// 0.5, the default of both presets.
    pub feature_width: f64,
}

/// Error decay after every signal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Decay {
    /// `E ← d·E` (Fritzke).
    Multiply { d: f64 },
    /// `E ← E − β·E` (PLASTK; the same as `Multiply { d: 1 − β }`, kept for fidelity).
    Subtract { beta: f64 },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ErrorMeasure {
    /// `‖x − w_s1‖²` (Fritzke).
    Squared,
    /// `‖x − w_s1‖`.
    Plain,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EdgeOrder {
    /// Age all of s1's edges, then set s1–s2 to age 0 (Fritzke's step order).
    AgeThenRefresh,
    /// Set s1–s2 to age 0 first, then age all of s1's edges (s1–s2 ends at age 1).
    RefreshThenAge,
}

/// When an edge is removed for its age.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EdgeRemoval {
    /// `age > a_max` (Fritzke: "edges with an age larger than a_max").
    OlderThan,
    /// `age ≥ a_max`.
    AtLeast,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum NewUnitError {
    /// `E_r = E_q` after `E_q` was reduced by α (Fritzke).
    AlphaEq,
    /// `E_r = (E_q + E_f) / 2`, after the reduction.
    MeanQf,
    /// `E_r = 0`.
    Zero,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum InsertionCounter {
    /// Insert when the total number of signals is a multiple of λ (Fritzke).
    Global,
    /// Count signals since the last insertion; signals while growth is stopped do not count.
    SinceLast,
}

impl Default for GngParams {
    /// Fritzke (1995), §4: λ 100, ε_b 0.2, ε_n 0.006, α 0.5, a_max 50, d 0.995.
    fn default() -> Self {
        Self {
            epsilon_b: 0.2,
            epsilon_n: 0.006,
            lambda: 100,
            alpha: 0.5,
            a_max: 50,
            decay: Decay::Multiply { d: 0.995 },
            error: ErrorMeasure::Squared,
            edge_order: EdgeOrder::AgeThenRefresh,
            move_new_s2: false,
            edge_removal: EdgeRemoval::OlderThan,
            link_initial: false,
            new_unit_error: NewUnitError::AlphaEq,
            insertion_counter: InsertionCounter::Global,
            remove_isolated: true,
            max_units: 100,
            error_threshold: None,
            feature_width: 0.5,
        }
    }
}

impl GngParams {
    /// Provost's toolkit on laser scans: ε_b 0.05, ε_n 0.0006, λ 200, α 0.5, β 0.0005,
    /// max age 100. Max units 100: the paper's features go past 65.
    pub fn soda_laser() -> Self {
        Self {
            epsilon_b: 0.05,
            epsilon_n: 0.0006,
            lambda: 200,
            alpha: 0.5,
            a_max: 100,
            decay: Decay::Subtract { beta: 0.0005 },
            max_units: 100,
            ..Self::default()
        }
    }

    /// A named preset: `fritzke` or `soda-laser` (see [`GngPreset`]).
    pub fn preset(name: &str) -> Option<Self> {
        name.parse::<GngPreset>().ok().map(GngPreset::params)
    }

    /// Parses a GNG config file that may give only some keys, taking every key it leaves out
    /// from `base` (a preset, [`GngPreset::params`]): the file's keys replace the base's in its
    /// full TOML table, then the whole is read and validated. `#[serde(default)]` alone (what
    /// [`super::load`] does) would fill the gaps from Fritzke's values even in a file copied
    /// from the laser preset. An unknown key, a wrong type or a bad value is refused, naming
    /// `path`, the key (and its line) and the fix. `path` only names the text in errors.
    pub fn from_toml_over(text: &str, base: &GngParams, path: &Path) -> Result<GngParams, ConfigError> {
        let parse = |message: String| ConfigError::Parse { path: path.to_owned(), message };
        // The file alone first: its syntax, unknown keys and types, with their lines.
        toml::from_str::<GngParams>(text).map_err(|e| parse_error(text, path, &e))?;
        let file: toml::Table = toml::from_str(text).map_err(|e| parse_error(text, path, &e))?;
        // Top-level keys replace the base's whole: the one table-valued key, `decay`, is an
        // enum, whose variant the file chooses.
        let mut table = toml::Table::try_from(base).map_err(|e| parse(format!("the base parameters: {e}")))?;
        table.extend(file);
        let params: GngParams =
            toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| parse(e.to_string()))?;
        checked(params, path)
    }

    /// Reads a GNG config file with [`GngParams::from_toml_over`].
    pub fn load_over(path: &Path, base: &GngParams) -> Result<GngParams, ConfigError> {
        let text =
            std::fs::read_to_string(path).map_err(|source| ConfigError::Read { path: path.to_owned(), source })?;
        Self::from_toml_over(&text, base, path)
    }

    /// The parameters a command's GNG flags give: `--gng-config` over `--gng-preset` (the
    /// preset alone without a file), then every `--set` of `sets` ([`set`]), the whole
    /// validated. `soda gng fit`, `soda babble` and `soda_rs.Gng` read their flags here.
    pub fn from_flags(preset: &str, config: Option<&Path>, sets: &[impl AsRef<str>]) -> Result<Self, GngParamsError> {
        let base = Self::preset(preset).ok_or_else(|| GngParamsError::Preset { name: preset.to_owned() })?;
        // A config file names only what it changes; the rest comes from the chosen preset.
        let params = match config {
            Some(path) => Self::load_over(path, &base)?,
            None => base,
        };
        Ok(set::apply_valid(&params, sets)?)
    }

    /// The per-signal error decay factor.
    pub fn decay_factor(&self) -> f64 {
        match self.decay {
            Decay::Multiply { d } => d,
            Decay::Subtract { beta } => 1.0 - beta,
        }
    }
}

/// Why a command's GNG flags give no parameters ([`GngParams::from_flags`]).
#[derive(Debug, thiserror::Error)]
pub enum GngParamsError {
    #[error("--gng-preset {name}: no such preset; fix: use fritzke or soda-laser")]
    Preset { name: String },
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Set(#[from] SetError),
}

/// A named set of GNG parameters, the base a partial GNG config file is completed from
/// ([`GngParams::from_toml_over`]). On the command line (feature `clap`) and in files:
/// `fritzke`, `soda-laser`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum GngPreset {
    /// Fritzke (1995), §4: λ 100, ε_b 0.2, ε_n 0.006, α 0.5, a_max 50, d 0.995 (`GngParams::default()`).
    Fritzke,
    /// Provost's toolkit on laser scans (PLASTK `vq/gng.py`): λ 200, ε_b 0.05, ε_n 0.0006, α 0.5,
    /// β 0.0005, a_max 100, at most 100 units (`GngParams::soda_laser()`).
    #[serde(alias = "soda_laser")]
    #[cfg_attr(feature = "clap", value(alias = "soda_laser"))]
    SodaLaser,
}

impl GngPreset {
    /// Every preset, in the order `--help` lists them.
    pub const ALL: [GngPreset; 2] = [GngPreset::Fritzke, GngPreset::SodaLaser];

    /// The preset's parameters.
    pub fn params(self) -> GngParams {
        match self {
            GngPreset::Fritzke => GngParams::default(),
            GngPreset::SodaLaser => GngParams::soda_laser(),
        }
    }

    /// The name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            GngPreset::Fritzke => "fritzke",
            GngPreset::SodaLaser => "soda-laser",
        }
    }
}

impl std::fmt::Display for GngPreset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for GngPreset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim() {
            "fritzke" => Ok(GngPreset::Fritzke),
            "soda-laser" | "soda_laser" => Ok(GngPreset::SodaLaser),
            other => Err(format!("unknown GNG preset `{other}`; use fritzke or soda-laser")),
        }
    }
}

impl Validate for GngParams {
    fn validate(&self) -> Result<(), Invalid> {
        within("epsilon_b", self.epsilon_b, 0.0, 1.0)?;
        within("epsilon_n", self.epsilon_n, 0.0, 1.0)?;
        within("alpha", self.alpha, 0.0, 1.0)?;
        if self.lambda == 0 {
            return Err(Invalid::new("lambda", "is 0", "use a whole number of signals ≥ 1"));
        }
        if self.a_max == 0 {
            return Err(Invalid::new("a_max", "is 0", "use a whole number ≥ 1"));
        }
        // Refresh-then-age leaves s1–s2 at age 1: removing at ≥ 1 would cut the edge just
        // made and could empty the network.
        if self.a_max == 1 && self.edge_order == EdgeOrder::RefreshThenAge && self.edge_removal == EdgeRemoval::AtLeast
        {
            return Err(Invalid::new(
                "a_max",
                "is 1 with edge_order = refresh_then_age and edge_removal = at_least (every s1–s2 edge would be removed as it is made)",
                "use a_max ≥ 2, or edge_removal = older_than",
            ));
        }
        positive("feature_width", self.feature_width)?;
        match self.decay {
            Decay::Multiply { d } => within("decay.multiply.d", d, 0.0, 1.0)?,
            Decay::Subtract { beta } => within("decay.subtract.beta", beta, 0.0, 1.0)?,
        }
        if self.max_units < 2 || self.max_units > crate::msg::MAX_UNITS {
            return Err(Invalid::new(
                "max_units",
                format!("is {}", self.max_units),
                format!("use 2 to {} (the feature frame's capacity)", crate::msg::MAX_UNITS),
            ));
        }
        if let Some(t) = self.error_threshold {
            positive("error_threshold", t)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flags(sets: &[&str]) -> Result<GngParams, GngParamsError> {
        GngParams::from_flags("fritzke", None, sets)
    }

    #[test]
    fn set_changes_parameters_by_name_and_switches_the_decay() {
        let p = flags(&[
            "lambda=50",
            "error=plain",
            "epsilon_b = 0.1",
            "decay.subtract.beta=0.0005",
            "error_threshold=0.5",
            "move_new_s2=true",
            "alpha=1",
        ])
        .unwrap();
        assert_eq!((p.lambda, p.error, p.epsilon_b, p.alpha), (50, ErrorMeasure::Plain, 0.1, 1.0));
        assert_eq!((p.decay, p.error_threshold, p.move_new_s2), (Decay::Subtract { beta: 0.0005 }, Some(0.5), true));
        assert_eq!(flags(&["error_threshold=0.5", "error_threshold=none"]).unwrap().error_threshold, None);
        let laser = GngParams::from_flags("soda-laser", None, &["decay.multiply.d=0.9"]).unwrap();
        assert_eq!((laser.decay, laser.lambda), (Decay::Multiply { d: 0.9 }, 200), "the rest is the preset's");
    }

    #[test]
    fn bad_flags_say_what_is_valid() {
        let e = flags(&["lamda=5"]).unwrap_err().to_string();
        assert_eq!(
            e,
            "--set lamda: the config has no field `lamda`; fix: valid fields here: a_max, alpha, decay, edge_order, \
             edge_removal, epsilon_b, epsilon_n, error, error_threshold, feature_width, insertion_counter, lambda, \
             link_initial, max_units, move_new_s2, new_unit_error, remove_isolated"
        );
        let e = flags(&["error=cubed"]).unwrap_err().to_string();
        assert_eq!(
            e,
            "--set error=cubed: unknown variant `cubed`, expected `squared` or `plain`; \
             fix: give `error` a value of its type, e.g. error=squared (its value now)"
        );
        assert_eq!(flags(&["lambda=0"]).unwrap_err().to_string(), format!("--set: `lambda` {}", lambda_0()));
        let e = GngParams::from_flags("plastk", None, &[] as &[&str]).unwrap_err().to_string();
        assert_eq!(e, "--gng-preset plastk: no such preset; fix: use fritzke or soda-laser");
    }

    fn lambda_0() -> String {
        let i = GngParams { lambda: 0, ..GngParams::default() }.validate().unwrap_err();
        format!("{}; fix: {}", i.problem, i.fix)
    }

    #[test]
    fn presets_validate_and_differ() {
        assert!(GngParams::default().validate().is_ok());
        assert!(GngParams::soda_laser().validate().is_ok());
        assert_ne!(GngParams::default(), GngParams::soda_laser());
        assert_eq!(GngParams::preset("soda-laser"), Some(GngParams::soda_laser()));
        assert_eq!(GngParams::preset("nope"), None);
    }

    #[test]
    fn an_edge_removed_as_it_is_made_is_refused() {
        let p = GngParams {
            a_max: 1,
            edge_order: EdgeOrder::RefreshThenAge,
            edge_removal: EdgeRemoval::AtLeast,
            ..GngParams::default()
        };
        assert_eq!(p.validate().unwrap_err().field, "a_max");
        assert!(GngParams { edge_removal: EdgeRemoval::OlderThan, ..p.clone() }.validate().is_ok());
        assert!(GngParams { a_max: 2, ..p }.validate().is_ok());
    }

    #[test]
    fn presets_have_names_both_ways() {
        for p in GngPreset::ALL {
            assert_eq!(p.name().parse::<GngPreset>(), Ok(p));
            assert_eq!(GngParams::preset(p.name()), Some(p.params()));
            let t: toml::Table = toml::from_str(&format!("p = \"{p}\"")).unwrap();
            assert_eq!(t["p"].clone().try_into::<GngPreset>().unwrap(), p, "serde uses the same name");
        }
        assert_eq!("soda_laser".parse::<GngPreset>(), Ok(GngPreset::SodaLaser));
        assert!("plastk".parse::<GngPreset>().unwrap_err().contains("fritzke or soda-laser"));
    }

    #[test]
    fn a_partial_file_is_completed_from_the_chosen_preset() {
        let at = Path::new("g.toml");
        let laser = GngParams::soda_laser();
        let p = GngParams::from_toml_over("max_units = 35\n", &laser, at).unwrap();
        assert_eq!(p, GngParams { max_units: 35, ..laser.clone() }, "not Fritzke's λ, ε and decay");
        let fritzke = GngParams::from_toml_over("max_units = 35\n", &GngParams::default(), at).unwrap();
        assert_eq!(fritzke, GngParams { max_units: 35, ..GngParams::default() });
        // The file's decay replaces the preset's, variant and all.
        let p = GngParams::from_toml_over("[decay.multiply]\nd = 0.99\n", &laser, at).unwrap();
        assert_eq!((p.decay, p.lambda), (Decay::Multiply { d: 0.99 }, 200));
        // An unset option stays the preset's; a set one is taken.
        let p = GngParams::from_toml_over("error_threshold = 0.5\n", &laser, at).unwrap();
        assert_eq!(p.error_threshold, Some(0.5));
        // An empty file is the preset itself.
        assert_eq!(GngParams::from_toml_over("", &laser, at).unwrap(), laser);
    }

    #[test]
    fn a_partial_file_with_a_bad_key_or_value_names_file_key_and_fix() {
        let at = Path::new("g.toml");
        let e = GngParams::from_toml_over("lambda = 5\nlamda = 3\n", &GngParams::soda_laser(), at).unwrap_err();
        let m = e.to_string();
        assert!(m.contains("g.toml") && m.contains("lamda") && m.contains("line 2"), "{m}");
        let m = GngParams::from_toml_over("max_units = 1\n", &GngParams::soda_laser(), at).unwrap_err().to_string();
        assert!(m.contains("g.toml") && m.contains("`max_units`") && m.contains("fix: use 2 to"), "{m}");
        let m = GngParams::from_toml_over("lambda = \"x\"\n", &GngParams::soda_laser(), at).unwrap_err().to_string();
        assert!(m.contains("g.toml") && m.contains("lambda"), "{m}");
        let dir = std::env::temp_dir().join(format!("soda-gng-over-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("g.toml");
        std::fs::write(&p, "lambda = 50\n").unwrap();
        assert_eq!(GngParams::load_over(&p, &GngParams::soda_laser()).unwrap().decay_factor(), 1.0 - 0.0005);
        let m = GngParams::load_over(&dir.join("none.toml"), &GngParams::soda_laser()).unwrap_err().to_string();
        assert!(m.contains("none.toml"), "{m}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn files_written_before_the_new_fields_still_load() {
        let p: GngParams = toml::from_str("lambda = 50\n").unwrap();
        assert_eq!(p, GngParams { lambda: 50, ..GngParams::default() });
        assert!(!p.move_new_s2 && !p.link_initial && p.edge_removal == EdgeRemoval::OlderThan);
    }
}
