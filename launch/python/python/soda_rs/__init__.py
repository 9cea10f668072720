"""SODA-rs from Python: the SODA robot as a Gymnasium environment, its Growing Neural Gas and the
paper's experiments, all run by the Rust libraries.

- ``gymnasium.make("soda_rs/Nav-v0", map="tmaze")``: one robot (``NavEnv``); registered on import.
- ``gymnasium.make_vec("soda_rs/Nav-v0", num_envs=N, vectorization_mode="vector_entry_point")``
  or ``NavVecEnv(N)``: N robots stepped in Rust.
- ``gymnasium.make("soda_rs/Options-v0", map="tmaze", gng=MODEL)``: one robot over high-level
  actions, each step one A1 option run to its end (``OptionsEnv``; ``OptionsVecEnv`` for N).
- ``Gng(preset="fritzke" | "soda-laser", **overrides)``: fit, partial_fit, features, winner,
  top_n, save, load (the model file of ``soda gng``).
- ``experiment("tmaze", scale="quick", out=...)``: ``soda experiment``; ``load_episodes(folder)``.

Errors are ``SodaError`` with the ``soda`` command's messages.
"""

from __future__ import annotations

import gymnasium

from . import _native
from ._experiment import experiment, load_episodes
from ._gng import PRESETS, Gng
from ._native import BEAMS, MAX_TOP_N, SodaError, builtin_maps, simulate_scans
from .env import ACTIONS, NavEnv, NavVecEnv, OptionsEnv, OptionsVecEnv

__version__ = _native.VERSION

__all__ = [
    "ACTIONS",
    "BEAMS",
    "MAX_TOP_N",
    "PRESETS",
    "Gng",
    "NavEnv",
    "NavVecEnv",
    "OptionsEnv",
    "OptionsVecEnv",
    "SodaError",
    "builtin_maps",
    "experiment",
    "load_episodes",
    "simulate_scans",
]

if "soda_rs/Nav-v0" not in gymnasium.registry:
    gymnasium.register(
        id="soda_rs/Nav-v0",
        entry_point="soda_rs.env:NavEnv",
        vector_entry_point="soda_rs.env:NavVecEnv",
    )

if "soda_rs/Options-v0" not in gymnasium.registry:
    gymnasium.register(
        id="soda_rs/Options-v0",
        entry_point="soda_rs.env:OptionsEnv",
        vector_entry_point="soda_rs.env:OptionsVecEnv",
    )
