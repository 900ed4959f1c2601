"""The MPC's control model: a view of the assembled ``reduced`` preset.

The model is :func:`~wecs_ocp.model.turbine.build_model`'s ``reduced`` preset
(:func:`wecs_ocp.linear.surface.reduced_model`), with the motor voltage as the pitch input:
the modal rotor (the rigid rotor's rotation with the blades' first edge and flap modes as
collective modal coordinates, :mod:`wecs_ocp.model.structure.modal_rotor`), the tower's first
fore-aft mode, the equivalent drivetrain spring (:mod:`wecs_ocp.model.drivetrain.shaft`), the dq
generator without stator transients on the stiff grid, the collective servo and the aerodynamic
surface of the BEM with the blades' quasi-static torsion (:mod:`wecs_ocp.linear.surface`). Each
part's reason is measured in ``docs/mpc.md``: the surface matches the ``dq`` plant's steady
torque to 0.1 %; the rotor flux makes the generator's torque a spring and a damper on the shaft,
which with the soft blades' edge mode sets the 0.39 Hz mode; the flap mode and the tower's are
coupled at 0.80 and 1.05 Hz, as in the ``dq`` plant.

:class:`ControlModel` is a thin view of that DAE for the NMPC, the EKF and the baseline: its
states are the DAE's less the cyclic azimuth (14), its input the motor voltage, its parameter
the rotor-effective wind; ``ode`` and ``output`` wrap ``dae.function`` and
``dae.output_function``, the armature in ``ode`` without the drive's voltage clip and
current-limiting stage (the NMPC keeps within them by its bounds; the plant,
:class:`~.plant.ModelPlant`, keeps them), :meth:`~ControlModel.steady_state` is the trim
(:func:`wecs_ocp.linear.trim.steady_state`) and :meth:`~ControlModel.linear` the linearisation
(:func:`wecs_ocp.linear.linearize.linearize`). States are addressed by their DAE name or their
role (``rotor_speed``, ``generator_speed``, ``pitch``, ``pitch_rate``, ``pitch_current``,
``tower_top_fa_deflection``, ``tower_top_fa_velocity``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import casadi as ca
import control
import numpy as np

from ..errors import ModelError, ParameterError
from ..linear.linearize import linearize
from ..linear.surface import cached_surface, rated_wind
from ..linear.trim import steady_state
from ..model.aero.surface import AeroSurface
from ..model.drivetrain.generator import synchronous_speed
from ..model.structure.modal_rotor import rotor_blade_modes
from ..model.turbine import TurbineModel, build_model
from ..parameters import Turbine

#: the view's outputs and the preset's signals that carry them (SI)
OUTPUTS = {"power": "electrical_power", "generator_speed": "generator_speed", "tower_top_acc": "tower_top_acc",
           "tower_base_moment": "tower_base_moment", "lss_torque": "lss_torque", "current": "pitch_current1",
           "pitch": "pitch1", "pitch_rate": "pitch_rate1", "rotor_speed": "rotor_speed", "aero_torque": "aero_torque",
           "thrust": "thrust", "tsr": "tsr", "aero_power": "aero_power"}
#: the measurements of the estimator, in this order (SI): generator speed, pitch, motor current,
#: tower-top fore-aft acceleration, electrical power
MEASUREMENTS = ("generator_speed", "pitch", "current", "tower_top_acc", "power")


@dataclass(frozen=True, eq=False)
class ControlModel:
    """The reduced preset as the control model: ``ode(x, u, wind)``, ``output(x, u, wind)`` (SX).

    Attributes
    ----------
    model : TurbineModel
        The assembled ``reduced`` preset (``pitch_input="voltage"``).
    surface : AeroSurface
    ode : ca.Function
        ``(x (14,), u (1,) V, wind (1,) m/s) -> xdot``: the DAE's state equations less the azimuth's,
        the motor voltage applied as commanded (the drive's limits left out).
    output : ca.Function
        ``(x, u, wind) -> y`` with the :data:`OUTPUTS` in order (SI).
    energy : ca.Function
        ``(x, u, wind) -> (energy (J), dissipation (W), external power (W), dH/dt (W))``: the DAE's
        energy audit (with the drive's limits); dH/dt = external - dissipation.
    params : dict
        Limits, inertias and the operating values (SI): ``rated_power``, ``efficiency`` (electrical
        over aerodynamic power at rated, from the trim at the load-shape wind), ``rated_wind``
        (where the surface at the finest pitch gives rated power with that efficiency),
        ``omega_sync`` (rotor side), ``gear_ratio``, the servo's limits.
    nominal : (14,) array
        The steady state at rated power at the load shapes' wind (the NMPC's scaling offset).
    """

    model: TurbineModel
    surface: AeroSurface
    ode: ca.Function
    output: ca.Function
    energy: ca.Function
    params: dict[str, float] = field(default_factory=dict)
    nominal: np.ndarray | None = None

    @property
    def turbine(self) -> Turbine:
        return self.model.turbine

    @cached_property
    def states(self) -> list[str]:
        """The view's state names (the DAE's, less the azimuth)."""
        return [self.model.dae.state_names[i] for i in _kept(self.model)]

    @cached_property
    def state_roles(self) -> tuple[str, ...]:
        """The role of each of :attr:`states` (what a plant maps onto them, :class:`~.plant.SampledPlant`).

        Raises
        ------
        ModelError
            A state of the view carries no role.
        """
        dae = self.model.dae
        signals = [dae.states[i] for i in _kept(self.model)]
        untagged = [s.name for s in signals if not s.role]
        if untagged:
            raise ModelError(f"control model {dae.name}: the state(s) {', '.join(untagged)} carry no role")
        return tuple(s.role for s in signals)

    @property
    def nx(self) -> int:
        return len(self.states)

    def index(self, name: str) -> int:
        """Position of a state by its DAE name or its role."""
        dae = self.model.dae
        found = dae.find("x", role=name)
        full = dae.state_names[found[0]] if len(found) == 1 else name
        if full not in self.states:
            raise ParameterError(f"control model: no state '{name}'; states are {', '.join(self.states)}, "
                                 "or one of the roles rotor_speed, generator_speed, pitch, pitch_rate, pitch_current, "
                                 "tower_top_fa_deflection, tower_top_fa_velocity")
        return self.states.index(full)

    def output_index(self, name: str) -> int:
        if name not in OUTPUTS:
            raise ParameterError(f"control model: no output '{name}'; outputs are {', '.join(OUTPUTS)}")
        return list(OUTPUTS).index(name)

    def physical_map(self) -> np.ndarray:
        """T (14, 14): the states from their physical counterparts, x = T x_phys, where x_phys has
        the blade modes' deflection rates relative to their body (q' for the absolute modal
        velocity w = q' + (c/m) x_b') and the generator speed referred to the rotor side."""
        T = np.eye(self.nx)
        edge, flap = rotor_blade_modes(self.turbine)
        for w, body, mode in (("rotor.edge.w", "rotor_speed", edge), ("rotor.flap.w", "tower_top_fa_velocity", flap)):
            T[self.index(w), self.index(body)] = mode.coupling / mode.modal_mass
        T[self.index("generator_speed"), self.index("generator_speed")] = self.params["gear_ratio"]
        return T

    def full_state(self, x: np.ndarray) -> np.ndarray:
        """The DAE's state from the view's (azimuth 0)."""
        full = np.zeros(self.model.dae.n_x)
        full[_kept(self.model)] = x
        return full

    def steady_state(self, wind: float, pitch: float | None = None, *, power: float | None = None,
                     pitch_guess: float | None = None) -> tuple[np.ndarray, float]:
        """Equilibrium at ``wind`` (m/s): at a given ``pitch`` (rad), or at the pitch that gives ``power`` (W),
        Newton starting from ``pitch_guess`` (rad; default the nominal state's pitch).

        Returns
        -------
        x : (14,) array
            The state.
        voltage : float (V)
            The motor voltage that holds the pitch.

        Raises
        ------
        TrimError
            The trim did not converge (for a power target, the wind may be below rated).
        """
        if (pitch is None) == (power is None):
            raise ParameterError("steady_state: give exactly one of pitch or power")
        start = pitch_guess if pitch_guess is not None else self._pitch_guess()
        op = steady_state(self.model, wind, pitch if pitch is not None else start, power=power)
        return op.x[_kept(self.model)], float(op.u[self.model.dae.index("u", "pitch_voltage")])

    def _pitch_guess(self) -> float:
        return float(self.nominal[self.index("pitch")]) if self.nominal is not None else self.turbine.pitch.pitch_min

    def linear(self, wind: float, pitch: float) -> control.StateSpace:
        """The model linearised at its equilibrium at ``wind`` (m/s) and ``pitch`` (rad)
        (:func:`~wecs_ocp.linear.linearize.linearize`, azimuth removed): input the motor voltage
        (V), outputs :data:`OUTPUTS`, states :attr:`states`."""
        op = steady_state(self.model, wind, pitch)
        sys = linearize(op, outputs=[self.model.signals[s] for s in OUTPUTS.values()], inputs=["pitch_voltage"])
        return control.ss(sys.A, sys.B, sys.C, sys.D, inputs=["voltage"], outputs=list(OUTPUTS), states=self.states)


def _kept(model: TurbineModel) -> list[int]:
    """The DAE's state positions less the azimuth (cyclic)."""
    cyclic = set(model.dae.find("x", role="azimuth"))
    return [i for i in range(model.dae.n_x) if i not in cyclic]


def _view(model: TurbineModel) -> tuple[ca.Function, ca.Function, ca.Function]:
    """ode, output and energy of the view as SX Functions of (x, u, wind)."""
    dae = model.dae
    kept = _kept(model)
    x, u, wind = ca.SX.sym("x", len(kept)), ca.SX.sym("u"), ca.SX.sym("wind")
    full = ca.SX.zeros(dae.n_x)
    for k, i in enumerate(kept):
        full[i] = x[k]
    inputs = ca.SX.zeros(dae.n_u)
    inputs[dae.index("u", "wind")] = wind
    inputs[dae.index("u", "pitch_voltage")] = u
    inputs[dae.index("u", "grid_voltage")] = 1.0
    args = (0.0, full, ca.SX(0, 1), inputs, ca.SX(0, 1))
    xdot = dae.function(*args)[0][kept]
    # the drive's limits left out: the armature equation L i' = v_a - R i - k N w (pitch_servo)
    # with the commanded voltage for the applied one. The NMPC keeps the voltage and the current
    # within them by its bounds; a clip inside the NLP is a kink with a zero gradient beyond it,
    # where the current-limiting stage binds from about 2/3 of the voltage limit at half the
    # current limit (docs/mpc.md: IPOPT's iterations, fatrop's failures, the qrqp RTI's QPs).
    applied = dae.output_function(*args)[dae.role("y", "pitch_voltage_applied")]
    i_cur = kept.index(dae.role("x", "pitch_current"))
    xdot[i_cur] += (u - applied) / model.turbine.pitch.armature_inductance
    # common subexpressions eliminated: the assembled DAE repeats the ports' expressions (about
    # a quarter of the operations), and every NLP of the MPC evaluates these at each stage
    xdot = ca.cse(xdot)
    rows = [dae.index("y", model.signals[s]) for s in OUTPUTS.values()]
    y = ca.cse(dae.output_function(*args)[rows])
    e = dae.energy_function(*args)
    io = ([x, u, wind], ["x", "u", "wind"])
    return (ca.Function("control_ode", io[0], [xdot], io[1], ["xdot"]),
            ca.Function("control_y", io[0], [y], io[1], ["y"]),
            ca.Function("control_energy", io[0], list(e[:4]), io[1], ["energy", "dissipation", "external_power", "dHdt"]))


def control_model(turbine: Turbine, surface: AeroSurface | None = None) -> ControlModel:
    """The control model of ``turbine`` (see the module docstring).

    Parameters
    ----------
    turbine : Turbine
    surface : AeroSurface, optional
        Default: :func:`~wecs_ocp.linear.surface.cached_surface` of the turbine (computed once).
    """
    surf = surface or cached_surface(turbine)
    model = build_model(turbine, "reduced", pitch_input="voltage", surface=surf)
    ode, output, energy = _view(model)
    pp = turbine.pitch
    dae = model.dae
    params = {"rated_power": turbine.turbine.rated_power, "omega_sync": synchronous_speed(turbine) / turbine.gearbox.ratio,
              "gear_ratio": turbine.gearbox.ratio, "armature_resistance": pp.armature_resistance,
              "voltage_limit": pp.voltage_limit, "current_limit": pp.current_limit, "pitch_min": pp.pitch_min,
              "pitch_max": pp.pitch_max, "pitch_rate_limit": pp.pitch_rate_limit}
    wind = surf.load_shape["wind"]
    op = steady_state(model, wind, surf.load_shape["pitch"], power=params["rated_power"])
    y = op.outputs()
    efficiency = float(y[dae.index("y", model.signals["electrical_power"])] / y[dae.index("y", model.signals["aero_power"])])
    params["efficiency"] = efficiency
    params["rated_wind"] = rated_wind(surf, params["rated_power"] / efficiency, pp.pitch_min, params["omega_sync"])
    return ControlModel(model=model, surface=surf, ode=ode, output=output, energy=energy, params=params,
                        nominal=op.x[_kept(model)])

