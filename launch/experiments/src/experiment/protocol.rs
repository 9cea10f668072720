//! How big each experiment is: the paper's protocol, a quick one, and a tiny one for tests.

use super::Kind;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use soda_shared::NavAgent;

/// The size of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, clap::ValueEnum)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Protocol {
    /// G: networks babbled; each unit uses one.
    pub networks: u32,
    /// Primitive steps of babbling per network. The paper does not give its babbling length;
    /// ours is long enough for the GNG to reach its unit cap (λ = 200 signals per insertion).
    pub babble_steps: u64,
    /// Babble over TF options (ACES) instead of primitive actions.
    pub babble_options: bool,
    /// Navigation: the agents compared, in plot order (`primitive`, `macros`, `options`).
    #[schemars(with = "Vec<String>")]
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
}

/// Fields that `Protocol` once had and that now live in the configs they set: `--set` names
/// the field to use instead (each scale sets it in `RunConfig::new`).
pub const MOVED: [(&str, &str); 3] = [
    ("protocol.hc_max_steps", "agent.hc.max_steps"),
    ("protocol.max_units", "gng.max_units"),
    ("protocol.timeout_override", "agent.nav.timeout"),
];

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
            // 35 units (`RunConfig::new`): measured in-process over 5 networks × 3 trials × 200
            // episodes (30,000 babbling steps, the former HC limit of 50, the last 10 %): options 1315, macros
            // 5423, primitive 9159 steps. With 100 units neither abstraction had learned by
            // episode 200 (both above 9000). With 10,000 babbling steps (about 50 units; the walk
            // from the start is short) whole networks failed: on 2 of 3, no agent's last 20
            // episodes averaged under 7000 steps. Through the pipeline, 4 × 3 × 200 episodes took
            // 270 s and left macros and primitive only 52 steps clear of overlapping; 300 episodes
            // let the macros fall further (they were still falling steeply at 200).
            (Kind::Tmaze, Scale::Quick) => Protocol {
                networks: 4,
                babble_steps: 30_000,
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
                ..base
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::RunConfig;

    /// FNV-1a, 64 bits.
    fn fnv(text: &str) -> u64 {
        text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
    }

    /// The map and the sim, agent and GNG configs of every experiment at every scale, as
    /// hashes of their JSON. Taken before the protocol's `hc_max_steps`, `max_units` and
    /// `timeout_override` moved into `RunConfig::new`: each scale still resolves to the same
    /// configs, so the same results. A deliberate change of a default changes these too:
    /// print the new ones with `SODA_PRINT_CONFIG_HASHES=1` and say why in the commit. (ACES moved
    /// to the real building, `aces3`, on purpose; every scale dropped the HC step cap and the TF
    /// stall rule, which the paper's Eqs. 1 and 4 do not have, on purpose: they are variants; the
    /// quick navigation runs keep the stall rule as their default variant; results version 3 read
    /// Eq. 4 as the signed mean change and halved σ, on purpose, and added the readings' fields. A field added unset,
    /// as `agent.hc.forward_factor` was, changes the JSON and so the hashes, not the results.)
    #[test]
    fn each_scale_resolves_to_the_configs_it_always_had() {
        let want: [(Kind, Scale, u64); 12] = PINNED;
        for (kind, scale, hash) in want {
            let c = RunConfig::new(kind, scale, 1);
            let text = format!(
                "{}\n{}\n{}\n{}",
                c.map,
                serde_json::to_string(&c.sim).unwrap(),
                serde_json::to_string(&c.agent).unwrap(),
                serde_json::to_string(&c.gng).unwrap()
            );
            if std::env::var_os("SODA_PRINT_CONFIG_HASHES").is_some() {
                println!("(Kind::{kind:?}, Scale::{scale:?}, 0x{:016x}),", fnv(&text));
                continue;
            }
            assert_eq!(fnv(&text), hash, "{kind} {scale:?} resolves to another config:\n{text}");
        }
        let tmaze = |s| RunConfig::new(Kind::Tmaze, s, 1);
        assert_eq!(tmaze(Scale::Quick).gng.max_units, 35);
        assert_eq!(tmaze(Scale::Paper).gng.max_units, 100);
        assert_eq!(tmaze(Scale::Test).agent.nav.timeout, 400);
        assert_eq!(RunConfig::new(Kind::Aces, Scale::Paper, 1).agent.nav.timeout, 30_000);
        for kind in [Kind::Tf, Kind::Hc, Kind::Tmaze, Kind::Aces] {
            for scale in [Scale::Test, Scale::Quick, Scale::Paper] {
                let c = RunConfig::new(kind, scale, 1);
                assert_eq!(c.agent.hc.max_steps, None, "{kind} {scale:?}: Eq. 4 alone");
                // Eq. 1 alone, but for the quick navigation runs' default variant.
                let variant = RunConfig::scale_variants(kind, scale).contains(&crate::experiment::Variant::TfStallEnds);
                assert_eq!(c.agent.tf.stall_terminates, variant, "{kind} {scale:?}");
                assert_eq!(c.variants, RunConfig::scale_variants(kind, scale), "{kind} {scale:?}");
                assert!(!c.repeat_flags(&[]).contains("--variant"), "a scale's own variants are not repeated");
            }
        }
    }

    const PINNED: [(Kind, Scale, u64); 12] = [
        (Kind::Tf, Scale::Test, 0x0b15_5b99_a979_0623),
        (Kind::Tf, Scale::Quick, 0x0b15_5b99_a979_0623),
        (Kind::Tf, Scale::Paper, 0x0b15_5b99_a979_0623),
        (Kind::Hc, Scale::Test, 0x0b15_5b99_a979_0623),
        (Kind::Hc, Scale::Quick, 0x0b15_5b99_a979_0623),
        (Kind::Hc, Scale::Paper, 0x0b15_5b99_a979_0623),
        (Kind::Tmaze, Scale::Test, 0xeaf1_af68_7661_c91c),
        (Kind::Tmaze, Scale::Quick, 0x50ff_9506_8351_367d),
        (Kind::Tmaze, Scale::Paper, 0x0b15_5b99_a979_0623),
        (Kind::Aces, Scale::Test, 0xae63_5c02_eeb4_bd7d),
        (Kind::Aces, Scale::Quick, 0x2fef_bb5a_cfbf_9a4b),
        (Kind::Aces, Scale::Paper, 0x8824_8c94_fd8f_045e),
    ];
}
