"""The kinematic pitch actuators: ``second-order`` (a position-controlled drive as a second-order
lag) and ``ideal`` (the commanded pitch, without dynamics).

The kinematic actuator of ServoDyn and ROSCO (``PA_Mode = 2``, ``PA_CornerFreq`` w,
``PA_Damping`` zeta)::

    theta'' = w^2 (theta_ref - theta) - 2 zeta w theta'

written as the DC-motor servo's cascade (:func:`~wecs_ocp.model.pitch.pitch_controller`), so that
its limits act where the servo's do: a position loop gives the rate reference and the rate
follows it with the time constant 1 / (2 zeta w)::

    r   = clip(w / (2 zeta) (clip(theta_ref, theta_min, theta_max) - theta), -r_max, r_max)
    theta'' = 2 zeta w (r - theta')

Inside the limits this is exactly the second-order law above. The reference is clipped to the
pitch range and the rate reference to the rate limit (explicit ``fmin``/``fmax`` saturations, as
the servo): a rate that starts within +-r_max stays within (theta'' points inwards at the limit),
and the angle settles within the range (it can overshoot a reference near a limit by the
second-order overshoot, as the servo can).

The drive is kinematic: the blade's pitching torque does not move it. Its power T_blade theta'
is taken or given by the drive (the source power ``p_source`` = -T_blade theta',
``meta["source_power"]``); no energy is stored. The signals carry the DC servo's roles
(``pitch``, ``pitch_rate``; blade k or collective), so solvers need nothing new.

The ``ideal`` actuator is OpenFAST's pitch when ROSCO's actuator model is off (``PA_Mode = 0``):
ServoDyn hands the controller's command to ElastoDyn, which sets the blade pitch to it (no pitch
degree of freedom, no lag). Here the pitch is the reference clipped to the range, an output of the
input with no state::

    theta = clip(theta_ref, theta_min, theta_max),   theta' = 0 at the port

The reference is held over each controller sample, so between samples the pitch stands still and
the port's rate is zero; the steps at the samples are instantaneous (the rate limit is the
controller's, on its command: ROSCO's ``PC_MaxRat``). The drive stores and dissipates nothing and
exchanges no power with the blade; the work of a step is outside the energy balance (with turning
principal axes a step turns a bent blade's axes, which changes its elastic energy at the step). A
reference that moves continuously is followed by the angle with the port's rate still zero:
that drive is for held references (a controller's samples, a trim, a constant pitch).

This module stands beside :mod:`wecs_ocp.model.pitch` (the paper's DC-motor servo and its
controller) rather than inside it: other drives, other parameter sets, the same port.

Ports
-----
blade : effort ``torque_blade`` (N m, input), flow ``rate`` (rad/s, output), as the DC servo's.
"""
from __future__ import annotations

import math

import casadi as ca

from ..errors import ParameterError
from .component import Component, Port, Signal, make_component, with_blade


