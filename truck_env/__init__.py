"""truck_env: a verified 12-DOF tractor-semitrailer simulator with Gymnasium environments.

The physics lives in the Rust extension ``truck_env._core`` (see ``rust-core/``); this package
adds the Pythonic layer: :func:`simulate` for whole runs, the command line, and (in later
modules) the Gymnasium environments. Refusals are ``ValueError`` subclasses with fields:
:class:`ParameterError` (``key``, ``value``, ``allowed``, ``range``; :class:`ArgumentError` is
one about an argument as the caller named it), :class:`StateError` and :class:`ArrayError`.
"""

from truck_env._core import (
    INPUT_NAMES,
    OUTPUT_NAMES,
    PRESETS,
    ArrayError,
    ParameterError,
    Params,
    StateError,
    SteerProfile,
    __version__,
)
from truck_env.errors import ArgumentError
from truck_env.sim import Run, simulate

__all__ = [
    "ArgumentError",
    "ArrayError",
    "INPUT_NAMES",
    "OUTPUT_NAMES",
    "PRESETS",
    "ParameterError",
    "Params",
    "Run",
    "StateError",
    "SteerProfile",
    "__version__",
    "simulate",
]

# Gymnasium ids: `gymnasium.make` builds TruckEnv (wrapped in TimeLimit), `gymnasium.make_vec`
# the native TruckVectorEnv. max_episode_steps is the default task's own time limit.
import gymnasium as _gym  # noqa: E402

from truck_env.envs import TruckEnv, TruckVectorEnv  # noqa: E402

for _id, _task, _steps in (("DoubleLaneChange-v0", "dlc", 450), ("StepSteer-v0", "ssc", 160)):
    if f"truck_env/{_id}" not in _gym.registry:
        _gym.register(
            id=f"truck_env/{_id}",
            entry_point="truck_env.envs:TruckEnv",
            vector_entry_point="truck_env.envs:TruckVectorEnv",
            max_episode_steps=_steps,
            kwargs={"task": _task},
        )

__all__ += ["TruckEnv", "TruckVectorEnv"]
