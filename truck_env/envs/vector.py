"""``TruckVectorEnv``: N tractor-semitrailer envs stepped natively in one Rust call."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from truck_env.envs.options import resolve
from truck_env.envs.runner import (
    ACTION_DIM,
    OBS_DIM,
    REASONS,
    STAT_NAMES,
    BatchRunner,
    check_actions,
    check_reset_options,
    exclusive,
    pack_state,
    random_state,
    restore_random_state,
    unpack_state,
)
from truck_env.render import TopDownRenderer

_STATE_MAGIC = b"truck_env.TruckVectorEnv state/1\n"
#: Most envs one vector env may hold (the core's limit).
MAX_NUM_ENVS = 2**20


def single_spaces() -> tuple[spaces.Box, spaces.Box]:
    """(observation space, action space) of one env."""
    obs = spaces.Box(-100.0, 100.0, shape=(OBS_DIM,), dtype=np.float32)
    act = spaces.Box(-1.0, 1.0, shape=(ACTION_DIM,), dtype=np.float32)
    return obs, act


class TruckVectorEnv(VectorEnv):
    """A natively batched :class:`truck_env.TruckEnv`: one Rust call steps all ``num_envs``
    envs (in parallel, the GIL released) into numpy buffers allocated once.

    Observations, actions, rewards and episode ends are exactly those of ``TruckEnv`` (see its
    docstring); env ``i`` behaves bit for bit like ``TruckEnv`` reset with ``seed + i``.

    Autoreset: ``metadata["autoreset_mode"] = AutoresetMode.NEXT_STEP`` (Gymnasium's default): the
    step after an env terminates or truncates resets it, returns its first observation, reward 0
    and ``terminated = truncated = False``, and ignores that step's action.

    Infos (Gymnasium's vector convention: arrays plus ``_key`` masks): ``ltr_tractor``,
    ``ltr_trailer``, ``hitch_force_n`` (N, 3: x, y, z), and for envs that ended this step
    ``termination_reason`` (str) and ``episode_stats`` (dict of arrays, ``STAT_NAMES``).

    State: ``get_state()`` returns the exact state of all envs as bytes; ``set_state(state)``
    restores it into this or any vector env built with the same options and ``num_envs``, after
    which stepping continues bit for bit as the original did (see ``TruckEnv``, "State").

    Threads: one env object is used from one thread at a time. ``step`` releases the GIL while
    the Rust batch runs; a ``step``, ``reset``, ``get_state`` or ``set_state`` made on the same
    env meanwhile raises ``RuntimeError`` ("... called while another thread is inside a call on
    the same env") before touching anything, so the running call keeps its own actions and
    results. Use one env per thread (two envs in two threads are fine: each gives exactly its
    serial results), or serialise the calls with a lock of your own.

    Args:
        num_envs: number of envs (1 to 2**20).
        task: ``"dlc"`` or ``"ssc"``.
        render_mode: ``None`` or ``"rgb_array"`` (frames of every env).
        max_episode_steps: truncation limit (set by ``gymnasium.make_vec`` from the registration).
        **options: task options, see ``truck_env.envs.options.OPTIONS``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        task: str = "dlc",
        render_mode: str | None = None,
        max_episode_steps: int | None = None,
        **options: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or not 1 <= num_envs <= MAX_NUM_ENVS:
            raise ValueError(f"num_envs = {num_envs!r} is invalid: it must be an integer in [1, {MAX_NUM_ENVS}]")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode = {render_mode!r} is invalid: it must be None or 'rgb_array'")
        self.num_envs = num_envs
        self.render_mode = render_mode
        self._max_episode_steps = max_episode_steps
        self._runner = BatchRunner(resolve(task, options), num_envs, max_episode_steps)
        self.single_observation_space, self.single_action_space = single_spaces()
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self._runner.batch.agent_dt_s))
        self._seeded = False
        self._renderer: TopDownRenderer | None = None

    @property
    def task_options(self) -> dict[str, Any]:
        """The resolved task options (defaults filled in)."""
        return dict(self._runner.spec.values)

    @exclusive
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every env; with ``seed``, env ``i`` is reseeded with ``seed + i``."""
        check_reset_options(options)
        if seed is None and not self._seeded:
            seed = int(np.random.SeedSequence().generate_state(1, np.uint64)[0] >> np.uint64(1))
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed <= 2**64 - self.num_envs:
                # env i is seeded with seed + i, a u64 in the core
                raise ValueError(f"seed = {seed!r} is invalid: it must be an integer in [0, 2**64 - num_envs]")
            seeds: list[int | None] = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = [None] * self.num_envs
        self._runner.reset(seeds)
        self._seeded = self._seeded or seed is not None
        return self._runner.obs.copy(), self._infos(np.zeros(self.num_envs, bool))

    @exclusive
    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every env in one Rust call (the GIL released). A call made while another thread
        is inside this env raises ``RuntimeError`` and changes nothing (class docs, "Threads")."""
        r = self._runner
        check_actions(actions, self.num_envs, r.actions, single=False)
        r.step("next_step")
        ended = (r.terminated | r.truncated).astype(bool)
        return (
            r.obs.copy(),
            r.reward.copy(),
            r.terminated.astype(bool),
            r.truncated.astype(bool),
            self._infos(ended),
        )

    @exclusive
    def get_state(self) -> bytes:
        """The exact state of every env as bytes."""
        return pack_state(_STATE_MAGIC, int(self._seeded), self._runner.batch.get_state())

    @exclusive
    def set_state(self, state: bytes) -> None:
        """Restore a state of :meth:`get_state` (from a vector env with the same options and
        ``num_envs``). Raises ``TypeError`` if ``state`` is not bytes and ``ValueError`` if it is
        not such a state; then no env has changed."""
        flags, core = unpack_state(state, _STATE_MAGIC, 1, "TruckVectorEnv")
        r = self._runner
        r.batch.set_state(core)
        self._seeded = bool(flags)
        r.batch.observe(r.obs)

    def __getstate__(self) -> dict[str, Any]:
        """Pickle the configuration, the exact state (:meth:`get_state`) and the gymnasium-side
        generators (``np_random``, the spaces'): the unpickled env continues bit for bit."""
        return {
            "num_envs": self.num_envs,
            "task": self._runner.spec.kind,
            "options": self.task_options,
            "render_mode": self.render_mode,
            "max_episode_steps": self._max_episode_steps,
            "spec": getattr(self, "spec", None),
            "state": self.get_state(),
            "random": random_state(self),
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["num_envs"], state["task"], state["render_mode"], state["max_episode_steps"],
                      **state["options"])
        self.spec = state["spec"]
        self.set_state(state["state"])
        restore_random_state(self, state["random"])

    def _infos(self, ended: np.ndarray) -> dict[str, Any]:
        r = self._runner
        o = r.obs
        everyone = np.ones(self.num_envs, bool)
        infos: dict[str, Any] = {
            "ltr_tractor": o[:, 11].astype(np.float64),
            "_ltr_tractor": everyone,
            "ltr_trailer": o[:, 12].astype(np.float64),
            "_ltr_trailer": everyone,
            "hitch_force_n": o[:, 4:7].astype(np.float64) * 1.0e5,
            "_hitch_force_n": everyone,
        }
        if ended.any():
            infos["termination_reason"] = np.where(ended, _REASON_NAMES[r.reason], "")
            infos["_termination_reason"] = ended.copy()
            infos["episode_stats"] = {n: r.stats[:, j].copy() for j, n in enumerate(STAT_NAMES)}
            infos["_episode_stats"] = ended.copy()
        return infos

    def render(self) -> tuple[np.ndarray, ...] | None:
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = make_renderer(self._runner)
        return tuple(self._renderer.render(*self._runner.batch.poses(i)) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        self._renderer = None


#: reason names indexed by the core's reason codes (an object array: ``np.where`` keeps str items)
_REASON_NAMES = np.array(REASONS, dtype=object)


def make_renderer(runner: BatchRunner) -> TopDownRenderer:
    """A renderer showing the DLC's cones and centreline (nothing static for the SSC)."""
    rend = TopDownRenderer()
    if runner.spec.kind == "dlc":
        track = runner.batch.track
        xs = np.linspace(-40.0, track.length_m + 40.0, 600)
        centre = np.column_stack([xs, [track.centreline(float(x))[0] for x in xs]])
        rend.set_track(np.asarray(track.cones(3.0)), centre)
    else:
        rend.set_track(None, None)
    return rend

