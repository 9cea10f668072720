"""Gymnasium environments of the SODA navigation task (paper section 4.4), stepped in Rust.

``NavEnv`` is one robot (``gymnasium.make("soda_rs/Nav-v0", map="tmaze")``); ``NavVecEnv`` is
``num_envs`` robots stepped together in Rust with the GIL released
(``gymnasium.make_vec("soda_rs/Nav-v0", num_envs=N)``, or ``soda_rs.NavVecEnv(N)``).
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _native

#: The primitive actions A0, by index: the motor basis' unit vectors.
ACTIONS = ("forward", "backward", "left", "right")

_SEED_HIGH = 2**63


def _observation_space(core: _native.NavCore) -> spaces.Dict:
    """The documented observation of one robot (see ``NavEnv``)."""
    entries: dict[str, spaces.Space] = {
        "ranges": spaces.Box(0.0, np.float32(core.max_range), shape=(_native.BEAMS,), dtype=np.float32),
        "stall": spaces.Discrete(2),
        "compass": spaces.Discrete(8),
    }
    if core.tiles is not None:
        entries["tile"] = spaces.MultiDiscrete(np.array(core.tiles, dtype=np.int64))
    if core.units > 0:
        entries["activations"] = spaces.Box(0.0, 1.0, shape=(core.units,), dtype=np.float32)
        entries["winner"] = spaces.Discrete(core.units)
        entries["top_n"] = spaces.MultiDiscrete(np.full(core.top_n, core.units, dtype=np.int64))
    return spaces.Dict(entries)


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

    def _one(self, obs: dict[str, np.ndarray]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, v in obs.items():
            out[k] = v[0] if v.ndim > 1 else np.int64(v[0])
        return out

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if seed is None and not self._has_world:
            seed = int(self.np_random.integers(0, _SEED_HIGH))
        obs, info = self._core.reset([seed])
        self._has_world = True
        return self._one(obs), {"pose": info["pose"][0], "steps": int(info["steps"][0])}

    def step(self, action):
        obs, reward, terminated, truncated, info = self._core.step(np.array([action], dtype=np.int64))
        return (
            self._one(obs),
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
        if isinstance(seed, (list, tuple)):
            if len(seed) != self.num_envs:
                raise _native.SodaError(f"reset: {len(seed)} seeds for {self.num_envs} robots; fix: one per robot")
            super().reset(seed=None)
            seeds = list(seed)
        else:
            super().reset(seed=seed)
            seeds = [None if seed is None else seed + i for i in range(self.num_envs)]
        mask = None
        if options is not None and "reset_mask" in options:
            mask = [bool(m) for m in np.asarray(options["reset_mask"], dtype=bool)]
        for i in range(self.num_envs):
            if seeds[i] is None and not self._has_world[i]:
                seeds[i] = int(self.np_random.integers(0, _SEED_HIGH))
        obs, info = self._core.reset(seeds, mask)
        self._has_world |= True if mask is None else np.array(mask)
        return obs, self._info(info)

    def step(self, actions):
        obs, reward, terminated, truncated, info = self._core.step(np.asarray(actions, dtype=np.int64))
        return obs, reward, terminated, truncated, self._info(info)

