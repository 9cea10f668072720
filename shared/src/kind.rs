//! The kinds of navigation agent, one name for each across configs, specs, the command line
//! and the results' `agent` column.

use serde::{Deserialize, Serialize};

/// A navigation agent of §4.4: what its high-level actions are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum NavAgent {
    /// The primitive actions A⁰, one step each.
    Primitive,
    /// The earlier SODA's hard-coded macros: the open-loop TF macro, then the HC macro.
    Macros,
    /// The learned A¹ options: TF_ij, then the HC option of the winner where it ends.
    Options,
}

impl NavAgent {
    /// Every kind, in the order the figures list them.
    pub const ALL: [NavAgent; 3] = [NavAgent::Primitive, NavAgent::Macros, NavAgent::Options];

    /// Its place in [`Self::ALL`]: also its colour in every figure, so that an agent looks the
    /// same in Fig. 6, Fig. 9 and a sweep's bars.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            NavAgent::Primitive => "primitive",
            NavAgent::Macros => "macros",
            NavAgent::Options => "options",
        }
    }
}

impl std::fmt::Display for NavAgent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for NavAgent {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        NavAgent::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown agent `{s}`; use primitive, macros or options"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_is_the_place_in_all() {
        for (i, k) in NavAgent::ALL.into_iter().enumerate() {
            assert_eq!(k.index(), i, "{k}");
        }
    }

    #[test]
    fn names_round_trip_through_text_and_serde() {
        for k in NavAgent::ALL {
            assert_eq!(k.name().parse::<NavAgent>().unwrap(), k);
            let json = serde_json_like(k);
            assert_eq!(json, format!("\"{}\"", k.name()));
        }
        assert!("option".parse::<NavAgent>().unwrap_err().contains("primitive, macros or options"));
    }

    fn serde_json_like(k: NavAgent) -> String {
        #[derive(Serialize)]
        struct W {
            k: NavAgent,
        }
        let t = toml::to_string(&W { k }).unwrap();
        t.trim().trim_start_matches("k = ").to_owned()
    }
}
