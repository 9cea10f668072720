//! `soda sweep` as a user runs it: the grid's folders and tables, shards sharing one folder, and
//! wrong flags refused with the flag and the fix.

mod common;

use common::cli::*;
use predicates::prelude::*;
use predicates::str::contains;

#[test]
fn a_sweep_in_two_shards_then_its_tables() {
    let d = tempfile::tempdir().unwrap();
    let sweep = ["sweep", "hc", "--scale", "test", "--vary", "agent.hc.max_steps=none|20", "--seeds", "2", "--quiet"];
    let sweep = [&sweep[..], &["--backend", "in-process", "--out", "sw"]].concat();
    let a = soda(d.path()).args(&sweep).args(["--shard", "2/2"]).assert().success();
    assert!(stdout_of(&a).contains("2 cell(s) of other shards are not finished"), "{}", stdout_of(&a));
    assert!(!d.path().join("sw/sweep.csv").exists(), "no tables before every cell is done");
    soda(d.path()).args(&sweep).args(["--shard", "1/2"]).assert().success();
    // Without --resume a used folder is refused; with it, the finished cells are kept.
    soda(d.path()).args(&sweep).assert().code(1).stderr(contains("--resume"));
    let a = soda(d.path()).args(&sweep).arg("--resume").assert().success();
    let out = stdout_of(&a);
    assert!(
        out.contains("Ran 0 cell(s); 4 were already finished.") && out.contains("| agent.hc.max_steps=20 |"),
        "{out}"
    );
    let csv = std::fs::read_to_string(d.path().join("sw/sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 2 * 2, "2 variants × 2 seeds × 2 agents:\n{csv}");
    for f in ["sweep.md", "sweep.svg", "sweep.png", "sweep.json", "000-agent.hc.max_steps=none/seed-1/summary.md"] {
        assert!(d.path().join("sw").join(f).is_file(), "{f}");
    }
    assert_eq!(files(&d.path().join("sw")).iter().filter(|f| f.starts_with("00")).count(), 2);
}

#[test]
fn wrong_sweep_flags_are_refused_naming_the_flag_and_the_fix() {
    let d = tempfile::tempdir().unwrap();
    let base = ["sweep", "tf", "--scale", "test", "--out", "sw"];
    for (extra, code, want) in [
        (vec!["--vary", "agent.hc.max_steps"], 2, "has no `=`; fix: give PATH=V1|V2"),
        (vec!["--vary", "a=1|1"], 2, "the value `1` is given twice"),
        (vec!["--seeds", "0"], 2, "'--seeds <SEEDS>'"),
        (vec!["--shard", "3/2"], 2, "K must be 1 to N = 2"),
        (vec!["--vary", "agent.hc.max_step=1|2"], 1, "`agent.hc` has no field `max_step`"),
    ] {
        let a = soda(d.path()).args(base).args(&extra).assert().code(code);
        let e = stderr_of(&a);
        assert!(e.contains(want), "{extra:?}: `{want}` not in {e}");
        assert!(files(d.path()).is_empty(), "{extra:?} left {:?}", files(d.path()));
    }
    soda(d.path())
        .args(["sweep", "--help"])
        .assert()
        .success()
        .stdout(contains("Quote it in a shell").and(contains("--seeds")));
}
