"""The sampled full-turbine plant of the closed loop."""
import numpy as np
import pytest

from wecs_ocp.model.turbine import build_model
from wecs_ocp.mpc.plant import SampledPlant


def test_initial_state_at_a_high_pitch_holds_its_power(turbine):
    """At 22.3 m/s and 24.9 deg the trim from the default guess fails; the plant starts from the
    scheduled operating point instead, and the state it returns is steady: one sample later the
    electrical power is unchanged to 1e-4 and it is rated power (the pitch was chosen for it)."""
    plant = SampledPlant(build_model(turbine, "dq", pitch_input="voltage"), 0.05)
    x, command = plant.initial_state(22.3396, np.radians(24.86))
    p0 = plant.sample(x, command, 22.3396).power
    p1 = plant.sample(plant.step(x, command, 22.3396, 22.3396), command, 22.3396).power
    assert p1 == pytest.approx(p0, rel=1e-4)
    assert p0 == pytest.approx(turbine.turbine.rated_power, rel=0.01)
