"""The machinery both environment classes share: a core task batch, its buffers (allocated
once), action checks, seeding and info dictionaries. One step of N envs is one call into Rust."""

from __future__ import annotations

import functools
import threading
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

from truck_env import _core
from truck_env.envs.options import TaskSpec, make_batch

OBS_DIM: int = _core.OBS_DIM
ACTION_DIM: int = _core.ACTION_DIM
STAT_NAMES: tuple[str, ...] = tuple(_core.STAT_NAMES)
SAMPLE_NAMES: tuple[str, ...] = tuple(_core.SAMPLE_NAMES)
REASONS: tuple[str, ...] = tuple(_core.REASON_NAMES)
#: Observation columns that carry forces / LTR (for info dicts), with their scales.
_OBS = {n: (i, s) for i, (n, s) in enumerate(zip(_core.OBS_NAMES, _core.OBS_SCALES))}


def check_actions(actions: Any, num_envs: int, out: np.ndarray, single: bool) -> None:
    """Validate ``actions`` and copy them into ``out`` (float64). Raises ``ValueError`` naming
    the problem: wrong dtype (not real numbers), wrong shape, NaN or infinite values. Values
    outside [-1, 1] are accepted and clipped by the core."""
    a = np.asarray(actions)
    if a.dtype.kind not in "fiu":
        raise ValueError(f"action dtype {a.dtype} is invalid: it must be real numbers (float32 or float64)")
    want = (ACTION_DIM,) if single else (num_envs, ACTION_DIM)
    if a.shape != want:
        raise ValueError(f"action shape {a.shape} is invalid: it must be {want}")
    if not np.isfinite(a).all():
        bad = np.argwhere(~np.isfinite(a))[0].tolist()
        raise ValueError(f"action{bad} = {a[tuple(bad)]} is invalid: actions must be finite")
    out[...] = a.reshape(num_envs, ACTION_DIM)


def check_reset_options(options: Any) -> None:
    """``reset(options=...)``: the tasks take no reset options (every task option is set at
    construction), so anything but ``None`` or an empty dict raises ``ValueError`` saying so."""
    if options is None:
        return
    if not isinstance(options, dict):
        raise ValueError(
            f"options = {options!r} is invalid: reset() takes no options (valid keys: none); "
            "task options are set at construction"
        )
    if options:
        keys = ", ".join(repr(k) for k in sorted(options, key=repr))
        raise ValueError(
            f"unknown reset option(s) {keys}; valid keys: none (reset() takes no options: "
            "task options are set at construction)"
        )


def pack_state(magic: bytes, flags: int, core: bytes) -> bytes:
    """An env's state: ``magic``, one byte of Python-side flags, then the core's bytes."""
    return magic + bytes([flags]) + core


def unpack_state(state: Any, magic: bytes, max_flags: int, what: str) -> tuple[int, bytes]:
    """Split a state of :func:`pack_state` into (flags, core bytes), refusing anything else with
    ``TypeError`` (not bytes) or ``ValueError`` (not a state of ``what``)."""
    if not isinstance(state, (bytes, bytearray, memoryview)):
        raise TypeError(f"state must be bytes from {what}.get_state(), not {type(state).__name__}")
    state = bytes(state)
    if not state.startswith(magic) or len(state) <= len(magic):
        raise ValueError(f"state is invalid: it is not a {what} state (bytes from {what}.get_state())")
    flags = state[len(magic)]
    if flags > max_flags:
        raise ValueError(f"state flags = {flags} is invalid: it must be in [0, {max_flags}]")
    return flags, state[len(magic) + 1:]


F = TypeVar("F", bound=Callable[..., Any])

#: What a pickled env keeps besides its configuration and core state: the gymnasium-side random
#: generators (``np_random`` and the spaces, each with its own generator for ``sample()``).
_RANDOM_ATTRS = ("_np_random", "_np_random_seed", "observation_space", "action_space",
                 "single_observation_space", "single_action_space")


