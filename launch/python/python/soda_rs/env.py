"""Gymnasium environments of the SODA navigation task (paper section 4.4), stepped in Rust.

``NavEnv`` is one robot over the primitive actions (``gymnasium.make("soda_rs/Nav-v0",
map="tmaze")``); ``NavVecEnv`` is ``num_envs`` robots stepped together in Rust with the GIL
released (``gymnasium.make_vec("soda_rs/Nav-v0", num_envs=N)``, or ``soda_rs.NavVecEnv(N)``).
``OptionsEnv`` and ``OptionsVecEnv`` (``soda_rs/Options-v0``) are the same task over the
high-level actions A1, each step one option run to its end.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _native

#: The primitive actions A0, by index: the motor basis' unit vectors. In ``Options-v0`` action
#: ``i`` is the high-level action of progress action ``i`` (its TF option, then HC).
ACTIONS = ("forward", "backward", "left", "right")

_SEED_HIGH = 2**63


def _spaces(
    core: _native.NavCore | _native.OptionsCore, *, ranges: bool, activations: bool, top_n: int | None
) -> spaces.Dict:
    """One robot's observation: ``stall``, ``compass``, ``tile`` where the map has tiles,
    ``winner`` with a network, and whichever of the rest is asked for."""
    entries: dict[str, spaces.Space] = {"stall": spaces.Discrete(2), "compass": spaces.Discrete(8)}
    if ranges:
        entries["ranges"] = spaces.Box(0.0, np.float32(core.max_range), shape=(_native.BEAMS,), dtype=np.float32)
    if core.tiles is not None:
        entries["tile"] = spaces.MultiDiscrete(np.array(core.tiles, dtype=np.int64))
    if core.units > 0:
        entries["winner"] = spaces.Discrete(core.units)
    if activations:
        entries["activations"] = spaces.Box(0.0, 1.0, shape=(core.units,), dtype=np.float32)
    if top_n is not None:
        entries["top_n"] = spaces.MultiDiscrete(np.full(top_n, core.units, dtype=np.int64))
    return spaces.Dict(entries)


def _observation_space(core: _native.NavCore) -> spaces.Dict:
    """The documented observation of one robot (see ``NavEnv``)."""
    network = core.units > 0
    return _spaces(core, ranges=True, activations=network, top_n=core.top_n if network else None)


def _one(obs: dict[str, np.ndarray]) -> dict[str, Any]:
    """Robot 0's entries of a batched observation."""
    return {k: v[0] if v.ndim > 1 else np.int64(v[0]) for k, v in obs.items()}


def _vector_seeds(env: VectorEnv, seed: int | list[int | None] | None, has_world: np.ndarray) -> list[int | None]:
    """Seeds the robots as ``SyncVectorEnv`` seeds its sub-environments (``seed + i``, or a list
    given); a robot never reset gets one drawn from the env's generator."""
    if isinstance(seed, (list, tuple)):
        if len(seed) != env.num_envs:
            raise _native.SodaError(f"reset: {len(seed)} seeds for {env.num_envs} robots; fix: one per robot")
        VectorEnv.reset(env, seed=None)
        seeds = list(seed)
    else:
        VectorEnv.reset(env, seed=seed)
        seeds = [None if seed is None else seed + i for i in range(env.num_envs)]
    for i in range(env.num_envs):
        if seeds[i] is None and not has_world[i]:
            seeds[i] = int(env.np_random.integers(0, _SEED_HIGH))
    return seeds


def _reset_mask(options: dict[str, Any] | None) -> list[bool] | None:
    if options is not None and "reset_mask" in options:
        return [bool(m) for m in np.asarray(options["reset_mask"], dtype=bool)]
    return None


