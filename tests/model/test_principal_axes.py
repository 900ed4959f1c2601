"""Principal bending axes turning with pitch and twist (``principal_axes = "rotating"``).

A uniform blade (tests/data/uniform_cantilever_schema2.toml: EI_edge = 4 EI_flap, m = 300 kg/m,
L = 40 m, rigid in torsion) turned by a fixed angle keeps its principal (Euler-Bernoulli)
frequencies with its mode shapes along the turned axes; its static deflection under a load at a
section is the compliance tensor R diag(x^3 / 3 EI) R^T; the bending's moment on the pitch is
-dV/dtheta of that closed form; the power balance closes with the pitch changing; and the paper's
file keeps its uncoupled rotor-plane model.
"""
import math
import tomllib
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from wecs_ocp import load_turbine
from wecs_ocp.model.structure.blade import blade_component, blade_modes, blade_structure
from wecs_ocp.model.turbine import build_model
from wecs_ocp.parameters import with_changes

DATA = Path(__file__).resolve().parents[1] / "data"
BETA1 = tomllib.loads((DATA / "structural_references.toml").read_text())["cantilever"]["beta_L"][0]
EI_FLAP, EI_EDGE, MASS, LENGTH = 1e9, 4e9, 300.0, 40.0
SECTIONS = 24
THETA = math.radians(20.0)


def turned(theta: float, twist_share: float = 1.0, sections: int = SECTIONS):
    """The uniform blade with principal axes turned by ``twist_share * theta`` of structural twist (rotating axes)."""
    t = load_turbine(DATA / "uniform_cantilever_schema2.toml")
    n = t.blade.n_sections
    t = with_changes(t, blade={"principal_axes": "rotating", "structural_twist": np.full(n, twist_share * theta)})
    return blade_structure(t.blade, sections)


def euler_bernoulli_hz(EI: float) -> float:
    return BETA1**2 * math.sqrt(EI / (MASS * LENGTH**4)) / (2 * math.pi)


def test_a_turned_blade_keeps_its_principal_frequencies_along_the_turned_axes():
    """Parked modes with the structural twist theta: the principal frequencies (within the lumped mesh's
    +6.2e-5 at 24 sections, as the untwisted blade's), the flap mode's tip moving at theta to the
    out-of-plane direction (edge / flap = tan theta), the edge mode's at theta to the rotor plane
    (flap / edge = -tan theta)."""
    s = turned(THETA)
    r = blade_modes(s.params)
    f = dict(zip(r.names, r.frequencies_hz, strict=True))
    tip = len(s.flap.x)
    for family, EI, ratio in (("flap", EI_FLAP, math.tan(THETA)), ("edge", EI_EDGE, -math.tan(THETA))):
        assert f[f"blade 1st {family}"] == pytest.approx(euler_bernoulli_hz(EI), rel=7e-5)
        phi = r.shapes[:, r.names.index(f"blade 1st {family}")]
        out_of_plane, in_plane = phi[r.dof_names.index(f"flap.w{tip}")], phi[r.dof_names.index(f"edge.w{tip}")]
        if family == "flap":
            assert in_plane / out_of_plane == pytest.approx(ratio, rel=1e-9)
        else:
            assert out_of_plane / in_plane == pytest.approx(ratio, rel=1e-9)


def _state_matrix(comp, u):
    x = ca.SX.sym("x", comp.x.shape[0])
    f = comp.function(x, ca.DM.zeros(comp.z.shape[0]), u)[0]
    return np.array(ca.Function("A", [x], [ca.jacobian(f, x)])(np.zeros(comp.x.shape[0])))


def _inputs(comp, **values):
    u = np.zeros(comp.u.shape[0])
    for k, v in values.items():
        u[comp.index("u", k.replace("__", "."))] = v
    return u


