"""Symbolic bond-graph form of a lumped planar beam or torsion rod (shared by blade and tower).

States are absolute node velocities (I-elements) and element deformations (C-elements), so
that root flows are inputs and root efforts are outputs (integral causality, no derivative of
an input is ever needed). See :mod:`wecs_ocp.model.structure.beam` for the mesh.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .beam import (
    BeamMesh,
    RodMesh,
    deformation_map,
    deformation_stiffness,
    geometric_matrix,
    outboard_mass,
    principal_rotation,
    relative_displacement_map,
    softening_matrix,
)


@dataclass(frozen=True)
class PlanarExpressions:
    """Symbolic pieces of one beam (or rod) for a component.

    ode : state derivatives (same order as the states); root_effort : force and moment (or the
    torque of a rod) ON the beam at the root; node_velocity : absolute flows of the nodes;
    q_rel : node displacements relative to the root's rigid motion; energy, dissipation.
    """

    ode: ca.SX
    root_effort: ca.SX
    node_velocity: ca.SX
    q_rel: ca.SX
    node_acceleration: ca.SX
    energy: ca.SX
    dissipation: ca.SX


@dataclass(frozen=True)
class CoupledBending:
    """The elastic part of two bending planes sharing one stiffness tensor per element.

    stress_flap, stress_edge : (2n,) element stresses (force and moment of each element's
    deformation, N and N m) of the out-of-plane and in-plane beams, elastic and damping;
    energy : strain energy V (J); dissipation (W); torque : (n,) -dV/dtheta_e, the generalised
    moment of the bending on each element's angle (N m, towards feather).
    """

    stress_flap: ca.SX
    stress_edge: ca.SX
    energy: ca.SX
    dissipation: ca.SX
    torque: ca.SX


def deformation_map_matrix(mesh: BeamMesh) -> np.ndarray:
    """B (2n, 2n + 2) with d = B (root flow, node flows): the element deformations of the node motions."""
    n = mesh.n
    B = np.zeros((2 * n, 2 * n + 2))
    for e in range(n):
        B[2 * e:2 * e + 2, 2 * e:2 * e + 4] = deformation_map(mesh.L[e])
    return B


def deformation_rate(mesh: BeamMesh, V: ca.SX, root_flow: ca.SX) -> ca.SX:
    """d' (2n,) of the element deformations from the root flow (2,) and the node velocities V (2n,)."""
    return ca.mtimes(ca.DM(deformation_map_matrix(mesh)), ca.vertcat(root_flow, V))


