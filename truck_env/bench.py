"""``truck-env bench``: throughput of the core, the environments and their peers, in one run.

Everything is measured in the same process, one after the other, so that figures taken on a
shared, noisy machine can still be compared as ratios. Two units:

- **vehicle-steps/s**: physics steps of one vehicle of 0.01 s of simulated time each (the raw
  core ``Batch``, the commonroad-vehicle-models peers, and the envs converted with
  ``frame_skip``);
- **env-steps/s**: agent steps. One ``TruckEnv`` step is ``frame_skip`` = 5 physics steps
  (20 Hz control), so an env's physics throughput is 5 x its env-steps/s (nominal: the step that
  autoresets an env and the last step of an episode do fewer). One ``highway-fast-v0`` step is one
  policy step of 1 s (5 simulation steps of 20 vehicles).

Timing: every measurement warms up, then runs time-boxed repeats (each at least ``budget_s``),
and keeps the best repeat (all repeats are in the JSON). Actions and inputs are prepared before
timing. The instruction count per vehicle-step (callgrind on ``examples/hot_loop``) does not
depend on machine load; it is the figure to track for regressions.

Entry points: :func:`run_benchmarks` (returns the result dict written as JSON),
:func:`format_table`, :func:`write_report` and :func:`main_cli` (the ``bench`` subcommand).
"""

from __future__ import annotations

import datetime as _dt
import importlib
import json
import math
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

SCHEMA = 1
#: Physics steps (0.01 s) per agent step of the truck envs (``frame_skip`` default).
FRAME_SKIP = 5
#: Gymnasium id of the truck env benchmarked (the default task).
ENV_ID = "truck_env/DoubleLaneChange-v0"
#: Core batch sizes x thread counts (the issue's grid) and the extra 2-thread sizes that give
#: every vector-env size a same-N core figure to compare with.
CORE_SIZES = (1, 64, 1024, 8192)
CORE_THREADS = (1, 2)
CORE_EXTRA_SIZES = (16, 256, 4096)
VECTOR_SIZES = (1, 16, 256, 1024, 4096)
SYNC_SIZE = 16
#: The vector-env size also measured with random actions (an untrained policy).
RANDOM_SIZE = 1024
#: What ``--quick`` leaves out (documented in the report and in ``--help``): nothing; it only runs
#: fewer and shorter repeats (and a shorter native hot_loop run).
QUICK_SKIPS: tuple[str, ...] = ()
#: Full and quick measurement budgets: (seconds per repeat, repeats, warm-up seconds).
FULL_BUDGET = (0.6, 5, 0.2)
QUICK_BUDGET = (0.3, 2, 0.05)
#: The speed every vehicle drives at [m/s] (90 km/h: one integrator sub-step).
SPEED_MPS = 25.0
#: Steps of the two callgrind runs (the per-step figure is their difference quotient).
CALLGRIND_STEPS = (2000, 20000)
#: Agent steps of the two task_loop callgrind runs (several episodes each).
CALLGRIND_TASK_STEPS = (400, 2400)
HOT_LOOP_NATIVE_STEPS = 200_000
#: Env steps run before timing the truck envs: all N episodes start together at reset, and
#: their different lengths (60-90 km/h) spread the ends out within the first episode, so the
#: timed steps see episode ends and autoresets at the rate of training (most steps at large N).
PREROLL_STEPS = 300

#: Targets of issue 6 (floors).
TARGET_CORE_PER_CORE = 3.0e6
TARGET_VECTOR_VS_CORE = 0.5
TARGET_VECTOR_VS_HIGHWAY = 100.0

Step = Callable[[], Any]


@dataclass
class Bench:
    """One figure being measured: its row fields, one timed repeat (returns units/s), and an
    optional check (after timing) and close."""

    meta: dict[str, Any]
    repeat: Callable[[], float]
    check: Callable[[], None] | None
    close: Callable[[], Any] | None


# --------------------------------------------------------------------------------------------
# timing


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


# --------------------------------------------------------------------------------------------
# the measured things: each returns (step function, units per call, closer)


def _core_batch(n: int, threads: int) -> tuple[Step, Callable[[], None]]:
    from truck_env import _core

    batch = _core.Batch([_core.Params("paper")], n, SPEED_MPS, threads)
    inputs = np.zeros((n, len(_core.INPUT_NAMES)), np.float64)
    # a seeded, constant steering-wheel angle per vehicle (steady turns up to ~0.2 g), so the
    # tires do not all sit at zero slip; target speed 90 km/h
    inputs[:, 0] = np.random.default_rng(6).uniform(-0.2, 0.2, n)
    inputs[:, 7] = SPEED_MPS
    out = np.zeros((n, len(_core.OUTPUT_NAMES)), np.float64)
    status = np.zeros(n, np.int8)

    def step() -> None:
        batch.step(inputs, out, status)

    def check() -> None:
        if status.any():
            raise RuntimeError(f"core batch N={n}: {int(np.count_nonzero(status))} vehicles failed during the benchmark")

    return step, check


def _vector_env(n: int) -> tuple[Any, Step]:
    import gymnasium as gym

    import truck_env  # noqa: F401  (registers the ids)

    env = gym.make_vec(ENV_ID, num_envs=n)
    env.reset(seed=0)
    actions = np.zeros((n, 7), np.float32)
    return env, lambda: env.step(actions)


def _vector_env_random(n: int) -> tuple[Any, Step]:
    """The vector env driven by an untrained policy: actions uniform in [-1, 1] (seeded, a
    cycle of 64 prepared batches). It brakes hard half the time, so trucks crawl and stop,
    where the integrator's sub-step rule asks many sub-steps (the stiff wheel-spin mode)."""
    import gymnasium as gym

    import truck_env  # noqa: F401

    env = gym.make_vec(ENV_ID, num_envs=n)
    env.reset(seed=0)
    cycle = np.random.default_rng(11).uniform(-1.0, 1.0, (64, n, 7)).astype(np.float32)
    k = [0]

    def step() -> None:
        env.step(cycle[k[0] % 64])
        k[0] += 1

    return env, step


def _task_batch(env: Any) -> Step | None:
    """The Rust call the native vector env makes (``TaskBatch.step``), without the Python layer."""
    runner = getattr(getattr(env, "unwrapped", env), "_runner", None)
    if runner is None or not hasattr(runner, "step"):
        return None
    runner.actions[...] = 0.0
    return lambda: runner.step("next_step")


