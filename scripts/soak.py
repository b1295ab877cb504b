"""Soak test of the native vector env (not part of the default test run).

Steps ``TruckVectorEnv`` with random actions (uniform in [-1.5, 1.5]: beyond the box, so the
core's clipping is exercised too) for ``--env-steps`` env-steps (default 10 million) and checks:

- resident memory (VmRSS from /proc/self/status) stays flat: after a warm-up the growth to the
  end must stay under ``--max-growth-mb`` (default 16 MB);
- nothing goes non-finite: observations, rewards, infos (LTRs, hitch forces) and the episode
  statistics of ended episodes.

All tasks alternate in blocks (``--task all``) unless one is given. Prints RSS at the start,
after the warm-up and at the end, the env-steps per second, the episode ends by reason and the
number of non-finite values; exits 1 if a check fails.

    .venv/bin/python scripts/soak.py [--env-steps 10000000] [--num-envs 1024] [--task all]
"""

from __future__ import annotations

import argparse
import collections
import sys
import time

import numpy as np

from truck_env import TruckVectorEnv
from truck_env._core import INFO_NAMES
from truck_env.envs.options import TASKS


def rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env-steps", type=int, default=10_000_000)
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--task", choices=[*TASKS, "all"], default="all")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--warmup-steps", type=int, default=200, help="vector steps before the RSS reference")
    ap.add_argument("--max-growth-mb", type=float, default=16.0)
    ap.add_argument("--report-every", type=int, default=1000, help="vector steps between progress lines")
    args = ap.parse_args(argv)
    if args.env_steps < 1 or args.num_envs < 1:
        ap.error("--env-steps and --num-envs must be positive")

    rss_start = rss_mb()
    tasks = list(TASKS) if args.task == "all" else [args.task]
    # speeds, friction, trailer mass and CG height drawn over wide ranges: every kind of episode end
    opts = dict(speed_kmh=(40.0, 120.0), mu=(0.3, 1.2), trailer_mass_kg=(5000.0, 40000.0), trailer_cg_height_m=(1.0, 3.0))
    envs = {t: TruckVectorEnv(args.num_envs, t, **opts) for t in tasks}
    for i, e in enumerate(envs.values()):
        e.reset(seed=args.seed + 1_000_000 * i)
    rng = np.random.default_rng(args.seed)
    n = args.num_envs
    vector_steps = -(-args.env_steps // n)
    block = 500  # vector steps per task before switching
    nonfinite = 0
    reasons: collections.Counter[str] = collections.Counter()
    rss_warm = None
    min_rss_after_warm = float("inf")
    max_rss_after_warm = 0.0
    t0 = time.perf_counter()
    actions = np.empty((n, 7))
    for k in range(vector_steps):
        env = envs[tasks[(k // block) % len(tasks)]]
        actions[:] = rng.uniform(-1.5, 1.5, (n, 7))
        obs, rew, term, trunc, info = env.step(actions)
        nonfinite += int((~np.isfinite(obs)).sum() + (~np.isfinite(rew)).sum())
        nonfinite += int((~np.isfinite(info["ltr_tractor"])).sum() + (~np.isfinite(info["ltr_trailer"])).sum())
        for key in INFO_NAMES:
            nonfinite += int((~np.isfinite(info[key])).sum())
        if "episode_stats" in info:
            ended = info["_episode_stats"]
            reasons.update(info["termination_reason"][ended].tolist())
            for name, values in info["episode_stats"].items():
                if not name.startswith("_"):
                    nonfinite += int((~np.isfinite(values[ended])).sum())
        if k + 1 == args.warmup_steps:
            rss_warm = rss_mb()
        if rss_warm is not None and (k + 1) % 50 == 0:
            r = rss_mb()
            min_rss_after_warm = min(min_rss_after_warm, r)
            max_rss_after_warm = max(max_rss_after_warm, r)
        if (k + 1) % args.report_every == 0:
            el = time.perf_counter() - t0
            print(f"  {(k + 1) * n:>11,d} env-steps  {el:7.1f} s  {(k + 1) * n / el:,.0f} env-steps/s  "
                  f"RSS {rss_mb():.1f} MB  non-finite {nonfinite}", flush=True)
    elapsed = time.perf_counter() - t0
    rss_end = rss_mb()
    if rss_warm is None:
        rss_warm = rss_end
    total = vector_steps * n
    growth = rss_end - rss_warm
    print(f"soak: {total:,d} env-steps ({vector_steps:,d} vector steps x {n} envs, tasks {', '.join(tasks)}) "
          f"in {elapsed:.1f} s: {total / elapsed:,.0f} env-steps/s")
    print(f"RSS: start {rss_start:.1f} MB, after warm-up ({args.warmup_steps} vector steps) {rss_warm:.1f} MB, "
          f"end {rss_end:.1f} MB (growth after warm-up {growth:+.1f} MB; range {min_rss_after_warm:.1f}-"
          f"{max_rss_after_warm:.1f} MB)")
    print(f"episode ends: {sum(reasons.values()):,d} ({', '.join(f'{r} {c:,d}' for r, c in sorted(reasons.items()))})")
    print(f"non-finite values: {nonfinite}")
    ok = nonfinite == 0 and growth <= args.max_growth_mb
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
