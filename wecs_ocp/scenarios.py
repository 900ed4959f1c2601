"""The paper's scenarios and general runs: trim, simulate, derived quantities, summary.

:func:`run` trims the turbine at the initial wind (the scheduled operating point of
:func:`~wecs_ocp.linear.trim.operating_point`: for the paper's fixed-speed turbine pitch 0 below
rated and the pitch that holds rated power above, or a fixed pitch; for a variable-speed turbine
the steady state its control law holds, :func:`~wecs_ocp.linear.trim.controlled_trim`), simulates
the wind history with IDAS under a controller and adds derived columns (powers, torques, Cp,
tip-speed ratio, deflections). :func:`summary` gives the figures the paper reports: means over the
paper's 50-100 s window (or the second half of a shorter run) and maxima over the whole run.

Controllers: ``baseline`` of the fixed-speed turbine is the gain-scheduled PI on electrical power
of :class:`~wecs_ocp.mpc.baseline.GainScheduledPi` (with the notch at the plant's own
pitch-to-power resonance, as :func:`~wecs_ocp.mpc.closed_loop.run_closed_loop` gives it); the
``baseline`` of a variable-speed turbine is the ROSCO-like torque and collective-pitch law of
:mod:`wecs_ocp.control.rosco` with the turbine file's ``[controller]`` parameters
(:func:`~wecs_ocp.control.rosco_params_from_turbine`). Either is sampled and held at its sample
time inside the one IDAS wrapper of :func:`~wecs_ocp.simulate.simulate`, so the run keeps every
variable, the energy audit and the output step. ``none`` holds the pitch (the trim's, or
``pitch``) and, on a variable-speed turbine, the trim's generator torque command; ``mpc`` is the
NMPC of :func:`~wecs_ocp.mpc.closed_loop.run_closed_loop` against the ``dq`` or ``paper`` plant
of the fixed-speed turbine, whose results are its sampled measurements.

Every run stops where the model stops holding (:func:`region`): the induction generator beyond its
pull-out slip, the rotor above 1.2 times its rated speed, a pitch beyond its limits.
"""
from __future__ import annotations

import time
from collections.abc import Callable, Collection
from dataclasses import dataclass
from typing import Any

import numpy as np

from .control import RoscoController, RoscoMeasurement, rosco_params_from_turbine
from .errors import ParameterError, SimulationError
from .linear.bench import pull_out_slip
from .linear.surface import preset_model
from .linear.trim import OperatingPoint, operating_point, steady_state, variable_speed_parts
from .model.drivetrain.generator import synchronous_speed
from .model.turbine import TurbineModel, build_model, with_options
from .parameters import Turbine
from .results import TimeSeries
from .simulate import INTEGRATOR_COUNTERS, Bound, SimulationOptions, energy_balance_error, result_names, simulate
from .wind import SCENARIOS, WindSeries, paper_constant, paper_variable

