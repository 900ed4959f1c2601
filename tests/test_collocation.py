"""Radau IIA differentiation against exact polynomial derivatives."""
import numpy as np
import pytest

from wecs_ocp.collocation import radau_differentiation


@pytest.mark.parametrize("degree", [1, 2, 3, 4])
def test_differentiates_polynomials_up_to_the_degree_exactly(degree):
    c, D = radau_differentiation(degree)
    assert c[0] == 0.0 and c[-1] == pytest.approx(1.0)
    for p in range(degree + 1):   # x = tau^p: x'(c_j) = p c_j^(p-1)
        values = c**p
        exact = p * c ** (p - 1) if p else np.zeros_like(c)
        assert values @ D == pytest.approx(exact, abs=1e-11)