def coupled_bending(flap: BeamMesh, edge: BeamMesh, d_flap: ca.SX, d_edge: ca.SX, rate_flap: ca.SX,
                    rate_edge: ca.SX, angle: ca.SX) -> CoupledBending:
    """Flap and edge bending whose principal axes are turned by ``angle`` (n,) (rad) per element.

    Element e stores V_e = 1/2 sum_ab k_ab d_a^T k_1 d_b over the planes a, b in {o, i}: the
    Hermite deformation stiffness k_1 of unit EI (:func:`~.beam.deformation_stiffness`) weighted
    by the tensor k = R diag(EI_flap, EI_edge) R^T (:func:`~.beam.principal_rotation`); the damping
    is the same with diag(mu_flap EI_flap, mu_edge EI_edge) (R = mu K per family). The meshes give
    the principal values (their EI and mu) and share the nodes.
    """
    n = flap.n
    K1 = _block_diag([deformation_stiffness(1.0, L) for L in flap.L])
    P = np.kron(np.eye(n), np.ones((1, 2)))   # sums the two components of each element
    c, s = ca.cos(angle), ca.sin(angle)
    k = principal_rotation(ca.DM(flap.EI), ca.DM(edge.EI), c, s)
    r = principal_rotation(ca.DM(flap.mu * flap.EI), ca.DM(edge.mu * edge.EI), c, s)
    kf, ke = ca.mtimes(ca.DM(K1), d_flap), ca.mtimes(ca.DM(K1), d_edge)
    rf, re = ca.mtimes(ca.DM(K1), rate_flap), ca.mtimes(ca.DM(K1), rate_edge)
    pT = ca.DM(P.T)

    def per_component(a: ca.SX) -> ca.SX:   # an element's value on both of its deformation components
        return ca.mtimes(pT, a)

    stress_flap = per_component(k[0]) * kf + per_component(k[2]) * ke + per_component(r[0]) * rf + per_component(r[2]) * re
    stress_edge = per_component(k[2]) * kf + per_component(k[1]) * ke + per_component(r[2]) * rf + per_component(r[1]) * re
    ff, fe, ee = (ca.mtimes(ca.DM(P), a * b) for a, b in ((d_flap, kf), (d_flap, ke), (d_edge, ke)))
    energy = 0.5 * ca.sum1(k[0] * ff + 2 * k[2] * fe + k[1] * ee)
    qf, qe = (ca.mtimes(ca.DM(P), a * b) for a, b in ((rate_flap, rf), (rate_edge, re)))
    dissipation = ca.sum1(r[0] * qf + 2 * r[2] * ca.mtimes(ca.DM(P), rate_flap * re) + r[1] * qe)
    # d k / d theta: k_oo' = -2 (EI_f - EI_e) s c = -k_ii', k_oi' = (EI_f - EI_e) (c^2 - s^2)
    diff = ca.DM(flap.EI - edge.EI)
    dV = 0.5 * (-2 * diff * s * c * (ff - ee) + 2 * diff * (c**2 - s**2) * fe)
    return CoupledBending(stress_flap=stress_flap, stress_edge=stress_edge, energy=energy, dissipation=dissipation,
                          torque=-dV)


def beam_expressions(mesh: BeamMesh, V: ca.SX, d: ca.SX, root_flow: ca.SX, loads: ca.SX,
                     omega: ca.SX | float = 0.0, spin_softening: bool = False,
                     axial: ca.SX | float = 0.0, elastic_stress: ca.SX | None = None) -> PlanarExpressions:
    """Equations of a lumped planar beam.

    Parameters
    ----------
    V : (2n,) SX, node velocities (w'_1, theta'_1, ...) (m/s, rad/s), absolute.
    d : (2n,) SX, element deformations (delta_1, phi_1, ...) (m, rad).
    root_flow : (2,) SX, velocity and rotation rate of the root (m/s, rad/s).
    loads : (2n,) SX, external force and moment at each node (N, N m).
    omega : rotor speed for centrifugal stiffening (rad/s), 0 for none.
    axial : axial acceleration of the masses away from the root (m/s^2; -g cos(psi) for gravity
        along a blade at azimuth psi): element tensions axial * sum_{n >= e} m_n, 0 for none.
        The mesh's constant ``tension`` (P-delta) is always included.
    elastic_stress : (2n,) SX, the element stresses of the bending stiffness and damping when
        another owner writes them (:func:`coupled_bending`): they replace the mesh's own EI and mu
        terms, and the energy and dissipation returned then leave out the strain energy and the
        damping (the owner's). None: the mesh's own.
    """
    n = mesh.n
    k_blocks = [deformation_stiffness(mesh.EI[e], mesh.L[e]) for e in range(n)]
    own = elastic_stress is None
    Kd = _block_diag(k_blocks) if own else np.zeros((2 * n, 2 * n))
    Rd = _block_diag([mesh.mu[e] * k_blocks[e] for e in range(n)]) if own else np.zeros((2 * n, 2 * n))
    B = deformation_map_matrix(mesh)
    d_dot = deformation_rate(mesh, V, root_flow)
    A = relative_displacement_map(mesh)
    q_rel = ca.mtimes(ca.DM(A), d)
    G = geometric_matrix(mesh)
    if spin_softening:
        G = G - softening_matrix(mesh)
    Gd = A.T @ G @ A
    Ga = A.T @ geometric_matrix(mesh, outboard_mass(mesh)) @ A
    Gc = A.T @ geometric_matrix(mesh, mesh.tension) @ A if mesh.tension is not None else np.zeros_like(Kd)
    Kc = Kd + Gc   # elastic plus the constant axial load's (P-delta) stiffness
    stiff = ca.mtimes(ca.DM(Kc), d) + omega**2 * ca.mtimes(ca.DM(Gd), d) + axial * ca.mtimes(ca.DM(Ga), d)
    sigma = stiff + (ca.mtimes(ca.DM(Rd), d_dot) if elastic_stress is None else elastic_stress)
    forces = -ca.mtimes(ca.DM(B.T), sigma)
    m = np.empty(2 * n)
    m[0::2], m[1::2] = mesh.mass, mesh.rotary
    # a tip body's weight above the last node: its overturning stiffness on the node's rotation
    tip_turn = q_rel[-1]
    nodal = forces[2:] + loads - ca.vertcat(ca.SX.zeros(2 * n - 1), mesh.tip_rotational_stiffness * tip_turn)
    acc = nodal / ca.DM(m)
    static = mesh.tip_static_moment
    if static:   # the tip block [[m, s], [s, J]] (BeamMesh) solved for the last node's two accelerations
        det = m[-2] * m[-1] - static**2
        acc[-2] = (m[-1] * nodal[-2] - static * nodal[-1]) / det
        acc[-1] = (m[-2] * nodal[-1] - static * nodal[-2]) / det
    energy = 0.5 * ca.sumsqr(ca.sqrt(ca.DM(m)) * V) + static * V[-2] * V[-1] + 0.5 * ca.dot(d, ca.mtimes(ca.DM(Kc), d)) \
        + 0.5 * omega**2 * ca.dot(d, ca.mtimes(ca.DM(Gd), d)) + 0.5 * axial * ca.dot(d, ca.mtimes(ca.DM(Ga), d)) \
        + 0.5 * mesh.tip_rotational_stiffness * tip_turn**2
    dissipation = ca.dot(d_dot, ca.mtimes(ca.DM(Rd), d_dot))
    return PlanarExpressions(ode=ca.vertcat(acc, d_dot), root_effort=-forces[:2], node_velocity=V, q_rel=q_rel,
                             node_acceleration=acc, energy=energy, dissipation=dissipation)


