"""The damped Newton (``wecs_ocp.linear.newton``): its damping is invariant to the rows' scaling (Deuflhard's natural
monotonicity test), so a badly scaled row does not cut the steps."""
import numpy as np
import pytest
import scipy.sparse as sps

from wecs_ocp.linear.newton import newton


def _rosenbrock(scale: float, calls: list[int]):
    """r = [scale (w1 - w0^2), 1 - w0], root (1, 1): from (-1.2, 1) the full Newton step puts w0 at 1 and
    overshoots w1 to -3.84 (the first row's residual grows 36-fold), the next lands on the root."""
    def fun(w):
        calls.append(1)
        r = np.array([scale * (w[1] - w[0] ** 2), 1.0 - w[0]])
        return r, sps.csc_matrix(np.array([[-2.0 * scale * w[0], scale], [-1.0, 0.0]]))
    return fun


@pytest.mark.parametrize("scale", [10.0, 1e4, 1e8])
def test_the_steps_do_not_depend_on_the_scaling_of_a_row(scale):
    ref_calls: list[int] = []
    w_ref, _, k_ref, status = newton(_rosenbrock(1.0, ref_calls), np.array([-1.2, 1.0]), 1e-10, 50)
    assert status == "converged" and np.allclose(w_ref, 1.0, atol=1e-12)
    calls: list[int] = []
    w, r, k, status = newton(_rosenbrock(scale, calls), np.array([-1.2, 1.0]), 1e-10, 50)
    assert status == "converged" and np.allclose(w, 1.0, atol=1e-12) and np.max(np.abs(r)) < 1e-10
    assert (k, len(calls)) == (k_ref, len(ref_calls))
    assert k <= 3 and len(calls) <= 5   # two Newton steps, the first halved once


def test_a_singular_jacobian_is_solved_by_least_squares():
    """r = [w0 + w1 - 2, 2 w0 + 2 w1 - 4]: a line of roots; the singular LU falls back to least squares."""
    def fun(w):
        r = np.array([w[0] + w[1] - 2.0, 2.0 * (w[0] + w[1]) - 4.0])
        return r, sps.csc_matrix(np.array([[1.0, 1.0], [2.0, 2.0]]))
    w, r, _, status = newton(fun, np.array([0.0, 0.0]), 1e-10, 10)
    assert status == "converged" and w[0] + w[1] == pytest.approx(2.0, abs=1e-10)
