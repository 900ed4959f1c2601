"""The reduced preset of the NREL 5 MW (modal rotor on the coefficient surface, first tower mode, the
ratio drivetrain and torque-commanded generator, one collective second-order actuator) against the
full flexible model (16 beam sections per blade and tower, the section BEM) and Jonkman et al. 2009.

The two models share the turbine file and nothing of their formulation: the full model solves the
BEM section by section on the finite-element blades, the reduced one reads the fitted Cp/Ct surface
and carries one mode per blade family. Measured (``wecs-ocp trim --turbine nrel5mw [--preset reduced]
--wind 16 --json``): pitch 12.15 against 12.09 deg, thrust 395.2 against 391.8 kN, tower-top
deflection 0.2311 against 0.2295 m; ``wecs-ocp campbell ... --wind 16 --json``: tower fore-aft
0.3281 against 0.3282 Hz, collective flap 0.708 against 0.731 Hz.
"""
from __future__ import annotations

import numpy as np
import pytest

from wecs_ocp.linear.campbell import campbell_wind
from wecs_ocp.linear.surface import cached_surface, reduced_model
from wecs_ocp.linear.trim import controlled_trim
from wecs_ocp.parameters import load_turbine

RPM = 30.0 / np.pi


@pytest.fixture(scope="module")
def nrel():
    return load_turbine("nrel5mw")


@pytest.fixture(scope="module")
def reduced(nrel):
    return reduced_model(nrel)


@pytest.fixture(scope="module")
def full(nrel5mw_dq):
    return nrel5mw_dq


@pytest.fixture(scope="module")
def trims(reduced, full):
    out = {}
    for name, model in (("reduced", reduced), ("full", full)):
        op = controlled_trim(model, 16.0)
        out[name] = {**op.summary(), "tower_top_deflection_m": op.value(model.signals["tower_top_fa"])}
    return out


def test_the_surface_covers_the_operating_range_of_a_rigid_blade(nrel):
    """Down to TSR 2.5 (12.1 rpm at 1.2 x the 25 m/s cut-out wind; the elastic paper blade's grid stops at
    4.5), no twist (ElastoDyn's blades are rigid in torsion), the efficiency GBoxEff x GenEff = 0.944,
    and the fit within 0.03 in Cp and 0.035 in Ct of the BEM between the grid points."""
    s = cached_surface(nrel)
    assert s.tsr[0] == 2.5 and not s.elastic
    assert s.load_shape["efficiency"] == pytest.approx(0.944, rel=1e-12)
    assert s.fit_error["cp"] < 0.03 and s.fit_error["ct"] < 0.035
    assert 10.8 < s.load_shape["rated_wind"] < 11.6   # Jonkman 2009 Table 1-1: 11.4 m/s


def test_reduced_trim_matches_the_full_model_above_rated(trims):
    r, f = trims["reduced"], trims["full"]
    assert r["electrical_power_w"] == pytest.approx(5e6, rel=1e-9)
    assert r["rotor_speed_rad_s"] * RPM == pytest.approx(12.1, abs=5e-3)
    assert r["pitch_deg"] == pytest.approx(f["pitch_deg"], abs=0.15)
    assert r["thrust_n"] == pytest.approx(f["thrust_n"], rel=0.015)
    assert r["tower_top_deflection_m"] == pytest.approx(f["tower_top_deflection_m"], rel=0.015)


def test_reduced_trim_gives_jonkmans_pitch_at_18_m_s(reduced):
    """Jonkman 2009 Fig. 7-2: about 14.9 deg at 18 m/s (the full model gives 14.96)."""
    assert controlled_trim(reduced, 18.0).summary()["pitch_deg"] == pytest.approx(14.9, abs=0.3)


@pytest.mark.slow   # the full model's eigenanalysis: about 40 s
def test_reduced_modes_match_the_full_model(reduced, full):
    """At 16 m/s: the tower's first fore-aft mode within 1 % and the collective flap within 5 %."""
    def modes(model):
        point = campbell_wind(model, [16.0]).points[0]
        return {m.name: m.frequency_hz for m in point.modes}
    r, f = modes(reduced), modes(full)
    assert r["1st tower fore-aft"] == pytest.approx(f["1st tower fore-aft"], rel=0.01)
    assert r["1st flap"] == pytest.approx(f["1st flap collective"], rel=0.05)
