"""The acceptance check over seeds: train the policy with several seeds and evaluate them
together (``truck-env evaluate --run`` with every run: the headline as mean +- std over them).

``python training/seeds.py --seeds 0 1 2`` trains ``runs/<algo>_<task>_seed<k>`` (skipping runs
that already have a model unless ``--retrain``), then writes the benchmark over all of them to
``--out`` (default ``docs/evaluation``). Exit code 0 when every acceptance criterion of issue #11
is met for every seed, else 1.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from truck_env import evaluate
from truck_env.train import default_config_path, load_config, train


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--config", default=str(default_config_path("ppo", "dlc")))
    p.add_argument("--timesteps", type=int, default=None)
    p.add_argument("--runs-dir", default="runs")
    p.add_argument("--out", default="docs/evaluation")
    p.add_argument("--episodes", type=int, default=20, help="episodes in each held-out and randomised set")
    p.add_argument("--retrain", action="store_true")
    args = p.parse_args(argv)

    runs = []
    for seed in args.seeds:
        cfg = load_config(args.config, {"seed": seed, "total_timesteps": args.timesteps})
        run = Path(args.runs_dir) / f"{cfg['algo']}_{cfg['task']}_seed{seed}"
        if args.retrain or not (run / "model.zip").exists():
            train(cfg, run, progress_bar=False)
        runs.append(run)
    md = evaluate.run(runs, args.out, args.episodes)
    data = json.loads((md.parent / "evaluation.json").read_text())
    for a in data["acceptance"]:
        print(f"{'met' if a['met'] else 'MISSED'}: {a['criterion']}: {a['detail']}")
    print(f"wrote {md}")
    return 0 if all(a["met"] for a in data["acceptance"]) else 1


if __name__ == "__main__":
    raise SystemExit(main())
