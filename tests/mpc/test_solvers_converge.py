"""IPOPT on the graded grid and fatrop converge at every sample of the MPC benchmark's first 2 s.

The case of ``benchmarks/bench_mpc.py``: the control model's DAE as the plant (with the drive's
limits), full state, persistence of the true hub wind, IEC normal turbulence at the reference
wind, TI 0.14, seed 1, T_s = 50 ms, horizon 40 samples, Radau collocation of degree 2. With the
drive's clips inside the NMPC's model (a kink and a zero gradient where the current-limiting
stage binds) the graded IPOPT failed at samples 11, 27 and 36 of these 40 and fatrop at 2, 13,
23 and 33, each then running on the shifted plan; without them neither fails in the
benchmark's 120 samples (``docs/mpc.md``).
"""
from __future__ import annotations

import pytest

from wecs_ocp.linear.surface import reference_wind
from wecs_ocp.mpc.nmpc import MpcSolveError, NmpcController, NmpcSettings, graded_stages
from wecs_ocp.mpc.plant import ModelPlant
from wecs_ocp.wind import turbulence

TS, N, SAMPLES = 0.05, 40, 40


def _failed_samples(model, settings: NmpcSettings, turbine) -> list[int]:  # noqa: ANN001
    """The samples at which the solver did not converge (the closed loop then runs the fallback)."""
    # the benchmark's wind series (its 6 s run: the record's length sets the spectrum's phases)
    wind = turbulence(reference_wind(turbine), 7.0, seed=1, hub_height=turbine.turbine.hub_height, ti=0.14, dt=TS)
    plant = ModelPlant(model, TS)
    ctl = NmpcController(model, settings)
    x0, _ = model.steady_state(float(wind(0.0)), power=model.params["rated_power"])
    x, u_prev = plant.initial_state(float(wind(0.0)), float(x0[model.index("pitch")]))
    failed = []
    for k in range(SAMPLES):
        v = float(wind(k * TS))
        try:
            u = ctl.step(plant.full_state(x, u_prev, v), v).u
        except MpcSolveError as exc:
            failed.append(k)
            u = exc.fallback.u if exc.fallback else u_prev
        x = plant.step(x, u, v, float(wind((k + 1) * TS)))
        u_prev = u
    return failed


@pytest.mark.slow
def test_graded_ipopt_converges_at_every_sample(turbine, cmodel):
    stages = graded_stages(N)
    settings = NmpcSettings(sample_time=TS, horizon_steps=len(stages), stage_lengths=stages, collocation_degree=2)
    assert _failed_samples(cmodel, settings, turbine) == []


@pytest.mark.slow
def test_fatrop_converges_at_every_sample(turbine, cmodel):
    settings = NmpcSettings(sample_time=TS, horizon_steps=N, collocation_degree=2, solver="fatrop")
    assert _failed_samples(cmodel, settings, turbine) == []
