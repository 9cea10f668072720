"""Type stubs of the Rust extension ``soda_rs._native`` (launch/python/src)."""

from typing import Any

import numpy as np
import numpy.typing as npt

BEAMS: int
MAX_TOP_N: int
VERSION: str

class SodaError(Exception):
    """An error of SODA-rs, with the ``soda`` command's message."""

class NavCore:
    """``num_envs`` robots of the navigation task, stepped in Rust (the core of ``NavEnv``)."""

    def __init__(
        self,
        map: str,
        num_envs: int = 1,
        gng: str | None = None,
        timeout: int | None = None,
        top_n: int | None = None,
        sim_config: str | None = None,
        autoreset: bool = False,
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def units(self) -> int: ...
    @property
    def top_n(self) -> int: ...
    @property
    def tiles(self) -> tuple[int, int] | None: ...
    @property
    def max_range(self) -> float: ...
    @property
    def timeout(self) -> int: ...
    @property
    def map_name(self) -> str: ...
    @property
    def bounds(self) -> tuple[float, float, float, float]: ...
    @property
    def rewards(self) -> tuple[float, float, float]:
        """(step, stall, goal)."""
    def reset(
        self, seeds: list[int | None], mask: list[bool] | None = None
    ) -> tuple[dict[str, npt.NDArray[Any]], dict[str, npt.NDArray[Any]]]: ...
    def step(
        self, actions: npt.NDArray[np.int64]
    ) -> tuple[
        dict[str, npt.NDArray[Any]],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        dict[str, npt.NDArray[Any]],
    ]: ...

class GngCore:
    """The GNG of ``soda gng`` (wrapped by ``soda_rs.Gng``)."""

    def __init__(self, preset: str = "fritzke", overrides: list[str] = ..., config: str | None = None) -> None: ...
    @staticmethod
    def load(path: str) -> GngCore: ...
    @staticmethod
    def read_csv(path: str, header: bool = False) -> npt.NDArray[np.float32]: ...
    def fit(self, x: npt.NDArray[np.float32], epochs: int = 1, shuffle: bool = False, seed: int = 1) -> None: ...
    def partial_fit(self, x: npt.NDArray[np.float32]) -> None: ...
    def features(self, x: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]: ...
    def winner(self, x: npt.NDArray[np.float32]) -> npt.NDArray[np.int64]: ...
    def top_n(self, x: npt.NDArray[np.float32], n: int = 3) -> npt.NDArray[np.int64]: ...
    def quantization_error(self, x: npt.NDArray[np.float32]) -> float: ...
    def save(self, path: str) -> None: ...
    def to_bytes(self) -> bytes: ...
    def params_toml(self) -> str: ...
    @property
    def fitted(self) -> bool: ...
    @property
    def dim(self) -> int: ...
    @property
    def units(self) -> int: ...
    @property
    def edges(self) -> int: ...
    @property
    def components(self) -> int: ...
    @property
    def signals(self) -> int: ...
    @property
    def sigma(self) -> float: ...
    @property
    def prototypes(self) -> npt.NDArray[np.float32]: ...
    @property
    def edge_list(self) -> npt.NDArray[np.int64]: ...

def simulate_scans(map: str, seed: int, actions: list[int]) -> npt.NDArray[np.float32]:
    """The Rust simulator alone: ``len(actions) + 1`` scans of a one-robot world with run seed ``seed``."""

def experiment(args: list[str]) -> None:
    """``soda experiment ARGS...`` in this process."""

def load_episodes(folder: str) -> dict[str, npt.NDArray[Any]]: ...
def worker_names() -> list[str]: ...
def use_python_workers(python: str) -> None:
    """This process's pipelines start their workers as ``python -m soda_rs._worker``."""

def worker_main(args: list[str]) -> int:
    """One pipeline worker, ``ROLE --spec FILE --pipeline P``; returns its exit code."""

def builtin_maps() -> list[str]: ...
def source_dir() -> str: ...
def bench_in_process(slots: int, ticks: int, model: str, dir: str) -> tuple[int, float]:
    """The Rust in-process runner on ``soda bench``'s run: (trial-steps, seconds)."""

class OptionsCore:
    """``num_envs`` robots of the navigation task over high-level actions, each step one A1
    option per robot run to its end in Rust (the core of ``OptionsEnv``). Bad arguments raise
    ``ValueError``."""

    def __init__(
        self,
        map: str,
        gng: str,
        num_envs: int = 1,
        options: str = "learned",
        frozen: bool = False,
        autoreset: bool = False,
        timeout: int | None = None,
        sim_config: str | None = None,
        sets: list[str] = ...,
        activations: bool = False,
        ranges: bool = False,
        options_file: str | None = None,
    ) -> None: ...
    def save_options(self, robot: int, path: str) -> None:
        """Saves robot ``robot``'s learned options (their Q tables and epsilon clocks) for a
        later ``options_file=``; ``ValueError`` for macros or primitives."""
    @property
    def num_envs(self) -> int: ...
    @property
    def units(self) -> int: ...
    @property
    def tiles(self) -> tuple[int, int] | None: ...
    @property
    def max_range(self) -> float: ...
    @property
    def timeout(self) -> int: ...
    @property
    def gamma(self) -> float:
        """γ per primitive step of ``agent.nav.sarsa`` (of ``discounted`` and ``gamma_k``)."""
    @property
    def options(self) -> str:
        """``learned``, ``macros`` or ``primitive``."""
    @property
    def frozen(self) -> bool: ...
    @property
    def has_activations(self) -> bool: ...
    @property
    def has_ranges(self) -> bool: ...
    @property
    def map_name(self) -> str: ...
    @property
    def rewards(self) -> tuple[float, float, float]:
        """(step, stall, goal)."""
    def reset(
        self, seeds: list[int | None], mask: list[bool] | None = None
    ) -> tuple[dict[str, npt.NDArray[Any]], dict[str, npt.NDArray[Any]]]: ...
    def step(
        self, actions: npt.NDArray[np.int64]
    ) -> tuple[
        dict[str, npt.NDArray[Any]],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        dict[str, npt.NDArray[Any]],
    ]: ...
