"""Shared fixtures: the `soda` command the Python results are held against."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import soda_rs


@pytest.fixture(scope="session")
def soda_bin() -> Path:
    """The `soda` binary beside the worker binaries (`soda_rs.find_workers`); the checkout's
    `cargo build -p soda-launch` (or `cargo test --workspace`) builds them all."""
    d = soda_rs.find_workers()
    assert d is not None and (d / "soda").is_file(), (
        "no `soda` binary found (SODA_BIN_DIR, PATH, target/release, target/debug): "
        "build it with `cargo build -p soda-launch`"
    )
    return d / "soda"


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
