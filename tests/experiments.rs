//! `soda experiment` at the hidden test scale, through the multi-process pipeline: the files
//! each experiment writes, what they say, resuming an interrupted run, and determinism. These
//! check the machinery and the reporting, not the science (the test scale is far too small to
//! show any effect).
//!
//! Each experiment runs once; then its files are checked (rows, manifest), every number its
//! `summary.md` prints is recomputed here from `episodes.csv` with plain arithmetic
//! ([`content`]), and every figure is read back: its title, axis labels, legend, tick labels,
//! one series per agent or condition at the values the rows give, and a PNG of the right size.

mod content;

use content::{
    ExpectedCurve, ExpectedPanel, Stat, Svg, assert_at, assert_line, assert_line_starts, cell, check_bars,
    check_curves, check_png, circles, colour, crosses, mean, spread, stat,
};
use soda_launch::experiment::rows::ExpRow;
use soda_launch::experiment::{self, Backend, EPISODES, Kind, MANIFEST, Manifest, SUMMARY, Scale, Settings, Unit};
use soda_launch::plot::Written;
use soda_launch::results::{Row, read_rows};
use soda_launch::spec::AgentSpec;
use soda_shared::msg::Outcome;
use std::path::{Path, PathBuf};

fn settings(kind: Kind, out: &Path, pipelines: usize, resume: bool) -> Settings {
    Settings {
        kind,
        scale: Scale::Test,
        out: out.to_owned(),
        seed: 7,
        resume,
        pipelines,
        command_line: vec!["test".into()],
        shard: None,
        progress: false,
        backend: Backend::Pipeline,
        sets: vec![],
    }
}

/// A finished experiment, read back from its folder.
struct Run {
    kind: Kind,
    out: PathBuf,
    manifest: Manifest,
    rows: Vec<ExpRow>,
    summary: String,
    figures: Vec<Written>,
}

impl Run {
    /// The rows of `u`, in episode order.
    fn rows_of(&self, u: &Unit) -> Vec<&ExpRow> {
        let mut rs: Vec<&ExpRow> = self.rows.iter().filter(|r| r.trial_id == u.trial_id).collect();
        rs.sort_by_key(|r| r.episode);
        rs
    }

    /// Figure `stem`: its PNG checked to be `size`, its SVG of that size, parsed.
    fn figure(&self, stem: &str, size: (u32, u32)) -> Svg {
        let w = self
            .figures
            .iter()
            .find(|w| w.svg.file_stem().and_then(|s| s.to_str()) == Some(stem))
            .unwrap_or_else(|| panic!("{}: no figure {stem} among {:?}", self.kind, self.figures));
        assert_eq!(w.svg.parent(), Some(self.out.as_path()));
        assert_eq!(w.png, w.svg.with_extension("png"));
        check_png(&w.png, size);
        let svg = Svg::read(&w.svg);
        assert_eq!(svg.size(), size, "{}: SVG size", w.svg.display());
        svg
    }

    fn line(&self, line: &str) {
        assert_line(&self.summary, line, self.kind.name());
    }

    fn line_starts(&self, prefix: &str) {
        assert_line_starts(&self.summary, prefix, self.kind.name());
    }
}

/// Runs `kind` into a fresh folder and checks every file it must write.
fn run_and_check(kind: Kind, dir: &Path) -> Run {
    let out = dir.join(kind.name());
    let o = experiment::run(&settings(kind, &out, 2, false)).unwrap_or_else(|e| panic!("{kind}: {e}"));
    let manifest: Manifest = serde_json::from_str(&std::fs::read_to_string(out.join(MANIFEST)).unwrap()).unwrap();
    assert_eq!(manifest.config.experiment, kind);
    assert_eq!(manifest.version, env!("CARGO_PKG_VERSION"));
    assert!(!manifest.units.is_empty());
    let expected: u32 = manifest.units.iter().map(|u| u.episodes).sum();
    let text = std::fs::read_to_string(out.join(EPISODES)).unwrap();
    assert_eq!(text.lines().next().unwrap(), ExpRow::HEADER.join(","));
    let rows = read_rows::<ExpRow>(&out.join(EPISODES)).unwrap();
    assert_eq!(rows.len(), expected as usize, "{kind}: one row per episode of every unit");
    assert_eq!(o.rows, rows.len());
    assert!(rows.iter().all(|r| r.experiment == kind.name() && r.steps > 0));
    // Every unit's episodes, in plan order, each once.
    let mut at = 0;
    for u in &manifest.units {
        for e in 0..u.episodes {
            let r = &rows[at];
            assert_eq!(
                (r.trial_id, r.episode, r.agent.as_str()),
                (u.trial_id, e, u.agent.as_str()),
                "{kind}: row {at}"
            );
            at += 1;
        }
    }
    let summary = std::fs::read_to_string(out.join(SUMMARY)).unwrap();
    assert_eq!(summary, o.summary);
    assert!(summary.contains("Paper:"), "{kind}: the summary states the paper's claim");
    // Exactly the experiment's figures, each checked below.
    let mut stems: Vec<String> =
        o.figures.iter().map(|w| w.svg.file_stem().unwrap().to_string_lossy().into_owned()).collect();
    stems.sort();
    let want: &[&str] = match kind {
        Kind::Tf => &["fig3_lengths_and_spread", "fig4_end_points"],
        Kind::Hc => &["fig2_prototypes", "fig5_hill_climbing"],
        Kind::Tmaze => &["fig6_learning_curves", "fig7_route"],
        Kind::Aces => &["fig9_learning_curves"],
    };
    assert_eq!(stems, want, "{kind}: figures");
    Run { kind, out, manifest, rows, summary, figures: o.figures }
}

