"""The examples beside the package learn the T-maze at test size."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np


def example(name: str):
    path = Path(__file__).resolve().parent.parent / "examples" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_qlearn_tmaze_learns():
    lengths = example("qlearn_tmaze").main(["--episodes", "100"])
    first, last = np.mean(lengths[:10]), np.mean(lengths[-30:])
    assert last < 0.85 * first, (first, last)


def test_options_qlearn_runs_both_learners():
    curves = example("options_qlearn").main(["--episodes", "3", "--timeout", "800", "--babble", "3000"])
    assert len(curves) == 2 and all(len(c) == 3 and all(0 < n <= 800 for n in c) for c in curves.values())


def test_options_sarsa_runs(small_gng, tmp_path):
    steps = example("options_sarsa").main(["--gng", small_gng, "--trials", "2", "--episodes", "3", "--timeout", "600", "--out", str(tmp_path)])
    assert steps.shape == (2, 3) and (steps <= 600).all()
    assert np.loadtxt(tmp_path / "steps.csv", delimiter=",").shape == (2, 3)
