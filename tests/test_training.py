"""Training pipeline end to end at toy size: train, save, reload, evaluate, report. It checks
the plumbing and the report's structure and values, not the policy's quality (run directories,
resuming and damaged files: test_runs.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from truck_env import evaluate, train  # noqa: E402
from truck_env.controllers import RollStabilityBraking, Uncontrolled  # noqa: E402


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    cfg = train.load_config(train.default_config_path("ppo", "dlc"), {"total_timesteps": 2048, "n_envs": 4})
    cfg["algo_kwargs"].update(n_steps=128, batch_size=128, n_epochs=2)
    cfg["eval"] = {"every_steps": 1024, "episodes": 1, "env": {"speed_kmh": 90.0}}
    cfg["checkpoint_every_steps"] = 1024
    return train.train(cfg, tmp_path_factory.mktemp("runs") / "toy", progress_bar=False)


def test_training_writes_model_stats_config_and_logs(run_dir) -> None:
    for name in ("model.zip", "vecnormalize.pkl", "config.json", "provenance.json", "training.json", "best_model.zip",
                 "best_vecnormalize.pkl"):
        assert (run_dir / name).exists(), name
    assert sorted(p.name for p in (run_dir / "checkpoints").iterdir()) == ["model_1024_steps.zip", "vecnormalize_1024_steps.pkl"]
    assert any((run_dir / "tb").rglob("events.out.tfevents.*"))
    saved = json.loads((run_dir / "config.json").read_text())
    assert saved["total_timesteps"] == 2048 and saved["algo_kwargs"]["n_steps"] == 128
    # 2048 is a whole number of rollouts (4 envs x 128 steps): SB3 stops exactly there
    assert json.loads((run_dir / "training.json").read_text())["timesteps"] == 2048
    models = json.loads((run_dir / "provenance.json").read_text())["models"]
    assert models["model.zip"]["num_timesteps"] == 2048 and models["checkpoints/model_1024_steps.zip"]["num_timesteps"] == 1024


def test_reloaded_policy_acts_deterministically(run_dir) -> None:
    model, vn, cfg = train.load_policy(run_dir)
    assert cfg["algo"] == "ppo"
    pol = evaluate.PolicyController(model, vn)
    obs = np.zeros((3, 19), np.float32)
    a1, a2 = pol.act(obs), pol.act(obs)
    assert a1.shape == (3, 7) and np.array_equal(a1, a2)
    assert vn.obs_rms.count > 2048, "normalisation statistics were saved with the model"


def test_evaluation_report_structure_and_values(run_dir, tmp_path) -> None:
    md = evaluate.run(run_dir, tmp_path, n_random=2, seed=7)
    data = json.loads((tmp_path / "evaluation.json").read_text())
    assert set(data["cases"]) == {name for name, _, _ in evaluate.CASES}
    for case, by in data["cases"].items():
        assert set(by) == {"policy", "roll_stability_braking", "uncontrolled"}
        for m in by.values():
            assert 0.0 <= m["peak_ltr_trailer"] < 5.0 and m["rms_ltr_trailer"] <= m["peak_ltr_trailer"] + 1e-9
            assert m["rearward_amplification"] == pytest.approx(m["peak_trailer_ay_g"] / m["peak_tractor_ay_g"])
    # the uncontrolled truck neither brakes nor loses speed; the RSC brakes at 90 km/h
    dlc90 = data["cases"]["DLC 90 km/h"]
    assert dlc90["uncontrolled"]["brake_energy_kj"] == 0.0
    assert abs(dlc90["uncontrolled"]["speed_lost_kmh"]) < 3.0
    assert dlc90["roll_stability_braking"]["brake_energy_kj"] > 0.0
    # and it is the same episode as a direct run of the same controller
    direct = evaluate.run_episode(Uncontrolled(), "dlc", {"speed_kmh": 90.0}, 7).metrics
    assert direct == pytest.approx(dlc90["uncontrolled"], nan_ok=True)
    assert len(data["randomised"]["policy"]) == 2
    text = md.read_text()
    assert "Policy: `toy/model.zip` (PPO, 2048 steps, seed 0, trained on dlc with {'speed_kmh': [60.0, 90.0]})." in text
    for heading in ("## DLC 60 km/h", "## DLC 90 km/h", "## SSC 60 km/h", "## SSC 90 km/h", "## Randomised DLC set"):
        assert heading in text
    for png in ("evaluation_dlc90.png", "evaluation_ssc90.png", "evaluation_randomised.png"):
        assert (tmp_path / png).read_bytes()[:4] == b"\x89PNG"


def test_rsc_baseline_brakes_the_outside_wheels() -> None:
    obs = np.zeros((2, 19), np.float32)
    obs[0, 12] = 0.9  # trailer LTR > 0: left turn, right wheels loaded
    obs[1, 12] = 0.3  # below the threshold
    a = RollStabilityBraking().act(obs)
    assert a[0, 0] == 0.0, "it never steers"
    assert a[0, 6] == pytest.approx(1.0) and a[0, 5] == pytest.approx(0.4)  # TR full, TL inner share
    assert a[0, 4] > a[0, 3] > 0.0 and a[0, 2] == pytest.approx(0.3)
    assert not a[1].any()


def test_bad_config_is_refused(tmp_path) -> None:
    with pytest.raises(ValueError, match=r"^algo = 'dqn' is invalid: it must be one of 'ppo', 'sac'$"):
        train.load_config(train.default_config_path(), {"algo": "dqn"})
    with pytest.raises(ValueError, match=r"^total_timesteps = -5 is invalid: it must be an integer >= 1$"):
        train.load_config(train.default_config_path(), {"total_timesteps": -5})
    # the config as train() gets it is checked again, before the run directory is made
    cfg = train.load_config(train.default_config_path(), {"total_timesteps": 2048})
    cfg["algo_kwargs"]["batch_size"] = 0
    with pytest.raises(ValueError, match=r"^config: algo_kwargs.batch_size = 0 is invalid: it must be an integer in \[1, 1000000\]$"):
        train.train(cfg, tmp_path / "r", progress_bar=False)
    assert not (tmp_path / "r").exists()
