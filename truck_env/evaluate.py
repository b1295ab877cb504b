"""Evaluate controllers on the paper's manoeuvres (``truck-env evaluate``).

A trained policy (a ``runs/<name>`` directory), the classical roll-stability braking
controller (:class:`truck_env.controllers.RollStabilityBraking`) and the uncontrolled vehicle
(the driver model alone) each drive: the DLC at 60 and 90 km/h, the SSC at 60 and 90 km/h
(40 deg steering-wheel step, to the left), and a seeded randomised DLC set (speed, road
friction, trailer payload mass and CG height). Per run the report gives peak and RMS LTR of
both units, peak lateral acceleration and yaw rate, rearward amplification (trailer over
tractor peak lateral acceleration), path deviation and cone strikes, rollovers and jackknifes,
speed lost and brake energy; plus time histories and the LTR distribution over the randomised
set. Output: ``<out>/evaluation.md``, ``evaluation.json`` and PNG plots.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from truck_env import _core
from truck_env.controllers import RollStabilityBraking, Uncontrolled
from truck_env.envs import TruckEnv
from truck_env.errors import ArgumentError, check_int, check_output_dir
from truck_env.runs import check_run_dir, load_policy

G = 9.81
_IX = {n: i for i, n in enumerate(_core.OBS_NAMES)}
_SCALE = dict(zip(_core.OBS_NAMES, _core.OBS_SCALES))

#: The fixed cases: (name, task, options).
CASES: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("DLC 60 km/h", "dlc", {"speed_kmh": 60.0}),
    ("DLC 90 km/h", "dlc", {"speed_kmh": 90.0}),
    ("SSC 60 km/h", "ssc", {"speed_kmh": 60.0, "steer_amplitude_deg": 40.0}),
    ("SSC 90 km/h", "ssc", {"speed_kmh": 90.0, "steer_amplitude_deg": 40.0}),
)
#: ``truck-env evaluate``'s flags for :func:`run`'s arguments: a refused value names the flag.
FLAGS: dict[str, str] = {"run_dir": "--run", "out": "--out", "n_random": "--episodes", "seed": "--seed", "which": "--which"}
WHICH = ("model", "best_model")

#: The randomised set's ranges (DLC).
RANDOMISED: dict[str, Any] = {
    "speed_kmh": (60.0, 90.0),
    "mu": (0.7, 1.0),
    "trailer_mass_kg": (20000.0, 30000.0),
    "trailer_cg_height_m": (1.8, 2.3),
}


class Controller(Protocol):
    name: str

    def act(self, obs: np.ndarray) -> np.ndarray: ...


@dataclass
class PolicyController:
    """A trained SB3 policy with its observation normaliser."""

    model: Any
    normaliser: Any
    name: str = "policy"

    def act(self, obs: np.ndarray) -> np.ndarray:
        o = self.normaliser.normalize_obs(obs) if self.normaliser is not None else obs
        action, _ = self.model.predict(o, deterministic=True)
        return np.asarray(action, np.float32)


@dataclass
class Episode:
    """One run's metrics and time histories."""

    metrics: dict[str, float]
    history: dict[str, list[float]] = field(default_factory=dict)


