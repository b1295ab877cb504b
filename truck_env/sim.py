"""Whole open-loop runs of one tractor-semitrailer, as numpy arrays.

:func:`simulate` is the Python face of ``truck-env simulate``: the same run, the same columns.
Inside, everything is SI (``OUTPUT_NAMES`` carry their units); :meth:`Run.report_columns` and
:meth:`Run.to_csv` convert to the units people read (km/h, degrees, g) with the unit in each name.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from truck_env import _core

G_MPS2 = 9.81
"""Gravity used to express accelerations in g (the core's ``gravity_mps2`` default)."""

MANEUVERS = ("step-steer", "sine", "table")

# (CSV column, core column, scale): the report's unit-suffixed columns.
_REPORT_COLUMNS: tuple[tuple[str, str, float], ...] = (
    ("time_s", "time_s", 1.0),
    ("speed_kmh", "speed_mps", 3.6),
    ("steer_wheel_deg", "steer_wheel_rad", 180.0 / math.pi),
    ("road_wheel_deg", "road_wheel_rad", 180.0 / math.pi),
    ("tractor_ay_g", "tractor_ay_mps2", 1.0 / G_MPS2),
    ("tractor_yaw_rate_degps", "tractor_yaw_rate_radps", 180.0 / math.pi),
    ("trailer_ay_g", "trailer_ay_mps2", 1.0 / G_MPS2),
    ("trailer_yaw_rate_degps", "trailer_yaw_rate_radps", 180.0 / math.pi),
    ("hitch_fx_n", "hitch_fx_n", 1.0),
    ("hitch_fy_n", "hitch_fy_n", 1.0),
    ("hitch_fz_n", "hitch_fz_n", 1.0),
    ("articulation_deg", "articulation_rad", 180.0 / math.pi),
    ("kingpin_offset_m", "kingpin_offset_m", 1.0),
    ("ltr_tractor", "ltr_tractor", 1.0),
    ("ltr_trailer", "ltr_trailer", 1.0),
    ("ltr_front", "ltr_front", 1.0),
    ("ltr_rear", "ltr_rear", 1.0),
    ("tractor_x_m", "tractor_x_m", 1.0),
    ("tractor_y_m", "tractor_y_m", 1.0),
    ("trailer_x_m", "trailer_x_m", 1.0),
    ("trailer_y_m", "trailer_y_m", 1.0),
    ("substeps", "substeps", 1.0),
)
REPORT_COLUMNS: tuple[str, ...] = tuple(c[0] for c in _REPORT_COLUMNS)


@dataclass(frozen=True)
class Run:
    """A run's time history.

    Attributes:
        data: ``(steps + 1, len(OUTPUT_NAMES))`` float64, SI units, first row at t = 0.
        status: ``"running"`` if the run reached its duration, else the numerical guard's verdict
            (``"non_finite"`` or ``"out_of_bounds"``); the rows stop at the last good step.
    """

    data: np.ndarray
    status: str

    @property
    def names(self) -> list[str]:
        return list(_core.OUTPUT_NAMES)

    def __getitem__(self, name: str) -> np.ndarray:
        """One core column (SI), e.g. ``run["hitch_fy_n"]``."""
        try:
            j = _core.OUTPUT_NAMES.index(name)
        except ValueError:
            raise KeyError(f"no column {name!r}; columns: {', '.join(_core.OUTPUT_NAMES)}") from None
        return self.data[:, j]

    def report_columns(self) -> dict[str, np.ndarray]:
        """The CSV's columns in reporting units (km/h, deg, deg/s, g), unit in each name."""
        return {out: self[src] * scale for out, src, scale in _REPORT_COLUMNS}

    def to_csv(self, path: str | Path) -> Path:
        """Write :meth:`report_columns` to ``path`` (one row per step)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        cols = self.report_columns()
        with path.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(cols)
            for row in zip(*cols.values()):
                w.writerow(f"{v:.9g}" for v in row)
        return path


def steer_profile(
    maneuver: str,
    *,
    steer_deg: float = 10.0,
    onset_s: float = 1.0,
    ramp_s: float = 0.2,
    frequency_hz: float = 0.5,
    cycles: float = 0.0,
    table_csv: str | None = None,
) -> _core.SteerProfile:
    """The steering-wheel profile of a named manoeuvre (``steer_deg`` is the steering-wheel angle)."""
    amp = math.radians(steer_deg)
    if maneuver == "step-steer":
        return _core.SteerProfile.step(amp, onset_s, ramp_s)
    if maneuver == "sine":
        return _core.SteerProfile.sine(amp, frequency_hz, onset_s, cycles)
    if maneuver == "table":
        if table_csv is None:
            raise ValueError("maneuver 'table' needs a steering table (CSV text with time_s, steer_wheel_deg)")
        return _core.SteerProfile.from_csv(table_csv)
    raise ValueError(f"maneuver = {maneuver!r} is invalid: it must be one of {', '.join(MANEUVERS)}")


def simulate(
    maneuver: str = "step-steer",
    *,
    speed_kmh: float = 60.0,
    duration_s: float = 15.0,
    preset: str = "paper",
    params: _core.Params | None = None,
    brake_torque_nm: tuple[float, float, float, float, float, float] | None = None,
    **profile: float | str | None,
) -> Run:
    """Simulate one open-loop manoeuvre from straight driving at ``speed_kmh``.

    Args:
        maneuver: ``"step-steer"`` (ramp to ``steer_deg`` at ``onset_s`` over ``ramp_s``),
            ``"sine"`` (``steer_deg`` amplitude at ``frequency_hz`` for ``cycles``, 0 = forever)
            or ``"table"`` (``table_csv``: CSV text with ``time_s`` and ``steer_wheel_deg``).
        speed_kmh: initial and target speed, held by the drive controller.
        duration_s: simulated time.
        preset: parameter preset (``truck_env.PRESETS``), unless ``params`` is given.
        params: explicit :class:`truck_env.Params`.
        brake_torque_nm: per-wheel brake torques held for the run (FL, FR, RL, RR, TL, TR).
        **profile: the profile's arguments, see :func:`steer_profile`.

    Returns:
        The :class:`Run`. Raises ``ValueError`` for any invalid argument.

    Example:
        >>> run = simulate("step-steer", steer_deg=20, speed_kmh=60, duration_s=5)
        >>> float(run["tractor_ay_mps2"][-1]) > 0.5
        True
    """
    if not (isinstance(speed_kmh, (int, float)) and math.isfinite(speed_kmh)):
        raise ValueError(f"speed_kmh = {speed_kmh!r} is invalid: it must be a finite number")
    p = params if params is not None else _core.Params(preset)
    steer = steer_profile(maneuver, **profile)  # type: ignore[arg-type]
    data, status = _core.simulate(p, steer, speed_kmh / 3.6, duration_s, brake_torque_nm)
    return Run(data=np.asarray(data), status=status)
