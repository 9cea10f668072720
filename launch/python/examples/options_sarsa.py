"""Tabular SMDP Sarsa(lambda) over SODA's high-level actions: the paper's navigation learner (section 4.4)
written in Python over ``soda_rs/Options-v0``, whose A1 options run and learn in Rust.

The learner is the Rust options agent's (``agent/src/sarsa.rs``, ``agent.nav.sarsa``): state
(winner, compass, stall), the four high-level actions, alpha 0.1, lambda 0.9, gamma 1.0,
epsilon 0.1 -> 0.01 with a half-life of 100,000 primitive steps, Q0 0, replacing traces that
decay by lambda * gamma^k after an option of k steps and are dropped below 1e-4, the SMDP
target R + gamma^k Q(s', a'); the goal is terminal, a timeout bootstraps. Ties are broken at
random. Each trial is one seed: its first episode starts from ``reset(seed=...)`` (new world,
untrained options), the next ones from ``reset()`` (the options go on learning).

    # the quick T-maze's networks: soda experiment tmaze --out DIR --set 'protocol.agents=["options"]'
    python examples/options_sarsa.py --gng DIR/gng/gng-*.gng --compare DIR --out OUT

Prints the last-10 % and all-episode steps per episode, mean +- s.e. over trials; with
``--out`` writes OUT/steps.csv (trial x episode) and, with matplotlib, OUT/learning_curves.png.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict
from pathlib import Path

import gymnasium
import numpy as np

import soda_rs  # noqa: F401  (registers soda_rs/Options-v0)


def parse(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--gng", nargs="+", required=True, help="GNG model files, one network each")
    p.add_argument("--map", default="tmaze")
    p.add_argument("--trials", type=int, default=3, help="trials per network")
    p.add_argument("--episodes", type=int, default=300)
    p.add_argument("--timeout", type=int, default=10_000, help="primitive steps before an episode is truncated")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--set", dest="sets", action="append", default=["agent.tf.stall_terminates=true"],
                   help="an env override PATH=VALUE (default: the quick T-maze's tf-stall-ends variant)")
    # The navigation learner's parameters, named as in the paper (section 4.4).
    p.add_argument("--alpha", type=float, default=0.1)
    p.add_argument("--lambda", dest="lam", type=float, default=0.9)
    p.add_argument("--gamma", type=float, default=1.0)
    p.add_argument("--epsilon-0", type=float, default=0.1)
    p.add_argument("--epsilon-inf", type=float, default=0.01)
    p.add_argument("--half-life", type=float, default=100_000.0, help="of epsilon, in primitive steps")
    p.add_argument("--q0", type=float, default=0.0)
    p.add_argument("--trace-threshold", type=float, default=1e-4)
    p.add_argument("--compare", help="an experiment folder whose options agent to set beside ours")
    p.add_argument("--out", help="a folder for steps.csv and learning_curves.png")
    return p.parse_args(argv)


def run_trial(a: argparse.Namespace, gng: str, seed: int) -> list[int]:
    """One trial: ``a.episodes`` episodes of one learner; the primitive steps of each."""
    env = gymnasium.make("soda_rs/Options-v0", map=a.map, gng=gng, timeout=a.timeout, sets=a.sets)
    assert env.unwrapped.core.gamma == a.gamma, "the env's discount (agent.nav.sarsa.gamma) is the learner's"
    rng = np.random.default_rng(seed)
    q: dict[tuple, np.ndarray] = defaultdict(lambda: np.full(4, a.q0))
    t = 0  # primitive steps learned from: the t of epsilon_t

    def select(s: tuple) -> int:
        eps = a.epsilon_inf + (a.epsilon_0 - a.epsilon_inf) * 2.0 ** (-t / a.half_life)
        if rng.random() < eps:
            return int(rng.integers(4))
        row = q[s]
        return int(rng.choice(np.flatnonzero(row == row.max())))

    def key(obs: dict) -> tuple:
        return int(obs["winner"]), int(obs["compass"]), int(obs["stall"])

    lengths = []
    obs, _ = env.reset(seed=seed)
    for episode in range(a.episodes):
        if episode > 0:
            obs, _ = env.reset()
        traces: dict[tuple, float] = {}
        s = key(obs)
        o = select(s)
        while True:
            obs, _, terminated, truncated, info = env.step(o)
            t += info["steps"]
            R, gamma_k = info["discounted"], info["gamma_k"]  # sum gamma^i r_i over the option's k steps
            s2 = key(obs)
            o2 = None if terminated else select(s2)
            target = R if terminated else R + gamma_k * q[s2][o2]
            delta = target - q[s][o]
            traces[(s, o)] = 1.0  # replacing trace
            for (x, b), e in traces.items():
                q[x][b] += a.alpha * delta * e
            if terminated or truncated:
                break
            d = a.lam * gamma_k
            traces = {k: e * d for k, e in traces.items() if e * d >= a.trace_threshold}
            s, o = s2, o2
        lengths.append(info["episode_steps"])
    env.close()
    return lengths


def tenth_stats(steps: np.ndarray) -> dict[str, tuple[float, float]]:
    """Per-trial means of the first and last 10 % and of all episodes; mean and s.e. over trials."""
    n = max(1, steps.shape[1] // 10)
    parts = {"first 10 %": steps[:, :n], "last 10 %": steps[:, -n:], "all episodes": steps}
    out = {}
    for name, x in parts.items():
        per = x.mean(axis=1)
        out[name] = (float(per.mean()), float(per.std(ddof=1) / np.sqrt(len(per))) if len(per) > 1 else 0.0)
    return out


def rust_options(folder: str) -> np.ndarray:
    """The options agent's steps (trial x episode) of an experiment folder."""
    e = soda_rs.load_episodes(folder)
    ids = sorted(set(e["trial_id"][e["agent"] == "options"].tolist()))
    return np.stack([e["steps"][(e["agent"] == "options") & (e["trial_id"] == i)] for i in ids]).astype(float)


