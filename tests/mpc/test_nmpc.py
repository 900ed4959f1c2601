"""The NMPC: hard constraints, tracking against the PI with no mismatch, determinism, forced infeasibility."""
import time
from dataclasses import replace

import numpy as np
import pytest

from wecs_ocp.errors import MpcError, ParameterError
from wecs_ocp.mpc.closed_loop import ClosedLoopSettings, metrics, run_closed_loop
from wecs_ocp.mpc.nmpc import MpcSolveError, NmpcController, NmpcSettings, graded_stages, state_scale
from wecs_ocp.mpc.plant import ModelPlant
from wecs_ocp.wind import step, turbulence

SETTINGS = NmpcSettings(horizon_steps=30, collocation_degree=2)


@pytest.fixture(scope="module")
def nmpc(cmodel):
    return NmpcController(cmodel, SETTINGS)


def test_step_keeps_hard_constraints_in_its_plan(cmodel, nmpc):
    nmpc.reset()
    x, v = cmodel.steady_state(14.0, power=750e3)
    st = nmpc.step(x, 18.0)   # a gust the servo cannot follow at once: constraints become active
    p = cmodel.params
    assert st.success and st.iterations > 0 and st.solve_time > 0
    assert np.all(np.abs(st.plan_u) <= p["voltage_limit"] + 1e-6)
    X = st.plan_x[1:]
    assert np.all(np.abs(X[:, cmodel.index("pitch_current")]) <= p["current_limit"] + 1e-4)
    assert np.all(np.abs(X[:, cmodel.index("pitch_rate")]) <= p["pitch_rate_limit"] + 1e-6)
    assert np.all((X[:, cmodel.index("pitch")] >= p["pitch_min"] - 1e-6) & (X[:, cmodel.index("pitch")] <= p["pitch_max"] + 1e-6))
    assert np.max(X[:, cmodel.index("pitch_rate")]) > 0.9 * p["pitch_rate_limit"]   # the rate limit is reached


def test_forced_infeasibility_names_the_constraint_and_falls_back(cmodel, nmpc):
    nmpc.reset()
    x, v = cmodel.steady_state(16.0, power=750e3)
    nmpc.step(x, 16.0)   # a plan to fall back on
    bad = x.copy()
    bad[cmodel.index("pitch")] = cmodel.params["pitch_max"] + 0.1   # beyond reach within one sample
    start = time.perf_counter()
    with pytest.raises(MpcError) as info:
        nmpc.step(bad, 16.0)
    wall = time.perf_counter() - start
    err = info.value
    assert isinstance(err, MpcSolveError) and err.fallback is not None and err.fallback.fallback
    assert 0 < err.solve_time <= wall   # the solver calls' clock, without the cold retry's construction
    assert any("pitch" in v for v in err.violations), err.violations
    assert "pitch" in str(err)


def test_closed_loop_records_the_fallback(turbine, cmodel, nmpc, monkeypatch):
    """A solver failure in closed loop: the shifted plan is applied and the event recorded."""
    calls = {"n": 0}
    original = nmpc.step

    def failing(x, preview):
        calls["n"] += 1
        if calls["n"] == 5:
            raise MpcSolveError("forced", "Infeasible_Problem_Detected", ["pitch k=1"], nmpc._fallback(), 7.5)
        return original(x, preview)
    monkeypatch.setattr(nmpc, "step", failing)
    s = ClosedLoopSettings(plant="model", nmpc=SETTINGS)
    r = run_closed_loop(turbine, step(16.0, 16.5, 0.1, 2.0), 0.5, "mpc", s, model=cmodel, nmpc=nmpc)
    assert len(r.fallbacks) == 1 and r.fallbacks[0][1] == "Infeasible_Problem_Detected"
    assert len(r.solve_times) == calls["n"] and r.solve_times[4] == 7.5   # the failed solve's time is kept
    assert metrics(r)["fallbacks"] == 1


def test_tracks_a_step_to_rated_better_than_the_pi_without_mismatch(turbine, cmodel, nmpc):
    """Against its own model (full state, perfect preview): a wind step from below rated to 15 m/s."""
    wind = step(11.5, 15.0, 0.5, 8.0, rise=0.5)
    res = {}
    for ctl, est, prev in (("mpc", "full-state", "perfect"), ("pi", "full-state", "persistence")):
        s = ClosedLoopSettings(plant="model", estimator=est, preview=prev, nmpc=SETTINGS)
        r = run_closed_loop(turbine, wind, 6.0, ctl, s, model=cmodel, nmpc=nmpc if ctl == "mpc" else None)
        res[ctl] = metrics(r)
    assert res["mpc"]["power_rms_error_w"] < res["pi"]["power_rms_error_w"]
    assert res["mpc"]["constraint_violation_max"] < 1e-2


