"""Nonlinear MPC of the collective pitch servo (motor voltage) or actuator (pitch reference), direct collocation, IPOPT.

Formulation (one NLP built once, re-solved each sample with new parameters):

- stages k = 0..N-1 of the sample time T_s; states X_0..X_N of the control model
  (:mod:`.model`), voltages U_0..U_{N-1} held over a stage, slacks S_k >= 0 of the soft
  constraints; inside each stage Radau IIA collocation points (degree 2: order 3, degree 3:
  order 5; L-stable). Multiple shooting with explicit RK4 inside the NLP was measured twice:
  with a quasi-static generator (a -320 1/s mode) it needed ten steps per
  stage and was about a hundred times slower per IPOPT iteration; with the flexible model
  (fastest mode the servo's, 79 1/s) three steps per stage made the RTI's QP five times cheaper
  but the Jacobian of the RK4 expressions took 48 ms per sample;
- stage-local layout, the one that fatrop and HPIPM exploit: the stage state is
  x_k = (X_k, U_{k-1}) (the previous voltage rides along for the move penalty), the stage
  "controls" are u_k = (collocation points, U_k, S_k), every cost term and constraint of stage k
  depends on (x_k, u_k) only, and the gap constraint x_{k+1} = (last collocation point, U_k)
  comes first in each stage's rows;
- x_0 is fixed by its bounds to the state estimate and the previous voltage; parameters: the
  wind preview V_0..V_{N-1} and the power references;
- cost: sum over k of
  w_power ((P_{k+1} - P_ref,k) / P_rated)^2 + w_voltage_move ((U_k - U_{k-1}) / U_s)^2
  + w_rate_move ((rate_{k+1} - rate_k) / rate_lim)^2 + w_tower (v_t,k+1 / s_v)^2
  + w_torsion ((omega_r - omega_g / N)_{k+1} / s_omega)^2 (N the gear ratio) + w_fine ((beta_{k+1} - beta_min) / 1 rad)^2
  + w_speed ((omega_r,k+1 - omega_rated) / s_omega)^2 + w_slack (S_k + S_k^2); P_ref,k = min(P_rated,
  P at fine pitch at V_k), so that the power term holds rated power above rated wind and fine pitch
  below it; U_s the input's scale (the voltage limit V_lim, or the pitch the rate limit covers in
  one sample, rate_lim T_s). The speed term is the regulated output where a torque law holds the power (a
  torque-commanded generator on constant power: the power is flat in the speed until the torque
  saturates, so the pitch must hold the speed); on the grid-tied generator the speed is the slip's
  and its weight is 0;
- hard constraints: U_min <= U <= U_max (+-V_lim, or the pitch range for a pitch reference),
  |i| <= I_lim (a DC servo's current), beta_min <= beta <= beta_max, |rate| <= rate_lim
  on X_1..X_N and every collocation point (X_0 is the estimate);
- soft constraints: P <= (1 + power_margin) P_rated + S P_rated, omega_r <= omega_max + S s_omega;
- s_v and s_omega the tower-top velocity's and the rotor speed's scales (:data:`STATE_SCALE`).

Solvers (``NmpcSettings.solver``):

- ``ipopt``: warm start from the previous solution moved on by one sample (on the uniform grid
  shifted by one stage, the last stage repeated) and its multipliers, with IPOPT's
  ``warm_start_init_point``; when that solve fails,
  one retry from the same guess with IPOPT's default (cold) barrier start, within the same step;
- ``fatrop``: the same NLP by fatrop with the stage structure given; it takes the shifted
  primal guess but no multipliers, so it needs more iterations than IPOPT here;
- ``rti``: the real-time iteration (:mod:`.rti`), one full SQP step (Gauss-Newton Hessian) from
  the shifted solution. Its QP is condensed stage by stage: each stage's collocation points are
  eliminated through its collocation equations, so that HPIPM's Riccati recursion (or qrqp /
  OSQP) sees the stage state and the stage's voltage and slack alone, 2 inputs where the NLP
  has 2 + n_x d, and HPIPM runs a fixed amount of work (``NmpcSettings.hpipm_mode``: the closed
  loop's cost is the controller's, not the run's, only where each QP is solved the same way
  every sample). It succeeds whenever its step is finite. Its work per sample is fixed, which
  is what bounds the worst-case solve time; the graded grid of :func:`graded_stages` (the same
  2 s in 13 stages, all but the first four of them four samples long) keeps it small.

Stages may be longer than a sample (``NmpcSettings.stage_lengths``): the preview is read at the
stage starts, a long stage's cost terms weigh as many samples as it spans, and the warm start
interpolates the previous plan in time.

A failed solve raises :class:`MpcSolveError` (an :class:`~wecs_ocp.errors.MpcError`) that names
the violated constraints and carries the fallback: the previous plan moved on by one sample.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from ..collocation import radau_differentiation
from ..errors import MpcError, ParameterError
from ..guards import check_finite
from .model import ControlModel
from .rti import RealTimeIteration, StageLayout

#: the NLP's variables are (state - offset) / scale, the offset the model's nominal state: typical
#: deviations of each state of the control model, by its role, as fractions of the turbine's
#: reference quantity for that role (:func:`reference_quantities`). The power depends on the
#: generator slip so steeply (rated power per 0.03 % of the rated rotor speed, the paper's turbine)
#: that the speeds need it. On the paper's turbine the scales are 0.01 rad/s (rotor speed; 0.6 rad/s
#: the generator's), 0.3 m (blade modes), 0.1 m and 0.1 m/s (tower top), 10 A, 0.1 rad/s, 0.3 rad,
#: 4 mrad (shaft twist) and 0.03 Wb (rotor flux).
STATE_SCALE = {"rotor_speed": 1.91e-3, "collective_edge": 1.282e-2, "collective_edge_rate": 1.282e-2,
               "collective_flap": 1.282e-2, "collective_flap_rate": 1.282e-2, "tower_top_fa_deflection": 1.493e-3,
               "tower_top_fa_velocity": 8.254e-3, "pitch_current": 1 / 6, "pitch_rate": 0.7162, "pitch": 0.3,
               "shaft_twist": 0.1846, "rotor_flux_d": 2.106e-2, "rotor_flux_q": 2.106e-2, "generator_speed": 1.91e-3,
               "electromagnetic_torque": 0.05}


def reference_quantities(model: ControlModel) -> dict[str, float]:
    """The quantity (SI) each state role's :data:`STATE_SCALE` is a fraction of, for the roles the
    model has: the rated rotor and generator speeds (synchronous, or the rated speed of a
    variable-speed generator), the rotor radius (blade modes' tip deflections and rates), the hub
    height (tower-top deflection), the rated wind (tower-top velocity, felt against the wind), the
    servo's current and rate limits, 1 rad (pitch), and the rated steady state's shaft twist,
    rotor-flux magnitude and generator torque (:attr:`~.model.ControlModel.nominal`)."""
    p, t, nominal = model.params, model.turbine, np.asarray(model.nominal, dtype=float)
    radius = t.rotor_radius
    out = {"rotor_speed": p["rated_rotor_speed"], "generator_speed": p["rated_rotor_speed"] * p["gear_ratio"],
           "collective_edge": radius, "collective_edge_rate": radius, "collective_flap": radius,
           "collective_flap_rate": radius, "tower_top_fa_deflection": t.turbine.hub_height,
           "tower_top_fa_velocity": p["rated_wind"], "pitch_rate": p["pitch_rate_limit"], "pitch": 1.0}
    if model.has("pitch_current"):
        out["pitch_current"] = p["current_limit"]
    for role in ("shaft_twist", "electromagnetic_torque"):
        if model.has(role):
            out[role] = abs(float(nominal[model.index(role)]))
    if model.has("rotor_flux_d"):
        out["rotor_flux_d"] = out["rotor_flux_q"] = float(np.hypot(nominal[model.index("rotor_flux_d")],
                                                                   nominal[model.index("rotor_flux_q")]))
    return out


def state_scale(model: ControlModel) -> np.ndarray:
    """:data:`STATE_SCALE` x :func:`reference_quantities` in the order of the model's states (SI).

    Raises
    ------
    ParameterError
        A state of the model has no scale.
    """
    missing = [r for r in model.state_roles if r not in STATE_SCALE]
    if missing:
        raise ParameterError(f"NMPC: no scale for the state role(s) {', '.join(missing)}; add them to STATE_SCALE "
                             "and reference_quantities")
    ref = reference_quantities(model)
    return np.array([STATE_SCALE[r] * ref[r] for r in model.state_roles])


IPOPT_SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
#: the rotor-speed weight of a control model with a torque law (:attr:`NmpcSettings.w_speed`) and the
#: weight of the input's moves when the input is the pitch itself (:attr:`NmpcSettings.w_pitch_step`: an
#: ideal actuator, no lag between the command and the blade). Chosen together on the NREL 5 MW (PA_Mode 0,
#: the torque schedule of :class:`~.model.TorqueLaw`), 60 s of turbulence at 14 m/s, seed 1, against the dq
#: plant at 8 blade sections (``python studies/mpc_tuning.py --turbine nrel5mw --wind 14 --t-end 60
#: --sections 8 --variant s1:nmpc.w_pitch_step=1,nmpc.w_speed=0.01,nmpc.peak_shaving=0 ...``, without the
#: peak-shaving floor; the ROSCO-like law 253 kW power RMS error, 38.4 deg pitch travel, 21.6 MN m
#: tower-base DEL): (step, speed) = (1, 0.01) 87 kW, 55.0 deg, 17.6 MN m; (3, 0.01) 182 kW, 52.2 deg, 27.2
#: MN m; (10, 0.01) 254 kW, 48.8 deg, 31.4 MN m; (1000, 0.01) 1022 kW, 12.2 deg, 18.3 MN m (the rotor held
#: in region 2.5); (1, 0.1) 135 kW, 298 deg, 13.5 MN m; (30, 0.1) 70.7 kW, 36.0 deg, 15.6 MN m; (100, 0.1)
#: 145 kW, 43.4 deg, 32.1 MN m
SPEED_WEIGHT = 0.1
PITCH_STEP_WEIGHT = 30.0
#: HPIPM's iterations per QP of the real-time iteration with its ``speed`` preset
#: (:attr:`NmpcSettings.hpipm_iterations`)
REAL_TIME_QP_ITERATIONS = 12


@dataclass(frozen=True)
class NmpcSettings:
    """Settings of the NMPC (SI units).

    Attributes
    ----------
    sample_time : float (s)
    horizon_steps : int
        N; the horizon is N T_s.
    collocation_degree : int
        Radau collocation points per stage (2: order 3, 3: order 5).
    w_power, w_voltage_move, w_rate_move, w_tower, w_torsion, w_fine, w_slack : float (-)
        Cost weights (see the module docstring for the normalisations). w_power 10 and w_tower
        0.3 come from a sweep against the PI on the dq plant with the EKF's wind step and the power
        limit below (``studies/mpc_tuning.py --power-limit-sweep``, ``docs/mpc.md``).
        ``w_voltage_move`` weighs the moves of the pitch input of an actuator with dynamics (the
        DC servo's voltage, a second-order actuator's reference).
    w_pitch_step : float (-)
        The weight of the moves when the input is the pitch itself (an ideal actuator: the control
        model has no pitch state), in place of ``w_voltage_move`` (:data:`PITCH_STEP_WEIGHT`).
    w_speed : float (-), optional
        Weight of the rotor speed's deviation from rated (over its scale). None: 0 without a torque
        law in the control model (the grid-tied generator: the speed is the slip's), else
        :data:`SPEED_WEIGHT`.
    power_margin : float (-)
        Soft upper power limit (1 + margin) x rated (default 0.3). A protection limit, not the
        tracking (that is w_power): at 0.1 the power of the dq plant in turbulence
        is above it a quarter of the time, and the slack's exact (linear) penalty then made the
        MPC act bang-bang: 20 A current bursts switching sign every sample, each followed by a
        tower oscillation of about 2 MN m, which doubled the tower-base DEL against the PI.
    rotor_speed_max : float (rad/s)
        Soft limit of the rotor speed (default 2 % over synchronous at the rotor, set by the controller).
    solver : {"ipopt", "fatrop", "rti"}
        IPOPT to convergence; fatrop (the structure-exploiting interior point in the CasADi wheel)
        to convergence; or the real-time iteration, one SQP step per sample.
    qp_solver : {"hpipm", "qrqp", "osqp"}
        The solver of the real-time iteration's condensed QP (all three ship with the CasADi
        wheel). HPIPM exploits the stage structure (Riccati); qrqp is CasADi's sparse active-set
        solver, without the structure; OSQP needs a convex QP and the exact Hessian of this NLP
        is not always one.
    sqp_iterations : int
        SQP iterations per sample of ``solver="rti"``: 1 is the real-time iteration; more make
        it a (truncated) SQP solve.
    hpipm_mode : {"speed_abs", "speed", "balance", "robust"}
        HPIPM's preset (``qp_solver="hpipm"``; default ``speed``, with LQ factors and 12
        iterations: :attr:`hpipm_lq`, :attr:`hpipm_iterations`). The closed loop amplifies any
        error of a QP's solution: at the samples where the pitch rate enters or leaves its limit
        (at it in 40-50 % of the benchmark's samples) the difference between two runs' inputs
        can jump by orders of magnitude in one sample. So the closed-loop cost is the
        controller's, not the run's, only where every QP is solved the same way. On the
        condensed QP every preset does, to 0.01 % at three plant tolerances. The benchmark
        (``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_mpc.py --t-end 6 --plant-tolerances``:
        120 samples, the graded grid, the plant integrated to 1e-8, 1e-9 and 1e-10; median solve
        time on the 2-core machine with nothing else running, closed-loop cost at the three
        tolerances):

        ==================================  =========  =========================
        QP settings                         median ms  cost
        ==================================  =========  =========================
        ``speed_abs``                       2.8-4.3    151.14 at all three
        ``speed``, Cholesky, 15 iterations  3.3-3.5    151.15 at all three
        ``speed``, LQ, 15 iterations        3.5-3.9    151.15 at all three
        ``speed``, LQ, 12 (the default)     3.5-3.7    149.61 at all three
        ``balance``                         5.5-5.6    151.14 at all three
        ``robust``                          14-22      151.14 at all three
        IPOPT, :attr:`tol` 1e-5             214-241    145.6, 145.4, 149.2
        IPOPT, tol 1e-8                     526-537    150.3, 150.3, 150.3
        ==================================  =========  =========================

        ``robust`` converges an SQP to IPOPT's optimum (test ``tests/mpc/test_nmpc.py``).
    hpipm_lq : bool, optional
        True: HPIPM's Riccati recursion on LQ factors (its ``lq_fact`` 2); False: on the preset's
        (Cholesky ones for ``speed`` and ``speed_abs``; ``speed_abs`` ignores the option); None:
        True with ``speed``, the preset's otherwise.
    hpipm_iterations : int, optional
        HPIPM's iteration limit. None: :data:`REAL_TIME_QP_ITERATIONS` (12) with ``speed``, the
        preset's otherwise (15 for ``speed``). Over 30 s of the benchmark (plant 1e-8, 1e-9 and
        1e-10; ``python benchmarks/bench_mpc.py --t-end 30 --plant-tolerances --qp-iterations 10
        11 12 13 15``) 10 iterations cost 391.8, 11 392.9, 12 391.8, 13 391.8, 15 391.8 (each the
        same at the three tolerances), at 3.0-3.5 ms in median up to 13 and 4.2-4.6 ms at 15;
        IPOPT to 1e-8 534.5. On the 6 s benchmark 12 iterations leave some QPs short of HPIPM's
        tolerance, which happens to lower that case's cost (149.6 against 151.1).
    hessian : {"gauss-newton", "exact"}
        The QP Hessian of ``solver="rti"``: Gauss-Newton (2 J_r^T J_r of the cost's residuals r,
        positive semidefinite, the classical RTI's) or the exact Hessian of the Lagrangian, which
        with the control model's rotor-flux and edge dynamics is indefinite: HPIPM's interior
        point then returns inaccurate QP steps and 40 exact-Hessian SQP iterations stopped 0.1 %
        above IPOPT's cost with the pitch plan 1.4 deg off.
    stage_lengths : tuple of int, optional
        The length of each of the N stages in samples (default: every stage one sample). Longer
        stages towards the end of the horizon (e.g. 8 stages of 1 sample then 8 of 4: 2 s in 16
        stages) make the NLP and each QP smaller at the same horizon; the plan's first stages stay
        one sample long, so its first voltage is still the one held over the next sample.
    max_iter : int
        Iteration limit of IPOPT and fatrop.
    tol : float
        IPOPT tolerance (its acceptable tolerance is 1000 times larger, after 2 iterations).
    peak_shaving : bool
        Keep a pitch-angle input above the control model's minimum-pitch schedule at each stage's
        preview wind (:meth:`~.model.ControlModel.pitch_minimum`: the turbine file's ``PS_Mode`` 1
        tables, which the ROSCO-like baseline applies at its wind estimate), where the rate limit
        lets the input reach it from the previous one, and take the power reference at that pitch.
        No effect without a schedule or with a voltage input.
    """

    sample_time: float = 0.05
    horizon_steps: int = 40
    collocation_degree: int = 3
    w_power: float = 10.0
    w_voltage_move: float = 1e-2
    w_pitch_step: float = PITCH_STEP_WEIGHT
    w_rate_move: float = 1e-2
    w_tower: float = 0.3
    w_torsion: float = 1e-3
    w_fine: float = 1e-4
    w_slack: float = 1e2
    w_speed: float | None = None
    power_margin: float = 0.3
    rotor_speed_max: float | None = None
    solver: str = "ipopt"
    qp_solver: str = "hpipm"
    sqp_iterations: int = 1
    hpipm_mode: str = "speed"
    hpipm_lq: bool | None = None
    hpipm_iterations: int | None = None
    hessian: str = "gauss-newton"
    stage_lengths: tuple[int, ...] | None = None
    max_iter: int = 50
    tol: float = 1e-5
    peak_shaving: bool = True

    def __post_init__(self) -> None:
        if not (self.sample_time > 0 and self.horizon_steps >= 2 and 1 <= self.collocation_degree <= 5):
            raise ParameterError(f"NmpcSettings: need sample_time > 0, horizon_steps >= 2, collocation_degree in 1..5; "
                                 f"got {self.sample_time}, {self.horizon_steps}, {self.collocation_degree}")
        if self.qp_solver not in ("hpipm", "osqp", "qrqp"):
            raise ParameterError(f"NmpcSettings: qp_solver '{self.qp_solver}' is not known; expected 'hpipm', 'osqp' or 'qrqp'")
        if self.sqp_iterations < 1 or self.max_iter < 1 or (self.hpipm_iterations is not None
                                                            and self.hpipm_iterations < 1):
            raise ParameterError(f"NmpcSettings: sqp_iterations, max_iter and hpipm_iterations must be >= 1; "
                                 f"got {self.sqp_iterations}, {self.max_iter}, {self.hpipm_iterations}")
        if self.hpipm_mode not in ("speed_abs", "speed", "balance", "robust"):
            raise ParameterError(f"NmpcSettings: hpipm_mode '{self.hpipm_mode}' is not known; expected 'speed_abs', "
                                 "'speed', 'balance' or 'robust'")
        if self.hessian not in ("gauss-newton", "exact"):
            raise ParameterError(f"NmpcSettings: hessian '{self.hessian}' is not known; expected 'gauss-newton' or 'exact'")
        if self.solver not in ("ipopt", "fatrop", "rti"):
            raise ParameterError(f"NmpcSettings: solver '{self.solver}' is not known; expected 'ipopt', 'fatrop' or 'rti'")
        if self.stage_lengths is not None and (len(self.stage_lengths) != self.horizon_steps
                                               or any(int(n) != n or n < 1 for n in self.stage_lengths)):
            raise ParameterError(f"NmpcSettings: stage_lengths must be {self.horizon_steps} (horizon_steps) whole numbers "
                                 f">= 1 of samples; got {self.stage_lengths}")

    @property
    def stage_samples(self) -> np.ndarray:
        """Each stage's length in samples (N,)."""
        return np.ones(self.horizon_steps, dtype=int) if self.stage_lengths is None else np.array(self.stage_lengths, dtype=int)

    @property
    def stage_starts(self) -> np.ndarray:
        """Each stage's start time from now (s), (N,): where the preview is read."""
        return self.sample_time * np.concatenate([[0], np.cumsum(self.stage_samples)[:-1]])

    @property
    def horizon(self) -> float:
        return self.sample_time * float(np.sum(self.stage_samples))


def graded_stages(horizon_samples: int, fine: int = 4, factor: int = 4) -> tuple[int, ...]:
    """Stage lengths (samples) of a graded horizon for :attr:`NmpcSettings.stage_lengths`.

    ``fine`` one-sample stages, then stages of ``factor`` samples up to ``horizon_samples`` (the
    last one shorter if it does not divide). The default, for the 40-sample (2 s) horizon:
    4 x 1 + 9 x 4, 13 stages instead of 40; the real-time iteration's grid (its work grows with
    the number of stages). In the benchmark (16 m/s, control-model plant, the QP defaults of
    :attr:`NmpcSettings.hpipm_mode`; ``benchmarks/bench_mpc.py --t-end 6 --rti-grids``) the 6 s
    closed-loop costs of this grid, 8 x 1 + 8 x 4, 6 x 1 + 8 x 4 + 2 and 8 x 1 + 4 x 8 were
    149.6, 142.2, 141.3 and 122.9 (median solves 3.1, 3.9, 3.3 and 2.8 ms), but over 30 s
    (``--rti-grids --t-end 30``) this grid's was the lowest: 391.8 against 442.7 (8 x 1 + 8 x 4),
    403.4 (6 x 1 + 8 x 4 + 2) and 467.8 (8 x 1 + 4 x 8).
    """
    if horizon_samples < 1 or fine < 0 or factor < 1:
        raise ParameterError(f"graded_stages: need horizon_samples >= 1, fine >= 0, factor >= 1; "
                             f"got {horizon_samples}, {fine}, {factor}")
    head = min(fine, horizon_samples)
    full, rest = divmod(horizon_samples - head, factor)
    return (1,) * head + (factor,) * full + ((rest,) if rest else ())


@dataclass(frozen=True)
class MpcStep:
    """One NMPC solve: the first pitch input ``u`` (the motor voltage, V, or the pitch reference, rad),
    the plan (states (N+1, nx), inputs (N,)),
    solver status, success, iteration count, solve time (s, wall clock of the solver call),
    cost, and whether it is a fallback (the shifted previous plan). ``solver_times``: the solver's
    own breakdown of its last call (s) by part, CasADi's ``t_wall_*`` statistics without the
    prefix (IPOPT: ``nlp_hess_l``, ``nlp_jac_g``, ...; the RTI: ``nlp_qp_data``, ``condensing``, ``QP``)."""

    u: float
    plan_x: np.ndarray
    plan_u: np.ndarray
    status: str
    success: bool
    iterations: int
    solve_time: float
    cost: float
    fallback: bool = False
    violations: tuple[str, ...] = field(default=())
    solver_times: dict[str, float] = field(default_factory=dict)


class MpcSolveError(MpcError):
    """The NLP was infeasible or IPOPT failed; ``violations`` names the violated constraints,
    ``fallback`` is the shifted previous plan as an :class:`MpcStep` (or None before the first plan),
    ``solve_time`` the solver calls' wall clock (s), the cold retry's included, its construction not."""

    def __init__(self, message: str, status: str, violations: list[str], fallback: MpcStep | None,
                 solve_time: float = 0.0) -> None:
        super().__init__(message)
        self.status = status
        self.violations = violations
        self.fallback = fallback
        self.solve_time = solve_time


class NmpcController:
    """The stateful NMPC: ``step(x_est, preview) -> MpcStep`` (see the module docstring).

    Parameters
    ----------
    model : ControlModel
    settings : NmpcSettings
    """

    def __init__(self, model: ControlModel, settings: NmpcSettings | None = None) -> None:
        self.model = model
        s = settings or NmpcSettings()
        if s.rotor_speed_max is None:
            s = replace(s, rotor_speed_max=1.02 * model.params["rated_rotor_speed"])
        if s.w_speed is None:
            s = replace(s, w_speed=0.0 if model.torque_law is None else SPEED_WEIGHT)
        self.settings = s
        self._offset = np.asarray(model.nominal, dtype=float)   # variables are deviations from it over the scale
        self._scale = state_scale(model)
        self._build()
        self._prev: dict[str, np.ndarray] | None = None
        self._last: MpcStep | None = None
        self._u_prev = 0.0

    # ---- NLP ---------------------------------------------------------------------------------
    def _build(self) -> None:
        """The NLP of the module docstring and its solver."""
        m, s = self.model, self.settings
        N, nx, d = s.horizon_steps, m.nx, s.collocation_degree
        self._tau, _ = radau_differentiation(d)
        lo_x, hi_x = self._state_bounds()
        # the stage-local layout of the module docstring: w = (x_0, u_0, x_1, u_1, ..., x_N) with
        # x_k = (X_k, U_{k-1}) and u_k = (collocation points, U_k, S_k)
        Xs, Up = [ca.SX.sym(f"X{k}", nx) for k in range(N + 1)], [ca.SX.sym(f"Uprev{k}") for k in range(N + 1)]
        V = [ca.SX.sym(f"X{k}_points", nx * d) for k in range(N)]
        U, S = [ca.SX.sym(f"U{k}") for k in range(N)], [ca.SX.sym(f"S{k}") for k in range(N)]
        wind, pref = ca.SX.sym("wind", N), ca.SX.sym("pref", N)
        lengths = [int(L) for L in s.stage_samples]
        stage = {L: (self._collocation_function(L), self._stage_function(L)) for L in set(lengths)}
        g, res = [], []
        for k, L in enumerate(lengths):
            collocation, rest = stage[L]
            rows, r = rest(Xs[k], Up[k], V[k], U[k], S[k], wind[k], pref[k])
            g += [Xs[k + 1] - V[k][(d - 1) * nx:], Up[k + 1] - U[k],   # the gap first, identity in x_{k+1}
                  collocation(Xs[k], V[k], U[k], wind[k]), rows]
            res.append(r)
        w = ca.vertcat(*[v for k in range(N) for v in (Xs[k], Up[k], V[k], U[k], S[k])], Xs[N], Up[N])
        r = ca.vertcat(*res)
        J = ca.sumsqr(r) + s.w_slack * ca.sum1(ca.vertcat(*S))   # a sum of squares plus the slacks' linear term
        nlp = {"x": w, "p": ca.vertcat(wind, pref), "f": J, "g": ca.vertcat(*g)}
        self._layout_bounds(lo_x, hi_x)
        if s.solver == "rti":
            self._solver, self._make_cold = self._real_time_iteration(nlp, r), None
        else:
            layout = {"N": N, "nx": [nx + 1] * (N + 1), "nu": [nx * d + 2] * N + [0],
                      "ng": [self._gstage - (nx + 1)] * N + [0]}
            self._solver, self._make_cold = self._make_solvers(nlp, layout)
        self._cold: ca.Function | None = None
        X = [ca.DM(self._offset) + ca.DM(self._scale) * v for v in Xs]
        self._w_fn = ca.Function("unpack", [w], [ca.horzcat(*X), ca.vertcat(*U)])

    def _state_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The scaled limits of X_1..X_N and of every collocation point: the servo's current, the
        pitch rate and the pitch range (infinite for the other states)."""
        m, p = self.model, self.model.params
        lo_x, hi_x = -np.inf * np.ones(m.nx), np.inf * np.ones(m.nx)
        if m.has("pitch_current"):
            lo_x[m.index("pitch_current")], hi_x[m.index("pitch_current")] = -p["current_limit"], p["current_limit"]
        if m.has("pitch"):
            i_rate, i_pitch = m.index("pitch_rate"), m.index("pitch")
            lo_x[i_rate], hi_x[i_rate] = -p["pitch_rate_limit"], p["pitch_rate_limit"]
            lo_x[i_pitch], hi_x[i_pitch] = p["pitch_min"], p["pitch_max"]
        return (lo_x - self._offset) / self._scale, (hi_x - self._offset) / self._scale

    def _layout_bounds(self, lo_x: np.ndarray, hi_x: np.ndarray) -> None:
        """Bounds and names of w and g, in the order :meth:`_build` stacks them, and where each
        stage's pieces sit (its input, its size in w and in g)."""
        m, s = self.model, self.settings
        N, nx, d, p = s.horizon_steps, m.nx, s.collocation_degree, m.params
        n_path = d if p.get("rate_reference_gain") is not None else 0
        n_move = 0 if m.has("pitch") else 1
        U_lo, U_hi = p["input_min"], p["input_max"]
        free = -np.inf * np.ones(nx), np.inf * np.ones(nx)
        lbx, ubx, wnames, lbg, ubg, gnames = [], [], [], [], [], []
        for k in range(N + 1):
            lo, hi = free if k == 0 else (lo_x, hi_x)
            lbx += [*lo, U_lo]
            ubx += [*hi, U_hi]
            wnames += [f"{n} k={k}" for n in m.states] + [f"previous voltage k={k}"]
            if k == N:
                break
            lbx += [*np.tile(lo_x, d), U_lo, 0.0]
            ubx += [*np.tile(hi_x, d), U_hi, np.inf]
            wnames += [f"{n} k={k} point {j}" for j in range(1, d + 1) for n in m.states]
            wnames += [f"voltage k={k}", f"slack k={k}"]
            gnames += [f"continuity k={k} {n}" for n in m.states] + [f"continuity k={k} previous voltage"]
            gnames += [f"collocation k={k} point {j} {n}" for j in range(1, d + 1) for n in m.states]
            gnames += [f"soft power k={k + 1}", f"soft rotor speed k={k + 1}"]
            gnames += [f"rate reference k={k} point {j}" for j in range(1, n_path + 1)] + [f"pitch move k={k}"] * n_move
            lbg += [0.0] * (nx + 1 + nx * d) + [-np.inf, -np.inf] + [-1.0] * (n_path + n_move)
            ubg += [0.0] * (nx + 1 + nx * d) + [1.0 + s.power_margin, float(s.rotor_speed_max)] + [1.0] * (n_path + n_move)
        self._lbx, self._ubx = np.array(lbx), np.array(ubx)
        self._lbg, self._ubg = np.array(lbg), np.array(ubg)
        self._gnames, self._wnames = gnames, wnames
        # for each stage, the node at or before the time one sample after its start (in whole
        # samples, so exact): where the plan stands one sample on
        nodes = np.concatenate([[0], np.cumsum(s.stage_samples)])
        self._next_node = np.searchsorted(nodes, nodes[:-1] + 1, side="right") - 1
        self._nxs = nx + 1                                   # the stage state
        self._stage_size = nx + 1 + nx * d + 2               # variables per stage
        self._input_at = np.arange(N) * self._stage_size + nx + 1 + nx * d   # U_k in w
        self._gstage = len(lbg) // N                         # constraints per stage

    def _collocation_function(self, L: int) -> ca.Function:
        """The Radau IIA collocation equations of a stage of L samples, scaled:
        (X_k, points, U_k, V_k) -> h f(point_j) - sum_r C[r, j] point_r, j = 1..d."""
        m, s, nx, d = self.model, self.settings, self.model.nx, self.settings.collocation_degree
        sc, off = ca.DM(self._scale), ca.DM(self._offset)
        _, C = radau_differentiation(d)   # C[r, j]: derivative of the r-th Lagrange polynomial at point j
        xs, v, u, wind = ca.SX.sym("X", nx), ca.SX.sym("points", nx * d), ca.SX.sym("U"), ca.SX.sym("V")
        pts = [off + sc * xs] + [off + sc * v[j * nx:(j + 1) * nx] for j in range(d)]
        h = s.sample_time * L
        eqs = [(h * m.ode(pts[j], u, wind) - sum(C[r, j] * pts[r] for r in range(d + 1))) / sc for j in range(1, d + 1)]
        return ca.Function(f"collocation{L}", [xs, v, u, wind], [ca.vertcat(*eqs)])

    def _stage_function(self, L: int) -> ca.Function:
        """A stage of L samples in the scaled variables: (X_k, U_{k-1}, points, U_k, S_k, V_k,
        P_ref,k) -> (its constraint rows after the gap and the collocation equations, its cost
        residuals). The rows: the soft power and rotor-speed limits, a second-order actuator's
        rate reference at each point, an ideal actuator's move within one sample at the rate limit."""
        m, s, p = self.model, self.settings, self.model.params
        nx, d = m.nx, s.collocation_degree
        sc, off = ca.DM(self._scale), ca.DM(self._offset)
        xs, up, v = ca.SX.sym("X", nx), ca.SX.sym("Uprev"), ca.SX.sym("points", nx * d)
        u, sl, wind, pref = ca.SX.sym("U"), ca.SX.sym("S"), ca.SX.sym("V"), ca.SX.sym("Pref")
        X, Xc = off + sc * xs, [off + sc * v[j * nx:(j + 1) * nx] for j in range(d)]
        end = Xc[d - 1]   # Radau: the last collocation point is the end of the stage
        r_lim = p["pitch_rate_limit"]
        # the input moves' scale: the voltage limit, or the pitch the rate limit covers in one sample
        P_r, U_s = p["rated_power"], p.get("input_scale", r_lim * s.sample_time)
        i_vt, i_wr, i_wg = (m.index(n) for n in ("tower_top_fa_velocity", "rotor_speed", "generator_speed"))
        ideal = not m.has("pitch")   # an ideal actuator has no pitch states: the pitch is the input
        s_wr, s_vt = float(self._scale[i_wr]), float(self._scale[i_vt])
        power = m.output(end, u, wind)[0]
        rows = [power / P_r - sl, end[i_wr] - s_wr * sl]
        gain = p.get("rate_reference_gain")
        if gain is not None:   # a second-order actuator's rate reference within its rate limit
            rows += [gain * (u - pt[m.index("pitch")]) / r_lim for pt in Xc]
        if ideal:   # one sample's travel at the rate limit (the plant applies each move at once)
            rows.append((u - up) / (r_lim * s.sample_time))
        du = u - up
        dr = ca.SX(0.0) if ideal else end[m.index("pitch_rate")] - X[m.index("pitch_rate")]
        beta = u if ideal else end[m.index("pitch")]
        # a stage of L samples stands for L samples' terms: its end state's terms weigh L, and its
        # rate change, spread over L samples, (dr / L)^2 L; one voltage move per stage
        w_move = s.w_pitch_step if ideal else s.w_voltage_move
        r = [np.sqrt(L * s.w_power) * (power - pref) / P_r, np.sqrt(w_move) * du / U_s,
             np.sqrt(s.w_rate_move / L) * dr / r_lim, np.sqrt(L * s.w_tower) * end[i_vt] / s_vt,
             np.sqrt(L * s.w_torsion) * (end[i_wr] - end[i_wg] / p["gear_ratio"]) / s_wr,
             np.sqrt(L * s.w_fine) * (beta - p["pitch_min"]), np.sqrt(s.w_slack) * sl]
        if s.w_speed:
            r.append(np.sqrt(L * s.w_speed) * (end[i_wr] - p["rated_rotor_speed"]) / s_wr)
        return ca.Function(f"stage{L}", [xs, up, v, u, sl, wind, pref], [ca.vertcat(*rows), ca.vertcat(*r)])

    def _make_solvers(self, nlp: dict, layout: dict) -> tuple[ca.Function, Callable[[], ca.Function]]:
        """The converged solver of the settings (IPOPT or fatrop) and the maker of its cold retry,
        which :meth:`step` calls on the first failure only: building an NLP solver costs seconds (the
        exact Hessian), a retry is rare. ``layout`` is the stage structure (N, nx, nu, ng) that
        fatrop exploits."""
        s = self.settings
        # the common subexpressions of f and g eliminated once, before the derivatives are built: the
        # IPOPT solver builds in about 1 s (idle) where CasADi's elimination in every generated
        # function (final_options cse) took about 10 s more, with IPOPT's median solve the same
        # (0.173 s before, 0.172 s after: the benchmark reports of python -m benchmarks)
        nlp = {**nlp, "f": ca.cse(nlp["f"]), "g": ca.cse(nlp["g"])}
        if s.solver == "ipopt":
            opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.max_iter": s.max_iter,
                    "ipopt.tol": s.tol, "ipopt.acceptable_tol": 1e3 * s.tol, "ipopt.acceptable_iter": 2,
                    "ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-8,
                    "ipopt.warm_start_mult_bound_push": 1e-8, "ipopt.mu_init": 1e-3,
                    # AMD ordering: MUMPS's symbolic analysis, redone at every call, is a third of a solve
                    "ipopt.nlp_scaling_method": "gradient-based", "ipopt.mumps_pivot_order": 0,
                    "error_on_fail": False}
            cold = {k: v for k, v in opts.items() if not k.startswith("ipopt.warm_start") and k != "ipopt.mu_init"}
            return ca.nlpsol("nmpc", "ipopt", nlp, opts), lambda: ca.nlpsol("nmpc_cold", "ipopt", nlp, cold)
        # fatrop (in the CasADi wheel) takes the primal guess but no multipliers and no acceptable level
        base = {"structure_detection": "manual", **layout, "equality": list(self._lbg == self._ubg),
                "print_time": False, "error_on_fail": False}
        fo = {"print_level": 0, "max_iter": s.max_iter, "tol": s.tol}
        return (ca.nlpsol("nmpc", "fatrop", nlp, {**base, "fatrop": {**fo, "mu_init": 1e-3, "bound_push": 1e-8}}),
                lambda: ca.nlpsol("nmpc_cold", "fatrop", nlp, {**base, "fatrop": fo}))

    def _real_time_iteration(self, nlp: dict, r: ca.SX) -> RealTimeIteration:
        """The RTI (:class:`~.rti.RealTimeIteration`) on this NLP: its QP data in one function (the
        Hessian the Gauss-Newton one of the cost's residuals r, or the exact one;
        :attr:`NmpcSettings.hessian`), the stage structure its QPs are condensed on, and the QP solver."""
        s, nx, d = self.settings, self.model.nx, self.settings.collocation_degree
        w, P, f, g = nlp["x"], nlp["p"], nlp["f"], nlp["g"]
        lam_g = ca.SX.sym("lam_g", g.numel())
        if s.hessian == "gauss-newton":   # 2 J_r^T J_r: no constraint curvature
            Jr = ca.jacobian(r, w)
            H = 2 * ca.mtimes(Jr.T, Jr)
        else:
            H = ca.hessian(f + ca.dot(lam_g, g), w)[0]
        qp_data = ca.Function("nlp_qp_data", [w, P, lam_g], [f, ca.gradient(f, w), g, ca.jacobian(g, w), H],
                              ["x", "p", "lam_g"], ["f", "grad_f_x", "g", "jac_g_x", "hess_l_x_x"])
        # the interior collocation points' limited states stay as rows (the last point is x_{k+1})
        first = slice(self._nxs, self._nxs + nx)   # stage 0's first point
        limited = np.flatnonzero(np.isfinite(self._lbx[first]) | np.isfinite(self._ubx[first]))
        layout = StageLayout(N=s.horizon_steps, nx=nx + 1, nv=nx * d, nu=2, n_other=self._gstage - (nx + 1) - nx * d,
                             bounded=tuple(int(j * nx + i) for j in range(d - 1) for i in limited))
        qp_opts = {"hpipm": {"error_on_fail": False, "hpipm": self._hpipm_options()},
                   "qrqp": {"print_iter": False, "print_header": False, "error_on_fail": False},
                   "osqp": {"error_on_fail": False,
                            "osqp": {"verbose": False, "eps_abs": 1e-6, "eps_rel": 1e-6, "max_iter": 4000}}}[s.qp_solver]
        return RealTimeIteration(qp_data, layout, s.qp_solver, qp_opts, s.sqp_iterations)

    def _hpipm_options(self) -> dict:
        """HPIPM's own options: the preset, and with ``speed`` the LQ factors and 12 iterations
        unless the settings say otherwise (:attr:`NmpcSettings.hpipm_lq`, ``hpipm_iterations``)."""
        s = self.settings
        lq, iterations = s.hpipm_lq, s.hpipm_iterations
        if s.hpipm_mode == "speed":
            lq = True if lq is None else lq
            iterations = REAL_TIME_QP_ITERATIONS if iterations is None else iterations
        opts: dict = {"mode": s.hpipm_mode}
        if lq:
            opts["lq_fact"] = 2
        if iterations is not None:
            opts["iter_max"] = iterations
        return opts

    # ---- references ----------------------------------------------------------------------------
    def pitch_floor(self, wind: np.ndarray) -> np.ndarray | None:
        """The lowest pitch input (rad) at each preview wind, or None where the input has no floor
        but its range's (:attr:`NmpcSettings.peak_shaving`)."""
        m = self.model
        if not (self.settings.peak_shaving and m.rosco is not None and m.pitch_input == "pitch_ref"):
            return None
        return m.pitch_minimum(wind)

    def power_reference(self, wind: np.ndarray) -> np.ndarray:
        """min(P_rated, steady electrical power at fine pitch, or at the :meth:`pitch_floor`) at
        each preview wind (W)."""
        p = self.model.params
        sf = self.model.surface
        floor = self.pitch_floor(wind)
        beta = p["pitch_min"] if floor is None else floor
        c = sf(p["rated_rotor_speed"] * sf.radius / np.asarray(wind, dtype=float), beta)["cp"]
        aero = 0.5 * sf.rho * np.pi * sf.radius**2 * np.asarray(wind, dtype=float) ** 3 * c
        return np.minimum(p["rated_power"], p["efficiency"] * aero)   # the model's electrical / aerodynamic power

    # ---- solve ---------------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the warm start (next step starts from the estimate held constant)."""
        self._prev, self._last, self._u_prev = None, None, 0.0

    def _initial_guess(self, x_est: np.ndarray, u_hold: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        N, nxs, st = self.settings.horizon_steps, self._nxs, self._stage_size
        xs = (x_est - self._offset) / self._scale
        if self._prev is None:
            stage = np.concatenate([xs, [u_hold], np.tile(xs, self.settings.collocation_degree), [u_hold, 0.0]])
            w0 = np.concatenate([stage for _ in range(N)] + [xs, [u_hold]])
            return w0, np.zeros(len(w0)), np.zeros(len(self._lbg))
        # the previous plan moved on by one sample: states interpolated in time over its nodes and
        # collocation points (held after its end), voltage and slack of the stage then running;
        # with one-sample stages this is the shift by one stage with the last stage repeated
        w, lam_x, lam_g = self._prev["x"], self._prev["lam_x"], self._prev["lam_g"]
        nx, d, s = self.model.nx, self.settings.collocation_degree, self.settings
        body = w[:N * st].reshape(N, st)
        starts, lengths = s.stage_starts, s.sample_time * s.stage_samples
        times = np.concatenate([[0.0], (starts[:, None] + self._tau[None, 1:] * lengths[:, None]).ravel()])
        traj = np.vstack([body[0, :nx], body[:, nxs:nxs + nx * d].reshape(N * d, nx)])

        def at(t: np.ndarray) -> np.ndarray:   # the previous plan's states at the times t, (len(t), nx)
            return np.array([np.interp(t, times, traj[:, i]) for i in range(nx)]).T
        new_starts = starts + s.sample_time
        running = np.minimum(self._next_node, N - 1)
        volts, slacks = body[running, nxs + nx * d], body[running, nxs + nx * d + 1]
        guess = np.empty_like(body)
        guess[:, :nx] = at(new_starts)
        guess[:, nx] = np.concatenate([[u_hold], volts[:-1]])
        guess[:, nxs:nxs + nx * d] = at((new_starts[:, None] + self._tau[None, 1:] * lengths[:, None]).ravel()).reshape(N, nx * d)
        guess[:, nxs + nx * d], guess[:, nxs + nx * d + 1] = volts, slacks
        w0 = np.concatenate([guess.ravel(), at(np.array([s.horizon + s.sample_time]))[0], [volts[-1]]])
        w0[:nxs] = np.concatenate([xs, [u_hold]])
        lam_x0 = np.concatenate([lam_x[:N * st].reshape(N, st)[running].ravel(), lam_x[N * st:]])
        lam_g0 = lam_g.reshape(N, self._gstage)[running].ravel()
        return w0, lam_x0, lam_g0

    def _fallback(self) -> MpcStep | None:
        last = self._last
        if last is None:
            return None
        # moved on by one sample, as the warm start (on the uniform grid: shifted by one stage)
        plan_u = last.plan_u[np.minimum(self._next_node, len(last.plan_u) - 1)]
        plan_x = np.vstack([last.plan_x[self._next_node], last.plan_x[-1:]])
        return MpcStep(u=float(plan_u[0]), plan_x=plan_x, plan_u=plan_u, status="fallback: shifted plan",
                       success=False, iterations=0, solve_time=0.0, cost=float("nan"), fallback=True)

    def step(self, x_est: np.ndarray, preview: np.ndarray | float) -> MpcStep:
        """Solve for the input plan from the estimate ``x_est`` (nx,) and the wind ``preview``.

        Parameters
        ----------
        x_est : (nx,) array
            State estimate (SI, the model's :attr:`~.model.ControlModel.states`).
        preview : float or (N,) array (m/s)
            Wind over the horizon; a number is held over the horizon (persistence).

        Raises
        ------
        MpcSolveError
            The solver failed; the error names the violated constraints and carries the fallback.
        """
        s, N = self.settings, self.settings.horizon_steps
        x_est = np.asarray(x_est, dtype=float).ravel()
        wind = np.full(N, float(preview)) if np.ndim(preview) == 0 else np.asarray(preview, dtype=float).ravel()
        if x_est.shape != (self.model.nx,) or wind.shape != (N,) or not (np.all(np.isfinite(x_est))
                                                                         and np.all(np.isfinite(wind))):
            raise ParameterError(f"NmpcController.step: expected a finite state ({self.model.nx},) and a preview of "
                                 f"one number or {N} numbers, got {x_est.shape} and {wind.shape}")
        par = np.concatenate([wind, self.power_reference(wind)])
        lbx, ubx = self._lbx.copy(), self._ubx.copy()
        lbx[:self._nxs] = ubx[:self._nxs] = np.concatenate([(x_est - self._offset) / self._scale, [self._u_prev]])
        floor = self.pitch_floor(wind)
        if floor is not None:   # reached from the previous input at the rate limit, one sample's move per stage
            reach = self._u_prev + self.model.params["pitch_rate_limit"] * s.sample_time * np.arange(1, N + 1)
            lbx[self._input_at] = np.maximum(lbx[self._input_at], np.minimum(floor, reach))
        w0, lam_x0, lam_g0 = self._initial_guess(x_est, self._u_prev)
        # a warm start can carry a NaN from a failed solve: never hand one to IPOPT
        for label, value in (("initial guess", w0), ("bound multipliers", lam_x0), ("constraint multipliers", lam_g0),
                             ("parameters", par)):
            check_finite(f"NmpcController.step: {label}", value, hint="reset the controller (a new NmpcController)")
        t0 = time.perf_counter()
        sol = self._solver(x0=w0, p=par, lbx=lbx, ubx=ubx, lbg=self._lbg, ubg=self._ubg,
                           lam_x0=lam_x0, lam_g0=lam_g0)
        status, iters, ok = self._outcome(self._solver)
        built = 0.0   # the cold solver's one-off construction is not part of the solve time
        if s.solver != "rti" and not ok and self._make_cold is not None:
            # one retry from the same guess without the warm start (the solver's default barrier start)
            if self._cold is None:
                t_build = time.perf_counter()
                self._cold = self._make_cold()
                built = time.perf_counter() - t_build
            sol = self._cold(x0=w0, p=par, lbx=lbx, ubx=ubx, lbg=self._lbg, ubg=self._ubg)
            status, more, ok = self._outcome(self._cold)
            iters += more
        elapsed = time.perf_counter() - t0 - built
        w = np.array(sol["x"]).ravel()
        success = ok if s.solver != "rti" else bool(np.all(np.isfinite(w)))
        violations = self._violations(w, np.array(sol["g"]).ravel())
        if not success:
            self._prev = {"x": w0, "lam_x": lam_x0, "lam_g": lam_g0}   # the shifted plan: shifted again next time
            fallback = self._fallback()
            if fallback is not None:
                self._last = fallback
                self._u_prev = fallback.u
            raise MpcSolveError(f"NMPC: the solver returned '{status}' after {iters} iterations; violated: "
                                + ("; ".join(violations[:4]) or "none at the returned point")
                                + ". Check the state estimate against the limits, or loosen the hard constraints",
                                status, violations, fallback, elapsed)
        Xp, Up = (np.array(v) for v in self._w_fn(w))
        times = {k[len("t_wall_"):]: float(v) for k, v in self._solver.stats().items() if k.startswith("t_wall_")}
        step = MpcStep(u=float(Up[0, 0]), plan_x=Xp.T, plan_u=Up.ravel(), status=status, success=True,
                       iterations=iters, solve_time=elapsed, cost=float(sol["f"]), solver_times=times)
        self._prev = {"x": w, "lam_x": np.array(sol["lam_x"]).ravel(), "lam_g": np.array(sol["lam_g"]).ravel()}
        self._last = step
        self._u_prev = step.u
        return step

    def _outcome(self, solver: ca.Function) -> tuple[str, int, bool]:
        """(status, iterations, converged) of the last call of ``solver``."""
        stats = solver.stats()
        if self.settings.solver == "fatrop":   # an integer return flag; CasADi's unified status says what it means
            return str(stats.get("unified_return_status", "unknown")), int(stats.get("iter_count", 0)), bool(stats["success"])
        status = str(stats.get("return_status", "unknown"))
        return status, int(stats.get("iter_count", 0)), status in IPOPT_SUCCESS

    def _violations(self, w: np.ndarray, g: np.ndarray, tol: float = 1e-6) -> list[str]:
        """Constraints violated at (w, g), largest first, as 'name by amount' (scaled units)."""
        out: list[tuple[float, str]] = []
        for values, lo, hi, names in ((w, self._lbx, self._ubx, self._wnames), (g, self._lbg, self._ubg, self._gnames)):
            over = np.maximum(values - hi, 0.0) + np.maximum(lo - values, 0.0)
            for i in np.flatnonzero(over > tol):
                out.append((float(over[i]), f"{names[i]} by {over[i]:.3g}"))
        return [t for _, t in sorted(out, reverse=True)]
