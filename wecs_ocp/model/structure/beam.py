"""Planar Rayleigh beams and torsion rods on the paper's lumped mesh (paper §2.2.1, 2.2.3).

The paper's bond graph (Figs. 13-14, 19) puts an I-element at the centre of gravity of each
section (its mass and rotary inertia) and a C-field with R = mu K between the centres of
adjacent sections, the first one from the clamped root to the first centre: paper eqs. 15-16
and 19 with element length (l_{i-1} + l_i)/2 and l_0 = 0. This module builds exactly that
"cell-centred" mesh for any number of sections N:

- node i (i = 1..N) at the centre of section i, carrying the section's mass and rotary inertia;
- element i between node i-1 (node 0: the root) and node i, with the Hermite-cubic bending
  stiffness of eq. 15. Where the two half-sections differ, the element's EI makes its rotational
  compliance equal to that of the two halves in series (the paper prints E(I_{i-1} + I_i) over
  the mean length, whose averaging the text extraction leaves ambiguous; for a uniform beam all
  readings agree);
- optionally a tip node at the free end carrying a rigid body (tower top: nacelle, hub, rotor).

The frequencies converge as O(h^2) to the continuous beam (tests: within 0.5% of the analytic
cantilever for the first three bending modes at N >= 20).

Two equivalent descriptions of the same model:

- *classical* nodal matrices M, K, D on the free degrees of freedom, root clamped, for modal
  analysis;
- the *bond-graph* form used in the DAE: absolute node velocities (I-element flows) and element
  deformations d_e = [w_b - w_a - L_e theta_a, theta_b - theta_a] (C-element states), so that
  the root flows are inputs and the root force and moment are outputs, with integral causality.

Centrifugal (geometric) stiffening is Omega^2 K_g with the element tension from the outboard
lumped masses, T_e = sum_{n >= e} m_n r_n (per unit Omega^2); in-plane (edgewise) bending also
has the spin-softening term -Omega^2 M_t on the translational masses. The paper leaves both out.
Any other axial load enters the same way, K_g built on its own tension: gravity along a blade,
T_e = -g cos(psi) sum_{n >= e} m_n (:func:`outboard_mass`), and the weight a tower carries, a
constant compression (P-delta, :func:`weight_tension`, carried by the mesh as ``tension``).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ...errors import ParameterError


@dataclass(frozen=True)
class BeamMesh:
    """Lumped planar beam, arrays of shape (n,), root to tip.

    x : (m) node positions from the root; mass : (kg) node masses; rotary : (kg m^2) node
    rotary inertias about the bending axis (the Rayleigh term); EI : (N m^2) bending stiffness
    of element e, between node e-1 (node 0 = root at x = 0) and node e; mu : (s) stiffness-
    proportional damping of element e; r0 : (m) radius of the root from the spin axis;
    tension : (N) constant axial tension of element e (negative in compression: the weight a
    tower carries), whose geometric stiffness is part of K; None: no constant axial load.
    tip_static_moment : (kg m) m h of a tip body whose centre of mass lies h beyond the last node
    along the direction its rotation moves it (a nacelle above a tower top): the off-diagonal
    entry of the last node's 2x2 mass block [[m, m h], [m h, J]] (J the body's inertia about the
    node, in ``rotary``). tip_rotational_stiffness : (N m/rad) a constant stiffness on the last
    node's rotation (negative: the overturning moment -g m h of a weight h above the node as the
    node turns).
    """

    x: np.ndarray
    mass: np.ndarray
    rotary: np.ndarray
    EI: np.ndarray
    mu: np.ndarray
    r0: float = 0.0
    tension: np.ndarray | None = None
    tip_static_moment: float = 0.0
    tip_rotational_stiffness: float = 0.0

    @property
    def n(self) -> int:
        return len(self.x)

    @property
    def L(self) -> np.ndarray:
        """Element lengths (m)."""
        return np.diff(np.concatenate([[0.0], self.x]))

    @property
    def radius(self) -> np.ndarray:
        """Node radii from the spin axis (m)."""
        return self.r0 + self.x


@dataclass(frozen=True)
class RodMesh:
    """Lumped torsion rod, arrays (n,): node positions x (m), inertias (kg m^2), element GJ
    (N m^2) and damping mu (s), element e between node e-1 (root) and node e."""

    x: np.ndarray
    inertia: np.ndarray
    GJ: np.ndarray
    mu: np.ndarray

    @property
    def n(self) -> int:
        return len(self.x)

    @property
    def L(self) -> np.ndarray:
        return np.diff(np.concatenate([[0.0], self.x]))


def refine(edges: np.ndarray, n: int, *, totals: dict[str, np.ndarray] | None = None,
           stiffness: dict[str, np.ndarray] | None = None, average: dict[str, np.ndarray] | None = None
           ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Spread piecewise-constant section data over ``n`` equal sections.

    Parameters
    ----------
    edges : (S + 1,) (m) section boundaries along the beam.
    n : int, number of new sections.
    totals : per-section totals (mass, inertia), spread in proportion to length so every total
        is preserved exactly.
    stiffness : per-section stiffnesses (EI, GJ), combined as compliances (the sum of h/EI over
        the material a new section spans), which preserves the static flexibility.
    average : per-section intensive values (chord, twist, offsets, damping), length-averaged.

    Returns
    -------
    new_edges : (n + 1,) (m); values : dict of (n,) arrays with the same keys.
    """
    if n < 1:
        raise ParameterError(f"the number of sections must be at least 1, got {n}")
    edges = np.asarray(edges, dtype=float)
    new = np.linspace(edges[0], edges[-1], n + 1)
    seg = np.diff(edges)
    lo = np.maximum.outer(new[:-1], edges[:-1])
    hi = np.minimum.outer(new[1:], edges[1:])
    w = np.clip(hi - lo, 0.0, None)  # (n, S): length of old section j inside new section i
    out: dict[str, np.ndarray] = {}
    for k, v in (totals or {}).items():
        out[k] = w @ (np.asarray(v, dtype=float) / seg)
    for k, v in (stiffness or {}).items():
        out[k] = np.diff(new) / (w @ (1.0 / np.asarray(v, dtype=float)))
    for k, v in (average or {}).items():
        out[k] = (w @ np.asarray(v, dtype=float)) / np.diff(new)
    return new, out


