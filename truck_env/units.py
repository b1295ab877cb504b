"""Units at the edges: the constants that turn the core's SI into the units people read.

The core works in SI throughout (``_core.OUTPUT_NAMES`` carry their units); the Python layer
converts only where it reports, with the unit in every name (``tractor_ay_g``). Each constant
has this one home: import it from here, never restate it.
"""

from __future__ import annotations

G_MPS2 = 9.81
"""1 g [m/s^2], to express accelerations in g: the paper's value, which is also the ``paper``
preset's ``gravity_mps2`` (so a_y / g of a run is in the model's own g)."""