def test_the_dynamic_model_turned_by_pitch_has_the_principal_frequencies():
    """The component's eigenvalues with the pitch input theta and no twist: |lambda| of the two lowest
    bending pairs are the principal frequencies (classical damping: |lambda| = omega_n)."""
    comp = blade_component(turned(THETA, twist_share=0.0))
    lam = np.linalg.eigvals(_state_matrix(comp, _inputs(comp, pitch=THETA)))
    hz = np.sort(np.abs(lam[lam.imag > 0])) / (2 * math.pi)
    assert hz[0] == pytest.approx(euler_bernoulli_hz(EI_FLAP), rel=7e-5)
    assert hz[1] == pytest.approx(2 * euler_bernoulli_hz(EI_FLAP), rel=7e-5)   # EI_edge = 4 EI_flap: twice


def _compliance(theta: float, x: float) -> np.ndarray:
    """R diag(x^3 / 3 EI_flap, x^3 / 3 EI_edge) R^T, rotor-plane frame (o, i), flap axis (cos, sin)."""
    c, s = math.cos(theta), math.sin(theta)
    R = np.array([[c, -s], [s, c]])
    return R @ np.diag([x**3 / (3 * EI_FLAP), x**3 / (3 * EI_EDGE)]) @ R.T


def _static(comp, u):
    A = _state_matrix(comp, u)
    b = np.array(comp.function(np.zeros(comp.x.shape[0]), ca.DM(), u)[0]).ravel()
    x = -np.linalg.solve(A, b)
    return comp.evaluate(x, u=u)["y"]


@pytest.mark.parametrize("load", [(1.0e4, 0.0), (0.0, 1.0e4), (3.0e3, -7.0e3)])
def test_a_static_load_on_the_turned_cantilever_bends_it_by_the_compliance_tensor(load):
    """Load F at the last section (x = L - h/2 from the root), 12 degrees of structural twist plus 8 of
    pitch: its deflection in both directions is R diag(x^3 / 3 EI) R^T F (exact for the Hermite beam
    under nodal loads); the root moment ON the blade about the pitch axis is dV/dtheta = -1/2 F^T C'(theta) F."""
    s = turned(math.radians(12.0))
    comp = blade_component(s)
    n, x = s.n, float(s.flap.x[-1])
    theta = math.radians(20.0)
    y = _static(comp, _inputs(comp, pitch=math.radians(8.0), **{f"s{n}__f_axial": load[0], f"s{n}__f_tangential": load[1]}))
    q = np.array([y[comp.index("y", f"s{n}.flap_deflection")], y[comp.index("y", f"s{n}.edge_deflection")]])
    F = np.array(load)
    np.testing.assert_allclose(q, _compliance(theta, x) @ F, rtol=1e-9, atol=1e-12 * np.max(np.abs(q)))
    h = 1e-6
    dC = (_compliance(theta + h, x) - _compliance(theta - h, x)) / (2 * h)
    assert y[comp.index("y", "root_tors.moment")] == pytest.approx(-0.5 * F @ dC @ F, rel=1e-6)


@pytest.mark.parametrize("name", ["uniform", "khaouch2016_consistent", "nrel5mw"])
def test_power_balance_with_the_pitch_turning_the_axes(name, rng, power_balance_error):
    """dH/dt = ports + modulation - dissipation on random states with the pitch changing at the root's rate
    (rigid torsion: the uniform blade and the NREL 5 MW; flexible torsion: the consistent 750 kW)."""
    blade = turned(THETA, sections=6).params if name == "uniform" else load_turbine(name).blade
    comp = blade_component(blade_structure(blade, 6))
    assert comp.integrated == (("pitch", "root_tors.w"),)
    assert power_balance_error(comp, rng) < 1e-9