def test_seeded_closed_loop_is_deterministic_and_keeps_constraints(turbine, cmodel):
    """10 s of seeded turbulence against the control model with the EKF (0.5 s horizon), and its
    first 3 s again: identical samples."""
    wind = turbulence(16.0, 11.0, seed=3, hub_height=turbine.turbine.hub_height, ti=0.14)
    short = NmpcSettings(horizon_steps=10, collocation_degree=2)
    s = ClosedLoopSettings(plant="model", nmpc=short)
    ctl = NmpcController(cmodel, short)
    a = run_closed_loop(turbine, wind, 10.0, "mpc", s, model=cmodel, nmpc=ctl)
    b = run_closed_loop(turbine, wind, 3.0, "mpc", s, model=cmodel, nmpc=ctl)
    n = len(b.data["time"])
    assert len(a.data["time"]) == 200 and n == 60
    for k in ("power", "pitch", "command", "wind_estimate"):
        np.testing.assert_array_equal(a.data[k][:n], b.data[k])
    m = metrics(a)
    assert m["constraint_violation_max"] < 4e-2   # measured 0.030 (relative, the 0.5 s horizon)
    assert m["motor_current_max_a"] <= cmodel.params["current_limit"] * 1.02


@pytest.fixture(scope="module")
def converged(cmodel):
    """IPOPT to 1e-8 from a cold start at 15 m/s and rated power, a 16.5 m/s preview: the state and its plan."""
    x, _ = cmodel.steady_state(15.0, power=750e3)
    st = NmpcController(cmodel, replace(SETTINGS, tol=1e-8)).step(x, 16.5)
    assert st.success, st.status
    return x, st


def test_fatrop_solves_the_same_nlp_as_ipopt(cmodel, converged):
    """The stage-structured NLP, solved by two different interior-point codes from a cold start:
    the same optimal plan."""
    x, ipopt = converged
    fatrop = NmpcController(cmodel, replace(SETTINGS, solver="fatrop", tol=1e-8)).step(x, 16.5)
    assert fatrop.success, fatrop.status
    assert np.max(np.abs(fatrop.plan_u - ipopt.plan_u)) < 1e-3 * cmodel.params["voltage_limit"]
    assert fatrop.cost == pytest.approx(ipopt.cost, rel=1e-5)


def test_sqp_on_hpipm_converges_to_the_ipopt_optimum(cmodel, converged):
    """The real-time iteration's machinery (sqpmethod, Gauss-Newton Hessian, HPIPM on the stage
    structure), iterated to convergence, reaches the optimum IPOPT finds: the stage layout handed
    to HPIPM and the Gauss-Newton Hessian are right."""
    x, ref = converged
    sqp = NmpcController(cmodel, replace(SETTINGS, solver="rti", sqp_iterations=20, hpipm_mode="robust")).step(x, 16.5)
    assert sqp.success and sqp.status == "Solve_Succeeded", sqp.status
    assert abs(sqp.u - ref.u) < 1e-4 * cmodel.params["voltage_limit"]
    i = cmodel.index("pitch")
    assert np.max(np.abs(sqp.plan_x[:, i] - ref.plan_x[:, i])) < np.radians(1e-3)
    # sqpmethod stops on absolute tolerances (1e-6): with w_power 10 that is 1.1e-5 of
    # the cost above IPOPT's (tol 1e-8), with 20 or 40 iterations alike
    assert sqp.cost == pytest.approx(ref.cost, rel=2e-5)
    # the solver's breakdown of its call: the 20 QPs inside the step's wall clock
    assert 0 < sqp.solver_times["QP"] <= sqp.solve_time
    assert ref.solver_times["nlp_hess_l"] <= ref.solve_time


def test_settings_reject_unknown_solvers_and_zero_iterations():
    with pytest.raises(ParameterError, match="solver 'snopt'"):
        NmpcSettings(solver="snopt")
    with pytest.raises(ParameterError, match="sqp_iterations"):
        NmpcSettings(solver="rti", sqp_iterations=0)
    with pytest.raises(ParameterError, match="hessian 'bfgs'"):
        NmpcSettings(solver="rti", hessian="bfgs")
    with pytest.raises(ParameterError, match="hpipm_mode 'fast'"):
        NmpcSettings(solver="rti", hpipm_mode="fast")


