"""``soda_rs.experiment``: one of the paper's experiments, through the pipeline, as ``soda experiment``."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

from . import _native


def find_workers() -> Path | None:
    """The folder of the worker binaries ``soda-sim``, ``soda-perception`` and ``soda-agent``:
    ``$SODA_BIN_DIR``; else the folder on ``PATH`` that holds them (``cargo install --path
    launch``); else the checkout this package was built from, ``target/release`` then
    ``target/debug`` (``cargo build --release -p soda-launch``). ``None`` if none holds all three."""
    names = _native.worker_names()
    env = os.environ.get("SODA_BIN_DIR")
    if env:
        return Path(env)
    found = shutil.which(names[0])
    candidates = [Path(found).parent] if found else []
    root = Path(_native.source_dir()).parent.parent
    candidates += [root / "target" / "release", root / "target" / "debug"]
    for d in candidates:
        if all((d / n).is_file() and os.access(d / n, os.X_OK) for n in names):
            return d
    return None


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
    bin_dir: str | os.PathLike[str] | None = None,
) -> Path:
    """Runs ``soda experiment WHICH`` (``tf``, ``hc``, ``tmaze`` or ``aces``) in this process, with
    the CLI's flags (``sets`` are its ``--set PATH=VALUE``, as a dict or ``PATH=VALUE`` strings)
    and its progress bar on stderr. Returns the experiment folder (``out``, default
    ``results/<which>-<scale>-seed<seed>``).

    The pipeline backend starts the three worker binaries: from ``bin_dir`` if given, else
    where ``find_workers`` finds them; ``backend="in-process"`` runs the reference runner in
    this process (the same numbers) and needs none.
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
        d = Path(bin_dir) if bin_dir is not None else find_workers()
        if d is None:
            names = ", ".join(_native.worker_names())
            raise _native.SodaError(
                f"cannot find the worker binaries ({names}) on PATH, in $SODA_BIN_DIR or in the checkout's "
                "target/release or target/debug: build them with `cargo install --locked --path launch` "
                "(or `cargo build --release -p soda-launch`), or set SODA_BIN_DIR, or pass backend='in-process'"
            )
        before = os.environ.get("SODA_BIN_DIR")
        os.environ["SODA_BIN_DIR"] = os.fspath(d)
        try:
            _native.experiment(args)
        finally:
            if before is None:
                del os.environ["SODA_BIN_DIR"]
            else:
                os.environ["SODA_BIN_DIR"] = before
    else:
        _native.experiment(args)
    return Path(out) if out is not None else Path(f"results/{which}-{scale}-seed{seed}")


def load_episodes(folder: str | os.PathLike[str]) -> dict[str, Any]:
    """An experiment folder's ``episodes.csv`` (or that file) as numpy arrays by column name:
    ``experiment``, ``agent``, ``condition``, ``outcome`` (str); ``gng``, ``trial``, ``trial_id``,
    ``episode``, ``steps``, ``decisions`` (int64); ``return`` (float64); ``end_x``, ``end_y``,
    ``end_theta``, ``max_feature`` (float32)."""
    return _native.load_episodes(os.fspath(folder))
