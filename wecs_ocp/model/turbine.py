"""The complete turbine (paper §2.6, Fig. 36): components bonded into one DAE, by preset.

Presets are choices of components, not branches in the solvers:

- ``paper``: abc generator (eqs. 42-47) on the grid, flexible gearbox, flexible blades (flap,
  edge, torsion) and tower (fore-aft, side-side) on the paper's 3 sections, hub, three pitch
  servos, section BEM;
- ``dq``: the same with the dq generator and grid. For a variable-speed turbine (a ``ratio``
  drivetrain and a ``variable-speed`` generator, the NREL 5 MW) the generator has no electrical
  frame and ``dq`` names the full flexible model: flexible blades (rigid in torsion where the file
  gives no GJ) and tower, the ratio drivetrain, the torque-commanded generator (its command the
  input ``generator_torque_ref``), one kinematic pitch actuator per blade (the file's ``second-order``
  or ``ideal``); ``paper`` is refused (:func:`check_buildable`);
- ``reduced``: the MPC's model (:func:`_reduced`): the modal rotor (rigid rotation with the
  blades' first edge and flap modes as collective modal coordinates), the tower's first
  fore-aft mode, the equivalent drivetrain spring, the dq generator without stator transients on
  the stiff grid, one collective servo, and the aerodynamic surface (``aero="surface"``: Cp, Ct,
  Cm of the BEM with the blades' quasi-static torsion), which the caller computes and passes
  (``surface=``; :func:`wecs_ocp.linear.surface.reduced_model` does both). A variable-speed
  turbine's reduced model keeps its ratio drivetrain and torque-commanded generator (already one
  spring and one lag) and takes one collective kinematic actuator of the file's kind.

Coupling (paper §2.6 and beyond): each section's axial inflow is its wind (power-law shear at
the section's height as the blade turns) minus its absolute flapwise velocity, which includes
the tower-top motion; its tangential speed is the absolute edgewise velocity (Omega r plus
the edgewise deflection rate); its local pitch is the servo's pitch plus the elastic torsion
(the twist is added in the BEM); with ``principal_axes = "rotating"`` the pitch drive's angle
also turns the blades' principal bending axes. The aerodynamic loads act on the blade sections; the rotor
drives the drivetrain through the hub, the drivetrain the generator, the generator the grid.

External inputs: ``wind`` (m/s, hub height), ``generator_torque_ref`` (N m, a variable-speed
turbine's), pitch commands (``pitch_ref{b}`` (rad) with the
servos' own inner loop, or ``pitch_voltage{b}`` (V) without it; one collective ``pitch_ref``
or ``pitch_voltage`` in the reduced preset) and ``grid_voltage`` (per unit, with an induction generator). The reduced preset's
``wind`` is the rotor-effective wind. With a wind box (``build_model(..., wind_box=)``) ``wind``
is the box's rotor-effective wind and ``time`` (s) the box's clock (:func:`_windfield`).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from ..errors import ModelError, ParameterError
from ..parameters import (
    BladeParams,
    IdealPitchParams,
    RatioDrivetrainParams,
    SecondOrderPitchParams,
    Turbine,
    VariableSpeedGeneratorParams,
    with_changes,
)
from ..wind_field import TowerShadow, WindBox
from .aero.bem import BemOptions, induced_loads, section_bem, section_loads, section_residual
from .aero.dynamic_inflow import OyeInflow, annulus_weights, inflow_component, inflow_options, tau1
from .aero.dynamic_stall import OyeStall, stall_component, stall_options
from .aero.polar import Polars, section_polars
from .aero.surface import AeroSurface, surface_block
from .assembly import Block, Bond, Dae, Link, assemble
from .component import SECTION_ROLES, Component, Signal, make_component, on_blade
from .drivetrain.gearbox import drivetrain, lumped_inertia, rigid_gearbox
from .drivetrain.generator import induction_generator
from .drivetrain.grid import grid
from .drivetrain.ratio import ratio_drivetrain
from .drivetrain.shaft import equivalent_shaft
from .drivetrain.variable_speed import variable_speed_generator
from .pitch import pitch_controller, pitch_servo
from .pitch_actuator import ideal_pitch_actuator, second_order_pitch_actuator
from .structure.blade import blade_component, blade_structure, refine_blade
from .structure.hub import hub_component
from .structure.modal_rotor import flap_carried_mass, modal_rotor_component
from .structure.reduced import modal_tower_component
from .structure.tower import TowerStructure, p_delta_gravity, tower_component, tower_structure


@dataclass(frozen=True)
class Preset:
    """A choice of components (see the module docstring)."""

    name: str
    frame: str
    flexible_gearbox: bool
    flexible_rotor: bool
    modal_tower: bool
    description: str


PRESETS: dict[str, Preset] = {
    "paper": Preset("paper", "abc", True, True, False,
                    "abc generator, flexible gearbox, flexible blades and tower (paper's 3 sections)"),
    "dq": Preset("dq", "dq", True, True, False, "as paper, with the dq generator and grid"),
    "reduced": Preset("reduced", "dq", False, False, True,
                      "modal rotor (rotation, first edge and flap modes) + aerodynamic surface, first tower fore-aft "
                      "mode, equivalent shaft, dq generator without stator transients, collective pitch servo"),
}
#: the aerodynamic forms: the section BEM solved inside each block or by the DAE, the surface, or
#: none (the sections unloaded: the structure alone, for the structural Campbell diagram)
AERO = ("rootfinder", "algebraic", "surface", "none")
#: the two forms of the section BEM (the full plant's choice): its inflow angles as the DAE's
#: algebraic variables, or solved by the rootfinder inside each block (the ODE form)
BEM_FORMS = ("algebraic", "rootfinder")
#: the staged gearbox's two fidelities: every body and mesh (the paper's Fig. 24), or the meshes
#: held at their static deflection (one lumped gear body; no 0.8-3 kHz mesh modes)
GEARBOX_FORMS = ("flexible", "quasi-static")


@dataclass(frozen=True, eq=False)
class TurbineModel:
    """An assembled turbine: the DAE plus the names of the quantities studies ask for.

    ``signals`` maps a role (``rotor_speed``, ``generator_speed``, ``lss_torque``,
    ``hss_torque``, ``electrical_power``, ``gearbox_vibration``, ``tower_top_fa``, ...,
    ``pitch{k}``, ``blade{b}_tip_flap``) to the DAE output that carries it, read from the
    outputs' tags (:func:`output_roles`); ``blade`` is the (refined) blade of the aerodynamics.
    ``meta["rigid_rotation"]`` (reduced preset): states whose value, when the rotor turns
    rigidly, is a fixed multiple of the rotor speed (name -> multiple), for the trim's guess.
    """

    turbine: Turbine
    preset: Preset
    dae: Dae
    blade: BladeParams
    pitch_input: str
    shear_exponent: float
    signals: dict[str, str] = field(default_factory=dict)
    aero: str = "rootfinder"
    meta: dict[str, object] = field(default_factory=dict)

    @property
    def n_blades(self) -> int:
        return self.turbine.turbine.n_blades

    @property
    def collective(self) -> bool:
        return not self.preset.flexible_rotor

    def pitch_inputs(self) -> list[str]:
        """The pitch command inputs (role ``pitch_ref`` or ``pitch_voltage``), by blade."""
        role = "pitch_ref" if self.pitch_input == "angle" else "pitch_voltage"
        return [self.dae.inputs[i].name for i in self.dae.find("u", role=role)]

    def section_names(self, blade: int, key: str) -> list[str]:
        """DAE names of a per-section quantity of one blade, in section order (the roles of
        :data:`~wecs_ocp.model.component.SECTION_ROLES`: ``f_axial``, ``f_tangential``,
        ``m_pitch``, ``v_axial``, ``v_tangential``, ``w_pitch``, ``a``, ``phi``, ...): outputs,
        or algebraic variables (``phi`` with the algebraic BEM).

        Raises
        ------
        ModelError
            A key that is not a section role, or one the model does not have on that blade.
        """
        if key not in SECTION_ROLES:
            raise ModelError(f"section_names: '{key}' is not a section quantity; expected one of {', '.join(SECTION_ROLES)}")
        dae = self.dae
        for kind, group in (("y", dae.outputs), ("z", dae.algebraics)):
            found = dae.find(kind, role=key, blade=blade)
            if found:
                return [group[i].name for i in found]
        raise ModelError(f"{dae.name}: no section quantity '{key}' on blade {blade}; "
                         f"blades are 1..{self.n_blades}")


def _aero_block(name: str, blade: BladeParams, n_blades: int, polar: Polars, options: BemOptions, rho: float,
                algebraic: bool, index: int = 0, inflow: OyeInflow | None = None,
                stall: OyeStall | None = None, loads: bool = True) -> tuple[Block, list[Component], list[Link]]:
    """The section BEM of one blade: a block, with the components of its unsteady states.

    Inputs per section: ``wind{i}`` (m/s), ``v_axial{i}`` (blade flapwise velocity), ``v_tangential{i}``,
    ``torsion{i}`` (rad), and ``pitch`` (rad). Outputs: ``f_axial{i}``, ``f_tangential{i}`` (N),
    ``m_pitch{i}`` (N m), ``a{i}``, ``a_prime{i}``, ``phi{i}``, ``alpha{i}`` (rad), ``residual{i}``.

    ``algebraic=False``: Ning's residual is solved inside by a rootfinder node (exact derivatives
    by the implicit-function theorem; the form for trim, linearisation and the NLPs).
    ``algebraic=True``: the inflow angles are algebraic variables ``phi{i}`` of the DAE with
    Ning's residual as their equation, so IDAS solves them along with the states (the same
    model, about seven times cheaper per evaluation); the rootfinder gives their initial value.
    ``index``: the blade (1..B) whose signals these are (their tags).

    ``inflow`` (Øye's dynamic inflow, :mod:`~.aero.dynamic_inflow`): the block also gives the
    quasi-steady induced velocities ``w_qs_axial{i}``, ``w_qs_tangential{i}`` (m/s) and ``tau1``
    (s) to the component ``inflow{index}``, and takes the filtered ``w_axial{i}``,
    ``w_tangential{i}`` back for its loads (``a``, ``a_prime`` are then the dynamic ones).
    ``stall`` (Øye's dynamic stall, :mod:`~.aero.dynamic_stall`): the block gives ``f_s{i}`` and
    ``v_rel{i}`` (m/s) to the component ``stall{index}`` and takes its separation points ``f{i}``
    for the lift. The induction is solved with the static polar in either case, as AeroDyn's BEMT
    does with unsteady airfoil aerodynamics; with ``algebraic=True`` the algebraic ``phi{i}`` are
    then the quasi-steady inflow angles and ``alpha{i}`` that of the loads. Returns the block,
    those components and their links.

    ``loads=False`` (``aero="none"``): no aerodynamics. The block keeps its inputs and gives
    only ``f_axial{i}``, ``f_tangential{i}``, ``m_pitch{i}``, all zero; the BEM is not built.

    The moment of eq. 39, M_x = q c l (C_m c + y_G C_n - (z_G - z_a) C_t), is applied to the
    blade's torsion with M_x > 0 towards feather. The paper does not state the sense; this one
    makes the y_G C_n term restoring (more normal force twists the section towards feather,
    which lowers alpha), and with it the paper's torsionally soft blades reach 825 kW at 13 m/s
    against the paper's 733 kW. With the other sense the twist feeds itself (12 deg of tip twist
    at 13 m/s) and the power at 13 m/s falls below zero, which the paper does not show.
    """
    n = blade.n_sections
    if not loads:
        return _unloaded_block(name, n, index), [], []
    bem = section_bem(blade, n_blades, polar, options)
    u = ca.MX.sym("u", 4 * n + 1)
    wind, v_flap, v_edge, tors, beta = u[:n], u[n:2 * n], u[2 * n:3 * n], u[3 * n:4 * n], u[4 * n]
    v_ax, pitch = wind - v_flap, beta + tors
    ins = _block_inputs(n)
    bem_roles = ("a", "a_prime", "phi", "alpha", "residual")
    outs = [Signal(f"{k}{i}", unit, role=k if k in bem_roles else "")
            for k, unit in (("f_axial", "N"), ("f_tangential", "N"), ("m_pitch", "N*m"), ("a", "-"), ("a_prime", "-"),
                            ("phi", "rad"), ("alpha", "rad"), ("residual", "-")) for i in range(1, n + 1)]
    phis = [Signal(f"phi{i}", "rad", f"inflow angle of section {i}", role="phi") for i in range(1, n + 1)]
    phi = ca.MX.sym("phi", n)
    extra: dict[str, Any]
    if algebraic:
        res = section_residual(blade, n_blades, polar, options)(phi, v_ax, v_edge, pitch)
        fa, ft, mp, a, ap, alpha = section_loads(blade, n_blades, polar, options)(phi, v_ax, v_edge, pitch, rho)
        outs = [o for o in outs if not o.name.startswith("phi")]
        qs = [fa, ft, mp, a, ap, alpha, res, res]
        z, extra = [phi], {"algebraics": on_blade(phis, index),
                           "initial": ca.Function(f"{name}_phi", [u], [bem(v_ax, v_edge, pitch, rho)[5]])}
    else:
        out = bem(v_ax, v_edge, pitch, rho)
        a, ap, res = out[3], out[4], out[9]
        qs = [out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[9]]
        z, extra = [], {}
    if inflow is None and stall is None:
        outs = list(on_blade(outs, index))
        return Block(name, tuple(on_blade(ins, index)), tuple(outs), ca.Function(name, [u, *z], [ca.vertcat(*qs)]),
                     **extra), [], []
    return _unsteady_block(name, blade, n_blades, polar, rho, index, inflow, stall, u, z, extra, ins, outs,
                           (v_ax, v_edge, pitch, a, ap, res))


def _block_inputs(n: int) -> list[Signal]:
    """The inputs of a blade's aerodynamic block: per section the wind, the flapwise and
    edgewise velocities and the elastic torsion, then the pitch."""
    ins = [Signal(f"{k}{i}", unit) for k, unit in (("wind", "m/s"), ("v_axial", "m/s"), ("v_tangential", "m/s"),
                                                  ("torsion", "rad")) for i in range(1, n + 1)]
    return ins + [Signal("pitch", "rad")]


def _unloaded_block(name: str, n: int, index: int) -> Block:
    """The aerodynamic block of a blade in vacuum: its inputs, zero section loads (N, N m)."""
    u = ca.MX.sym("u", 4 * n + 1)
    outs = [Signal(f"{k}{i}", unit) for k, unit in (("f_axial", "N"), ("f_tangential", "N"), ("m_pitch", "N*m"))
            for i in range(1, n + 1)]
    return Block(name, tuple(on_blade(_block_inputs(n), index)), tuple(on_blade(outs, index)),
                 ca.Function(name, [u], [ca.MX.zeros(3 * n)]))


def _unsteady_block(name: str, blade: BladeParams, n_blades: int, polar: Polars, rho: float, index: int,
                    inflow: OyeInflow | None, stall: OyeStall | None, u: ca.MX, z: list[ca.MX], extra: dict[str, Any],
                    ins: list[Signal], outs: list[Signal], qs: tuple) -> tuple[Block, list[Component], list[Link]]:
    """The aerodynamic block of :func:`_aero_block` with the dynamic inflow and/or stall states fed back."""
    n = blade.n_sections
    v_ax, v_edge, pitch, a, ap, res = qs
    w_qs = ca.vertcat(a * v_ax, ap * v_edge)   # quasi-steady induced velocities (m/s)
    extra_in: list[ca.MX] = []
    extra_out: list[ca.MX] = []
    comps: list[Component] = []
    links: list[Link] = []
    w = w_qs
    if inflow is not None:
        w = ca.MX.sym("w", 2 * n)
        extra_in.append(w)
        ins += [Signal(f"w_{c}{i}", "m/s") for c in ("axial", "tangential") for i in range(1, n + 1)]
        weights = ca.DM(annulus_weights(blade))
        t1 = tau1(ca.dot(weights, a), ca.dot(weights, u[:n]), blade.tip_radius)
        extra_out += [w_qs, t1]
        outs += [Signal(f"w_qs_{c}{i}", "m/s") for c in ("axial", "tangential") for i in range(1, n + 1)]
        outs.append(Signal("tau1", "s", "Øye's first time constant"))
        cname = f"inflow{index}" if index else "inflow"
        comps.append(inflow_component(cname, blade, inflow, index))
        links += [Link(f"{name}.w_qs_{c}{i}", f"{cname}.w_qs_{c}{i}") for c in ("axial", "tangential")
                  for i in range(1, n + 1)]
        links += [Link(f"{cname}.w_{c}{i}", f"{name}.w_{c}{i}") for c in ("axial", "tangential") for i in range(1, n + 1)]
        links.append(Link(f"{name}.tau1", f"{cname}.tau1"))
    f = ca.MX(ca.DM.ones(n))
    if stall is not None:
        f = ca.MX.sym("f", n)
        extra_in.append(f)
        ins += [Signal(f"f{i}", "-") for i in range(1, n + 1)]
        cname = f"stall{index}" if index else "stall"
        comps.append(stall_component(cname, blade.chord, stall, index))
        links += [Link(f"{name}.{k}{i}", f"{cname}.{k}{i}") for k in ("f_s", "v_rel") for i in range(1, n + 1)]
        links += [Link(f"{cname}.f{i}", f"{name}.f{i}") for i in range(1, n + 1)]
    fa, ft, mp, phi, alpha, _, f_s, v_rel = induced_loads(blade, n_blades, polar, stall is not None)(
        v_ax, v_edge, pitch, rho, w[:n], w[n:], f)
    if stall is not None:
        extra_out += [f_s, v_rel]
        outs += [Signal(f"{k}{i}", unit) for k, unit in (("f_s", "-"), ("v_rel", "m/s")) for i in range(1, n + 1)]
    a_dyn = w[:n] / v_ax
    ap_dyn = ca.if_else(v_edge == 0, 0, w[n:] / ca.if_else(v_edge == 0, 1, v_edge))
    y = [fa, ft, mp, a_dyn, ap_dyn] + ([] if z else [phi]) + [alpha, res] + extra_out + ([res] if z else [])  # residuals last
    uu = ca.vertcat(u, *extra_in)
    if "initial" in extra:   # the algebraic inflow angles' guess, a function of the whole input vector
        extra = {**extra, "initial": ca.Function(f"{name}_phi", [uu], [extra["initial"](u)])}
    block = Block(name, on_blade(ins, index), on_blade(outs, index), ca.Function(name, [uu, *z], [ca.vertcat(*y)]),
                  **extra)
    return block, comps, links


def _option_name(option: OyeInflow | OyeStall | None) -> str:
    """'oye' or 'none': the name of an unsteady-aerodynamics option (the DAE's metadata)."""
    return "none" if option is None else "oye"


def _windfield(turbine: Turbine, blade: BladeParams, alpha: float, box: WindBox | None = None,
               shadow: TowerShadow | None = None) -> Component:
    """Wind at every blade section as blade b turns (azimuth psi_b, 0 pointing up; section radius r).

    Without a box: the hub-height wind with power-law shear (z/z_hub)^alpha at the section's height
    z = z_hub + r cos(psi_b). With a box (:class:`~wecs_ocp.wind_field.WindBox`, rotational
    sampling): the hub input is the box's rotor-effective wind U_eff(t)
    (:meth:`~wecs_ocp.wind_field.WindBox.rotor_effective`) and each section sees
    hub + u(t, y, z) - U_eff(t), u the box trilinear at y = -r sin(psi_b), z = z_hub + r cos(psi_b)
    (OpenFAST's axes: y to the left looking downwind), t the input ``time``: the box itself when
    the hub input is U_eff, the hub wind where the box is uniform. The output ``rotor_effective``
    (m/s) is the annulus-weighted mean of the section winds (r dr). ``shadow`` multiplies each
    section's wind by the tower's potential-flow factor (:class:`~wecs_ocp.wind_field.TowerShadow`).
    """
    B, n, H = turbine.turbine.n_blades, blade.n_sections, turbine.turbine.hub_height
    v, psi = ca.SX.sym("v"), ca.SX.sym("psi", B)
    r = blade.section_radius
    inputs = [Signal("hub", "m/s")] + [Signal(f"psi{b}", "rad") for b in range(1, B + 1)]
    u = ca.vertcat(v, psi)
    if box is None:
        y = [v * ((H + r[i] * ca.cos(psi[b])) / H) ** alpha if alpha else v for b in range(B) for i in range(n)]
    else:
        box.check_covers(H, turbine.rotor_radius)
        t = ca.SX.sym("t")
        inputs.append(Signal("time", "s"))
        u = ca.vertcat(u, t)
        field, eff = box.casadi(), box.rotor_effective(turbine.rotor_radius, H)
        t_box = t + float(box.time[0])
        mean = ca.interpolant("wind_box_mean", "linear", [eff.time + float(box.time[0])], eff.speed)(
            ca.fmin(ca.fmax(t_box, float(box.time[0])), float(box.time[-1])))
        y = [v + field(t_box, -r[i] * ca.sin(psi[b]), H + r[i] * ca.cos(psi[b])) - mean
             for b in range(B) for i in range(n)]
    if shadow is not None:
        y = [y[b * n + i] * shadow.factor(-r[i] * ca.sin(psi[b]), H + r[i] * ca.cos(psi[b]))
             for b in range(B) for i in range(n)]
    outputs = [Signal(f"b{b}.s{i}", "m/s") for b in range(1, B + 1) for i in range(1, n + 1)]
    if box is not None:
        w = annulus_weights(blade) / B
        y.append(sum(w[i] * y[b * n + i] for b in range(B) for i in range(n)))
        outputs.append(Signal("rotor_effective", "m/s", "annulus-weighted mean of the section winds",
                              role="rotor_effective_wind"))
    return make_component("windfield", states=[], x=ca.SX(0, 1), ode=ca.SX(0, 1), inputs=inputs, u=u,
                          outputs=outputs, y=ca.vertcat(*y))


def build_model(turbine: Turbine, preset: str = "dq", *, sections: int | None = None, pitch_input: str = "angle",
                shear_exponent: float = 0.0, bem_options: BemOptions | None = None, polar: Polars | None = None,
                aero: str | None = None, surface: AeroSurface | None = None, prefix: str = "",
                dynamic_inflow: str | OyeInflow = "none", dynamic_stall: str | OyeStall = "none",
                wind_box: WindBox | None = None, tower_shadow: TowerShadow | None = None,
                pitch_limits: bool = True, gearbox: str = "flexible") -> TurbineModel:
    """Assemble the turbine.

    Parameters
    ----------
    preset : {"paper", "dq", "reduced"}
        A variable-speed turbine builds ``dq`` only (the module docstring).
    sections : int, optional
        Beam sections of blades and tower (default: the turbine file's, 3).
    pitch_input : {"angle", "voltage"}
        "angle": the servos run their own position loop on ``pitch_ref`` inputs; "voltage":
        the motor voltages are the inputs (the MPC's).
    shear_exponent : float (-)
        Power-law exponent of the wind shear (0: uniform inflow, the paper's case).
    aero : {"rootfinder", "algebraic", "surface", "none"}, optional
        The BEM inflow angles solved inside each block (no algebraic variables: trim,
        linearisation) or as algebraic variables of the DAE (fast simulation), see
        :func:`_aero_block`; or the coefficient surface of ``surface`` (the reduced preset's and
        only its); or "none": no aerodynamic loads on the sections (the structure in vacuum, the
        structural Campbell diagram's model; the wind input then acts on nothing). Default:
        "surface" for the reduced preset, "rootfinder" for the others.
    surface : AeroSurface, optional
        The rotor's coefficient surface with its load shapes, for ``aero="surface"``
        (:func:`wecs_ocp.linear.surface.cached_surface`).
    prefix : str
        Put before every component's name in the DAE (``"x_"``: ``x_hub.omega``); the solvers
        read tags, not names, so this changes nothing but labels (not for the reduced preset).
    dynamic_inflow : {"none", "oye"} or OyeInflow
        "none": the quasi-steady BEM (the paper's form); "oye": Øye's two filters on each section's
        induced velocities (:mod:`~wecs_ocp.model.aero.dynamic_inflow`), states ``inflow{b}.*``
        of family ``inflow``; an :class:`OyeInflow` sets its constant k.
    dynamic_stall : {"none", "oye"} or OyeStall
        "none": the static polar (the paper's form); "oye": Øye's separation-point model
        (:mod:`~wecs_ocp.model.aero.dynamic_stall`), states ``stall{b}.f{i}`` of family ``stall``;
        an :class:`OyeStall` sets its time constant A. Both are options of the section BEM, not of
        the reduced preset's surface. Keywords, like ``aero``, so that each CLI flag maps to one.
    wind_box : WindBox, optional
        Full-field wind, sampled by each blade section as it turns (:func:`_windfield`): the input
        ``wind`` is then the box's rotor-effective wind and the input ``time`` (s, role ``time``,
        which :func:`wecs_ocp.simulate.simulate` sets to the simulation time) the box's clock; the
        shear is the box's (``shear_exponent`` must be 0). Default: the hub-point wind.
    tower_shadow : TowerShadow, optional
        The tower's potential-flow disturbance on the section winds (AeroDyn's ``TwrPotent = 1``).
    pitch_limits : bool
        The pitch drives' saturations (the DC servo's voltage clip and current limiter, the
        kinematic actuators' pitch range and rate limit). False builds the drives' laws without
        them: the model of an optimiser, whose bounds keep the commands and states within the
        limits and whose dynamics must be smooth (a clip is a kink with a zero gradient beyond it).
    gearbox : {"flexible", "quasi-static"}
        The staged gearbox of the ``paper`` and ``dq`` presets. "flexible" (default, the paper's):
        every gear body and mesh of Fig. 24. "quasi-static": the gear bodies turn rigidly with the
        teeth ratio as one lumped inertia, the low-speed spring carries the series stiffness of
        the shafts and meshes (the first drivetrain torsion mode kept), and the meshes and the
        ring sit at their static deflection under the transmitted torque
        (:func:`~wecs_ocp.model.drivetrain.gearbox.rigid_gearbox`): the 0.8-3 kHz mesh modes are
        gone, and with them most of the abc model's integration steps. An approximation, with
        its error measured in docs/simulation.md.
    """
    if gearbox not in GEARBOX_FORMS:
        raise ParameterError(f"gearbox must be one of {', '.join(GEARBOX_FORMS)}, got '{gearbox}'")
    if gearbox != "flexible" and (preset == "reduced" or isinstance(turbine.drivetrain, RatioDrivetrainParams)):
        has = "the reduced preset has its equivalent shaft" if preset == "reduced" else \
            "this turbine has a ratio drivetrain, without gear meshes"
        raise ParameterError(f"gearbox '{gearbox}' is an option of the staged gearbox of the 'paper' and 'dq' "
                             f"presets; {has}: drop the option")
    if pitch_input not in ("angle", "voltage"):
        raise ParameterError(f"pitch_input must be 'angle' or 'voltage', got '{pitch_input}'")
    aero = aero or ("surface" if preset == "reduced" else "rootfinder")
    if aero not in AERO:
        raise ParameterError(f"aero must be one of {', '.join(AERO)}, got '{aero}'")
    if (aero == "surface") != (preset == "reduced"):
        raise ParameterError(f"aero '{aero}' does not fit the preset '{preset}': the reduced preset's rotor takes the "
                             "surface (aero='surface'), the section BEM ('rootfinder', 'algebraic') or no aerodynamics ('none') "
                             "the other presets'")
    check_buildable(turbine, preset, pitch_input)
    if sections is not None and sections < 1:
        raise ParameterError(f"sections must be a positive whole number, got {sections}")
    inflow, stall = inflow_options(dynamic_inflow), stall_options(dynamic_stall)
    if aero == "none" and (inflow or stall):
        raise ParameterError("dynamic inflow and dynamic stall are options of the section BEM, and aero 'none' has no "
                             "aerodynamics: drop the options, or use aero 'rootfinder' or 'algebraic'")
    if preset == "reduced" and (inflow or stall):
        raise ParameterError("dynamic inflow and dynamic stall are options of the section BEM; the reduced preset's "
                             "aerodynamic surface is quasi-steady: use preset 'dq' or 'paper', or drop the options")
    if not (np.isfinite(shear_exponent) and 0.0 <= shear_exponent < 1.0):
        raise ParameterError(f"shear exponent must be in [0, 1), got {shear_exponent}")
    if preset == "reduced" and (wind_box is not None or tower_shadow is not None):
        raise ParameterError("a wind box and the tower shadow are sampled by the blade sections; the reduced preset's "
                             "rotor takes one rotor-effective wind: use preset 'dq' or 'paper', or "
                             "WindBox.rotor_effective() as its wind")
    if wind_box is not None and shear_exponent:
        raise ParameterError(f"with a wind box the shear is the box's; got shear exponent {shear_exponent} as well: "
                             "drop it (--shear) or build the box with the shear")
    if preset == "reduced":
        if surface is None or not surface.load_shape:
            raise ParameterError("the reduced preset needs the aerodynamic surface with its load shapes: pass "
                                 "surface=wecs_ocp.linear.surface.cached_surface(turbine), or build it with "
                                 "wecs_ocp.linear.surface.reduced_model(turbine)")
        if shear_exponent:
            raise ParameterError(f"the reduced preset takes a rotor-effective wind: no shear, got exponent {shear_exponent}")
        return _reduced(turbine, surface, sections, pitch_input, pitch_limits)
    pre = PRESETS[preset] if gearbox == "flexible" else replace(PRESETS[preset], flexible_gearbox=False)
    if not pre.flexible_rotor:
        raise ParameterError(f"preset '{preset}': the section-by-section assembly needs the flexible blades; the modal "
                             "rotor is the reduced preset's")
    B = turbine.turbine.n_blades
    blade = refine_blade(turbine.blade, sections) if sections else turbine.blade
    n = blade.n_sections
    polar = polar if polar is not None else section_polars(blade)
    options = bem_options or BemOptions()
    rho = turbine.environment.air_density

    comps: list[Component] = []
    bonds: list[Bond] = []
    links: list[Link] = [Link("input:wind", "windfield.hub")]
    inputs = [Signal("wind", "m/s", "hub-height wind speed", role="wind")]
    if wind_box is not None:
        inputs = [Signal("wind", "m/s", "rotor-effective wind speed of the wind box", role="wind"),
                  Signal("time", "s", "simulation time, the wind box's clock", role="time")]
        links.append(Link("input:time", "windfield.time"))
    aero_parts = [_aero_block(f"aero{b}", blade, B, polar, options, rho, aero == "algebraic", b, inflow, stall,
                              loads=aero != "none") for b in range(1, B + 1)]
    blocks = [part[0] for part in aero_parts]
    comps.append(_windfield(turbine, blade, shear_exponent, wind_box, tower_shadow))
    for _, unsteady, unsteady_links in aero_parts:
        comps += unsteady
        links += unsteady_links

    # ---- rotor and tower ------------------------------------------------------------------
    structure = blade_structure(blade)
    g = turbine.environment.g if turbine.environment.gravity else 0.0
    comps += [blade_component(structure, f"blade{b}", blade=b, gravity=g) for b in range(1, B + 1)]
    comps.append(hub_component(turbine))
    comps.append(tower_component(_full_tower(turbine, blade, sections)))
    rotor_name, owner = "hub", "blade{b}.s{i}"
    for b in range(1, B + 1):
        bonds += [Bond(f"hub.b{b}_{k}_{e}", f"blade{b}.root_{k}_{e}") for k in ("flap", "edge")
                  for e in ("force", "moment")]
        links.append(Link("hub.omega", f"blade{b}.omega"))
        if g:
            links.append(Link(f"hub.psi{b}", f"blade{b}.psi"))
    bonds += [Bond(f"hub.tower_{d}_{k}", f"tower.top_{d}_{k}") for d in ("fa", "ss") for k in ("force", "moment")]

    # ---- aerodynamics ---------------------------------------------------------------------
    for b in range(1, B + 1):
        links.append(Link(f"{rotor_name}.psi{b}", f"windfield.psi{b}"))
        for i in range(1, n + 1):
            sec = owner.format(b=b, i=i)
            links += [Link(f"windfield.b{b}.s{i}", f"aero{b}.wind{i}"), Link(f"{sec}.v_axial", f"aero{b}.v_axial{i}"),
                      Link(f"{sec}.v_tangential", f"aero{b}.v_tangential{i}"), Link(f"{sec}.torsion", f"aero{b}.torsion{i}")]
            links += [Link(f"aero{b}.{k}{i}", f"{sec}.{k}") for k in ("f_axial", "f_tangential", "m_pitch")]

    # ---- pitch, drivetrain, generator --------------------------------------------------------
    for k in range(1, B + 1):
        parts = _pitch(turbine, k, pitch_input, pitch_limits)
        comps += parts.comps
        bonds += parts.bonds
        links += parts.links
        inputs += parts.inputs
        if structure.axes is not None:   # the principal axes turn with the pitch drive's angle
            links.append(Link(_role_output(parts.comps[0], "pitch"), f"blade{k}.pitch"))
    parts = _powertrain(turbine, pre)
    comps += parts.comps
    bonds += parts.bonds + [Bond(f"{rotor_name}.lss", "drivetrain.rotor")]
    links += parts.links
    inputs += parts.inputs

    dae = assemble(f"wecs_{preset}", comps, bonds, links, inputs, blocks,
                   meta={"preset": preset, "sections": n, "pitch_input": pitch_input, "aero": aero,
                         "pitch_limits": pitch_limits, "gearbox": gearbox, "dynamic_inflow": _option_name(inflow),
                         "dynamic_stall": _option_name(stall)}, prefix=prefix)
    return TurbineModel(turbine=turbine, preset=pre, dae=dae, blade=blade, pitch_input=pitch_input,
                        shear_exponent=shear_exponent, signals=output_roles(dae), aero=aero,
                        meta={"sections": sections, "prefix": prefix, "pitch_limits": pitch_limits, "gearbox": gearbox,
                              "bonds": [(b.a, b.b) for b in bonds],
                          "dynamic_inflow": dynamic_inflow, "dynamic_stall": dynamic_stall,
                              "wind_box": wind_box, "tower_shadow": tower_shadow,
                              "bond_signals": [_bond_signals(comps, b) for b in bonds],
                              "links": [(k.source, k.target) for k in links],
                              "components": [c.name for c in comps], "blocks": [b.name for b in blocks]})


#: The components of each subsystem kind (``turbine.drivetrain.kind`` and ``turbine.generator.kind``
#: go together: the staged drivetrain drives the induction machine's rotor, the ratio drivetrain
#: carries the generator inertia of the torque-commanded machine).
POWERTRAINS = {("staged", "induction"): "the staged gearbox, the induction generator and the grid",
               ("ratio", "variable-speed"): "the ratio drivetrain and the torque-commanded generator"}
PITCH_KINDS = ("dc-motor", "second-order", "ideal")
#: The pitch kinds whose drive is kinematic (no motor, pitch-angle references; the blade's torque does not move it).
KINEMATIC_PITCH_KINDS = ("second-order", "ideal")


def _full_tower(turbine: Turbine, blade: BladeParams, sections: int | None) -> TowerStructure:
    """The tower of the section-by-section presets with its top body.

    The body: the nacelle, its centre of mass ``cm_vertical`` above the top (its tilt inertia about
    the top, :attr:`Turbine.nacelle_roll_inertia` sideways), and the hub's mass at the apex,
    :attr:`Turbine.apex_height` h above the top, where the hub component puts the blade roots. The
    blades' mass and inertia reach the top through the hub, except sideways along their span: the
    blade beams move in flap and edge only, so a blade at azimuth psi follows the top's sideways
    motion along its span (v sin psi) rigidly, outside the hub's edgewise transformer (v cos psi).
    Its inertia, m_b sum(sin^2 psi_b) = B m_b / 2 for B >= 3 (independent of the azimuth; the azimuth
    mean for fewer blades), goes on the side-side top node at the apex. With P-delta the weight of
    everything above the top (the nacelle at cm_vertical, hub and blades at h) overturns it as it turns.
    """
    B, h, nac = turbine.turbine.n_blades, turbine.apex_height, turbine.nacelle
    hub, span, rotor = turbine.hub.mass, 0.5 * B * blade.total_mass, turbine.hub.mass + B * blade.total_mass
    nacelle_moment = nac.mass * (nac.cm_vertical or 0.0)
    return tower_structure(turbine.tower, nac.mass + hub, nac.tilt_inertia + hub * h**2, sections,
                           p_delta_g=p_delta_gravity(turbine), carried_mass=B * blade.total_mass,
                           top_mass_ss=nac.mass + hub + span, top_inertia_ss=turbine.nacelle_roll_inertia + (hub + span) * h**2,
                           top_static_moment=nacelle_moment + hub * h, top_static_moment_ss=nacelle_moment + (hub + span) * h,
                           weight_static_moment=nacelle_moment + rotor * h)


def check_buildable(turbine: Turbine, preset: str, pitch_input: str = "angle") -> None:
    """Refuse a preset the turbine's subsystem kinds cannot build.

    Raises
    ------
    ParameterError
        An unknown preset; a drivetrain and generator pair or a pitch kind without components
        (:data:`POWERTRAINS`, :data:`PITCH_KINDS`); a variable-speed generator in the ``paper``
        preset (it has no abc frame); motor voltages as the pitch inputs of a kinematic actuator
        (second-order or ideal).
    """
    if preset not in PRESETS:
        raise ParameterError(f"unknown preset '{preset}'; expected one of {', '.join(PRESETS)}")
    pair = (turbine.drivetrain.kind, turbine.generator.kind)
    if pair not in POWERTRAINS:
        known = "; ".join(f"{d} with {g}" for d, g in POWERTRAINS)
        raise ParameterError(f"{turbine.name}: no components for a '{pair[0]}' drivetrain with a '{pair[1]}' generator; "
                             f"the model builds {known}")
    if turbine.pitch.kind not in PITCH_KINDS:
        raise ParameterError(f"{turbine.name}: no component for the pitch kind '{turbine.pitch.kind}'; expected one of "
                             f"{', '.join(PITCH_KINDS)}")
    if turbine.generator.kind == "variable-speed" and preset == "paper":
        raise ParameterError(f"{turbine.name}: preset 'paper' does not fit a variable-speed generator, which has no "
                             "stator circuit, so no abc frame; use preset 'dq' (the full flexible model with the "
                             "torque-commanded generator) or 'reduced'")
    if turbine.pitch.kind in KINEMATIC_PITCH_KINDS and pitch_input != "angle":
        raise ParameterError(f"{turbine.name}: the {turbine.pitch.kind} pitch actuator takes pitch angles, not motor "
                             f"voltages; got pitch_input '{pitch_input}', use 'angle'")


def preset_description(turbine: Turbine, preset: str) -> str:
    """What a preset means for this turbine: its description, or for a variable-speed turbine's
    ``dq`` and ``reduced`` the components that stand in for the generator and grid."""
    if preset == "dq" and turbine.generator.kind == "variable-speed":
        return ("flexible blades and tower, ratio drivetrain, torque-commanded generator (no electrical frame: "
                f"'dq' is the full flexible model), {turbine.pitch.kind} pitch actuators")
    if preset == "reduced" and turbine.generator.kind == "variable-speed":
        return ("modal rotor (rotation, first edge and flap modes) + aerodynamic surface, first tower fore-aft mode, "
                f"ratio drivetrain, torque-commanded generator, collective {turbine.pitch.kind} pitch actuator")
    return PRESETS[preset].description


@dataclass
class _Parts:
    """Components, bonds, links and external inputs of one subsystem, to add to the assembly."""

    comps: list[Component] = field(default_factory=list)
    bonds: list[Bond] = field(default_factory=list)
    links: list[Link] = field(default_factory=list)
    inputs: list[Signal] = field(default_factory=list)


def _pitch(turbine: Turbine, k: int, pitch_input: str, limits: bool) -> _Parts:
    """Blade k's pitch drive bonded to its root and linked to its aerodynamics, with its command input.

    The DC servo of a blade rigid in torsion carries the blade's pitch inertia (the blade is then
    massless in pitch); the second-order and ideal actuators are kinematic, so no inertia enters them.
    """
    name, out = f"pitch{k}", _Parts()
    out.bonds.append(Bond(f"{name}.blade", f"blade{k}.root_tors"))
    out.links.append(Link(f"{name}.pitch", f"aero{k}.pitch"))
    p = turbine.pitch
    ref = Signal(f"pitch_ref{k}", "rad", "pitch reference", role="pitch_ref", blade=k)
    if isinstance(p, SecondOrderPitchParams | IdealPitchParams):
        out.comps.append(_kinematic_actuator(p, name, k, limits))
        out.links.append(Link(f"input:pitch_ref{k}", f"{name}.pitch_ref"))
        out.inputs.append(ref)
        return out
    if turbine.blade.rigid_torsion:
        turbine = with_changes(turbine, pitch={"blade_pitch_inertia": p.blade_pitch_inertia
                                               + float(np.sum(turbine.blade.torsional_inertia))})
    out.comps.append(pitch_servo(turbine, name=name, blade=k, limits=limits))
    if pitch_input == "angle":
        ctrl = f"{name}_control"
        out.comps.append(pitch_controller(turbine, name=ctrl, blade=k))
        out.links += [Link(f"input:pitch_ref{k}", f"{ctrl}.pitch_ref"), Link(f"{name}.pitch", f"{ctrl}.pitch"),
                      Link(f"{name}.rate", f"{ctrl}.pitch_rate"), Link(f"{ctrl}.voltage", f"{name}.voltage")]
        out.inputs.append(replace(ref, description="pitch reference of the servo's inner loop"))
    else:
        out.links.append(Link(f"input:pitch_voltage{k}", f"{name}.voltage"))
        out.inputs.append(Signal(f"pitch_voltage{k}", "V", "pitch motor voltage command", role="pitch_voltage", blade=k))
    return out


def _role_output(comp: Component, role: str) -> str:
    """The full name of the output of ``comp`` that carries ``role``."""
    names = [comp.full(s.name) for s in comp.outputs if s.role == role]
    if len(names) != 1:
        raise ModelError(f"{comp.name}: expected one output of role '{role}', found {len(names)} ({', '.join(names)})")
    return names[0]


def _powertrain(turbine: Turbine, pre: Preset) -> _Parts:
    """The drivetrain (its ``rotor`` port left for the hub) and the generator, with the grid where
    the generator has one: the induction machine on the grid in the preset's frame, or the
    torque-commanded machine with its command ``generator_torque_ref`` (N m) an external input."""
    out = _Parts(bonds=[Bond("drivetrain.generator", "generator.shaft")])
    d, g = turbine.drivetrain, turbine.generator
    if isinstance(d, RatioDrivetrainParams) and isinstance(g, VariableSpeedGeneratorParams):   # check_buildable pairs them
        out.comps += [ratio_drivetrain(ratio=d.ratio, efficiency=d.efficiency, stiffness=d.torsional_stiffness,
                                       damping=d.torsional_damping, generator_inertia=d.generator_inertia),
                      variable_speed_generator(time_constant=g.converter_time_constant, max_torque=g.max_torque,
                                               efficiency=g.efficiency, max_rate=g.max_torque_rate)]
        out.links.append(Link("input:generator_torque_ref", "generator.torque_ref"))
        out.inputs.append(Signal("generator_torque_ref", "N*m", "generator torque command", role="generator_torque_ref"))
        return out
    out.comps += [drivetrain(turbine) if pre.flexible_gearbox else rigid_gearbox(turbine),
                  induction_generator(turbine, pre.frame), grid(turbine, pre.frame)]
    out.bonds += [Bond(f"generator.{k}", f"grid.{k}") for k in (("a", "b", "c") if pre.frame == "abc" else ("d", "q"))]
    out.links.append(Link("input:grid_voltage", "grid.voltage_pu"))
    out.inputs.append(Signal("grid_voltage", "-", "grid source voltage, per unit of the rated voltage", role="grid_voltage"))
    return out


#: Output roles of ``TurbineModel.signals`` carried by one output each (where the model has them).
SCALAR_OUTPUT_ROLES = ("rotor_speed", "generator_speed", "lss_torque", "hss_torque", "electrical_power",
                       "gearbox_vibration", "tower_top_fa", "tower_top_acc", "tower_base_moment", "slip", "stator_current",
                       "electromagnetic_torque", "tower_top_ss")
#: Output roles of the pitch servos, keyed ``{role}{k}`` (k the blade, 1 for a collective servo).
SERVO_OUTPUT_ROLES = ("pitch", "pitch_current", "pitch_rate")
#: Output roles of blade k, keyed ``blade{k}_{role}``.
BLADE_OUTPUT_ROLES = ("tip_flap", "tip_edge", "root_flap_moment", "root_edge_moment")


def output_roles(dae: Dae) -> dict[str, str]:
    """Role -> DAE output name, from the outputs' tags (the ``signals`` of :class:`TurbineModel`).

    Raises
    ------
    ModelError
        Two outputs carry one role (of the same blade).
    """
    out: dict[str, str] = {}
    for role in SCALAR_OUTPUT_ROLES:
        if dae.find("y", role=role):
            out[role] = dae.role_name("y", role)
        if role == "rotor_speed" and dae.find("y", role="azimuth", blade=1):
            out["azimuth"] = dae.role_name("y", "azimuth", blade=1)
    for role in SERVO_OUTPUT_ROLES:
        for k in sorted({dae.outputs[i].blade for i in dae.find("y", role=role)}):
            out[f"{role}{max(k, 1)}"] = dae.role_name("y", role, blade=k)
    for b in sorted({dae.outputs[i].blade for r in BLADE_OUTPUT_ROLES for i in dae.find("y", role=r)}):
        for role in BLADE_OUTPUT_ROLES:
            out[f"blade{b}_{role}"] = dae.role_name("y", role, blade=b)
    return out


def _reduced(turbine: Turbine, surface: AeroSurface, sections: int | None, pitch_input: str,
             pitch_limits: bool) -> TurbineModel:
    """The reduced preset (module docstring): one collective rotor on the rotor-effective wind.

    Components: ``rotor`` (:func:`~.structure.modal_rotor.modal_rotor_component` with the surface's
    load shapes), ``tower`` (the first fore-aft mode, less the mass the rotor's flap mode carries),
    ``pitch`` (the collective drive: :func:`_reduced_pitch`), ``drivetrain`` and ``generator``
    (:func:`_reduced_powertrain`) and the block ``aero`` (:func:`~.aero.surface.surface_block`).
    ``sections`` refines the tower's beam only.
    """
    B = turbine.turbine.n_blades
    blade = turbine.blade
    nac, h, rotor = turbine.nacelle, turbine.apex_height, turbine.hub.mass + B * blade.total_mass
    # the tower top as the full model's (:func:`_full_tower`): the nacelle's centre of mass above it, the rotor at the apex
    comps = [modal_rotor_component(turbine, surface.load_shape["edge"], surface.load_shape["flap"]),
             modal_tower_component(turbine, nac.mass + rotor, nac.tilt_inertia + rotor * h**2, sections,
                                   carried_mass=flap_carried_mass(turbine),
                                   top_static_moment=nac.mass * (nac.cm_vertical or 0.0) + rotor * h, lever=h)]
    bonds = [Bond("rotor.lss", "drivetrain.rotor"), Bond("rotor.tower_fa_force", "tower.top_fa_force"),
             Bond("pitch.blade", "rotor.tors")]
    links = [Link("input:wind", "aero.wind"), Link("rotor.aero.v_axial", "aero.v_axial"),
             Link("rotor.aero.omega", "aero.omega"), Link("pitch.pitch", "aero.pitch")]
    links += [Link(f"aero.{k}", f"rotor.aero.{k}") for k in ("torque", "thrust", "pitch_moment")]
    inputs = [Signal("wind", "m/s", "rotor-effective wind speed", role="wind")]
    drive, powertrain = _reduced_pitch(turbine, pitch_input, pitch_limits), _reduced_powertrain(turbine)
    comps += drive.comps[:1] + powertrain.comps + drive.comps[1:]   # the servo's position loop last (the state order)
    for parts in (drive, powertrain):
        bonds += parts.bonds
        links += parts.links
        inputs += parts.inputs
    blocks = [surface_block(surface, B, "aero")]
    edge = comps[0].meta["edge"]
    edge_ratio = edge.coupling / edge.modal_mass   # the edge mode's absolute velocity per rotor speed, at rest on the rotor
    dae = assemble("wecs_reduced", comps, bonds, links, inputs, blocks,
                   meta={"preset": "reduced", "sections": sections, "pitch_input": pitch_input, "aero": "surface",
                         "pitch_limits": pitch_limits})
    signals = {**output_roles(dae), "azimuth": "rotor.psi1",
               "aero_torque": "aero.torque", "aero_power": "aero.power", "thrust": "aero.thrust", "tsr": "aero.tsr",
               "aero_pitch_moment": "aero.pitch_moment", "aero_speed": "rotor.aero.omega",
               "aero_axial_velocity": "rotor.aero.v_axial", "edge_rate": "rotor.edge.rate", "flap_rate": "rotor.flap.rate"}
    return TurbineModel(turbine=turbine, preset=PRESETS["reduced"], dae=dae, blade=blade, pitch_input=pitch_input,
                        shear_exponent=0.0, signals=signals, aero="surface",
                        meta={"sections": sections, "surface": surface, "pitch_limits": pitch_limits,
                              "rigid_rotation": {"rotor.edge.w": edge_ratio},
                              "bonds": [(b.a, b.b) for b in bonds],
                              "bond_signals": [_bond_signals(comps, b) for b in bonds],
                              "links": [(k.source, k.target) for k in links],
                              "components": [c.name for c in comps], "blocks": [b.name for b in blocks]})


def _reduced_pitch(turbine: Turbine, pitch_input: str, limits: bool) -> _Parts:
    """The reduced preset's collective pitch drive ``pitch`` with its command input: the DC servo
    carrying the blades' torsional inertia on its axis (with its position loop ``pitch_control`` on
    angle inputs), or the kinematic second-order or ideal actuator."""
    p = turbine.pitch
    ref = Signal("pitch_ref", "rad", "collective pitch reference", role="pitch_ref")
    if isinstance(p, SecondOrderPitchParams | IdealPitchParams):
        return _Parts(comps=[_kinematic_actuator(p, "pitch", 0, limits)], links=[Link("input:pitch_ref", "pitch.pitch_ref")],
                      inputs=[ref])
    B = turbine.turbine.n_blades
    rigid = with_changes(turbine, pitch={"blade_pitch_inertia": p.blade_pitch_inertia
                                         + float(np.sum(turbine.blade.torsional_inertia))})
    out = _Parts(comps=[_servo_tags(pitch_servo(rigid, blades=B, name="pitch", limits=limits))])
    if pitch_input == "angle":
        out.comps.append(pitch_controller(rigid, name="pitch_control"))
        out.links += [Link("input:pitch_ref", "pitch_control.pitch_ref"), Link("pitch.pitch", "pitch_control.pitch"),
                      Link("pitch.rate", "pitch_control.pitch_rate"), Link("pitch_control.voltage", "pitch.voltage")]
        out.inputs.append(replace(ref, description="pitch reference of the servo's inner loop"))
    else:
        out.links.append(Link("input:pitch_voltage", "pitch.voltage"))
        out.inputs.append(Signal("pitch_voltage", "V", "pitch motor voltage command", role="pitch_voltage"))
    return out


def _kinematic_actuator(p: SecondOrderPitchParams | IdealPitchParams, name: str, blade: int, limits: bool) -> Component:
    """The kinematic pitch actuator of the file's kind (blade k's, or 0: the collective one)."""
    if isinstance(p, IdealPitchParams):
        return ideal_pitch_actuator(pitch_min=p.pitch_min, pitch_max=p.pitch_max, name=name, blade=blade, limits=limits)
    return second_order_pitch_actuator(frequency=p.natural_frequency, damping=p.damping_ratio, pitch_min=p.pitch_min,
                                       pitch_max=p.pitch_max, rate_limit=p.pitch_rate_limit, name=name, blade=blade,
                                       limits=limits)


def _reduced_powertrain(turbine: Turbine) -> _Parts:
    """The reduced preset's drivetrain and generator (their ``drivetrain.rotor`` port left for the
    modal rotor): the equivalent shaft and the dq induction machine without stator transients on
    the stiff grid, the gear bodies' inertia on its rotor; or the ratio drivetrain and the
    torque-commanded generator of the full model (:func:`_powertrain`), which are already a
    single spring and a lag."""
    if turbine.generator.kind == "variable-speed":
        parts = _powertrain(turbine, PRESETS["dq"])
        parts.comps = [_state_roles(c, {"theta_lss": "shaft_twist", "torque": "electromagnetic_torque"}) for c in parts.comps]
        return parts
    heavy = with_changes(turbine, generator={"inertia": turbine.generator.inertia + lumped_inertia(turbine)})
    return _Parts(comps=[equivalent_shaft(turbine), induction_generator(heavy, "dq", stator_transients=False)],
                  bonds=[Bond("drivetrain.generator", "generator.shaft")],
                  links=[Link("input:grid_voltage", "generator.voltage_pu")],
                  inputs=[Signal("grid_voltage", "-", "grid source voltage, per unit of the rated voltage",
                                 role="grid_voltage")])


def _servo_tags(servo: Component) -> Component:
    """The collective servo with its states' roles (current, rate, pitch) and family."""
    roles = {"current": "pitch_current", "pitch_rate": "pitch_rate", "pitch": "pitch"}
    return replace(servo, states=tuple(replace(s, role=roles[s.name], family="pitch") for s in servo.states))


def _state_roles(comp: Component, roles: dict[str, str]) -> Component:
    """``comp`` with the roles ``roles`` (state name -> role) on the states that have none: the
    reduced preset's states all carry one (the MPC's control model addresses its states by role)."""
    return replace(comp, states=tuple(replace(s, role=roles[s.name]) if s.name in roles and not s.role else s
                                      for s in comp.states))


def _bond_signals(comps: list[Component], bond: Bond) -> str:
    """'effort / flow' of a bond, named by the first port's signals, with units."""
    name, port = bond.a.split(".", 1)
    comp = next(c for c in comps if c.name == name)
    p = comp.port(port)
    units = {s.name: s.unit for s in (*comp.inputs, *comp.outputs)}
    return f"{p.effort} [{units[p.effort]}] / {p.flow} [{units[p.flow]}]"


def with_options(model: TurbineModel, **changes: object) -> TurbineModel:
    """The same turbine on other options (``preset``, ``aero``, ``pitch_input``, ...)."""
    kw: dict[str, object] = {"preset": model.preset.name, "sections": model.meta.get("sections"),
                             "prefix": model.meta.get("prefix", ""),
                             "pitch_input": model.pitch_input, "shear_exponent": model.shear_exponent, "aero": model.aero,
                             "surface": model.meta.get("surface"),
                             "dynamic_inflow": model.meta.get("dynamic_inflow", "none"),
                             "dynamic_stall": model.meta.get("dynamic_stall", "none"),
                             "wind_box": model.meta.get("wind_box"), "tower_shadow": model.meta.get("tower_shadow"),
                             "pitch_limits": model.meta.get("pitch_limits", True),
                             "gearbox": model.meta.get("gearbox", "flexible")}
    if changes.get("preset", model.preset.name) != model.preset.name and "aero" not in changes:
        kw["aero"] = None   # the new preset's default form
    kw.update(changes)
    preset = str(kw.pop("preset"))
    return build_model(model.turbine, preset, **kw)  # type: ignore[arg-type]


__all__ = ["AERO", "BEM_FORMS", "GEARBOX_FORMS", "PRESETS", "Preset", "TurbineModel", "build_model", "with_options"]
