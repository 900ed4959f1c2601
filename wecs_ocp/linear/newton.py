"""The one steady-state solver: damped Newton with exact Jacobians and a sparse LU.

Every steady state of the project (turbine trims, test benches, periodic orbits, the reduced
model, the aerodynamic surface's quasi-static torsion) is found by :func:`newton` on a residual
that returns its value and its sparse Jacobian.

The damping halves the step until the trial passes one of two tests. The residual test (the
max-norm of r falls) depends on the rows' units: a stiff, badly scaled row (a fast actuator's rate
equation, a blade's edgewise force balance in m/s^2) can veto steps that bring every unknown closer.
The natural monotonicity test (Deuflhard, Newton Methods for Nonlinear Problems, Springer 2004,
section 3.3) does not see the rows' scaling: the simplified Newton correction of the trial, with the
Jacobian's factors at the iterate, must be shorter than the step, ||J^-1 r(w + a dw)|| <= (1 - a / 2)
||dw||, in the unknowns' norm scaled by max(|w_i|, 1). Convergence is still the residual's max-norm
below ``tol``.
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


def _factor(J: sps.csc_matrix) -> Callable[[np.ndarray], np.ndarray]:
    """b -> J^-1 b by sparse LU (factored once), least squares where J is singular."""
    try:
        lu = spla.splu(J)
    except RuntimeError:   # exactly singular
        return lambda b: spla.lsqr(J, b)[0]

    def solve(b: np.ndarray) -> np.ndarray:
        x = lu.solve(b)
        return x if np.all(np.isfinite(x)) else spla.lsqr(J, b)[0]
    return solve


def newton(fun: Callable[[np.ndarray], tuple[np.ndarray, sps.csc_matrix]], w0: np.ndarray, tol: float,
            max_iter: int) -> tuple[np.ndarray, np.ndarray, int, str]:
    """Damped Newton on r(w) = 0 (max-norm below ``tol``); returns (w, r, iterations, status).

    The step is halved until the residual's max-norm falls or the natural monotonicity test holds
    (module docstring)."""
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
        solve = _factor(J)
        step = solve(-r)
        scale = np.maximum(np.abs(w), 1.0)
        size = float(np.linalg.norm(step / scale))
        alpha = 1.0
        while True:
            trial = w + alpha * step
            r_trial, J_trial = fun(trial)
            n_trial = float(np.max(np.abs(r_trial)))
            if np.isfinite(n_trial) and (n_trial < (1 - 1e-4 * alpha) * norm
                                         or np.linalg.norm(solve(-r_trial) / scale) <= (1 - alpha / 2) * size):
                break
            alpha *= 0.5
            if alpha < 1e-4:
                return w, r, k, f"line search failed (step {alpha:.1e}, residual {norm:.3g})"
        w, r, J = trial, r_trial, J_trial
    return w, r, max_iter, status
