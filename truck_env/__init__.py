"""truck_env: a verified 12-DOF tractor-semitrailer simulator with Gymnasium environments.

The physics lives in the Rust extension ``truck_env._core`` (see ``rust-core/``); this package
adds the Pythonic layer: :func:`simulate` for whole runs, the command line, and (in later
modules) the Gymnasium environments.
"""

from truck_env._core import INPUT_NAMES, OUTPUT_NAMES, PRESETS, Params, SteerProfile, __version__
from truck_env.sim import Run, simulate

__all__ = [
    "INPUT_NAMES",
    "OUTPUT_NAMES",
    "PRESETS",
    "Params",
    "Run",
    "SteerProfile",
    "__version__",
    "simulate",
]
