//! The navigation experiments (§4.4): the T-maze (Figs. 6–7) and ACES (Figs. 8–9).
//!
//! Each agent runs T trials on each of G babbled networks; the learning curve is steps per
//! episode, each point the mean over trials (± 1 s.e. over trials) of a window of episodes.

use super::rows::ExpRow;
use super::{Context, ExperimentError, Kind, RunConfig, Unit, rows_by_unit};
use crate::plot::{self, Curve, LearningCurves, Written};
use crate::stats::{Summary, learning_curve, summarize, tail_summary};
use soda_runner::spec::AgentSpec;
use soda_shared::NavAgent;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Every (agent, network, trial), agent-major so each agent's units are contiguous.
pub fn plan(config: &RunConfig, networks: &[PathBuf]) -> Vec<Unit> {
    let p = &config.protocol;
    let g_count = networks.len() as u32;
    let mut units = Vec::new();
    for &agent in &p.agents {
        let spec = AgentSpec::Nav(agent);
        for g in 0..g_count {
            for t in 0..p.trials {
                units.push(Unit {
                    trial_id: u64::from(g_count) + units.len() as u64,
                    agent: agent.name().into(),
                    condition: "-".into(),
                    gng: g,
                    trial: t,
                    episodes: p.episodes,
                    spec: spec.clone(),
                });
            }
        }
    }
    units
}

/// Steps per episode of each trial of `agent`, in plan order.
fn series(ctx: &Context, rows: &[ExpRow], agent: NavAgent) -> Vec<Vec<f64>> {
    ctx.units
        .iter()
        .zip(rows_by_unit(rows, ctx.units))
        .filter(|(u, _)| u.spec == AgentSpec::Nav(agent))
        .map(|(_, rs)| rs.iter().map(|r| r.steps as f64).collect())
        .collect()
}

/// Per agent: the mean over its first and last 10 % of episodes, and over all, across trials.
struct AgentResult {
    agent: NavAgent,
    trials: usize,
    first: Option<Summary>,
    last: Option<Summary>,
    all: Option<Summary>,
    /// Fraction of episodes in the last 10 % that reached the goal, pooled.
    goal_rate_last: f64,
    mean_decisions_last: Option<f64>,
}

fn results(ctx: &Context, rows: &[ExpRow]) -> Vec<AgentResult> {
    let p = &ctx.config.protocol;
    p.agents
        .iter()
        .map(|&a| {
            let s = series(ctx, rows, a);
            let per_trial_all: Vec<f64> = s.iter().filter_map(|t| crate::stats::mean(t)).collect();
            let first: Vec<Vec<f64>> = s.iter().map(|t| t[..(t.len() / 10).max(1).min(t.len())].to_vec()).collect();
            let units: Vec<&[ExpRow]> = ctx
                .units
                .iter()
                .zip(rows_by_unit(rows, ctx.units))
                .filter(|(u, _)| u.spec == AgentSpec::Nav(a))
                .map(|(_, r)| r)
                .collect();
            let tail = |rs: &'_ [ExpRow]| -> Vec<ExpRow> {
                let k = ((rs.len() as f64 * 0.1).round() as usize).clamp(1, rs.len().max(1));
                rs[rs.len().saturating_sub(k)..].to_vec()
            };
            let tails: Vec<ExpRow> = units.iter().flat_map(|rs| tail(rs)).collect();
            let goals = tails.iter().filter(|r| r.outcome == soda_shared::msg::Outcome::Goal as u8).count();
            let dec: Vec<f64> = tails.iter().map(|r| r.decisions as f64).collect();
            AgentResult {
                agent: a,
                trials: s.len(),
                first: tail_summary(&first, 1.0),
                last: tail_summary(&s, 0.1),
                all: summarize(&per_trial_all),
                goal_rate_last: if tails.is_empty() { 0.0 } else { goals as f64 / tails.len() as f64 },
                mean_decisions_last: crate::stats::mean(&dec),
            }
        })
        .collect()
}