def test_the_bending_moment_on_the_pitch_is_what_closes_the_balance(rng):
    """A state with the pitch rate alone (no deformation rates, no velocities): the bent blade's strain
    energy changes at dV/dtheta * pitch rate, and all of it enters through the root's pitch port."""
    comp = blade_component(turned(THETA, sections=6))
    x = np.zeros(comp.x.shape[0])
    d = [i for i, s in enumerate(comp.states) if s.name.startswith(("flap.d", "flap.phi", "edge.d", "edge.phi"))]
    x[d] = 0.01 * rng.normal(size=len(d))
    u = _inputs(comp, root_tors__w=0.1, pitch=0.3)
    dhdt, ports, mod, diss = (float(v) for v in comp.balance_function(x, np.zeros(0), u, np.zeros(comp.u.shape[0])))
    moment = comp.evaluate(x, u=u)["y"][comp.index("y", "root_tors.moment")]
    assert abs(dhdt) > 0 and mod == 0 and diss == 0
    assert ports == pytest.approx(moment * 0.1, rel=1e-12) and dhdt == pytest.approx(ports, rel=1e-9)


def test_the_assembled_turbine_closes_its_energy_balance_with_the_pitch_turning_bent_blades():
    """The NREL 5 MW (6 sections, no aerodynamics, gravity bending the blades at rest) with second-order actuators
    (ROSCO's PA_CornerFreq 3.14 rad/s, PA_Damping 0.707: a drive whose rate turns the blades) on a 0.3 rad pitch
    ramp: dH/dt = external power - dissipation over the run, with the bending's moment on the pitch carrying
    a large share (measured: -2437 J of the 5898 J external work, balance 2.2e-7)."""
    from dataclasses import replace

    from wecs_ocp import wind
    from wecs_ocp.parameters import SecondOrderPitchParams
    from wecs_ocp.simulate import SimulationOptions, energy_balance_error, simulate

    t = load_turbine("nrel5mw")
    p = t.pitch
    lag = SecondOrderPitchParams(natural_frequency=3.14, damping_ratio=0.707, pitch_min=p.pitch_min, pitch_max=p.pitch_max,
                                 pitch_rate_limit=p.pitch_rate_limit)
    m = build_model(replace(t, pitch=lag), "dq", sections=6, aero="none")
    ramp = wind.step(0.0, 0.3, 0.2, 2.0, rise=1.0)
    r = simulate(m.dae, 2.0, np.zeros(m.dae.n_x), {"wind": 0.0, "generator_torque_ref": 0.0,
                                                    **dict.fromkeys(m.pitch_inputs(), ramp)},
                 dt=0.01, options=SimulationOptions(rtol=1e-8, atol=1e-8))
    assert r.meta["complete"] and r["pitch1.pitch"][-1] == pytest.approx(0.25, abs=0.01)
    work = sum(np.trapezoid(r[f"blade{b}.root_tors.moment"] * r[f"pitch{b}.rate"], r.t) for b in (1, 2, 3))
    assert abs(work) > 0.2 * abs(r["energy.external"][-1])
    assert energy_balance_error(r) < 1e-5


def test_the_papers_file_keeps_the_uncoupled_rotor_plane_model(turbine):
    """khaouch2016 says "rotor-plane": its DAE has the states, inputs and equations of the model built with
    "rotor-plane" explicitly, and its dq trim at 16 m/s the pitch measured before the option existed
    (0.2277804867434483 rad); the "rotating" model's blades take the pitch and trim elsewhere."""
    from wecs_ocp.linear.trim import operating_point

    assert turbine.blade.principal_axes == "rotor-plane"
    paper, plane, rotating = (build_model(t, "dq") for t in (
        turbine, with_changes(turbine, blade={"principal_axes": "rotor-plane"}),
        with_changes(turbine, blade={"principal_axes": "rotating"})))
    assert paper.dae.state_names == plane.dae.state_names == rotating.dae.state_names
    assert paper.dae.input_names == plane.dae.input_names
    assert "blade1.pitch" not in paper.dae.output_names and "blade1.pitch" in rotating.dae.output_names
    rng = np.random.default_rng(3)
    x = rng.normal(size=paper.dae.n_x) * 1e-3
    z = rng.normal(size=paper.dae.n_z)
    u = np.zeros(paper.dae.n_u)
    u[paper.dae.input_names.index("wind")] = 10.0
    f_paper, f_plane, f_rot = (np.array(m.dae.function(0.0, x, z, u, [])[0]).ravel() for m in (paper, plane, rotating))
    np.testing.assert_array_equal(f_paper, f_plane)
    assert np.max(np.abs(f_rot - f_paper)) > 1e-6 * np.max(np.abs(f_paper))
    op = operating_point(paper, 16.0)
    assert op.pitch == pytest.approx(0.2277804867434483, rel=1e-12)
    assert operating_point(plane, 16.0).pitch == op.pitch
    assert abs(operating_point(rotating, 16.0).pitch - op.pitch) > 0.01