def _single_env() -> tuple[Any, Step]:
    import gymnasium as gym

    import truck_env  # noqa: F401

    env = gym.make(ENV_ID)
    env.reset(seed=0)
    action = np.zeros(7, np.float32)

    def step() -> None:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()

    return env, step


def _sync_vector_env(n: int) -> tuple[Any, Step]:
    import gymnasium as gym

    import truck_env  # noqa: F401

    env = gym.vector.SyncVectorEnv([lambda: gym.make(ENV_ID) for _ in range(n)])
    env.reset(seed=0)
    actions = np.zeros((n, 7), np.float32)
    return env, lambda: env.step(actions)


def _import_peer(module: str) -> Any:
    """Import a peer package (raises ImportError when it is not installed)."""
    return importlib.import_module(module)


def _highway_env() -> tuple[Any, Step]:
    import gymnasium as gym

    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # highway-env imports pygame
    _import_peer("highway_env")  # registers highway-fast-v0
    env = gym.make("highway-fast-v0")  # default config
    env.reset(seed=0)
    idle = 1  # DiscreteMetaAction: 0 LANE_LEFT, 1 IDLE, 2 LANE_RIGHT, 3 FASTER, 4 SLOWER

    def step() -> None:
        _, _, terminated, truncated, _ = env.step(idle)
        if terminated or truncated:
            env.reset()

    return env, step


def heun(f: Callable[[list[float], list[float], Any], list[float]], x: list[float], u: list[float], p: Any, h: float) -> list[float]:
    """One Heun step (explicit trapezoidal), the core's integrator, in plain Python."""
    k1 = f(x, u, p)
    xp = [a + h * b for a, b in zip(x, k1)]
    k2 = f(xp, u, p)
    return [a + 0.5 * h * (b + c) for a, b, c in zip(x, k1, k2)]


#: Heun sub-steps per 0.01 s vehicle-step of the commonroad models: ST is stable at 0.01 s;
#: MB's stiff tire/suspension modes make one 0.01 s Heun step diverge within 0.3 s of straight
#: running, two of 0.005 s are stable (and agree with ten of 0.001 s to 1e-2 m after 10 s).
COMMONROAD_SUBSTEPS = {"st": 1, "mb": 2}


def _commonroad(model: str) -> tuple[Step, Callable[[], None]]:
    """commonroad-vehicle-models' single-track (``st``) or multi-body (``mb``) model of vehicle 2
    (BMW 320i, ``parameters_vehicle2``) at 90 km/h in a 0.5 Hz sine steer, stepped with Heun."""
    _import_peer("vehiclemodels")
    params = _import_peer("vehiclemodels.parameters_vehicle2").parameters_vehicle2()
    if model == "st":
        f = _import_peer("vehiclemodels.vehicle_dynamics_st").vehicle_dynamics_st
        x0 = [0.0, 0.0, 0.0, SPEED_MPS, 0.0, 0.0, 0.0]
    else:
        f = _import_peer("vehiclemodels.vehicle_dynamics_mb").vehicle_dynamics_mb
        x0 = _import_peer("vehiclemodels.init_mb").init_mb([0.0, 0.0, 0.0, SPEED_MPS, 0.0, 0.0, 0.0], params)
    sub = COMMONROAD_SUBSTEPS[model]
    h = 0.01 / sub
    # steering-rate input of a 0.05 rad (~3 deg road wheel) 0.5 Hz sine, prepared before timing
    rates = [0.05 * math.pi * math.cos(math.pi * k * 0.01) for k in range(200)]
    state = {"x": list(x0), "k": 0}

    def step() -> None:
        x = state["x"]
        k = state["k"]
        u = [rates[k % 200], 0.0]
        for _ in range(sub):
            x = heun(f, x, u, params, h)
        state["x"] = x
        # restart every 20 s of simulated time (the states stay in a physical range)
        state["k"] = k + 1
        if state["k"] >= 2000:
            state["x"], state["k"] = list(x0), 0

    def check() -> None:
        if not all(math.isfinite(v) for v in state["x"]):
            raise RuntimeError(f"commonroad {model.upper()} diverged during the benchmark")

    return step, check


# --------------------------------------------------------------------------------------------
# callgrind and the native hot loop


def repo_root() -> Path:
    return Path(__file__).resolve().parent.parent


def example_binary(name: str) -> Path:
    """A built release example of rust-core (``cargo build --release --example NAME``)."""
    target = Path(os.environ.get("CARGO_TARGET_DIR", repo_root() / "target"))
    if not target.is_absolute():
        target = repo_root() / target
    return target / "release" / "examples" / name


def hot_loop_binary() -> Path:
    return example_binary("hot_loop")


def _stale(binary: Path) -> bool:
    src = repo_root() / "rust-core" / "src"
    if not src.is_dir():
        return False
    newest = max((p.stat().st_mtime for p in src.rglob("*.rs")), default=0.0)
    return newest > binary.stat().st_mtime


def callgrind_ir(binary: Path, steps: int) -> int:
    """Total instructions (Ir) of ``binary steps`` under callgrind."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        subprocess.run(
            ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", str(binary), str(steps)],
            check=True, capture_output=True, timeout=600,
        )
        for line in out.read_text().splitlines():
            if line.startswith(("summary:", "totals:")):
                return int(line.split()[1])
    raise RuntimeError(f"no instruction total in the callgrind output of {binary}")


def run_callgrind(binary: Path | None = None, steps: tuple[int, int] = CALLGRIND_STEPS) -> dict[str, Any]:
    """Instructions per step of ``binary`` (``hot_loop``: vehicle-steps; ``task_loop``: agent
    steps): (Ir(N2) - Ir(N1)) / (N2 - N1), which cancels the startup."""
    binary = binary or hot_loop_binary()
    n1, n2 = steps
    ir1, ir2 = callgrind_ir(binary, n1), callgrind_ir(binary, n2)
    per_step = (ir2 - ir1) / (n2 - n1)
    version = subprocess.run(["valgrind", "--version"], check=False, capture_output=True, text=True).stdout.strip()
    return {
        "instructions_per_step": per_step,
        "steps": [n1, n2],
        "total_instructions": [ir1, ir2],
        "startup_instructions": ir1 - per_step * n1,
        "binary": str(binary),
        "stale": _stale(binary),
        "valgrind": version,
    }


def callgrind_unavailable(binary: Path | None = None) -> str | None:
    """Why the callgrind figure cannot be measured, or None."""
    binary = binary or hot_loop_binary()
    if shutil.which("valgrind") is None:
        return "valgrind is not installed (apt-get install valgrind)"
    if not binary.is_file():
        return f"{binary} is not built (cargo build --release --example {binary.name}, or make bench-py)"
    return None


def hot_loop_rate(binary: Path, steps: int) -> float:
    """The Rust-only single-vehicle rate [steps/s] from ``hot_loop``'s own timer."""
    r = subprocess.run([str(binary), str(steps)], check=True, capture_output=True, text=True, timeout=300)
    m = re.search(r"([0-9.]+) ns/step", r.stdout)
    if not m:
        raise RuntimeError(f"unexpected hot_loop output: {r.stdout!r}")
    return 1e9 / float(m.group(1))


