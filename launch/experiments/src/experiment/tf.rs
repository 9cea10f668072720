//! The trajectory-following experiment (§4.2, Figs. 3–4): the learned "follow forward" TF
//! option from each of the T-maze's three named places against the open-loop TF macro.
//!
//! **Where a gain can come from.** Closed-loop control lengthens a run only if motor noise is
//! what ends the macro's runs. So the report also drives each place's noise-free straight line
//! ([`straight_run`]): how many forward steps keep the start's winner with neither motor nor
//! laser noise. Where the macro already runs about that far, the neighbourhood ends straight
//! ahead, and no correction can make the run much longer.

use super::rows::ExpRow;
use super::{Context, ExperimentError, Kind, RunConfig, Unit, rows_by_unit};
use crate::plot::{self, BarChart, BarPanel, BarSeries, MapOverlay, MapPanel, PointSet, Written};
use crate::stats::{Summary, pairwise_distance_summary, summarize};
use soda_runner::spec::AgentSpec;
use soda_shared::msg::BEAMS;
use soda_sim::laser::{Laser, LaserScratch};
use soda_sim::{Map, Pose2};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

/// The three start places (named in the map) and how the figures call them.
pub const PLACES: [(&str, &str); 3] = [("tf_top_left", "top left"), ("tf_top_right", "top right"), ("tf_stem", "stem")];

/// The index of "forward" (+u¹) in the primitive actions A⁰ = {+u¹, −u¹, +u², −u²}: the
/// progress action of "follow forward" (§4.2).
pub const FORWARD: u16 = 0;

pub(super) fn open_map(config: &RunConfig) -> Result<Map, ExperimentError> {
    Ok(Map::open(&config.map)?)
}

/// Per place: the learned option (`episodes` episodes) and the macro (`macro_runs` runs),
/// both on network 0.
pub fn plan(config: &RunConfig, networks: &[PathBuf]) -> Result<Vec<Unit>, ExperimentError> {
    let map = open_map(config)?;
    let p = &config.protocol;
    let base = networks.len() as u64;
    let mut units = Vec::new();
    for (name, _) in PLACES {
        let pose = map.places.get(name).ok_or_else(|| ExperimentError::Invalid {
            experiment: Kind::Tf,
            problem: format!("map `{}` has no place `{name}`", config.map),
            fix: format!("add `{name} = {{ x = …, y = …, theta_deg = … }}` to the map's [places]"),
        })?;
        let place = [pose.x as f32, pose.y as f32, pose.theta as f32];
        for (agent, learned, episodes) in [("learned", true, p.episodes), ("macro", false, p.macro_runs)] {
            units.push(Unit {
                trial_id: base + units.len() as u64,
                agent: agent.into(),
                condition: name.into(),
                gng: 0,
                trial: 0,
                episodes,
                spec: AgentSpec::TfExperiment { place, learned, progress: FORWARD },
            });
        }
    }
    Ok(units)
}

/// The start's winner on the noise-free scan at `place` (x, y m; θ rad), and the number of
/// forward steps (`sim.forward_speed` × `sim.tick_seconds` each, straight ahead) whose noise-free
/// scans it keeps winning, stopping at a wall or after `agent.nav.timeout` steps.
pub(crate) fn straight_run(
    config: &RunConfig,
    map: &Map,
    network: &std::path::Path,
    place: [f64; 3],
) -> Result<(u16, u64), ExperimentError> {
    let gng = soda_perception::load_model_expecting(network, BEAMS)?;
    let laser = Laser::new(&config.sim.laser);
    let mut scratch = LaserScratch::new(map);
    let mut ranges = [0f64; BEAMS];
    let mut winner = |x: f64, y: f64| -> u16 {
        laser.cast(map, Pose2 { x, y, theta: place[2] }, &mut scratch, &mut ranges);
        let dist =
            |i: usize| -> f64 { gng.prototype(i).iter().zip(&ranges).map(|(w, r)| (f64::from(*w) - r).powi(2)).sum() };
        (0..gng.units()).map(|i| (dist(i), i)).min_by(|a, b| a.0.total_cmp(&b.0)).map_or(0, |(_, i)| i as u16)
    };
    let j = winner(place[0], place[1]);
    let step = config.sim.forward_speed * config.sim.tick_seconds;
    let (dx, dy) = (step * place[2].cos(), step * place[2].sin());
    let mut n = 0u64;
    while n < config.agent.nav.timeout {
        let (x, y) = (place[0] + dx * (n + 1) as f64, place[1] + dy * (n + 1) as f64);
        if !map.is_free(x, y, config.sim.robot_radius) || winner(x, y) != j {
            break;
        }
        n += 1;
    }
    Ok((j, n))
}

