"""Matplotlib figures of runs (headless: the Agg backend, files only)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from truck_env.sim import Run  # noqa: E402

_PANELS = (
    ("steer_wheel_deg", "steering wheel [deg]"),
    ("tractor_ay_g", "tractor a_y [g]"),
    ("trailer_ay_g", "trailer a_y [g]"),
    ("tractor_yaw_rate_degps", "tractor yaw rate [deg/s]"),
    ("trailer_yaw_rate_degps", "trailer yaw rate [deg/s]"),
    ("hitch_fy_n", "hitch F_y [N]"),
    ("hitch_fz_n", "hitch F_z [N]"),
    ("ltr_trailer", "LTR (trailer solid, tractor dashed)"),
)


def plot_run(run: Run, path: str | Path, title: str = "") -> Path:
    """A 4 x 2 grid of the main responses of ``run`` against time, saved to ``path``."""
    cols = run.report_columns()
    t = cols["time_s"]
    fig, axes = plt.subplots(4, 2, figsize=(11, 10), sharex=True)
    for ax, (name, label) in zip(axes.flat, _PANELS):
        ax.plot(t, cols[name], lw=1.2)
        if name == "ltr_trailer":
            ax.plot(t, cols["ltr_tractor"], "--", lw=1.0)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
