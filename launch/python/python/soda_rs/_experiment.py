"""``soda_rs.experiment``: one of the paper's experiments, through the pipeline, as ``soda experiment``."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

from . import _native


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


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
    goal: str | None = None,
    sets: dict[str, Any] | list[str] | None = None,
    quiet: bool = False,
) -> Path:
    """Runs ``soda experiment WHICH`` (``tf``, ``hc``, ``tmaze`` or ``aces``) in this process, with
    the CLI's flags (``sets`` are its ``--set PATH=VALUE``, as a dict or ``PATH=VALUE`` strings)
    and its progress bar on stderr. Returns the experiment folder (``out``, default
    ``results/<which>-<scale>-seed<seed>``).

    The pipeline backend's worker processes are this interpreter running ``soda_rs._worker``
    (the same Rust workers as ``soda worker``), so the package needs nothing else installed;
    ``backend="in-process"`` runs the reference runner in this process (the same numbers).
    """
    args = [which, "--scale", scale, "--seed", str(seed), "--backend", backend]
    if out is not None:
        args += ["--out", os.fspath(out)]
    if resume:
        args.append("--resume")
    if quiet:
        args.append("--quiet")
    for name, value in (("pipelines", pipelines), ("map", map), ("start", start), ("goal", goal)):
        if value is not None:
            args += [_flag(name), str(value)]
    if isinstance(sets, dict):
        sets = [f"{k}={'none' if v is None else str(v).lower() if isinstance(v, bool) else v}" for k, v in sets.items()]
    for s in sets or []:
        args += ["--set", s]
    if backend == "pipeline":
        _native.use_python_workers(sys.executable)
    _native.experiment(args)
    return Path(out) if out is not None else Path(f"results/{which}-{scale}-seed{seed}")


def load_episodes(folder: str | os.PathLike[str]) -> dict[str, Any]:
    """An experiment folder's ``episodes.csv`` (or that file) as numpy arrays by column name:
    ``experiment``, ``agent``, ``condition``, ``outcome`` (str); ``gng``, ``trial``, ``trial_id``,
    ``episode``, ``steps``, ``decisions`` (int64); ``return`` (float64); ``end_x``, ``end_y``,
    ``end_theta``, ``max_feature`` (float32)."""
    return _native.load_episodes(os.fspath(folder))
