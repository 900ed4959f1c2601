"""The equivalent drivetrain of the ``reduced`` preset: one torsional spring on the low-speed side.

The main shaft, the gear meshes, the ring-housing joint and the stage shafts in series, as the
static series stiffness referred to the low-speed shaft
(:func:`~wecs_ocp.model.drivetrain.gearbox.equivalent_lss_stiffness`, the low-speed spring of
:func:`~wecs_ocp.model.drivetrain.gearbox.rigid_gearbox`), with the main shaft's damping, and an
ideal gear of the overall ratio N: the high-speed shaft is rigid and the gear bodies' inertia
(:func:`~wecs_ocp.model.drivetrain.gearbox.lumped_inertia`) belongs to the generator rotor.

    theta' = omega_r - omega_g / N,   T_lss = K theta + D theta',   T_hss = T_lss / N

Ports
-----
rotor : flow ``omega_rotor`` (input), effort ``torque_rotor`` = T_lss (output, ON the drivetrain).
generator : flow ``omega_generator`` (input), effort ``torque_generator`` = -T_hss (output).
"""
from __future__ import annotations

import casadi as ca

from ...parameters import Turbine
from ..component import Component, Port, Signal, make_component
from .gearbox import equivalent_lss_stiffness


def equivalent_shaft(turbine: Turbine, *, name: str = "drivetrain") -> Component:
    """The equivalent spring and ideal gear (module docstring) as a :class:`Component`.

    Returns
    -------
    Component
        State ``theta_main_shaft`` (rad, twist referred to the low-speed side). Outputs as
        :func:`~wecs_ocp.model.drivetrain.gearbox.drivetrain`'s: ``torque_rotor``,
        ``torque_generator``, ``lss_torque``, ``hss_torque`` (N m), ``gearbox_vibration`` (m, 0).
        ``meta``: ``stiffness`` (N m/rad), ``damping`` (N m s/rad), ``ratio``.
    """
    N = turbine.gearbox.ratio
    K, D = equivalent_lss_stiffness(turbine), turbine.shafts.D_ms
    theta = ca.SX.sym("theta")
    u = ca.SX.sym("u", 2)
    rate = u[0] - u[1] / N
    torque = K * theta + D * rate
    return make_component(
        name, states=[Signal("theta_main_shaft", "rad", "twist of the equivalent low-speed shaft", role="shaft_twist",
                                     family="drivetrain")],
        x=theta, ode=rate,
        inputs=[Signal("omega_rotor", "rad/s", "rotor (hub) speed"), Signal("omega_generator", "rad/s", "generator speed")],
        u=u,
        outputs=[Signal("torque_rotor", "N*m", "torque ON the drivetrain at its rotor end (= LSS torque)"),
                 Signal("torque_generator", "N*m", "torque ON the drivetrain at its generator end (= -HSS torque)"),
                 Signal("lss_torque", "N*m", "low-speed shaft torque", role="lss_torque"),
                 Signal("hss_torque", "N*m", "high-speed shaft torque", role="hss_torque"),
                 Signal("gearbox_vibration", "m", "ring-housing joint displacement (none: rigid gears)",
                        role="gearbox_vibration")],
        y=ca.vertcat(torque, -torque / N, torque, torque / N, ca.SX(0.0)),
        ports=[Port("rotor", "torque_rotor", "omega_rotor", "flow", "low-speed shaft, rotor end"),
               Port("generator", "torque_generator", "omega_generator", "flow", "high-speed side, generator end")],
        energy=0.5 * K * theta**2, dissipation=D * rate**2,
        meta={"stiffness": K, "damping": D, "ratio": N},
    )