def plot(path: Path, curves: dict[str, np.ndarray], block: int = 5) -> bool:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    fig, ax = plt.subplots(figsize=(6, 3.6), dpi=100)
    for name, steps in curves.items():
        b = steps[:, : steps.shape[1] // block * block].reshape(len(steps), -1, block).mean(axis=2)
        m, se = b.mean(axis=0), b.std(axis=0, ddof=1) / np.sqrt(len(b))
        x = (np.arange(b.shape[1]) + 0.5) * block
        ax.plot(x, m, label=f"{name} ({len(b)} trials)")
        ax.fill_between(x, m - se, m + se, alpha=0.25)
    ax.set(xlabel="episode", ylabel="primitive steps per episode", title="T-maze over options: Sarsa(λ)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    return True


def main(argv: list[str] | None = None) -> np.ndarray:
    a = parse(argv)
    start = time.perf_counter()
    rows = []
    for n, gng in enumerate(a.gng):
        for k in range(a.trials):
            rows.append(run_trial(a, gng, seed=a.seed * 1_000_000 + n * 1_000 + k))
            print(f"network {n} trial {k}: last episode {rows[-1][-1]} steps", flush=True)
    steps = np.array(rows, dtype=float)
    print(f"{len(rows)} trials x {a.episodes} episodes in {time.perf_counter() - start:.0f} s")
    curves = {"Python Sarsa(λ) over Options-v0": steps}
    if a.compare:
        curves["Rust options agent"] = rust_options(a.compare)
    for name, x in curves.items():
        stats = tenth_stats(x)
        print(f"{name}: " + "; ".join(f"{k} {m:.0f} ± {se:.0f}" for k, (m, se) in stats.items()) + f" (n = {len(x)})")
    if a.out:
        out = Path(a.out)
        out.mkdir(parents=True, exist_ok=True)
        np.savetxt(out / "steps.csv", steps, fmt="%d", delimiter=",")
        if plot(out / "learning_curves.png", curves):
            print(f"wrote {out / 'learning_curves.png'}")
    return steps


if __name__ == "__main__":
    main()
