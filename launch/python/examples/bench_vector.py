"""Steps per second of the navigation environment for N robots, four ways:

- ``NavVecEnv(N)``: N robots stepped in Rust, one call a step, numpy arrays out;
- ``SyncVectorEnv``: gymnasium's Python loop over N ``NavEnv`` (one Rust call per robot);
- the same two with a GNG model (features, winner, Top-N in every observation);
- the Rust in-process runner (``soda bench``'s run: N primitive-action Sarsa(lambda) agents over
  the same network, one thread, no Python).

Every figure is robot-steps per second (N robots x steps / wall time), actions drawn beforehand,
best of ``--repeat`` runs.

    python examples/bench_vector.py [--steps 200000] [--repeat 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
from gymnasium.vector import SyncVectorEnv, VectorEnv

import soda_rs
from soda_rs import _native


def timed(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def vector_rate(n: int, steps: int, repeat: int, gng: str | None, sync: bool) -> float:
    ticks = max(1, steps // n)
    actions = np.random.default_rng(0).integers(0, 4, (ticks, n))
    env: VectorEnv
    if sync:
        env = SyncVectorEnv([lambda: soda_rs.NavEnv(map="tmaze", gng=gng) for _ in range(n)])
    else:
        env = soda_rs.NavVecEnv(n, map="tmaze", gng=gng)

    def go():
        env.reset(seed=1)
        for a in actions:
            env.step(a)

    return ticks * n / timed(go, repeat)


def babbled_network(d: Path) -> str:
    env = soda_rs.NavEnv(map="tmaze", timeout=30001)
    obs, _ = env.reset(seed=1)
    rng = np.random.default_rng(1)
    scans = [obs["ranges"]]
    while len(scans) < 20000:
        a = int(rng.integers(4))
        for _ in range(20):
            scans.append(env.step(a)[0]["ranges"])
    path = str(d / "bench.gng")
    soda_rs.Gng("soda-laser").fit(np.stack(scans)).save(path)
    return path


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=200_000, help="robot-steps per measurement")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--sizes", default="1,16,256")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    sizes = [int(s) for s in a.sizes.split(",")]
    rows = []
    with tempfile.TemporaryDirectory() as d:
        model = babbled_network(Path(d))
        units = soda_rs.Gng.load(model).units
        for n in sizes:
            row: dict[str, float] = {"N": n}
            row["NavVecEnv"] = vector_rate(n, a.steps, a.repeat, None, sync=False)
            row["SyncVectorEnv"] = vector_rate(n, a.steps // 4, a.repeat, None, sync=True)
            row["NavVecEnv+gng"] = vector_rate(n, a.steps, a.repeat, model, sync=False)
            row["SyncVectorEnv+gng"] = vector_rate(n, a.steps // 4, a.repeat, model, sync=True)
            ticks = max(1, a.steps // n)
            best = float("inf")
            for k in range(a.repeat):
                steps, secs = _native.bench_in_process(n, ticks, model, str(Path(d) / f"run{n}-{k}"))
                best = min(best, secs)
            row["in-process runner"] = steps / best
            rows.append(row)
            if not a.json:
                print(" ".join(f"{k} {v:,.0f}" for k, v in row.items()), flush=True)
    if a.json:
        print(json.dumps({"units": units, "rows": rows}, indent=2))
    else:
        print(f"(network of {units} units; robot-steps per second, best of {a.repeat})")


if __name__ == "__main__":
    main()
