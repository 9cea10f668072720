"""soda_rs.experiment runs `soda experiment` through the pipeline; load_episodes reads its rows."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import soda_rs

COLUMNS = ["experiment", "agent", "condition", "gng", "trial", "trial_id", "episode", "steps", "decisions",
           "return", "outcome", "end_x", "end_y", "end_theta", "max_feature"]


def test_experiment_through_the_pipeline_equals_the_cli_and_the_in_process_runner(soda_bin, tmp_path):
    out = soda_rs.experiment("tmaze", scale="test", out=tmp_path / "py", quiet=True)
    assert out == tmp_path / "py"
    for f in ("episodes.csv", "manifest.json", "summary.md", "fig6_learning_curves.png"):
        assert (out / f).is_file()
    subprocess.run([str(soda_bin), "experiment", "tmaze", "--scale", "test", "--out", str(tmp_path / "cli"), "--quiet"],
                   check=True, capture_output=True)
    soda_rs.experiment("tmaze", scale="test", out=tmp_path / "inproc", backend="in-process", quiet=True)
    assert (out / "episodes.csv").read_bytes() == (tmp_path / "cli" / "episodes.csv").read_bytes()
    assert (out / "episodes.csv").read_bytes() == (tmp_path / "inproc" / "episodes.csv").read_bytes()

    e = soda_rs.load_episodes(out)
    assert list(e) == COLUMNS
    rows = (out / "episodes.csv").read_text().splitlines()
    assert rows[0].split(",") == COLUMNS and all(len(v) == len(rows) - 1 for v in e.values())
    assert set(e["agent"]) == {"primitive", "macros", "options"}
    assert e["steps"].dtype == np.int64 and e["return"].dtype == np.float64 and e["end_x"].dtype == np.float32
    first = rows[1].split(",")
    assert e["steps"][0] == int(first[7]) and e["return"][0] == float(first[9]) and e["outcome"][0] == first[10]


def test_errors_cross_with_the_cli_messages(soda_bin, tmp_path):
    with pytest.raises(soda_rs.SodaError) as e:
        soda_rs.experiment("tmaze", scale="test", out=tmp_path / "x", sets={"protocol.bogus": 3}, quiet=True)
    cli = subprocess.run([str(soda_bin), "experiment", "tmaze", "--scale", "test", "--out", str(tmp_path / "x"),
                          "--set", "protocol.bogus=3"], capture_output=True, text=True)
    assert cli.returncode == 1 and cli.stderr.strip() == f"error: {e.value}"
    with pytest.raises(soda_rs.SodaError, match="invalid value 'maze'"):
        soda_rs.experiment("maze")
    with pytest.raises(soda_rs.SodaError, match="no such file"):
        soda_rs.load_episodes(tmp_path / "nowhere")


def test_the_pipeline_needs_nothing_but_the_package(tmp_path):
    # A bare environment: no `soda` on PATH, no checkout in reach. The workers are this
    # interpreter running `soda_rs._worker`.
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}
    script = "import soda_rs; soda_rs.experiment('tmaze', scale='test', out='exp', quiet=True)"
    subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, check=True, capture_output=True)
    logs = {p.name.split("-", 1)[1] for p in (tmp_path / "exp" / "runs" / "babble" / "logs").iterdir()}
    assert logs == {f"{w}.log" for w in soda_rs._native.worker_names()}
    soda_rs.experiment("tmaze", scale="test", out=tmp_path / "inproc", backend="in-process", quiet=True)
    assert (tmp_path / "exp" / "episodes.csv").read_bytes() == (tmp_path / "inproc" / "episodes.csv").read_bytes()


def test_a_worker_runs_as_soda_worker_does(tmp_path):
    # The module's command line is `soda worker`'s; a spec that is not there is its error.
    r = subprocess.run([sys.executable, "-m", "soda_rs._worker", "sim", "--spec", str(tmp_path / "none.json"),
                        "--pipeline", "0"], capture_output=True, text=True)
    assert r.returncode == 1 and "soda-sim (pipeline 0): error: cannot read run spec" in r.stderr, r.stderr
    r = subprocess.run([sys.executable, "-m", "soda_rs._worker", "nobody"], capture_output=True, text=True)
    assert r.returncode == 2 and "invalid value 'nobody'" in r.stderr, r.stderr
