"""soda_rs/Options-v0: the Gymnasium checker on three maps, bit-for-bit resets, the reward and
step counts of an option, the vector form against SyncVectorEnv, copies, and refusals."""

from __future__ import annotations

import copy
import pickle

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import soda_rs


@pytest.mark.parametrize("map_name", ["tmaze", "aces3", "file"])
def test_check_env_passes(map_name, small_gng, goal_ahead_map):
    env = gymnasium.make("soda_rs/Options-v0", map=goal_ahead_map if map_name == "file" else map_name, gng=small_gng)
    check_env(env.unwrapped, skip_render_check=True)
    space = env.observation_space
    assert env.action_space == gymnasium.spaces.Discrete(4) and len(soda_rs.ACTIONS) == 4
    assert set(space.spaces) == ({"winner", "compass", "stall", "tile"} if map_name == "aces3" else {"winner", "compass", "stall"})
    assert space["winner"].n == soda_rs.Gng.load(small_gng).units


def test_check_env_with_activations_and_ranges(small_gng):
    env = soda_rs.OptionsEnv(map="tmaze", gng=small_gng, activations=True, ranges=True, options="macros", frozen=True)
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=2)
    obs, *_ = env.step(0)
    g = soda_rs.Gng.load(small_gng)
    np.testing.assert_array_equal(obs["activations"], g.features(obs["ranges"])[0])
    assert obs["winner"] == g.winner(obs["ranges"])[0]


def trace(env, seed, actions):
    obs, info = env.reset(seed=seed)
    out = [(obs, info)]
    for a in actions:
        out.append(env.step(int(a)))
    return out


def same(x, y):
    if isinstance(x, dict):
        return x.keys() == y.keys() and all(same(x[k], y[k]) for k in x)
    if isinstance(x, (tuple, list)):
        return len(x) == len(y) and all(same(a, b) for a, b in zip(x, y))
    return np.array_equal(x, y)


def test_reset_with_a_seed_repeats_bit_for_bit(small_gng):
    actions = np.random.default_rng(4).integers(0, 4, 60)
    env = soda_rs.OptionsEnv(map="tmaze", gng=small_gng, ranges=True)
    first = trace(env, 7, actions)
    assert same(trace(env, 7, actions), first), "the options start over with the seed"
    assert same(trace(soda_rs.OptionsEnv(map="tmaze", gng=small_gng, ranges=True), 7, actions), first)
    assert not same(trace(env, 8, actions), first)


def test_an_option_reports_its_steps_rewards_and_the_timeout(small_gng):
    env = soda_rs.OptionsEnv(map="tmaze", gng=small_gng, timeout=500)
    assert env.core.timeout == 500 and env.core.gamma == 1.0
    env.reset(seed=1)
    total, truncated = 0, False
    while not truncated:
        obs, r, terminated, truncated, info = env.step(0)
        k = info["steps"]
        assert k >= 1 and info["tf_steps"] + info["hc_steps"] == k
        assert -6 * k <= r <= -k and info["discounted"] == r and info["gamma_k"] == 1.0  # gamma 1
        total += k
        assert info["episode_steps"] == total and not terminated
    assert total == 500, "the timeout cuts the last option off"
    # The next episode of the trial, then gamma < 1 through a --set.
    obs, info = env.reset()
    assert info["episode_steps"] == 0
    env = soda_rs.OptionsEnv(map="tmaze", gng=small_gng, sets=["agent.nav.sarsa.gamma=0.99"])
    env.reset(seed=1)
    _, r, _, _, info = env.step(2)
    assert info["gamma_k"] == pytest.approx(0.99 ** info["steps"]) and info["discounted"] > r


def test_the_goal_terminates(small_gng, goal_ahead_map):
    env = soda_rs.OptionsEnv(map=goal_ahead_map, gng=small_gng, options="primitive")
    env.reset(seed=1)
    for _ in range(100):
        _, r, terminated, truncated, info = env.step(0)
        if terminated:
            break
    assert terminated and not truncated and r == 0.0 and info["pose"][0] >= 1.5


