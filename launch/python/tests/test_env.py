"""The single environment: the Gymnasium checker, determinism, the simulator's scans, the reward rule."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import soda_rs


def test_registered_and_passes_check_env():
    env = gymnasium.make("soda_rs/Nav-v0", map="tmaze")
    check_env(env.unwrapped, skip_render_check=True)
    assert isinstance(env.action_space, gymnasium.spaces.Discrete) and env.action_space.n == 4
    space = env.observation_space
    assert set(space.spaces) == {"ranges", "stall", "compass"}
    assert space["ranges"].shape == (180,) and space["ranges"].dtype == np.float32
    assert space["ranges"].high.max() == np.float32(8.0)


def test_check_env_with_a_network_and_tiles(tmp_path):
    env = soda_rs.NavEnv(map="tmaze", timeout=300)
    obs, _ = env.reset(seed=5)
    scans = [obs["ranges"]]
    rng = np.random.default_rng(0)
    for _ in range(300):
        obs, *_ = env.step(int(rng.integers(4)))
        scans.append(obs["ranges"])
    model = tmp_path / "net.gng"
    soda_rs.Gng("soda-laser", max_units=20).fit(np.stack(scans)).save(model)
    env = soda_rs.NavEnv(map="aces", gng=str(model), top_n=3)
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=1)
    g = soda_rs.Gng.load(model)
    assert set(obs) == {"ranges", "stall", "compass", "tile", "activations", "winner", "top_n"}
    assert obs["activations"].shape == (g.units,)
    np.testing.assert_array_equal(obs["activations"], g.features(obs["ranges"])[0])
    assert obs["winner"] == g.winner(obs["ranges"])[0]
    np.testing.assert_array_equal(obs["top_n"], g.top_n(obs["ranges"], 3)[0])
    assert env.observation_space["tile"].contains(obs["tile"])


def run(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs["ranges"]]
    for a in actions:
        obs, *_ = env.step(int(a))
        out.append(obs["ranges"])
    return np.stack(out)


def test_scans_equal_the_rust_simulator_for_the_same_seed_and_actions():
    actions = np.random.default_rng(3).integers(0, 4, 500)
    env = soda_rs.NavEnv(map="tmaze")
    for seed in (0, 1, 2**40 + 7):
        got = run(env, seed, actions)
        want = soda_rs.simulate_scans("tmaze", seed, actions.tolist())
        assert got.dtype == np.float32 and got.shape == (501, 180)
        np.testing.assert_array_equal(got, want)
    # Another seed gives other scans (the sensor noise), and a reset with a seed repeats bit for bit.
    assert not np.array_equal(run(env, 1, actions), run(env, 2, actions))
    np.testing.assert_array_equal(run(env, 9, actions), run(env, 9, actions))


def test_reward_stall_goal_and_timeout(goal_ahead_map):
    env = soda_rs.NavEnv(map=goal_ahead_map)
    env.reset(seed=1)
    # Backward from 0.5 m with a 0.2 m robot: the wall stops it within a dozen steps.
    rewards = [env.step(1)[1] for _ in range(20)]
    assert rewards[0] == -1.0 and rewards[-1] == -6.0
    obs, _ = env.reset()
    assert obs["stall"] == 0
    for n in range(1, 200):
        obs, r, terminated, truncated, info = env.step(0)
        if terminated:
            break
        assert r in (-1.0, -6.0)
    assert terminated and not truncated and r == 0.0 and info["pose"][0] >= 1.5 and info["steps"] == n
    env = soda_rs.NavEnv(map=goal_ahead_map, timeout=5)
    env.reset(seed=1)
    ends = [env.step(2)[2:4] for _ in range(5)]
    assert ends == [(False, False)] * 4 + [(False, True)]


def test_reset_without_seed_continues_the_streams():
    env = soda_rs.NavEnv()
    a, _ = env.reset(seed=4)
    b, _ = env.reset()
    assert not np.array_equal(a["ranges"], b["ranges"])  # the laser noise goes on
    env2 = soda_rs.NavEnv()
    env2.reset(seed=4)
    np.testing.assert_array_equal(env2.reset()[0]["ranges"], b["ranges"])


def test_bad_inputs_raise_with_the_cli_messages(tmp_path):
    with pytest.raises(soda_rs.SodaError, match="did you mean `tmaze`"):
        gymnasium.make("soda_rs/Nav-v0", map="tmaz")
    env = soda_rs.NavEnv()
    with pytest.raises(soda_rs.SodaError, match="never been reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(soda_rs.SodaError, match="action 4"):
        env.step(4)
    bad = tmp_path / "bad.gng"
    bad.write_bytes(b"not a model")
    with pytest.raises(soda_rs.SodaError, match="bad.gng"):
        soda_rs.NavEnv(gng=str(bad))
    with pytest.raises(soda_rs.SodaError, match="timeout 0"):
        soda_rs.NavEnv(timeout=0)
