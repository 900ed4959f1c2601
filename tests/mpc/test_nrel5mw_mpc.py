"""The MPC on the NREL 5 MW (a variable-speed turbine): the control model's view of the reduced preset
with the collective pitch reference as its input and the torque schedule of the turbine file's
[controller] closed inside; the NMPC's open-loop solve and its answer to a wind step; the closed
loop of the MPC and of the ROSCO-like baseline against the full dq plant.

References independent of the view: the full flexible model's controlled trim (16 beam sections, the
section BEM; ``wecs-ocp trim --turbine nrel5mw --wind W --json``), the controller table's constants
(VS_RtPwr / (VS_GenEff PC_RefSpd)), the second-order law theta'' = w^2 (u - theta) - 2 zeta w theta'
with the file's PA_CornerFreq and PA_Damping, and the actuator's rate limit PC_MaxRat.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from wecs_ocp.batch.closed_loop_kind import closed_loop_case
from wecs_ocp.linear.trim import controlled_trim
from wecs_ocp.mpc.closed_loop import ClosedLoopSettings, metrics, run_closed_loop
from wecs_ocp.mpc.model import control_model
from wecs_ocp.mpc.nmpc import NmpcController, NmpcSettings
from wecs_ocp.parameters import load_turbine
from wecs_ocp.wind import rotor_effective, step, turbulence


@pytest.fixture(scope="module")
def nrel():
    return load_turbine("nrel5mw")


@pytest.fixture(scope="module")
def vmodel(nrel):
    return control_model(nrel)


def test_the_view_takes_the_pitch_reference_and_closes_the_torque_law(vmodel, nrel):
    """Found by role: the pitch reference of the file's ideal actuator is the input (no pitch states: the
    pitch is the input); no motor current, so no current state, bound or measurement; the torque law is
    the controller table's constant power at the set point and region 2 below it."""
    assert vmodel.pitch_input == "pitch_ref" and vmodel.model.pitch_input == "angle"
    assert nrel.pitch.kind == "ideal" and not vmodel.has("pitch") and not vmodel.has("pitch_rate")
    assert not vmodel.has("pitch_current") and "current" not in vmodel.measurements
    assert vmodel.measurements == ("generator_speed", "pitch", "tower_top_acc", "power")
    p, c = vmodel.params, nrel.controller
    assert (p["input_min"], p["input_max"]) == (nrel.pitch.pitch_min, nrel.pitch.pitch_max)
    assert "voltage_limit" not in p and p["pitch_rate_limit"] == c.PC_MaxRat
    law = vmodel.torque_law
    assert law.constant_power and law(c.PC_RefSpd) == pytest.approx(c.VS_RtPwr / (c.VS_GenEff * c.PC_RefSpd), rel=1e-12)
    assert law(0.5 * c.PC_RefSpd) == pytest.approx(c.VS_Rgn2K * (0.5 * c.PC_RefSpd)**2)   # region 2 in a lull


@pytest.mark.slow
@pytest.mark.parametrize("wind", [14.0, 16.0, 18.0])
def test_steady_states_are_the_full_models_controlled_trim(vmodel, nrel5mw_dq, wind):
    """The view's equilibrium (the law closed) against the full flexible model's controlled trim:
    rated speed and power, pitch within 0.1 deg, tower-base moment (thrust) within 1.5 %."""
    x, u = vmodel.steady_state(wind, power=vmodel.params["rated_power"])
    y = dict(zip(vmodel.outputs, np.array(vmodel.output(x, u, wind)).ravel(), strict=True))
    assert np.max(np.abs(np.array(vmodel.ode(x, u, wind)).ravel())) < 1e-6
    full = controlled_trim(nrel5mw_dq, wind)
    sig = nrel5mw_dq.signals
    assert y["generator_speed"] == pytest.approx(full.value(sig["generator_speed"]), rel=1e-6)
    assert y["power"] == pytest.approx(full.value(sig["electrical_power"]), rel=1e-3)
    assert abs(np.degrees(u - full.pitch)) < 0.1
    # the tower-base moment is the thrust times the tower height in both models
    assert y["tower_base_moment"] == pytest.approx(full.value(sig["tower_base_moment"]), rel=0.015)