def rod_expressions(mesh: RodMesh, W: ca.SX, phi: ca.SX, root_rate: ca.SX, moments: ca.SX) -> PlanarExpressions:
    """Equations of a lumped torsion rod: W (n,) node rates (rad/s), phi (n,) element twists
    (rad), root_rate (rad/s), moments (n,) external torques at the nodes (N m)."""
    k = mesh.GJ / mesh.L
    full = ca.vertcat(root_rate, W)
    phi_dot = full[1:] - full[:-1]
    tau = ca.DM(k) * phi + ca.DM(mesh.mu * k) * phi_dot
    # node i gets -tau_i from its inboard element and +tau_{i+1} from its outboard one
    outboard = ca.vertcat(tau[1:], 0.0)
    acc = (outboard - tau + moments) / ca.DM(mesh.inertia)
    energy = 0.5 * ca.dot(ca.DM(mesh.inertia) * W, W) + 0.5 * ca.dot(ca.DM(k) * phi, phi)
    dissipation = ca.dot(ca.DM(mesh.mu * k) * phi_dot, phi_dot)
    q_rel = ca.cumsum(phi)
    return PlanarExpressions(ode=ca.vertcat(acc, phi_dot), root_effort=-tau[0], node_velocity=W, q_rel=q_rel,
                             node_acceleration=acc, energy=energy, dissipation=dissipation)


def _block_diag(blocks: list[np.ndarray]) -> np.ndarray:
    n = sum(b.shape[0] for b in blocks)
    out = np.zeros((n, n))
    i = 0
    for b in blocks:
        k = b.shape[0]
        out[i:i + k, i:i + k] = b
        i += k
    return out


def interleave(a: ca.SX, b: ca.SX) -> ca.SX:
    """(a_1, b_1, a_2, b_2, ...) from two vectors of equal length."""
    return ca.vec(ca.horzcat(a, b).T)