def test_vector_env_equals_sync_vector_env_of_single_envs(small_gng, goal_ahead_map):
    n, kw = 4, dict(map=goal_ahead_map, gng=small_gng, timeout=120)
    ours = gymnasium.make_vec("soda_rs/Options-v0", num_envs=n, vectorization_mode="vector_entry_point", **kw)
    assert isinstance(ours.unwrapped, soda_rs.OptionsVecEnv)
    theirs = SyncVectorEnv([lambda: soda_rs.OptionsEnv(**kw) for _ in range(n)])
    assert ours.metadata["autoreset_mode"] == theirs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert ours.observation_space == theirs.observation_space and ours.action_space == theirs.action_space
    a, _ = ours.reset(seed=11)
    b, _ = theirs.reset(seed=11)
    assert same(a, b)
    rng = np.random.default_rng(0)
    ends = resets = 0
    done = np.zeros(n, dtype=bool)
    for _ in range(80):
        actions = np.where(rng.random(n) < 0.7, 0, rng.integers(0, 4, n))
        x, y = ours.step(actions), theirs.step(actions)
        assert same(x[0], y[0]) and ours.observation_space.contains(x[0])
        for i in (1, 2, 3):
            np.testing.assert_array_equal(x[i], y[i])
        for k in soda_rs.env.OPTION_INFO:
            np.testing.assert_array_equal(x[4][k], y[4][k])
        assert x[0]["winner"].shape == (n,) and x[1].dtype == np.float64
        # The step after an episode's end is the reset: reward 0, nothing ran.
        assert (x[1][done] == 0).all() and (x[4]["steps"][done] == 0).all()
        assert (x[4]["episode_steps"][done] == 0).all() and not (x[2] | x[3])[done].any()
        resets += int(done.sum())
        done = x[2] | x[3]
        ends += int(done.sum())
    assert ends > 0 and resets > 0
    obs, info = ours.reset(options={"reset_mask": [False, True, False, False]})
    assert info["episode_steps"][1] == 0


def test_copies_go_on_as_the_original_and_pickling_is_refused(small_gng):
    env = soda_rs.OptionsEnv(map="tmaze", gng=small_gng)
    env.reset(seed=5)
    for a in (0, 1, 2):
        env.step(a)
    twin = copy.deepcopy(env)
    actions = [3, 0, 0, 2, 1, 0, 3]
    assert same([twin.step(a) for a in actions], [env.step(a) for a in actions])
    vec = soda_rs.OptionsVecEnv(2, map="tmaze", gng=small_gng)
    vec.reset(seed=1)
    vtwin = copy.deepcopy(vec)
    assert same(vtwin.step(np.array([0, 3])), vec.step(np.array([0, 3])))
    for e in (env, vec):
        with pytest.raises(TypeError, match="cannot be pickled.*fix"):
            pickle.dumps(e)


@pytest.mark.filterwarnings("ignore:.*render_mode")
@pytest.mark.parametrize(
    "kw, message",
    [
        (dict(gng=None), "gng None: fix: gng=MODEL"),
        (dict(options="learnt"), 'options "learnt": fix: "learned"'),
        (dict(map="tmaz"), "map: .*did you mean `tmaze`"),
        (dict(timeout=0), "timeout 0: fix: at least 1 step"),
        (dict(sets=["agent.tf.stall_ends=true"]), "sets: --set agent.tf.stall_ends: `agent.tf` has no field `stall_ends`; fix: valid fields here"),
        (dict(sets=["agent.nav.sarsa.alpha=2"]), "agent.nav.sarsa.alpha.*fix: use a number from 0 to 1"),
        (dict(sets=["sim.forward_speed=fast"]), "sets: --set sim.forward_speed=fast.*fix"),
        (dict(sets="agent.tf.stall_terminates=true"), "sets 'agent.tf.stall_terminates=true': fix: a list"),
        (dict(render_mode="human"), "render_mode 'human': fix"),
    ],
)
def test_bad_arguments_are_refused_naming_the_fix(small_gng, kw, message):
    with pytest.raises(ValueError, match=message):
        gymnasium.make("soda_rs/Options-v0", **{"map": "tmaze", "gng": small_gng, **kw})


