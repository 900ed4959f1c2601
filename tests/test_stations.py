"""Stations to sections (wecs_ocp.turbine_file.stations) and the structure a schema-2 file builds.

The integrals are checked against closed forms for piecewise-linear station data; the uniform
blade and tower of tests/data/uniform_cantilever_schema2.toml against the Euler-Bernoulli
cantilever (Blevins 1979, Table 8-1), the tower with its top body by the frequency determinant of
a cantilever carrying a tip mass and rotary inertia.
"""
import math
import tomllib
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

from wecs_ocp.model.structure.blade import blade_component, blade_modes, blade_structure, refine_blade
from wecs_ocp.model.structure.tower import tower_modes
from wecs_ocp.parameters import load_turbine
from wecs_ocp.turbine_file.stations import (
    airfoil_blend,
    dominant_airfoil,
    equal_sections,
    midspan_values,
    section_compliance_means,
    section_first_moments,
    section_totals,
    segment_rotary_inertia,
)

DATA = Path(__file__).resolve().parent / "data"
UNIFORM = DATA / "uniform_cantilever_schema2.toml"
REF = tomllib.loads((DATA / "structural_references.toml").read_text())["cantilever"]
BETA1 = REF["beta_L"][0]

# piecewise-linear stations, unevenly spaced, with a jump in slope between every pair
X = np.array([0.0, 0.7, 1.9, 2.0, 4.4, 6.1, 10.0])
F = np.array([700.0, 650.0, 420.0, 400.0, 380.0, 150.0, 40.0])


def _exact_piecewise(x, f, a, b, power):
    """Integral of f x^power over [a, b], piece by piece in closed form (f = p + q x on each piece)."""
    total = 0.0
    for x0, x1, f0, f1 in zip(x[:-1], x[1:], f[:-1], f[1:], strict=True):
        lo, hi = max(a, x0), min(b, x1)
        if hi <= lo:
            continue
        q = (f1 - f0) / (x1 - x0)
        p = f0 - q * x0
        k = power + 1
        total += p * (hi**k - lo**k) / k + q * (hi ** (k + 1) - lo ** (k + 1)) / (k + 1)
    return total


@pytest.mark.parametrize("n", [1, 3, 7, 20])
def test_mass_and_first_moment_are_exact_for_piecewise_linear_data(n):
    edges = equal_sections(X[-1], n)
    assert np.sum(section_totals(X, F, edges)) == pytest.approx(_exact_piecewise(X, F, 0.0, 10.0, 0), rel=1e-13)
    assert np.sum(section_first_moments(X, F, edges, origin=1.5)) == pytest.approx(
        _exact_piecewise(X, F, 0.0, 10.0, 1) + 1.5 * _exact_piecewise(X, F, 0.0, 10.0, 0), rel=1e-13)
    for k, (a, b) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
        assert section_totals(X, F, edges)[k] == pytest.approx(_exact_piecewise(X, F, a, b, 0), rel=1e-12)
        assert section_first_moments(X, F, edges)[k] == pytest.approx(_exact_piecewise(X, F, a, b, 1), rel=1e-12)


def test_a_uniform_beams_sections_equal_its_stations():
    x, f = np.array([0.0, 3.0, 8.0]), np.full(3, 2.5e9)
    edges = equal_sections(8.0, 5)
    h = 8.0 / 5
    assert section_totals(x, f, edges) == pytest.approx(np.full(5, 2.5e9 * h), rel=1e-14)
    assert section_compliance_means(x, f, edges) == pytest.approx(f[0], rel=1e-14)
    assert midspan_values(x, f, edges) == pytest.approx(f[0], rel=1e-14)
    # the rotary inertia of a uniform segment about its centre: integral of f (x - x_c)^2 = f h^3 / 12
    assert segment_rotary_inertia(section_totals(x, f, edges), np.diff(edges)) == pytest.approx(
        np.full(5, 2.5e9 * h**3 / 12), rel=1e-12)


def test_the_compliance_mean_of_a_linear_stiffness_is_its_logarithmic_mean():
    """h / integral dx / (e0 + (e1 - e0) x / h) = (e1 - e0) / ln(e1 / e0)."""
    e0, e1 = 4e9, 1e9
    edges = equal_sections(2.0, 1)
    assert section_compliance_means(np.array([0.0, 2.0]), np.array([e0, e1]), edges)[0] == pytest.approx(
        (e1 - e0) / math.log(e1 / e0), rel=1e-13)


