"""`wecs-ocp info` and `wecs-ocp modes`: JSON contract, plots and bad input."""
import json
import subprocess
import sys

import numpy as np
import pytest
from matplotlib.image import imread

from wecs_ocp import load_turbine
from wecs_ocp.cli import main
from wecs_ocp.model.structure.blade import blade_modes
from wecs_ocp.model.structure.tower import tower_modes
from wecs_ocp.plotting.modes import mode_shape_figure

INFO_KEYS = ["rated_power_w", "rotor_radius_m", "hub_radius_m", "hub_height_m", "n_blades", "gear_ratio",
             "pole_pairs", "grid_voltage_v", "grid_frequency_hz"]
NESTED = {"tower": ["section_length_m", "section_mass_kg", "section_EI_nm2", "top_mass_kg", "top_inertia_kgm2"],
          "blade": ["section_radius_m", "section_length_m", "section_mass_kg", "section_chord_m", "section_twist_deg",
                    "section_EI_flap_nm2", "section_EI_edge_nm2", "section_GJ_nm2", "section_torsional_inertia_kgm2"],
          "generator": ["Rs_ohm", "Rr_ohm", "Lls_h", "Llr_h", "Lm_h", "inertia_kgm2"]}


def run_json(capsys, *args):
    assert main([*args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_info_json(capsys):
    out = run_json(capsys, "info")
    for k in INFO_KEYS:
        assert k in out
    for group, keys in NESTED.items():
        for k in keys:
            assert k in out[group], f"{group}.{k}"
    assert out["gear_ratio"] == pytest.approx(60.0)
    assert out["blade"]["section_twist_deg"] == pytest.approx([7.65, 4.53, 2.72])
    assert out["tower"]["section_EI_nm2"][0] == pytest.approx(2.1e11 * 1.474)


@pytest.mark.parametrize("component", ["tower", "blade"])
def test_modes_json_and_plot(capsys, tmp_path, component):
    plot = tmp_path / "shapes.png"
    out = run_json(capsys, "modes", "--component", component, "--sections", "12", "--plot", str(plot))
    assert set(out) >= {"component", "sections", "rotor_speed_rpm", "frequencies_hz", "damping_ratios", "names"}
    assert out["sections"] == 12
    assert out["frequencies_hz"] == sorted(out["frequencies_hz"])
    assert len(out["names"]) == len(out["frequencies_hz"]) == len(out["damping_ratios"])
    # stiffness-proportional damping R = mu K (Table A1, mu uniform): zeta_k = mu omega_k / 2 for every mode
    f = np.array(out["frequencies_hz"])
    mu = getattr(load_turbine(), component).damping
    assert np.ptp(mu) == 0.0
    np.testing.assert_allclose(out["damping_ratios"], mu[0] * 2 * np.pi * f / 2, rtol=1e-7)   # measured: 1.8e-9
    first = {"tower": ("tower 1st fore-aft", 0.957726), "blade": ("blade 1st flap", 0.0663539)}[component]
    assert f[out["names"].index(first[0])] == pytest.approx(first[1], rel=1e-5)   # measured, N = 12
    if component == "tower":   # equal I fore-aft and side-side: each order once in each direction, the
        # side-side below (the top body's roll inertia holds the rotor's polar inertia, its tilt half of it)
        for order in ("1st", "2nd", "3rd"):
            fa, ss = (f[out["names"].index(f"tower {order} {d}")] for d in ("fore-aft", "side-side"))
            assert ss < fa
    assert imread(plot).shape[:2] == (540, 960)   # 8 x 4.5 in at 120 dpi
    # the figure's curves: clamped at the root (0), normalised to a peak of 1, the 1st mode without a node
    result = tower_modes(load_turbine(), 12) if component == "tower" else blade_modes(load_turbine().blade, 12, 0.0)
    curves = [ln for ln in mode_shape_figure(result).axes[0].get_lines() if len(ln.get_xdata()) > 2]
    assert len(curves) == 6
    for ln in curves:
        y = np.asarray(ln.get_ydata())
        assert y[0] == 0.0 and np.max(np.abs(y)) == pytest.approx(1.0)
    assert np.all(np.asarray(curves[0].get_ydata())[1:] > 0)


def test_modes_text(capsys):
    assert main(["modes", "--component", "blade", "--rotor-speed", "50"]) == 0
    text = capsys.readouterr().out
    assert "blade 1st flap" in text and "Hz" in text


@pytest.mark.parametrize("args, message", [
    (["modes", "--component", "tower", "--sections", "0"], "--sections must be a positive"),
    (["modes", "--component", "blade", "--rotor-speed", "-5"], "--rotor-speed must be >= 0"),
    (["modes", "--component", "tower", "--plot", "x.gif"], "ending in .png, .pdf, .svg"),
    (["info", "--turbine", "no/such/file.toml"], "cannot read the turbine file"),
])
def test_bad_arguments_exit_2(capsys, args, message):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_bad_turbine_file_from_the_shell(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("schema = 1\nname = 'x'\ndescription = 'y'\n[turbine]\nrated_powr = 1\n")
    r = subprocess.run([sys.executable, "-m", "wecs_ocp.cli", "info", "--turbine", str(bad)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert "turbine.rated_powr" in r.stderr and "Did you mean 'rated_power'" in r.stderr
