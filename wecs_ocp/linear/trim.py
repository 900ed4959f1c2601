"""Steady operating points of an assembled turbine (trim).

The rotor azimuth (and, in the abc frame, the rotor angle and the grid phase) are cyclic
coordinates: their rates are free, every other state derivative is zero. With uniform inflow
and an isotropic rotor every blade then has the same state, so the multi-blade collective
states are constant and the cyclic ones zero: the steady state is an equilibrium of the DAE
at any azimuth (azimuth 0 is used). With wind shear the inflow is periodic and there is no
equilibrium; :func:`wecs_ocp.linear.periodic.periodic_steady_state` finds the periodic orbit
by collocation over one revolution.

The abc model has no fixed point (its currents are 50 Hz waves); its operating point is the
dq twin's mapped to the abc states at grid phase 0 (:func:`dq_to_abc`).

Settings (:func:`steady_state`):

- a collective pitch angle: the ``pitch_ref`` inputs (``pitch_input="angle"``) or, with the
  motor voltages as inputs (``"voltage"``), the pitch states held and the voltages solved for;
- a power target (``power=`` W): the collective pitch is an unknown and the electrical power
  an equation; :func:`operating_point` schedules it (pitch 0 below rated, rated power above);
- a prescribed rotor speed (``rotor_speed=`` rad/s): the generator decoupled, see below.

A variable-speed turbine's operating point is the one its control law holds
(:func:`controlled_trim`, which :func:`operating_point` calls for it): the torque law or TSR
tracking below rated, the speed limits, the rated torque with the pitch solved above.

Newton's method with exact CasADi Jacobians and a backtracking line search, from a guess built
by the subsystems: the generator and drivetrain at a slip of -0.1 % (their own steady state),
the blades turning rigidly. Above rated the pitch is first marched towards feather with fixed-pitch trims (warm started,
steps of 0.5 to 6 degrees by a secant estimate) until the power falls below the target, so
that the joint solve starts next to the feather-side root.

Prescribed rotor speed (the Campbell sweep over rotor speed, "generator decoupled"): the hub
speed is fixed, the hub's own equation and the drivetrain, generator and grid states are left
out of the solve (they only act on the structure through the hub speed); the result holds the
rotor, tower and pitch servos in equilibrium at that speed.

The solver reads the signals' tags (:class:`~wecs_ocp.model.component.Signal`), not their
names: the cyclic states are the family ``cyclic``, the decoupled ones the families of
:data:`~wecs_ocp.model.component.DECOUPLED_FAMILIES`, and the rotor speed, pitch angles, edgewise
velocities and inputs are found by role.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.sparse as sps

from ..cache import Cache
from ..errors import ParameterError, TrimError
from ..guards import check_finite
from ..model.assembly import Dae
from ..model.component import DECOUPLED_FAMILIES
from ..model.drivetrain.testbench import drivetrain_on_grid
from ..model.turbine import TurbineModel, build_model
from ..parameters import RatioDrivetrainParams, Turbine, VariableSpeedGeneratorParams
from .bench import dq_to_abc
from .bench import steady_state as bench_steady_state
from .newton import newton as _newton
from .newton import sparse as _sparse

#: Weight of the power equation in the residual norm (1/W): 1e-9 scaled is 1 mW.
POWER_SCALE = 1e-6
#: Residual of the intermediate fixed-pitch trims of the pitch march (the final solve is tight).
MARCH_TOL = 1e-6


class TrimFailure(TrimError):
    """A trim that did not converge: ``status`` (solver status text) and ``residuals``
    (the largest scaled residuals, name -> value)."""

    def __init__(self, message: str, status: str, residuals: dict[str, float]) -> None:
        super().__init__(message)
        self.status = status
        self.residuals = residuals


@dataclass(frozen=True)
class OperatingPoint:
    """A steady operating point: wind (m/s), collective pitch (rad), state x, algebraic z and
    input u vectors of ``model.dae``, and the largest state-derivative residual (SI units).

    ``power_target`` (W) is set when the pitch was solved for a power; ``rotor_speed`` (rad/s)
    when the rotor speed was prescribed (generator decoupled); ``iterations`` counts Newton steps.
    """

    model: TurbineModel
    wind: float
    pitch: float
    x: np.ndarray
    z: np.ndarray
    u: np.ndarray
    residual_norm: float
    power_target: float | None = None
    rotor_speed: float | None = None
    iterations: int = 0
    meta: dict[str, object] = field(default_factory=dict)

    def value(self, name: str) -> float:
        """A state, input or output of the model at this point, by name."""
        dae = self.model.dae
        if name in dae._lookup["x"]:
            return float(self.x[dae.index("x", name)])
        if name in dae._lookup["u"]:
            return float(self.u[dae.index("u", name)])
        return float(self.outputs()[dae.index("y", name)])

    def outputs(self) -> np.ndarray:
        """Every DAE output at this point (SI, ``model.dae.output_names``)."""
        dae = self.model.dae
        return np.array(dae.output_function(0.0, self.x, self.z, self.u, [])).ravel()

    def summary(self) -> dict[str, object]:
        """The scalar quantities of ``wecs-ocp trim`` (SI, angles in degrees where named so).

        Keys: wind_m_s, rotor_speed_rad_s, generator_speed_rad_s, slip (None without an induction
        generator), pitch_deg, lss_torque_nm,
        hss_torque_nm, aero_power_w, electrical_power_w, thrust_n, cp, tsr, axial_induction (per
        section of blade 1; empty for the reduced preset's surface), residual_norm.
        """
        model, dae = self.model, self.model.dae
        y = self.outputs()
        sig = model.signals

        def out(name: str) -> float:
            return float(y[dae.index("y", name)])

        t = model.turbine
        omega = out(sig["rotor_speed"])
        aero, thrust = 0.0, 0.0
        lumped = "aero_power" in sig   # a rotor-lumped aerodynamics (the reduced preset's surface)
        if lumped:
            aero, thrust = out(sig["aero_power"]), out(sig["thrust"])
        for b in range(1, model.n_blades + 1) if not lumped else ():
            ft = np.array([out(n) for n in model.section_names(b, "f_tangential")])
            vt = np.array([out(n) for n in model.section_names(b, "v_tangential")])
            fa = np.array([out(n) for n in model.section_names(b, "f_axial")])
            aero += float(ft @ vt)
            thrust += float(fa.sum())
        v = self.wind
        area = np.pi * t.rotor_radius**2
        q = 0.5 * t.environment.air_density * area
        return {
            "wind_m_s": v, "rotor_speed_rad_s": omega, "generator_speed_rad_s": out(sig["generator_speed"]),
            "slip": out(sig["slip"]) if "slip" in sig else None, "pitch_deg": float(np.degrees(self.pitch)),
            "lss_torque_nm": out(sig["lss_torque"]), "hss_torque_nm": out(sig["hss_torque"]),
            "aero_power_w": aero, "electrical_power_w": out(sig["electrical_power"]), "thrust_n": thrust,
            "cp": aero / (q * v**3), "tsr": omega * t.rotor_radius / v,
            "axial_induction": [] if lumped else [out(n) for n in model.section_names(1, "a")],
            "residual_norm": self.residual_norm,
        }


def input_vector(model: TurbineModel, wind: float, pitch: float, grid_voltage: float = 1.0,
                 generator_torque: float = 0.0) -> np.ndarray:
    """The DAE input vector: ``wind`` (m/s), every pitch reference at ``pitch`` (rad) when the
    servos take angles (voltages 0 otherwise), ``grid_voltage`` (per unit) where the model has a
    grid, the ``generator_torque_ref`` (N m) where it has a torque-commanded generator."""
    dae = model.dae
    u = np.zeros(dae.n_u)
    u[dae.role("u", "wind")] = wind
    for role, value in (("grid_voltage", grid_voltage), ("generator_torque_ref", generator_torque)):
        if dae.find("u", role=role):
            u[dae.role("u", role)] = value
    if model.pitch_input == "angle":
        for name in model.pitch_inputs():
            u[dae.index("u", name)] = pitch
    return u


def cyclic_states(model: TurbineModel) -> list[int]:
    """Positions of the cyclic states (family ``cyclic``: azimuth, rotor angle, grid phase)."""
    return model.dae.find("x", family="cyclic")


def decoupled_states(model: TurbineModel) -> list[int]:
    """Positions of the states a prescribed rotor speed decouples (drivetrain, generator, grid)."""
    return sorted(i for family in DECOUPLED_FAMILIES for i in model.dae.find("x", family=family))


def pitch_states(model: TurbineModel) -> list[int]:
    """Positions of the pitch-angle states of the servos (role ``pitch``)."""
    return model.dae.find("x", role="pitch")


def _matching_states(source: Dae, target: Dae) -> list[tuple[int, int]]:
    """(source, target) positions of the drivetrain and generator states (but the rotor speed) that
    two models share: the same family, the same name inside the component and the same unit (the
    components' own names may differ, e.g. by a prefix). A reduced drivetrain or generator shares
    only some of the bench's states; the others start from zero."""
    pairs = []
    for family in DECOUPLED_FAMILIES:
        known = {source.states[i].name.split(".", 1)[1]: i for i in source.find("x", family=family)
                 if source.states[i].role != "rotor_speed"}
        for j in target.find("x", family=family):
            s = target.states[j]
            i = known.get(s.name.split(".", 1)[1])
            if s.role != "rotor_speed" and i is not None and source.states[i].unit == s.unit:
                pairs.append((i, j))
    return pairs


def initial_guess(model: TurbineModel, pitch: float, slip: float = -0.001, rotor_speed: float | None = None) -> np.ndarray:
    """Subsystem guess: drivetrain + generator + grid at ``slip``, blades turning rigidly (at
    ``rotor_speed`` (rad/s) when given, else the rotor speed of that slip). A torque-commanded
    generator's drivetrain turns rigidly at ``rotor_speed`` (default: the rated speed) unloaded."""
    t = model.turbine
    dae = model.dae
    i_omega = dae.role("x", "rotor_speed")
    if t.generator.kind == "variable-speed":
        omega = variable_speed_parts(t)[1].rated_speed / t.drivetrain.ratio if rotor_speed is None else rotor_speed
        x = variable_speed_guess(model, omega, 0.0)
    else:
        bench = drivetrain_on_grid(t, "dq", flexible=model.preset.flexible_gearbox)
        xb, _ = bench_steady_state(bench, t, slip, "rotor.torque_aero")   # the bench's own names
        x = np.zeros(dae.n_x)
        for i, j in _matching_states(bench, dae):
            x[j] = xb[i]
        omega = xb[bench.index("x", "rotor.omega")] if rotor_speed is None else rotor_speed
    x[i_omega] = omega
    for name, per_speed in model.meta.get("rigid_rotation", {}).items():   # states that turn with the rotor
        x[dae.index("x", name)] = per_speed * omega
    radius = model.blade.section_radius
    for b in range(1, model.n_blades + 1):   # the edgewise velocities are absolute: Omega r and Omega
        edge = dae.find("x", role="edge_velocity", blade=b)
        if edge:   # a flexible blade
            x[edge] = omega * radius
            x[dae.find("x", role="edge_slope_rate", blade=b)] = omega
    for i in pitch_states(model):
        x[i] = pitch
    return x


@dataclass(frozen=True, eq=False)
class _Problem:
    """The residual of one kind of trim as CasADi Functions of the unknowns."""

    free: np.ndarray          # state positions solved for
    rows: np.ndarray          # state-derivative rows that must vanish
    u_free: np.ndarray        # input positions solved for (pitch voltages)
    residual: ca.Function     # (v, beta, x_fix, u_fix) -> (r, dr/dv)
    power: ca.Function | None  # (w, x_fix, u_fix, P) -> (r, dr/dw), w = [v; beta]
    names: list[str]
    pitch_in_v: np.ndarray    # 1 where an unknown is a pitch-angle state (a pitch change moves it along)


_CACHE: Cache[_Problem] = Cache(16)


def _problem(model: TurbineModel, prescribed_speed: bool) -> _Problem:
    return _CACHE.get((model, prescribed_speed), lambda: _new_problem(model, prescribed_speed))


def _new_problem(model: TurbineModel, prescribed_speed: bool) -> _Problem:
    dae = model.dae
    names = dae.state_names
    cyc = set(cyclic_states(model))
    pitch_x = pitch_states(model)
    held = set(cyc)
    if prescribed_speed:
        held |= {dae.role("x", "rotor_speed")} | set(decoupled_states(model))
    rows = np.array([i for i in range(dae.n_x) if i not in held], dtype=int)
    if model.pitch_input == "voltage":
        held_x = held | set(pitch_x)
        u_free = np.array([dae.index("u", n) for n in model.pitch_inputs()], dtype=int)
        pitch_u: list[int] = []
    else:
        held_x = held
        u_free = np.zeros(0, dtype=int)
        pitch_u = [dae.index("u", n) for n in model.pitch_inputs()]
    free = np.array([i for i in range(dae.n_x) if i not in held_x], dtype=int)

    n_xu = len(free) + len(u_free)
    n_v = n_xu + dae.n_z
    v = ca.MX.sym("v", n_v)
    beta = ca.MX.sym("beta")
    x_fix, u_fix = ca.MX.sym("x_fix", dae.n_x), ca.MX.sym("u_fix", dae.n_u)
    Sx = ca.DM(ca.Sparsity.triplet(dae.n_x, n_v, free.tolist(), list(range(len(free)))), 1.0)
    Su = ca.DM(ca.Sparsity.triplet(dae.n_u, n_v, u_free.tolist(), list(range(len(free), n_xu))), 1.0)
    ex = np.zeros(dae.n_x)
    ex[pitch_x if model.pitch_input == "voltage" else []] = 1.0
    eu = np.zeros(dae.n_u)
    eu[pitch_u] = 1.0
    x = x_fix + ca.mtimes(Sx, v) + ca.DM(ex) * beta
    u = u_fix + ca.mtimes(Su, v) + ca.DM(eu) * beta
    z = v[n_xu:]
    f = dae.function(0.0, x, z, u, ca.MX(0, 1))
    ode = ca.vertcat(f[0][rows.tolist()], f[1])
    power = None
    if "electrical_power" in model.signals:
        # one symbolic Jacobian for both problems (building it is most of a large model's trim setup)
        P = ca.MX.sym("P")
        y = dae.output_function(0.0, x, z, u, ca.MX(0, 1))[dae.index("y", model.signals["electrical_power"])]
        r = ca.vertcat(ode, POWER_SCALE * (y - P))
        J = ca.jacobian(r, ca.vertcat(v, beta))
        residual = ca.Function("trim_residual", [v, beta, x_fix, u_fix], [ode, J[:ode.shape[0], :n_v]])
        power = ca.Function("trim_power", [v, beta, x_fix, u_fix, P], [r, J])
    else:
        residual = ca.Function("trim_residual", [v, beta, x_fix, u_fix], [ode, ca.jacobian(ode, v)])
    unknown_names = [names[i] for i in free] + [dae.input_names[i] for i in u_free] + dae.algebraic_names
    pitch_in_v = np.zeros(n_v)
    pitch_in_v[[k for k, i in enumerate(free) if i in pitch_x]] = 1.0
    return _Problem(free=free, rows=rows, u_free=u_free, residual=residual, power=power, names=unknown_names,
                    pitch_in_v=pitch_in_v)


def _fail(model: TurbineModel, what: str, status: str, r: np.ndarray, names: list[str]) -> TrimFailure:
    worst = np.argsort(-np.abs(r))[:5]
    residuals = {names[i]: float(r[i]) for i in worst}
    listed = ", ".join(f"{n} ({v:.3g})" for n, v in residuals.items())
    return TrimFailure(f"{model.dae.name}: no steady state found {what}: Newton stopped ({status}) at residual "
                       f"{np.max(np.abs(r)):.3g}; largest residuals: {listed}. Try a pitch or wind closer to a "
                       "converged point, or operating_point() for the scheduled pitch", status, residuals)


def steady_state(model: TurbineModel, wind: float, pitch: float = 0.0, *, power: float | None = None,
                 rotor_speed: float | None = None, tol: float = 1e-9, max_iter: int = 50,
                 guess: OperatingPoint | None = None) -> OperatingPoint:
    """The steady operating point at hub-height ``wind`` (m/s).

    Parameters
    ----------
    model : TurbineModel
        Any preset; the abc preset is trimmed on its dq twin and mapped.
    wind : float (m/s)
        Hub-height wind, > 0 (the BEM needs an axial inflow; use a small value, e.g. 0.01 m/s,
        for "no wind").
    pitch : float (rad)
        Collective pitch; with ``power`` the first guess of the pitch.
    power : float (W), optional
        Electrical power target: the collective pitch is solved for (towards feather).
    rotor_speed : float (rad/s), optional
        Prescribed rotor speed with the generator decoupled (see the module docstring).
    tol : float
        Newton stops when the largest state-derivative residual (SI) is below it.
    guess : OperatingPoint, optional
        A nearby operating point of the same model to start from (sweeps).

    Raises
    ------
    ParameterError
        Wind not positive, or a power target together with a prescribed rotor speed.
    TrimError
        (:class:`TrimFailure`) Newton did not converge; the message and ``.residuals`` give the
        largest residuals by name, ``.status`` the solver status.
    """
    check_finite("trim: pitch", pitch, hint="give the collective pitch in rad")
    for label, value in (("power target", power), ("rotor speed", rotor_speed)):
        if value is not None:
            check_finite(f"trim: {label}", value)
    if not (np.isfinite(wind) and wind > 0):
        raise ParameterError(f"trim: wind must be > 0 m/s (the BEM needs an axial inflow), got {wind}; "
                             "use a small value such as 0.01 m/s for still air")
    if power is not None and rotor_speed is not None:
        raise ParameterError("trim: give a power target or a prescribed rotor speed, not both")
    if model.preset.frame == "abc":
        twin = build_model(model.turbine, "dq", sections=model.blade.n_sections, pitch_input=model.pitch_input,
                           shear_exponent=model.shear_exponent, prefix=str(model.meta.get("prefix", "")),
                           aero=model.aero)   # the same algebraic variables
        op = steady_state(twin, wind, pitch, power=power, rotor_speed=rotor_speed, tol=tol, max_iter=max_iter)
        x = dq_to_abc(twin.dae.state_names, model.dae.state_names, op.x, model.turbine)
        u = input_vector(model, wind, op.pitch)
        u[[model.dae.index("u", n) for n in model.dae.input_names]] = op.u
        return OperatingPoint(model, wind, op.pitch, x, op.z, u, op.residual_norm, power, rotor_speed, op.iterations)
    prob = _problem(model, rotor_speed is not None)
    dae = model.dae
    if guess is not None and guess.model is model:
        x_fix = guess.x.copy()
        u_fix = guess.u.copy()
        u_fix[dae.role("u", "wind")] = wind
        beta = guess.pitch if power is not None else pitch
    else:
        x_fix = initial_guess(model, pitch, rotor_speed=rotor_speed)
        u_fix = input_vector(model, wind, pitch)
        beta = pitch
    if rotor_speed is not None:
        x_fix[dae.role("x", "rotor_speed")] = rotor_speed
        if guess is None:
            x_fix[dae.find("x", role="edge_slope_rate")] = rotor_speed
    z0 = guess.z if guess is not None and guess.model is model else _algebraic_guess(model, x_fix, u_fix)
    v0 = np.concatenate([x_fix[prob.free], u_fix[prob.u_free], z0])
    if guess is not None and power is None:   # the servos' pitch states move with the new pitch
        v0 += (pitch - guess.pitch) * prob.pitch_in_v
    x_fix[prob.free] = 0.0
    u_fix[prob.u_free] = 0.0
    pitch_u = [dae.index("u", n) for n in model.pitch_inputs()] if model.pitch_input == "angle" else []
    u_fix[pitch_u] = 0.0
    x_fix[pitch_states(model) if model.pitch_input == "voltage" else []] = 0.0
    names = [dae.state_names[i] for i in prob.rows] + [f"0 = alg({n})" for n in dae.algebraic_names]

    def fixed(b: float) -> Callable[[np.ndarray], tuple[np.ndarray, sps.csc_matrix]]:
        def fun(v: np.ndarray) -> tuple[np.ndarray, sps.csc_matrix]:
            r, J = prob.residual(v, b, x_fix, u_fix)
            return np.array(r).ravel(), _sparse(J)
        return fun

    what = f"at {wind:g} m/s, pitch {np.degrees(beta):.2f} deg"
    v, r, its, status = _newton(fixed(beta), v0, tol, max_iter)
    if status != "converged":
        raise _fail(model, what, status, r, names)
    if power is not None:
        v, beta, r, n2, status = _power_trim(model, prob, v, beta, x_fix, u_fix, power, tol, max_iter)
        its += n2
        if status != "converged":
            raise _fail(model, f"at {wind:g} m/s for {power / 1e3:.1f} kW", status, r, names + ["electrical power"])
    x = x_fix.copy()
    u = u_fix.copy()
    n_x = len(prob.free)
    x[prob.free] = v[:n_x]
    u[prob.u_free] = v[n_x:n_x + len(prob.u_free)]
    z = v[n_x + len(prob.u_free):]
    u[pitch_u] = beta
    x[pitch_states(model) if model.pitch_input == "voltage" else []] = beta
    f = dae.function(0.0, x, z, u, [])
    res = np.concatenate([np.array(f[0]).ravel()[prob.rows], np.array(f[1]).ravel()])
    return OperatingPoint(model, float(wind), float(beta), x, z, u, float(np.max(np.abs(res))) if res.size else 0.0,
                          power, rotor_speed, its)


def _algebraic_guess(model: TurbineModel, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """A first value of the algebraic variables: the DAE's own guess where it has one, else 0."""
    dae = model.dae
    if dae.n_z == 0:
        return np.zeros(0)
    guess_fn = getattr(dae, "algebraic_guess", None)
    if guess_fn is None:
        return np.zeros(dae.n_z)
    return np.array(guess_fn(0.0, x, np.zeros(dae.n_z), u, [])).ravel()


def _power_trim(model: TurbineModel, prob: _Problem, v: np.ndarray, beta: float, x_fix: np.ndarray, u_fix: np.ndarray,
                target: float, tol: float, max_iter: int) -> tuple[np.ndarray, float, np.ndarray, int, str]:
    """March the pitch towards feather until the power is below ``target``, then solve jointly."""
    power_fn = prob.power
    if power_fn is None:
        raise ParameterError(f"{model.dae.name}: the model has no electrical power output for a power target")

    def power_residual(v_: np.ndarray, b: float) -> float:
        return float(np.array(power_fn(v_, b, x_fix, u_fix, target)[0])[-1, 0]) / POWER_SCALE

    its = 0
    excess = power_residual(v, beta)
    limit = model.turbine.pitch.pitch_max
    lo, hi = np.radians(0.5), np.radians(6.0)
    step = np.radians(2.0)
    prev = (v, beta, excess)
    while excess > 0 and beta < limit:
        trial = min(beta + step, limit)

        def fun(v_: np.ndarray, b: float = trial) -> tuple[np.ndarray, sps.csc_matrix]:
            r, J = prob.residual(v_, b, x_fix, u_fix)
            return np.array(r).ravel(), _sparse(J)

        slope_v = (v - prev[0]) / (beta - prev[1]) if beta != prev[1] else prob.pitch_in_v
        v_new, r, n, status = _newton(fun, v + (trial - beta) * slope_v, MARCH_TOL, max_iter)
        its += n
        if status != "converged":
            return v, beta, r, its, f"pitch march at {np.degrees(trial):.1f} deg: {status}"
        prev = (v, beta, excess)
        v, beta = v_new, trial
        excess = power_residual(v, beta)
        slope = (excess - prev[2]) / (beta - prev[1])
        if slope < 0:   # secant estimate of the pitch that meets the target, a little beyond it
            step = float(np.clip(-1.2 * excess / slope, lo, hi))
    if excess > 0:
        return v, beta, np.array([excess * POWER_SCALE]), its, "power target not reached at the largest pitch"
    if prev[1] != beta and prev[2] > 0:   # linear interpolation between the bracket ends
        s = prev[2] / (prev[2] - excess)
        v, beta = prev[0] + s * (v - prev[0]), prev[1] + s * (beta - prev[1])

    def joint(w: np.ndarray) -> tuple[np.ndarray, sps.csc_matrix]:
        r, J = power_fn(w[:-1], w[-1], x_fix, u_fix, target)
        return np.array(r).ravel(), _sparse(J)

    w, r, n, status = _newton(joint, np.append(v, beta), tol, max_iter)
    return w[:-1], float(w[-1]), r, its + n, status


def operating_point(model: TurbineModel, wind: float, *, rated_power: float | None = None,
                    guess: OperatingPoint | None = None, tol: float = 1e-9) -> OperatingPoint:
    """The scheduled operating point: pitch 0 where the power at pitch 0 is below rated, else the
    pitch (towards feather) that holds the rated electrical power. A variable-speed turbine's is the
    one its control law holds (:func:`controlled_trim`).

    Parameters
    ----------
    rated_power : float (W), optional
        Default ``turbine.turbine.rated_power`` (750 kW).
    """
    if model.turbine.generator.kind == "variable-speed":
        if rated_power is not None:
            raise ParameterError("operating_point: a variable-speed turbine's rated power is its controller's VS_RtPwr; "
                                 "leave rated_power out")
        return controlled_trim(model, wind, guess=guess, tol=tol)
    rated = model.turbine.turbine.rated_power if rated_power is None else rated_power
    above = guess if guess is not None and guess.power_target is not None else None
    try:
        op = steady_state(model, wind, 0.0, tol=tol, guess=guess if above is None else None)
    except TrimFailure:
        if above is None:
            raise
        # pitch 0 has no steady state (a pitch drive at its current limit, holding a stalled, bent blade);
        # a point above rated is the guess: the power trim from it
        return steady_state(model, wind, above.pitch, power=rated, tol=tol, guess=above)
    if op.value(model.signals["electrical_power"]) <= rated:
        return op
    start = above if above is not None else op
    return steady_state(model, wind, start.pitch, power=rated, tol=tol, guess=start)


# ---- the controlled trim of a variable-speed turbine -----------------------------------------

#: The operating regions of :func:`controlled_trim`: the torque law k omega_g^2 at the minimum
#: pitch, the generator speed held at a limit (VS_MinOMSpd, VS_RefSpd) or the TSR-tracking target
#: by the torque at the minimum pitch, and above rated the rated torque or power with the speed
#: held at PC_RefSpd by the pitch.
REGIONS = ("torque law", "minimum speed", "tsr tracking", "rated speed", "above rated")


def variable_speed_parts(turbine: Turbine) -> tuple[RatioDrivetrainParams, VariableSpeedGeneratorParams]:
    """The ratio drivetrain and the torque-commanded generator of a variable-speed turbine.

    Raises
    ------
    ParameterError
        Another drivetrain or generator kind.
    """
    d, g = turbine.drivetrain, turbine.generator
    if not (isinstance(d, RatioDrivetrainParams) and isinstance(g, VariableSpeedGeneratorParams)):
        raise ParameterError(f"{turbine.name}: expected a 'ratio' drivetrain and a 'variable-speed' generator, got "
                             f"'{d.kind}' and '{g.kind}'; the controlled trim is for a torque-commanded turbine")
    return d, g


def variable_speed_guess(model: TurbineModel, rotor_speed: float, torque: float) -> np.ndarray:
    """States of a torque-commanded turbine turning rigidly at ``rotor_speed`` (rad/s) with the
    generator torque ``torque`` (N m): the gear's speed, the LSS twist N T / K that carries it,
    the blades' edgewise velocities Omega r (the modal rotor's ``rigid_rotation`` states); every
    other state zero (pitch states included)."""
    dae, d = model.dae, variable_speed_parts(model.turbine)[0]
    x = np.zeros(dae.n_x)
    x[dae.role("x", "rotor_speed")] = rotor_speed
    x[dae.role("x", "generator_speed")] = d.ratio * rotor_speed
    x[dae.find("x", family="generator")] = torque
    x[[i for i in dae.find("x", family="drivetrain") if dae.states[i].unit == "rad"]] = d.ratio * torque / d.torsional_stiffness
    for name, per_speed in model.meta.get("rigid_rotation", {}).items():   # the modal rotor's edge velocity
        x[dae.index("x", name)] = per_speed * rotor_speed
    radius = model.blade.section_radius
    for b in range(1, model.n_blades + 1):
        edge = dae.find("x", role="edge_velocity", blade=b)
        if edge:   # a flexible blade
            x[edge] = rotor_speed * radius
            x[dae.find("x", role="edge_slope_rate", blade=b)] = rotor_speed
    return x


@dataclass(frozen=True, eq=False)
class _Controlled:
    """The state-derivative residual with the generator torque T (its state and its command: the
    converter's lag at rest, its row left out) and the collective pitch beta as arguments, and the
    generator speed and electrical power: (v, T, beta, x_fix, u_fix) ->
    (r, dr/dv, dr/dT, dr/dbeta, omega_g, d omega_g/d(v, T, beta), P_e)."""

    free: np.ndarray
    rows: np.ndarray
    torque: np.ndarray        # the generator torque state, set to T
    fun: ca.Function
    names: list[str]


def _controlled_problem(model: TurbineModel) -> _Controlled:
    dae = model.dae
    gen = dae.find("x", family="generator")   # the torque is T itself: its lag at rest, the command's clip out of the way
    held = set(cyclic_states(model)) | set(gen)
    rows = np.array([i for i in range(dae.n_x) if i not in held], dtype=int)
    n_v = len(rows) + dae.n_z
    v, T, beta = ca.MX.sym("v", n_v), ca.MX.sym("T"), ca.MX.sym("beta")
    x_fix, u_fix = ca.MX.sym("x_fix", dae.n_x), ca.MX.sym("u_fix", dae.n_u)
    Sx = ca.DM(ca.Sparsity.triplet(dae.n_x, n_v, rows.tolist(), list(range(len(rows)))), 1.0)
    eu = np.zeros(dae.n_u)
    eu[[dae.index("u", n) for n in model.pitch_inputs()]] = 1.0
    et = np.zeros(dae.n_u)
    et[dae.role("u", "generator_torque_ref")] = 1.0
    eg = np.zeros(dae.n_x)
    eg[gen] = 1.0
    x = x_fix + ca.mtimes(Sx, v) + ca.DM(eg) * T
    u = u_fix + ca.DM(eu) * beta + ca.DM(et) * T
    z = v[len(rows):]
    f = dae.function(0.0, x, z, u, ca.MX(0, 1))
    r = ca.vertcat(f[0][rows.tolist()], f[1])
    y = dae.output_function(0.0, x, z, u, ca.MX(0, 1))
    omega_g = y[dae.index("y", model.signals["generator_speed"])]
    p_e = y[dae.index("y", model.signals["electrical_power"])]
    J = ca.jacobian(ca.vertcat(r, omega_g), ca.vertcat(v, T, beta))   # one symbolic Jacobian for both
    n_r = r.shape[0]
    fun = ca.Function("controlled_trim", [v, T, beta, x_fix, u_fix], [r, J[:n_r, :], omega_g, J[n_r:, :], p_e])
    names = [dae.state_names[i] for i in rows] + [f"0 = alg({n})" for n in dae.algebraic_names]
    return _Controlled(free=rows, rows=rows, torque=np.array(gen, dtype=int), fun=fun, names=names)


_CONTROLLED: Cache[_Controlled] = Cache(4)


@dataclass(frozen=True)
class _Law:
    """The steady control law of a variable-speed turbine, from ``turbine.controller`` (SI)."""

    mode: int                 # VS_ControlMode: 0, 1 the k omega^2 law, 2, 3 TSR tracking
    k: float                  # VS_Rgn2K (N m/(rad/s)^2)
    min_speed: float          # VS_MinOMSpd (rad/s, HSS)
    rated_speed: float        # VS_RefSpd (rad/s, HSS): the torque loop's upper speed
    pitch_speed: float        # PC_RefSpd (rad/s, HSS): the pitch loop's set-point
    rated_torque: float       # the above-rated torque at PC_RefSpd (N m)
    rated_power: float        # VS_RtPwr (W)
    tsr: float                # VS_TSRopt (-)
    min_pitch: Callable[[float], float]   # the minimum pitch at a wind (rad): PC_MinPit or peak shaving


def _law(model: TurbineModel, peak_shaving: bool | None) -> _Law:
    t = model.turbine
    c = t.controller
    if c is None:
        raise ParameterError(f"{t.name}: the controlled trim of a variable-speed turbine needs its control law "
                             "(the [controller] table of the turbine file, ROSCO's DISCON.IN names)")
    mode = 0 if c.VS_ControlMode is None else int(c.VS_ControlMode)
    eff = c.VS_GenEff if c.VS_GenEff is not None else variable_speed_parts(t)[1].efficiency
    const_power = c.VS_ConstPower is None or c.VS_ConstPower == 1
    # ROSCO's above-rated torque: VS_RtPwr / (VS_GenEff omega_g) (VS_ConstPower = 1) or VS_RtTq
    rated_torque = c.VS_RtPwr / (eff * c.PC_RefSpd) if const_power else c.VS_RtTq
    shave = (c.PS_Mode or 0) >= 1 and c.PS_WindSpeeds.size > 0 if peak_shaving is None else peak_shaving
    if shave and c.PS_WindSpeeds.size == 0:
        raise ParameterError(f"{t.name}: peak shaving asked for, but the controller has no PS_WindSpeeds / "
                             "PS_BldPitchMin table; use peak_shaving=False")
    floor = c.PC_MinPit

    def min_pitch(wind: float) -> float:
        # ROSCO's PS_Mode = 1: the minimum pitch is the table's at the estimated wind (here the hub wind)
        return max(floor, float(np.interp(wind, c.PS_WindSpeeds, c.PS_BldPitchMin))) if shave else floor

    return _Law(mode=mode, k=c.VS_Rgn2K, min_speed=c.VS_MinOMSpd, rated_speed=c.VS_RefSpd or c.PC_RefSpd,
                pitch_speed=c.PC_RefSpd, rated_torque=rated_torque, rated_power=c.VS_RtPwr,
                tsr=c.VS_TSRopt or 0.0, min_pitch=min_pitch)


def controlled_trim(model: TurbineModel, wind: float, *, peak_shaving: bool | None = None,
                    tsr_tracking: bool | None = None, guess: OperatingPoint | None = None, tol: float = 1e-8,
                    max_iter: int = 50) -> OperatingPoint:
    """The steady state a variable-speed turbine's control law holds at hub-height ``wind`` (m/s).

    ROSCO's steady state (Abbas et al. 2022, Wind Energ. Sci. 7, 53-73, section 2; the law of
    :mod:`wecs_ocp.control.rosco`), with the laws and limits of ``turbine.controller``:

    - below rated, at the minimum pitch (PC_MinPit, or the peak-shaving table PS_BldPitchMin at
      this wind when PS_Mode >= 1 or ``peak_shaving``): with VS_ControlMode 0 or 1 the torque
      law T = VS_Rgn2K omega_g^2 (Jonkman 2009, section 7.2, region 2); with 2 or 3 the
      generator speed held at the TSR-tracking target VS_TSRopt v N / R. Either is clipped to
      the speed limits VS_MinOMSpd and VS_RefSpd, where the torque holds the speed (the
      transitions, regions 1.5 and 2.5);
    - above rated (where the torque that holds VS_RefSpd would exceed the rated torque): the
      torque VS_RtPwr / (VS_GenEff omega_g) (VS_ConstPower = 1, constant power) or VS_RtTq, and
      the collective pitch solved so that the generator speed is PC_RefSpd.

    ``peak_shaving`` and ``tsr_tracking`` (None: as PS_Mode and VS_ControlMode say) choose the
    minimum-pitch table and the below-rated law against the file's modes.

    Unknowns: every state but the azimuth (the actuators' pitch states included), the torque
    command and, above rated, the pitch; one equation of the law closes the system. Newton
    (:func:`~wecs_ocp.linear.newton.newton`); above rated the pitch is first marched towards
    feather at the rated speed (the torque the unknown) until the torque falls below rated.

    Returns
    -------
    OperatingPoint
        ``meta``: ``region`` (one of :data:`REGIONS`), ``generator_torque`` (N m),
        ``min_pitch`` (rad).

    Raises
    ------
    ParameterError
        Not a variable-speed turbine, no controller table, or a wind that is not positive.
    TrimError
        (:class:`TrimFailure`) Newton did not converge.
    """
    t = model.turbine
    if t.generator.kind != "variable-speed":
        raise ParameterError(f"controlled_trim: {t.name} has a '{t.generator.kind}' generator; the controlled trim is "
                             "for a variable-speed (torque-commanded) one; use operating_point()")
    if not (np.isfinite(wind) and wind > 0):
        raise ParameterError(f"trim: wind must be > 0 m/s (the BEM needs an axial inflow), got {wind}")
    law = _law(model, peak_shaving)
    prob = _CONTROLLED.get(model, lambda: _controlled_problem(model))
    beta0 = law.min_pitch(wind)
    N, R = t.drivetrain.ratio, t.rotor_radius
    tracking = law.mode >= 2 if tsr_tracking is None else tsr_tracking
    if tracking and law.tsr <= 0:
        raise ParameterError(f"{t.name}: TSR tracking needs VS_TSRopt in the [controller] table")
    target = float(np.clip(law.tsr * wind * N / R, law.min_speed, law.rated_speed)) if tracking else law.rated_speed
    # first torque: the k omega^2 law's at the target speed, inside the command's limits (0, T_max), where
    # the clip's derivative is one
    torque = float(np.clip(law.k * target**2, 0.05 * law.rated_torque, 0.95 * law.rated_torque))
    solver = _ControlledSolver(model, prob, wind, tol, max_iter, guess, target / N, torque, beta0)
    warm = solver.warm_above_rated(law.pitch_speed, law.rated_torque, beta0) if solver.warm else None
    if warm is not None:
        return solver.point(warm, "above rated", beta0)
    if tracking:
        region = "tsr tracking" if law.min_speed < target < law.rated_speed else (
            "minimum speed" if target <= law.min_speed else "rated speed")
        w = solver.hold_speed(target, beta0, solver.start)
    else:
        w = solver.torque_law(law.k, beta0, solver.start)
        region = "torque law"
        for limit, name, outside in ((law.min_speed, "minimum speed", -1.0), (law.rated_speed, "rated speed", 1.0)):
            if outside * (solver.speed(w) - limit) > 0:
                w, region = solver.hold_speed(limit, beta0, w), name
    if w[1] > law.rated_torque:
        w = solver.above_rated(law.pitch_speed, law.rated_torque, w)
        region = "above rated"
    return solver.point(w, region, beta0)


_W = tuple[np.ndarray, float, float]   # (v, T, beta): the unknown states, torque command and pitch


class _ControlledSolver:
    """The Newton solves of :func:`controlled_trim` at one wind, on the residual of :class:`_Controlled`."""

    def __init__(self, model: TurbineModel, prob: _Controlled, wind: float, tol: float, max_iter: int,
                 guess: OperatingPoint | None, rotor_speed: float, torque: float, pitch: float) -> None:
        self.model, self.prob, self.wind, self.tol, self.max_iter = model, prob, wind, tol, max_iter
        dae = model.dae
        self.warm = guess is not None and guess.model is model and "generator_torque" in guess.meta
        if self.warm:
            x, z, T, beta = guess.x, guess.z, float(guess.meta["generator_torque"]), guess.pitch  # type: ignore[arg-type]
        else:   # the structure in equilibrium at the guessed speed, the drivetrain turning rigidly at the torque T
            beta = pitch
            op = steady_state(model, wind, beta, rotor_speed=rotor_speed, tol=tol, max_iter=max_iter)
            x, z = op.x.copy(), op.z
            rigid = variable_speed_guess(model, rotor_speed, torque)
            held = decoupled_states(model)
            x[held] = rigid[held]
            T = torque
        self.x_fix = x.copy()
        self.x_fix[prob.free] = 0.0
        self.x_fix[prob.torque] = 0.0
        self.u_fix = input_vector(model, wind, 0.0)
        self.u_fix[[dae.index("u", n) for n in model.pitch_inputs()]] = 0.0
        self.t_scale = 1.0 / max(variable_speed_parts(model.turbine)[1].rated_torque, 1.0)
        self.start: _W = (np.concatenate([x[prob.free], z]), T, beta)

    def _eval(self, w: _W) -> tuple[np.ndarray, sps.csc_matrix, float, np.ndarray, float]:
        r, J, og, dog, p_e = self.prob.fun(w[0], w[1], w[2], self.x_fix, self.u_fix)
        return np.array(r).ravel(), _sparse(J), float(og), np.array(ca.densify(dog)).ravel(), float(p_e)

    def speed(self, w: _W) -> float:
        return self._eval(w)[2]

    def _solve(self, w: _W, unknown: int, extra: Callable[[_W, float, np.ndarray], tuple[float, np.ndarray]],
               what: str) -> _W:
        """Newton on [r; e] for (v, w[unknown]): unknown 1 is the torque, 2 the pitch."""
        n_v = len(w[0])
        cols = list(range(n_v)) + [n_v + unknown - 1]

        def pack(q: np.ndarray) -> _W:
            return (q[:n_v], float(q[n_v]), w[2]) if unknown == 1 else (q[:n_v], w[1], float(q[n_v]))

        def fun(q: np.ndarray) -> tuple[np.ndarray, sps.csc_matrix]:
            cur = pack(q)
            r, J, og, dog, _ = self._eval(cur)
            e, de = extra(cur, og, dog)
            return np.append(r, e), sps.vstack([J[:, cols], sps.csr_matrix(de[cols][None, :])]).tocsc()

        q, r, _, status = _newton(fun, np.append(w[0], w[unknown]), self.tol, self.max_iter)
        if status != "converged":
            raise _fail(self.model, f"at {self.wind:g} m/s ({what})", status, r, self.prob.names + [what])
        return pack(q)

    def hold_speed(self, omega_g: float, beta: float, w: _W) -> _W:
        """The torque that holds the generator speed at ``omega_g`` (rad/s), the pitch at ``beta``."""
        def e(cur: _W, og: float, dog: np.ndarray) -> tuple[float, np.ndarray]:
            return og - omega_g, dog
        return self._solve((w[0], w[1], beta), 1, e, f"generator speed held at {omega_g:.4g} rad/s")

    def torque_law(self, k: float, beta: float, w: _W) -> _W:
        """The speed where the torque meets T = k omega_g^2, the pitch at ``beta``."""
        n_v = len(w[0])

        def e(cur: _W, og: float, dog: np.ndarray) -> tuple[float, np.ndarray]:
            de = -2.0 * k * og * dog
            de[n_v] += 1.0
            return self.t_scale * (cur[1] - k * og**2), self.t_scale * de
        return self._solve((w[0], w[1], beta), 1, e, "torque law k omega_g^2")

    def above_rated(self, omega_g: float, torque: float, w: _W) -> _W:
        """The pitch that holds ``omega_g`` (rad/s) at the torque ``torque`` (N m): the pitch marched towards
        feather at that speed (steps of 0.5 to 6 deg by a secant estimate) until the torque it needs falls
        below ``torque``, then the joint solve from the interpolated bracket."""
        limit = self.model.turbine.pitch.pitch_max
        # the actuators' pitch states in v: at rest they are the reference, so each step's guess starts them there
        # (a fast actuator's rate reference saturates on a lagging guess, where its Jacobian loses the pitch)
        at = {i: j for j, i in enumerate(self.prob.free)}
        pitch_v = [at[i] for i in pitch_states(self.model) if i in at]
        w = self.hold_speed(omega_g, w[2], w)
        prev, step = w, np.radians(2.0)
        while w[1] > torque and w[2] < limit:
            trial = min(w[2] + step, limit)
            slope = (w[0] - prev[0]) / (w[2] - prev[2]) if w[2] != prev[2] else np.zeros_like(w[0])
            v = w[0] + (trial - w[2]) * slope
            v[pitch_v] = trial
            prev, w = w, self.hold_speed(omega_g, trial, (v, w[1], trial))
            d_t = (w[1] - prev[1]) / (w[2] - prev[2])
            if d_t < 0:
                step = float(np.clip(-1.2 * (w[1] - torque) / d_t, np.radians(0.5), np.radians(6.0)))
        if w[1] > torque:
            raise TrimFailure(f"{self.model.dae.name}: at {self.wind:g} m/s the rated speed needs {w[1]:.4g} N m "
                              f"at the largest pitch {np.degrees(limit):.1f} deg, above the rated {torque:.4g} N m; "
                              "the wind is beyond what the pitch can shed", "pitch limit", {})
        if prev[2] != w[2] and prev[1] > torque:
            s = (prev[1] - torque) / (prev[1] - w[1])
            w = (prev[0] + s * (w[0] - prev[0]), torque, prev[2] + s * (w[2] - prev[2]))

        def e(cur: _W, og: float, dog: np.ndarray) -> tuple[float, np.ndarray]:
            return og - omega_g, dog
        return self._solve((w[0], torque, w[2]), 2, e, f"pitch for {omega_g:.4g} rad/s at {torque:.4g} N m")

    def warm_above_rated(self, omega_g: float, torque: float, min_pitch: float) -> _W | None:
        """From a guess above its minimum pitch: the above-rated point reached from the guess's pitch (one speed
        hold there, the march on only if the wind rose), or None where that point is not above rated (its
        pitch below ``min_pitch``: the wind fell below rated) or Newton fails from the guess; then the trim
        takes the path from the minimum pitch. The march from the minimum pitch through a state at a far
        larger pitch is what a warm start would otherwise cost (several times the cold trim)."""
        if not self.start[2] > min_pitch:
            return None
        try:
            w = self.above_rated(omega_g, torque, self.start)
        except TrimFailure:
            return None
        return w if w[2] >= min_pitch else None

    def point(self, w: _W, region: str, min_pitch: float) -> OperatingPoint:
        model, prob, dae = self.model, self.prob, self.model.dae
        v, T, beta = w
        x = self.x_fix.copy()
        x[prob.free] = v[:len(prob.free)]
        x[prob.torque] = T
        z = v[len(prob.free):]
        t_max = variable_speed_parts(model.turbine)[1].max_torque
        if not 0.0 <= T <= t_max:
            raise TrimFailure(f"{dae.name}: at {self.wind:g} m/s the control law's torque {T:.4g} N m is outside the "
                              f"generator's range 0 to {t_max:.4g} N m", "torque limit", {})
        u = input_vector(model, self.wind, beta, generator_torque=T)
        f = dae.function(0.0, x, z, u, [])
        res = np.concatenate([np.array(f[0]).ravel()[prob.rows], np.array(f[1]).ravel()])
        return OperatingPoint(model, float(self.wind), float(beta), x, z, u, float(np.max(np.abs(res))),
                              meta={"region": region, "generator_torque": float(T), "min_pitch": float(min_pitch)})
