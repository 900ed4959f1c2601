"""The one steady-state solver: damped Newton with exact Jacobians and a sparse LU.

Every steady state of the project (turbine trims, test benches, periodic orbits, the reduced
model, the aerodynamic surface's quasi-static torsion) is found by :func:`newton` on a residual
that returns its value and its sparse Jacobian (dense for a small system, where LAPACK's solve
is quicker than building the sparse matrix).
"""
from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from ..errors import check_interrupt


def sparse(J: ca.DM) -> sps.csc_matrix:
    """A CasADi sparse matrix as scipy CSC (the Newton steps use a sparse LU: no dense BLAS)."""
    return sps.csc_matrix(J.sparse())


def _solve(J: sps.csc_matrix | np.ndarray, b: np.ndarray) -> np.ndarray:
    """J^-1 b by sparse LU (a dense J, a small system's, by LAPACK's), least squares where J is singular."""
    if isinstance(J, np.ndarray):
        try:
            step = np.linalg.solve(J, b)
        except np.linalg.LinAlgError:   # exactly singular
            step = np.linalg.lstsq(J, b, rcond=None)[0]
        return step if np.all(np.isfinite(step)) else np.linalg.lstsq(J, b, rcond=None)[0]
    try:
        step = spla.splu(J).solve(b)
    except RuntimeError:   # exactly singular
        step = spla.lsqr(J, b)[0]
    return step if np.all(np.isfinite(step)) else spla.lsqr(J, b)[0]


def newton(fun: Callable[[np.ndarray], tuple[np.ndarray, sps.csc_matrix | np.ndarray]], w0: np.ndarray, tol: float,
            max_iter: int) -> tuple[np.ndarray, np.ndarray, int, str]:
    """Damped Newton on r(w) = 0 (max-norm); returns (w, r, iterations, status). ``fun`` gives the
    residual and its Jacobian, sparse (CSC) or, for a small system, dense."""
    w = w0.copy()
    r, J = fun(w)
    status = "maximum iterations reached"
    for k in range(max_iter + 1):
        check_interrupt("in a steady-state solve (Newton)")
        norm = float(np.max(np.abs(r))) if r.size else 0.0
        if not np.isfinite(norm):
            return w, r, k, "residual not finite at the initial guess"
        if norm < tol:
            return w, r, k, "converged"
        if k == max_iter:
            break
        step = _solve(J, -r)
        alpha = 1.0
        while True:
            trial = w + alpha * step
            r_trial, J_trial = fun(trial)
            n_trial = float(np.max(np.abs(r_trial)))
            if np.isfinite(n_trial) and n_trial < (1 - 1e-4 * alpha) * norm:
                break
            alpha *= 0.5
            if alpha < 1e-4:
                return w, r, k, f"line search failed (step {alpha:.1e}, residual {norm:.3g})"
        w, r, J = trial, r_trial, J_trial
    return w, r, max_iter, status
