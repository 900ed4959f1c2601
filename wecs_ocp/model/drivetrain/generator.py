"""Squirrel-cage induction generator (paper §2.4, eqs. 42-47) in the abc or the dq frame.

Both frames use the same :class:`~wecs_ocp.parameters.GeneratorParams` (per-phase equivalent
circuit referred to the stator, motor sign convention: currents flow INTO the stator terminals,
the electromagnetic torque is positive in the direction of rotation when motoring).

abc (natural) frame, exactly as eqs. 42-47. The IC-field stores the six flux linkages::

    [psi_s; psi_r] = [[L_S, L_M(theta)], [L_M(theta)^T, L_R]] [i_s; i_r]           (42)
    L_S = L_ls I + L_ms C(0),  L_R = L_lr I + L_mr C(0)                              (43, 44)
    L_M(theta) = L_sr C(theta),  C(theta)_ij = cos(theta + b_j - b_i)                (45)
    T_e = p i_s^T dL_M/dtheta i_r,    J dOmega_m/dt = T_e + T_shaft                   (46, 47)

with the winding axes b = (0, -2 pi/3, +2 pi/3) that eq. 45 as printed implies: its first row is
cos(theta), cos(theta - 2 pi/3), cos(theta + 2 pi/3), Krause's matrix transposed, i.e. the phase
axes are numbered clockwise. The grid feeds the phases in the order that turns the field in
the positive direction (phase k voltage ~ cos(w t - b_k), see :mod:`.grid`). The peak mutual
inductances are L_ms = L_mr = L_sr = 2/3 L_m, where L_m is the magnetising inductance of the
per-phase equivalent circuit (the "mutual inductance" of Table A2). theta = p theta_m.
Eq. 46 is written with d/dtheta_m and a factor p; since L_M depends on p theta_m the
consistent torque (from the co-energy) is p i_s^T dL_M/d(p theta_m) i_r, the same for p = 1.
Currents follow from the fluxes through the inverse of eq. 42, taken in closed form
(the power-invariant Clarke transform diagonalises it); the tests check it against the
matrices of eqs. 42-45 built term by term.

dq frame: the power-invariant Park transform in the grid's synchronous frame (speed
w_s = 2 pi f, d axis on the grid voltage), so that v_d i_d + v_q i_q is the electrical power::

    v_ds = R_s i_ds + psi_ds' - w_s psi_qs     v_qs = R_s i_qs + psi_qs' + w_s psi_ds
    0    = R_r i_dr + psi_dr' - (w_s - p Omega_m) psi_qr
    0    = R_r i_qr + psi_qr' + (w_s - p Omega_m) psi_dr
    psi_s = L_s i_s + L_m i_r,  psi_r = L_m i_s + L_r i_r,  L_s = L_ls + L_m,  L_r = L_lr + L_m
    T_e = p (psi_ds i_qs - psi_qs i_ds)

A balanced three-wire connection is assumed in dq (no zero sequence); in abc the zero
sequence is present (leakage inductance only) and stays zero under balanced supply.

Without stator transients (``stator_transients=False``, dq only): psi_s' = 0 in the synchronous
frame, the "third-order" machine of power-system stability studies (Kundur 1994, sec. 7.2), on
the stiff grid inside the component (terminal voltage (u V_n, 0), u the input ``voltage_pu``; no
series impedance, and the grid's shunt load, which draws its current from the stiff source, is
left out). The stator equations 0 = v - R_s i_s - w_s J psi_s with i_s = (L_r psi_s - L_m psi_r)
/ det are linear in psi_s, so the stator fluxes follow algebraically from the voltage and the
rotor fluxes; psi_dr, psi_qr and omega_m stay states. The stator modes (50 Hz) are gone; the
steady state is the dq machine's exactly. The stored energy is the same magnetic and kinetic
energy with psi_s(psi_r, v); the stator equations without psi_s' leave the rate of the stator
fluxes' magnetic energy, i_s . (d psi_s / d psi_r) psi_r', out of the power balance, so the
component counts it, with the grid's power v . i_s, in its source power ``p_source`` (and the
grid voltage as a modulating input): dH/dt = shaft power + p_source + modulation - dissipation.

Ports
-----
shaft : effort ``torque_shaft`` (N m, input), flow ``speed`` (rad/s, output).
    The torque ON the generator rotor from the high-speed shaft (positive when driving).
a, b, c (abc) or d, q (dq) : effort ``v_<k>`` (V, input), flow ``i_<k>`` (A, output).
    Terminal voltage and the current INTO the stator terminal (power into the machine).
"""
from __future__ import annotations

