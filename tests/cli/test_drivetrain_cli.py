"""``wecs-ocp generator-curve`` and ``wecs-ocp pitch-step``: JSON contract, figures, bad arguments."""
from __future__ import annotations

import json

import numpy as np
import pytest

from wecs_ocp.cli import main


def run_json(capsys, argv: list[str]) -> dict:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_generator_curve_json_contract(capsys):
    d = run_json(capsys, ["generator-curve", "--json"])
    assert set(d) == {"frame", "slip", "torque_nm", "stator_current_a"}
    assert d["frame"] == "dq"
    slip, torque = np.array(d["slip"]), np.array(d["torque_nm"])
    assert slip[0] == pytest.approx(-0.05) and slip[-1] == pytest.approx(0.05)
    assert np.all(torque[slip < 0] < 0) and np.all(torque[slip > 0] > 0)  # negative when generating
    assert len(d["stator_current_a"]) == len(slip)


def test_generator_curve_abc_and_plot(capsys, tmp_path):
    out = tmp_path / "curve.png"
    d = run_json(capsys, ["generator-curve", "--frame", "abc", "--slip=-0.01:0.01:0.005", "--json",
                          "--plot", str(out)])
    assert d["frame"] == "abc" and len(d["slip"]) == 5
    assert out.stat().st_size > 0


def test_pitch_step_json_and_plot(capsys, tmp_path):
    out = tmp_path / "pitch.svg"
    d = run_json(capsys, ["pitch-step", "--t-end", "1", "--pitching-moment", "-1000", "--json", "--plot", str(out)])
    assert d["load_torque_nm"] == 1000.0
    for part in ("voltage_step", "pitch_step"):
        assert d[part]["current_max_a"] <= d["current_limit_a"] * (1 + 1e-6)
        assert d[part]["voltage_max_v"] <= d["voltage_limit_v"]
    assert out.stat().st_size > 0


def test_text_output(capsys):
    assert main(["generator-curve", "--slip=-0.01:0.01:0.001"]) == 0
    assert "peak generating torque" in capsys.readouterr().out
    assert main(["pitch-step", "--t-end", "0.5"]) == 0
    assert "pitch step" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [
    ["generator-curve", "--frame", "xy"],
    ["generator-curve", "--slip=-2:0:0.5"],
    ["generator-curve", "--plot", "curve.txt"],
    ["pitch-step", "--t-end", "-1"],
    ["pitch-step", "--voltage", "500"],
])
def test_bad_arguments_exit_2(capsys, argv):
    assert main(argv) == 2
    assert "error" in capsys.readouterr().err
