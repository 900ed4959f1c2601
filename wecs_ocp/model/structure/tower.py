"""The flexible tower: fore-aft and side-side Rayleigh beams with the tower-top body (paper §2.2.3).

Paper eqs. 18-19, with the tower clamped at the base (Sf = 0) and the tower-top body (nacelle,
hub and whatever of the rotor is not modelled as flexible) as a rigid mass and rotary inertia at
the top node: its inertia about the lateral axis through the tower top (tilt) in fore-aft, about
the downwind axis (roll) in side-side, equal unless given apart. The body's centre of mass sits
at the top node: the static moment of a centre of mass above the top (coupling the top's
translation and rotation) is not modelled. The paper models fore-aft bending only; side-side
bending, needed by the Campbell analysis, uses the sections' side-side stiffness EI_ss (for the
paper's tubular, axisymmetric sections equal to the fore-aft EI_fa = E I).

A schema-1 (material-form) tower has the section damping R = mu K of its file. A schema-2
(stiffness-form) tower has modal damping ratios; each direction gets the stiffness-proportional
mu = 2 zeta_1 / omega_1 that gives its first mode, with the top body, the file's ratio zeta_1
(for R = mu K, zeta = mu omega / 2; modes >= 2 then have zeta_1 omega_k / omega_1).

The weight of the rotor, hub and nacelle and the tower's own weight act along the upright tower:
without a tower axial degree of freedom they bend it only through P-delta (option
``p_delta_g``): element e carries the compression N_e = g (sum of the masses above it + the
carried rotor), whose geometric stiffness -N_e K_g (the consistent string matrix of
:func:`~wecs_ocp.model.structure.beam.element_geometric_stiffness`) softens both directions
(Timoshenko & Gere, *Theory of Elastic Stability*, 2nd ed., §2.1 and §2.9: a compressed column's
bending stiffness; the first-mode frequency drop is the Rayleigh quotient of the geometric term,
see docs/structure.md). The damping mu stays that of the unloaded tower.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from ...parameters import TowerParams, Turbine
from ...turbine_file.params import with_material_tower_stiffness
from ...turbine_file.stations import segment_rotary_inertia
from ..component import Component, Port, Signal, make_component
from ..modes import ModalResult
from .beam import BeamMesh, beam_mesh, classical_matrices, refine, weight_tension, with_tip_body_offset
from .blade import _collect, _ro, stiffness_proportional_mu
from .planar import beam_expressions


def refine_tower(tower: TowerParams, sections: int) -> TowerParams:
    """The tower on ``sections`` equal sections (mass and rotary inertia totals preserved,
    EI combined as compliances, damping length-averaged).

    In the stiffness form a section's rotary inertia is its cross-section part, spread by length,
    plus its own m h^2 / 12 as a uniform rigid segment of the new length h.
    """
    if sections == tower.n_sections:
        return tower
    edges = np.concatenate([[0.0], np.cumsum(tower.length)])
    if tower.form == "stiffness":
        own = segment_rotary_inertia(tower.mass, tower.length)
        new_edges, v = refine(edges, sections, totals={"mass": tower.mass, "cross": tower.rotary_inertia - own},
                              stiffness={"EI_fa": tower.EI_fa, "EI_ss": tower.EI_ss})
        h = np.diff(new_edges)
        return replace(tower, length=_ro(h), mass=_ro(v["mass"]),
                       rotary_inertia=_ro(v["cross"] + segment_rotary_inertia(v["mass"], h)),
                       EI_fa=_ro(v["EI_fa"]), EI_ss=_ro(v["EI_ss"]))
    new_edges, v = refine(edges, sections, totals={"mass": tower.mass, "rotary_inertia": tower.rotary_inertia},
                          stiffness={"I": tower.I}, average={"damping": tower.damping})
    return with_material_tower_stiffness(replace(tower, length=_ro(np.diff(new_edges)), mass=_ro(v["mass"]),
                                                 rotary_inertia=_ro(v["rotary_inertia"]), I=_ro(v["I"]),
                                                 damping=_ro(v["damping"])))


@dataclass(frozen=True)
class TowerStructure:
    """The tower meshes, fore-aft and side-side, with the top body on each (``top_inertia`` its
    fore-aft (tilt), ``top_inertia_ss`` its side-side (roll) rotary inertia about the tower top;
    ``top_mass_ss`` the mass the top carries sideways)."""

    params: TowerParams
    fa: BeamMesh
    ss: BeamMesh
    top_mass: float
    top_inertia: float
    top_inertia_ss: float
    top_mass_ss: float

    @property
    def mesh(self) -> BeamMesh:
        """The fore-aft mesh."""
        return self.fa

    @property
    def n(self) -> int:
        return self.fa.n


def tower_structure(tower: TowerParams, top_mass: float, top_inertia: float, sections: int | None = None, *,
                    p_delta_g: float = 0.0, carried_mass: float = 0.0, top_inertia_ss: float | None = None,
                    top_mass_ss: float | None = None, top_static_moment: float = 0.0,
                    top_static_moment_ss: float | None = None, weight_static_moment: float = 0.0) -> TowerStructure:
    """Mesh of the tower on ``sections`` sections carrying a top body of ``top_mass`` (kg)
    and ``top_inertia`` (kg m^2, about the tower top) at its top node.

    ``p_delta_g`` (m/s^2): gravity of the P-delta stiffness (module docstring), 0 for none;
    ``carried_mass`` (kg): mass whose weight bears on the top besides the top body (the blades,
    when they are components of their own); ``top_inertia_ss`` (kg m^2): the body's side-side
    (roll) inertia about the tower top where it differs from the fore-aft (tilt) ``top_inertia``;
    ``top_mass_ss`` (kg): the mass the top node carries sideways where it differs from
    ``top_mass`` (the part of ``carried_mass`` that moves with the top sideways but not through a
    component's port, see :func:`wecs_ocp.model.turbine.build_model`); the weight is the same.
    ``top_static_moment`` (kg m): m h of the top body's centre of mass h above the top
    (``top_static_moment_ss`` sideways where it differs), coupling the top node's deflection and
    rotation (:class:`~.beam.BeamMesh`); ``weight_static_moment`` (kg m): sum m h of everything whose
    weight stands above the top (the body and the carried rotor), which with ``p_delta_g`` overturns
    the top as it turns, the stiffness -p_delta_g sum m h on its rotation.
    """
    t = refine_tower(tower, sections) if sections else tower
    inertia_ss = top_inertia if top_inertia_ss is None else top_inertia_ss
    mass_ss = top_mass if top_mass_ss is None else top_mass_ss
    static_ss = top_static_moment if top_static_moment_ss is None else top_static_moment_ss
    meshes = []
    for EI, zeta, what, inertia, tip, static in (
            (t.EI_fa, t.damping_ratio_fa, "fore-aft", top_inertia, top_mass, top_static_moment),
            (t.EI_ss, t.damping_ratio_ss, "side-side", inertia_ss, mass_ss, static_ss)):
        if t.form == "material":
            mu = t.damping
        else:   # the modal damping ratios of the tower without its weight (as the P-delta is left out here)
            undamped = beam_mesh(t.length, EI, t.mass, t.rotary_inertia, np.zeros(t.n_sections), tip_mass=tip,
                                 tip_inertia=inertia)
            undamped = with_tip_body_offset(undamped, static) if static else undamped
            mu = np.full(t.n_sections, stiffness_proportional_mu(*classical_matrices(undamped)[:2], zeta, f"tower {what}"))
        mesh = beam_mesh(t.length, EI, t.mass, t.rotary_inertia, mu, tip_mass=tip, tip_inertia=inertia)
        if static or (p_delta_g and weight_static_moment):
            mesh = with_tip_body_offset(mesh, static, -p_delta_g * weight_static_moment)
        weight = weight_tension(mesh, p_delta_g, carried_mass - (tip - top_mass))
        meshes.append(replace(mesh, tension=weight) if p_delta_g else mesh)
    return TowerStructure(params=t, fa=meshes[0], ss=meshes[1], top_mass=top_mass, top_inertia=top_inertia,
                          top_inertia_ss=inertia_ss, top_mass_ss=mass_ss)


def tower_component(structure: TowerStructure, name: str = "tower") -> Component:
    """The tower as a component.

    States, for each direction ``fa`` (fore-aft, positive downwind) and ``ss`` (side-side):
    ``{dir}.v{i}``, ``{dir}.w{i}`` (m/s, rad/s) of node i (section centres, the last node is the
    top), ``{dir}.d{i}``, ``{dir}.phi{i}`` (m, rad) deformation of element i.

    Ports
    -----
    top_fa_force, top_fa_moment, top_ss_force, top_ss_moment : effort in (``top_fa.force`` N,
        ``top_fa.moment`` N m ON the tower top, ...), flow out (``top_fa.v`` m/s, ``top_fa.w``
        rad/s, ...).

    Outputs also ``top_fa.deflection``, ``top_ss.deflection`` (m), ``top_fa.acceleration`` and
    ``top_ss.acceleration`` (m/s^2), and the base reactions ``base_fa.force``,
    ``base_fa.moment``, ``base_ss.force``, ``base_ss.moment`` (N, N m, ON the tower from the
    foundation).
    """
    n = structure.n
    sx = ca.SX.sym
    states, xs, odes, inputs, us, outputs, ys = [], [], [], [], [], [], []
    energy, diss = ca.SX(0.0), ca.SX(0.0)
    for d in ("fa", "ss"):
        V, D = sx(f"V{d}", 2 * n), sx(f"D{d}", 2 * n)
        F, Mo = sx(f"F{d}"), sx(f"M{d}")
        loads = ca.vertcat(ca.SX.zeros(2 * n - 2), F, Mo)
        b = beam_expressions(getattr(structure, d), V, D, ca.SX.zeros(2), loads)
        fam = f"tower_{d}"
        states += [s for i in range(1, n + 1) for s in (Signal(f"{d}.v{i}", "m/s", family=fam),
                                                        Signal(f"{d}.w{i}", "rad/s", family=fam))]
        states += [s for i in range(1, n + 1) for s in (Signal(f"{d}.d{i}", "m", family=fam),
                                                        Signal(f"{d}.phi{i}", "rad", family=fam))]
        xs += [V, D]
        odes.append(b.ode)
        inputs += [Signal(f"top_{d}.force", "N"), Signal(f"top_{d}.moment", "N*m")]
        us += [F, Mo]
        outputs += [Signal(f"top_{d}.v", "m/s", role="tower_top_fa_velocity" if d == "fa" else ""),
                    Signal(f"top_{d}.w", "rad/s"),
                    Signal(f"top_{d}.deflection", "m", role=f"tower_top_{d}"), Signal(f"top_{d}.rotation", "rad"),
                    Signal(f"top_{d}.acceleration", "m/s^2", role="tower_top_acc" if d == "fa" else ""),
                    Signal(f"base_{d}.force", "N"),
                    Signal(f"base_{d}.moment", "N*m", role="tower_base_moment" if d == "fa" else "")]
        ys += [V[-2], V[-1], b.q_rel[-2], b.q_rel[-1], b.node_acceleration[-2], b.root_effort[0], b.root_effort[1]]
        energy = energy + b.energy
        diss = diss + b.dissipation
    # order states as the signals: fa velocities, fa deformations, ss velocities, ss deformations
    ports = [Port(f"top_{d}_{k}", f"top_{d}.{k}", f"top_{d}.{f}", "effort")
             for d in ("fa", "ss") for k, f in (("force", "v"), ("moment", "w"))]
    return make_component(name, states=states, x=ca.vertcat(*xs), ode=ca.vertcat(*odes), inputs=inputs,
                          u=ca.vertcat(*us), outputs=outputs, y=ca.vertcat(*ys), ports=ports, energy=energy,
                          dissipation=diss, meta={"sections": n, "height": float(structure.fa.x[-1])})


def p_delta_gravity(turbine: Turbine) -> float:
    """The gravity (m/s^2) of the tower's P-delta stiffness: g with gravity and P-delta on, else 0."""
    env = turbine.environment
    return env.g if env.gravity and env.p_delta else 0.0


def tower_modes(turbine: Turbine, sections: int | None = None, top_mass: float | None = None,
                top_inertia: float | None = None, top_inertia_ss: float | None = None) -> ModalResult:
    """Clamped-base modes of the tower with a rigid top body (default: the rotor-nacelle assembly
    as one rigid body, :attr:`Turbine.tower_top_mass`, its tilt inertia
    :attr:`Turbine.tower_top_inertia` and roll inertia :attr:`Turbine.tower_top_roll_inertia`;
    given ``top_inertia`` without ``top_inertia_ss``, that inertia in both directions), with the
    P-delta stiffness of its weight where the turbine's environment asks for it.

    Fore-aft and side-side are uncoupled (equal for axisymmetric sections, EI_fa = EI_ss, and a
    top body of equal tilt and roll inertia).
    """
    if top_inertia is None:
        top_inertia = turbine.tower_top_inertia
        top_inertia_ss = turbine.tower_top_roll_inertia if top_inertia_ss is None else top_inertia_ss
    s = tower_structure(turbine.tower, turbine.tower_top_mass if top_mass is None else top_mass, top_inertia, sections,
                        p_delta_g=p_delta_gravity(turbine), top_inertia_ss=top_inertia_ss)
    return _collect("tower", [("fore-aft", classical_matrices(s.fa), s.fa.x), ("side-side", classical_matrices(s.ss), s.ss.x)],
                    s.params.n_sections, 0.0)
