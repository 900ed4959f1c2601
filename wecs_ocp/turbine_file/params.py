"""The turbine definition: one frozen dataclass per subsystem, in SI (angles in radians).

Schema-1 files (the paper turbine) give each beam by its material (E, G, second moments) and a
section damping mu; schema-2 files (converted OpenFAST decks) give stations of stiffness and mass
density, integrated by the loader onto equal sections, and modal damping ratios. Both arrive here
section-based; ``BladeParams.form`` and ``TowerParams.form`` say which ("material" or
"stiffness"). The stiffness form's fields (``EI_flap``, ``rotary_flap``, ``EI_fa``, ...) are
filled for both: from E I and the split torsional inertia in the material form.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np

from ..errors import ParameterError
from .entries import frozen_array
from .entries import spec as _spec

_NONE = np.array([])


def _opt_array(unit: str, check: str = "positive", length: str | None = None, file: tuple[int, ...] = ()) -> Any:
    """A section array that one form has and the other leaves empty."""
    return _spec(unit, check, "array", length, file=file, default=_NONE)


@dataclass(frozen=True, kw_only=True)
class TurbineParams:
    """Global data. rated_power : float (W); n_blades : int; hub_height : float (m);
    cut_in_wind, cut_out_wind : float (m/s) or None (not given); rated_rotor_speed : float (rad/s) or None."""

    rated_power: float = _spec("W")
    n_blades: int = _spec("-", kind="int")
    hub_height: float = _spec("m")
    cut_in_wind: float | None = _spec("m/s", optional=(1,))
    cut_out_wind: float | None = _spec("m/s", optional=(1,))
    rated_rotor_speed: float | None = _spec("rad/s", optional=(1, 2))


@dataclass(frozen=True, kw_only=True)
class GeometryParams:
    """Rotor and nacelle geometry (ElastoDyn's sign conventions): the apex height above the tower top
    (:attr:`Turbine.apex_height`, the full model's hub lever) and the rigid tower-top body
    (:attr:`Turbine.tower_top_inertia`); precone and shaft tilt stay out of the dynamics.

    precone : float (rad) PreCone; shaft_tilt : float (rad) ShftTilt; overhang : float (m)
    OverHang (negative upwind); tower_top_to_shaft : float (m) Twr2Shft; tower_base_height :
    float (m) TowerBsHt. Zero in a file without a [geometry] table.
    """

    precone: float = _spec("rad", "any", optional=(1,), default=0.0)
    shaft_tilt: float = _spec("rad", "any", optional=(1,), default=0.0)
    overhang: float = _spec("m", "any", optional=(1,), default=0.0)
    tower_top_to_shaft: float = _spec("m", "any", optional=(1,), default=0.0)
    tower_base_height: float = _spec("m", "any", optional=(1,), default=0.0)


#: The forms of the section pitching moment (``BladeParams.pitching_moment``).
PITCHING_MOMENTS = ("elastic-axis", "paper-eq39")
#: The bending frames of the blade (``BladeParams.principal_axes``).
PRINCIPAL_AXES = ("rotating", "rotor-plane")
#: Standard gravity (m/s^2), CGPM 1901 (the default of ``EnvironmentParams.g``).
STANDARD_GRAVITY = 9.80665


@dataclass(frozen=True, kw_only=True)
class EnvironmentParams:
    """air_density : float (kg/m^3); gravity : bool, the weight of the blades, hub and nacelle
    (default on); p_delta : bool, the tower's geometric stiffness under the weight it carries
    (default off); g : float (m/s^2), the acceleration of gravity (default 9.80665)."""

    air_density: float = _spec("kg/m^3")
    gravity: bool = _spec("", "any", kind="bool", optional=(1, 2), default=True)
    p_delta: bool = _spec("", "any", kind="bool", optional=(1, 2), default=False)
    g: float = _spec("m/s^2", optional=(1, 2), default=STANDARD_GRAVITY)

    def __post_init__(self) -> None:
        if self.p_delta and not self.gravity:
            raise ParameterError("environment.p_delta = true needs environment.gravity = true (P-delta is the "
                                 "tower's stiffness loss under the weight it carries); set gravity = true or "
                                 "p_delta = false")


@dataclass(frozen=True, kw_only=True)
class BladeParams:
    """One blade, by section from root to tip (Table A1, or the stations of a schema-2 file). Arrays (n_sections,), SI.

    Material form (schema 1): E, G : (N/m^2); I_flap, I_edge, J : (m^4); torsional_inertia :
    (kg m^2); damping : (s), R = damping * K. Stiffness form (schema 2): those are empty but
    torsional_inertia, and the damping is modal: damping_ratio_flap, damping_ratio_edge,
    damping_ratio_torsion (-) of modes 1, 2, ... of each family.
    Both: EI_flap, EI_edge, GJ : (N m^2) (GJ empty: rigid in torsion); rotary_flap, rotary_edge :
    (kg m^2) section rotary inertias about the bending axes; length : (m); mass : (kg); chord :
    (m); twist : (rad); z_a, y_G, z_G : (m) section offsets of eqs. 37-39; hub_radius : (m).
    Stiffness form only: pitch_axis (-) the elastic (pitch) axis as a fraction of the chord from
    the leading edge (the aerodynamic centre's arm, see pitching_moment); structural_twist (rad,
    positive towards feather) the twist of the principal bending axes (ElastoDyn's StrcTwst).
    pitching_moment : {"elastic-axis", "paper-eq39"} the section moment on the torsion:
    about the elastic axis with the polar's cm about the aerodynamic centre (default), or the
    paper's eq. 39 about the centre of gravity (:mod:`wecs_ocp.model.aero.bem`).
    principal_axes : {"rotating", "rotor-plane"} the frame of EI_flap and EI_edge: the principal
    axes turned by pitch + principal_twist (+ elastic twist), which couples flap and edge bending
    (default), or the rotor plane, uncoupled as in the paper (:mod:`wecs_ocp.model.structure.blade`).
    """

    E: np.ndarray = _opt_array("N/m^2", length="blade", file=(1,))
    G: np.ndarray = _opt_array("N/m^2", length="blade", file=(1,))
    I_flap: np.ndarray = _opt_array("m^4", length="blade", file=(1,))
    I_edge: np.ndarray = _opt_array("m^4", length="blade", file=(1,))
    J: np.ndarray = _opt_array("m^4", length="blade", file=(1,))
    length: np.ndarray = _spec("m", kind="array", length="blade", file=(1,))
    mass: np.ndarray = _spec("kg", kind="array", length="blade", file=(1,))
    torsional_inertia: np.ndarray = _spec("kg*m^2", kind="array", length="blade", file=(1,))
    damping: np.ndarray = _opt_array("s", "nonneg", length="blade", file=(1,))
    chord: np.ndarray = _spec("m", kind="array", length="blade", file=(1,))
    twist: np.ndarray = _spec("rad", check="any", kind="array", length="blade", file=(1,))
    z_a: np.ndarray = _spec("m", check="any", kind="array", length="blade", file=(1,))
    y_G: np.ndarray = _spec("m", check="any", kind="array", length="blade", file=(1,))
    z_G: np.ndarray = _spec("m", check="any", kind="array", length="blade", file=(1,))
    airfoil: str = _spec("", check="any", kind="str", file=(1,))
    hub_radius: float = _spec("m", check="nonneg", file=(1,))
    EI_flap: np.ndarray = _opt_array("N*m^2", length="blade")
    EI_edge: np.ndarray = _opt_array("N*m^2", length="blade")
    GJ: np.ndarray = _opt_array("N*m^2", length="blade")
    rotary_flap: np.ndarray = _opt_array("kg*m^2", length="blade")
    rotary_edge: np.ndarray = _opt_array("kg*m^2", length="blade")
    pitch_axis: np.ndarray = _opt_array("-", "nonneg", length="blade")
    structural_twist: np.ndarray = _opt_array("rad", "any", length="blade")
    damping_ratio_flap: np.ndarray = _opt_array("-", "nonneg")
    damping_ratio_edge: np.ndarray = _opt_array("-", "nonneg")
    damping_ratio_torsion: np.ndarray = _opt_array("-", "nonneg")
    pitching_moment: str = _spec("", "any", kind="str", file=(1,), optional=(1,), default="elastic-axis")
    principal_axes: str = _spec("", "any", kind="str", file=(1,), optional=(1,), default="rotating")
    #: The airfoils of each section as (polar, weight) pairs, weights summing to one (a blend of
    #: the two stations' tables around the section); a polar is a shipped name or an absolute file
    #: path. Empty: every section has ``airfoil``. Derived by the loader, never a file key.
    section_airfoils: tuple[tuple[tuple[str, float], ...], ...] = field(
        default=(), metadata={"unit": "", "check": "any", "kind": "derived", "length": None, "file": (), "optional": ()})

    def __post_init__(self) -> None:
        if self.pitching_moment not in PITCHING_MOMENTS:
            raise ParameterError(f"blade.pitching_moment: '{self.pitching_moment}' is not a form of the pitching "
                                 f"moment; expected one of {', '.join(PITCHING_MOMENTS)}")
        if self.principal_axes not in PRINCIPAL_AXES:
            raise ParameterError(f"blade.principal_axes: '{self.principal_axes}' is not a frame of the bending "
                                 f"stiffness; expected one of {', '.join(PRINCIPAL_AXES)}")

    @property
    def form(self) -> str:
        """"material" (E, G, I, J and a section damping mu) or "stiffness" (EI, GJ and modal damping ratios)."""
        return "material" if self.E.size else "stiffness"

    @property
    def principal_twist(self) -> np.ndarray:
        """Angle of the principal bending axes from the rotor plane at zero pitch, per section (rad,
        towards feather): the structural twist where the file gives it (schema 2), else the
        aerodynamic twist (schema 1, an assumption: the principal axes follow the chord)."""
        return self.structural_twist if self.structural_twist.size else self.twist

    @property
    def rigid_torsion(self) -> bool:
        """True when the blade has no torsional stiffness (GJ not given): rigid in torsion."""
        return self.GJ.size == 0

    @property
    def n_sections(self) -> int:
        return len(self.length)

    @property
    def section_edges(self) -> np.ndarray:
        """Radii of the section boundaries, root to tip (m), shape (n_sections + 1,)."""
        return self.hub_radius + np.concatenate([[0.0], np.cumsum(self.length)])

    @property
    def section_radius(self) -> np.ndarray:
        """Radius of each section's centre (its CG along the span), (m)."""
        e = self.section_edges
        return 0.5 * (e[:-1] + e[1:])

    @property
    def tip_radius(self) -> float:
        return float(self.section_edges[-1])

    @property
    def total_mass(self) -> float:
        return float(np.sum(self.mass))


def with_material_stiffness(blade: BladeParams) -> BladeParams:
    """A material-form blade with its stiffness-form fields derived from the material.

    EI = E I, GJ = G J; the polar mass moment Jt splits by the perpendicular-axis theorem into the
    two bending rotary inertias in the ratio of the second moments (homogeneous section):
    J_flap = Jt I_flap / (I_flap + I_edge), J_edge = Jt (1 - I_flap / (I_flap + I_edge)).
    """
    split = blade.I_flap / (blade.I_flap + blade.I_edge)
    with np.errstate(over="ignore"):   # an overflowing product is refused by the loader, naming the section
        return replace(blade, EI_flap=frozen_array(blade.E * blade.I_flap), EI_edge=frozen_array(blade.E * blade.I_edge),
                       GJ=frozen_array(blade.G * blade.J), rotary_flap=frozen_array(blade.torsional_inertia * split),
                       rotary_edge=frozen_array(blade.torsional_inertia * (1 - split)))


@dataclass(frozen=True, kw_only=True)
class HubParams:
    """inertia : float (kg m^2) about the shaft; damping : float (N m s/rad); mass : float (kg)."""

    inertia: float = _spec("kg*m^2")
    damping: float = _spec("N*m*s/rad", check="nonneg")
    mass: float = _spec("kg")


@dataclass(frozen=True, kw_only=True)
class NacelleParams:
    """mass : float (kg); tilt_inertia : float (kg m^2) about the tower-top bending axes.

    Optional (None: not given): yaw_inertia (kg m^2) about the yaw axis (NacYIner); cm_downwind,
    cm_vertical (m) of the nacelle's centre of mass from the yaw axis (NacCMxn, NacCMzn). With all
    three, the nacelle's roll inertia (:attr:`Turbine.nacelle_roll_inertia`); cm_vertical alone, its
    static moment on the tower top in the full model.
    """

    mass: float = _spec("kg")
    tilt_inertia: float = _spec("kg*m^2")
    yaw_inertia: float | None = _spec("kg*m^2", optional=(1,))
    cm_downwind: float | None = _spec("m", "any", optional=(1,))
    cm_vertical: float | None = _spec("m", "any", optional=(1,))


@dataclass(frozen=True, kw_only=True)
class TowerParams:
    """The tower, by section from base to top (Table A1, or the stations of a schema-2 file). Arrays SI.

    Material form (schema 1): E : float (N/m^2); I : (m^4); damping : (s), R = damping * K; the
    sections are axisymmetric. Stiffness form (schema 2): E = 0, I and damping empty; modal damping
    ratios damping_ratio_fa, damping_ratio_ss (-) of modes 1, 2, ... Both: EI_fa, EI_ss (N m^2);
    length (m); mass (kg); rotary_inertia (kg m^2) of each section about its centre.
    """

    E: float = _spec("N/m^2", file=(1,), default=0.0)
    I: np.ndarray = _opt_array("m^4", length="tower", file=(1,))  # noqa: E741 (the paper's symbol)
    length: np.ndarray = _spec("m", kind="array", length="tower", file=(1,))
    mass: np.ndarray = _spec("kg", kind="array", length="tower", file=(1,))
    rotary_inertia: np.ndarray = _spec("kg*m^2", kind="array", length="tower", file=(1,))
    damping: np.ndarray = _opt_array("s", "nonneg", length="tower", file=(1,))
    EI_fa: np.ndarray = _opt_array("N*m^2", length="tower")
    EI_ss: np.ndarray = _opt_array("N*m^2", length="tower")
    damping_ratio_fa: np.ndarray = _opt_array("-", "nonneg")
    damping_ratio_ss: np.ndarray = _opt_array("-", "nonneg")

    @property
    def form(self) -> str:
        """"material" (E, I and a section damping mu) or "stiffness" (EI_fa, EI_ss and modal damping ratios)."""
        return "material" if self.I.size else "stiffness"

    @property
    def n_sections(self) -> int:
        return len(self.length)

    @property
    def height(self) -> float:
        return float(np.sum(self.length))


def with_material_tower_stiffness(tower: TowerParams) -> TowerParams:
    """A material-form tower with EI_fa = EI_ss = E I (axisymmetric sections)."""
    with np.errstate(over="ignore"):   # refused by the loader, as the blade's
        return replace(tower, EI_fa=frozen_array(tower.E * tower.I), EI_ss=frozen_array(tower.E * tower.I))


@dataclass(frozen=True, kw_only=True)
class ShaftParams:
    """Main (low-speed) and high-speed shafts: K (N m/rad), D (N m s/rad)."""

    K_ms: float = _spec("N*m/rad")
    D_ms: float = _spec("N*m*s/rad", check="nonneg")
    K_hs: float = _spec("N*m/rad")
    D_hs: float = _spec("N*m*s/rad", check="nonneg")


@dataclass(frozen=True, kw_only=True)
class GearboxParams:
    """Planetary stage plus two parallel stages (Table A2, paper §2.2.4)."""

    J_sun: float = _spec("kg*m^2")
    J_ring: float = _spec("kg*m^2")
    J_carrier: float = _spec("kg*m^2")
    J_planet: float = _spec("kg*m^2")
    J_gears: np.ndarray = _spec("kg*m^2", kind="array", length="gears")
    z_sun: int = _spec("-", kind="int")
    z_planet: int = _spec("-", kind="int")
    z_ring: int = _spec("-", kind="int")
    z_gears: np.ndarray = _spec("-", kind="intarray", length="gears")
    n_planets: int = _spec("-", kind="int")
    K_ring_housing: float = _spec("N/m")
    D_ring_housing: float = _spec("N*s/m", check="nonneg")
    K_sun_planet: float = _spec("N/m")
    D_sun_planet: float = _spec("N*s/m", check="nonneg")
    K_ring_planet: float = _spec("N/m")
    D_ring_planet: float = _spec("N*s/m", check="nonneg")
    K_mesh: np.ndarray = _spec("N/m", kind="array", length="stages")
    D_mesh: np.ndarray = _spec("N*s/m", check="nonneg", kind="array", length="stages")
    K_stage_shaft: np.ndarray = _spec("N*m/rad", kind="array", length="stages")
    D_stage_shaft: np.ndarray = _spec("N*m*s/rad", check="nonneg", kind="array", length="stages")
    module_planetary: float = _spec("m")
    module_parallel: np.ndarray = _spec("m", kind="array", length="stages")
    pressure_angle: float = _spec("rad")

    @property
    def ratio(self) -> float:
        """Overall speed ratio (output over input): (1 + z_r/z_s)(z1/z2)(z3/z4)."""
        z = self.z_gears
        return (1.0 + self.z_ring / self.z_sun) * (z[0] / z[1]) * (z[2] / z[3])


@dataclass(frozen=True, kw_only=True)
class StagedDrivetrainParams:
    """Flexible shafts and a planetary-plus-two-parallel-stage gearbox ([shafts] and [gearbox])."""

    kind: ClassVar[str] = "staged"
    shafts: ShaftParams
    gearbox: GearboxParams

    @property
    def ratio(self) -> float:
        """Overall speed ratio, high-speed over low-speed shaft (-)."""
        return self.gearbox.ratio


@dataclass(frozen=True, kw_only=True)
class RatioDrivetrainParams:
    """A gearbox as one ratio, with the drivetrain's torsional spring and damper (ElastoDyn).

    ratio (-) GBRatio; efficiency (-) GBoxEff / 100; torsional_stiffness (N m/rad) DTTorSpr and
    torsional_damping (N m s/rad) DTTorDmp, both on the low-speed side; generator_inertia
    (kg m^2) GenIner, on the high-speed side.
    """

    kind: ClassVar[str] = "ratio"
    ratio: float = _spec("-")
    efficiency: float = _spec("-")
    torsional_stiffness: float = _spec("N*m/rad")
    torsional_damping: float = _spec("N*m*s/rad", check="nonneg")
    generator_inertia: float = _spec("kg*m^2")


@dataclass(frozen=True, kw_only=True)
class GeneratorParams:
    """Squirrel-cage induction machine, per-phase equivalent circuit referred to the stator.

    R_s, R_r : (ohm); L_ls, L_lr, L_m : (H); pole_pairs : int; inertia : (kg m^2).
    The abc model's peak stator-rotor mutual inductance (paper eq. 45) is 2/3 L_m.
    """

    kind: ClassVar[str] = "induction"
    R_s: float = _spec("ohm")
    R_r: float = _spec("ohm")
    L_ls: float = _spec("H")
    L_lr: float = _spec("H")
    L_m: float = _spec("H")
    pole_pairs: int = _spec("-", kind="int")
    inertia: float = _spec("kg*m^2")


@dataclass(frozen=True, kw_only=True)
class VariableSpeedGeneratorParams:
    """A generator behind a full converter: the torque follows its command through a first-order lag.

    rated_torque, max_torque : (N m) high-speed side; max_torque_rate : (N m/s); efficiency (-);
    converter_time_constant : (s) of the lag; rated_speed : (rad/s) high-speed side.
    """

    kind: ClassVar[str] = "variable-speed"
    rated_torque: float = _spec("N*m")
    max_torque: float = _spec("N*m")
    max_torque_rate: float = _spec("N*m/s")
    efficiency: float = _spec("-")
    converter_time_constant: float = _spec("s")
    rated_speed: float = _spec("rad/s")


@dataclass(frozen=True, kw_only=True)
class GridParams:
    """Stiff three-phase grid with a shunt RL load and an optional series impedance.

    voltage : (V) line-to-line RMS; frequency : (Hz); load_resistance : (ohm);
    load_inductance : (H); series_resistance : (ohm); series_inductance : (H).
    """

    voltage: float = _spec("V")
    frequency: float = _spec("Hz")
    load_resistance: float = _spec("ohm")
    load_inductance: float = _spec("H")
    series_resistance: float = _spec("ohm", check="nonneg")
    series_inductance: float = _spec("H", check="nonneg")


@dataclass(frozen=True, kw_only=True)
class PitchParams:
    """Electric pitch servo of one blade: DC motor, gear, pitch bearing (all assumed)."""

    kind: ClassVar[str] = "dc-motor"
    armature_resistance: float = _spec("ohm")
    armature_inductance: float = _spec("H")
    motor_constant: float = _spec("N*m/A")
    rotor_inertia: float = _spec("kg*m^2")
    rotor_friction: float = _spec("N*m*s/rad", check="nonneg")
    gear_ratio: float = _spec("-")
    blade_pitch_inertia: float = _spec("kg*m^2")
    bearing_friction: float = _spec("N*m*s/rad", check="nonneg")
    voltage_limit: float = _spec("V")
    current_limit: float = _spec("A")
    pitch_min: float = _spec("rad", check="any")
    pitch_max: float = _spec("rad", check="any")
    pitch_rate_limit: float = _spec("rad/s")


@dataclass(frozen=True, kw_only=True)
class SecondOrderPitchParams:
    """A pitch actuator as a second-order lag of the pitch command, with angle and rate limits.

    natural_frequency : (rad/s); damping_ratio (-); pitch_min, pitch_max : (rad); pitch_rate_limit : (rad/s).
    """

    kind: ClassVar[str] = "second-order"
    natural_frequency: float = _spec("rad/s")
    damping_ratio: float = _spec("-")
    pitch_min: float = _spec("rad", check="any")
    pitch_max: float = _spec("rad", check="any")
    pitch_rate_limit: float = _spec("rad/s")


@dataclass(frozen=True, kw_only=True)
class IdealPitchParams:
    """A pitch drive without dynamics: the blades take the commanded pitch, clipped to the range
    (ElastoDyn's blade pitch under ServoDyn with ROSCO's actuator model off, ``PA_Mode = 0``).

    pitch_min, pitch_max : (rad); pitch_rate_limit : (rad/s), the limit of the command's rate (ROSCO's
    ``PC_MaxRat``, applied by the controller to its command, not by the drive).
    """

    kind: ClassVar[str] = "ideal"
    pitch_min: float = _spec("rad", check="any")
    pitch_max: float = _spec("rad", check="any")
    pitch_rate_limit: float = _spec("rad/s")


@dataclass(frozen=True, kw_only=True)
class ControllerParams:
    """The baseline controller's parameters, by their ROSCO ``DISCON.IN`` names, SI (fractions, not percent).

    Required: F_LPFCornerFreq (rad/s) generator-speed low-pass corner; PC_GS_angles (rad),
    PC_GS_KP (s), PC_GS_KI (-) the pitch PI gain schedule; PC_RefSpd (rad/s) HSS speed set-point
    of the pitch loop; PC_MinPit (rad); PC_MaxRat (rad/s) pitch-rate limit; VS_Rgn2K
    (N m/(rad/s)^2) region-2 torque constant; VS_RtTq (N m) rated torque; VS_RtPwr (W) rated
    power; VS_MinOMSpd (rad/s) minimum generator speed.

    Optional (None, or an empty array: not given): the modes VS_ControlMode, VS_ConstPower,
    PC_ControlMode, PS_Mode, SS_Mode, F_LPFType (int); PC_MaxPit, PC_FinePit, PC_Switch (rad);
    PC_MinRat (rad/s, negative); VS_RefSpd (rad/s); VS_MaxTq, VS_MinTq, VS_ArSatTq (N m);
    VS_MaxRat (N m/s); VS_KP (N m s/rad), VS_KI (N m/rad) the torque PI; VS_TSRopt (-);
    VS_GenEff (-); F_LPFDamping (-); PS_WindSpeeds (m/s) and PS_BldPitchMin (rad), the peak
    shaving table; SS_VSGain, SS_PCGain (-) and F_SSCornerFreq (rad/s), the set-point smoother;
    F_WECornerFreq (rad/s) the low-pass of the wind-speed estimate, F_VSRefSpdCornerFreq (rad/s) the
    low-pass of the TSR-tracking speed reference.
    """

    source: str = _spec("", "any", kind="str")
    F_LPFCornerFreq: float = _spec("rad/s")
    PC_GS_angles: np.ndarray = _spec("rad", "any", kind="array", length="schedule")
    PC_GS_KP: np.ndarray = _spec("s", "any", kind="array", length="schedule")
    PC_GS_KI: np.ndarray = _spec("-", "any", kind="array", length="schedule")
    PC_RefSpd: float = _spec("rad/s")
    PC_MinPit: float = _spec("rad", "any")
    PC_MaxRat: float = _spec("rad/s")
    VS_Rgn2K: float = _spec("N*m/(rad/s)^2")
    VS_RtTq: float = _spec("N*m")
    VS_RtPwr: float = _spec("W")
    VS_MinOMSpd: float = _spec("rad/s", "nonneg")
    VS_ControlMode: int | None = _spec("-", "nonneg", kind="int", optional=(1, 2))
    VS_ConstPower: int | None = _spec("-", "nonneg", kind="int", optional=(1, 2))
    PC_ControlMode: int | None = _spec("-", "nonneg", kind="int", optional=(1, 2))
    PS_Mode: int | None = _spec("-", "nonneg", kind="int", optional=(1, 2))
    SS_Mode: int | None = _spec("-", "nonneg", kind="int", optional=(1, 2))
    F_LPFType: int | None = _spec("-", kind="int", optional=(1, 2))
    PC_MaxPit: float | None = _spec("rad", "any", optional=(1, 2))
    PC_FinePit: float | None = _spec("rad", "any", optional=(1, 2))
    PC_Switch: float | None = _spec("rad", "nonneg", optional=(1, 2))
    PC_MinRat: float | None = _spec("rad/s", "any", optional=(1, 2))
    VS_RefSpd: float | None = _spec("rad/s", optional=(1, 2))
    VS_MaxTq: float | None = _spec("N*m", optional=(1, 2))
    VS_MinTq: float | None = _spec("N*m", "nonneg", optional=(1, 2))
    VS_ArSatTq: float | None = _spec("N*m", optional=(1, 2))
    VS_MaxRat: float | None = _spec("N*m/s", optional=(1, 2))
    VS_KP: float | None = _spec("N*m*s/rad", "any", optional=(1, 2))
    VS_KI: float | None = _spec("N*m/rad", "any", optional=(1, 2))
    VS_TSRopt: float | None = _spec("-", optional=(1, 2))
    VS_GenEff: float | None = _spec("-", optional=(1, 2))
    F_LPFDamping: float | None = _spec("-", "nonneg", optional=(1, 2))
    PS_WindSpeeds: np.ndarray = _spec("m/s", "nonneg", kind="array", length="peak_shaving", optional=(1, 2), default=_NONE)
    PS_BldPitchMin: np.ndarray = _spec("rad", "any", kind="array", length="peak_shaving", optional=(1, 2), default=_NONE)
    SS_VSGain: float | None = _spec("-", "nonneg", optional=(1, 2))
    SS_PCGain: float | None = _spec("-", "nonneg", optional=(1, 2))
    F_SSCornerFreq: float | None = _spec("rad/s", optional=(1, 2))
    F_WECornerFreq: float | None = _spec("rad/s", optional=(1, 2))
    F_VSRefSpdCornerFreq: float | None = _spec("rad/s", optional=(1, 2))


@dataclass(frozen=True, kw_only=True)
class Turbine:
    """The whole turbine definition, one frozen dataclass per subsystem.

    The kinds of the exchangeable subsystems: ``drivetrain.kind`` ("staged" or "ratio"),
    ``generator.kind`` ("induction" or "variable-speed"), ``pitch.kind`` ("dc-motor",
    "second-order" or "ideal"). ``grid`` is None without an induction generator, ``controller`` None
    without a [controller] table.
    """

    name: str
    description: str
    source_file: str
    turbine: TurbineParams
    environment: EnvironmentParams
    geometry: GeometryParams
    blade: BladeParams
    hub: HubParams
    nacelle: NacelleParams
    tower: TowerParams
    drivetrain: StagedDrivetrainParams | RatioDrivetrainParams
    generator: GeneratorParams | VariableSpeedGeneratorParams
    grid: GridParams | None
    pitch: PitchParams | SecondOrderPitchParams | IdealPitchParams
    controller: ControllerParams | None = None
    assumptions: tuple[str, ...] = ()
    schema: int = 1

    @property
    def shafts(self) -> ShaftParams:
        """The shafts of a staged drivetrain."""
        return self._staged("shafts").shafts

    @property
    def gearbox(self) -> GearboxParams:
        """The gearbox stages of a staged drivetrain."""
        return self._staged("gearbox").gearbox

    def _staged(self, what: str) -> StagedDrivetrainParams:
        if not isinstance(self.drivetrain, StagedDrivetrainParams):
            raise ParameterError(f"{self.source_file}: the turbine '{self.name}' has a '{self.drivetrain.kind}' drivetrain, "
                                 f"which has no {what}; expected a 'staged' drivetrain ([shafts] and [gearbox]); read "
                                 "turbine.drivetrain (ratio, torsional_stiffness, ...) instead")
        return self.drivetrain

    @property
    def rotor_radius(self) -> float:
        return self.blade.tip_radius

    @property
    def tower_top_mass(self) -> float:
        """Mass the tower carries as a rigid body when the rotor is rigid: nacelle + hub + blades (kg)."""
        return self.nacelle.mass + self.hub.mass + self.turbine.n_blades * self.blade.total_mass

    @property
    def apex_height(self) -> float:
        """Height of the rotor apex above the tower top (m): ``tower_top_to_shaft`` plus the overhang
        along the tilted shaft, ``overhang`` sin(``shaft_tilt``) (ElastoDyn's geometry)."""
        g = self.geometry
        return g.tower_top_to_shaft + g.overhang * float(np.sin(g.shaft_tilt))

    @property
    def nacelle_roll_inertia(self) -> float:
        """The nacelle's inertia about the downwind axis through the tower top (kg m^2): its yaw
        inertia less m cm_downwind^2 plus m cm_vertical^2 (its own inertia taken equal about every
        axis through its centre of mass, ElastoDyn giving only NacYIner) where the file gives them,
        else its tilt inertia."""
        n = self.nacelle
        if n.yaw_inertia is None or n.cm_downwind is None or n.cm_vertical is None:
            return n.tilt_inertia
        return n.yaw_inertia - n.mass * n.cm_downwind**2 + n.mass * n.cm_vertical**2

    @property
    def tower_top_inertia(self) -> float:
        """Tilt inertia of the rigid rotor-nacelle assembly about the lateral axis through the tower
        top (kg m^2): the body a clamped tower's fore-aft bending carries (:meth:`_rigid_top_inertia`)."""
        return float(self._rigid_top_inertia()[1, 1])

    @property
    def tower_top_roll_inertia(self) -> float:
        """Roll inertia of the rigid rotor-nacelle assembly about the downwind axis through the tower
        top (kg m^2), side-side bending's: it holds the rotor's polar inertia (:meth:`_rigid_top_inertia`)."""
        return float(self._rigid_top_inertia()[0, 0])

    def _rigid_top_inertia(self) -> np.ndarray:
        """Inertia tensor (kg m^2) of nacelle, hub and blades as one rigid body about the tower top,
        in the frame x downwind, y lateral, z up (ElastoDyn's geometry, as BModes takes a tower's top body).

        The shaft axis is e = (cos tilt, 0, sin tilt), the apex at ``overhang`` e + ``tower_top_to_shaft`` z.
        The hub is a point mass at the apex with its ``inertia`` about e and half of it about the
        diameters. The blade sections are point masses along the coned axes, at a along e and rho
        across it (a = r sin(precone), rho = r cos(precone)); B >= 3 equal blades sum over the azimuth
        to B m ((|c|^2 + rho^2) 1 - c c^T - rho^2 / 2 (1 - e e^T)) per section, c the section's centre
        on the axis. The nacelle's tilt inertia is the file's, its roll inertia
        :attr:`nacelle_roll_inertia`.
        """
        g, n, b = self.geometry, self.nacelle, self.blade
        e = np.array([np.cos(g.shaft_tilt), 0.0, np.sin(g.shaft_tilt)])
        apex = g.overhang * e + np.array([0.0, 0.0, g.tower_top_to_shaft])
        eye, axial = np.eye(3), np.outer(e, e)

        def point(mass: float, r: np.ndarray) -> np.ndarray:
            return mass * (float(r @ r) * eye - np.outer(r, r))
        rotor = self.hub.inertia * (axial + 0.5 * (eye - axial)) + point(self.hub.mass, apex)
        for m, r in zip(b.mass, b.section_radius, strict=True):
            c, rho = apex + r * np.sin(g.precone) * e, r * np.cos(g.precone)
            rotor += self.turbine.n_blades * (point(m, c) + m * rho**2 * (eye - 0.5 * (eye - axial)))
        return rotor + np.diag([self.nacelle_roll_inertia, n.tilt_inertia, 0.0])
