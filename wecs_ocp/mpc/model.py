"""The MPC's control model: a small, smooth ODE built from the turbine's parameters and sub-models.

The ``control`` preset (rigid rotor with the section BEM as rootfinder nodes, the tower's first
fore-aft mode, the rigid gearbox between compliant shafts, the dq generator on the grid, the
collective servo) is the reduced turbine; the MPC needs it smoother, and the soft blades of the
paper need two blade modes it does not have, so this model keeps its structure, replaces or
simplifies three parts and adds two, each for a measured reason (``docs/mpc.md``):

- **aerodynamics**: the BEM with the blades' quasi-static elastic torsion as Cp/Ct/Cm surfaces
  over (tip-speed ratio, pitch) (:mod:`.surface`). The rigid blade of the ``control`` preset
  over-predicts the power at 16 m/s, 8 deg by 8 % and its pitch sensitivity by a factor of about
  seven against the ``dq`` plant, whose soft blades twist by 3-5 deg; the surface matches the
  ``dq`` plant's steady torque to 0.1 %.
- **generator**: the dq induction machine of the ``dq`` preset with its stator transients
  neglected (psi_s' = 0 in the synchronous frame: the "third-order" model of power-system
  stability studies, Kundur 1994, sec. 7.2): the stator fluxes follow algebraically from the
  grid voltage and the rotor fluxes, and the rotor fluxes psi_dr, psi_qr stay states. The stator
  modes (50 Hz, 5 1/s damping) are far above the pitch loop; the rotor flux (time constant
  L'/R_r L_s = 0.34 s against a slip frequency of up to 3 rad/s) is not: it makes the
  generator's torque a spring and a damper on the shaft, which with the soft blades sets the
  0.39 Hz mode below. The steady state is the dq machine's exactly. (Sessions 1-3 used the
  quasi-static torque-slip curve: a pure damper, which locked the generator side and put the
  drivetrain mode at 1.34 Hz.)
- **drivetrain**: as in the ``control`` preset's rigid gearbox, one torsional spring on the
  low-speed side with the static series stiffness of the main shaft, the meshes and the stage
  shafts (:func:`~wecs_ocp.model.drivetrain.gearbox.equivalent_lss_stiffness`, 6.6e6 N m/rad,
  5.5 times softer than the main shaft alone, which sessions 1-3 used), and the high-speed shaft
  rigid (3.6e10 N m/rad referred to the rotor side); the gear bodies and the generator rotor
  are one inertia.

And it adds one part the ``control`` preset does not have:

- **collective edge mode**: the rigid rotor carries the blades' first edgewise mode
  (:func:`~wecs_ocp.model.structure.reduced.blade_mode`, clamped at the root, at the synchronous
  rotor speed), one collective modal coordinate q (tip edge deflection, m) coupled with the
  rotation psi through the mass matrix::

      [J_r    B c ] [psi'']   [Q_a - T_shaft - D_r psi'  ]
      [B c    B m ] [q''  ] = [rho_e Q_a - B (k q + d q')]

  J_r the rigid rotor's inertia, c, m, k, d the mode's coupling, mass, stiffness and damping.
  The aerodynamic torque Q_a acts through the section forces f_i: its generalised force on q
  is sum f_i phi_i = rho_e Q_a with rho_e = sum f_i phi_i / sum f_i r_i, the load shape taken
  from the BEM at 16 m/s and rated power; the rotor speed the aerodynamics sees is the
  load-weighted psi' + rho_e q', so that Q_a (psi' + rho_e q') is exactly the power of the
  section forces. The soft blades of the paper's Table A1 put this mode, with the drivetrain,
  at 0.39 Hz in the ``dq`` plant, where it dominates the pitch-to-power response (21 times its
  steady gain at 16 m/s, ``docs/mpc.md``); the rigid rotor put the drivetrain mode at 1.34 Hz.
- **collective flap mode**: in the same way the blades' first flapwise mode rides on the tower
  top's fore-aft translation x_t (mass matrix [[m_t, B c_f], [B c_f, B m_f]], c_f = sum m_i phi_i;
  the tower's modal mass m_t already holds the blades' mass), loaded by rho_f T with
  rho_f = sum fa_i phi_i / sum fa_i from the BEM's axial section forces, and the inflow is
  wind - v_t - rho_f q_f'. With the soft blades the dq plant's collective flap and tower modes
  are coupled at 0.80 and 1.05 Hz; without it the pitch-to-power phase above the 0.39 Hz
  resonance lagged the plant's by 20-75 deg at 0.45-0.7 Hz and the MPC, which acts on that
  resonance, went into a 0.45 Hz limit cycle against the dq plant.

States (SI): ``omega_r`` hub (rigid-rotor) speed, ``omega_g`` generator-side speed referred to
the rotor side (generator speed / gear ratio), ``theta`` main-shaft twist, ``edge_q``,
``edge_v`` the collective edge mode's tip deflection (m, in the direction of rotation) and its
rate, ``psi_dr``, ``psi_qr`` the generator's rotor fluxes (Wb, synchronous frame), ``x_t``, ``v_t``
tower-top fore-aft deflection and velocity (the first mode of the lumped tower,
:func:`~wecs_ocp.model.structure.reduced.modal_tower_component`), ``flap_q``, ``flap_v`` the
collective flap mode's tip deflection (m, downwind) and its rate, ``current`` (A, each
motor), ``pitch_rate`` (rad/s) and ``pitch`` (rad) of the collective servo
(:func:`~wecs_ocp.model.pitch.pitch_servo`'s equations without its voltage and current clips: the
MPC keeps inside them). Input: the motor voltage (V). Parameter: the rotor-effective wind speed
(m/s); the inflow is wind minus the load-weighted downwind velocity of the blades.

Energy: :meth:`ControlModel.energy` is the stored energy (kinetic, blade, shaft and tower strain);
its rate equals the aerodynamic power less the dissipation and the generator's air-gap power
(test ``tests/mpc/test_model.py``).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import casadi as ca
import control
import numpy as np

from ..errors import ParameterError, TrimError
from ..model.drivetrain.gearbox import equivalent_lss_stiffness, lumped_inertia
from ..model.drivetrain.generator import synchronous_speed
from ..model.pitch import pitch_servo
from ..model.structure.reduced import BladeMode, blade_mode, modal_tower_component, rigid_rotor_inertia
from ..parameters import Turbine, with_changes
from .surface import AeroSurface, aero_surface, quasi_static_solver

STATES = ("omega_r", "omega_g", "theta", "edge_q", "edge_v", "psi_dr", "psi_qr", "x_t", "v_t", "flap_q", "flap_v",
          "current", "pitch_rate", "pitch")
STATE_UNITS = ("rad/s", "rad/s", "rad", "m", "m/s", "Wb", "Wb", "m", "m/s", "m", "m/s", "A", "rad/s", "rad")
#: typical deviations of the states from :attr:`ControlModel.nominal` (SI), the NMPC's scaling
STATE_SCALE = (0.01, 0.01, 4e-3, 0.3, 0.3, 0.03, 0.03, 0.1, 0.1, 0.3, 0.3, 10.0, 0.1, 0.3)
OUTPUTS = ("power", "generator_speed", "tower_top_acc", "tower_base_moment", "lss_torque", "current", "pitch",
           "pitch_rate", "rotor_speed", "aero_torque", "thrust", "tsr", "aero_power", "dissipation", "airgap_power",
           "servo_power")
#: the measurements of the estimator, in this order (SI): generator speed, pitch, motor current,
#: tower-top fore-aft acceleration, electrical power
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
    energy : ca.Function
        ``x -> E`` (J): the stored energy. Its rate is ``aero_power + servo_power - dissipation
        - airgap_power`` (outputs).
    params : dict
        Inertias, stiffnesses, limits (SI), for documentation and the baseline.
    nominal : (12,) array
        The steady state at rated power and :data:`LOAD_SHAPE_WIND` (the NMPC's scaling offset).
    """

    turbine: Turbine
    surface: AeroSurface
    ode: ca.Function
    output: ca.Function
    energy: ca.Function
    params: dict[str, float] = field(default_factory=dict)
    nominal: np.ndarray | None = None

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

    def linear(self, wind: float, pitch: float) -> control.StateSpace:
        """The model linearised (exact Jacobians) at its equilibrium at ``wind`` (m/s) and ``pitch``
        (rad): input the motor voltage (V), outputs :data:`OUTPUTS`, states :data:`STATES`."""
        x0, v0 = self.steady_state(wind, pitch=pitch)
        x, u = ca.SX.sym("x", self.nx), ca.SX.sym("u")
        f, y = self.ode(x, u, wind), self.output(x, u, wind)
        jac = ca.Function("linearisation", [x, u], [ca.jacobian(f, x), ca.jacobian(f, u), ca.jacobian(y, x), ca.jacobian(y, u)])
        A, B, C, D = (np.array(m) for m in jac(x0, v0))
        return control.ss(A, B, C, D, inputs=["voltage"], outputs=list(OUTPUTS), states=list(STATES))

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
        x : (14,) array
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
        z = ca.SX.sym("z", 9)   # omega_r (= omega_g), theta, edge_q, psi_dr, psi_qr, x_t, flap_q, current, pitch
        beta = z[8] if power is not None else ca.SX(pitch)
        x = ca.vertcat(z[0], z[0], z[1], z[2], 0, z[3], z[4], z[5], 0, z[6], 0, z[7], 0, beta)
        v = p["armature_resistance"] * z[7]
        f = self.ode(x, v, wind)
        eqs = [f[self.index(n)] for n in ("omega_r", "omega_g", "edge_v", "psi_dr", "psi_qr", "v_t", "flap_v", "pitch_rate")]
        eqs.append((self.output(x, v, wind)[0] - power) / 1e5 if power is not None else z[8] - pitch)
        res = ca.Function("res", [z], [ca.vertcat(*eqs)])
        solver = ca.rootfinder("trim", "newton", res, {"error_on_fail": False, "max_iter": 50, "abstol": 1e-9})
        psi0 = (self.nominal[[self.index("psi_dr"), self.index("psi_qr")]] if self.nominal is not None
                else _rotor_flux_guess(self.turbine))
        guess = np.array([p["omega_sync"], 1e5 / p["K_ms"], 0.0, *psi0, 0.05, 0.0, 0.0,
                          np.radians(5.0) if pitch is None else pitch])
        zs = np.array(solver(guess)).ravel()
        r = np.array(res(zs)).ravel()
        if not (np.all(np.isfinite(zs)) and np.max(np.abs(r)) < 1e-6):
            raise TrimError(f"control model: no equilibrium at {wind} m/s "
                            + (f"and pitch {np.degrees(pitch):.2f} deg" if pitch is not None else f"and {power / 1e3:.0f} kW")
                            + f" (residual {np.max(np.abs(r)):.3g}); for power, the wind may be below rated")
        xs = np.array([zs[0], zs[0], zs[1], zs[2], 0.0, zs[3], zs[4], zs[5], 0.0, zs[6], 0.0, zs[7], 0.0, zs[8]])
        return xs, float(p["armature_resistance"] * zs[7])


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
    K, D = equivalent_lss_stiffness(turbine), turbine.shafts.D_ms   # the rigid gearbox's, as in the control preset
    blade = turbine.blade
    top_mass = turbine.nacelle.mass + turbine.hub.mass + B * blade.total_mass
    tower = modal_tower_component(turbine, top_mass, turbine.nacelle.tilt_inertia)
    rigid = with_changes(turbine, pitch={"blade_pitch_inertia": turbine.pitch.blade_pitch_inertia
                                         + float(np.sum(blade.torsional_inertia))})
    servo = pitch_servo(rigid, blades=B)
    pp = turbine.pitch
    J_p, B_p = float(servo.meta["inertia"]), float(servo.meta["friction"])

    edge, flap = (blade_mode(turbine, family, w_s / ratio) for family in ("edge", "flap"))
    rho_e, rho_f = _load_shape_ratios(turbine, surf, edge, flap)
    M_rot = np.array([[J_r, B * edge.coupling], [B * edge.coupling, B * edge.modal_mass]])
    m_t, k_t, d_t = (float(tower.meta[k]) for k in ("modal_mass", "modal_stiffness", "modal_damping"))
    M_fa = np.array([[m_t, B * flap.coupling], [B * flap.coupling, B * flap.modal_mass]])

    x, u, wind = ca.SX.sym("x", len(STATES)), ca.SX.sym("u"), ca.SX.sym("wind")
    w_r, w_g, theta, q_e, v_e, psi_dr, psi_qr, x_t, v_t, q_f, v_f, cur, rate, beta = (x[i] for i in range(len(STATES)))
    v_rel = wind - v_t - rho_f * v_f    # the load-weighted downwind speed of the blade sections
    w_aero = w_r + rho_e * v_e           # the load-weighted speed of the blade sections over their radius
    lam = w_aero * R / v_rel
    cp, ct, cm = surf.casadi()(lam, beta)
    q = 0.5 * rho * area * v_rel**2
    q_aero, thrust, moment = q * v_rel * cp / w_aero, q * ct, q * R * cm
    shaft = K * theta + D * (w_r - w_g)
    gen = _generator_without_stator_transients(turbine, ca.vertcat(psi_dr, psi_qr), ratio * w_g)
    t_gen = -gen["torque"] * ratio     # gen["torque"] is ON the generator rotor, positive with rotation
    k_f, d_f = B * flap.stiffness, B * flap.damping
    fa_acc = ca.mtimes(ca.DM(np.linalg.inv(M_fa)),
                       ca.vertcat(thrust - k_t * x_t - d_t * v_t, rho_f * thrust - k_f * q_f - d_f * v_f))
    # the tower base moment by force summation (modal_tower_component's) with the top force less
    # the blades' flapwise inertia forces (their rigid translation is in the tower's modal mass)
    top_force = thrust - B * flap.coupling * fa_acc[1]
    base_moment = -(top_force * float(tower.meta["height"]) - float(tower.meta["base_moment_inertia"]) * fa_acc[0])
    emf = pp.motor_constant * pp.gear_ratio * rate
    k_e, d_e = B * edge.stiffness, B * edge.damping
    rotor_acc = ca.mtimes(ca.DM(np.linalg.inv(M_rot)),
                          ca.vertcat(q_aero - shaft - D_r * w_r, rho_e * q_aero - k_e * q_e - d_e * v_e))
    ode = ca.vertcat(rotor_acc[0],
                     (shaft - t_gen) / J_g,
                     w_r - w_g,
                     v_e,
                     rotor_acc[1],
                     gen["flux_rate"],
                     v_t,
                     fa_acc[0],
                     v_f,
                     fa_acc[1],
                     (u - pp.armature_resistance * cur - emf) / pp.armature_inductance,
                     (B * pp.gear_ratio * pp.motor_constant * cur - B_p * rate + B * moment) / J_p,
                     rate)
    aero_power = q_aero * w_aero + thrust * (v_t + rho_f * v_f) + B * moment * rate
    dissipation = (D_r * w_r**2 + d_e * v_e**2 + D * (w_r - w_g) ** 2 + d_t * v_t**2 + d_f * v_f**2
                   + B * pp.armature_resistance * cur**2 + B_p * rate**2)
    y = ca.vertcat(gen["power"], ratio * w_g, fa_acc[0], base_moment, shaft, cur, beta, rate, w_r, q_aero, thrust, lam,
                   aero_power, dissipation, t_gen * w_g, B * u * cur)
    speeds, fa_speeds = ca.vertcat(w_r, v_e), ca.vertcat(v_t, v_f)
    energy = (0.5 * ca.mtimes([speeds.T, ca.DM(M_rot), speeds]) + 0.5 * k_e * q_e**2 + 0.5 * J_g * w_g**2
              + 0.5 * K * theta**2 + 0.5 * ca.mtimes([fa_speeds.T, ca.DM(M_fa), fa_speeds]) + 0.5 * k_t * x_t**2
              + 0.5 * k_f * q_f**2
              + 0.5 * J_p * rate**2 + 0.5 * B * pp.armature_inductance * cur**2)
    params = {"J_rotor": J_r, "J_generator_side": J_g, "K_ms": K, "D_ms": D, "omega_sync": w_s / ratio,
              "edge_frequency_hz": edge.frequency_hz, "edge_modal_mass": edge.modal_mass,
              "edge_coupling": edge.coupling, "edge_load_ratio": rho_e, "flap_frequency_hz": flap.frequency_hz,
              "flap_modal_mass": flap.modal_mass, "flap_coupling": flap.coupling, "flap_load_ratio": rho_f,
              "modal_mass": float(tower.meta["modal_mass"]), "tower_frequency_hz": float(tower.meta["frequency_hz"]),
              "pitch_inertia": J_p, "pitch_friction": B_p, "armature_resistance": pp.armature_resistance,
              "voltage_limit": pp.voltage_limit, "current_limit": pp.current_limit, "pitch_min": pp.pitch_min,
              "pitch_max": pp.pitch_max, "pitch_rate_limit": pp.pitch_rate_limit,
              "rated_power": turbine.turbine.rated_power}
    model = ControlModel(turbine=turbine, surface=surf,
                         ode=ca.Function("control_ode", [x, u, wind], [ode], ["x", "u", "wind"], ["xdot"]),
                         output=ca.Function("control_y", [x, u, wind], [y], ["x", "u", "wind"], ["y"]),
                         energy=ca.Function("control_energy", [x], [energy], ["x"], ["energy"]), params=params)
    return replace(model, nominal=model.steady_state(LOAD_SHAPE_WIND, power=model.params["rated_power"])[0])


