"""The commands on ``--turbine nrel5mw``: info, modes, trim, linearize and campbell run; the paper-only
commands say that they are for the paper's turbine."""
import json

import numpy as np
import pytest


def test_info_lists_the_dq_preset_and_refuses_the_others(run):
    code, out, _ = run("info", "--turbine", "nrel5mw", "--json")
    assert code == 0
    presets = json.loads(out)["presets"]
    assert presets["dq"]["n_states"] > 400 and presets["dq"]["n_inputs"] == 5
    assert "no electrical frame" in presets["dq"]["description"]
    assert presets["paper"]["n_states"] is None and "use preset 'dq'" in presets["paper"]["unavailable"]
    # the modal rotor's 6, the tower's 2, the drivetrain's 2, the converter lag's 1 (the ideal actuator has none)
    assert presets["reduced"]["n_states"] == 11 and presets["reduced"]["n_inputs"] == 3
    assert "collective ideal pitch actuator" in presets["reduced"]["description"]
    assert "torque-commanded" in presets["reduced"]["description"]


def test_trim_json_at_18_m_s(run):
    """Every key of the paper turbine's trim, slip null; 5 MW at 12.1 rpm, the pitch of Jonkman 2009 Fig. 7-2
    (about 14.9 deg; measured 14.96)."""
    code, out, _ = run("trim", "--turbine", "nrel5mw", "--wind", "18", "--json")
    assert code == 0
    d = json.loads(out)
    for k in ("wind_m_s", "rotor_speed_rpm", "rotor_speed_rad_s", "generator_speed_rad_s", "pitch_deg", "lss_torque_nm",
              "hss_torque_nm", "aero_power_w", "electrical_power_w", "thrust_n", "tower_top_deflection_m", "cp", "tsr",
              "axial_induction", "residual_norm"):
        assert d[k] is not None
    assert d["slip"] is None
    assert d["electrical_power_w"] == pytest.approx(5e6, rel=1e-9) and d["rotor_speed_rpm"] == pytest.approx(12.1, abs=5e-3)
    assert d["pitch_deg"] == pytest.approx(14.9, abs=0.2) and d["residual_norm"] < 1e-8


def test_trim_refuses_a_given_pitch(run):
    code, _, err = run("trim", "--turbine", "nrel5mw", "--wind", "8", "--pitch", "2")
    assert code != 0 and "control law" in err


