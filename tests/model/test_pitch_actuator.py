"""The kinematic pitch actuators: the ``second-order`` one's analytic step response, rate and angle limits and
power; the ``ideal`` one's clipped reference; on the NREL 5 MW, the ideal actuator's turbine is the second-order
one's without the actuator's transfer function w^2 / (s^2 + 2 zeta w s + w^2) (same trim, same plant)."""
from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from wecs_ocp.errors import ParameterError
from wecs_ocp.model.pitch_actuator import ideal_pitch_actuator, second_order_pitch_actuator

W, ZETA = 3.14, 0.707                        # rad/s, - (ROSCO PA_CornerFreq, PA_Damping of the NREL 5 MW deck)
LIMITS = {"pitch_min": 0.0, "pitch_max": 1.57, "rate_limit": 0.1745}


def response(act, x0, u, times):
    """States (rate, pitch) at ``times`` under the held inputs ``u`` (CVODES, tight tolerances)."""
    p = ca.SX.sym("p", 2)
    f = ca.integrator("act", "cvodes", {"x": act.x, "p": p, "ode": ca.substitute(act.ode, act.u, p)}, 0.0, times,
                      {"abstol": 1e-12, "reltol": 1e-12})
    return np.array(f(x0=ca.DM(x0), p=ca.DM(u))["xf"])


def test_small_step_is_the_analytic_underdamped_response():
    """theta(t) = A (1 - e^(-zeta w t) (cos(w_d t) + zeta / sqrt(1 - zeta^2) sin(w_d t)))."""
    act = second_order_pitch_actuator(frequency=W, damping=ZETA, **LIMITS)
    A = 0.01   # small enough that the rate stays below the limit
    t = np.linspace(0.05, 5.0, 60)
    x = response(act, [0.0, 0.0], [A, 0.0], t)
    wd = W * np.sqrt(1 - ZETA**2)
    exact = A * (1 - np.exp(-ZETA * W * t) * (np.cos(wd * t) + ZETA / np.sqrt(1 - ZETA**2) * np.sin(wd * t)))
    np.testing.assert_allclose(x[1], exact, rtol=1e-8, atol=1e-13)
    assert np.abs(x[0]).max() < LIMITS["rate_limit"]


def test_large_step_is_rate_limited_and_the_rate_never_exceeds_the_limit():
    act = second_order_pitch_actuator(frequency=W, damping=ZETA, **LIMITS)
    t = np.linspace(0.01, 12.0, 1200)
    x = response(act, [0.0, 0.0], [1.0, 0.0], t)
    r = LIMITS["rate_limit"]
    assert x[0].max() <= r * (1 + 1e-9)
    # once saturated the rate follows r - (r - 0) e^(-2 zeta w t) (a first-order lag towards the limit)
    k = np.searchsorted(t, 2.0)
    assert x[0][k] == pytest.approx(r * (1 - np.exp(-2 * ZETA * W * t[k])), rel=1e-8)
    assert x[1][-1] == pytest.approx(1.0, abs=2e-3)


def test_reference_outside_the_range_is_clipped():
    act = second_order_pitch_actuator(frequency=W, damping=ZETA, **LIMITS)
    high = response(act, [0.0, 1.5], [3.0, 0.0], np.array([40.0]))
    low = response(act, [0.0, 0.05], [-0.5, 0.0], np.array([40.0]))
    assert high[1, 0] == pytest.approx(LIMITS["pitch_max"], abs=1e-9)
    assert low[1, 0] == pytest.approx(LIMITS["pitch_min"], abs=1e-9)


def test_rate_reference_points_inwards_at_the_limit(rng):
    act = second_order_pitch_actuator(frequency=W, damping=ZETA, **LIMITS)
    r = LIMITS["rate_limit"]
    for _ in range(100):
        sign = rng.choice([-1.0, 1.0])
        out = act.evaluate(np.array([sign * r, rng.uniform(-0.2, 1.8)]), u=np.array([rng.uniform(-3, 3), 0.0]))
        assert sign * out["ode"][0] <= 1e-12