def _between_centres(h: np.ndarray, values: np.ndarray, tip: bool) -> tuple[np.ndarray, np.ndarray]:
    """Element lengths between the root, the section centres (and the tip), and the stiffness
    of each element from the two half-sections it spans in series."""
    half = 0.5 * h
    left = np.concatenate([[0.0], half[:-1]])      # part of section i-1 in element i
    right = half                                   # part of section i in element i
    comp = right / values + np.concatenate([[0.0], half[:-1] / values[:-1]])
    lengths = left + right
    if tip:
        lengths = np.append(lengths, half[-1])
        comp = np.append(comp, half[-1] / values[-1])
    return lengths, lengths / comp


def _length_weighted(h: np.ndarray, values: np.ndarray, tip: bool) -> np.ndarray:
    half = 0.5 * h
    w_left = np.concatenate([[0.0], half[:-1]])
    v_left = np.concatenate([[0.0], values[:-1]])
    out = (w_left * v_left + half * values) / (w_left + half)
    return np.append(out, values[-1]) if tip else out


def element_mean(h: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Section values (n,) averaged over each element's half-sections, by length (n,): the element
    from the root to the first centre takes the first section's value."""
    return _length_weighted(np.asarray(h, dtype=float), np.asarray(values, dtype=float), tip=False)


def element_weights(h: np.ndarray) -> np.ndarray:
    """W (n, n) with W @ q the length-weighted mean over each element of a node quantity q (a node
    carrying its section's value): row e weighs nodes e-1 and e by their half-sections in it."""
    n = len(h)
    return np.column_stack([element_mean(h, np.eye(n)[j]) for j in range(n)])


def beam_mesh(h: np.ndarray, EI: np.ndarray, mass: np.ndarray, rotary: np.ndarray, mu: np.ndarray,
              r0: float = 0.0, tip_mass: float | None = None, tip_inertia: float = 0.0) -> BeamMesh:
    """The paper's cell-centred mesh from section data (arrays (S,), SI).

    With ``tip_mass`` a tip node is added at the free end carrying that rigid body's mass (kg)
    and rotary inertia (kg m^2), joined to the last centre by half of the last section.
    """
    h, EI, mass, rotary, mu = (np.asarray(a, dtype=float) for a in (h, EI, mass, rotary, mu))
    tip = tip_mass is not None
    lengths, ei = _between_centres(h, EI, tip)
    x = np.cumsum(lengths)
    m = np.append(mass, tip_mass) if tip else mass
    j = np.append(rotary, tip_inertia) if tip else rotary
    return BeamMesh(x=x, mass=m, rotary=j, EI=ei, mu=_length_weighted(h, mu, tip), r0=float(r0))


def with_tip_body_offset(mesh: BeamMesh, static_moment: float, rotational_stiffness: float = 0.0) -> BeamMesh:
    """``mesh`` with its tip body's static moment (kg m) and the tip's constant rotational stiffness
    (N m/rad; see :class:`BeamMesh`), refused where the tip block [[m, s], [s, J]] is not positive
    definite (a centre of mass offset the body's inertia about the node cannot hold: J < s^2 / m)."""
    m, J = float(mesh.mass[-1]), float(mesh.rotary[-1])
    if not (np.isfinite(static_moment) and m * J > static_moment**2):
        raise ParameterError(f"tip body: static moment {static_moment:.6g} kg m needs m J > s^2 (mass {m:.6g} kg, "
                             f"inertia {J:.6g} kg m^2 about the node, which holds m h^2 of the offset h = s / m)")
    return replace(mesh, tip_static_moment=float(static_moment), tip_rotational_stiffness=float(rotational_stiffness))


def rod_mesh(h: np.ndarray, GJ: np.ndarray, inertia: np.ndarray, mu: np.ndarray) -> RodMesh:
    """Cell-centred torsion rod (paper eqs. 14, 17) from section data (arrays (S,), SI)."""
    h, GJ, inertia, mu = (np.asarray(a, dtype=float) for a in (h, GJ, inertia, mu))
    lengths, gj = _between_centres(h, GJ, tip=False)
    return RodMesh(x=np.cumsum(lengths), inertia=inertia, GJ=gj, mu=_length_weighted(h, mu, False))


def element_stiffness(EI: float, L: float) -> np.ndarray:
    """Hermite-cubic bending stiffness on (w_a, theta_a, w_b, theta_b) (paper eqs. 15, 19)."""
    return EI / L**3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L * L, -6 * L, 2 * L * L],
                                 [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L * L, -6 * L, 4 * L * L]])


