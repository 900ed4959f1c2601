"""Every study runs in its fast mode, and what it writes holds the figures it should."""
import csv
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

from wecs_ocp import load_turbine
from wecs_ocp.model.structure.blade import blade_modes

STUDIES = sorted((Path(__file__).parents[1] / "studies").glob("*.py"))


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def check_structural_convergence(out: Path) -> None:
    """N = 3 is the README's paper-mesh column (at its rounding); every frequency converges
    monotonically towards the finest mesh, as the lumped beams' O(h^2) error does."""
    rows = _rows(out / "structural_convergence.csv")
    assert [int(r["sections"]) for r in rows] == [3, 6, 12, 24]
    table = np.array([[float(v) for k, v in r.items() if k != "sections"] for r in rows])
    readme_n3 = [0.071, 0.406, 5.85, 0.859, 0.553, 0.937]   # flap, edge, torsion, flap and edge at 50 rpm, tower
    half_digit = [0.0005, 0.0005, 0.005, 0.0005, 0.0005, 0.0005]
    assert np.all(np.abs(table[0, :6] - readme_n3) <= half_digit), table[0, :6]
    error = np.abs(table[:-1] - table[-1])
    assert np.all(np.diff(error, axis=0) < 0)
    assert imread(out / "structural_convergence.png").shape[:2] == (540, 960)   # 8 x 4.5 in at 120 dpi


def check_campbell(out: Path) -> None:
    """Parked, the 1st flap modes are the blade's component frequency (the hub barely moves); the
    tower tracks are those of tests/linear/test_modal.py's sweep (the pitch-angle model; here the
    servo voltage is the input, within 1e-4 Hz); 1P meets the side-side near 56.5 rpm."""
    sweep = json.loads((out / "campbell_rotor_speed.json").read_text())
    points = {p["rotor_speed_rpm"]: {m["name"]: m["frequency_hz"] for m in p["modes"]} for p in sweep["points"]}
    assert sorted(points) == [0.0, 30.0, 60.0]
    comp = blade_modes(load_turbine().blade, None, 0.0)
    f_flap = comp.frequencies_hz[comp.names.index("blade 1st flap")]
    for kind in ("collective", "BW", "FW"):
        assert points[0.0][f"1st flap {kind}"] == pytest.approx(f_flap, rel=0.005)
    ss = [points[r]["1st tower side-side"] for r in (0.0, 30.0, 60.0)]
    fa = [points[r]["1st tower fore-aft"] for r in (0.0, 30.0, 60.0)]
    np.testing.assert_allclose(ss, [0.94514, 0.92829, 0.94385], atol=1e-4)
    np.testing.assert_allclose(fa, [1.03238, 0.95170, 0.86906], atol=1e-4)
    one_p = {c["mode"]: c["x"] for c in json.loads((out / "campbell_crossings.json").read_text())["rotor_speed"]["1P"]}
    assert one_p["1st tower side-side"] == pytest.approx(56.5, abs=1.0)
    for name in ("campbell_wind.png", "campbell_rotor_speed.png"):
        assert imread(out / name).ndim == 3


def check_modal_analysis(out: Path) -> None:
    """MBC3 of the isotropic rotor is time invariant (exactly, in theory); the trim at 13 m/s holds
    rated power at the README's 3.3 deg; the named modes and the reduction errors as measured
    (docs/linear.md: the 11-state modal truncation within 4 %)."""
    report = json.loads((out / "modal_analysis.json").read_text())
    assert max(report["mbc_variation"].values()) < 1e-15
    assert report["rotating_frame_check"]["permutation"] < 1e-15
    assert report["pitch_deg"] == pytest.approx(3.2951, abs=1e-3)
    assert report["n_states"] == 160
    modes = {m["name"]: m for m in report["modes"]}
    measured = {"1st edge collective": (0.38973, 0.02938), "1st flap collective": (0.79571, 0.07036),
                "1st tower side-side": (0.94084, 0.03073), "1st tower fore-aft": (1.04346, 0.05212)}
    for name, (f, zeta) in measured.items():
        assert modes[name]["frequency_hz"] == pytest.approx(f, abs=2e-5), name
        assert modes[name]["damping_ratio"] == pytest.approx(zeta, abs=2e-5), name
    errors = {r["method"]: (r["order"], r["max_channel_error"]) for r in report["reductions"]}
    assert errors["modal truncation"][0] == 11 and errors["modal truncation"][1] == pytest.approx(0.0385, abs=5e-4)
    assert errors["balanced truncation"][0] == 10 and errors["balanced truncation"][1] == pytest.approx(0.1212, abs=5e-4)
    rows = _rows(out / "modal_analysis.csv")
    assert {r["mode"] for r in rows} == set(modes)


