"""Periodic trim with wind shear: shooting over one revolution (control preset)."""
import numpy as np
import pytest

from wecs_ocp.linear.trim import periodic_steady_state, steady_state
from wecs_ocp.model.turbine import build_model


def test_uniform_inflow_gives_the_steady_trim(turbine):
    model = build_model(turbine, "control")
    r = periodic_steady_state(model, 10.0)
    op = steady_state(model, 10.0)
    omega = r["x"][:, model.dae.index("x", "rotor.omega")]
    assert r["residual"] < 1e-9
    assert np.ptp(omega) < 1e-9 * omega[0]
    assert omega[0] == pytest.approx(op.value("rotor.omega"), rel=1e-9)
    assert r["period"] == pytest.approx(2 * np.pi / omega[0], rel=1e-9)


@pytest.mark.slow
def test_shear_orbit_is_periodic_with_three_per_revolution(turbine):
    """With shear the orbit closes, and an isotropic three-bladed rotor repeats its fixed-frame
    quantities every third of a revolution (3P)."""
    model = build_model(turbine, "control", shear_exponent=0.2)
    r = periodic_steady_state(model, 10.0)
    assert r["residual"] < 1e-6
    omega = r["x"][:, model.dae.index("x", "rotor.omega")]
    n = len(omega)
    assert n % 3 == 0
    assert np.ptp(omega) > 1e-7                                  # shear makes it vary
    assert np.max(np.abs(omega[: n // 3] - omega[n // 3: 2 * n // 3])) < 1e-3 * np.ptp(omega)
