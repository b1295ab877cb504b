"""``TruckVecEnv.get_state`` / ``set_state``: the core batch plus the wrapper's own state (staged
actions, reset infos, pending seeds and options, whether a reset is due). Restoring and replaying
gives bit-for-bit the same observations, rewards, dones and infos; a bad state raises a clear
error and changes nothing."""

from __future__ import annotations

import json
import pickle
import struct
from typing import Any

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import truck_env  # noqa: E402
from truck_env import TruckVectorEnv  # noqa: E402
from truck_env.sb3 import TruckVecEnv  # noqa: E402

MAGIC = b"truck_env.sb3.TruckVecEnv state/1\n"
# short SSC episodes (2 s = 40 agent steps): 50 steps cross an autoreset
OPTS: dict[str, dict[str, Any]] = {
    "ssc": dict(ssc_duration_s=2.0, mu=(0.4, 1.0), speed_kmh=(60.0, 100.0)),
    "dlc": dict(mu=(0.5, 1.0), speed_kmh=(60.0, 90.0)),
}


def canon(x: Any) -> Any:
    """A value in a canonical form that compares exactly (floats by their bits, arrays by their
    bytes), whatever objects it shares (pickle's bytes depend on object identity)."""
    if isinstance(x, dict):
        return tuple((k, canon(v)) for k, v in x.items())
    if isinstance(x, (list, tuple)):
        return tuple(canon(v) for v in x)
    if isinstance(x, np.ndarray):
        return (x.dtype.str, x.shape, x.tobytes())
    if isinstance(x, float):
        return x.hex()
    return x


def record(env: TruckVecEnv, actions: np.ndarray) -> list[tuple[Any, ...]]:
    """Every step's observations, rewards, dones, infos and reset infos, exactly."""
    out = []
    for a in actions:
        obs, rew, done, infos = env.step(a)
        out.append((obs.tobytes(), rew.tobytes(), done.tobytes(), canon(infos), canon(env.reset_infos)))
    return out


def warm(task: str, n: int = 4, seed: int = 3, steps: int = 13) -> tuple[TruckVecEnv, np.random.Generator]:
    env = TruckVecEnv(task, num_envs=n, seed=seed, **OPTS[task])
    env.reset()
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        env.step(rng.uniform(-1, 1, (n, 7)))
    return env, rng


@pytest.mark.parametrize("task", ["ssc", "dlc"])
def test_snapshot_mid_episode_then_replay_is_bit_for_bit(task: str) -> None:
    env, rng = warm(task)
    state = env.get_state()
    assert state.startswith(MAGIC)
    actions = rng.uniform(-1, 1, (50, 4, 7)).astype(np.float32)
    first = record(env, actions)
    if task == "ssc":
        assert sum(np.frombuffer(s[2], bool).sum() for s in first) >= 4, "the replay crosses episode ends"
    env.set_state(state)
    assert record(env, actions) == first, "the same env, restored, replays differently"
    other = TruckVecEnv(task, num_envs=4, seed=12345, **OPTS[task])  # different seed, never reset
    other.set_state(state)
    assert record(other, actions) == first, "another env, restored, replays differently"
    assert other.get_state() == env.get_state()


def test_staged_actions_pending_seeds_and_the_first_reset_are_part_of_the_state() -> None:
    env, rng = warm("ssc")
    a = rng.uniform(-1, 1, (4, 7))
    env.step_async(a)
    staged = env.get_state()
    ref = env.step_wait()
    other = TruckVecEnv("ssc", num_envs=4, seed=0, **OPTS["ssc"])
    other.set_state(staged)
    got = other.step_wait()  # no step_async: the staged actions came with the state
    assert pickle.dumps(got) == pickle.dumps(ref)
    # seeds pending from seed(): the next reset uses them, here and after a restore
    env.seed(42)
    pending = env.get_state()
    obs = env.reset()
    infos = pickle.dumps(env.reset_infos)
    other.set_state(pending)
    assert other.reset().tobytes() == obs.tobytes() and pickle.dumps(other.reset_infos) == infos
    # a state from before the first reset: reset() is due again
    fresh = TruckVecEnv("ssc", num_envs=4, seed=7, **OPTS["ssc"])
    before = fresh.get_state()
    first_obs = fresh.reset()
    other.set_state(before)
    with pytest.raises(RuntimeError, match="reset"):
        other.step(np.zeros((4, 7)))
    assert other.reset().tobytes() == first_obs.tobytes()


def _corrupt_header(state: bytes, change: Any) -> bytes:
    """``state`` with its JSON header replaced by ``change(header)``."""
    payload = state[len(MAGIC) + 1:]
    (size,) = struct.unpack_from("<I", payload)
    header = json.loads(payload[4:4 + size])
    new = json.dumps(change(header)).encode()
    return state[: len(MAGIC) + 1] + struct.pack("<I", len(new)) + new + payload[4 + size:]


def _with_nan_action(state: bytes) -> bytes:
    payload = bytearray(state[len(MAGIC) + 1:])
    (size,) = struct.unpack_from("<I", payload)
    struct.pack_into("<d", payload, 4 + size + 8 * 9, float("nan"))  # env 1, action 2
    return state[: len(MAGIC) + 1] + bytes(payload)


