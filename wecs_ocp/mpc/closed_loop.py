"""Closed loop: the NMPC or the baseline against the full turbine, sample and hold, and its metrics.

Each sample k (t_k = k T_s): the plant is measured at t_k; the controller computes its command
(the MPC: EKF update, solve, EKF prediction; the PI: from the measured power); the plant is
integrated over [t_k, t_k+1] with the command held and the wind linear between its values at
t_k and t_k+1 (:class:`~.plant.SampledPlant`). Both controllers start from the same steady
state at the first wind sample and the pitch that gives rated power there (the control model's).

The baseline (``controller="baseline"``) is the turbine's: the gain-scheduled PI on power
(:mod:`.baseline`, ``"pi"``) for the fixed-speed turbine on the grid, and for a torque-commanded
generator the ROSCO-like law of the turbine file's ``[controller]``
(:class:`~wecs_ocp.control.RoscoController`, ``"rosco"``: torque and collective pitch, its wind
the plant's hub wind as ROSCO's ``WE_Mode`` 0 reads it). With a torque-commanded generator the MPC
commands the pitch reference and the generator torque follows the control model's torque law
(:class:`~.model.TorqueLaw`, the static schedule of regions 1.5 to 3) at the measured generator
speed, held over the sample. A variable-speed plant starts from its controlled trim at the first wind sample.

The full plant's physics beyond the section BEM in the hub wind (:class:`PlantOptions`): Øye's
dynamic inflow and dynamic stall on every section, gravity on the blade sections as they turn
(the turbine file's ``environment.gravity``, or overridden), and a full-field wind: given a
:class:`~wecs_ocp.wind_field.WindBox` as the wind, the plant's sections sample the box as they
turn (``build_model(..., wind_box=)``, the plant's ``time`` input the closed loop's clock) while
the controllers see what they see with a point wind: the measurements and, for the perfect
preview and the full-state feedback, the box's rotor-effective wind
(:meth:`~wecs_ocp.wind_field.WindBox.rotor_effective`), which is also the plant's hub input. The
MPC keeps its control model (quasi-steady surface, no gravity, one wind for the disc) whatever
the plant.

Metrics (:func:`metrics`, the keys of ``wecs-ocp mpc --json``): power mean, RMS error against
rated and maximum; pitch travel (sum of |delta beta|, deg) and the standard deviation of the
pitch rate (deg/s); the largest motor current (A, any blade); damage-equivalent loads by
rainflow counting (the ``rainflow`` package, ASTM E1049-85, half cycles counted as 0.5) of the
tower-base fore-aft moment and the low-speed-shaft torque (Woehler exponent m = 4) and the
blade-1 root flapwise moment (m = 10): DEL = (sum_i n_i S_i^m / N_eq)^(1/m) with S_i the cycle
ranges and N_eq the run's duration in seconds (a 1 Hz equivalent load); the largest constraint
violation as a fraction of its limit (voltage, current, pitch range, pitch rate; 0 if none);
for the MPC the solve time (median, maximum), the median iteration count and the fallbacks; for
the PI the frequency of its power notch (``notch_frequency_hz``, NaN without one).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from ..control import RoscoController, RoscoMeasurement, rosco_params_from_turbine
from ..errors import Interrupted, ParameterError, is_interrupt, sigint_received
from ..model.aero.dynamic_inflow import DYNAMIC_INFLOW
from ..model.aero.dynamic_stall import DYNAMIC_STALL
from ..model.turbine import BEM_FORMS, build_model
from ..parameters import Turbine, with_changes
from ..wind import WindSeries
from ..wind_field import WindBox
from .baseline import GainScheduledPi, PiSettings, power_resonance
from .estimator import EkfSettings, ExtendedKalmanFilter
from .model import ControlModel, control_model
from .nmpc import MpcSolveError, MpcStep, NmpcController, NmpcSettings
from .plant import ModelPlant, PlantSample, SampledPlant

COLUMNS = ("time", "wind", "power", "generator_speed", "rotor_speed", "pitch", "pitch_rate", "current", "current_max",
           "voltage", "command", "tower_top_acc", "tower_base_moment", "lss_torque", "blade_root_moment", "wind_estimate")
#: the controllers of :func:`run_closed_loop`
CONTROLLERS = ("mpc", "baseline", "pi", "rosco")


@dataclass(frozen=True)
class PlantOptions:
    """The full plant's physics options (the ``dq`` and ``paper`` plants; the control model as the plant has none).

    Attributes
    ----------
    dynamic_inflow : {"none", "oye"}
        The section BEM quasi-steady, or with Øye's filters on the induced velocities
        (:mod:`~wecs_ocp.model.aero.dynamic_inflow`).
    dynamic_stall : {"none", "oye"}
        The static polar, or Øye's separation-point model (:mod:`~wecs_ocp.model.aero.dynamic_stall`).
    gravity : bool, optional
        Gravity (the turbine file's ``environment.g``) on the plant's blade sections as they turn,
        the plant turbine's ``environment.gravity``; None: the turbine file's.
    aero : {"algebraic", "rootfinder"}
        The section BEM's inflow angles as the plant DAE's algebraic variables, integrated by IDAS
        (default), or solved by CasADi's rootfinder inside every residual evaluation, the ODE form
        integrated by CVODES. The same equations; the algebraic form at its tolerance
        (:data:`~.plant.PLANT_TOLERANCE`) is the closer to a tight reference and a third of the
        cost per sample (``python benchmarks/bench_plant.py``).
    """

    dynamic_inflow: str = "none"
    dynamic_stall: str = "none"
    gravity: bool | None = None
    aero: str = "algebraic"

    def __post_init__(self) -> None:
        for label, value, allowed in (("dynamic_inflow", self.dynamic_inflow, DYNAMIC_INFLOW),
                                      ("dynamic_stall", self.dynamic_stall, DYNAMIC_STALL)):
            if value not in allowed:
                raise ParameterError(f"PlantOptions: {label} '{value}' is not known; expected one of {', '.join(allowed)}")
        if self.aero not in BEM_FORMS:
            raise ParameterError(f"PlantOptions: aero '{self.aero}' is not known; expected one of {', '.join(BEM_FORMS)}")
        if self.gravity is not None and not isinstance(self.gravity, bool):
            raise ParameterError(f"PlantOptions: gravity must be True, False or None (the turbine file's), got "
                                 f"{self.gravity!r}")

    @property
    def unsteady(self) -> bool:
        """Whether the plant has dynamic inflow or dynamic stall."""
        return (self.dynamic_inflow, self.dynamic_stall) != ("none", "none")

    def plant_turbine(self, turbine: Turbine) -> Turbine:
        """``turbine`` with the plant's gravity (itself when the option is None or the file's)."""
        if self.gravity is None or self.gravity == turbine.environment.gravity:
            return turbine
        return with_changes(turbine, environment={"gravity": self.gravity})

    def describe(self, turbine: Turbine, full_field: bool) -> dict[str, str | bool]:
        """The options as the plant runs them (gravity resolved against ``turbine``), for a JSON echo."""
        return {"dynamic_inflow": self.dynamic_inflow, "dynamic_stall": self.dynamic_stall,
                "gravity": bool(self.plant_turbine(turbine).environment.gravity), "full_field": full_field,
                "plant_aero": self.aero}


@dataclass(frozen=True)
class ClosedLoopSettings:
    """Closed-loop options.

    Attributes
    ----------
    plant : {"dq", "paper", "model"}
        The plant: the full turbine (dq or abc generator) or the control model itself (no mismatch).
    estimator : {"ekf", "full-state"}
        The MPC's state: the EKF on the measurements, or the plant's states mapped to the model's
        (with the true hub wind).
    preview : {"persistence", "perfect"}
        The MPC's wind over the horizon: the current estimate held, or the true future hub wind.
    pi_notch : bool
        Give the PI the notch of :func:`~.baseline.power_resonance` on the full plant (at the run's
        mean wind) unless ``pi.notch_frequency`` is set; the control-model plant has no notch.
    plant_options : PlantOptions
        The full plant's dynamic inflow, dynamic stall and gravity (default: none, none, the
        turbine file's gravity). The full-field wind is the run's wind (:func:`run_closed_loop`).
    nmpc : NmpcSettings; pi : PiSettings; ekf : EkfSettings
    plant_sections : int, optional
        Blade sections of the full plant (``build_model(..., sections=)``; default the turbine file's).
    """

    plant: str = "dq"
    estimator: str = "ekf"
    preview: str = "persistence"
    pi_notch: bool = True
    plant_options: PlantOptions = field(default_factory=PlantOptions)
    nmpc: NmpcSettings = field(default_factory=NmpcSettings)
    pi: PiSettings = field(default_factory=PiSettings)
    ekf: EkfSettings = field(default_factory=EkfSettings)
    plant_sections: int | None = None

    def __post_init__(self) -> None:
        if self.plant_sections is not None and not (isinstance(self.plant_sections, int) and self.plant_sections >= 1):
            raise ParameterError(f"ClosedLoopSettings: plant_sections must be a whole number >= 1, got {self.plant_sections!r}")
        for label, value, allowed in (("plant", self.plant, ("dq", "paper", "model")),
                                      ("estimator", self.estimator, ("ekf", "full-state")),
                                      ("preview", self.preview, ("persistence", "perfect"))):
            if value not in allowed:
                raise ParameterError(f"ClosedLoopSettings: {label} '{value}' is not known; expected one of "
                                     f"{', '.join(allowed)}")
        o = self.plant_options
        if self.plant == "model" and (o.unsteady or o.gravity is not None):
            raise ParameterError("ClosedLoopSettings: the control model as the plant (plant 'model') has the quasi-steady "
                                 "aerodynamic surface and no gravity loads; dynamic inflow, dynamic stall and gravity are "
                                 "options of the full plant: use plant 'dq' or drop the plant options")
        if self.plant == "paper" and o.unsteady:
            raise ParameterError("ClosedLoopSettings: the paper plant (abc generator) starts from the trim of its dq twin, "
                                 "which has no dynamic-inflow or dynamic-stall states; use plant 'dq' with "
                                 f"dynamic_inflow '{o.dynamic_inflow}', dynamic_stall '{o.dynamic_stall}'")
        if abs(self.nmpc.sample_time - self.pi.sample_time) > 1e-12:
            raise ParameterError(f"ClosedLoopSettings: the MPC and PI sample times differ ({self.nmpc.sample_time} s, "
                                 f"{self.pi.sample_time} s); give both the same")

    @property
    def sample_time(self) -> float:
        return self.nmpc.sample_time


@dataclass(frozen=True)
class ClosedLoopResult:
    """One closed-loop run: ``data[name]`` arrays over the samples (:data:`COLUMNS`, SI), the
    controller, the MPC steps' statistics and the fallback events (time, status, violations).
    ``solve_times`` has every solve, failed ones included; ``iterations`` the converged solves'."""

    controller: str
    data: dict[str, np.ndarray]
    settings: ClosedLoopSettings
    solve_times: np.ndarray
    iterations: np.ndarray
    fallbacks: list[tuple[float, str, tuple[str, ...]]]
    limits: dict[str, float]
    rated_power: float
    notch_frequency: float | None = None


def closed_loop_plant(turbine: Turbine, settings: ClosedLoopSettings, controller: str, model: ControlModel | None = None,
                      box: WindBox | None = None) -> SampledPlant | ModelPlant:
    """The plant of ``settings`` for ``controller`` ("mpc": the control model's pitch input as its
    command, the motor voltages of DC servos or the actuators' pitch references; "pi", "rosco": the
    pitch references of the servos' position loop or of the actuators): the control ``model``
    itself, or the full turbine with the plant options (gravity through the turbine's
    ``environment.gravity``) sampling ``box`` if given, and the map of its states onto the control
    model's if ``model`` is given (full-state feedback).

    Raises
    ------
    ParameterError
        Plant 'model' without the control ``model``.
    """
    pitch_input = model.model.pitch_input if controller == "mpc" and model is not None else (
        "voltage" if controller == "mpc" else "angle")
    if settings.plant == "model":
        if model is None:
            raise ParameterError("closed_loop_plant: plant 'model' is the control model itself: pass "
                                 "model=control_model(turbine)")
        return ModelPlant(model, settings.sample_time, pitch_input=pitch_input)
    o = settings.plant_options
    full = build_model(o.plant_turbine(turbine), settings.plant, pitch_input=pitch_input, dynamic_inflow=o.dynamic_inflow,
                       dynamic_stall=o.dynamic_stall, wind_box=box, sections=settings.plant_sections, aero=o.aero)
    return SampledPlant(full, settings.sample_time, roles=() if model is None else model.state_roles)


def hub_wind(turbine: Turbine, wind: WindSeries | WindBox, t_end: float, settings: ClosedLoopSettings) -> WindSeries:
    """The wind the controllers see and the plant's hub input: ``wind`` itself, or a box's rotor-effective wind.

    Raises
    ------
    ParameterError
        A box with the control model as the plant, or a box shorter than ``t_end`` (s).
    """
    if not isinstance(wind, WindBox):
        return wind
    if settings.plant == "model":
        raise ParameterError("run_closed_loop: a wind box is sampled by the full plant's blade sections; the control "
                             "model as the plant (plant 'model') takes one wind: use plant 'dq', or pass "
                             "box.rotor_effective(turbine.rotor_radius) as the wind")
    span = float(wind.time[-1] - wind.time[0])
    if span < t_end - 1e-9:
        raise ParameterError(f"run_closed_loop: the wind box '{wind.description}' lasts {span:g} s, shorter than the run "
                             f"(t_end {t_end:g} s); generate a box of at least {t_end:g} s or shorten the run")
    return wind.rotor_effective(turbine.rotor_radius, turbine.turbine.hub_height)


def run_closed_loop(turbine: Turbine, wind: WindSeries | WindBox, t_end: float, controller: str = "mpc",
                    settings: ClosedLoopSettings | None = None, *, model: ControlModel | None = None,
                    nmpc: NmpcController | None = None,
                    progress: Callable[[float, float], None] | None = None) -> ClosedLoopResult:
    """Run one controller against the plant over ``t_end`` seconds of ``wind``.

    Parameters
    ----------
    turbine : Turbine
    wind : WindSeries or WindBox
        Hub-height wind (m/s), or a full-field box (the time axis from its first time) that the full
        plant's sections sample as they turn; the controllers and the plant's hub input then take
        its rotor-effective wind (:func:`hub_wind`), and ``data["wind"]`` is that.
    t_end : float (s)
    controller : {"mpc", "baseline", "pi", "rosco"}
        The NMPC, or the turbine's baseline: "baseline" is "rosco" for a torque-commanded generator
        (the control model has a torque law), else "pi"; the result's ``controller`` names the law
        that ran.
    settings : ClosedLoopSettings, optional
    model : ControlModel, optional
        The control model (built if not given, about 7 s).
    nmpc : NmpcController, optional
        A controller to reuse (its NLP is built once; it is reset here).
    progress : callable(t, t_end), optional
        Called after each sample.

    Raises
    ------
    ParameterError
        Unknown controller, a baseline that does not fit the turbine, t_end not positive, a box the
        run cannot take (:func:`hub_wind`).
    SimulationError
        The plant integration failed.
    Interrupted
        Ctrl-C; ``.partial`` is the ClosedLoopResult of the samples done (None before the first).
    """
    s = settings or ClosedLoopSettings()
    if controller not in CONTROLLERS:
        raise ParameterError(f"run_closed_loop: controller '{controller}' is not known; expected one of "
                             f"{', '.join(CONTROLLERS)}")
    if not t_end > 0:
        raise ParameterError(f"run_closed_loop: t_end must be positive, got {t_end}")
    box = wind if isinstance(wind, WindBox) else None
    wind = hub_wind(turbine, wind, t_end, s)
    cm = model or control_model(turbine)
    controller = resolve_controller(cm, controller)
    Ts = s.sample_time
    n = int(round(t_end / Ts))
    times = Ts * np.arange(n + 1)
    v = wind(times)
    plant = closed_loop_plant(turbine, s, controller, cm, box)
    x_eq, u_eq = cm.steady_state(float(v[0]), power=cm.params["rated_power"]) if v[0] > cm.params["rated_wind"] else \
        cm.steady_state(float(v[0]), pitch=cm.params["pitch_min"])
    beta_eq = x_eq[cm.index("pitch")] if cm.has("pitch") else u_eq   # an ideal actuator's pitch is its command
    pitch0 = float(np.clip(beta_eq, cm.params["pitch_min"], cm.params["pitch_max"]))
    x, command = plant.initial_state(float(v[0]), pitch0)
    rows: list[list[float]] = []
    solve_times: list[float] = []
    iterations: list[int] = []
    fallbacks: list[tuple[float, str, tuple[str, ...]]] = []
    if controller == "mpc":
        mpc = nmpc or NmpcController(cm, s.nmpc)
        mpc.reset()
        mpc._u_prev = command
        # the filter starts from the control model's own equilibrium at the first wind and pitch:
        # the plant's state mapped onto the model's is not one at high pitch (the blade modes'
        # load shapes are those of one wind, 1.3 x rated), and starting there kicked the wind estimate
        # by up to 7 m/s at 20 m/s
        ekf = ExtendedKalmanFilter(cm, Ts, cm.steady_state(float(v[0]), pitch=pitch0)[0], float(v[0]), s.ekf) \
            if s.estimator == "ekf" else None
    elif controller == "pi":
        pi_settings = s.pi
        if s.pi_notch and pi_settings.notch_frequency is None and isinstance(plant, SampledPlant):
            pi_settings = replace(pi_settings, notch_frequency=power_resonance(plant.model, float(np.mean(v))))
        pi = GainScheduledPi(cm, pi_settings, pitch0=pitch0)
    torque = 0.0
    if plant.torque_commanded:   # the trim's torque (the generator's state) as the first command
        torque = plant.sample(x, command, float(v[0]), float(times[0])).generator_torque
    if controller == "rosco":
        rosco = _rosco(turbine, plant, x, command, float(v[0]), Ts)
    voltage_input = cm.model.pitch_input == "voltage"
    # an ideal actuator's pitch steps at the samples (its rate output is zero): the column carries
    # the sample's mean rate, the step over the sample time, which the rate limit bounds
    stepped, last_pitch = not cm.has("pitch_rate"), pitch0
    try:
        for k in range(n):
            meas: PlantSample = plant.sample(x, command, float(v[k]), float(times[k]), torque)
            wind_est = float(v[k])
            if controller == "rosco":
                torque, command = (float(c) for c in rosco.step(float(times[k]), np.array(
                    [meas.generator_speed, meas.pitch, float(v[k]), meas.power, meas.generator_torque])))
            elif controller == "mpc":
                if ekf is not None:
                    y = np.array([getattr(meas, name) for name in cm.measurements])
                    ekf.update(y, meas.voltage if voltage_input else command)
                    x_est, wind_est = ekf.state, ekf.wind
                else:
                    x_est = plant.full_state(x, command, float(v[k]), float(times[k]))
                preview = wind(times[k] + mpc.settings.stage_starts) if s.preview == "perfect" else wind_est
                try:
                    step: MpcStep = mpc.step(x_est, preview)
                    solve_times.append(step.solve_time)
                    iterations.append(step.iterations)
                except MpcSolveError as exc:
                    if sigint_received():   # IPOPT stops with "NonIpopt_Exception_Thrown" on Ctrl-C
                        raise Interrupted("interrupted during the NMPC solve") from None
                    fallbacks.append((float(times[k]), exc.status, tuple(exc.violations[:3])))
                    solve_times.append(exc.solve_time)   # a failed solve took its time too, often the longest
                    if exc.fallback is not None:
                        step = exc.fallback
                    else:
                        step = MpcStep(u=command, plan_x=np.zeros((0, cm.nx)), plan_u=np.array([command]), status=exc.status,
                                       success=False, iterations=0, solve_time=0.0, cost=float("nan"), fallback=True)
                command = step.u
                if cm.torque_law is not None:   # the generator follows the model's torque law
                    torque = cm.torque_law(meas.generator_speed)
                if ekf is not None:
                    ekf.predict(command)
            else:
                command = pi.step(meas.power)
            rate = (meas.pitch - last_pitch) / Ts if stepped else meas.pitch_rate
            last_pitch = meas.pitch
            rows.append([times[k], v[k], meas.power, meas.generator_speed, meas.rotor_speed, meas.pitch, rate,
                         meas.current, meas.current_max, meas.voltage, command, meas.tower_top_acc, meas.tower_base_moment,
                         meas.lss_torque, meas.blade_root_moment, wind_est])
            x = plant.step(x, command, float(v[k]), float(v[k + 1]), float(times[k]), torque)
            if progress is not None:
                progress(float(times[k + 1]), float(times[-1]))
    except (KeyboardInterrupt, RuntimeError, Interrupted) as exc:
        if not is_interrupt(exc):
            raise
        t_stop = float(times[len(rows)])
        partial = _result(controller, rows, s, solve_times, iterations, fallbacks, cm,
                          pi.settings.notch_frequency if controller == "pi" else None) if rows else None
        raise Interrupted(f"interrupted at t = {t_stop:.4g} s ({controller} closed loop)", partial=partial,
                          time=t_stop) from None
    return _result(controller, rows, s, solve_times, iterations, fallbacks, cm,
                   pi.settings.notch_frequency if controller == "pi" else None)


def resolve_controller(model: ControlModel, controller: str) -> str:
    """The law ``controller`` names for the turbine of ``model``: "baseline" is "rosco" when the control
    model has a torque law (a torque-commanded generator), else "pi".

    Raises
    ------
    ParameterError
        "pi" (the fixed-speed turbine's PI on power, designed on a voltage-driven servo) for a
        torque-commanded generator, or "rosco" for a turbine without one.
    """
    variable = model.torque_law is not None
    if controller == "baseline":
        return "rosco" if variable else "pi"
    if controller == "pi" and (variable or model.model.pitch_input != "voltage"):
        raise ParameterError(f"run_closed_loop: the PI baseline ('pi') is the fixed-speed turbine's (a PI on power through "
                             f"the DC servo); {model.turbine.name} has a torque-commanded generator: use 'baseline' "
                             "(its ROSCO-like law, 'rosco')")
    if controller == "rosco" and not variable:
        raise ParameterError(f"run_closed_loop: the ROSCO-like law ('rosco') commands a generator's torque; "
                             f"{model.turbine.name}'s generator is on the grid: use 'baseline' (its PI, 'pi')")
    return controller


def _rosco(turbine: Turbine, plant: SampledPlant, x: np.ndarray, pitch: float, wind: float,
           sample_time: float) -> RoscoController:
    """The ROSCO-like law of the turbine file at the sample time, started at the plant's state ``x``
    (ROSCO's first call at its measurements: filters at rest); its inputs and measurements named
    by the plant's signals of their roles."""
    sig, dae = plant.model.signals, plant.model.dae
    torque_name = dae.role_name("u", "generator_torque_ref")
    first = plant.sample(x, pitch, wind)   # the generator's torque is its state (the converter's lag)
    initial = RoscoMeasurement(first.generator_speed, first.pitch, wind, first.power, first.generator_torque)
    measured = (sig["generator_speed"], sig["pitch1"], dae.role_name("u", "wind"), sig["electrical_power"],
                sig["electromagnetic_torque"])
    return RoscoController(rosco_params_from_turbine(turbine), sample_time=sample_time,
                           inputs=(torque_name, plant.model.pitch_inputs()[0]), measured=measured, initial=initial)


def _result(controller: str, rows: list[list[float]], s: ClosedLoopSettings, solve_times: list[float],
            iterations: list[int], fallbacks: list[tuple[float, str, tuple[str, ...]]], cm: ControlModel,
            notch_frequency: float | None) -> ClosedLoopResult:
    arr = np.array(rows)
    p = cm.params
    limits = {k: p[k] for k in ("voltage_limit", "current_limit", "pitch_min", "pitch_max", "pitch_rate_limit") if k in p}
    return ClosedLoopResult(controller=controller, data={c: arr[:, j] for j, c in enumerate(COLUMNS)}, settings=s,
                            solve_times=np.array(solve_times), iterations=np.array(iterations, dtype=float),
                            fallbacks=fallbacks, limits=limits, rated_power=p["rated_power"],
                            notch_frequency=notch_frequency)


def damage_equivalent_load(signal: np.ndarray, m: float, n_eq: float) -> float:
    """(sum n_i S_i^m / n_eq)^(1/m) over the rainflow cycles (ranges S_i, counts n_i) of ``signal``."""
    import rainflow

    if len(signal) < 3 or not np.all(np.isfinite(signal)):
        return float("nan")
    total = sum(count * rng**m for rng, count in rainflow.count_cycles(np.asarray(signal, dtype=float)))
    return float((total / n_eq) ** (1.0 / m))


def constraint_violation(result: ClosedLoopResult) -> float:
    """The largest violation of the servo's limits, as a fraction of the limit (0: none)."""
    d, lim = result.data, result.limits
    span = lim["pitch_max"] - lim["pitch_min"]
    parts = [np.abs(d["pitch_rate"]) / lim["pitch_rate_limit"] - 1, (lim["pitch_min"] - d["pitch"]) / span,
             (d["pitch"] - lim["pitch_max"]) / span]
    if "voltage_limit" in lim:   # a DC servo's
        parts += [np.abs(d["voltage"]) / lim["voltage_limit"] - 1, d["current_max"] / lim["current_limit"] - 1]
    return float(max(0.0, *(float(np.max(q)) for q in parts)))


def metrics(result: ClosedLoopResult) -> dict[str, float | int]:
    """The metrics of the module docstring, by their ``--json`` keys (SI; pitch in deg)."""
    d = result.data
    duration = float(d["time"][-1] - d["time"][0] + result.settings.sample_time)
    power = d["power"]
    out: dict[str, float | int] = {
        "power_mean_w": float(np.mean(power)),
        "power_rms_error_w": float(np.sqrt(np.mean((power - result.rated_power) ** 2))),
        "power_max_w": float(np.max(power)),
        "pitch_travel_deg": float(np.degrees(np.sum(np.abs(np.diff(d["pitch"]))))),
        "pitch_rate_std_deg_s": float(np.degrees(np.std(d["pitch_rate"]))),
        "motor_current_max_a": float(np.max(d["current_max"])),
        "tower_base_del_nm": damage_equivalent_load(d["tower_base_moment"], 4, duration),
        "lss_del_nm": damage_equivalent_load(d["lss_torque"], 4, duration),
        "blade_root_del_nm": damage_equivalent_load(d["blade_root_moment"], 10, duration),
        "constraint_violation_max": constraint_violation(result),
    }
    if result.controller == "pi":
        out["notch_frequency_hz"] = float("nan") if result.notch_frequency is None else result.notch_frequency / (2 * np.pi)
    if result.controller == "mpc":
        st = result.solve_times
        out.update(solve_time_median_s=float(np.median(st)) if st.size else float("nan"),
                   solve_time_max_s=float(np.max(st)) if st.size else float("nan"),
                   iterations_median=float(np.median(result.iterations)) if st.size else float("nan"),
                   fallbacks=len(result.fallbacks))
    return out
