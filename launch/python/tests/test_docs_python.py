"""The Python page's examples (docs/python.md) run as printed."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

PAGE = Path(__file__).resolve().parents[3] / "docs" / "python.md"


def test_python_page_example_runs(tmp_path, monkeypatch):
    text = PAGE.read_text()
    nav, options = re.findall(r"```python\n(.*?)```", text, re.S)[:2]
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    exec(compile(nav, str(PAGE), "exec"), scope)
    env = scope["env"]
    obs, _ = env.reset(seed=1)
    assert {"activations", "winner", "top_n"} <= set(obs) and obs["ranges"].dtype == np.float32
    assert (tmp_path / "tmaze.gng").is_file()
    # The Options-v0 example, over the network the first one saved.
    exec(compile(options, str(PAGE), "exec"), scope)
    assert scope["info"]["steps"] >= 1 and set(scope["obs"]) == {"winner", "compass", "stall"}
