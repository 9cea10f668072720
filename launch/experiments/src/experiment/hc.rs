//! The hill-climbing experiment (§4.3, Figs. 2 and 5): learned HC options on three features
//! against the hard-coded HC macro.
//!
//! **Choosing the features.** Fig. 2's three are "the view seen when facing down the long upper
//! hallway", "the view turned 90° to the right from" it, and "a view seen in the middle of the
//! intersection". We take the GNG winner of the noise-free scan at three poses of the T-maze:
//! (1.0, 5.0) facing east down the top corridor, the same point facing south, and the centre
//! of the intersection (5.0, 5.0) facing south down the stem. If a pose's winner was already
//! taken, the next-nearest prototype that was not is used, so the three are distinct.

use super::rows::ExpRow;
use super::tf::open_map;
use super::{Context, ExperimentError, Kind, RunConfig, Unit, rows_by_unit};
use crate::plot::{self, BarChart, BarPanel, BarSeries, PolarPrototypes, Prototype, Written};
use crate::stats::{Summary, summarize};
use soda_runner::spec::AgentSpec;
use soda_shared::msg::BEAMS;
use soda_sim::Pose2;
use soda_sim::laser::{Laser, LaserScratch};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// The three views of Fig. 2: a name and a T-maze pose (x, y m; heading, degrees).
pub const VIEWS: [(&str, [f64; 3]); 3] =
    [("corridor", [1.0, 5.0, 0.0]), ("turned right", [1.0, 5.0, -90.0]), ("intersection", [5.0, 5.0, -90.0])];

/// The features chosen by the rule of the module doc, one per view.
pub(crate) fn choose_features(config: &RunConfig, network: &std::path::Path) -> Result<Vec<u16>, ExperimentError> {
    let map = open_map(config)?;
    let gng = soda_perception::load_model_expecting(network, soda_shared::msg::BEAMS)?;
    let laser = Laser::new(&config.sim.laser);
    let mut scratch = LaserScratch::new(&map);
    let mut ranges = [0f64; BEAMS];
    let mut chosen: Vec<u16> = Vec::new();
    for (name, [x, y, deg]) in VIEWS {
        laser.cast(&map, Pose2::from_degrees(x, y, deg), &mut scratch, &mut ranges);
        let mut order: Vec<(f64, usize)> = (0..gng.units())
            .map(|i| {
                let d: f64 = gng.prototype(i).iter().zip(&ranges).map(|(w, r)| (f64::from(*w) - r).powi(2)).sum();
                (d, i)
            })
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let pick = order.iter().map(|&(_, i)| i as u16).find(|i| !chosen.contains(i)).ok_or_else(|| {
            ExperimentError::Invalid {
                experiment: Kind::Hc,
                problem: format!(
                    "network {} has only {} units: none left for the {name} view",
                    network.display(),
                    gng.units()
                ),
                fix: "babble longer so the network grows".into(),
            }
        })?;
        chosen.push(pick);
    }
    Ok(chosen)
}

fn condition(feature: u16, top_n: Option<usize>) -> String {
    match top_n {
        Some(n) => format!("f{feature}_top{n}"),
        None => format!("f{feature}_macro"),
    }
}

/// Per feature: the learned option for each Top-N, and the macro.
pub fn plan(
    config: &RunConfig,
    networks: &[PathBuf],
) -> Result<(Vec<Unit>, BTreeMap<String, String>), ExperimentError> {
    let p = &config.protocol;
    let features = choose_features(config, &networks[0])?;
    let mut choices = BTreeMap::new();
    for ((name, pose), f) in VIEWS.iter().zip(&features) {
        choices.insert(
            format!("feature.{name}"),
            format!("{f} (winner of the noise-free scan at x {}, y {}, heading {}°)", pose[0], pose[1], pose[2]),
        );
    }
    let base = networks.len() as u64;
    let mut units = Vec::new();
    for &f in &features {
        let mut push = |agent: &str, top_n: Option<usize>, episodes: u32| {
            units.push(Unit {
                trial_id: base + units.len() as u64,
                agent: agent.into(),
                condition: condition(f, top_n),
                gng: 0,
                trial: 0,
                episodes,
                spec: AgentSpec::HcExperiment {
                    feature: f,
                    learned: top_n.is_some(),
                    top_n: top_n.unwrap_or(config.agent.hc.top_n),
                },
            });
        };
        for &n in &p.top_ns {
            push("learned", Some(n), p.episodes);
        }
        push("macro", None, p.macro_runs);
    }
    Ok((units, choices))
}

/// The rows compared for a condition: all the macro's, the learned option's last `compare_last`.
fn compared<'r>(ctx: &Context, rows: &'r [ExpRow], cond: &str) -> &'r [ExpRow] {
    let last = ctx.config.protocol.compare_last as usize;
    ctx.units
        .iter()
        .zip(rows_by_unit(rows, ctx.units))
        .find(|(u, _)| u.condition == cond)
        .map_or(&[][..], |(u, rs)| if u.agent == "learned" { &rs[rs.len().saturating_sub(last)..] } else { rs })
}

/// The features of the plan, in view order.
fn features(ctx: &Context) -> Vec<u16> {
    let mut out = Vec::new();
    for u in ctx.units {
        if let AgentSpec::HcExperiment { feature, .. } = u.spec
            && !out.contains(&feature)
        {
            out.push(feature);
        }
    }
    out
}

