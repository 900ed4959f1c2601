"""Benchmark: 2 s of the induction generator on the grid, abc frame vs dq frame, with IDAS.

Run on demand (not a test):  python benchmarks/bench_generator.py

Scenario: the generator connected to the stiff grid at synchronous speed with zero flux (the
inrush at connection), driven by the rated shaft torque of the paper (2.334 kN m), 2 s. Each
frame is integrated by one ``casadi.integrator('idas')`` call over a 1 ms output grid (no
restart per output point), rtol = atol = 1e-8; the best of five runs is reported. The final
speed and the mean torque of the last 0.2 s are printed for both frames as a cross-check.
"""
from __future__ import annotations

import time

import numpy as np

from wecs_ocp.model.drivetrain.generator import synchronous_speed
from wecs_ocp.model.drivetrain.testbench import generator_on_grid, integrate
from wecs_ocp.parameters import load_turbine

T_END, DT, TORQUE, REPEAT = 2.0, 1e-3, 2334.0, 5


def main() -> None:
    turbine = load_turbine()
    t = np.linspace(0.0, T_END, int(round(T_END / DT)) + 1)
    wall = {}
    for frame in ("abc", "dq"):
        bench = generator_on_grid(turbine, frame)
        x0 = np.zeros(bench.x.shape[0])
        x0[bench.state_index("generator.omega_m")] = synchronous_speed(turbine)
        u = np.zeros(bench.u.shape[0])
        u[bench.input_index("generator.torque_shaft")] = TORQUE
        u[bench.input_index("grid.voltage_pu")] = 1.0
        best = np.inf
        for _ in range(REPEAT):
            start = time.perf_counter()
            X = integrate(bench.x, bench.u, bench.ode, x0, t, u, rtol=1e-8, atol=1e-8, label=frame)
            best = min(best, time.perf_counter() - start)
        wall[frame] = best
        torque = np.array(bench.evaluator(["generator.torque_e"]).map(X.shape[1])(X, np.tile(u[:, None], X.shape[1])))
        tail = t > T_END - 0.2
        print(f"{frame:>3}: {len(bench.state_names):2d} states, wall time {best * 1e3:8.2f} ms "
              f"(best of {REPEAT}), final speed {X[bench.state_index('generator.omega_m'), -1]:.6f} rad/s, "
              f"mean torque last 0.2 s {torque[0, tail].mean():.3f} N m")
    print(f"ratio abc / dq: {wall['abc'] / wall['dq']:.2f}")


if __name__ == "__main__":
    main()
