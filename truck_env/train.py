"""Train a rollover-mitigation controller with stable-baselines3 (``truck-env train``).

The run reads one JSON config (``training/configs/<algo>_<task>.json``: algorithm, task, env
options, normalisation, hyperparameters, evaluation and checkpoint periods), trains on the
native batched env through the SB3 adapter (``truck_env.sb3.TruckVecEnv``) wrapped in
``VecMonitor`` and ``VecNormalize``, and writes everything to ``runs/<name>/``:

- ``model.zip`` (final policy) and ``vecnormalize.pkl`` (its observation/reward statistics,
  needed to run it), ``best_model.zip`` from the evaluation callback,
- ``config.json`` (the exact config used, overrides included), ``checkpoints/``, ``eval/``,
- ``tb/`` (TensorBoard logs: ``tensorboard --logdir runs``).
"""

from __future__ import annotations

import argparse
import copy
import json
import time
from pathlib import Path
from typing import Any

REPO_CONFIGS = Path(__file__).resolve().parents[1] / "training" / "configs"
ALGOS = ("ppo", "sac")


def default_config_path(algo: str = "ppo", task: str = "dlc") -> Path:
    """``training/configs/<algo>_<task>.json`` (from the working directory, else the repo)."""
    name = f"{algo}_{task}.json"
    local = Path("training/configs") / name
    return local if local.exists() else REPO_CONFIGS / name


def load_config(path: str | Path, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """The config at ``path`` with top-level ``overrides`` applied, checked."""
    cfg = json.loads(Path(path).read_text())
    cfg.update({k: v for k, v in (overrides or {}).items() if v is not None})
    missing = {"algo", "task", "total_timesteps", "n_envs", "seed", "env", "algo_kwargs"} - set(cfg)
    if missing:
        raise ValueError(f"config {path} lacks {sorted(missing)}")
    if cfg["algo"] not in ALGOS:
        raise ValueError(f"algo = {cfg['algo']!r} is invalid: it must be one of {', '.join(ALGOS)}")
    for key in ("total_timesteps", "n_envs", "seed"):
        v = cfg[key]
        if isinstance(v, bool) or not isinstance(v, int) or v < (0 if key == "seed" else 1):
            raise ValueError(f"{key} = {v!r} is invalid: it must be a {'non-negative' if key == 'seed' else 'positive'} integer")
    return cfg


def make_vec_env(cfg: dict[str, Any], seed: int, env_overrides: dict[str, Any] | None = None, n_envs: int | None = None):
    """The monitored native batch for ``cfg`` (no normalisation)."""
    from stable_baselines3.common.vec_env import VecMonitor

    from truck_env.sb3 import TruckVecEnv

    options = dict(cfg["env"])
    options.update(env_overrides or {})
    env = TruckVecEnv(task=cfg["task"], num_envs=n_envs or cfg["n_envs"], seed=seed, **options)
    return VecMonitor(env)


def train(cfg: dict[str, Any], run_dir: str | Path, progress_bar: bool = True, verbose: int = 0) -> Path:
    """Train per ``cfg`` into ``run_dir``; returns the directory."""
    import torch
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(1)  # the second core steps the simulator batch
    run = Path(run_dir)
    run.mkdir(parents=True, exist_ok=True)
    (run / "config.json").write_text(json.dumps(cfg, indent=2, sort_keys=True) + "\n")
    seed = cfg["seed"]
    norm = cfg.get("normalize", {"norm_obs": True, "norm_reward": True})
    env = VecNormalize(make_vec_env(cfg, seed), gamma=cfg["algo_kwargs"].get("gamma", 0.99), **norm)
    eval_cfg = cfg.get("eval", {})
    eval_env = VecNormalize(
        make_vec_env(cfg, seed + 10_000, eval_cfg.get("env"), n_envs=1),
        training=False,
        norm_obs=norm.get("norm_obs", True),
        norm_reward=False,
        clip_obs=norm.get("clip_obs", 10.0),
    )
    kwargs = copy.deepcopy(cfg["algo_kwargs"])
    algo = {"ppo": PPO, "sac": SAC}[cfg["algo"]]
    model = algo("MlpPolicy", env, seed=seed, tensorboard_log=str(run / "tb"), verbose=verbose, device="cpu", **kwargs)
    n = cfg["n_envs"]
    callbacks = [
        EvalCallback(
            eval_env,
            best_model_save_path=str(run),
            log_path=str(run / "eval"),
            eval_freq=max(1, eval_cfg.get("every_steps", 100_000) // n),
            n_eval_episodes=eval_cfg.get("episodes", 5),
            deterministic=True,
            verbose=verbose,
        ),
        CheckpointCallback(
            save_freq=max(1, cfg.get("checkpoint_every_steps", 200_000) // n),
            save_path=str(run / "checkpoints"),
            save_vecnormalize=True,
        ),
    ]
    start = time.perf_counter()
    model.learn(total_timesteps=cfg["total_timesteps"], callback=CallbackList(callbacks), progress_bar=progress_bar)
    model.save(run / "model.zip")
    env.save(str(run / "vecnormalize.pkl"))
    elapsed = time.perf_counter() - start
    (run / "training.json").write_text(
        json.dumps({"seconds": round(elapsed, 1), "timesteps": int(model.num_timesteps)}, indent=2) + "\n"
    )
    env.close()
    eval_env.close()
    return run


def load_policy(run_dir: str | Path, which: str = "model"):
    """(model, obs normaliser) of a run: ``which`` is ``"model"`` (final) or ``"best_model"``."""
    import pickle

    from stable_baselines3 import PPO, SAC

    run = Path(run_dir)
    cfg = json.loads((run / "config.json").read_text())
    algo = {"ppo": PPO, "sac": SAC}[cfg["algo"]]
    model = algo.load(run / f"{which}.zip", device="cpu")
    with open(run / "vecnormalize.pkl", "rb") as f:
        vn = pickle.load(f)
    return model, vn, cfg


def build_parser(p: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    p = p or argparse.ArgumentParser(prog="truck-env train", description=__doc__.splitlines()[0])
    p.add_argument("--config", help="JSON config (default training/configs/<algo>_<task>.json)")
    p.add_argument("--algo", choices=ALGOS, default=None, help="override the config's algorithm")
    p.add_argument("--task", choices=("dlc", "ssc"), default=None)
    p.add_argument("--timesteps", type=int, default=None, help="override total_timesteps")
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--n-envs", type=int, default=None)
    p.add_argument("--name", default=None, help="run name (default <algo>_<task>_seed<seed>)")
    p.add_argument("--runs-dir", default="runs")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def run_from_args(args: argparse.Namespace) -> Path:
    path = args.config or default_config_path(args.algo or "ppo", args.task or "dlc")
    cfg = load_config(path, {"algo": args.algo, "task": args.task, "total_timesteps": args.timesteps, "seed": args.seed, "n_envs": args.n_envs})
    name = args.name or f"{cfg['algo']}_{cfg['task']}_seed{cfg['seed']}"
    run = train(cfg, Path(args.runs_dir) / name, progress_bar=not args.no_progress)
    print(f"trained {cfg['algo']} on {cfg['task']} for {cfg['total_timesteps']} steps: {run}")
    return run


def main(argv: list[str] | None = None) -> int:
    run_from_args(build_parser().parse_args(argv))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
