"""Pitch servo (paper §2.5): limits, the sign of the aerodynamic load, analytic steady speed, power balance."""
from __future__ import annotations

import numpy as np
import pytest

from wecs_ocp.errors import ParameterError
from wecs_ocp.model.pitch import pitch_controller, pitch_load_torque, pitch_servo
from wecs_ocp.parameters import load_turbine
from wecs_ocp.pitch_response import pitch_step_response

RTOL_LIMIT = 1e-6  # integration error allowed on top of a limit (the exact solution never crosses it)


@pytest.fixture(scope="module")
def turbine():
    return load_turbine()


@pytest.mark.parametrize(("kind", "step", "load"), [
    ("voltage", 100.0, 0.0), ("voltage", -100.0, 10e3), ("voltage", 60.0, -20e3),
    ("pitch", np.radians(10.0), 0.0), ("pitch", np.radians(-1.5), 15e3), ("pitch", np.radians(20.0), -15e3),
])
def test_voltage_and_current_limits_hold(turbine, kind, step, load):
    pp = turbine.pitch
    r = pitch_step_response(turbine, kind=kind, step=step, load_torque=load, t_end=2.0)
    assert np.abs(r["voltage"]).max() <= pp.voltage_limit
    assert np.abs(r["current"]).max() <= pp.current_limit * (1 + RTOL_LIMIT)
    assert np.abs(r["current"]).max() > 0.9 * pp.current_limit  # the limit was actually reached


def test_current_limiter_points_inwards_on_random_states(turbine):
    """At the current limit di/dt <= 0 for any command, while the back-EMF stays within the supply."""
    pp = turbine.pitch
    servo = pitch_servo(turbine)
    w_max = (pp.voltage_limit + pp.armature_resistance * pp.current_limit) / (pp.motor_constant * pp.gear_ratio)
    rng = np.random.default_rng(5)
    for _ in range(200):
        sign = rng.choice([-1.0, 1.0])
        x = np.array([sign * pp.current_limit, rng.uniform(-0.99, 0.99) * w_max, 0.0])
        u = np.array([rng.uniform(-300, 300), rng.uniform(-3e4, 3e4)])
        out = servo.evaluate(x, u=u)
        assert sign * out["ode"][0] <= 1e-9
        assert abs(out["y"][servo.index("y", "voltage_applied")]) <= pp.voltage_limit


def test_pitching_moment_sign_and_analytic_steady_speed(turbine):
    """Nose-down moment (C_M < 0) pushes towards feather; steady rate w = (N k V / R + T) / (B + N^2 k^2 / R)."""
    pp = turbine.pitch
    T = pitch_load_torque(-2000.0)  # nose-down 2 kN m
    assert T == 2000.0
    N, k, R = pp.gear_ratio, pp.motor_constant, pp.armature_resistance
    B = pp.bearing_friction + N**2 * pp.rotor_friction
    for V in (0.0, 40.0):
        r = pitch_step_response(turbine, kind="voltage", step=V, load_torque=T, t_end=1.0)
        w = (N * k * V / R + T) / (B + N**2 * k**2 / R)
        assert r["pitch_rate"][-1] == pytest.approx(w, rel=1e-6)
    assert r["pitch_rate"][-1] > pitch_step_response(turbine, kind="voltage", step=40.0, t_end=1.0)["pitch_rate"][-1]
    drift = pitch_step_response(turbine, kind="voltage", step=0.0, load_torque=T, t_end=1.0)
    assert drift["pitch"][-1] > 0  # unpowered, shorted motor: the blade creeps towards feather
    hold = pitch_step_response(turbine, kind="pitch", step=np.radians(1.0), load_torque=T, t_end=2.0)
    assert hold["current"][-1] == pytest.approx(-T / (N * k), rel=1e-4)  # the motor holds against the load


def test_inner_loop_reaches_the_reference(turbine):
    r = pitch_step_response(turbine, kind="pitch", step=np.radians(5.0), t_end=2.0)
    b = np.degrees(r["pitch"])
    assert b[-1] == pytest.approx(5.0, abs=1e-3)
    assert b.max() < 5.0 * 1.02
    rate = np.degrees(r["pitch_rate"])
    assert rate.max() <= np.degrees(turbine.pitch.pitch_rate_limit) * 1.1  # rate reference clipped, 10 % overshoot
    small = pitch_step_response(turbine, kind="pitch", step=np.radians(0.5), t_end=1.0)
    assert np.degrees(small["pitch"][np.searchsorted(small["t"], 0.3)]) > 0.45  # 90 % within 0.3 s on a small step


@pytest.mark.parametrize("blades", [1, 3])
def test_power_balance_on_random_states(turbine, blades):
    servo = pitch_servo(turbine, blades=blades)
    bal = servo.balance_function
    rng = np.random.default_rng(2)
    for _ in range(50):
        x = rng.normal(size=3) * [50.0, 0.2, 1.0]
        u = rng.normal(size=2) * [150.0, 2e4]
        dH, ports, mod, diss = (float(v) for v in bal(x, [], u, np.zeros(2)))
        p_src = servo.evaluate(x, u=u)["y"][servo.index("y", "p_source")]
        assert diss >= 0.0
        assert abs(dH - (ports + mod + p_src - diss)) <= 1e-9 * max(abs(dH), abs(ports), abs(diss), abs(p_src))


def test_bad_arguments_are_parameter_errors(turbine):
    with pytest.raises(ParameterError, match="blades"):
        pitch_servo(turbine, blades=0)
    with pytest.raises(ParameterError, match="k_p"):
        pitch_controller(turbine, k_p=-1.0)
    with pytest.raises(ParameterError, match="kind"):
        pitch_step_response(turbine, kind="torque", step=1.0)


def test_without_limits_the_armature_takes_the_commanded_voltage(turbine):
    """limits=False (the optimiser's model): L i' = v - R i - k N w at any command and current, the
    applied voltage is the command, and the power balance still closes."""
    pp = turbine.pitch
    servo = pitch_servo(turbine, limits=False)
    rng = np.random.default_rng(7)
    for _ in range(50):
        x = np.array([rng.uniform(-3, 3) * pp.current_limit, rng.uniform(-0.5, 0.5), 0.0])
        v = rng.uniform(-3, 3) * pp.voltage_limit
        out = servo.evaluate(x, u=np.array([v, rng.uniform(-3e4, 3e4)]))
        emf = pp.motor_constant * pp.gear_ratio * x[1]
        assert out["ode"][0] == pytest.approx((v - pp.armature_resistance * x[0] - emf) / pp.armature_inductance, rel=1e-12)
        assert out["y"][servo.index("y", "voltage_applied")] == v
        dH, ports, mod, diss = (float(q) for q in servo.balance_function(x, [], [v, 1e4], np.zeros(2)))
        p_src = servo.evaluate(x, u=np.array([v, 1e4]))["y"][servo.index("y", "p_source")]
        assert abs(dH - (ports + mod + p_src - diss)) <= 1e-9 * max(abs(dH), abs(ports), abs(diss), abs(p_src))
