"""Tabular Q-learning of the T-maze over the GNG's winner, with soda_rs.

1. Babble: a random walk in the T-maze records laser scans; a GNG learns prototypes of them.
2. Learn: Q-learning over the state (winner, compass, stall) and the four primitive actions,
   each chosen action held for ``hold`` steps (a 30-step hold is 0.75 m or 60 degrees); Q
   starts at 0, above every return (all rewards are at most 0), so the greedy policy explores
   what it has not tried.

    python examples/qlearn_tmaze.py                   # 300 episodes, about a minute
    python examples/qlearn_tmaze.py --episodes 100    # the test's size

Prints the steps of every episode and, at the end, the mean of the first and last tenth.
"""

from __future__ import annotations

import argparse
import tempfile
from collections import defaultdict
from pathlib import Path

import gymnasium
import numpy as np

import soda_rs


def babble(steps: int, hold: int, seed: int) -> np.ndarray:
    """Scans of a random walk: a random primitive action held for ``hold`` steps at a time."""
    env = gymnasium.make("soda_rs/Nav-v0", map="tmaze", timeout=steps + 1)
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    scans = [obs["ranges"]]
    while len(scans) <= steps:
        a = int(rng.integers(4))
        for _ in range(hold):
            obs, *_ = env.step(a)
            scans.append(obs["ranges"])
    return np.stack(scans)


def learn(gng_file: str, episodes: int, hold: int, seed: int, timeout=10000, alpha=0.3, gamma=1.0, epsilon=0.0) -> list[int]:
    env = gymnasium.make("soda_rs/Nav-v0", map="tmaze", gng=gng_file, timeout=timeout)
    rng = np.random.default_rng(seed)
    q: dict[tuple, np.ndarray] = defaultdict(lambda: np.zeros(4))
    key = lambda o: (int(o["winner"]), int(o["compass"]), int(o["stall"]))  # noqa: E731
    lengths = []
    obs, _ = env.reset(seed=seed)
    for _ in range(episodes):
        s, done, steps = key(obs), False, 0
        while not done:
            a = int(rng.integers(4)) if rng.random() < epsilon else int(rng.choice(np.flatnonzero(q[s] == q[s].max())))
            ret, terminated = 0.0, False
            for _ in range(hold):
                obs, r, terminated, truncated, _ = env.step(a)
                ret, steps = ret + float(r), steps + 1
                if terminated or truncated:
                    break
            done = terminated or truncated
            s2 = key(obs)
            target = ret if terminated else ret + gamma * q[s2].max()
            q[s][a] += alpha * (target - q[s][a])
            s = s2
        lengths.append(steps)
        obs, _ = env.reset()
    return lengths


def main(argv: list[str] | None = None) -> list[int]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=300)
    p.add_argument("--babble", type=int, default=30000, help="steps of the random walk the GNG learns from")
    p.add_argument("--babble-hold", type=int, default=40, help="steps each random action of the walk is held")
    p.add_argument("--units", type=int, default=35, help="the GNG's largest size")
    p.add_argument("--hold", type=int, default=30, help="primitive steps each chosen action is held")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args(argv)

    scans = babble(a.babble, a.babble_hold, a.seed)
    gng = soda_rs.Gng("soda-laser", max_units=a.units).fit(scans)
    with tempfile.TemporaryDirectory() as d:
        model = str(Path(d) / "tmaze.gng")
        gng.save(model)
        lengths = learn(model, a.episodes, a.hold, a.seed)
    for i, n in enumerate(lengths):
        print(f"episode {i}: {n} steps")
    tenth = max(1, len(lengths) // 10)
    print(f"{gng.units} units; mean steps, first tenth {np.mean(lengths[:tenth]):.0f}, last tenth {np.mean(lengths[-tenth:]):.0f}")
    return lengths


if __name__ == "__main__":
    main()
