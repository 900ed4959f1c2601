"""Modal analysis: named modes, component frequencies of the parked turbine, centrifugal
stiffening, mode tracking by MAC (crossings, a parked rotor, BW modes below 1P, veerings)."""
import numpy as np
import pytest

from wecs_ocp.linear.campbell import campbell_rotor_speed, crossings
from wecs_ocp.linear.linearize import LinearModel, linearize
from wecs_ocp.linear.mbc import mbc3
from wecs_ocp.linear.modal import mac, modal_analysis, track_modes
from wecs_ocp.linear.trim import steady_state
from wecs_ocp.model.component import Signal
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


def test_parked_cyclic_modes_are_named_by_frequency_not_by_rounding(dq_voltage):
    """Parked, the cyclic blade modes are standing waves (whirl at rounding level, of either sign),
    named BW and FW by frequency as the spinning rotor's modes they continue into: the same names
    at the same frequencies with the states in reverse order, which changes LAPACK's rounding."""
    lin = mbc3(linearize(steady_state(dq_voltage, 0.01, 0.0, rotor_speed=0.0), outputs=[]), 0.0, 0.0)
    order = np.arange(lin.nstates)[::-1]
    reverse = modal_analysis(np.asarray(lin.A)[np.ix_(order, order)], states=[lin.state_signals[i] for i in order],
                             rotor_speed_rpm=0.0)

    def cyclic(ma):
        return {m.name: m for m in ma.oscillatory() if m.family.split()[0] in ("flap", "edge")
                and m.family.endswith(("BW", "FW")) and m.frequency_hz < 1.5}

    a, b = cyclic(modal_analysis(lin, rotor_speed_rpm=0.0)), cyclic(reverse)
    assert set(a) == set(b) and {"1st flap BW", "1st flap FW", "1st edge BW", "1st edge FW", "2nd edge FW"} <= set(a)
    for name, m in a.items():
        assert abs(m.whirl) < 1e-6 and b[name].frequency_hz == pytest.approx(m.frequency_hz, rel=1e-7), name
    assert a["1st edge BW"].frequency_hz < a["1st edge FW"].frequency_hz   # split by the hub's coupling (0.405 / 0.406 Hz)


@pytest.mark.parametrize("rpm, measured_hz", [(20.0, 0.68537), (40.0, 1.35899), (60.0, 2.03018)])
def test_flapwise_frequency_rises_with_rotor_speed_as_the_component_predicts(turbine, dq_voltage, rpm, measured_hz):
    """The forward-whirl flap mode sits at f_rot + Omega in the fixed frame, f_rot the rotating
    blade's flap frequency with centrifugal stiffening (the structural component analysis; the
    coupling with hub and tower moves it by -0.79 %, +0.30 %, +0.25 % at 20, 40, 60 rpm)."""
    ma = _modes(dq_voltage, rpm)
    f_rot = blade_modes(turbine.blade, None, rpm)
    f_rot = f_rot.frequencies_hz[f_rot.names.index("blade 1st flap")]
    mode = _nearest(ma, "flap", f_rot + rpm / 60)
    assert mode.family == "flap FW"
    assert mode.damped_frequency_hz - rpm / 60 == pytest.approx(f_rot, rel=0.01)
    assert mode.damped_frequency_hz == pytest.approx(measured_hz, abs=2e-5)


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
    states = [Signal(n, "-", family=f) for n, f in (("tower.fa.d", "tower_fa"), ("generator.x", "generator"),
                                                    ("tower.fa.v", "tower_fa"), ("generator.v", "generator"))]
    return _linear(A, states)


def _linear(A, states):
    """A tagged linear model of state matrix A (no inputs or outputs to speak of)."""
    n = A.shape[0]
    return LinearModel(A, np.zeros((n, 1)), np.zeros((1, n)), np.zeros((1, 1)), states=states, inputs=[Signal("u", "-")],
                       outputs=[Signal("y", "-")], name="oscillators")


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