def test_bad_files_and_steps_are_refused(small_gng, tmp_path):
    bad = tmp_path / "bad.gng"
    bad.write_bytes(b"not a model")
    with pytest.raises(ValueError, match="gng: .*bad.gng.*fix"):
        soda_rs.OptionsEnv(gng=str(bad))
    with pytest.raises(ValueError, match="num_envs 0; fix: at least 1 robot"):
        soda_rs.OptionsVecEnv(0, gng=small_gng)
    env = soda_rs.OptionsEnv(gng=small_gng)
    with pytest.raises(soda_rs.SodaError, match="never been reset"):
        env.step(0)
    env.reset(seed=0)
    for a in (4, -1):
        with pytest.raises(ValueError, match=f"action {a}.*fix: 0 \\(forward\\)"):
            env.step(a)


def test_options_file_starts_a_trial_from_saved_options(small_gng, tmp_path):
    """Options saved after two episodes: a fresh env started from the file goes on as the
    original's options would (same tables, so the same next episode under one seed), learning
    or frozen; a wrong file or network is a ValueError naming the file and the fix."""
    sets = ["agent.nav.timeout=300"]
    env = soda_rs.OptionsEnv(map="tmaze", gng=small_gng, sets=sets)
    env.reset(seed=4)
    for _ in range(2):
        done = False
        while not done:
            _, _, term, trunc, _ = env.step(0)
            done = term or trunc
        env.reset()
    path = tmp_path / "trial-0.opt"
    env.core.save_options(0, str(path))
    data = path.read_bytes()
    assert data[:8] == b"SODAOPT\0"
    a = gymnasium.make("soda_rs/Options-v0", map="tmaze", gng=small_gng, sets=sets, options_file=str(path))
    b = soda_rs.OptionsEnv(map="tmaze", gng=small_gng, sets=sets, options_file=str(path))
    fresh = soda_rs.OptionsEnv(map="tmaze", gng=small_gng, sets=sets)
    runs = [trace(e, 9, [0, 1, 2, 3] * 5) for e in (a, b, fresh)]
    assert repr(runs[0]) == repr(runs[1]), "one file, one seed: the same trial"
    assert repr(runs[0]) != repr(runs[2]), "the saved options are not untrained ones"
    b.core.save_options(0, str(tmp_path / "again.opt"))
    frozen = soda_rs.OptionsEnv(map="tmaze", gng=small_gng, sets=sets, options_file=str(path), frozen=True)
    frozen.reset(seed=1)
    frozen.step(0)
    frozen.core.save_options(0, str(tmp_path / "frozen.opt"))
    bad = tmp_path / "bad.opt"
    bad.write_bytes(data[:-4])
    with pytest.raises(ValueError, match=r"bad\.opt is truncated.*save it again"):
        soda_rs.OptionsEnv(map="tmaze", gng=small_gng, options_file=str(bad))
    with pytest.raises(ValueError, match="not a SODA options file"):
        soda_rs.OptionsEnv(map="tmaze", gng=small_gng, options_file=small_gng)
    with pytest.raises(ValueError, match="learned options"):
        soda_rs.OptionsEnv(map="tmaze", gng=small_gng, options="macros", options_file=str(path))
    other = soda_rs.Gng.load(small_gng)
    wrong = bytearray(data)
    wrong[12:16] = (other.units + 1).to_bytes(4, "little")
    (tmp_path / "units.opt").write_bytes(bytes(wrong))
    with pytest.raises(ValueError, match=f"network of {other.units + 1} units, this one has {other.units}"):
        soda_rs.OptionsEnv(map="tmaze", gng=small_gng, options_file=str(tmp_path / "units.opt"))
