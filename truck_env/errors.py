"""Refusals that name the argument as the caller wrote it, in the caller's units.

The core checks every value in SI under its own names (``speed_mps = 138.9 is invalid: it must be
finite and in [0, 60]``). The Python layer takes km/h and degrees under other names, and the
command line takes ``--flags``: :func:`restate` turns a core refusal into an
:class:`ArgumentError` about the caller's argument (``speed_kmh = 500 is invalid: it must be
finite and in [0, 216] km/h``), from one table of :class:`Argument` rows (name, core name, unit),
and :meth:`ArgumentError.renamed` restates that under the command line's flag. The ``check_*``
helpers refuse integers and paths the same way, before any work starts.
"""

from __future__ import annotations

import math
import numbers
import os
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "Argument",
    "ArgumentError",
    "Unit",
    "check_input_file",
    "check_int",
    "check_output_dir",
    "check_output_file",
    "fmt_value",
    "restate",
]


def fmt_value(v: Any) -> str:
    """A value as the core prints it: numbers as ``500``, ``0.5``, ``NaN``, ``inf``, ``1e300``;
    anything else as its ``repr``."""
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        return repr(v)
    x = float(v)
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    r = repr(x)
    if "e" in r:
        mantissa, exp = r.split("e")
        return f"{mantissa.removesuffix('.0')}e{int(exp)}"
    return r.removesuffix(".0")


def _fmt_bound(x: float) -> str:
    """A range bound converted to the caller's unit: 6 significant digits (the core prints
    some bounds rounded, e.g. 4 pi rad as 12.5664)."""
    return fmt_value(float(f"{x:.6g}"))


class ArgumentError(ValueError):
    """A refused argument, named as the caller wrote it.

    ``str(e)`` is ``"<name> = <value> is invalid: it must be <allowed>"``, or ``"<name>:
    <detail>"`` for an argument refused as a whole (a malformed steering table). The parts are
    attributes; :meth:`renamed` gives the same refusal under another name (the command line's
    ``--flag``).
    """

    def __init__(self, name: str, value: Any = None, allowed: str | None = None, detail: str | None = None) -> None:
        self.name, self.value, self.allowed, self.detail = name, value, allowed, detail
        if detail is not None:
            message = f"{name}: {detail}"
        else:
            message = f"{name} = {fmt_value(value)} is invalid: it must be {allowed}"
        super().__init__(message)

    def renamed(self, name: str) -> ArgumentError:
        """The same refusal, naming the argument ``name``."""
        return ArgumentError(name, self.value, self.allowed, self.detail)

    def __reduce__(self) -> tuple[Any, ...]:
        return (ArgumentError, (self.name, self.value, self.allowed, self.detail))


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


@dataclass(frozen=True)
class Argument:
    """One argument as the caller names it (``speed_kmh``) and as the core checks it
    (``speed_mps``)."""

    name: str
    core: str
    unit: Unit


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_REFUSAL = re.compile(rf"^(?P<key>\S+) = (?P<value>{_NUMBER}|NaN|-?inf) is invalid: it must be (?P<allowed>.+)$", re.S)


def in_caller_units(allowed: str, unit: Unit) -> str:
    """The core's ``allowed`` text (SI) in ``unit``: numbers converted, the core's unit word and
    any restatement in the caller's unit dropped, the unit appended after a final bound."""
    text = allowed
    if unit.factor != 1.0:
        core_unit = rf"(?:\s*{re.escape(unit.core)}(?![\w/]))?" if unit.core else ""
        # "12.5664 rad (720 deg)": the core's own restatement in the caller's unit is exact
        again = rf"(?:\s*\(\s*({_NUMBER})\s*{re.escape(unit.name)}\s*\))?"
        text = re.sub(
            rf"(?<![\w.])({_NUMBER})(?![\w.]){core_unit}{again}",
            lambda m: m.group(2) or _fmt_bound(float(m.group(1)) * unit.factor),
            text,
        )
        if unit.core:  # "[-0.5, 0.5] rad"
            text = re.sub(rf"([\])])\s*{re.escape(unit.core)}(?![\w/])", r"\1", text)
    if unit.name and re.search(r"\d\s*[\])]?$", text):
        text = f"{text} {unit.name}"
    return text


def restate(error: ValueError, given: dict[str, tuple[Argument, Any]]) -> ValueError:
    """The refusal ``error`` of the core restated for the caller, if it concerns one of the
    arguments in ``given`` (core name -> (argument, the caller's value)); else ``error`` itself.

    The value is the caller's own when it is a number; for a sequence (``brake_torque_nm``)
    the first element the core would have refused under that value, indexed; otherwise the
    core's value converted back."""
    m = _REFUSAL.match(str(error))
    if m is None or m["key"] not in given:
        return error
    arg, value = given[m["key"]]
    core_value = float(m["value"].replace("NaN", "nan"))
    name = arg.name
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        found = None
        if isinstance(value, (list, tuple)):
            for i, v in enumerate(value):
                if isinstance(v, numbers.Real) and fmt_value(arg.unit.to_core(v)) == fmt_value(core_value):
                    found = (f"{name}[{i}]", v)
                    break
        if found is not None:
            name, value = found
        else:
            value = float(f"{core_value * arg.unit.factor:.12g}") if math.isfinite(core_value) else core_value
    return ArgumentError(name, value, in_caller_units(m["allowed"], arg.unit))


def check_int(name: str, v: Any, lo: int, hi: int | None = None) -> int:
    """``v`` as an int in [lo, hi] (no upper bound if ``hi`` is None), else :class:`ArgumentError`."""
    if isinstance(v, bool) or not isinstance(v, numbers.Integral) or v < lo or (hi is not None and v > hi):
        raise ArgumentError(name, v, f"an integer in [{lo}, {hi}]" if hi is not None else f"an integer >= {lo}")
    return int(v)


def _nearest_existing(path: Path) -> Path:
    p = path.absolute()
    while not p.exists():
        p = p.parent
    return p


def check_output_dir(name: str, path: str | Path) -> Path:
    """A directory that exists or can be created, and can be written to."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ArgumentError(name, str(path), "a directory (it is a file)")
    base = _nearest_existing(p)
    if not base.is_dir():
        raise ArgumentError(name, str(path), f"a directory that can be created ({base} is a file)")
    if not os.access(base, os.W_OK | os.X_OK):
        raise ArgumentError(name, str(path), f"a writable directory ({base} is not writable)")
    return p


def check_output_file(name: str, path: str | Path) -> Path:
    """A file path whose directory exists or can be created, and can be written to."""
    p = Path(path)
    if p.is_dir():
        raise ArgumentError(name, str(path), "a file path (it is a directory)")
    if p.exists() and not os.access(p, os.W_OK):
        raise ArgumentError(name, str(path), "a writable file (it is read-only)")
    base = _nearest_existing(p.parent)
    if not base.is_dir():
        raise ArgumentError(name, str(path), f"a file path in a directory ({base} is a file)")
    if not os.access(base, os.W_OK | os.X_OK) and not p.exists():
        raise ArgumentError(name, str(path), f"a file path in a writable directory ({base} is not writable)")
    return p


def check_input_file(name: str, path: str | Path, what: str = "an existing file") -> Path:
    """An existing, readable file."""
    p = Path(path)
    if not p.exists():
        raise ArgumentError(name, str(path), f"{what} (there is none)")
    if not p.is_file():
        raise ArgumentError(name, str(path), f"{what} (it is a directory)")
    if not os.access(p, os.R_OK):
        raise ArgumentError(name, str(path), f"{what} (it is not readable)")
    return p
