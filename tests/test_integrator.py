"""The integrator wrapper against the analytic response of the rigid rotor (one linear state)."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from wecs_ocp.errors import ParameterError
from wecs_ocp.integrator import ArrayCall, dae_integrator
from wecs_ocp.model.assembly import Link, assemble
from wecs_ocp.model.component import Signal
from wecs_ocp.model.drivetrain.testbench import rotor_inertia
from wecs_ocp.model.structure.reduced import rigid_rotor_inertia
from wecs_ocp.parameters import load_turbine


@pytest.fixture(scope="module")
def turbine():
    return load_turbine()


@pytest.fixture(scope="module")
def rotor(turbine):
    """The rigid rotor driven by a torque ramp T(t) = T0 + c t on its aerodynamic input, the shaft torque held at 0."""
    return assemble("rotor_ramp", [rotor_inertia(turbine)],
                    links=[Link("input:torque", "rotor.torque_aero"), Link("input:shaft", "rotor.torque_shaft")],
                    inputs=[Signal("torque", "N*m"), Signal("shaft", "N*m")])


def ramp_response(t: np.ndarray, w0: float, T0: float, c: float, J: float, D: float) -> np.ndarray:
    """J w' = T0 + c t - D w: w = (T0 - c J / D + c t) / D + (w0 - (T0 - c J / D) / D) exp(-D t / J)."""
    a = (T0 - c * J / D) / D
    return a + c * t / D + (w0 - a) * np.exp(-D * t / J)


@pytest.mark.parametrize("max_order", [None, 2])
@pytest.mark.parametrize("solver", ["auto", "idas"])
def test_ramp_response_matches_the_analytic_solution(turbine, rotor, solver, max_order):
    grid = np.array([0.5, 5.0, 50.0, 400.0, 1500.0])
    T0, c, w0 = 2.0e5, 300.0, 1.0
    F = dae_integrator(rotor, grid, lambda tau, p: ca.vertcat(p[0] + p[1] * tau, 0.0), 2, rtol=1e-10, atol=1e-10,
                       max_order=max_order, solver=solver)
    assert F.class_name() == ("IdasInterface" if solver == "idas" else "CvodesInterface")
    w = np.array(F(x0=w0, p=[T0, c])["xf"]).ravel()
    expected = ramp_response(grid, w0, T0, c, rigid_rotor_inertia(turbine), turbine.hub.damping)
    np.testing.assert_allclose(w, expected, rtol=1e-7)


def test_quadratures_integrate_the_dissipation(turbine, rotor):
    """Free decay from w0 without torque: the bearing dissipates int D w^2 dt = J w0^2 (1 - exp(-2 D t / J)) / 2."""
    J, D, t = rigid_rotor_inertia(turbine), turbine.hub.damping, 300.0
    F = dae_integrator(rotor, t, lambda tau, p: ca.vertcat(0.0, 0.0), 0, rtol=1e-10, atol=1e-8, quadratures=True)
    external, dissipated, modulation = np.array(F(x0=2.0, p=[])["qf"]).ravel()
    assert dissipated == pytest.approx(0.5 * J * 2.0**2 * (1 - np.exp(-2 * D * t / J)), rel=1e-7)
    assert external == modulation == 0.0


def test_bad_arguments_are_named(rotor):
    u = lambda tau, p: ca.vertcat(0.0, 0.0)  # noqa: E731
    with pytest.raises(ParameterError, match="solver 'rk4'"):
        dae_integrator(rotor, 1.0, u, 0, rtol=1e-6, atol=1e-6, solver="rk4")
    with pytest.raises(ParameterError, match="positive and increasing"):
        dae_integrator(rotor, [1.0, 0.5], u, 0, rtol=1e-6, atol=1e-6)
    with pytest.raises(ParameterError, match="no linear solver 'umfpack'"):
        dae_integrator(rotor, 1.0, u, 0, rtol=1e-6, atol=1e-6, linear_solver="umfpack")


@pytest.mark.parametrize("linear_solver", ["qr", "lapacklu"])
def test_linear_solvers_give_the_analytic_response(turbine, rotor, linear_solver):
    grid = np.array([5.0, 50.0])
    F = dae_integrator(rotor, grid, lambda tau, p: ca.vertcat(p[0], 0.0), 1, rtol=1e-10, atol=1e-10,
                       linear_solver=linear_solver, compiled=False)
    w = np.array(F(x0=1.0, p=[2.0e5])["xf"]).ravel()
    expected = ramp_response(grid, 1.0, 2.0e5, 0.0, rigid_rotor_inertia(turbine), turbine.hub.damping)
    np.testing.assert_allclose(w, expected, rtol=1e-7)


def test_array_call_gives_the_analytic_response_and_each_calls_own_counters(turbine, rotor):
    """On numpy arrays through the function's buffer: the ramp response as above, the outputs in the
    integrator's shape, and each call's evaluation counters its own (the buffer's memory sums them)."""
    grid = np.array([5.0, 50.0, 400.0])
    F = dae_integrator(rotor, grid, lambda tau, p: ca.vertcat(p[0] + p[1] * tau, 0.0), 2, rtol=1e-10, atol=1e-10,
                       quadratures=True)
    call = ArrayCall(F, ("x0", "p"), ("xf", "qf"))
    plain = F(x0=1.0, p=[2.0e5, 300.0])
    plain_stats = F.stats()
    for _ in range(2):
        out = call(x0=1.0, p=np.array([2.0e5, 300.0]))
        assert out["xf"].shape == (1, 3) and out["qf"].shape == (3, 3)
        np.testing.assert_allclose(out["xf"].ravel(), ramp_response(grid, 1.0, 2.0e5, 300.0, rigid_rotor_inertia(turbine),
                                                                    turbine.hub.damping), rtol=1e-7)
        np.testing.assert_array_equal(out["qf"], np.array(plain["qf"]))
        stats = call.stats()
        for key in ("nsteps", "n_call_daeF", "n_call_jacF"):
            assert stats[key] == plain_stats[key] > 0, key
