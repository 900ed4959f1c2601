"""Blade, tower and hub components: the paper's blade check, power balance, consistency."""
import tomllib
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from wecs_ocp.errors import ParameterError
from wecs_ocp.model.structure.beam import classical_matrices, rod_classical_matrices
from wecs_ocp.model.structure.blade import blade_component, blade_modes, blade_structure, refine_blade
from wecs_ocp.model.structure.hub import hub_component
from wecs_ocp.model.structure.tower import tower_component, tower_modes, tower_structure
from wecs_ocp.parameters import with_changes

REF = tomllib.loads((Path(__file__).parents[1] / "data" / "structural_references.toml").read_text())


def steady_state(comp, u):
    """Equilibrium of a linear component for constant inputs: solve ode(x) = 0."""
    x = ca.SX.sym("x", comp.x.shape[0])
    f = comp.function(x, ca.DM.zeros(comp.z.shape[0]), u)[0]
    A = ca.Function("A", [x], [ca.jacobian(f, x)])(np.zeros(comp.x.shape[0]))
    b = ca.Function("b", [x], [f])(np.zeros(comp.x.shape[0]))
    return -np.linalg.solve(np.array(A), np.array(b).ravel())


def test_paper_blade_root_torque(turbine):
    """Paper Fig. 15: 100 N on each section's CG gives 3510 N m at the root."""
    comp = blade_component(blade_structure(turbine.blade))
    u = np.zeros(comp.u.shape[0])
    for i in range(1, 4):
        u[comp.index("u", f"s{i}.f_tangential")] = REF["blade_torque"]["force_n"]
    x = steady_state(comp, u)
    y = comp.evaluate(x, u=u)["y"]
    torque_on_hub = -y[comp.index("y", "root_edge.moment")]
    assert torque_on_hub == pytest.approx(REF["blade_torque"]["torque_nm"], rel=REF["blade_torque"]["tolerance_rel"])
    assert -y[comp.index("y", "root_edge.force")] == pytest.approx(300.0)
    assert y[comp.index("y", "tip.edge_deflection")] > 0.0   # bends the way the force pushes


@pytest.mark.parametrize("sections", [3, 8])
def test_blade_power_balance(turbine, rng, sections, power_balance_error):
    comp = blade_component(blade_structure(turbine.blade, sections))
    assert power_balance_error(comp, rng) < 1e-9


def test_tower_and_hub_power_balance(turbine, rng, power_balance_error):
    tower = tower_component(tower_structure(turbine.tower, turbine.tower_top_mass, turbine.tower_top_inertia, 5))
    assert power_balance_error(tower, rng) < 1e-9
    hub = hub_component(with_changes(turbine, blade={"hub_radius": 1.2}))
    assert power_balance_error(hub, rng) < 1e-9


def test_tower_top_body_offset_and_hub_lever_keep_the_power_balance(turbine, rng, power_balance_error):
    """A top body with its centre of mass 2 m above the top (the static moment in the mass matrix), the
    overturning of a weight above it (P-delta) and the hub on a 2.4 m lever: stored energy, port power and
    dissipation still balance."""
    m, J = turbine.tower_top_mass, turbine.tower_top_inertia
    tower = tower_component(tower_structure(turbine.tower, m, J, 5, p_delta_g=9.81, top_static_moment=2.0 * m,
                                            weight_static_moment=2.5 * m))
    assert power_balance_error(tower, rng) < 1e-9
    lever = with_changes(turbine, blade={"hub_radius": 1.2}, geometry={"tower_top_to_shaft": 2.4})
    hub = hub_component(lever)
    assert power_balance_error(hub, rng) < 1e-9


def test_a_centre_of_mass_the_inertia_cannot_hold_is_refused(turbine):
    m = turbine.tower_top_mass
    with pytest.raises(ParameterError, match="needs m J > s"):
        tower_structure(turbine.tower, m, 0.5 * m * 2.0**2, 5, top_static_moment=2.0 * m)


