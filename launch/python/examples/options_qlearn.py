"""Tabular Q-learning of the T-maze over SODA's options against Q-learning over primitives, with soda_rs.

1. Babble and fit a GNG as ``qlearn_tmaze.py`` does (the same network serves both learners).
2. Primitives: ``qlearn_tmaze.learn``, Q-learning over (winner, compass, stall) and the four
   primitive actions, each held for ``hold`` steps (``soda_rs/Nav-v0``).
3. Options: Q-learning over the same state and the four high-level actions of
   ``soda_rs/Options-v0`` (each one A1 option, TF then HC, run to its end in Rust; the options
   learn as they run). The SMDP target is ``R + gamma^k max Q(s', .)`` with the env's
   discounted return ``R`` and ``gamma^k``; Q starts at 0, above every return, so acting
   greedily explores.

    python examples/options_qlearn.py --plot curves.png           # 300 episodes each
    python examples/options_qlearn.py --episodes 3 --timeout 1500  # the test's size

Prints the mean steps of the first and last tenth of each; ``--plot`` draws both learning
curves into one figure (needs matplotlib: ``pip install "./launch/python[examples]"``).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

import gymnasium
import numpy as np

import soda_rs

sys.path.insert(0, str(Path(__file__).resolve().parent))
import qlearn_tmaze  # noqa: E402  (the primitive example beside this one)


def learn_options(gng_file: str, episodes: int, seed: int, timeout: int, alpha=0.3) -> list[int]:
    env = gymnasium.make("soda_rs/Options-v0", map="tmaze", gng=gng_file, timeout=timeout)
    rng = np.random.default_rng(seed)
    q: dict[tuple, np.ndarray] = defaultdict(lambda: np.zeros(4))
    key = lambda o: (int(o["winner"]), int(o["compass"]), int(o["stall"]))  # noqa: E731
    lengths = []
    obs, _ = env.reset(seed=seed)
    for _ in range(episodes):
        s, done = key(obs), False
        while not done:
            o = int(rng.choice(np.flatnonzero(q[s] == q[s].max())))
            obs, _, terminated, truncated, info = env.step(o)
            s2 = key(obs)
            target = info["discounted"] + (0.0 if terminated else info["gamma_k"] * q[s2].max())
            q[s][o] += alpha * (target - q[s][o])
            s, done = s2, terminated or truncated
        lengths.append(info["episode_steps"])
        obs, _ = env.reset()
    return lengths


def plot(path: str, curves: dict[str, list[int]], block: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.6), dpi=100)
    for name, lengths in curves.items():
        x = np.asarray(lengths, dtype=float)
        b = x[: len(x) // block * block].reshape(-1, block).mean(axis=1) if len(x) >= block else x
        ax.plot((np.arange(len(b)) + 0.5) * (len(x) / len(b)), b, label=name)
    ax.set(xlabel="episode", ylabel="primitive steps per episode", title="T-maze, tabular Q-learning, one trial")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)


def main(argv: list[str] | None = None) -> dict[str, list[int]]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=300)
    p.add_argument("--timeout", type=int, default=10_000, help="primitive steps before an episode is truncated")
    p.add_argument("--babble", type=int, default=30000, help="steps of the random walk the GNG learns from")
    p.add_argument("--babble-hold", type=int, default=40, help="steps each random action of the walk is held")
    p.add_argument("--units", type=int, default=35, help="the GNG's largest size")
    p.add_argument("--hold", type=int, default=30, help="primitive steps each chosen primitive is held")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--plot", help="a PNG to draw both learning curves into")
    a = p.parse_args(argv)

    gng = soda_rs.Gng("soda-laser", max_units=a.units).fit(qlearn_tmaze.babble(a.babble, a.babble_hold, a.seed))
    with tempfile.TemporaryDirectory() as d:
        model = str(Path(d) / "tmaze.gng")
        gng.save(model)
        curves = {
            f"primitives held {a.hold} steps (Nav-v0)": qlearn_tmaze.learn(model, a.episodes, a.hold, a.seed, timeout=a.timeout),
            "A1 options (Options-v0)": learn_options(model, a.episodes, a.seed, a.timeout),
        }
    tenth = max(1, a.episodes // 10)
    for name, lengths in curves.items():
        print(f"{name}: mean steps, first tenth {np.mean(lengths[:tenth]):.0f}, last tenth {np.mean(lengths[-tenth:]):.0f}")
    if a.plot:
        plot(a.plot, curves, block=max(1, a.episodes // 30))
        print(f"wrote {a.plot}")
    return curves


if __name__ == "__main__":
    main()
