"""Probe: what one interpreted Jacobian of the simulation's DAE costs, and why.

Run on demand (not a test, not part of ``python -m benchmarks``):

    python benchmarks/probe_jacobian_colouring.py [--turbine nrel5mw] [--dense-row 100]

CasADi evaluates d(ode, alg)/d(x, z) of an MX graph with one directional derivative per colour
of the Jacobian's sparsity (forward mode: columns that share no row share a sweep; reverse: rows
that share no column). A forward colouring needs at least as many sweeps as the densest row has
nonzeros, so a few dense rows (the hub and drivetrain, which every blade section loads) set the
cost of the whole Jacobian. The probe prints both colourings, the rows' nonzero counts, and times
CasADi's Jacobian against a split one: the rows with more than ``--dense-row`` nonzeros in
reverse mode, the rest in forward mode (the same numbers, checked). The split is not used by the
integrators: IDAS differentiates the DAE's graph itself.
"""
from __future__ import annotations

import argparse
import time

import casadi as ca
import numpy as np
import scipy.sparse as sps

from wecs_ocp import load_turbine
from wecs_ocp.linear.surface import preset_model
from wecs_ocp.model.turbine import with_options


def _best_ms(f: ca.Function, args: list, repeat: int) -> float:
    f(*args)
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        f(*args)
        best = min(best, time.perf_counter() - start)
    return 1e3 * best


def _rows(n: int, rows: np.ndarray) -> ca.DM:
    """The n x len(rows) matrix that puts a block of rows back in place."""
    return ca.DM(sps.csc_matrix((np.ones(len(rows)), (rows, np.arange(len(rows)))), shape=(n, len(rows))))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--turbine", default="nrel5mw", help="a shipped turbine (default nrel5mw)")
    parser.add_argument("--preset", default="dq")
    parser.add_argument("--dense-row", type=int, default=100, help="rows with more nonzeros go to reverse mode")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    dae = with_options(preset_model(load_turbine(args.turbine), args.preset), aero="algebraic").dae
    t, x, z, u = ca.MX.sym("t"), ca.MX.sym("x", dae.n_x), ca.MX.sym("z", dae.n_z), ca.MX.sym("u", dae.n_u)
    r, w = ca.vertcat(*dae.function(t, x, z, u, ca.MX(0, 1))), ca.vertcat(x, z)
    sp = ca.jacobian_sparsity(r, w)
    per_row = np.diff(np.array(sp.T.colind()))
    dense, rest = np.flatnonzero(per_row > args.dense_row), np.flatnonzero(per_row <= args.dense_row)
    print(f"{args.turbine} {args.preset}: Jacobian {sp.size1()} x {sp.size2()}, {sp.nnz()} nonzeros; "
          f"colours forward {sp.uni_coloring().size2()}, reverse {sp.T.uni_coloring().size2()}")
    print("rows by nonzeros (tens: count): " + ", ".join(
        f"{10 * k}-{10 * k + 9}: {c}" for k, c in enumerate(np.bincount(per_row // 10)) if c))
    plain = ca.Function("plain", [t, x, z, u], [ca.jacobian(r, w)])
    split = ca.Function("split", [t, x, z, u], [ca.mtimes(_rows(r.size1(), rest), ca.jacobian(r[rest.tolist()], w))
                                                + ca.mtimes(_rows(r.size1(), dense), ca.jacobian(r[dense.tolist()], w))])
    point = [0.0, np.full(dae.n_x, 0.1), np.full(dae.n_z, 0.1), np.ones(dae.n_u)]
    difference = float(np.max(np.abs(np.array(plain(*point)) - np.array(split(*point)))))
    a, b = _best_ms(plain, point, args.repeat), _best_ms(split, point, args.repeat)
    rest_colours = ca.jacobian_sparsity(r[rest.tolist()], w).uni_coloring().size2()
    print(f"CasADi's Jacobian {a:.1f} ms; split ({len(dense)} rows reverse, {len(rest)} rows forward in "
          f"{rest_colours} colours) {b:.1f} ms: ratio {a / b:.2f}; largest difference {difference:.1e}")


if __name__ == "__main__":
    main()
