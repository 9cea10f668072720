"""Shared fixtures: the `soda` command the Python results are held against."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest

import soda_rs


@pytest.fixture(scope="session")
def soda_bin() -> Path:
    """The `soda` binary of the checkout this package was built from (`target/debug`, which
    `cargo test --workspace` builds, else `target/release`), else the one on PATH."""
    root = Path(soda_rs._native.source_dir()).parent.parent
    for p in (root / "target" / "debug" / "soda", root / "target" / "release" / "soda"):
        if p.is_file() and os.access(p, os.X_OK):
            return p
    found = shutil.which("soda")
    assert found is not None, "no `soda` binary found (target/debug, target/release, PATH): build it with `cargo build -p soda-launch`"
    return Path(found)


@pytest.fixture()
def goal_ahead_map(tmp_path: Path) -> str:
    """A 3 m corridor with the goal 1 m ahead of the start: episodes end in a few dozen steps."""
    p = tmp_path / "corridor.toml"
    p.write_text(
        'name = "corridor"\n'
        'start = { x = 0.5, y = 0.5, theta_deg = 0 }\n'
        "[[walls]]\npolygon = [[0, 0], [3, 0], [3, 1], [0, 1]]\n"
        "[[goals]]\nrect = [[1.5, 0], [3, 1]]\n"
    )
    return os.fspath(p)


@pytest.fixture(scope="session")
def small_gng(tmp_path_factory) -> str:
    """A 20-unit network of 600 T-maze scans (a random walk): enough for options to run."""
    env = soda_rs.NavEnv(map="tmaze", timeout=601)
    obs, _ = env.reset(seed=3)
    rng = np.random.default_rng(3)
    scans = [obs["ranges"]]
    while len(scans) < 600:
        a = int(rng.integers(4))
        for _ in range(15):
            scans.append(env.step(a)[0]["ranges"])
    path = tmp_path_factory.mktemp("gng") / "small.gng"
    soda_rs.Gng("soda-laser", max_units=20).fit(np.stack(scans)).save(path)
    return os.fspath(path)
