"""Figures of closed-loop runs: time series (wind, power, pitch, current or rotor speed, tower-base moment) and DEL bars."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..files import atomic_path
from .closed_loop import ClosedLoopResult, metrics


def plot_time_series(results: dict[str, ClosedLoopResult], folder: Path, stem: str = "mpc") -> list[Path]:
    """Write ``{stem}_time_series.png`` and ``{stem}_loads.png`` into ``folder``; return the paths."""
    from matplotlib.figure import Figure

    folder = Path(folder)
    fig = Figure(figsize=(9, 11))
    ax = fig.subplots(5, 1, sharex=True)
    # a second-order actuator has no motor current: the rotor speed instead
    motor = any(np.any(np.isfinite(r.data["current_max"])) for r in results.values())
    for name, r in results.items():
        d = r.data
        if name == next(iter(results)):
            ax[0].plot(d["time"], d["wind"], "k", lw=0.8, label="wind (plant input)")
        if name == "mpc" and r.settings.estimator == "ekf":
            ax[0].plot(d["time"], d["wind_estimate"], lw=0.8, label="EKF estimate")
        ax[1].plot(d["time"], d["power"] / 1e3, lw=0.8, label=name)
        ax[2].plot(d["time"], np.degrees(d["pitch"]), lw=0.8, label=name)
        ax[3].plot(d["time"], d["current_max"] if motor else d["rotor_speed"] * 30 / np.pi, lw=0.8, label=name)
        ax[4].plot(d["time"], d["tower_base_moment"] / 1e6, lw=0.8, label=name)
    labels = ["wind (m/s)", "electrical power (kW)", "pitch (deg)", "max motor current (A)" if motor else "rotor speed (rpm)",
              "tower-base moment (MN m)"]
    for a, lab in zip(ax, labels, strict=True):
        a.set_ylabel(lab)
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(loc="upper right", fontsize=8)
    ax[-1].set_xlabel("time (s)")
    p1 = folder / f"{stem}_time_series.png"
    fig.tight_layout()
    with atomic_path(p1) as tmp:
        fig.savefig(tmp, dpi=110)
    keys = ["tower_base_del_nm", "lss_del_nm", "blade_root_del_nm"]
    fig = Figure(figsize=(10, 3.5))
    ax = fig.subplots(1, 3)
    for a, k in zip(ax, keys, strict=True):
        vals = [metrics(r)[k] for r in results.values()]
        a.bar(list(results), vals, color=[f"C{i}" for i in range(len(vals))])   # the time series' colours
        a.set_title(k.replace("_del_nm", " DEL (N m)").replace("_", " "))
    fig.tight_layout()
    p2 = folder / f"{stem}_loads.png"
    with atomic_path(p2) as tmp:
        fig.savefig(tmp, dpi=110)
    return [p1, p2]