def element_geometric_stiffness(T: float, L: float) -> np.ndarray:
    """Consistent geometric stiffness of an element under axial tension T (N)."""
    return T / (30 * L) * np.array([[36, 3 * L, -36, 3 * L], [3 * L, 4 * L * L, -3 * L, -L * L],
                                    [-36, -3 * L, 36, -3 * L], [3 * L, -L * L, -3 * L, 4 * L * L]])


def deformation_map(L: float) -> np.ndarray:
    """B with d_e = B (w_a, theta_a, w_b, theta_b): deflection and rotation of node b relative
    to the tangent at node a."""
    return np.array([[-1.0, -L, 1.0, 0.0], [0.0, -1.0, 0.0, 1.0]])


def deformation_stiffness(EI: float, L: float) -> np.ndarray:
    """Stiffness on d_e (the element clamped at node a); element_stiffness = B^T k_d B."""
    return EI / L**3 * np.array([[12.0, -6 * L], [-6 * L, 4 * L * L]])


def centrifugal_tension(mesh: BeamMesh) -> np.ndarray:
    """Element tension per unit Omega^2 from the outboard lumped masses (N s^2), (n,)."""
    moments = mesh.mass * mesh.radius
    return np.cumsum(moments[::-1])[::-1]


def outboard_mass(mesh: BeamMesh) -> np.ndarray:
    """Mass outboard of each element, sum_{n >= e} m_n (kg), (n,): the element tension per unit
    axial acceleration of the outboard masses (gravity along the beam)."""
    return np.cumsum(mesh.mass[::-1])[::-1]


def weight_tension(mesh: BeamMesh, g: float, carried_mass: float = 0.0) -> np.ndarray:
    """Axial force of each element (N, compression negative) of an upright beam under the weight
    of everything above it: -g (sum_{n >= e} m_n + carried_mass), the masses of the mesh (with its
    tip body) plus ``carried_mass`` (kg) whose weight bears on the top (a rotor not in the mesh)."""
    return -g * (outboard_mass(mesh) + carried_mass)


