"""``TruckEnv``: one tractor-semitrailer doing the paper's manoeuvres, for rollover mitigation."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from truck_env.envs.options import resolve
from truck_env.envs.runner import (
    BatchRunner,
    check_actions,
    check_open,
    check_render_mode,
    check_reset_options,
    check_seed,
    exclusive,
    make_renderer,
    pack_state,
    random_state,
    restore_random_state,
    single_spaces,
    unpack_state,
)

_STATE_MAGIC = b"truck_env.TruckEnv state/1\n"


class TruckEnv(gym.Env):
    """
    ## Description

    The 12-DOF tractor-semitrailer of Zubir et al. (Table 1 of the paper, Dugoff tires, the
    fifth wheel as a virtual Dugoff tire, Heun at 0.01 s) drives one of the paper's manoeuvres
    while a controller tries to keep the load-transfer ratio (LTR) down. Two tasks:

    - ``truck_env/DoubleLaneChange-v0`` (``task="dlc"``): a heavy-vehicle double lane change
      (ISO 3888-2 lane widths and offset for a 2.55 m wide vehicle, sections 30, 60, 30, 60,
      30 m), driven by a pure-pursuit driver model (0.7 s preview) at a constant target speed.
      Driven alone, the truck completes it from 60 to 90 km/h; at 90 km/h its trailer LTR peaks
      near 0.9.
    - ``truck_env/StepSteer-v0`` (``task="ssc"``): a steering-wheel step of 30-45 deg (left or
      right) at 1 s, ramped over 0.2 s, held for 8 s (ISO 14792 style).

    By default the built-in driver steers and the agent adds a steering correction and
    per-wheel braking (an ADAS-style mitigation controller); ``full_steering=True`` gives the
    agent the whole steering.

    ## Action Space

    ``Box(-1, 1, (7,), float32)``; values outside [-1, 1] are clipped.

    | Index | Action | Scaling |
    |---|---|---|
    | 0 | steering-wheel correction target | x ``max_correction_deg`` (90), rate-limited to ``max_steer_rate_degps`` (400 deg/s) |
    | 1-6 | brake FL, FR, RL, RR, TL, TR | ``max(a, 0)`` x ``max_brake_torque_nm`` (20 kN m): 0 or less = no brake |

    The agent acts every ``frame_skip`` (5) physics steps: at 20 Hz.

    ## Observation Space

    ``Box(-100, 100, (19,), float32)``: each value divided by its scale (then clipped to +-100).

    | Index | Observation | Unit | Scale |
    |---|---|---|---|
    | 0 | tractor lateral acceleration (body frame, dv/dt + u r) | m/s^2 | 9.81 |
    | 1 | trailer lateral acceleration | m/s^2 | 9.81 |
    | 2 | tractor yaw rate | rad/s | 0.5 |
    | 3 | trailer yaw rate | rad/s | 0.5 |
    | 4 | hitch force on the trailer, longitudinal (tractor axes) | N | 1e5 |
    | 5 | hitch force on the trailer, lateral (tractor axes) | N | 1e5 |
    | 6 | hitch vertical force (kingpin load) | N | 1e5 |
    | 7 | articulation angle psi1 - psi2 | rad | 0.5 |
    | 8 | articulation rate | rad/s | 0.5 |
    | 9 | tractor speed | m/s | 30 |
    | 10 | driver model's steering-wheel angle (0 with ``full_steering``) | rad | 10 |
    | 11 | LTR of the tractor | - | 1 |
    | 12 | LTR of the trailer | - | 1 |
    | 13 | lateral error of the tractor CG from the DLC centreline (0 in the SSC) | m | 5 |
    | 14 | heading error from the centreline (0 in the SSC) | rad | 0.5 |
    | 15-17 | centreline curvature 10, 20, 30 m ahead (0 in the SSC) | 1/m | 0.01 |
    | 18 | applied steering correction | rad | 10 |

    Angles and lateral quantities are positive to the left (ISO 8855).

    ## Rewards

    Per agent step: ``r = -(w_ltr LTR^2 + w_cone n + w_speed s^2 + w_track (e_y / 1 m)^2 +
    w_steer (c / c_max)^2 + w_brake b)``, with LTR the larger |LTR| of the two units over the
    step, n the cones struck in the step (DLC, each cone once), s the fraction of the initial
    speed lost, e_y the lateral path error (DLC), c the steering correction and b the mean brake
    command (0-1). Defaults ``reward_ltr=1.0``, ``reward_cone=1.0``, ``reward_speed=0.5``,
    ``reward_tracking=0.1``, ``reward_steer=0.05``, ``reward_brake=0.05``.
    A termination adds ``-terminal_penalty`` (100).

    ## Starting State

    Straight running at the episode's speed (drawn from ``speed_kmh``), kingpin seated, wheels
    rolling freely; for the DLC the tractor CG starts 30 m before the first cones. Road friction,
    trailer mass and CG height (and the SSC amplitude) are drawn per episode from their ranges.

    ## Episode End

    Termination, with ``info["termination_reason"]``: ``"rollover"`` (|LTR| >= 1 on either
    unit), ``"jackknife"`` (|articulation| > ``jackknife_deg``, 45), ``"left_corridor"`` (DLC: a
    body corner more than ``corridor_margin_m``, 3 m, beyond a lane edge), ``"numerical_failure"``
    (the core's guard: a non-finite or unphysical state; the observation stays finite).
    Truncation (``"manoeuvre_complete"``): the DLC ends 10 m after the last cones; the SSC after
    ``ssc_duration_s``; and at the registration's ``max_episode_steps``.

    ## Arguments

    ``gymnasium.make("truck_env/DoubleLaneChange-v0", speed_kmh=(50, 100), mu=(0.5, 1.0),
    trailer_mass_kg=(15000, 30000), trailer_cg_height_m=(1.5, 2.3), render_mode="rgb_array")``.
    Every option, with its default: ``truck_env.envs.options.OPTIONS``. Unknown options raise
    ``ValueError`` listing the valid ones.

    ``info`` (every step): ``ltr_tractor``, ``ltr_trailer``, ``hitch_fx_n``, ``hitch_fy_n``,
    ``hitch_fz_n``, ``termination_reason`` (``""`` while running), ``scenario`` (the drawn
    speed, friction, trailer mass, CG height, steer amplitude); at the end also
    ``episode_stats`` (return, length, peak LTRs, peak accelerations and yaw rates, cone
    strikes, corridor excursion, speed lost, brake energy, path error, ...).

    ## Vectorized environment

    ``gymnasium.make_vec(id, num_envs=N)`` returns :class:`truck_env.TruckVectorEnv`, which
    steps all envs in one Rust call; ``truck_env.sb3.TruckVecEnv`` is the same batch as a
    stable-baselines3 ``VecEnv``.

    ## State

    ``get_state()`` returns the env's exact state as bytes (vehicle, driver, RNG, steering
    correction, statistics, struck cones, episode flags); ``set_state(state)`` restores it into
    this or any env built with the same options, after which ``step`` and ``reset`` (without a
    seed) continue bit for bit as the original did. A state of another configuration, or
    bytes that are not a state, raise ``ValueError`` and change nothing.

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, task: str = "dlc", render_mode: str | None = None, **options: Any) -> None:
        check_render_mode(render_mode)
        self.render_mode = render_mode
        self._runner = BatchRunner(resolve(task, options), 1)
        self.observation_space, self.action_space = single_spaces()
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self._runner.batch.agent_dt_s))
        self._renderer: Any = None
        self._closed = False
        self._needs_reset = True
        # the first reset draws the core's seed (from np_random unless a seed is given)
        self._started = False

    @property
    def task_options(self) -> dict[str, Any]:
        """The resolved task options (defaults filled in)."""
        return dict(self._runner.spec.values)

    @exclusive
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        check_open(self)
        check_reset_options(options)
        # numpy integers are accepted (and passed on as int): checked before any state changes
        seed = None if seed is None else check_seed(seed)
        first = not self._started
        self._started = True
        super().reset(seed=seed)
        if seed is not None:
            core_seed: int | None = int(seed)
        elif first:
            core_seed = int(self.np_random.integers(0, 2**63 - 1))
        else:
            core_seed = None
        self._runner.reset([core_seed])
        self._needs_reset = False
        return self._runner.obs[0].copy(), self._runner.info(0)

    @exclusive
    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        check_open(self)
        r = self._runner
        if self._needs_reset:
            raise RuntimeError("call reset() before step(), and again after an episode ends")
        check_actions(action, 1, r.actions, single=True)
        # next_step: an ended episode waits for reset(), which draws the next scenario once,
        # exactly as the vector env's autoreset does
        r.step("next_step")
        terminated, truncated = bool(r.terminated[0]), bool(r.truncated[0])
        self._needs_reset = terminated or truncated
        return r.obs[0].copy(), float(r.reward[0]), terminated, truncated, r.info(0)

    @exclusive
    def get_state(self) -> bytes:
        """The env's exact state as bytes (see the class docs, "State")."""
        flags = int(self._needs_reset) | int(self._started) << 1
        return pack_state(_STATE_MAGIC, flags, self._runner.batch.get_state(0))

    @exclusive
    def set_state(self, state: bytes) -> None:
        """Restore a state of :meth:`get_state` (from an env with the same options). Raises
        ``TypeError`` if ``state`` is not bytes and ``ValueError`` if it is not such a state;
        then the env is unchanged."""
        flags, core = unpack_state(state, _STATE_MAGIC, 3, "TruckEnv")
        r = self._runner
        r.batch.set_state(core, 0)
        self._needs_reset = bool(flags & 1)
        self._started = bool(flags & 2)
        r.refresh()

    def render(self) -> np.ndarray | None:
        check_open(self)
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = make_renderer(self._runner)
        return self._renderer.render(*self._runner.batch.poses(0))

    def close(self) -> None:
        """Release the renderer; afterwards ``reset``, ``step`` and ``render`` raise
        ``RuntimeError`` (``close`` itself may be called again)."""
        self._renderer = None
        self._closed = True
        super().close()

    def __getstate__(self) -> dict[str, Any]:
        """Pickle the configuration (task, resolved options, render mode, spec) and the exact
        state (:meth:`get_state`) with the gymnasium-side generators (``np_random``, the spaces'): the
        unpickled env continues bit for bit where this one was."""
        return {
            "task": self._runner.spec.kind,
            "options": self.task_options,
            "render_mode": self.render_mode,
            "spec": self.spec,
            "state": self.get_state(),
            "random": random_state(self),
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["task"], render_mode=state["render_mode"], **state["options"])
        self.spec = state["spec"]
        if "state" in state:
            self.set_state(state["state"])
        restore_random_state(self, state.get("random", {}))