/// Checks the summary's numbers and the figures of `run` against its rows.
fn check_content(run: &Run) {
    let c = &run.manifest.config;
    run.line_starts(&format!("Seed {}, scale `{}`, {} rows in `{EPISODES}`; ", c.seed, c.scale.name(), run.rows.len()));
    match run.kind {
        Kind::Tf => check_tf(run),
        Kind::Hc => check_hc(run),
        Kind::Tmaze | Kind::Aces => check_nav(run),
    }
}

/// The size of a map-overlay figure of `panels` panels of `map`: 860 × 700 px at most for the
/// map, 110 px for a panel's title and axes, 50 px for the figure's title.
fn map_figure_size(map: &soda_sim::Map, panels: u32) -> (u32, u32) {
    let (x0, y0, x1, y1) = map.bounds();
    let k = (860.0 / (x1 - x0)).min(700.0 / (y1 - y0));
    (960, 50 + panels * (((y1 - y0) * k) as u32 + 110))
}

/// ±1 s.e. intervals that do not touch.
fn apart(a: &Stat, b: &Stat) -> bool {
    a.mean + a.se < b.mean - b.se || b.mean + b.se < a.mean - a.se
}

// ---------------------------------------------------------------------------------------------
// Navigation (tmaze, aces)
// ---------------------------------------------------------------------------------------------

/// What the navigation summary reports of one agent.
struct NavResult {
    name: &'static str,
    trials: Vec<Vec<f64>>,
    last: Stat,
    all: Stat,
    goal_pct: f64,
    decisions: f64,
}

fn check_nav(run: &Run) {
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
}

// ---------------------------------------------------------------------------------------------
// Trajectory following (tf)
// ---------------------------------------------------------------------------------------------

const PLACES: [(&str, &str); 3] = [("tf_top_left", "top left"), ("tf_top_right", "top right"), ("tf_stem", "stem")];