@pytest.mark.parametrize("blade", [0, 2])
def test_roles_and_power(blade, rng, power_balance_error):
    act = second_order_pitch_actuator(frequency=W, damping=ZETA, blade=blade, **LIMITS)
    assert [(s.role, s.blade) for s in act.states] == [("pitch_rate", blade), ("pitch", blade)]
    x, u = np.array([0.05, 0.3]), np.array([0.4, 2.0e4])
    out = act.evaluate(x, u=u)
    assert out["y"][act.index("y", "p_source")] == pytest.approx(-2.0e4 * 0.05)   # the drive takes the blade's power
    dhdt, ports, _, diss = (float(v) for v in act.balance_function(x, [], u, [0.0, 0.0]))
    assert dhdt == 0.0 and diss == 0.0 and ports == pytest.approx(2.0e4 * 0.05)


@pytest.mark.parametrize(("key", "value"), [("frequency", 0.0), ("damping", -0.1), ("rate_limit", float("inf")),
                                            ("pitch_max", -1.0)])
def test_bad_parameters_are_refused(key, value):
    args = {"frequency": W, "damping": ZETA, **LIMITS, key: value}
    with pytest.raises(ParameterError, match=key):
        second_order_pitch_actuator(**args)


def test_linearisation_inside_the_limits_has_the_analytic_poles():
    act = second_order_pitch_actuator(frequency=W, damping=ZETA, **LIMITS)
    a = np.array(ca.Function("j", [act.x, act.u], [ca.jacobian(act.ode, act.x)])([0.01, 0.3], [0.31, 0.0]))
    lam = np.sort_complex(np.linalg.eigvals(a))
    wd = W * np.sqrt(1 - ZETA**2)
    np.testing.assert_allclose(lam, [-ZETA * W - 1j * wd, -ZETA * W + 1j * wd], rtol=1e-12)


def test_ideal_actuator_is_the_clipped_reference_without_states_or_power(rng):
    act = ideal_pitch_actuator(pitch_min=LIMITS["pitch_min"], pitch_max=LIMITS["pitch_max"], blade=3)
    assert act.states == () and [(s.role, s.blade) for s in act.outputs] == [("pitch_rate", 3), ("pitch", 3)]
    for ref in (-0.4, 0.0, 0.3, 1.57, 2.5):
        y = act.evaluate(np.zeros(0), u=np.array([ref, rng.uniform(-1e5, 1e5)]))["y"]
        assert y[act.index("y", "pitch")] == np.clip(ref, 0.0, 1.57) and y[act.index("y", "rate")] == 0.0
    dhdt, ports, _, diss = (float(v) for v in act.balance_function([], [], [0.3, 2.0e4], []))
    assert dhdt == ports == diss == 0.0


@pytest.mark.parametrize(("low", "high"), [(0.5, 0.5), (0.0, float("nan")), (-float("inf"), 1.0)])
def test_ideal_actuator_refuses_a_bad_range(low, high):
    with pytest.raises(ParameterError, match="pitch_min < pitch_max"):
        ideal_pitch_actuator(pitch_min=low, pitch_max=high)


@pytest.fixture(scope="module")
def nrel_pair():
    """The NREL 5 MW (its file's ideal actuators) and the same turbine with second-order actuators at ROSCO's
    PA_CornerFreq and PA_Damping, 4 sections, trimmed at 14 m/s; the linear plants from the collective pitch
    reference and the generator torque command to the generator speed."""
    from wecs_ocp.linear.linearize import linearize
    from wecs_ocp.linear.trim import controlled_trim
    from wecs_ocp.model.turbine import build_model
    from wecs_ocp.parameters import SecondOrderPitchParams, load_turbine
    ideal = load_turbine("nrel5mw")
    p = ideal.pitch
    lag = replace(ideal, pitch=SecondOrderPitchParams(natural_frequency=W, damping_ratio=ZETA, pitch_min=p.pitch_min,
                                                      pitch_max=p.pitch_max, pitch_rate_limit=p.pitch_rate_limit))
    out = []
    for t in (ideal, lag):
        m = build_model(t, "dq", sections=4)
        op = controlled_trim(m, 14.0)
        lm = linearize(op, outputs=[m.signals["generator_speed"]],
                       inputs=[m.dae.role_name("u", "generator_torque_ref")] + m.pitch_inputs())
        out.append((m, op, lm))
    return out