PAPER_WINDOW = (50.0, 100.0)
RPM = 30.0 / np.pi
CONTROLLERS = ("baseline", "none", "mpc")
#: rotor speed limit of the region where the model holds, over the rated (synchronous) rotor speed (-)
OVERSPEED = 1.2
#: allowance on the pitch limits before a run is stopped (rad): the servo's position loop settles onto a stop
PITCH_MARGIN = np.radians(0.5)
#: IDAS's first step after each sample's restart in a sampled loop (s): 2 % of the 50 ms sample. From its
#: own estimate (about 1e-5 s) the step doubled some seven times, with a Jacobian at nearly every doubling:
#: 14 Jacobians per sample on the dq model under the PI, 11 on the NREL 5 MW under its law; with 1 ms, 60 s of
#: the paper's case under the PI took 6.7 s instead of 10.6 s and 2 s of the NREL 5 MW's step 17.5 s instead
#: of 26.4 s, the same power and energy balance (docs/simulation.md)
LOOP_FIRST_STEP = 1e-3
#: IDAS settings under the baseline: every held step of the pitch reference excites the servos' and the gear
#: meshes' fast modes, and at rtol 1e-6 IDAS resolves them with about 1200 steps per 0.05 s sample (dq, 18 m/s:
#: 1.5 s a sample) against about 70 at 1e-4 (0.14 s), the closed loop's plant tolerance (mpc.plant.SampledPlant).
#: The absolute tolerance acts on every state and algebraic variable in its SI unit: at 1e-4 it left uncontrolled
#: the inflow angle of the paper's tip section at 5 m/s (about 1e-4 rad, a = 0.998: IDAS's prediction crossed
#: phi = 0, where Ning's residual changes branch, and the abc model's run failed) and the gear-mesh deflections
#: (1e-6 m); at 1e-6 the dq run of the paper's constant-wind case costs the same and closes its energy balance
#: to 6e-5 instead of 1e-3 (docs/simulation.md). Every sample restarts IDAS: :data:`LOOP_FIRST_STEP`.
LOOP_OPTIONS = SimulationOptions(rtol=1e-4, atol=1e-6, first_step=LOOP_FIRST_STEP)
#: IDAS settings under the ROSCO-like law of a variable-speed turbine: at 1e-4 the NREL 5 MW's energy balance over
#: 2 s with the commands held closes to 1.5e-3, at 1e-6 to 1.4e-5 (measured)
VS_LOOP_OPTIONS = SimulationOptions(rtol=1e-6, atol=1e-6, first_step=LOOP_FIRST_STEP)
#: sample time of the ROSCO-like law in the loop (s): 20 Hz, the baseline PI's
ROSCO_SAMPLE_TIME = 0.05


@dataclass(frozen=True)
class Run:
    """A finished run: the model, the labelled results (with ``derived.*`` columns), the wind,
    and the wall time (s)."""

    model: TurbineModel
    series: TimeSeries
    wind: WindSeries
    wall_time_s: float
    controller: str = "none"
    loop_metrics: dict[str, float | int] | None = None


def scenario_wind(name: str, turbine: Turbine) -> WindSeries:
    """The wind of a named scenario (``paper-constant``, ``paper-variable``) for ``turbine``
    (the variable case's turbulence is at its hub height, averaged over its rotor)."""
    if name not in SCENARIOS:
        raise ParameterError(f"unknown scenario '{name}'; expected one of {', '.join(SCENARIOS)}")
    if name == "paper-constant":
        return paper_constant()
    return paper_variable(turbine.turbine.hub_height, turbine.rotor_radius)


