"""Components: immutable CasADi sub-models with named signals and power ports (bond-graph style).

A component is a semi-explicit DAE fragment

    x' = f(x, z, u),   0 = g(x, z, u),   y = h(x, z, u)

with named states ``x``, algebraic variables ``z``, inputs ``u`` and outputs ``y``, plus its
stored energy ``H(x, u)`` and dissipated power ``P_d(x, z, u) >= 0``. A :class:`Port` pairs an
effort with a flow; one of them is an input of the component, the other an output
(its causality), and the power *into* the component through the port is effort x flow.

Energy bookkeeping (the payoff of the bond-graph approach, paper §2.1):

    dH/dt = sum(port powers) + P_mod - P_d,

where ``P_mod = dH/du . du/dt`` is the power injected by modulating signal inputs (an input
that changes a stiffness, such as the rotor speed in centrifugal stiffening). Components list
such inputs in ``modulating``. An input that is the time integral of another input of the same
component (a blade's pitch angle, of its root's pitch rate, a flow of a port) is listed in
``integrated`` as (angle, rate): the energy may depend on it, and its share of dH/dt, dH/du times
the rate input, is power through that port, not modulation. The energy may depend on no other input.

Variables are addressed as ``component.variable`` (python-control's naming style). Solvers do
not parse these names: a signal declares what it is through its tags (:class:`Signal`), and the
assembled DAE answers queries on them (:meth:`~wecs_ocp.model.assembly.Dae.find`).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Literal

import casadi as ca
import numpy as np

from ..errors import ModelError, PortError

# Components are written in SX (scalar graphs, fast); a component that calls a Function
# without SX evaluation (a rootfinder) is written in MX. All its symbols share one type.
Sym = ca.SX | ca.MX


@dataclass(frozen=True)
class Signal:
    """A named scalar variable with its SI unit and the tags that solvers read.

    Attributes
    ----------
    role : str
        What the quantity is, for the solvers that need it (``"rotor_speed"``, ``"azimuth"``,
        ``"generator_speed"``, ``"pitch"``, ...; :data:`ROLES`). Empty for most signals.
    family : str
        The mode family of a state, for mode naming (``"flap"``, ``"edge"``, ``"torsion"``,
        ``"tower_fa"``, ...; :data:`FAMILIES`), or ``"cyclic"`` for a cyclic coordinate.
    blade : int
        1..B for a quantity of blade k (MBC3 transforms the triplets of those in the rotating
        frame: every one but the azimuths), 0 otherwise.
    mbc : str
        ``"coll"``, ``"cos"`` or ``"sin"`` for a multi-blade coordinate written by MBC3 (then
        ``blade`` is 0), empty otherwise.
    """

    name: str
    unit: str
    description: str = ""
    role: str = ""
    family: str = ""
    blade: int = 0
    mbc: str = ""


#: Roles that solvers ask for; one variable of a kind (state, output, input) carries each role,
#: or one per blade where ``blade`` is set:
#:
#: - ``rotor_speed`` (rad/s): the hub's speed (state and output); ``azimuth`` (rad): the rotor
#:   azimuth, the state (that of blade 1) and the output of each blade (blade=k);
#: - ``generator_speed`` (rad/s), ``electrical_power`` (W), ``electromagnetic_torque`` (N m),
#:   ``slip`` (-), ``stator_current`` (A RMS): the generator's;
#: - ``lss_torque``, ``hss_torque`` (N m), ``gearbox_vibration`` (m): the drivetrain's;
#: - ``tower_top_fa``, ``tower_top_ss`` (m), ``tower_top_acc`` (m/s^2), ``tower_base_moment``
#:   (N m): the tower's outputs; ``tower_top_fa_deflection`` (m), ``tower_top_fa_velocity`` (m/s):
#:   the modal tower's states (the velocity also the output of either tower);
#: - ``pitch`` (rad), ``pitch_rate`` (rad/s), ``pitch_current`` (A): a pitch servo's (blade=k
#:   for a per-blade servo, 0 for a collective one), ``pitch_voltage_applied`` (V, the armature
#:   voltage after the drive's limits; output); ``pitch_ref`` (rad) and ``pitch_voltage``
#:   (V): the model's pitch command inputs;
#: - ``generator_torque_ref`` (N m): the torque command of a converter-fed (variable-speed)
#:   generator, the input its torque follows;
#: - ``wind`` (m/s), ``grid_voltage`` (-): the model's other external inputs; ``time`` (s): the clock
#:   of a wind box (the simulation time); ``rotor_effective_wind`` (m/s): the windfield's output;
#: - ``tip_flap``, ``tip_edge`` (m), ``root_flap_moment``, ``root_edge_moment`` (N m): blade
#:   k's; ``edge_velocity`` (m/s) and ``edge_slope_rate`` (rad/s): its absolute edgewise
#:   section velocities and slope rates (Omega r and Omega when the rotor turns rigidly);
#:   ``flap_velocity`` (m/s), ``flap_slope_rate`` (rad/s): the flapwise ones; ``flap_deflection``,
#:   ``edge_deflection`` (m), ``flap_rotation``, ``edge_rotation`` (rad): its elements' deflections
#:   and rotations relative to the root (one per section, in section order);
#: - ``collective_flap``, ``collective_edge`` (m) and ``collective_flap_rate``,
#:   ``collective_edge_rate`` (m/s): the modal rotor's collective blade modes and their absolute
#:   modal velocities; ``shaft_twist`` (rad): the equivalent shaft's twist; ``rotor_flux_d``,
#:   ``rotor_flux_q`` (Wb): a dq generator's rotor flux linkages;
#: - the section quantities, one per section of blade k in section order (:data:`SECTION_ROLES`).
ROLES = ("rotor_speed", "azimuth", "generator_speed", "electrical_power", "electromagnetic_torque", "slip",
         "stator_current", "lss_torque", "hss_torque", "gearbox_vibration", "tower_top_fa", "tower_top_ss",
         "tower_top_acc", "tower_base_moment", "pitch", "pitch_rate", "pitch_current", "pitch_ref", "pitch_voltage",
         "wind", "grid_voltage", "tip_flap", "tip_edge", "root_flap_moment", "root_edge_moment", "edge_velocity",
         "edge_slope_rate", "tower_top_fa_deflection", "tower_top_fa_velocity", "pitch_voltage_applied", "flap_velocity",
         "flap_slope_rate", "flap_deflection", "edge_deflection", "flap_rotation", "edge_rotation", "collective_flap",
         "collective_edge", "collective_flap_rate", "collective_edge_rate", "shaft_twist", "rotor_flux_d", "rotor_flux_q",
         "generator_torque_ref", "time", "rotor_effective_wind")
#: Section quantities of blade k: the loads ``f_axial``, ``f_tangential`` (N), ``m_pitch`` (N m) and
#: velocities ``v_axial``, ``v_tangential`` (m/s), ``w_pitch`` (rad/s) at the structure's sections;
#: the BEM's ``a``, ``a_prime`` (-), ``phi``, ``alpha`` (rad) and Ning's ``residual`` (-).
SECTION_ROLES = ("f_axial", "f_tangential", "m_pitch", "v_axial", "v_tangential", "w_pitch", "a", "a_prime", "phi",
                 "alpha", "residual")
#: Families of states. The mode families (mode naming): blade ``flap``, ``edge``, ``torsion``;
#: ``tower_fa``, ``tower_ss``; ``drivetrain`` (drivetrain torsion: the hub or rotor speed, the shafts,
#: the gear meshes); ``generator`` (generator electrical: its fluxes and speed, the grid's currents);
#: ``pitch`` (pitch servos and their controllers). ``cyclic``: a cyclic coordinate (the rotor
#: azimuth, the abc rotor angle, the grid phase), whose rate is free and whose value is arbitrary in
#: a trim; the linear model leaves it out. The prescribed-speed trim holds the ``drivetrain`` and
#: ``generator`` families (:data:`DECOUPLED_FAMILIES`). The aerodynamic states are no structural
#: mode family but are named like one: ``inflow`` (the dynamic induced velocities of Øye's dynamic
#: inflow, first-order lags) and ``stall`` (the separation points of Øye's dynamic stall).
FAMILIES = ("flap", "edge", "torsion", "tower_fa", "tower_ss", "drivetrain", "generator", "pitch", "cyclic", "inflow",
            "stall")
#: The families a prescribed rotor speed decouples from the structure (they act on it only
#: through the hub speed).
DECOUPLED_FAMILIES = ("drivetrain", "generator")
#: Multi-blade coordinates of MBC3 (:attr:`Signal.mbc`).
MBC_KINDS = ("coll", "cos", "sin")


def on_blade(signals: tuple[Signal, ...] | list[Signal], blade: int) -> tuple[Signal, ...]:
    """The signals tagged as quantities of blade ``blade`` (1..B; 0 leaves them untagged)."""
    return tuple(replace(s, blade=blade) for s in signals) if blade else tuple(signals)


def tagged(signals: list[Signal], **tags: str) -> list[Signal]:
    """The signals with the tags ``tags`` (``role=``, ``family=``)."""
    return [replace(s, **tags) for s in signals]  # type: ignore[arg-type]


def with_blade(comp: Component, blade: int) -> Component:
    """The component with all its signals tagged as quantities of blade ``blade`` (see :func:`on_blade`)."""
    if not blade:
        return comp
    return replace(comp, states=on_blade(comp.states, blade), algebraics=on_blade(comp.algebraics, blade),
                   inputs=on_blade(comp.inputs, blade), outputs=on_blade(comp.outputs, blade))


@dataclass(frozen=True)
class Port:
    """A power port: effort and flow, named by the component's signals.

    input_side says which of the two the component takes as an input ("effort" or "flow");
    the other is one of its outputs.
    """

    name: str
    effort: str
    flow: str
    input_side: Literal["effort", "flow"]
    description: str = ""


@dataclass(frozen=True, eq=False)
class Component:
    """An immutable symbolic sub-model. Build it with :func:`make_component`."""

    name: str
    states: tuple[Signal, ...]
    algebraics: tuple[Signal, ...]
    inputs: tuple[Signal, ...]
    outputs: tuple[Signal, ...]
    ports: tuple[Port, ...]
    x: Sym
    z: Sym
    u: Sym
    ode: Sym
    alg: Sym
    y: Sym
    energy: Sym
    dissipation: Sym
    modulating: tuple[str, ...] = ()
    integrated: tuple[tuple[str, str], ...] = ()
    meta: dict[str, object] = field(default_factory=dict)

    # ---- names -----------------------------------------------------------------------------
    def full(self, local: str) -> str:
        return f"{self.name}.{local}"

    @property
    def state_names(self) -> list[str]:
        return [self.full(s.name) for s in self.states]

    @property
    def algebraic_names(self) -> list[str]:
        return [self.full(s.name) for s in self.algebraics]

    @property
    def input_names(self) -> list[str]:
        return [self.full(s.name) for s in self.inputs]

    @property
    def output_names(self) -> list[str]:
        return [self.full(s.name) for s in self.outputs]

    def index(self, kind: Literal["x", "z", "u", "y"], local: str) -> int:
        group = {"x": self.states, "z": self.algebraics, "u": self.inputs, "y": self.outputs}[kind]
        for i, s in enumerate(group):
            if s.name == local:
                return i
        valid = ", ".join(s.name for s in group) or "none"
        raise ModelError(f"{self.name} has no {kind}-variable '{local}'; it has: {valid}")

    def port(self, name: str) -> Port:
        for p in self.ports:
            if p.name == name:
                return p
        raise PortError(f"{self.name} has no port '{name}'; ports: {', '.join(p.name for p in self.ports)}")

    # ---- functions -------------------------------------------------------------------------
    @cached_property
    def function(self) -> ca.Function:
        """CasADi Function (x, z, u) -> (ode, alg, y, energy, dissipation)."""
        return ca.Function(self.name, [self.x, self.z, self.u],
                           [self.ode, self.alg, self.y, self.energy, self.dissipation],
                           ["x", "z", "u"], ["ode", "alg", "y", "energy", "dissipation"])

    def _signal_expr(self, local: str) -> Sym:
        for i, s in enumerate(self.inputs):
            if s.name == local:
                return self.u[i]
        for i, s in enumerate(self.outputs):
            if s.name == local:
                return self.y[i]
        raise PortError(f"{self.name}: port signal '{local}' is neither an input nor an output")

    @cached_property
    def port_power_expr(self) -> Sym:
        """Power into the component through each port, (n_ports,) (W)."""
        terms = [self._signal_expr(p.effort) * self._signal_expr(p.flow) for p in self.ports]
        return ca.vertcat(*terms) if terms else type(self.x)(0, 1)

    @cached_property
    def balance_function(self) -> ca.Function:
        """(x, z, u, u_dot) -> (dH/dt, port power sum, modulation power, dissipation).

        ``u_dot`` is the time derivative of the inputs; only the ``modulating`` inputs enter
        (through dH/du). An ``integrated`` input's rate is the input it integrates.
        """
        u_dot = type(self.x).sym("u_dot", self.u.shape[0])
        h_x = ca.jacobian(self.energy, self.x)
        h_u = ca.jacobian(self.energy, self.u)
        n_u = self.u.shape[0]
        modulated, rate_of = np.zeros(n_u), np.zeros((n_u, n_u))
        modulated[[self.index("u", k) for k in self.modulating]] = 1.0
        for angle, rate in self.integrated:   # an input that integrates another: its rate is that input
            rate_of[self.index("u", angle), self.index("u", rate)] = 1.0
        p_mod = ca.mtimes(h_u, ca.DM(modulated) * u_dot)
        dhdt = ca.mtimes(h_x, self.ode) + p_mod + ca.mtimes(h_u, ca.mtimes(ca.DM(rate_of), self.u))
        ports = ca.sum1(self.port_power_expr) if self.ports else type(self.x)(0)
        return ca.Function(f"{self.name}_balance", [self.x, self.z, self.u, u_dot],
                           [dhdt, ports, p_mod, self.dissipation],
                           ["x", "z", "u", "u_dot"], ["dHdt", "port_power", "modulation_power", "dissipation"])

    def evaluate(self, x: np.ndarray, z: np.ndarray | None = None, u: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Numeric evaluation; returns ode, alg, y, energy and dissipation as numpy arrays."""
        z = np.zeros(self.z.shape[0]) if z is None else z
        u = np.zeros(self.u.shape[0]) if u is None else u
        out = self.function(x=x, z=z, u=u)
        return {k: np.array(v).ravel() for k, v in out.items()}