def test_airfoil_blend_is_linear_in_span_and_merges_names():
    span, names = np.array([0.0, 10.0, 20.0, 30.0]), ["A", "B", "C", "C"]
    blend = airfoil_blend(span, names, np.array([0.0, 10.0, 25.0, 30.0]))
    assert blend[0] == (("A", 0.5), ("B", 0.5))            # centre 5: halfway between A and B
    assert blend[1] == (("B", 0.25), ("C", 0.75))          # centre 17.5
    assert blend[2] == (("C", 1.0),)                       # centre 27.5: both stations are C
    for sec in blend:
        assert sum(w for _, w in sec) == pytest.approx(1.0, abs=1e-15)
    assert dominant_airfoil(span, names, 14.0) == "B" and dominant_airfoil(span, names, 16.0) == "C"


@pytest.fixture(scope="module")
def uniform():
    return load_turbine(UNIFORM)


def test_the_uniform_files_sections(uniform):
    b, tw = uniform.blade, uniform.tower
    assert b.n_sections == 12 and b.length == pytest.approx(np.full(12, 40.0 / 12))
    assert b.total_mass == pytest.approx(300.0 * 40.0, rel=1e-14)
    # the lumped first moment about the rotor axis: exact for a uniform blade (hub radius 1 m)
    assert np.sum(b.mass * b.section_radius) == pytest.approx(300.0 * ((41.0**2 - 1.0) / 2), rel=1e-14)
    assert b.EI_flap == pytest.approx(1e9) and b.EI_edge == pytest.approx(4e9) and b.rigid_torsion
    # rotary inertia of a uniform section about its centre: m h^2 / 12 (no cross-section rotary inertia given)
    assert b.rotary_flap == pytest.approx(b.mass * b.length**2 / 12, rel=1e-12)
    assert tw.height == pytest.approx(60.0) and tw.mass.sum() == pytest.approx(4000.0 * 60.0, rel=1e-14)
    assert (tw.EI_fa, tw.EI_ss) == (pytest.approx(2e11), pytest.approx(1.5e11))
    # chord and twist at mid-span, linear between the aero stations (3, 2, 1 m at 0, 20, 40 m)
    assert b.chord[0] == pytest.approx(3.0 - 40.0 / 24 / 20) and b.chord[-1] == pytest.approx(1.0 + 40.0 / 24 / 20)


def tmp_turbine(text):
    import tempfile
    p = Path(tempfile.mkdtemp()) / "t.toml"
    p.write_text(text.replace("../../wecs_ocp/data/naca4415_polar.csv", str(UNIFORM.parents[2] / "wecs_ocp" / "data"
                                                                              / "naca4415_polar.csv")))
    return load_turbine(p)


def _analytic_blade_hz(EI, m, L):
    return BETA1**2 * math.sqrt(EI / (m * L**4)) / (2 * math.pi)


@pytest.mark.parametrize("sections, tolerance", [(None, 3e-4), (24, 7e-5)])
def test_uniform_blade_first_bending_frequencies_are_euler_bernoulli(uniform, sections, tolerance):
    """Measured: +2.48e-4 at the file's 12 sections, +6.2e-5 at 24 (O(h^2), the lumped mesh)."""
    r = blade_modes(uniform.blade, sections)
    f = dict(zip(r.names, r.frequencies_hz, strict=True))
    for family, EI in (("flap", 1e9), ("edge", 4e9)):
        exact = _analytic_blade_hz(EI, 300.0, 40.0)
        assert f[f"blade 1st {family}"] == pytest.approx(exact, rel=tolerance)
        assert f[f"blade 1st {family}"] > exact                     # a lumped mesh converges from above here
    assert not any("torsion" in name for name in r.names)          # rigid in torsion: no GJ in the file


def test_modal_damping_ratios_make_stiffness_proportional_damping(uniform):
    """zeta_1 is the file's; R = mu K gives zeta_k = zeta_1 omega_k / omega_1."""
    r = blade_modes(uniform.blade)
    f = dict(zip(r.names, r.frequencies_hz, strict=True))
    z = dict(zip(r.names, r.damping_ratios, strict=True))
    for family, zeta in (("flap", 0.005), ("edge", 0.004)):
        assert z[f"blade 1st {family}"] == pytest.approx(zeta, rel=1e-9)
        ratio = f[f"blade 2nd {family}"] / f[f"blade 1st {family}"]
        assert z[f"blade 2nd {family}"] == pytest.approx(zeta * ratio, rel=1e-8)
    t = dict(zip(*(lambda m: (m.names, m.damping_ratios))(tower_modes(uniform)), strict=True))
    assert t["tower 1st fore-aft"] == pytest.approx(0.01, rel=1e-9) and t["tower 1st side-side"] == pytest.approx(0.01, rel=1e-9)


