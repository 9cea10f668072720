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
#[path = "experiments/hc.rs"]
mod hc;
#[path = "experiments/nav.rs"]
mod nav;
#[path = "experiments/tf.rs"]
mod tf;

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
    // The launcher starts its workers as the built `soda`: this test binary has no `worker`.
    soda_launch::worker::set_worker_command(soda_launch::worker::WorkerCommand::soda(env!("CARGO_BIN_EXE_soda")));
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
        Kind::Tf => tf::check_tf(run),
        Kind::Hc => hc::check_hc(run),
        Kind::Tmaze | Kind::Aces => nav::check_nav(run),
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