#: wind speed (m/s) of the section load shapes that set the blade modes' aerodynamic coupling
LOAD_SHAPE_WIND = 16.0


def _load_shape_ratios(turbine: Turbine, surf: AeroSurface, edge: BladeMode, flap: BladeMode) -> tuple[float, float]:
    """rho_e = sum ft_i phi_e,i / sum ft_i r_i and rho_f = sum fa_i phi_f,i / sum fa_i with the BEM's
    tangential and axial section forces at :data:`LOAD_SHAPE_WIND` and the pitch of rated power
    (quasi-static torsion included)."""
    omega, wind = surf.omega_ref, LOAD_SHAPE_WIND
    aero_rated = turbine.turbine.rated_power / 0.965   # the electrical efficiency near rated (NmpcController)
    pitches = np.radians(np.arange(0.0, 28.01, 0.25))
    power = np.array([surf.loads(wind, omega, b)["power"] for b in pitches])
    beyond = np.flatnonzero(power < aero_rated)
    if len(beyond) == 0 or beyond[0] == 0:
        raise TrimError(f"control model: no pitch gives rated power at {wind} m/s for the blade modes' load shapes")
    k = beyond[0]   # rated power lies between pitches k-1 and k
    pitch = float(pitches[k - 1] + (pitches[k] - pitches[k - 1]) * (power[k - 1] - aero_rated) / (power[k - 1] - power[k]))
    out = quasi_static_solver(turbine)([wind, omega, pitch], np.zeros(turbine.blade.n_sections))
    f_t, f_a = (np.array(out[i]).ravel() for i in (5, 6))
    return float(f_t @ edge.shape / (f_t @ edge.radius)), float(f_a @ flap.shape / np.sum(f_a))


