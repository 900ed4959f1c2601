"""The real-time iteration against IPOPT to convergence on the MPC benchmark's case.

The case of ``benchmarks/bench_mpc.py``, its first 60 samples: the control model as its own plant
(no mismatch), full state, persistence of the true hub wind, IEC normal turbulence at the
reference wind, TI 0.14, seed 1, T_s = 50 ms, horizon 40 samples, Radau collocation of degree 2.
On it the real-time controller (one Gauss-Newton SQP step per sample on the condensed QP, HPIPM
on the graded grid, the settings' QP defaults) must realise a closed-loop cost that is

- the controller's, not the run's: the same to 0.5 % with the plant integrated to 1e-8 and to
  1e-10. The closed loop amplifies any error of a QP's solution where the pitch rate enters or
  leaves its limit; measured: 12.4689 at both (HPIPM's fastest preset, ``speed_abs``: 12.4464 at
  both; on the uncondensed QP, where HPIPM never met its tolerances, ``speed_abs`` gave 11.93 and
  11.74);
- at or below the converged IPOPT solve's on the uniform grid, IPOPT run to 1e-8: 12.469 against
  12.661, with no allowance; over the benchmark's 120 samples 149.6 against 150.3, over 600
  391.8 against 534.5. At its default tolerance (1e-5, and 1e-2 accepted after 2 iterations)
  IPOPT is no reference: its cost scatters with the plant's tolerance.

The real-time controller's claim to stand in for the converged one rests on this.
"""
from __future__ import annotations

import numpy as np
import pytest

from wecs_ocp.linear.surface import reference_wind
from wecs_ocp.mpc.nmpc import MpcSolveError, NmpcController, NmpcSettings, graded_stages
from wecs_ocp.mpc.plant import ModelPlant
from wecs_ocp.wind import turbulence

TS, N, SAMPLES = 0.05, 40, 60
#: the largest relative change of the RTI's cost between the plant at 1e-8 and at 1e-10: measured
#: below 1e-6 on 60 samples, below 1e-5 on 120 and on 600 (``bench_mpc.py --plant-tolerances``); on
#: the uncondensed QP ``speed_abs`` 1.6 % on 60
REPRODUCIBLE = 5e-3


def _closed_loop_cost(model, plant, wind, settings: NmpcSettings) -> float:  # noqa: ANN001
    """sum_k w_P ((P_k - P_rated) / P_rated)^2 + w_du ((u_k - u_{k-1}) / V_lim)^2 over the samples."""
    ctl = NmpcController(model, settings)
    x0, _ = model.steady_state(float(wind(0.0)), power=model.params["rated_power"])
    x, u_prev = plant.initial_state(float(wind(0.0)), float(x0[model.index("pitch")]))
    P_r, V = model.params["rated_power"], model.params["voltage_limit"]
    cost = 0.0
    for k in range(SAMPLES):
        v = float(wind(k * TS))
        try:
            u = ctl.step(plant.full_state(x, u_prev, v), v).u
        except MpcSolveError as exc:
            u = exc.fallback.u if exc.fallback else u_prev
        power = plant.sample(x, u, v).power
        cost += settings.w_power * ((power - P_r) / P_r) ** 2 + settings.w_voltage_move * ((u - u_prev) / V) ** 2
        x = plant.step(x, u, v, float(wind((k + 1) * TS)))
        u_prev = u
    return float(cost)


@pytest.fixture(scope="module")
def wind(turbine):
    return turbulence(reference_wind(turbine), SAMPLES * TS + 1.0, seed=1, hub_height=turbine.turbine.hub_height,
                      ti=0.14, dt=TS)


def _rti() -> NmpcSettings:
    stages = graded_stages(N)
    return NmpcSettings(sample_time=TS, horizon_steps=len(stages), stage_lengths=stages, collocation_degree=2,
                        solver="rti", qp_solver="hpipm")


@pytest.fixture(scope="module")
def rti_cost(cmodel, wind):
    """The real-time controller's closed-loop cost, the plant integrated to 1e-8 (its default)."""
    return _closed_loop_cost(cmodel, ModelPlant(cmodel, TS, rtol=1e-8, atol=1e-8), wind, _rti())


@pytest.mark.slow
def test_real_time_iteration_cost_does_not_depend_on_the_plant_tolerance(cmodel, wind, rti_cost):
    finer = _closed_loop_cost(cmodel, ModelPlant(cmodel, TS, rtol=1e-10, atol=1e-10), wind, _rti())
    assert np.isfinite(rti_cost) and finer == pytest.approx(rti_cost, rel=REPRODUCIBLE), (rti_cost, finer)


@pytest.mark.slow
def test_real_time_iteration_costs_no_more_than_converged_ipopt(cmodel, wind, rti_cost):
    ipopt = _closed_loop_cost(cmodel, ModelPlant(cmodel, TS), wind,
                              NmpcSettings(sample_time=TS, horizon_steps=N, collocation_degree=2, tol=1e-8))
    assert np.isfinite(rti_cost) and rti_cost <= ipopt, (rti_cost, ipopt)
