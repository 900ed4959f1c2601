"""Steady states of the test benches, the generator's torque-slip curve, and the dq-to-abc state map.

The benches (:mod:`wecs_ocp.model.drivetrain.testbench`) are small DAEs: a generator on the grid,
or a rigid rotor, the drivetrain, the generator and the grid. Their steady states at a given
generator slip are found by :func:`wecs_ocp.linear.newton.newton` (the project's one
steady-state solver) and feed the trim's initial guess, the drivetrain modes, the
``generator-curve`` command and the tests.

The abc generator has no fixed point (its fluxes are 50 Hz waves); :func:`dq_to_abc` maps a dq
steady state to the same physical state of the abc model at a given grid phase and rotor angle.
"""
from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse as sps
from scipy.optimize import minimize_scalar

from ..cache import Cache
from ..errors import ModelError, SimulationError
from ..model.assembly import Dae
from ..model.drivetrain.generator import Frame, park, synchronous_speed
from ..model.drivetrain.testbench import drivetrain_on_grid, generator_on_grid
from ..parameters import Turbine
from .newton import newton, sparse

#: Relative residual of a bench steady state (of the largest residual at the zero guess).
BENCH_TOL = 1e-9
#: Newton iterations allowed per slip (the torque is bilinear in the fluxes: a few suffice).
BENCH_MAX_ITER = 20
#: The generator and grid states that rotate with the grid phase (stator) or with the rotor (rotor windings):
#: abc name stem -> (dq names, rotates with the rotor).
_PARK_GROUPS = {"generator.psi_s": (("generator.psi_ds", "generator.psi_qs"), False),
                "generator.psi_r": (("generator.psi_dr", "generator.psi_qr"), True),
                "grid.i_load_": (("grid.i_load_d", "grid.i_load_q"), False),
                "grid.i_line_": (("grid.i_line_d", "grid.i_line_q"), False)}


def _input_vector(bench: Dae, u: dict[str, float] | None) -> np.ndarray:
    """Bench inputs: ``grid.voltage_pu`` 1, the others 0, overridden by ``u``."""
    u0 = np.zeros(bench.n_u)
    u0[bench.index("u", "grid.voltage_pu")] = 1.0
    for k, v in (u or {}).items():
        u0[bench.index("u", k)] = v
    return u0


def _residual(bench: Dae, u0: np.ndarray, i_w: int, i_b: int) -> ca.Function:
    """(w, omega_m) -> (f, df/dw): every state derivative, with the unknowns w = [states but omega_m; balance input]."""
    free = [i for i in range(bench.n_x) if i != i_w]
    w = ca.SX.sym("w", len(free) + 1)
    w_m = ca.SX.sym("w_m")
    xs = ca.SX(bench.n_x, 1)
    us = ca.SX(u0)
    for k, i in enumerate(free):
        xs[i] = w[k]
    xs[i_w] = w_m
    us[i_b] = w[-1]
    res = bench.function(0.0, xs, ca.SX(0, 1), us, ca.SX(0, 1))[0]
    return ca.Function("bench_residual", [w, w_m], [res, ca.jacobian(res, w)])