@pytest.fixture(scope="module")
def lagged(nrel):
    """The NREL 5 MW with ROSCO's second-order actuator model (PA_Mode 2: PA_CornerFreq 3.14 rad/s and
    PA_Damping 0.707 of the deck's DISCON.IN) instead of the deck's ideal one, and its control model."""
    from dataclasses import replace

    from wecs_ocp.parameters import SecondOrderPitchParams

    p = nrel.pitch
    lag = SecondOrderPitchParams(natural_frequency=3.14, damping_ratio=0.707, pitch_min=p.pitch_min, pitch_max=p.pitch_max,
                                 pitch_rate_limit=p.pitch_rate_limit)
    t = replace(nrel, pitch=lag)
    return t, control_model(t)


@pytest.mark.slow
def test_the_actuator_is_the_second_order_law_inside_its_limits(lagged):
    """Inside the pitch range and the rate limit the view's actuator equals the preset's component
    (theta'' = w^2 (u - theta) - 2 zeta w theta', the file's w and zeta); the view leaves the limits
    out (the NMPC keeps within them by its constraints)."""
    nrel, vmodel = lagged
    pa = nrel.pitch
    x, u = vmodel.steady_state(16.0, power=vmodel.params["rated_power"])
    i_rate, i_pitch = vmodel.index("pitch_rate"), vmodel.index("pitch")
    dae, m = vmodel.model.dae, vmodel.model
    full = vmodel.model.dae.function
    gain = pa.natural_frequency / (2 * pa.damping_ratio)
    assert vmodel.params["rate_reference_gain"] == pytest.approx(gain, rel=1e-12)
    for du, rate in ((0.01, 0.0), (-0.02, 0.05), (0.06, -0.1), (0.2, 0.1)):   # the last: the rate reference beyond the limit
        xs = x.copy()
        xs[i_rate] = rate
        view = float(np.array(vmodel.ode(xs, u + du, 16.0)).ravel()[i_rate])
        law = pa.natural_frequency**2 * (u + du - xs[i_pitch]) - 2 * pa.damping_ratio * pa.natural_frequency * rate
        assert view == pytest.approx(law, rel=1e-9, abs=1e-12)
        inputs = np.zeros(dae.n_u)
        inputs[dae.role("u", "wind")] = 16.0
        inputs[dae.index("u", m.pitch_inputs()[0])] = u + du
        inputs[dae.role("u", "generator_torque_ref")] = vmodel.torque_law(xs[vmodel.index("generator_speed")])
        comp = float(np.array(full(0.0, vmodel.full_state(xs), [], inputs, [])[0]).ravel()[dae.role("x", "pitch_rate")])
        if abs(gain * (u + du - xs[i_pitch])) <= pa.pitch_rate_limit:
            assert comp == pytest.approx(view, rel=1e-9, abs=1e-12)
        else:
            assert comp < view   # the component clips the rate reference at PC_MaxRat


@pytest.fixture(scope="module")
def nmpc(vmodel):
    return NmpcController(vmodel, NmpcSettings())


