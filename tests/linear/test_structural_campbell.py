"""The structural Campbell diagram (no aerodynamics): the parked modes against the isolated clamped
blade, centrifugal stiffening against the rotating blade's (Southwell's relation), continuous tracks,
no BEM anywhere, and the three shipped turbines."""
import json

import numpy as np
import pytest

from wecs_ocp.cli import main
from wecs_ocp.errors import ParameterError
from wecs_ocp.linear.campbell import campbell_rotor_speed, structural_model
from wecs_ocp.linear.linearize import linearize
from wecs_ocp.linear.modal import mac
from wecs_ocp.linear.trim import steady_state
from wecs_ocp.model.structure.blade import blade_modes
from wecs_ocp.model.turbine import build_model
from wecs_ocp.parameters import load_turbine, with_changes

RPM = np.arange(0.0, 50.01, 5.0)


@pytest.fixture(scope="module")
def sweep(dq_voltage):
    return campbell_rotor_speed(dq_voltage, RPM, structural=True)


def _flap(blade, rpm):
    """The isolated clamped blade's 1st flap frequency (Hz) at ``rpm``."""
    m = blade_modes(blade, None, rpm)
    return m.frequencies_hz[m.names.index("blade 1st flap")]


def _southwell(rpm, f):
    """K of f^2 = f0^2 + K Omega^2 (Omega in rev/s), least squares with f0 the parked frequency."""
    omega2, df2 = (rpm[1:] / 60.0) ** 2, f[1:] ** 2 - f[0] ** 2
    return float(omega2 @ df2 / (omega2 @ omega2))


@pytest.mark.parametrize("name, families", [("blade 1st flap", ("collective", "BW", "FW")),
                                            ("blade 2nd flap", ("BW", "FW")),
                                            ("blade 1st edge", ("collective", "BW")),
                                            ("blade 2nd edge", ("collective", "BW")),
                                            ("blade 1st torsion", ("collective", "BW", "FW")),
                                            ("blade 2nd torsion", ("collective", "BW", "FW"))])
def test_parked_blade_modes_equal_the_isolated_clamped_blade(turbine, sweep, name, families):
    """Parked in vacuum with the hub speed held, the modes whose root loads the hub does not pass
    on (a cyclic pair's one with no net hub force, the collective edge and torsion against the held
    hub, the soft 1st flap) are the clamped blade's, to 0.03 %."""
    comp = blade_modes(turbine.blade, None, 0.0)
    f = comp.frequencies_hz[comp.names.index(name)]
    order, family = name.split()[1:]
    for kind in families:
        assert _parked(sweep, f"{order} {family} {kind}", f) == pytest.approx(f, rel=3e-4), kind


def _parked(sweep, name, f):
    """The parked mode ``name``'s frequency; of a cyclic pair (BW, FW) the member nearer ``f``: parked,
    neither member whirls, and which one the tracking calls BW follows from the shapes at the next
    rotor speed, to within the numerical noise of a nearly equal pair."""
    point = sweep.points[0]
    if name.endswith((" BW", " FW")):
        pair = [point.mode(f"{name[:-3]} {k}").frequency_hz for k in ("BW", "FW")]
        return min(pair, key=lambda v: abs(v - f))
    return point.mode(name).frequency_hz


@pytest.mark.parametrize("name, measured_hz", [("2nd flap collective", 0.3911125), ("3rd flap collective", 0.8551735),
                                               ("1st tower fore-aft", 1.0323753), ("1st edge FW", 0.4048827),
                                               ("2nd edge FW", 1.3587905)])
def test_parked_coupled_rotor_modes(turbine, sweep, name, measured_hz):
    """Where the hub and tower move with the blades, the coupled-rotor values (measured): the
    collective flap against the tower fore-aft (the pair brackets the blade 3rd flap at 0.890 Hz
    and the tower), one cyclic edge mode of each pair against the side-side."""
    assert _parked(sweep, name, measured_hz) == pytest.approx(measured_hz, abs=2e-6)


