"""The controlled trim of the NREL 5 MW against Jonkman et al. 2009 (NREL/TP-500-38060), section 7.

Reference figures (the baseline controller's steady curves, Fig. 7-2 and Table 7-1):
rated wind 11.4 m/s at the rated rotor speed 12.1 rpm and 5 MW (Table 1-1, section 7.2); the pitch
about 14.9 deg at 18 m/s and 23.5 deg at 25 m/s (Fig. 7-2, the pitch curve); 6.9 rpm at the cut-in
wind 3 m/s (Fig. 7-2, region 1.5 starting at the generator speed 670 rpm).

The model's controller is the deck's ROSCO DISCON.IN (TSR tracking, peak shaving, VS_MinOMSpd),
not Jonkman's 2009 baseline: the comparisons that the law changes are made without peak shaving,
and the cut-in speed is ROSCO's (see test_cut_in_is_roscos_minimum_speed).
"""
from __future__ import annotations

import numpy as np
import pytest

from wecs_ocp.errors import ParameterError
from wecs_ocp.linear.trim import controlled_trim, operating_point
from wecs_ocp.model.turbine import build_model

RPM = 30.0 / np.pi


@pytest.fixture(scope="module")
def model(nrel5mw_dq):
    return nrel5mw_dq


@pytest.fixture(scope="module")
def above(model):
    """Trims at 18 and 25 m/s (above rated), the second warm started from the first."""
    a = controlled_trim(model, 18.0)
    return a, controlled_trim(model, 25.0, guess=a)


def test_rated_speed_and_power_above_rated(model, above):
    """Above rated the law holds PC_RefSpd (12.1 rpm, Table 1-1) and VS_RtPwr (5 MW) exactly."""
    for op in above:
        s = op.summary()
        assert op.meta["region"] == "above rated"
        assert s["rotor_speed_rad_s"] * RPM == pytest.approx(12.1, abs=5e-3)   # PC_RefSpd / N: 12.10001 rpm
        assert s["electrical_power_w"] == pytest.approx(5e6, rel=1e-9)
        assert op.residual_norm < 1e-8


def test_pitch_above_rated_against_jonkman(above):
    """Fig. 7-2: about 14.9 deg at 18 m/s and 23.5 deg at 25 m/s. Measured 14.96 and 23.18 deg: within
    0.1 and 0.4 deg (the figure is read to about 0.2 deg; the model's blades are rigid in torsion, its
    tower and blades have no precone, tilt or overhang, the BEM is the steady one)."""
    assert np.degrees(above[0].pitch) == pytest.approx(14.9, abs=0.2)
    assert np.degrees(above[1].pitch) == pytest.approx(23.5, abs=0.4)


def test_rated_wind_against_jonkman(model):
    """Table 1-1: rated 11.4 m/s. Without peak shaving (Jonkman's law has none) the model reaches 5 MW
    at pitch 0 between 11.2 and 11.4 m/s: measured 4.964 MW at 11.2 m/s (region 'rated speed') and
    the pitch 1.61 deg at 11.4 m/s; the rated wind within 0.2 m/s (1.8 %) below Jonkman's."""
    low = controlled_trim(model, 11.2, peak_shaving=False)
    high = controlled_trim(model, 11.4, peak_shaving=False, guess=low)
    assert low.meta["region"] == "rated speed" and low.pitch == 0.0
    assert 0.97 * 5e6 < low.summary()["electrical_power_w"] < 5e6
    assert high.meta["region"] == "above rated" and 0 < np.degrees(high.pitch) < 2.0


def test_cut_in_is_roscos_minimum_speed(model):
    """At the cut-in wind 3 m/s the TSR target (7.5 x 3 / 63 rad/s, 3.41 rpm) equals VS_MinOMSpd / N,
    and the model holds it. Jonkman's baseline (Fig. 7-2) gives 6.9 rpm there: its region 1.5 starts
    at 670 rpm on the generator, a parameter ROSCO's DISCON.IN does not have."""
    c = model.turbine.controller
    op = controlled_trim(model, 3.0)
    omega = op.summary()["rotor_speed_rad_s"]
    assert omega == pytest.approx(c.VS_MinOMSpd / model.turbine.drivetrain.ratio, rel=1e-9)
    assert omega * RPM == pytest.approx(3.41, abs=0.01)
    assert abs(omega * RPM - 6.9) > 3   # the documented difference from Jonkman 2009


def test_region_two_tracks_the_tsr(model):
    """Below rated with VS_ControlMode 2 the speed is the TSR target VS_TSRopt v / R (7.5), exactly."""
    op = operating_point(model, 8.0)
    s = op.summary()
    assert op.meta["region"] == "tsr tracking"
    assert s["tsr"] == pytest.approx(model.turbine.controller.VS_TSRopt, rel=1e-9)


def test_internal_consistency(model, above):
    """Electrical power = generator torque x speed x efficiency; the shaft power = the aerodynamic power
    (the drivetrain's damper at rest, the gear ideal); the thrust (the sections' axial forces) is what the
    tower carries: its base moment is thrust x the hub's height, the tower's plus the apex's 2.40 m above
    its top (no gravity; the overhang's downwind offset is not in the model), and
    its Ct = T / (q A) is a thrust coefficient (0 < Ct < 1)."""
    op = above[0]
    s = op.summary()
    t = model.turbine
    torque, speed = op.meta["generator_torque"], s["generator_speed_rad_s"]
    assert s["electrical_power_w"] == pytest.approx(torque * speed * t.generator.efficiency, rel=1e-12)
    assert s["lss_torque_nm"] * s["rotor_speed_rad_s"] == pytest.approx(s["aero_power_w"], rel=1e-8)
    q_area = 0.5 * t.environment.air_density * np.pi * t.rotor_radius**2 * s["wind_m_s"] ** 2
    ct = s["thrust_n"] / q_area
    assert 0.0 < ct < 1.0
    base = op.value(model.signals["tower_base_moment"])
    assert -base == pytest.approx(s["thrust_n"] * (t.tower.height + t.apex_height), rel=1e-9)
    assert s["slip"] is None


def test_not_for_an_induction_turbine(turbine):
    with pytest.raises(ParameterError, match="variable-speed"):
        controlled_trim(build_model(turbine, "dq"), 10.0)


def test_torque_law_holds_the_rotor_at_its_peak(model):
    """With the k omega^2 law (VS_ControlMode 0, Jonkman's region 2) the torque is VS_Rgn2K omega_g^2 and
    the tip-speed ratio is the same at every wind (the steady BEM without Reynolds effects is invariant
    in v at a fixed TSR and pitch). Jonkman 2009 section 7.2: the peak Cp 0.482 at the TSR 7.55, pitch 0;
    measured Cp 0.4936 (aerodynamic, +2.4 %) at TSR 7.646 (+1.3 %)."""
    k = model.turbine.controller.VS_Rgn2K
    points = [controlled_trim(model, v, tsr_tracking=False) for v in (4.0, 8.0)]
    for op in points:
        s = op.summary()
        assert op.meta["region"] == "torque law"
        assert op.meta["generator_torque"] == pytest.approx(k * s["generator_speed_rad_s"] ** 2, rel=1e-9)
    tsr = [op.summary()["tsr"] for op in points]
    assert tsr[0] == pytest.approx(tsr[1], rel=1e-8)
    assert tsr[1] == pytest.approx(7.55, rel=0.02)
    assert points[1].summary()["cp"] == pytest.approx(0.482, rel=0.03)
