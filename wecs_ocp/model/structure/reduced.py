"""Reduced structural components: a modal tower and the blades' first modes.

- :func:`modal_tower_component`: the tower's first fore-aft bending mode of the full lumped
  beam (mode shape normalised to unit top deflection), the state being the top deflection.
- :func:`blade_mode`: the modal parameters of the blade's first flapwise or edgewise mode
  (clamped at the root, at a rotor speed) and its inertial coupling with the rigid motion it
  rides on (the tower top's fore-aft translation, the rotor's rotation), for collective blade
  degrees of freedom (the ``reduced`` preset's modal rotor). The modes are those of the
  uncoupled planes, each with its principal EI as if the principal axes stayed in the rotor
  plane, whatever the blade's ``principal_axes``: the flap-edge coupling of turning axes
  (:mod:`~wecs_ocp.model.structure.blade`) is the full model's only.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ...errors import ParameterError
from ...parameters import Turbine
from ..component import Component, Port, Signal, make_component
from .beam import classical_matrices, modes_from_matrices
from .blade import blade_structure
from .tower import tower_structure


def rigid_rotor_inertia(turbine: Turbine, sections: int | None = None) -> float:
    """J_hub + B * (sum m_i r_i^2 + sum of edgewise rotary inertias) (kg m^2)."""
    s = blade_structure(turbine.blade, sections)
    per_blade = float(np.sum(s.edge.mass * s.edge.radius**2) + np.sum(s.edge.rotary))
    return turbine.hub.inertia + turbine.turbine.n_blades * per_blade


@dataclass(frozen=True)
class BladeMode:
    """First flapwise or edgewise mode of one blade, clamped at the root, shape scaled to unit
    tip deflection.

    Edge: with the rotor's rotation psi and the modal coordinate q (tip edge deflection, m) the
    blade's kinetic energy is 1/2 (J_b psi'^2 + 2 c psi' q' + m q'^2), J_b = sum m_i r_i^2 + sum J_i.
    Flap: with the root's fore-aft translation x, 1/2 (m_b x'^2 + 2 c x' q' + m q'^2), m_b = sum m_i.

    Attributes
    ----------
    frequency_hz : float
        Clamped natural frequency at ``rotor_speed`` (centrifugal stiffening and spin softening).
    modal_mass : float (kg); stiffness : float (N/m); damping : float (N s/m)
        phi^T M phi, phi^T K phi, phi^T D phi.
    coupling : float (kg m for edge, kg for flap)
        Edge: c = sum m_i r_i phi_w,i + sum J_i phi_theta,i, the coupling with rotation; flap:
        c = sum m_i phi_w,i, the coupling with the root's translation.
    shape : (n,) array (-)
        In-plane deflection of the section centres per unit tip deflection.
    shape_full : (2n,) array
        The shape on the beam's (w_1, theta_1, ...) degrees of freedom.
    radius : (n,) array (m)
        Radii of the section centres.
    mass_matrix : (2n, 2n) array
        The beam's lumped mass matrix (to project deflections onto the mode).
    rotor_speed : float (rad/s)
    family : {"flap", "edge"}
    """

    frequency_hz: float
    modal_mass: float
    stiffness: float
    damping: float
    coupling: float
    shape: np.ndarray
    shape_full: np.ndarray
    radius: np.ndarray
    mass_matrix: np.ndarray
    rotor_speed: float
    family: str

    @property
    def projection(self) -> np.ndarray:
        """Row (2n,) that maps nodal deflections (or velocities) relative to the rigid motion onto
        the modal coordinate (m of tip deflection): phi^T M / m, mass-weighted."""
        return self.shape_full @ self.mass_matrix / self.modal_mass


def blade_mode(turbine: Turbine, family: str, rotor_speed: float, sections: int | None = None) -> BladeMode:
    """The blade's first ``family`` ("flap" or "edge") mode at ``rotor_speed`` (rad/s) as a
    :class:`BladeMode` (centrifugal stiffening; spin softening in the edgewise direction)."""
    if family not in ("flap", "edge"):
        raise ParameterError(f"blade_mode: family '{family}' is not known; expected 'flap' or 'edge'")
    s = blade_structure(turbine.blade, sections)
    mesh = s.edge if family == "edge" else s.flap
    M, K, D = classical_matrices(mesh, rotor_speed, spin_softening=family == "edge")
    _, _, shapes = modes_from_matrices(M, K, D)
    h_tip = 0.5 * s.params.length[-1]   # the tip beyond the last section centre (blade_component's tip output)
    phi = shapes[:, 0] / (shapes[-2, 0] + h_tip * shapes[-1, 0])
    m_q, k_q, d_q = phi @ M @ phi, phi @ K @ phi, phi @ D @ phi
    if family == "edge":
        coupling = float(np.sum(mesh.mass * mesh.radius * phi[0::2]) + np.sum(mesh.rotary * phi[1::2]))
    else:
        coupling = float(np.sum(mesh.mass * phi[0::2]))
    return BladeMode(frequency_hz=float(np.sqrt(k_q / m_q) / (2 * np.pi)), modal_mass=float(m_q), stiffness=float(k_q),
                     damping=float(d_q), coupling=coupling, shape=phi[0::2].copy(), shape_full=phi.copy(),
                     radius=mesh.radius.copy(), mass_matrix=M, rotor_speed=float(rotor_speed), family=family)


def modal_tower_component(turbine: Turbine, top_mass: float, top_inertia: float, sections: int | None = None,
                          name: str = "tower", carried_mass: float = 0.0, top_static_moment: float = 0.0,
                          lever: float = 0.0) -> Component:
    """First fore-aft mode of the lumped tower (clamped base, top body), one degree of freedom.

    ``top_static_moment`` (kg m): the top body's m h (:func:`~.tower.tower_structure`); ``lever`` (m):
    the height above the top of the point the port moves (the rotor's apex): per unit top
    deflection it moves kappa = 1 + lever phi'(top), and its force enters the mode as kappa F.
    ``carried_mass`` (kg): a mass at that point, part of ``top_mass`` (which sets the mode shape),
    whose inertia another component bonded to the port carries; kappa^2 times it is subtracted from
    the modal mass (the shape is 1 at the top) and its part from the inertia moment of the force
    summation.

    States: ``fa.x_top`` (m) top deflection, ``fa.v_top`` (m/s). Port ``top_fa_force``: effort in
    ``top_fa.force`` (N, at the lever's point), flow out ``apex_fa.v`` (kappa v). The modal mass,
    stiffness and damping are those of the full beam's first mode with its shape scaled to unit top
    deflection. Outputs ``top_fa.v``, ``top_fa.deflection``, ``top_fa.acceleration`` and
    ``base_fa.moment`` (N m, ON the tower from the foundation, by force summation: the force at its
    height and the inertia forces of the modal motion, exact in statics).
    """
    st = tower_structure(turbine.tower, top_mass, top_inertia, sections, top_static_moment=top_static_moment)
    M, K, D = classical_matrices(st.fa)
    _, _, shapes = modes_from_matrices(M, K, D)
    phi = shapes[:, 0] / shapes[-2, 0]
    m_star, k_star, d_star = phi @ M @ phi, phi @ K @ phi, phi @ D @ phi
    kappa = 1.0 + lever * float(phi[-1])
    if not (np.isfinite(carried_mass) and 0.0 <= carried_mass * kappa**2 < m_star):
        raise ParameterError(f"modal_tower_component: carried_mass must be in [0, {m_star / kappa**2:.4g}) kg (the modal "
                             f"mass over the lever's kappa^2, {kappa**2:.4g}), got {carried_mass}")
    m_eff = m_star - carried_mass * kappa**2
    x, v, F = ca.SX.sym("x"), ca.SX.sym("v"), ca.SX.sym("F")
    acc = (kappa * F - k_star * x - d_star * v) / m_eff
    # force summation about the base: the force at its height, the inertia of every node in the mode
    height = float(st.fa.x[-1])
    inertia = M @ phi
    inertia_moment = float(np.sum(inertia[0::2] * st.fa.x) + np.sum(inertia[1::2]))
    inertia_moment -= carried_mass * kappa * (height + lever)
    base_moment = -(F * (height + lever) - inertia_moment * acc)
    return make_component(
        name, states=[Signal("fa.x_top", "m", "tower-top fore-aft deflection", role="tower_top_fa_deflection",
                             family="tower_fa"),
                      Signal("fa.v_top", "m/s", "tower-top fore-aft velocity", role="tower_top_fa_velocity",
                             family="tower_fa")],
        x=ca.vertcat(x, v), ode=ca.vertcat(v, acc), inputs=[Signal("top_fa.force", "N")], u=F,
        outputs=[Signal("top_fa.v", "m/s", role="tower_top_fa_velocity"), Signal("top_fa.deflection", "m", role="tower_top_fa"),
                 Signal("top_fa.acceleration", "m/s^2", role="tower_top_acc"),
                 Signal("base_fa.moment", "N*m", role="tower_base_moment"),
                 Signal("apex_fa.v", "m/s", "velocity of the lever's point (the rotor's apex)")],
        y=ca.vertcat(v, x, acc, base_moment, kappa * v),
        ports=[Port("top_fa_force", "top_fa.force", "apex_fa.v", "effort")],
        energy=0.5 * m_eff * v**2 + 0.5 * k_star * x**2, dissipation=d_star * v**2,
        meta={"modal_mass": float(m_star), "carried_mass": float(carried_mass), "modal_stiffness": float(k_star),
              "modal_damping": float(d_star),
              "base_moment_inertia": inertia_moment, "height": float(st.fa.x[-1]),
              "frequency_hz": float(np.sqrt(k_star / m_star) / (2 * np.pi))},
    )
