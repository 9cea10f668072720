//! `soda experiment` at the hidden test scale, through the multi-process pipeline: the files
//! each experiment writes, resuming an interrupted run, and determinism. These check the
//! machinery, not the science (the test scale is far too small to show any effect).

use soda_launch::experiment::{self, Backend, EPISODES, Kind, MANIFEST, Manifest, SUMMARY, Scale, Settings};
use soda_launch::experiment::rows::ExpRow;
use soda_launch::results::{Row, read_rows};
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
        progress: false,
        backend: Backend::Pipeline,
        sets: vec![],
    }
}

/// Runs `kind` into a fresh folder and checks every file it must write.
fn run_and_check(kind: Kind, dir: &Path) -> PathBuf {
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
            assert_eq!((r.trial_id, r.episode, r.agent.as_str()), (u.trial_id, e, u.agent.as_str()), "{kind}: row {at}");
            at += 1;
        }
    }
    let summary = std::fs::read_to_string(out.join(SUMMARY)).unwrap();
    assert!(summary.contains("Paper:"), "{kind}: the summary states the paper's claim");
    assert!(!o.figures.is_empty());
    for w in &o.figures {
        assert!(std::fs::metadata(&w.svg).unwrap().len() > 1000, "{}", w.svg.display());
        assert!(std::fs::metadata(&w.png).unwrap().len() > 1000, "{}", w.png.display());
    }
    out
}

#[test]
fn every_experiment_writes_rows_manifest_figures_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    for kind in [Kind::Tf, Kind::Hc, Kind::Aces] {
        run_and_check(kind, dir.path());
    }
}

#[test]
fn tmaze_is_deterministic_across_layouts_and_resumes_without_loss_or_duplicates() {
    let dir = tempfile::tempdir().unwrap();
    let a = run_and_check(Kind::Tmaze, dir.path());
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