def _rotor_and_tower(f_rotor, kappa=0.03):
    """Three isotropic blades (flap 0.7 Hz, edge 1.0 Hz, rotating frame) through MBC3 at the rotor
    frequency f_rotor (Hz), and a tower side-side mode (1.8 Hz) coupled to the cosine edge with
    kappa times its stiffness."""
    dofs = (("flap", 0.7, 0.02), ("edge", 1.0, 0.01))
    states = [Signal(f"blade{b}.{d}.{x}", "-", family=d, blade=b) for d, _, _ in dofs for x in ("q", "v") for b in (1, 2, 3)]
    states += [Signal(f"tower.ss.{x}", "-", family="tower_ss") for x in ("d", "v")]
    A = np.zeros((14, 14))
    for i, (_, f, z) in enumerate(dofs):
        for b in range(3):
            q, v = 6 * i + b, 6 * i + 3 + b
            A[q, v], A[v, q], A[v, v] = 1.0, -(2 * np.pi * f) ** 2, -2 * z * 2 * np.pi * f
    wt = 2 * np.pi * 1.8
    A[12, 13], A[13, 12], A[13, 13] = 1.0, -wt**2, -2 * 0.01 * wt
    sys = mbc3(_linear(A, states), 0.0, 2 * np.pi * f_rotor)
    Am, labels = np.array(sys.A), list(sys.state_labels)
    q, v, d, w = (labels.index(n) for n in ("blade_cos.edge.q", "blade_cos.edge.v", "tower.ss.d", "tower.ss.v"))
    Am[v, d] -= kappa * wt**2
    Am[w, q] -= kappa * wt**2
    return modal_analysis(Am, sys.state_signals, rotor_speed_rpm=60.0 * f_rotor)


def test_tracking_through_a_parked_rotor_a_bw_mode_below_1p_and_a_veering():
    """Known answer. Parked, the flap collective, cosine and sine are one eigenvalue (any basis of
    the eigenspace is LAPACK's answer): the BW and FW tracks must continue as whirls (|whirl| = 1).
    Above 1P the flap and edge BW modes (f_rot - 1P < 0) are kept as their conjugates at 1P - f_rot
    and must stay BW tracks. The edge FW crosses the tower at 0.8 Hz (a veering, the two modes mixed
    at that point): the tower track stays at the tower frequency. The flap is uncoupled (exact
    frequencies), the edge and tower are within the veering's gap of the uncoupled ones."""
    rotor = np.array([0.0, 0.2, 0.4, 0.6, 0.8, 0.95, 1.1, 1.25])   # Hz (1P)
    tracked, tracks = track_modes([_rotor_and_tower(f) for f in rotor])
    names = {f"1st {d} {k}" for d in ("flap", "edge") for k in ("collective", "BW", "FW")} | {"1st tower side-side"}
    assert {t.name for t in tracks} == names and len(tracks) == len(names)
    fd = {d: f * np.sqrt(1 - z**2) for d, f, z in (("flap", 0.7, 0.02), ("edge", 1.0, 0.01), ("tower", 1.8, 0.01))}
    expected = {"collective": lambda d: np.full_like(rotor, fd[d]), "BW": lambda d: np.abs(fd[d] - rotor),
                "FW": lambda d: fd[d] + rotor}
    for tr in tracks:
        assert all(k >= 0 for k in tr.members), tr.name   # one unbroken track per mode
        modes = [p.mode(tr.name) for p in tracked]
        f = np.array([m.damped_frequency_hz for m in modes])
        whirl = np.array([m.whirl for m in modes])
        if tr.name == "1st tower side-side":
            np.testing.assert_allclose(f, fd["tower"], atol=0.03)
            continue
        d, kind = tr.name.split()[1:]
        np.testing.assert_allclose(f, expected[kind](d), atol=1e-6 if d == "flap" else 0.03)
        if kind != "collective":   # backward (< 0) or forward (> 0) relative to the rotor, parked flap included
            sign = -1.0 if kind == "BW" else 1.0
            assert np.all(sign * whirl[1 if d == "edge" else 0:] > 0.99), (tr.name, whirl)


@pytest.fixture(scope="module")
def rotor_sweep(dq_angle):
    return campbell_rotor_speed(dq_angle, [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0])


def test_rotor_speed_sweep_keeps_the_tower_tracks_on_the_tower_modes(rotor_sweep):
    """From parked to 60 rpm each tower track is, at every point, the mode with the most tower
    participation below 1.5 Hz. The side-side stays within 3 % of its parked 0.945 Hz (through
    the veering with the edge FW near 30 rpm); the fore-aft, 1.032 Hz parked (coupled with the 3rd
    flap collective, 0.855 Hz), moves by its veerings with the 3rd, 2nd and 1st flap collective (near
    8, 26 and 56 rpm) between 0.87 and 1.05 Hz."""
    r = rotor_sweep
    for name, group in (("1st tower side-side", "tower side-side"), ("1st tower fore-aft", "tower fore-aft")):
        for point in r.points:
            most = max((m for m in point.modes if m.frequency_hz < 1.5), key=lambda m: m.participation.get(group, 0.0))
            assert point.mode(name).frequency_hz == most.frequency_hz, (name, point.rotor_speed_rpm)
    ss, fa = r.track_values("1st tower side-side"), r.track_values("1st tower fore-aft")
    # measured at 0, 10, ..., 60 rpm (Hz); the veerings leave each point on one side of its gap
    np.testing.assert_allclose(ss, [0.94514, 0.94447, 0.94439, 0.92829, 0.93847, 0.94155, 0.94385], atol=2e-5)
    np.testing.assert_allclose(fa, [1.03238, 0.92662, 0.98881, 0.95170, 0.99183, 1.04486, 0.86906], atol=2e-5)


