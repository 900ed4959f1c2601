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


@pytest.mark.slow
def test_the_paper_plant_closes_the_loop_with_the_pi(turbine, cmodel):
    """The ``paper`` preset (abc generator) as the plant of the closed loop: 0.5 s of the PI at a
    steady 16 m/s from the scheduled operating point stays at rated power (to 3 %), no fallback."""
    from wecs_ocp.mpc.closed_loop import ClosedLoopSettings, metrics, run_closed_loop
    from wecs_ocp.wind import constant

    r = run_closed_loop(turbine, constant(16.0), 0.5, "pi", ClosedLoopSettings(plant="paper"), model=cmodel)
    m = metrics(r)
    assert r.settings.plant == "paper"
    assert m["power_mean_w"] == pytest.approx(turbine.turbine.rated_power, rel=0.03)
    assert m["constraint_violation_max"] == 0.0
