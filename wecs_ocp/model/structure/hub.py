"""The hub: rotor inertia on the low-speed shaft and the rigid link of the blade roots to the
tower top (paper §2.2.2, Figs. 16-17).

The hub is an I-element (Jhub) with the main-bearing damping Dhub on the 1-junction of the
rotor speed (Fig. 16a). Beyond the paper, each blade b has its own azimuth
psi_b = psi + 2 pi (b - 1) / B (psi = 0: blade 1 pointing up) and the blade roots reach the
fixed tower through azimuth-modulated transformers (power-conserving):

- flapwise root force -> tower-top fore-aft force (Fig. 16b: the paper's 1-junction);
- flapwise root moment -> tower-top fore-aft (tilt) moment, with cos psi_b;
- edgewise root force -> tower-top side-side force, with cos psi_b;
- edgewise root moment (and the edgewise force times the hub radius) -> tower-top side-side
  (roll) moment; the tower-top roll rate adds to the blades' in-plane root rotation.

The side-side axis points the way blade 1 moves when it points up. The blades' weight (their
option ``gravity``, :mod:`~wecs_ocp.model.structure.blade`) reaches the hub as part of their
edgewise root loads, through the same transformers; on the tower it bears axially (P-delta,
:mod:`~wecs_ocp.model.structure.tower`). The hub's own inertia
turns with Omega only (the tower-top roll of the hub inertia itself is left out).

The hub sits at the apex, :attr:`~wecs_ocp.parameters.Turbine.apex_height` h above the tower top
(ElastoDyn's Twr2Shft + OverHang sin ShftTilt; 0 for the paper's turbine, which gives no geometry):
the tower top's tilt and roll rates move it by h times themselves, and the forces on it add h
times themselves to the moments on the top (a lever, power-conserving). The overhang's downwind
offset moves the hub only vertically as the top tilts, a motion the tower does not carry: left out.
The torsional ports (Fig. 16c) bond the pitch servos to the blade roots directly: the hub adds no
dynamics there.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ...parameters import Turbine
from ..component import Component, Port, Signal, make_component


def hub_component(turbine: Turbine, name: str = "hub") -> Component:
    """The hub as a component.

    States: ``omega`` (rad/s) rotor speed, ``psi`` (rad) azimuth of blade 1.

    Ports
    -----
    lss : effort in ``lss.torque`` (N m, ON the hub from the main shaft), flow out ``lss.omega``.
    b{b}_flap_force, b{b}_flap_moment, b{b}_edge_force, b{b}_edge_moment : effort in (force and
        moment ON the hub from blade b's root), flow out (the root's motion, ``b{b}_flap.v``,
        ``b{b}_flap.w``, ``b{b}_edge.v``, ``b{b}_edge.w``).
    tower_fa_force, tower_fa_moment, tower_ss_force, tower_ss_moment : flow in (tower-top
        velocity and rotation rate), effort out (force and moment ON the hub from the tower top).

    Outputs also ``psi{b}`` (rad), each blade's azimuth, and ``omega`` for the stiffening input
    of the blades.
    """
    B = turbine.turbine.n_blades
    J, D, r_hub, h = turbine.hub.inertia, turbine.hub.damping, turbine.blade.hub_radius, turbine.apex_height
    sx = ca.SX.sym
    omega, psi = sx("omega"), sx("psi")
    T = sx("T")
    Ff, Mf, Fe, Me = sx("Ff", B), sx("Mf", B), sx("Fe", B), sx("Me", B)
    v_fa, w_fa, v_ss, w_ss = sx("v_fa"), sx("w_fa"), sx("v_ss"), sx("w_ss")
    azimuth = psi + 2 * np.pi * np.arange(B) / B
    c = ca.cos(azimuth)
    in_plane = r_hub * Fe + Me                       # torque of each blade root about the shaft
    omega_dot = (ca.sum1(in_plane) + T - D * omega) / J

    # flows of the blade roots (modulated transformers, paper Fig. 16), the hub h above the tower top
    v_flap = v_fa + h * w_fa + r_hub * c * w_fa
    w_flap = c * w_fa
    v_edge = r_hub * (omega + w_ss) + c * (v_ss + h * w_ss)
    w_edge = (omega + w_ss) * ca.DM.ones(B)
    # efforts on the hub from the tower top: the hub is massless in translation, so they balance the blades
    F_fa = -ca.sum1(Ff)
    M_fa = -ca.sum1(c * (Mf + r_hub * Ff)) + h * F_fa
    F_ss = -ca.sum1(c * Fe)
    M_ss = -ca.sum1(in_plane) + h * F_ss

    inputs = [Signal("lss.torque", "N*m")]
    outputs = [Signal("lss.omega", "rad/s")]
    ports = [Port("lss", "lss.torque", "lss.omega", "effort")]
    for b in range(1, B + 1):
        for kind in ("flap", "edge"):
            inputs += [Signal(f"b{b}_{kind}.force", "N"), Signal(f"b{b}_{kind}.moment", "N*m")]
            outputs += [Signal(f"b{b}_{kind}.v", "m/s"), Signal(f"b{b}_{kind}.w", "rad/s")]
            ports += [Port(f"b{b}_{kind}_force", f"b{b}_{kind}.force", f"b{b}_{kind}.v", "effort"),
                      Port(f"b{b}_{kind}_moment", f"b{b}_{kind}.moment", f"b{b}_{kind}.w", "effort")]
    u_blades = [ca.vertcat(Ff[i], Mf[i], Fe[i], Me[i]) for i in range(B)]
    y_blades = [ca.vertcat(v_flap[i], w_flap[i], v_edge[i], w_edge[i]) for i in range(B)]
    inputs += [Signal("tower_fa.v", "m/s"), Signal("tower_fa.w", "rad/s"), Signal("tower_ss.v", "m/s"),
               Signal("tower_ss.w", "rad/s")]
    outputs += [Signal("tower_fa.force", "N"), Signal("tower_fa.moment", "N*m"), Signal("tower_ss.force", "N"),
                Signal("tower_ss.moment", "N*m")]
    ports += [Port(f"tower_{d}_{k}", f"tower_{d}.{k}", f"tower_{d}.{f}", "flow")
              for d in ("fa", "ss") for k, f in (("force", "v"), ("moment", "w"))]
    outputs += [Signal(f"psi{b}", "rad", f"azimuth of blade {b}", role="azimuth", blade=b) for b in range(1, B + 1)]
    outputs += [Signal("omega", "rad/s", "rotor speed", role="rotor_speed")]
    u = ca.vertcat(T, *u_blades, v_fa, w_fa, v_ss, w_ss)
    y = ca.vertcat(omega, *y_blades, F_fa, M_fa, F_ss, M_ss, azimuth, omega)
    return make_component(
        name, states=[Signal("omega", "rad/s", "rotor speed", role="rotor_speed", family="drivetrain"),
                      Signal("psi", "rad", "azimuth of blade 1", role="azimuth", family="cyclic", blade=1)],
        x=ca.vertcat(omega, psi), ode=ca.vertcat(omega_dot, omega), inputs=inputs, u=u, outputs=outputs, y=y,
        ports=ports, energy=0.5 * J * omega**2, dissipation=D * omega**2, meta={"n_blades": B},
    )
