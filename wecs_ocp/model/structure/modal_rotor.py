"""The modal rotor of the ``reduced`` preset: the rigid rotor's rotation with the blades' first
edgewise and flapwise modes as collective modal coordinates.

The two modes are uncoupled, flap and edge in the rotor plane (:func:`~.reduced.blade_mode`): the
flap-edge structural coupling of principal axes turning with pitch and twist
(``principal_axes = "rotating"``) is in the full flexible blade only.

Each blade mode (:func:`~wecs_ocp.model.structure.reduced.blade_mode`, clamped at the root, at the
synchronous rotor speed) rides on a rigid motion x_b of the body it is attached to: the edge
mode on the rotor's rotation psi, the flap mode on the tower top's fore-aft translation x_t.
With B blades moving together (collective), the modal coordinate q (tip deflection, m) and the
body share the mass matrix::

    [M_b   c ] [x_b'']   [F_b]
    [c     m ] [q''  ] = [F_q]        c = B c_1,  m = B m_1                              (1)

(c_1, m_1 one blade's coupling and modal mass; for the edge M_b = J_r, the rigid rotor's
inertia; for the flap M_b is the tower's modal mass, which holds the blades' mass). The
generalised forces are F_q = rho Q - k q - d q' with the aerodynamic load Q (torque or thrust)
projected onto the mode by its load-shape ratio rho, and F_b the body's own forces (for the
rotation, Q + T_shaft - D_r psi').

Integral causality. With the blade's absolute modal velocity ``w = q' + (c/m) x_b'`` as the state
(its momentum over m), the kinetic energy separates,
1/2 (M_b - c^2/m) x_b'^2 + 1/2 m w^2, and (1) becomes two explicit equations::

    m w' = F_q,     (M_b - c^2/m) x_b'' = F_b - (c/m) F_q,     q' = w - (c/m) x_b'          (2)

the same dynamics in other coordinates. The body therefore sees a reduced effective mass
M_b - c^2/m and the mode's force through a transformer of ratio c/m. For the rotation, both
sides are in this component; for the flap the tower (:func:`~.reduced.modal_tower_component`
with ``carried_mass = c^2/m``) keeps M_t - c^2/m and this component returns the force
-(T - (c/m) F_q) through the tower port, taking the top velocity as its input.

The aerodynamics see the load-weighted speeds: the section forces f_i act on the deflections
phi_i q, so the power of the torque Q is Q (psi' + rho_e q_e') with rho_e = sum ft_i phi_i /
sum ft_i r_i, and that of the thrust T (x_t' + rho_f q_f') with rho_f = sum fa_i phi_i / sum fa_i
(:func:`wecs_ocp.linear.surface.load_shape_ratios`). These are the flows of the aerodynamic
ports, whose powers are then exactly the power of the section loads.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ...errors import ParameterError
from ...parameters import Turbine
from ..component import Component, Port, Signal, make_component
from ..drivetrain.generator import nominal_rotor_speed
from .reduced import BladeMode, blade_mode, rigid_rotor_inertia


def rotor_blade_modes(turbine: Turbine) -> tuple[BladeMode, BladeMode]:
    """The blades' first edge and flap modes at the nominal rotor speed (the modal rotor's; the
    synchronous speed of a fixed-speed turbine, the rated speed of a variable-speed one)."""
    omega = nominal_rotor_speed(turbine)
    return blade_mode(turbine, "edge", omega), blade_mode(turbine, "flap", omega)


def flap_carried_mass(turbine: Turbine) -> float:
    """c^2/m of the collective flap mode (kg): the part of the tower top's modal mass that the
    modal rotor carries (``carried_mass`` of :func:`~.reduced.modal_tower_component`)."""
    flap = rotor_blade_modes(turbine)[1]
    return turbine.turbine.n_blades * flap.coupling**2 / flap.modal_mass


def modal_rotor_component(turbine: Turbine, edge_load_ratio: float, flap_load_ratio: float,
                          name: str = "rotor") -> Component:
    """The modal rotor (see the module docstring).

    Parameters
    ----------
    turbine : Turbine
    edge_load_ratio, flap_load_ratio : float (m/rad, -)
        rho_e and rho_f, the projections of the aerodynamic torque and thrust onto the modes.
    name : str

    States
    ------
    ``omega`` (rad/s, rotor speed, role ``rotor_speed``), ``psi`` (rad, azimuth of blade 1, role
    ``azimuth``), ``edge.q`` (m, collective tip edge deflection, in the direction of rotation),
    ``edge.w`` (m/s, its absolute modal velocity q' + (c/m) omega), ``flap.q`` (m, downwind),
    ``flap.w`` (m/s, q' + (c/m) x_t').

    Ports
    -----
    lss : effort in ``lss.torque`` (N m, on the rotor from the shaft), flow out ``lss.omega``.
    tower_fa_force : flow in ``tower_fa.v`` (tower-top velocity), effort out ``tower_fa.force``
        (N, on the rotor from the tower top).
    tors : flow in ``tors.w`` (collective pitch rate), effort out ``tors.moment`` (on the blades
        from the servo: minus the aerodynamic pitching moment; the pitch inertia is the servo's).
    aero_torque, aero_thrust, aero_pitch : effort in ``aero.torque`` (N m), ``aero.thrust`` (N),
        ``aero.pitch_moment`` (N m, all blades, towards feather); flow out ``aero.omega`` =
        omega + rho_e q_e', ``aero.v_axial`` = x_t' + rho_f q_f', ``aero.w_pitch`` = pitch rate.

    Outputs also ``psi{b}`` (rad, each blade's azimuth), ``edge.rate``, ``flap.rate`` (m/s, q')
    and ``omega`` (rad/s).

    Raises
    ------
    ParameterError
        A load-shape ratio that is not finite.
    """
    for label, value in (("edge_load_ratio", edge_load_ratio), ("flap_load_ratio", flap_load_ratio)):
        if not np.isfinite(value):
            raise ParameterError(f"modal_rotor_component: {label} must be finite, got {value!r}")
    B = turbine.turbine.n_blades
    edge, flap = rotor_blade_modes(turbine)
    J_r, D_r = rigid_rotor_inertia(turbine), turbine.hub.damping
    c_e, m_e, k_e, d_e = B * edge.coupling, B * edge.modal_mass, B * edge.stiffness, B * edge.damping
    c_f, m_f, k_f, d_f = B * flap.coupling, B * flap.modal_mass, B * flap.stiffness, B * flap.damping
    r_e, r_f = c_e / m_e, c_f / m_f            # the transformer ratios of eq. (2)
    J_eff = J_r - c_e * r_e
    sx = ca.SX.sym
    omega, psi, q_e, w_e, q_f, w_f = (sx(k) for k in ("omega", "psi", "q_e", "w_e", "q_f", "w_f"))
    T, v_t, w_p, Q, thrust, M_p = (sx(k) for k in ("T", "v_t", "w_p", "Q", "thrust", "M_p"))
    rate_e, rate_f = w_e - r_e * omega, w_f - r_f * v_t
    F_e = edge_load_ratio * Q - k_e * q_e - d_e * rate_e
    F_f = flap_load_ratio * thrust - k_f * q_f - d_f * rate_f
    omega_dot = (Q + T - D_r * omega - r_e * F_e) / J_eff
    ode = ca.vertcat(omega_dot, omega, rate_e, F_e / m_e, rate_f, F_f / m_f)
    azimuth = psi + 2 * np.pi * np.arange(B) / B
    states = [Signal("omega", "rad/s", "rotor speed", role="rotor_speed", family="drivetrain"),
              Signal("psi", "rad", "azimuth of blade 1", role="azimuth", family="cyclic", blade=1),
              Signal("edge.q", "m", "collective edge mode, tip deflection", role="collective_edge", family="edge"),
              Signal("edge.w", "m/s", "collective edge mode, absolute modal velocity", role="collective_edge_rate",
                     family="edge"),
              Signal("flap.q", "m", "collective flap mode, tip deflection", role="collective_flap", family="flap"),
              Signal("flap.w", "m/s", "collective flap mode, absolute modal velocity", role="collective_flap_rate",
                     family="flap")]
    inputs = [Signal("lss.torque", "N*m"), Signal("tower_fa.v", "m/s"), Signal("tors.w", "rad/s"),
              Signal("aero.torque", "N*m"), Signal("aero.thrust", "N"), Signal("aero.pitch_moment", "N*m")]
    outputs = [Signal("lss.omega", "rad/s"), Signal("tower_fa.force", "N"), Signal("tors.moment", "N*m"),
               Signal("aero.omega", "rad/s", "load-weighted rotor speed of the blade sections"),
               Signal("aero.v_axial", "m/s", "load-weighted downwind velocity of the blade sections"),
               Signal("aero.w_pitch", "rad/s"),
               *[Signal(f"psi{b}", "rad", f"azimuth of blade {b}", role="azimuth", blade=b) for b in range(1, B + 1)],
               Signal("edge.rate", "m/s", "collective edge deflection rate"),
               Signal("flap.rate", "m/s", "collective flap deflection rate"),
               Signal("omega", "rad/s", "rotor speed", role="rotor_speed")]
    y = ca.vertcat(omega, -(thrust - r_f * F_f), -M_p, omega + edge_load_ratio * rate_e, v_t + flap_load_ratio * rate_f,
                   w_p, azimuth, rate_e, rate_f, omega)
    ports = [Port("lss", "lss.torque", "lss.omega", "effort"), Port("tower_fa_force", "tower_fa.force", "tower_fa.v", "flow"),
             Port("tors", "tors.moment", "tors.w", "flow"), Port("aero_torque", "aero.torque", "aero.omega", "effort"),
             Port("aero_thrust", "aero.thrust", "aero.v_axial", "effort"),
             Port("aero_pitch", "aero.pitch_moment", "aero.w_pitch", "effort")]
    energy = (0.5 * J_eff * omega**2 + 0.5 * m_e * w_e**2 + 0.5 * k_e * q_e**2
              + 0.5 * m_f * w_f**2 + 0.5 * k_f * q_f**2)
    dissipation = D_r * omega**2 + d_e * rate_e**2 + d_f * rate_f**2
    return make_component(
        name, states=states, x=ca.vertcat(omega, psi, q_e, w_e, q_f, w_f), ode=ode, inputs=inputs,
        u=ca.vertcat(T, v_t, w_p, Q, thrust, M_p), outputs=outputs, y=y, ports=ports, energy=energy,
        dissipation=dissipation,
        meta={"inertia": J_r, "effective_inertia": J_eff, "edge": edge, "flap": flap, "edge_load_ratio": edge_load_ratio,
              "flap_load_ratio": flap_load_ratio, "flap_carried_mass": c_f * r_f},
    )
