//! The choices of ours in force for a run: what the paper says beside what the run does.
//!
//! Each entry is worked out from the resolved [`RunConfig`], so `manifest.json` and
//! `summary.md` name exactly the choices that shape the run's numbers. An entry is one of two
//! kinds ([`Stance`]): the paper is silent and we chose ([`Stance::Open`]), or the run departs
//! from what the paper states ([`Stance::Contradicts`]: only a `--variant` or a `--set` puts
//! one in force; `--scale paper` has none). A smaller protocol than the paper's is
//! [`Stance::Scale`].

use super::{Kind, Protocol, RunConfig, Scale};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use soda_shared::NavAgent;
use soda_shared::config::{Collision, GngParams, HcStopRule, HcWindowFill, TraceDecay};

/// How a choice stands against the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Stance {
    /// The paper does not say: the choice is ours.
    Open,
    /// The paper states otherwise: the run is not the paper's rule here.
    Contradicts,
    /// A smaller protocol than the paper's (`--scale quick`).
    Scale,
}

impl Stance {
    pub fn name(self) -> &'static str {
        match self {
            Stance::Open => "ours (the paper is silent)",
            Stance::Contradicts => "NOT the paper's rule",
            Stance::Scale => "smaller than the paper",
        }
    }
}

/// One choice of ours in force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Deviation {
    /// A short stable name, e.g. `hc_max_steps`.
    pub id: String,
    /// The config fields it lives in, as `--set` names them.
    pub fields: String,
    /// What the paper says (or that it says nothing).
    pub paper: String,
    /// What this run does.
    pub ours: String,
    pub stance: Stance,
}

fn dev(id: &str, fields: &str, paper: &str, ours: String, stance: Stance) -> Deviation {
    Deviation { id: id.into(), fields: fields.into(), paper: paper.into(), ours, stance }
}

