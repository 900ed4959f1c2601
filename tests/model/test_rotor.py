"""Rotor performance: physical bounds, consistency and the paper's Cp-lambda curve."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from wecs_ocp.errors import ParameterError
from wecs_ocp.model.aero.bem import BemOptions
from wecs_ocp.model.aero.rotor import BETZ, ideal_rotor_cp, rotor_performance
from wecs_ocp.parameters import load_turbine

T = load_turbine()
DATA = Path(__file__).resolve().parents[1] / "data"


def test_ideal_rotor_matches_manwell_table() -> None:
    rows = [ln.split(",") for ln in (DATA / "ideal_rotor_cp.csv").read_text().splitlines()
            if ln and not ln.startswith("#")][1:]
    for tsr, cp in rows:
        assert ideal_rotor_cp(float(tsr)) == pytest.approx(float(cp), abs=1e-3)
    assert ideal_rotor_cp(60.0) == pytest.approx(BETZ, abs=2e-3)


@pytest.mark.parametrize("opts", [BemOptions(), BemOptions(tip_loss=False), BemOptions(high_induction="glauert"),
                                  BemOptions(tip_loss=False, high_induction="none", wake_rotation=False)])
def test_no_rotor_beats_the_ideal_rotor_or_betz(opts: BemOptions) -> None:
    tsr = np.linspace(0.5, 16.0, 32)
    for pitch in np.radians([-5.0, -2.0, 0.0, 3.0, 10.0]):
        rp = rotor_performance(T, tsr, pitch, 9.0, options=opts)
        ideal = np.array([ideal_rotor_cp(x) for x in tsr])
        assert np.all(rp.cp <= ideal) and np.all(rp.cp <= BETZ)


def test_cp_is_dimensionless_and_power_is_torque_times_speed() -> None:
    a = rotor_performance(T, 7.0, 0.0, 6.0)
    b = rotor_performance(T, 7.0, 0.0, 12.0)
    assert a.cp[0] == pytest.approx(b.cp[0], rel=1e-9) and a.ct[0] == pytest.approx(b.ct[0], rel=1e-9)
    assert b.thrust[0] == pytest.approx(4 * a.thrust[0], rel=1e-9)
    assert b.power[0] == pytest.approx(b.torque[0] * b.omega[0], rel=1e-12)
    assert b.torque[0] == pytest.approx(3 * float(np.sum(b.sections.f_tangential * T.blade.section_radius)), rel=1e-12)


def test_paper_cp_lambda_comparison() -> None:
    # Paper (Figs. 30, 41): Cp max 0.42 at lambda ~ 7. This model (docs/aero.md): 0.52 at 9.5, higher and
    # later, because three midpoint sections see the tip loss only at r = 19.5 m and the polar is at
    # the blades' Reynolds number (cl/cd ~ 150). Not tuned; this test pins the documented figure.
    tsr = np.arange(2.0, 14.01, 0.5)
    rp = rotor_performance(T, tsr, 0.0, 8.0)
    i = int(np.argmax(rp.cp))
    assert 0.50 < rp.cp[i] < 0.54 and 9.0 <= tsr[i] <= 10.0
    assert rp.cp[i] > 0.42
    fixed = rotor_performance(T, tsr, 0.0, 8.0, method="fixed_point")
    np.testing.assert_allclose(fixed.cp, rp.cp, atol=1e-7)


def test_parked_rotor_has_no_power_and_bad_inputs_are_typed() -> None:
    rp = rotor_performance(T, 0.0, math.radians(85.0), 20.0)
    assert rp.power[0] == 0.0 and rp.thrust[0] > 0
    with pytest.raises(ParameterError, match="tsr"):
        rotor_performance(T, -1.0, 0.0, 8.0)
    with pytest.raises(ParameterError, match="wind"):
        rotor_performance(T, 7.0, 0.0, 0.0)
    with pytest.raises(ParameterError, match="method"):
        rotor_performance(T, 7.0, 0.0, 8.0, method="euler")  # type: ignore[arg-type]
