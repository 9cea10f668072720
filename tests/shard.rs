//! An experiment split into shards and merged gives the whole run's files byte for byte: a
//! shard killed mid-run and resumed, and a real Slurm cluster (one node, on this machine)
//! running the job array and the merge job that `soda experiment --slurm` writes.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// The files a merge must give as the whole run does (`invocation.json` records invocations).
const REPORT: &[&str] = &[
    "episodes.csv",
    "manifest.json",
    "summary.md",
    "fig6_learning_curves.svg",
    "fig6_learning_curves.png",
    "fig7_route.svg",
    "fig7_route.png",
    "fig7_route.json",
    "gng/gng-0.gng",
];

fn soda() -> Command {
    Command::new(common::soda())
}

fn run_ok(c: &mut Command) -> String {
    let o = c.output().unwrap();
    assert!(o.status.success(), "{c:?} failed:\n{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn assert_same_report(whole: &Path, merged: &Path) {
    for f in REPORT {
        let (a, b) = (std::fs::read(whole.join(f)).unwrap(), std::fs::read(merged.join(f)).unwrap());
        assert!(a == b, "{f} differs between {} and {}", whole.display(), merged.display());
    }
}

fn data_rows(csv: &Path) -> usize {
    std::fs::read_to_string(csv).map_or(0, |t| t.lines().count().saturating_sub(1))
}

#[test]
fn a_shard_killed_mid_run_and_resumed_merges_to_the_whole_runs_bytes() {
    let d = tempfile::tempdir().unwrap();
    let at = |n: &str| d.path().join(n);
    let exp =
        ["experiment", "tmaze", "--scale", "test", "--set", "protocol.episodes=200", "--quiet", "--pipelines", "1"];
    let shard1 = |extra: &[&str]| {
        let mut c = soda();
        c.args(exp).args(["--shard", "1/2", "--out"]).arg(at("s1")).args(extra);
        c
    };
    // Shard 1 killed (SIGKILL, no clean-up of its own) once some of its rows are written.
    let mut child = common::Launcher(shard1(&[]).stdout(std::process::Stdio::null()).spawn().unwrap());
    let started = Instant::now();
    while data_rows(&at("s1/episodes.csv")) < 20 {
        assert!(started.elapsed() < Duration::from_secs(120), "shard 1 wrote no rows in 2 minutes");
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(child.0.try_wait().unwrap().is_none(), "shard 1 finished before it could be killed");
    // SAFETY: signalling our own child.
    unsafe { libc::kill(child.0.id() as i32, libc::SIGKILL) };
    child.0.wait().unwrap();
    let at_kill = data_rows(&at("s1/episodes.csv"));
    // The workers follow their launcher (they get SIGTERM when it dies).
    let deadline = Instant::now() + Duration::from_secs(20);
    while !common::children_of(child.0.id()).is_empty() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    // Merging now is refused: shard 1 is not finished.
    run_ok(soda().args(exp).args(["--shard", "2/2", "--out"]).arg(at("s2")));
    let o = soda().args(["experiment", "merge"]).arg(at("early")).arg(at("s1")).arg(at("s2")).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("shard 1/2 is not finished") && e.contains("--resume"), "{e}");
    // Resumed, then merged: the whole run's bytes.
    run_ok(&mut shard1(&["--resume"]));
    assert!(data_rows(&at("s1/episodes.csv")) > at_kill, "the resume finished the shard");
    run_ok(soda().args(["experiment", "merge"]).arg(at("merged")).arg(at("s2")).arg(at("s1")));
    run_ok(soda().args(exp).arg("--out").arg(at("whole")));
    assert_same_report(&at("whole"), &at("merged"));
    let inv: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(at("s1/invocation.json")).unwrap()).unwrap();
    let runs = inv["invocations"].as_array().unwrap();
    assert_eq!((runs.len(), runs[1]["resumed"].as_bool()), (2, Some(true)), "the kill and the resume are recorded");
    assert!(runs[0]["wall_seconds"].is_null() && runs[1]["wall_seconds"].is_f64());
    // The killed invocation still says how long it ran: it wrote rows, so it was seen.
    assert!(runs[0]["seen_seconds"].as_f64().is_some_and(|s| s > 0.0), "{runs:?}");
    assert!(runs[1].get("seen_seconds").is_none(), "a finished invocation keeps its wall time only");
}

/// A one-node Slurm cluster in a folder of its own: munged, slurmctld and slurmd, stopped (by
/// their pid files) when dropped.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
}

impl Cluster {
    /// Whether Slurm and munge are installed and this is root (the daemons run as root here).
    fn available() -> Result<(), String> {
        for bin in ["munged", "mungekey", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo"] {
            if Command::new("sh")
                .args(["-c", &format!("command -v {bin}")])
                .output()
                .map_or(true, |o| !o.status.success())
            {
                return Err(format!("{bin} is not installed (Debian: slurm-wlm, munge)"));
            }
        }
        // SAFETY: no preconditions.
        if unsafe { libc::geteuid() } != 0 {
            return Err("the test cluster's daemons run as root".into());
        }
        Ok(())
    }