fn check_tf(run: &Run) {
    let p = &run.manifest.config.protocol;
    let last = p.compare_last as usize;
    // The rows compared: the macro's runs, the learned option's last `compare_last`.
    let compared = |agent: &str, place: &str| -> Vec<&ExpRow> {
        let u = run.manifest.units.iter().find(|u| u.agent == agent && u.condition == place).unwrap();
        let rs = run.rows_of(u);
        assert_eq!(rs.len() as u32, if agent == "learned" { p.episodes } else { p.macro_runs });
        if agent == "learned" { rs[rs.len() - last..].to_vec() } else { rs }
    };
    let ends = |rs: &[&ExpRow]| -> Vec<(f64, f64)> {
        rs.iter().map(|r| (f64::from(r.end_pose[0]), f64::from(r.end_pose[1]))).collect()
    };
    let agents = [("macro", "open-loop TF macro"), ("learned", "learned TF option")];
    let mut length: Vec<Vec<Option<Stat>>> = vec![Vec::new(); 2];
    let mut spreads: Vec<Vec<Option<Stat>>> = vec![Vec::new(); 2];
    for (place, nice) in PLACES {
        for (ai, (agent, _)) in agents.iter().enumerate() {
            let rs = compared(agent, place);
            length[ai].push(stat(&rs.iter().map(|r| r.steps as f64).collect::<Vec<_>>()));
            spreads[ai].push(spread(&ends(&rs)));
        }
        let i = length[0].len() - 1;
        run.line(&format!(
            "| {nice} | {} | {} | {} | {} |",
            cell(length[0][i]),
            cell(length[1][i]),
            cell(spreads[0][i]),
            cell(spreads[1][i])
        ));
        let (m, l) = (length[0][i].unwrap(), length[1][i].unwrap());
        run.line_starts(&format!(
            "- {nice}: learned runs are {} than the macro's ({:.1} vs {:.1} steps, {:.2}×; ",
            if l.mean > m.mean { "longer" } else { "NOT longer" },
            l.mean,
            m.mean,
            l.mean / m.mean
        ));
        let (m, l) = (spreads[0][i].unwrap(), spreads[1][i].unwrap());
        run.line_starts(&format!(
            "- {nice}: learned end points are {} ({:.2} vs {:.2} m mean distance; ",
            if l.mean < m.mean { "closer together" } else { "NOT closer together" },
            l.mean,
            m.mean
        ));
    }

    // Fig. 3: run lengths and spreads as bars.
    let categories: Vec<String> = PLACES.iter().map(|(_, n)| (*n).to_owned()).collect();
    let series = |values: &[Vec<Option<Stat>>]| -> Vec<(String, Vec<Option<Stat>>)> {
        agents.iter().zip(values).map(|((_, label), v)| ((*label).to_owned(), v.clone())).collect()
    };
    let svg = run.figure("fig3_lengths_and_spread", (900, 60 + 2 * 380));
    check_bars(
        &svg,
        "Trajectory lengths and end-point clustering (cf. Fig. 3)",
        &[
            ExpectedPanel {
                title: "Run length".into(),
                y_label: "steps per run (± 1 s.e.)".into(),
                categories: categories.clone(),
                series: series(&length),
            },
            ExpectedPanel {
                title: "Mean distance between end points".into(),
                y_label: "m (± 1 s.e. over points)".into(),
                categories,
                series: series(&spreads),
            },
        ],
        "tf: fig3_lengths_and_spread",
    );

    // Fig. 4: every compared end point as a cross in its place's colour, the places as circles.
    let map = soda_sim::Map::open(&run.manifest.config.map).unwrap();
    let svg = run.figure("fig4_end_points", map_figure_size(&map, 2));
    svg.all().assert_text("Trajectory-following end points (cf. Fig. 4)", "tf: fig4_end_points");
    let titles = vec![
        format!("open-loop TF macro: end points of {} runs", p.macro_runs),
        format!("learned TF option: end points of the last {} runs", p.compare_last),
    ];
    for ((agent, _), part) in agents.iter().zip(svg.parts(&titles)) {
        let what = format!("tf: fig4_end_points, {agent}");
        let axes = part.axes(false, &what);
        for (i, (place, nice)) in PLACES.iter().enumerate() {
            assert_eq!(part.count_text(&format!("from {nice}")), 1, "{what}: legend of {nice}");
            let want = ends(&compared(agent, place));
            let got = crosses(&part, &colour(i));
            assert_eq!(got.len(), want.len() + 1, "{what}: a cross per end point from {nice}, and one in the legend");
            for (k, (&g, &e)) in got.iter().zip(&want).enumerate() {
                assert_at(g, e, axes, &format!("{what}: end point {k} from {nice}"));
            }
        }
        // The map's named places, drawn in name order: the three start places.
        let got = circles(&part, "6");
        assert_eq!(got.len(), PLACES.len(), "{what}: a circle per start place");
        for (g, (place, q)) in got.iter().zip(&map.places) {
            assert!(PLACES.iter().any(|(p, _)| p == place), "{what}: unexpected place {place}");
            assert_at(*g, (q.x, q.y), axes, &format!("{what}: place {place}"));
        }
        assert_eq!(part.with_tag("rect").filter(|e| e.filled("#2CA02C", "0.3")).count(), 0, "{what}: no goal drawn");
    }
}

// ---------------------------------------------------------------------------------------------
// Hill climbing (hc)
// ---------------------------------------------------------------------------------------------