def _signals(items: list[Signal] | tuple[Signal, ...] | None) -> tuple[Signal, ...]:
    return tuple(items or ())


def make_component(
    name: str,
    *,
    states: list[Signal],
    x: Sym,
    ode: Sym,
    inputs: list[Signal] | None = None,
    u: Sym | None = None,
    outputs: list[Signal] | None = None,
    y: Sym | None = None,
    algebraics: list[Signal] | None = None,
    z: Sym | None = None,
    alg: Sym | None = None,
    ports: list[Port] | None = None,
    energy: Sym | float = 0.0,
    dissipation: Sym | float = 0.0,
    modulating: tuple[str, ...] = (),
    integrated: tuple[tuple[str, str], ...] = (),
    meta: dict[str, object] | None = None,
) -> Component:
    """Build and check a :class:`Component` from SX (or MX) symbols and expressions.

    Raises
    ------
    PortError
        A port names a signal that is not on the side its causality says.
    ModelError
        Shapes of symbols, expressions and signal lists disagree.
    """
    kind = type(x)
    u = u if u is not None else kind(0, 1)
    z = z if z is not None else kind(0, 1)
    alg = alg if alg is not None else kind(0, 1)
    y = y if y is not None else kind(0, 1)
    comp = Component(
        name=name, states=_signals(states), algebraics=_signals(algebraics), inputs=_signals(inputs),
        outputs=_signals(outputs), ports=tuple(ports or ()), x=x, z=z, u=u, ode=kind(ode), alg=kind(alg),
        y=kind(y), energy=kind(energy), dissipation=kind(dissipation), modulating=tuple(modulating),
        integrated=tuple(integrated), meta=dict(meta or {}),
    )
    checks = [("states", comp.x, comp.states), ("ode", comp.ode, comp.states), ("algebraics", comp.z, comp.algebraics),
              ("alg", comp.alg, comp.algebraics), ("inputs", comp.u, comp.inputs), ("outputs", comp.y, comp.outputs)]
    for label, expr, sigs in checks:
        if expr.shape[0] != len(sigs) or (expr.shape[0] and expr.shape[1] != 1):
            raise ModelError(f"{name}: {label} has shape {expr.shape} but {len(sigs)} signals are named")
    for group in (comp.states, comp.algebraics, comp.inputs, comp.outputs):
        names = [s.name for s in group]
        if len(set(names)) != len(names):
            raise ModelError(f"{name}: duplicate signal names in {names}")
    in_names = {s.name for s in comp.inputs}
    out_names = {s.name for s in comp.outputs}
    for p in comp.ports:
        inside, outside = (p.effort, p.flow) if p.input_side == "effort" else (p.flow, p.effort)
        if inside not in in_names:
            raise PortError(f"{name}.{p.name}: its {p.input_side} '{inside}' must be an input of {name}")
        if outside not in out_names:
            raise PortError(f"{name}.{p.name}: '{outside}' must be an output of {name}")
    angles = {a for a, _ in comp.integrated}
    for i, s in enumerate(comp.inputs):
        if s.name not in comp.modulating and s.name not in angles and ca.depends_on(comp.energy, comp.u[i]):
            raise ModelError(f"{name}: the energy depends on input '{s.name}'; list it in `modulating` (or in "
                             "`integrated` with the input that is its rate)")
    for k in (*comp.modulating, *(k for pair in comp.integrated for k in pair)):
        if k not in in_names:
            raise ModelError(f"{name}: modulating or integrated input '{k}' is not an input")
    return comp


# Bond convention (used by the assembly): every port counts power *into* its component, efforts
# are the force or torque acting *on* that component, flows share one positive direction. A bond
# between ports A and B therefore imposes f_A = f_B and e_A = -e_B (action and reaction).
