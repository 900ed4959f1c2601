"""Radau IIA collocation: the points and the differentiation matrix, shared by the periodic trim
(:mod:`wecs_ocp.linear.periodic`) and the NMPC (:mod:`wecs_ocp.mpc.nmpc`)."""
from __future__ import annotations

import casadi as ca
import numpy as np


def radau_differentiation(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Radau IIA points of the unit interval and the derivatives of its Lagrange basis.

    Returns
    -------
    c : ndarray (degree + 1,)
        0 (the interval start) and the ``degree`` Radau points, the last one 1.
    D : ndarray (degree + 1, degree + 1)
        ``D[l, j]`` = dL_l/dtau at c_j, L_l the Lagrange polynomial through the points c.
    """
    c = np.array([0.0, *ca.collocation_points(degree, "radau")])
    D = np.empty((degree + 1, degree + 1))
    for k in range(degree + 1):
        basis = np.poly1d([1.0])
        for m in range(degree + 1):
            if m != k:
                basis *= np.poly1d([1.0, -c[m]]) / (c[k] - c[m])
        D[k] = np.polyder(basis)(c)
    return c, D
