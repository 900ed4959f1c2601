"""A local test bench: drivetrain and generator on the grid, with the rotor as a rigid inertia.

This is the small assembly this package needs for its own tests, the drivetrain modes, the
``generator-curve`` command and the benchmark; the general turbine assembly is elsewhere.
:func:`connect` bonds ports by the convention of :mod:`wecs_ocp.model.component`
(``f_A = f_B``, ``e_A = -e_B``) by substitution, so the result is an explicit ODE
``x' = f(x, u)`` in the states of all parts and the inputs left open.

The rigid rotor (:func:`rotor_inertia`): hub inertia plus, for each blade, its section masses
at their centre-of-gravity radii, ``J = J_hub + B sum_i m_i r_i^2`` (513 456 kg m^2 for the
paper's turbine; the sections' torsional inertias are about the pitch axes, not the shaft, and
are left out), with the main-bearing damping ``D_hub`` of Table A2.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import casadi as ca
import numpy as np

from ...errors import ModelError, PortError, SimulationError
from ...parameters import Turbine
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


Bond = tuple[tuple[str, str], tuple[str, str]]


@dataclass(frozen=True, eq=False)
class Bench:
    """An assembled explicit ODE ``x' = ode(x, u)`` with every component signal as an expression.

    ``signals`` maps ``component.variable`` (states, inputs and outputs of every part) to its
    expression in ``(x, u)``; ``energy``, ``dissipation`` and ``source_power`` are the totals.
    """

    name: str
    components: tuple[Component, ...]
    x: ca.SX
    u: ca.SX
    ode: ca.SX
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    signals: dict[str, ca.SX]
    energy: ca.SX
    dissipation: ca.SX
    source_power: ca.SX

    def signal(self, name: str) -> ca.SX:
        """Expression of ``component.variable`` in ``(x, u)``."""
        if name not in self.signals:
            raise ModelError(f"{self.name} has no signal '{name}'; e.g. {', '.join(list(self.signals)[:6])}, ...")
        return self.signals[name]

    def state_index(self, name: str) -> int:
        if name not in self.state_names:
            raise ModelError(f"{self.name} has no state '{name}'; states: {', '.join(self.state_names)}")
        return self.state_names.index(name)

    def input_index(self, name: str) -> int:
        if name not in self.input_names:
            raise ModelError(f"{self.name} has no open input '{name}'; inputs: {', '.join(self.input_names)}")
        return self.input_names.index(name)

    def evaluator(self, names: list[str]) -> ca.Function:
        """(x, u) -> the named signals, one output row per name."""
        return ca.Function(f"{self.name}_out", [self.x, self.u], [ca.vertcat(*[self.signal(n) for n in names])])


def connect(name: str, components: list[Component], bonds: list[Bond],
            open_ports: list[tuple[str, str]] | None = None) -> Bench:
    """Bond ports and return the explicit ODE of the whole.

    Parameters
    ----------
    name : str
        Name of the assembly.
    components : list of Component
        Parts, with distinct names.
    bonds : list of ((component, port), (component, port))
        Each bond joins a port taking an effort with one taking a flow.
    open_ports : list of (component, port), optional
        Ports deliberately left open: their input becomes an open input of the assembly.

    Raises
    ------
    PortError
        A bond joins two ports of the same causality, or a port is left unconnected.
    ModelError
        Duplicate component names, or an algebraic loop through direct feedthroughs.
    """
    by_name = {c.name: c for c in components}
    if len(by_name) != len(components):
        raise ModelError(f"{name}: component names must be distinct, got {[c.name for c in components]}")
    syms: list[ca.SX] = []
    exprs: list[ca.SX] = []
    bonded: set[tuple[str, str]] = set(open_ports or ())
    for (na, pa), (nb, pb) in bonds:
        A, B = by_name[na], by_name[nb]
        PA, PB = A.port(pa), B.port(pb)
        if PA.input_side == PB.input_side:
            raise PortError(f"{name}: {na}.{pa} and {nb}.{pb} both take a {PA.input_side}; one must give it")
        for C, P, E, Q in ((A, PA, B, PB), (B, PB, A, PA)):
            if P.input_side == "flow":
                syms.append(C.u[C.index("u", P.flow)])
                exprs.append(E.y[E.index("y", Q.flow)])
            else:
                syms.append(C.u[C.index("u", P.effort)])
                exprs.append(-E.y[E.index("y", Q.effort)])
        bonded |= {(na, pa), (nb, pb)}
    for c in components:
        for p in c.ports:
            if (c.name, p.name) not in bonded:
                raise PortError(f"{name}: port {c.name}.{p.name} is not connected")
    sym_v, expr_v = ca.vertcat(*syms), ca.vertcat(*exprs)
    for _ in range(len(syms) + 1):
        if not ca.depends_on(expr_v, sym_v):
            break
        expr_v = ca.substitute(expr_v, sym_v, expr_v)
    else:
        raise ModelError(f"{name}: algebraic loop through the bonded ports' direct feedthroughs")
    open_u = [(c, i) for c in components for i in range(c.u.shape[0])
              if not any(ca.is_equal(c.u[i], s) for s in syms)]
    u = ca.vertcat(*[c.u[i] for c, i in open_u]) if open_u else ca.SX(0, 1)

    def resolve(e: ca.SX) -> ca.SX:
        return ca.substitute(e, sym_v, expr_v)

    x = ca.vertcat(*[c.x for c in components])
    signals: dict[str, ca.SX] = {}
    for c in components:
        for group, expr in ((c.states, c.x), (c.inputs, c.u), (c.outputs, c.y)):
            for i, s in enumerate(group):
                signals[c.full(s.name)] = resolve(expr[i])
    source = [resolve(c.y[c.index("y", c.meta["source_power"])]) for c in components if "source_power" in c.meta]
    return Bench(
        name=name, components=tuple(components), x=x, u=u,
        ode=resolve(ca.vertcat(*[c.ode for c in components])),
        state_names=tuple(n for c in components for n in c.state_names),
        input_names=tuple(c.full(c.inputs[i].name) for c, i in open_u),
        signals=signals,
        energy=resolve(sum((c.energy for c in components), ca.SX(0))),
        dissipation=resolve(sum((c.dissipation for c in components), ca.SX(0))),
        source_power=sum(source, ca.SX(0)),
    )


def generator_on_grid(turbine: Turbine, frame: Frame = "dq") -> Bench:
    """Generator bonded to the grid; open inputs ``generator.torque_shaft`` (N m), ``grid.voltage_pu`` (-)."""
    gen, net = induction_generator(turbine, frame), grid(turbine, frame)
    keys = gen.meta["electrical_ports"]
    return connect(f"generator_on_grid_{frame}", [gen, net], [(("generator", k), ("grid", k)) for k in keys],
                   open_ports=[("generator", "shaft")])


def drivetrain_on_grid(turbine: Turbine, frame: Frame = "dq", *, flexible: bool = True) -> Bench:
    """Rigid rotor, drivetrain, generator and grid; open inputs ``rotor.torque_aero``, ``grid.voltage_pu``."""
    gen, net = induction_generator(turbine, frame), grid(turbine, frame)
    keys = gen.meta["electrical_ports"]
    parts = [rotor_inertia(turbine), drivetrain(turbine, flexible=flexible), gen, net]
    bonds: list[Bond] = [(("rotor", "shaft"), ("drivetrain", "rotor")),
                         (("drivetrain", "generator"), ("generator", "shaft")),
                         *[(("generator", k), ("grid", k)) for k in keys]]
    return connect(f"drivetrain_on_grid_{frame}", parts, bonds)


def steady_states(bench: Bench, turbine: Turbine, slips: np.ndarray, balance_input: str,
                  u: dict[str, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Steady states of a dq bench at given generator slips.

    The generator speed is fixed at ``(1 - slip) w_s / p`` and the open input
    ``balance_input`` (a torque) is solved for, with every state derivative zero. With the
    speed fixed only the torque is nonlinear (bilinear in the fluxes): Newton's method from
    zero ends in a few steps.

    Parameters
    ----------
    bench : Bench
        An assembly in the dq frame (the abc frame has no fixed point).
    turbine : Turbine
        The turbine the bench was built from (synchronous speed).
    slips : (n,) array (-)
        Generator slips (negative when generating).
    balance_input : str
        Open input solved for, e.g. ``"generator.torque_shaft"`` or ``"rotor.torque_aero"``.
    u : dict, optional
        Values of the other open inputs; ``grid.voltage_pu`` defaults to 1.

    Returns
    -------
    X, U : ndarray
        State and input vectors of the bench, (n, n_x) and (n, n_u).

    Raises
    ------
    ModelError
        The bench is in the abc frame, or an input is not open.
    SimulationError
        Newton's method did not reach a residual of 1e-9 relative.
    """
    if "grid.phase" in bench.state_names:
        raise ModelError(f"{bench.name}: the abc frame has no steady state (fixed point); use the dq bench")
    i_w = bench.state_index("generator.omega_m")
    i_b = bench.input_index(balance_input)
    u0 = np.zeros(bench.u.shape[0])
    u0[bench.input_index("grid.voltage_pu")] = 1.0
    for k, v in (u or {}).items():
        u0[bench.input_index(k)] = v
    free = [i for i in range(bench.x.shape[0]) if i != i_w]
    z = ca.SX.sym("z", len(free) + 1)
    w_m = ca.SX.sym("w_m")
    xs = ca.SX(bench.x.shape[0], 1)
    us = ca.SX(u0)
    for k, i in enumerate(free):
        xs[i] = z[k]
    xs[i_w] = w_m
    us[i_b] = z[-1]
    res = ca.substitute(bench.ode, ca.vertcat(bench.x, bench.u), ca.vertcat(xs, us))
    f = ca.Function("f", [z, w_m], [res, ca.jacobian(res, z)])
    X = np.zeros((len(slips), bench.x.shape[0]))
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