def test_nrel5mw_file_has_ideal_actuators_and_no_pitch_states(nrel_pair):
    (m, _, _), (lag, _, _) = nrel_pair
    assert m.turbine.pitch.kind == "ideal" and not m.dae.find("x", family="pitch")
    assert lag.dae.n_x == m.dae.n_x + 6   # two states per blade in the second-order actuator
    assert [m.dae.outputs[m.dae.index("y", m.signals[f"pitch{k}"])].role for k in (1, 2, 3)] == ["pitch"] * 3


def test_ideal_and_second_order_turbines_trim_alike_and_differ_by_the_actuator_lag(nrel_pair):
    """The lag's DC gain is one: the same controlled trim. Linear: G_lag(s) = G_ideal(s) w^2 / (s^2 + 2 zeta w s + w^2)
    on the pitch input, G_lag = G_ideal on the torque input."""
    (m, a, la), (_, b, lb) = nrel_pair
    assert a.pitch == pytest.approx(b.pitch, abs=1e-9)
    assert a.value(m.signals["generator_speed"]) == pytest.approx(b.value(m.signals["generator_speed"]), rel=1e-9)
    for s in (0.1j, 0.57j, 2.0j):
        gi, gl = la(s)[0], lb(s)[0]
        h = W**2 / (s**2 + 2 * ZETA * W * s + W**2)
        assert gl[0] == pytest.approx(gi[0], rel=1e-6)
        np.testing.assert_allclose(gl[1:], gi[1:] * h, rtol=1e-6)


def test_a_fast_second_order_actuator_trims_to_the_ideal_point(nrel_pair):
    """w = 31.4 rad/s (10 x PA_CornerFreq): in the trim's march towards feather each step's guess starts the actuators
    at the step's reference (a lagging one saturates the fast actuator's rate reference, where the Jacobian loses the
    pitch); the lag's unit DC gain gives the ideal turbine's point."""
    from wecs_ocp.linear.trim import controlled_trim
    from wecs_ocp.model.turbine import build_model
    (m, a, _), (lag, _, _) = nrel_pair
    p = lag.turbine.pitch
    fast = build_model(replace(lag.turbine, pitch=replace(p, natural_frequency=10 * W)), "dq", sections=4)
    op = controlled_trim(fast, 14.0)
    assert op.pitch == pytest.approx(a.pitch, abs=1e-9) and op.residual_norm < 1e-8
    assert op.value(fast.signals["generator_speed"]) == pytest.approx(a.value(m.signals["generator_speed"]), rel=1e-9)


def test_without_limits_the_actuators_follow_their_laws_beyond_the_limits(rng):
    """pitch_limits=False (the optimiser's model): theta'' = w^2 (u - theta) - 2 zeta w theta' at any
    reference and rate, and the ideal actuator's pitch is the reference itself."""
    act = second_order_pitch_actuator(frequency=W, damping=ZETA, limits=False, **LIMITS)
    ideal = ideal_pitch_actuator(pitch_min=LIMITS["pitch_min"], pitch_max=LIMITS["pitch_max"], limits=False)
    for _ in range(50):
        rate, theta, ref = rng.uniform(-1.0, 1.0), rng.uniform(-0.5, 2.0), rng.uniform(-3.0, 3.0)
        ode = act.evaluate(np.array([rate, theta]), u=np.array([ref, rng.uniform(-1e5, 1e5)]))["ode"]
        assert ode[0] == pytest.approx(W**2 * (ref - theta) - 2 * ZETA * W * rate, rel=1e-12, abs=1e-12)
        assert ode[1] == rate
        assert ideal.evaluate(np.zeros(0), u=np.array([ref, 0.0]))["y"][ideal.index("y", "pitch")] == ref
