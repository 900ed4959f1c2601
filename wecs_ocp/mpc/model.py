"""The MPC's control model: a small, smooth ODE built from the turbine's parameters and sub-models.

The ``control`` preset (rigid rotor with the section BEM as rootfinder nodes, the tower's first
fore-aft mode, the rigid gearbox between compliant shafts, the dq generator on the grid, the
collective servo) is the reduced turbine; the MPC needs it smoother and less stiff still, so
this model keeps its structure and replaces three parts, each for a measured reason
(``docs/mpc.md``):

- **aerodynamics**: the BEM with the blades' quasi-static elastic torsion as Cp/Ct/Cm surfaces
  over (tip-speed ratio, pitch) (:mod:`.surface`). The rigid blade of the ``control`` preset
  over-predicts the power at 16 m/s, 8 deg by 8 % and its pitch sensitivity by a factor of about
  seven against the ``dq`` plant, whose soft blades twist by 3-5 deg; the surface matches the
  ``dq`` plant's steady torque to 0.1 %.
- **generator**: the quasi-static torque-slip and power-slip curves of the dq generator on the
  grid (:func:`~wecs_ocp.model.drivetrain.testbench.torque_slip_curve`), as the rational
  functions (p0 + p1 s + p2 s^2) / (1 + q1 s + q2 s^2) of the slip s that the steady equivalent
  circuit gives: fitted by linear least squares over -3 % to +1.5 %, they reproduce it to
  rounding (1e-7 N m) and extrapolate as the machine does (polynomials did not, and sent
  IPOPT's trial points astray).
  The stator flux dynamics (50 Hz, lightly damped) are far above the pitch loop's bandwidth.
- **high-speed shaft**: rigid (its stiffness referred to the rotor side, 3.6e10 N m/rad, is a
  thousand times the main shaft's); the gear bodies and the generator rotor are one inertia.

States (SI): ``omega_r`` rotor speed, ``omega_g`` generator-side speed referred to the rotor
side (generator speed / gear ratio), ``theta`` main-shaft twist, ``x_t``, ``v_t`` tower-top
fore-aft deflection and velocity (the first mode of the lumped tower,
:func:`~wecs_ocp.model.structure.reduced.modal_tower_component`), ``current`` (A, each motor),
``pitch_rate`` (rad/s) and ``pitch`` (rad) of the collective servo (:func:`~wecs_ocp.model.pitch.pitch_servo`'s
equations without its voltage and current clips: the MPC keeps inside them). Input: the motor
voltage (V). Parameter: the rotor-effective wind speed (m/s); the inflow is wind minus the
tower-top velocity.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..errors import ParameterError, TrimError
from ..model.drivetrain.gearbox import lumped_inertia
from ..model.drivetrain.generator import synchronous_speed
from ..model.drivetrain.testbench import torque_slip_curve
from ..model.pitch import pitch_servo
from ..model.structure.reduced import modal_tower_component, rigid_rotor_inertia
from ..parameters import Turbine, with_changes
from .surface import AeroSurface, aero_surface

STATES = ("omega_r", "omega_g", "theta", "x_t", "v_t", "current", "pitch_rate", "pitch")
STATE_UNITS = ("rad/s", "rad/s", "rad", "m", "m/s", "A", "rad/s", "rad")
OUTPUTS = ("power", "generator_speed", "tower_top_acc", "tower_base_moment", "lss_torque", "current", "pitch",
           "pitch_rate", "rotor_speed", "aero_torque", "thrust", "tsr")
#: the measurements of the estimator, in this order (SI): generator speed, pitch, motor current,
#: tower-top fore-aft acceleration, electrical power
#: slip range of the generator's fitted torque and power curves: [-range, range / 2] (-)
GENERATOR_SLIP_RANGE = 0.03
MEASUREMENTS = ("generator_speed", "pitch", "current", "tower_top_acc", "power")


@dataclass(frozen=True, eq=False)
class ControlModel:
    """The control model: ``ode(x, u, wind)``, ``outputs(x, u, wind)`` as SX Functions, and its parameters.

    Attributes
    ----------
    turbine : Turbine
    surface : AeroSurface
    ode : ca.Function
        ``(x (8,), u (1,) V, wind (1,) m/s) -> xdot``.
    output : ca.Function
        ``(x, u, wind) -> y`` with :data:`OUTPUTS` in order (SI).
    params : dict
        Inertias, stiffnesses, limits (SI), for documentation and the baseline.
    """

    turbine: Turbine
    surface: AeroSurface
    ode: ca.Function
    output: ca.Function
    params: dict[str, float] = field(default_factory=dict)

    @property
    def nx(self) -> int:
        return len(STATES)

    def index(self, name: str) -> int:
        """Position of a state."""
        if name not in STATES:
            raise ParameterError(f"control model: no state '{name}'; states are {', '.join(STATES)}")
        return STATES.index(name)

    def output_index(self, name: str) -> int:
        if name not in OUTPUTS:
            raise ParameterError(f"control model: no output '{name}'; outputs are {', '.join(OUTPUTS)}")
        return OUTPUTS.index(name)

    def rk4(self, h: float, steps: int) -> ca.Function:
        """One sample of ``steps`` classical Runge-Kutta steps of ``h / steps``: ``(x, u, wind) -> x+`` (SX)."""
        x, u, w = ca.SX.sym("x", self.nx), ca.SX.sym("u"), ca.SX.sym("wind")
        dt = h / steps
        xk = x
        for _ in range(steps):
            k1 = self.ode(xk, u, w)
            k2 = self.ode(xk + dt / 2 * k1, u, w)
            k3 = self.ode(xk + dt / 2 * k2, u, w)
            k4 = self.ode(xk + dt * k3, u, w)
            xk = xk + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return ca.Function("rk4", [x, u, w], [xk], ["x", "u", "wind"], ["xf"])

    def steady_state(self, wind: float, pitch: float | None = None, *, power: float | None = None) -> tuple[np.ndarray, float]:
        """Equilibrium at ``wind`` (m/s): at a given ``pitch`` (rad), or at the pitch that gives ``power`` (W).

        Returns
        -------
        x : (8,) array
            The state.
        voltage : float (V)
            The motor voltage that holds the pitch (R i).

        Raises
        ------
        TrimError
            Newton's method did not converge.
        """
        if (pitch is None) == (power is None):
            raise ParameterError("steady_state: give exactly one of pitch or power")
        p = self.params
        z = ca.SX.sym("z", 5)   # omega_r (= omega_g), theta, x_t, current, pitch
        beta = z[4] if power is not None else ca.SX(pitch)
        x = ca.vertcat(z[0], z[0], z[1], z[2], 0, z[3], 0, beta)
        v = p["armature_resistance"] * z[3]
        f = self.ode(x, v, wind)
        eqs = [f[0], f[1], f[4], f[6]]
        eqs.append((self.output(x, v, wind)[0] - power) / 1e5 if power is not None else z[4] - pitch)
        res = ca.Function("res", [z], [ca.vertcat(*eqs)])
        solver = ca.rootfinder("trim", "newton", res, {"error_on_fail": False, "max_iter": 50, "abstol": 1e-9})
        guess = np.array([p["omega_sync"], 1e5 / p["K_ms"], 0.05, 0.0, np.radians(5.0) if pitch is None else pitch])
        zs = np.array(solver(guess)).ravel()
        r = np.array(res(zs)).ravel()
        if not (np.all(np.isfinite(zs)) and np.max(np.abs(r)) < 1e-6):
            raise TrimError(f"control model: no equilibrium at {wind} m/s "
                            + (f"and pitch {np.degrees(pitch):.2f} deg" if pitch is not None else f"and {power / 1e3:.0f} kW")
                            + f" (residual {np.max(np.abs(r)):.3g}); for power, the wind may be below rated")
        xs = np.array([zs[0], zs[0], zs[1], zs[2], 0.0, zs[3], 0.0, zs[4]])
        return xs, float(p["armature_resistance"] * zs[3])


_SURFACES: dict[str, AeroSurface] = {}


def cached_surface(turbine: Turbine) -> AeroSurface:
    """The elastic :func:`~.surface.aero_surface` of a turbine, computed once per turbine definition."""
    key = repr(turbine)
    if key not in _SURFACES:
        _SURFACES[key] = aero_surface(turbine)
    return _SURFACES[key]


def control_model(turbine: Turbine, surface: AeroSurface | None = None) -> ControlModel:
    """Build the control model of ``turbine`` (see the module docstring).

    Parameters
    ----------
    turbine : Turbine
    surface : AeroSurface, optional
        Default: :func:`~.surface.aero_surface` of the turbine, elastic (about 5 s to compute).
    """
    surf = surface or cached_surface(turbine)
    R, rho, B = turbine.rotor_radius, turbine.environment.air_density, turbine.turbine.n_blades
    area = np.pi * R**2
    ratio = turbine.gearbox.ratio
    w_s = synchronous_speed(turbine)
    J_r, D_r = rigid_rotor_inertia(turbine), turbine.hub.damping
    J_g = (turbine.generator.inertia + lumped_inertia(turbine)) * ratio**2
    K, D = turbine.shafts.K_ms, turbine.shafts.D_ms
    blade = turbine.blade
    top_mass = turbine.nacelle.mass + turbine.hub.mass + B * blade.total_mass
    tower = modal_tower_component(turbine, top_mass, turbine.nacelle.tilt_inertia)
    rigid = with_changes(turbine, pitch={"blade_pitch_inertia": turbine.pitch.blade_pitch_inertia
                                         + float(np.sum(blade.torsional_inertia))})
    servo = pitch_servo(rigid, blades=B)
    pp = turbine.pitch
    J_p, B_p = float(servo.meta["inertia"]), float(servo.meta["friction"])

    slips = np.linspace(-GENERATOR_SLIP_RANGE, 0.5 * GENERATOR_SLIP_RANGE, 91)
    curve = torque_slip_curve(turbine, slips)
    c_torque, fit_torque = _rational_fit(slips, curve["torque_nm"])
    c_power, _ = _rational_fit(slips, curve["power_w"])

    def torque_e(slip: ca.SX) -> ca.SX:
        return _rational(c_torque, slip)

    def power_e(slip: ca.SX) -> ca.SX:
        return _rational(c_power, slip)

    x, u, wind = ca.SX.sym("x", len(STATES)), ca.SX.sym("u"), ca.SX.sym("wind")
    w_r, w_g, theta, x_t, v_t, cur, rate, beta = (x[i] for i in range(len(STATES)))
    v_rel = wind - v_t
    lam = w_r * R / v_rel
    cp, ct, cm = surf.casadi()(lam, beta)
    q = 0.5 * rho * area * v_rel**2
    q_aero, thrust, moment = q * v_rel * cp / w_r, q * ct, q * R * cm
    shaft = K * theta + D * (w_r - w_g)
    slip = (w_s - ratio * w_g) / w_s
    t_gen = -torque_e(slip) * ratio     # torque_e is ON the generator rotor, positive with rotation
    tower_ode = ca.substitute(tower.ode, ca.vertcat(tower.x, tower.u), ca.vertcat(x_t, v_t, thrust))
    tower_y = ca.substitute(tower.y, ca.vertcat(tower.x, tower.u), ca.vertcat(x_t, v_t, thrust))
    emf = pp.motor_constant * pp.gear_ratio * rate
    ode = ca.vertcat((q_aero - shaft - D_r * w_r) / J_r,
                     (shaft - t_gen) / J_g,
                     w_r - w_g,
                     tower_ode,
                     (u - pp.armature_resistance * cur - emf) / pp.armature_inductance,
                     (B * pp.gear_ratio * pp.motor_constant * cur - B_p * rate + B * moment) / J_p,
                     rate)
    y = ca.vertcat(power_e(slip), ratio * w_g, tower_y[tower.index("y", "top_fa.acceleration")],
                   tower_y[tower.index("y", "base_fa.moment")], shaft, cur, beta, rate, w_r, q_aero, thrust, lam)
    params = {"J_rotor": J_r, "J_generator_side": J_g, "K_ms": K, "D_ms": D, "omega_sync": w_s / ratio,
              "modal_mass": float(tower.meta["modal_mass"]), "tower_frequency_hz": float(tower.meta["frequency_hz"]),
              "pitch_inertia": J_p, "pitch_friction": B_p, "armature_resistance": pp.armature_resistance,
              "voltage_limit": pp.voltage_limit, "current_limit": pp.current_limit, "pitch_min": pp.pitch_min,
              "pitch_max": pp.pitch_max, "pitch_rate_limit": pp.pitch_rate_limit,
              "rated_power": turbine.turbine.rated_power, "generator_fit_error_nm": float(fit_torque)}
    return ControlModel(turbine=turbine, surface=surf,
                        ode=ca.Function("control_ode", [x, u, wind], [ode], ["x", "u", "wind"], ["xdot"]),
                        output=ca.Function("control_y", [x, u, wind], [y], ["x", "u", "wind"], ["y"]), params=params)


def _rational_fit(s: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, float]:
    """Coefficients (p0, p1, p2, q1, q2) of y = (p0 + p1 s + p2 s^2) / (1 + q1 s + q2 s^2) and the largest error."""
    A = np.column_stack([np.ones_like(s), s, s**2, -y * s, -y * s**2])
    c = np.linalg.lstsq(A, y, rcond=None)[0]
    return c, float(np.max(np.abs(_rational(c, s) - y)))


def _rational(c: np.ndarray, s: ca.SX | np.ndarray) -> ca.SX | np.ndarray:
    return (c[0] + c[1] * s + c[2] * s**2) / (1 + c[3] * s + c[4] * s**2)