def random_state(env: Any) -> dict[str, Any]:
    """The env's gymnasium-side random state (the attributes it has of ``_RANDOM_ATTRS``)."""
    return {k: env.__dict__[k] for k in _RANDOM_ATTRS if k in env.__dict__}


def restore_random_state(env: Any, state: dict[str, Any]) -> None:
    env.__dict__.update(state)


def exclusive(method: F) -> F:
    """Run an env method holding its runner's lock, refusing (not waiting) when another thread
    holds it: one env object is used from one thread at a time. Refused before anything is
    touched, so the running call keeps its own actions and results (PyO3's borrow check alone
    came too late: the refused step had already written its actions into the shared buffer)."""

    @functools.wraps(method)
    def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
        lock = self._runner.lock
        if not lock.acquire(blocking=False):
            raise RuntimeError(
                f"{type(self).__name__}.{method.__name__}() was called while another thread is inside a call on the "
                "same env: one env object must be used from one thread at a time (give each thread its own env)"
            )
        try:
            return method(self, *args, **kwargs)
        finally:
            lock.release()

    return wrapper  # type: ignore[return-value]


class BatchRunner:
    """A core ``TaskBatch`` with its preallocated numpy buffers."""

    def __init__(self, spec: TaskSpec, num_envs: int, max_episode_steps: int | None) -> None:
        options = list(spec.core_options)
        if max_episode_steps is not None:
            options.append(("max_episode_steps", float(max_episode_steps)))
        self.spec = TaskSpec(spec.kind, spec.params, tuple(options), spec.threads, spec.values)
        self.num_envs = num_envs
        self.batch = make_batch(self.spec, num_envs, 0)
        n = num_envs
        self.actions = np.zeros((n, ACTION_DIM), np.float64)
        self.obs = np.zeros((n, OBS_DIM), np.float32)
        self.final_obs = np.zeros((n, OBS_DIM), np.float32)
        self.reward = np.zeros(n, np.float64)
        self.terminated = np.zeros(n, np.uint8)
        self.truncated = np.zeros(n, np.uint8)
        self.reason = np.zeros(n, np.int8)
        self.stats = np.zeros((n, len(STAT_NAMES)), np.float64)
        #: held by the env's calls (:func:`exclusive`)
        self.lock = threading.Lock()

    def reset(self, seeds: list[int | None]) -> None:
        for i, s in enumerate(seeds):
            self.batch.reset(i, s)
        self.batch.observe(self.obs)
        self.reason[:] = 0

    def step(self, autoreset: str) -> None:
        self.batch.step(
            self.actions, autoreset, self.obs, self.reward, self.terminated, self.truncated,
            self.reason, self.final_obs, self.stats,
        )

    def info(self, i: int, obs: np.ndarray | None = None) -> dict[str, Any]:
        """Info of env ``i`` (from ``obs``, default its current observation): LTRs, hitch
        forces, scenario, termination reason, and the episode statistics once it has ended."""
        o = self.obs[i] if obs is None else obs
        info = {
            "ltr_tractor": float(o[_OBS["ltr_tractor"][0]]),
            "ltr_trailer": float(o[_OBS["ltr_trailer"][0]]),
            "hitch_fx_n": float(o[_OBS["hitch_fx"][0]]) * _OBS["hitch_fx"][1],
            "hitch_fy_n": float(o[_OBS["hitch_fy"][0]]) * _OBS["hitch_fy"][1],
            "hitch_fz_n": float(o[_OBS["hitch_fz"][0]]) * _OBS["hitch_fz"][1],
            "termination_reason": REASONS[int(self.reason[i])],
            "scenario": dict(zip(SAMPLE_NAMES, self.batch.sample(i))),
        }
        if self.reason[i] != 0:
            info["episode_stats"] = dict(zip(STAT_NAMES, self.stats[i].tolist()))
        return info
