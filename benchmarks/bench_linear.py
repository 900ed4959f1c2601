"""Benchmark: trim, linearisation and modal analysis of the dq turbine, the paper's (164 states) and the NREL 5 MW (483).

Run on demand (not a test):  python benchmarks/bench_linear.py [--repeat N] [--quick]

1. One operating point at the first whole m/s above rated (13 m/s: the pitch is solved for the rated power): trim from the
   default guess, exact linearisation, MBC3 and the named modal analysis. Target: under 1 s.
2. The wind-speed Campbell sweep of 12 points (3 to 25 m/s), each a trim (warm started), a
   linearisation, MBC3, modes, and the MAC tracking. Target: under 20 s.
3. Jacobians at the same point: exact (one CasADi call for df/dx and df/du) against central
   finite differences on the same model (2 (n_x + n_u) evaluations of f), timed, with the
   accuracy of each against the other and of FD against a Richardson-extrapolated FD.
   Target: exact at least 20x faster.
4. The same operating point and Jacobians on the NREL 5 MW at 14 m/s: the controlled trim (the
   ROSCO-like law's steady state, pitch solved for the rated speed), the linearisation, MBC3 and the
   modes; the exact Jacobians against central differences. Targets as for the paper's turbine.

The model is built (and its CasADi Functions created) before timing; each figure is the best
of --repeat runs (default 3; 1 with --quick, which also leaves out the Campbell sweep). A time
against its target is reported as the ratio target / time (met at 1 or more). The machine's
other load changes the absolute times; the ratios are measured in the same run. The number of
OpenBLAS threads is left as set by the environment (a busy machine with multi-threaded BLAS slows the dense eigen-solves).
"""
from __future__ import annotations

import argparse
import time
from typing import Any

import casadi as ca
import numpy as np

from wecs_ocp import load_turbine
from wecs_ocp.linear.campbell import campbell_wind
from wecs_ocp.linear.linearize import finite_difference_jacobians, jacobian_function, linearize
from wecs_ocp.linear.mbc import mbc3
from wecs_ocp.linear.modal import modal_analysis
from wecs_ocp.linear.surface import cached_surface
from wecs_ocp.linear.trim import _problem, controlled_trim, operating_point
from wecs_ocp.model.turbine import build_model


def best(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def figure(name: str, value: float, peer: str, peer_value: float, target: float, **extra) -> dict[str, Any]:
    """A figure of the report protocol (benchmarks/report.py): the ratio peer / value, a speed-up."""
    return {"name": name, "value": value, "peer": peer, "peer_value": peer_value, "ratio": peer_value / value,
            "target": target, "unit": "s", **extra}


def jacobian_figure(label: str, model, op, repeat: int) -> dict[str, Any]:
    """Exact Jacobians of the model's ODE at ``op`` against central differences, timed and compared."""
    dae = model.dae
    xs, us = ca.MX.sym("x", dae.n_x), ca.MX.sym("u", dae.n_u)
    ode = dae.function(0.0, xs, ca.MX(dae.n_z, 1), us, ca.MX(0, 1))[0]
    exact_fn = ca.Function("exact", [xs, us], [ca.jacobian(ode, xs), ca.jacobian(ode, us)])

    def exact():
        A, B = exact_fn(op.x, op.u)
        return np.array(A), np.array(B)

    t_exact, (A, B) = best(exact, repeat)
    t_fd, (A_fd, B_fd) = best(lambda: finite_difference_jacobians(op, 1e-6), repeat)
    A_h, _ = finite_difference_jacobians(op, 2e-6)
    A_rich = (4 * A_fd - A_h) / 3   # Richardson: removes the h^2 term of the central difference
    scale = np.max(np.abs(A))
    linearised = np.array(jacobian_function(model)(op.x, op.z, op.u)[3])
    return figure(f"{label}: exact Jacobians ({dae.n_x} x {dae.n_x + dae.n_u})", t_exact,
                  f"central differences ({2 * (dae.n_x + dae.n_u)} evaluations)", t_fd, 20.0,
                  fd_error=float(np.max(np.abs(A_fd - A)) / scale),
                  richardson_error=float(np.max(np.abs(A_rich - A)) / scale),
                  fd_error_B=float(np.max(np.abs(B_fd - B)) / np.max(np.abs(B))),
                  linearisation_consistency=float(np.max(np.abs(linearised - A)) / scale))


def paper_figures(repeat: int, sweep: bool) -> list[dict[str, Any]]:
    """The paper turbine's operating point just above rated, the wind Campbell sweep and the Jacobians."""
    turbine = load_turbine()
    model = build_model(turbine, "dq", pitch_input="voltage")
    wind = float(np.ceil(cached_surface(turbine).load_shape["rated_wind"]))   # just above rated
    _problem(model, False)
    jacobian_function(model)

    def one_point():
        op = operating_point(model, wind)
        return modal_analysis(mbc3(linearize(op), 0.0, op.value("hub.omega")))

    t_point, ma = best(one_point, repeat)
    rows = [figure(f"paper turbine at {wind:g} m/s: trim + linearise + MBC3 + modes", t_point, "the target time", 1.0,
                   1.0, modes=len(ma.modes))]
    if sweep:
        winds = np.linspace(3.0, 25.0, 12)
        t_sweep, res = best(lambda: campbell_wind(model, winds), max(1, repeat - 2))
        rows.append(figure("paper turbine: wind Campbell sweep, 12 points with tracking", t_sweep, "the target time",
                           20.0, 1.0, tracks=len(res.tracks)))
    rows.append(jacobian_figure("paper turbine", model, operating_point(model, wind), repeat))
    return rows


def nrel5mw_figures(repeat: int, wind: float = 14.0) -> list[dict[str, Any]]:
    """One controlled operating point of the NREL 5 MW (warm-started, as in a sweep) and its Jacobians."""
    model = build_model(load_turbine("nrel5mw"), "dq")
    jacobian_function(model)
    t_cold, guess = best(lambda: controlled_trim(model, wind), 1)   # also builds the trim's functions

    def one_point():
        op = controlled_trim(model, wind, guess=guess)
        return op, modal_analysis(mbc3(linearize(op), 0.0, op.value(model.signals["rotor_speed"])))

    t_point, (op, ma) = best(one_point, repeat)
    return [figure(f"NREL 5 MW at {wind:g} m/s: controlled trim (warm) + linearise + MBC3 + modes", t_point,
                   "the target time", 1.0, 1.0, modes=len(ma.modes), cold_trim_s=t_cold),
            jacobian_figure("NREL 5 MW", model, op, repeat)]


def run(quick: bool, repeat: int | None = None) -> list[dict[str, Any]]:
    """Every figure, both turbines."""
    repeat = repeat or (1 if quick else 3)
    return paper_figures(repeat, sweep=not quick) + nrel5mw_figures(repeat)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=None, help="best of N runs (default 3, 1 with --quick)")
    ap.add_argument("--quick", action="store_true", help="one repeat, no Campbell sweep")
    args = ap.parse_args()
    for row in run(args.quick, args.repeat):
        extra = {k: v for k, v in row.items() if k not in ("name", "value", "peer", "peer_value", "ratio", "target", "unit")}
        print(f"{row['name']}: {row['value']:.4f} s; {row['peer']} {row['peer_value']:.4f} s; ratio {row['ratio']:.2f} "
              f"(target {row['target']:g}: {'met' if row['ratio'] >= row['target'] else 'NOT met'}); "
              + ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in extra.items()))


if __name__ == "__main__":
    main()
