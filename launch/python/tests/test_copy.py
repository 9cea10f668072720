"""Copies and counts: an environment deep-copied goes on as the original; pickling is refused
with its reason; a count out of range is refused, as the CLI refuses it."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import soda_rs


def scans_after(env, actions):
    out = []
    for a in actions:
        obs, *_ = env.step(a)
        out.append(obs["ranges"])
    return np.stack(out)


def small_network(tmp_path):
    env = soda_rs.NavEnv(map="tmaze", timeout=200)
    obs, _ = env.reset(seed=2)
    scans = [obs["ranges"]] + list(scans_after(env, [i % 4 for i in range(200)]))
    model = tmp_path / "net.gng"
    soda_rs.Gng("soda-laser", max_units=12).fit(np.stack(scans)).save(model)
    return str(model)


def test_a_deep_copy_goes_on_as_the_original():
    actions = np.random.default_rng(1).integers(0, 4, 300).tolist()
    env = soda_rs.NavEnv(map="tmaze")
    env.reset(seed=4)
    scans_after(env, actions[:50])
    twin = copy.deepcopy(env)
    np.testing.assert_array_equal(scans_after(twin, actions[50:]), scans_after(env, actions[50:]))
    # The copy is its own world: stepping one leaves the other where it was.
    scans_after(env, [0] * 10)
    assert twin.unwrapped._core is not env.unwrapped._core


def test_a_vector_env_deep_copy_goes_on_as_the_original(goal_ahead_map):
    env = soda_rs.NavVecEnv(3, map=goal_ahead_map, timeout=40)
    env.reset(seed=9)
    rng = np.random.default_rng(2)
    for _ in range(20):
        env.step(rng.integers(0, 4, 3))
    twin = copy.deepcopy(env)
    for _ in range(60):
        a = rng.integers(0, 4, 3)
        got, want = twin.step(a), env.step(a)
        np.testing.assert_array_equal(got[0]["ranges"], want[0]["ranges"])
        np.testing.assert_array_equal(got[1], want[1])
        np.testing.assert_array_equal(got[2], want[2])


@pytest.mark.parametrize("make", [lambda: soda_rs.NavEnv(map="tmaze"), lambda: soda_rs.NavVecEnv(2, map="tmaze")])
def test_pickling_is_refused_with_its_reason(make):
    env = make()
    with pytest.raises(TypeError, match="cannot be pickled.*fix"):
        pickle.dumps(env)


def test_counts_out_of_range_are_refused(tmp_path):
    model = small_network(tmp_path)
    units = soda_rs.Gng.load(model).units
    top = min(units, soda_rs.MAX_TOP_N)
    for bad in (0, -1, top + 1):
        with pytest.raises(soda_rs.SodaError, match=f"top_n {bad}: fix: 1 to {top}"):
            soda_rs.NavEnv(map="tmaze", gng=model, top_n=bad)
        with pytest.raises(soda_rs.SodaError, match=f"n {bad}: fix: 1 to {top}"):
            soda_rs.Gng.load(model).top_n(np.zeros((1, soda_rs.BEAMS), np.float32), bad)
    with pytest.raises(soda_rs.SodaError, match="top_n 3 without a network"):
        soda_rs.NavEnv(map="tmaze", top_n=3)
    with pytest.raises(soda_rs.SodaError, match="timeout 0"):
        soda_rs.NavEnv(map="tmaze", timeout=0)
    assert soda_rs.NavEnv(map="tmaze", gng=model, top_n=top).observation_space["top_n"].shape == (top,)