def test_flap_stiffens_as_the_rotating_blade_southwell(turbine, sweep):
    """f^2 = f0^2 + K Omega^2 fitted over 0..20 rpm: K of the rotating-frame 1st flap (FW - 1P)
    and of the collective 1st flap within 2 % of the isolated rotating blade's (blade_modes with
    its centrifugal stiffening), K = 1.0923 (measured; the pointwise K falls from 1.138 at 5 rpm to
    1.088 at 20 rpm as the soft blade's mode shape changes, 20 rpm being 4.7 times its 0.071 Hz)."""
    rpm = RPM[RPM <= 20.0]
    k = len(rpm)
    iso = _southwell(rpm, np.array([_flap(turbine.blade, r) for r in rpm]))
    rotating = _southwell(rpm, sweep.track_values("1st flap FW")[:k] - rpm / 60.0)
    collective = _southwell(rpm, sweep.track_values("1st flap collective")[:k])
    assert rotating == pytest.approx(iso, rel=0.02)
    assert collective == pytest.approx(iso, rel=0.02)
    assert iso == pytest.approx(1.0923, abs=1e-3)


def test_torsion_is_not_stiffened_and_its_whirls_split_by_1p(sweep):
    """The torsion rod carries no centrifugal term: its collective mode stays at the parked value,
    and MBC3 puts the cyclic pair at f -/+ 1P."""
    p1 = RPM / 60.0
    coll = sweep.track_values("1st torsion collective")
    assert np.ptp(coll) < 1e-6 * coll[0]
    np.testing.assert_allclose(sweep.track_values("1st torsion FW", "damped_frequency_hz")
                               - sweep.track_values("1st torsion BW", "damped_frequency_hz"), 2 * p1, atol=1e-6)


def _self_mac(result, name, k):
    a, b = result.points[k], result.points[k + 1]
    u, v = a.mac_vectors[:, [a.names.index(name)]], b.mac_vectors[:, [b.names.index(name)]]
    return max(float(mac(u, v)[0, 0]), float(mac(u, np.conj(v))[0, 0]))


def _cross_mac(result, name, other, k):
    a, b = result.points[k], result.points[k + 1]
    return float(mac(a.mac_vectors[:, [a.names.index(name)]], b.mac_vectors[:, [b.names.index(other)]])[0, 0])


def test_tracks_are_continuous(sweep):
    """Every track below 30 Hz is present at every speed and keeps its shape from one speed to the
    next (MAC >= 0.9, from 5 rpm on: the parked rotor's cyclic pairs are repeated eigenvalues), but
    where a tower mode veers with a blade mode (fore-aft with a collective flap, side-side with the
    1st edge FW, near 5 and 25 rpm): there the shapes turn (MAC >= 0.75 along the track) or the pair
    carries the shape on (its MACs with the track's and the partner's next shapes sum to at least 0.9:
    mid-veering the shape is shared, measured 0.55 + 0.49 for the side-side at 25 rpm), the pair a tower
    and a blade mode. A jump between aerodynamic roots (the still-air torsion's 5.8 -> 23.6 -> 6.1 Hz)
    fails both."""
    names = [t.name for t in sweep.tracks if np.nanmax(sweep.track_values(t.name)) < 30.0]
    for name in names:
        assert np.all(np.isfinite(sweep.track_values(name))), name
    for k in range(1, len(RPM) - 1):
        for n in names:
            own = _self_mac(sweep, n, k)
            if own >= 0.9:
                continue
            partner = max((o for o in names if o != n), key=lambda o: _cross_mac(sweep, n, o, k))
            assert own >= 0.75 or own + _cross_mac(sweep, n, partner, k) >= 0.9, (n, RPM[k])
            assert sum("tower" in m for m in (n, partner)) == 1, (n, partner, RPM[k])