/// Every choice of ours in force in `c`, most consequential first.
pub(crate) fn in_force(c: &RunConfig) -> Vec<Deviation> {
    let nav = matches!(c.experiment, Kind::Tmaze | Kind::Aces);
    let has = |a: NavAgent| nav && c.protocol.agents.contains(&a);
    let options = has(NavAgent::Options);
    let mut out = Vec::new();
    if c.protocol != Protocol::new(c.experiment, Scale::Paper) {
        let p = &c.protocol;
        let ours = if nav {
            format!(
                "{} network(s) × {} trial(s) × {} episodes per agent, {} babbling steps per network",
                p.networks, p.trials, p.episodes, p.babble_steps
            )
        } else {
            format!("{} episodes, {} macro runs, the last {} compared", p.episodes, p.macro_runs, p.compare_last)
        };
        out.push(dev(
            "scale",
            "protocol",
            "§4.2–4.4: 2000 episodes per TF/HC condition; navigation 10 networks × 5 trials × 1000 episodes",
            format!("`--scale {}`: {ours}", c.scale.name()),
            Stance::Scale,
        ));
    }
    // A learned HC option runs in the HC experiment and inside the options agent.
    if let (Some(m), true) = (c.agent.hc.max_steps, c.experiment == Kind::Hc || options) {
        out.push(dev(
            "hc_max_steps",
            "agent.hc.max_steps",
            "§3.4, Eq. 4 is a learned HC option's only termination",
            format!("a learned HC option is also cut off after {m} primitive steps (a truncation for its learner)"),
            Stance::Contradicts,
        ));
    }
    if c.experiment == Kind::Hc || options {
        let hc = &c.agent.hc;
        let stat = match hc.stop_rule {
            HcStopRule::MeanAbs => "Σ|Δf|/c_w, the mean size of the window's steps (the bars as printed)",
            HcStopRule::AbsMean => "|Σ Δf|/c_w = |f_t − f_{t−c_w}|/c_w, the size of the window's mean step",
            HcStopRule::Mean => "Σ Δf/c_w = (f_t − f_{t−c_w})/c_w, the window's signed mean step",
        };
        let fill = match hc.window_fill {
            HcWindowFill::Full => "once the window holds c_w steps",
            HcWindowFill::Partial => "from the first step, over the steps since the option began",
        };
        out.push(dev(
            "hc_stop_rule",
            "agent.hc.stop_rule, agent.hc.window_fill",
            "§3.4, Eq. 4: an HC option ends when \"the average step-to-step change in the feature value over a finite \
             moving window\" falls below c_stop; the printed sum is garbled (its index is not in the summand)",
            format!("Eq. 4 compares c_stop with {stat}, tested {fill}"),
            Stance::Open,
        ));
        if hc.ends_outside {
            out.push(dev(
                "hc_ends_outside",
                "agent.hc.ends_outside",
                "§3.4: Eq. 4 is a learned HC option's only termination",
                "a learned HC option also ends (terminally) on a step where its unit no longer wins".into(),
                Stance::Contradicts,
            ));
        }
    }
    // HC options and the HC macro run in the HC experiment and in the options and macros agents.
    let hc_runs = c.experiment == Kind::Hc || options || has(NavAgent::Macros);
    if let (Some(k), true) = (c.agent.hc.forward_factor, hc_runs) {
        out.push(dev(
            "hc_forward_factor",
            "agent.hc.forward_factor",
            "§4.1, §4.4: one motor interface, its forward speed doubled in ACES, serves every option",
            format!(
                "the HC options and the HC macro drive forward at {k} × sim.forward_speed ({} m/s)",
                k * c.sim.forward_speed
            ),
            Stance::Contradicts,
        ));
    }
    // TF options and macros run in the TF experiment, in babbling over options, and in the
    // macros and options agents.
    let tf_runs = c.experiment == Kind::Tf || c.protocol.babble_options || has(NavAgent::Macros) || options;
    if c.agent.tf.stall_terminates && tf_runs {
        out.push(dev(
            "tf_stall_terminates",
            "agent.tf.stall_terminates",
            "§3.3, Eq. 1: a TF option (and the open-loop macro) ends only when its prototype stops winning",
            "a stalled step also ends a TF option and the TF macro".into(),
            Stance::Contradicts,
        ));
    }
    if nav && (options || has(NavAgent::Macros)) {
        let ours = match c.agent.nav.sarsa.trace_decay {
            TraceDecay::PerDecision => {
                "after a decision of k primitive steps the traces decay by λ·γ^k (λ once per decision)"
            }
            TraceDecay::PerStep => "after a decision of k primitive steps the traces decay by (λγ)^k (λ at every step)",
        };
        out.push(dev(
            "trace_decay",
            "agent.nav.sarsa.trace_decay",
            "§4.4: Sarsa(λ) with λ = 0.9 over options; how traces decay across an option's k steps is not given",
            ours.into(),
            Stance::Open,
        ));
    }
    out.push(dev(
        "sarsa_traces",
        "agent.*.sarsa.trace_threshold",
        "§3.3, §4.2–4.4: tabular Sarsa(λ); the kind of trace and the end of an episode by timeout are not given",
        format!(
            "replacing traces, dropped below {}; a timeout is not a terminal state (the learner bootstraps from it)",
            c.agent.nav.sarsa.trace_threshold
        ),
        Stance::Open,
    ));
    if nav {
        let n = &c.agent.nav;
        let ours = if n.reward_stall == -6.0 && n.reward_step == -1.0 {
            "a stalled step is rewarded −6 in place of the step's −1".to_owned()
        } else {
            format!("a step is rewarded {}, a stalled step {} (in place of the step's)", n.reward_step, n.reward_stall)
        };
        out.push(dev(
            "stall_reward",
            "agent.nav.reward_stall",
            "§4.4: \"0 for reaching the goal, −1 for taking a step, −6 for stalling\", without saying whether the two add",
            ours,
            Stance::Open,
        ));
    }
    if c.experiment == Kind::Hc || has(NavAgent::Macros) {
        out.push(dev(
            "hc_macro",
            "agent.hc.macro_min_gain",
            "§2.1: the hard-coded HC samples the feature gradient on each step to decide which way to move; no details",
            format!(
                "each round takes every primitive action and its inverse (8 steps), then the best probe once more if it \
                 raised the feature by more than {} (9 steps a move), else stops",
                c.agent.hc.macro_min_gain
            ),
            Stance::Open,
        ));
    }
    if options {
        out.push(dev(
            "options_learners",
            "agent.tf, agent.hc",
            "§4.4: the options start untrained and learn during navigation; their learners' parameters are given only \
             for §4.2 and §4.3",
            format!(
                "the TF options learn as in §4.2 (Top-{}), the HC options as in §4.3 (Top-{})",
                c.agent.tf.top_n, c.agent.hc.top_n
            ),
            Stance::Open,
        ));
    }
    if c.experiment == Kind::Tf {
        out.push(dev(
            "tf_places",
            "map places tf_top_left, tf_top_right, tf_stem",
            "§4.2, Fig. 4: three start places marked with circles, one in each corridor, \"follow forward\" from each",
            if c.map == "tmaze" {
                "(0.6, 5.0) facing east, (9.4, 5.0) facing west, (5.0, 3.4) facing south, read off Fig. 4; the option \
                 of the place's winner"
                    .to_owned()
            } else {
                format!("the places of map `{}`; the option of the place's winner", c.map)
            },
            Stance::Open,
        ));
    }
    if c.experiment == Kind::Hc {
        out.push(dev(
            "hc_features",
            "the feature poses (`hc::VIEWS`)",
            "§4.3, Fig. 2: three learned features: the top corridor's view, that view turned 90° right, the intersection",
            format!(
                "the winners of the noise-free scans at {} (x, y m; heading °; the next-nearest prototype if one is taken)",
                super::hc::VIEWS
                    .iter()
                    .map(|(n, [x, y, d])| format!("{n} ({x}, {y}, {d})"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Stance::Open,
        ));
    }
    let laser = GngParams::soda_laser();
    let preset = if (GngParams { max_units: laser.max_units, ..c.gng.clone() }) == laser {
        "the values of Provost's PLASTK toolkit for laser scans (ε_b 0.05, ε_n 0.0006, λ 200, a_max 100, β 0.0005)"
    } else {
        "changed by --set from PLASTK's laser values (see `config.gng`)"
    };
    out.push(dev(
        "gng",
        "gng",
        "§2.1: a Growing Neural Gas (Fritzke 1995); its parameters and size are not given",
        format!("{preset}, at most {} units", c.gng.max_units),
        Stance::Open,
    ));
    out.push(dev(
        "feature_width",
        "gng.feature_width",
        "§2.1, §3.1: Gaussian features of the distance to each prototype; their width is not given",
        format!(
            "f = exp(−d²/2σ²) with σ = {} × the network's mean edge length (PLASTK's Gaussian activation: 0.5)",
            c.gng.feature_width
        ),
        Stance::Open,
    ));
    let walk = if c.protocol.babble_options {
        let stall = if c.agent.babble.stall_ends_option {
            ", each also ended by a stalled step"
        } else {
            ", each ended only by its own termination"
        };
        format!("a random walk over TF options (as §4.4 says for ACES){stall}")
    } else {
        format!(
            "a random primitive held for {}–{} ticks, a new one at once on a stall",
            c.agent.babble.min_hold, c.agent.babble.max_hold
        )
    };
    out.push(dev(
        "babbling",
        "agent.babble, protocol.babble_steps",
        "§2.1: a random walk over the primitive actions trains the GNG; its length and hold are not given",
        format!("{walk}; {} steps per network", c.protocol.babble_steps),
        Stance::Open,
    ));
    let m = &c.sim.motor_noise;
    out.push(dev(
        "motor_noise",
        "sim.motor_noise",
        "§4.1, Eq. 6: v̂ ~ N(v, k_vv|v| + k_vω|ω|), ω̂ ~ N(ω, k_ωv|v| + k_ωω|ω|) with k = (0.1, 0.1, 0.2, 0.1); the units \
         and whether the second argument is a standard deviation are not given",
        format!(
            "standard deviations in SI units (m/s, rad/s), k = ({}, {}, {}, {}), drawn every tick",
            m.k_vv, m.k_vw, m.k_wv, m.k_ww
        ),
        if (m.k_vv, m.k_vw, m.k_wv, m.k_ww) == (0.1, 0.1, 0.2, 0.1) { Stance::Open } else { Stance::Contradicts },
    ));
    let response = match c.sim.collision {
        Collision::Undo => "undone whole, turn included (Stage's rule)",
        Collision::KeepTurn => "undone but its turn kept",
    };
    out.push(dev(
        "robot_body",
        "sim.robot_radius, sim.collision",
        "§4.1: a Pioneer-like robot in Stage (a 0.44 × 0.38 m box, `pioneer.inc`); its footprint and how a collision \
         is resolved are not given",
        format!(
            "a disc of radius {} m; a move whose swept disc touches a wall is {response} and stalls",
            c.sim.robot_radius
        ),
        Stance::Open,
    ));
    let noise: Vec<String> =
        c.sim.laser.noise.iter().map(|s| format!("N(0, {} m) then rounding to {} m", s.sigma, s.round_to)).collect();
    out.push(dev(
        "laser_noise",
        "sim.laser.noise",
        "§4.1: Gaussian error and rounding applied alternately per beam, with no numbers",
        noise.join(", then "),
        Stance::Open,
    ));
    if c.experiment == Kind::Aces {
        out.push(dev(
            "tile_origin",
            "sim.tile_shift",
            "§4.4: \"a coarse tiling of the robot's x/y position into 10 m × 10 m squares\"; where the tiling starts is \
             not given",
            format!(
                "{} m tiles from the walls' lower-left corner, shifted by {} of a tile",
                c.sim.tile_size.unwrap_or(10.0),
                c.sim.tile_shift
            ),
            Stance::Open,
        ));
        out.push(dev(
            "aces_episodes",
            "protocol.episodes",
            "§4.4: the set-up is \"identical\" to the T-maze's; Fig. 9's episode count is not stated",
            format!("{} episodes per trial", c.protocol.episodes),
            Stance::Open,
        ));
        let map = match c.map.as_str() {
            "aces3" => {
                "the third floor (Radish \"aces3\", a grid from a public SLAM laser log); start and goal placed \
                        by analogy with Fig. 8"
                    .to_owned()
            }
            "aces" => "a hand-drawn office floor after Fig. 8".to_owned(),
            m => format!("map `{m}`"),
        };
        out.push(dev(
            "aces_map",
            "map",
            "§4.4, Fig. 8: the fourth floor of the ACES building, made by SLAM",
            map,
            Stance::Open,
        ));
    }
    out
}

/// The deviations as a Markdown section of `summary.md`.
pub fn markdown(c: &RunConfig, list: &[Deviation]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("## Choices of ours in force\n\n");
    if c.variants.is_empty() {
        s.push_str("Variants: none.");
    } else {
        s.push_str("Variants (`--variant`), each a bundle of `--set`s:\n");
        let defaults = RunConfig::scale_variants(c.experiment, c.scale);
        for v in &c.variants {
            let mut notes = Vec::new();
            if defaults.contains(v) {
                notes.push(format!("the default of `--scale {}`, not the paper's rule", c.scale.name()));
            }
            let sets: Vec<String> = v.sets().iter().map(|s| (*s).to_owned()).collect();
            if super::overrides::apply(c.clone(), &sets).ok().as_ref() != Some(c) {
                notes.push("changed again by a later --set".to_owned());
            }
            let notes = if notes.is_empty() { String::new() } else { format!(" ({})", notes.join("; ")) };
            let _ = write!(s, "\n- `{v}` (`{}`){notes}: {}.", v.sets().join("`, `"), v.summary());
        }
    }
    let contra = list.iter().filter(|d| d.stance == Stance::Contradicts).count();
    let smaller = list.iter().any(|d| d.stance == Stance::Scale);
    let verdict = match (contra, smaller) {
        (0, false) => {
            "This run follows every rule the paper states, at the paper's size; where the paper is silent the \
                       choice is ours (below)."
                .to_owned()
        }
        (0, true) => {
            "Nothing the paper states is changed, but the protocol is smaller than the paper's; where the paper \
                      is silent the choice is ours (below)."
                .to_owned()
        }
        (k, _) => format!(
            "{k} choice(s) below depart from a rule the paper states (marked NOT the paper's rule): this run is not the \
             paper's protocol."
        ),
    };
    let _ = writeln!(s, "\n\n{verdict}\n");
    let _ = writeln!(s, "| choice | the paper | this run | stance |");
    let _ = writeln!(s, "|---|---|---|---|");
    for d in list {
        let _ = writeln!(s, "| `{}` | {} | {} | {} |", d.fields, d.paper, d.ours, d.stance.name());
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::variant::Variant;

    const KINDS: [Kind; 4] = [Kind::Tf, Kind::Hc, Kind::Tmaze, Kind::Aces];

    #[test]
    fn paper_scale_carries_nothing_the_paper_contradicts() {
        for kind in KINDS {
            let c = RunConfig::new(kind, Scale::Paper, 1);
            let bad: Vec<_> = in_force(&c).into_iter().filter(|d| d.stance != Stance::Open).collect();
            assert!(bad.is_empty(), "{kind} at paper scale: {bad:?}");
            assert!(c.variants.is_empty(), "{kind}");
        }
    }

    #[test]
    fn a_variant_puts_its_departure_in_force_and_names_it() {
        let c = RunConfig::new(Kind::Tmaze, Scale::Paper, 1).with_variants(&[Variant::HcCap50]).unwrap();
        let list = in_force(&c);
        let cap = list.iter().find(|d| d.id == "hc_max_steps").expect("the cap is listed");
        assert_eq!(cap.stance, Stance::Contradicts);
        assert!(cap.ours.contains("50"), "{cap:?}");
        let md = markdown(&c, &list);
        assert!(
            md.contains("`hc-cap-50` (`agent.hc.max_steps=50`)") && md.contains("not the paper's protocol"),
            "{md}"
        );
        // The cap is of no consequence where no learned HC runs.
        let tf = RunConfig::new(Kind::Tf, Scale::Paper, 1).with_variants(&[Variant::HcCap50]).unwrap();
        assert!(in_force(&tf).iter().all(|d| d.id != "hc_max_steps"));
    }

    #[test]
    fn a_slower_hc_is_named_where_an_hc_runs() {
        let mut c = RunConfig::new(Kind::Aces, Scale::Quick, 1);
        c.agent.hc.forward_factor = Some(0.5);
        let d = in_force(&c).into_iter().find(|d| d.id == "hc_forward_factor").expect("listed");
        assert_eq!(d.stance, Stance::Contradicts);
        assert!(d.ours.contains("0.5 × sim.forward_speed (0.25 m/s)"), "{d:?}");
        let mut tf = RunConfig::new(Kind::Tf, Scale::Quick, 1);
        tf.agent.hc.forward_factor = Some(0.5);
        assert!(in_force(&tf).iter().all(|d| d.id != "hc_forward_factor"));
    }

    #[test]
    fn quick_scale_says_it_is_smaller_and_every_entry_is_filled() {
        for kind in KINDS {
            let list = in_force(&RunConfig::new(kind, Scale::Quick, 1));
            // The TF and HC experiments run the paper's protocol at quick scale too.
            let smaller = matches!(kind, Kind::Tmaze | Kind::Aces);
            assert_eq!(list[0].id == "scale", smaller, "{kind}");
            for d in &list {
                assert!(!d.paper.is_empty() && !d.ours.is_empty() && !d.fields.is_empty(), "{d:?}");
            }
        }
    }
}