class NavEnv(gymnasium.Env):
    """One robot of the SODA navigation task.

    Parameters: ``map`` a built-in map name (``tmaze``, ``aces``, ``aces3``, ``aces3-traced``) or a map file
    (native ``.toml`` or ROS ``map_server`` ``.yaml``); ``gng`` a GNG model file
    (``soda gng fit``, ``soda babble``, ``soda_rs.Gng.save``) to add its features to the
    observation; ``timeout`` steps before an episode is truncated (default 10,000, the
    paper's); ``top_n`` how many unit indices ``top_n`` holds (1 to 8, default
    min(8, units)); ``sim_config`` a
    simulator config file (TOML, as ``soda config defaults sim`` prints).

    Observation, a ``Dict``:

    - ``ranges``: ``Box(0, 8, (180,), float32)``, the laser ranges in metres, beam 0 at -90 deg
      (right) to beam 179 at +90 deg (left), with the simulator's sensor noise;
    - ``stall``: ``Discrete(2)``, 1 if the last move hit a wall and was undone;
    - ``compass``: ``Discrete(8)``, the heading in eight 45 deg sectors, 0 east, counter-clockwise;
    - ``tile``: ``MultiDiscrete([nx, ny])``, the position tile (only where the map or
      ``sim_config`` sets a tile size, as ACES does);
    - with ``gng``: ``activations`` ``Box(0, 1, (units,), float32)`` the Gaussian features,
      ``winner`` ``Discrete(units)`` the nearest unit, ``top_n`` ``MultiDiscrete`` the
      ``top_n`` units of largest feature, largest first.

    Action: ``Discrete(4)``, the primitive actions forward, backward, turn left, turn right
    (0.25 m/s or 20 deg/s for one 0.1 s tick, with motor noise).

    Reward as the navigation agents': -1 a step, -6 a step that stalls, 0 the step that reaches
    the goal, which terminates the episode; after ``timeout`` steps the episode is truncated.
    ``reset(seed=s)`` starts a fresh world whose random streams come from ``s``, so it repeats
    bit for bit; ``reset()`` puts the robot back at the start and the streams go on.
    ``info`` holds ``pose`` (x, y, theta in m and rad, ground truth) and ``steps``.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        map: str = "tmaze",
        gng: str | None = None,
        timeout: int | None = None,
        top_n: int | None = None,
        sim_config: str | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise _native.SodaError(f"render_mode {render_mode!r}: fix: leave it None (nothing is rendered)")
        self._core = _native.NavCore(map, 1, gng, timeout, top_n, sim_config, False)
        self.observation_space = _observation_space(self._core)
        self.action_space = spaces.Discrete(4)
        self._has_world = False

    @property
    def core(self) -> _native.NavCore:
        """The Rust core (its ``map_name``, ``bounds``, ``timeout``, ``rewards``, ``units``)."""
        return self._core

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if seed is None and not self._has_world:
            seed = int(self.np_random.integers(0, _SEED_HIGH))
        obs, info = self._core.reset([seed])
        self._has_world = True
        return _one(obs), {"pose": info["pose"][0], "steps": int(info["steps"][0])}

    def step(self, action):
        obs, reward, terminated, truncated, info = self._core.step(np.array([action], dtype=np.int64))
        return (
            _one(obs),
            float(reward[0]),
            bool(terminated[0]),
            bool(truncated[0]),
            {"pose": info["pose"][0], "steps": int(info["steps"][0])},
        )


class NavVecEnv(VectorEnv):
    """``num_envs`` robots of ``NavEnv``, stepped together in Rust with the GIL released.

    Observations, rewards, terminations and truncations are numpy arrays over the robots
    (the ``Dict`` of ``NavEnv`` batched by ``gymnasium.vector.utils.batch_space``). Robot
    ``i`` behaves as ``NavEnv`` reset with seed ``seed + i`` (a list of seeds is taken too),
    as ``gymnasium.vector.SyncVectorEnv`` seeds its sub-environments, so the two give the same
    numbers. Autoreset is gymnasium's default mode, ``AutoresetMode.NEXT_STEP``: the step after
    a robot's episode ends resets that robot (its action is ignored) and returns the first
    observation of the new episode with reward 0, not terminated, not truncated.
    ``reset(options={"reset_mask": mask})`` resets only the robots where ``mask`` is true.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        map: str = "tmaze",
        gng: str | None = None,
        timeout: int | None = None,
        top_n: int | None = None,
        sim_config: str | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise _native.SodaError(f"render_mode {render_mode!r}: fix: leave it None (nothing is rendered)")
        self._core = _native.NavCore(map, num_envs, gng, timeout, top_n, sim_config, True)
        self.num_envs = num_envs
        self.single_observation_space = _observation_space(self._core)
        self.single_action_space = spaces.Discrete(4)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._has_world = np.zeros(num_envs, dtype=bool)

    @property
    def core(self) -> _native.NavCore:
        return self._core

    def _info(self, info: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        every = np.ones(self.num_envs, dtype=bool)
        return {"pose": info["pose"], "_pose": every, "steps": info["steps"], "_steps": every.copy()}

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        seeds, mask = _vector_seeds(self, seed, self._has_world), _reset_mask(options)
        obs, info = self._core.reset(seeds, mask)
        self._has_world |= True if mask is None else np.array(mask)
        return obs, self._info(info)

    def step(self, actions):
        obs, reward, terminated, truncated, info = self._core.step(np.asarray(actions, dtype=np.int64))
        return obs, reward, terminated, truncated, self._info(info)



def _options_core(num_envs: int, autoreset: bool, render_mode: str | None, **kw: Any) -> _native.OptionsCore:
    if render_mode is not None:
        raise ValueError(f"render_mode {render_mode!r}: fix: leave it None (nothing is rendered)")
    if kw["gng"] is None:
        raise ValueError("gng None: fix: gng=MODEL, a GNG model file (soda babble, soda gng fit, soda_rs.Gng.save); the options need its winner")
    sets = kw.pop("sets")
    if isinstance(sets, str) or not all(isinstance(x, str) for x in sets):
        raise ValueError(f"sets {sets!r}: fix: a list of 'PATH=VALUE' strings, e.g. ['agent.tf.stall_terminates=true']")
    return _native.OptionsCore(num_envs=num_envs, autoreset=autoreset, sets=list(sets), **kw)


def _options_space(core: _native.OptionsCore) -> spaces.Dict:
    """The documented observation of one robot (see ``OptionsEnv``)."""
    return _spaces(core, ranges=core.has_ranges, activations=core.has_activations, top_n=None)


#: The entries of an ``OptionsEnv`` step's ``info``, one number each (``pose`` three).
OPTION_INFO = ("steps", "discounted", "gamma_k", "tf_steps", "hc_steps", "episode_steps", "pose")


class OptionsEnv(gymnasium.Env):
    """One robot of the SODA navigation task over high-level actions (paper section 4.4).

    Each step is one high-level action of A1, run in Rust to its end: action ``i`` (one of
    ``ACTIONS``) starts the trajectory-following option ``TF_ij`` from the winner ``j`` where
    the robot stands, then the hill-climbing option ``HC`` of the prototype it reached
    (``options="learned"``, the paper's A1), or the open-loop macro pair of the earlier SODA
    (``"macros"``), or one primitive step (``"primitive"``). The options learn as they run,
    across the episodes of a seed, with their own Sarsa(lambda) (section 4.4); ``frozen=True``
    sets their step size to 0. What learns over the four high-level actions is the caller.

    Parameters: ``map`` a built-in map name or a map file; ``gng`` a GNG model file (required:
    the options are defined by its prototypes); ``timeout`` primitive steps before an episode
    is truncated (default 10,000); ``sim_config`` a simulator config file; ``sets`` a list of
    ``"PATH=VALUE"`` overrides of ``agent.*`` and ``sim.*`` as ``soda experiment --set`` takes
    them (applied after ``timeout`` and ``sim_config``); ``activations`` / ``ranges`` add the
    features and the laser ranges where the option ended to the observation; ``options_file``
    learned options to start from at each ``reset(seed=...)`` instead of untrained ones (an
    experiment's ``options/trial-<id>.opt``, or ``core.save_options(0, path)``), learning on
    or ``frozen``; it needs ``options="learned"`` and the network they learned on.

    Observation, a ``Dict``: ``winner`` ``Discrete(units)``, ``compass`` ``Discrete(8)``,
    ``stall`` ``Discrete(2)``, ``tile`` ``MultiDiscrete([nx, ny])`` where the map has tiles;
    with the flags ``activations`` ``Box(0, 1, (units,), float32)`` and ``ranges``
    ``Box(0, 8, (180,), float32)``.

    Reward: the sum of the navigation rewards (-1 a step, -6 a stall, 0 into the goal) over the
    option's primitive steps. ``terminated`` at the goal; ``truncated`` when the timeout runs
    out mid-option (the option is cut off). ``info``: ``steps`` (k, the option's primitive
    steps), ``discounted`` (sum of gamma^t r_t) and ``gamma_k`` for an SMDP learner,
    ``tf_steps`` and ``hc_steps`` (its legs), ``episode_steps`` and ``pose``.
    ``reset(seed=s)`` starts a new trial (world, random streams, untrained options or
    ``options_file``'s) that repeats
    bit for bit; ``reset()`` is the trial's next episode, the options as they learned.
    Bad arguments raise ``ValueError`` naming the argument and the fix.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        map: str = "tmaze",
        gng: str | None = None,
        options: str = "learned",
        frozen: bool = False,
        timeout: int | None = None,
        sim_config: str | None = None,
        sets: list[str] | tuple[str, ...] = (),
        activations: bool = False,
        ranges: bool = False,
        render_mode: str | None = None,
        options_file: str | None = None,
    ) -> None:
        self._core = _options_core(
            1, False, render_mode, map=map, gng=gng, options=options, frozen=frozen, timeout=timeout,
            sim_config=sim_config, sets=sets, activations=activations, ranges=ranges, options_file=options_file,
        )  # fmt: skip
        self.observation_space = _options_space(self._core)
        self.action_space = spaces.Discrete(4)
        self._has_world = False

    @property
    def core(self) -> _native.OptionsCore:
        """The Rust core (its ``units``, ``timeout``, ``gamma``, ``rewards``, ``options``)."""
        return self._core

    @staticmethod
    def _info(info: dict[str, np.ndarray]) -> dict[str, Any]:
        out: dict[str, Any] = {k: v[0].item() for k, v in info.items() if k != "pose"}
        out["pose"] = info["pose"][0]
        return out

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if seed is None and not self._has_world:
            seed = int(self.np_random.integers(0, _SEED_HIGH))
        obs, info = self._core.reset([seed])
        self._has_world = True
        return _one(obs), self._info(info)

    def step(self, action):
        obs, reward, terminated, truncated, info = self._core.step(np.array([action], dtype=np.int64))
        return _one(obs), float(reward[0]), bool(terminated[0]), bool(truncated[0]), self._info(info)


class OptionsVecEnv(VectorEnv):
    """``num_envs`` robots of ``OptionsEnv``, each step one high-level action per robot run to its
    end in Rust with the GIL released (robots' options take different numbers of primitive
    steps; the step returns when every robot's has ended).

    Robot ``i`` behaves as ``OptionsEnv`` reset with seed ``seed + i`` (a list of seeds is taken
    too). Autoreset is ``AutoresetMode.NEXT_STEP``: the step after a robot's episode ends puts
    it back at the start for the trial's next episode (its options keep what they learned),
    ignores its action and returns reward 0, not terminated, not truncated, ``steps`` 0.
    ``reset(options={"reset_mask": mask})`` resets only the robots where ``mask`` is true.
    ``info`` holds the arrays of ``OptionsEnv``'s entries, each with its ``_`` mask.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        map: str = "tmaze",
        gng: str | None = None,
        options: str = "learned",
        frozen: bool = False,
        timeout: int | None = None,
        sim_config: str | None = None,
        sets: list[str] | tuple[str, ...] = (),
        activations: bool = False,
        ranges: bool = False,
        render_mode: str | None = None,
        options_file: str | None = None,
    ) -> None:
        self._core = _options_core(
            num_envs, True, render_mode, map=map, gng=gng, options=options, frozen=frozen, timeout=timeout,
            sim_config=sim_config, sets=sets, activations=activations, ranges=ranges, options_file=options_file,
        )  # fmt: skip
        self.num_envs = num_envs
        self.single_observation_space = _options_space(self._core)
        self.single_action_space = spaces.Discrete(4)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._has_world = np.zeros(num_envs, dtype=bool)

    @property
    def core(self) -> _native.OptionsCore:
        return self._core

    def _info(self, info: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {}
        for k, v in info.items():
            out[k], out["_" + k] = v, np.ones(self.num_envs, dtype=bool)
        return out

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        seeds, mask = _vector_seeds(self, seed, self._has_world), _reset_mask(options)
        obs, info = self._core.reset(seeds, mask)
        self._has_world |= True if mask is None else np.array(mask)
        return obs, self._info(info)

    def step(self, actions):
        obs, reward, terminated, truncated, info = self._core.step(np.asarray(actions, dtype=np.int64))
        return obs, reward, terminated, truncated, self._info(info)
