"""Trim: residuals over the operating range, the power target, failures, conservation at the trim."""
import numpy as np
import pytest

from wecs_ocp.errors import ParameterError, TrimError
from wecs_ocp.linear.trim import TrimFailure, operating_point, steady_state


def test_trim_converges_3_to_25_m_s_with_residual_below_1e_9(dq_angle):
    op = None
    rated = dq_angle.turbine.turbine.rated_power
    for wind in np.arange(3.0, 25.01, 1.0):
        op = operating_point(dq_angle, float(wind), guess=op)
        assert op.residual_norm < 1e-9, wind
        power = op.value(dq_angle.signals["electrical_power"])
        assert power <= rated + 1e-3
        if op.pitch > 0:   # the pitch is only used to hold rated power
            assert power == pytest.approx(rated, abs=1e-3)


def test_default_guess_converges_everywhere_without_warm_start(dq_voltage):
    for wind in (3.0, 11.0, 19.0, 25.0):
        assert operating_point(dq_voltage, wind).residual_norm < 1e-9


def test_pitch_and_voltage_inputs_give_the_same_operating_point(dq_angle, dq_voltage):
    a = operating_point(dq_angle, 16.0)
    v = operating_point(dq_voltage, 16.0)
    assert a.pitch == pytest.approx(v.pitch, abs=1e-9)
    for name in ("hub.omega", "blade1.flap.d1", "tower.fa.d1", "generator.psi_qs"):
        assert a.value(name) == pytest.approx(v.value(name), rel=1e-8, abs=1e-12)


def test_trim_is_an_equilibrium_of_the_energy_balance(op13):
    """At a steady state dH/dt = 0, so the external power in equals the dissipation (conservation)."""
    dae = op13.model.dae
    H, diss, ext, dHdt, mod = (float(v) for v in dae.energy_function(0.0, op13.x, op13.z, op13.u, []))
    assert abs(dHdt) < 1e-6 * diss
    assert ext + mod - diss == pytest.approx(0.0, abs=1e-6 * diss)


def test_summary_is_consistent(op13):
    s = op13.summary()
    ratio = op13.model.turbine.gearbox.ratio
    assert s["generator_speed_rad_s"] == pytest.approx(ratio * s["rotor_speed_rad_s"], rel=1e-9)
    assert s["aero_power_w"] > s["electrical_power_w"] > 0      # losses in drivetrain and generator
    assert len(s["axial_induction"]) == op13.model.blade.n_sections
    assert 0 < s["cp"] < 16 / 27


def test_unreachable_power_target_raises_with_residuals_by_name(dq_voltage):
    with pytest.raises(TrimFailure) as info:
        steady_state(dq_voltage, 6.0, 0.0, power=5e6)
    assert isinstance(info.value, TrimError)
    assert info.value.status and info.value.status != "converged"
    assert info.value.residuals and all(np.isfinite(v) for v in info.value.residuals.values())
    assert str(info.value).count("(") >= 3   # the largest residuals are named in the message


def test_bad_arguments(dq_voltage):
    with pytest.raises(ParameterError, match="wind must be > 0"):
        steady_state(dq_voltage, 0.0)
    with pytest.raises(ParameterError, match="not both"):
        steady_state(dq_voltage, 10.0, power=1e5, rotor_speed=5.0)


def test_prescribed_rotor_speed_holds_the_speed(dq_voltage):
    op = steady_state(dq_voltage, 0.01, 0.0, rotor_speed=3.0)
    assert op.residual_norm < 1e-9
    assert op.value("hub.omega") == 3.0
    assert op.value("blade2.edge.v3") == pytest.approx(3.0 * dq_voltage.blade.section_radius[2], rel=1e-6)