def check_pi_loop_margins(out: Path) -> None:
    """Pitching towards feather sheds power (a negative steady gain); for the open-loop stable plant
    the closed loop is stable exactly when both margins are (gain margin > 1, phase margin > 0);
    the notch cases keep the 1 rad/s gains."""
    report = json.loads((out / "pi_loop_margins_16ms.json").read_text())
    assert report["wind_m_s"] == 16.0 and report["steady_gain_w_per_rad"] < 0
    cases = report["cases"]
    assert set(cases) == {"2 rad/s, no notch", "1 rad/s, no notch", "1 rad/s, notch 0.25", "1 rad/s, notch 0.7"}
    for name, c in cases.items():
        assert c["closed_loop_stable"] == (c["gain_margin"] > 1 and c["phase_margin_deg"] > 0), name
    base = cases["1 rad/s, no notch"]
    for name in ("1 rad/s, notch 0.25", "1 rad/s, notch 0.7"):
        assert (cases[name]["k_p_rad_per_w"], cases[name]["k_i_rad_per_w_s"]) == (base["k_p_rad_per_w"], base["k_i_rad_per_w_s"])
    assert imread(out / "pi_loop_16ms.png").ndim == 3


def _closed_loop_rows_hold_rated_power(rows: list[dict[str, str]], rated: float) -> None:
    """Above rated wind every controller holds the mean power within 5 % of rated (a short run), its
    peak above its mean, no limit violated."""
    for r in rows:
        mean, peak = float(r["power_mean_w"]), float(r["power_max_w"])
        assert mean == pytest.approx(rated, rel=0.05) and peak >= mean, r
        assert float(r["power_rms_error_w"]) > 0 and float(r["pitch_travel_deg"]) > 0, r
        assert float(r["constraint_violation_max"]) == 0.0, r


def check_mpc_closed_loop(out: Path) -> None:
    """The summary is the mean over the seeds of every run and its change against the PI, recomputed here;
    the runs are the batch runner's, and the study started again runs none of them again."""
    stored = sorted((out / "mpc_closed_loop.results" / "cases" / "closed_loop").glob("*.json"))
    assert len(stored) == 4
    stamps = [p.stat().st_mtime_ns for p in stored]
    path = next(p for p in STUDIES if p.stem == "mpc_closed_loop")
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.main(["--fast", "--out", str(out)]) == 0
    assert [p.stat().st_mtime_ns for p in stored] == stamps
    runs = _rows(out / "mpc_closed_loop.csv")
    _closed_loop_rows_hold_rated_power(runs, load_turbine().turbine.rated_power)
    summary = _rows(out / "mpc_closed_loop_summary.csv")
    assert summary
    for row in summary:
        wind, metric = float(row["mean_wind_m_s"]), row["metric"]
        means = {}
        for c in {r["controller"] for r in runs}:
            # the MPCs' solve times are empty cells in the PI's rows
            vals = [float(r[metric] or "nan") for r in runs if r["controller"] == c and float(r["mean_wind_m_s"]) == wind]
            means[c] = np.mean(vals)
            assert float(row[c.replace("-", "_")]) == pytest.approx(means[c], rel=1e-5, nan_ok=True), (metric, c)
        for c in means.keys() - {"pi"}:
            if np.isfinite(means[c]) and np.isfinite(means["pi"]) and means["pi"]:
                change = float(row[f"{c.replace('-', '_')}_vs_pi_percent"])
                assert change == pytest.approx(100 * (means[c] / means["pi"] - 1), abs=0.051), (metric, c)
        for c in means.keys() - {"pi", "mpc"}:   # the real-time iteration and the preview against the converged MPC
            if np.isfinite(means[c]) and np.isfinite(means["mpc"]) and means["mpc"]:
                change = float(row[f"{c.replace('-', '_')}_vs_mpc_percent"])
                assert change == pytest.approx(100 * (means[c] / means["mpc"] - 1), abs=0.051), (metric, c)
    assert imread(out / "mpc_closed_loop_summary.png").ndim == 3


