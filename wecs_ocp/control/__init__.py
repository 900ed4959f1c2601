"""Baseline control laws of variable-speed turbines.

* :mod:`.rosco` -- the ROSCO-like torque and collective-pitch law (:class:`RoscoParams`,
  :func:`rosco_params_from_discon`, :func:`rosco_step`, :class:`RoscoController`);
* :func:`wecs_ocp.io.discon.read_discon` reads ROSCO's ``DISCON.IN``;
  :func:`rosco_params_from_turbine` takes the law from a turbine file's ``[controller]`` table;
* :mod:`.blocks` -- ROSCO's discrete filters, PI and rate limiter as pure functions;
* :mod:`.linear_loop` -- the sampled law closed around a linear turbine (:func:`sampled_loop`: the
  closed-loop matrix and its poles).
"""
from ..io.discon import read_discon
from .from_turbine import rosco_params_from_turbine
from .linear_loop import SampledLoop, sampled_loop
from .rosco import (
                    RoscoCommand,
                    RoscoController,
                    RoscoMeasurement,
                    RoscoParams,
                    RoscoState,
                    check_supported,
                    minimum_pitch,
                    rosco_initial_state,
                    rosco_params_from_discon,
                    rosco_step,
)

__all__ = ["RoscoCommand", "RoscoController", "RoscoMeasurement", "RoscoParams", "RoscoState", "SampledLoop",
           "check_supported", "minimum_pitch", "read_discon", "rosco_initial_state", "rosco_params_from_discon",
           "rosco_params_from_turbine", "rosco_step", "sampled_loop"]