def test_longer_stages_keep_the_plan_on_the_models_trajectory(cmodel):
    """A horizon of 8 one-sample stages then 4 stages of 4 samples (1.2 s in 12 stages): the
    plan's states at the stage starts are those of the control model simulated (its DAE
    integrated by CVODES to 1e-8, :class:`ModelPlant`) under the plan's voltages held over each
    stage's length: the pitch to 0.05 deg, the rotor
    speed to 0.2 % (on the 0.2 s stages the L-stable collocation damps the model's 3.4 Hz
    hub-blade mode: 7e-3 rad/s against 1e-3 on the one-sample stages). Lengths that do not match
    the horizon are refused."""
    s = NmpcSettings(horizon_steps=12, collocation_degree=2, stage_lengths=(1,) * 8 + (4,) * 4)
    assert s.horizon == pytest.approx(1.2) and s.stage_starts[-1] == pytest.approx(1.0)
    x, _ = cmodel.steady_state(14.0, power=750e3)
    st = NmpcController(cmodel, s).step(x, 17.0)
    plant = ModelPlant(cmodel, s.sample_time)
    xk, ip = cmodel.full_state(np.array(x)), cmodel.index("pitch")
    for k, n in enumerate(s.stage_samples):
        for _ in range(n):
            xk = plant.step(xk, st.plan_u[k], 17.0, 17.0)
        xk_view = plant.full_state(xk, st.plan_u[k], 17.0)
        assert xk_view[ip] == pytest.approx(st.plan_x[k + 1, ip], abs=np.radians(0.05)), k
        tol = 2e-3 if n == 1 else 1e-2
        i_w = cmodel.index("rotor_speed")
        assert xk_view[i_w] == pytest.approx(st.plan_x[k + 1, i_w], abs=tol), k
    with pytest.raises(ParameterError, match="stage_lengths"):
        NmpcSettings(horizon_steps=12, stage_lengths=(1,) * 11)


def test_graded_stages_cover_the_horizon():
    assert graded_stages(40) == (1,) * 4 + (4,) * 9
    assert graded_stages(41) == (1,) * 4 + (4,) * 9 + (1,)
    assert graded_stages(3) == (1,) * 3
    for n in (2, 9, 17, 40, 63):
        assert sum(graded_stages(n, fine=3, factor=5)) == n
    with pytest.raises(ParameterError, match="graded_stages"):
        graded_stages(0)


def test_repeated_fallbacks_walk_the_graded_plan_one_sample_at_a_time(cmodel):
    """Each failed solve falls back to the plan moved on by one sample: on the graded grid
    (4 one-sample stages, then 4-sample stages) the voltages applied after 1..6 failures are
    those of stages 1, 2, 3, 4, 4, 4 of the last plan (samples 5 and 6 lie in stage 4)."""
    stages = graded_stages(12)
    ctl = NmpcController(cmodel, NmpcSettings(horizon_steps=len(stages), stage_lengths=stages, collocation_degree=2))
    x, _ = cmodel.steady_state(16.0, power=750e3)
    plan = ctl.step(x, 18.0).plan_u
    bad = x.copy()
    bad[cmodel.index("pitch")] = cmodel.params["pitch_max"] + 0.1
    applied = []
    for _ in range(6):
        with pytest.raises(MpcSolveError) as info:
            ctl.step(bad, 18.0)
        applied.append(info.value.fallback.u)
    assert applied == pytest.approx(plan[[1, 2, 3, 4, 4, 4]])


def test_state_scales_give_the_tuned_values_on_the_paper_turbine(cmodel):
    """The scales are fractions of the turbine's rated quantities; on the paper's turbine they are
    the absolute values the NMPC was tuned with (SI), within 0.1 %."""
    tuned = {"rotor_speed": 0.01, "collective_edge": 0.3, "collective_edge_rate": 0.3, "collective_flap": 0.3,
             "collective_flap_rate": 0.3, "tower_top_fa_deflection": 0.1, "tower_top_fa_velocity": 0.1,
             "pitch_current": 10.0, "pitch_rate": 0.1, "pitch": 0.3, "shaft_twist": 4e-3, "rotor_flux_d": 0.03,
             "rotor_flux_q": 0.03, "generator_speed": 0.01 * cmodel.params["gear_ratio"]}
    scale = dict(zip(cmodel.state_roles, state_scale(cmodel), strict=True))
    assert scale == pytest.approx(tuned, rel=1e-3)


def test_state_scales_follow_the_rated_quantities(cmodel):
    """Twice the current limit and rated wind: twice the current's and the tower velocity's scales, the rest unchanged."""
    p = cmodel.params
    other = replace(cmodel, params={**p, "current_limit": 2 * p["current_limit"], "rated_wind": 2 * p["rated_wind"]})
    ratio = dict(zip(cmodel.state_roles, state_scale(other) / state_scale(cmodel), strict=True))
    assert ratio.pop("pitch_current") == pytest.approx(2.0) and ratio.pop("tower_top_fa_velocity") == pytest.approx(2.0)
    assert all(v == pytest.approx(1.0) for v in ratio.values())
