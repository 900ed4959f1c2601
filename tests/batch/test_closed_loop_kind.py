"""The ``closed_loop`` kind's settings are checked when the sweep file is read, before any run."""
from __future__ import annotations

import pytest

from wecs_ocp.batch import load_sweep
from wecs_ocp.errors import ParameterError

STUDY = """
[[study]]
kind = "closed_loop"
seeds = [1, 2]
[study.settings]
{settings}
[study.grid]
mean_wind = [14.0, 16.0]
controller = ["mpc", "pi"]
"""


def test_the_grid_expands_with_the_kinds_defaults(sweep_file):
    sweep = load_sweep(sweep_file(STUDY.format(settings="t_end = 60.0")))
    assert len(sweep.cases) == 2 * 2 * 2
    s = sweep.cases[0].settings
    assert (s["t_end"], s["ti"], s["plant"], s["gravity"], s["horizon_steps"], s["series"]) == (60.0, 0.14, "dq", "file",
                                                                                                40, False)
    assert s["collocation_degree"] is None   # the NMPC's own default


@pytest.mark.parametrize("settings, match", [
    ('t_ennd = 10.0', r"t_ennd: unknown setting of kind 'closed_loop'"),
    ('plant = "abc"', r"plant: expected one of dq, paper, model, got 'abc'"),
    ('gravity = true', r"gravity: expected a str"),
    ('horizon_steps = 1', r"horizon_steps: expected >= 2"),
])
def test_a_bad_setting_is_named(sweep_file, settings, match):
    with pytest.raises(ParameterError, match=match):
        load_sweep(sweep_file(STUDY.format(settings=settings)))


def test_an_unknown_controller_in_the_grid_is_named(sweep_file):
    text = STUDY.format(settings="").replace('["mpc", "pi"]', '["mpc", "lqr"]')
    with pytest.raises(ParameterError, match=r"controller: expected one of mpc, mpc-rti, mpc-preview, pi, baseline, got 'lqr'"):
        load_sweep(sweep_file(text))
