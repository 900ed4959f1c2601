"""``wecs-ocp polar`` and ``wecs-ocp cp-curve``: JSON contracts, plots and argument errors."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from wecs_ocp.cli import main


def run_json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_polar_json_contract(capsys: pytest.CaptureFixture[str]) -> None:
    d = run_json(capsys, ["polar", "--json"])
    assert {"alpha_deg", "cl", "cd", "cm", "source"} <= set(d)
    assert d["alpha_deg"][0] == -180 and d["alpha_deg"][-1] == 180
    assert len(d["cl"]) == len(d["cd"]) == len(d["cm"]) == len(d["alpha_deg"])
    assert "NACA 4415" in d["source"]


def test_cp_curve_json_contract(capsys: pytest.CaptureFixture[str]) -> None:
    d = run_json(capsys, ["cp-curve", "--pitch", "0", "--tsr", "2:14:0.5", "--json"])
    for key in ("pitch_deg", "wind_m_s", "tsr", "cp", "ct", "tip_loss", "hub_loss", "high_induction"):
        assert key in d
    assert d["pitch_deg"] == 0 and len(d["tsr"]) == len(d["cp"]) == len(d["ct"]) == 25
    assert d["tip_loss"] is True and d["hub_loss"] is False and d["high_induction"] == "buhl"
    assert max(d["cp"]) < 16 / 27
    d = run_json(capsys, ["cp-curve", "--pitch=-2:4:2", "--tsr", "4:8:2", "--no-tip-loss",
                          "--high-induction", "glauert", "--json"])
    assert d["pitch_deg"] == [-2, 0, 2, 4] and len(d["cp"]) == 4 and len(d["cp"][0]) == 3
    assert d["tip_loss"] is False and d["high_induction"] == "glauert"


def test_plots_are_written(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for argv, name in ((["polar"], "polar.png"), (["cp-curve", "--pitch=-2:6:4", "--tsr", "2:12:1"], "cp.svg")):
        out = tmp_path / name
        assert main([*argv, "--plot", str(out)]) == 0
        assert out.stat().st_size > 5000
    assert "Cp max" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [
    ["cp-curve", "--tsr", "2:x"],
    ["cp-curve", "--tsr=-1:3:1"],
    ["cp-curve", "--wind", "0"],
    ["cp-curve", "--plot", "out.txt"],
    ["polar", "--polar", "/nonexistent/polar.csv"],
])
def test_bad_arguments_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    assert "error" in capsys.readouterr().err


def test_user_polar_is_used(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "flat.csv"
    p.write_text("alpha_deg,cl,cd,cm\n" + "\n".join(f"{a},{0.1 * a:.2f},0.012,-0.08" for a in range(-10, 13)) + "\n")
    d = run_json(capsys, ["polar", "--polar", str(p), "--json"])
    assert "flat.csv" in d["source"] and "Viterna" in d["source"] and d["alpha_deg"][0] == -180
    d = run_json(capsys, ["cp-curve", "--polar", str(p), "--tsr", "6", "--json"])
    assert "flat.csv" in d["polar_source"]