from typing import Literal

import casadi as ca
import numpy as np

from ...errors import ParameterError
from ...parameters import GeneratorParams, Turbine
from ..component import Component, Port, Signal, make_component

Frame = Literal["abc", "dq"]
FRAMES: tuple[str, ...] = ("abc", "dq")

#: Winding axes of phases a, b, c implied by eq. 45 as printed (rad).
PHASE_AXES = np.array([0.0, -2.0 * np.pi / 3.0, 2.0 * np.pi / 3.0])


def check_frame(frame: str) -> None:
    """Raise :class:`ParameterError` unless ``frame`` is ``"abc"`` or ``"dq"``."""
    if frame not in FRAMES:
        raise ParameterError(f"frame '{frame}' is not known; expected one of {', '.join(FRAMES)}")


def coupling_matrix(theta: float) -> np.ndarray:
    """C(theta) of eq. 45, ``C_ij = cos(theta + b_j - b_i)`` (-), 3 x 3."""
    return np.cos(theta + PHASE_AXES[None, :] - PHASE_AXES[:, None])


def park(theta: ca.SX | float) -> ca.SX | np.ndarray:
    """Power-invariant Park transform abc -> dq at frame angle ``theta`` (rad), 2 x 3.

    ``x_d = sqrt(2/3) sum_k x_k cos(theta - b_k)``, ``x_q = -sqrt(2/3) sum_k x_k sin(theta - b_k)``;
    its transpose maps dq back to abc (zero sequence 0). Orthonormal rows: power is preserved.
    """
    k = np.sqrt(2.0 / 3.0)
    if isinstance(theta, float | int | np.floating):
        return k * np.array([np.cos(theta - PHASE_AXES), -np.sin(theta - PHASE_AXES)])
    return k * ca.blockcat([[ca.cos(theta - b) for b in PHASE_AXES], [-ca.sin(theta - b) for b in PHASE_AXES]])


def inductance_matrix(g: GeneratorParams, theta: float) -> np.ndarray:
    """The 6 x 6 inductance matrix of eqs. 42-45 at electrical angle ``theta`` (H), built term by term."""
    l_ms = 2.0 / 3.0 * g.L_m
    half = -0.5 * l_ms
    L_S = np.full((3, 3), half) + np.diag([g.L_ls + l_ms - half] * 3)  # eq. 43
    L_R = np.full((3, 3), half) + np.diag([g.L_lr + l_ms - half] * 3)  # eq. 44
    L_M = l_ms * coupling_matrix(float(theta))  # eq. 45
    return np.block([[L_S, L_M], [L_M.T, L_R]])


def _abc_currents(g: GeneratorParams, psi_s: ca.SX, psi_r: ca.SX, theta_e: ca.SX) -> tuple[ca.SX, ca.SX]:
    """Inverse of eq. 42 in closed form: currents from fluxes at electrical angle theta_e."""
    zero = ca.DM([[1.0, 1.0, 1.0]]) / np.sqrt(3.0)
    K_s = ca.vertcat(ca.DM(park(0.0)), zero)
    K_r = ca.vertcat(park(-theta_e), zero)  # rotor winding k has its axis at theta_e + b_k
    fs, fr = ca.mtimes(K_s, psi_s), ca.mtimes(K_r, psi_r)
    L_s, L_r = g.L_ls + g.L_m, g.L_lr + g.L_m
    det = L_s * L_r - g.L_m**2
    is_ab = (L_r * fs[:2] - g.L_m * fr[:2]) / det
    ir_ab = (L_s * fr[:2] - g.L_m * fs[:2]) / det
    i_s = ca.mtimes(K_s.T, ca.vertcat(is_ab, fs[2] / g.L_ls))
    i_r = ca.mtimes(K_r.T, ca.vertcat(ir_ab, fr[2] / g.L_lr))
    return i_s, i_r


