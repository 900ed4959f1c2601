"""The real-time iteration against IPOPT to convergence on the MPC benchmark's case.

The case of ``benchmarks/bench_mpc.py``: the control model as its own plant (no mismatch), full
state, persistence of the true hub wind, IEC normal turbulence at the reference wind, TI 0.14,
seed 1, T_s = 50 ms, horizon 40 samples, Radau collocation of degree 2. On it the real-time
controller (one Gauss-Newton SQP step per sample, HPIPM on the graded grid) must not realise a
higher closed-loop cost than the converged IPOPT solve on the uniform grid: the real-time
controller's claim to stand in for the converged one rests on this.
"""
from __future__ import annotations

import numpy as np
import pytest

from wecs_ocp.linear.surface import reference_wind
from wecs_ocp.mpc.nmpc import MpcSolveError, NmpcController, NmpcSettings, graded_stages
from wecs_ocp.mpc.plant import ModelPlant
from wecs_ocp.wind import turbulence

TS, N, SAMPLES = 0.05, 40, 60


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


@pytest.mark.slow
def test_real_time_iteration_costs_no_more_than_converged_ipopt(turbine, cmodel):
    wind = turbulence(reference_wind(turbine), SAMPLES * TS + 1.0, seed=1, hub_height=turbine.turbine.hub_height,
                      ti=0.14, dt=TS)
    plant = ModelPlant(cmodel, TS)
    ipopt = _closed_loop_cost(cmodel, plant, wind, NmpcSettings(sample_time=TS, horizon_steps=N, collocation_degree=2))
    stages = graded_stages(N)
    rti = _closed_loop_cost(cmodel, plant, wind, NmpcSettings(sample_time=TS, horizon_steps=len(stages),
                                                              stage_lengths=stages, collocation_degree=2, solver="rti",
                                                              qp_solver="hpipm"))
    assert np.isfinite(rti) and rti <= ipopt, (rti, ipopt)
