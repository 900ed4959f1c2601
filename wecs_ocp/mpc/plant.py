"""The plants of the closed loop: the full turbine DAE (or the control model) under sample-and-hold.

:class:`SampledPlant` builds ONE CasADi integrator over one sample interval (BDF: IDAS when the
model has algebraic variables, as the closed loop's plant does, its section inflow angles
(``aero="algebraic"``); CVODES for the ODE form, where the BEM is solved inside every residual) with the
held inputs and the wind at both ends of the interval as parameters; the wind is linear over the
interval (exact for a wind series sampled at the sample time). A plant built with a wind box
(``build_model(..., wind_box=)``) has an input of role ``time``, the box's clock: the integrator
takes the sample's start time as one more parameter and the input runs from it with the
integration. It is created once and called per sample. The control inputs are the pitch
commands of the model's ``pitch_input``: the motor voltage (the MPC's) or the pitch reference of
the servos' own position loop (the PI's) or of the second-order actuators; the same collective
value goes to every blade. A torque-commanded generator's command (input role
``generator_torque_ref``) is held over the sample too.

:class:`ModelPlant` is the control model's own DAE as the plant (no model mismatch), for the tests.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import Interrupted, ParameterError, SimulationError, TrimError, is_interrupt
from ..guards import check_finite
from ..integrator import dae_integrator
from ..linear.bench import pull_out_slip
from ..linear.surface import reference_wind
from ..linear.trim import OperatingPoint, operating_point, steady_state
from ..model.drivetrain.gearbox import equivalent_lss_stiffness
from ..model.drivetrain.generator import synchronous_speed
from ..model.structure.beam import relative_displacement_map
from ..model.structure.blade import blade_structure
from ..model.structure.reduced import blade_mode
from ..model.turbine import BEM_FORMS, TurbineModel, with_options
from .model import ControlModel

#: the roles the closed loop records from the plant (TurbineModel.signals keys)
RECORDED = ("electrical_power", "generator_speed", "rotor_speed", "tower_top_acc", "tower_base_moment", "lss_torque")
#: wind step (m/s) of the plant trim's continuation along the rated-power schedule
CONTINUATION_STEP = 2.0
#: the integrator tolerance (rtol = atol) of a plant by its aerodynamic form (``TurbineModel.aero``).
#: The algebraic inflow angles at 1e-5 (IDAS) are closer to a 1e-8 reference than the ODE form at
#: 1e-4 (CVODES, the BEM solved in every residual) on every recorded signal, at a third of its cost
#: per sample (``python benchmarks/bench_plant.py``).
PLANT_TOLERANCE = dict(zip(BEM_FORMS, (1e-5, 1e-4), strict=True))


@dataclass
class PlantSample:
    """Measurements and recorded loads at one sample (SI); NaN for what the plant has not (the motor
    current and voltage of a second-order actuator, the torque of a generator on the grid)."""

    power: float
    generator_speed: float
    rotor_speed: float
    pitch: float
    pitch_rate: float
    current: float
    current_max: float
    tower_top_acc: float
    tower_base_moment: float
    lss_torque: float
    blade_root_moment: float
    voltage: float
    generator_torque: float = float("nan")


class SampledPlant:
    """The full turbine model (``dq`` or ``paper`` preset) integrated sample by sample.

    Parameters
    ----------
    model : TurbineModel
        Built with ``pitch_input="voltage"`` (MPC) or ``"angle"`` (PI).
    sample_time : float (s)
    rtol, atol : float, optional
        Integrator tolerances; by default :data:`PLANT_TOLERANCE` of the model's aerodynamic form.
        With 1e-6 the gear-mesh deflections, of order 1e-6 m, drive the ODE form's CVODES to 40
        times as many steps (0.7 s per 50 ms sample of the dq plant against 85 ms).
    max_order : int
        Largest BDF order (default 2, the highest A-stable one). The 1 %-damped planet-mesh modes
        (2.26 kHz) sit near the imaginary axis, where BDF orders 3 to 5 are not stable at the step
        sizes CVODES picks: at order 5, runs of 1300-1600 steps per 50 ms sample (the PI at 16 m/s);
        at order 3 a planet oscillation, once started, sustained itself: about 2000
        steps per sample for as long as it lasted (the MPC at 20 m/s from t = 30 s: 3 s per sample),
        where an accurate integration (1e-7) damps it out within the sample. At order 2 it dies in
        one sample (test); in normal running a sample costs 110 ms against order 3's 88 ms, with
        the same metrics (PI, 16 m/s, 20 s: power RMS error, DELs within 0.01 %).
    roles : tuple of str, optional
        The control model's state roles (:attr:`~.model.ControlModel.state_roles`), for
        :meth:`full_state` (full-state feedback).
    """

    def __init__(self, model: TurbineModel, sample_time: float, *, rtol: float | None = None, atol: float | None = None,
                 max_order: int = 2, roles: tuple[str, ...] = ()) -> None:
        if not sample_time > 0:
            raise ParameterError(f"SampledPlant: sample_time must be positive, got {sample_time}")
        self.model, self.sample_time = model, sample_time
        dae = model.dae
        self._pitch_idx = [dae.index("u", n) for n in model.pitch_inputs()]
        i_wind, grid = dae.role("u", "wind"), dae.find("u", role="grid_voltage")
        self._clock = dae.find("u", role="time")   # a wind box's clock, if the plant has one
        self._torque = dae.find("u", role="generator_torque_ref")   # a torque-commanded generator's command

        def inputs(tau: ca.MX, par: ca.MX) -> ca.MX:
            # par: command, wind at the start and at the end, start time (, generator torque command)
            u = [ca.MX(0.0)] * dae.n_u
            u[i_wind] = par[1] + (par[2] - par[1]) * tau / sample_time
            for i in grid:
                u[i] = ca.MX(1.0)
            for i in self._pitch_idx:
                u[i] = par[0]
            for i in self._clock:
                u[i] = par[3] + tau
            for i in self._torque:
                u[i] = par[4]
            return ca.vertcat(*u)
        tol = PLANT_TOLERANCE.get(model.aero, PLANT_TOLERANCE["rootfinder"])
        self._integrator = dae_integrator(dae, sample_time, inputs, 5 if self._torque else 4,
                                          rtol=tol if rtol is None else rtol, atol=tol if atol is None else atol,
                                          max_order=max_order, name="plant")
        xs, us, zs = ca.MX.sym("x", dae.n_x), ca.MX.sym("u", dae.n_u), ca.MX.sym("z", dae.n_z)
        self._z = np.zeros(dae.n_z)   # the last algebraic values found: the next search's start
        alg = dae.function(0.0, xs, zs, us, ca.MX(0, 1))[1]
        # the inputs the algebraic equations read (the wind, a box's clock): z at a step's end holds for them
        self._alg_inputs = np.unique(np.array(ca.jacobian_sparsity(alg, us).get_col(), dtype=int))
        self._end: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None   # the last step's (xf, its inputs, zf)
        sig = model.signals
        names = [sig[r] for r in RECORDED]
        blades = range(1, model.n_blades + 1) if not model.collective else [1]
        names += [sig[f"pitch{b}"] for b in blades] + [sig[f"pitch_rate{b}"] for b in blades]
        self._has_current = "pitch_current1" in sig
        names += [sig[f"pitch_current{b}"] for b in blades] if self._has_current else []
        names += [sig["blade1_root_flap_moment"]] if "blade1_root_flap_moment" in sig else []
        names += [dae.output_names[i] for i in dae.find("y", role="pitch_voltage_applied")[:1]]
        names += [sig["electromagnetic_torque"]] if self._torque else []
        self._nb = len(list(blades))
        rows = [dae.index("y", n) for n in names]
        y_all = dae.output_function(0.0, xs, zs, us, ca.MX(0, 1))
        self._y = ca.Function("measure", [xs, zs, us], [y_all[rows]])
        self._has_root = "blade1_root_flap_moment" in sig
        self._full = _full_state_map(model, xs, zs, us, y_all, tuple(roles)) if roles else None

    @property
    def torque_commanded(self) -> bool:
        """Whether the plant's generator takes a torque command (input role ``generator_torque_ref``)."""
        return bool(self._torque)

    def algebraic(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The algebraic variables consistent with state ``x`` and inputs ``u``: IDAS's own at the
        end of the last step when ``x`` is its final state and the inputs the algebraic equations
        read (the wind, a box's clock) are the same, else the section inflow angles from the blocks'
        own bracketed BEM solvers (``Dae.algebraic_guess``, the ODE form's; about 1 ms). Empty for
        an ODE plant.

        Raises
        ------
        SimulationError
            The values are not finite.
        """
        dae = self.model.dae
        if not dae.n_z:
            return self._z
        if self._end is not None and np.array_equal(x, self._end[0]) and np.array_equal(u[self._alg_inputs], self._end[1]):
            return self._end[2]
        z = np.array(dae.algebraic_guess(0.0, x, self._z, u, ca.DM(0, 1))).ravel()
        if not np.all(np.isfinite(z)):
            raise SimulationError(f"{dae.name}: the algebraic variables ({dae.algebraic_names[0]}, ...) consistent with "
                                  "the state are not finite; the plant left the region the model covers")
        self._z = z
        return z

    def input_vector(self, command: float, wind: float, time: float = 0.0, torque: float = 0.0) -> np.ndarray:
        """The DAE's inputs: the collective ``command``, the hub ``wind`` (m/s), the grid at 1 pu where
        there is one, with a wind box its clock at ``time`` (s), and a torque-commanded generator's
        ``torque`` (N m)."""
        dae = self.model.dae
        u = np.zeros(dae.n_u)
        u[dae.role("u", "wind")] = wind
        u[dae.find("u", role="grid_voltage")] = 1.0
        u[self._pitch_idx] = command
        u[self._clock] = time
        u[self._torque] = torque
        return u

    def initial_state(self, wind: float, pitch: float) -> tuple[np.ndarray, float]:
        """Steady state at ``wind`` (m/s) and collective ``pitch`` (rad) and the command that holds it.

        The servos' holding current is found on the model with the position loop (``pitch_input="angle"``);
        for a voltage-driven plant its states are mapped by name and the holding voltage is R i. A
        torque-commanded plant starts from its controlled trim at ``wind``
        (:func:`~wecs_ocp.linear.trim.controlled_trim`, the control law's own pitch; ``pitch`` is
        not used) with its pitch as the command; the trim's torque is its generator's state.
        """
        m = self.model
        if self._torque:
            op = operating_point(m, wind)
            return op.x, float(op.pitch)
        angle = m if m.pitch_input == "angle" else with_options(m, pitch_input="angle")
        op = _stable_steady_state(angle, wind, pitch)
        if m.pitch_input == "angle":
            return op.x, pitch
        values = dict(zip(angle.dae.state_names, op.x, strict=True))
        x = np.array([values[n] for n in m.dae.state_names])
        current = float(np.mean([op.x[i] for i in angle.dae.find("x", role="pitch_current")]))
        return x, m.turbine.pitch.armature_resistance * current

    def step(self, x: np.ndarray, command: float, wind0: float, wind1: float, time: float = 0.0,
             torque: float = 0.0) -> np.ndarray:
        """State after one sample from ``time`` (s; the wind box's clock, if the plant has one) with
        ``command`` (and a torque-commanded generator's ``torque``, N m) held and the hub wind going
        linearly from wind0 to wind1 (m/s).

        Raises
        ------
        SimulationError
            The integrator failed.
        """
        check_finite("plant step: state", x, self.model.dae.state_names)
        check_finite("plant step: command, wind, time and torque", [command, wind0, wind1, time, torque],
                     ["command", "wind0", "wind1", "time", "torque"])
        par = [command, wind0, wind1, time] + ([torque] if self._torque else [])
        try:
            if self.model.dae.n_z:
                res = self._integrator(x0=x, p=par, z0=self.algebraic(x, self.input_vector(command, wind0, time, torque)))
            else:
                res = self._integrator(x0=x, p=par)
        except (RuntimeError, KeyboardInterrupt) as exc:
            if is_interrupt(exc):
                raise Interrupted(f"{self.model.dae.name}: interrupted during a sample") from None
            raise SimulationError(f"{self.model.dae.name}: the sample integrator failed ({str(exc).splitlines()[-1][:160]}); "
                                  "the plant left the region the model covers, or the command is not physical") from None
        xf = np.array(res["xf"]).ravel()
        if not np.all(np.isfinite(xf)):
            raise SimulationError(f"{self.model.dae.name}: non-finite state after one sample")
        if self.model.dae.n_z:
            u_end = self.input_vector(command, wind1, time + self.sample_time, torque)
            self._end = (xf, u_end[self._alg_inputs], np.array(res["zf"]).ravel())
        return xf

    def full_state(self, x: np.ndarray, command: float, wind: float, time: float = 0.0) -> np.ndarray:
        """The control model's states read from the plant's state (see :func:`_full_state_map`) at
        ``time`` (s, the wind box's clock).

        Raises
        ------
        ParameterError
            The plant was built without the control model's state ``roles``, or it has no dq rotor
            fluxes (the ``paper`` preset's generator is in abc).
        """
        if self._full is None:
            raise ParameterError(f"{self.model.dae.name}: full-state feedback needs the control model's state roles "
                                 "(SampledPlant(..., roles=control_model.state_roles)) and the dq generator's rotor fluxes; "
                                 "the paper plant's generator is in the abc frame: use the EKF (estimator 'ekf')")
        u = self.input_vector(command, wind, time)
        return np.array(self._full(x, self.algebraic(x, u), u)).ravel()

    def sample(self, x: np.ndarray, command: float, wind: float, time: float = 0.0, torque: float = 0.0) -> PlantSample:
        """Measurements and loads at state ``x`` (the command, hub wind, time (s) and torque command
        (N m) at that instant)."""
        u = self.input_vector(command, wind, time, torque)
        y = list(np.array(self._y(x, self.algebraic(x, u), u)).ravel())
        nb, k = self._nb, len(RECORDED)
        pitch, rate = y[k:k + nb], y[k + nb:k + 2 * nb]
        rest = y[k + 2 * nb:]
        cur = [rest.pop(0) for _ in range(nb)] if self._has_current else [float("nan")]
        root = float(rest.pop(0)) if self._has_root else float("nan")
        voltage = float(rest.pop(0)) if self.model.dae.find("y", role="pitch_voltage_applied") else float("nan")
        gen_torque = float(rest.pop(0)) if self._torque else float("nan")
        return PlantSample(power=float(y[0]), generator_speed=float(y[1]), rotor_speed=float(y[2]), pitch=float(np.mean(pitch)),
                           pitch_rate=float(np.mean(rate)), current=float(np.mean(cur)), current_max=float(np.max(np.abs(cur))),
                           tower_top_acc=float(y[3]), tower_base_moment=float(y[4]), lss_torque=float(y[5]),
                           blade_root_moment=root, voltage=voltage, generator_torque=gen_torque)


def _full_state_map(model: TurbineModel, xs: ca.MX, zs: ca.MX, us: ca.MX, y_all: ca.MX,
                    roles: tuple[str, ...]) -> ca.Function | None:
    """The control model's states, given by their ``roles`` (:attr:`~.model.ControlModel.state_roles`),
    as a Function of the plant's (x, z, u). Every plant variable is found by its role.

    Rotor and generator speeds, the drivetrain's twist as the shaft torque over the equivalent
    stiffness, the collective edge (flap) mode as the blades' mean projection of their edgewise
    (flapwise) deflections and velocities relative to the rigid rotation (the tower top's
    translation; the top's tilt is left out) onto the first mode (mass-weighted,
    :attr:`~wecs_ocp.model.structure.reduced.BladeMode.projection`), its absolute modal velocity
    q' + (c/m) x_b', the generator's rotor fluxes, the tower top and the servos' mean states.
    None without dq rotor fluxes or flexible blades.
    """
    dae, t = model.dae, model.turbine
    if not dae.find("x", role="rotor_flux_d") or not model.preset.flexible_rotor:
        return None

    def state(role: str) -> ca.MX:
        return xs[dae.role("x", role)]

    def output(role: str) -> ca.MX:
        return y_all[dae.role("y", role)]

    ratio = t.gearbox.ratio
    rotor_speed, top_speed = output("rotor_speed"), output("tower_top_fa_velocity")
    structure = blade_structure(t.blade)
    values = {"rotor_speed": rotor_speed, "generator_speed": output("generator_speed"),
              "shaft_twist": output("lss_torque") / equivalent_lss_stiffness(t),
              "rotor_flux_d": state("rotor_flux_d"), "rotor_flux_q": state("rotor_flux_q"),
              "tower_top_fa_deflection": output("tower_top_fa"), "tower_top_fa_velocity": top_speed}
    ones, zeros = np.ones(structure.n), np.zeros(structure.n)
    for family, rigid_speed, rigid_shape in (("edge", rotor_speed, np.column_stack([structure.edge.radius, ones])),
                                             ("flap", top_speed, np.column_stack([ones, zeros]))):
        mode = blade_mode(t, family, synchronous_speed(t) / ratio)
        A = ca.DM(relative_displacement_map(getattr(structure, family)))
        weights = ca.DM(mode.projection).T
        qs, vs = [], []
        for b in range(1, model.n_blades + 1):
            d = _interleaved(xs, dae, (f"{family}_deflection", f"{family}_rotation"), b)
            vel = _interleaved(xs, dae, (f"{family}_velocity", f"{family}_slope_rate"), b)
            qs.append(ca.mtimes(weights, ca.mtimes(A, d)))
            vs.append(ca.mtimes(weights, vel - rigid_speed * ca.DM(np.ravel(rigid_shape))))
        values[f"collective_{family}"] = sum(qs) / len(qs)
        values[f"collective_{family}_rate"] = sum(vs) / len(vs) + mode.coupling / mode.modal_mass * rigid_speed
    for role in ("pitch_current", "pitch_rate", "pitch"):   # the servos' mean
        found = dae.find("x", role=role)
        values[role] = sum(xs[i] for i in found) / len(found)
    missing = [r for r in roles if r not in values]
    if missing:
        raise ParameterError(f"{dae.name}: full-state feedback has no map for the control model's state role(s) "
                             f"{', '.join(missing)}; it maps {', '.join(values)}")
    return ca.Function("full_state", [xs, zs, us], [ca.vertcat(*[values[r] for r in roles])])


def _interleaved(xs: ca.MX, dae, roles: tuple[str, str], blade: int) -> ca.MX:
    """Blade ``blade``'s section states of two roles, interleaved section by section (d1, phi1, d2, ...)."""
    first, second = (dae.find("x", role=r, blade=blade) for r in roles)
    return ca.vertcat(*[xs[i] for pair in zip(first, second, strict=True) for i in pair])


def _stable_steady_state(model: TurbineModel, wind: float, pitch: float) -> OperatingPoint:
    """The trim at (wind, pitch) on the generator's stable branch.

    Newton from the trim's default guess (slip -0.1 %) can end beyond the generator's pull-out
    slip at high pitch: at 22.34 m/s and 24.885 deg it found a steady state at 700 kW with the
    generator at 338.8 rad/s (slip -7.8 %, against the pull-out's -0.93 %), which the plant
    cannot hold; the closed loop started from it went into a 2.5 MW power swing and
    the EKF's wind estimate fell from 22 to 10 m/s. Then, or when Newton fails, the trim is
    continued along the rated-power schedule from the turbine's reference wind
    (:func:`~wecs_ocp.linear.surface.reference_wind`, or the wind itself, if lower) in steps of
    :data:`CONTINUATION_STEP` and finally moved to the pitch asked for.

    Raises
    ------
    TrimError
        No steady state on the stable branch was found.
    """
    limit = pull_out_slip(model.turbine)
    slip = model.signals["slip"]

    def stable(op: OperatingPoint) -> bool:
        return abs(op.value(slip)) < abs(limit)

    try:
        op = steady_state(model, wind, pitch)
        if stable(op):
            return op
    except TrimError:
        pass
    w = min(wind, reference_wind(model.turbine))
    op = operating_point(model, w)
    while w < wind:
        w = min(wind, w + CONTINUATION_STEP)
        op = steady_state(model, w, op.pitch, power=model.turbine.turbine.rated_power, guess=op)
    op = steady_state(model, wind, pitch, guess=op)
    if not stable(op):
        raise TrimError(f"plant trim at {wind:g} m/s, pitch {np.degrees(pitch):.2f} deg: the steady state found has the "
                        f"generator slip at {op.value(slip):.4f}, beyond the pull-out slip {limit:.4f}; give a wind and "
                        "pitch nearer the rated-power schedule")
    return op


class ModelPlant(SampledPlant):
    """The control model's own DAE (the ``reduced`` preset) as the plant: no model mismatch.

    A :class:`SampledPlant` of the control model's preset, with the motor voltage as its command
    (the MPC's) or, with ``pitch_input="angle"``, the servo's own position loop
    (:func:`~wecs_ocp.model.pitch.pitch_controller`) on the pitch reference (the PI's), and the
    drive's voltage clip and current limiter of :func:`~wecs_ocp.model.pitch.pitch_servo`. The
    reduced model is not stiff: the integrator runs to tight tolerances at BDF orders up to 5.
    """

    def __init__(self, model: ControlModel, sample_time: float, *, pitch_input: str = "voltage", rtol: float = 1e-8,
                 atol: float = 1e-8, max_order: int = 5) -> None:
        if pitch_input not in ("voltage", "angle"):
            raise ParameterError(f"ModelPlant: pitch_input must be 'voltage' or 'angle', got '{pitch_input}'")
        self.control, self.pitch_input = model, pitch_input
        plant = model.model if pitch_input == model.model.pitch_input else with_options(model.model, pitch_input="angle")
        super().__init__(plant, sample_time, rtol=rtol, atol=atol, max_order=max_order)
        self._view = [plant.dae.index("x", n) for n in model.states]

    def full_state(self, x: np.ndarray, command: float, wind: float, time: float = 0.0) -> np.ndarray:
        """The control model's states (the plant's own, less the azimuth and the position loop's integrator)."""
        return np.asarray(x, dtype=float)[self._view].copy()
