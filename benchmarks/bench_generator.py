"""Benchmark: 2 s of the induction generator on the grid, abc frame vs dq frame, with IDAS.

Run on demand (not a test):  python benchmarks/bench_generator.py

Scenario: the generator connected to the stiff grid at synchronous speed with zero flux (the
inrush at connection), driven by the rated shaft torque of the paper (2.334 kN m), 2 s. Each
frame is simulated by :func:`wecs_ocp.simulate.simulate` in one IDAS call over a 1 ms output
grid (``chunks=1``, no restart per output point), rtol = atol = 1e-8; the wall time includes
building the integrator, the energy quadratures and evaluating the outputs. The best of five
runs is reported. The final speed and the mean torque of the last 0.2 s are printed for both
frames as a cross-check.
"""
from __future__ import annotations

import time

import numpy as np

from wecs_ocp.model.drivetrain.generator import synchronous_speed
from wecs_ocp.model.drivetrain.testbench import generator_on_grid
from wecs_ocp.parameters import load_turbine
from wecs_ocp.simulate import SimulationOptions, simulate

T_END, DT, TORQUE, REPEAT = 2.0, 1e-3, 2334.0, 5


def main() -> None:
    turbine = load_turbine()
    options = SimulationOptions(rtol=1e-8, atol=1e-8, chunks=1)
    inputs = {"generator.torque_shaft": TORQUE, "grid.voltage_pu": 1.0}
    wall = {}
    for frame in ("abc", "dq"):
        bench = generator_on_grid(turbine, frame)
        x0 = np.zeros(bench.n_x)
        x0[bench.index("x", "generator.omega_m")] = synchronous_speed(turbine)
        best = np.inf
        for _ in range(REPEAT):
            start = time.perf_counter()
            r = simulate(bench, T_END, x0, inputs, dt=DT, options=options)
            best = min(best, time.perf_counter() - start)
        wall[frame] = best
        tail = r.t > T_END - 0.2
        print(f"{frame:>3}: {bench.n_x:2d} states, wall time {best * 1e3:8.2f} ms "
              f"(best of {REPEAT}), final speed {r['generator.omega_m'][-1]:.6f} rad/s, "
              f"mean torque last 0.2 s {r['generator.torque_e'][tail].mean():.3f} N m")
    print(f"ratio abc / dq: {wall['abc'] / wall['dq']:.2f}")


if __name__ == "__main__":
    main()
