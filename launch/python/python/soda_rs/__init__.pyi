"""Type stubs of ``soda_rs`` (the Python modules beside them carry their own annotations)."""

from ._experiment import experiment as experiment, load_episodes as load_episodes
from ._gng import PRESETS as PRESETS, Gng as Gng
from ._native import (
    BEAMS as BEAMS,
    MAX_TOP_N as MAX_TOP_N,
    SodaError as SodaError,
    builtin_maps as builtin_maps,
    simulate_scans as simulate_scans,
)
from .env import (
    ACTIONS as ACTIONS,
    NavEnv as NavEnv,
    NavVecEnv as NavVecEnv,
    OptionsEnv as OptionsEnv,
    OptionsVecEnv as OptionsVecEnv,
)

__version__: str
__all__: list[str]
