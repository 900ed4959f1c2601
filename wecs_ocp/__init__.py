"""wecs-ocp: optimal control and linear analysis of a 750 kW fixed-speed wind turbine.

The turbine of Khaouch et al. (ISA Transactions, 2016), as CasADi DAEs built from port-based
sub-models. Start with :func:`wecs_ocp.parameters.load_turbine`.
"""
from .errors import ParameterError, WecsError
from .parameters import Turbine, load_turbine

__all__ = ["load_turbine", "Turbine", "WecsError", "ParameterError"]
__version__ = "0.1.0"
