"""Extended Kalman filter on the control model, with the rotor-effective wind speed as a state.

Augmented state z = (x, V): the fourteen states of :mod:`.model` and the rotor-effective wind V,
a random walk. Prediction over one sample with the held voltage: x+ = F(x, u, V) (CasADi's
fixed-step Runge-Kutta integrator, ``rk``, ten steps), V+ = V; covariance P+ = A P A^T + Q with
A = dF/dz (exact, CasADi). Update with the measurements of :data:`~.model.MEASUREMENTS` the model has
(:attr:`~.model.ControlModel.measurements`: generator speed, pitch, motor current (a DC servo's),
tower-top fore-aft acceleration, electrical power).

The process noise is given per state in physical terms (:attr:`EkfSettings.process_std`): the
blade modes' deflection rates relative to the body they ride on and the generator speed referred
to the rotor side. The model's states are the modes' absolute modal velocities and the
generator's own speed, a linear map of those (:meth:`~.model.ControlModel.physical_map`), and
the covariances are mapped with it (the filter is invariant under a linear change of coordinates).

The wind is observable through the power (and the tower acceleration): at a fixed rotor speed
the electrical power is the aerodynamic torque less the losses, so the filter's wind is the
speed at which the control model's surface gives the measured power: it absorbs the model's
power error too (the model's offset-free correction, as a disturbance state does).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..errors import ParameterError
from .model import MEASUREMENTS, ControlModel

#: default process noise per sample (SI): speeds, the shaft twist, the blade modes' tip
#: deflections and their rates relative to the rotor (edge) and the tower top (flap), the tower
#: top, the rotor fluxes, the servo
PROCESS_STD = {"rotor_speed": 1e-3, "collective_edge": 1e-3, "collective_edge_rate": 1e-3, "collective_flap": 1e-3,
               "collective_flap_rate": 1e-3, "tower_top_fa_deflection": 1e-4, "tower_top_fa_velocity": 1e-3,
               "pitch_current": 0.5, "pitch_rate": 1e-3, "pitch": 1e-4, "shaft_twist": 1e-5, "rotor_flux_d": 1e-4,
               "rotor_flux_q": 1e-4, "generator_speed": 1e-3, "electromagnetic_torque": 10.0}

#: default measurement noise of the sensors whose noise does not scale with the turbine: generator
#: speed (rad/s), pitch (rad), tower-top acceleration (m/s^2)
SENSOR_STD = {"generator_speed": 0.05, "pitch": 1e-3, "tower_top_acc": 0.02}
#: default measurement noise of the motor current, a fraction of the drive's current limit (-)
CURRENT_STD_RATIO = 1 / 120
#: default measurement noise of the electrical power, a fraction of the rated power (-): the model
#: error it stands for (see :class:`EkfSettings`) scales with the power
POWER_STD_RATIO = 2 / 15


def measurement_std(model: ControlModel) -> tuple[float, ...]:
    """The default measurement noise (SI) of the model's measurements
    (:attr:`~.model.ControlModel.measurements`) for ``model``'s turbine: :data:`SENSOR_STD`,
    :data:`CURRENT_STD_RATIO` x the current limit, :data:`POWER_STD_RATIO` x the rated power (0.5 A
    and 1e5 W on the paper's turbine)."""
    p = model.params
    values = {**SENSOR_STD, "power": POWER_STD_RATIO * p["rated_power"]}
    if "current" in model.measurements:
        values["current"] = CURRENT_STD_RATIO * p["current_limit"]
    return tuple(float(values[m]) for m in model.measurements)


@dataclass(frozen=True)
class EkfSettings:
    """Noise settings (standard deviations, SI units per sample).

    Attributes
    ----------
    process_std : dict
        Process noise per sample of each state of the control model (by its role), in the physical
        terms of the module docstring.
    wind_std : float (m/s)
        Random-walk step of the wind per sample (default 0.05 m/s). Tuning (16 m/s seed 1 and
        20 m/s seed 1, 60 s, dq plant, ``studies/mpc_tuning.py``): with the
        power limit at 1.3 x rated and w_power 10, w_tower 0.3, 0.04 m/s gave power RMS errors
        -28 / -46 % against the PI, 0.06 m/s -40 / -55 %, with pitch travel -10 / -11 % and
        -1 / -4 %; the estimate's lag is most of the persistence MPC's power error. The filter's wind absorbs
        every power error of the control model. With a rigid-rotor control model (no
        0.39 Hz edge-drivetrain resonance): at 0.1 m/s per sample the estimate followed that
        resonance and the MPC fed it back (14 m/s, 30 s, seed 1, dq plant: power RMS error
        165 kW against 124 kW at 0.02 m/s). With the flexible model, 0.04 m/s gave the same
        power error as 0.02 m/s (110 kW) with more pitch travel (68 against 58 deg).
    measurement_std : tuple, optional
        One per measurement of the control model (:attr:`~.model.ControlModel.measurements`):
        generator speed (rad/s), pitch (rad), current (A, a DC servo's), tower-top acceleration
        (m/s^2), power (W); default :func:`measurement_std` of the control model. The power's (1e5 W on the paper's
        turbine) is not sensor noise: the dq plant's electrical power carries content
        above 5 Hz that the control model does not (the stator flux and the high edge/drivetrain
        modes; 99 % of the one-sample prediction error of the MPC's model, 14 m/s, and 42 % of
        the power's variance as sampled at 20 Hz); with 3e4 W the filter fitted it and its wind
        estimate jumped (14 m/s, seed 1, 30 s: power RMS error 115 kW, pitch travel 68 deg, tower
        DEL 2.06 MN m; with 1e5 W: 110 kW, 58 deg, 1.75 MN m).
    rk4_steps : int
        Runge-Kutta steps per sample of the prediction.
    """

    process_std: dict[str, float] = field(default_factory=lambda: dict(PROCESS_STD))
    wind_std: float = 0.05
    measurement_std: tuple[float, ...] | None = None
    rk4_steps: int = 10

    def __post_init__(self) -> None:
        given = () if self.measurement_std is None else self.measurement_std
        if self.measurement_std is not None and not 1 <= len(given) <= len(MEASUREMENTS):
            raise ParameterError(f"EkfSettings: expected one measurement standard deviation per measurement (at most "
                                 f"{len(MEASUREMENTS)}: {', '.join(MEASUREMENTS)}), got {len(given)}")
        if min(*self.process_std.values(), self.wind_std, *given) <= 0:
            raise ParameterError("EkfSettings: every standard deviation must be positive")


class ExtendedKalmanFilter:
    """EKF of the control model (see the module docstring).

    Parameters
    ----------
    model : ControlModel
    sample_time : float (s)
    x0 : (14,) array; wind0 : float (m/s)
        Initial estimate.
    settings : EkfSettings, optional
    """

    name = "ekf"

    def __init__(self, model: ControlModel, sample_time: float, x0: np.ndarray, wind0: float,
                 settings: EkfSettings | None = None) -> None:
        s = settings or EkfSettings()
        self.model, self.settings = model, s
        nx = model.nx
        missing = sorted(set(model.state_roles) - set(s.process_std))
        if missing:
            raise ParameterError(f"EkfSettings: no process noise for the state role(s) {', '.join(missing)}")
        if s.measurement_std is not None and len(s.measurement_std) != len(model.measurements):
            raise ParameterError(f"EkfSettings: the control model measures {', '.join(model.measurements)}; expected "
                                 f"{len(model.measurements)} measurement standard deviations, got {len(s.measurement_std)}")
        z, u = ca.MX.sym("z", nx + 1), ca.MX.sym("u")
        F = ca.integrator("ekf_sample", "rk", {"x": z, "p": u, "ode": ca.vertcat(model.ode(z[:nx], u, z[nx]), 0)},
                          0.0, sample_time, {"number_of_finite_elements": s.rk4_steps})
        zn = F(x0=z, p=u)["xf"]
        rows = [model.output_index(n) for n in model.measurements]
        y = model.output(z[:nx], u, z[nx])[rows]
        self._predict = ca.Function("ekf_predict", [z, u], [zn, ca.jacobian(zn, z)])
        self._measure = ca.Function("ekf_measure", [z, u], [y, ca.jacobian(y, z)])
        self.z = np.concatenate([np.asarray(x0, dtype=float), [wind0]])
        T = np.eye(nx + 1)
        T[:nx, :nx] = model.physical_map()
        q = np.diag(np.square([s.process_std[r] for r in model.state_roles]))
        self.P = T @ np.block([[100 * q, np.zeros((nx, 1))], [np.zeros((1, nx)), np.ones((1, 1))]]) @ T.T
        self.Q = T @ np.block([[q, np.zeros((nx, 1))], [np.zeros((1, nx)), s.wind_std**2 * np.ones((1, 1))]]) @ T.T
        self.R = np.diag(np.square(s.measurement_std if s.measurement_std is not None else measurement_std(model)))

    @property
    def state(self) -> np.ndarray:
        return self.z[:-1].copy()

    @property
    def wind(self) -> float:
        return float(self.z[-1])

    def update(self, measurement: np.ndarray, u: float) -> None:
        """Correct with the measurements (:attr:`~.model.ControlModel.measurements`) at the current
        instant (``u``: the pitch input applied)."""
        y, H = (np.array(v) for v in self._measure(self.z, u))
        S = H @ self.P @ H.T + self.R
        K = np.linalg.solve(S, H @ self.P).T
        self.z = self.z + K @ (np.asarray(measurement, dtype=float) - y.ravel())
        I_KH = np.eye(len(self.z)) - K @ H
        self.P = I_KH @ self.P @ I_KH.T + K @ self.R @ K.T   # Joseph form
        self.z[-1] = max(self.z[-1], 1.0)

    def predict(self, u: float) -> None:
        """Propagate over one sample with the voltage ``u`` held."""
        zn, A = (np.array(v) for v in self._predict(self.z, u))
        self.z = zn.ravel()
        self.P = A @ self.P @ A.T + self.Q
