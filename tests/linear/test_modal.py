"""Modal analysis: named modes, component frequencies of the parked turbine, centrifugal
stiffening, mode tracking by MAC."""
import control
import numpy as np
import pytest

from wecs_ocp.linear.linearize import linearize
from wecs_ocp.linear.mbc import mbc3
from wecs_ocp.linear.modal import mac, modal_analysis, track_modes
from wecs_ocp.linear.trim import steady_state
from wecs_ocp.model.structure.blade import blade_modes
from wecs_ocp.model.structure.tower import tower_modes

RPM = np.pi / 30


def _modes(model, rpm, wind=0.01):
    op = steady_state(model, wind, 0.0, rotor_speed=rpm * RPM)
    return modal_analysis(mbc3(linearize(op, outputs=[]), 0.0, rpm * RPM), rotor_speed_rpm=rpm)


@pytest.fixture(scope="module")
def parked(dq_voltage):
    return _modes(dq_voltage, 0.0)


def _nearest(ma, family_prefix, f):
    cands = [m for m in ma.oscillatory() if m.family.startswith(family_prefix)]
    return min(cands, key=lambda m: abs(m.frequency_hz - f))


def test_parked_blade_frequencies_equal_the_component_analysis(turbine, parked):
    """Parked in still air the blades are clamped to a hub that barely moves: every blade mode
    appears as a collective and two cyclic modes at the component frequency."""
    comp = blade_modes(turbine.blade, None, 0.0)
    for name in ("blade 1st flap", "blade 2nd flap", "blade 1st edge"):
        f = comp.frequencies_hz[comp.names.index(name)]
        family = name.split()[-1]
        near = [m for m in parked.oscillatory() if m.family.startswith(family) and abs(m.frequency_hz / f - 1) < 0.005]
        assert len(near) >= 3, (name, f)


def test_parked_tower_couples_with_the_blades_and_the_frequencies_interlace(turbine, parked):
    """Tower fore-aft (0.937 Hz, component) and the blade 3rd flap (0.890 Hz) couple through the
    collective flap: the two coupled frequencies bracket the uncoupled pair (interlacing)."""
    f_tower = tower_modes(turbine).frequencies_hz[0]
    comp = blade_modes(turbine.blade, None, 0.0)
    f_flap3 = comp.frequencies_hz[comp.names.index("blade 3rd flap")]
    fa = parked.mode("1st tower fore-aft")
    assert fa.participation["tower fore-aft"] > 0.5
    partner = max((m for m in parked.oscillatory() if m.family == "flap collective" and 0.5 < m.frequency_hz < 1.5),
                  key=lambda m: m.participation.get("tower fore-aft", 0.0))
    lo, hi = sorted([fa.frequency_hz, partner.frequency_hz])
    assert lo < min(f_tower, f_flap3) and hi > max(f_tower, f_flap3)
    assert hi / lo < 1.25


@pytest.mark.parametrize("rpm", [20.0, 40.0, 60.0])
def test_flapwise_frequency_rises_with_rotor_speed_as_the_component_predicts(turbine, dq_voltage, rpm):
    """The forward-whirl flap mode sits at f_rot + Omega in the fixed frame, f_rot the rotating
    blade's flap frequency with centrifugal stiffening (the structural component analysis)."""
    ma = _modes(dq_voltage, rpm)
    comp = blade_modes(turbine.blade, None, rpm).frequencies_hz
    f_rot = blade_modes(turbine.blade, None, rpm)
    f_rot = f_rot.frequencies_hz[f_rot.names.index("blade 1st flap")]
    mode = _nearest(ma, "flap", f_rot + rpm / 60)
    assert mode.family == "flap FW"
    assert mode.damped_frequency_hz - rpm / 60 == pytest.approx(f_rot, rel=0.02)
    assert comp.size


def test_collective_flap_rises_monotonically(dq_voltage):
    f = [_nearest(_modes(dq_voltage, r), "flap collective", 0.0).frequency_hz for r in (0.0, 25.0, 50.0)]
    assert f[0] < f[1] < f[2]


def test_named_modes_at_rated(op13):
    ma = modal_analysis(mbc3(linearize(op13, outputs=[]), 0.0, op13.value("hub.omega")))
    names = ma.names
    for required in ("1st tower fore-aft", "1st tower side-side", "1st flap collective", "1st flap BW", "1st flap FW",
                     "1st edge FW", "1st edge BW", "1st edge collective", "1st torsion collective"):
        assert required in names
    electrical = [m for m in ma.modes if m.family == "generator electrical" and abs(m.damped_frequency_hz - 50) < 1]
    assert electrical, "the 50 Hz stator-flux mode is named generator electrical"
    for m in ma.modes:
        assert sum(m.participation.values()) == pytest.approx(1.0, abs=1e-9)


def _oscillators(w1, w2, c=0.0):
    A = np.zeros((4, 4))
    A[0, 2] = A[1, 3] = 1.0
    A[2, 0], A[3, 1] = -w1**2, -w2**2
    A[2, 1] = A[3, 0] = c
    A[2, 2], A[3, 3] = -0.02 * w1, -0.02 * w2
    return control.ss(A, np.zeros((4, 1)), np.zeros((1, 4)), 0, states=["tower.fa.d", "generator.x", "tower.fa.v", "generator.v"])


def test_tracking_follows_shapes_through_a_frequency_crossing():
    """Two uncoupled oscillators whose frequencies cross: tracking by MAC keeps each on its own
    shape, where sorting by frequency would swap them at the crossing."""
    sweep = np.linspace(1.0, 3.0, 9)
    analyses = [modal_analysis(_oscillators(w, 2.0), rotor_speed_rpm=k) for k, w in enumerate(sweep)]
    tracked, tracks = track_modes(analyses)
    assert len(tracks) == 2
    for tr in tracks:
        fams = {analyses[p].modes[k].family for p, k in enumerate(tr.members)}
        assert len(fams) == 1
    tower = next(t for t in tracks if t.family == "tower fore-aft")
    f = [analyses[p].modes[k].frequency_hz for p, k in enumerate(tower.members)]
    np.testing.assert_allclose(f, sweep / (2 * np.pi), rtol=1e-3)


def test_mac_is_one_for_parallel_and_zero_for_orthogonal_vectors():
    a = np.array([[1.0, 0.0], [1j, 0.0], [0.0, 2.0]])
    m = mac(a, 3j * a)
    np.testing.assert_allclose(m, np.eye(2), atol=1e-15)
