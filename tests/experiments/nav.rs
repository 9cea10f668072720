//! Navigation (tmaze, aces): every number of the summary from the rows, Figs. 6 and 7 read back.

use super::*;

/// What the navigation summary reports of one agent.
struct NavResult {
    name: &'static str,
    trials: Vec<Vec<f64>>,
    last: Stat,
    all: Stat,
    goal_pct: f64,
    decisions: f64,
}

pub(super) fn check_nav(run: &Run) {
    let p = &run.manifest.config.protocol;
    let names: Vec<&'static str> = p.agents.iter().map(|a| a.name()).collect();
    let want: &[&str] =
        if run.kind == Kind::Aces { &["primitive", "options"] } else { &["primitive", "macros", "options"] };
    assert_eq!(names, want, "{}: agents", run.kind);
    let goal = Outcome::Goal as u8;
    let mut res = Vec::new();
    for &name in &names {
        let units: Vec<&Unit> = run.manifest.units.iter().filter(|u| u.agent == name).collect();
        assert_eq!(units.len() as u32, p.networks * p.trials, "{name}: trials");
        let rows: Vec<Vec<&ExpRow>> = units.iter().map(|u| run.rows_of(u)).collect();
        assert!(rows.iter().all(|t| !t.is_empty()));
        let trials: Vec<Vec<f64>> = rows.iter().map(|t| t.iter().map(|r| r.steps as f64).collect()).collect();
        // "first 10 %": ⌊n / 10⌋ episodes, at least one; "last 10 %": n / 10 rounded, at least one.
        let first_k = |n: usize| (n / 10).max(1);
        let last_k = |n: usize| ((n as f64 * 0.1).round() as usize).clamp(1, n);
        let first = stat(&trials.iter().map(|t| mean(&t[..first_k(t.len())]).unwrap()).collect::<Vec<_>>()).unwrap();
        let last =
            stat(&trials.iter().map(|t| mean(&t[t.len() - last_k(t.len())..]).unwrap()).collect::<Vec<_>>()).unwrap();
        let all = stat(&trials.iter().map(|t| mean(t).unwrap()).collect::<Vec<_>>()).unwrap();
        let tails: Vec<&ExpRow> = rows.iter().flat_map(|t| t[t.len() - last_k(t.len())..].iter().copied()).collect();
        let goal_pct = 100.0 * tails.iter().filter(|r| r.outcome == goal).count() as f64 / tails.len() as f64;
        let decisions = mean(&tails.iter().map(|r| r.decisions as f64).collect::<Vec<_>>()).unwrap();
        run.line(&format!(
            "| {name} | {} | {first} | {last} | {all} | {goal_pct:.0} % | {decisions:.1} |",
            units.len()
        ));
        res.push(NavResult { name, trials, last, all, goal_pct, decisions });
    }
    let get = |n: &str| res.iter().find(|r| r.name == n).unwrap();
    let compare = |a: &str, b: &str| {
        let (x, y) = (get(a).last, get(b).last);
        let verdict = if x.mean < y.mean {
            "fewer"
        } else if x.mean > y.mean {
            "more"
        } else {
            "as many"
        };
        let sep =
            if apart(&x, &y) { "the ±1 s.e. intervals do not overlap" } else { "the ±1 s.e. intervals overlap" };
        run.line(&format!(
            "- Last 10 %: {a} {:.1} vs {b} {:.1} steps per episode: {a} takes {verdict} steps ({:.2}×); {sep}.",
            x.mean,
            y.mean,
            x.mean / y.mean
        ));
    };
    let compare_all = |a: &str, b: &str| {
        let (x, y) = (get(a).all, get(b).all);
        let sep = if apart(&x, &y) { "±1 s.e. apart" } else { "±1 s.e. intervals overlap" };
        run.line(&format!(
            "- Over all episodes (how fast it learns): {a} {:.1} vs {b} {:.1} steps per episode ({:.2}×; {sep}).",
            x.mean,
            y.mean,
            x.mean / y.mean
        ));
    };
    if run.kind == Kind::Aces {
        compare("options", "primitive");
        compare_all("options", "primitive");
        for r in &res {
            run.line_starts(&format!(
                "- {}: {:.0} % of the last 10 % of episodes reached the goal",
                r.name, r.goal_pct
            ));
        }
    } else {
        compare("options", "macros");
        compare("macros", "primitive");
        compare("options", "primitive");
        compare_all("options", "macros");
        compare_all("macros", "primitive");
        let (o, m, pr) = (get("options").last.mean, get("macros").last.mean, get("primitive").last.mean);
        run.line_starts(if o < m && m < pr {
            "- The ordering options < macros < primitive of the paper holds"
        } else {
            "- The paper's ordering options < macros < primitive does NOT hold"
        });
        run.line_starts(&format!(
            "- Options agent, last 10 %: {:.1} high-level decisions per episode",
            get("options").decisions
        ));
        check_route(run);
    }

    // The learning curves: bins of `curve_window` episodes, each the mean over trials of each
    // trial's mean over the bin, at the bin's centre on a 1-based episode axis.
    let w = p.curve_window.max(1);
    let curves: Vec<ExpectedCurve> = res
        .iter()
        .map(|r| {
            let longest = r.trials.iter().map(Vec::len).max().unwrap();
            let points = (0..longest)
                .step_by(w)
                .map(|first| {
                    let per_trial: Vec<f64> = r
                        .trials
                        .iter()
                        .filter(|t| first < t.len())
                        .map(|t| mean(&t[first..(first + w).min(t.len())]).unwrap())
                        .collect();
                    let s = stat(&per_trial).unwrap();
                    let x = first as f64 + (w.min(longest - first) as f64 + 1.0) / 2.0;
                    (x, s.mean, s.mean - s.se, s.mean + s.se)
                })
                .collect();
            ExpectedCurve { label: r.name.to_owned(), points }
        })
        .collect();
    let (stem, title) = match run.kind {
        Kind::Aces => ("fig9_learning_curves", "ACES navigation (cf. Fig. 9)"),
        _ => ("fig6_learning_curves", "T-maze navigation (cf. Fig. 6)"),
    };
    let svg = run.figure(stem, (900, 560));
    check_curves(
        &svg,
        title,
        &format!("episode (mean of {w} per point)"),
        "steps per episode (± 1 s.e. over trials)",
        true,
        &curves,
        &format!("{}: {stem}", run.kind),
    );
}

