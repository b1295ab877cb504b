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
import inspect
import json
import time
from pathlib import Path
from typing import Any

from truck_env.errors import ArgumentError, check_input_file, check_int, check_output_dir

REPO_CONFIGS = Path(__file__).resolve().parents[1] / "training" / "configs"
ALGOS = ("ppo", "sac")
TASKS = ("dlc", "ssc")

#: Every key a config may have, with what it holds. Unknown keys are refused, listing these.
CONFIG_KEYS: dict[str, str] = {
    "algo": "ppo or sac",
    "task": "dlc or ssc",
    "total_timesteps": "env steps to train for",
    "n_envs": "envs in the training batch",
    "seed": "seed of the algorithm and of the envs (the evaluation envs get seed + 10000)",
    "env": "task options (truck_env.envs.options.OPTIONS)",
    "algo_kwargs": "keyword arguments of the algorithm (PPO or SAC)",
    "normalize": "keyword arguments of VecNormalize (default norm_obs and norm_reward)",
    "eval": "the evaluation callback: every_steps, episodes, env (options over env)",
    "checkpoint_every_steps": "env steps between checkpoints",
}
REQUIRED_KEYS = ("algo", "task", "total_timesteps", "n_envs", "seed", "env", "algo_kwargs")
EVAL_KEYS = ("every_steps", "episodes", "env")
#: Arguments :func:`train` sets itself: not for ``algo_kwargs`` / ``normalize``.
_SET_BY_TRAIN = ("self", "policy", "env", "seed", "tensorboard_log", "verbose", "device", "_init_setup_model")
_SET_FOR_NORMALIZE = ("self", "venv", "training", "gamma")

#: ``truck-env train``'s flags for :func:`load_config`'s overrides and :func:`run_from_args`'s
#: paths: a refused value given by flag names the flag.
FLAGS: dict[str, str] = {
    "algo": "--algo",
    "task": "--task",
    "total_timesteps": "--timesteps",
    "seed": "--seed",
    "n_envs": "--n-envs",
    "path": "--config",
    "runs_dir": "--runs-dir",
    "name": "--name",
}


def default_config_path(algo: str = "ppo", task: str = "dlc") -> Path:
    """``training/configs/<algo>_<task>.json`` (from the working directory, else the repo)."""
    name = f"{algo}_{task}.json"
    local = Path("training/configs") / name
    return local if local.exists() else REPO_CONFIGS / name


def _keywords(f: Any, exclude: tuple[str, ...]) -> list[str]:
    return [k for k in inspect.signature(f).parameters if k not in exclude]


