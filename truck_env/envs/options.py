"""Task options: the user-facing keyword arguments of the environments, checked and translated
into the core's task keys. One table, :data:`OPTIONS`, documents every option with its default.

Ranges are given as a number (fixed) or a ``(low, high)`` pair, sampled uniformly per episode
with the env's seeded RNG.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from truck_env import _core


@dataclass(frozen=True)
class Option:
    default: Any
    doc: str
    kind: str  # "range", "number", "bool", "choice", "params", "track"


#: Every option of ``TruckEnv`` / ``TruckVectorEnv`` (both tasks unless noted).
OPTIONS: dict[str, Option] = {
    "speed_kmh": Option((60.0, 90.0), "initial and target speed [km/h], fixed or (low, high)", "range"),
    "mu": Option(0.99, "road friction on all six tires, fixed or (low, high)", "range"),
    "trailer_mass_kg": Option(28730.0, "trailer mass with payload [kg] (yaw inertia scales with it)", "range"),
    "trailer_cg_height_m": Option(2.06, "trailer (payload) CG height [m]", "range"),
    "steer_amplitude_deg": Option(
        (30.0, 45.0), "SSC only: steering-wheel step [deg], sign drawn left/right", "range"
    ),
    "full_steering": Option(False, "agent steers alone (no driver model); a[0] spans +-max_correction_deg", "bool"),
    "max_correction_deg": Option(90.0, "steering-wheel angle for a[0] = 1 [deg]", "number"),
    "max_steer_rate_degps": Option(400.0, "rate limit of the agent's steering [deg/s]", "number"),
    "max_brake_torque_nm": Option(20e3, "brake torque per wheel for a = 1 [N m]", "number"),
    "frame_skip": Option(5, "physics steps (0.01 s) per agent step", "number"),
    "driver_preview_s": Option(0.7, "DLC driver model preview time [s]", "number"),
    "corridor_margin_m": Option(3.0, "DLC: terminate when a body is this far beyond a lane edge [m]", "number"),
    "jackknife_deg": Option(45.0, "terminate beyond this articulation angle [deg]", "number"),
    "ssc_duration_s": Option(8.0, "SSC episode length [s]", "number"),
    "ssc_onset_s": Option(1.0, "SSC steer onset [s]", "number"),
    "reward_ltr": Option(1.0, "weight of LTR^2 (worse unit)", "number"),
    "reward_cone": Option(1.0, "penalty per cone struck (DLC; each cone once)", "number"),
    "reward_speed": Option(0.5, "weight of (fraction of the initial speed lost)^2", "number"),
    "reward_tracking": Option(0.1, "weight of (lateral path error / 1 m)^2 (DLC)", "number"),
    "reward_steer": Option(0.05, "weight of (steering correction / max)^2", "number"),
    "reward_brake": Option(0.05, "weight of the mean brake command", "number"),
    "terminal_penalty": Option(100.0, "penalty of a rollover, jackknife, corridor exit or failure", "number"),
    "track": Option(
        (30.0, 60.0, 30.0, 60.0, 30.0),
        'DLC section lengths [m] (5 numbers), or "iso" (ISO 3888-2) / "heavy" (verification track)',
        "track",
    ),
    "preset": Option("paper", f"vehicle preset: one of {', '.join(_core.PRESETS)}", "choice"),
    "params": Option(None, "vehicle parameter overrides {key: value} (see truck_env.Params.keys())", "params"),
    "threads": Option(0, "core threads: 0 = all cores, 1 = serial", "number"),
}

_RANGE_KEYS = {"speed_kmh", "mu", "trailer_mass_kg", "trailer_cg_height_m", "steer_amplitude_deg"}
_DIRECT = {
    "max_correction_deg", "max_steer_rate_degps", "max_brake_torque_nm", "frame_skip",
    "driver_preview_s", "corridor_margin_m", "jackknife_deg", "ssc_duration_s", "ssc_onset_s",
    "reward_ltr", "reward_cone", "reward_speed", "reward_tracking", "reward_steer", "reward_brake", "terminal_penalty",
}


def _number(name: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"{name} = {v!r} is invalid: it must be a finite number")
    return float(v)


@dataclass(frozen=True)
class TaskSpec:
    """Resolved options: what the core needs to build a task batch."""

    kind: str
    params: _core.Params
    core_options: tuple[tuple[str, float], ...]
    threads: int
    values: dict[str, Any]


def resolve(kind: str, options: dict[str, Any]) -> TaskSpec:
    """Check ``options`` (unknown keys and bad values raise ``ValueError``) and translate them."""
    if kind not in ("dlc", "ssc"):
        raise ValueError(f"task = {kind!r} is invalid: the task kind must be 'dlc' or 'ssc'")
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise ValueError(f"unknown option(s) {', '.join(map(repr, unknown))}; valid options: {', '.join(OPTIONS)}")
    values = {k: options.get(k, o.default) for k, o in OPTIONS.items()}
    if kind == "dlc" and "steer_amplitude_deg" not in options:
        values["steer_amplitude_deg"] = 0.0
    core: list[tuple[str, float]] = []
    for k in _RANGE_KEYS:
        v = values[k]
        if isinstance(v, (tuple, list)):
            if len(v) != 2:
                raise ValueError(f"{k} = {v!r} is invalid: give a number or a (low, high) pair")
            lo, hi = _number(k, v[0]), _number(k, v[1])
        else:
            lo = hi = _number(k, v)
        if lo > hi:
            raise ValueError(f"{k} = {v!r} is invalid: low {lo} is above high {hi}")
        core += [(f"{k}.lo", lo), (f"{k}.hi", hi)]
    for k in sorted(_DIRECT):
        core.append((k, _number(k, values[k])))
    fs = values["full_steering"]
    if not isinstance(fs, bool):
        raise ValueError(f"full_steering = {fs!r} is invalid: it must be True or False")
    core.append(("full_steering", float(fs)))
    track = values["track"]
    if isinstance(track, str):
        try:
            sections = _core.DlcTrack(track).section_lengths_m
        except ValueError as e:
            raise ValueError(f'track = {track!r} is invalid: give 5 section lengths [m], "iso" or "heavy"') from e
    elif isinstance(track, (tuple, list)) and len(track) == 5:
        sections = [_number("track", s) for s in track]
    else:
        raise ValueError(f'track = {track!r} is invalid: give 5 section lengths [m], "iso" or "heavy"')
    core += [(f"track.section_{i + 1}_m", float(s)) for i, s in enumerate(sections)]
    preset = values["preset"]
    if preset not in _core.PRESETS:
        raise ValueError(f"preset = {preset!r} is invalid: it must be one of {', '.join(_core.PRESETS)}")
    overrides = values["params"] or {}
    if not isinstance(overrides, dict):
        raise ValueError(f"params = {overrides!r} is invalid: it must be a dict of parameter overrides")
    params = _core.Params(preset, **overrides)
    threads = values["threads"]
    if isinstance(threads, bool) or not isinstance(threads, int) or not 0 <= threads <= 256:
        raise ValueError(f"threads = {threads!r} is invalid: it must be an integer in [0, 256]")
    return TaskSpec(kind, params, tuple(core), threads, values)


def make_batch(spec: TaskSpec, num_envs: int, seed: int) -> _core.TaskBatch:
    """The core batch for ``spec`` (its own checks name the field on error)."""
    return _core.TaskBatch(spec.kind, num_envs, seed, spec.params, list(spec.core_options), spec.threads)
