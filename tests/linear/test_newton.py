"""The steady-state solver on systems with known roots, its dense and sparse Jacobians alike."""
import numpy as np
import pytest
import scipy.sparse as sps

from wecs_ocp.linear.newton import newton


def _circle_and_line(dense: bool):
    """x^2 + y^2 = 4 and y = x: the root (sqrt 2, sqrt 2) from (1, 0.5)."""
    def fun(w):
        x, y = w
        J = np.array([[2 * x, 2 * y], [-1.0, 1.0]])
        return np.array([x * x + y * y - 4.0, y - x]), (J if dense else sps.csc_matrix(J))
    return fun


@pytest.mark.parametrize("dense", [True, False])
def test_newton_finds_the_root_with_either_jacobian(dense):
    w, r, iterations, status = newton(_circle_and_line(dense), np.array([1.0, 0.5]), 1e-12, 20)
    assert status == "converged" and iterations < 10
    np.testing.assert_allclose(w, [np.sqrt(2.0)] * 2, rtol=1e-12)


def test_a_singular_dense_jacobian_ends_in_a_status_not_an_exception():
    """At (0, 0) the circle's row of the Jacobian vanishes and the residual lies in it: the
    least-squares step is zero, and Newton reports its line search as failed (no LinAlgError)."""
    w, _, iterations, status = newton(_circle_and_line(True), np.array([0.0, 0.0]), 1e-12, 20)
    assert status.startswith("line search failed") and iterations == 0
    np.testing.assert_array_equal(w, [0.0, 0.0])
