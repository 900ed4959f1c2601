"""Nonlinear MPC of the pitch servo (IPOPT), its EKF, the gain-scheduled PI baseline and the closed loop.

- :mod:`.model`: the control model, a view of the assembled ``reduced`` preset (14 states on the
  paper's turbine, 12 on a variable-speed one with its torque law closed inside; its aerodynamic
  surface is :mod:`wecs_ocp.linear.surface`'s);
- :mod:`.nmpc`: :class:`NmpcSettings`, :class:`NmpcController`, :class:`MpcStep`, :class:`MpcSolveError`;
- :mod:`.estimator`: :class:`ExtendedKalmanFilter` with the rotor-effective wind;
- :mod:`.baseline`: :class:`GainScheduledPi` with gains by pole placement on the linearised model;
- :mod:`.plant`, :mod:`.closed_loop`: sample-and-hold plants and :func:`run_closed_loop`, :func:`metrics`.

See ``docs/mpc.md`` for the formulation, the choices and the measured results.
"""
from .baseline import GainScheduledPi, PiSettings, gain_schedule
from .closed_loop import ClosedLoopResult, ClosedLoopSettings, damage_equivalent_load, metrics, run_closed_loop
from .estimator import EkfSettings, ExtendedKalmanFilter
from .model import ControlModel, TorqueLaw, control_model
from .nmpc import MpcSolveError, MpcStep, NmpcController, NmpcSettings

__all__ = ["ClosedLoopResult", "ClosedLoopSettings", "ControlModel", "EkfSettings", "ExtendedKalmanFilter",
           "GainScheduledPi", "MpcSolveError", "MpcStep", "NmpcController", "NmpcSettings", "PiSettings", "TorqueLaw",
           "control_model", "damage_equivalent_load", "gain_schedule", "metrics", "run_closed_loop"]