fn fmt(s: &Option<Summary>) -> String {
    s.map_or_else(|| "–".into(), |s| s.to_string())
}

pub fn report(ctx: &Context, rows: &[ExpRow]) -> Result<(Vec<Written>, String), ExperimentError> {
    let cfg = ctx.config;
    let p = &cfg.protocol;
    let curves: Vec<Curve> = p
        .agents
        .iter()
        .map(|&a| Curve {
            label: a.to_string(),
            colour: a.index(),
            points: learning_curve(&series(ctx, rows, a), p.curve_window),
        })
        .collect();
    let (title, fig_name) = match cfg.experiment {
        Kind::Aces => ("ACES navigation (cf. Fig. 9)", "fig9_learning_curves"),
        _ => ("T-maze navigation (cf. Fig. 6)", "fig6_learning_curves"),
    };
    let mut figures = vec![plot::learning_curves(
        &ctx.out.join(fig_name),
        &LearningCurves {
            title: title.into(),
            x_label: format!("episode (mean of {} per point)", p.curve_window),
            y_label: "steps per episode (± 1 s.e. over trials)".into(),
            log_y: true,
            curves,
        },
    )?];

    let trace = match cfg.experiment {
        Kind::Tmaze => route_trace(ctx, rows, &mut figures)?,
        _ => None,
    };
    let res = results(ctx, rows);
    let mut s = String::new();
    let (name, section) = match cfg.experiment {
        Kind::Aces => ("ACES building navigation", "§4.4, Figs. 8–9"),
        _ => ("T-maze navigation", "§4.4, Figs. 6–7"),
    };
    let _ = writeln!(s, "# {name} ({section})\n");
    let _ = writeln!(
        s,
        "Protocol: {} network(s) babbled for {} steps each{}; {} trial(s) per agent per network; {} episodes per trial; \
         timeout {} steps; forward speed {} m/s. Each curve point is the mean over trials of {} episode(s); ± is one \
         standard error over the {} trials of an agent.\n",
        p.networks,
        p.babble_steps,
        if p.babble_options {
            " (random walk over TF options, the GNG learning concurrently)"
        } else {
            " (random walk over primitive actions)"
        },
        p.trials,
        p.episodes,
        cfg.agent.nav.timeout,
        cfg.sim.forward_speed,
        p.curve_window,
        p.networks * p.trials,
    );
    let _ = writeln!(
        s,
        "The choices of ours that shape these numbers (the networks' size, the HC option's termination, …) are listed \
         under \"Choices of ours in force\" below.\n"
    );
    let _ = writeln!(
        s,
        "| agent | trials | steps, first 10 % | steps, last 10 % | steps, all episodes | goals in last 10 % | decisions per episode, last 10 % |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for r in &res {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.0} % | {} |",
            r.agent,
            r.trials,
            fmt(&r.first),
            fmt(&r.last),
            fmt(&r.all),
            100.0 * r.goal_rate_last,
            r.mean_decisions_last.map_or("–".into(), |d| format!("{d:.1}"))
        );
    }
    let _ = writeln!(s);
    let get = |a: NavAgent| res.iter().find(|r| r.agent == a).and_then(|r| r.last);
    let get_all = |a: NavAgent| res.iter().find(|r| r.agent == a).and_then(|r| r.all);
    let compare_all = |s: &mut String, a: NavAgent, b: NavAgent| {
        if let (Some(x), Some(y)) = (get_all(a), get_all(b)) {
            let sep = if x.separated_from(&y) { "±1 s.e. apart" } else { "±1 s.e. intervals overlap" };
            let _ = writeln!(
                s,
                "- Over all episodes (how fast it learns): {a} {:.1} vs {b} {:.1} steps per episode ({:.2}×; {sep}).",
                x.mean,
                y.mean,
                x.mean / y.mean
            );
        }
    };
    let compare = |s: &mut String, a: NavAgent, b: NavAgent| {
        if let (Some(x), Some(y)) = (get(a), get(b)) {
            let verdict = if x.mean < y.mean {
                "fewer"
            } else if x.mean > y.mean {
                "more"
            } else {
                "as many"
            };
            let sep = if x.separated_from(&y) {
                "the ±1 s.e. intervals do not overlap"
            } else {
                "the ±1 s.e. intervals overlap"
            };
            let _ = writeln!(
                s,
                "- Last 10 %: {a} {:.1} vs {b} {:.1} steps per episode: {a} takes {verdict} steps ({:.2}×); {sep}.",
                x.mean,
                y.mean,
                x.mean / y.mean
            );
        }
    };
    let _ = writeln!(s, "## The paper's claims beside ours\n");
    match cfg.experiment {
        Kind::Aces => {
            let _ = writeln!(
                s,
                "Paper: \"the SODA agents are able to learn the navigation task within the allotted time-out period, \
                 while the agents using primitive actions are not.\"\n"
            );
            compare(&mut s, NavAgent::Options, NavAgent::Primitive);
            compare_all(&mut s, NavAgent::Options, NavAgent::Primitive);
            for r in &res {
                let _ = writeln!(
                    s,
                    "- {}: {:.0} % of the last 10 % of episodes reached the goal before the timeout.",
                    r.agent,
                    100.0 * r.goal_rate_last
                );
            }
            let rate = |a: NavAgent| res.iter().find(|r| r.agent == a).map(|r| r.goal_rate_last);
            if let (Some(o), Some(p), Some(ro), Some(rp)) =
                (get(NavAgent::Options), get(NavAgent::Primitive), rate(NavAgent::Options), rate(NavAgent::Primitive))
            {
                let _ = writeln!(s, "- {}", aces_verdict(ro, rp, o.mean < p.mean && o.separated_from(&p)));
            }
        }
        _ => {
            let _ = writeln!(
                s,
                "Paper: \"Both the agents using macros and the agents using options learn dramatically faster than the agents \
                 using primitive actions. In addition, the behavior of the agents using the learned options converges faster \
                 than that of the agents using macros, and to a lower asymptote.\" A learned route of hundreds of primitive \
                 steps takes about ten high-level actions (Fig. 7).\n"
            );
            compare(&mut s, NavAgent::Options, NavAgent::Macros);
            compare(&mut s, NavAgent::Macros, NavAgent::Primitive);
            compare(&mut s, NavAgent::Options, NavAgent::Primitive);
            compare_all(&mut s, NavAgent::Options, NavAgent::Macros);
            compare_all(&mut s, NavAgent::Macros, NavAgent::Primitive);
            let ordered = match (get(NavAgent::Options), get(NavAgent::Macros), get(NavAgent::Primitive)) {
                (Some(o), Some(m), Some(p)) => Some(o.mean < m.mean && m.mean < p.mean),
                _ => None,
            };
            match ordered {
                Some(true) => {
                    let _ =
                        writeln!(s, "- The ordering options < macros < primitive of the paper holds in our last 10 %.");
                }
                Some(false) => {
                    let _ = writeln!(
                        s,
                        "- The paper's ordering options < macros < primitive does NOT hold in our last 10 %."
                    );
                }
                None => {}
            }
            if let Some(d) = res.iter().find(|r| r.agent == NavAgent::Options).and_then(|r| r.mean_decisions_last) {
                let _ = writeln!(
                    s,
                    "- Options agent, last 10 %: {d:.1} high-level decisions per episode (the paper: about ten)."
                );
            }
            if let Some(t) = &trace {
                let _ = writeln!(
                    s,
                    "- Route trace (`fig7_route`): the last episode of {} (the options trial whose last episode reached the \
                     goal in the fewest steps) took {} primitive steps and {} high-level actions. It is an in-process replay \
                     of that trial (same seed and trial id); {}.",
                    t.route.label,
                    t.steps,
                    t.route.decisions.len(),
                    match &t.mismatch {
                        None => "every replayed episode matched its recorded row bit for bit".to_owned(),
                        Some(m) => format!(
                            "the replay DIFFERS from the recorded rows ({m}), so the trace is not of the recorded run"
                        ),
                    }
                );
            }
        }
    }
    Ok((figures, s))
}