def run(turbine: Turbine, wind: WindSeries, *, preset: str = "dq", t_end: float | None = None, dt: float = 0.01,
        sections: int | None = None, shear_exponent: float = 0.0, pitch: float | None = None,
        controller: str | None = None, options: SimulationOptions | None = None,
        progress: Callable[[float, float], None] | None = None, model: TurbineModel | None = None,
        outputs: Collection[str] | None = None) -> Run:
    """Trim at the wind's first value, then simulate to ``t_end`` (default: the wind's end).

    The trim uses the model with the BEM solved inside its blocks; the simulation the same model
    with the inflow angles as algebraic variables of the DAE (``aero="algebraic"``), which IDAS
    solves with the states (seven times cheaper per step).

    Parameters
    ----------
    pitch : float (rad), optional
        A fixed collective pitch (implies ``controller="none"``; the fixed-speed turbine only);
        default: the scheduled pitch of the trim at the first wind.
    controller : {"baseline", "none", "mpc"}, optional
        Default ``none`` (the library's runs stay open-loop and at IDAS's default tolerances unless
        asked; ``wecs-ocp simulate`` asks for ``baseline``). ``baseline`` is the gain-scheduled PI
        for the fixed-speed turbine and the ROSCO-like law with the turbine file's parameters for a
        variable-speed one; ``none`` holds the trim's pitch (and generator torque command); ``mpc``
        is for the fixed-speed turbine. See the module docstring.
    options : SimulationOptions, optional
        Default: IDAS's defaults, or :data:`LOOP_OPTIONS` under the PI and :data:`VS_LOOP_OPTIONS`
        under the ROSCO-like law.
    outputs : collection of str, optional
        DAE outputs to keep beyond those the derived columns, the summary and the figures read
        (:func:`required_outputs`); default: every output.

    Raises
    ------
    SimulationError
        IDAS failed or the run left the region where the model holds; ``partial`` holds the
        derived results up to there.
    ParameterError
        An unknown controller, a fixed pitch with a controller or on a variable-speed turbine, a
        pitch beyond the limits, the MPC on a variable-speed turbine.
    """
    controller = "none" if controller is None else controller
    _check_controller(turbine, controller, pitch)
    t_end = wind.t_end if t_end is None else float(t_end)
    if not t_end > 0:
        raise ParameterError(f"t_end must be positive, got {t_end}")
    if controller == "mpc":
        return _run_mpc(turbine, wind, preset if model is None else model.preset.name, t_end, progress)
    model = model or preset_model(turbine, preset, sections=sections, shear_exponent=shear_exponent)
    trim_model = model if model.aero in ("rootfinder", "surface") else with_options(model, aero="rootfinder")
    op = operating_point(trim_model, float(wind(0.0))) if pitch is None else steady_state(trim_model, float(wind(0.0)), pitch)
    model = model if model.aero in ("algebraic", "surface") else with_options(model, aero="algebraic")
    bounds = region(model)
    _check_start(op, bounds)
    inputs, loop = _inputs(model, wind, t_end, op, controller)
    if loop is not None and options is None:
        options = VS_LOOP_OPTIONS if isinstance(loop, RoscoInTheLoop) else LOOP_OPTIONS
    start = time.perf_counter()
    try:
        keep = None if outputs is None else set(outputs) | required_outputs(model)
        series = simulate(model.dae, t_end, op.x, inputs, dt=dt, options=options,  # type: ignore[arg-type]
                          progress=progress, controller=loop, bounds=bounds, outputs=keep)
    except SimulationError as exc:
        if isinstance(exc.partial, TimeSeries) and len(exc.partial.t) > 1:
            raise SimulationError(str(exc), partial=derived(model, exc.partial)) from None
        raise
    return Run(model, derived(model, series), wind, time.perf_counter() - start, controller)


def _check_controller(turbine: Turbine, controller: str, pitch: float | None) -> None:
    if controller not in CONTROLLERS:
        raise ParameterError(f"unknown controller '{controller}'; expected one of {', '.join(CONTROLLERS)}")
    if pitch is not None and controller != "none":
        raise ParameterError(f"a fixed pitch ({np.degrees(pitch):g} deg) is a run without a controller; give "
                             f"controller 'none' (--controller none) or leave the pitch to the {controller} controller")
    if is_variable_speed(turbine) and pitch is not None:
        raise ParameterError(f"a fixed pitch ({np.degrees(pitch):g} deg): {turbine.name}'s operating point is the one "
                             "its control law holds (torque law, speed limits, the pitch above rated); leave the pitch "
                             "out (controller 'none' holds the trim's pitch and torque)")
    if is_variable_speed(turbine) and controller == "mpc":
        raise ParameterError(f"the MPC's control model is the paper turbine's (an induction generator on the grid); "
                             f"{turbine.name} is a variable-speed turbine: use controller 'baseline' (the ROSCO-like "
                             "law) or 'none'")
    _check_pitch(turbine, pitch)


def is_variable_speed(turbine: Turbine) -> bool:
    """Whether ``turbine``'s generator is torque-commanded (the ``variable-speed`` kind)."""
    return turbine.generator.kind == "variable-speed"


def _inputs(model: TurbineModel, wind: WindSeries, t_end: float, op: OperatingPoint,
            controller: str) -> tuple[dict[str, object], RoscoInTheLoop | PiInTheLoop | None]:
    """The DAE inputs a run gives and the sampled controller that sets the others."""
    dae = model.dae
    inputs: dict[str, object] = {"wind": wind}
    inputs.update({dae.inputs[i].name: 1.0 for i in dae.find("u", role="grid_voltage")})
    torque = [dae.inputs[i].name for i in dae.find("u", role="generator_torque_ref")]
    if controller == "baseline":
        loop = _rosco(model, wind, op) if torque else _baseline(model, wind, t_end, op.pitch)
        return inputs, loop
    inputs.update({name: op.pitch for name in model.pitch_inputs()})
    inputs.update({name: float(op.meta["generator_torque"]) for name in torque})  # type: ignore[arg-type]
    return inputs, None


