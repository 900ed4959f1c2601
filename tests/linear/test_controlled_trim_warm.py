"""The controlled trim warm-started from another operating point reaches the point of a cold trim: above
rated from a lower or a higher wind's point, and below rated from an above-rated one (where the guess's
pitch is not the answer, the trim takes the path from the minimum pitch). The NREL 5 MW at 4 blade
sections, to keep it short."""
from __future__ import annotations

import numpy as np
import pytest

from wecs_ocp.linear.trim import controlled_trim

SECTIONS = 4


@pytest.fixture(scope="module")
def model(shared_model):
    from wecs_ocp import load_turbine

    return shared_model(load_turbine("nrel5mw"), "dq", sections=SECTIONS, pitch_input="angle")


@pytest.fixture(scope="module")
def cold(model):
    return {v: controlled_trim(model, v) for v in (9.0, 14.0, 18.0)}


def _same(a, b) -> None:
    assert a.meta["region"] == b.meta["region"]
    assert a.pitch == pytest.approx(b.pitch, abs=1e-7)
    assert a.meta["generator_torque"] == pytest.approx(b.meta["generator_torque"], rel=1e-7)
    assert np.max(np.abs(a.x - b.x) / (np.abs(b.x) + 1e-3)) < 1e-5


@pytest.mark.parametrize(("start", "wind"), [(14.0, 18.0), (18.0, 14.0), (14.0, 9.0)])
def test_a_warm_start_reaches_the_cold_trims_point(model, cold, start, wind):
    warm = controlled_trim(model, wind, guess=cold[start])
    _same(warm, cold[wind])
    assert warm.residual_norm < 1e-6