def test_a_bad_state_is_refused_clearly_and_changes_nothing() -> None:
    env, rng = warm("ssc")
    good = env.get_state()
    actions = rng.uniform(-1, 1, (20, 4, 7))
    twin = TruckVecEnv("ssc", num_envs=4, seed=0, **OPTS["ssc"])
    twin.set_state(good)
    expected = record(twin, actions)

    other_options = TruckVecEnv("ssc", num_envs=4, seed=0, ssc_duration_s=3.0).get_state()
    three = TruckVecEnv("ssc", num_envs=3, seed=0, **OPTS["ssc"]).get_state()
    vector = TruckVectorEnv(4, "ssc", **OPTS["ssc"]).get_state()
    cases: list[tuple[Any, type[Exception], str]] = [
        (b"", ValueError, "not a TruckVecEnv state"),
        (vector, ValueError, "not a TruckVecEnv state"),
        (MAGIC + b"\x05" + good[len(MAGIC) + 1:], ValueError, "state flags = 5 is invalid"),
        (MAGIC + b"\x00\x01", ValueError, "truncated (no header)"),
        (good[: len(MAGIC) + 40], ValueError, "truncated"),
        (good[:-1], ValueError, "truncated"),
        (good + b"\x00", ValueError, "unexpected bytes"),
        (three, ValueError, "state env count = 3 is invalid: this TruckVecEnv has 4 envs"),
        (other_options, ValueError, "fingerprint"),
        (_corrupt_header(good, lambda h: [h]), ValueError, "header is invalid: it must have the keys"),
        (_corrupt_header(good, lambda h: {**h, "extra": 1}), ValueError, "header is invalid: it must have the keys"),
        (_corrupt_header(good, lambda h: {**h, "seeds": [None, -1, None, None]}), ValueError, "seeds[1] = -1 is invalid"),
        (_corrupt_header(good, lambda h: {**h, "reset_infos": h["reset_infos"][:3]}), ValueError, "reset_infos is invalid"),
        (good[: len(MAGIC) + 1] + struct.pack("<I", 3) + b"{x}" + good[len(MAGIC) + 5:], ValueError, "not JSON"),
        (_with_nan_action(good), ValueError, "staged action[1, 2] = nan is invalid"),
        ("state", TypeError, "must be bytes"),
        (None, TypeError, "must be bytes"),
    ]
    for state, exc, needle in cases:
        infos = pickle.dumps(env.reset_infos)
        with pytest.raises(exc) as e:
            env.set_state(state)
        assert needle in str(e.value), (needle, str(e.value))
        assert env.get_state() == good, f"a refused state ({needle}) changed the env"
        assert pickle.dumps(env.reset_infos) == infos
    assert record(env, actions) == expected, "after the refusals the env steps as before"


def test_pickling_keeps_the_exact_state() -> None:
    env = TruckVecEnv("ssc", 4, seed=1)
    env.reset()
    rng = np.random.default_rng(0)
    for _ in range(20):
        env.step(rng.uniform(-1, 1, (4, 7)))
    copy = pickle.loads(pickle.dumps(env))
    actions = rng.uniform(-1, 1, (80, 4, 7))
    a = [b"".join(np.asarray(x).tobytes() for x in env.step(u)[:3]) for u in actions]
    b = [b"".join(np.asarray(x).tobytes() for x in copy.step(u)[:3]) for u in actions]
    assert a == b


def test_every_stateful_call_takes_the_env_lock() -> None:
    # while another thread holds the env (simulated by holding its lock), every call that reads
    # or changes state is refused before it touches anything
    env = TruckVecEnv("dlc", 2, seed=0)
    env.reset()
    before = env.get_state()
    calls = {
        "step": lambda: env.step(np.zeros((2, 7))),
        "step_async": lambda: env.step_async(np.zeros((2, 7))),
        "step_wait": env.step_wait,
        "reset": env.reset,
        "env_method reset": lambda: env.env_method("reset"),
        "seed": lambda: env.seed(5),
        "set_options": lambda: env.set_options({}),
        "get_state": env.get_state,
        "set_state": lambda: env.set_state(before),
    }
    lock = env._runner.lock
    assert lock.acquire(blocking=False)
    try:
        for name, call in calls.items():
            try:
                call()
            except RuntimeError as e:
                assert "another thread is inside a call on the same env" in str(e), (name, e)
            else:
                pytest.fail(f"{name} was not refused while another thread held the env")
    finally:
        lock.release()
    assert env.get_state() == before


def test_a_refused_env_method_reset_resets_no_env() -> None:
    env = TruckVecEnv("dlc", 2, seed=0)
    env.reset()
    before = env.get_state()
    with pytest.raises(ValueError, match=r"indices = \[7\] are invalid"):
        env.env_method("reset", indices=[0, 7])
    with pytest.raises(ValueError, match="seed = -1 is invalid"):
        env.env_method("reset", seed=-1)
    assert env.get_state() == before
    # and a valid one resets only those envs, with the seed
    (obs0, info0), = env.env_method("reset", seed=3, indices=[1])
    assert info0["termination_reason"] == "" and obs0.shape == (truck_env._core.OBS_DIM,)
