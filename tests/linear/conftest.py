import pytest

from wecs_ocp.linear.trim import operating_point
from wecs_ocp.model.turbine import build_model


@pytest.fixture(scope="session")
def dq_voltage(turbine):
    """The reference model for linearisation: dq preset, motor voltages as pitch inputs."""
    return build_model(turbine, "dq", pitch_input="voltage")


@pytest.fixture(scope="session")
def dq_angle(turbine):
    return build_model(turbine, "dq", pitch_input="angle")


@pytest.fixture(scope="session")
def op13(dq_voltage):
    """Above rated: the pitch holds 750 kW."""
    return operating_point(dq_voltage, 13.0)
