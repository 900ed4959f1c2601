"""The control model: equilibria, the generator curve and the modes against their sources."""
import casadi as ca
import numpy as np
import pytest

from wecs_ocp.model.drivetrain.testbench import torque_slip_curve
from wecs_ocp.model.structure.reduced import modal_tower_component


def test_rated_equilibrium_is_rated_power_and_balances_torque(cmodel):
    x, v = cmodel.steady_state(16.0, power=750e3)
    y = np.array(cmodel.output(x, v, 16.0)).ravel()
    assert y[cmodel.output_index("power")] == pytest.approx(750e3, rel=1e-9)
    assert np.max(np.abs(np.array(cmodel.ode(x, v, 16.0)).ravel())) < 1e-6
    # steady: aero torque = shaft torque + bearing damping
    aero, shaft = y[cmodel.output_index("aero_torque")], y[cmodel.output_index("lss_torque")]
    assert aero - shaft == pytest.approx(cmodel.turbine.hub.damping * x[0], rel=1e-6)


def test_generator_fit_reproduces_the_dq_generator(turbine, cmodel):
    assert cmodel.params["generator_fit_error_nm"] < 1e-3
    curve = torque_slip_curve(turbine, np.array([-0.0017]))
    w_g = (1 + 0.0017) * cmodel.params["omega_sync"]
    x = np.array([w_g, w_g, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2])
    p = float(cmodel.output(x, 0.0, 16.0)[cmodel.output_index("power")])
    assert p == pytest.approx(curve["power_w"][0], rel=1e-6)


def test_tower_mode_frequency(turbine, cmodel):
    """The linearised model has the modal tower's fore-aft frequency (aero damping shifts it little)."""
    x, v = cmodel.steady_state(16.0, power=750e3)
    xs = ca.SX.sym("x", 8)
    A = np.array(ca.Function("A", [xs], [ca.jacobian(cmodel.ode(xs, v, 16.0), xs)])(x))
    freqs = np.abs(np.linalg.eigvals(A).imag) / (2 * np.pi)
    f_t = cmodel.params["tower_frequency_hz"]
    assert np.min(np.abs(freqs - f_t)) < 0.02 * f_t
    top = turbine.nacelle.mass + turbine.hub.mass + 3 * turbine.blade.total_mass
    assert modal_tower_component(turbine, top, turbine.nacelle.tilt_inertia).meta["frequency_hz"] == pytest.approx(f_t)
