"""Local test benches: drivetrain and generator on the grid, with the rotor as a rigid inertia.

The small assemblies this package needs for its own tests, the drivetrain modes, the
``generator-curve`` command, the trim's initial guess and the benchmark; the general turbine
assembly is :func:`wecs_ocp.model.turbine.build_model`. Both are built by
:func:`~wecs_ocp.model.assembly.assemble`, so a bench is a :class:`~wecs_ocp.model.assembly.Dae`
like the turbine's and is simulated by :func:`wecs_ocp.simulate.simulate`. A bench's external
inputs carry the names of the component inputs they feed (``generator.torque_shaft``,
``rotor.torque_aero``, ``grid.voltage_pu``).

The rigid rotor (:func:`rotor_inertia`): hub inertia plus, for each blade, its section masses
at their centre-of-gravity radii, ``J = J_hub + B sum_i m_i r_i^2`` (513 456 kg m^2 for the
paper's turbine; the sections' torsional inertias are about the pitch axes, not the shaft, and
are left out), with the main-bearing damping ``D_hub`` of Table A2.
"""
from __future__ import annotations

import casadi as ca
import numpy as np
from scipy.optimize import minimize_scalar

from ...errors import ModelError, SimulationError
from ...parameters import Turbine
from ..assembly import Bond, Dae, Link, assemble
from ..component import Component, Port, Signal, make_component
from .gearbox import drivetrain
from .generator import Frame, induction_generator, park, synchronous_speed
from .grid import grid


def rotor_inertia_value(turbine: Turbine) -> float:
    """Rigid rotor inertia about the shaft, hub plus blade section masses (kg m^2)."""
    b = turbine.blade
    return turbine.hub.inertia + turbine.turbine.n_blades * float(np.sum(b.mass * b.section_radius**2))


def rotor_inertia(turbine: Turbine, *, name: str = "rotor") -> Component:
    """The rotor as one rigid inertia with main-bearing damping.

    Returns
    -------
    Component
        State ``omega`` (rad/s). Inputs ``torque_aero`` (N m, driving torque),
        ``torque_shaft`` (N m, torque ON the rotor from the drivetrain). Outputs ``speed``
        (rad/s), ``p_aero`` (W, power of the driving torque, ``meta["source_power"]``).
        Port ``shaft``: effort ``torque_shaft`` (input), flow ``speed`` (output).
    """
    J, D = rotor_inertia_value(turbine), turbine.hub.damping
    w = ca.SX.sym("omega")
    u = ca.SX.sym("u", 2)
    return make_component(
        name, states=[Signal("omega", "rad/s", "rotor speed")], x=w, ode=(u[0] + u[1] - D * w) / J,
        inputs=[Signal("torque_aero", "N*m", "driving (aerodynamic) torque"),
                Signal("torque_shaft", "N*m", "torque ON the rotor from the drivetrain")],
        u=u, outputs=[Signal("speed", "rad/s", "rotor speed"), Signal("p_aero", "W", "power of torque_aero")],
        y=ca.vertcat(w, u[0] * w), ports=[Port("shaft", "torque_shaft", "speed", "effort", "to the main shaft")],
        energy=0.5 * J * w**2, dissipation=D * w**2, meta={"inertia": J, "source_power": "p_aero"},
    )


def _bench(name: str, parts: list[Component], bonds: list[Bond], open_inputs: list[str]) -> Dae:
    """Assemble ``parts``; each of ``open_inputs`` (``component.input``) is fed by the external input of that name."""
    by_name = {c.name: c for c in parts}
    inputs = []
    for ref in open_inputs:
        comp, local = ref.split(".", 1)
        s = by_name[comp].inputs[by_name[comp].index("u", local)]
        inputs.append(Signal(ref, s.unit, s.description))
    return assemble(name, parts, bonds, [Link(f"input:{ref}", ref) for ref in open_inputs], inputs)


def generator_on_grid(turbine: Turbine, frame: Frame = "dq") -> Dae:
    """Generator bonded to the grid; external inputs ``generator.torque_shaft`` (N m), ``grid.voltage_pu`` (-)."""
    gen, net = induction_generator(turbine, frame), grid(turbine, frame)
    bonds = [Bond(f"generator.{k}", f"grid.{k}") for k in gen.meta["electrical_ports"]]
    return _bench(f"generator_on_grid_{frame}", [gen, net], bonds, ["generator.torque_shaft", "grid.voltage_pu"])