/// Fig. 7: the last episode of the options trial whose last episode reached the goal in the
/// fewest steps (the first options trial if none did), one triangle per high-level decision.
fn check_route(run: &Run) {
    let goal = Outcome::Goal as u8;
    let options: Vec<(&Unit, Vec<&ExpRow>)> = run
        .manifest
        .units
        .iter()
        .filter(|u| u.spec == AgentSpec::Nav(soda_shared::NavAgent::Options))
        .map(|u| (u, run.rows_of(u)))
        .collect();
    let mut best: Option<&(&Unit, Vec<&ExpRow>)> = None;
    for o in options.iter().filter(|(_, rs)| rs.last().unwrap().outcome == goal) {
        if best.is_none_or(|b| o.1.last().unwrap().steps < b.1.last().unwrap().steps) {
            best = Some(o);
        }
    }
    let (unit, rows) = best.unwrap_or(&options[0]);
    let last = rows.last().unwrap();
    let label = format!("options agent, network {}, trial {}", unit.gng, unit.trial);
    run.line_starts(&format!(
        "- Route trace (`fig7_route`): the last episode of {label} (the options trial whose last episode reached the goal \
         in the fewest steps) took {} primitive steps and {} high-level actions.",
        last.steps, last.decisions
    ));
    assert!(run.summary.contains("every replayed episode matched its recorded row bit for bit"), "{}", run.summary);

    let map = soda_sim::Map::open(&run.manifest.config.map).unwrap();
    let svg = run.figure("fig7_route", map_figure_size(&map, 1));
    let what = "tmaze: fig7_route";
    let all = svg.all();
    all.assert_text("Navigation using SODA (cf. Fig. 7)", what);
    let panel =
        format!("Last episode: {} primitive steps, {} high-level actions (triangles)", last.steps, last.decisions);
    all.assert_text(&panel, what);
    assert_eq!(all.count_text(&label), 1, "{what}: the route's legend label");
    let axes = all.axes(false, what);
    let triangles = all.with_tag("polygon").filter(|e| e.filled("#000000", "1") && e.points().len() == 3).count();
    assert_eq!(triangles as u64, last.decisions, "{what}: one triangle per high-level decision of the episode");
    let routes: Vec<_> = all.with_tag("polyline").filter(|e| e.stroked(&colour(0), "2")).collect();
    assert_eq!(routes.len(), 2, "{what}: the route and its legend swatch");
    let path = routes[0].points();
    assert_eq!(path.len() as u64, last.steps + 1, "{what}: a vertex per step and the end pose");
    let end = (f64::from(last.end_pose[0]), f64::from(last.end_pose[1]));
    assert_at(*path.last().unwrap(), end, axes, &format!("{what}: route end"));
    // It starts at the start pose (within the first step's few pixels), drawn as an arrow
    // with a dot at its tail.
    let start = circles(&all, "4");
    assert_eq!(start.len(), 1, "{what}: one start circle");
    assert_at(start[0], (map.start.x, map.start.y), axes, &format!("{what}: start circle"));
    let (dx, dy) = (path[0].0 - start[0].0, path[0].1 - start[0].1);
    assert!(dx.hypot(dy) <= 4.0, "{what}: the route starts at {:?}, the start is at {:?}", path[0], start[0]);
    let goals = all.with_tag("rect").filter(|e| e.filled("#2CA02C", "0.3")).count();
    assert_eq!(goals, map.goals.len(), "{what}: the goal regions");

    // The same route as data, for `soda view`'s replay: a pose per step and the end pose, a
    // start per decision, in step order, on the figure's map.
    let what = "tmaze: fig7_route.json";
    let data: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.out.join("fig7_route.json")).unwrap()).unwrap();
    assert_eq!(data["label"], label.as_str(), "{what}");
    let poses = data["poses"].as_array().unwrap();
    assert_eq!(poses.len() as u64, last.steps + 1, "{what}: a pose per step and the end pose");
    let at = |p: &serde_json::Value, k: usize| p[k].as_f64().unwrap();
    let end = poses.last().unwrap();
    assert!((at(end, 0) - f64::from(last.end_pose[0])).abs() < 1e-3, "{what}: end {end}");
    assert!((at(end, 1) - f64::from(last.end_pose[1])).abs() < 1e-3, "{what}: end {end}");
    let starts = data["starts"].as_array().unwrap();
    assert_eq!(starts.len() as u64, last.decisions, "{what}: a start per decision");
    let steps: Vec<u64> = starts.iter().map(|s| s["step"].as_u64().unwrap()).collect();
    assert!(steps.windows(2).all(|w| w[0] < w[1]) && steps.iter().all(|&k| k < last.steps), "{what}: {steps:?}");
    assert!(starts.iter().all(|s| s["action"].as_str().unwrap().starts_with("TF(i=")), "{what}: {starts:?}");
    assert_eq!(data["map"]["walls"].as_array().unwrap().len(), map.walls().len(), "{what}: the map's walls");
}