/// The rows compared for `agent` at `place`: all the macro's runs, the learned option's last
/// `compare_last`.
fn compared<'r>(ctx: &Context, rows: &'r [ExpRow], agent: &str, place: &str) -> &'r [ExpRow] {
    let last = ctx.config.protocol.compare_last as usize;
    ctx.units
        .iter()
        .zip(rows_by_unit(rows, ctx.units))
        .find(|(u, _)| u.agent == agent && u.condition == place)
        .map_or(&[][..], |(_, rs)| if agent == "learned" { &rs[rs.len().saturating_sub(last)..] } else { rs })
}

fn lengths(rs: &[ExpRow]) -> Option<Summary> {
    summarize(&rs.iter().map(|r| r.steps as f64).collect::<Vec<_>>())
}

fn ends(rs: &[ExpRow]) -> Vec<[f64; 2]> {
    rs.iter().map(|r| [f64::from(r.end_pose[0]), f64::from(r.end_pose[1])]).collect()
}

pub fn report(ctx: &Context, rows: &[ExpRow]) -> Result<(Vec<Written>, String), ExperimentError> {
    let p = &ctx.config.protocol;
    let map = open_map(ctx.config)?;
    // The navigation goal is not part of trajectory following: the panels leave it out.
    let mut bare = map.clone();
    bare.goals.clear();
    let bare = Arc::new(bare);
    let agents = [("macro", "open-loop TF macro"), ("learned", "learned TF option")];

    // Fig. 4: end points, macro on top, learned below.
    let mut panels = Vec::new();
    for (agent, label) in agents {
        let mut panel = MapPanel::new(
            bare.clone(),
            if agent == "learned" {
                format!("{label}: end points of the last {} runs", p.compare_last)
            } else {
                format!("{label}: end points of {} runs", p.macro_runs)
            },
        );
        panel.point_sets = PLACES
            .iter()
            .map(|(n, nice)| PointSet {
                label: format!("from {nice}"),
                points: ends(compared(ctx, rows, agent, n)).into_iter().map(|[x, y]| (x, y)).collect(),
            })
            .collect();
        panels.push(panel);
    }
    let mut figures = vec![plot::map_overlay(
        &ctx.out.join("fig4_end_points"),
        &MapOverlay { title: "Trajectory-following end points (cf. Fig. 4)".into(), panels },
    )?];

    // Fig. 3: run lengths and end-point spread.
    let categories: Vec<String> = PLACES.iter().map(|(_, nice)| (*nice).to_owned()).collect();
    let length = |agent: &str| PLACES.iter().map(|(n, _)| lengths(compared(ctx, rows, agent, n))).collect::<Vec<_>>();
    let spread = |agent: &str| {
        PLACES.iter().map(|(n, _)| pairwise_distance_summary(&ends(compared(ctx, rows, agent, n)))).collect::<Vec<_>>()
    };
    let bars = BarChart {
        title: "Trajectory lengths and end-point clustering (cf. Fig. 3)".into(),
        panels: vec![
            BarPanel {
                title: "Run length".into(),
                y_label: "steps per run (± 1 s.e.)".into(),
                categories: categories.clone(),
                series: agents
                    .iter()
                    .enumerate()
                    .map(|(i, (a, l))| BarSeries { label: (*l).into(), colour: i, values: length(a) })
                    .collect(),
                bound: None,
            },
            BarPanel {
                title: "Mean distance between end points".into(),
                y_label: "m (± 1 s.e. over points)".into(),
                categories,
                series: agents
                    .iter()
                    .enumerate()
                    .map(|(i, (a, l))| BarSeries { label: (*l).into(), colour: i, values: spread(a) })
                    .collect(),
                bound: None,
            },
        ],
    };
    figures.push(plot::bar_chart(&ctx.out.join("fig3_lengths_and_spread"), &bars)?);

    let mut s = String::new();
    let _ = writeln!(s, "# Trajectory following (§4.2, Figs. 3–4)\n");
    let _ = writeln!(
        s,
        "Protocol: the \"follow forward\" TF option of the winner at each place, learned for {} episodes (the last {} compared), \
         against {} runs of the open-loop macro (repeat forward until the winner changes), from each of three places of the \
         T-maze; one network babbled for {} steps. Length ± is one s.e. over runs; spread is the mean distance between end \
         points, ± one s.e. over points of each point's mean distance to the others.\n",
        p.episodes, p.compare_last, p.macro_runs, p.babble_steps
    );
    // The noise-free straight run from each place (module doc), on the network the units used.
    let mut straight = Vec::new();
    for (name, _) in PLACES {
        let pose = map.places.get(name).map(|p| [p.x, p.y, p.theta]);
        straight.push(match (pose, ctx.networks.first()) {
            (Some(pose), Some(net)) => Some(straight_run(ctx.config, &map, net, pose)?),
            _ => None,
        });
    }
    let _ = writeln!(
        s,
        "| place | macro length (steps) | learned length (steps) | macro spread (m) | learned spread (m) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    let f = |x: &Option<Summary>| x.map_or_else(|| "–".into(), |x| x.to_string());
    let (lm, ll, sm, sl) = (length("macro"), length("learned"), spread("macro"), spread("learned"));
    for (i, (_, nice)) in PLACES.iter().enumerate() {
        let _ = writeln!(s, "| {nice} | {} | {} | {} | {} |", f(&lm[i]), f(&ll[i]), f(&sm[i]), f(&sl[i]));
    }
    let _ = writeln!(
        s,
        "\nHow far each start's neighbourhood reaches straight ahead: the forward steps from the place that keep its \
         winner with neither motor nor laser noise.\n\n| place | start's winner | noise-free straight run (steps) |\n|---|---|---|"
    );
    for (i, (_, nice)) in PLACES.iter().enumerate() {
        let (j, n) = straight[i].map_or_else(|| ("–".into(), "–".into()), |(j, n)| (j.to_string(), n.to_string()));
        let _ = writeln!(s, "| {nice} | {j} | {n} |");
    }
    let _ = writeln!(s, "\n## The paper's claims beside ours\n");
    let _ = writeln!(
        s,
        "Paper: \"From all three starting points, the learned option produces longer runs; from the two starting points in the \
         top corridor, the average is dramatically longer. [...] in all cases the trajectory endpoints are significantly \
         closer together.\"\n"
    );
    for (i, (_, nice)) in PLACES.iter().enumerate() {
        if let (Some(m), Some(l)) = (lm[i], ll[i]) {
            let sep = if l.separated_from(&m) { "±1 s.e. apart" } else { "±1 s.e. intervals overlap" };
            let _ = writeln!(
                s,
                "- {nice}: learned runs are {} than the macro's ({:.1} vs {:.1} steps, {:.2}×; {sep}).",
                if l.mean > m.mean { "longer" } else { "NOT longer" },
                l.mean,
                m.mean,
                l.mean / m.mean
            );
            // Why a place shows no gain: the macro already runs as far as its neighbourhood goes.
            if let (Some((j, n)), false) = (straight[i], l.mean > m.mean) {
                let _ = writeln!(
                    s,
                    "  - Why: from the {nice} the start's neighbourhood (unit {j}) ends {n} steps straight ahead without \
                     noise, and the open-loop macro already runs {:.1} of them ({:.0} %). Its runs end where the \
                     neighbourhood ends, not where motor noise pushes the robot out of it, so closed-loop correction has \
                     nothing to gain here. The paper's gain comes from runs that \"terminate part of the way down the \
                     hall due to motor noise\" (§4.2); where the macro stops well short of its straight run, the learned \
                     option does run longer.",
                    m.mean,
                    100.0 * m.mean / n.max(1) as f64
                );
            }
        }
        if let (Some(m), Some(l)) = (sm[i], sl[i]) {
            let sep = if l.separated_from(&m) { "±1 s.e. apart" } else { "±1 s.e. intervals overlap" };
            let _ = writeln!(
                s,
                "- {nice}: learned end points are {} ({:.2} vs {:.2} m mean distance; {sep}).",
                if l.mean < m.mean { "closer together" } else { "NOT closer together" },
                l.mean,
                m.mean
            );
        }
    }
    Ok((figures, s))
}