def drivetrain_on_grid(turbine: Turbine, frame: Frame = "dq", *, flexible: bool = True) -> Dae:
    """Rigid rotor, drivetrain, generator and grid; external inputs ``rotor.torque_aero``, ``grid.voltage_pu``."""
    gen, net = induction_generator(turbine, frame), grid(turbine, frame)
    parts = [rotor_inertia(turbine), drivetrain(turbine, flexible=flexible), gen, net]
    bonds = [Bond("rotor.shaft", "drivetrain.rotor"), Bond("drivetrain.generator", "generator.shaft"),
             *[Bond(f"generator.{k}", f"grid.{k}") for k in gen.meta["electrical_ports"]]]
    return _bench(f"drivetrain_on_grid_{frame}", parts, bonds, ["rotor.torque_aero", "grid.voltage_pu"])


def steady_states(bench: Dae, turbine: Turbine, slips: np.ndarray, balance_input: str,
                  u: dict[str, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Steady states of a dq bench at given generator slips.

    The generator speed is fixed at ``(1 - slip) w_s / p`` and the input ``balance_input``
    (a torque) is solved for, with every state derivative zero. With the speed fixed only the
    torque is nonlinear (bilinear in the fluxes): Newton's method from zero ends in a few steps.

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
        Newton's method did not reach a residual of 1e-9 relative.
    """
    if "grid.phase" in bench.state_names:
        raise ModelError(f"{bench.name}: the abc frame has no steady state (fixed point); use the dq bench")
    i_w = bench.index("x", "generator.omega_m")
    i_b = bench.index("u", balance_input)
    u0 = np.zeros(bench.n_u)
    u0[bench.index("u", "grid.voltage_pu")] = 1.0
    for k, v in (u or {}).items():
        u0[bench.index("u", k)] = v
    free = [i for i in range(bench.n_x) if i != i_w]
    z = ca.SX.sym("z", len(free) + 1)
    w_m = ca.SX.sym("w_m")
    xs = ca.SX(bench.n_x, 1)
    us = ca.SX(u0)
    for k, i in enumerate(free):
        xs[i] = z[k]
    xs[i_w] = w_m
    us[i_b] = z[-1]
    res = bench.function(0.0, xs, ca.SX(0, 1), us, ca.SX(0, 1))[0]
    f = ca.Function("f", [z, w_m], [res, ca.jacobian(res, z)])
    X = np.zeros((len(slips), bench.n_x))
    U = np.tile(u0, (len(slips), 1))
    for n, s in enumerate(np.asarray(slips, dtype=float)):
        w = (1.0 - s) * synchronous_speed(turbine)
        zk = np.zeros(len(free) + 1)
        scale = max(1.0, float(np.abs(np.array(f(zk, w)[0])).max()))
        for _ in range(12):
            r, J = (np.array(v) for v in f(zk, w))
            if np.abs(r).max() <= 1e-9 * scale:
                break
            zk = zk - np.linalg.solve(J, r.ravel())
        else:
            raise SimulationError(f"{bench.name}: steady state at slip {s} not found (residual {np.abs(r).max():.3g})")
        X[n, free], X[n, i_w], U[n, i_b] = zk[:-1], w, zk[-1]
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
    (about 0.1 s; the paper's machine: -0.93 %, the Kloss estimate R_r / |R_s + j w (L_ls + L_lr)|
    gives -0.92 %)."""
    res = minimize_scalar(lambda s: -abs(float(torque_slip_curve(turbine, np.array([s]))["torque_nm"][0])),
                          bounds=(-0.5, -1e-5), method="bounded", options={"xatol": 1e-6})
    return float(res.x)


def dq_to_abc(names_dq: list[str], names_abc: list[str], x_dq: np.ndarray, turbine: Turbine, *,
              phase: float = 0.0, theta_m: float = 0.0) -> np.ndarray:
    """Map a state of a dq model (state names ``names_dq``) to the same physical state of the
    abc model (``names_abc``): any bench or assembled model with the components named
    ``generator`` and ``grid``.

    Stator and grid quantities rotate with the grid phase ``phase`` (rad), rotor quantities with
    ``phase - p theta_m`` (rotor windings turn with the rotor); other states are copied by name.
    """
    v = dict(zip(names_dq, x_dq, strict=True))
    p = turbine.generator.pole_pairs
    out = np.zeros(len(names_abc))
    groups = {"generator.psi_s": ("generator.psi_ds", "generator.psi_qs", phase),
              "generator.psi_r": ("generator.psi_dr", "generator.psi_qr", phase - p * theta_m),
              "grid.i_load_": ("grid.i_load_d", "grid.i_load_q", phase),
              "grid.i_line_": ("grid.i_line_d", "grid.i_line_q", phase)}
    for i, name in enumerate(names_abc):
        if name == "grid.phase":
            out[i] = phase
        elif name == "generator.theta_m":
            out[i] = theta_m
        elif name[:-1] in groups:
            d, q, angle = groups[name[:-1]]
            out[i] = (park(angle).T @ np.array([v[d], v[q]]))["abc".index(name[-1])]
        else:
            out[i] = v[name]
    return out
