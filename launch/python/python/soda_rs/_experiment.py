"""``soda_rs.experiment``: one of the paper's experiments, through the pipeline, as ``soda experiment``."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

from . import _native
from ._gng import _value


def experiment(
    which: str,
    scale: str = "quick",
    out: str | os.PathLike[str] | None = None,
    seed: int = 1,
    *,
    backend: str = "pipeline",
    resume: bool = False,
    pipelines: int | None = None,
    map: str | None = None,
    start: str | None = None,
    goal: str | list[str] | None = None,
    variants: list[str] | None = None,
    sets: dict[str, Any] | list[str] | None = None,
    shard: str | None = None,
    quiet: bool = False,
) -> Path:
    """Runs ``soda experiment WHICH`` (``tf``, ``hc``, ``tmaze`` or ``aces``) in this process, with
    the CLI's flags as arguments (``goal`` one ``--goal`` or a list of them; ``variants`` its
    ``--variant`` names; ``sets`` its ``--set PATH=VALUE``, as a dict or ``PATH=VALUE`` strings;
    ``shard`` its ``--shard K/N``) and its progress bar on stderr. Returns the experiment folder
    (``out``, default ``results/<which>-<scale>-seed<seed>``).

    The pipeline backend's worker processes are this interpreter running ``soda_rs._worker``
    (the same Rust workers as ``soda worker``), so the package needs nothing else installed;
    ``backend="in-process"`` runs the reference runner in this process (the same numbers).
    """
    if isinstance(sets, dict):
        sets = [f"{k}={_value(v)}" for k, v in sets.items()]
    goals = [goal] if isinstance(goal, str) else list(goal or [])
    if backend == "pipeline":
        _native.use_python_workers(sys.executable)
    folder = _native.experiment(
        which, scale, seed, None if out is None else os.fspath(out), backend=backend, resume=resume,
        pipelines=pipelines, map=map, start=start, goals=goals, variants=list(variants or []),
        sets=list(sets or []), shard=shard, quiet=quiet,
    )
    return Path(folder)


def load_episodes(folder: str | os.PathLike[str]) -> dict[str, Any]:
    """An experiment folder's ``episodes.csv`` (or that file) as numpy arrays by column name:
    ``experiment``, ``agent``, ``condition``, ``outcome`` (str); ``gng``, ``trial``, ``trial_id``,
    ``episode``, ``steps``, ``decisions`` (int64); ``return`` (float64); ``end_x``, ``end_y``,
    ``end_theta``, ``max_feature`` (float32)."""
    return _native.load_episodes(os.fspath(folder))
