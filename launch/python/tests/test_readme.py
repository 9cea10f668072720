"""The README's Python example runs as printed."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[3] / "README.md"


def test_readme_python_example_runs(tmp_path, monkeypatch):
    text = README.read_text()
    section = text[text.index("\n## Python\n") :]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    exec(compile(code, str(README), "exec"), scope)
    env = scope["env"]
    obs, _ = env.reset(seed=1)
    assert {"activations", "winner", "top_n"} <= set(obs) and obs["ranges"].dtype == np.float32
    assert (tmp_path / "tmaze.gng").is_file()
