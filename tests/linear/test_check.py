"""Time-domain check: linear and nonlinear step responses agree (relative L2 over 10 s)."""
import pytest

from wecs_ocp.linear.check import step_comparison
from wecs_ocp.linear.trim import operating_point
from wecs_ocp.simulate import SimulationOptions

OUTPUTS = ["generator.power_e", "generator.speed", "tower.top_fa.deflection", "pitch1.pitch", "blade1.root_flap.moment"]


# The nonlinear reference must be integrated well below the size of the response: a 0.02 V
# pitch-voltage step moves the generator speed by 1e-4 rad/s, and at rtol 1e-8 the IDAS error on
# 314 rad/s is a few 1e-6 rad/s over 10 s (a 7 % apparent mismatch, 0.03 % at rtol 1e-10). With
# 0.1 V (0.1 deg of pitch in 10 s) at rtol 1e-9 the mismatch is 1 %, most of it the aerodynamics'
# curvature.
PITCH = ["pitch_voltage1", "pitch_voltage2", "pitch_voltage3"]


@pytest.mark.slow
@pytest.mark.parametrize("inputs, step", [("wind", 0.05), (PITCH, 0.1)])
def test_small_steps_agree_within_2_percent_over_10_s(dq_voltage, inputs, step):
    op = operating_point(dq_voltage, 10.0)
    result = step_comparison(op, inputs, step, OUTPUTS, t_end=10.0,
                             options=SimulationOptions(rtol=1e-9, atol=1e-9, chunks=1))
    for name, err in result.error.items():
        assert err < 0.02, (name, err)


def test_short_pitch_voltage_step_agrees(dq_voltage):
    """The fast version: 1 s after a collective pitch-voltage step."""
    op = operating_point(dq_voltage, 10.0)
    result = step_comparison(op, ["pitch_voltage1", "pitch_voltage2", "pitch_voltage3"], 0.1,
                             ["generator.power_e", "pitch1.pitch"], t_end=1.0)
    assert max(result.error.values()) < 0.02
