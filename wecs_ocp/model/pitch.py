"""Electric pitch servo (paper §2.5, Figs. 33-35) and its position/speed inner loop.

Fig. 34: a DC motor (armature resistance R_ind and inductance L_ind, torque / back-EMF
constant k), its rotor inertia J_rotor and friction B_rotor, a gear (TF, ratio N, motor speed
= N x pitch rate), the blade's pitch inertia J_blade with the pitch-bearing friction, and the
aerodynamic moment as the load (Se). The gear is rigid, so the two inertias move as one::

    L i'  = v_a - R i - k N w                      (armature)
    J w'  = n N k i - B w + T_blade                (pitch axis, J = n (J_blade + N^2 J_rotor),
    beta' = w                                       B = n (B_bearing + N^2 B_rotor))

with ``n`` the number of blades one model drives (1: per blade; 3: collective, three
identical drives on one angle; the current is then that of each motor). ``T_blade`` is the
torque ON the servo's output in the direction of increasing pitch (towards feather): from the
blade's torsion root in the full turbine, or ``-M_aero`` when the blade is rigid
(:func:`pitch_load_torque`).

Limits (the drive). The commanded voltage is clipped to +-V_lim. A current-limiting stage
then bounds the armature voltage to ``v_lo <= v_a <= v_hi`` with
``v_hi = R i + k N w + L (I_lim - i) / tau_c`` and ``v_lo = R i + k N w - L (I_lim + i) / tau_c``
(tau_c = 1 ms, a fast current loop), and the result is clipped to +-V_lim again. Whenever
``v_a <= v_hi`` the armature equation gives ``i' <= (I_lim - i) / tau_c``, so a current that
starts within the limit never crosses it (likewise from below). ``v_a`` can exceed ``v_hi``
only through the final voltage clip, i.e. when the back-EMF alone would push more than I_lim
through the armature at full reverse voltage: ``|k N w| > V_lim + R I_lim`` (224 rad/s at the
motor with the shipped values, above the 200 rad/s no-load speed; only a blade back-driving
the motor can get there). The voltage limit itself always holds.

Inner loop (:func:`pitch_controller`, a design of this project, not the paper's): a cascade of a
proportional position loop, ``w_ref = clip(K_beta (beta_ref - beta), +-rate_limit)`` with the
reference clipped to [pitch_min, pitch_max], and a PI loop on the motor speed,
``v = k_p e + xi``, ``xi' = k_i e + (v_sat - v) / T_aw`` (back-calculation anti-windup,
``e = N (w_ref - w)``). Defaults K_beta = 8 1/s, k_p = 1 V s/rad, k_i = 20 V/rad, T_aw = 0.05 s:
with the shipped motor the speed loop crosses over at about 150 rad/s with 51 deg phase
margin, and a small pitch step rises in 0.24 s with under 1 % overshoot.

Ports
-----
blade : effort ``torque_blade`` (N m, input), flow ``pitch_rate`` (rad/s, output).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..errors import ParameterError
from ..parameters import Turbine
from .component import Component, Port, Signal, make_component, with_blade

#: Time constant of the drive's current-limiting loop (s).
CURRENT_LOOP_TIME_CONSTANT = 1e-3


def pitch_load_torque(pitching_moment: float | ca.SX) -> float | ca.SX:
    """Torque on the pitch axis towards feather from an aerodynamic pitching moment (N m).

    ``pitching_moment`` is positive nose-up (aerodynamic convention, the sign of C_M). Eq. 34,
    alpha = phi - beta: a nose-up moment raises the angle of attack, i.e. turns the blade
    towards lower pitch, so the torque in the direction of increasing pitch is its negative.
    A NACA 4415 section (C_M < 0, nose-down) pushes the blade towards feather.
    """
    return -pitching_moment


def pitch_servo(turbine: Turbine, *, blades: int = 1, name: str = "pitch", blade: int = 0,
                limits: bool = True) -> Component:
    """The pitch servo of one blade (or ``blades`` identical drives on one collective angle).

    Parameters
    ----------
    turbine : Turbine
        Uses ``turbine.pitch``.
    blades : int
        1 per blade; ``turbine.turbine.n_blades`` for a collective model.
    name : str
        Component name.
    blade : int
        1..B: blade k's servo (its signals tagged so), 0: a collective one.
    limits : bool
        The drive's voltage clip and current limiter (module docstring); False: the armature
        equation with the commanded voltage applied, the smooth model an optimiser needs (its
        bounds keep the voltage and the current within the limits).

    Returns
    -------
    Component
        States ``current`` (A, armature current of each motor), ``pitch_rate`` (rad/s),
        ``pitch`` (rad). Inputs ``voltage`` (V, commanded armature voltage), ``torque_blade``
        (N m, port effort). Outputs ``rate`` (rad/s, port flow), ``pitch`` (rad), ``current`` (A),
        ``motor_speed`` (rad/s), ``voltage_applied`` (V, after the limits), ``p_source`` (W,
        power the drives deliver, ``meta["source_power"]``).

    Raises
    ------
    ParameterError
        ``blades`` is not a positive whole number.
    """
    if isinstance(blades, bool) or not isinstance(blades, int) or blades < 1:
        raise ParameterError(f"pitch_servo: blades must be a whole number >= 1, got {blades!r}")
    pp = turbine.pitch
    N, k, R, L = pp.gear_ratio, pp.motor_constant, pp.armature_resistance, pp.armature_inductance
    J = blades * (pp.blade_pitch_inertia + N**2 * pp.rotor_inertia)
    B = blades * (pp.bearing_friction + N**2 * pp.rotor_friction)
    x = ca.SX.sym("x", 3)
    i, w, beta = x[0], x[1], x[2]
    u = ca.SX.sym("u", 2)
    v_cmd, torque = u[0], u[1]
    v_lim, i_lim, gain = pp.voltage_limit, pp.current_limit, L / CURRENT_LOOP_TIME_CONSTANT
    emf = k * N * w

    def clip(a: ca.SX, lo: ca.SX | float, hi: ca.SX | float) -> ca.SX:
        return ca.fmin(ca.fmax(a, lo), hi)

    v_hi = R * i + emf + gain * (i_lim - i)
    v_lo = R * i + emf - gain * (i_lim + i)
    v_a = clip(clip(clip(v_cmd, -v_lim, v_lim), v_lo, v_hi), -v_lim, v_lim) if limits else v_cmd
    ode = ca.vertcat((v_a - R * i - emf) / L, (blades * N * k * i - B * w + torque) / J, w)
    return with_blade(make_component(
        name,
        states=[Signal("current", "A", "armature current of each motor", role="pitch_current", family="pitch"),
                Signal("pitch_rate", "rad/s", "pitch rate", role="pitch_rate", family="pitch"),
                Signal("pitch", "rad", "pitch angle", role="pitch", family="pitch")],
        x=x, ode=ode,
        inputs=[Signal("voltage", "V", "commanded armature voltage"),
                Signal("torque_blade", "N*m", "torque ON the servo output towards feather")],
        u=u,
        outputs=[Signal("rate", "rad/s", "pitch rate", role="pitch_rate"), Signal("pitch", "rad", "pitch angle", role="pitch"),
                 Signal("current", "A", "armature current", role="pitch_current"),
                 Signal("motor_speed", "rad/s", "motor speed"),
                 Signal("voltage_applied", "V", "armature voltage after the limits", role="pitch_voltage_applied"),
                 Signal("p_source", "W", "power delivered by the drives")],
        y=ca.vertcat(w, beta, i, N * w, v_a, blades * v_a * i),
        ports=[Port("blade", "torque_blade", "rate", "effort", "pitch bearing to the blade root")],
        energy=0.5 * blades * L * i**2 + 0.5 * J * w**2,
        dissipation=blades * R * i**2 + B * w**2,
        meta={"source_power": "p_source", "inertia": J, "friction": B, "blades": blades},
    ), blade)


def pitch_controller(turbine: Turbine, *, k_beta: float = 8.0, k_p: float = 1.0, k_i: float = 20.0,
                     t_aw: float = 0.05, name: str = "pitch_control", blade: int = 0) -> Component:
    """Cascade position (P) / motor-speed (PI) loop of the pitch servo; see the module docstring.

    Parameters
    ----------
    turbine : Turbine
        Uses ``turbine.pitch`` (gear ratio, voltage limit, pitch range, rate limit).
    k_beta : float (1/s); k_p : float (V s/rad); k_i : float (V/rad); t_aw : float (s)
        Position gain, speed-loop gains (on motor speed), anti-windup time constant.
    name : str
    blade : int
        1..B: the controller of blade k's servo (its signals tagged so), 0: a collective one.

    Returns
    -------
    Component
        State ``xi`` (V, integrator). Inputs ``pitch_ref`` (rad), ``pitch`` (rad),
        ``pitch_rate`` (rad/s). Outputs ``voltage`` (V, command, within +-V_lim),
        ``rate_ref`` (rad/s). No ports, no energy.

    Raises
    ------
    ParameterError
        A gain is not positive.
    """
    for label, v in (("k_beta", k_beta), ("k_p", k_p), ("k_i", k_i), ("t_aw", t_aw)):
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(f"pitch_controller: {label} must be positive, got {v!r}")
    pp = turbine.pitch
    xi = ca.SX.sym("xi")
    u = ca.SX.sym("u", 3)
    ref = ca.fmin(ca.fmax(u[0], pp.pitch_min), pp.pitch_max)
    rate_ref = ca.fmin(ca.fmax(k_beta * (ref - u[1]), -pp.pitch_rate_limit), pp.pitch_rate_limit)
    e = pp.gear_ratio * (rate_ref - u[2])
    v = k_p * e + xi
    v_sat = ca.fmin(ca.fmax(v, -pp.voltage_limit), pp.voltage_limit)
    return with_blade(make_component(
        name, states=[Signal("xi", "V", "speed-loop integrator", family="pitch")], x=xi, ode=k_i * e + (v_sat - v) / t_aw,
        inputs=[Signal("pitch_ref", "rad", "pitch reference"), Signal("pitch", "rad", "measured pitch"),
                Signal("pitch_rate", "rad/s", "measured pitch rate")],
        u=u, outputs=[Signal("voltage", "V", "voltage command"), Signal("rate_ref", "rad/s", "pitch-rate reference")],
        y=ca.vertcat(v_sat, rate_ref),
    ), blade)
