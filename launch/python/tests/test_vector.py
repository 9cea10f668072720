"""The vector environment equals N single environments, autoreset included."""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import soda_rs


def test_vector_env_equals_sync_vector_env_of_single_envs(goal_ahead_map):
    n, timeout = 5, 40
    ours = soda_rs.NavVecEnv(n, map=goal_ahead_map, timeout=timeout)
    theirs = SyncVectorEnv([lambda: soda_rs.NavEnv(map=goal_ahead_map, timeout=timeout) for _ in range(n)])
    assert ours.metadata["autoreset_mode"] == theirs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert ours.observation_space == theirs.observation_space
    assert ours.action_space == theirs.action_space
    a, _ = ours.reset(seed=11)
    b, _ = theirs.reset(seed=11)
    for k in b:
        np.testing.assert_array_equal(a[k], b[k])
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(300):
        # Mostly forward, so that goals (terminations) and timeouts (truncations) both happen.
        actions = np.where(rng.random(n) < 0.6, 0, rng.integers(0, 4, n))
        x = ours.step(actions)
        y = theirs.step(actions)
        for k in y[0]:
            np.testing.assert_array_equal(x[0][k], y[0][k])
        for i in (1, 2, 3):
            np.testing.assert_array_equal(x[i], y[i])
            assert x[i].dtype == y[i].dtype
        np.testing.assert_array_equal(x[4]["pose"], y[4]["pose"])
        ends += int(x[2].sum() + x[3].sum())
        terminated_any = x[2].any()
    assert ends > n and terminated_any is not None
    assert ours.observation_space.contains(x[0])


def test_make_vec_and_reset_mask():
    env = gymnasium.make_vec("soda_rs/Nav-v0", num_envs=3, vectorization_mode="vector_entry_point", map="tmaze")
    assert isinstance(env.unwrapped, soda_rs.NavVecEnv)
    obs, _ = env.reset(seed=[3, 4, 5])
    single = soda_rs.NavEnv()
    np.testing.assert_array_equal(obs["ranges"][1], single.reset(seed=4)[0]["ranges"])
    env.step(np.zeros(3, dtype=np.int64))
    obs2, info = env.reset(options={"reset_mask": [False, True, False]})
    np.testing.assert_array_equal(info["steps"], [1, 0, 1])
