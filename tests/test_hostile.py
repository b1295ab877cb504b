"""Hostile inputs at every entry point of the extension ``truck_env._core`` (and the envs on top
of it): NaN, infinities, huge, negative and zero values, wrong types, shapes, dtypes and memory
layouts, read-only and aliased buffers, empty arrays, out-of-range indices, huge sizes.

Every call must either succeed or raise a documented exception: ``ValueError`` (a bad value,
shape, layout or state), ``TypeError`` (a wrong type), ``OverflowError`` (an integer that does
not fit its parameter, e.g. a negative index). A Rust panic would surface as
``pyo3_runtime.PanicException`` (a ``BaseException``): it must never happen. A refused step
changes nothing.
"""

from __future__ import annotations

import itertools
import threading
from typing import Any, Callable

import numpy as np
import pytest

from truck_env import TruckEnv, TruckVectorEnv, _core

DOCUMENTED = (ValueError, TypeError, OverflowError)

NUMBERS: list[Any] = [
    float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 1e-320, -1.0, 0.0, 2**64, -(2**63), 10**400,
]
NOT_NUMBERS: list[Any] = [None, "1.0", [1.0], {}, object(), b"x", complex(1, 1)]
INDICES: list[Any] = [-1, 3, 2**31, 2**63, 2**64, 10**30, 1.0, "0", None, True]


def attempt(f: Callable[[], Any]) -> BaseException | None:
    """Call ``f``; a raised exception must be a documented one, never a Rust panic."""
    try:
        f()
    except BaseException as e:  # noqa: BLE001 - PanicException derives from BaseException
        name = type(e).__name__
        assert name != "PanicException", f"Rust panic reached Python: {e!r}"
        assert isinstance(e, DOCUMENTED), f"undocumented {name}: {e!r}"
        assert str(e), f"{name} without a message"
        return e
    return None


