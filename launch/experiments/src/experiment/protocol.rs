//! How big each experiment is: the paper's protocol, a quick one, and a tiny one for tests.

use super::Kind;
use serde::{Deserialize, Serialize};
use soda_shared::NavAgent;

/// The size of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Seconds: checks the files and the machinery, not the science.
    #[value(hide = true)]
    Test,
    /// Minutes on a 2-core machine, still showing the effect with meaningful error bars.
    Quick,
    /// The paper's protocol (§4.2–4.4).
    Paper,
}

impl Scale {
    pub fn name(self) -> &'static str {
        match self {
            Scale::Test => "test",
            Scale::Quick => "quick",
            Scale::Paper => "paper",
        }
    }
}

/// The sizes and choices of one experiment at one scale.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Protocol {
    /// G: networks babbled; each unit uses one.
    pub networks: u32,
    /// Primitive steps of babbling per network. The paper does not give its babbling length;
    /// ours is long enough for the GNG to reach its unit cap (λ = 200 signals per insertion).
    pub babble_steps: u64,
    /// Babble over TF options (ACES) instead of primitive actions.
    pub babble_options: bool,
    /// Navigation: the agents compared, in plot order.
    pub agents: Vec<NavAgent>,
    /// Navigation: T, trials of each agent on each network.
    pub trials: u32,
    /// Episodes of each navigation trial, or of each learned TF / HC option.
    pub episodes: u32,
    /// TF / HC: runs of the hard-coded macro per condition.
    pub macro_runs: u32,
    /// TF / HC: the learned option's last episodes compared with the macro's runs.
    pub compare_last: u32,
    /// HC: the N of the Top-N states tried (the paper: 3, 4, 5).
    pub top_ns: Vec<usize>,
    /// Navigation: episodes averaged into one point of a learning curve.
    pub curve_window: usize,
    /// Navigation: the step limit of an episode, when the scale shortens the paper's.
    pub timeout_override: Option<u64>,
    /// The GNG's unit cap, when the scale changes the preset's 100. The paper does not give
    /// its networks' size.
    pub max_units: Option<usize>,
    /// Navigation: `hc.max_steps`, the step limit of a learned HC option (not in the paper;
    /// see `HcConfig::max_steps`). The TF and HC experiments keep the paper's rule.
    pub hc_max_steps: Option<u32>,
}

impl Protocol {
    pub fn new(kind: Kind, scale: Scale) -> Self {
        let nav_agents = |k: Kind| -> Vec<NavAgent> {
            match k {
                Kind::Aces => vec![NavAgent::Primitive, NavAgent::Options],
                _ => NavAgent::ALL.to_vec(),
            }
        };
        let base = Protocol {
            networks: 1,
            babble_steps: 50_000,
            babble_options: kind == Kind::Aces,
            agents: Vec::new(),
            trials: 1,
            episodes: 0,
            macro_runs: 0,
            compare_last: 0,
            top_ns: Vec::new(),
            curve_window: 1,
            timeout_override: None,
            max_units: None,
            // Measured in-process (T-maze, 35 units, 5 networks × 3 trials × 200 episodes, the
            // last 10 %): options 1315 steps with a limit of 50, 3162 without (5 of 15 trials
            // still near the 10,000 timeout, each decision there often a 300–1500-step HC
            // spinning in place); a limit of 100 left 2 of 15 trials near the timeout.
            hc_max_steps: if matches!(kind, Kind::Tmaze | Kind::Aces) { Some(50) } else { None },
        };
        match (kind, scale) {
            // §4.2: 2000 episodes from each place, 100 open-loop runs, the last 100 compared.
            (Kind::Tf, Scale::Paper) => Protocol { episodes: 2000, macro_runs: 100, compare_last: 100, ..base },
            // The TF experiment takes seconds even at the paper's size: quick is the paper's.
            (Kind::Tf, Scale::Quick) => Protocol { episodes: 2000, macro_runs: 100, compare_last: 100, ..base },
            (Kind::Tf, Scale::Test) => {
                Protocol { babble_steps: 3000, episodes: 6, macro_runs: 4, compare_last: 3, ..base }
            }
            // §4.3: 2000 episodes per feature and Top-N; 100 hard-coded runs; last 100 compared.
            (Kind::Hc, Scale::Paper) => {
                Protocol { episodes: 2000, macro_runs: 100, compare_last: 100, top_ns: vec![3, 4, 5], ..base }
            }
            // A few minutes at the paper's size: quick is the paper's.
            (Kind::Hc, Scale::Quick) => {
                Protocol { episodes: 2000, macro_runs: 100, compare_last: 100, top_ns: vec![3, 4, 5], ..base }
            }
            (Kind::Hc, Scale::Test) => {
                Protocol { babble_steps: 3000, episodes: 4, macro_runs: 3, compare_last: 2, top_ns: vec![3, 4], ..base }
            }
            // §4.4: 10 networks × 5 trials × 1000 episodes for each agent.
            (Kind::Tmaze | Kind::Aces, Scale::Paper) => Protocol {
                networks: 10,
                babble_steps: if kind == Kind::Aces { 200_000 } else { 50_000 },
                agents: nav_agents(kind),
                trials: 5,
                episodes: 1000,
                curve_window: 10,
                ..base
            },
            // 35 units: measured in-process over 5 networks × 3 trials × 200 episodes (30,000
            // babbling steps, HC limit 50, the last 10 %): options 1315, macros 5423, primitive
            // 9159 steps. With 100 units neither abstraction had learned by episode 200 (both
            // above 9000). With 10,000 babbling steps (about 50 units; the walk from the start
            // is short) whole networks failed: on 2 of 3, no agent's last 20 episodes averaged
            // under 7000 steps. Through the pipeline, 4 × 3 × 200 episodes took 270 s and left
            // macros and primitive only 52 steps clear of overlapping; 300 episodes let the
            // macros fall further (they were still falling steeply at 200).
            (Kind::Tmaze, Scale::Quick) => Protocol {
                networks: 4,
                babble_steps: 30_000,
                max_units: Some(35),
                agents: nav_agents(kind),
                trials: 3,
                episodes: 300,
                curve_window: 5,
                ..base
            },
            // Measured: 265 s on the 2-core machine. With the agents of this version no episode of
            // either agent reached the goal within the 30,000-step timeout (nor with 30 episodes
            // and 100,000 babbling steps): the effect needs more episodes than a quick run has.
            (Kind::Aces, Scale::Quick) => Protocol {
                networks: 1,
                babble_steps: 10_000,
                agents: nav_agents(kind),
                trials: 3,
                episodes: 300,
                curve_window: 10,
                ..base
            },
            (Kind::Tmaze | Kind::Aces, Scale::Test) => Protocol {
                networks: 1,
                babble_steps: 3000,
                agents: nav_agents(kind),
                trials: 1,
                episodes: 3,
                curve_window: 1,
                timeout_override: Some(400),
                ..base
            },
        }
    }
}
