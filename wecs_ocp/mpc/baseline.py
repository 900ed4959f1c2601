"""Gain-scheduled PI pitch controller on electrical power (the baseline), with anti-windup.

Design (pole placement on the linearised model at each wind speed, as ROSCO schedules its
pitch loop): at each wind speed V_j above rated, the control model (:mod:`.model`) is
linearised at its rated-power equilibrium with CasADi's exact Jacobians; with the pitch as the
input and the servo removed, the steady gain from pitch to electrical power is
G_j = D - C A^{-1} B (W/rad, negative). This fixed-speed rotor responds to pitch within its
electrical time constant (slip stiffness, about 20 ms), so the loop sees G_j behind the servo's
position loop, a first-order lag tau_s = 1 / K_beta (0.125 s). The PI
``beta_ref = k_p e + k_i int e`` with e = P - P_rated and k_p = tau_s / (|G| lambda_c),
k_i = 1 / (|G| lambda_c) cancels the lag and places the single closed-loop pole at
-1 / lambda_c (the bandwidth). The gains are scheduled on the pitch reference through the
equilibrium pitch of each wind speed.

Anti-windup: the integrator is clamped so that the reference stays within the pitch range
(conditional integration with back-calculation to the clip). The PI drives the turbine's own
servo position loop (``pitch_input="angle"``: the same servo as the MPC, plus its inner loop).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import ParameterError
from .model import ControlModel


@dataclass(frozen=True)
class PiSettings:
    """Baseline settings: ``bandwidth`` (rad/s, the closed-loop pole), ``servo_time_constant`` (s),
    ``winds`` (m/s, the scheduling points), ``sample_time`` (s)."""

    bandwidth: float = 2.0
    servo_time_constant: float = 0.125
    winds: tuple[float, ...] = (13.0, 14.0, 16.0, 18.0, 20.0, 22.0, 24.0)
    sample_time: float = 0.05

    def __post_init__(self) -> None:
        if not (self.bandwidth > 0 and self.servo_time_constant > 0 and self.sample_time > 0 and len(self.winds) >= 2):
            raise ParameterError("PiSettings: bandwidth, servo time constant and sample time must be positive and "
                                 f"at least two scheduling winds given; got {self}")


@dataclass(frozen=True)
class GainSchedule:
    """Pitch (rad), gain G (W/rad), k_p (rad/W), k_i (rad/(W s)) at each scheduling wind (m/s)."""

    wind: np.ndarray
    pitch: np.ndarray
    gain: np.ndarray
    k_p: np.ndarray
    k_i: np.ndarray


def pitch_power_gain(model: ControlModel, wind: float) -> tuple[float, float]:
    """Equilibrium pitch (rad) at rated power and the steady pitch-to-power gain G (W/rad) there."""
    x_eq, v_eq = model.steady_state(wind, power=model.params["rated_power"])
    keep = [model.index(n) for n in ("omega_r", "omega_g", "theta", "x_t", "v_t")]
    i_beta = model.index("pitch")
    xs, beta = ca.SX.sym("x", len(keep)), ca.SX.sym("beta")
    full = ca.SX(np.asarray(x_eq))
    for k, i in enumerate(keep):
        full[i] = xs[k]
    full[i_beta] = beta
    f = model.ode(full, v_eq, wind)[keep]
    p = model.output(full, v_eq, wind)[model.output_index("power")]
    J = ca.Function("lin", [xs, beta], [ca.jacobian(f, xs), ca.jacobian(f, beta), ca.jacobian(p, xs), ca.jacobian(p, beta)])
    A, B, C, D = (np.array(v) for v in J(x_eq[keep], x_eq[i_beta]))
    return float(x_eq[i_beta]), float((D - C @ np.linalg.solve(A, B)).item())


def gain_schedule(model: ControlModel, settings: PiSettings | None = None) -> GainSchedule:
    """The PI gains at each scheduling wind (see the module docstring)."""
    s = settings or PiSettings()
    rows = [pitch_power_gain(model, w) for w in s.winds]
    pitch, gain = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
    lam = 1.0 / s.bandwidth
    k_i = 1.0 / (np.abs(gain) * lam)
    return GainSchedule(wind=np.array(s.winds), pitch=pitch, gain=gain, k_p=s.servo_time_constant * k_i, k_i=k_i)


class GainScheduledPi:
    """The stateful baseline: ``step(power_measured) -> pitch reference`` (rad).

    Parameters
    ----------
    model : ControlModel
        For the gains and the limits.
    settings : PiSettings, optional
    pitch0 : float (rad)
        Initial pitch reference (the integrator starts there: bumpless).
    """

    name = "pi"

    def __init__(self, model: ControlModel, settings: PiSettings | None = None, pitch0: float = 0.0) -> None:
        self.settings = settings or PiSettings()
        self.schedule = gain_schedule(model, self.settings)
        p = model.params
        self.rated, self.lo, self.hi = p["rated_power"], p["pitch_min"], p["pitch_max"]
        self.integral = float(pitch0)
        self.reference = float(pitch0)

    def gains(self, pitch: float) -> tuple[float, float]:
        """(k_p, k_i) scheduled on the pitch (rad), held constant beyond the schedule."""
        sc = self.schedule
        return float(np.interp(pitch, sc.pitch, sc.k_p)), float(np.interp(pitch, sc.pitch, sc.k_i))

    def step(self, power: float) -> float:
        """One sample: the pitch reference from the measured electrical power (W)."""
        e = power - self.rated
        k_p, k_i = self.gains(self.reference)
        integral = self.integral + k_i * e * self.settings.sample_time
        ref = k_p * e + integral
        clipped = min(max(ref, self.lo), self.hi)
        if clipped != ref:   # anti-windup: hold the integrator where the reference just meets the limit
            integral = clipped - k_p * e
        self.integral, self.reference = integral, clipped
        return clipped