def test_no_aerodynamics_anywhere(dq_voltage, sweep):
    """The structural model has no BEM (no induction factor, inflow angle or residual output), its
    section loads are zero and its state equations do not see the wind: the still-air sweep's
    induction factors far outside [-0.5, 1.5] cannot arise."""
    model = structural_model(dq_voltage)
    assert model.aero == "none" and dq_voltage.aero == "rootfinder"
    for role in ("a", "a_prime", "phi", "alpha", "residual"):
        assert not model.dae.find("y", role=role) and not model.dae.find("z", role=role), role
    op = steady_state(model, 1.0, 0.0, rotor_speed=50.0 * np.pi / 30.0)
    lin = linearize(op)
    assert np.all(lin.B[:, lin.input_labels.index("wind")] == 0.0)
    for b in (1, 2, 3):
        for key in ("f_axial", "f_tangential", "m_pitch"):
            assert all(op.value(n) == 0.0 for n in model.section_names(b, key)), (b, key)
    assert sweep.structural and all(p.wind_m_s == 0.0 for p in sweep.points)


def test_the_still_air_bem_is_out_of_its_range(dq_voltage):
    """What the structural sweep removes: at 0.01 m/s and 50 rpm the aeroelastic trim's induction
    factors leave the range of the high-induction correction."""
    op = steady_state(dq_voltage, 0.01, 0.0, rotor_speed=50.0 * np.pi / 30.0)
    a = np.array([op.value(n) for n in dq_voltage.section_names(1, "a")])
    assert np.any((a < -0.5) | (a > 1.5))


def test_structural_sweep_refuses_a_wind_and_the_presets_without_a_trim(turbine, dq_voltage):
    with pytest.raises(ParameterError, match="no wind"):
        campbell_rotor_speed(dq_voltage, [0.0], wind=0.01, structural=True)
    with pytest.raises(ParameterError, match="preset 'dq'"):
        structural_model(build_model(turbine, "paper"))
    with pytest.raises(ParameterError, match="dynamic inflow"):
        build_model(turbine, "dq", aero="none", dynamic_inflow="oye")


@pytest.mark.parametrize("name, generator", [("khaouch2016_consistent", None),
                                             pytest.param("nrel5mw", "held", marks=pytest.mark.slow)])
def test_other_turbines(name, generator):
    """The consistent variant (gravity, the blades stiffer) and the NREL 5 MW (generator held, its
    tower a hundred times stiffer), parked and at 10 rpm: the rms of the three 1st flap modes'
    rotating-frame frequencies (collective, FW - 1P, BW + 1P) is the rotating clamped blade's, to 1 %.
    The rms, because gravity loads the blades axially by their azimuth (the upward one in
    compression) and splits the three; those axial loads sum to zero over the rotor, and so, to
    first order, does the change of f^2. The NREL 5 MW's own tower takes part in its flap modes (its
    rotor-nacelle mass on a tower whose first modes lie at half the flap frequency: Table 9-1 of
    Jonkman et al. 2009 has the collective flap 0.6993 Hz against the asymmetric 0.666); stiffened,
    it leaves them to the rotor, whose clamped blade is the reference."""
    turbine = load_turbine(name)
    if name == "nrel5mw":
        turbine = with_changes(turbine, tower={"EI_fa": 100 * turbine.tower.EI_fa, "EI_ss": 100 * turbine.tower.EI_ss})
    model = build_model(turbine, "dq", pitch_input="angle")
    result = campbell_rotor_speed(model, [0.0, 10.0], structural=True, generator=generator, max_frequency_hz=5.0)
    for point in result.points:
        p1 = point.rotor_speed_rpm / 60.0
        f = [point.mode("1st flap collective").frequency_hz, point.mode("1st flap FW").damped_frequency_hz - p1,
             point.mode("1st flap BW").damped_frequency_hz + p1]
        rms = np.sqrt(np.mean(np.square(f)))
        assert rms == pytest.approx(_flap(turbine.blade, point.rotor_speed_rpm), rel=0.01), point.rotor_speed_rpm


def test_cli_structural_json(capsys):
    assert main(["campbell", "--structural", "--rotor-speed", "0:10:10", "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["structural"] and [p["wind_m_s"] for p in out["points"]] == [0.0, 0.0]
    names = {m["name"] for m in out["points"][1]["modes"]}
    assert {"1st flap collective", "1st flap FW", "1st flap BW", "1st torsion collective"} <= names
    assert main(["campbell", "--structural", "--rotor-speed", "0:10:10", "--at-wind", "1"]) == 2
    assert "no wind" in capsys.readouterr().err
