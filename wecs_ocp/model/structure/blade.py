"""The flexible blade: flapwise and edgewise Rayleigh beams and a torsion rod (paper §2.2.1).

Paper eqs. 12-17 with the table's "Ix" (the smaller second moment) driving flapwise
bending and "Iy" edgewise bending, as in every blade. Section loads act at the section centres
(the paper's 1-junctions at the CG, Fig. 13).

Principal axes (``BladeParams.principal_axes``). The states are the deflections out of the rotor
plane (``flap``, o, downwind) and in it (``edge``, i, in the direction of rotation). EI_flap and
EI_edge are principal values about axes that a real blade turns with its local angle
theta = pitch + principal twist (+ elastic twist where the blade has torsion), all towards feather:
the flapwise axis is e_flap = cos(theta) e_o + sin(theta) e_i (at theta = 90 deg, feathered,
flapwise bending is in the rotor plane). With ``"rotating"`` (the default) each element's bending
stiffness is the tensor

    k(theta) = R diag(EI_flap, EI_edge) R^T:  k_oo = EI_f c^2 + EI_e s^2,  k_ii = EI_f s^2 + EI_e c^2,
                                                k_oi = (EI_f - EI_e) s c,

(c, s = cos, sin theta; for EI_e > EI_f, k_oi < 0 at positive theta: in this frame the formula
k_oi = (EI_e - EI_f) s c of a frame whose in-plane axis points against the rotation changes sign),
times the element's Hermite matrix (a Kronecker structure, :func:`~.planar.coupled_bending`), and
its damping R diag(mu_f EI_f, mu_e EI_e) R^T (R = mu K per family). The element's theta is the
pitch input plus the length-weighted mean of its half-sections' principal twist and elastic twist.
The principal twist is the structural twist of a schema-2 file (ElastoDyn's StrcTwst); a schema-1
file has none, so there the principal axes follow the chord (its aerodynamic twist), an
assumption. The strain energy V = 1/2 sum_e d_e^T (k(theta_e) (x) k_1) d_e depends on theta, so the
bending does work on the pitch: its generalised moment -dV/dtheta_e, per length
(EI_e - EI_f) [(v''^2 - w''^2) s c + v'' w'' cos 2 theta] with w, v the out-of-plane and in-plane
deflections (the bending-torsion term of the nonlinear torsion equation of Hodges & Dowell 1974,
NASA TN D-7818), acts on the torsion of the element's two half-sections (on the root's pitch
port when the blade is rigid in torsion), which closes the power balance (the pitch input
integrates the root's pitch rate: ``integrated``).
Centrifugal stiffening (isotropic), spin softening (in-plane translations) and the lumped rotary
inertias stay per plane: rotating the rotary inertias as well moves the first three frequencies of
the khaouch2016_consistent blade by less than 1e-4 at 20 deg pitch (the NREL 5 MW's are the
isotropic m h^2 / 12 of its segments, unchanged). With ``"rotor-plane"`` (the paper's file) the
axes stay in the rotor plane: flap and edge uncoupled, as paper eqs. 12-17. Bending and torsion
are otherwise uncoupled (no section offsets in the inertia).

The beams read the section stiffnesses EI_flap, EI_edge, GJ and rotary inertias of
:class:`~wecs_ocp.parameters.BladeParams`. A schema-1 (material-form) blade has EI = E I and its
polar mass moment Jt split by the perpendicular-axis theorem into the two bending rotary inertias
in the ratio of the second moments, and the section damping R = mu K of its file. A schema-2
(stiffness-form) blade has the stiffnesses of its stations and modal damping ratios; a blade
without GJ is rigid in torsion (as ElastoDyn's, which has no torsion degree of freedom).

Modal damping ratios become stiffness-proportional damping R = mu K with one mu per family
(flap, edge, torsion), chosen so that the family's first mode of the non-rotating blade has the
file's ratio zeta_1: for R = mu K a mode of frequency omega has zeta = mu omega / 2, hence

    mu = 2 zeta_1 / omega_1.

Higher modes then have zeta_k = zeta_1 omega_k / omega_1 (the file's ratios of modes >= 2 are
read, not modelled).

Beyond the paper, the stiffness carries the centrifugal term Omega^2 K_g (flapwise and
edgewise) and the edgewise spin softening -Omega^2 M, with the rotor speed Omega an input.

Gravity (optional, ``gravity=g``) acts on every section's mass m_i at the blade's azimuth psi
(an input; psi = 0 pointing up, the rotor turning towards the side-side axis of
:mod:`~wecs_ocp.model.structure.hub`). In the blade's frame the weight -m_i g e_up splits into

- an edgewise force m_i g sin(psi) in the direction of rotation (e_t = cos psi e_ss - sin psi e_up),
  the 1P gravity load of the edgewise root moment, amplitude g sum m_i (r_i - r_hub);
- a radial force -m_i g cos(psi) (towards the root with the blade up), which the blade, having
  no axial degree of freedom, carries as the element tension -g cos(psi) sum_{n >= e} m_n and its
  geometric stiffness in flap and edge (the 1P gravitational stiffening of a rotating blade).

With no cone or shaft tilt in the model, the weight has no flapwise component. The gravity
force's power on the sections' absolute edgewise velocities is the component's source power
(``gravity.power``) in the energy audit; the tension's stiffness energy is modulated by psi.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import casadi as ca
import numpy as np

from ...errors import ParameterError
from ...parameters import BladeParams
from ...turbine_file.params import with_material_stiffness
from ...turbine_file.stations import segment_rotary_inertia
from ..component import Component, Port, Signal, make_component, with_blade
from ..modes import ModalResult, ordinal
from .beam import (
    BeamMesh,
    RodMesh,
    beam_mesh,
    classical_matrices,
    coupled_classical_matrices,
    element_mean,
    element_weights,
    modes_from_matrices,
    refine,
    rod_classical_matrices,
    rod_mesh,
)
from .planar import (
    CoupledBending,
    PlanarExpressions,
    beam_expressions,
    coupled_bending,
    deformation_rate,
    interleave,
    rod_expressions,
)

_TOTALS = ("mass", "torsional_inertia")
_AVERAGE = ("E", "G", "damping", "chord", "twist", "z_a", "y_G", "z_G")
_AVERAGE_STIFFNESS_FORM = ("chord", "twist", "z_a", "y_G", "z_G", "pitch_axis", "structural_twist")


def refine_blade(blade: BladeParams, sections: int) -> BladeParams:
    """The blade on ``sections`` equal sections, preserving its mass, inertia and flexibility.

    Masses and torsional inertias are spread by length (totals preserved exactly); EI and GJ
    combine as compliances; chord, twist, offsets and damping are length-averaged. In the
    material form E and G are averaged and the second moments carry the stiffness (E I_new = E I
    over the compliance). In the stiffness form a section's rotary inertia is its cross-section
    part, spread by length, plus its own m h^2 / 12 as a uniform rigid segment of the new length h;
    each new section takes the airfoil blend of the old section holding its centre.
    """
    if sections == blade.n_sections:
        return blade
    if blade.form == "stiffness":
        return _refine_stiffness_form(blade, sections)
    edges = blade.section_edges
    EI_flap, EI_edge, GJ = blade.E * blade.I_flap, blade.E * blade.I_edge, blade.G * blade.J
    new_edges, v = refine(edges, sections,
                          totals={k: getattr(blade, k) for k in _TOTALS},
                          stiffness={"EI_flap": EI_flap, "EI_edge": EI_edge, "GJ": GJ},
                          average={k: getattr(blade, k) for k in _AVERAGE})
    frozen = {k: _ro(val) for k, val in v.items()}
    return with_material_stiffness(replace(
        blade, length=_ro(np.diff(new_edges)), mass=frozen["mass"], torsional_inertia=frozen["torsional_inertia"],
        E=frozen["E"], G=frozen["G"], I_flap=_ro(v["EI_flap"] / v["E"]), I_edge=_ro(v["EI_edge"] / v["E"]),
        J=_ro(v["GJ"] / v["G"]), damping=frozen["damping"], chord=frozen["chord"], twist=frozen["twist"],
        z_a=frozen["z_a"], y_G=frozen["y_G"], z_G=frozen["z_G"]))


def _refine_stiffness_form(blade: BladeParams, sections: int) -> BladeParams:
    edges = blade.section_edges
    own = segment_rotary_inertia(blade.mass, blade.length)
    stiff = {"EI_flap": blade.EI_flap, "EI_edge": blade.EI_edge} | ({} if blade.rigid_torsion else {"GJ": blade.GJ})
    average = {k: getattr(blade, k) for k in _AVERAGE_STIFFNESS_FORM if getattr(blade, k).size}
    new_edges, v = refine(edges, sections, totals={"mass": blade.mass, "torsional_inertia": blade.torsional_inertia,
                                                   "cross_flap": blade.rotary_flap - own, "cross_edge": blade.rotary_edge - own},
                          stiffness=stiff, average=average)
    h = np.diff(new_edges)
    centres = 0.5 * (new_edges[:-1] + new_edges[1:])
    holder = np.clip(np.searchsorted(edges, centres, side="right") - 1, 0, blade.n_sections - 1)
    blends = tuple(blade.section_airfoils[k] for k in holder) if blade.section_airfoils else ()
    new_own = segment_rotary_inertia(v["mass"], h)
    sectioned: dict[str, Any] = {k: _ro(v[k]) for k in (*stiff, *average)}
    return replace(blade, length=_ro(h), mass=_ro(v["mass"]), torsional_inertia=_ro(v["torsional_inertia"]),
                   rotary_flap=_ro(v["cross_flap"] + new_own), rotary_edge=_ro(v["cross_edge"] + new_own),
                   **sectioned,
                   section_airfoils=blends)


def _ro(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def stiffness_proportional_mu(M: np.ndarray, K: np.ndarray, zeta: np.ndarray, what: str) -> float:
    """mu (s) of R = mu K that gives the first mode of (M, K) the damping ratio ``zeta[0]``: mu = 2 zeta_1 / omega_1."""
    if len(zeta) == 0:
        raise ParameterError(f"no damping ratio for the {what} modes; expected its modal damping ratios (a list, "
                             "modes 1, 2, ...), e.g. blade.damping_ratio_flap or tower.damping_ratio_fa")
    omega = modes_from_matrices(M, K, np.zeros_like(K))[0]
    return 2.0 * float(zeta[0]) / float(omega[0])


@dataclass(frozen=True)
class BladeStructure:
    """The numeric meshes of one blade: flap and edge beams and the torsion rod (None: rigid in torsion).

    axes : (n,) (rad) the angle of each element's principal axes from the rotor plane at zero pitch
    (its half-sections' principal twist, by length), or None: the bending stays in the rotor plane
    (``principal_axes = "rotor-plane"``). The flap and edge meshes hold the principal values.
    """

    params: BladeParams
    flap: BeamMesh
    edge: BeamMesh
    torsion: RodMesh | None
    axes: np.ndarray | None = None

    @property
    def n(self) -> int:
        return self.flap.n

    @property
    def total_mass(self) -> float:
        return float(np.sum(self.flap.mass))


def blade_structure(blade: BladeParams, sections: int | None = None) -> BladeStructure:
    """Meshes of the blade, refined to ``sections`` sections (default: the file's)."""
    b = refine_blade(blade, sections) if sections else blade
    axes = _ro(element_mean(b.length, b.principal_twist)) if b.principal_axes == "rotating" else None
    if b.form == "material":
        flap = beam_mesh(b.length, b.EI_flap, b.mass, b.rotary_flap, b.damping, r0=b.hub_radius)
        edge = beam_mesh(b.length, b.EI_edge, b.mass, b.rotary_edge, b.damping, r0=b.hub_radius)
        return BladeStructure(params=b, flap=flap, edge=edge, torsion=rod_mesh(b.length, b.GJ, b.torsional_inertia, b.damping),
                              axes=axes)
    meshes = []
    for EI, rotary, zeta, what in ((b.EI_flap, b.rotary_flap, b.damping_ratio_flap, "flap"),
                                   (b.EI_edge, b.rotary_edge, b.damping_ratio_edge, "edge")):
        undamped = beam_mesh(b.length, EI, b.mass, rotary, np.zeros(b.n_sections), r0=b.hub_radius)
        M, K, _ = classical_matrices(undamped)
        mu = stiffness_proportional_mu(M, K, zeta, what)
        meshes.append(beam_mesh(b.length, EI, b.mass, rotary, np.full(b.n_sections, mu), r0=b.hub_radius))
    tors = None
    if not b.rigid_torsion:
        M, K, _ = rod_classical_matrices(rod_mesh(b.length, b.GJ, b.torsional_inertia, np.zeros(b.n_sections)))
        mu = stiffness_proportional_mu(M, K, b.damping_ratio_torsion, "torsion")
        tors = rod_mesh(b.length, b.GJ, b.torsional_inertia, np.full(b.n_sections, mu))
    return BladeStructure(params=b, flap=meshes[0], edge=meshes[1], torsion=tors, axes=axes)


def blade_component(structure: BladeStructure, name: str = "blade1", *, blade: int = 0, gravity: float = 0.0
                    ) -> Component:
    """The blade as a component; ``blade`` (1..B) tags its signals as blade k's (0: untagged).

    ``gravity`` (m/s^2): the acceleration of gravity on the sections (module docstring), 0 for
    none. With it the component has the signal input ``psi`` (rad, the blade's azimuth,
    modulating) and the output ``gravity.power`` (W, the weight's power, its source power).

    States (n sections): ``flap.v{i}``, ``flap.w{i}`` (m/s, rad/s) absolute velocity and slope
    rate of section centre i; ``flap.d{i}``, ``flap.phi{i}`` (m, rad) deformation of element i;
    the same for ``edge``; ``tors.w{i}`` (rad/s) and ``tors.phi{i}`` (rad), unless the blade is
    rigid in torsion: then it is also massless in pitch (its pitch inertia belongs to the servo),
    every section turns with the root and the root moment balances the section moments (with
    turning principal axes, the bending's -dV/dtheta among them).

    Ports
    -----
    root_flap_force, root_flap_moment : flow in (``root_flap.v`` m/s, ``root_flap.w`` rad/s,
        the hub's motion out of the rotor plane), effort out (force N and moment N m ON the blade).
    root_edge_force, root_edge_moment : the same in the rotor plane (``root_edge.v`` is the root's
        tangential velocity, ``root_edge.w`` = Omega plus any roll of the hub).
    root_tors : flow in ``root_tors.w`` (pitch rate, rad/s), effort out ``root_tors.moment`` (N m).
    s{i}_axial, s{i}_tangential, s{i}_pitch : effort in (``s{i}.f_axial`` N downwind,
        ``s{i}.f_tangential`` N in the direction of rotation, ``s{i}.m_pitch`` N m towards
        feather), flow out (``s{i}.v_axial``, ``s{i}.v_tangential`` m/s, ``s{i}.w_pitch`` rad/s).

    Signal input ``omega`` (rad/s): rotor speed of the centrifugal stiffening (modulating). With
    principal axes turning (``structure.axes`` set) also ``pitch`` (rad, the root's pitch angle,
    towards feather), integrated from ``root_tors.w``.
    Outputs also ``s{i}.flap_deflection``, ``s{i}.edge_deflection`` (m) and ``s{i}.torsion``
    (rad) relative to the root, and ``tip.flap_deflection``, ``tip.edge_deflection`` (m).
    """
    n = structure.n
    sx = ca.SX.sym
    Vf, df, Ve, de = sx("Vf", 2 * n), sx("df", 2 * n), sx("Ve", 2 * n), sx("de", 2 * n)
    rigid = structure.torsion is None
    Wt, pt = (ca.SX(0, 1), ca.SX(0, 1)) if rigid else (sx("Wt", n), sx("pt", n))
    root_f, root_e, root_t = sx("rf", 2), sx("re", 2), sx("rt")
    fa, ft, mp = sx("fa", n), sx("ft", n), sx("mp", n)
    omega = sx("omega")
    psi = sx("psi") if gravity else ca.SX(0, 1)
    zeros = ca.SX.zeros(n)
    f_gravity = ca.DM(structure.edge.mass) * gravity * ca.sin(psi) if gravity else zeros   # edgewise weight (N)
    axial = -gravity * ca.cos(psi) if gravity else 0.0                                     # radial weight per mass
    axes = structure.axes
    coupled = axes is not None
    pitch = sx("pitch") if coupled else ca.SX(0, 1)
    bend = _coupled_bending(structure, axes, pitch, Vf, df, root_f, Ve, de, root_e, pt) if axes is not None else None
    flap = beam_expressions(structure.flap, Vf, df, root_f, interleave(fa, zeros), omega, axial=axial,
                            elastic_stress=bend.stress_flap if bend else None)
    edge = beam_expressions(structure.edge, Ve, de, root_e, interleave(ft + f_gravity, zeros), omega,
                            spin_softening=True, axial=axial, elastic_stress=bend.stress_edge if bend else None)
    # the bending's moment -dV/dtheta on the sections' torsion (element e's on its two half-sections)
    moments = mp + ca.mtimes(ca.DM(element_weights(structure.params.length).T), bend.torque) if bend else mp
    tors = _rigid_torsion(n, root_t, moments) if structure.torsion is None else rod_expressions(structure.torsion, Wt, pt,
                                                                                                   root_t, moments)

    states = []
    for beam in ("flap", "edge"):
        v_role, w_role = f"{beam}_velocity", f"{beam}_slope_rate"
        states += [s for i in range(1, n + 1) for s in (
            Signal(f"{beam}.v{i}", "m/s", f"{beam}wise velocity of section {i}", role=v_role, family=beam),
            Signal(f"{beam}.w{i}", "rad/s", f"{beam}wise slope rate of section {i}", role=w_role, family=beam))]
        states += [s for i in range(1, n + 1) for s in (
            Signal(f"{beam}.d{i}", "m", f"{beam}wise deflection of element {i}", role=f"{beam}_deflection", family=beam),
            Signal(f"{beam}.phi{i}", "rad", f"{beam}wise rotation of element {i}", role=f"{beam}_rotation",
                   family=beam))]
    if not rigid:
        states += [Signal(f"tors.w{i}", "rad/s", f"torsion rate of section {i}", family="torsion") for i in range(1, n + 1)]
        states += [Signal(f"tors.phi{i}", "rad", f"twist of element {i}", family="torsion") for i in range(1, n + 1)]
    x = ca.vertcat(Vf, df, Ve, de, Wt, pt)
    ode = ca.vertcat(flap.ode, edge.ode, tors.ode)

    inputs = [Signal("root_flap.v", "m/s"), Signal("root_flap.w", "rad/s"), Signal("root_edge.v", "m/s"),
              Signal("root_edge.w", "rad/s"), Signal("root_tors.w", "rad/s")]
    inputs += [Signal(f"s{i}.{key}", unit, role=key) for key, unit in (("f_axial", "N"), ("f_tangential", "N"),
                                                                        ("m_pitch", "N*m")) for i in range(1, n + 1)]
    inputs += [Signal("omega", "rad/s", "rotor speed (centrifugal stiffening)")]
    if gravity:
        inputs += [Signal("psi", "rad", "azimuth of the blade (gravity)")]
    if coupled:
        inputs += [Signal("pitch", "rad", "pitch angle of the root (turns the principal axes)")]
    u = ca.vertcat(root_f, root_e, root_t, fa, ft, mp, omega, psi, pitch)

    h_tip = 0.5 * structure.params.length[-1]
    outputs = [Signal("root_flap.force", "N"), Signal("root_flap.moment", "N*m", role="root_flap_moment"),
               Signal("root_edge.force", "N"), Signal("root_edge.moment", "N*m", role="root_edge_moment"),
               Signal("root_tors.moment", "N*m")]
    y = [flap.root_effort, edge.root_effort, tors.root_effort]
    for key, unit, expr in (("v_axial", "m/s", Vf[0::2]), ("v_tangential", "m/s", Ve[0::2]),
                            ("w_pitch", "rad/s", tors.node_velocity),
                            ("flap_deflection", "m", flap.q_rel[0::2]), ("edge_deflection", "m", edge.q_rel[0::2]),
                            ("torsion", "rad", tors.q_rel)):
        role = key if key in ("v_axial", "v_tangential", "w_pitch") else ""
        outputs += [Signal(f"s{i}.{key}", unit, role=role) for i in range(1, n + 1)]
        y.append(expr)
    outputs += [Signal("tip.flap_deflection", "m", role="tip_flap"), Signal("tip.edge_deflection", "m", role="tip_edge")]
    y += [flap.q_rel[-2] + h_tip * flap.q_rel[-1], edge.q_rel[-2] + h_tip * edge.q_rel[-1]]
    meta: dict[str, object] = {"sections": n, "radius": structure.params.section_radius, "rigid_torsion": rigid}
    if gravity:
        outputs.append(Signal("gravity.power", "W", "power of the weight on the sections"))
        y.append(ca.dot(f_gravity, Ve[0::2]))
        meta["source_power"] = "gravity.power"

    ports = [Port("root_flap_force", "root_flap.force", "root_flap.v", "flow"),
             Port("root_flap_moment", "root_flap.moment", "root_flap.w", "flow"),
             Port("root_edge_force", "root_edge.force", "root_edge.v", "flow"),
             Port("root_edge_moment", "root_edge.moment", "root_edge.w", "flow"),
             Port("root_tors", "root_tors.moment", "root_tors.w", "flow")]
    for i in range(1, n + 1):
        ports += [Port(f"s{i}_axial", f"s{i}.f_axial", f"s{i}.v_axial", "effort"),
                  Port(f"s{i}_tangential", f"s{i}.f_tangential", f"s{i}.v_tangential", "effort"),
                  Port(f"s{i}_pitch", f"s{i}.m_pitch", f"s{i}.w_pitch", "effort")]
    return with_blade(make_component(
        name, states=states, x=x, ode=ode, inputs=inputs, u=u, outputs=outputs, y=ca.vertcat(*y), ports=ports,
        energy=flap.energy + edge.energy + tors.energy + (bend.energy if bend else 0.0),
        dissipation=flap.dissipation + edge.dissipation + tors.dissipation + (bend.dissipation if bend else 0.0),
        modulating=("omega", "psi") if gravity else ("omega",), integrated=(("pitch", "root_tors.w"),) if coupled else (),
        meta=meta,
    ), blade)


def _coupled_bending(structure: BladeStructure, axes: np.ndarray, pitch: ca.SX, Vf: ca.SX, df: ca.SX, root_f: ca.SX,
                     Ve: ca.SX, de: ca.SX, root_e: ca.SX, twist: ca.SX) -> CoupledBending:
    """The flap and edge bending of principal axes at pitch + ``axes`` (the elements' principal twist,
    rad) + elastic twist per element (the length-weighted mean of its half-sections' elastic twist,
    none when rigid)."""
    W = element_weights(structure.params.length)
    angle = pitch + ca.DM(axes)
    if twist.numel():
        angle = angle + ca.mtimes(ca.DM(W), ca.cumsum(twist))
    return coupled_bending(structure.flap, structure.edge, df, de, deformation_rate(structure.flap, Vf, root_f),
                           deformation_rate(structure.edge, Ve, root_e), angle)


def _rigid_torsion(n: int, root_rate: ca.SX, moments: ca.SX) -> PlanarExpressions:
    """A blade rigid and massless in torsion: every section turns at the root's rate, the root
    moment ON the blade is minus the sum of the section moments, no energy is stored."""
    zero = ca.SX(0.0)
    return PlanarExpressions(ode=ca.SX(0, 1), root_effort=-ca.sum1(moments), node_velocity=ca.repmat(root_rate, n, 1),
                             q_rel=ca.SX.zeros(n), node_acceleration=ca.SX.zeros(n), energy=zero, dissipation=zero)


def blade_modes(blade: BladeParams, sections: int | None = None, rotor_speed_rpm: float = 0.0) -> ModalResult:
    """Clamped-root modes of one blade, rotating at ``rotor_speed_rpm`` (rpm).

    Each family's modes are named by their order ("blade 1st flap", "blade 2nd edge", "blade 1st
    torsion", ...), all sorted by frequency. With ``principal_axes = "rotating"`` flap and edge
    bending are coupled through the principal axes at zero pitch (the principal twist alone,
    :func:`~.beam.coupled_classical_matrices`), and a mode is flap or edge by the plane its
    translations move most in; with ``"rotor-plane"`` they are uncoupled. Torsion is uncoupled from
    bending about the undeflected blade. A blade rigid in torsion has no torsion modes.
    """
    s = blade_structure(blade, sections)
    omega = rotor_speed_rpm * np.pi / 30.0
    families: list[tuple[str | tuple[str, ...], tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray]] = [
        ("flap", classical_matrices(s.flap, omega), s.flap.x),
        ("edge", classical_matrices(s.edge, omega, spin_softening=True), s.edge.x)]
    if s.axes is not None:
        families = [(("flap", "edge"), coupled_classical_matrices(s.flap, s.edge, s.axes, omega), s.flap.x)]
    if s.torsion is not None:
        families.append(("torsion", rod_classical_matrices(s.torsion), s.torsion.x))
    return _collect("blade", families, s.n, rotor_speed_rpm)


def _family_names(component: str, labels: tuple[str, ...], M: np.ndarray, shapes: np.ndarray) -> list[str]:
    """Names of the modes of a block of several planes (DOFs plane by plane): each mode is of the
    plane that holds most of its kinetic energy (phi^T M phi over the plane's DOFs), numbered in
    that plane's order."""
    per_plane = shapes.shape[0] // len(labels)
    energy = np.diag(M)[:, None] * shapes**2
    size = np.stack([np.sum(energy[k * per_plane:(k + 1) * per_plane], axis=0) for k in range(len(labels))])
    count = dict.fromkeys(labels, 0)
    names = []
    for k in np.argmax(size, axis=0):
        count[labels[k]] += 1
        names.append(f"{component} {ordinal(count[labels[k]])} {labels[k]}")
    return names


def _collect(component: str, families: list[tuple[str | tuple[str, ...], tuple[np.ndarray, np.ndarray, np.ndarray],
                                               np.ndarray]], sections: int, rpm: float) -> ModalResult:
    """Combine uncoupled families into one sorted, named ModalResult with block-diagonal shapes.

    A family labelled by a tuple of names is a coupled block of those bending planes, DOFs plane by
    plane (:func:`_family_names`)."""
    freqs, zetas, names, blocks, dof_names, positions = [], [], [], [], [], []
    for label, (M, K, D), x in families:
        w, z, phi = modes_from_matrices(M, K, D)
        freqs.append(w / (2 * np.pi))
        zetas.append(z)
        planes = label if isinstance(label, tuple) else (label,)
        names += _family_names(component, planes, M, phi) if isinstance(label, tuple) else \
            [f"{component} {ordinal(k + 1)} {label}" for k in range(len(w))]
        blocks.append(phi)
        per_node = phi.shape[0] // (len(x) * len(planes))
        kinds = ("w", "theta") if per_node == 2 else ("theta",)
        dof_names += [f"{plane}.{kind}{i + 1}" for plane in planes for i in range(len(x)) for kind in kinds]
        positions += [float(xi) for _ in planes for xi in x for _ in kinds]
    f = np.concatenate(freqs)
    order = np.argsort(f, kind="stable")
    size = sum(b.shape[0] for b in blocks)
    shapes = np.zeros((size, size))
    r = 0
    for b in blocks:
        shapes[r:r + b.shape[0], r:r + b.shape[1]] = b
        r += b.shape[0]
    return ModalResult(component=component, sections=sections, rotor_speed_rpm=rpm, frequencies_hz=f[order],
                       damping_ratios=np.concatenate(zetas)[order], names=tuple(str(names[k]) for k in order),
                       shapes=shapes[:, order], dof_names=tuple(dof_names), positions=np.array(positions))
