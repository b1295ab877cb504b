"""Paper verification: the double lane change and step-steer cornering of Tables 2-5.

``truck-env verify`` runs the paper's four cases (DLC and SSC at 60 and 90 km/h) with one preset,
compares six responses per case with the paper's proposed model and TruckSim, and writes the
report ``docs/verification.md`` with its JSON and plots. Everything here is deterministic: the
same preset gives the same bytes.

Units and conventions. The core works in SI (``_core.OUTPUT_NAMES``); this module converts at
its edge, with the unit in every name: lateral accelerations in g (``G_MPS2`` = 9.81 m/s^2, the
core's gravity), yaw rates in deg/s, forces in N, distances in m, times in s, speeds in km/h.
Signs follow ISO 8855 (y left, yaw left positive). ``hitch_fy_n`` is the lateral force on the
trailer at the kingpin in tractor axes, ``hitch_fz_n`` the kingpin's vertical load.

What is fitted and what is predicted. The paper does not publish its steering inputs, so each of
the four cases reconstructs its input with exactly ONE calibrated parameter, fitted only to the
tractor's peak lateral acceleration quoted in the text (never to Tables 2-5):

* DLC: the pure-pursuit driver's preview time ``preview_time_s`` (searched in
  ``PREVIEW_RANGE_S``), so that the tractor's peak ``|a_y|`` is 0.340 g (60 km/h) / 0.489 g
  (90 km/h), "Figure 7, paragraph before Table 2".
* SSC: the steering-wheel step amplitude (searched in ``STEER_AMPLITUDE_RANGE_DEG``), so that the
  tractor's peak ``|a_y|`` is 0.312 g / 0.418 g, "Figure 8, paragraph before Table 3".

Everything else - every RMS value, every other peak, the corridor, the kingpin offset - is a
prediction. The SSC onset times (1.997 s, 1.689 s) are taken from the text, not calibrated.

RMS windows (fixed by the manoeuvre, not tuned to the tables):

* DLC: the samples with the tractor CG inside the test section, ``0 <= X1 <= track length``
  (from entering section 1 to leaving section 5).
* SSC: the whole run, 0 to ``SSC_DURATION_S`` = 10 s.

Peaks are the largest ``|value|`` over the whole simulated run, with the time of that sample.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from truck_env import _core, paper
from truck_env.units import G_MPS2

DEFAULT_PRESET = "paper"
ALTERNATIVE_PRESET = "unladen_trailer"
"""The documented preset re-run for the hitch rows (Table 1's geometry, 5.62 t trailer)."""

CASES: tuple[tuple[str, int], ...] = (("dlc", 60), ("dlc", 90), ("ssc", 60), ("ssc", 90))
RESPONSES = paper.RESPONSES

# Response name -> (core column, scale from SI, unit as printed).
RESPONSE_SOURCES: dict[str, tuple[str, float, str]] = {
    "tractor_ay_g": ("tractor_ay_mps2", 1.0 / G_MPS2, "g"),
    "tractor_yaw_rate_degps": ("tractor_yaw_rate_radps", 180.0 / math.pi, "deg/s"),
    "trailer_ay_g": ("trailer_ay_mps2", 1.0 / G_MPS2, "g"),
    "trailer_yaw_rate_degps": ("trailer_yaw_rate_radps", 180.0 / math.pi, "deg/s"),
    "hitch_fy_n": ("hitch_fy_n", 1.0, "N"),
    "hitch_fz_n": ("hitch_fz_n", 1.0, "N"),
}
RESPONSE_LABELS: dict[str, str] = {
    "tractor_ay_g": "Tractor lateral acceleration (g)",
    "tractor_yaw_rate_degps": "Tractor yaw rate (deg/s)",
    "trailer_ay_g": "Semitrailer lateral acceleration (g)",
    "trailer_yaw_rate_degps": "Semitrailer yaw rate (deg/s)",
    "hitch_fy_n": "Hitch lateral force (N)",
    "hitch_fz_n": "Hitch vertical force (N)",
}
CALIBRATION_RESPONSE = "tractor_ay_g"

# --- DLC -----------------------------------------------------------------------------------
DLC_TRACK = "heavy"
"""ISO 3888-2's lane widths and offset with sections 30, 40, 30, 40, 30 m (see the report)."""
DLC_RUN_IN_M = 60.0
"""The tractor CG starts this far before section 1 (``start_x_m = -60``), driving straight."""
DLC_RUN_OUT_M = 40.0
"""The run ends when the tractor CG is this far past the end of section 5."""
DLC_ISO_CHECK_SPEED_KMH = 60
"""Speed of the one run on the exact ISO 3888-2 layout, kept as evidence for the track choice."""
PREVIEW_RANGE_S = (0.2, 2.0)
PREVIEW_GRID_STEP_S = 0.05
PREVIEW_TOL_S = 1e-6
DRIVER_MIN_PREVIEW_M = 5.0
"""Pure-pursuit least look-ahead [m] (the core's default, fixed)."""
DRIVER_MAX_STEER_WHEEL_DEG = 540.0
DRIVER_MAX_RATE_DEGPS = 600.0

# --- SSC -----------------------------------------------------------------------------------
SSC_RAMP_S = 0.2
"""Steering-wheel ramp time of the step (an ISO 14792 / 14793 fast ramp)."""
SSC_DURATION_S = 10.0
STEER_AMPLITUDE_RANGE_DEG = (5.0, 180.0)
STEER_AMPLITUDE_GRID_STEP_DEG = 5.0
STEER_AMPLITUDE_TOL_DEG = 1e-5

CALIBRATION_RTOL = 1e-3
"""A calibrated peak must meet its target within 0.1 % (else :class:`CalibrationError`)."""

RUNNING = "running"


class IncompleteRunError(ValueError):
    """A DLC run that never reached its end (the vehicle spun out or slowed down)."""


class CalibrationError(RuntimeError):
    """The one calibrated input could not be fitted: no bracket, ambiguity, or a non-monotone
    response inside the bracket. Raised, never papered over."""


# --- runs ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class CaseRun:
    """One simulated case: the time history and the window its RMS values are taken over.

    Attributes:
        maneuver: ``"dlc"`` or ``"ssc"``.
        speed_kmh: target speed [km/h].
        data: the core's ``(rows, len(OUTPUT_NAMES))`` SI history (truncated for the DLC at the
            row where the tractor CG first reaches ``DLC_RUN_OUT_M`` past section 5).
        status: the core's final status (``"running"`` for a good run).
        window: boolean mask of the rows in the RMS window.
    """

    maneuver: str
    speed_kmh: int
    data: np.ndarray
    status: str
    window: np.ndarray

    def column(self, name: str) -> np.ndarray:
        """One core column (SI)."""
        return self.data[:, _core.OUTPUT_NAMES.index(name)]

    def response(self, name: str) -> np.ndarray:
        """One of ``RESPONSES`` in its reporting unit (g, deg/s, N)."""
        col, scale, _ = RESPONSE_SOURCES[name]
        return self.column(col) * scale

    @property
    def time_s(self) -> np.ndarray:
        return self.column("time_s")

    @property
    def window_s(self) -> tuple[float, float]:
        """First and last time in the RMS window [s]."""
        t = self.time_s[self.window]
        return float(t[0]), float(t[-1])

    def rms(self, name: str) -> float:
        v = self.response(name)[self.window]
        return float(np.sqrt(np.mean(v * v)))

    def peak(self, name: str) -> tuple[float, float, float]:
        """``(|value|, signed value, time [s])`` of the largest ``|value|`` over the whole run."""
        v = self.response(name)
        i = int(np.argmax(np.abs(v)))
        return float(abs(v[i])), float(v[i]), float(self.time_s[i])


def dlc_track(name: str = DLC_TRACK) -> _core.DlcTrack:
    """The DLC track for the body outline's widest unit (``b`` = 2.55 m)."""
    return _core.DlcTrack(name)


def run_dlc(
    params: _core.Params, speed_kmh: float, preview_time_s: float, track: _core.DlcTrack
) -> CaseRun:
    """DLC at constant target ``speed_kmh``: the tractor CG starts ``DLC_RUN_IN_M`` before
    section 1 driving straight; the run stops at the first row with the tractor CG
    ``DLC_RUN_OUT_M`` past section 5. Raises :class:`IncompleteRunError` if it never gets
    there."""
    speed_mps = speed_kmh / 3.6
    end_x_m = track.length_m + DLC_RUN_OUT_M
    distance_m = DLC_RUN_IN_M + end_x_m
    duration_s = round(2.0 * distance_m / speed_mps, 2)  # margin for path length and speed loss
    driver = _core.PathFollower(
        track,
        preview_time_s=preview_time_s,
        min_preview_m=DRIVER_MIN_PREVIEW_M,
        max_steer_wheel_rad=math.radians(DRIVER_MAX_STEER_WHEEL_DEG),
        max_rate_radps=math.radians(DRIVER_MAX_RATE_DEGPS),
    )
    data, status = _core.simulate(params, driver, speed_mps, duration_s, None, -DLC_RUN_IN_M)
    data = np.asarray(data)
    x_m = data[:, _core.OUTPUT_NAMES.index("tractor_x_m")]
    reached = np.nonzero(x_m >= end_x_m)[0]
    if reached.size == 0:
        raise IncompleteRunError(
            f"DLC at {speed_kmh} km/h (preview {preview_time_s} s): the tractor stopped at "
            f"X = {x_m[-1]:.2f} m before X = {end_x_m:.2f} m (status {status})"
        )
    data = data[: reached[0] + 1]
    x_m = x_m[: reached[0] + 1]
    window = (x_m >= 0.0) & (x_m <= track.length_m)
    return CaseRun("dlc", int(speed_kmh), data, status, window)


def run_ssc(
    params: _core.Params, speed_kmh: float, amplitude_deg: float, onset_s: float
) -> CaseRun:
    """Step steer at constant target ``speed_kmh``: the steering wheel ramps to
    ``amplitude_deg`` from ``onset_s`` over ``SSC_RAMP_S``; ``SSC_DURATION_S`` seconds."""
    steer = _core.SteerProfile.step(math.radians(amplitude_deg), onset_s, SSC_RAMP_S)
    data, status = _core.simulate(params, steer, speed_kmh / 3.6, SSC_DURATION_S)
    data = np.asarray(data)
    return CaseRun("ssc", int(speed_kmh), data, status, np.ones(len(data), dtype=bool))


def _peak_ay_g(run: CaseRun) -> float:
    """The calibration's objective; ``nan`` for a run the core's guard stopped."""
    return run.peak(CALIBRATION_RESPONSE)[0] if run.status == RUNNING else math.nan


# --- calibration ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Calibration:
    """The one fitted input of a case.

    Attributes:
        parameter: ``"preview_time_s"`` (DLC) or ``"steer_wheel_amplitude_deg"`` (SSC); the unit
            is in the name.
        value: the fitted value.
        target_g / achieved_g: the paper's quoted tractor peak ``|a_y|`` and the fitted run's.
        cite: where the target is quoted.
        search_range: the interval scanned; bracket: the grid cell holding the only crossing.
        evaluations: simulations spent.
    """

    maneuver: str
    speed_kmh: int
    parameter: str
    value: float
    target_g: float
    achieved_g: float
    cite: str
    search_range: tuple[float, float]
    bracket: tuple[float, float]
    evaluations: int

    @property
    def error_percent(self) -> float:
        return paper.percent_difference(self.achieved_g, self.target_g)


def find_root(
    f: Callable[[float], float],
    target: float,
    lo: float,
    hi: float,
    step: float,
    xtol: float,
    what: str,
) -> tuple[float, tuple[float, float], int]:
    """Solve ``f(x) = target`` on ``[lo, hi]``: scan a grid of ``step``, demand exactly one
    crossing, then bisect it to ``xtol``, checking ``f`` stays monotone inside the bracket.

    ``f`` may return ``nan`` (a failed run): such grid points bound no bracket. Returns
    ``(x, bracket, evaluations)``; raises :class:`CalibrationError` on no bracket, several
    crossings, or non-monotonicity.
    """
    n = round((hi - lo) / step)
    xs = [lo + (hi - lo) * i / n for i in range(n + 1)]
    ys = [f(x) for x in xs]
    evals = len(xs)

    def sign(y: float) -> int | None:
        return None if not math.isfinite(y) else (y > target) - (y < target)

    sg = [sign(y) for y in ys]
    # A crossing is a grid cell whose ends lie strictly on either side of the target, or a grid
    # point exactly on it.
    crossings = [(i, i + 1) for i in range(n) if sg[i] is not None and sg[i + 1] is not None
                 and sg[i] * sg[i + 1] == -1]
    crossings += [(i, i) for i in range(n + 1) if sg[i] == 0]
    crossings.sort()
    finite = [y for y in ys if math.isfinite(y)]
    if not crossings:
        span = f"{min(finite):.4f} to {max(finite):.4f}" if finite else "no finite value"
        raise CalibrationError(
            f"{what}: no bracket for the target {target:.4f} on [{lo}, {hi}] (the response "
            f"ranges {span}); the target is out of the model's reach with this input"
        )
    if len(crossings) > 1:
        where = ", ".join(f"[{xs[i]:.4g}, {xs[j]:.4g}]" for i, j in crossings)
        raise CalibrationError(
            f"{what}: the target {target:.4f} is crossed {len(crossings)} times: {where}"
        )
    i, j = crossings[0]
    if i == j:
        return xs[i], (xs[i], xs[i]), evals
    a, b, fa, fb = xs[i], xs[j], ys[i], ys[j]
    bracket = (a, b)
    while b - a > xtol:
        m = 0.5 * (a + b)
        fm = f(m)
        evals += 1
        if not (math.isfinite(fm) and min(fa, fb) <= fm <= max(fa, fb)):
            raise CalibrationError(
                f"{what}: not monotone inside the bracket [{bracket[0]:.4g}, {bracket[1]:.4g}]: "
                f"f({m:.6g}) = {fm:.6g} is outside [{min(fa, fb):.6g}, {max(fa, fb):.6g}]"
            )
        if (fa - target) * (fm - target) <= 0.0:
            b, fb = m, fm
        else:
            a, fa = m, fm
    x = a if abs(fa - target) <= abs(fb - target) else b
    return x, bracket, evals


def _peak_figure(maneuver: str, speed_kmh: int, response: str) -> paper.PeakFigure | None:
    try:
        found = paper.peaks(maneuver, speed_kmh, response)
    except KeyError:
        return None
    return found[0]


def _onset_s(speed_kmh: int) -> float:
    for o in paper.load_paper_figures().onsets:
        if o.maneuver == "ssc" and o.speed_kmh == speed_kmh:
            return o.time_s
    raise KeyError(f"no SSC onset for {speed_kmh} km/h in the paper's figures")


def calibrate_dlc(
    params: _core.Params, speed_kmh: int, track: _core.DlcTrack
) -> tuple[Calibration, CaseRun]:
    """Fit the driver preview time to the paper's DLC tractor peak ``|a_y|``."""
    target = _peak_figure("dlc", speed_kmh, CALIBRATION_RESPONSE)
    assert target is not None

    def f(tp: float) -> float:
        try:
            return _peak_ay_g(run_dlc(params, speed_kmh, tp, track))
        except IncompleteRunError:
            return math.nan

    lo, hi = PREVIEW_RANGE_S
    x, bracket, evals = find_root(
        f, target.value, lo, hi, PREVIEW_GRID_STEP_S, PREVIEW_TOL_S,
        f"DLC {speed_kmh} km/h preview time",
    )
    run = run_dlc(params, speed_kmh, x, track)
    return _calibration("dlc", speed_kmh, "preview_time_s", x, target, run, (lo, hi), bracket,
                        evals + 1), run


def calibrate_ssc(params: _core.Params, speed_kmh: int) -> tuple[Calibration, CaseRun]:
    """Fit the steering-wheel step amplitude to the paper's SSC tractor peak ``|a_y|``."""
    target = _peak_figure("ssc", speed_kmh, CALIBRATION_RESPONSE)
    assert target is not None
    onset = _onset_s(speed_kmh)

    def f(amp_deg: float) -> float:
        return _peak_ay_g(run_ssc(params, speed_kmh, amp_deg, onset))

    lo, hi = STEER_AMPLITUDE_RANGE_DEG
    x, bracket, evals = find_root(
        f, target.value, lo, hi, STEER_AMPLITUDE_GRID_STEP_DEG, STEER_AMPLITUDE_TOL_DEG,
        f"SSC {speed_kmh} km/h steering-wheel amplitude",
    )
    run = run_ssc(params, speed_kmh, x, onset)
    return _calibration("ssc", speed_kmh, "steer_wheel_amplitude_deg", x, target, run, (lo, hi),
                        bracket, evals + 1), run


def _calibration(
    maneuver: str,
    speed_kmh: int,
    parameter: str,
    value: float,
    target: paper.PeakFigure,
    run: CaseRun,
    search_range: tuple[float, float],
    bracket: tuple[float, float],
    evals: int,
) -> Calibration:
    if run.status != RUNNING:
        raise CalibrationError(f"{maneuver} {speed_kmh} km/h: the fitted run ended {run.status}")
    achieved = run.peak(CALIBRATION_RESPONSE)[0]
    if abs(achieved - target.value) > CALIBRATION_RTOL * target.value:
        raise CalibrationError(
            f"{maneuver} {speed_kmh} km/h: the fitted peak {achieved:.5f} g misses the target "
            f"{target.value:.3f} g by more than {100 * CALIBRATION_RTOL:g} %"
        )
    return Calibration(maneuver, speed_kmh, parameter, value, target.value, achieved,
                       target.cite, search_range, bracket, evals)


# --- comparison with the paper ---------------------------------------------------------------


@dataclass(frozen=True)
class ResponseResult:
    """One row of the verification table (one case and response), in reporting units.

    ``pct_vs_proposed`` / ``pct_vs_trucksim`` are :func:`truck_env.paper.percent_difference`
    with the paper's value as the reference; ``paper_peak`` is the peak quoted in the text
    (``None`` where there is none) and ``paper_peak_model`` whose it is (mostly "unstated").
    """

    maneuver: str
    speed_kmh: int
    response: str
    unit: str
    table: int
    rms: float
    peak: float
    peak_signed: float
    peak_time_s: float
    proposed_rms: float
    trucksim_rms: float
    pct_vs_proposed: float
    pct_vs_trucksim: float
    paper_peak: float | None
    paper_peak_model: str | None
    pct_peak: float | None
    cite: str

    @property
    def key(self) -> tuple[str, int, str]:
        return self.maneuver, self.speed_kmh, self.response


def compare(run: CaseRun) -> list[ResponseResult]:
    """The six :class:`ResponseResult` rows of one case."""
    out = []
    for name in RESPONSES:
        row = paper.rms(run.maneuver, run.speed_kmh, name)
        pk = _peak_figure(run.maneuver, run.speed_kmh, name)
        rms = run.rms(name)
        peak, signed, t_peak = run.peak(name)
        out.append(
            ResponseResult(
                maneuver=run.maneuver,
                speed_kmh=run.speed_kmh,
                response=name,
                unit=RESPONSE_SOURCES[name][2],
                table=row.table,
                rms=rms,
                peak=peak,
                peak_signed=signed,
                peak_time_s=t_peak,
                proposed_rms=row.proposed,
                trucksim_rms=row.trucksim,
                pct_vs_proposed=paper.percent_difference(rms, row.proposed),
                pct_vs_trucksim=paper.percent_difference(rms, row.trucksim),
                paper_peak=None if pk is None else pk.value,
                paper_peak_model=None if pk is None else pk.source_model,
                pct_peak=None if pk is None else paper.percent_difference(peak, pk.value),
                cite=row.cite,
            )
        )
    return out


# --- corridor ------------------------------------------------------------------------------


def unit_corners(run: CaseRun, unit: str) -> np.ndarray:
    """``(rows, 4, 2)`` world corners [m] of ``unit`` ("tractor" or "trailer") at every row:
    the rectangle ``[-rear, +front] x [-w/2, +w/2]`` about the unit's CG, rotated by its yaw
    (front-left, front-right, rear-right, rear-left), dimensions from ``_core.body_outline()``."""
    outline = dict(_core.body_outline())
    front, rear, width = (outline[f"{unit}_{k}_m"] for k in ("front", "rear", "width"))
    x, y, yaw = (run.column(f"{unit}_{k}") for k in ("x_m", "y_m", "yaw_rad"))
    bx = np.array([front, front, -rear, -rear])
    by = np.array([0.5 * width, -0.5 * width, -0.5 * width, 0.5 * width])
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    return np.stack([x[:, None] + c * bx - s * by, y[:, None] + s * bx + c * by], axis=-1)


@dataclass(frozen=True)
class Corridor:
    """How far one unit's outline left the lanes of a DLC track.

    ``max_excursion_m`` is the largest distance of a body corner beyond a lane edge while the
    corner is in a lane section (<= 0: inside everywhere; the core's ``DlcTrack.excursion``);
    ``lane`` (1, 3 or 5), ``x_m``, ``side`` ("left"/"right" edge) and ``time_s`` say where.
    """

    maneuver: str
    speed_kmh: int
    track: str
    unit: str
    max_excursion_m: float
    x_m: float
    lane: int
    side: str
    time_s: float

    @property
    def inside(self) -> bool:
        return self.max_excursion_m <= 0.0


def corridor(run: CaseRun, track: _core.DlcTrack, track_name: str, unit: str) -> Corridor:
    """Corridor check of one unit over the whole run (cross-checked against the core)."""
    corners = unit_corners(run, unit)
    rows, k = corners.shape[:2]
    px, py = corners[..., 0], corners[..., 1]
    best = (-math.inf, math.nan, 0, "", math.nan)
    for lane, (x0, x1, yc, w) in zip((1, 3, 5), track.lanes(), strict=True):
        inside_x = (px >= x0) & (px <= x1)
        if not inside_x.any():
            continue
        out = np.where(inside_x, np.abs(py - yc) - 0.5 * w, -math.inf)
        i = int(np.argmax(out))
        r, c = divmod(i, k)
        if out[r, c] > best[0]:
            side = "left" if py[r, c] > yc else "right"
            best = (float(out[r, c]), float(px[r, c]), lane, side, float(run.time_s[r]))
    core_exc, core_x = track.excursion(corners.reshape(rows * k, 2))
    if not (core_exc == best[0] or abs(core_exc - best[0]) < 1e-9):
        raise AssertionError(f"corridor: numpy {best[0]} vs core {core_exc} at X {core_x}")
    return Corridor(run.maneuver, run.speed_kmh, track_name, unit, *best)


def centreline_peak_ay_g(track: _core.DlcTrack, speed_kmh: float, transition: int) -> float:
    """The centreline's own peak lateral acceleration in transition section 2 or 4 at
    ``speed_kmh`` [g]: curvature at the transition's start times V^2, which for the half-cosine
    centreline is ``pi^2 Y_off V^2 / (2 L^2 g)`` (L the transition's length)."""
    if transition not in (2, 4):
        raise ValueError(f"transition = {transition!r} is invalid: it must be 2 or 4")
    x0 = track.stations_m()[transition - 1]
    return abs(track.centreline(x0 + 1e-9)[2]) * (speed_kmh / 3.6) ** 2 / G_MPS2


@dataclass(frozen=True)
class IsoCheck:
    """The one run on the exact ISO 3888-2 layout (evidence for using the heavy variant)."""

    speed_kmh: int
    preview_time_s: float
    status: str
    tractor_peak_ay_g: float
    trailer_peak_ay_g: float
    centreline_peak_ay_g: float
    kingpin_offset_peak_m: float
    corridors: tuple[Corridor, Corridor]


# --- the whole verification ----------------------------------------------------------------


@dataclass(frozen=True)
class Verification:
    """Everything the report shows, for one preset (plus the alternative preset's re-run)."""

    preset: str
    calibrations: tuple[Calibration, ...]
    runs: tuple[CaseRun, ...]
    results: tuple[ResponseResult, ...]
    corridors: tuple[Corridor, ...]
    kingpin_offset_peak_m: dict[str, float]
    centreline_peak_ay_g: dict[str, float]
    iso_check: IsoCheck
    static_kingpin_load_n: float
    alternative: Verification | None = field(default=None)

    def result(self, maneuver: str, speed_kmh: int, response: str) -> ResponseResult:
        for r in self.results:
            if r.key == (maneuver, speed_kmh, response):
                return r
        raise KeyError((maneuver, speed_kmh, response))

    def run(self, maneuver: str, speed_kmh: int) -> CaseRun:
        for r in self.runs:
            if (r.maneuver, r.speed_kmh) == (maneuver, speed_kmh):
                return r
        raise KeyError((maneuver, speed_kmh))

    def calibration(self, maneuver: str, speed_kmh: int) -> Calibration:
        for c in self.calibrations:
            if (c.maneuver, c.speed_kmh) == (maneuver, speed_kmh):
                return c
        raise KeyError((maneuver, speed_kmh))


def case_name(maneuver: str, speed_kmh: int) -> str:
    return f"{maneuver}_{speed_kmh}"


def run_verification(preset: str = DEFAULT_PRESET, *, alternative: bool = True) -> Verification:
    """Run the four cases with ``preset`` (calibrating one input each) and compare.

    With ``alternative`` (and ``preset`` not already ``ALTERNATIVE_PRESET``) the whole procedure
    is repeated with ``ALTERNATIVE_PRESET`` for the hitch-force comparison of the report.
    Raises :class:`CalibrationError` if a calibration fails.
    """
    params = _core.Params(preset)
    track = dlc_track(DLC_TRACK)
    cals, runs, results, corridors = [], [], [], []
    for maneuver, speed_kmh in CASES:
        if maneuver == "dlc":
            cal, run = calibrate_dlc(params, speed_kmh, track)
            corridors += [corridor(run, track, DLC_TRACK, u) for u in ("tractor", "trailer")]
        else:
            cal, run = calibrate_ssc(params, speed_kmh)
        cals.append(cal)
        runs.append(run)
        results += compare(run)
    kingpin = {
        case_name(r.maneuver, r.speed_kmh): float(r.column("kingpin_offset_m").max()) for r in runs
    }
    centre = {
        f"{name}_{v}_section_{k}": centreline_peak_ay_g(dlc_track(name), v, k)
        for name in ("iso", "heavy")
        for v in (60, 90)
        for k in (2, 4)
    }
    iso_track = dlc_track("iso")
    v_iso = DLC_ISO_CHECK_SPEED_KMH
    preview = next(c.value for c in cals if (c.maneuver, c.speed_kmh) == ("dlc", v_iso))
    iso_run = run_dlc(params, v_iso, preview, iso_track)
    iso = IsoCheck(
        speed_kmh=v_iso,
        preview_time_s=preview,
        status=iso_run.status,
        tractor_peak_ay_g=iso_run.peak("tractor_ay_g")[0],
        trailer_peak_ay_g=iso_run.peak("trailer_ay_g")[0],
        centreline_peak_ay_g=centre[f"iso_{v_iso}_section_2"],
        kingpin_offset_peak_m=float(iso_run.column("kingpin_offset_m").max()),
        corridors=(corridor(iso_run, iso_track, "iso", "tractor"),
                   corridor(iso_run, iso_track, "iso", "trailer")),
    )
    alt = None
    if alternative and preset != ALTERNATIVE_PRESET:
        alt = run_verification(ALTERNATIVE_PRESET, alternative=False)
    return Verification(
        preset=preset,
        calibrations=tuple(cals),
        runs=tuple(runs),
        results=tuple(results),
        corridors=tuple(corridors),
        kingpin_offset_peak_m=kingpin,
        centreline_peak_ay_g=centre,
        iso_check=iso,
        static_kingpin_load_n=params.static_kingpin_load_n(),
        alternative=alt,
    )


# --- diagnostics used by the report ----------------------------------------------------------

AXLES: tuple[tuple[str, str, str], ...] = (
    ("tractor_front", "fl", "fr"),
    ("tractor_rear", "rl", "rr"),
    ("trailer", "tl", "tr"),
)


def axle_slip_peak_deg(run: CaseRun) -> dict[str, float]:
    """Largest tire slip angle ``|alpha|`` of each axle over the run [deg]."""
    out = {}
    for axle, left, right in AXLES:
        tan_a = np.maximum(
            np.abs(run.column(f"tan_slip_angle_{left}")),
            np.abs(run.column(f"tan_slip_angle_{right}")),
        )
        out[axle] = math.degrees(math.atan(float(tan_a.max())))
    return out


def kinematic_ratio(yaw_rate_rms_degps: float, ay_rms_g: float, speed_kmh: float) -> float:
    """``RMS(r) V / RMS(a_y)``: 1 when ``a_y = V r`` (no side-slip rate, ``dv/dt = 0``).

    A unit whose yaw rate runs ahead of its path curvature (its axles sliding: large, changing
    side-slip) has a ratio well above 1.
    """
    return math.radians(yaw_rate_rms_degps) * (speed_kmh / 3.6) / (ay_rms_g * G_MPS2)


def static_axle_loads_n(params: _core.Params) -> dict[str, float]:
    """Static axle loads [N] on level ground (MODEL.md's Eqs. 1-4 and 9-11 at rest)."""
    g = params.get("gravity_mps2")
    m1, m2 = params.get("tractor.mass_kg"), params.get("trailer.mass_kg")
    a, b, c = (params.get(f"tractor.{k}_m") for k in ("a", "b", "c"))
    fzh = params.static_kingpin_load_n()
    front = (m1 * g * b + fzh * (b - c)) / (a + b)
    return {
        "tractor_front": front,
        "tractor_rear": m1 * g + fzh - front,
        "trailer": m2 * g - fzh,
    }


# --- formatting ----------------------------------------------------------------------------

_DECIMALS = {"g": 4, "deg/s": 3, "N": 1}
_PAPER_DECIMALS = {"g": 3, "deg/s": 3, "N": 3}
TEST_LABELS = {"dlc": "DLC", "ssc": "SSC"}


def _fmt(x: float, unit: str, paper_value: bool = False) -> str:
    d = (_PAPER_DECIMALS if paper_value else _DECIMALS)[unit]
    return f"{x:.{d}f}"


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def _fnum(x: float, digits: int = 9) -> float:
    """A float rounded to ``digits`` significant digits (stable JSON across platforms)."""
    if not math.isfinite(x):
        return x
    return float(f"{x:.{digits}g}")


TABLE_COLUMNS = (
    "test", "response", "speed_kmh", "ours_rms", "proposed_rms", "trucksim_rms",
    "pct_vs_proposed", "pct_vs_trucksim", "peak", "peak_time_s", "paper_peak", "pct_peak",
)


def table_rows(results: tuple[ResponseResult, ...] | list[ResponseResult]) -> list[list[str]]:
    """The 24 rows of the verification table as strings, in the paper's order (Tables 2-5)."""
    order = sorted(
        results,
        key=lambda r: (r.table, RESPONSES.index(r.response), r.speed_kmh),
    )
    rows = []
    for r in order:
        rows.append([
            TEST_LABELS[r.maneuver],
            RESPONSE_LABELS[r.response],
            str(r.speed_kmh),
            _fmt(r.rms, r.unit),
            _fmt(r.proposed_rms, r.unit, True),
            _fmt(r.trucksim_rms, r.unit, True),
            _pct(r.pct_vs_proposed),
            _pct(r.pct_vs_trucksim),
            _fmt(r.peak, r.unit),
            f"{r.peak_time_s:.2f}",
            "-" if r.paper_peak is None else f"{r.paper_peak:g}",
            _pct(r.pct_peak),
        ])
    return rows


def format_table(results: tuple[ResponseResult, ...] | list[ResponseResult]) -> str:
    """The 24-row table as fixed-width text (what ``truck-env verify`` prints)."""
    head = ["test", "response", "km/h", "ours RMS", "proposed RMS", "TruckSim RMS",
            "% vs prop.", "% vs TS", "ours peak", "t_peak s", "paper peak", "% peak"]
    rows = table_rows(results)
    widths = [max(len(x) for x in col) for col in zip(head, *rows, strict=True)]
    left = {0, 1}

    def line(cells: list[str]) -> str:
        return "  ".join(
            c.ljust(w) if i in left else c.rjust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        ).rstrip()

    sep = "  ".join("-" * w for w in widths)
    return "\n".join([line(head), sep, *(line(r) for r in rows)])


def _md_table(head: list[str], rows: list[list[str]], align: str | None = None) -> str:
    align = align or "l" * len(head)
    marks = {"l": "---", "r": "--:", "c": ":-:"}
    out = ["| " + " | ".join(head) + " |", "|" + "|".join(marks[a] for a in align) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


# --- JSON ----------------------------------------------------------------------------------


def _clean(obj: Any) -> Any:
    """Round floats (:func:`_fnum`) and turn tuples into lists, recursively; ``inf`` -> None."""
    if isinstance(obj, float):
        return _fnum(obj) if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    return obj


def _calibration_record(c: Calibration, kind: str = "calibration") -> dict[str, Any]:
    return {
        "kind": kind,
        "maneuver": c.maneuver,
        "speed_kmh": c.speed_kmh,
        "parameter": c.parameter,
        "value": c.value,
        "fitted_to": f"tractor peak |a_y| = {c.target_g:.3f} g ({c.cite})",
        "target_g": c.target_g,
        "achieved_g": c.achieved_g,
        "error_percent": c.error_percent,
        "search_range": c.search_range,
        "bracket": c.bracket,
        "evaluations": c.evaluations,
    }


def _result_record(r: ResponseResult, kind: str = "result") -> dict[str, Any]:
    return {
        "kind": kind,
        "maneuver": r.maneuver,
        "speed_kmh": r.speed_kmh,
        "response": r.response,
        "unit": r.unit,
        "table": r.table,
        "cite": r.cite,
        "rms": r.rms,
        "proposed_rms": r.proposed_rms,
        "trucksim_rms": r.trucksim_rms,
        "pct_vs_proposed": r.pct_vs_proposed,
        "pct_vs_trucksim": r.pct_vs_trucksim,
        "peak": r.peak,
        "peak_signed": r.peak_signed,
        "peak_time_s": r.peak_time_s,
        "paper_peak": r.paper_peak,
        "paper_peak_model": r.paper_peak_model,
        "pct_peak": r.pct_peak,
    }


def _corridor_record(c: Corridor, kind: str = "corridor") -> dict[str, Any]:
    return {
        "kind": kind,
        "maneuver": c.maneuver,
        "speed_kmh": c.speed_kmh,
        "track": c.track,
        "unit": c.unit,
        "inside": c.inside,
        "max_excursion_m": c.max_excursion_m,
        "x_m": c.x_m,
        "lane": c.lane,
        "side": c.side,
        "time_s": c.time_s,
    }


def to_records(v: Verification) -> list[dict[str, Any]]:
    """The JSON records: one ``meta``, four ``calibration``, 24 ``result``, the ``corridor``
    checks, the exact-ISO ``iso_check``, one ``case`` per case (window, kingpin offset, slip
    angles, speed range), ``mismatch`` arithmetic, and the alternative preset's
    ``alternative_calibration`` / ``alternative_result`` records."""
    track = dlc_track(DLC_TRACK)
    recs: list[dict[str, Any]] = [{
        "kind": "meta",
        "preset": v.preset,
        "alternative_preset": None if v.alternative is None else v.alternative.preset,
        "regenerate": f"truck-env verify --preset {v.preset}",
        "paper": paper.load_paper_figures().source.citation,
        "g_mps2": G_MPS2,
        "units": {r: RESPONSE_SOURCES[r][2] for r in RESPONSES},
        "percent_difference": "100 |ours - paper| / |paper| (paper's value as reference)",
        "dlc": {
            "track": DLC_TRACK,
            "section_lengths_m": track.section_lengths_m,
            "lane_widths_m": track.lane_widths_m,
            "offset_m": track.offset_m,
            "start_x_m": -DLC_RUN_IN_M,
            "end_x_m": track.length_m + DLC_RUN_OUT_M,
            "rms_window": f"tractor CG in the test section, 0 <= X1 <= {track.length_m:g} m",
            "driver": {
                "law": "pure pursuit from the tractor rear axle (rust-core/src/driver.rs)",
                "min_preview_m": DRIVER_MIN_PREVIEW_M,
                "max_steer_wheel_deg": DRIVER_MAX_STEER_WHEEL_DEG,
                "max_rate_degps": DRIVER_MAX_RATE_DEGPS,
                "preview_time_s": "calibrated per speed",
            },
        },
        "ssc": {
            "ramp_s": SSC_RAMP_S,
            "duration_s": SSC_DURATION_S,
            "onset_s": {str(s): _onset_s(s) for s in (60, 90)},
            "onset_source": "paper text (Figure 8 paragraph), not calibrated",
            "rms_window": f"whole run, 0 to {SSC_DURATION_S:g} s",
        },
        "peak": "largest |value| over the whole run, with its time",
        "static_kingpin_load_n": v.static_kingpin_load_n,
        "centreline_peak_ay_g": v.centreline_peak_ay_g,
    }]
    recs += [_calibration_record(c) for c in v.calibrations]
    recs += [_result_record(r) for r in v.results]
    recs += [_corridor_record(c) for c in v.corridors]
    iso = v.iso_check
    recs.append({
        "kind": "iso_check",
        "track": "iso",
        "speed_kmh": iso.speed_kmh,
        "preview_time_s": iso.preview_time_s,
        "status": iso.status,
        "tractor_peak_ay_g": iso.tractor_peak_ay_g,
        "trailer_peak_ay_g": iso.trailer_peak_ay_g,
        "centreline_peak_ay_g": iso.centreline_peak_ay_g,
        "kingpin_offset_peak_m": iso.kingpin_offset_peak_m,
        "corridors": [_corridor_record(c, "corridor") for c in iso.corridors],
    })
    for run in v.runs:
        name = case_name(run.maneuver, run.speed_kmh)
        speed = run.column("speed_mps") * 3.6
        recs.append({
            "kind": "case",
            "maneuver": run.maneuver,
            "speed_kmh": run.speed_kmh,
            "status": run.status,
            "rms_window_s": run.window_s,
            "kingpin_offset_peak_m": v.kingpin_offset_peak_m[name],
            "axle_slip_peak_deg": axle_slip_peak_deg(run),
            "speed_range_kmh": (float(speed.min()), float(speed.max())),
        })
    recs.append({"kind": "mismatch", **mismatch_numbers(v)})
    if v.alternative is not None:
        recs += [_calibration_record(c, "alternative_calibration")
                 for c in v.alternative.calibrations]
        recs += [_result_record(r, "alternative_result") for r in v.alternative.results]
    return _clean(recs)


def to_json(v: Verification) -> str:
    """The JSON document (deterministic: fixed key order, rounded floats, trailing newline)."""
    return json.dumps({"records": to_records(v)}, indent=1, ensure_ascii=False) + "\n"


def mismatch_numbers(v: Verification) -> dict[str, Any]:
    """The arithmetic behind the hitch-force mismatch (see the report)."""
    fzh = v.static_kingpin_load_n
    p = _core.Params(v.preset)
    m2, d, e = p.get("trailer.mass_kg"), p.get("trailer.d_m"), p.get("trailer.e_m")
    g = p.get("gravity_mps2")
    fz_rms = [paper.rms(m, s, "hitch_fz_n").trucksim for m, s in CASES]
    paper_fz = sum(fz_rms) / len(fz_rms)
    per_case = {}
    for m, s in CASES:
        ours_fy = v.result(m, s, "hitch_fy_n").rms
        ours_ay2 = v.result(m, s, "trailer_ay_g").rms
        ts = paper.rms(m, s, "hitch_fy_n").trucksim
        ts_ay2 = paper.rms(m, s, "trailer_ay_g").trucksim
        ts_fz = paper.rms(m, s, "hitch_fz_n").trucksim
        per_case[case_name(m, s)] = {
            "ours_fy_rms_n": ours_fy,
            "ours_fzh_times_ay2_rms_n": fzh * ours_ay2,
            "ours_fy_per_g_n": ours_fy / ours_ay2,
            "trucksim_fy_rms_n": ts,
            "trucksim_fz_times_ay2_rms_n": ts_fz * ts_ay2,
            "trucksim_fy_per_g_n": ts / ts_ay2,
            "ours_over_trucksim_fy": ours_fy / ts,
            "ours_over_trucksim_fz": v.result(m, s, "hitch_fz_n").rms / ts_fz,
        }
    return {
        "trailer_mass_kg": m2,
        "d_m": d,
        "e_m": e,
        "static_kingpin_load_n": fzh,
        "static_kingpin_load_formula": f"{m2:g} * {g:g} * {e:g} / ({d:g} + {e:g})",
        "paper_fz_rms_mean_n": paper_fz,
        "factor_static_over_paper_fz": fzh / paper_fz,
        "trailer_mass_for_paper_fz_kg": paper_fz * (d + e) / (g * e),
        "per_case": per_case,
    }


# --- plots ---------------------------------------------------------------------------------

PANEL_LETTERS = "abcdef"
_RC = {"svg.hashsalt": "truck_env-verification", "font.size": 9}


def _save(fig: Any, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100, metadata={"Software": None})  # no version stamp: same bytes
    return path


def plot_case(v: Verification, maneuver: str, speed_kmh: int, path: Path) -> Path:
    """Six panels (Figures 7-12 style) of one case: ours against time, the alternative preset
    dashed, the paper's quoted peak as a horizontal dashed line, the RMS window shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = v.run(maneuver, speed_kmh)
    alt = None if v.alternative is None else v.alternative.run(maneuver, speed_kmh)
    t0, t1 = run.window_s
    with plt.rc_context(_RC):
        fig, axes = plt.subplots(3, 2, figsize=(11, 9.5), sharex=True)
        for k, (ax, name) in enumerate(zip(axes.flat, RESPONSES, strict=True)):
            r = v.result(maneuver, speed_kmh, name)
            ax.axvspan(t0, t1, color="0.92", zorder=0, label="RMS window")
            ax.plot(run.time_s, run.response(name), lw=1.4, color="C0", label=f"ours ({v.preset})")
            if alt is not None:
                ax.plot(alt.time_s, alt.response(name), lw=1.0, ls="--", color="C2",
                        label=f"ours ({v.alternative.preset})")
            ax.plot([r.peak_time_s], [r.peak_signed], "o", ms=4, color="C0")
            if r.paper_peak is not None:
                level = math.copysign(r.paper_peak, r.peak_signed)
                ax.axhline(level, ls="--", lw=1.0, color="C3",
                           label=f"paper peak {r.paper_peak:g} {r.unit}")
            ax.set_title(f"({PANEL_LETTERS[k]}) {RESPONSE_LABELS[name]}", fontsize=9)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="best")
        for ax in axes[-1]:
            ax.set_xlabel("time [s]")
        track = f", {DLC_TRACK}-vehicle track" if maneuver == "dlc" else ""
        fig.suptitle(f"{TEST_LABELS[maneuver]} {speed_kmh} km/h, preset {v.preset}{track}")
        fig.tight_layout()
        _save(fig, path)
        plt.close(fig)
    return path


def plot_corridor(v: Verification, path: Path) -> Path:
    """Plan view of both DLC runs: lane edges, the units' outlines every 0.5 s, CG paths, and
    the worst excursion of each unit."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    track = dlc_track(DLC_TRACK)
    with plt.rc_context(_RC):
        fig, axes = plt.subplots(2, 1, figsize=(12, 7.5), sharex=True)
        for ax, speed in zip(axes, (60, 90), strict=True):
            run = v.run("dlc", speed)
            for x0, x1, yc, w in track.lanes():
                for edge in (yc - 0.5 * w, yc + 0.5 * w):
                    ax.plot([x0, x1], [edge, edge], color="C1", lw=2.0)
            xs = np.linspace(-DLC_RUN_IN_M, track.length_m + DLC_RUN_OUT_M, 541)
            ax.plot(xs, [track.centreline(float(x))[0] for x in xs], ":", color="0.4", lw=1.0,
                    label="centreline")
            stride = max(1, round(0.5 / float(run.time_s[1] - run.time_s[0])))
            for unit, colour in (("tractor", "C0"), ("trailer", "0.35")):
                corners = unit_corners(run, unit)
                for q in corners[::stride]:
                    poly = np.vstack([q, q[:1]])
                    ax.plot(poly[:, 0], poly[:, 1], color=colour, lw=0.5, alpha=0.6)
                ax.plot(run.column(f"{unit}_x_m"), run.column(f"{unit}_y_m"), color=colour,
                        lw=1.2, label=f"{unit} CG")
                c = next(c for c in v.corridors if (c.speed_kmh, c.unit) == (speed, unit))
                if math.isfinite(c.max_excursion_m):
                    lane = track.lanes()[(1, 3, 5).index(c.lane)]
                    edge = lane[2] + (0.5 if c.side == "left" else -0.5) * lane[3]
                    y = edge + (c.max_excursion_m if c.side == "left" else -c.max_excursion_m)
                    ax.plot([c.x_m], [y], "x", color="C3", ms=8,
                            label=f"{unit} worst: {c.max_excursion_m:+.3f} m, lane {c.lane}")
            ax.set_ylabel("Y [m]")
            ax.set_title(f"DLC {speed} km/h ({DLC_TRACK}-vehicle track), preset {v.preset}")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="upper right", ncol=2)
        axes[-1].set_xlabel("X [m]")
        fig.tight_layout()
        _save(fig, path)
        plt.close(fig)
    return path


# --- the report ----------------------------------------------------------------------------

KINEMATIC_RESPONSES = RESPONSES[:4]
PAPER_AGREEMENT_PCT = 7.0
"""The paper's own agreement with TruckSim: every printed percentage is at most ~7 %."""
KINEMATIC_TOLERANCE_PCT = 15.0
"""The issue's bar for lateral acceleration and yaw rate RMS against TruckSim."""


def _ts(m: str, s: int, name: str) -> float:
    return paper.rms(m, s, name).trucksim


def _unit_of(name: str) -> str:
    return "tractor" if name.startswith("tractor") else "trailer"


def _kin_ratio_ours(v: Verification, m: str, s: int, unit: str) -> float:
    return kinematic_ratio(v.result(m, s, f"{unit}_yaw_rate_degps").rms,
                           v.result(m, s, f"{unit}_ay_g").rms, s)


def _kin_ratio_ts(m: str, s: int, unit: str) -> float:
    return kinematic_ratio(_ts(m, s, f"{unit}_yaw_rate_degps"), _ts(m, s, f"{unit}_ay_g"), s)


def _ratio_ours(v: Verification, m: str, s: int, num: str, den: str) -> float:
    return v.result(m, s, num).rms / v.result(m, s, den).rms


def _ratio_ts(m: str, s: int, num: str, den: str) -> float:
    return _ts(m, s, num) / _ts(m, s, den)


def yaw_lag_s(run: CaseRun) -> float:
    """Trailer minus tractor time to first reach 90 % of the final yaw rate [s] (a step)."""
    times = []
    for unit in ("tractor", "trailer"):
        r = run.column(f"{unit}_yaw_rate_radps")
        final = r[-1]
        times.append(float(run.time_s[int(np.argmax(np.abs(r) >= 0.9 * abs(final)))]))
    return times[1] - times[0]


def _implied_lag_s(m: str, s: int) -> float:
    """The trailer lag behind a step that gives TruckSim's trailer/tractor yaw-rate RMS ratio:
    ratio^2 = 1 - lag / (T - t_onset) for two equal steps, ``lag`` apart."""
    ratio = _ratio_ts(m, s, "trailer_yaw_rate_degps", "tractor_yaw_rate_degps")
    return (1.0 - ratio**2) * (SSC_DURATION_S - _onset_s(s))


def _ratio_proposed(m: str, s: int, num: str, den: str) -> float:
    return paper.rms(m, s, num).proposed / paper.rms(m, s, den).proposed


def vehicle_name(preset: str) -> str:
    """How the report names a preset's vehicle: "Table 1" for the exact ``paper`` preset."""
    return "Table 1" if preset == "paper" else f"preset `{preset}`"


def preset_description(preset: str) -> str:
    """``paper``: Table 1 exactly; any other preset: the parameters it changes."""
    if preset == "paper":
        return "Table 1 of the paper exactly (constant static tire loads, the paper's Assumption 2)"
    base = dict(_core.Params("paper").to_dict())
    diff = [f"{k} = {x:g}" for k, x in _core.Params(preset).to_dict() if base[k] != x]
    return "the paper preset (Table 1) with " + (", ".join(diff) if diff else "no change")


def limit_reason(v: Verification, r: ResponseResult) -> str:
    """One sentence on what limits a figure's agreement with TruckSim (numbers from ``v``)."""
    m, s = r.maneuver, r.speed_kmh
    fzh = v.static_kingpin_load_n
    mm = mismatch_numbers(v)
    veh = vehicle_name(v.preset)
    params = _core.Params(v.preset)
    m2_t = params.get("trailer.mass_kg") / 1000
    c_kn = params.get("rear_tire.cornering_stiffness_npr") / 1000
    if r.response == "hitch_fz_n":
        return (f"static kingpin load of {veh} {fzh / 1000:.1f} kN against the paper's "
                f"{mm['paper_fz_rms_mean_n'] / 1000:.1f} kN (factor "
                f"{mm['factor_static_over_paper_fz']:.2f}); not fixable without leaving Table 1")
    if r.response == "hitch_fy_n":
        c = mm["per_case"][case_name(m, s)]
        return (f"F_yh ~ F_zh a_y2 / g: {c['ours_fy_per_g_n'] / 1000:.1f} kN per g of trailer "
                f"a_y with {veh} against TruckSim's {c['trucksim_fy_per_g_n'] / 1000:.1f} kN "
                f"per g; the kingpin load again")
    unit = _unit_of(r.response)
    if m == "dlc" and "yaw_rate" in r.response:
        slip = axle_slip_peak_deg(v.run(m, s))
        return (f"the axles slide: peak slip angle {slip['trailer']:.1f} deg (trailer axle), "
                f"{slip['tractor_rear']:.1f} deg (tractor rear) with {veh}'s {m2_t:.1f} t trailer "
                f"on 6 tires of {c_kn:.0f} kN/rad; kinematic ratio RMS(r) V / RMS(a_y) = "
                f"{_kin_ratio_ours(v, m, s, unit):.2f} against TruckSim's "
                f"{_kin_ratio_ts(m, s, unit):.2f}")
    if m == "dlc" and r.response == "trailer_ay_g":
        return (f"rearward amplification: trailer/tractor a_y RMS ratio "
                f"{_ratio_ours(v, m, s, 'trailer_ay_g', 'tractor_ay_g'):.2f} against TruckSim's "
                f"{_ratio_ts(m, s, 'trailer_ay_g', 'tractor_ay_g'):.2f}; the sliding trailer axle "
                f"and the undocumented TruckSim track and driver set it")
    if m == "dlc" and r.response == "tractor_ay_g":
        return (f"waveform: the peak is fitted, so the RMS follows the crest factor peak/RMS, "
                f"{r.peak / r.rms:.2f} for our driver against {r.paper_peak / r.trucksim_rms:.2f} "
                f"for the paper's peak over TruckSim's RMS" if r.paper_peak else "waveform")
    if m == "ssc" and r.response == "trailer_yaw_rate_degps":
        return (f"trailer/tractor yaw-rate RMS ratio "
                f"{_ratio_ours(v, m, s, 'trailer_yaw_rate_degps', 'tractor_yaw_rate_degps'):.3f}"
                f" against TruckSim's "
                f"{_ratio_ts(m, s, 'trailer_yaw_rate_degps', 'tractor_yaw_rate_degps'):.3f}: in a"
                f" steady turn r2 = r1, so TruckSim's ratio needs a trailer lag of about"
                f" {_implied_lag_s(m, s):.1f} s; ours lags {yaw_lag_s(v.run(m, s)):.2f} s")
    if m == "ssc" and r.response == "tractor_yaw_rate_degps":
        return (f"kinematic ratio RMS(r) V / RMS(a_y) = {_kin_ratio_ours(v, m, s, unit):.3f} "
                f"(a steady turn has a_y = V r) against TruckSim's "
                f"{_kin_ratio_ts(m, s, unit):.3f}")
    return "input reconstruction (one fitted parameter) and the paper's undocumented inputs"


def worst(results: tuple[ResponseResult, ...], n: int = 5,
          responses: tuple[str, ...] = RESPONSES) -> list[ResponseResult]:
    """The ``n`` rows furthest from TruckSim (largest % vs TruckSim), ties by table order."""
    rows = [r for r in results if r.response in responses]
    return sorted(rows, key=lambda r: (-r.pct_vs_trucksim, r.table, r.speed_kmh))[:n]


def _results_section(v: Verification) -> list[str]:
    out = []
    titles = {
        2: "Table 2: tractor, DLC",
        3: "Table 3: tractor, SSC",
        4: "Table 4: semitrailer and hitch, DLC",
        5: "Table 5: semitrailer and hitch, SSC",
    }
    head = ["Test", "Response", "Speed (km/h)", "Ours RMS", "Proposed RMS", "TruckSim RMS",
            "% vs proposed", "% vs TruckSim", "Ours peak", "Peak time (s)", "Paper peak",
            "% peak"]
    for table, title in titles.items():
        rows = table_rows([r for r in v.results if r.table == table])
        out += [f"### {title}", "", _md_table(head, rows, "llrrrrrrrrrr"), ""]
    return out


def _summary_counts(results: tuple[ResponseResult, ...]) -> dict[str, int]:
    kin = [r for r in results if r.response in KINEMATIC_RESPONSES]
    return {
        "all": len(results),
        "within_7": sum(r.pct_vs_trucksim <= PAPER_AGREEMENT_PCT for r in results),
        "within_15": sum(r.pct_vs_trucksim <= KINEMATIC_TOLERANCE_PCT for r in results),
        "kinematic": len(kin),
        "kinematic_within_7": sum(r.pct_vs_trucksim <= PAPER_AGREEMENT_PCT for r in kin),
        "kinematic_within_15": sum(r.pct_vs_trucksim <= KINEMATIC_TOLERANCE_PCT for r in kin),
    }


def render_markdown(v: Verification, plot_names: dict[str, str], json_name: str) -> str:
    """The report ``docs/verification.md`` (deterministic text; links relative to it)."""
    figs = paper.load_paper_figures()
    track = dlc_track(DLC_TRACK)
    iso_track = dlc_track("iso")
    p = _core.Params(v.preset)
    mm = mismatch_numbers(v)
    counts = _summary_counts(v.results)
    alt = v.alternative
    L: list[str] = []
    add = L.append

    add("# Paper verification: double lane change and step-steer cornering (Tables 2-5)")
    add("")
    add(f"Generated by `truck-env verify --preset {v.preset}` from `truck_env/verification.py`;"
        " do not edit by hand. Regenerate with `truck-env verify` (or"
        " `python -m truck_env verify`): it rewrites this file, the JSON"
        f" [`{json_name}`]({json_name}) and the plots beside it, byte for byte the same when"
        " nothing has changed.")
    add("")
    add(f"Paper: {figs.source.citation} Its figures, with a citation for each, are in"
        " `truck_env/data/paper_figures.json`.")
    add("")

    # --- summary
    add("## Summary")
    add("")
    veh = vehicle_name(v.preset)
    add(f"- Preset `{v.preset}`: {preset_description(v.preset)}.")
    add(f"- Four cases (DLC and SSC at 60 and 90 km/h), six responses each: {counts['all']}"
        " figures. One input parameter per case is fitted to the tractor's quoted peak lateral"
        " acceleration; everything else is a prediction.")
    add(f"- Against TruckSim's RMS: {counts['within_7']} of {counts['all']} figures within"
        f" {PAPER_AGREEMENT_PCT:g} % (the paper's own agreement), {counts['within_15']} within"
        f" {KINEMATIC_TOLERANCE_PCT:g} %. Lateral accelerations and yaw rates:"
        f" {counts['kinematic_within_7']} of {counts['kinematic']} within"
        f" {PAPER_AGREEMENT_PCT:g} %, {counts['kinematic_within_15']} within"
        f" {KINEMATIC_TOLERANCE_PCT:g} %.")
    factor = mm["factor_static_over_paper_fz"]
    if abs(factor - 1.0) > 0.1:
        add(f"- The hitch forces cannot match with {veh}: its static kingpin load is"
            f" {v.static_kingpin_load_n:.1f} N, {factor:.2f} times the paper's vertical"
            f" hitch-force RMS ({mm['paper_fz_rms_mean_n']:.1f} N on average), and the lateral"
            " hitch force scales with it (section \"Mismatches explained\").")
    else:
        add(f"- The static kingpin load of {veh}, {v.static_kingpin_load_n:.1f} N, is within"
            f" {100 * abs(factor - 1.0):.1f} % of the paper's vertical hitch-force RMS"
            f" ({mm['paper_fz_rms_mean_n']:.1f} N on average).")
    if alt is not None:
        alt_counts = _summary_counts(alt.results)
        add(f"- The documented alternative preset `{alt.preset}` (Table 1 with a"
            f" {_core.Params(alt.preset).get('trailer.mass_kg') / 1000:.2f} t trailer) brings"
            f" the vertical hitch force within"
            f" {max(r.pct_vs_trucksim for r in alt.results if r.response == 'hitch_fz_n'):.2f} %"
            f" and {alt_counts['kinematic_within_15']} of {alt_counts['kinematic']} lateral"
            f" accelerations and yaw rates within {KINEMATIC_TOLERANCE_PCT:g} %: the paper's"
            " TruckSim vehicle carried a much lighter trailer than Table 1 says.")
    add("")

    # --- method
    add("## Method")
    add("")
    add("### Cases, inputs and what is fitted")
    add("")
    rows = []
    for c in v.calibrations:
        if c.maneuver == "dlc":
            what = (f"pure-pursuit driver on the {DLC_TRACK}-vehicle track, constant target"
                    " speed")
            fitted = f"preview time {c.value:.4f} s"
        else:
            what = (f"steering-wheel step, onset {_onset_s(c.speed_kmh):.3f} s (paper text),"
                    f" ramp {SSC_RAMP_S:g} s, {SSC_DURATION_S:g} s run, constant target speed")
            fitted = f"steering-wheel amplitude {c.value:.3f} deg"
        rows.append([f"{TEST_LABELS[c.maneuver]} {c.speed_kmh} km/h", what, fitted,
                     f"tractor peak a_y {c.target_g:.3f} g ({c.cite})"])
    add(_md_table(["Case", "Input", "Fitted parameter", "Fitted to"], rows))
    add("")
    add("The fit never uses Tables 2-5. Each parameter is found by scanning its search range"
        " on a grid, demanding exactly one crossing of the target (else the command fails"
        " with the reason), and bisecting that grid cell while checking the peak stays"
        " monotone inside it.")
    add("")
    add("### Why the heavy-vehicle track and not the exact ISO 3888-2 layout")
    add("")
    w = track.lane_widths_m
    b_m = max(x for k, x in _core.body_outline() if k.endswith("width_m"))
    add(f"Both tracks are built from the vehicle width b = {b_m:.2f}"
        f" m: lane 1 {w[0]:.3f} m wide (1.1 b + 0.25), lane 3 {w[1]:.3f} m (b + 1), lane 5"
        f" {w[2]:.3f} m (1.3 b + 0.25), lane 3 offset by {track.offset_m:.4f} m (its right edge"
        " 1 m left of lane 1's left edge). The exact layout has sections"
        f" {', '.join(f'{x:g}' for x in iso_track.section_lengths_m)} m; the heavy-vehicle"
        f" variant used here {', '.join(f'{x:g}' for x in track.section_lengths_m)} m. The"
        " centreline is a half-cosine in each transition, so its own peak lateral acceleration"
        " is pi^2 Y V^2 / (2 L^2 g):")
    add("")
    cp = v.centreline_peak_ay_g
    rows = []
    for name, tk in (("iso", iso_track), ("heavy", track)):
        L2, L4 = tk.section_lengths_m[1], tk.section_lengths_m[3]
        rows.append([name, f"{L2:g}", f"{L4:g}", f"{cp[f'{name}_60_section_2']:.3f}",
                     f"{cp[f'{name}_60_section_4']:.3f}", f"{cp[f'{name}_90_section_2']:.3f}",
                     f"{cp[f'{name}_90_section_4']:.3f}"])
    add(_md_table(["Track", "L2 (m)", "L4 (m)", "60 km/h, section 2 (g)",
                   "60 km/h, section 4 (g)", "90 km/h, section 2 (g)", "90 km/h, section 4 (g)"],
                  rows, "lrrrrrr"))
    add("")
    iso = v.iso_check
    add(f"With b = 2.55 m the exact layout puts {iso_track.offset_m:.2f} m of offset into"
        f" {iso_track.section_lengths_m[1]:g} m: following its centreline at 60 km/h needs"
        f" {cp['iso_60_section_2']:.2f} g,"
        f" {cp['iso_60_section_2'] / v.calibration('dlc', 60).target_g:.1f} times the paper's"
        f" quoted {v.calibration('dlc', 60).target_g:.3f} g peak and"
        " far beyond the tires' mu = 0.99. Evidence, one run on the exact layout at"
        f" {iso.speed_kmh} km/h with the 60 km/h fitted preview ({iso.preview_time_s:.4f} s):"
        f" the tractor reaches {iso.tractor_peak_ay_g:.3f} g and the trailer"
        f" {iso.trailer_peak_ay_g:.3f} g (transient peaks through the hitch), the kingpin offset"
        f" {1000 * iso.kingpin_offset_peak_m:.1f} mm, and")
    add("")
    for c in iso.corridors:
        add(f"- the {c.unit} leaves the corridor by {c.max_excursion_m:.3f} m at X ="
            f" {c.x_m:.2f} m ({c.side} edge of lane {c.lane}, t = {c.time_s:.2f} s).")
    add("")
    add("No driver can keep a 16.6 m tractor-semitrailer in that corridor at 60 km/h; the"
        " paper's peaks (0.340 g at 60 km/h, 0.489 g at 90 km/h) imply a far gentler path. The"
        " heavy-vehicle variant keeps ISO 3888-2's widths and offset and lengthens the"
        f" transitions to {track.section_lengths_m[1]:g} m, so the centreline asks"
        f" {cp['heavy_60_section_2']:.3f} g at 60 km/h; at 90 km/h it asks"
        f" {cp['heavy_90_section_2']:.3f} g, so reaching only the paper's 0.489 g means cutting"
        " the corners (see the corridor check). The paper's TruckSim layout (\"TruckSim's"
        " predefined test track, based on ISO 3888-2:2011\") is not documented, so the time axis"
        " of our DLC plots does not line up with the paper's (its tractor peaks lie between"
        " 3.788 s and 6.854 s).")
    add("")
    add("### Driver and runs")
    add("")
    add(f"- DLC: pure pursuit from the tractor's rear axle (`rust-core/src/driver.rs`):"
        " look-ahead l_d = max(l_min, V T_p), road-wheel angle atan(2 W sin(alpha) / l_d),"
        f" steering ratio {p.get('steering.ratio'):g}; l_min = {DRIVER_MIN_PREVIEW_M:g} m,"
        f" steering-wheel limits {DRIVER_MAX_STEER_WHEEL_DEG:g} deg and"
        f" {DRIVER_MAX_RATE_DEGPS:g} deg/s (fixed); the preview time T_p is the fitted"
        f" parameter, searched in [{PREVIEW_RANGE_S[0]:g}, {PREVIEW_RANGE_S[1]:g}] s. The"
        f" tractor CG starts {DLC_RUN_IN_M:g} m before section 1 (X = {-DLC_RUN_IN_M:g} m),"
        f" driving straight at the target speed; the run ends when it is {DLC_RUN_OUT_M:g} m"
        f" past the end of section 5 (X = {track.length_m + DLC_RUN_OUT_M:g} m).")
    add(f"- SSC: steering-wheel step (ISO 14792 / 14793 style fast ramp) of {SSC_RAMP_S:g} s"
        " starting at the paper's response onset times, 1.997 s (60 km/h) and 1.689 s"
        " (90 km/h), taken from the text (\"the initial onset of these responses was observed at"
        f" 1.997 s and 1.689 s\"), not calibrated; {SSC_DURATION_S:g} s per run. The amplitude"
        f" is the fitted parameter, searched in [{STEER_AMPLITUDE_RANGE_DEG[0]:g},"
        f" {STEER_AMPLITUDE_RANGE_DEG[1]:g}] deg.")
    add("- Speed: the core's drive controller holds the target speed (rear-axle torque, PI);"
        " the speed actually ranged:")
    add("")
    rows = []
    for run in v.runs:
        sp = run.column("speed_mps") * 3.6
        rows.append([f"{TEST_LABELS[run.maneuver]} {run.speed_kmh}", f"{sp.min():.2f}",
                     f"{sp.max():.2f}", run.status])
    add(_md_table(["Case", "Min speed (km/h)", "Max speed (km/h)", "Status"], rows, "lrrl"))
    add("")
    add("### RMS windows, peaks and units")
    add("")
    add(f"- DLC RMS window: the test section, from the tractor CG entering section 1 (X1 = 0)"
        f" to its leaving section 5 (X1 = {track.length_m:g} m). SSC RMS window: the whole run,"
        f" 0 to {SSC_DURATION_S:g} s. The windows are fixed by the manoeuvre and were not tuned"
        " to the tables; the paper does not state its windows.")
    rows = [[f"{TEST_LABELS[r.maneuver]} {r.speed_kmh}", f"{r.window_s[0]:.2f}",
             f"{r.window_s[1]:.2f}"] for r in v.runs]
    add("")
    add(_md_table(["Case", "Window start (s)", "Window end (s)"], rows, "lrr"))
    add("")
    add("- Peak: the largest |value| over the whole run and the time of that sample."
        " Percentages are the paper's measure, 100 |ours - paper| / |paper|, the paper's value"
        " (proposed model, TruckSim or quoted peak) as the reference.")
    add(f"- Units: lateral accelerations in g (g = {G_MPS2:g} m/s^2, body-frame dv/dt + u r),"
        " yaw rates in deg/s, hitch forces in N. Hitch lateral force: the force on the trailer"
        " at the kingpin, tractor axes; vertical: the kingpin load. Step h = 0.01 s, Heun, as"
        " in the paper. The paper's quoted peaks do not say which model they come from, except"
        " the DLC hitch lateral-force peaks (proposed model).")
    add("")

    # --- calibration
    add("## Calibration: the only fitted inputs")
    add("")
    rows = [[f"{TEST_LABELS[c.maneuver]} {c.speed_kmh}", f"`{c.parameter}`",
             f"{c.value:.5f}", f"{c.target_g:.3f}", f"{c.achieved_g:.5f}",
             f"{c.error_percent:.4f}", f"[{c.bracket[0]:.4g}, {c.bracket[1]:.4g}]",
             str(c.evaluations), c.cite] for c in v.calibrations]
    add(_md_table(["Case", "Parameter", "Value", "Target peak (g)", "Achieved (g)", "Error (%)",
                   "Bracket", "Runs", "Figure fitted to"], rows, "llrrrrlrl"))
    add("")

    # --- results
    add(f"## Results against Tables 2-5 (preset `{v.preset}`)")
    add("")
    L.extend(_results_section(v))
    add("Peak timing where the text gives it:")
    add("")
    rows = []
    for pk in figs.peaks:
        if pk.time_range_s is None:
            continue
        r = v.result(pk.maneuver, pk.speed_kmh, pk.response)
        rows.append([f"{TEST_LABELS[pk.maneuver]} {pk.speed_kmh}", RESPONSE_LABELS[pk.response],
                     f"{r.peak_time_s:.2f}",
                     f"{pk.time_range_s[0]:g} to {pk.time_range_s[1]:g}", pk.cite])
    add(_md_table(["Case", "Response", "Ours (s)", "Paper (s)", "Where"], rows, "llrrl"))
    add("")
    for speed in (60, 90):
        r = v.result("ssc", speed, "tractor_ay_g")
        run = v.run("ssc", speed)
        onset = _onset_s(speed)
        if r.peak_time_s > onset + 2.0:
            early = (run.time_s >= onset) & (run.time_s <= onset + 1.0)
            first = float(np.max(np.abs(run.response("tractor_ay_g")[early])))
            add(f"At {speed} km/h our step-steer tractor a_y peaks first at {first:.3f} g within"
                f" 1 s of the onset, below its steady level; its largest value is the steady"
                f" turn at t = {r.peak_time_s:.2f} s (still creeping up as the speed controller"
                " recovers the speed lost in the turn), so the fitted amplitude puts the steady"
                " level at the paper's transient peak.")
            add("")
    add("The DLC time axis depends on the track (above) and is not comparable.")
    add("")

    # --- corridor
    add("## Corridor check (DLC)")
    add("")
    add("Body outlines (`_core.body_outline()`, distances from each unit's CG): "
        + ", ".join(f"{k} {x:g} m" for k, x in _core.body_outline())
        + ". A corner in a lane section (1, 3, 5) must stay between its cones; the transitions"
        " have no boundary. Excursion > 0 m: the unit leaves the corridor (cone strike).")
    add("")
    rows = [[f"DLC {c.speed_kmh}", c.track, c.unit, "inside" if c.inside else "OUTSIDE",
             f"{c.max_excursion_m:+.3f}", f"{c.x_m:.2f}", str(c.lane), c.side,
             f"{c.time_s:.2f}"] for c in v.corridors]
    rows += [[f"DLC {c.speed_kmh}", c.track, c.unit, "inside" if c.inside else "OUTSIDE",
              f"{c.max_excursion_m:+.3f}", f"{c.x_m:.2f}", str(c.lane), c.side,
              f"{c.time_s:.2f}"] for c in iso.corridors]
    add(_md_table(["Case", "Track", "Unit", "Result", "Max excursion (m)", "At X (m)", "Lane",
                   "Edge", "Time (s)"], rows, "lllcrrcll"))
    add("")
    outside = [c for c in v.corridors if not c.inside]
    if outside:
        add("The driver fitted to the paper's tractor peaks does not keep the combination"
            " between the cones: "
            + "; ".join(f"DLC {c.speed_kmh} km/h, the {c.unit} crosses the {c.side} edge of"
                        f" lane {c.lane} by {c.max_excursion_m:.3f} m at X = {c.x_m:.2f} m"
                        for c in outside)
            + f". At 60 km/h the short preview ({v.calibration('dlc', 60).value:.3f} s) makes"
            " the path overshoot the offset lane; at 90 km/h the centreline asks"
            f" {cp['heavy_90_section_2']:.3f} g, so holding the peak to the quoted 0.489 g"
            " means a wider, later path that overshoots on the way back. The paper does not"
            " say whether its TruckSim vehicle stayed between the cones.")
    else:
        add("Both units stay between the cones in both DLC runs.")
    add("")
    add(f"![DLC corridor]({plot_names['corridor']})")
    add("")

    # --- kingpin
    add("## Kingpin offset")
    add("")
    add("MODEL.md asks the virtual-Dugoff hitch to keep the kingpin within about 2 cm of the"
        " fifth wheel in the paper's manoeuvres:")
    add("")
    rows = [[f"{TEST_LABELS[r.maneuver]} {r.speed_kmh}",
             f"{1000 * v.kingpin_offset_peak_m[case_name(r.maneuver, r.speed_kmh)]:.2f}"]
            for r in v.runs]
    rows.append([f"DLC {iso.speed_kmh}, exact ISO layout (not a paper manoeuvre)",
                 f"{1000 * iso.kingpin_offset_peak_m:.2f}"])
    add(_md_table(["Case", "Peak kingpin offset (mm)"], rows, "lr"))
    add("")

    # --- mismatches
    add("## Mismatches explained")
    add("")
    add(f"### 1. Vertical hitch force: the kingpin load of {veh} is {factor:.2f} times the"
        " paper's")
    add("")
    add(f"Trailer pitch balance about its axle on level ground: F_zh = m2 g e / (d + e) ="
        f" {mm['static_kingpin_load_formula']} = {mm['static_kingpin_load_n']:.1f} N. The"
        f" paper's vertical hitch-force RMS (TruckSim, Tables 4-5) averages"
        f" {mm['paper_fz_rms_mean_n']:.1f} N, a factor"
        f" {mm['factor_static_over_paper_fz']:.3f}. At constant speed on level ground F_zh"
        " hardly moves (pitch transfer only), so its RMS is its static value: ours are")
    add("")
    rows = []
    for m, s in CASES:
        r = v.result(m, s, "hitch_fz_n")
        rows.append([f"{TEST_LABELS[m]} {s}", f"{r.rms:.1f}", f"{r.trucksim_rms:.3f}",
                     f"{r.rms / r.trucksim_rms:.3f}"])
    add(_md_table(["Case", "Ours RMS (N)", "TruckSim RMS (N)", "Ratio"], rows, "lrrr"))
    add("")
    add(f"A trailer of m2 = {mm['trailer_mass_for_paper_fz_kg']:.0f} kg"
        " with Table 1's geometry gives the paper's figure; the paper's own text says its"
        " TruckSim model checked the hitch / axle load split (\"the vertical load transferred"
        " between the hitch and rear axle remained consistent\"), so the likeliest reading is"
        " that TruckSim ran an unladen trailer while Table 1 lists a laden one.")
    add("")
    add("### 2. Lateral hitch force scales with the kingpin load")
    gyration_m = math.sqrt(p.get("trailer.yaw_inertia_kgm2") / p.get("trailer.mass_kg"))
    add("")
    add(f"The trailer yaw inertia of {veh} ({p.get('trailer.yaw_inertia_kgm2'):g} kg m^2, radius"
        f" of gyration {gyration_m:.2f}"
        " m) is negligible, so the trailer's yaw balance about its CG is F_yh d = F_y,axle e,"
        " and with F_yh + F_y,axle = m2 a_y2: F_yh = m2 a_y2 e / (d + e) = F_zh a_y2 / g. The"
        " lateral hitch force per g of trailer lateral acceleration is the kingpin load:")
    add("")
    rows = []
    for m, s in CASES:
        c = mm["per_case"][case_name(m, s)]
        rows.append([f"{TEST_LABELS[m]} {s}", f"{c['ours_fy_rms_n']:.1f}",
                     f"{c['ours_fzh_times_ay2_rms_n']:.1f}", f"{c['trucksim_fy_rms_n']:.1f}",
                     f"{c['trucksim_fz_times_ay2_rms_n']:.1f}",
                     f"{c['ours_over_trucksim_fy']:.2f}"])
    add(_md_table(["Case", "Ours F_yh RMS (N)", "Ours F_zh x RMS(a_y2) (N)",
                   "TruckSim F_yh RMS (N)", "TruckSim F_zh RMS x RMS(a_y2) (N)",
                   "Ours / TruckSim"], rows, "lrrrrr"))
    add("")
    pc = mm["per_case"].values()
    dev_ours = max(abs(c["ours_fy_rms_n"] / c["ours_fzh_times_ay2_rms_n"] - 1) for c in pc)
    ts_rel = {k: c["trucksim_fy_rms_n"] / c["trucksim_fz_times_ay2_rms_n"]
              for k, c in mm["per_case"].items()}
    ratios = [c["ours_over_trucksim_fy"] for c in pc]
    add(f"Our lateral hitch force obeys the relation within {100 * dev_ours:.1f} %. TruckSim's"
        " figures give F_yh / (F_zh a_y2 / g) = "
        + ", ".join(f"{r:.2f} ({k.replace('_', ' ').upper()} km/h)" for k, r in ts_rel.items())
        + f". {veh} therefore implies {min(ratios):.1f} to {max(ratios):.1f} times the"
        f" paper's lateral hitch forces: the factor {factor:.2f} of the kingpin load times the"
        " ratio of"
        " our trailer lateral acceleration to TruckSim's.")
    add("")
    if alt is not None:
        add(f"### 3. The documented alternative preset `{alt.preset}`")
        add("")
        pa = _core.Params(alt.preset)
        add(f"`{alt.preset}` keeps Table 1 but for the trailer mass,"
            f" {pa.get('trailer.mass_kg'):g} kg, whose static kingpin load is"
            f" {alt.static_kingpin_load_n:.1f} N. The whole procedure is repeated with it"
            " (one input re-fitted per case to the same quoted peaks: "
            + ", ".join(f"{TEST_LABELS[c.maneuver]} {c.speed_kmh} {c.parameter} {c.value:.4f}"
                        for c in alt.calibrations)
            + "). The `paper` preset stays exactly Table 1. Hitch rows:")
        add("")
        rows = []
        for r in sorted((r for r in alt.results if r.response.startswith("hitch")),
                        key=lambda r: (r.table, RESPONSES.index(r.response), r.speed_kmh)):
            base = v.result(r.maneuver, r.speed_kmh, r.response)
            rows.append([f"{TEST_LABELS[r.maneuver]} {r.speed_kmh}", RESPONSE_LABELS[r.response],
                         f"{r.rms:.1f}", f"{r.trucksim_rms:.3f}", f"{r.pct_vs_trucksim:.2f}",
                         f"{base.pct_vs_trucksim:.2f}", f"{r.peak:.1f}",
                         "-" if r.paper_peak is None else f"{r.paper_peak:g}"])
        add(_md_table(["Case", "Response", f"`{alt.preset}` RMS", "TruckSim RMS",
                       f"% vs TruckSim (`{alt.preset}`)", f"% vs TruckSim (`{v.preset}`)",
                       "Peak", "Paper peak"], rows, "llrrrrrr"))
        add("")
        add("Lateral accelerations and yaw rates with the alternative preset:")
        add("")
        rows = []
        for r in sorted((r for r in alt.results if r.response in KINEMATIC_RESPONSES),
                        key=lambda r: (r.table, RESPONSES.index(r.response), r.speed_kmh)):
            base = v.result(r.maneuver, r.speed_kmh, r.response)
            rows.append([f"{TEST_LABELS[r.maneuver]} {r.speed_kmh}", RESPONSE_LABELS[r.response],
                         _fmt(r.rms, r.unit), _fmt(r.trucksim_rms, r.unit, True),
                         f"{r.pct_vs_trucksim:.2f}", f"{base.pct_vs_trucksim:.2f}"])
        add(_md_table(["Case", "Response", f"`{alt.preset}` RMS", "TruckSim RMS",
                       f"% vs TruckSim (`{alt.preset}`)", f"% vs TruckSim (`{v.preset}`)"],
                      rows, "llrrrr"))
        add("")
    add("### 4. DLC yaw rates and axle slip")
    add("")
    loads = static_axle_loads_n(p)
    c_alpha = p.get("rear_tire.cornering_stiffness_npr")
    add(f"{veh} puts the {p.get('trailer.mass_kg') / 1000:.2f} t trailer on six tires of"
        f" C_alpha = {c_alpha:.4g} N/rad (one per"
        " wheel station). Static axle loads and the slip angle each axle needs for 0.34 g in a"
        " steady turn, alpha ~ F_z,axle 0.34 / (2 C_alpha):")
    add("")
    rows = []
    pa = _core.Params(alt.preset) if alt is not None else None
    loads_alt = static_axle_loads_n(pa) if pa is not None else None
    for axle, load in loads.items():
        row = [axle.replace("_", " "), f"{load:.0f}",
               f"{math.degrees(math.atan(load * 0.34 / (2 * c_alpha))):.2f}"]
        if loads_alt is not None:
            la = loads_alt[axle]
            row += [f"{la:.0f}", f"{math.degrees(math.atan(la * 0.34 / (2 * c_alpha))):.2f}"]
        rows.append(row)
    head = ["Axle", f"Load `{v.preset}` (N)", f"alpha at 0.34 g `{v.preset}` (deg)"]
    if alt is not None:
        head += [f"Load `{alt.preset}` (N)", f"alpha at 0.34 g `{alt.preset}` (deg)"]
    add(_md_table(head, rows, "l" + "r" * (len(head) - 1)))
    add("")
    add("Peak slip angles measured in the runs (deg), against the paper's Assumption 1"
        " (\"lateral slip angles rarely exceed 10 deg\"):")
    add("")
    rows = []
    for run in v.runs:
        sl = axle_slip_peak_deg(run)
        row = [f"{TEST_LABELS[run.maneuver]} {run.speed_kmh}"] + [f"{sl[a]:.2f}" for a, *_ in AXLES]
        if alt is not None:
            sa = axle_slip_peak_deg(alt.run(run.maneuver, run.speed_kmh))
            row += [f"{sa[a]:.2f}" for a, *_ in AXLES]
        rows.append(row)
    head = ["Case"] + [f"{a.replace('_', ' ')} `{v.preset}`" for a, *_ in AXLES]
    if alt is not None:
        head += [f"{a.replace('_', ' ')} `{alt.preset}`" for a, *_ in AXLES]
    add(_md_table(head, rows, "l" + "r" * (len(head) - 1)))
    add("")
    add("A unit whose axles slide yaws faster than its path turns: a_y = dv/dt + V r, and the"
        " side-slip rate dv/dt no longer averages out. The kinematic ratio"
        " RMS(r) V / RMS(a_y) is 1 when a_y = V r:")
    add("")
    rows = []
    for m, s in CASES:
        for unit in ("tractor", "trailer"):
            row = [f"{TEST_LABELS[m]} {s}", unit, f"{_kin_ratio_ours(v, m, s, unit):.3f}"]
            if alt is not None:
                row.append(f"{_kin_ratio_ours(alt, m, s, unit):.3f}")
            row.append(f"{_kin_ratio_ts(m, s, unit):.3f}")
            rows.append(row)
    head = ["Case", "Unit", f"Ours `{v.preset}`"]
    if alt is not None:
        head.append(f"Ours `{alt.preset}`")
    head.append("TruckSim (Tables 2-5)")
    add(_md_table(head, rows, "ll" + "r" * (len(head) - 2)))
    add("")
    ts_k = [_kin_ratio_ts(m, s, u) for m, s in CASES for u in ("tractor", "trailer")]
    dlc_k = [_kin_ratio_ours(v, "dlc", s, u) for s in (60, 90) for u in ("tractor", "trailer")]
    text = (f"TruckSim's ratios lie between {min(ts_k):.2f} and {max(ts_k):.2f}; with"
            f" preset `{v.preset}` ours reach {min(dlc_k):.2f} to {max(dlc_k):.2f} in the DLC,"
            " where the short-preview driver and the sliding axles feed a weakly damped yaw"
            " oscillation (see the plots).")
    if alt is not None:
        slip_p = max(axle_slip_peak_deg(r)["trailer"] for r in v.runs)
        slip_a = max(axle_slip_peak_deg(r)["trailer"] for r in alt.runs)
        yaw_a = max(alt.result("dlc", s, f"{u}_yaw_rate_degps").pct_vs_trucksim
                    for s in (60, 90) for u in ("tractor", "trailer"))
        text += (f" With the lighter trailer the largest trailer-axle slip angle falls from"
                 f" {slip_p:.1f} deg to {slip_a:.1f} deg and the DLC yaw rates come within"
                 f" {yaw_a:.1f} % of TruckSim on the same track with the same driver law: the"
                 " limit is Table 1's load per unit cornering stiffness, not the driver or the"
                 " track.")
    add(text)
    add("")
    add("### 5. DLC trailer lateral acceleration: rearward amplification")
    add("")
    rows = []
    for s in (60, 90):
        row = [f"DLC {s}", f"{_ratio_ours(v, 'dlc', s, 'trailer_ay_g', 'tractor_ay_g'):.3f}"]
        if alt is not None:
            row.append(f"{_ratio_ours(alt, 'dlc', s, 'trailer_ay_g', 'tractor_ay_g'):.3f}")
        row += [f"{_ratio_ts('dlc', s, 'trailer_ay_g', 'tractor_ay_g'):.3f}",
                f"{_ratio_proposed('dlc', s, 'trailer_ay_g', 'tractor_ay_g'):.3f}"]
        rows.append(row)
    head = ["Case", f"Ours `{v.preset}`"] + ([f"Ours `{alt.preset}`"] if alt else []) + [
        "TruckSim", "Proposed model"]
    add("Trailer over tractor lateral-acceleration RMS:")
    add("")
    add(_md_table(head, rows, "l" + "r" * (len(head) - 1)))
    add("")
    add("The trailer's lateral acceleration relative to the tractor's depends on the frequency"
        " content of the manoeuvre (track layout and driver, neither documented for the"
        " paper's TruckSim runs) and on the trailer's yaw dynamics. The lighter trailer narrows"
        " the gap but does not close it; this figure stays a documented mismatch.")
    add("")
    add("### 6. DLC tractor lateral acceleration at 60 km/h: the crest factor")
    add("")
    rows = []
    for s in (60, 90):
        r = v.result("dlc", s, "tractor_ay_g")
        row = [f"DLC {s}", f"{r.peak / r.rms:.3f}"]
        if alt is not None:
            ra = alt.result("dlc", s, "tractor_ay_g")
            row.append(f"{ra.peak / ra.rms:.3f}")
        row.append(f"{r.paper_peak / r.trucksim_rms:.3f}")
        rows.append(row)
    head = ["Case", f"Peak / RMS `{v.preset}`"] + (
        [f"Peak / RMS `{alt.preset}`"] if alt else []) + ["Paper peak / TruckSim RMS"]
    add(_md_table(head, rows, "l" + "r" * (len(head) - 1)))
    add("")
    add("The peak is fitted, so the RMS is the peak divided by the crest factor of the"
        " waveform the driver produces over the test-section window. At 60 km/h our short"
        " preview gives a peakier waveform than TruckSim's. One fitted parameter cannot fix both"
        " the peak and the waveform, and the window is not tuned.")
    add("")
    add("### 7. SSC trailer yaw rate: the trailer follows the tractor too closely")
    yaw_pair = ("trailer_yaw_rate_degps", "tractor_yaw_rate_degps")
    add("")
    rows = []
    for s in (60, 90):
        row = [f"SSC {s}",
               f"{_ratio_ours(v, 'ssc', s, *yaw_pair):.3f}"]
        if alt is not None:
            row.append(f"{_ratio_ours(alt, 'ssc', s, *yaw_pair):.3f}")
        row.append(f"{_ratio_ts('ssc', s, *yaw_pair):.3f}")
        rows.append(row)
    head = ["Case", f"Ours `{v.preset}`"] + ([f"Ours `{alt.preset}`"] if alt else []) + [
        "TruckSim"]
    add("Trailer over tractor yaw-rate RMS over 0-10 s:")
    add("")
    add(_md_table(head, rows, "l" + "r" * (len(head) - 1)))
    add("")
    add("In a steady turn both units yaw at the same rate. If the trailer's yaw rate reached"
        " the common steady value a time lag later than the tractor's, the RMS ratio over the"
        " window would be about sqrt(1 - lag / (T - t_onset)), so TruckSim's ratios imply lags"
        f" of about {_implied_lag_s('ssc', 60):.1f} s (60 km/h) and"
        f" {_implied_lag_s('ssc', 90):.1f} s (90 km/h). The trailer of {veh} (radius of gyration"
        f" {math.sqrt(p.get('trailer.yaw_inertia_kgm2') / p.get('trailer.mass_kg')):.2f} m)"
        f" lags by {yaw_lag_s(v.run('ssc', 60)):.2f} s and {yaw_lag_s(v.run('ssc', 90)):.2f} s"
        " (time to 90 % of the final yaw rate, trailer minus tractor) and, at 90 km/h,"
        " overshoots. On top of that"
        " our tractor yaw-rate RMS is already above TruckSim's (Table 3 rows), because in our"
        " steady turn a_y = V r holds (kinematic ratios"
        f" {_kin_ratio_ours(v, 'ssc', 60, 'tractor'):.2f} and"
        f" {_kin_ratio_ours(v, 'ssc', 90, 'tractor'):.2f}) while TruckSim's figures give"
        f" {_kin_ratio_ts('ssc', 60, 'tractor'):.2f} and {_kin_ratio_ts('ssc', 90, 'tractor'):.2f};"
        " a roll-tilted accelerometer (a 2-D model has no roll) is one possible cause, which the"
        " paper does not let us check.")
    add("")

    # --- cannot match / worst five
    add("## Figures that cannot be matched, and why")
    add("")
    bad = [r for r in v.results if r.pct_vs_trucksim > KINEMATIC_TOLERANCE_PCT]
    bad.sort(key=lambda r: (r.table, RESPONSES.index(r.response), r.speed_kmh))
    add(f"With preset `{v.preset}`, {len(bad)} of {len(v.results)} figures differ from TruckSim"
        f" by more than {KINEMATIC_TOLERANCE_PCT:g} %. The tests pin each at its value here"
        " (a regression guard, not a pass):")
    add("")
    rows = [[f"{TEST_LABELS[r.maneuver]} {r.speed_kmh}", RESPONSE_LABELS[r.response],
             f"{r.pct_vs_trucksim:.2f}", limit_reason(v, r)] for r in bad]
    add(_md_table(["Case", "Response", "% vs TruckSim", "What limits it"], rows, "llrl"))
    add("")
    add("### The worst five figures")
    add("")
    rows = [[str(i + 1), f"{TEST_LABELS[r.maneuver]} {r.speed_kmh}", RESPONSE_LABELS[r.response],
             f"{r.pct_vs_trucksim:.2f}", limit_reason(v, r)]
            for i, r in enumerate(worst(v.results))]
    add(_md_table(["#", "Case", "Response", "% vs TruckSim", "What limits it"], rows, "lllrl"))
    add("")
    if all(r.response.startswith("hitch") for r in worst(v.results)):
        add("All five are hitch forces. The worst five lateral accelerations and yaw rates:")
    else:
        add("The worst five lateral accelerations and yaw rates:")
    add("")
    rows = [[str(i + 1), f"{TEST_LABELS[r.maneuver]} {r.speed_kmh}", RESPONSE_LABELS[r.response],
             f"{r.pct_vs_trucksim:.2f}", limit_reason(v, r)]
            for i, r in enumerate(worst(v.results, responses=KINEMATIC_RESPONSES))]
    add(_md_table(["#", "Case", "Response", "% vs TruckSim", "What limits it"], rows, "lllrl"))
    add("")

    # --- inconsistencies
    add("## The paper's own inconsistencies")
    add("")
    add("Recorded in `truck_env/data/paper_figures.json` (and checked by"
        " `tests/test_paper_figures.py`); the verification compares against the printed RMS"
        " values and recomputes every percentage, so none of these is inherited:")
    add("")
    for inc in figs.inconsistencies:
        add(f"- **{inc.kind}** ({inc.where}): {inc.what}")
    add("")

    # --- plots
    add("## Plots")
    add("")
    add("Each figure shows one case in the style of the paper's Figures 7-12: ours (solid),"
        + (f" the `{alt.preset}` preset (dashed)," if alt else "")
        + " the paper's quoted peak (red dashed line, on the side of our peak), our peak (dot)"
        " and the RMS window (shaded).")
    add("")
    for m, s in CASES:
        name = case_name(m, s)
        add(f"### {TEST_LABELS[m]} {s} km/h")
        add("")
        add(f"![{TEST_LABELS[m]} {s} km/h]({plot_names[name]})")
        add("")

    # --- files
    add("## Files")
    add("")
    add(f"- [`{json_name}`]({json_name}): one `result` record per case and response, plus"
        " `meta`, `calibration`, `corridor`, `iso_check`, `case`, `mismatch` and the"
        " alternative preset's records (floats to 9 significant digits).")
    for name in [*(case_name(m, s) for m, s in CASES), "corridor"]:
        add(f"- [`{plot_names[name]}`]({plot_names[name]})")
    add("")
    return "\n".join(L)


@dataclass(frozen=True)
class ReportPaths:
    markdown: Path
    json: Path
    plots: dict[str, Path]


def write_report(v: Verification, out_dir: str | Path = "docs",
                 json_path: str | Path | None = None) -> ReportPaths:
    """Write ``out_dir/verification.md``, the plots into ``out_dir/verification/`` and the JSON
    (default ``out_dir/verification/verification.json``). Links in the markdown are relative to
    ``out_dir``, so the report holds no absolute path."""
    out = Path(out_dir)
    fig_dir = out / "verification"
    json_file = Path(json_path) if json_path is not None else fig_dir / "verification.json"
    plots = {case_name(m, s): plot_case(v, m, s, fig_dir / f"{case_name(m, s)}.png")
             for m, s in CASES}
    plots["corridor"] = plot_corridor(v, fig_dir / "dlc_corridor.png")
    json_file.parent.mkdir(parents=True, exist_ok=True)
    json_file.write_text(to_json(v), encoding="utf-8")

    def rel(pth: Path) -> str:
        return Path(os.path.relpath(pth.resolve(), out.resolve())).as_posix()

    md = out / "verification.md"
    md.parent.mkdir(parents=True, exist_ok=True)
    md.write_text(render_markdown(v, {k: rel(p) for k, p in plots.items()}, rel(json_file)),
                  encoding="utf-8")
    return ReportPaths(md, json_file, plots)