def test_params_constructor_get_set_and_pickle_state() -> None:
    keys = _core.Params.keys()
    for key, v in itertools.product(keys[:: max(1, len(keys) // 12)] + ["tire_load", "integrator.max_substeps"], NUMBERS):
        attempt(lambda: _core.Params(**{key: v}))
        p = _core.Params()
        before = p.to_dict()
        if attempt(lambda: p.set(key, v)) is not None:
            assert p.to_dict() == before, f"a refused set({key}, {v}) changed the parameters"
    p = _core.Params()
    for bad in NOT_NUMBERS:
        attempt(lambda: _core.Params(**{"tractor.mass_kg": bad}))
        attempt(lambda: p.set("tractor.mass_kg", bad))
    for key in ["", "nope", "tractor", "tractor.mass_kg.x", "\x00", "ü" * 1000]:
        assert isinstance(attempt(lambda: p.get(key)), ValueError)
        assert isinstance(attempt(lambda: p.set(key, 1.0)), ValueError)
        assert isinstance(attempt(lambda: _core.Params(**{key: 1.0})), (ValueError, TypeError))
    for bad in [None, 5, "paper ", ""]:
        attempt(lambda: _core.Params(bad))  # type: ignore[arg-type]
    for state in [None, [("nope", 1.0)], [("tractor.mass_kg", float("nan"))], [(1, 2)], "x", [("a",)]]:
        attempt(lambda: _core.Params().__setstate__(state))  # type: ignore[arg-type]


def test_steer_profiles() -> None:
    for a, b, c in itertools.product(NUMBERS[:8], repeat=3):
        attempt(lambda: _core.SteerProfile.step(a, b, c))
        attempt(lambda: _core.SteerProfile.sine(a, b, c, 1.0))
    for bad in NOT_NUMBERS:
        attempt(lambda: _core.SteerProfile.step(bad))  # type: ignore[arg-type]
    tables = [([], []), ([0.0], []), ([0.0, 0.0], [1.0, 1.0]), ([1.0, 0.0], [0.0, 0.0]), ([float("nan")], [0.0]),
              ([0.0], [float("inf")]), ([0.0, 1.0], [0.0, 100.0]), ("ab", "cd"), (None, None)]
    for t, v in tables:
        attempt(lambda: _core.SteerProfile.table(t, v))  # type: ignore[arg-type]
    for text in ["", "\n\n", "time_s\n", "time_s,steer_wheel_deg\n0,1,2\n", "time_s,steer_wheel_deg\nnan,0\n",
                 "time_s,steer_wheel_deg\n0,1e400\n", "a,b\n" + "1,2\n" * 5, "\x00\xff", "time_s,steer_wheel_rad\n0\n"]:
        attempt(lambda: _core.SteerProfile.from_csv(text))
    profiles = [_core.SteerProfile.step(0.1), _core.SteerProfile.sine(0.1, 0.5),
                _core.SteerProfile.table([0.0, 1.0], [0.0, 0.2])]
    for p, t in itertools.product(profiles, NUMBERS + NOT_NUMBERS):
        e = attempt(lambda: p.at(t))
        if isinstance(t, float) and not np.isfinite(t):
            assert isinstance(e, ValueError), "a non-finite time is refused"


def test_track_path_follower_and_body_outline() -> None:
    for name, width in itertools.product(["iso", "heavy", "nope", ""], [None, *NUMBERS[:8]]):
        attempt(lambda: _core.DlcTrack(name, width))
    for sections in [[1.0] * 4, [1.0] * 6, [float("nan")] * 5, [-1.0] * 5, [1e308] * 5, [0.0] * 5, "abcde", None]:
        attempt(lambda: _core.DlcTrack("heavy", None, sections))  # type: ignore[arg-type]
    t = _core.DlcTrack()
    for x in NUMBERS:
        attempt(lambda: t.centreline(x))
        attempt(lambda: t.cones(x))
    corners = [np.zeros((0, 2)), np.zeros((3, 3)), np.zeros((4,)), np.full((4, 2), np.nan), np.zeros((4, 2), np.float32),
               np.zeros((4, 2))[::2], np.asfortranarray(np.zeros((4, 2))), [[0.0, 0.0]], np.zeros((1, 2), object)]
    for c in corners:
        attempt(lambda: t.excursion(c))
    ro = np.zeros((4, 2))
    ro.flags.writeable = False
    assert attempt(lambda: t.excursion(ro)) is None, "a read-only corner array is fine for reading"
    for args in itertools.product([t, None], NUMBERS[:7], NUMBERS[:7]):
        attempt(lambda: _core.PathFollower(args[0], args[1], args[2]))  # type: ignore[arg-type]
    for v in NUMBERS[:8]:
        attempt(lambda: _core.PathFollower(t, 1.0, 5.0, v, v))
    assert dict(_core.body_outline())["trailer_width_m"] == 2.55


def test_simulate() -> None:
    p = _core.Params()
    drv = _core.SteerProfile.step(0.1)
    for speed, dur in itertools.product(NUMBERS, [1.0, *NUMBERS]):
        attempt(lambda: _core.simulate(p, drv, speed, dur))
    for brake in [[1.0] * 5, [float("nan")] * 6, [-1.0] * 6, [1e308] * 6, "abcdef", [None] * 6]:
        attempt(lambda: _core.simulate(p, drv, 20.0, 0.5, brake))  # type: ignore[arg-type]
    for x in NUMBERS:
        attempt(lambda: _core.simulate(p, drv, 20.0, 0.5, None, x))
    for d in [None, 5, p, "driver"]:
        attempt(lambda: _core.simulate(p, d, 20.0, 0.5))  # type: ignore[arg-type]
    # a run too long to keep in memory is refused instead of aborting the process
    tiny = _core.Params(**{"integrator.dt_s": 1e-6})
    assert "at most 1000000 steps" in str(attempt(lambda: _core.simulate(tiny, drv, 20.0, 3600.0)))


def _vehicle_buffers(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    inputs = np.zeros((n, len(_core.INPUT_NAMES)))
    inputs[:, 7] = 20.0
    return inputs, np.zeros((n, len(_core.OUTPUT_NAMES))), np.zeros(n, np.int8)


def test_vehicle_batch_constructor() -> None:
    p = _core.Params()
    for n in [0, -1, 2**64, 10**9, 2**20 + 1, 1.5, "2", None]:
        attempt(lambda: _core.Batch([p], n, 20.0))  # type: ignore[arg-type]
    for threads in [-1, 257, 10**6, 2**64, 1.0, None]:
        attempt(lambda: _core.Batch([p], 2, 20.0, threads))  # type: ignore[arg-type]
    for speed in NUMBERS + NOT_NUMBERS:
        attempt(lambda: _core.Batch([p], 2, speed))
    for params in [[], [p, p, p], p, None, [None], ["paper"], [p] * 3]:
        attempt(lambda: _core.Batch(params, 2, 20.0))  # type: ignore[arg-type]


def test_vehicle_batch_step_reset_observe() -> None:
    n = 3
    b = _core.Batch([_core.Params()], n, 20.0, 1)
    inputs, out, status = _vehicle_buffers(n)
    b.step(inputs, out, status)
    before = out.copy()
    bad_inputs = [inputs[:2], inputs.astype(np.float32), inputs.astype(object), inputs.T.copy(), np.asfortranarray(inputs),
                  np.zeros((n, 16))[:, ::2], np.zeros((0, 8)), inputs.ravel(), inputs.tolist(), None]
    for v, col in itertools.product([np.nan, np.inf, -1e3, 1e308], range(8)):  # invalid for every column
        x = inputs.copy()
        x[1, col] = v
        bad_inputs.append(x)
    ro_out = out.copy()
    ro_out.flags.writeable = False
    bad_outs = [out[:, :-1], out.astype(np.float32), ro_out, np.zeros((n, 2 * out.shape[1]))[:, ::2], out.T.copy(), None]
    ro_status = status.copy()
    ro_status.flags.writeable = False
    bad_status = [status.astype(np.int64), ro_status, np.zeros(2 * n, np.int8)[::2], np.zeros((n, 1), np.int8), None]
    for x in bad_inputs:
        assert attempt(lambda: b.step(x, out, status)) is not None
    for o in bad_outs:
        assert attempt(lambda: b.step(inputs, o, status)) is not None
    for s in bad_status:
        assert attempt(lambda: b.step(inputs, out, s)) is not None
    # nothing moved: stepping now gives exactly what a fresh batch gives after two steps
    ref = _core.Batch([_core.Params()], n, 20.0, 1)
    rout = out.copy()
    ref.step(inputs, rout, status)
    ref.step(inputs, rout, status)
    b.step(inputs, out, status)
    assert out.tobytes() == rout.tobytes() and not np.array_equal(out, before)
    for i, speed in itertools.product(INDICES, [20.0, float("nan"), -1.0, 1e9]):
        attempt(lambda: b.reset(i, speed))
    # (a 1 kg trailer is refused by its range, now when the Params are built)
    for params in [lambda: None, lambda: "paper", lambda: 5, lambda: _core.Params(**{"trailer.mass_kg": 1.0})]:
        attempt(lambda: b.reset(0, 20.0, params()))  # type: ignore[arg-type]
    for i in INDICES:
        attempt(lambda: b.failure_reason(i))
    for o in bad_outs:
        attempt(lambda: b.observe(o))


def _task_buffers(n: int) -> dict[str, np.ndarray]:
    return dict(
        obs=np.zeros((n, _core.OBS_DIM), np.float32), reward=np.zeros(n), terminated=np.zeros(n, np.uint8),
        truncated=np.zeros(n, np.uint8), reason=np.zeros(n, np.int8), final_obs=np.zeros((n, _core.OBS_DIM), np.float32),
        stats=np.zeros((n, len(_core.STAT_NAMES))), info=np.zeros((n, len(_core.INFO_NAMES))),
        scenario=np.zeros((n, _core.N_SAMPLE)),
    )


ORDER = ["obs", "reward", "terminated", "truncated", "reason", "final_obs", "stats", "info", "scenario"]


def test_task_batch_constructor() -> None:
    p = _core.Params()
    for kind in ["dlc", "ssc", "DLC", "", None, 5]:
        attempt(lambda: _core.TaskBatch(kind, 2, 0, p, []))  # type: ignore[arg-type]
    for n in [0, -1, 2**64, 10**9, 2**20 + 1, 1.5, None]:
        attempt(lambda: _core.TaskBatch("dlc", n, 0, p, []))  # type: ignore[arg-type]
    for seed in [-1, 2**64, 2**64 - 1, 1.5, None, "1"]:
        attempt(lambda: _core.TaskBatch("dlc", 2, seed, p, []))  # type: ignore[arg-type]
    for threads in [-1, 257, 10**6, 2**64]:
        attempt(lambda: _core.TaskBatch("dlc", 2, 0, p, [], threads))
    for key, v in itertools.product(_core.task_keys(), NUMBERS):
        e = attempt(lambda: _core.TaskBatch("ssc", 1, 0, p, [(key, v)]))
        if isinstance(v, float) and not np.isfinite(v):
            assert isinstance(e, ValueError) and key.split(".")[0] in str(e), (key, v, e)
    for options in [[("nope", 1.0)], [("mu.lo", "x")], [("mu.lo",)], "mu", None, [(1, 2)], {"mu.lo": 0.5}]:
        attempt(lambda: _core.TaskBatch("dlc", 2, 0, p, options))  # type: ignore[arg-type]
    # (degenerate geometry is refused by the parameters' ranges, now when the Params are built)
    for params in [lambda: None, lambda: "paper", lambda: _core.Params(**{"trailer.d_m": 1e-320}),
                   lambda: _core.Params(**{"front_tire.rolling_radius_m": 1e-3})]:
        assert attempt(lambda: _core.TaskBatch("dlc", 2, 0, params(), [])) is not None  # type: ignore[arg-type]


def test_task_batch_step_with_hostile_buffers_moves_nothing() -> None:
    n = 3
    b = _core.TaskBatch("dlc", n, 1, _core.Params(), [], 1)
    bufs = _task_buffers(n)
    actions = np.zeros((n, _core.ACTION_DIM))
    b.step(actions, "next_step", *[bufs[k] for k in ORDER])
    state = b.get_state()
    bad_actions = [actions[:2], actions.astype(np.float32), actions.astype(np.int64), actions.T.copy(),
                   np.asfortranarray(np.zeros((n, 7)) + 0.1), np.zeros((n, 14))[:, ::2], np.zeros((0, 7)), actions.ravel(),
                   actions.tolist(), None]
    for v, col in itertools.product([np.nan, np.inf, -np.inf], range(7)):
        a = actions.copy()
        a[2, col] = v
        bad_actions.append(a)
    for a in bad_actions:
        assert attempt(lambda: b.step(a, "next_step", *[bufs[k] for k in ORDER])) is not None
        assert b.get_state() == state
    for mode in ["", "NEXT_STEP", None, 5]:
        assert attempt(lambda: b.step(actions, mode, *[bufs[k] for k in ORDER])) is not None  # type: ignore[arg-type]
        assert b.get_state() == state
    for k in ORDER:
        good = bufs[k]
        ro = good.copy()
        ro.flags.writeable = False
        variants = [ro, good.astype(np.float64 if good.dtype != np.float64 else np.float32), good[:2],
                    np.zeros((2 * n,) + good.shape[1:], good.dtype)[::2], np.zeros((0,) + good.shape[1:], good.dtype), None,
                    good.tolist()]
        if good.ndim == 2:
            variants += [np.asfortranarray(np.zeros(good.shape, good.dtype) + 1), np.zeros((n, 2 * good.shape[1]), good.dtype)[:, ::2]]
        for v in variants:
            args = [v if j == k else bufs[j] for j in ORDER]
            assert attempt(lambda: b.step(actions, "next_step", *args)) is not None, (k, v)
            assert b.get_state() == state, f"a refused step ({k}) moved an env"
    # the same array (or a view of it) for two outputs, or for the actions and an output
    aliases = {"final_obs": bufs["obs"], "truncated": bufs["terminated"], "reward": bufs["stats"][:, 0]}
    for k, alias in aliases.items():
        args = [alias if j == k else bufs[j] for j in ORDER]
        assert attempt(lambda: b.step(actions, "next_step", *args)) is not None, k
    shared = np.zeros((n, _core.OBS_DIM), np.float32)
    assert isinstance(attempt(lambda: b.step(actions, "next_step", shared, bufs["reward"], bufs["terminated"],
                                             bufs["truncated"], bufs["reason"], shared[:, :], bufs["stats"],
                                             bufs["info"], bufs["scenario"])), ValueError)
    assert b.get_state() == state
    # huge (finite) actions are clipped, not refused
    b.step(np.full((n, 7), 1e308), "same_step", *[bufs[k] for k in ORDER])
    assert np.isfinite(bufs["obs"]).all()


def test_task_batch_indices_observe_and_state() -> None:
    n = 2
    b = _core.TaskBatch("ssc", n, 0, _core.Params(), [])
    for i in INDICES:
        for f in (b.stats, b.sample, b.poses, b.outputs, b.get_state):
            attempt(lambda: f(i))
        attempt(lambda: b.reset(i))
        attempt(lambda: b.set_state(b.get_state(0), i))
    for seed in [-1, 2**64, 1.5, "1"]:
        assert attempt(lambda: b.reset(0, seed)) is not None  # type: ignore[arg-type]
    ro = np.zeros((n, 19), np.float32)
    ro.flags.writeable = False
    for o in [ro, np.zeros((n, 19)), np.zeros((n, 18), np.float32), np.zeros((2 * n, 19), np.float32)[::2], None]:
        assert attempt(lambda: b.observe(o)) is not None
    whole = b.get_state()
    for bad in [b"", b"\x00" * 4096, whole[:-1], whole + b"\x00", whole[:20], "x", None, 5, bytearray(whole), memoryview(whole)]:
        assert attempt(lambda: b.set_state(bad)) is not None  # type: ignore[arg-type]
        assert b.get_state() == whole
    rng = np.random.default_rng(0)
    one = bytearray(b.get_state(1))
    for _ in range(300):  # random corruptions: refused, or a state that steps finitely
        x = bytearray(one)
        for _ in range(rng.integers(1, 4)):
            x[rng.integers(len(x))] = rng.integers(256)
        if attempt(lambda: b.set_state(bytes(x), 1)) is None:
            bufs = _task_buffers(n)
            b.step(np.zeros((n, 7)), "next_step", *[bufs[k] for k in ORDER])
            assert np.isfinite(bufs["obs"]).all() and np.isfinite(bufs["reward"]).all()
        b.set_state(whole)


def test_one_batch_stepped_from_two_threads_raises_or_waits_but_never_panics() -> None:
    b = _core.TaskBatch("dlc", 64, 0, _core.Params(), [], 1)
    errors: list[BaseException | None] = []

    def work() -> None:
        bufs = _task_buffers(64)  # each thread its own buffers
        for _ in range(30):
            try:
                b.step(np.zeros((64, 7)), "next_step", *[bufs[k] for k in ORDER])
            except BaseException as e:  # noqa: BLE001
                errors.append(e)
                return

    ts = [threading.Thread(target=work) for _ in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    # PyO3 refuses a second mutable borrow of the batch with RuntimeError("Already borrowed")
    for e in errors:
        assert type(e).__name__ != "PanicException" and isinstance(e, RuntimeError) and "borrowed" in str(e), e
    # two batches stepped into the same output buffers from two threads
    b2 = _core.TaskBatch("dlc", 64, 1, _core.Params(), [], 1)
    shared = _task_buffers(64)
    errs: list[BaseException] = []

    def work2(batch: Any) -> None:
        for _ in range(30):
            try:
                batch.step(np.zeros((64, 7)), "next_step", *[shared[k] for k in ORDER])
            except BaseException as e:  # noqa: BLE001
                errs.append(e)

    ts = [threading.Thread(target=work2, args=(x,)) for x in (b, b2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    for e in errs:
        assert isinstance(e, ValueError) and "in use" in str(e), e


def test_envs_with_hostile_actions_seeds_options_and_states() -> None:
    env = TruckEnv("dlc")
    env.reset(seed=0)
    state = env.get_state()
    for a in [np.full(7, np.nan), np.full(7, np.inf), np.zeros(6), np.zeros((1, 7)), np.zeros(7, complex), np.array(["a"] * 7),
              np.zeros(7, bool), [None] * 7, "abcdefg", None, [[0.0] * 7, [0.0]], 5, np.zeros(7, object), {}]:
        e = attempt(lambda: env.step(a))
        assert isinstance(e, ValueError), (a, e)
        assert env.get_state() == state
    for seed in [-1, 2**64, 1.5, "1", True, np.float64(1.0)]:
        assert isinstance(attempt(lambda: env.reset(seed=seed)), ValueError)  # type: ignore[arg-type]
        assert env.get_state() == state
    vec = TruckVectorEnv(3, "ssc")
    vec.reset(seed=0)
    vstate = vec.get_state()
    for a in [np.full((3, 7), np.nan), np.zeros((2, 7)), np.zeros(7), np.zeros((3, 7, 1)), np.zeros((3, 7), complex), None]:
        assert isinstance(attempt(lambda: vec.step(a)), ValueError)
        assert vec.get_state() == vstate
    for seed in [-1, 2**64 - 2, 1.5, "1"]:
        assert isinstance(attempt(lambda: vec.reset(seed=seed)), ValueError)  # type: ignore[arg-type]
    for n in [0, -1, 2**21, 1.5, "3", None, True]:
        assert isinstance(attempt(lambda: TruckVectorEnv(n)), ValueError)  # type: ignore[arg-type]
    for key, v in itertools.product(["speed_kmh", "mu", "frame_skip", "max_correction_deg", "track", "params", "threads",
                                     "preset", "full_steering"], [float("nan"), -1.0, 1e308, "x", None, (1.0,), (2.0, 1.0), {}]):
        e = attempt(lambda: TruckEnv("dlc", **{key: v}))
        if e is not None:
            assert isinstance(e, ValueError), (key, v, e)
    for kw in [{"nope": 1}, {"render_mode": "human"}]:
        assert isinstance(attempt(lambda: TruckEnv("dlc", **kw)), ValueError)


@pytest.mark.parametrize("task", ["dlc", "ssc"])
def test_extreme_but_valid_parameters_never_give_non_finite_observations(task: str) -> None:
    # every scalar parameter at the edges of its range, one at a time: construction may refuse
    # (ValueError); a built env steps finitely (the guard ends what goes unphysical)
    base = _core.Params()
    rng = np.random.default_rng(3)
    for key in _core.Params.keys():
        v0 = base.get(key)
        for v in {v0 * 1e-3, v0 * 1e3, v0 * 0.5, v0 * 2.0, 1e-300, 1e30}:
            e = attempt(lambda: TruckVectorEnv(2, task, params={key: v}))
            if e is not None:
                continue
            env = TruckVectorEnv(2, task, params={key: v})
            obs, _ = env.reset(seed=1)
            assert np.isfinite(obs).all(), (key, v)
            for _ in range(8):
                obs, rew, *_ = env.step(rng.uniform(-1, 1, (2, 7)))
                assert np.isfinite(obs).all() and np.isfinite(rew).all(), (key, v)