def synchronous_speed(turbine: Turbine) -> float:
    """Mechanical synchronous speed w_s / p (rad/s)."""
    return 2.0 * np.pi * turbine.grid.frequency / turbine.generator.pole_pairs


def nominal_rotor_speed(turbine: Turbine) -> float:
    """The rotor speed (rad/s) the reduced model's blade modes and coefficient surface are made at:
    the synchronous speed over the gear ratio for the fixed-speed induction machine on the grid,
    the rated generator speed over the ratio (ROSCO's ``VS_RefSpd``, Jonkman 2009's 12.1 rpm for
    the NREL 5 MW) for the variable-speed generator."""
    if turbine.generator.kind == "variable-speed":
        return turbine.generator.rated_speed / turbine.drivetrain.ratio
    return synchronous_speed(turbine) / turbine.gearbox.ratio


def induction_generator(turbine: Turbine, frame: Frame = "dq", *, name: str = "generator",
                        stator_transients: bool = True) -> Component:
    """The squirrel-cage induction machine as a :class:`Component`.

    Parameters
    ----------
    turbine : Turbine
        Uses ``turbine.generator`` and the grid frequency (synchronous frame, slip).
    frame : {"abc", "dq"}
        Natural frame of eqs. 42-47 or the synchronous power-invariant dq frame.
    name : str
        Component name.
    stator_transients : bool
        False: the dq machine without stator transients on its internal stiff grid (module
        docstring, :func:`_third_order_generator`).

    Returns
    -------
    Component
        States abc: ``psi_sa, psi_sb, psi_sc, psi_ra, psi_rb, psi_rc`` (Wb), ``theta_m`` (rad),
        ``omega_m`` (rad/s); dq: ``psi_ds, psi_qs, psi_dr, psi_qr`` (Wb), ``omega_m`` (rad/s).
        Inputs: ``v_<k>`` (V) per phase/axis, ``torque_shaft`` (N m).
        Outputs: ``i_<k>`` (A), ``speed`` (rad/s), ``torque_e`` (N m, electromagnetic torque on
        the rotor, positive in the direction of rotation), ``power_e`` (W, electrical power
        delivered to the grid, positive when generating), ``slip`` (-, (w_s - p w_m)/w_s),
        ``stator_current_rms`` (A, RMS phase current, exact for a balanced set).

    Raises
    ------
    ParameterError
        Unknown frame, or no stator transients outside the dq frame or with a grid impedance.
    """
    check_frame(frame)
    if not stator_transients:
        if frame != "dq":
            raise ParameterError(f"induction_generator: stator_transients=False needs the dq frame, got '{frame}'")
        return _third_order_generator(turbine, name)
    g = turbine.generator
    p = g.pole_pairs
    w_s = 2.0 * np.pi * turbine.grid.frequency
    torque_in = ca.SX.sym("torque_shaft")
    if frame == "abc":
        x = ca.SX.sym("x", 8)
        psi_s, psi_r, theta_m, omega_m = x[0:3], x[3:6], x[6], x[7]
        v = ca.SX.sym("v", 3)
        theta_e = p * theta_m
        i_s, i_r = _abc_currents(g, psi_s, psi_r, theta_e)
        dC = ca.blockcat([[-ca.sin(theta_e + PHASE_AXES[j] - PHASE_AXES[i]) for j in range(3)] for i in range(3)])
        torque_e = p * ca.mtimes([i_s.T, 2.0 / 3.0 * g.L_m * dC, i_r])  # eq. 46
        ode = ca.vertcat(v - g.R_s * i_s, -g.R_r * i_r, omega_m, (torque_e + torque_in) / g.inertia)  # eq. 47
        names = ["a", "b", "c"]
        states = [Signal(f"psi_s{k}", "Wb", f"stator phase {k} flux linkage", family="generator") for k in names]
        states += [Signal(f"psi_r{k}", "Wb", f"rotor phase {k} flux linkage", family="generator") for k in names]
        states += [Signal("theta_m", "rad", "rotor mechanical angle", family="cyclic")]
        currents = ca.vertcat(i_s, i_r)
        flux = x[0:6]
    else:
        x = ca.SX.sym("x", 5)
        psi_s, psi_r, omega_m = x[0:2], x[2:4], x[4]
        v = ca.SX.sym("v", 2)
        L_s, L_r = g.L_ls + g.L_m, g.L_lr + g.L_m
        det = L_s * L_r - g.L_m**2
        i_s = (L_r * psi_s - g.L_m * psi_r) / det
        i_r = (L_s * psi_r - g.L_m * psi_s) / det
        w_sl = w_s - p * omega_m
        torque_e = p * (psi_s[0] * i_s[1] - psi_s[1] * i_s[0])
        ode = ca.vertcat(v[0] - g.R_s * i_s[0] + w_s * psi_s[1], v[1] - g.R_s * i_s[1] - w_s * psi_s[0],
                         -g.R_r * i_r[0] + w_sl * psi_r[1], -g.R_r * i_r[1] - w_sl * psi_r[0],
                         (torque_e + torque_in) / g.inertia)
        names = ["d", "q"]
        states = [Signal(f"psi_{k}s", "Wb", f"stator {k}-axis flux linkage", family="generator") for k in names]
        states += [Signal(f"psi_{k}r", "Wb", f"rotor {k}-axis flux linkage", role=f"rotor_flux_{k}", family="generator")
                   for k in names]
        currents = ca.vertcat(i_s, i_r)
        flux = x[0:4]
    states.append(Signal("omega_m", "rad/s", "rotor mechanical speed", role="generator_speed", family="generator"))
    u = ca.vertcat(v, torque_in)
    power_in = ca.dot(v, i_s)
    y = ca.vertcat(i_s, omega_m, torque_e, -power_in, (w_s - p * omega_m) / w_s, ca.norm_2(i_s) / np.sqrt(3.0))
    energy = 0.5 * ca.dot(flux, currents) + 0.5 * g.inertia * omega_m**2
    dissipation = g.R_s * ca.sumsqr(i_s) + g.R_r * ca.sumsqr(i_r)
    return make_component(
        name, states=states, x=x, ode=ode,
        inputs=[*[Signal(f"v_{k}", "V", f"terminal voltage, {k}") for k in names],
                Signal("torque_shaft", "N*m", "torque ON the rotor from the high-speed shaft")],
        u=u,
        outputs=[*[Signal(f"i_{k}", "A", f"stator current into terminal {k}") for k in names],
                 Signal("speed", "rad/s", "rotor mechanical speed", role="generator_speed"),
                 Signal("torque_e", "N*m", "electromagnetic torque on the rotor (motor sign)",
                        role="electromagnetic_torque"),
                 Signal("power_e", "W", "electrical power delivered to the grid", role="electrical_power"),
                 Signal("slip", "-", "(w_s - p w_m) / w_s, negative when generating", role="slip"),
                 Signal("stator_current_rms", "A", "RMS phase current", role="stator_current")],
        y=y,
        ports=[Port("shaft", "torque_shaft", "speed", "effort", "mechanical port to the high-speed shaft"),
               *[Port(k, f"v_{k}", f"i_{k}", "effort", f"stator terminal {k}") for k in names]],
        energy=energy, dissipation=dissipation,
        meta={"frame": frame, "electrical_ports": tuple(names)},
    )