def load_config(path: str | Path, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """The config at ``path`` with top-level ``overrides`` applied, checked: every key known
    (:data:`CONFIG_KEYS`; ``algo_kwargs``, ``normalize`` and ``eval`` against what they feed),
    every number in range, the env options as the envs check them. Raises ``ValueError`` naming
    the file and the key, or :class:`truck_env.errors.ArgumentError` for an override (named by
    its key) or a missing file (``path``)."""
    check_input_file("path", path, "an existing JSON config file")
    try:
        cfg = json.loads(Path(path).read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"config {path} is not valid JSON: {e}") from None
    if not isinstance(cfg, dict):
        raise ValueError(f"config {path} is invalid: it must be a JSON object with keys {', '.join(CONFIG_KEYS)}")
    overrides = {k: v for k, v in (overrides or {}).items() if v is not None}
    unknown = sorted(set(overrides) - set(CONFIG_KEYS))
    if unknown:
        raise ValueError(f"unknown override(s) {', '.join(map(repr, unknown))}; valid keys: {', '.join(CONFIG_KEYS)}")
    unknown = sorted(set(cfg) - set(CONFIG_KEYS))
    if unknown:
        raise ValueError(f"config {path}: unknown key(s) {', '.join(map(repr, unknown))}; valid keys: {', '.join(CONFIG_KEYS)}")
    cfg.update(overrides)
    missing = [k for k in REQUIRED_KEYS if k not in cfg]
    if missing:
        raise ValueError(f"config {path} lacks {', '.join(map(repr, missing))} (required: {', '.join(REQUIRED_KEYS)})")

    def refuse(key: str, allowed: str) -> None:
        if key in overrides:
            raise ArgumentError(key, cfg[key], allowed)
        raise ValueError(f"config {path}: {ArgumentError(key, _lookup(cfg, key), allowed)}")

    if cfg["algo"] not in ALGOS:
        refuse("algo", f"one of {', '.join(map(repr, ALGOS))}")
    if cfg["task"] not in TASKS:
        refuse("task", f"one of {', '.join(map(repr, TASKS))}")
    ints = {"total_timesteps": (1, None), "n_envs": (1, 2**20), "seed": (0, 2**32 - 1),
            "checkpoint_every_steps": (1, None), "eval.every_steps": (1, None), "eval.episodes": (1, None)}
    for section in ("env", "algo_kwargs", "normalize", "eval"):
        if section in cfg and not isinstance(cfg[section], dict):
            refuse(section, "a JSON object")
    for key, (lo, hi) in ints.items():
        v = _lookup(cfg, key)
        if v is _ABSENT:
            continue
        try:
            check_int(key, v, lo, hi)
        except ArgumentError as e:
            refuse(key, e.allowed or "")
    eval_cfg = cfg.get("eval", {})
    if eval_cfg.get("env") is None:
        eval_cfg.pop("env", None)  # null = no overrides, as train() reads it
    elif not isinstance(eval_cfg["env"], dict):
        refuse("eval.env", "a JSON object (options over env)")
    sections = {
        "algo_kwargs": _keywords(_algo_class(cfg["algo"]).__init__, _SET_BY_TRAIN),
        "normalize": _keywords(_vec_normalize().__init__, _SET_FOR_NORMALIZE),
        "eval": list(EVAL_KEYS),
    }
    for section, valid in sections.items():
        unknown = sorted(set(cfg.get(section, {})) - set(valid))
        if unknown:
            raise ValueError(
                f"config {path}: unknown {section} key(s) {', '.join(map(repr, unknown))}; valid keys: {', '.join(valid)}"
            )
    from truck_env.envs.options import make_batch, resolve

    for where, options in (("env", cfg["env"]), ("eval.env", {**cfg["env"], **eval_cfg.get("env", {})})):
        try:
            make_batch(resolve(cfg["task"], options), 1, 0)  # the core checks the ranges
        except ValueError as e:
            raise ValueError(f"config {path}: {where}: {e}") from None
    return cfg


_ABSENT = object()


def _lookup(cfg: dict[str, Any], key: str) -> Any:
    """``cfg["a"]["b"]`` for ``key = "a.b"``, or ``_ABSENT``."""
    v: Any = cfg
    for part in key.split("."):
        if not isinstance(v, dict) or part not in v:
            return _ABSENT
        v = v[part]
    return v


def _algo_class(algo: str) -> Any:
    from stable_baselines3 import PPO, SAC

    return {"ppo": PPO, "sac": SAC}[algo]


def _vec_normalize() -> Any:
    from stable_baselines3.common.vec_env import VecNormalize

    return VecNormalize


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
    """``truck-env train``: everything is checked (config, overrides, paths) before training."""
    path = args.config
    if path is None:
        path = default_config_path(args.algo or "ppo", args.task or "dlc")
        if not path.exists():
            have = ", ".join(sorted(p.name for p in path.parent.glob("*.json"))) or "none"
            raise ValueError(f"there is no {path}: give --config (configs in {path.parent}: {have})")
    cfg = load_config(path, {"algo": args.algo, "task": args.task, "total_timesteps": args.timesteps, "seed": args.seed, "n_envs": args.n_envs})
    name = args.name or f"{cfg['algo']}_{cfg['task']}_seed{cfg['seed']}"
    if not name or Path(name).name != name or name in (".", ".."):
        raise ArgumentError("name", name, "a plain directory name (no path separators)")
    check_output_dir("runs_dir", args.runs_dir)
    run = train(cfg, Path(args.runs_dir) / name, progress_bar=not args.no_progress)
    print(f"trained {cfg['algo']} on {cfg['task']} for {cfg['total_timesteps']} steps: {run}")
    return run


def main(argv: list[str] | None = None) -> int:
    run_from_args(build_parser().parse_args(argv))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