def _check_pitch(turbine: Turbine, pitch: float | None) -> None:
    lo, hi = turbine.pitch.pitch_min, turbine.pitch.pitch_max
    if pitch is not None and not lo <= pitch <= hi:
        raise ParameterError(f"pitch {np.degrees(pitch):g} deg is beyond the pitch limits {np.degrees(lo):g} .. "
                             f"{np.degrees(hi):g} deg of the turbine file")


def region(model: TurbineModel) -> tuple[Bound, ...]:
    """The region where the model holds, as bounds on its outputs: an induction generator within
    its pull-out slip (:func:`~wecs_ocp.linear.bench.pull_out_slip`, either sign), the rotor
    between standstill and :data:`OVERSPEED` times its rated speed (the synchronous speed over the
    gear ratio, or the rated generator speed of a variable-speed generator over its ratio), every
    pitch within its limits (plus :data:`PITCH_MARGIN`)."""
    t, sig = model.turbine, model.signals
    lo, hi = t.pitch.pitch_min - PITCH_MARGIN, t.pitch.pitch_max + PITCH_MARGIN
    bounds = []
    if is_variable_speed(t):
        drivetrain, generator = variable_speed_parts(t)
        rated = generator.rated_speed / drivetrain.ratio
    else:
        slip = abs(pull_out_slip(t))
        rated = synchronous_speed(t) / t.gearbox.ratio
        bounds.append(Bound(sig["slip"], -slip, slip, "the generator is beyond its pull-out slip"))
    bounds.append(Bound(sig["rotor_speed"], 0.0, OVERSPEED * rated,
                        f"the rotor speed is beyond {OVERSPEED:g} x its rated {rated:.4g} rad/s"))
    bounds += [Bound(name, lo, hi, "the pitch is beyond its limits") for role, name in sig.items()
               if role.startswith("pitch") and role[5:].isdigit()]
    return tuple(bounds)


def _check_start(op: OperatingPoint, bounds: tuple[Bound, ...]) -> None:
    for b in bounds:
        v = op.value(b.name)
        if not b.lo <= v <= b.hi:
            raise SimulationError(f"the trim at {op.wind:g} m/s, pitch {np.degrees(op.pitch):.3g} deg is outside the "
                                  f"region where the model holds: {b.what} ({b.name} = {v:.4g}, allowed {b.lo:.4g} .. "
                                  f"{b.hi:.4g}); start at a wind and pitch nearer the schedule")


class PiInTheLoop:
    """:class:`~wecs_ocp.mpc.baseline.GainScheduledPi` as a
    :class:`~wecs_ocp.simulate.SampledController`: it reads the electrical power (W) and sets the
    one collective pitch reference (rad) on every servo's position loop."""

    def __init__(self, pi: object, inputs: list[str], power: str) -> None:
        self.pi = pi
        self.sample_time = float(pi.settings.sample_time)  # type: ignore[attr-defined]
        self.inputs = tuple(inputs)
        self.measured: tuple[str, ...] = (power,)

    def initial(self) -> np.ndarray:
        return np.full(len(self.inputs), self.pi.reference)  # type: ignore[attr-defined]

    def step(self, t: float, measured: np.ndarray) -> np.ndarray:
        return np.full(len(self.inputs), self.pi.step(float(measured[0])))  # type: ignore[attr-defined]