fn check_hc(run: &Run) {
    let p = &run.manifest.config.protocol;
    let last = p.compare_last as usize;
    let mut features: Vec<u16> = Vec::new();
    for u in &run.manifest.units {
        if let AgentSpec::HcExperiment { feature, .. } = u.spec
            && !features.contains(&feature)
        {
            features.push(feature);
        }
    }
    assert_eq!(features.len(), 3, "hc: three features");
    // The view of each feature, from the manifest's choices: `feature.VIEW` = `F (winner …)`.
    let names: Vec<String> = features
        .iter()
        .map(|f| {
            let (k, _) = run
                .manifest
                .choices
                .iter()
                .find(|(_, v)| v.starts_with(&format!("{f} (")))
                .unwrap_or_else(|| panic!("hc: feature {f} is in no choice: {:?}", run.manifest.choices));
            format!("feature {f} ({})", k.strip_prefix("feature.").unwrap())
        })
        .collect();
    let mut keys: Vec<(String, Option<usize>)> = vec![("hard-coded HC macro".into(), None)];
    keys.extend(p.top_ns.iter().map(|&n| (format!("learned HC, Top-{n}"), Some(n))));
    let compared = |f: u16, top_n: Option<usize>| -> Vec<&ExpRow> {
        let u = run
            .manifest
            .units
            .iter()
            .find(|u| match u.spec {
                AgentSpec::HcExperiment { feature, learned, top_n: n } => {
                    feature == f && learned == top_n.is_some() && (!learned || Some(n) == top_n)
                }
                _ => false,
            })
            .unwrap();
        let rs = run.rows_of(u);
        if top_n.is_some() { rs[rs.len() - last..].to_vec() } else { rs }
    };
    let mut steps: Vec<Vec<Option<Stat>>> = vec![Vec::new(); keys.len()];
    let mut maxima: Vec<Vec<Option<Stat>>> = vec![Vec::new(); keys.len()];
    for (fi, &f) in features.iter().enumerate() {
        for (si, (label, n)) in keys.iter().enumerate() {
            let rs = compared(f, *n);
            steps[si].push(stat(&rs.iter().map(|r| r.steps as f64).collect::<Vec<_>>()));
            maxima[si].push(stat(&rs.iter().map(|r| f64::from(r.max_feature)).collect::<Vec<_>>()));
            run.line(&format!("| {} | {label} | {} | {} |", names[fi], cell(steps[si][fi]), cell(maxima[si][fi])));
        }
        let ml = steps[0][fi].unwrap();
        for si in 1..keys.len() {
            let l = steps[si][fi].unwrap();
            run.line_starts(&format!(
                "- {}, {}: {:.1} vs {:.1} steps ({}",
                names[fi],
                keys[si].0,
                l.mean,
                ml.mean,
                if l.mean < ml.mean { "fewer steps" } else { "NOT fewer steps" }
            ));
        }
    }

    // Fig. 5: steps and highest values as bars, one series per agent, one group per feature.
    let series = |values: &[Vec<Option<Stat>>]| -> Vec<(String, Vec<Option<Stat>>)> {
        keys.iter().zip(values).map(|((label, _), v)| (label.clone(), v.clone())).collect()
    };
    let svg = run.figure("fig5_hill_climbing", (900, 60 + 2 * 380));
    check_bars(
        &svg,
        "Effect of learning on hill climbing (cf. Fig. 5)",
        &[
            ExpectedPanel {
                title: "Episode length".into(),
                y_label: "steps (± 1 s.e.)".into(),
                categories: names.clone(),
                series: series(&steps),
            },
            ExpectedPanel {
                title: "Highest feature value in the episode".into(),
                y_label: "f_i (± 1 s.e.)".into(),
                categories: names.clone(),
                series: series(&maxima),
            },
        ],
        "hc: fig5_hill_climbing",
    );

    // Fig. 2: each chosen feature's prototype from the network, beam k at its angle.
    let c = &run.manifest.config;
    let gng = soda_perception::load_model(&run.out.join(&run.manifest.networks[0])).unwrap();
    let svg = run.figure("fig2_prototypes", (420 * features.len() as u32, 330));
    svg.all().assert_text(
        "The three prototypes (cf. Fig. 2): robot at the origin facing up, 8 m range",
        "hc: fig2_prototypes",
    );
    let (fov, r) = (c.sim.laser.fov_deg, c.sim.laser.max_range);
    let beam = |k: usize, n: usize, d: f64| {
        let a = (-fov / 2.0 + k as f64 * fov / (n - 1) as f64).to_radians();
        (-d * a.sin(), d * a.cos())
    };
    for (i, (part, &f)) in svg.parts(&names).iter().zip(&features).enumerate() {
        let what = format!("hc: fig2_prototypes, {}", names[i]);
        part.assert_text("m", &what);
        let axes = part.axes(false, &what);
        let ranges = gng.prototype(usize::from(f));
        let lines: Vec<_> = part.with_tag("polyline").filter(|e| e.stroked(&colour(i), "2")).collect();
        assert_eq!(lines.len(), 1, "{what}: one outline");
        let pts = lines[0].points();
        assert_eq!(pts.len(), ranges.len(), "{what}: a vertex per beam");
        for (k, (&g, &d)) in pts.iter().zip(ranges).enumerate() {
            assert_at(g, beam(k, ranges.len(), f64::from(d)), axes, &format!("{what}: beam {k}"));
        }
        // The laser's range: a 91-point arc at radius max_range from right through ahead to left.
        let arc: Vec<_> = part
            .with_tag("polyline")
            .filter(|e| e.stroked("#000000", "1") && e.attr("opacity") == Some("0.5"))
            .collect();
        assert_eq!(arc.len(), 1, "{what}: one range arc");
        let arc = arc[0].points();
        assert_eq!(arc.len(), 91, "{what}: arc vertices");
        for k in [0, 45, 90] {
            assert_at(arc[k], beam(k, 91, r), axes, &format!("{what}: arc point {k}"));
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The tests
// ---------------------------------------------------------------------------------------------

#[test]
fn every_experiment_writes_rows_manifest_figures_and_summary_that_match_its_rows() {
    let dir = tempfile::tempdir().unwrap();
    for kind in [Kind::Tf, Kind::Hc, Kind::Aces] {
        let run = run_and_check(kind, dir.path());
        check_content(&run);
    }
}

#[test]
fn tmaze_is_deterministic_across_layouts_and_resumes_without_loss_or_duplicates() {
    let dir = tempfile::tempdir().unwrap();
    let run = run_and_check(Kind::Tmaze, dir.path());
    check_content(&run);
    let a = run.out.clone();
    let full = std::fs::read_to_string(a.join(EPISODES)).unwrap();

    // The same seed on one pipeline instead of two: the same bytes.
    let b = dir.path().join("one-pipeline");
    experiment::run(&settings(Kind::Tmaze, &b, 1, false)).unwrap();
    assert_eq!(std::fs::read_to_string(b.join(EPISODES)).unwrap(), full);

    // The in-process reference runner: the same bytes again (the pipeline's contract).
    let r = dir.path().join("in-process");
    let mut reference = settings(Kind::Tmaze, &r, 2, false);
    reference.backend = Backend::InProcess;
    experiment::run(&reference).unwrap();
    assert_eq!(std::fs::read_to_string(r.join(EPISODES)).unwrap(), full);

    // A folder that already holds results is refused without --resume.
    let err = experiment::run(&settings(Kind::Tmaze, &b, 1, false)).unwrap_err().to_string();
    assert!(err.contains("--resume"), "{err}");

    // An interrupted run: the first unit complete, the second cut after one episode, a torn
    // line, rows out of plan order, no summary or figures yet. The networks stay.
    let c = dir.path().join("interrupted");
    std::fs::create_dir_all(c.join("gng")).unwrap();
    for e in std::fs::read_dir(a.join("gng")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), c.join("gng").join(e.file_name())).unwrap();
    }
    std::fs::copy(a.join(MANIFEST), c.join(MANIFEST)).unwrap();
    let manifest: Manifest = serde_json::from_str(&std::fs::read_to_string(a.join(MANIFEST)).unwrap()).unwrap();
    let lines: Vec<&str> = full.lines().collect();
    let first = manifest.units[0].episodes as usize;
    let mut partial = vec![lines[0], lines[1 + first]];
    partial.extend(&lines[1..1 + first]);
    let mut text = partial.join("\n");
    text.push('\n');
    text.push_str(&lines[2 + first][..lines[2 + first].len() / 2]);
    std::fs::write(c.join(EPISODES), text).unwrap();
    experiment::run(&settings(Kind::Tmaze, &c, 2, true)).unwrap();
    assert_eq!(std::fs::read_to_string(c.join(EPISODES)).unwrap(), full);
    assert!(c.join(SUMMARY).exists());

    // Resuming a finished run changes nothing.
    experiment::run(&settings(Kind::Tmaze, &c, 2, true)).unwrap();
    assert_eq!(std::fs::read_to_string(c.join(EPISODES)).unwrap(), full);

    // Resuming with another seed is refused and says what differs.
    let mut other = settings(Kind::Tmaze, &c, 2, true);
    other.seed = 8;
    let err = experiment::run(&other).unwrap_err().to_string();
    assert!(err.contains("`seed`"), "{err}");
}