def run_episode(controller: Controller, task: str, options: dict[str, Any], seed: int) -> Episode:
    """Drive one episode with ``controller``; returns metrics and time histories."""
    env = TruckEnv(task=task, **options)
    obs, info = env.reset(seed=seed)
    dt = 1.0 / env.metadata["render_fps"]
    hist: dict[str, list[float]] = {k: [] for k in ("time_s", "ltr_tractor", "ltr_trailer", "tractor_ay_g", "trailer_ay_g", "steer_deg", "brake", "speed_kmh")}
    ltr_sq = [0.0, 0.0]
    n = 0
    while True:
        action = controller.act(obs[None, :])[0]
        obs, _, terminated, truncated, info = env.step(action)
        n += 1
        hist["time_s"].append(n * dt)
        for key, name in (("ltr_tractor", "ltr_tractor"), ("ltr_trailer", "ltr_trailer")):
            hist[key].append(float(obs[_IX[name]]))
        hist["tractor_ay_g"].append(float(obs[_IX["tractor_ay"]] * _SCALE["tractor_ay"] / G))
        hist["trailer_ay_g"].append(float(obs[_IX["trailer_ay"]] * _SCALE["trailer_ay"] / G))
        steer = (obs[_IX["driver_steer"]] + obs[_IX["steer_correction"]]) * _SCALE["driver_steer"]
        hist["steer_deg"].append(math.degrees(float(steer)))
        hist["brake"].append(float(np.clip(action[1:], 0.0, 1.0).mean()))
        hist["speed_kmh"].append(float(obs[_IX["speed"]] * _SCALE["speed"] * 3.6))
        ltr_sq[0] += hist["ltr_tractor"][-1] ** 2
        ltr_sq[1] += hist["ltr_trailer"][-1] ** 2
        if terminated or truncated:
            break
    s = info["episode_stats"]
    reason = info["termination_reason"]
    metrics = {
        "peak_ltr_tractor": s["peak_ltr_tractor"],
        "peak_ltr_trailer": s["peak_ltr_trailer"],
        "rms_ltr_tractor": math.sqrt(ltr_sq[0] / n),
        "rms_ltr_trailer": math.sqrt(ltr_sq[1] / n),
        "peak_tractor_ay_g": s["peak_tractor_ay_mps2"] / G,
        "peak_trailer_ay_g": s["peak_trailer_ay_mps2"] / G,
        "peak_tractor_yaw_rate_degps": math.degrees(s["peak_tractor_yaw_rate_radps"]),
        "peak_trailer_yaw_rate_degps": math.degrees(s["peak_trailer_yaw_rate_radps"]),
        "rearward_amplification": s["peak_trailer_ay_mps2"] / max(s["peak_tractor_ay_mps2"], 1e-9),
        "rms_path_error_m": s["rms_path_error_m"] if task == "dlc" else float("nan"),
        "max_excursion_m": s["max_excursion_m"] if task == "dlc" else float("nan"),
        "cone_strikes": s["cone_strikes"],
        "rollover": float(reason == "rollover"),
        "jackknife": float(reason == "jackknife"),
        "left_corridor": float(reason == "left_corridor"),
        "completed": float(reason == "manoeuvre_complete"),
        "speed_lost_kmh": s["speed_lost_mps"] * 3.6,
        "brake_energy_kj": s["brake_energy_j"] / 1e3,
        "return": s["return"],
    }
    env.close()
    return Episode(metrics, hist)


def evaluate(controllers: list[Controller], n_random: int = 20, seed: int = 1234) -> dict[str, Any]:
    """Every controller on every case and on ``n_random`` randomised DLC episodes."""
    result: dict[str, Any] = {"cases": {}, "randomised": {}, "n_random": n_random, "seed": seed, "randomised_ranges": RANDOMISED}
    for name, task, options in CASES:
        result["cases"][name] = {c.name: run_episode(c, task, options, seed) for c in controllers}
    for c in controllers:
        eps = [run_episode(c, "dlc", RANDOMISED, seed + k).metrics for k in range(n_random)]
        result["randomised"][c.name] = eps
    return result


def _fmt(v: float) -> str:
    if isinstance(v, float) and math.isnan(v):
        return "-"
    return f"{v:.3f}" if abs(v) < 100 else f"{v:.1f}"


_COLUMNS = (
    ("peak_ltr_trailer", "peak LTR trl"),
    ("peak_ltr_tractor", "peak LTR trc"),
    ("rms_ltr_trailer", "RMS LTR trl"),
    ("rms_ltr_tractor", "RMS LTR trc"),
    ("peak_tractor_ay_g", "peak a_y trc [g]"),
    ("peak_trailer_ay_g", "peak a_y trl [g]"),
    ("peak_tractor_yaw_rate_degps", "peak r trc [deg/s]"),
    ("rearward_amplification", "RA"),
    ("rms_path_error_m", "RMS path err [m]"),
    ("cone_strikes", "cones"),
    ("rollover", "rollover"),
    ("jackknife", "jackknife"),
    ("speed_lost_kmh", "speed lost [km/h]"),
    ("brake_energy_kj", "brake energy [kJ]"),
)


def summary_random(eps: list[dict[str, float]]) -> dict[str, float]:
    """Means over the randomised set, plus counts of bad outcomes."""
    keys = eps[0].keys()
    out = {k: float(np.nanmean([e[k] for e in eps])) for k in keys}
    out["rollover"] = float(sum(e["rollover"] for e in eps))
    out["jackknife"] = float(sum(e["jackknife"] for e in eps))
    out["cone_strikes"] = float(sum(e["cone_strikes"] for e in eps))
    return out