class RoscoInTheLoop:
    """The ROSCO-like law (:class:`~wecs_ocp.control.RoscoController`) in the loop of a variable-speed
    turbine: it reads the generator speed, blade 1's pitch, the electrical power and the generator
    torque from the DAE, and the hub-height wind from the run's wind (ROSCO's ``HorWindV``, the
    input of its ``WE_Mode`` = 0 estimate); it sets the generator torque command and the one
    collective pitch reference on every actuator."""

    def __init__(self, law: RoscoController, wind: WindSeries, torque: str, pitch: list[str]) -> None:
        self.law, self.wind = law, wind
        self.sample_time = law.sample_time
        self.inputs = (torque, *pitch)
        speed, blade_pitch, _, power, generator_torque = law.measured
        self.measured: tuple[str, ...] = (speed, blade_pitch, power, generator_torque)

    def _spread(self, command: np.ndarray) -> np.ndarray:
        return np.concatenate([command[:1], np.full(len(self.inputs) - 1, command[1])])

    def initial(self) -> np.ndarray:
        return self._spread(self.law.initial())

    def step(self, t: float, measured: np.ndarray) -> np.ndarray:
        speed, pitch, power, torque = (float(v) for v in measured)
        return self._spread(self.law.step(t, np.array([speed, pitch, float(self.wind(t)), power, torque])))


def _rosco(model: TurbineModel, wind: WindSeries, op: OperatingPoint) -> RoscoInTheLoop:
    """The ROSCO-like law with the turbine file's parameters, sampled at :data:`ROSCO_SAMPLE_TIME`,
    started at the trim ``op`` (ROSCO's first call at its measurements: filters at rest)."""
    sig = model.signals
    torque = model.dae.role_name("u", "generator_torque_ref")
    measured = (sig["generator_speed"], sig["pitch1"], "input.wind", sig["electrical_power"], sig["electromagnetic_torque"])
    initial = RoscoMeasurement(op.value(sig["generator_speed"]), op.value(sig["pitch1"]), float(wind(0.0)),
                               op.value(sig["electrical_power"]), op.value(sig["electromagnetic_torque"]))
    law = RoscoController(rosco_params_from_turbine(model.turbine), sample_time=ROSCO_SAMPLE_TIME,
                          inputs=(torque, model.pitch_inputs()[0]), measured=measured, initial=initial)
    return RoscoInTheLoop(law, wind, torque, model.pitch_inputs())


def _baseline(model: TurbineModel, wind: WindSeries, t_end: float, pitch0: float) -> PiInTheLoop:
    """The baseline PI of the closed loop (default settings), with its notch at the largest
    pitch-to-power resonance of this model at the run's mean wind, started at ``pitch0`` (rad)."""
    from dataclasses import replace

    from .mpc import GainScheduledPi, PiSettings, control_model
    from .mpc.baseline import power_resonance

    angle = model if model.pitch_input == "angle" else with_options(model, pitch_input="angle")
    mean_wind = round(float(np.mean(wind(np.linspace(0.0, t_end, 201)))), 1)
    key = (id(model.turbine), model.preset.name, model.meta.get("sections"), model.meta.get("gearbox"),
           model.shear_exponent, mean_wind)
    if key not in _NOTCHES:   # the linearisation of the whole turbine: once per model and mean wind
        lin = angle if angle.aero != "algebraic" else with_options(angle, aero="rootfinder")
        _NOTCHES[key] = (model.turbine, power_resonance(lin, mean_wind))
    if id(model.turbine) not in _CONTROL_MODELS:
        _CONTROL_MODELS[id(model.turbine)] = (model.turbine, control_model(model.turbine))
    settings = replace(PiSettings(), notch_frequency=_NOTCHES[key][1])
    pi = GainScheduledPi(_CONTROL_MODELS[id(model.turbine)][1], settings, pitch0=pitch0)
    return PiInTheLoop(pi, angle.pitch_inputs(), model.signals["electrical_power"])


# per process: the PI's control model per turbine and its notch per model and mean wind (the turbine is kept
# with its entry, so that its id stays its own)
_CONTROL_MODELS: dict[int, tuple[Turbine, Any]] = {}
_NOTCHES: dict[tuple[object, ...], tuple[Turbine, float]] = {}