def test_linearize_takes_pitch_angles(run):
    code, out, _ = run("linearize", "--turbine", "nrel5mw", "--wind", "8", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["input_names"] == ["wind", "pitch_ref1", "pitch_ref2", "pitch_ref3", "generator_torque_ref"]
    assert max(d["eigenvalues_re"]) < 1e-9   # the controlled operating point is stable with the commands held


def test_campbell_parked_names_the_modes(run):
    code, out, _ = run("campbell", "--turbine", "nrel5mw", "--rotor-speed", "0", "--json", "--quiet")
    assert code == 0
    names = {m["name"] for m in json.loads(out)["points"][0]["modes"]}
    assert {"1st tower fore-aft", "1st tower side-side", "1st drivetrain torsion", "1st flap collective", "1st flap BW",
            "1st flap FW", "1st edge BW", "1st edge FW"} <= names


def test_campbell_as_table_9_1_was_computed(run):
    """--generator held --no-gravity: the locked generator and the weightless blade modes of Jonkman 2009's
    Table 9-1 (docs/nrel5mw.md): the tower's 1st side-side there, 0.3120 Hz, within 3 %, and the gravity
    switched off (the parked blades' weight splits the cyclic flap pair: 0.6520 / 0.6631 Hz with it)."""
    code, out, _ = run("campbell", "--turbine", "nrel5mw", "--rotor-speed", "0", "--generator", "held", "--no-gravity",
                       "--json", "--quiet")
    assert code == 0
    f = {m["name"]: m["frequency_hz"] for m in json.loads(out)["points"][0]["modes"]}
    assert f["1st tower side-side"] == pytest.approx(0.3120, rel=0.03)
    assert f["1st flap BW"] == pytest.approx(0.6539, abs=5e-4) and f["1st flap FW"] == pytest.approx(0.6597, abs=5e-4)


def test_modes_of_the_blade(run):
    code, out, _ = run("modes", "--turbine", "nrel5mw", "--component", "blade", "--json")
    assert code == 0 and "blade 1st flap" in json.loads(out)["names"]


@pytest.mark.parametrize("argv", [("generator-curve",), ("pitch-step",), ("modes", "--component", "drivetrain"),
                                  ("paper",)])
def test_paper_only_commands_say_so(run, argv):
    code, _, err = run(*argv, "--turbine", "nrel5mw")
    assert code != 0 and "is for the paper's turbine" in err
    assert "trim, linearize, campbell, power-curve, simulate, mpc and sweep" in err


def test_simulate_eog_under_the_rosco_law(run, tmp_path):
    """1 s of the IEC EOG at 14 m/s under the ROSCO-like law (4 beam sections): rated speed and power from the
    trim on, the energy balance closed, the figures written (none of stator currents or gearbox)."""
    code, out, err = run("simulate", "--turbine", "nrel5mw", "--scenario", "eog", "--mean-wind", "14", "--t-end", "1",
                         "--dt", "0.05", "--sections", "4", "--plot", str(tmp_path), "--json")
    assert code == 0 and "simulate dq:" in err
    d = json.loads(out)
    assert d["controller"] == "baseline" and d["gearbox_vibration_max_m"] is None
    assert d["rotor_speed_rpm"] == pytest.approx(12.1, rel=1e-3)         # measured 12.102
    assert d["electrical_power_w"] == pytest.approx(5e6, rel=1e-3)       # measured 5.00025 MW
    assert d["energy_balance_rel_error"] < 1e-4                          # measured 1.9e-5
    assert {p.name for p in tmp_path.iterdir()} == {f"{n}.png" for n in ("forces", "torques", "powers", "deflections",
                                                                            "wind")}


def test_power_curve_is_rated_above_rated_wind_and_its_aep_the_rayleigh_integral(run):
    """The controlled trims: 5 MW above Jonkman 2009's rated 11.4 m/s, rising below. The AEP (binned sum)
    against the trapezoidal Rayleigh-weighted integral of the curve's own points, with the half-step bins
    beyond the ends (2-4 and 24-26 m/s) at the end points' power: on this 4 m/s grid the two quadratures
    differ by 1.7 % (measured), so the check is 2 %, and the AEP is pinned to its measured value."""
    from scipy.integrate import trapezoid

    from wecs_ocp.linear.power_curve import HOURS_PER_YEAR
    code, out, _ = run("power-curve", "--turbine", "nrel5mw", "--wind", "4:24:4", "--json", "--quiet")
    assert code == 0
    d = json.loads(out)
    v, p = np.array(d["wind_m_s"]), np.array(d["power_w"])
    assert np.all(np.diff(p[v < 11.4]) > 0) and np.all(p[v < 11.4] < 5e6)
    assert p[v > 11.4] == pytest.approx(5e6, rel=1e-6)
    f = np.maximum(p, 0.0) * np.pi / 2 * v / 7.5**2 * np.exp(-np.pi / 4 * (v / 7.5) ** 2) * HOURS_PER_YEAR
    t_h = trapezoid(f, v)

    def cdf(x):
        return 1.0 - np.exp(-np.pi / 4 * (x / 7.5) ** 2)
    ends = HOURS_PER_YEAR * (max(p[0], 0.0) * (cdf(v[0]) - cdf(v[0] - 2.0)) + p[-1] * (cdf(v[-1] + 2.0) - cdf(v[-1])))
    assert d["aep_wh"] == pytest.approx(t_h + ends, rel=0.02)
    assert d["aep_wh"] == pytest.approx(1.72203e10, rel=1e-4)   # measured 1.722034e10 Wh at a Rayleigh mean of 7.5 m/s