def check_mpc_tuning(out: Path) -> None:
    rows = _rows(out / "mpc_tuning.csv")
    assert rows[0]["label"] == "pi" and len(rows) >= 2
    _closed_loop_rows_hold_rated_power(rows, load_turbine().turbine.rated_power)


def check_dynamic_stall_loop(out: Path) -> None:
    """The loops of Øye's dynamic stall widen with the reduced frequency (as measured: areas 0.0162 and 0.0392 rad at
    k = 0.02 and 0.05), and their upstroke lifts above the static c_l,max."""
    res = json.loads((out / "dynamic_stall_loop.json").read_text())
    loops = res["loops"]
    assert [lp["reduced_frequency"] for lp in loops] == [0.02, 0.05]
    np.testing.assert_allclose([lp["area_rad"] for lp in loops], [0.0162, 0.0392], atol=5e-4)
    assert all(lp["cl_max"] > res["static_cl_max"] for lp in loops)
    assert imread(out / "dynamic_stall_loop.png").ndim == 3


def check_aero_damping(out: Path) -> None:
    """khaouch2016_consistent at 13 m/s: the edge and side-side modes damped (tests/test_aero_damping_study.py)."""
    rows = {r["mode"]: r for r in _rows(out / "aero_damping.csv")}
    assert all(float(rows[m]["damping_ratio"]) > 0.02 for m in ("1st edge BW", "1st edge FW", "1st tower side-side"))


def check_tower_side_side_budget(out: Path) -> None:
    """The fast run (without the full model): the assumed modes with the deck's shapes lie above the exact beam
    (Rayleigh's quotient bounds the first mode from above; the lumped beam converges from below), the static
    moment and gravity lower each frequency, and the body's walk ends at the deck's assembly on the file's
    sections."""
    r = json.loads((out / "tower_side_side_budget.json").read_text())
    assert "campbell" not in r
    assert r["rna_body"]["mass"] == pytest.approx(load_turbine("nrel5mw").tower_top_mass, rel=1e-6)
    for f in r["frequencies"].values():
        assert f["b_fine_quadrature"] > f["a"] > f["a_file_sections"]
        assert f["d"] < f["c"] < f["a"] and f["elastodyn_like"] < f["b_static_moment"] < f["b"]
        assert f["bodies"][-1][1] == f["c_file_sections"]


CHECKS = {"aero_damping": check_aero_damping, "structural_convergence": check_structural_convergence, "campbell": check_campbell,
          "modal_analysis": check_modal_analysis, "pi_loop_margins": check_pi_loop_margins,
          "mpc_closed_loop": check_mpc_closed_loop, "mpc_tuning": check_mpc_tuning,
          "dynamic_stall_loop": check_dynamic_stall_loop, "tower_side_side_budget": check_tower_side_side_budget}


@pytest.mark.parametrize("path", STUDIES, ids=[p.stem for p in STUDIES])
def test_study_runs_fast(path, tmp_path, capsys):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.main(["--fast", "--out", str(tmp_path)]) == 0
    assert path.stem in CHECKS, f"studies/{path.name}: add the check of what it writes to CHECKS"
    CHECKS[path.stem](tmp_path)


def test_mpc_tuning_names_a_setting_it_does_not_know(capsys):
    path = next(p for p in STUDIES if p.stem == "mpc_tuning")
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    with pytest.raises(SystemExit) as exc:
        module.main(["--fast", "--variant", "typo:nmpc.w_powr=1"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "nmpc.w_powr=1" in err and "w_power" in err
    with pytest.raises(SystemExit):
        module.main(["--fast", "--variant", "x:ekf.wind_std=fast"])
    assert "must be a number" in capsys.readouterr().err
