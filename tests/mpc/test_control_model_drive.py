"""The control model's armature sees the commanded voltage; the plant's drive limits it.

The NMPC keeps the voltage and the current within the drive's limits by its bounds, so its
model leaves the drive's clips out (:func:`~wecs_ocp.mpc.model.control_model`): inside an NLP a
clip is a kink with a zero gradient beyond it. The current-limiting stage of
:func:`~wecs_ocp.model.pitch.pitch_servo` binds well inside those bounds (at half the current
limit from 2/3 of the voltage limit); with it in the control model IPOPT needed 23.5 iterations
in median instead of 17, and fatrop failed 8 and the graded IPOPT 12 of the benchmark's 120
samples (``docs/mpc.md``). The plant (:class:`~wecs_ocp.mpc.plant.ModelPlant`) keeps the limits.
"""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from wecs_ocp.model.pitch import CURRENT_LOOP_TIME_CONSTANT


def _servo(cmodel):  # noqa: ANN001, ANN202
    pp = cmodel.turbine.pitch
    return pp, cmodel.index("pitch_current"), cmodel.index("pitch_rate")


def test_armature_equation_is_the_unlimited_one_across_the_nmpc_bounds(cmodel):
    """L i' = u - R i - k N w (the servo's armature, from the turbine's parameters) with its
    gradients 1/L and -R/L, at every voltage within +-V_lim and current within +-I_lim."""
    pp, i_cur, i_rate = _servo(cmodel)
    x, u = ca.SX.sym("x", cmodel.nx), ca.SX.sym("u")
    row = cmodel.ode(x, u, 16.0)[i_cur]
    f = ca.Function("armature", [x, u], [row, ca.jacobian(row, u), ca.jacobian(row, x)[i_cur]])
    rate = 0.5 * pp.pitch_rate_limit
    for current in np.linspace(-0.9, 0.9, 5) * pp.current_limit:
        for volts in np.linspace(-1.0, 1.0, 9) * pp.voltage_limit:
            xs = np.array(cmodel.nominal, dtype=float)
            xs[i_cur], xs[i_rate] = current, rate
            di, d_du, d_di = (float(v) for v in f(xs, volts))
            emf = pp.motor_constant * pp.gear_ratio * rate
            assert di == pytest.approx((volts - pp.armature_resistance * current - emf) / pp.armature_inductance,
                                       rel=1e-9, abs=1e-6)
            assert d_du == pytest.approx(1.0 / pp.armature_inductance, rel=1e-12)
            assert d_di == pytest.approx(-pp.armature_resistance / pp.armature_inductance, rel=1e-9)


def test_plant_keeps_the_drives_current_limiting_stage(cmodel):
    """At half the current limit and 0.9 V_lim the plant's drive holds i' = (I_lim - i) / tau_c
    (pitch_servo's current loop), where the control model's armature takes the whole command."""
    pp, i_cur, i_rate = _servo(cmodel)
    dae = cmodel.model.dae
    xs = np.array(cmodel.nominal, dtype=float)
    xs[i_cur], xs[i_rate] = 0.5 * pp.current_limit, 0.0
    volts = 0.9 * pp.voltage_limit
    inputs = np.zeros(dae.n_u)
    inputs[dae.role("u", "wind")], inputs[dae.role("u", "grid_voltage")] = 16.0, 1.0
    inputs[dae.index("u", "pitch_voltage")] = volts
    plant = float(dae.function(0.0, cmodel.full_state(xs), [], inputs, [])[0][dae.role("x", "pitch_current")])
    model = float(cmodel.ode(xs, volts, 16.0)[i_cur])
    assert plant == pytest.approx((pp.current_limit - xs[i_cur]) / CURRENT_LOOP_TIME_CONSTANT, rel=1e-9)
    assert model == pytest.approx((volts - pp.armature_resistance * xs[i_cur]) / pp.armature_inductance, rel=1e-9)
    assert model > 1.2 * plant