def _run_mpc(turbine: Turbine, wind: WindSeries, preset: str, t_end: float,
             progress: Callable[[float, float], None] | None) -> Run:
    """The NMPC against the ``dq`` or ``paper`` plant (:func:`~wecs_ocp.mpc.closed_loop.run_closed_loop`)."""
    from .mpc import ClosedLoopSettings, metrics, run_closed_loop

    if preset not in ("dq", "paper"):
        raise ParameterError(f"the MPC runs against the dq or paper plant, not the '{preset}' preset; give --preset dq")
    start = time.perf_counter()
    res = run_closed_loop(turbine, wind, t_end, "mpc", ClosedLoopSettings(plant=preset), progress=progress)
    wall = time.perf_counter() - start
    units = {"wind": "m/s", "power": "W", "generator_speed": "rad/s", "rotor_speed": "rad/s", "pitch": "rad",
             "pitch_rate": "rad/s", "current": "A", "current_max": "A", "voltage": "V", "command": "V",
             "tower_top_acc": "m/s^2", "tower_base_moment": "N m", "lss_torque": "N m", "blade_root_moment": "N m",
             "wind_estimate": "m/s"}
    names = [c for c in res.data if c != "time"]
    series = TimeSeries(res.data["time"], tuple(f"closed_loop.{c}" for c in names), tuple(units[c] for c in names),
                        np.column_stack([res.data[c] for c in names]), {"controller": "mpc", "plant": preset,
                                                                         "complete": True, "wall_time_s": wall})
    model = build_model(turbine, preset)
    return Run(model, series, wind, wall, "mpc", metrics(res))


_SECTION_KEYS = ("f_axial", "v_axial", "f_tangential", "v_tangential", "m_pitch", "w_pitch")


def required_outputs(model: TurbineModel) -> set[str]:
    """The DAE outputs that :func:`derived`, :func:`summary` and the run's figures read."""
    names = set(model.signals.values())
    for b in range(1, model.n_blades + 1):
        for key in _SECTION_KEYS:
            names.update(model.section_names(b, key))
    names.update(n for n in model.dae.output_names if n.endswith(".p_source") or n.startswith("generator.i_"))
    return names


def derived_names(model: TurbineModel) -> list[str]:
    """The names of the columns :func:`derived` adds."""
    names = ["derived.aero_power", "derived.lss_power", "derived.hss_power", "derived.electrical_power",
             "derived.gear_ratio", "derived.cp", "derived.tsr", "derived.tower_top_deflection"]
    if model.preset.flexible_rotor:
        names += ["derived.blade_tip_deflection", "derived.blade_tip_deflection_with_tower"]
    return names


def column_names(model: TurbineModel, outputs: Collection[str] | None = None) -> list[str]:
    """The column names of a run's results (``outputs`` as in :func:`run`)."""
    keep = None if outputs is None else set(outputs) | required_outputs(model)
    return result_names(model.dae, keep) + derived_names(model)


def result_bytes(model: TurbineModel, t_end: float, dt: float, outputs: Collection[str] | None = None) -> int:
    """The size of a run's results in memory (bytes): samples x columns x 8."""
    return int((round(t_end / dt) + 1) * (len(column_names(model, outputs)) + 1) * 8)