def test_rotor_speed_sweep_tracks_the_parked_blade_modes_through_1p(turbine, rotor_sweep):
    """The 1st flap and edge collective, BW and FW are each one track from parked, where they start
    at the blade's component frequency, to 60 rpm. Parked, the flap BW and FW are whirls (the
    degenerate cosine/sine pair aligned with 10 rpm). The 1st edge BW falls below 1P near 28 rpm and
    continues as its conjugate image at 1P - f_rot: there FW + BW = 2P."""
    r = rotor_sweep
    comp = blade_modes(turbine.blade, None, 0.0)
    for component, family in (("blade 1st flap", "flap"), ("blade 1st edge", "edge")):
        f0 = comp.frequencies_hz[comp.names.index(component)]
        for kind in ("collective", "BW", "FW"):
            f = r.track_values(f"1st {family} {kind}")
            assert np.all(np.isfinite(f)), (family, kind, f)
            assert f[0] == pytest.approx(f0, rel=0.005), (family, kind)
    parked = r.points[0]
    assert parked.mode("1st flap BW").whirl < -0.99 and parked.mode("1st flap FW").whirl > 0.99
    for point in r.points[4:]:   # 40 to 60 rpm
        bw, fw = point.mode("1st edge BW"), point.mode("1st edge FW")
        assert bw.whirl < -0.9
        assert fw.damped_frequency_hz + bw.damped_frequency_hz == pytest.approx(2 * point.rotor_speed_rpm / 60, rel=0.01)


def test_crossings_leave_out_a_track_jumping_across_a_veering(rotor_sweep):
    """Between 50 and 60 rpm the tower fore-aft and 1st flap collective tracks jump across their
    veering (1.045 -> 0.869 Hz and 0.796 -> 1.148 Hz), over 1P, which neither eigenvalue branch
    meets; the 1P crossings are the 1st flap collective's near 41 rpm and the side-side's near 56.6."""
    found = {c["mode"]: c["x"] for c in crossings(rotor_sweep, 1) if c["frequency_hz"] > 0.5}
    assert set(found) == {"1st flap collective", "1st tower side-side"}
    assert found["1st flap collective"] == pytest.approx(41.0, abs=1.0)
    assert found["1st tower side-side"] == pytest.approx(56.6, abs=1.0)


@pytest.mark.slow
def test_fine_rotor_speed_sweep_keeps_each_track_on_its_family(dq_angle):
    """With a 1 rpm step (61 points, the veerings resolved over several points) the 1st blade and
    tower tracks are unbroken (but the edge BW at its zero crossing, 28 rpm, where it is a real
    pair and veers with the tower side-side), each blade track dominated by its family at every
    point, and the tower fore-aft track on a fore-aft-dominated mode wherever there is one below
    1.5 Hz."""
    r = campbell_rotor_speed(dq_angle, np.arange(0.0, 60.01, 1.0))
    for family in ("flap", "edge"):
        for kind in ("collective", "BW", "FW"):
            name = f"1st {family} {kind}"
            assert np.count_nonzero(np.isnan(r.track_values(name))) <= (1 if name == "1st edge BW" else 0), name
            for point in (p for p in r.points if name in p.names):
                m = point.mode(name)
                assert max(m.participation, key=m.participation.get) == f"{family} {kind}", (name, point.rotor_speed_rpm)
    # the side-side track within 3 % of its parked frequency, but where it veers with the edge BW at
    # that mode's zero crossing (28 rpm: 0.914 against 0.945 Hz parked), within 5 % there
    ss = r.track_values("1st tower side-side")
    rpm = np.array([p.rotor_speed_rpm for p in r.points])
    crossing = np.abs(rpm - 28.0) <= 1.0
    np.testing.assert_allclose(ss[~crossing], ss[0], rtol=0.03)
    np.testing.assert_allclose(ss[crossing], ss[0], rtol=0.05)
    for point in r.points:
        dominated = [m for m in point.modes if m.frequency_hz < 1.5
                     and max(m.participation, key=m.participation.get) == "tower fore-aft"]
        if dominated:
            assert point.mode("1st tower fore-aft") in dominated, point.rotor_speed_rpm
