"""The example beside the package learns the T-maze at test size."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np


def test_qlearn_tmaze_learns():
    path = Path(__file__).resolve().parent.parent / "examples" / "qlearn_tmaze.py"
    spec = importlib.util.spec_from_file_location("qlearn_tmaze", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    lengths = mod.main(["--episodes", "100"])
    first, last = np.mean(lengths[:10]), np.mean(lengths[-30:])
    assert last < 0.85 * first, (first, last)