def derived(model: TurbineModel, s: TimeSeries) -> TimeSeries:
    """Add ``derived.*`` columns: powers (W), torques (N m), Cp, tip-speed ratio, deflections (m)."""
    sig = model.signals
    t = model.turbine
    B = model.n_blades
    aero = np.zeros(len(s.t))
    if "aero_pitch_moment" in sig:   # a rotor-lumped aerodynamics (the reduced preset's surface): its three ports
        for force, speed in (("aero_torque", "aero_speed"), ("thrust", "aero_axial_velocity"),
                             ("aero_pitch_moment", "pitch_rate1")):
            aero += s[sig[force]] * s[sig[speed]]
    for b in range(1, B + 1) if "aero_pitch_moment" not in sig else ():
        for force, speed in zip(_SECTION_KEYS[::2], _SECTION_KEYS[1::2], strict=True):
            for f_name, v_name in zip(model.section_names(b, force), model.section_names(b, speed), strict=True):
                aero += s[f_name] * s[v_name]
    omega, omega_g = s[sig["rotor_speed"]], s[sig["generator_speed"]]
    wind = s["input.wind"]
    area = np.pi * t.rotor_radius**2
    p_wind = 0.5 * t.environment.air_density * area * np.maximum(wind, 1e-6) ** 3
    cols: dict[str, tuple[np.ndarray, str]] = {
        "derived.aero_power": (aero, "W"),
        "derived.lss_power": (s[sig["lss_torque"]] * omega, "W"),
        "derived.hss_power": (s[sig["hss_torque"]] * omega_g, "W"),
        "derived.electrical_power": (s[sig["electrical_power"]], "W"),
        "derived.gear_ratio": (omega_g / np.where(np.abs(omega) > 1e-9, omega, np.nan), "-"),
        "derived.cp": (aero / p_wind, "-"),
        "derived.tsr": (omega * t.rotor_radius / np.maximum(wind, 1e-6), "-"),
        "derived.tower_top_deflection": (s[sig["tower_top_fa"]], "m"),
    }
    if model.preset.flexible_rotor:
        cols["derived.blade_tip_deflection"] = (s[sig["blade1_tip_flap"]], "m")
        cols["derived.blade_tip_deflection_with_tower"] = (s[sig["blade1_tip_flap"]] + s[sig["tower_top_fa"]], "m")
    return s.with_columns(cols)


def energy_audit(model: TurbineModel, s: TimeSeries) -> dict[str, float]:
    """Energy over the run (J): aerodynamic work in, electrical energy out (to the grid and its
    load), pitch-drive work, dissipation, change of stored energy (kinetic, strain, magnetic) and
    the centrifugal-stiffening exchange with the rotor speed. The external total and dissipation are
    IDAS quadratures; the split of the external work is by the trapezoidal rule on the output grid."""
    def work(p: np.ndarray) -> float:
        return float(np.trapezoid(p, s.t))

    pitch = sum(work(s[n]) for n in s.names if n.endswith(".p_source") and n.startswith("pitch"))
    return {
        "aero_work": work(s["derived.aero_power"]),
        # the grid's source, or the stiff grid inside the reduced preset's generator
        "electrical_out": -work(s["grid.p_source"] if "grid.p_source" in s.names else s["generator.p_source"]),
        "pitch_drive_work": pitch,
        "dissipated": float(s["energy.dissipated"][-1]),
        "stored_change": float(s["energy.stored"][-1] - s["energy.stored"][0]),
        "modulation": float(s["energy.modulation"][-1]),
        "external_total": float(s["energy.external"][-1]),
    }


def _window(s: TimeSeries) -> tuple[float, float]:
    t_end = float(s.t[-1])
    if t_end >= PAPER_WINDOW[1]:
        return PAPER_WINDOW
    return (0.5 * t_end, t_end)


def one_p_amplitude(values: np.ndarray, azimuth: np.ndarray) -> float:
    """Amplitude of the once-per-revolution content of ``values`` sampled at the blade's
    ``azimuth`` (rad): the least-squares fit c0 + a cos(psi) + b sin(psi), sqrt(a^2 + b^2); in the
    unit of ``values`` (the root edgewise moment's gravity load is g sum m_i r_i at 1P).

    Raises
    ------
    ParameterError
        Fewer than three samples, or the azimuth does not sweep a revolution's worth of angles.
    """
    psi = np.asarray(azimuth, dtype=float)
    basis = np.column_stack([np.ones_like(psi), np.cos(psi), np.sin(psi)])
    if len(psi) < 3 or np.linalg.matrix_rank(basis) < 3:
        raise ParameterError(f"1P amplitude: the {len(psi)} samples' azimuths ({np.ptp(psi):.3g} rad) do not fix a "
                             "cos/sin fit; run the rotor through at least part of a revolution")
    coef = np.linalg.lstsq(basis, np.asarray(values, dtype=float), rcond=None)[0]
    return float(np.hypot(coef[1], coef[2]))