def comparison(result: dict[str, Any]) -> list[str]:
    """Plain sentences on how the policy compares with the RSC baseline, whichever wins."""
    cases = result["cases"]
    first = next(iter(cases.values()))
    if "policy" not in first:
        return []
    out = ["## Policy against the RSC baseline", ""]
    for case, by in cases.items():
        p = by["policy"].metrics
        b = by["roll_stability_braking"].metrics
        u = by["uncontrolled"].metrics
        winner = "the policy" if p["peak_ltr_trailer"] < b["peak_ltr_trailer"] else "the RSC baseline"
        cut = lambda m: 100.0 * (1.0 - m["peak_ltr_trailer"] / u["peak_ltr_trailer"])  # noqa: E731
        out.append(
            f"- {case}: {winner} keeps the trailer LTR lower (peak {p['peak_ltr_trailer']:.3f} against "
            f"{b['peak_ltr_trailer']:.3f}; {cut(p):.1f} % and {cut(b):.1f} % below the uncontrolled "
            f"{u['peak_ltr_trailer']:.3f}), losing {p['speed_lost_kmh']:.1f} against {b['speed_lost_kmh']:.1f} km/h "
            f"with {p['brake_energy_kj']:.0f} against {b['brake_energy_kj']:.0f} kJ of braking"
            + (f"; cones struck {p['cone_strikes']:.0f} against {b['cone_strikes']:.0f}" if case.startswith("DLC") else "")
            + "."
        )
    rp, rb = summary_random(result["randomised"]["policy"]), summary_random(result["randomised"]["roll_stability_braking"])
    out.append(
        f"- Randomised set: mean peak trailer LTR {rp['peak_ltr_trailer']:.3f} (policy) against {rb['peak_ltr_trailer']:.3f} "
        f"(RSC); cones {rp['cone_strikes']:.0f} against {rb['cone_strikes']:.0f}; rollovers {rp['rollover']:.0f} against "
        f"{rb['rollover']:.0f}; mean speed lost {rp['speed_lost_kmh']:.1f} against {rb['speed_lost_kmh']:.1f} km/h."
    )
    out += ["", "A lower LTR bought with speed is still bought: read the LTR columns beside speed lost "
            "and brake energy, and the time histories below for when each controller brakes."]
    return out


def report_markdown(result: dict[str, Any], policy_note: str) -> str:
    """The evaluation report (deterministic for a given result)."""
    lines = ["# Controller evaluation", "", policy_note, "", "Generated by `truck-env evaluate`. "
             "Rows: controllers; LTR of the trailer (trl) and tractor (trc); RA = rearward "
             "amplification (peak trailer a_y / peak tractor a_y); cones = cones struck.", ""]
    header = "| controller | " + " | ".join(h for _, h in _COLUMNS) + " |"
    rule = "|---" * (len(_COLUMNS) + 1) + "|"
    for case, by_ctrl in result["cases"].items():
        lines += [f"## {case}", "", header, rule]
        for cname, ep in by_ctrl.items():
            m = ep.metrics if isinstance(ep, Episode) else ep["metrics"]
            lines.append(f"| {cname} | " + " | ".join(_fmt(m[k]) for k, _ in _COLUMNS) + " |")
        lines.append("")
    n = result["n_random"]
    lines += [f"## Randomised DLC set ({n} episodes, seed {result['seed']})", "",
              "Ranges: " + ", ".join(f"{k} {v}" for k, v in result["randomised_ranges"].items()) + ". "
              "Means over the set; rollover, jackknife and cones are totals.", "", header, rule]
    for cname, eps in result["randomised"].items():
        m = summary_random(eps)
        lines.append(f"| {cname} | " + " | ".join(_fmt(m[k]) for k, _ in _COLUMNS) + " |")
    lines += ["", *comparison(result), ""]
    lines += ["", "![time histories](evaluation_dlc90.png)", "", "![SSC](evaluation_ssc90.png)", "",
              "![LTR distribution](evaluation_randomised.png)", ""]
    return "\n".join(lines)