# --------------------------------------------------------------------------------------------
# the run


def _versions() -> dict[str, str]:
    from importlib import metadata

    out = {"python": platform.python_version()}
    for dist in ("truck_env", "numpy", "gymnasium", "matplotlib", "highway-env", "commonroad-vehicle-models"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    for tool, cmd in (("rustc", ["rustc", "--version"]), ("valgrind", ["valgrind", "--version"])):
        try:
            out[tool] = subprocess.run(cmd, check=False, capture_output=True, text=True, timeout=10).stdout.strip() or "unknown"
        except (OSError, subprocess.SubprocessError):
            out[tool] = "not installed"
    return out


def machine_info() -> dict[str, Any]:
    """CPU model, cores, OS and package versions (without importing torch)."""
    cpu = platform.processor() or "unknown"
    mhz = None
    try:
        text = Path("/proc/cpuinfo").read_text()
        m = re.search(r"^model name\s*:\s*(.+)$", text, re.MULTILINE)
        cpu = m.group(1).strip() if m else cpu
        m = re.search(r"^cpu MHz\s*:\s*([0-9.]+)", text, re.MULTILINE)
        mhz = float(m.group(1)) if m else None
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count() or 1
    commit = None
    try:
        r = subprocess.run(["git", "-C", str(repo_root()), "rev-parse", "--short", "HEAD"], check=False, capture_output=True, text=True, timeout=10)
        commit = r.stdout.strip() or None
        d = subprocess.run(["git", "-C", str(repo_root()), "status", "--porcelain", "--", "rust-core", "rust-py", "truck_env"],
                           check=False, capture_output=True, text=True, timeout=10)
        if commit and d.stdout.strip():
            commit += " + uncommitted changes"
    except (OSError, subprocess.SubprocessError):
        pass
    return {
        "cpu": cpu,
        "cpu_mhz": mhz,
        "logical_cores": os.cpu_count(),
        "usable_cores": usable,
        "os": f"{platform.system()} {platform.release()} {platform.machine()}",
        "versions": _versions(),
        "git_commit": commit,
    }


def _loadavg() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def run_benchmarks(
    quick: bool = False,
    budget_s: float | None = None,
    repeats: int | None = None,
    warmup_s: float | None = None,
    callgrind: bool | None = None,
    log: Callable[[str], None] | None = print,
    hot_loop: Path | None = None,
    preroll_steps: int | None = None,
    task_binary: Path | None = None,
) -> dict[str, Any]:
    """Measure everything and return the result (the JSON document). ``callgrind``: None or True =
    when valgrind and the built example are available (else skipped with the reason), False =
    never. ``budget_s``/``repeats``/``warmup_s`` override the mode's budget and
    ``preroll_steps`` the env steps run before timing (tests use tiny ones)."""
    preroll_steps = PREROLL_STEPS if preroll_steps is None else preroll_steps
    full = QUICK_BUDGET if quick else FULL_BUDGET
    budget = full[0] if budget_s is None else budget_s
    reps = full[1] if repeats is None else repeats
    warm = full[2] if warmup_s is None else warmup_s
    say = log or (lambda s: None)
    binary = hot_loop or hot_loop_binary()
    started = time.perf_counter()
    result: dict[str, Any] = {
        "schema": SCHEMA,
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "quick": quick,
        "budget_s": budget,
        "repeats": reps,
        "warmup_s": warm,
        "quick_skips": list(QUICK_SKIPS) if quick else [],
        "frame_skip": FRAME_SKIP,
        "preroll_steps": preroll_steps,
        "env_id": ENV_ID,
        "machine": machine_info(),
        "loadavg_start": _loadavg(),
        "rows": [],
        "skipped": [],
    }
    rows: list[dict[str, Any]] = result["rows"]
    items: list[Bench] = []

    def add(key: str, group: str, label: str, n: int, threads: int | None, unit: str, physics: float | None,
            step: Step, units: float, note: str = "", check: Callable[[], None] | None = None,
            close: Callable[[], Any] | None = None) -> None:
        chunk = calibrate(step, warm)
        items.append(Bench({"key": key, "group": group, "label": label, "n": n, "threads": threads, "unit": unit,
                                "physics_per_step": physics, "note": note},
                           lambda: timed_repeat(step, chunk, units, budget), check, close))

    # -- raw core
    say("setting up and warming up: raw core (truck_env._core.Batch)")
    core_grid = sorted({(n, t) for n in CORE_SIZES for t in CORE_THREADS} | {(n, 2) for n in CORE_EXTRA_SIZES})
    for n, t in core_grid:
        step, check = _core_batch(n, t)
        label = "core single vehicle (Batch N=1, 1 thread)" if (n, t) == (1, 1) else f"core batch N={n}, {t} thread{'s' * (t > 1)}"
        add(f"core_batch_n{n}_t{t}", "core", label, n, t, "vehicle-steps/s", 1.0, step, n, check=check)
    why = callgrind_unavailable(binary)
    if why is None:
        steps = HOT_LOOP_NATIVE_STEPS if not quick else HOT_LOOP_NATIVE_STEPS // 4
        items.append(Bench({"key": "core_rust_single", "group": "core", "label": "core single vehicle, Rust only (examples/hot_loop)",
                                "n": 1, "threads": 1, "unit": "vehicle-steps/s", "physics_per_step": 1.0,
                                "note": "no Python call; sine steer at 90 km/h; hot_loop's own timer"},
                           lambda: hot_loop_rate(binary, steps), None, None))
    else:
        result["skipped"].append({"key": "core_rust_single", "reason": why})

    # -- environments
    say(f"setting up and warming up: environments ({ENV_ID}, zero actions)")
    def preroll(step: Step) -> Step:
        for _ in range(preroll_steps):
            step()
        return step

    env, step = _single_env()
    step = preroll(step)
    add("single_env", "env", "single env (gymnasium.make, TruckEnv)", 1, None, "env-steps/s", FRAME_SKIP, step, 1, close=env.close)
    env, step = _sync_vector_env(SYNC_SIZE)
    step = preroll(step)
    add(f"sync_vector_env_n{SYNC_SIZE}", "env", f"gymnasium SyncVectorEnv(TruckEnv) N={SYNC_SIZE}", SYNC_SIZE, None,
        "env-steps/s", FRAME_SKIP, step, SYNC_SIZE, close=env.close)
    for n in VECTOR_SIZES:
        env, step = _vector_env(n)
        step = preroll(step)
        add(f"vector_env_n{n}", "env", f"native vector env N={n} (TruckVectorEnv)", n, 0, "env-steps/s", FRAME_SKIP,
            step, n, note="threads = 0: rayon's global pool", close=env.close)
        task = _task_batch(env)
        if task is None:
            result["skipped"].append({"key": f"task_batch_n{n}", "reason": "TruckVectorEnv has no _runner.step (its internals changed)"})
        else:
            add(f"task_batch_n{n}", "env", f"TaskBatch.step N={n} (the vector env's Rust call)", n, 0, "env-steps/s",
                FRAME_SKIP, task, n, note="physics + driver + observation + reward in Rust, no Python layer")

    env, step = _vector_env_random(RANDOM_SIZE)
    step = preroll(step)
    add(f"vector_env_n{RANDOM_SIZE}_random", "env", f"native vector env N={RANDOM_SIZE}, random actions (untrained policy)",
        RANDOM_SIZE, 0, "env-steps/s", FRAME_SKIP, step, RANDOM_SIZE,
        note="uniform actions in [-1, 1]: braking to a crawl, where the sub-step rule asks many sub-steps",
        close=env.close)

    # -- peers
    say("setting up and warming up: peers (optional `bench` extra: pip install 'truck_env[bench]')")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the peers' own deprecation warnings are not ours
        try:
            env, step = _highway_env()
        except ImportError as e:
            reason = f"highway-env is not installed ({e}); pip install highway-env"
            say(f"  skipped highway_env: {reason}")
            result["skipped"].append({"key": "highway_env", "reason": reason})
        else:
            add("highway_env", "peer", "highway-env highway-fast-v0 (default config, IDLE action)", 1, None, "env-steps/s",
                None, step, 1, note="1 env-step = 1 s policy step, 5 simulation steps of 20 vehicles", close=env.close)
        for model, name in (("st", "single-track (ST)"), ("mb", "multi-body (MB)")):
            key = f"commonroad_{model}"
            try:
                step, check = _commonroad(model)
            except ImportError as e:
                reason = f"commonroad-vehicle-models is not installed ({e}); pip install commonroad-vehicle-models"
                say(f"  skipped {key}: {reason}")
                result["skipped"].append({"key": key, "reason": reason})
                continue
            sub = COMMONROAD_SUBSTEPS[model]
            note = "Heun 0.01 s" if sub == 1 else f"{sub} Heun sub-steps of {0.01 / sub:g} s (one of 0.01 s diverges)"
            add(key, "peer", f"commonroad {name}, vehicle 2, Python Heun", 1, None, "vehicle-steps/s", 1.0, step, 1,
                note=note, check=check)

        # -- the timed repeats, interleaved: repeat r of every figure, then repeat r + 1, so a
        # change of machine load between figures hits all of them alike
        say(f"timing {len(items)} figures: {reps} interleaved rounds of {budget:g} s each")
        rates: list[list[float]] = [[] for _ in items]
        for r in range(reps):
            for item, out in zip(items, rates):
                out.append(item.repeat())
            say(f"  round {r + 1}/{reps} done")
    for item, reps_done in zip(items, rates):
        if item.check is not None:
            item.check()
        if item.close is not None:
            item.close()
        row = dict(item.meta)
        best = max(reps_done)
        pps = row["physics_per_step"]
        row.update(steps_per_s=best, physics_steps_per_s=None if pps is None else best * pps, repeats=reps_done)
        rows.append(row)
        say(f"  {row['label']:<62s} {best:>14,.0f} {row['unit']}")

    # -- callgrind: the core (hot_loop, per vehicle-step) and the task layer on top of it
    # (task_loop, per agent step of the default DLC task with zero actions)
    want = True if callgrind is None else callgrind
    for key, exe, what in (("callgrind", binary, "vehicle-step of examples/hot_loop"),
                           ("callgrind_task", task_binary or example_binary("task_loop"),
                            "agent step of examples/task_loop")):
        result[key] = None
        if not want:
            result["skipped"].append({"key": key, "reason": "not requested (--no-callgrind)"})
            continue
        why = callgrind_unavailable(exe)
        if why is None:
            say(f"callgrind (instructions per {what})")
            try:
                cg = run_callgrind(exe, CALLGRIND_STEPS if key == "callgrind" else CALLGRIND_TASK_STEPS)
            except (subprocess.SubprocessError, OSError, RuntimeError) as e:
                why = f"callgrind failed: {e}"
            else:
                result[key] = cg
                stale = "  (binary older than rust-core/src: rebuild!)" if cg["stale"] else ""
                say(f"  {cg['instructions_per_step']:,.0f} instructions/{what.split(' of ')[0]}{stale}")
        if why is not None:
            say(f"  {key} skipped: {why}")
            result["skipped"].append({"key": key, "reason": why})

    result["ratios"] = compute_ratios(rows)
    result["targets"] = compute_targets(rows, result["ratios"])
    result["loadavg_end"] = _loadavg()
    result["elapsed_s"] = round(time.perf_counter() - started, 1)
    return result


# --------------------------------------------------------------------------------------------
# ratios and targets


def _ratio(rows: dict[str, dict[str, Any]], key: str, label: str, num: str, den: str, quantity: str, kind: str) -> dict[str, Any] | None:
    if num not in rows or den not in rows:
        return None
    a, b = rows[num][quantity], rows[den][quantity]
    if a is None or b is None or not (b > 0 and math.isfinite(a) and math.isfinite(b)):
        return None
    # the same ratio within each round (the repeats of one round ran back to back): its median is
    # less exposed to load that changed between rounds than best / best
    scale_a = a / rows[num]["steps_per_s"]
    scale_b = b / rows[den]["steps_per_s"]
    rounds = [scale_a * x / (scale_b * y) for x, y in zip(rows[num]["repeats"], rows[den]["repeats"]) if y > 0]
    median = float(np.median(rounds)) if rounds else None
    return {"key": key, "label": label, "num": num, "den": den, "quantity": quantity, "kind": kind, "value": a / b,
            "per_round": rounds, "per_round_median": median}


def compute_ratios(row_list: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Every ratio between rows of one run: ``value = rows[num][quantity] / rows[den][quantity]``.
    ``kind`` "percent" is shown x100 with a %, "times" as x-fold."""
    rows = {r["key"]: r for r in row_list}
    P, E = "physics_steps_per_s", "steps_per_s"
    out: list[dict[str, Any] | None] = []
    add = out.append
    for n in VECTOR_SIZES:
        add(_ratio(rows, f"vector_env_n{n}_vs_core_n{n}", f"vector env N={n} / core batch N={n} (2 threads), physics throughput",
                   f"vector_env_n{n}", f"core_batch_n{n}_t2", P, "percent"))
        add(_ratio(rows, f"task_batch_n{n}_vs_core_n{n}", f"TaskBatch.step N={n} / core batch N={n} (2 threads), physics throughput",
                   f"task_batch_n{n}", f"core_batch_n{n}_t2", P, "percent"))
        add(_ratio(rows, f"vector_env_n{n}_vs_task_batch_n{n}", f"vector env N={n} / its Rust call TaskBatch.step N={n}, env-steps",
                   f"vector_env_n{n}", f"task_batch_n{n}", E, "percent"))
    add(_ratio(rows, "single_env_vs_core_single", "single env / core single vehicle (Batch N=1), physics throughput",
               "single_env", "core_batch_n1_t1", P, "percent"))
    add(_ratio(rows, "single_env_vs_vector_env_n1", "single env / vector env N=1, env-steps", "single_env", "vector_env_n1", E, "percent"))
    add(_ratio(rows, f"sync_vs_vector_env_n{SYNC_SIZE}", f"SyncVectorEnv N={SYNC_SIZE} / vector env N={SYNC_SIZE}, env-steps",
               f"sync_vector_env_n{SYNC_SIZE}", f"vector_env_n{SYNC_SIZE}", E, "percent"))
    add(_ratio(rows, "core_single_python_vs_rust", "core single vehicle via Python (Batch N=1) / Rust only (hot_loop)",
               "core_batch_n1_t1", "core_rust_single", P, "percent"))
    add(_ratio(rows, f"vector_env_n{RANDOM_SIZE}_random_vs_zero", f"vector env N={RANDOM_SIZE}: random actions / zero actions, env-steps",
               f"vector_env_n{RANDOM_SIZE}_random", f"vector_env_n{RANDOM_SIZE}", E, "percent"))
    for n in CORE_SIZES:
        add(_ratio(rows, f"core_n{n}_threads", f"core batch N={n}: 2 threads / 1 thread", f"core_batch_n{n}_t2", f"core_batch_n{n}_t1", P, "times"))
    # against the peers
    for key, label in ([(f"vector_env_n{n}", f"vector env N={n}") for n in VECTOR_SIZES]
                       + [("single_env", "single env"), (f"sync_vector_env_n{SYNC_SIZE}", f"SyncVectorEnv N={SYNC_SIZE}")]):
        add(_ratio(rows, f"{key}_vs_highway", f"{label} / highway-env, env-steps", key, "highway_env", E, "times"))
    for peer, name in (("commonroad_st", "commonroad ST"), ("commonroad_mb", "commonroad MB")):
        for key, label in (("core_batch_n1_t1", "core single vehicle"), ("core_batch_n8192_t2", "core batch N=8192 (2 threads)"),
                           ("core_rust_single", "core single vehicle, Rust only"), ("vector_env_n1024", "vector env N=1024 (physics)"),
                           ("single_env", "single env (physics)")):
            add(_ratio(rows, f"{key}_vs_{peer}", f"{label} / {name}, vehicle-steps", key, peer, P, "times"))
    return [r for r in out if r is not None]


def compute_targets(row_list: list[dict[str, Any]], ratios: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The issue's three floors, each with its value (None when not measured) and whether it is met."""
    rat = {r["key"]: r for r in ratios}
    one_thread = [r for r in row_list if r["group"] == "core" and r["threads"] == 1]
    best = max(one_thread, key=lambda r: r["physics_steps_per_s"]) if one_thread else None
    vec = rat.get("vector_env_n1024_vs_core_n1024")
    hw = rat.get("vector_env_n1024_vs_highway")
    targets = [
        {"key": "core_per_core", "label": "core vehicle-steps/s per core (best 1-thread figure)", "floor": TARGET_CORE_PER_CORE,
         "value": best["physics_steps_per_s"] if best else None, "source": best["key"] if best else None},
        {"key": "vector_vs_core", "label": "vector env N=1024 / core batch N=1024 (2 threads), physics", "floor": TARGET_VECTOR_VS_CORE,
         "value": vec["value"] if vec else None, "source": vec["key"] if vec else None,
         "per_round_median": vec.get("per_round_median") if vec else None},
        {"key": "vector_vs_highway", "label": "vector env N=1024 / highway-env, env-steps", "floor": TARGET_VECTOR_VS_HIGHWAY,
         "value": hw["value"] if hw else None, "source": hw["key"] if hw else None},
    ]
    for t in targets:
        t["met"] = None if t["value"] is None else bool(t["value"] >= t["floor"])
    return targets


# --------------------------------------------------------------------------------------------
# formatting


def _fmt_rate(x: float | None) -> str:
    if x is None or not math.isfinite(x):
        return "-"
    if x >= 1e6:
        return f"{x / 1e6:.2f} M"
    if x >= 1e3:
        return f"{x / 1e3:.1f} k"
    return f"{x:.1f}"


def fmt_ratio(r: dict[str, Any]) -> str:
    v = r["value"]
    if r["kind"] == "percent":
        return f"{100 * v:.1f} %"
    return f"{v:,.0f} x" if v >= 100 else f"{v:.2f} x"


def _threads(r: dict[str, Any]) -> str:
    t = r["threads"]
    return "-" if t is None else ("pool" if t == 0 else str(t))


def format_table(result: dict[str, Any]) -> str:
    """The figures as a markdown table (also printed by the command)."""
    lines = [
        "| Measurement | N | Threads | Steps/s | Unit | Physics vehicle-steps/s | Spread | Note |",
        "|---|---:|---:|---:|---|---:|---:|---|",
    ]
    for r in result["rows"]:
        spread = min(r["repeats"]) / r["steps_per_s"] if r["steps_per_s"] > 0 else float("nan")
        lines.append(
            f"| {r['label']} | {r['n']} | {_threads(r)} | {_fmt_rate(r['steps_per_s'])} | {r['unit']} | "
            f"{_fmt_rate(r['physics_steps_per_s'])} | {100 * spread:.0f} % | {r['note']} |"
        )
    return "\n".join(lines)


def format_ratios(result: dict[str, Any]) -> str:
    lines = ["| Ratio | Value (best / best) | Median of per-round ratios |", "|---|---:|---:|"]
    for r in result["ratios"]:
        med = r.get("per_round_median")
        lines.append(f"| {r['label']} | {fmt_ratio(r)} | {'-' if med is None else fmt_ratio(dict(r, value=med))} |")
    return "\n".join(lines)


def format_targets(result: dict[str, Any]) -> str:
    lines = ["| Target | Floor | Measured | Met |", "|---|---:|---:|---|"]
    for t in result["targets"]:
        floor = f"{t['floor'] / 1e6:g} M/s" if t["key"] == "core_per_core" else (
            f"{100 * t['floor']:g} %" if t["key"] == "vector_vs_core" else f"{t['floor']:g} x")
        if t["value"] is None:
            value, met = "not measured", "-"
        else:
            value = (f"{t['value'] / 1e6:.2f} M/s" if t["key"] == "core_per_core" else
                     f"{100 * t['value']:.1f} %" if t["key"] == "vector_vs_core" else f"{t['value']:,.0f} x")
            met = "yes" if t["met"] else "**no**"
            if t.get("per_round_median") is not None:
                value += f" (per-round median {100 * t['per_round_median']:.1f} %)"
        lines.append(f"| {t['label']} | {floor} | {value} | {met} |")
    return "\n".join(lines)


def format_breakdown(result: dict[str, Any]) -> str:
    """Where a vector-env step's time goes, derived from the rows of this run: the Python layer
    (``TruckVectorEnv.step`` minus its Rust call), the Rust task per physics step, and the raw
    core per vehicle-step at the same N (2 threads)."""
    rows = {r["key"]: r for r in result["rows"]}
    lines = [
        "| N | vector env step [us] | its Rust call [us] | Python layer [us] (share) | Rust task per physics step [ns] | core per vehicle-step [ns] |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for n in VECTOR_SIZES:
        vec, task, core = rows.get(f"vector_env_n{n}"), rows.get(f"task_batch_n{n}"), rows.get(f"core_batch_n{n}_t2")
        if vec is None or task is None:
            continue
        t_vec, t_task = 1e6 * n / vec["steps_per_s"], 1e6 * n / task["steps_per_s"]
        py = t_vec - t_task
        core_ns = f"{1e9 / core['physics_steps_per_s']:.0f}" if core else "-"
        lines.append(f"| {n} | {t_vec:,.1f} | {t_task:,.1f} | {py:,.1f} ({100 * py / t_vec:.0f} %) | "
                     f"{1e9 / task['physics_steps_per_s']:.0f} | {core_ns} |")
    return "\n".join(lines)


def plot(result: dict[str, Any], path: Path) -> Path:
    """Steps/s against N: physics vehicle-steps/s (left) and env-steps/s (right), log-log."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = result["rows"]
    fig = Figure(figsize=(11, 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(1, 2)

    def series(prefix: str, quantity: str, suffix: str = "") -> tuple[list[int], list[float]]:
        # (the random-action row is a mark of its own, not a point of the N series)
        pts = sorted((r["n"], r[quantity]) for r in rows
                     if r["key"].startswith(prefix) and r["key"].endswith(suffix) and not r["key"].endswith("_random"))
        return [p[0] for p in pts], [p[1] for p in pts]

    for suffix, style, color, label in (("_t1", "o-", "C0", "core batch, 1 thread"), ("_t2", "s-", "C1", "core batch, 2 threads")):
        ax1.plot(*series("core_batch_", "physics_steps_per_s", suffix), style, color=color, label=label)
    ax1.plot(*series("task_batch_", "physics_steps_per_s"), "^--", color="C2", label=f"TaskBatch.step (Rust task) x{FRAME_SKIP}")
    ax1.plot(*series("vector_env_", "physics_steps_per_s"), "D-", color="C3", label=f"native vector env x{FRAME_SKIP}")
    ax2.plot(*series("vector_env_", "steps_per_s"), "D-", color="C3", label="native vector env")
    ax2.plot(*series("task_batch_", "steps_per_s"), "^--", color="C2", label="TaskBatch.step (no Python layer)")
    single = {r["key"]: r for r in rows}
    marks = (("single_env", "v", "C4", "single env"), (f"sync_vector_env_n{SYNC_SIZE}", "P", "C5", f"SyncVectorEnv N={SYNC_SIZE}"),
             (f"vector_env_n{RANDOM_SIZE}_random", "X", "C7", "native vector env, random actions"))
    for key, mk, color, label in marks:
        if key in single:
            r = single[key]
            ax1.plot([r["n"]], [r["physics_steps_per_s"]], mk, color=color, ms=9, label=f"{label} x{FRAME_SKIP}")
            ax2.plot([r["n"]], [r["steps_per_s"]], mk, color=color, ms=9, label=label)
    if "core_rust_single" in single:
        ax1.plot([1], [single["core_rust_single"]["steps_per_s"]], "*", color="C6", ms=12, label="core single, Rust only")
    for key, ls, label, ax, q in (("commonroad_st", ":", "commonroad ST (Python)", ax1, "physics_steps_per_s"),
                                  ("commonroad_mb", "-.", "commonroad MB (Python)", ax1, "physics_steps_per_s"),
                                  ("highway_env", ":", "highway-env highway-fast-v0", ax2, "steps_per_s")):
        if key in single:
            ax.axhline(single[key][q], ls=ls, color="grey", label=label)
    for ax, title, ylabel in ((ax1, "physics throughput", "vehicle-steps/s (0.01 s each)"), (ax2, "agent throughput", "env-steps/s")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("N (vehicles / envs)")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle(f"truck_env throughput, {result['machine']['cpu']}, {result['machine']['usable_cores']} cores, {result['date'][:10]}", fontsize=9)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def format_markdown(result: dict[str, Any], plot_rel: str | None) -> str:
    m = result["machine"]
    v = m["versions"]
    cg = result.get("callgrind")
    cgt = result.get("callgrind_task")
    mode = "quick (`--quick`)" if result["quick"] else "full"
    skipped = "\n".join(f"- `{s['key']}`: {s['reason']}" for s in result["skipped"]) or "- nothing"
    cg_text = (
        f"**{cg['instructions_per_step']:,.0f} instructions per vehicle-step** "
        f"(Ir({cg['steps'][1]}) - Ir({cg['steps'][0]}) = {cg['total_instructions'][1]:,} - {cg['total_instructions'][0]:,}, "
        f"divided by {cg['steps'][1] - cg['steps'][0]:,} steps; startup {cg['startup_instructions']:,.0f} instructions; "
        f"{cg['valgrind']}){' - WARNING: the binary was older than rust-core/src' if cg['stale'] else ''}."
        if cg else "Not measured in this run (see *Skipped*)."
    )
    parts = [
        "# Benchmarks",
        "",
        "<!-- generated by `truck-env bench`; do not edit by hand -->",
        "",
        f"Generated by `truck-env bench` ({mode} run) on {result['date']} in {result['elapsed_s']:.0f} s.",
        "",
        "## Machine",
        "",
        f"- CPU: {m['cpu']}" + (f" ({m['cpu_mhz']:.0f} MHz)" if m.get("cpu_mhz") else "")
        + f", {m['logical_cores']} logical cores ({m['usable_cores']} usable)",
        f"- OS: {m['os']}",
        f"- Python {v['python']}, numpy {v['numpy']}, gymnasium {v['gymnasium']}, truck_env {v['truck_env']}"
        + (f" (git {m['git_commit']})" if m.get("git_commit") else ""),
        f"- Peers: highway-env {v['highway-env']}, commonroad-vehicle-models {v['commonroad-vehicle-models']}",
        f"- {v['rustc']}; {v['valgrind']}",
        (f"- Load average (1, 5, 15 min) at start {result['loadavg_start']}, at end {result['loadavg_end']}: the machine is shared, "
        "so compare the ratios (measured side by side in this run) rather than absolute figures across runs."),
        "",
        "## Targets (issue 6)",
        "",
        format_targets(result),
        "",
        "## Figures",
        "",
        (f"Best of {result['repeats']} time-boxed repeats of at least {result['budget_s']:g} s each, after a "
        f"{result['warmup_s']:g} s warm-up. *Spread* is the worst repeat as a percentage of the best. "
        f"Physics vehicle-steps/s of an env = env-steps/s x frame_skip ({result['frame_skip']}): one env-step of "
        f"`{result['env_id']}` is {result['frame_skip']} physics steps of 0.01 s (20 Hz control), so these compare "
        "directly with the raw core. *Threads* `pool` = rayon's global pool (one thread per core), which the envs use by default."),
        "",
        format_table(result),
        "",
        "## Ratios (same run)",
        "",
        format_ratios(result),
        "",
        "## Where a vector-env step's time goes (derived from the figures above)",
        "",
        "Times per call (wall clock, both cores): the Python layer is `TruckVectorEnv.step` minus the `TaskBatch.step` "
        "call it makes (action check, copies of the outputs, the info dict); per-step figures are per physics step of "
        "0.01 s, the task's including the driver model, corridor and cone checks, observation and reward. A negative "
        "Python layer means the two were within the machine's noise.",
        "",
        format_breakdown(result),
        "",
    ]
    if plot_rel:
        parts += [f"![steps per second against N]({plot_rel})", ""]
    parts += [
        "## Instructions per vehicle-step (load-independent)",
        "",
        cg_text,
        "",
        ("**Task layer**: " + (
            f"**{cgt['instructions_per_step']:,.0f} instructions per agent step** of `examples/task_loop` "
            f"(the default DLC task, zero actions: {result['frame_skip']} physics steps plus the driver model, corridor and "
            f"cone checks, statistics, observation and reward), that is "
            + (f"{cgt['instructions_per_step'] / result['frame_skip']:,.0f} per physics step, "
               f"{cgt['instructions_per_step'] / result['frame_skip'] / cg['instructions_per_step']:.2f} x the core's."
               if cg else "")
            if cgt else "not measured in this run (see *Skipped*).")),
        "",
        "These are the regression figures: they do not drift with machine load. Reproduce them with",
        "",
        "```sh",
        "scripts/callgrind.sh            # builds examples/hot_loop, runs callgrind for 2000 and 20000 steps",
        "# or by hand:",
        "cargo build --release --example hot_loop",
        "valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.1 target/release/examples/hot_loop 2000",
        "valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.2 target/release/examples/hot_loop 20000",
        "# instructions/step = (summary of cg.2 - summary of cg.1) / 18000",
        "# the task layer likewise: target/release/examples/task_loop 400 and 2400, divided by 2000",
        "```",
        "",
        ("`hot_loop` steps one paper-preset vehicle in a 0.8 rad, 0.5 Hz steering-wheel sine at 90 km/h (one integrator "
        "sub-step per step; the inputs are a table computed before the clock starts, so the figure is the step alone, input check included). The difference of two step "
        "counts cancels the process startup. `truck-env bench` includes it whenever valgrind and the built example "
        "are present (`--no-callgrind` leaves it out). `perf stat -e instructions` gives the same figure on "
        "machines whose PMU is exposed (not in this VM)."),
        "",
        "## Workloads",
        "",
        ("- **Core** (`truck_env._core.Batch`): paper preset at 90 km/h, each vehicle with a constant seeded steering-wheel "
        "angle in [-0.2, 0.2] rad (steady turns up to about 0.2 g); inputs prepared once; every vehicle is checked to be "
        "still running after the timing. *Rust only*: the `hot_loop` example's own timer (no Python call per step)."),
        (f"- **Truck envs**: `{result['env_id']}` with its default options (60-90 km/h drawn per episode, the driver model "
        f"steers), zero actions (no correction, no braking), `reset(seed=0)`, then {result['preroll_steps']} env-steps "
        "before timing so that the N episodes, which all start at reset, have spread out; episodes end and reset inside the timing "
        "(NEXT_STEP autoreset for the vector envs, `reset()` in the loop for the single env). The single env is "
        "`gymnasium.make` (with its TimeLimit/OrderEnforcing/checker wrappers). `TaskBatch.step` is the one Rust call "
        "`TruckVectorEnv.step` makes; the gap between the two is the Python layer (action check, copies, info dict)."),
        (f"- **Untrained policy** (`vector_env_n{RANDOM_SIZE}_random`): the same vector env with seeded actions uniform in "
        "[-1, 1]. Half the brake commands are on, so most trucks crawl or stop within their first episode; near "
        "standstill the tire slips are regularised at `integrator.slip_min_speed_mps` (1 m/s) and the wheel-spin mode "
        "is stiff, so the sub-step rule asks up to about 17 sub-steps per 0.01 s step (1 at speed). Early RL "
        "training, which explores like this, runs nearer this figure than the zero-action one."),
        "- **highway-env**: `gymnasium.make(\"highway-fast-v0\")` with its default config, action IDLE, `reset()` when an episode ends.",
        ("- **commonroad-vehicle-models**: `vehicle_dynamics_st` / `vehicle_dynamics_mb` with `parameters_vehicle2()` "
        "(BMW 320i) at 90 km/h, steered with a 0.05 rad 0.5 Hz sine (steering-rate input), integrated with the "
        "same Heun step in Python; restarted every 20 s of simulated time. One 0.01 s Heun step of MB diverges within "
        "0.3 s even in straight running, so MB takes two 0.005 s sub-steps per 0.01 s vehicle-step (our core sub-steps "
        "for stability too); ST is stable at 0.01 s."),
        "",
        "## Skipped in this run",
        "",
        skipped,
        "",
        (f"`--quick` runs {QUICK_BUDGET[1]} interleaved rounds of {QUICK_BUDGET[0]:g} s instead of {FULL_BUDGET[1]} of "
         f"{FULL_BUDGET[0]:g} s (and a shorter native hot_loop run); it measures every row. "
         "Peers that are not installed are skipped with a message (`pip install 'truck_env[bench]'`); so is callgrind "
         "when valgrind or the built example is missing (or with `--no-callgrind`)."),
        "",
        "## Reproduce",
        "",
        "```sh",
        "pip install highway-env commonroad-vehicle-models   # the optional bench extra",
        "cargo build --release --example hot_loop --example task_loop   # for the Rust-only row and callgrind",
        "truck-env bench                                     # full run: writes docs/benchmarks.md, docs/benchmarks/",
        "truck-env bench --quick                             # under 2 minutes; writes out/benchmarks.md by default",
        "```",
        "",
    ]
    return "\n".join(parts)


def write_report(result: dict[str, Any], out_dir: str | Path, json_path: str | Path | None = None) -> dict[str, Path]:
    """Write ``OUT/benchmarks.md``, the plot ``OUT/benchmarks/steps_per_s.png`` and the JSON
    (default ``OUT/benchmarks/benchmarks.json``)."""
    out = Path(out_dir)
    assets = out / "benchmarks"
    assets.mkdir(parents=True, exist_ok=True)
    png = plot(result, assets / "steps_per_s.png")
    jp = Path(json_path) if json_path else assets / "benchmarks.json"
    jp.parent.mkdir(parents=True, exist_ok=True)
    jp.write_text(json.dumps(result, indent=1, allow_nan=False, default=_json_default) + "\n")
    md = out / "benchmarks.md"
    md.write_text(format_markdown(result, png.relative_to(out).as_posix()))
    return {"markdown": md, "json": jp, "plot": png}


def _json_default(o: Any) -> Any:
    raise TypeError(f"not JSON serialisable: {o!r}")


def jsonable(result: dict[str, Any]) -> dict[str, Any]:
    """NaN (peers' physics figures that have no meaning) -> None, for strict JSON."""
    def fix(x: Any) -> Any:
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: fix(v) for k, v in x.items()}
        if isinstance(x, list):
            return [fix(v) for v in x]
        return x
    return fix(result)


# --------------------------------------------------------------------------------------------
# command line


def main_cli(quick: bool, json_path: str | None, out_dir: str | None, callgrind: bool | None,
             budget_s: float | None = None, repeats: int | None = None, preroll_steps: int | None = None) -> int:
    """The ``truck-env bench`` subcommand."""
    result = run_benchmarks(quick=quick, budget_s=budget_s, repeats=repeats, callgrind=callgrind, preroll_steps=preroll_steps)
    print()
    print(format_table(result))
    print()
    print(format_ratios(result))
    print()
    print(format_targets(result))
    if result["callgrind"]:
        print(f"\ninstructions per vehicle-step (callgrind): {result['callgrind']['instructions_per_step']:,.0f}")
    if result["callgrind_task"]:
        print(f"instructions per agent step of the DLC task (callgrind): {result['callgrind_task']['instructions_per_step']:,.0f}")
    for s in result["skipped"]:
        print(f"skipped {s['key']}: {s['reason']}")
    out = out_dir if out_dir is not None else ("out" if quick else "docs")
    paths = write_report(jsonable(result), out, json_path)
    print(f"\nwrote {paths['json']} and {paths['plot']}")
    print(f"report: {paths['markdown']} ({result['elapsed_s']:.0f} s)")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main_cli("--quick" in sys.argv, None, None, None))