def _assemble(mesh: BeamMesh, tension: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Elastic K, damping D and the geometric stiffness G of ``tension`` (default: the centrifugal one, per Omega^2)."""
    size = 2 * (mesh.n + 1)
    K, D, G = np.zeros((size, size)), np.zeros((size, size)), np.zeros((size, size))
    tension = centrifugal_tension(mesh) if tension is None else tension
    for e, L in enumerate(mesh.L):
        idx = slice(2 * e, 2 * e + 4)
        ke = element_stiffness(mesh.EI[e], L)
        K[idx, idx] += ke
        D[idx, idx] += mesh.mu[e] * ke
        G[idx, idx] += element_geometric_stiffness(tension[e], L)
    return K[2:, 2:], D[2:, 2:], G[2:, 2:]


def mass_vector(mesh: BeamMesh) -> np.ndarray:
    """Diagonal of the lumped mass matrix on (w_1, theta_1, ..., w_n, theta_n)."""
    m = np.empty(2 * mesh.n)
    m[0::2] = mesh.mass
    m[1::2] = mesh.rotary
    return m


def mass_matrix(mesh: BeamMesh) -> np.ndarray:
    """The lumped mass matrix on (w_1, theta_1, ..., w_n, theta_n): the diagonal of
    :func:`mass_vector` and the tip body's static moment coupling the last node's two DOFs."""
    M = np.diag(mass_vector(mesh))
    M[-2, -1] = M[-1, -2] = mesh.tip_static_moment
    return M


def softening_matrix(mesh: BeamMesh) -> np.ndarray:
    """Spin softening per unit Omega^2 of in-plane bending: the translational masses, (2n, 2n)."""
    m = mass_vector(mesh)
    m[1::2] = 0.0
    return np.diag(m)


def classical_matrices(mesh: BeamMesh, omega: float = 0.0, spin_softening: bool = False
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nodal M, K, D on the free DOFs (w_1, theta_1, ..., w_n, theta_n), root clamped.

    K = K_e + Omega^2 K_g (- Omega^2 M_t with ``spin_softening``) + K_g of the mesh's constant
    ``tension``; D = mu K_e.
    """
    K, D, G = _assemble(mesh)
    K_total = K + omega**2 * G
    if mesh.tension is not None:
        K_total = K_total + geometric_matrix(mesh, mesh.tension)
    if spin_softening:
        K_total = K_total - omega**2 * softening_matrix(mesh)
    K_total[-1, -1] += mesh.tip_rotational_stiffness
    return mass_matrix(mesh), K_total, D


def principal_rotation(k_flap: Any, k_edge: Any, c: Any, s: Any) -> tuple[Any, Any, Any]:
    """The 2x2 tensor R diag(k_flap, k_edge) R^T in the rotor-plane frame (out-of-plane o, in-plane i).

    c, s : cosine and sine of the angle theta (rad, towards feather) by which the principal flapwise
    axis is turned from the out-of-plane direction towards the direction of rotation:
    e_flap = c e_o + s e_i, e_edge = -s e_o + c e_i. Returns (k_oo, k_ii, k_oi) =
    (k_f c^2 + k_e s^2, k_f s^2 + k_e c^2, (k_f - k_e) s c), element-wise on arrays or CasADi
    expressions.
    """
    return k_flap * c**2 + k_edge * s**2, k_flap * s**2 + k_edge * c**2, (k_flap - k_edge) * s * c


def bending_matrix(mesh: BeamMesh, EI: np.ndarray) -> np.ndarray:
    """The Hermite bending stiffness on the free DOFs of the mesh's elements with the element
    stiffnesses ``EI`` (N m^2, (n,), any sign: an off-diagonal term of a stiffness tensor)."""
    return _assemble(replace(mesh, EI=np.asarray(EI, dtype=float), mu=np.zeros(mesh.n)))[0]


def coupled_classical_matrices(flap: BeamMesh, edge: BeamMesh, angle: np.ndarray, omega: float = 0.0
                               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, K, D of flap and edge bending with principal axes turned by the element angles ``angle``
    (rad, (n,), :func:`principal_rotation`), on (flap DOFs, edge DOFs) in the rotor-plane frame.

    The elastic K and the damping D are the Kronecker structure of the 2x2 tensors R diag(EI_flap,
    EI_edge) R^T and R diag(mu_flap EI_flap, mu_edge EI_edge) R^T with the element's Hermite matrix;
    the centrifugal stiffening and the edgewise spin softening stay per plane, as in
    :func:`classical_matrices`, and so do the (lumped) rotary inertias.
    """
    Mf, Kf, _ = classical_matrices(flap, omega)
    Me, Ke, _ = classical_matrices(edge, omega, spin_softening=True)
    c, s = np.cos(angle), np.sin(angle)
    k_oo, k_ii, k_oi = principal_rotation(flap.EI, edge.EI, c, s)
    d_oo, d_ii, d_oi = principal_rotation(flap.mu * flap.EI, edge.mu * edge.EI, c, s)
    K = np.block([[Kf - bending_matrix(flap, flap.EI) + bending_matrix(flap, k_oo), bending_matrix(flap, k_oi)],
                  [bending_matrix(edge, k_oi), Ke - bending_matrix(edge, edge.EI) + bending_matrix(edge, k_ii)]])
    D = np.block([[bending_matrix(flap, d_oo), bending_matrix(flap, d_oi)],
                  [bending_matrix(edge, d_oi), bending_matrix(edge, d_ii)]])
    zero = np.zeros_like(Mf)
    return np.block([[Mf, zero], [zero, Me]]), K, D


def geometric_matrix(mesh: BeamMesh, tension: np.ndarray | None = None) -> np.ndarray:
    """K_g on the free DOFs of the element tensions ``tension`` (N; default: the centrifugal
    tension per unit Omega^2)."""
    return _assemble(mesh, tension)[2]


def relative_displacement_map(mesh: BeamMesh) -> np.ndarray:
    """A with q_rel = A d: free-node displacements relative to the root's rigid motion.

    q_rel = (w_1, theta_1, ..., w_n, theta_n); d = (d_1, ..., d_n), d_e = (delta_e, phi_e).
    """
    n = mesh.n
    A = np.zeros((2 * n, 2 * n))
    for b in range(n):
        for e in range(b + 1):
            A[2 * b, 2 * e] = 1.0
            A[2 * b, 2 * e + 1] = mesh.x[b] - mesh.x[e]   # rotation of element e's end node, lever to node b
            A[2 * b + 1, 2 * e + 1] = 1.0
    return A


def rod_classical_matrices(mesh: RodMesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Torsion rod: nodal M, K, D on the free rotations, root clamped."""
    size = mesh.n + 1
    K, D = np.zeros((size, size)), np.zeros((size, size))
    for e, L in enumerate(mesh.L):
        ke = mesh.GJ[e] / L * np.array([[1.0, -1.0], [-1.0, 1.0]])
        K[e:e + 2, e:e + 2] += ke
        D[e:e + 2, e:e + 2] += mesh.mu[e] * ke
    return np.diag(mesh.inertia), K[1:, 1:], D[1:, 1:]


def modes_from_matrices(M: np.ndarray, K: np.ndarray, D: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Undamped natural frequencies (rad/s), modal damping ratios and mode shapes.

    Solves K phi = w^2 M phi (M diagonal, positive); the damping ratio of each mode is
    phi^T D phi / (2 w phi^T M phi), exact for R = mu K (classical damping) and the usual
    modal approximation when K carries the centrifugal term. Shapes are mass-normalised columns.
    """
    Ls = np.sqrt(np.diag(M))
    Ks = K / np.outer(Ls, Ls)
    w2, v = np.linalg.eigh(0.5 * (Ks + Ks.T))
    order = np.argsort(w2)
    w2, v = w2[order], v[:, order]
    shapes = v / Ls[:, None]
    wn = np.sqrt(np.clip(w2, 0.0, None))
    modal_d = np.einsum("ik,ij,jk->k", shapes, D, shapes)
    zeta = np.where(wn > 0, modal_d / (2.0 * np.where(wn > 0, wn, 1.0)), 0.0)
    return wn, zeta, shapes