def _generator_without_stator_transients(turbine: Turbine, psi_r: ca.SX, omega_m: ca.SX) -> dict[str, ca.SX]:
    """The dq machine of :func:`~wecs_ocp.model.drivetrain.generator.induction_generator` with
    psi_s' = 0 on the stiff grid (v = (V_n, 0), no series impedance): the stator equations
    0 = v - R_s i_s - w_s J psi_s with i_s = (L_r psi_s - L_m psi_r) / det are linear in psi_s.

    Returns ``flux_rate`` (psi_r', Wb/s), ``torque`` (N m on the rotor, motor sign) and
    ``power`` (W delivered to the grid) at rotor fluxes ``psi_r`` (Wb) and speed ``omega_m`` (rad/s).
    """
    g, grid = turbine.generator, turbine.grid
    if grid.series_resistance or grid.series_inductance:
        raise ParameterError("control model: the generator's reduced model needs a stiff grid at the terminals "
                             f"(series_resistance and series_inductance 0), got {grid.series_resistance} ohm, "
                             f"{grid.series_inductance} H")
    w_s, p = 2.0 * np.pi * grid.frequency, g.pole_pairs
    L_s, L_r = g.L_ls + g.L_m, g.L_lr + g.L_m
    det = L_s * L_r - g.L_m**2
    a, b, v_d = g.R_s * L_r / det, g.R_s * g.L_m / det, grid.voltage
    # [a, -w_s; w_s, a] psi_s = (v_d + b psi_dr, b psi_qr)
    rhs_d, rhs_q = v_d + b * psi_r[0], b * psi_r[1]
    n2 = a**2 + w_s**2
    psi_s = ca.vertcat(a * rhs_d + w_s * rhs_q, -w_s * rhs_d + a * rhs_q) / n2
    i_s = (L_r * psi_s - g.L_m * psi_r) / det
    i_r = (L_s * psi_r - g.L_m * psi_s) / det
    w_sl = w_s - p * omega_m
    flux_rate = ca.vertcat(-g.R_r * i_r[0] + w_sl * psi_r[1], -g.R_r * i_r[1] - w_sl * psi_r[0])
    return {"flux_rate": flux_rate, "torque": p * (psi_s[0] * i_s[1] - psi_s[1] * i_s[0]), "power": -v_d * i_s[0]}


def _rotor_flux_guess(turbine: Turbine) -> np.ndarray:
    """Rotor fluxes at synchronous speed (no rotor current): psi_r = L_m / L_s psi_s, psi_s from the stator."""
    g = turbine.generator
    L_s = g.L_ls + g.L_m
    psi_s_q = -turbine.grid.voltage / (2.0 * np.pi * turbine.grid.frequency)   # v_d = -w_s psi_qs, R_s neglected
    return np.array([0.0, g.L_m / L_s * psi_s_q])
