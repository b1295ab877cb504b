"""The Python face of the core: simulate(), its CSV, parameters and their errors."""

from __future__ import annotations

import csv
import math
import subprocess
import sys

import numpy as np
import pytest

import truck_env
from truck_env import Params, simulate
from truck_env.sim import REPORT_COLUMNS

ISSUE_COLUMNS = (
    "time_s speed_kmh steer_wheel_deg road_wheel_deg tractor_ay_g tractor_yaw_rate_degps trailer_ay_g "
    "trailer_yaw_rate_degps hitch_fx_n hitch_fy_n hitch_fz_n articulation_deg kingpin_offset_m "
    "ltr_tractor ltr_trailer tractor_x_m tractor_y_m"
).split()


def test_step_steer_matches_the_core_and_converts_units() -> None:
    run = simulate("step-steer", steer_deg=20.0, speed_kmh=60.0, duration_s=10.0)
    assert run.status == "running"
    assert run.data.shape == (1001, len(truck_env.OUTPUT_NAMES))
    cols = run.report_columns()
    # 20 deg at the steering wheel is 1 deg at the road wheels (ratio 20)
    assert cols["road_wheel_deg"][-1] == pytest.approx(1.0, abs=1e-12)
    assert cols["speed_kmh"][0] == pytest.approx(60.0)
    assert cols["tractor_ay_g"][-1] == pytest.approx(run["tractor_ay_mps2"][-1] / 9.81)
    # a steady left turn at 60 km/h: ~0.078 g, yaw rate = a_y / u
    ay = run["tractor_ay_mps2"][-1]
    assert 0.07 * 9.81 < ay < 0.09 * 9.81
    assert run["tractor_yaw_rate_radps"][-1] == pytest.approx(ay / run["speed_mps"][-1], rel=2e-3)
    assert cols["hitch_fz_n"][0] == pytest.approx(137509.16, abs=0.1)


def test_csv_has_the_issue_columns(tmp_path) -> None:
    path = simulate("sine", steer_deg=30.0, frequency_hz=0.5, speed_kmh=90.0, duration_s=4.0).to_csv(tmp_path / "s.csv")
    with path.open() as f:
        rows = list(csv.reader(f))
    header = rows[0]
    assert all(c in header for c in ISSUE_COLUMNS), set(ISSUE_COLUMNS) - set(header)
    assert tuple(header) == REPORT_COLUMNS
    assert len(rows) == 1 + 401  # header, t = 0, 400 steps
    steer = [float(r[header.index("steer_wheel_deg")]) for r in rows[1:]]
    assert max(steer) == pytest.approx(30.0, abs=0.1)


def test_table_profile_from_csv_text() -> None:
    table = "time_s,steer_wheel_deg\n0,0\n1,0\n1.5,40\n5,40\n"
    run = simulate("table", table_csv=table, speed_kmh=60.0, duration_s=3.0)
    cols = run.report_columns()
    i = int(round(1.26 / 0.01))  # row at 1.26 s holds the input sampled at 1.25 s
    assert cols["steer_wheel_deg"][i] == pytest.approx(20.0, abs=1e-9)
    assert cols["steer_wheel_deg"][-1] == pytest.approx(40.0)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"maneuver": "zigzag"}, "maneuver"),
        ({"speed_kmh": float("nan")}, "speed_kmh = NaN"),
        ({"speed_kmh": 500.0}, r"speed_kmh = 500 is invalid: .*\[0, 216\] km/h"),
        ({"duration_s": -1.0}, "duration_s = -1"),
        ({"steer_deg": float("inf")}, r"steer_deg = inf is invalid: .*720 deg"),
        ({"preset": "tank"}, "preset"),
        ({"maneuver": "table"}, "table"),
    ],
)
def test_bad_arguments_name_the_field(kwargs, needle) -> None:
    with pytest.raises(ValueError, match=needle):
        simulate(**kwargs)


def test_params_are_checked_by_key() -> None:
    p = Params("paper")
    assert p.get("trailer.mass_kg") == 28730.0
    with pytest.raises(ValueError, match=r"trailer\.mass_kg = -1"):
        Params(**{"trailer.mass_kg": -1.0})
    with pytest.raises(ValueError, match=r"front_tire\.mu = 3"):
        p.set("front_tire.mu", 3.0)
    assert p.get("front_tire.mu") == 0.99, "a refused set leaves the value"
    with pytest.raises(ValueError, match="valid keys"):
        p.get("trailer.mas")
    assert Params("unladen_trailer").static_kingpin_load_n() == pytest.approx(26898.8, abs=0.1)
    assert set(Params.keys()) >= {"tractor.mass_kg", "hitch.lateral_stiffness_n", "tire_load"}


def test_presets_differ_as_documented() -> None:
    paper = simulate(speed_kmh=90.0, steer_deg=30.0, duration_s=6.0)
    realistic = simulate(speed_kmh=90.0, steer_deg=30.0, duration_s=6.0, preset="realistic")
    # the realistic trailer (yaw inertia x62) responds later: lower yaw rate 0.5 s after onset
    k = int(1.7 / 0.01)
    assert realistic["trailer_yaw_rate_radps"][k] < paper["trailer_yaw_rate_radps"][k]
    assert not np.array_equal(paper.data, realistic.data)


def test_cli_simulate_writes_csv_and_plot(tmp_path) -> None:
    out_csv, out_png = tmp_path / "o.csv", tmp_path / "o.png"
    cmd = [sys.executable, "-m", "truck_env", "simulate", "--maneuver", "step-steer", "--steer-deg", "10",
           "--speed-kmh", "60", "--duration-s", "3", "--csv", str(out_csv), "--plot", str(out_png)]
    res = subprocess.run(cmd, capture_output=True, text=True, check=True)
    assert "status running" in res.stdout
    assert out_csv.stat().st_size > 10_000 and out_png.read_bytes()[:4] == b"\x89PNG"
    bad = subprocess.run([sys.executable, "-m", "truck_env", "simulate", "--speed-kmh", "-5"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--speed-kmh = -5 is invalid: it must be finite and in [0, 216] km/h" in bad.stderr


def test_no_nan_from_an_unstable_request() -> None:
    # 720 deg at 150 km/h: the truck spins; the guard may stop it, but nothing is non-finite
    run = simulate(speed_kmh=150.0, steer_deg=720.0, ramp_s=0.05, duration_s=10.0)
    assert np.isfinite(run.data).all()
    assert run.status in ("running", "out_of_bounds", "non_finite")
    assert math.isfinite(run["ltr_trailer"].max())