def second_order_pitch_actuator(*, frequency: float, damping: float, pitch_min: float, pitch_max: float,
                                rate_limit: float, name: str = "pitch", blade: int = 0, limits: bool = True) -> Component:
    """The second-order pitch actuator of the module docstring.

    Parameters
    ----------
    frequency : float (rad/s)
        Natural frequency w > 0 (ROSCO ``PA_CornerFreq``).
    damping : float (-)
        Damping ratio zeta > 0 (``PA_Damping``).
    pitch_min, pitch_max : float (rad)
        Range of the pitch reference (``PC_MinPit``, ``PC_MaxPit``).
    rate_limit : float (rad/s)
        Pitch rate limit r_max > 0 (``PC_MaxRat``).
    name : str
        Component name.
    blade : int
        1..B: blade k's actuator (its signals tagged so), 0: a collective one.
    limits : bool
        The clips of the reference and of the rate reference; False: the second-order law itself,
        the smooth model an optimiser needs (its bounds keep the reference within the range and
        the rate reference within the rate limit, where the two laws are the same).

    Returns
    -------
    Component
        States ``pitch_rate`` (rad/s), ``pitch`` (rad). Inputs ``pitch_ref`` (rad), ``torque_blade``
        (N m, port effort). Outputs ``rate`` (rad/s, port flow), ``pitch`` (rad), ``rate_ref`` (rad/s,
        after the limits), ``p_source`` (W). ``meta``: ``frequency``, ``damping``, ``source_power``.

    Raises
    ------
    ParameterError
        A parameter is not finite or not positive, or pitch_min >= pitch_max.
    """
    for label, value in (("frequency", frequency), ("damping", damping), ("rate_limit", rate_limit)):
        if not (math.isfinite(value) and value > 0):
            raise ParameterError(f"second_order_pitch_actuator: {label} must be finite and positive, got {value!r}")
    if not (math.isfinite(pitch_min) and math.isfinite(pitch_max) and pitch_min < pitch_max):
        raise ParameterError(f"second_order_pitch_actuator: expected finite pitch_min < pitch_max (rad), got "
                             f"{pitch_min!r} and {pitch_max!r}")
    w, zeta = float(frequency), float(damping)
    x = ca.SX.sym("x", 2)
    rate, theta = x[0], x[1]
    u = ca.SX.sym("u", 2)
    ref = ca.fmin(ca.fmax(u[0], pitch_min), pitch_max) if limits else u[0]
    rate_ref = w / (2.0 * zeta) * (ref - theta)
    if limits:
        rate_ref = ca.fmin(ca.fmax(rate_ref, -rate_limit), rate_limit)
    return with_blade(make_component(
        name,
        states=[Signal("pitch_rate", "rad/s", "pitch rate", role="pitch_rate", family="pitch"),
                Signal("pitch", "rad", "pitch angle", role="pitch", family="pitch")],
        x=x, ode=ca.vertcat(2.0 * zeta * w * (rate_ref - rate), rate),
        inputs=[Signal("pitch_ref", "rad", "pitch reference"),
                Signal("torque_blade", "N*m", "torque ON the actuator output towards feather")],
        u=u,
        outputs=[Signal("rate", "rad/s", "pitch rate", role="pitch_rate"), Signal("pitch", "rad", "pitch angle", role="pitch"),
                 Signal("rate_ref", "rad/s", "pitch-rate reference after the limits"),
                 Signal("p_source", "W", "power the drive takes from the blade (minus the blade's power into it)")],
        y=ca.vertcat(rate, theta, rate_ref, -u[1] * rate),
        ports=[Port("blade", "torque_blade", "rate", "effort", "pitch bearing to the blade root")],
        meta={"frequency": w, "damping": zeta, "source_power": "p_source"},
    ), blade)


def ideal_pitch_actuator(*, pitch_min: float, pitch_max: float, name: str = "pitch", blade: int = 0,
                         limits: bool = True) -> Component:
    """The ideal pitch actuator of the module docstring: the pitch is the clipped reference.

    Parameters
    ----------
    pitch_min, pitch_max : float (rad)
        Range of the pitch (``PC_MinPit``, ``PC_MaxPit``).
    name : str
        Component name.
    blade : int
        1..B: blade k's actuator (its signals tagged so), 0: a collective one.
    limits : bool
        The clip of the reference to the range; False: the pitch is the reference (an optimiser
        bounds it).

    Returns
    -------
    Component
        No states. Inputs ``pitch_ref`` (rad), ``torque_blade`` (N m, port effort). Outputs ``rate``
        (rad/s, port flow: zero), ``pitch`` (rad).

    Raises
    ------
    ParameterError
        pitch_min or pitch_max not finite, or pitch_min >= pitch_max.
    """
    if not (math.isfinite(pitch_min) and math.isfinite(pitch_max) and pitch_min < pitch_max):
        raise ParameterError(f"ideal_pitch_actuator: expected finite pitch_min < pitch_max (rad), got "
                             f"{pitch_min!r} and {pitch_max!r}")
    u = ca.SX.sym("u", 2)
    return with_blade(make_component(
        name, states=[], x=ca.SX(0, 1), ode=ca.SX(0, 1),
        inputs=[Signal("pitch_ref", "rad", "pitch reference"),
                Signal("torque_blade", "N*m", "torque ON the actuator output towards feather")],
        u=u,
        outputs=[Signal("rate", "rad/s", "pitch rate (the held reference's pitch stands still)", role="pitch_rate"),
                 Signal("pitch", "rad", "pitch angle", role="pitch")],
        y=ca.vertcat(ca.SX(0.0), ca.fmin(ca.fmax(u[0], pitch_min), pitch_max) if limits else u[0]),
        ports=[Port("blade", "torque_blade", "rate", "effort", "pitch bearing to the blade root")],
    ), blade)
