//! `--variant NAME`: a named, documented bundle of `--set`s that departs from the paper's
//! protocol on purpose.
//!
//! `--scale paper` carries nothing the paper contradicts ([`super::deviation`]). Where the
//! paper's rule as written is not what we want to run (say, to compare against it), the change
//! is one of these variants: each is exactly the `--set`s of [`Variant::sets`], applied after
//! the scale and before any `--set` of the command line, recorded in `manifest.json` (under
//! `config.variants`, so `--resume` compares it) and named in `summary.md`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A named departure from the paper's protocol (`--variant NAME`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, JsonSchema, clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// `agent.hc.max_steps=50`: a learned HC option is cut off after 50 primitive steps (a
    /// truncation: its learner bootstraps). The paper's only HC termination is Eq. 4; read as the
    /// mean of |Δf| (`agent.hc.stop_rule = "mean_abs"`), an untrained HC that spins in place
    /// changes its feature by about 4 × c_stop a step and so never meets it, holding one
    /// navigation decision for hundreds of steps.
    #[value(name = "hc-cap-50")]
    #[serde(rename = "hc-cap-50")]
    HcCap50,
    /// `agent.tf.stall_terminates=true`: a stalled step also ends a TF option and the open-loop
    /// TF macro. The paper's Eq. 1 ends them only when their prototype stops winning; a robot
    /// pressed against a wall (the simulator undoes a colliding move whole, as Stage does) sees
    /// the same scan every tick, so under Eq. 1 alone its option lasts until the episode's timeout.
    TfStallEnds,
    /// `agent.{nav,tf,hc}.sarsa.trace_decay=per_step`: after a decision of k primitive steps
    /// the traces decay by (λγ)^k, as if λ applied at every step, instead of λ·γ^k once per
    /// decision. The paper gives λ = 0.9 but not how traces decay across an option; this is
    /// the other reading (ours is per decision).
    TracePerStep,
    /// `agent.nav.reward_stall=-7`: a stalled step is rewarded −1 for the step plus −6 for the
    /// stall, instead of −6 in place of the step's −1. The paper lists "−1 for taking a step,
    /// −6 for stalling" without saying whether the two add; this is the other reading.
    StallRewardAdds,
    /// `agent.hc.ends_outside=true`: a learned HC option also ends (terminally) on a step where
    /// its unit no longer wins, as the options framework ends an option outside its initiation
    /// set. The paper's only HC termination is Eq. 4, so HC_i may climb on into a neighbour's
    /// neighbourhood.
    HcEndsOutside,
    /// `sim.motor_noise.k_vv`, `k_vw`, `k_wv` and `k_ww` halved: Eq. 6's constants (0.1, 0.1,
    /// 0.2, 0.1) become (0.05, 0.05, 0.1, 0.05). Read as standard deviations in SI units, the paper's heading noise at
    /// 0.5 m/s (0.1 rad/s) is about three times TF's whole corrective turn (c_TF·u² = 2°/s); a
    /// sensitivity to that reading, not a reading of its own.
    MotorNoiseHalf,
}

impl Variant {
    /// Every variant, in the order `--help` lists them.
    pub const ALL: [Variant; 6] = [
        Variant::HcCap50,
        Variant::TfStallEnds,
        Variant::TracePerStep,
        Variant::StallRewardAdds,
        Variant::HcEndsOutside,
        Variant::MotorNoiseHalf,
    ];

    /// The name `--variant` takes and the manifest records.
    pub fn name(self) -> &'static str {
        match self {
            Variant::HcCap50 => "hc-cap-50",
            Variant::TfStallEnds => "tf-stall-ends",
            Variant::TracePerStep => "trace-per-step",
            Variant::StallRewardAdds => "stall-reward-adds",
            Variant::HcEndsOutside => "hc-ends-outside",
            Variant::MotorNoiseHalf => "motor-noise-half",
        }
    }

    /// The `--set PATH=VALUE`s the variant stands for, in order.
    pub fn sets(self) -> &'static [&'static str] {
        match self {
            Variant::HcCap50 => &["agent.hc.max_steps=50"],
            Variant::TfStallEnds => &["agent.tf.stall_terminates=true"],
            Variant::TracePerStep => &[
                "agent.nav.sarsa.trace_decay=\"per_step\"",
                "agent.tf.sarsa.trace_decay=\"per_step\"",
                "agent.hc.sarsa.trace_decay=\"per_step\"",
            ],
            Variant::StallRewardAdds => &["agent.nav.reward_stall=-7"],
            Variant::HcEndsOutside => &["agent.hc.ends_outside=true"],
            Variant::MotorNoiseHalf => &[
                "sim.motor_noise.k_vv=0.05",
                "sim.motor_noise.k_vw=0.05",
                "sim.motor_noise.k_wv=0.1",
                "sim.motor_noise.k_ww=0.05",
            ],
        }
    }

    /// One line: what the variant changes and why, for `summary.md`.
    pub fn summary(self) -> &'static str {
        match self {
            Variant::HcCap50 => {
                "a learned HC option is cut off after 50 steps; the paper's only HC termination is Eq. 4, under which an \
                 untrained HC spinning in place can hold one navigation decision for hundreds of steps"
            }
            Variant::TfStallEnds => {
                "a stalled step also ends a TF option and the TF macro; the paper's Eq. 1 ends them only when their \
                 prototype stops winning, so a robot pressed against a wall keeps its option until the timeout"
            }
            Variant::TracePerStep => {
                "traces decay by (λγ)^k after a decision of k steps (λ at every step) instead of λ·γ^k once per decision"
            }
            Variant::StallRewardAdds => {
                "a stalled step is rewarded −7 (−1 for the step, −6 for the stall) instead of −6"
            }
            Variant::HcEndsOutside => {
                "a learned HC option also ends where its unit stops winning; the paper's only HC termination is Eq. 4"
            }
            Variant::MotorNoiseHalf => "Eq. 6's four noise constants are halved, a sensitivity to their units",
        }
    }
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The `--set`s of `variants`, in order (each variant's bundle whole, then the next).
pub(crate) fn sets_of(variants: &[Variant]) -> Vec<String> {
    variants.iter().flat_map(|v| v.sets().iter().map(|s| (*s).to_owned())).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    #[test]
    fn names_are_the_cli_the_serde_and_the_display_names() {
        for v in Variant::ALL {
            assert_eq!(v.to_possible_value().unwrap().get_name(), v.name());
            assert_eq!(serde_json::to_value(v).unwrap(), serde_json::Value::String(v.name().into()));
            assert_eq!(v.to_string(), v.name());
            assert!(!v.sets().is_empty());
        }
        assert_eq!(Variant::value_variants().len(), Variant::ALL.len());
    }

    #[test]
    fn each_variant_is_its_sets_and_changes_the_config() {
        use crate::experiment::{Kind, RunConfig, Scale, overrides};
        for v in Variant::ALL {
            let paper = RunConfig::new(Kind::Tmaze, Scale::Paper, 1);
            let by_sets = overrides::apply(paper.clone(), &sets_of(&[v])).unwrap();
            assert_ne!(by_sets, paper, "{v} changes nothing at paper scale");
            let by_variant = paper.with_variants(&[v]).unwrap();
            assert_eq!(RunConfig { variants: Vec::new(), ..by_variant.clone() }, by_sets);
            assert_eq!(by_variant.variants, vec![v]);
        }
        let c = RunConfig::new(Kind::Tmaze, Scale::Paper, 1).with_variants(&[Variant::HcCap50]).unwrap();
        assert_eq!(c.agent.hc.max_steps, Some(50));
    }
}