def _third_order_generator(turbine: Turbine, name: str) -> Component:
    """The dq machine with psi_s' = 0 on its internal stiff grid (module docstring).

    States ``psi_dr``, ``psi_qr`` (Wb), ``omega_m`` (rad/s). Inputs ``voltage_pu`` (-),
    ``torque_shaft`` (N m). Outputs those of the dq machine (``i_d``, ``i_q``, ``speed``,
    ``torque_e``, ``power_e``, ``slip``, ``stator_current_rms``) and ``p_source`` (W, the grid's
    power into the machine plus the quasi-static stator term). Port ``shaft`` only.
    """
    g, grid = turbine.generator, turbine.grid
    if grid.series_resistance or grid.series_inductance:
        raise ParameterError("induction_generator: stator_transients=False needs a stiff grid at the terminals "
                             f"(series_resistance and series_inductance 0), got {grid.series_resistance} ohm, "
                             f"{grid.series_inductance} H")
    p, w_s = g.pole_pairs, 2.0 * np.pi * grid.frequency
    L_s, L_r = g.L_ls + g.L_m, g.L_lr + g.L_m
    det = L_s * L_r - g.L_m**2
    a, b = g.R_s * L_r / det, g.R_s * g.L_m / det
    x = ca.SX.sym("x", 3)
    psi_r, omega_m = x[0:2], x[2]
    v_pu, torque_in = ca.SX.sym("voltage_pu"), ca.SX.sym("torque_shaft")
    v = ca.vertcat(v_pu * grid.voltage, 0.0)
    # [a, -w_s; w_s, a] psi_s = v + b psi_r  (R_s i_s = a psi_s - b psi_r)
    rhs = v + b * psi_r
    psi_s = ca.vertcat(a * rhs[0] + w_s * rhs[1], -w_s * rhs[0] + a * rhs[1]) / (a**2 + w_s**2)
    i_s = (L_r * psi_s - g.L_m * psi_r) / det
    i_r = (L_s * psi_r - g.L_m * psi_s) / det
    w_sl = w_s - p * omega_m
    torque_e = p * (psi_s[0] * i_s[1] - psi_s[1] * i_s[0])
    flux_rate = ca.vertcat(-g.R_r * i_r[0] + w_sl * psi_r[1], -g.R_r * i_r[1] - w_sl * psi_r[0])
    ode = ca.vertcat(flux_rate, (torque_e + torque_in) / g.inertia)
    quasi_static = ca.dot(i_s, ca.mtimes(ca.jacobian(psi_s, psi_r), flux_rate))
    power_in = ca.dot(v, i_s)
    y = ca.vertcat(i_s, omega_m, torque_e, -power_in, w_sl / w_s, ca.norm_2(i_s) / np.sqrt(3.0), power_in + quasi_static)
    energy = 0.5 * (ca.dot(psi_s, i_s) + ca.dot(psi_r, i_r)) + 0.5 * g.inertia * omega_m**2
    dissipation = g.R_s * ca.sumsqr(i_s) + g.R_r * ca.sumsqr(i_r)
    return make_component(
        name, states=[Signal("psi_dr", "Wb", "rotor d-axis flux linkage", role="rotor_flux_d",
                             family="generator"),
                      Signal("psi_qr", "Wb", "rotor q-axis flux linkage", role="rotor_flux_q",
                             family="generator"),
                      Signal("omega_m", "rad/s", "rotor mechanical speed", role="generator_speed", family="drivetrain")],
        x=x, ode=ode,
        inputs=[Signal("voltage_pu", "-", "grid voltage, per unit of the rated voltage"),
                Signal("torque_shaft", "N*m", "torque ON the rotor from the high-speed shaft")],
        u=ca.vertcat(v_pu, torque_in),
        outputs=[Signal("i_d", "A", "stator current into terminal d"), Signal("i_q", "A", "stator current into terminal q"),
                 Signal("speed", "rad/s", "rotor mechanical speed", role="generator_speed"),
                 Signal("torque_e", "N*m", "electromagnetic torque on the rotor (motor sign)", role="electromagnetic_torque"),
                 Signal("power_e", "W", "electrical power delivered to the grid", role="electrical_power"),
                 Signal("slip", "-", "(w_s - p w_m) / w_s, negative when generating", role="slip"),
                 Signal("stator_current_rms", "A", "RMS phase current", role="stator_current"),
                 Signal("p_source", "W", "grid power into the machine plus the quasi-static stator term")],
        y=y,
        ports=[Port("shaft", "torque_shaft", "speed", "effort", "mechanical port to the high-speed shaft")],
        energy=energy, dissipation=dissipation, modulating=("voltage_pu",),
        meta={"frame": "dq", "electrical_ports": (), "stator_transients": False, "source_power": "p_source"},
    )