    fn start(dir: &Path) -> Cluster {
        let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap().trim().to_owned();
        let port = || std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let (ctld_port, d_port) = (port(), port());
        for sub in ["state", "spool", "log"] {
            std::fs::create_dir_all(dir.join(sub)).unwrap();
        }
        let p = |n: &str| dir.join(n).to_string_lossy().into_owned();
        let conf = format!(
            "ClusterName=sodatest\nSlurmctldHost={host}\nSlurmctldPort={ctld_port}\nSlurmdPort={d_port}\n\
             SlurmUser=root\nSlurmdUser=root\nAuthType=auth/munge\nAuthInfo=socket={sock}\nCredType=cred/munge\n\
             ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nSelectType=select/cons_tres\n\
             SelectTypeParameters=CR_Core\nJobAcctGatherType=jobacct_gather/none\nReturnToService=2\n\
             StateSaveLocation={state}\nSlurmdSpoolDir={spool}\nSlurmctldPidFile={cpid}\nSlurmdPidFile={dpid}\n\
             SlurmctldLogFile={clog}\nSlurmdLogFile={dlog}\n\
             NodeName={host} CPUs=2 RealMemory=4000 State=UNKNOWN\n\
             PartitionName=test Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
            sock = p("munge.sock"),
            state = p("state"),
            spool = p("spool"),
            cpid = p("slurmctld.pid"),
            dpid = p("slurmd.pid"),
            clog = p("log/slurmctld.log"),
            dlog = p("log/slurmd.log"),
        );
        let conf_path = dir.join("slurm.conf");
        std::fs::write(&conf_path, conf).unwrap();
        let cluster = Cluster { dir: dir.to_owned(), conf: conf_path.clone() };
        run_ok(Command::new("mungekey").arg("--create").arg(format!("--keyfile={}", p("munge.key"))));
        run_ok(Command::new("munged").args([
            format!("--socket={}", p("munge.sock")),
            format!("--pid-file={}", p("munged.pid")),
            format!("--log-file={}", p("log/munged.log")),
            format!("--seed-file={}", p("munge.seed")),
            format!("--key-file={}", p("munge.key")),
        ]));
        run_ok(Command::new("slurmctld").arg("-f").arg(&conf_path));
        run_ok(Command::new("slurmd").arg("-f").arg(&conf_path));
        let started = Instant::now();
        loop {
            let o = Command::new("sinfo").args(["-h", "-o", "%T"]).env("SLURM_CONF", &conf_path).output().unwrap();
            if String::from_utf8_lossy(&o.stdout).trim() == "idle" {
                return cluster;
            }
            assert!(
                started.elapsed() < Duration::from_secs(60),
                "the node is not idle after 60 s:\n{}",
                cluster.logs()
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    fn logs(&self) -> String {
        ["log/slurmctld.log", "log/slurmd.log"]
            .iter()
            .map(|f| format!("== {f}\n{}", std::fs::read_to_string(self.dir.join(f)).unwrap_or_default()))
            .collect()
    }

    /// Jobs still queued or running.
    fn queued(&self) -> usize {
        let o = Command::new("squeue").args(["-h", "-o", "%i"]).env("SLURM_CONF", &self.conf).output().unwrap();
        String::from_utf8_lossy(&o.stdout).lines().count()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        for pid_file in ["slurmd.pid", "slurmctld.pid", "munged.pid"] {
            let Ok(pid) = std::fs::read_to_string(self.dir.join(pid_file)) else { continue };
            let Ok(pid) = pid.trim().parse::<i32>() else { continue };
            // SAFETY: the daemon this cluster started, by its pid file.
            unsafe { libc::kill(pid, libc::SIGTERM) };
            let deadline = Instant::now() + Duration::from_secs(20);
            // SAFETY: signal 0 only asks whether the process is there.
            while unsafe { libc::kill(pid, 0) } == 0 && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(50));
            }
        }
    }
}

#[test]
fn a_slurm_job_array_and_its_merge_job_give_the_whole_runs_bytes() {
    if let Err(why) = Cluster::available() {
        // CI installs Slurm (`.ci/run`): there the test must run.
        assert!(std::env::var_os("CI").is_none(), "CI must run the Slurm test, but {why}");
        eprintln!("skipped: {why}");
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let at = |n: &str| d.path().join(n);
    let cluster = Cluster::start(&at("cluster"));
    let exp = ["experiment", "tmaze", "--scale", "test", "--set", "protocol.episodes=20"];
    let printed = run_ok(
        soda()
            .args(exp)
            .args(["--slurm"])
            .arg(at("jobs"))
            .args(["--shards", "2", "--cpus-per-task", "1", "--submit", "--out"])
            .arg(at("merged"))
            .env("SLURM_CONF", &cluster.conf),
    );
    assert!(printed.contains("Submitted: shards job") && printed.contains("merge job"), "{printed}");
    let started = Instant::now();
    while cluster.queued() > 0 || !at("merged/summary.md").exists() {
        let logs: String = ["shard-1.out", "shard-2.out", "merge.out"]
            .iter()
            .map(|f| format!("== {f}\n{}", std::fs::read_to_string(at("jobs/logs").join(f)).unwrap_or_default()))
            .collect();
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "the jobs did not end in 5 minutes:\n{logs}{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(250));
    }
    run_ok(soda().args(exp).args(["--quiet", "--out"]).arg(at("whole")));
    assert_same_report(&at("whole"), &at("merged"));
    for k in 1..=2 {
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(at(&format!("jobs/shard-{k}/manifest.json"))).unwrap())
                .unwrap();
        assert_eq!(
            m["shard"],
            serde_json::json!({ "index": k, "count": 2 }),
            "shard {k}'s manifest says what it holds"
        );
    }
    // A failed task is resubmitted alone: here task 2 again, which resumes its finished folder.
    let o = run_ok(
        Command::new("sbatch")
            .args(["--parsable", "--wait", "--array=2"])
            .arg(at("jobs/shards.sbatch"))
            .env("SLURM_CONF", &cluster.conf),
    );
    assert!(!o.trim().is_empty(), "sbatch gave no job id");
    let log = std::fs::read_to_string(at("jobs/logs/shard-2.out")).unwrap();
    assert!(log.contains("Shard 2/2"), "{log}");
    drop(cluster);
}
