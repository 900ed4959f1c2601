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
``dae.output_function`` of the same preset built without the pitch drive's limits
(``build_model(..., pitch_limits=False)``: the armature with the commanded voltage, without the
voltage clip and the current-limiting stage; the NMPC keeps within them by its bounds, and the
plant, :class:`~.plant.ModelPlant`, runs the limited model), :meth:`~ControlModel.steady_state` is the trim
(:func:`wecs_ocp.linear.trim.steady_state`) and :meth:`~ControlModel.linear` the linearisation
(:func:`wecs_ocp.linear.linearize.linearize`). States are addressed by their DAE name or their
role (``rotor_speed``, ``generator_speed``, ``pitch``, ``pitch_rate``, ``pitch_current``,
``tower_top_fa_deflection``, ``tower_top_fa_velocity``).

A variable-speed turbine (a torque-commanded generator, the NREL 5 MW) has the same view of its
own reduced preset (12 states: no rotor flux, no motor current; the ratio drivetrain's twist, the
generator speed and the converter's torque instead). Its pitch input, found by its role, is the
collective reference ``pitch_ref`` (rad) of the kinematic actuator, its ODE the second-order
law without the actuator's clips, or the ideal actuator's pitch the reference itself (the NMPC
keeps the pitch range and the rate limit by its constraints, as it keeps the DC servo's); its
generator torque command follows the torque schedule of the turbine file's ``[controller]``
(:class:`TorqueLaw`: regions 1.5 to 3, the NREL 5 MW baseline's static schedule), closed inside
``ode`` so that the NMPC predicts the torque the turbine will apply. The steady state is then the
controlled trim (:func:`wecs_ocp.linear.trim.controlled_trim`), where the law gives the trim's torque.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import casadi as ca
import control
import numpy as np

from ..control import RoscoParams, minimum_pitch, rosco_params_from_turbine
from ..errors import ModelError, ParameterError, TrimError
from ..linear.linearize import linearize
from ..linear.surface import cached_surface, rated_wind
from ..linear.trim import operating_point, steady_state
from ..model.aero.surface import AeroSurface
from ..model.drivetrain.generator import nominal_rotor_speed
from ..model.structure.modal_rotor import rotor_blade_modes
from ..model.turbine import TurbineModel, build_model, with_options
from ..parameters import PitchParams, SecondOrderPitchParams, Turbine

#: the view's outputs and the preset's signals that carry them (SI), those the preset has, in this order
OUTPUTS = {"power": "electrical_power", "generator_speed": "generator_speed", "tower_top_acc": "tower_top_acc",
           "tower_base_moment": "tower_base_moment", "lss_torque": "lss_torque", "current": "pitch_current1",
           "pitch": "pitch1", "pitch_rate": "pitch_rate1", "rotor_speed": "rotor_speed", "aero_torque": "aero_torque",
           "thrust": "thrust", "tsr": "tsr", "aero_power": "aero_power", "generator_torque": "electromagnetic_torque"}
#: the measurements of the estimator, in this order (SI), those the model has: generator speed,
#: pitch, motor current (a DC servo's), tower-top fore-aft acceleration, electrical power
MEASUREMENTS = ("generator_speed", "pitch", "current", "tower_top_acc", "power")


#: the generator speed where region 3 begins, as a fraction of the rated speed VS_RefSpd: the NREL
#: 5 MW baseline's VS_RtGnSp, "chosen to be 99 % of PC_RefSpd" (Jonkman et al. 2009, NREL/TP-500-38060, §7.1)
REGION3_SPEED_FRACTION = 0.99
#: the slip of region 2.5's induction-generator line (the baseline's VS_SlPc, 10 %)
TRANSITION_SLIP = 0.10
#: region 1.5's span: the baseline's region 2 begins at 1.3 times its cut-in speed (VS_Rgn2Sp 871 rpm,
#: VS_CtInSp 670 rpm; Jonkman et al. 2009, §7.1)
REGION15_SPAN = 0.30


@dataclass(frozen=True)
class TorqueLaw:
    """The generator torque on the generator speed omega_g (rad/s): the static torque-speed schedule
    of the NREL 5 MW baseline controller (Jonkman et al. 2009, NREL/TP-500-38060, §7.1, its
    DISCON source) on the constants of the turbine file's ``[controller]`` (ROSCO's, read as the
    baseline law reads them, :func:`~wecs_ocp.control.rosco_params_from_turbine`):

    - region 1.5, a line from zero torque at omega_min / 1.3 (the baseline's cut-in speed) to the
      region-2 curve at the minimum speed omega_min = ``VS_MinOMSpd`` (the baseline's ``VS_Rgn2Sp``);
    - region 2, T = k omega_g^2 (``VS_Rgn2K``);
    - region 2.5, the line of an induction generator of slip s = 10 % (``VS_SlPc``) ending at the
      region-3 torque at omega_3 = 0.99 ``VS_RefSpd`` (the baseline's ``VS_RtGnSp``);
    - region 3 above omega_3, constant power T = min(P_rated / (eta omega_g), T_max)
      (``VS_ConstPower`` 1: ``VS_RtPwr``, ``VS_GenEff``, ``VS_MaxTq``) or the rated torque
      ``VS_RtTq`` (0);

    T = max(T_min, min(max(T_1.5 or T_2, T_2.5), T_3)) with T_1.5 below omega_min and ``VS_MinTq`` the
    floor T_min. The pitch loop's set point ``PC_RefSpd`` lies in region 3, so the controlled trim above
    rated is an equilibrium of the law. Unlike the baseline's source the law has no switch to region 3
    on the pitch angle (``VS_Rgn3MP``): below the rated speed the torque falls whatever the pitch, so
    that a lull does not hold the rotor's torque at constant power while it slows. ROSCO's own region 2
    and 2.5 (``VS_ControlMode`` 2, a PI tracking the tip-speed ratio) have no static map; the schedule
    is their steady state's with a 10 % slip in place of the PI's vertical line at ``VS_RefSpd``.
    """

    constant_power: bool
    rated_power: float
    efficiency: float
    rated_torque: float
    max_torque: float
    min_torque: float
    k: float
    min_speed: float
    rated_speed: float

    @classmethod
    def from_turbine(cls, turbine: Turbine) -> TorqueLaw:
        """The law of ``turbine``'s controller table.

        Raises
        ------
        ParameterError
            The turbine file has no ``[controller]`` table.
        """
        if turbine.controller is None:
            raise ParameterError(f"{turbine.name}: the control model of a torque-commanded generator closes the "
                                 "torque schedule of the turbine file's [controller] table (ROSCO's VS_ConstPower, "
                                 "VS_RtPwr, VS_GenEff, VS_RtTq, VS_MaxTq, VS_MinTq, VS_Rgn2K, VS_MinOMSpd, VS_RefSpd); "
                                 "the file has none")
        p = rosco_params_from_turbine(turbine)
        return cls(constant_power=bool(p.vs_const_power), rated_power=p.vs_rt_pwr, efficiency=p.vs_gen_eff,
                   rated_torque=p.vs_rt_tq, max_torque=p.vs_max_tq, min_torque=p.vs_min_tq, k=p.vs_rgn2k,
                   min_speed=p.vs_min_om_spd, rated_speed=p.vs_ref_spd)

    @property
    def region3_speed(self) -> float:
        """omega_3 (rad/s): the generator speed above which the torque is region 3's."""
        return REGION3_SPEED_FRACTION * self.rated_speed

    def _region3(self, w, fmin, fmax):
        if not self.constant_power:
            return self.rated_torque + 0.0 * w
        return fmin(self.rated_power / (self.efficiency * fmax(w, 1e-3)), self.max_torque)

    def _torque(self, w, fmin, fmax, where):
        """The schedule with the given min, max and ``where(condition, if_true, if_false)`` (Python's
        or CasADi's), ``w`` the generator speed."""
        w3, w1 = self.region3_speed, self.min_speed
        w3_sync, w1_cut_in = w3 / (1.0 + TRANSITION_SLIP), w1 / (1.0 + REGION15_SPAN)
        region25 = self._region3(w3, min, max) * (w - w3_sync) / (w3 - w3_sync)
        region15 = self.k * w1**2 * (w - w1_cut_in) / (w1 - w1_cut_in)
        below = fmax(where(w < w1, region15, self.k * w * w), region25)
        return fmax(self.min_torque, fmin(below, self._region3(w, fmin, fmax)))

    def symbolic(self, omega_g: ca.SX) -> ca.SX:
        """The torque command (N m) at the generator speed ``omega_g`` (rad/s), SX."""
        return self._torque(omega_g, ca.fmin, ca.fmax, ca.if_else)

    def __call__(self, omega_g: float) -> float:
        """The torque command (N m) at the generator speed ``omega_g`` (rad/s)."""
        return float(self._torque(float(omega_g), min, max, lambda c, a, b: a if c else b))


@dataclass(frozen=True, eq=False)
class ControlModel:
    """The reduced preset as the control model: ``ode(x, u, wind)``, ``output(x, u, wind)`` (SX).

    Attributes
    ----------
    model : TurbineModel
        The assembled ``reduced`` preset (``pitch_input="voltage"`` for a DC servo, ``"angle"`` for a
        second-order actuator).
    surface : AeroSurface
    ode : ca.Function
        ``(x (nx,), u (1,), wind (1,) m/s) -> xdot``: the DAE's state equations less the azimuth's;
        u the pitch input (:attr:`pitch_input`): the motor voltage (V) applied as commanded (the
        drive's limits left out), or the pitch reference (rad) of the second-order law (the
        actuator's limits left out likewise); the torque law closed if any.
    output : ca.Function
        ``(x, u, wind) -> y`` with the :data:`OUTPUTS` in order (SI).
    energy : ca.Function
        ``(x, u, wind) -> (energy (J), dissipation (W), external power (W), dH/dt (W))``: the DAE's
        energy audit (with the drive's limits); dH/dt = external - dissipation.
    params : dict
        Limits, inertias and the operating values (SI): ``rated_power``, ``efficiency`` (electrical
        over aerodynamic power at rated, from the trim at the load-shape wind), ``rated_wind``
        (where the surface at the finest pitch gives rated power with that efficiency),
        ``rated_rotor_speed`` (:func:`~wecs_ocp.model.drivetrain.generator.nominal_rotor_speed`:
        the synchronous speed over the gear ratio, or the rated generator speed over it),
        ``gear_ratio``, the pitch range and rate limit, the bounds of the pitch input
        (``input_min``, ``input_max``: +-the voltage limit, or the pitch range), and the DC
        servo's ``voltage_limit``, ``current_limit``, ``armature_resistance`` and the scale of its
        input ``input_scale`` (the voltage limit) where it has them,
        or the second-order actuator's ``rate_reference_gain`` w / (2 zeta) (1/s: its rate
        reference per pitch error).
    nominal : (nx,) array
        The steady state at rated power at the load shapes' wind (the NMPC's scaling offset).
    torque_law : TorqueLaw or None
        The generator torque law closed in ``ode`` (a torque-commanded generator), or None.
    rosco : RoscoParams or None
        The turbine file's controller as the ROSCO-like law reads it (with a torque law), whose
        pitch minimum :meth:`pitch_minimum` applies; or None.
    """

    model: TurbineModel
    surface: AeroSurface
    ode: ca.Function
    output: ca.Function
    energy: ca.Function
    params: dict[str, float] = field(default_factory=dict)
    nominal: np.ndarray | None = None
    torque_law: TorqueLaw | None = None
    rosco: RoscoParams | None = None

    def pitch_minimum(self, wind: np.ndarray) -> np.ndarray:
        """The lowest pitch (rad) at each ``wind`` (m/s): the pitch range's minimum, raised to the
        controller's minimum where there is one (:func:`~wecs_ocp.control.minimum_pitch`: ROSCO's
        peak shaving, ``PS_Mode`` 1)."""
        lowest = np.full(np.shape(wind), self.params["pitch_min"])
        return lowest if self.rosco is None else np.maximum(lowest, minimum_pitch(self.rosco, np.asarray(wind, float)))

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

    @property
    def pitch_input(self) -> str:
        """The DAE input the view's u is (by its role: ``pitch_voltage`` or ``pitch_ref``)."""
        return self.model.pitch_inputs()[0]

    @cached_property
    def outputs(self) -> tuple[str, ...]:
        """The view's outputs (:data:`OUTPUTS` the preset has), in the order of ``output``'s rows."""
        return _outputs(self.model)

    @cached_property
    def measurements(self) -> tuple[str, ...]:
        """The estimator's measurements (:data:`MEASUREMENTS` the model has), in this order."""
        return tuple(m for m in MEASUREMENTS if m in self.outputs)

    def has(self, role: str) -> bool:
        """Whether the view has a state of ``role``."""
        return role in self.state_roles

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
        if name not in self.outputs:
            raise ParameterError(f"control model: no output '{name}'; outputs are {', '.join(self.outputs)}")
        return self.outputs.index(name)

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

        With a torque law (:attr:`torque_law`) the equilibrium is the controlled trim
        (:func:`~wecs_ocp.linear.trim.controlled_trim`: the generator speed at the pitch loop's set
        point above rated), whose torque is the law's; a ``pitch`` given must be that trim's.

        Returns
        -------
        x : (nx,) array
            The state.
        command : float
            The pitch input that holds it: the motor voltage (V) or the pitch reference (rad).

        Raises
        ------
        TrimError
            The trim did not converge (for a power target, the wind may be below rated); with a
            torque law, the controlled trim is not an equilibrium of the law (below rated).
        ParameterError
            With a torque law, a ``pitch`` other than the controlled trim's.
        """
        if (pitch is None) == (power is None):
            raise ParameterError("steady_state: give exactly one of pitch or power")
        if self.torque_law is not None:
            return self._controlled(wind, pitch)
        start = pitch_guess if pitch_guess is not None else self._pitch_guess()
        op = steady_state(self.model, wind, pitch if pitch is not None else start, power=power)
        return op.x[_kept(self.model)], float(op.u[self.model.dae.index("u", self.pitch_input)])

    def _controlled(self, wind: float, pitch: float | None) -> tuple[np.ndarray, float]:
        op = operating_point(self.model, wind)
        if pitch is not None and abs(pitch - op.pitch) > 1e-6:
            raise ParameterError(f"control model: with the torque law closed the steady state at {wind:g} m/s is the "
                                 f"controlled trim's, pitch {np.degrees(op.pitch):.4f} deg; got {np.degrees(pitch):.4f} deg")
        x, u = op.x[_kept(self.model)], float(op.pitch)
        residual = float(np.max(np.abs(np.array(self.ode(x, u, wind)).ravel())))
        if residual > 1e-6:
            raise TrimError(f"control model at {wind:g} m/s: the controlled trim ({op.meta.get('region', '')}) is no "
                            f"equilibrium of the torque schedule (largest state derivative {residual:.3g}): below rated the "
                            "controlled trim is ROSCO's tip-speed-ratio tracking, not the schedule's region 2")
        return x, u

    def _pitch_guess(self) -> float:
        if self.nominal is None or not self.has("pitch"):
            return self.turbine.pitch.pitch_min
        return float(self.nominal[self.index("pitch")])

    def linear(self, wind: float, pitch: float) -> control.StateSpace:
        """The model linearised at its equilibrium at ``wind`` (m/s) and ``pitch`` (rad)
        (:func:`~wecs_ocp.linear.linearize.linearize`, azimuth removed): input the motor voltage
        (V), outputs :data:`OUTPUTS`, states :attr:`states`."""
        if self.torque_law is not None:
            raise ParameterError("ControlModel.linear: the linearisation with the torque law closed is not provided; "
                                 "linearise the reduced preset at its controlled trim (wecs-ocp linearize --preset reduced)")
        op = steady_state(self.model, wind, pitch)
        sys = linearize(op, outputs=[self.model.signals[OUTPUTS[s]] for s in self.outputs], inputs=[self.pitch_input])
        return control.ss(sys.A, sys.B, sys.C, sys.D, inputs=["voltage"], outputs=list(self.outputs), states=self.states)


def _kept(model: TurbineModel) -> list[int]:
    """The DAE's state positions less the azimuth (cyclic)."""
    cyclic = set(model.dae.find("x", role="azimuth"))
    return [i for i in range(model.dae.n_x) if i not in cyclic]


def _outputs(model: TurbineModel) -> tuple[str, ...]:
    return tuple(k for k, v in OUTPUTS.items() if v in model.signals)


def _view(model: TurbineModel, law: TorqueLaw | None) -> tuple[ca.Function, ca.Function, ca.Function]:
    """ode, output and energy of the view as SX Functions of (x, u, wind); ``model`` is built
    without the pitch drive's limits (``pitch_limits=False``), which the NMPC keeps by its bounds."""
    dae = model.dae
    kept = _kept(model)
    x, u, wind = ca.SX.sym("x", len(kept)), ca.SX.sym("u"), ca.SX.sym("wind")
    full = ca.SX.zeros(dae.n_x)
    for k, i in enumerate(kept):
        full[i] = x[k]
    inputs = ca.SX.zeros(dae.n_u)
    inputs[dae.role("u", "wind")] = wind
    inputs[dae.index("u", model.pitch_inputs()[0])] = u
    if dae.find("u", role="grid_voltage"):
        inputs[dae.role("u", "grid_voltage")] = 1.0
    if law is not None:   # the generator's torque command from its speed (the torque schedule)
        inputs[dae.role("u", "generator_torque_ref")] = law.symbolic(full[dae.role("x", "generator_speed")])
    args = (0.0, full, ca.SX(0, 1), inputs, ca.SX(0, 1))
    xdot = dae.function(*args)[0][kept]
    # common subexpressions eliminated: the assembled DAE repeats the ports' expressions (about
    # a quarter of the operations), and every NLP of the MPC evaluates these at each stage
    xdot = ca.cse(xdot)
    rows = [dae.index("y", model.signals[OUTPUTS[s]]) for s in _outputs(model)]
    y = ca.cse(dae.output_function(*args)[rows])
    e = dae.energy_function(*args)
    io = ([x, u, wind], ["x", "u", "wind"])
    return (ca.Function("control_ode", io[0], [xdot], io[1], ["xdot"]),
            ca.Function("control_y", io[0], [y], io[1], ["y"]),
            ca.Function("control_energy", io[0], list(e[:4]), io[1], ["energy", "dissipation", "external_power", "dHdt"]))


def control_model(turbine: Turbine, surface: AeroSurface | None = None) -> ControlModel:
    """The control model of ``turbine`` (see the module docstring).

    The pitch input is the servo's: the motor voltage of a DC servo, the pitch reference of a
    second-order actuator (which takes no voltage); a torque-commanded generator gets the torque
    law of the turbine's controller table (:class:`TorqueLaw`).

    Parameters
    ----------
    turbine : Turbine
    surface : AeroSurface, optional
        Default: :func:`~wecs_ocp.linear.surface.cached_surface` of the turbine (computed once).

    Raises
    ------
    ParameterError
        A torque-commanded generator without the turbine file's ``[controller]`` table.
    """
    surf = surface or cached_surface(turbine)
    pp = turbine.pitch
    voltage = isinstance(pp, PitchParams)
    model = build_model(turbine, "reduced", pitch_input="voltage" if voltage else "angle", surface=surf)
    dae = model.dae
    law = TorqueLaw.from_turbine(turbine) if dae.find("u", role="generator_torque_ref") else None
    ode, output, energy = _view(with_options(model, pitch_limits=False), law)
    ratio = turbine.drivetrain.ratio
    params = {"rated_power": turbine.turbine.rated_power, "rated_rotor_speed": nominal_rotor_speed(turbine),
              "gear_ratio": ratio, "pitch_min": pp.pitch_min, "pitch_max": pp.pitch_max,
              "pitch_rate_limit": pp.pitch_rate_limit}
    if voltage:
        params.update(armature_resistance=pp.armature_resistance, voltage_limit=pp.voltage_limit,
                      current_limit=pp.current_limit, input_min=-pp.voltage_limit, input_max=pp.voltage_limit,
                      input_scale=pp.voltage_limit)
    else:
        params.update(input_min=pp.pitch_min, input_max=pp.pitch_max)
        if isinstance(pp, SecondOrderPitchParams):
            params["rate_reference_gain"] = pp.natural_frequency / (2.0 * pp.damping_ratio)
    wind = surf.load_shape["wind"]
    op = (steady_state(model, wind, surf.load_shape["pitch"], power=params["rated_power"]) if law is None
          else operating_point(model, wind))
    y = op.outputs()
    efficiency = float(y[dae.index("y", model.signals["electrical_power"])] / y[dae.index("y", model.signals["aero_power"])])
    params["efficiency"] = efficiency
    params["rated_wind"] = rated_wind(surf, params["rated_power"] / efficiency, pp.pitch_min, params["rated_rotor_speed"])
    return ControlModel(model=model, surface=surf, ode=ode, output=output, energy=energy, params=params,
                        nominal=op.x[_kept(model)], torque_law=law, rosco=rosco_params_from_turbine(turbine) if law else None)