def steady_state(bench: Bench, turbine: Turbine, slip: float, balance_input: str,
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
    names = ["generator.torque_e", "generator.stator_current_rms", "generator.power_e"]
    if frame == "abc":
        abc = generator_on_grid(turbine, "abc")
        X = np.array([dq_to_abc(bench.state_names, abc.state_names, x, turbine) for x in X])
        bench = abc
    Y = np.array(bench.evaluator(names).map(len(X))(X.T, U.T))
    return {"slip": np.asarray(slips, dtype=float), "torque_nm": Y[0], "stator_current_a": Y[1], "power_w": Y[2]}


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


def integrate(x: ca.SX, u: ca.SX, ode: ca.SX, x0: np.ndarray, t_out: np.ndarray, u0: np.ndarray, *,
              rtol: float = 1e-8, atol: float = 1e-8, solver: Literal["idas", "cvodes"] = "idas",
              label: str = "integrate") -> np.ndarray:
    """Integrate ``x' = ode(x, u)`` with ``u = u0`` held, over an output grid in one integrator call.

    Parameters
    ----------
    x, u, ode : SX
        States, inputs and right-hand side.
    x0 : (n_x,) initial state; t_out : (n_t,) output times (s), t_out[0] the initial time;
    u0 : (n_u,) input values.
    rtol, atol : float
        Integrator tolerances (relative, absolute).
    solver : {"idas", "cvodes"}
    label : str
        Name used in error messages.

    Returns
    -------
    ndarray
        States on the grid, (n_x, n_t).

    Raises
    ------
    SimulationError
        The integrator failed.
    """
    t_out = np.asarray(t_out, dtype=float)
    integ = ca.integrator("sim", solver, {"x": x, "p": u, "ode": ode}, float(t_out[0]), t_out[1:].tolist(),
                          {"abstol": atol, "reltol": rtol, "max_num_steps": 1_000_000})
    try:
        xf = np.array(integ(x0=x0, p=u0)["xf"])
    except RuntimeError as exc:
        raise SimulationError(f"{label}: {solver} failed ({exc})") from None
    return np.column_stack([x0, xf])


def simulate(bench: Bench, x0: np.ndarray, t_out: np.ndarray, u: np.ndarray, *,
             outputs: list[str] | None = None, rtol: float = 1e-8, atol: float = 1e-8,
             solver: Literal["idas", "cvodes"] = "idas") -> dict[str, np.ndarray]:
    """Integrate the bench with constant inputs over an output grid (:func:`integrate`).

    Returns
    -------
    dict
        ``t`` (s), ``x`` (n_x, n_t) and one (n_t,) array per requested output signal.
    """
    X = integrate(bench.x, bench.u, bench.ode, x0, t_out, u, rtol=rtol, atol=atol, solver=solver, label=bench.name)
    result = {"t": np.asarray(t_out, dtype=float), "x": X}
    if outputs:
        Y = np.array(bench.evaluator(outputs).map(X.shape[1])(X, np.tile(np.asarray(u)[:, None], X.shape[1])))
        result.update({n: Y[k] for k, n in enumerate(outputs)})
    return result
