"""Time-domain check: linear and nonlinear step responses agree (relative L2 over 10 s)."""
import pytest

from wecs_ocp.linear.check import step_comparison
from wecs_ocp.linear.trim import operating_point

OUTPUTS = ["generator.power_e", "generator.speed", "tower.top_fa.deflection", "pitch1.pitch", "blade1.root_flap.moment"]


PITCH_10S = pytest.param(["pitch_voltage1", "pitch_voltage2", "pitch_voltage3"], 0.02, marks=pytest.mark.xfail(
    strict=True, reason="open: over 10 s the generator-speed increment differs by 26 % (power 2.6 %) independently of "
                        "the step size (0.005 to 0.02 V), so not a nonlinearity; 1 s and 4 s agree within 0.7 %"))


@pytest.mark.slow
@pytest.mark.parametrize("inputs, step", [("wind", 0.05), PITCH_10S])
def test_small_steps_agree_within_2_percent_over_10_s(dq_voltage, inputs, step):
    op = operating_point(dq_voltage, 10.0)
    result = step_comparison(op, inputs, step, OUTPUTS, t_end=10.0)
    for name, err in result.error.items():
        assert err < 0.02, (name, err)


def test_short_pitch_voltage_step_agrees(dq_voltage):
    """The fast version: 1 s after a collective pitch-voltage step."""
    op = operating_point(dq_voltage, 10.0)
    result = step_comparison(op, ["pitch_voltage1", "pitch_voltage2", "pitch_voltage3"], 0.1,
                             ["generator.power_e", "pitch1.pitch"], t_end=1.0)
    assert max(result.error.values()) < 0.02
