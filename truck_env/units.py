"""Units people use for quantities the core takes in SI: the caller's unit, the core's, and the
exact conversion the Python layer applies (km/h and degrees in, m/s and radians to the core)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

__all__ = ["DEG", "G_MPS2", "KMH", "Unit", "si"]

G_MPS2 = 9.81
"""1 g [m/s^2], to express accelerations in g: the paper's value, which is also the ``paper``
preset's ``gravity_mps2`` (so a_y / g of a run is in the model's own g). Its one home."""


@dataclass(frozen=True)
class Unit:
    """A unit people use for a quantity the core takes in SI."""

    name: str  #: the caller's unit ("km/h"; "" for a plain number)
    core: str  #: the core's unit for it ("m/s")
    factor: float  #: caller's value = factor x core value (3.6)
    to_core: Callable[[float], float]  #: the exact conversion the Python layer applies


KMH = Unit("km/h", "m/s", 3.6, lambda v: v / 3.6)
DEG = Unit("deg", "rad", 180.0 / math.pi, math.radians)


def si(name: str) -> Unit:
    """A unit the caller and the core share (no conversion)."""
    return Unit(name, name, 1.0, float)
