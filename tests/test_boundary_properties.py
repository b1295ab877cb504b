"""The boundary's promise, as properties (#13, "Also"): whatever Hypothesis generates as actions
(NaN, infinities, wrong shapes and dtypes), vehicle parameters, env options and states, a call
either raises a documented exception with a message (``ValueError``, its typed subclasses
``ParameterError``/``StateError``/``ArrayError``, ``TypeError`` or ``OverflowError``) and leaves
the env's state exactly as it was (``get_state()`` bytes), or gives a finite result.

Derandomized, so a run is reproducible; about 7 s in the default run.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from truck_env import ArrayError, ParameterError, StateError, TruckEnv, TruckVectorEnv, _core
from truck_env.envs.options import OPTIONS

DOCUMENTED = (ValueError, TypeError, OverflowError)
# BOUNDARY_EXAMPLES=5000 BOUNDARY_RANDOM=1 for a longer, randomized hunt
SETTINGS = settings(
    max_examples=int(os.environ.get("BOUNDARY_EXAMPLES", "200")),
    deadline=None,
    derandomize=not os.environ.get("BOUNDARY_RANDOM"),
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)

floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
garbage = st.one_of(st.none(), st.text(max_size=3), st.booleans(), st.complex_numbers(), st.sets(st.integers(), max_size=3),
                    st.lists(floats, max_size=3), st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
                    st.integers(min_value=-(10**400), max_value=10**400))
numbers = st.one_of(floats, st.integers(min_value=-(10**30), max_value=10**30), st.just(10**400))


def refused_or_none(f: Any) -> BaseException | None:
    """Call ``f``; an exception must be documented, have a message, and never be a Rust panic."""
    try:
        f()
    except BaseException as e:  # noqa: BLE001 - PanicException derives from BaseException
        assert type(e).__name__ != "PanicException", f"Rust panic reached Python: {e!r}"
        assert isinstance(e, DOCUMENTED), f"undocumented {type(e).__name__}: {e!r}"
        assert str(e), f"{type(e).__name__} without a message"
        return e
    return None


def _env() -> TruckEnv:
    env = TruckEnv("dlc")
    env.reset(seed=3)
    env.step(np.full(7, 0.1))
    return env


ENV = _env()

actions = st.one_of(
    hnp.arrays(
        dtype=st.sampled_from([np.float64, np.float32, np.int64, np.bool_, np.complex128, np.uint8]),
        shape=st.sampled_from([(7,), (6,), (8,), (1, 7), (7, 1), (0,), ()]),
        elements=None,
    ),
    hnp.arrays(np.float64, (7,), elements=floats),
    hnp.arrays(st.sampled_from([np.float64, np.float32]), (7,), elements=st.floats(-3, 3, width=32)),
    st.lists(st.one_of(floats, garbage), min_size=0, max_size=8),
    garbage,
)


@SETTINGS
@given(action=actions)
def test_any_action_is_refused_cleanly_or_steps_finitely(action: Any) -> None:
    before = ENV.get_state()
    result: list[Any] = []
    e = refused_or_none(lambda: result.append(ENV.step(action)))
    if e is not None:
        assert ENV.get_state() == before, f"a refused step ({e}) changed the env"
        return
    obs, reward, terminated, truncated, _ = result[0]
    assert np.isfinite(obs).all() and math.isfinite(reward)
    if terminated or truncated:
        ENV.reset(seed=3)


PAPER = _core.Params()


@st.composite
def param_items(draw: Any) -> tuple[Any, Any]:
    """A key (mostly real ones) and a value: mostly the paper value scaled (in range or just
    out), else any number or garbage."""
    real = draw(st.integers(0, 9)) < 8
    key = draw(st.sampled_from(_core.Params.keys()) if real else st.one_of(st.text(max_size=8), st.integers(-3, 3)))
    if real and draw(st.integers(0, 9)) < 7:
        return key, PAPER.get(key) * draw(st.floats(0.6, 1.6))
    return key, draw(st.one_of(numbers, garbage))


params_dicts = st.lists(param_items(), max_size=3).map(dict)


@SETTINGS
@given(params=params_dicts)
def test_any_params_dict_is_refused_cleanly_or_steps_finitely(params: dict[Any, Any]) -> None:
    env: list[TruckVectorEnv] = []
    e = refused_or_none(lambda: env.append(TruckVectorEnv(2, "ssc", params=params)))
    if e is not None:
        assert isinstance(e, (ValueError, TypeError)), e
        if isinstance(e, ParameterError) and e.key is not None and any(k == e.key for k in params):
            name = e.key if isinstance(e.key, str) else repr(e.key)
            assert name in str(e) or not name.isprintable(), e  # the message names the key
        return
    obs, _ = env[0].reset(seed=1)
    for _ in range(5):
        obs, rew, *_ = env[0].step(np.full((2, 7), 0.5))
        assert np.isfinite(obs).all() and np.isfinite(rew).all()


option_values = st.one_of(
    numbers, garbage, st.tuples(numbers, numbers), st.lists(numbers, min_size=5, max_size=5), st.sampled_from(["iso", "heavy", "x"])
)


def _scaled(default: Any, f: float) -> Any:
    if isinstance(default, bool) or not isinstance(default, (int, float, tuple)):
        return default
    if isinstance(default, tuple):
        return tuple(v * f for v in default)
    return type(default)(default * f) if isinstance(default, float) else max(1, round(default * f))


@st.composite
def option_items(draw: Any) -> tuple[str, str, Any]:
    """A task, one of its options and a value: mostly its default scaled, else anything."""
    task = draw(st.sampled_from(sorted(OPTIONS)))
    key = draw(st.sampled_from(sorted(OPTIONS[task])))
    if draw(st.integers(0, 9)) < 7:
        return task, key, _scaled(OPTIONS[task][key].default, draw(st.floats(0.5, 1.5)))
    return task, key, draw(option_values)


@SETTINGS
@given(item=option_items())
def test_any_option_value_is_refused_cleanly_or_steps_finitely(item: tuple[str, str, Any]) -> None:
    task, key, value = item
    env: list[TruckEnv] = []
    e = refused_or_none(lambda: env.append(TruckEnv(task, **{key: value})))
    if e is not None:
        return
    obs, _ = env[0].reset(seed=2)
    assert np.isfinite(obs).all()
    for _ in range(5):
        obs, rew, term, trunc, _ = env[0].step(np.full(7, -0.5))
        assert np.isfinite(obs).all() and math.isfinite(rew)
        if term or trunc:
            break


GOOD_STATE = ENV.get_state()


@SETTINGS
@given(
    edits=st.lists(st.tuples(st.integers(0, len(GOOD_STATE) - 1), st.integers(0, 255)), min_size=1, max_size=4),
    cut=st.one_of(st.none(), st.integers(0, len(GOOD_STATE))),
    junk=st.binary(max_size=8),
)
def test_any_damaged_state_is_refused_cleanly_or_steps_finitely(edits: list[tuple[int, int]], cut: int | None, junk: bytes) -> None:
    state = bytearray(GOOD_STATE)
    for i, b in edits:
        state[i] = b
    damaged = bytes(state[:cut] if cut is not None else state) + junk
    env = TruckEnv("dlc")
    env.reset(seed=5)
    before = env.get_state()
    e = refused_or_none(lambda: env.set_state(damaged))
    if e is not None:
        assert isinstance(e, ValueError), e
        assert env.get_state() == before, f"a refused set_state ({e}) changed the env"
        return
    for _ in range(3):
        obs, rew, term, trunc, _ = env.step(np.zeros(7))
        assert np.isfinite(obs).all() and math.isfinite(rew)
        if term or trunc:
            break


@SETTINGS
@given(state=st.one_of(st.binary(max_size=64), garbage))
def test_garbage_is_no_state(state: Any) -> None:
    before = ENV.get_state()
    e = refused_or_none(lambda: ENV.set_state(state))
    assert e is not None and ENV.get_state() == before


def test_the_typed_exceptions_are_the_documented_ones() -> None:
    for cls in (ParameterError, StateError, ArrayError):
        assert issubclass(cls, ValueError)
    with pytest.raises(StateError):
        _core.TaskBatch("dlc", 1, 0, _core.Params(), []).set_state(b"")
