"""Time-series figures of a run, after the paper's Figs. 37-48."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..results import TimeSeries


def _panel(ax, s: TimeSeries, names: list[str], labels: list[str], scale: float = 1.0) -> None:
    for n, lab in zip(names, labels, strict=True):
        if n in s:
            ax.plot(s.t, s[n] * scale, label=lab, lw=1.0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")


def run_figures(model, s: TimeSeries, out: Path, prefix: str = "") -> list[Path]:
    """Write the figures of one run into ``out``; returns their paths."""
    out.mkdir(parents=True, exist_ok=True)
    sig = model.signals
    B = model.n_blades
    paths: list[Path] = []

    def save(fig: Figure, name: str) -> None:
        p = out / f"{prefix}{name}.png"
        fig.savefig(p, dpi=110)
        paths.append(p)

    n = model.blade.n_sections
    fig = Figure(figsize=(9, 7), layout="constrained")
    axs = fig.subplots(3, 1, sharex=True)
    for ax, key, unit, title in zip(axs, ("f_axial", "f_tangential", "m_pitch"), ("kN", "kN", "kN m"),
                                    ("axial force", "tangential force", "pitching moment (eq. 39)"), strict=True):
        _panel(ax, s, model.section_names(1, key), [f"section {i}" for i in range(1, n + 1)], 1e-3)
        ax.set_ylabel(f"{title} ({unit})")
    axs[0].set_title("Blade 1 aerodynamic loads (cf. paper Figs. 37, 43)")
    axs[-1].set_xlabel("time (s)")
    save(fig, "forces")

    fig = Figure(figsize=(9, 5), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    _panel(ax1, s, [sig["lss_torque"]], ["low-speed shaft"], 1e-3)
    ax1.set_ylabel("torque (kN m)")
    _panel(ax2, s, [sig["hss_torque"]], ["high-speed shaft"], 1e-3)
    ax2.set_ylabel("torque (kN m)")
    ax2.set_xlabel("time (s)")
    ax1.set_title("Shaft torques (cf. paper Figs. 38, 44)")
    save(fig, "torques")

    fig = Figure(figsize=(9, 4.5), layout="constrained")
    ax = fig.add_subplot()
    _panel(ax, s, ["derived.aero_power", "derived.lss_power", "derived.hss_power", "derived.electrical_power"],
           ["aerodynamic", "main shaft", "high-speed shaft", "generator (electrical)"], 1e-3)
    ax.set_ylabel("power (kW)")
    ax.set_xlabel("time (s)")
    ax.set_title("Powers (cf. paper Figs. 40, 46)")
    save(fig, "powers")

    fig = Figure(figsize=(9, 4.5), layout="constrained")
    ax = fig.add_subplot()
    phases = [n for n in ("generator.i_a", "generator.i_b", "generator.i_c") if n in s]
    if phases:
        _panel(ax, s, phases, ["phase a", "phase b", "phase c"])
        ax.set_ylabel("stator current (A)")
    else:
        _panel(ax, s, [sig["stator_current"]], ["RMS phase current (dq model)"])
        ax.set_ylabel("stator current, RMS (A)")
    ax.set_xlabel("time (s)")
    ax.set_title("Stator currents (cf. paper Figs. 39, 45)")
    save(fig, "currents")

    fig = Figure(figsize=(9, 6), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    _panel(ax1, s, ["derived.tower_top_deflection", *([sig["tower_top_ss"]] if "tower_top_ss" in sig else [])],
           ["tower top, fore-aft", *(["tower top, side-side"] if "tower_top_ss" in sig else [])])
    ax1.set_ylabel("deflection (m)")
    if "derived.blade_tip_deflection" in s:
        _panel(ax2, s, [sig[f"blade{b}_tip_flap"] for b in range(1, B + 1)] + ["derived.blade_tip_deflection_with_tower"],
               [f"blade {b} tip, flapwise" for b in range(1, B + 1)] + ["blade 1 tip incl. tower"])
        ax2.set_ylabel("deflection (m)")
    ax2.set_xlabel("time (s)")
    ax1.set_title("Deflections (cf. paper Figs. 42, 47)")
    save(fig, "deflections")

    fig = Figure(figsize=(9, 3.5), layout="constrained")
    ax = fig.add_subplot()
    _panel(ax, s, [sig["gearbox_vibration"]], ["ring-housing joint"], 1e3)
    ax.set_ylabel("displacement (mm)")
    ax.set_xlabel("time (s)")
    ax.set_title("Gearbox vibration (cf. paper Figs. 42, 48)")
    save(fig, "gearbox")

    fig = Figure(figsize=(9, 3.5), layout="constrained")
    ax = fig.add_subplot()
    _panel(ax, s, ["input.wind"], ["hub-height wind"])
    ax.set_ylabel("wind (m/s)")
    ax.set_xlabel("time (s)")
    save(fig, "wind")
    return paths


def cp_figure(turbine, pitches_deg: tuple[float, ...] = (-2.0, 0.0, 2.0, 5.0, 10.0)) -> Figure:
    """Cp-lambda of the rigid rotor at several pitch angles, with the paper's maximum."""
    from ..model.aero.rotor import rotor_performance
    tsr = np.linspace(1.0, 16.0, 76)
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    for p in pitches_deg:
        perf = rotor_performance(turbine, tsr, np.radians(p), 8.0)
        ax.plot(tsr, np.asarray(perf.cp).ravel(), label=f"pitch {p:g} deg")
    ax.plot([7.0], [0.42], "k*", ms=10, label="paper: Cp max 0.42 at lambda 7")
    ax.set_ylim(-0.1, 0.6)
    ax.set_xlabel("tip-speed ratio lambda (-)")
    ax.set_ylabel("power coefficient Cp (-)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Cp-lambda, NACA 4415 rotor (cf. paper Figs. 30, 41)")
    return fig
