"""Speed of ``OptionsVecEnv`` from Python: options a second and primitive steps a second for N robots.

Each step runs one high-level action per robot to its end in Rust (the GIL released); random
high-level actions drawn beforehand; the options learn as they run. Every figure is the best
of ``--repeat`` runs of ``--decisions`` steps after a reset with seed 1.

    python examples/bench_options.py --gng MODEL [--robots 64] [--decisions 200] [--options learned]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import soda_rs


def main(argv: list[str] | None = None) -> dict[str, float]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--gng", required=True, help="a GNG model file")
    p.add_argument("--map", default="tmaze")
    p.add_argument("--robots", type=int, default=64)
    p.add_argument("--decisions", type=int, default=200, help="vector steps per run")
    p.add_argument("--options", default="learned", help="learned, macros or primitive")
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args(argv)
    env = soda_rs.OptionsVecEnv(a.robots, map=a.map, gng=a.gng, options=a.options)
    actions = np.random.default_rng(0).integers(0, 4, (a.decisions, a.robots))
    best = None
    for _ in range(a.repeat):
        env.reset(seed=1)
        options = steps = 0
        t = time.perf_counter()
        for row in actions:
            *_, info = env.step(row)
            ran = info["steps"]
            options, steps = options + int((ran > 0).sum()), steps + int(ran.sum())
        secs = time.perf_counter() - t
        if best is None or secs < best[2]:
            best = (options, steps, secs)
    options, steps, secs = best
    out = {"options_per_s": options / secs, "steps_per_s": steps / secs, "steps_per_option": steps / options}
    print(
        f"{a.robots} robots, {a.options}: {out['options_per_s']:,.0f} options/s, {out['steps_per_s']:,.0f} "
        f"primitive steps/s ({out['steps_per_option']:.1f} steps an option; {options} options in {secs:.2f} s, best of {a.repeat})"
    )
    return out


if __name__ == "__main__":
    main()