def _tip_body_lambda(alpha, beta):
    """First root of the cantilever with a tip mass M and rotary inertia J (alpha = M/(mL), beta = J/(mL^3)).

    w = A (cosh - cos) + B (sinh - sin) clamped at x = 0; at the tip EI w''' = -M omega^2 w and
    EI w'' = J omega^2 w', with omega^2 m L^4 / EI = lambda^4.
    """
    def det(lam):
        c, s, ch, sh = math.cos(lam), math.sin(lam), math.cosh(lam), math.sinh(lam)
        w, w1 = (ch - c, sh - s), (lam * (sh + s), lam * (ch - c))
        w2, w3 = (lam**2 * (ch + c), lam**2 * (sh + s)), (lam**3 * (sh - s), lam**3 * (ch + c))
        r1 = [w3[k] + alpha * lam**4 * w[k] for k in range(2)]
        r2 = [w2[k] - beta * lam**4 * w1[k] for k in range(2)]
        return r1[0] * r2[1] - r1[1] * r2[0]
    grid = np.linspace(0.05, BETA1, 400)
    vals = [det(g) for g in grid]
    k = next(i for i in range(len(grid) - 1) if np.sign(vals[i]) != np.sign(vals[i + 1]))
    return brentq(det, grid[k], grid[k + 1], xtol=1e-14)


def test_tip_body_determinant_reduces_to_the_references():
    assert _tip_body_lambda(0.0, 0.0) == pytest.approx(BETA1, rel=1e-8)
    assert _tip_body_lambda(1.0, 0.0) == pytest.approx(1.24792, rel=1e-5)  # Blevins (1979) Table 8-1, M/(mL) = 1


@pytest.mark.parametrize("sections, tolerance", [(None, 2e-4), (20, 5e-5)])
def test_uniform_tower_first_bending_frequencies_with_the_top_body(uniform, sections, tolerance):
    """Fore-aft and side-side from their own EI and their own rotary inertia of the top body (tilt and
    roll); measured +1.61e-4 at the file's 10 sections, +4.0e-5 at 20."""
    m, H = 4000.0, 60.0
    r = tower_modes(uniform, sections)
    f = dict(zip(r.names, r.frequencies_hz, strict=True))
    for family, EI, J in (("fore-aft", 2e11, uniform.tower_top_inertia), ("side-side", 1.5e11, uniform.tower_top_roll_inertia)):
        lam = _tip_body_lambda(uniform.tower_top_mass / (m * H), J / (m * H**3))
        assert f[f"tower 1st {family}"] == pytest.approx(lam**2 * math.sqrt(EI / (m * H**4)) / (2 * math.pi), rel=tolerance)


def test_refining_a_stiffness_form_blade_keeps_mass_stiffness_and_blend(uniform):
    text = UNIFORM.read_text().replace("mass_per_length = { value = [300.0, 300.0, 300.0]",
                                       "mass_per_length = { value = [500.0, 100.0, 300.0]")
    kinked = tmp_turbine(text).blade
    for n in (7, 30, 100):
        assert refine_blade(kinked, n).total_mass == pytest.approx(kinked.total_mass, rel=1e-13)
        assert np.all(refine_blade(kinked, n).rotary_flap > 0)
    fine = refine_blade(uniform.blade, 30)
    assert fine.total_mass == pytest.approx(uniform.blade.total_mass, rel=1e-14)
    assert fine.EI_flap == pytest.approx(1e9, rel=1e-14)
    assert fine.rotary_edge == pytest.approx(fine.mass * fine.length**2 / 12, rel=1e-9)
    assert len(fine.section_airfoils) == 30 and fine.section_airfoils[0] == uniform.blade.section_airfoils[0]


def test_a_blade_rigid_in_torsion_turns_with_its_root_and_balances_the_section_moments(uniform):
    comp = blade_component(blade_structure(uniform.blade))
    assert not any(s.name.startswith("tors.") for s in comp.states)
    n = uniform.blade.n_sections
    u = np.zeros(len(comp.inputs))
    names = [s.name for s in comp.inputs]
    u[names.index("root_tors.w")] = 0.3
    moments = np.linspace(10.0, 120.0, n)
    for i in range(n):
        u[names.index(f"s{i + 1}.m_pitch")] = moments[i]
    f = ca.Function("y", [comp.x, comp.u], [comp.y])
    y = np.array(f(np.zeros(comp.x.numel()), u)).ravel()
    out = [s.name for s in comp.outputs]
    assert y[out.index("root_tors.moment")] == pytest.approx(-moments.sum(), rel=1e-14)
    assert [y[out.index(f"s{i}.w_pitch")] for i in range(1, n + 1)] == pytest.approx(np.full(n, 0.3))
    assert [y[out.index(f"s{i}.torsion")] for i in range(1, n + 1)] == pytest.approx(np.zeros(n))