def plots(result: dict[str, Any], out: Path) -> list[Path]:
    """Time histories (DLC 90, SSC 90) and the randomised set's peak-LTR distribution."""
    from truck_env.plots import plt

    paths = []
    for case, fname in (("DLC 90 km/h", "evaluation_dlc90.png"), ("SSC 90 km/h", "evaluation_ssc90.png")):
        fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
        for cname, ep in result["cases"][case].items():
            h = ep.history
            axes[0].plot(h["time_s"], h["ltr_trailer"], label=cname)
            axes[1].plot(h["time_s"], h["trailer_ay_g"], label=cname)
            axes[2].plot(h["time_s"], h["steer_deg"], label=cname)
            axes[3].plot(h["time_s"], h["speed_kmh"], label=cname)
        for ax, lab in zip(axes, ("trailer LTR", "trailer a_y [g]", "steering wheel [deg]", "speed [km/h]")):
            ax.set_ylabel(lab)
            ax.grid(alpha=0.3)
        axes[0].legend()
        axes[-1].set_xlabel("time [s]")
        fig.suptitle(case)
        fig.tight_layout()
        p = out / fname
        fig.savefig(p, dpi=100, metadata={"Software": None})
        plt.close(fig)
        paths.append(p)
    fig, ax = plt.subplots(figsize=(8, 4))
    names = list(result["randomised"])
    ax.boxplot([[e["peak_ltr_trailer"] for e in result["randomised"][n]] for n in names], tick_labels=names)
    ax.set_ylabel("peak trailer LTR")
    ax.axhline(1.0, color="r", ls="--", lw=1)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    p = out / "evaluation_randomised.png"
    fig.savefig(p, dpi=100, metadata={"Software": None})
    plt.close(fig)
    paths.append(p)
    return paths


def to_json(result: dict[str, Any]) -> dict[str, Any]:
    return {
        "cases": {case: {c: ep.metrics for c, ep in by.items()} for case, by in result["cases"].items()},
        "randomised": result["randomised"],
        "randomised_summary": {c: summary_random(e) for c, e in result["randomised"].items()},
        "n_random": result["n_random"],
        "seed": result["seed"],
    }


def run(run_dir: str | Path | None, out: str | Path, n_random: int = 20, seed: int = 1234, which: str = "model") -> Path:
    """Evaluate the policy of ``run_dir`` (or only the reference controllers if None). Every
    argument is checked first (:class:`truck_env.errors.ArgumentError` naming it)."""
    n_random = check_int("n_random", n_random, 1, 100_000)
    seed = check_int("seed", seed, 0, 2**32 - 1)
    if which not in WHICH:
        raise ArgumentError("which", which, f"one of {', '.join(map(repr, WHICH))}")
    if run_dir is not None:
        check_run_dir("run_dir", run_dir, which)
    check_output_dir("out", out)
    controllers: list[Controller] = []
    note = "No trained policy given: reference controllers only."
    if run_dir is not None:
        policy = load_policy(run_dir, which)  # checked against its config and provenance
        cfg = policy.config
        controllers.append(PolicyController(policy.model, policy.normaliser))
        note = (f"Policy: `{Path(run_dir).name}/{policy.model_file.relative_to(run_dir)}` ({cfg['algo'].upper()}, "
                f"{policy.steps} steps, seed {cfg['seed']}, trained on {cfg['task']} with {cfg['env']}).")
        note += f" {policy.note}" if policy.note else ""
    controllers += [RollStabilityBraking(), Uncontrolled()]
    result = evaluate(controllers, n_random, seed)
    outp = Path(out)
    outp.mkdir(parents=True, exist_ok=True)
    (outp / "evaluation.json").write_text(json.dumps(to_json(result), indent=2, sort_keys=True) + "\n")
    plots(result, outp)
    md = outp / "evaluation.md"
    md.write_text(report_markdown(result, note))
    return md


def build_parser(p: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    p = p or argparse.ArgumentParser(prog="truck-env evaluate", description=__doc__.splitlines()[0])
    p.add_argument("--run", help="a training run directory (runs/<name>); omit for reference controllers only")
    p.add_argument("--which", choices=WHICH, default="model")
    p.add_argument("--out", default=None, help="report directory (default: the run directory, else out/evaluation)")
    p.add_argument("--episodes", type=int, default=20, help="episodes in the randomised set")
    p.add_argument("--seed", type=int, default=1234)
    return p


def run_from_args(args: argparse.Namespace) -> Path:
    out = args.out or (Path(args.run) / "evaluation" if args.run else Path("out/evaluation"))
    md = run(args.run, out, args.episodes, args.seed, args.which)
    print(f"evaluation report: {md}")
    return md


def main(argv: list[str] | None = None) -> int:
    run_from_args(build_parser().parse_args(argv))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