pub fn report(ctx: &Context, rows: &[ExpRow]) -> Result<(Vec<Written>, String), ExperimentError> {
    let p = &ctx.config.protocol;
    let feats = features(ctx);
    let names: Vec<String> = feats.iter().zip(VIEWS).map(|(f, (v, _))| format!("feature {f} ({v})")).collect();
    let mut series_keys: Vec<(String, Option<usize>)> = vec![("hard-coded HC macro".into(), None)];
    series_keys.extend(p.top_ns.iter().map(|&n| (format!("learned HC, Top-{n}"), Some(n))));
    let measure = |get: fn(&ExpRow) -> f64| -> Vec<BarSeries> {
        series_keys
            .iter()
            .enumerate()
            .map(|(i, (label, n))| BarSeries {
                label: label.clone(),
                colour: i,
                values: feats
                    .iter()
                    .map(|&f| summarize(&compared(ctx, rows, &condition(f, *n)).iter().map(get).collect::<Vec<_>>()))
                    .collect(),
            })
            .collect()
    };
    let lengths = measure(|r| r.steps as f64);
    let maxima = measure(|r| f64::from(r.max_feature));
    let bars = BarChart {
        title: "Effect of learning on hill climbing (cf. Fig. 5)".into(),
        panels: vec![
            BarPanel {
                title: "Episode length".into(),
                y_label: "steps (± 1 s.e.)".into(),
                categories: names.clone(),
                series: lengths.clone(),
                bound: None,
            },
            BarPanel {
                title: "Highest feature value in the episode".into(),
                y_label: "f_i (± 1 s.e.)".into(),
                categories: names.clone(),
                series: maxima.clone(),
                bound: Some(1.0),
            },
        ],
    };
    let mut figures = vec![plot::bar_chart(&ctx.out.join("fig5_hill_climbing"), &bars)?];

    let gng = soda_perception::load_model_expecting(&ctx.networks[0], soda_shared::msg::BEAMS)?;
    let prototypes = feats
        .iter()
        .zip(&names)
        .map(|(&f, name)| Prototype { label: name.clone(), ranges: gng.prototype(usize::from(f)).to_vec() })
        .collect();
    figures.push(plot::polar_prototypes(
        &ctx.out.join("fig2_prototypes"),
        &PolarPrototypes {
            title: "The three prototypes (cf. Fig. 2): robot at the origin facing up, 8 m range".into(),
            max_range: ctx.config.sim.laser.max_range,
            fov_deg: ctx.config.sim.laser.fov_deg,
            prototypes,
        },
    )?);

    let mut s = String::new();
    let _ = writeln!(s, "# Hill climbing (§4.3, Figs. 2 and 5)\n");
    let _ = writeln!(
        s,
        "Protocol: three features of one network babbled for {} steps, chosen as the winners at three poses (see `manifest.json`, \
         `choices`); for each, the learned HC option on Top-N states (N = {:?}) for {} episodes from random poses where the \
         feature wins (the last {} compared), and {} runs of the hard-coded macro (samples the gradient by trying actions). \
         ± is one s.e. over episodes.\n",
        p.babble_steps, p.top_ns, p.episodes, p.compare_last, p.macro_runs
    );
    for (k, v) in ctx.choices {
        let _ = writeln!(s, "- {k}: {v}");
    }
    let _ = writeln!(s, "\n| feature | agent | steps | highest feature value |");
    let _ = writeln!(s, "|---|---|---|---|");
    let f = |x: &Option<Summary>| x.map_or_else(|| "–".into(), |x| x.to_string());
    for (fi, name) in names.iter().enumerate() {
        for (si, (label, _)) in series_keys.iter().enumerate() {
            let _ =
                writeln!(s, "| {name} | {label} | {} | {} |", f(&lengths[si].values[fi]), f(&maxima[si].values[fi]));
        }
    }
    let _ = writeln!(s, "\n## The paper's claims beside ours\n");
    let _ = writeln!(
        s,
        "Paper: \"The learned HC options were able to achieve as high or higher activation than the hard-coded HC macro, using \
         many fewer steps per episode\"; Top-3, 4 and 5 showed \"no significant difference\".\n"
    );
    for (fi, name) in names.iter().enumerate() {
        let (Some(ml), Some(mm)) = (lengths[0].values[fi], maxima[0].values[fi]) else { continue };
        for si in 1..series_keys.len() {
            let (Some(l), Some(m)) = (lengths[si].values[fi], maxima[si].values[fi]) else { continue };
            let _ = writeln!(
                s,
                "- {name}, {}: {:.1} vs {:.1} steps ({}{}), highest value {:.3} vs {:.3} ({}).",
                series_keys[si].0,
                l.mean,
                ml.mean,
                if l.mean < ml.mean { "fewer steps" } else { "NOT fewer steps" },
                if l.separated_from(&ml) { ", ±1 s.e. apart" } else { ", ±1 s.e. intervals overlap" },
                m.mean,
                mm.mean,
                if m.mean >= mm.mean || !m.separated_from(&mm) {
                    "as high or higher within ±1 s.e."
                } else {
                    "LOWER, beyond ±1 s.e."
                }
            );
        }
    }
    Ok((figures, s))
}
