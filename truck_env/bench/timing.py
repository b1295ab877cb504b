"""The timing harness of ``truck-env bench``: warm a step function up, time it in time-boxed
repeats, keep the best. Knows nothing of what is measured."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

Step = Callable[[], Any]


@dataclass
class Bench:
    """One figure being measured: its row fields, one timed repeat (returns units/s), and an
    optional check (after timing) and close."""

    meta: dict[str, Any]
    repeat: Callable[[], float]
    check: Callable[[], None] | None
    close: Callable[[], Any] | None


def calibrate(step: Step, warmup_s: float) -> int:
    """Warm ``step`` up for ``warmup_s`` (at least 2 calls); return the calls per clock read
    (about 5 ms of work, so that reading the clock costs nothing)."""
    perf = time.perf_counter
    t0 = perf()
    calls = 0
    while True:
        step()
        calls += 1
        elapsed = perf() - t0
        if calls >= 2 and elapsed >= warmup_s:
            break
    return max(1, int(0.005 / max(elapsed / calls, 1e-9)))


def timed_repeat(step: Step, chunk: int, units_per_call: float, budget_s: float) -> float:
    """One time-boxed repeat: call ``step`` for at least ``budget_s``; units per second."""
    perf = time.perf_counter
    n = 0
    t0 = perf()
    while True:
        for _ in range(chunk):
            step()
        n += chunk
        elapsed = perf() - t0
        if elapsed >= budget_s:
            return n * units_per_call / elapsed


def measure(step: Step, units_per_call: float, budget_s: float, repeats: int, warmup_s: float) -> dict[str, Any]:
    """Rate of ``step`` in units/s: warm-up, then ``repeats`` time-boxed repeats; the best one
    is the figure. (:func:`run_benchmarks` interleaves the repeats of all figures instead.)"""
    chunk = calibrate(step, warmup_s)
    rates = [timed_repeat(step, chunk, units_per_call, budget_s) for _ in range(max(1, repeats))]
    return {"rate": max(rates), "repeats": rates}