def steady_states(bench: Dae, turbine: Turbine, slips: np.ndarray, balance_input: str,
                  u: dict[str, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Steady states of a dq bench at given generator slips.

    The generator speed is fixed at ``(1 - slip) w_s / p`` and the input ``balance_input``
    (a torque) is solved for, with every state derivative zero, by :func:`~.newton.newton` from
    zero. With the speed fixed only the torque is nonlinear (bilinear in the fluxes).

    Parameters
    ----------
    bench : Dae
        A bench in the dq frame (the abc frame has no fixed point), without algebraic variables.
    turbine : Turbine
        The turbine the bench was built from (synchronous speed).
    slips : (n,) array (-)
        Generator slips (negative when generating).
    balance_input : str
        Input solved for, e.g. ``"generator.torque_shaft"`` or ``"rotor.torque_aero"``.
    u : dict, optional
        Values of the other inputs; ``grid.voltage_pu`` defaults to 1, the others to 0.

    Returns
    -------
    X, U : ndarray
        State and input vectors of the bench, (n, n_x) and (n, n_u).

    Raises
    ------
    ModelError
        The bench is in the abc frame, or an input is not one of the bench's.
    SimulationError
        Newton's method did not reach a residual of BENCH_TOL relative to the one at zero.
    """
    if "grid.phase" in bench.state_names:
        raise ModelError(f"{bench.name}: the abc frame has no steady state (fixed point); use the dq bench")
    i_w = bench.index("x", "generator.omega_m")
    i_b = bench.index("u", balance_input)
    u0 = _input_vector(bench, u)
    f = _residual(bench, u0, i_w, i_b)
    free = [i for i in range(bench.n_x) if i != i_w]
    slips = np.asarray(slips, dtype=float)
    X = np.zeros((len(slips), bench.n_x))
    U = np.tile(u0, (len(slips), 1))
    for n, s in enumerate(slips):
        w_m = (1.0 - s) * synchronous_speed(turbine)

        def fun(w: np.ndarray, w_m: float = w_m) -> tuple[np.ndarray, sps.csc_matrix]:
            r, J = f(w, w_m)
            return np.array(r).ravel(), sparse(J)

        w0 = np.zeros(len(free) + 1)
        scale = max(1.0, float(np.abs(fun(w0)[0]).max()))
        w, r, _, status = newton(fun, w0, BENCH_TOL * scale, BENCH_MAX_ITER)
        if status != "converged":
            raise SimulationError(f"{bench.name}: steady state at slip {s} not found ({status}, residual "
                                  f"{np.abs(r).max():.3g}); try a slip between the pull-out slips (about +-1 %)")
        X[n, free], X[n, i_w], U[n, i_b] = w[:-1], w_m, w[-1]
    return X, U


def steady_state(bench: Dae, turbine: Turbine, slip: float, balance_input: str,
                 u: dict[str, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One steady state of :func:`steady_states`: state (n_x,) and input (n_u,) vectors."""
    X, U = steady_states(bench, turbine, np.array([slip]), balance_input, u)
    return X[0], U[0]


def torque_slip_curve(turbine: Turbine, slips: np.ndarray, frame: Frame = "dq") -> dict[str, np.ndarray]:
    """Steady electromagnetic torque and stator current of the generator on the grid vs slip.

    The steady state is solved in the dq frame; for ``frame="abc"`` it is mapped to the abc
    states (grid phase and rotor angle 0) and the abc model's own torque (eq. 46) and current
    are evaluated there.

    Returns
    -------
    dict
        ``slip`` (-), ``torque_nm`` (N m, on the rotor, positive in the direction of rotation),
        ``stator_current_a`` (A, RMS phase current), ``power_w`` (W, delivered to the grid).
    """
    bench = generator_on_grid(turbine, "dq")
    X, U = steady_states(bench, turbine, np.asarray(slips, dtype=float), "generator.torque_shaft")
    if frame == "abc":
        abc = generator_on_grid(turbine, "abc")
        X = np.array([dq_to_abc(bench.state_names, abc.state_names, x, turbine) for x in X])
        bench = abc
    n = len(X)
    Y = np.array(bench.output_function.map(n)(0.0, X.T, np.zeros((0, n)), U.T, np.zeros((0, n))))
    torque, current, power = (Y[bench.index("y", f"generator.{k}")] for k in ("torque_e", "stator_current_rms", "power_e"))
    return {"slip": np.asarray(slips, dtype=float), "torque_nm": torque, "stator_current_a": current, "power_w": power}


def pull_out_slip(turbine: Turbine) -> float:
    """The generating pull-out (breakdown) slip (-, negative): where the steady torque of
    :func:`torque_slip_curve` is largest. Beyond it (more negative) the machine has no stable
    steady state: its torque falls as the slip grows. Bounded Brent search over -0.5 .. -1e-5
    (the paper's machine: -0.93 %, the Kloss estimate R_r / |R_s + j w (L_ls + L_lr)| gives -0.92 %).
    Found once per turbine definition (every run's region checks it; a search costs 0.2 s)."""
    return _PULL_OUT.get(turbine, lambda: _pull_out_search(turbine))


_PULL_OUT: Cache[float] = Cache(8)


def _pull_out_search(turbine: Turbine) -> float:
    res = minimize_scalar(lambda s: -abs(float(torque_slip_curve(turbine, np.array([s]))["torque_nm"][0])),
                          bounds=(-0.5, -1e-5), method="bounded", options={"xatol": 1e-6})
    return float(res.x)


def _component(name: str) -> str:
    return name.split(".", 1)[0]


def _states_of(component: str, names: list[str]) -> list[str]:
    return sorted(n for n in names if _component(n) == component)


def _drivetrain_states(names_abc: list[str], v: dict[str, float], turbine: Turbine) -> dict[str, float]:
    """The abc model's drivetrain states at the dq point's generator slip, from the bench with the abc model's gearbox.

    At a steady state the gearbox's dampers carry no torque (every deflection rate is zero), so the
    shaft torques follow from the generator's torque at that slip alone, whatever the gearbox model.
    """
    ours = _states_of("drivetrain", names_abc)
    for flexible in (True, False):
        bench = drivetrain_on_grid(turbine, "dq", flexible=flexible)
        if _states_of("drivetrain", bench.state_names) == ours:
            slip = 1.0 - v["generator.omega_m"] / synchronous_speed(turbine)
            xb, _ = steady_state(bench, turbine, slip, "rotor.torque_aero")
            return {n: float(x) for n, x in zip(bench.state_names, xb, strict=True) if n in ours}
    raise ModelError(f"dq_to_abc: the abc model's drivetrain states ({', '.join(ours)}) are neither the flexible "
                     "nor the rigid gearbox's; map from a dq model with the same drivetrain")


def dq_to_abc(names_dq: list[str], names_abc: list[str], x_dq: np.ndarray, turbine: Turbine, *,
              phase: float = 0.0, theta_m: float = 0.0) -> np.ndarray:
    """Map a state of a dq model (state names ``names_dq``) to the same physical state of the
    abc model (``names_abc``): any bench or assembled model with the components named
    ``generator`` and ``grid``.

    Stator and grid quantities rotate with the grid phase ``phase`` (rad), rotor quantities with
    ``phase - p theta_m`` (rotor windings turn with the rotor). A component whose states are the
    same in both models is copied by name. A drivetrain of another fidelity (the rigid gearbox
    against a flexible one, or back) gets its own steady state at the dq point's generator slip
    (so ``x_dq`` must be a steady state, as a trim's is).

    Raises
    ------
    ModelError
        A component other than the drivetrain has other states in the two models.
    """
    v = dict(zip(names_dq, x_dq, strict=True))
    p = turbine.generator.pole_pairs
    other_drivetrain = _states_of("drivetrain", names_dq) != _states_of("drivetrain", names_abc)
    drive = _drivetrain_states(names_abc, v, turbine) if other_drivetrain else {}
    out = np.zeros(len(names_abc))
    for i, name in enumerate(names_abc):
        if name == "grid.phase":
            out[i] = phase
        elif name == "generator.theta_m":
            out[i] = theta_m
        elif name[:-1] in _PARK_GROUPS:
            (d, q), with_rotor = _PARK_GROUPS[name[:-1]]
            out[i] = (park(phase - p * theta_m if with_rotor else phase).T @ np.array([v[d], v[q]]))["abc".index(name[-1])]
        elif name in drive:
            out[i] = drive[name]
        elif name in v:
            out[i] = v[name]
        else:
            known = ", ".join(_states_of(_component(name), names_dq)) or "none"
            raise ModelError(f"dq_to_abc: the abc state '{name}' has no counterpart among the dq model's states "
                             f"(of its component: {known}); map from a dq model with the same components")
    return out