def summary(r: Run) -> dict[str, object]:
    """The figures the paper reports (contract keys of ``wecs-ocp simulate --json``); for an MPC
    run, the closed loop's metrics (:func:`~wecs_ocp.mpc.closed_loop.metrics`) and its means.

    Means over the window: shaft torques (N m), the generator's electromagnetic torque
    ``generator_torque_nm`` (N m, on the high-speed shaft), the rotor speed (rad/s and rpm),
    powers (W), section forces (N), Cp and the tip-speed ratio; maxima over the run: deflections
    (m). A key the turbine has no quantity for is None (the gearbox vibration of a ratio
    drivetrain). ``integrator``: IDAS's work over the run (steps, residual and Jacobian
    evaluations and the seconds in them, :data:`~wecs_ocp.simulate.INTEGRATOR_COUNTERS`).
    """
    if r.loop_metrics is not None:
        return _loop_summary(r)
    s, model = r.series, r.model
    t0, t1 = _window(s)
    w = s.window(t0, t1)
    sig = model.signals

    def mean(name: str) -> float:
        return float(np.mean(w[name]))

    def peak(name: str) -> float:
        return float(np.max(np.abs(s[name])))

    lumped = "aero_pitch_moment" in sig   # the reduced preset's surface has no sections
    out: dict[str, object] = {
        "preset": model.preset.name,
        "t_end_s": float(s.t[-1]),
        "window_s": [t0, t1],
        "lss_torque_nm": mean(sig["lss_torque"]),
        "hss_torque_nm": mean(sig["hss_torque"]),
        "gear_ratio": mean("derived.gear_ratio"),
        "rotor_speed_rad_s": mean(sig["rotor_speed"]),
        "rotor_speed_rpm": mean(sig["rotor_speed"]) * RPM,
        "generator_torque_nm": mean(sig["electromagnetic_torque"]),
        "aero_power_w": mean("derived.aero_power"),
        "lss_power_w": mean("derived.lss_power"),
        "hss_power_w": mean("derived.hss_power"),
        "electrical_power_w": mean("derived.electrical_power"),
        "section_tangential_force_n": [] if lumped else [mean(n) for n in model.section_names(1, "f_tangential")],
        "section_axial_force_n": [] if lumped else [mean(n) for n in model.section_names(1, "f_axial")],
        "cp_mean": mean("derived.cp"),
        "tsr_mean": mean("derived.tsr"),
        "tower_top_deflection_max_m": peak("derived.tower_top_deflection"),
        "gearbox_vibration_max_m": peak(sig["gearbox_vibration"]) if "gearbox_vibration" in sig else None,
        "energy_balance_rel_error": energy_balance_error(s),
        "energy_audit_j": energy_audit(model, s),
        "wall_time_s": r.wall_time_s,
        "realtime_factor": float(s.t[-1] - s.t[0]) / r.wall_time_s,
        "controller": r.controller,
        "integrator": {k: s.meta[k] for k in INTEGRATOR_COUNTERS if k in s.meta},
    }
    if model.preset.flexible_rotor:
        out["blade_tip_deflection_max_m"] = peak("derived.blade_tip_deflection")
        out["blade_tip_deflection_with_tower_max_m"] = peak("derived.blade_tip_deflection_with_tower")
        out["blade_root_edge_moment_1p_amplitude_nm"] = one_p_amplitude(w[sig["blade1_root_edge_moment"]],
                                                                        w[sig["azimuth"]])
    else:
        out["blade_tip_deflection_max_m"] = 0.0   # rigid blades
    return out


def _loop_summary(r: Run) -> dict[str, object]:
    s = r.series
    t0, t1 = _window(s)
    w = s.window(t0, t1)
    return {"preset": r.model.preset.name, "controller": r.controller, "t_end_s": float(s.t[-1]), "window_s": [t0, t1],
            "rotor_speed_rad_s": float(np.mean(w["closed_loop.rotor_speed"])),
            "lss_torque_nm": float(np.mean(w["closed_loop.lss_torque"])),
            "electrical_power_w": float(np.mean(w["closed_loop.power"])), **(r.loop_metrics or {}),
            "wall_time_s": r.wall_time_s, "realtime_factor": float(s.t[-1] - s.t[0]) / r.wall_time_s}
