"""Reference controllers to compare a learned policy with: doing nothing, and a classical
roll-stability controller of the kind fitted to production trucks.

Both act on the environments' observation batch ``(N, 19)`` (see ``TruckEnv``'s table) and
return the action batch ``(N, 7)``, like a stable-baselines3 policy's ``predict``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from truck_env import _core

_LTR_TRACTOR = _core.OBS_NAMES.index("ltr_tractor")
_LTR_TRAILER = _core.OBS_NAMES.index("ltr_trailer")


class Uncontrolled:
    """The driver model alone: zero correction, no brakes."""

    name = "uncontrolled"

    def act(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros((obs.shape[0], _core.ACTION_DIM), np.float32)


@dataclass
class RollStabilityBraking:
    """Threshold differential braking on the load-transfer ratio (an RSC system).

    Production roll-stability systems (e.g. on tractor-semitrailers since the mid 2000s) brake
    when a rollover indicator crosses a threshold: the speed drops, and braking the outside
    wheels harder adds a yaw moment that opens the turn. Here the indicator is the worse unit's
    |LTR| and the command ramps linearly from ``ltr_on`` (no braking) to ``ltr_full`` (full
    command). The outside wheels (the loaded side: right in a left turn, LTR > 0) get the full
    command on the tractor drive axle and the trailer axle, the inside wheels ``inner_share`` of
    it, the steer axle ``front_share``. It never steers.
    """

    ltr_on: float = 0.45
    ltr_full: float = 0.75
    inner_share: float = 0.4
    front_share: float = 0.3
    name: str = "roll_stability_braking"

    def act(self, obs: np.ndarray) -> np.ndarray:
        ltr_tr = obs[:, _LTR_TRACTOR]
        ltr_tl = obs[:, _LTR_TRAILER]
        risk = np.maximum(np.abs(ltr_tr), np.abs(ltr_tl))
        b = np.clip((risk - self.ltr_on) / (self.ltr_full - self.ltr_on), 0.0, 1.0)
        right_loaded = ltr_tl >= 0.0  # LTR > 0: right wheels loaded (left turn): right is outside
        outer, inner = b, self.inner_share * b
        left = np.where(right_loaded, inner, outer)
        right = np.where(right_loaded, outer, inner)
        a = np.zeros((obs.shape[0], _core.ACTION_DIM), np.float32)
        a[:, 1] = self.front_share * left   # FL
        a[:, 2] = self.front_share * right  # FR
        a[:, 3] = left                      # RL
        a[:, 4] = right                     # RR
        a[:, 5] = left                      # TL
        a[:, 6] = right                     # TR
        return a
