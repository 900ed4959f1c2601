"""The consistent variant of the paper's turbine (khaouch2016_consistent): it loads with its five
changes, trims over the operating range, and its blade modes are aerodynamically damped."""
import tomllib
from importlib import resources

import numpy as np
import pytest

from wecs_ocp import wind
from wecs_ocp.linear.campbell import campbell_wind
from wecs_ocp.linear.surface import preset_model
from wecs_ocp.linear.trim import operating_point
from wecs_ocp.parameters import SHIPPED_TURBINES, load_turbine
from wecs_ocp.scenarios import run
from wecs_ocp.simulate import energy_balance_error

WINDS = (8.0, 13.0, 18.0)


@pytest.fixture(scope="module", name="consistent")
def consistent_fixture():
    return load_turbine("khaouch2016_consistent")


@pytest.fixture(scope="module", name="campbell")
def campbell_fixture(consistent):
    """The Campbell data of ``wecs-ocp campbell --turbine khaouch2016_consistent --wind 8:18:5`` (its
    defaults: the dq preset, pitch motor voltages as inputs)."""
    return campbell_wind(preset_model(consistent, "dq", pitch_input="voltage"), WINDS)


def test_it_is_shipped_with_its_five_changes(consistent):
    paper = load_turbine("khaouch2016")
    assert SHIPPED_TURBINES["khaouch2016_consistent"] == "khaouch2016_consistent.toml"
    np.testing.assert_allclose(consistent.blade.E, 10 * paper.blade.E)
    np.testing.assert_allclose(consistent.blade.G, paper.blade.G)
    np.testing.assert_allclose(consistent.blade.G, consistent.blade.E / (2 * 1.3), rtol=1e-3)   # isotropic, nu = 0.3
    assert np.all(consistent.blade.J > consistent.blade.I_flap)   # a closed section: J above the smaller bending one
    assert consistent.blade.pitching_moment == "elastic-axis" and paper.blade.pitching_moment == "paper-eq39"
    assert consistent.blade.principal_axes == "rotating" and paper.blade.principal_axes == "rotor-plane"
    assert consistent.environment.gravity and not paper.environment.gravity


def test_every_other_value_is_the_papers():
    """The files differ in the values of blade.E, blade.J, blade.pitching_moment, blade.principal_axes and the
    gravity keys only."""
    folder = resources.files("wecs_ocp.data")
    paper, consistent = (tomllib.loads(folder.joinpath(f).read_text()) for f in (SHIPPED_TURBINES["khaouch2016"],
                                                                                 SHIPPED_TURBINES["khaouch2016_consistent"]))
    changed = {("blade", "E"), ("blade", "J"), ("blade", "pitching_moment"), ("blade", "principal_axes"),
               ("environment", "gravity"), ("environment", "g")}
    assert set(paper) == set(consistent)
    for table in paper:
        if not isinstance(paper[table], dict):
            continue
        assert set(consistent[table]) - set(paper[table]) <= {k for t, k in changed if t == table}
        for key, entry in paper[table].items():
            if (table, key) in changed:
                assert _value(consistent[table][key]) != _value(entry)
            else:
                assert _value(consistent[table][key]) == _value(entry), f"[{table}.{key}]"


def _value(entry):
    return entry["value"] if isinstance(entry, dict) and "value" in entry else entry


def test_it_trims_over_the_range(campbell):
    """A trimmed operating point at every wind, the rotor near its synchronous 50 rpm."""
    np.testing.assert_allclose(campbell.wind_m_s, WINDS)
    assert np.all(np.abs(campbell.rotor_speed_rpm - 50.0) < 1.0)


def test_the_assembled_blades_carry_their_weight(consistent):
    """In the assembled dq model at the 13 m/s trim, turning the rotor from psi = -90 deg to +90 deg
    (blade 1 horizontal, moving down, then up; cos(psi) = 0 both times, so the tension term is the
    same) changes each section's edgewise acceleration of blade 1 by 2 g and its flapwise one by nothing."""
    model = preset_model(consistent, "dq", pitch_input="voltage")
    op = operating_point(model, 13.0)
    dae = model.dae
    acc = []
    for psi in (-np.pi / 2, np.pi / 2):
        x = op.x.copy()
        x[dae.index("x", "hub.psi")] = psi
        acc.append(np.array(dae.function(0.0, x, op.z, op.u, [])[0]).ravel())
    n = model.blade.n_sections
    edge = [dae.index("x", f"blade1.edge.v{i}") for i in range(1, n + 1)]
    flap = [dae.index("x", f"blade1.flap.v{i}") for i in range(1, n + 1)]
    np.testing.assert_allclose(acc[1][edge] - acc[0][edge], 2 * consistent.environment.g, rtol=1e-9)
    np.testing.assert_allclose(acc[1][flap] - acc[0][flap], 0.0, atol=1e-9)


def test_a_run_with_gravity_closes_its_energy_balance(consistent):
    """2 s of the dq preset on a wind step: dH/dt = aerodynamic + grid + pitch-drive + the weight's
    power + modulation - dissipation, integrated (measured: 8e-6)."""
    r = run(consistent, wind.step(10.0, 11.0, 0.05, 2.0), preset="dq", dt=0.01)
    assert r.series.meta["complete"]
    assert energy_balance_error(r.series) < 1e-4


def test_flap_collective_is_damped_and_edge_modes_are_stable(campbell):
    """The 1st flap collective mode's aerodynamic damping ratio at 13 m/s is at least 0.25, and every
    edge mode's is positive at 8, 13 and 18 m/s (measured: 0.839 at 13 m/s, see docs/paper.md)."""
    flap = campbell.track_values("1st flap collective", "damping_ratio")
    assert flap[WINDS.index(13.0)] >= 0.25
    for point in campbell.points:
        edge = [m for m in point.modes if "edge" in m.name]
        assert len(edge) >= 3, f"{point.wind_m_s} m/s: edge modes {[m.name for m in edge]}"
        assert all(m.damping_ratio > 0 for m in edge), \
            f"{point.wind_m_s} m/s: {[(m.name, m.damping_ratio) for m in edge if m.damping_ratio <= 0]}"
