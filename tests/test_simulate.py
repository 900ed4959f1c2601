"""IDAS simulation of an assembled model: energy audit, result files, failure handling."""

import casadi as ca
import numpy as np
import pytest

from wecs_ocp import wind
from wecs_ocp.errors import ParameterError, SimulationError
from wecs_ocp.results import TimeSeries
from wecs_ocp.simulate import SimulationOptions, energy_balance_error, simulate


def rotor_inputs(dae, torque):
    ins = {n: 0.0 for n in dae.input_names}
    for b in (1, 2, 3):
        for i in (1, 2, 3):
            ins[f"blade{b}.s{i}.f_tangential"] = wind.ramp(0.0, 1000.0, 0.0, 5.0, 20.0)
            ins[f"blade{b}.s{i}.f_axial"] = wind.ramp(0.0, 3000.0, 0.0, 5.0, 20.0)
    ins["lss_torque"] = torque
    return ins


@pytest.fixture(scope="module")
def rotor(turbine, structural_rotor):
    return structural_rotor(turbine)


def test_energy_audit_and_steady_torque(rotor):
    t = ca.MX.sym("t")
    torque = ca.Function("T", [t], [-3 * 35100.0 * ca.fmin(t / 5.0, 1.0)])
    r = simulate(rotor, 20.0, np.zeros(rotor.n_x), rotor_inputs(rotor, torque), dt=0.02,
                 options=SimulationOptions(rtol=1e-8, atol=1e-8))
    assert r.meta["complete"]
    assert energy_balance_error(r) < 1e-4
    # 1000 N on each section: the blade root carries 1000 * (3.9 + 11.7 + 19.5) = 35.1 kN m
    assert -r["blade1.root_edge.moment"][-1] == pytest.approx(35100.0, rel=0.02)


def test_result_file_round_trip(rotor, tmp_path):
    r = simulate(rotor, 1.0, np.zeros(rotor.n_x), rotor_inputs(rotor, 0.0), dt=0.05)
    path = r.save(tmp_path / "run.csv")
    back = TimeSeries.from_csv(path)
    assert back.names == r.names and back.units == r.units
    assert np.array_equal(back.t, r.t) and np.array_equal(back.data, r.data)
    assert back.meta == r.meta


def test_failure_keeps_partial_results(rotor):
    t = ca.MX.sym("t")
    # the rotor's torque, not a number between the output times 0.70 and 0.71 s: the inputs' check on
    # the output grid passes it, IDAS fails on it
    broken = ca.Function("T", [t], [ca.if_else(ca.logic_and(t > 0.7005, t < 0.7095), np.nan, -3 * 35100.0)])
    with pytest.raises(SimulationError, match=r"IDAS failed between t = .* fastest-changing state") as info:
        simulate(rotor, 2.0, np.zeros(rotor.n_x), rotor_inputs(rotor, broken), dt=0.01,
                 options=SimulationOptions(chunks=40))
    partial = info.value.partial
    assert isinstance(partial, TimeSeries) and not partial.meta["complete"]
    assert 0.5 <= partial.t[-1] < 1.0 and np.all(np.isfinite(partial.data))


def test_bad_arguments(rotor):
    with pytest.raises(ParameterError, match="no value given for the input"):
        simulate(rotor, 1.0, np.zeros(rotor.n_x), {})
    with pytest.raises(ParameterError, match="t_end > t0"):
        simulate(rotor, -1.0, np.zeros(rotor.n_x), rotor_inputs(rotor, 0.0))


def test_non_finite_input_is_caught_before_idas(rotor):
    t = ca.MX.sym("t")
    nan_from_half = ca.Function("T", [t], [ca.if_else(t >= 0.5, ca.MX(float("nan")), ca.MX(0.0))])
    with pytest.raises(ParameterError, match=r"lss_torque at t = 0.5 s\) is nan"):
        simulate(rotor, 1.0, np.zeros(rotor.n_x), rotor_inputs(rotor, nan_from_half), dt=0.1)


def test_one_p_amplitude_is_the_fitted_first_harmonic():
    """A mean, a 1P sine of amplitude 3 at an arbitrary phase and a 3P ripple, over 2.5 revolutions
    at uneven spacing: the fit returns 3 to rounding; a fixed azimuth is refused."""
    from wecs_ocp.errors import ParameterError
    from wecs_ocp.scenarios import one_p_amplitude

    psi = np.sort(np.random.default_rng(4).uniform(0.0, 5 * np.pi, 400))
    values = 40e3 + 3.0 * np.cos(psi + 0.7) + 0.5 * np.sin(3 * psi)
    assert one_p_amplitude(values, psi) == pytest.approx(3.0, rel=2e-2)
    exact = 40e3 + 3.0 * np.cos(psi + 0.7)
    assert one_p_amplitude(exact, psi) == pytest.approx(3.0, rel=1e-9)
    with pytest.raises(ParameterError, match="azimuth"):
        one_p_amplitude(values, np.full_like(psi, 0.3))
