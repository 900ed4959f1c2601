"""Benchmark: the closed loop's sampled plant, and 120 s of the real-time NMPC against it.

Run on demand (not a test):  python benchmarks/bench_plant.py [--quick]

The sampled ``dq`` plant (:class:`wecs_ocp.mpc.plant.SampledPlant`, the paper's turbine, the
servos' position loop) steps 50 ms samples with a pitch reference swinging 1.7 deg about 10 deg
at 0.08 Hz and a hub wind random-walking from 16 m/s (seeded). Its two aerodynamic forms, each at
its tolerance (:data:`~wecs_ocp.mpc.plant.PLANT_TOLERANCE`): the section inflow angles as the
DAE's algebraic variables (IDAS, 1e-5, the closed loop's default) against the ODE form, the BEM
solved by the rootfinder inside every residual (CVODES, 1e-4). Both are compared with the ODE
form integrated at 1e-8 (BDF order 5): the largest error of the electrical power, the tower-base
moment and the generator speed over the run, relative to the signal's largest magnitude.

Then the closed-loop study's run (:func:`wecs_ocp.batch.closed_loop_kind.closed_loop_case`, the
settings of ``studies/mpc_closed_loop.py``): the real-time iteration with the EKF against the
``dq`` plant in IEC turbulence at 16 m/s, seed 1, 120 s (20 s with ``--quick``), the models
built beforehand, against the study's target of the simulated time in wall time.
"""
from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

from wecs_ocp import load_turbine
from wecs_ocp.model.turbine import build_model
from wecs_ocp.mpc.plant import SampledPlant

try:
    from benchmarks.report import figure
except ImportError:   # run as a script
    from report import figure  # type: ignore[no-redef]

SAMPLE_TIME, WIND, PITCH = 0.05, 16.0, np.radians(10.0)
SIGNALS = ("electrical_power", "tower_base_moment", "generator_speed")
STUDY = {"mean_wind": 16.0, "controller": "mpc-rti", "ti": 0.14, "plant": "dq", "dynamic_inflow": "none",
         "dynamic_stall": "none", "gravity": "file", "full_field": False, "horizon_steps": 40,
         "collocation_degree": 2, "series": False, "plant_aero": "algebraic"}


def plant_run(turbine, aero: str, n: int, tol: float | None = None, order: int = 2) -> tuple[np.ndarray, float]:
    """The recorded ``SIGNALS`` after each of ``n`` samples (n x 3) and the wall time per sample (s)."""
    plant = SampledPlant(build_model(turbine, "dq", pitch_input="angle", aero=aero), SAMPLE_TIME, rtol=tol, atol=tol,
                         max_order=order)
    winds = WIND + np.cumsum(np.random.default_rng(1).normal(size=n + 1) * 0.2)
    x, hold = plant.initial_state(WIND, PITCH)
    out = np.empty((n, len(SIGNALS)))
    start = time.perf_counter()
    for k in range(n):
        command = hold + 0.03 * np.sin(0.5 * k * SAMPLE_TIME)
        x = plant.step(x, command, winds[k], winds[k + 1])
        s = plant.sample(x, command, winds[k + 1])
        out[k] = (s.power, s.tower_base_moment, s.generator_speed)
    return out, (time.perf_counter() - start) / n


def plant_forms(quick: bool) -> list[dict[str, Any]]:
    """The per-sample cost of the two forms and their errors against the tight reference."""
    turbine = load_turbine()
    n = 20 if quick else 60
    reference, _ = plant_run(turbine, "rootfinder", n, tol=1e-8, order=5)
    scale = np.max(np.abs(reference), axis=0)
    runs = {aero: plant_run(turbine, aero, n) for aero in ("algebraic", "rootfinder")}
    errors = {aero: np.max(np.abs(y - reference), axis=0) / scale for aero, (y, _) in runs.items()}
    row = figure(f"sampled dq plant, per 50 ms sample: algebraic inflow (IDAS 1e-5), {n} samples", runs["algebraic"][1],
                 "s", "the ODE form (rootfinder BEM in each residual, CVODES 1e-4)", runs["rootfinder"][1])
    for aero, err in errors.items():
        for signal, e in zip(SIGNALS, err, strict=True):
            row[f"{aero}_{signal}_error"] = float(e)
    return [row]


def study_run(quick: bool) -> list[dict[str, Any]]:
    """Wall time of one closed-loop study run of the real-time NMPC against the ``dq`` plant."""
    from wecs_ocp.batch.closed_loop_kind import closed_loop_case

    turbine = load_turbine()
    t_end = 20.0 if quick else 120.0
    closed_loop_case(turbine, {**STUDY, "t_end": 0.5}, 1)   # builds the models, the NMPC and the plant's code
    start = time.perf_counter()
    result = closed_loop_case(turbine, {**STUDY, "t_end": t_end}, 1)
    wall = time.perf_counter() - start
    row = figure(f"closed-loop study run: real-time NMPC + EKF against the dq plant, {t_end:g} s at 16 m/s", wall, "s",
                 "the simulated time", t_end, target=1.0)
    row["solve_time_median_s"] = result["solve_time_median_s"]
    row["solve_time_max_s"] = result["solve_time_max_s"]
    return [row]


def run(quick: bool) -> list[dict[str, Any]]:
    """The figures of this benchmark (protocol of benchmarks/report.py)."""
    return plant_forms(quick) + study_run(quick)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="20 plant samples and 20 s of the closed loop")
    args = parser.parse_args()
    for row in run(args.quick):
        print(f"{row['name']:<80} {row['value']:9.4f} s   peer {row['peer']}: {row['peer_value']:9.4f} s   "
              f"ratio {row['ratio_is']} = {row['ratio']:.2f}")
        extra = {k: v for k, v in row.items() if k not in ("name", "value", "peer", "peer_value", "ratio", "target",
                                                           "unit", "ratio_is")}
        for k, v in extra.items():
            print(f"    {k}: {v:.3g}")


if __name__ == "__main__":
    main()
