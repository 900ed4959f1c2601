import numpy as np
import pytest

from wecs_ocp import load_turbine


@pytest.fixture(scope="session")
def turbine():
    return load_turbine()


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def balance_error(component, rng, n=5, scale_x=1.0, scale_u=100.0):
    """Largest relative power-balance error dH/dt - (ports + modulation - dissipation)."""
    worst = 0.0
    for _ in range(n):
        x = scale_x * rng.normal(size=component.x.shape[0])
        z = rng.normal(size=component.z.shape[0])
        u = scale_u * rng.normal(size=component.u.shape[0])
        ud = rng.normal(size=component.u.shape[0])
        dhdt, ports, mod, diss = (float(v) for v in component.balance_function(x, z, u, ud))
        ref = max(abs(dhdt), abs(ports), abs(mod), abs(diss), 1e-300)
        worst = max(worst, abs(dhdt - (ports + mod - diss)) / ref)
    return worst


@pytest.fixture
def power_balance_error():
    """The function balance_error(component, rng, ...) (see above)."""
    return balance_error
