"""The paper's published figures as typed data: Tables 2-5, quoted peaks, onsets and averages.

The verification compares the simulator with these numbers, so they live in one reviewed file,
``truck_env/data/paper_figures.json``, with a citation and quote for every value, rather than being
retyped into tests and reports. The paper's own inconsistencies are recorded beside them, so a
report can show where the paper cannot be matched instead of tuning the model to a misprint.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import Any

MANEUVERS: tuple[str, ...] = ("dlc", "ssc")
SPEEDS_KMH: tuple[int, ...] = (60, 90)
RESPONSES: tuple[str, ...] = (
    "tractor_ay_g",
    "tractor_yaw_rate_degps",
    "trailer_ay_g",
    "trailer_yaw_rate_degps",
    "hitch_fy_n",
    "hitch_fz_n",
)
SOURCE_MODELS: tuple[str, ...] = ("trucksim", "proposed", "unstated")


def percent_difference(a: float, b: float) -> float:
    """The paper's RMS percentage difference, ``100 * |a - b| / |b|``, with ``b`` the reference.

    The paper takes TruckSim as the reference, so pass the TruckSim (or paper) value as ``b``; the
    measure is not symmetric.
    """
    if b == 0:
        raise ValueError("percent_difference: the reference b must be non-zero")
    return 100.0 * abs(a - b) / abs(b)


def percent_difference_interval(a: float, b: float, half_ulp: float) -> tuple[float, float]:
    """Range of :func:`percent_difference` for true values within ``half_ulp`` of ``a`` and ``b``.

    The paper prints rounded RMS values, so a printed percentage can only be checked against this
    interval. ``|x - y| / y`` is monotone in each argument wherever ``x - y`` keeps its sign, so
    the extremes lie at the corners of the box, or at 0 if the box contains ``x == y``.
    """
    if abs(b) <= half_ulp:
        raise ValueError("percent_difference_interval: the reference may round to zero")
    corners = [
        percent_difference(x, y)
        for x in (a - half_ulp, a + half_ulp)
        for y in (b - half_ulp, b + half_ulp)
    ]
    overlap = a - half_ulp <= b + half_ulp and b - half_ulp <= a + half_ulp
    return (0.0 if overlap else min(corners)), max(corners)


@dataclass(frozen=True)
class RmsFigure:
    """One row of Tables 2-5; ``decimals`` is how many places the paper prints its numbers to."""

    table: int
    maneuver: str
    speed_kmh: int
    response: str
    proposed: float
    trucksim: float
    percent_difference: float
    decimals: int
    cite: str
    note: str

    @property
    def half_ulp(self) -> float:
        return 0.5 * 10.0**-self.decimals

    def percent_consistent(self) -> bool:
        """Whether the printed percentage can follow from the printed RMS values by rounding alone."""
        lo, hi = percent_difference_interval(self.proposed, self.trucksim, self.half_ulp)
        return lo - self.half_ulp <= self.percent_difference <= hi + self.half_ulp


@dataclass(frozen=True)
class PeakFigure:
    """A peak quoted in the text; ``source_model`` is "unstated" unless the sentence names it."""

    maneuver: str
    speed_kmh: int
    response: str
    value: float
    unit: str
    time_s: float | None
    time_range_s: tuple[float, float] | None
    source_model: str
    cite: str
    quote: str
    note: str


@dataclass(frozen=True)
class Onset:
    maneuver: str
    speed_kmh: int
    time_s: float
    cite: str
    quote: str
    note: str


@dataclass(frozen=True)
class Average:
    """An average RMS percentage quoted by the paper; ``scope`` is "dlc", "ssc" or "all"."""

    scope: str
    value: float
    cite: str
    quote: str


@dataclass(frozen=True)
class Inconsistency:
    """``refs`` names the RMS rows involved by their ``cite`` (average scopes for averages)."""

    kind: str
    where: str
    what: str
    detail: str
    refs: tuple[str, ...]


@dataclass(frozen=True)
class Source:
    title: str
    authors: tuple[str, ...]
    citation: str
    note: str


@dataclass(frozen=True)
class PaperFigures:
    source: Source
    rms: tuple[RmsFigure, ...]
    peaks: tuple[PeakFigure, ...]
    onsets: tuple[Onset, ...]
    averages: tuple[Average, ...]
    inconsistencies: tuple[Inconsistency, ...]


def _check(value: Any, allowed: tuple[Any, ...], what: str) -> None:
    if value not in allowed:
        raise KeyError(f"unknown {what} {value!r}; expected one of {allowed}")


def _rms(d: dict[str, Any]) -> RmsFigure:
    row = RmsFigure(**d)
    _check(row.maneuver, MANEUVERS, "maneuver")
    _check(row.speed_kmh, SPEEDS_KMH, "speed_kmh")
    _check(row.response, RESPONSES, "response")
    return row


def _peak(d: dict[str, Any]) -> PeakFigure:
    rng = d.pop("time_range_s")
    peak = PeakFigure(**d, time_range_s=None if rng is None else (float(rng[0]), float(rng[1])))
    _check(peak.maneuver, MANEUVERS, "maneuver")
    _check(peak.speed_kmh, SPEEDS_KMH, "speed_kmh")
    _check(peak.response, RESPONSES, "response")
    _check(peak.source_model, SOURCE_MODELS, "source_model")
    return peak


@cache
def load_paper_figures() -> PaperFigures:
    """Load ``paper_figures.json`` (cached: the result is immutable)."""
    text = resources.files("truck_env.data").joinpath("paper_figures.json").read_text("utf-8")
    raw = json.loads(text)
    src = raw["source"]
    return PaperFigures(
        source=Source(
            title=src["title"],
            authors=tuple(src["authors"]),
            citation=src["citation"],
            note=src["note"],
        ),
        rms=tuple(_rms(d) for d in raw["rms"]),
        peaks=tuple(_peak(d) for d in raw["peaks"]),
        onsets=tuple(Onset(**d) for d in raw["onsets"]),
        averages=tuple(Average(**d) for d in raw["averages"]),
        inconsistencies=tuple(
            Inconsistency(**{**d, "refs": tuple(d["refs"])}) for d in raw["inconsistencies"]
        ),
    )


def rms(maneuver: str, speed_kmh: int, response: str) -> RmsFigure:
    """The Table 2-5 row for one case and response."""
    _check(maneuver, MANEUVERS, "maneuver")
    _check(speed_kmh, SPEEDS_KMH, "speed_kmh")
    _check(response, RESPONSES, "response")
    for row in load_paper_figures().rms:
        if (row.maneuver, row.speed_kmh, row.response) == (maneuver, speed_kmh, response):
            return row
    raise KeyError(f"no RMS row for {maneuver!r} at {speed_kmh} km/h, response {response!r}")


def peaks(
    maneuver: str | None = None, speed_kmh: int | None = None, response: str | None = None
) -> list[PeakFigure]:
    """Quoted peaks matching every filter given (``None`` matches anything)."""
    if maneuver is not None:
        _check(maneuver, MANEUVERS, "maneuver")
    if speed_kmh is not None:
        _check(speed_kmh, SPEEDS_KMH, "speed_kmh")
    if response is not None:
        _check(response, RESPONSES, "response")
    found = [
        p
        for p in load_paper_figures().peaks
        if maneuver in (None, p.maneuver)
        and speed_kmh in (None, p.speed_kmh)
        and response in (None, p.response)
    ]
    if not found:
        raise KeyError(
            f"no quoted peak for {maneuver!r} at {speed_kmh} km/h, response {response!r}"
        )
    return found
