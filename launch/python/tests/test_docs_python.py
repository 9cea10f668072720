"""The Python page's example (docs/python.md) runs as printed."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

PAGE = Path(__file__).resolve().parents[3] / "docs" / "python.md"


def test_python_page_example_runs(tmp_path, monkeypatch):
    text = PAGE.read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    exec(compile(code, str(PAGE), "exec"), scope)
    env = scope["env"]
    obs, _ = env.reset(seed=1)
    assert {"activations", "winner", "top_n"} <= set(obs) and obs["ranges"].dtype == np.float32
    assert (tmp_path / "tmaze.gng").is_file()
