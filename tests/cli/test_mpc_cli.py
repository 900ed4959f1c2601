"""``wecs-ocp mpc``: the JSON contract and the error path."""
import json

import pytest

from wecs_ocp.cli import build_parser, main
from wecs_ocp.cli.mpc import nmpc_settings
from wecs_ocp.mpc.nmpc import NmpcSettings

KEYS = ["power_mean_w", "power_rms_error_w", "power_max_w", "pitch_travel_deg", "pitch_rate_std_deg_s",
        "motor_current_max_a", "tower_base_del_nm", "lss_del_nm", "blade_root_del_nm", "constraint_violation_max"]
MPC_KEYS = ["solve_time_median_s", "solve_time_max_s", "iterations_median", "fallbacks"]


def test_mpc_json_keys(capsys, tmp_path):
    code = main(["mpc", "--mean-wind", "16", "--t-end", "1", "--seed", "1", "--plant", "model", "--horizon", "20",
                 "--controller", "both", "--json", "--plot", str(tmp_path)])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    for k in ("sample_time_s", "horizon_s", "plant_preset", "estimator", "preview"):
        assert k in out
    assert out["plant_preset"] == "model" and out["estimator"] == "ekf" and out["preview"] == "persistence"
    assert out["horizon_s"] == 1.0
    for k in KEYS:
        assert k in out["mpc"] and k in out["pi"]
    for k in MPC_KEYS:
        assert k in out["mpc"]
    assert any(p.suffix == ".png" for p in tmp_path.iterdir())


def test_mpc_bad_input_is_one_line_and_exit_2(capsys):
    assert main(["mpc", "--t-end", "-1", "--json"]) == 2
    err = capsys.readouterr().err
    assert "t-end" in err and len(err.strip().splitlines()) == 1


def test_the_real_time_iteration_runs_on_the_graded_grid(capsys):
    """``--solver rti`` takes the graded grid by default: the same horizon in fewer stages."""
    code = main(["mpc", "--t-end", "0.5", "--plant", "model", "--controller", "mpc", "--solver", "rti", "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["grid"] == "graded" and out["horizon_stages"] == 13 and out["horizon_s"] == 2.0
    assert out["mean_wind_m_s"] == 16.0   # the paper turbine's reference wind (linear.surface.reference_wind)
    assert out["mpc"]["iterations_median"] == 1 and out["mpc"]["fallbacks"] == 0



@pytest.mark.parametrize("extra, degree", [([], NmpcSettings().collocation_degree), (["--degree", "2"], 2)])
def test_mpc_collocation_degree_is_the_api_default_unless_given(extra, degree):
    args = build_parser().parse_args(["mpc", *extra])
    assert nmpc_settings(args, "uniform").collocation_degree == degree
    assert nmpc_settings(args, "graded").collocation_degree == degree


@pytest.mark.slow
def test_mpc_runs_on_the_nrel5mw_against_its_rosco_baseline(capsys):
    """``--turbine nrel5mw``: the MPC of the pitch reference and the turbine's baseline, the ROSCO-like law
    (its JSON key names it), against the dq plant at 4 blade sections; no motor current (null)."""
    code = main(["mpc", "--turbine", "nrel5mw", "--mean-wind", "14", "--t-end", "0.5", "--sections", "4",
                 "--controller", "both", "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"mpc", "rosco"} and "pi" not in out and out["plant_sections"] == 4
    for k in KEYS:
        assert k in out["mpc"] and k in out["rosco"]
    assert out["mpc"]["motor_current_max_a"] is None and out["mpc"]["fallbacks"] == 0
    assert abs(out["rosco"]["power_mean_w"] / 5e6 - 1) < 0.01 and abs(out["mpc"]["power_mean_w"] / 5e6 - 1) < 0.01


def test_mpc_help_names_the_baseline_and_the_sections():
    args = build_parser().parse_args(["mpc", "--controller", "baseline", "--sections", "8"])
    assert args.controller == "baseline" and args.sections == 8
    text = build_parser()._subparsers._group_actions[0].choices["mpc"].format_help()
    assert "rosco" in text and "--sections" in text
