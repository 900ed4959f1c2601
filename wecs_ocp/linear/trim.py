"""Steady operating points of an assembled turbine (trim).

The rotor azimuth (and, in the abc frame, the rotor angle and the grid phase) are cyclic
coordinates: their rates are free, every other state derivative is zero. With uniform inflow
and an isotropic rotor every blade then has the same state, so the multi-blade collective
states are constant and the cyclic ones zero: the steady state is an equilibrium of the DAE
at any azimuth (azimuth 0 is used).

The abc model has no fixed point (its currents are 50 Hz waves); its operating point is the
dq twin's mapped to the abc states at grid phase 0 (:func:`dq_to_abc`).

Newton's method with exact CasADi Jacobians and a backtracking line search, from a guess built
by the subsystems: the generator and drivetrain at a slip of -0.1 % (their own steady state),
the blades turning rigidly.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import TrimError
from ..model.drivetrain.testbench import dq_to_abc, drivetrain_on_grid
from ..model.drivetrain.testbench import steady_state as bench_steady_state
from ..model.turbine import TurbineModel, build_model

CYCLIC = (".psi", "generator.theta_m", "grid.phase")


@dataclass(frozen=True)
class OperatingPoint:
    """A steady operating point: wind (m/s), collective pitch (rad), state x, algebraic z and
    input u vectors of ``model.dae``, and the largest state-derivative residual (SI units)."""

    model: TurbineModel
    wind: float
    pitch: float
    x: np.ndarray
    z: np.ndarray
    u: np.ndarray
    residual_norm: float

    def value(self, name: str) -> float:
        """A state, input or output of the model at this point, by name."""
        dae = self.model.dae
        if name in dae._lookup["x"]:
            return float(self.x[dae.index("x", name)])
        if name in dae._lookup["u"]:
            return float(self.u[dae.index("u", name)])
        y = np.array(dae.output_function(0.0, self.x, self.z, self.u, [])).ravel()
        return float(y[dae.index("y", name)])


def input_vector(model: TurbineModel, wind: float, pitch: float, grid_voltage: float = 1.0) -> np.ndarray:
    dae = model.dae
    u = np.zeros(dae.n_u)
    u[dae.index("u", "wind")] = wind
    u[dae.index("u", "grid_voltage")] = grid_voltage
    if model.pitch_input == "angle":
        for name in model.pitch_inputs():
            u[dae.index("u", name)] = pitch
    return u


def cyclic_states(model: TurbineModel) -> list[int]:
    return [i for i, n in enumerate(model.dae.state_names) if n.endswith(CYCLIC[0]) or n in CYCLIC[1:]]


def initial_guess(model: TurbineModel, pitch: float, slip: float = -0.001) -> np.ndarray:
    """Subsystem guess: drivetrain + generator + grid at ``slip``, blades turning rigidly."""
    t = model.turbine
    dae = model.dae
    bench = drivetrain_on_grid(t, "dq", flexible=model.preset.flexible_gearbox)
    xb, _ = bench_steady_state(bench, t, slip, "rotor.torque_aero")
    x = np.zeros(dae.n_x)
    values = dict(zip(bench.state_names, xb, strict=True))
    for i, name in enumerate(dae.state_names):
        if name in values and not name.startswith("rotor."):
            x[i] = values[name]
    omega = values["rotor.omega"]
    x[dae.index("x", model.signals["rotor_speed"])] = omega
    if model.preset.flexible_rotor:
        radius = model.blade.section_radius
        for b in range(1, model.n_blades + 1):
            for i, r in enumerate(radius, start=1):
                x[dae.index("x", f"blade{b}.edge.v{i}")] = omega * r
                x[dae.index("x", f"blade{b}.edge.w{i}")] = omega
    for name in dae.state_names:
        if name.endswith(".pitch") and name.count(".") == 1:
            x[dae.index("x", name)] = pitch
    return x


def steady_state(model: TurbineModel, wind: float, pitch: float = 0.0, *, tol: float = 1e-9,
                 max_iter: int = 50) -> OperatingPoint:
    """The steady operating point at hub-height ``wind`` (m/s) and collective ``pitch`` (rad).

    Raises
    ------
    TrimError
        Newton's method did not converge; the message gives the largest residuals by name.
    """
    if model.preset.frame == "abc":
        twin = build_model(model.turbine, "dq", sections=model.blade.n_sections, pitch_input=model.pitch_input,
                           shear_exponent=model.shear_exponent)
        op = steady_state(twin, wind, pitch, tol=tol, max_iter=max_iter)
        x = dq_to_abc(twin.dae.state_names, model.dae.state_names, op.x, model.turbine)
        return OperatingPoint(model, wind, pitch, x, op.z, input_vector(model, wind, pitch), op.residual_norm)
    dae = model.dae
    u = input_vector(model, wind, pitch)
    cyc = cyclic_states(model)
    free = np.array([i for i in range(dae.n_x) if i not in cyc])
    xf = ca.MX.sym("xf", len(free))
    x_full = ca.MX(dae.n_x, 1)
    for k, i in enumerate(free):
        x_full[int(i)] = xf[k]
    ode = dae.function(0.0, x_full, ca.MX(dae.n_z, 1), u, ca.MX(0, 1))[0][free.tolist()]
    F = ca.Function("residual", [xf], [ode, ca.jacobian(ode, xf)])
    xk = initial_guess(model, pitch)[free]
    scale = _state_scale(model)[free]
    r = np.array(F(xk)[0]).ravel()
    for _ in range(max_iter):
        norm = np.max(np.abs(r) * scale)
        if norm < tol:
            break
        r_, J = (np.array(v) for v in F(xk))
        step = np.linalg.lstsq(J, -r_.ravel(), rcond=None)[0] if not np.all(np.isfinite(J)) else np.linalg.solve(J, -r_.ravel())
        alpha = 1.0
        while alpha > 1e-4:
            trial = xk + alpha * step
            r_trial = np.array(F(trial)[0]).ravel()
            if np.all(np.isfinite(r_trial)) and np.max(np.abs(r_trial) * scale) < (1 - 1e-4 * alpha) * norm:
                break
            alpha *= 0.5
        xk, r = trial, r_trial
    norm = float(np.max(np.abs(r) * scale))
    if not norm < tol:
        worst = np.argsort(-np.abs(r) * scale)[:5]
        names = ", ".join(f"{dae.state_names[free[i]]} ({r[i]:.3g})" for i in worst)
        raise TrimError(f"{dae.name}: no steady state found at {wind} m/s, pitch {np.degrees(pitch):.2f} deg "
                        f"(Newton stopped at scaled residual {norm:.3g}); largest residuals: {names}")
    x = np.zeros(dae.n_x)
    x[free] = xk
    return OperatingPoint(model, float(wind), float(pitch), x, np.zeros(dae.n_z), u, float(np.max(np.abs(r))))


def _state_scale(model: TurbineModel) -> np.ndarray:
    """Residual weights: 1 / (typical rate) so that one tolerance fits all states (SI)."""
    return np.ones(model.dae.n_x)
