"""The steady power curve from the scheduled trims, and the annual energy for a Rayleigh wind.

Each wind speed is an :func:`~wecs_ocp.linear.trim.operating_point` (pitch 0 below rated, the
rated-power pitch above; warm started from the previous speed). The annual energy production
(AEP) integrates the power curve against the Rayleigh distribution of the given mean speed,
F(v) = 1 - exp(-pi/4 (v / v_mean)^2), each point standing for the bin half-way to its
neighbours; where the trim power is negative (the fixed-speed generator motoring below cut-in)
the turbine is taken as disconnected (zero), and outside the swept range as stopped.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..model.turbine import TurbineModel
from .trim import operating_point

HOURS_PER_YEAR = 8760.0


@dataclass(frozen=True)
class PowerCurve:
    """Arrays over wind_m_s (m/s): power_w (W, electrical), aero_power_w (W), cp (-), thrust_n (N),
    pitch_deg (deg), rotor_speed_rad_s (rad/s); aep_wh (Wh per year) at mean_wind_m_s (m/s)."""

    wind_m_s: np.ndarray
    power_w: np.ndarray
    aero_power_w: np.ndarray
    cp: np.ndarray
    thrust_n: np.ndarray
    pitch_deg: np.ndarray
    rotor_speed_rad_s: np.ndarray
    aep_wh: float
    mean_wind_m_s: float

    def to_dict(self) -> dict[str, object]:
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in self.__dict__.items()}


def rayleigh_cdf(v: np.ndarray, mean: float) -> np.ndarray:
    """Rayleigh cumulative distribution of the wind speed with mean ``mean`` (m/s)."""
    return 1.0 - np.exp(-np.pi / 4.0 * (np.asarray(v) / mean) ** 2)


def annual_energy(wind: np.ndarray, power: np.ndarray, mean_wind: float) -> float:
    """AEP (Wh) of a power curve (W at ``wind`` m/s, ascending) for a Rayleigh wind of ``mean_wind``."""
    v = np.asarray(wind, dtype=float)
    edges = np.concatenate([[v[0] - 0.5 * (v[1] - v[0]) if len(v) > 1 else v[0] - 0.5],
                            0.5 * (v[1:] + v[:-1]),
                            [v[-1] + 0.5 * (v[-1] - v[-2]) if len(v) > 1 else v[0] + 0.5]])
    prob = np.diff(rayleigh_cdf(np.maximum(edges, 0.0), mean_wind))
    return float(HOURS_PER_YEAR * np.sum(np.maximum(power, 0.0) * prob))


def power_curve(model: TurbineModel, winds: Sequence[float], mean_wind: float = 7.5,
                progress: Callable[[int, int], None] | None = None) -> PowerCurve:
    """The scheduled steady power curve over ``winds`` (m/s, ascending) and its AEP.

    Raises
    ------
    ParameterError
        Non-ascending or non-positive winds, or a mean wind not positive.
    TrimError
        A trim failed.
    """
    v = np.asarray(winds, dtype=float)
    if v.size == 0 or np.any(v <= 0) or np.any(np.diff(v) <= 0):
        raise ParameterError(f"power curve: wind speeds must be positive and ascending, got {v.tolist()}")
    if not (np.isfinite(mean_wind) and mean_wind > 0):
        raise ParameterError(f"power curve: the mean wind must be > 0 m/s, got {mean_wind}")
    rows, op = [], None
    for k, w in enumerate(v):
        op = operating_point(model, float(w), guess=op)
        s = op.summary()
        rows.append((s["electrical_power_w"], s["aero_power_w"], s["cp"], s["thrust_n"], s["pitch_deg"],
                     s["rotor_speed_rad_s"]))
        if progress:
            progress(k + 1, len(v))
    a = np.array(rows, dtype=float)
    return PowerCurve(wind_m_s=v, power_w=a[:, 0], aero_power_w=a[:, 1], cp=a[:, 2], thrust_n=a[:, 3],
                      pitch_deg=a[:, 4], rotor_speed_rad_s=a[:, 5], aep_wh=annual_energy(v, a[:, 0], mean_wind),
                      mean_wind_m_s=float(mean_wind))