/// Whether Fig. 9's claim holds in the last 10 %: the options agent reaches the goal in most
/// episodes and in fewer steps than primitive (±1 s.e. apart), and the primitive agent does not
/// reach it in most.
fn aces_verdict(options_rate: f64, primitive_rate: f64, options_fewer_apart: bool) -> &'static str {
    if options_rate > 0.5 && primitive_rate <= 0.5 && options_fewer_apart {
        "The paper's claim holds in our last 10 %: options learn the task within the timeout, primitives do not."
    } else if options_rate <= 0.5 {
        "The paper's claim does NOT hold in our last 10 %: the options agent does not reach the goal in most \
         episodes within the timeout."
    } else {
        "The paper's claim does NOT hold in our last 10 %: the options agent is not clear of the primitive agent \
         (fewer steps, ±1 s.e. apart), or the primitive agent reaches the goal in most episodes too."
    }
}

/// Fig. 7: replays one options trial in-process and draws its last episode's route. The trial
/// is the one whose last episode reached the goal in the fewest steps (the first options trial
/// if none did): the paper shows a learned route.
fn route_trace(
    ctx: &Context,
    rows: &[ExpRow],
    figures: &mut Vec<Written>,
) -> Result<Option<super::trace::Trace>, ExperimentError> {
    let options = ctx
        .units
        .iter()
        .zip(rows_by_unit(rows, ctx.units))
        .filter(|(u, _)| u.spec == AgentSpec::Nav(NavAgent::Options));
    let goal = soda_shared::msg::Outcome::Goal as u8;
    let best = options
        .clone()
        .filter(|(_, rs)| rs.last().is_some_and(|r| r.outcome == goal))
        .min_by_key(|(_, rs)| rs.last().map_or(u64::MAX, |r| r.steps));
    let Some((unit, unit_rows)) = best.or_else(|| options.clone().next()) else {
        return Ok(None);
    };
    let trace = super::trace::replay(ctx.config, unit, &ctx.networks[unit.gng as usize], unit_rows)?;
    let map = super::tf::open_map(ctx.config)?;
    // The route alone: the named places of other experiments would only clutter it.
    let mut bare = map;
    bare.places.clear();
    let bare = std::sync::Arc::new(bare);
    let mut panel = plot::MapPanel::new(
        bare.clone(),
        format!(
            "Last episode: {} primitive steps, {} high-level actions (triangles)",
            trace.steps,
            trace.route.decisions.len()
        ),
    );
    panel.routes = vec![trace.route.clone()];
    figures.push(plot::map_overlay(
        &ctx.out.join("fig7_route"),
        &plot::MapOverlay { title: "Navigation using SODA (cf. Fig. 7)".into(), panels: vec![panel] },
    )?);
    // The same route as data, which `soda view` replays.
    let path = ctx.out.join(super::trace::ROUTE_FILE);
    let text = serde_json::to_string(&super::trace::route_json(&trace, &bare)).expect("a route serialises");
    std::fs::write(&path, text + "\n").map_err(super::io_err(&path))?;
    Ok(Some(trace))
}

#[cfg(test)]
mod tests {
    use super::aces_verdict;

    #[test]
    fn the_aces_verdict_needs_options_to_reach_the_goal_mostly_and_clear_of_primitive() {
        assert!(aces_verdict(0.9, 0.0, true).contains("holds"));
        assert!(aces_verdict(0.0, 0.0, false).contains("does not reach the goal in most"));
        assert!(aces_verdict(0.5, 0.0, true).contains("NOT"), "a half is not most");
        assert!(aces_verdict(0.9, 0.8, true).contains("not clear of the primitive"));
        assert!(aces_verdict(0.9, 0.0, false).contains("not clear of the primitive"));
    }
}