@pytest.mark.parametrize("pitch_deg", [0.0, 20.0])
def test_the_rotary_inertias_left_per_plane_move_the_frequencies_below_1e_4(pitch_deg):
    """The consistent 750 kW blade (24 sections; material form: the rotary inertias split 1:50 between the
    planes): rotating them with the axes as well (R diag(J_f, J_e) R^T on the slopes of each node, a full
    mass matrix, scipy's generalised eigensolver) moves the first three frequencies by < 1e-4
    (measured at 20 degrees: 2.1e-5, -8.8e-6, 6.7e-5)."""
    from scipy.linalg import eigh

    from wecs_ocp.model.structure.beam import coupled_classical_matrices

    s = blade_structure(load_turbine("khaouch2016_consistent").blade, 24)
    pitch = math.radians(pitch_deg)
    M, K, _ = coupled_classical_matrices(s.flap, s.edge, s.axes + pitch)
    theta = s.params.principal_twist + pitch
    c, sn, n = np.cos(theta), np.sin(theta), s.n
    Mr = M.copy()
    for i in range(n):
        a, b = 2 * i + 1, 2 * n + 2 * i + 1
        jf, je = s.flap.rotary[i], s.edge.rotary[i]
        Mr[a, a], Mr[b, b] = jf * c[i] ** 2 + je * sn[i] ** 2, jf * sn[i] ** 2 + je * c[i] ** 2
        Mr[a, b] = Mr[b, a] = (jf - je) * sn[i] * c[i]
    f0, f1 = (np.sqrt(eigh(K, m, eigvals_only=True)[:3]) for m in (M, Mr))
    assert np.all(np.abs(f1 / f0 - 1) < 1e-4)


def test_above_rated_the_trim_passes_a_pitch_0_point_the_drives_cannot_hold():
    """The consistent 750 kW with voltage-driven pitch motors, stalled at pitch 0: at 14.84 m/s the blade
    at 120 deg azimuth (gravity edgewise, 5 m of flapwise tip deflection) needs 59.85 A of its 60 A drive to
    hold the bending's moment on the pitch, and above that pitch 0 has no steady state; the scheduled trim
    from the point below goes to the rated-power pitch (measured 9.626 deg at 18 m/s)."""
    from wecs_ocp.errors import TrimError
    from wecs_ocp.linear.surface import preset_model
    from wecs_ocp.linear.trim import operating_point, steady_state

    t = load_turbine("khaouch2016_consistent")
    m = preset_model(t, "dq", pitch_input="voltage")
    op = steady_state(m, 14.84, 0.0, guess=steady_state(m, 14.0, 0.0))
    assert op.value("pitch2.current") == pytest.approx(-59.85, abs=0.01) and t.pitch.current_limit == 60.0
    with pytest.raises(TrimError):
        steady_state(m, 15.0, 0.0, guess=op)
    rated = operating_point(m, 18.0, guess=operating_point(m, 13.0))
    assert rated.value(m.signals["electrical_power"]) == pytest.approx(t.turbine.rated_power, rel=1e-6)
    assert math.degrees(rated.pitch) == pytest.approx(9.626, abs=1e-3)