def test_component_matches_classical_modes(turbine):
    """The bond-graph states (velocities, deformations) and the nodal matrices are one model:
    the component's state matrix has exactly the eigenvalues of the clamped nodal matrices."""
    s = blade_structure(turbine.blade, 6)
    comp = blade_component(s)
    omega = 5.0
    u = np.zeros(comp.u.shape[0])
    u[comp.index("u", "omega")] = omega
    x = ca.SX.sym("x", comp.x.shape[0])
    A = np.array(ca.Function("A", [x], [ca.jacobian(comp.function(x, ca.DM(), u)[0], x)])(np.zeros(comp.x.shape[0])))
    eig = np.linalg.eigvals(A)
    reference = []
    for M, K, D in (classical_matrices(s.flap, omega), classical_matrices(s.edge, omega, spin_softening=True),
                    rod_classical_matrices(s.torsion)):
        n = M.shape[0]
        Minv = np.linalg.inv(M)
        reference.append(np.linalg.eigvals(np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ D]])))
    reference = np.concatenate(reference)
    assert len(reference) == len(eig)
    for lam in reference:
        assert np.min(np.abs(eig - lam)) < 1e-6 * max(abs(lam), 1.0)


def test_tower_component_with_an_offset_body_matches_its_nodal_matrices(turbine):
    """The tower's ODE (the top node's 2 x 2 mass block solved in closed form, the weight's overturning on
    its rotation) and the nodal matrices with the static moment: the same eigenvalues."""
    m, J = turbine.tower_top_mass, turbine.tower_top_inertia
    s = tower_structure(turbine.tower, m, J, 6, p_delta_g=9.81, top_static_moment=1.5 * m, weight_static_moment=2.0 * m)
    comp = tower_component(s)
    x = ca.SX.sym("x", comp.x.shape[0])
    u = np.zeros(comp.u.shape[0])
    A = np.array(ca.Function("A", [x], [ca.jacobian(comp.function(x, ca.DM(), u)[0], x)])(np.zeros(comp.x.shape[0])))
    eig = np.linalg.eigvals(A)
    for mesh in (s.fa, s.ss):
        M, K, D = classical_matrices(mesh)
        n = M.shape[0]
        Minv = np.linalg.inv(M)
        for lam in np.linalg.eigvals(np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ D]])):
            assert np.min(np.abs(eig - lam)) < 1e-6 * max(abs(lam), 1.0)


def test_masses(turbine):
    s = blade_structure(turbine.blade)
    assert s.total_mass == pytest.approx(turbine.blade.total_mass)
    assert blade_structure(turbine.blade, 17).total_mass == pytest.approx(turbine.blade.total_mass)
    assert refine_blade(turbine.blade, 17).torsional_inertia.sum() == pytest.approx(turbine.blade.torsional_inertia.sum())
    ts = tower_structure(turbine.tower, 1000.0, 10.0, 9)
    assert ts.mesh.mass.sum() == pytest.approx(turbine.tower.mass.sum() + 1000.0)


def test_blade_frequencies_against_plausibility(turbine):
    """docs/paper.md (plausibility): non-rotating flap ~0.07 Hz, edge ~0.42 Hz."""
    r = blade_modes(turbine.blade, 40)
    f = dict(zip(r.names, r.frequencies_hz, strict=True))
    assert f["blade 1st flap"] == pytest.approx(0.07, rel=0.1)
    assert f["blade 1st edge"] == pytest.approx(0.42, rel=0.1)


def test_rotation_stiffens_flap_and_softens_edge_relative(turbine):
    f0, f50 = (dict(zip(r.names, r.frequencies_hz, strict=True)) for r in
               (blade_modes(turbine.blade, 20, 0.0), blade_modes(turbine.blade, 20, 50.0)))
    omega_hz = 50 / 60
    assert f50["blade 1st flap"] > 10 * f0["blade 1st flap"]            # centrifugal tension dominates
    assert f50["blade 1st flap"] > omega_hz                             # above 1P, as a rotating string
    k_flap = (f50["blade 1st flap"] ** 2 - f0["blade 1st flap"] ** 2) / omega_hz**2
    k_edge = (f50["blade 1st edge"] ** 2 - f0["blade 1st edge"] ** 2) / omega_hz**2
    assert k_edge == pytest.approx(k_flap - 1.0, abs=0.15)              # spin softening


def test_tower_frequency_against_plausibility(turbine):
    """docs/paper.md (plausibility): steel tower with a ~35 t top, first fore-aft near 0.95 Hz."""
    r = tower_modes(turbine, 40)
    assert set(r.names[:2]) == {"tower 1st fore-aft", "tower 1st side-side"}
    k = r.names.index("tower 1st fore-aft")
    assert r.frequencies_hz[k] == pytest.approx(0.95, rel=0.05)
    assert r.damping_ratios[k] == pytest.approx(0.01 * np.pi * r.frequencies_hz[k], rel=1e-6)  # R = mu K