def test_open_loop_solve_from_the_14_ms_trim_holds_rated_power(vmodel, nmpc):
    """From the trim at 14 m/s with the wind held: converged, the plan's power within 0.1 % and its
    rotor speed within 0.1 % of rated, the pitch over the plan's first half within 0.1 deg of the
    trim's; the warm-started second solve takes no more iterations."""
    x, u = vmodel.steady_state(14.0, power=vmodel.params["rated_power"])
    nmpc.reset()
    nmpc._u_prev = u
    first = nmpc.step(x, 14.0)
    second = nmpc.step(x, 14.0)
    assert first.success and second.success and second.iterations <= first.iterations
    X = second.plan_x
    power = np.array([float(np.array(vmodel.output(X[k], second.plan_u[k - 1], 14.0)).ravel()[0]) for k in range(1, len(X))])
    assert np.max(np.abs(power / vmodel.params["rated_power"] - 1)) < 1e-3
    assert np.max(np.abs(X[:, vmodel.index("rotor_speed")] / vmodel.params["rated_rotor_speed"] - 1)) < 1e-3
    # the plan's first half (its end turns towards the horizon's end, which carries no terminal cost)
    assert np.max(np.abs(np.degrees(second.plan_u[:len(second.plan_u) // 2] - u))) < 0.1


def test_a_wind_step_is_rejected_within_the_pitch_rate_limit(nrel, vmodel, nmpc):
    """A 14 -> 15 m/s step (the preview seeing it: lidar-like) against the control model's own DAE (the
    actuator's clips included, the torque law at the sampled speed): the pitch goes to the 15 m/s trim's
    within 0.05 deg in 10 s (0.0002 deg measured), the
    rotor speed stays within 2 % of rated (the soft limit), the pitch's
    steps within PC_MaxRat times the sample time (the ideal actuator's rate is the step over the
    sample), and no solve falls back."""
    wind = step(14.0, 15.0, 1.0, 12.0)
    s = ClosedLoopSettings(plant="model", estimator="full-state", preview="perfect", nmpc=nmpc.settings)
    r = run_closed_loop(nrel, wind, 10.0, "mpc", s, model=vmodel, nmpc=nmpc)
    d = r.data
    _, pitch15 = vmodel.steady_state(15.0, power=vmodel.params["rated_power"])
    assert abs(np.degrees(d["pitch"][-1] - pitch15)) < 0.05
    assert np.max(np.abs(d["rotor_speed"] / vmodel.params["rated_rotor_speed"] - 1)) < 0.02
    assert np.max(np.abs(d["pitch_rate"])) <= nrel.pitch.pitch_rate_limit * (1 + 1e-3)
    assert metrics(r)["fallbacks"] == 0 and metrics(r)["constraint_violation_max"] < 1e-3


@pytest.mark.slow
def test_closed_loop_against_the_4_section_dq_plant(nrel, vmodel, nmpc):
    """2 s of turbulence at 14 m/s against the full dq plant at 4 blade sections, the MPC (EKF,
    persistence) and the ROSCO-like baseline from the same controlled trim: both hold the rated power
    within 1 % and the speed within 2 %, no servo limit violated, no MPC fallback."""
    wind = rotor_effective(turbulence(14.0, 3.0, seed=1, hub_height=nrel.turbine.hub_height, ti=0.14, dt=0.05),
                           nrel.rotor_radius)
    s = ClosedLoopSettings(plant_sections=4, nmpc=nmpc.settings)
    for name, law in (("mpc", "mpc"), ("baseline", "rosco")):
        r = run_closed_loop(nrel, wind, 2.0, name, s, model=vmodel, nmpc=nmpc if name == "mpc" else None)
        m = metrics(r)
        assert r.controller == law
        assert m["power_rms_error_w"] < 0.01 * vmodel.params["rated_power"]
        assert np.max(np.abs(r.data["rotor_speed"] / vmodel.params["rated_rotor_speed"] - 1)) < 0.02
        assert m["constraint_violation_max"] == 0.0 and np.isnan(m["motor_current_max_a"])
    assert m.get("fallbacks", 0) == 0


@pytest.mark.slow
def test_below_rated_the_torque_schedule_tracks_the_optimal_tip_speed_ratio(nrel, vmodel):
    """A 14 -> 8 m/s step against the control model (full state, perfect preview): the schedule's region 2
    (VS_Rgn2K omega_g^2) takes the rotor to the tip-speed ratio of the rotor's peak, within 3 % of the
    file's VS_TSRopt (7.5, ROSCO's design; Jonkman et al. 2009 give 7.55 at Cp max), the pitch within
    1 deg of fine pitch and the power the region-2 torque's, 45 s after the step (7.64 and 0.5 deg measured)."""
    wind = step(14.0, 8.0, 1.0, 70.0)
    s = ClosedLoopSettings(plant="model", estimator="full-state", preview="perfect")
    d = run_closed_loop(nrel, wind, 50.0, "mpc", s, model=vmodel).data
    c = nrel.controller
    tsr = d["rotor_speed"][-1] * nrel.rotor_radius / d["wind"][-1]
    assert tsr == pytest.approx(c.VS_TSRopt, rel=0.03)
    assert np.degrees(d["pitch"][-1]) < np.degrees(c.PC_MinPit) + 1.0
    torque = c.VS_Rgn2K * d["generator_speed"][-1] ** 2
    assert d["power"][-1] == pytest.approx(c.VS_GenEff * torque * d["generator_speed"][-1], rel=0.02)


def test_the_plan_keeps_the_files_peak_shaving_pitch_floor(nrel, vmodel):
    """The control model's pitch floor is the DISCON's PS_BldPitchMin at its PS_WindSpeeds (PS_Mode 1).
    A floor of 6 deg at every wind (above the 12 m/s trim's 3.9 deg): from that trim the plan climbs to
    it at the rate limit (PC_MaxRat T_s a sample) and stays on or above it; without peak shaving the
    same solve stays within 1 deg of the trim."""
    c = nrel.controller
    assert vmodel.pitch_minimum(np.array(c.PS_WindSpeeds)) == pytest.approx(
        np.maximum(np.array(c.PS_BldPitchMin), c.PC_MinPit), abs=1e-12)
    six = (np.radians(6.0), np.radians(6.0))
    high = replace(vmodel, rosco=replace(vmodel.rosco, ps_wind_speeds=(0.0, 30.0), ps_bld_pitch_min=six))
    x, u = high.steady_state(12.0, power=high.params["rated_power"])
    plans = {}
    for shaving in (True, False):
        mpc = NmpcController(high, NmpcSettings(horizon_steps=10, peak_shaving=shaving))
        mpc._u_prev = u
        plans[shaving] = mpc.step(x, 12.0)
        assert plans[shaving].success
    reach = np.minimum(np.radians(6.0), u + c.PC_MaxRat * 0.05 * np.arange(1, len(plans[True].plan_u) + 1))
    assert np.all(plans[True].plan_u >= reach - 1e-8) and np.degrees(plans[True].plan_u[-1]) >= 6.0 - 1e-6
    assert np.max(np.abs(np.degrees(plans[False].plan_u - u))) < 1.0


@pytest.mark.slow
def test_the_mpc_beats_the_rosco_like_law_in_turbulence(nrel):
    """One run of the closed-loop study (docs/mpc.md), by its own case function: 60 s of turbulence at
    18 m/s (seed 1, TI 0.14) against the dq plant at 8 blade sections, the MPC (IPOPT, degree 2, EKF,
    persistence) against the ROSCO-like law of the file's DISCON: the validation's targets, power RMS
    error at least 30 % lower, tower-base DEL at least 10 % lower, no more pitch travel (measured
    57.2 / 107.1 kW, 11.4 / 22.7 MN m, 35.1 / 40.1 deg; against the ODE-form plant 57.6 / 107.0 kW,
    11.4 / 22.6 MN m, 35.0 / 40.1 deg). About 7 CPU-minutes."""
    settings = {"mean_wind": 18.0, "t_end": 60.0, "ti": 0.14, "plant": "dq", "sections": 8, "horizon_steps": 40,
                "collocation_degree": 2, "dynamic_inflow": "none", "dynamic_stall": "none", "gravity": "file",
                "full_field": False, "series": False, "plant_aero": "algebraic"}
    mpc, law = (closed_loop_case(nrel, {**settings, "controller": c}, 1) for c in ("mpc", "baseline"))
    assert law["law"] == "rosco"
    assert mpc["power_rms_error_w"] < 0.7 * law["power_rms_error_w"]
    assert mpc["tower_base_del_nm"] < 0.9 * law["tower_base_del_nm"]
    assert mpc["pitch_travel_deg"] <= law["pitch_travel_deg"]
