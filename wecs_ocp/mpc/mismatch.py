"""Open-loop mismatch of the MPC's control model against the full turbine for a step in wind.

Both start at the same steady state (pitch held, each with its own holding command), the wind
steps from ``wind0`` to ``wind1`` at ``t_step`` (over one sample), the pitch command is held, and
the responses of electrical power, rotor speed and tower-base moment are compared as deviations
from their initial values: relative L2 (control model against the full plant) and the steady
values at the end.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..linear.surface import reference_wind
from ..linear.trim import operating_point
from ..model.turbine import build_model
from ..parameters import Turbine
from .model import control_model
from .plant import ModelPlant, SampledPlant

QUANTITIES = ("power", "rotor_speed", "tower_base_moment")


@dataclass(frozen=True)
class Mismatch:
    """t (s); per quantity the full plant's and the control model's deviations (SI), their
    relative L2 mismatch (-) and the two initial values."""

    t: np.ndarray
    full: dict[str, np.ndarray]
    reduced: dict[str, np.ndarray]
    error: dict[str, float]
    initial_full: dict[str, float]
    initial_reduced: dict[str, float]
    pitch: float


def open_loop_mismatch(turbine: Turbine, *, wind0: float | None = None, wind1: float | None = None,
                       t_step: float = 1.0, t_end: float = 10.0, sample_time: float = 0.05) -> Mismatch:
    """Step ``wind0`` -> ``wind1`` (m/s) with the pitch held at the one that gives rated power at ``wind0``;
    by default from 1 m/s below the turbine's reference wind (:func:`~wecs_ocp.linear.surface.reference_wind`)
    to it."""
    wind1 = reference_wind(turbine) if wind1 is None else wind1
    wind0 = wind1 - 1.0 if wind0 is None else wind0
    op = operating_point(build_model(turbine, "dq"), wind0)
    pitch = op.pitch
    full = SampledPlant(build_model(turbine, "dq", pitch_input="voltage", aero="algebraic"), sample_time)
    reduced = ModelPlant(control_model(turbine), sample_time)
    n = int(round(t_end / sample_time))
    t = sample_time * np.arange(n + 1)
    wind = np.where(t < t_step, wind0, wind1)
    out: dict[str, dict[str, np.ndarray]] = {}
    initial: dict[str, dict[str, float]] = {}
    for label, plant in (("full", full), ("reduced", reduced)):
        x, command = plant.initial_state(wind0, pitch)
        series = {q: np.empty(n + 1) for q in QUANTITIES}
        for k in range(n + 1):
            s = plant.sample(x, command, float(wind[k]))
            for q in QUANTITIES:
                series[q][k] = getattr(s, q)
            if k < n:
                x = plant.step(x, command, float(wind[k]), float(wind[k + 1]))
        initial[label] = {q: float(series[q][0]) for q in QUANTITIES}
        out[label] = {q: series[q] - series[q][0] for q in QUANTITIES}
    error = {q: float(np.linalg.norm(out["reduced"][q] - out["full"][q]) / max(np.linalg.norm(out["full"][q]), 1e-300))
             for q in QUANTITIES}
    return Mismatch(t, out["full"], out["reduced"], error, initial["full"], initial["reduced"], float(pitch))