def test_hub_kinematics(turbine):
    hub = hub_component(with_changes(turbine, blade={"hub_radius": 1.0}))
    u = np.zeros(hub.u.shape[0])
    y = hub.evaluate(np.array([2.0, 0.3]), u=u)["y"]
    assert y[hub.index("y", "b1_edge.v")] == pytest.approx(2.0)   # r_hub * Omega
    assert y[hub.index("y", "b2_edge.w")] == pytest.approx(2.0)
    assert y[hub.index("y", "psi2")] == pytest.approx(0.3 + 2 * np.pi / 3)


def test_reduced_components(turbine, rng, power_balance_error):
    from wecs_ocp.model.structure.reduced import modal_tower_component, rigid_rotor_inertia
    tower = modal_tower_component(turbine, turbine.tower_top_mass, turbine.tower_top_inertia, 24)
    modes = tower_modes(turbine, 24)
    assert tower.meta["frequency_hz"] == pytest.approx(modes.frequencies_hz[modes.names.index("tower 1st fore-aft")],
                                                       rel=1e-9)
    s = blade_structure(turbine.blade)
    expected = turbine.hub.inertia + 3 * (np.sum(np.array([928, 560, 207]) * np.array([3.9, 11.7, 19.5]) ** 2)
                                          + np.sum(s.edge.rotary))
    assert rigid_rotor_inertia(turbine) == pytest.approx(expected)
    assert power_balance_error(tower, rng) < 1e-9


def test_base_moment_sign(turbine):
    """A steady top force P on the tower: the foundation holds it with a moment -P H."""
    ts = tower_structure(turbine.tower, turbine.tower_top_mass, turbine.tower_top_inertia, 6)
    comp = tower_component(ts)
    u = np.zeros(comp.u.shape[0])
    u[comp.index("u", "top_fa.force")] = 1e4
    x = steady_state(comp, u)
    y = comp.evaluate(x, u=u)["y"]
    assert y[comp.index("y", "base_fa.moment")] == pytest.approx(-1e4 * turbine.tower.height, rel=1e-9)
    assert y[comp.index("y", "base_fa.force")] == pytest.approx(-1e4, rel=1e-9)
    from wecs_ocp.model.structure.reduced import modal_tower_component
    modal = modal_tower_component(turbine, turbine.tower_top_mass, turbine.tower_top_inertia, 6)
    xm = steady_state(modal, np.array([1e4]))
    ym = modal.evaluate(xm, u=np.array([1e4]))["y"]
    assert ym[modal.index("y", "base_fa.moment")] == pytest.approx(-1e4 * turbine.tower.height, rel=1e-9)
    assert ym[modal.index("y", "top_fa.deflection")] == pytest.approx(y[comp.index("y", "top_fa.deflection")], rel=0.05)


def test_blade_mode_is_the_blades_first_mode_and_rejects_an_unknown_family(turbine):
    """The collective blade modes of the MPC's model: the clamped blade's first flap and edge
    modes of :func:`blade_modes` (the same beam), scaled to unit tip deflection, their coupling
    with rigid motion bounded by the blade's own mass and inertia (Cauchy-Schwarz: c^2 <= m J)."""
    from wecs_ocp.errors import ParameterError
    from wecs_ocp.model.structure.reduced import blade_mode

    omega = 50 * np.pi / 30
    ref = blade_modes(turbine.blade, rotor_speed_rpm=50.0)
    for family, rigid in (("flap", float(np.sum(turbine.blade.mass))), ("edge", None)):
        mode = blade_mode(turbine, family, omega)
        assert mode.frequency_hz == pytest.approx(ref.frequencies_hz[list(ref.names).index(f"blade 1st {family}")], rel=1e-9)
        tip = mode.shape_full[-2] + 0.5 * turbine.blade.length[-1] * mode.shape_full[-1]
        assert tip == pytest.approx(1.0)
        rigid_inertia = rigid if rigid is not None else float(mode.mass_matrix.diagonal()[0::2] @ mode.radius**2
                                                              + mode.mass_matrix.diagonal()[1::2].sum())
        assert 0 < mode.coupling**2 <= mode.modal_mass * rigid_inertia
        assert mode.projection @ mode.shape_full == pytest.approx(1.0)
    with pytest.raises(ParameterError, match="family 'torsion'"):
        blade_mode(turbine, "torsion", omega)
