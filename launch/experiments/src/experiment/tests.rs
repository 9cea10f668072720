use super::rows::ExpRow;
use super::stages::rewrite;
use super::*;
use soda_runner::results::read_rows;

fn unit(id: u64, episodes: u32) -> Unit {
    Unit {
        trial_id: id,
        agent: "options".into(),
        condition: "-".into(),
        gng: 0,
        trial: id as u32,
        episodes,
        spec: AgentSpec::Nav(soda_shared::NavAgent::Options),
    }
}

fn row(id: u64, episode: u32) -> ExpRow {
    ExpRow {
        experiment: "tmaze".into(),
        agent: "options".into(),
        condition: "-".into(),
        gng: 0,
        trial: id as u32,
        trial_id: id,
        episode,
        steps: 10 + episode as u64,
        decisions: 2,
        ret: -1.0,
        outcome: 0,
        end_pose: [0.0; 3],
        max_feature: 0.0,
    }
}

#[test]
fn complete_units_are_kept_and_partial_ones_rerun() {
    let units = [unit(3, 2), unit(4, 2), unit(5, 2)];
    // Unit 3 complete (out of order), unit 4 has one episode, unit 5 none.
    let rows = vec![row(3, 1), row(4, 0), row(3, 0)];
    let (kept, pending) = split_complete(rows, &units, Path::new("e.csv")).unwrap();
    assert_eq!(kept, vec![row(3, 0), row(3, 1)]);
    assert_eq!(pending, vec![1, 2]);
    // A duplicated episode makes a unit partial.
    let (kept, pending) = split_complete(vec![row(3, 0), row(3, 0)], &units[..1], Path::new("e.csv")).unwrap();
    assert!(kept.is_empty());
    assert_eq!(pending, vec![0]);
}

#[test]
fn rows_of_another_plan_are_refused() {
    let err = split_complete(vec![row(9, 0)], &[unit(3, 1)], Path::new("e.csv")).unwrap_err().to_string();
    assert!(err.contains("trial id 9") && err.contains("--out"), "{err}");
}

#[test]
fn canonical_order_follows_the_plan() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(EPISODES);
    let units = [unit(7, 2), unit(2, 1)];
    rewrite(&p, &[row(2, 0), row(7, 1), row(7, 0)]).unwrap();
    let rows = canonicalise(&p, &units).unwrap();
    assert_eq!(rows, vec![row(7, 0), row(7, 1), row(2, 0)]);
    assert_eq!(read_rows::<ExpRow>(&p).unwrap(), rows);
    let by = rows_by_unit(&rows, &units);
    assert_eq!((by[0].len(), by[1].len()), (2, 1));
    // An incomplete unit at the end is an error that says how to go on.
    rewrite(&p, &[row(7, 0)]).unwrap();
    assert!(canonicalise(&p, &units).unwrap_err().to_string().contains("--resume"));
}

#[test]
fn resuming_with_another_config_names_what_differs() {
    let a = RunConfig::new(Kind::Tmaze, Scale::Test, 1);
    let b = RunConfig::new(Kind::Tmaze, Scale::Test, 2);
    check_same_config(Path::new("m.json"), &a, &a).unwrap();
    let err = check_same_config(Path::new("m.json"), &a, &b).unwrap_err().to_string();
    assert!(err.contains("`seed`") && err.contains("it was 1, now 2"), "{err}");
}

#[test]
fn a_folder_of_another_results_version_is_not_resumed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tmaze");
    let s = Settings { sets: vec!["protocol.episodes=1".into()], ..settings(Kind::Tmaze, &out) };
    run(&s).unwrap();
    let path = out.join(MANIFEST);
    assert_eq!(read_manifest(&path).unwrap().results_version, soda_shared::RESULTS_VERSION);
    // A manifest from before the version was recorded reads as version 1.
    let mut m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    m.as_object_mut().unwrap().remove("results_version");
    std::fs::write(&path, m.to_string()).unwrap();
    let err = run(&Settings { resume: true, ..s }).unwrap_err().to_string();
    let now = soda_shared::RESULTS_VERSION;
    assert!(err.contains(&format!("results version 1 and this build makes version {now}")), "{err}");
    assert!(err.contains("another --out"), "{err}");
}

fn settings(kind: Kind, out: &Path) -> Settings {
    Settings {
        kind,
        scale: Scale::Test,
        out: out.to_owned(),
        seed: 3,
        resume: false,
        pipelines: 2,
        command_line: vec![],
        shard: None,
        progress: false,
        backend: Backend::InProcess,
        sets: vec![],
    }
}

#[test]
fn every_experiment_runs_in_process_at_test_scale() {
    let dir = tempfile::tempdir().unwrap();
    for kind in [Kind::Tmaze, Kind::Tf, Kind::Hc, Kind::Aces] {
        let out = dir.path().join(kind.name());
        let o = run(&settings(kind, &out)).unwrap_or_else(|e| panic!("{kind}: {e}"));
        let m = read_manifest(&out.join(MANIFEST)).unwrap();
        assert_eq!(o.rows as u32, m.units.iter().map(|u| u.episodes).sum::<u32>(), "{kind}");
        assert!(out.join(SUMMARY).exists() && !o.figures.is_empty(), "{kind}");
        if std::env::var_os("SODA_EXPERIMENT_KEEP").is_some() {
            let keep = std::path::PathBuf::from("/tmp/soda-exp-keep").join(kind.name());
            let _ = std::fs::create_dir_all(&keep);
            for e in std::fs::read_dir(&out).unwrap().flatten() {
                if e.path().is_file() {
                    std::fs::copy(e.path(), keep.join(e.file_name())).unwrap();
                }
            }
        }
    }
}

#[test]
fn set_changes_the_run_and_is_recorded_and_checked_on_resume() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tmaze");
    let sets = vec!["protocol.episodes=2".to_owned(), "agent.hc.max_steps=7".to_owned()];
    let o = run(&Settings { sets: sets.clone(), ..settings(Kind::Tmaze, &out) }).unwrap();
    let m = read_manifest(&out.join(MANIFEST)).unwrap();
    assert_eq!((m.config.protocol.episodes, m.config.agent.hc.max_steps), (2, Some(7)));
    assert!(m.units.iter().all(|u| u.episodes == 2));
    assert_eq!(o.rows as u32, 2 * m.units.len() as u32);
    assert!(
        o.summary.contains("--set protocol.episodes=2 --set agent.hc.max_steps=7"),
        "the repeat line has the --set flags"
    );
    // Resuming without the same --set is refused, naming the difference.
    let e = run(&Settings { resume: true, ..settings(Kind::Tmaze, &out) }).unwrap_err().to_string();
    assert!(e.contains("differs"), "{e}");
    run(&Settings { resume: true, sets, ..settings(Kind::Tmaze, &out) }).unwrap();
}

#[test]
fn aces_uses_the_papers_changes() {
    let c = RunConfig::new(Kind::Aces, Scale::Paper, 0);
    assert_eq!(
        (c.sim.forward_speed, c.sim.tile_size, c.agent.nav.timeout, c.agent.nav.use_tile),
        (0.5, Some(10.0), 30_000, true)
    );
    assert_eq!(c.map, "aces3", "the real building's grid");
    let t = RunConfig::new(Kind::Tmaze, Scale::Paper, 0);
    assert_eq!((t.sim.forward_speed, t.agent.nav.timeout, t.map.as_str()), (0.25, 10_000, "tmaze"));
}
