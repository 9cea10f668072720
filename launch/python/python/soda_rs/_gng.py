"""``soda_rs.Gng``: the Growing Neural Gas of ``soda gng`` on numpy arrays."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from . import _native

PRESETS = ("fritzke", "soda-laser")


def _value(v: Any) -> str:
    """A Python value as ``--set PATH=VALUE`` spells it (``soda gng fit``, ``soda experiment``)."""
    if v is None:
        return "none"
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def _rows(x: Any) -> np.ndarray:
    a = np.asarray(x, dtype=np.float32)
    if a.ndim == 1:
        a = a.reshape(1, -1)
    if a.ndim != 2:
        raise _native.SodaError(f"an array of {a.ndim} dimensions; fix: rows of vectors, shape (rows, dim)")
    return a


class Gng:
    """A Growing Neural Gas with the parameters, training order and model file of ``soda gng``.

    ``Gng(preset="fritzke" | "soda-laser", config=None, **overrides)``: ``config`` a GNG config
    file (TOML, as ``soda config defaults gng`` prints) over the preset, then every override
    as ``soda gng fit --set PATH=VALUE`` takes it (``lambda_=50`` or ``**{"lambda": 50}``;
    nested names with ``__`` for the dot, ``decay__subtract__beta=0.0005``; ``None`` clears an
    optional field). ``fit`` trains a fresh network as ``soda gng fit`` does, so the same rows
    give the same model bytes.
    """

    def __init__(self, preset: str = "fritzke", config: str | os.PathLike[str] | None = None, **overrides: Any) -> None:
        sets = [f"{k.rstrip('_').replace('__', '.')}={_value(v)}" for k, v in overrides.items()]
        self._core = _native.GngCore(preset, sets, None if config is None else os.fspath(config))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> "Gng":
        """A model file (``soda gng fit --out``, ``soda babble --out``, ``Gng.save``)."""
        g = cls.__new__(cls)
        g._core = _native.GngCore.load(os.fspath(path))
        return g

    @staticmethod
    def read_csv(path: str | os.PathLike[str], header: bool = False) -> np.ndarray:
        """A CSV file read as ``soda gng fit --input`` reads it: (rows, dim) float32."""
        return _native.GngCore.read_csv(os.fspath(path), header)

    def fit(self, x: Any, epochs: int = 1, shuffle: bool = False, seed: int = 1) -> "Gng":
        """Trains a fresh network on the rows of ``x``: ``epochs`` passes in row order, or shuffled
        before every pass with ``seed`` (``soda gng fit --epochs --shuffle --seed``)."""
        self._core.fit(_rows(x), epochs, shuffle, seed)
        return self

    def partial_fit(self, x: Any) -> "Gng":
        """Goes on training (a fresh network first if none) on the rows of ``x``, in order."""
        self._core.partial_fit(_rows(x))
        return self

    def features(self, x: Any) -> np.ndarray:
        """Gaussian features f_i(y) = exp(-|y - w_i|^2 / 2 sigma^2): (rows, units) float32."""
        return self._core.features(_rows(x))

    def winner(self, x: Any) -> np.ndarray:
        """The nearest unit of every row: (rows,) int64."""
        return self._core.winner(_rows(x))

    def top_n(self, x: Any, n: int = 3) -> np.ndarray:
        """The ``n`` units of largest feature of every row, largest first: (rows, n) int64."""
        return self._core.top_n(_rows(x), n)

    def quantization_error(self, x: Any) -> float:
        """Mean squared distance of the rows to their nearest units."""
        return self._core.quantization_error(_rows(x))

    def save(self, path: str | os.PathLike[str]) -> None:
        """Writes the model file, in the format of ``soda gng fit --out``."""
        self._core.save(os.fspath(path))

    def to_bytes(self) -> bytes:
        """The bytes ``save`` writes."""
        return self._core.to_bytes()

    def params_toml(self) -> str:
        """The parameters, as a ``--gng-config`` file holds them."""
        return self._core.params_toml()

    @property
    def fitted(self) -> bool:
        return self._core.fitted

    @property
    def dim(self) -> int:
        return self._core.dim

    @property
    def units(self) -> int:
        return self._core.units

    @property
    def edges(self) -> int:
        return self._core.edges

    @property
    def components(self) -> int:
        return self._core.components

    @property
    def signals(self) -> int:
        return self._core.signals

    @property
    def sigma(self) -> float:
        """The mean edge length: the features' width."""
        return self._core.sigma

    @property
    def prototypes(self) -> np.ndarray:
        """(units, dim) float32."""
        return self._core.prototypes

    @property
    def edge_list(self) -> np.ndarray:
        """(edges, 3) int64 rows of (i, j, age)."""
        return self._core.edge_list

    def __repr__(self) -> str:
        if not self.fitted:
            return "Gng(unfitted)"
        return f"Gng(units={self.units}, dim={self.dim}, edges={self.edges}, signals={self.signals})"
