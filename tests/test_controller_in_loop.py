"""The controller in the loop of `simulate`, the trims' scheduled pitch, and the region where the model holds."""
import json

import numpy as np
import pytest

from wecs_ocp.batch.kinds import get_kind
from wecs_ocp.cli import main
from wecs_ocp.results import TimeSeries


@pytest.mark.slow
def test_baseline_holds_rated_power_in_turbulence(capsys):
    """Done-when of the controller in the loop: 60 s of NTM at 18 m/s, mean power within 3 % of 750 kW."""
    assert main(["simulate", "--scenario", "ntm", "--mean-wind", "18", "--t-end", "60", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["controller"] == "baseline"
    assert s["electrical_power_w"] == pytest.approx(750e3, rel=0.03)


@pytest.mark.slow
def test_the_abc_model_starts_the_paper_case_under_the_pi(capsys):
    """The paper's constant-wind start (5 m/s, the tip section's inflow angle about 1e-4 rad) under the PI
    on the abc model: at the loop's former absolute tolerance of 1e-4 IDAS failed within the first second
    (the quasi-static gearbox at 0.2 s, the flexible one at 3.6 s); the run completes and closes its energy
    balance."""
    assert main(["simulate", "--scenario", "paper-constant", "--preset", "paper", "--gearbox", "quasi-static",
                 "--t-end", "1", "--quiet", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["controller"] == "baseline" and s["gearbox"] == "quasi-static"
    assert s["energy_balance_rel_error"] < 1e-3


@pytest.mark.parametrize("args, message", [
    (["--pitch", "5", "--controller", "baseline"], "is a run without a controller"),
    (["--pitch", "95", "--controller", "none"], "beyond the pitch limits"),
    (["--controller", "mpc", "--preset", "reduced"], "the MPC runs against the dq or paper plant"),
])
def test_controller_arguments(capsys, args, message):
    assert main(["simulate", "--scenario", "paper-constant", "--t-end", "1", "--preset", "reduced", *args]) == 2
    assert message in capsys.readouterr().err


def test_fixed_pitch_run_holds_the_pitch(capsys, tmp_path):
    out = tmp_path / "r.csv"
    assert main(["simulate", "--wind-file", _wind(tmp_path, [(0, 10), (2, 10)]), "--preset", "reduced", "--pitch", "3",
                 "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    r = TimeSeries.from_csv(out)
    assert s["controller"] == "none"
    assert np.degrees(r["input.pitch_ref"]) == pytest.approx(3.0, abs=1e-12)
    assert np.degrees(r["pitch.pitch"][-1]) == pytest.approx(3.0, abs=1e-3)


def test_run_beyond_pull_out_stops_with_exit_2_and_keeps_partial_results(capsys, tmp_path):
    """A 28 m/s gust at pitch 0 drives the generator past its pull-out slip: exit 2, partial results at --out."""
    out = tmp_path / "partial.csv"
    wind = _wind(tmp_path, [(0, 10), (1, 10), (2, 28), (20, 28)])
    assert main(["simulate", "--wind-file", wind, "--preset", "reduced", "--pitch", "0", "--dt", "0.02",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "left the region where the model holds" in err and "Partial results" in err
    r = TimeSeries.from_csv(out)
    assert not r.meta["complete"] and 1.0 < r.t[-1] < 20.0
    slip = r["generator.slip"]
    assert np.all(np.abs(slip[:-1]) <= 0.0093 + 1e-4)   # the pull-out slip of the paper's machine, -0.93 %
    assert "generator.slip" in err and f"t = {r.t[-1]:.4g} s" in err


def test_trim_kind_schedules_the_pitch(turbine):
    """The sweep's trim at 14 m/s holds rated power (the `trim` command's operating point), not pitch 0's 948 kW."""
    kind = get_kind("trim")
    res = kind.function(turbine, kind.validate({"wind": 14.0, "preset": "reduced"}, "case"), 0)
    assert res["pitch_deg"] > 1.0
    assert res["signals"]["electrical_power"] == pytest.approx(750e3, rel=1e-6)
    fixed = kind.function(turbine, kind.validate({"wind": 14.0, "preset": "reduced", "pitch_deg": 0.0}, "case"), 0)
    assert fixed["pitch_deg"] == 0.0 and fixed["signals"]["electrical_power"] > 800e3


def _wind(tmp_path, rows) -> str:
    path = tmp_path / "wind.csv"
    path.write_text("time_s,wind_m_s\n" + "".join(f"{t},{v}\n" for t, v in rows))
    return str(path)


@pytest.mark.slow
def test_simulate_with_the_mpc_holds_rated_power(capsys):
    """`simulate --controller mpc` runs the NMPC against the dq plant: 2 s of turbulence at 16 m/s
    hold the electrical power near rated (measured 749 kW mean, 32 kW RMS error)."""
    assert main(["simulate", "--scenario", "ntm", "--mean-wind", "16", "--t-end", "2", "--controller", "mpc",
                 "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["controller"] == "mpc" and out["preset"] == "dq"
    assert out["power_mean_w"] == pytest.approx(750e3, rel=0.03)
    assert out["power_rms_error_w"] < 0.1 * 750e3
