"""The turbine file's tables from the deck: one function a table, each value with its deck file and key.

The tables follow the schema-2 spec (docs/import.md has the mapping, deck key to turbine-file key).
"""
from __future__ import annotations

import math

from ..errors import DeckError
from .deck import Deck
from .mapping import Mapping, check_stations, divide, equal
from .tomlfile import Entry, Table

CONVERTER_TIME_CONSTANT = 0.02  # s, assumed: see _generator


def _turbine(m: Mapping) -> Table:
    ed = "ElastoDyn"
    tilt = math.radians(m.num(ed, "ShftTilt"))
    hub_height = m.num(ed, "TowerHt") + m.num(ed, "Twr2Shft") + m.num(ed, "OverHang") * math.sin(tilt)
    ratio = m.num(ed, "GBRatio")
    winds = m.ctrl("PS_WindSpeeds")
    if not isinstance(winds, tuple):
        raise DeckError(f"{m.deck.files['DISCON']}: PS_WindSpeeds = {winds!r}; expected the schedule's wind speeds")
    why = ("the deck states no {} wind speed; ROSCO tunes its schedules (PS_WindSpeeds, VS_FBP_U, WE_FOPoles_v) over "
           "the operating range from cut-in to cut-out, so the schedule's {} point is taken")
    return {
        "rated_power": m.discon("VS_RtPwr", "W"),
        "n_blades": Entry(int(m.num(ed, "NumBl")), "-", m.src(ed, "NumBl")),
        "hub_height": Entry(hub_height, "m", m.src(ed, "TowerHt", "+", "Twr2Shft", "+", "OverHang", "*", "sin(ShftTilt)",
                                                    note="the rotor apex above the ground")),
        "cut_in_wind": m.assume("turbine.cut_in_wind", winds[0], "m/s", m.src("DISCON", "PS_WindSpeeds[0]"),
                                why.format("cut-in", "first")),
        "cut_out_wind": m.assume("turbine.cut_out_wind", winds[-1], "m/s", m.src("DISCON", "PS_WindSpeeds[-1]"),
                                 why.format("cut-out", "last")),
        "rated_rotor_speed": m.discon("VS_RefSpd", "rad/s", div=ratio,
                                      note=f"the rated generator speed over ElastoDyn's GBRatio = {ratio:g}"),
    }


def _environment(m: Mapping) -> Table:
    density = m.get("AeroDyn", "AirDens")
    m.used.add(("Fst", "AirDens"))
    if isinstance(density, int | float) and not isinstance(density, bool):
        return {"air_density": m.entry("AeroDyn", "AirDens", "kg/m^3")}
    return {"air_density": m.entry("Fst", "AirDens", "kg/m^3", note="AeroDyn's AirDens is 'default'")}


def _geometry(m: Mapping) -> Table:
    ed = "ElastoDyn"
    n = int(m.num(ed, "NumBl"))
    precone = equal(m, ed, [f"PreCone({k})" for k in range(1, n + 1)])
    return {
        "precone": Entry(precone, "deg", m.src(ed, "PreCone(1)", note="all blades")),
        "shaft_tilt": m.entry(ed, "ShftTilt", "deg"),
        "overhang": m.entry(ed, "OverHang", "m"),
        "tower_top_to_shaft": m.entry(ed, "Twr2Shft", "m"),
        "tower_base_height": m.entry(ed, "TowerBsHt", "m"),
    }


def _nacelle(m: Mapping) -> Table:
    ed = "ElastoDyn"
    mass, yaw = m.num(ed, "NacMass"), m.num(ed, "NacYIner")
    xn, yn, zn = m.num(ed, "NacCMxn"), m.num(ed, "NacCMyn"), m.num(ed, "NacCMzn")
    m.used.discard((ed, "NacCMyn"))
    tilt = yaw + mass * (zn**2 - yn**2)
    why = ("ElastoDyn gives the nacelle's inertia about the yaw axis only (NacYIner). Tilt inertia about the tower top: "
           "the nacelle's own inertia about its mass centre taken equal about the tilt and yaw axes (a body long in x, "
           "of equal width and height), NacYIner - NacMass (NacCMxn^2 + NacCMyn^2), plus NacMass (NacCMxn^2 + NacCMzn^2) "
           "for its offset: NacYIner + NacMass (NacCMzn^2 - NacCMyn^2)")
    return {
        "mass": Entry(mass + m.num(ed, "YawBrMass"), "kg", m.src(ed, "NacMass", "+", "YawBrMass")),
        "tilt_inertia": m.assume("nacelle.tilt_inertia", tilt, "kg*m^2",
                                 m.src(ed, "NacYIner", "+", "NacMass", "*", "NacCMzn^2", note="about the tower top"), why),
        "yaw_inertia": Entry(yaw, "kg*m^2", m.src(ed, "NacYIner")),
        "cm_downwind": Entry(xn, "m", m.src(ed, "NacCMxn")),
        "cm_vertical": Entry(zn, "m", m.src(ed, "NacCMzn")),
    }


def _hub(m: Mapping) -> Table:
    ed = "ElastoDyn"
    return {
        "inertia": m.entry(ed, "HubIner", "kg*m^2"),
        "damping": Entry(0.0, "N*m*s/rad", f"{m.deck.file_name(ed)}: none (ElastoDyn has no main-bearing damping; "
                                          "the drivetrain's is DTTorDmp)"),
        "mass": m.entry(ed, "HubMass", "kg"),
    }


def _blade(m: Mapping, sections: int) -> Table:
    ed, b = "ElastoDyn", "ElastoDynBlade"
    m.get(b, "NBlInpSt")
    return {
        "hub_radius": m.entry(ed, "HubRad", "m"),
        "tip_radius": m.entry(ed, "TipRad", "m"),
        "sections": sections,
        "damping_ratio_flap": Entry([divide(m.num(b, "BldFlDmp1"), 100), divide(m.num(b, "BldFlDmp2"), 100)], "-",
                                    m.src(b, "BldFlDmp1", "BldFlDmp2", note="/ 100")),
        "damping_ratio_edge": Entry([divide(m.num(b, "BldEdDmp1"), 100)], "-", m.src(b, "BldEdDmp1", note="/ 100")),
        "mass_scale": m.entry(b, "AdjBlMs", "-"),
        "flap_stiffness_scale": m.entry(b, "AdjFlSt", "-"),
        "edge_stiffness_scale": m.entry(b, "AdjEdSt", "-"),
    }


def _blade_structure(m: Mapping) -> Table:
    b = "ElastoDynBlade"
    check_stations(m, b, ("BlFract", "StrcTwst", "BMassDen", "FlpStff", "EdgStff"), "NBlInpSt")
    m.omit("blade.structure.GJ", "ElastoDyn has no blade torsion DOF: left out, the blade is rigid in torsion")
    m.omit("blade.structure.pitch_axis", "ElastoDyn's blade file has no PitchAxis column: left out, the sections' mass "
           "and elastic centres are on the pitch axis")
    return {
        "span_fraction": m.column(b, "BlFract", "-"),
        "structural_twist": m.column(b, "StrcTwst", "deg"),
        "mass_per_length": m.column(b, "BMassDen", "kg/m"),
        "EI_flap": m.column(b, "FlpStff", "N*m^2"),
        "EI_edge": m.column(b, "EdgStff", "N*m^2"),
    }


def airfoil_names(deck: Deck) -> tuple[str, ...]:
    """The turbine file's name of each airfoil file (its stem), in AeroDyn's order."""
    names = tuple(p.stem for p in deck.airfoils)
    if len(set(names)) != len(names):
        raise DeckError(f"{deck.files['AeroDyn']}: AFNames has two files of one name ({', '.join(names)}); expected "
                        "distinct airfoil file names")
    return names


def _blade_aero(m: Mapping) -> Table:
    a = "AeroDynBlade"
    n = int(m.num(a, "NumBlNds"))
    ids = m.nums(a, "BlAFID")
    names = airfoil_names(m.deck)
    for key in ("BlSpn", "BlChord", "BlTwist", "BlAFID"):
        if len(m.nums(a, key)) != n:
            raise DeckError(f"{m.deck.files[a]}: {key} has {len(m.nums(a, key))} rows; expected NumBlNds = {n}")
    if any(k != int(k) or not 1 <= k <= len(names) for k in ids):
        raise DeckError(f"{m.deck.files[a]}: BlAFID = {ids}; expected airfoil numbers 1..{len(names)} (AeroDyn's AFNames)")
    m.used.update({("AeroDyn", "NumAFfiles"), ("AeroDyn", "AFNames")})
    return {
        "span": m.column(a, "BlSpn", "m"),
        "chord": m.column(a, "BlChord", "m"),
        "twist": m.column(a, "BlTwist", "deg"),
        "airfoil": [names[int(k) - 1] for k in ids],
    }


def _tower(m: Mapping, sections: int) -> Table:
    ed, t = "ElastoDyn", "ElastoDynTower"
    m.get(t, "NTwInpSt")
    return {
        "height": Entry(m.num(ed, "TowerHt") - m.num(ed, "TowerBsHt"), "m", m.src(ed, "TowerHt", "-", "TowerBsHt")),
        "sections": sections,
        "damping_ratio_fa": Entry([divide(m.num(t, "TwrFADmp1"), 100), divide(m.num(t, "TwrFADmp2"), 100)], "-",
                                  m.src(t, "TwrFADmp1", "TwrFADmp2", note="/ 100")),
        "damping_ratio_ss": Entry([divide(m.num(t, "TwrSSDmp1"), 100), divide(m.num(t, "TwrSSDmp2"), 100)], "-",
                                  m.src(t, "TwrSSDmp1", "TwrSSDmp2", note="/ 100")),
    }


def _tower_structure(m: Mapping) -> Table:
    t = "ElastoDynTower"
    check_stations(m, t, ("HtFract", "TMassDen", "TwFAStif", "TwSSStif"), "NTwInpSt")
    mass, fa, ss = m.num(t, "AdjTwMa"), m.num(t, "AdjFASt"), m.num(t, "AdjSSSt")
    return {
        "height_fraction": m.column(t, "HtFract", "-"),
        "mass_per_length": m.column(t, "TMassDen", "kg/m", scale=mass, note=f"times AdjTwMa = {mass:g}"),
        "EI_fa": m.column(t, "TwFAStif", "N*m^2", scale=fa, note=f"times AdjFASt = {fa:g}"),
        "EI_ss": m.column(t, "TwSSStif", "N*m^2", scale=ss, note=f"times AdjSSSt = {ss:g}"),
    }


def _drivetrain(m: Mapping) -> Table:
    ed = "ElastoDyn"
    return {
        "kind": "ratio",
        "ratio": m.entry(ed, "GBRatio", "-"),
        "efficiency": m.entry(ed, "GBoxEff", "-", div=100, note="/ 100"),
        "torsional_stiffness": m.entry(ed, "DTTorSpr", "N*m/rad"),
        "torsional_damping": m.entry(ed, "DTTorDmp", "N*m*s/rad"),
        "generator_inertia": m.entry(ed, "GenIner", "kg*m^2"),
    }


def _generator(m: Mapping) -> Table:
    why = ("ServoDyn applies the controller's torque demand without a lag; 20 ms, within the 10-50 ms of full-power "
           "converters' torque loops, keeps the torque state far faster than the drivetrain and structural modes")
    return {
        "kind": "variable-speed",
        "rated_torque": m.discon("VS_RtTq", "N*m"),
        "max_torque": m.discon("VS_MaxTq", "N*m"),
        "max_torque_rate": m.discon("VS_MaxRat", "N*m/s"),
        "efficiency": m.entry("ServoDyn", "GenEff", "-", div=100, note="/ 100"),
        "converter_time_constant": m.assume("generator.converter_time_constant", CONVERTER_TIME_CONSTANT, "s",
                                            "none in the deck", why),
        "rated_speed": m.discon("VS_RefSpd", "rad/s"),
    }


def _pitch(m: Mapping) -> Table:
    """The pitch drive as the deck runs it. ROSCO's ``PA_Mode`` filters the controller's own command
    before ServoDyn hands it to ElastoDyn, which sets the blade pitch to it: with ``PA_Mode = 0`` the
    blades take the command without a lag (kind ``ideal``); with 2 through the second-order filter
    ``PA_CornerFreq``, ``PA_Damping`` (kind ``second-order``). ``PA_Mode = 1`` (a first-order filter)
    has no actuator kind and is refused."""
    mode = m.ctrl("PA_Mode")
    table: Table
    if mode == 0:
        table = {"kind": "ideal"}
    elif mode == 2:
        table = {"kind": "second-order", "natural_frequency": m.discon("PA_CornerFreq", "rad/s"),
                 "damping_ratio": m.discon("PA_Damping", "-")}
    else:
        raise DeckError(f"{m.deck.files['DISCON']}: PA_Mode = {mode!r}; expected 0 (no actuator model: pitch kind "
                        "'ideal') or 2 (the second-order filter: kind 'second-order'); the first-order filter (1) "
                        "has no pitch-actuator kind")
    table["pitch_min"] = m.discon("PC_MinPit", "rad")
    table["pitch_max"] = m.discon("PC_MaxPit", "rad")
    table["pitch_rate_limit"] = m.discon("PC_MaxRat", "rad/s")
    return table


#: The ROSCO parameters of the baseline torque and pitch loops written to [controller], with their units.
CONTROLLER_KEYS: dict[str, str] = {
    "VS_ControlMode": "-", "VS_ConstPower": "-", "PC_ControlMode": "-", "PS_Mode": "-", "SS_Mode": "-",
    "F_LPFType": "-", "F_LPFCornerFreq": "rad/s", "F_LPFDamping": "-",
    "PC_GS_angles": "rad", "PC_GS_KP": "s", "PC_GS_KI": "-", "PC_MaxPit": "rad", "PC_MinPit": "rad",
    "PC_MaxRat": "rad/s", "PC_MinRat": "rad/s", "PC_RefSpd": "rad/s", "PC_FinePit": "rad", "PC_Switch": "rad",
    "VS_GenEff": "%", "VS_ArSatTq": "N*m", "VS_MaxRat": "N*m/s", "VS_MaxTq": "N*m", "VS_MinTq": "N*m",
    "VS_MinOMSpd": "rad/s", "VS_Rgn2K": "N*m/(rad/s)^2", "VS_RtPwr": "W", "VS_RtTq": "N*m", "VS_RefSpd": "rad/s",
    "VS_KP": "N*m*s/rad", "VS_KI": "N*m/rad", "VS_TSRopt": "-",
    "PS_WindSpeeds": "m/s", "PS_BldPitchMin": "rad", "SS_VSGain": "-", "SS_PCGain": "-", "F_SSCornerFreq": "rad/s",
    "F_WECornerFreq": "rad/s", "F_VSRefSpdCornerFreq": "rad/s",
}
_FLAGS = ("VS_ControlMode", "VS_ConstPower", "PC_ControlMode", "PS_Mode", "SS_Mode", "F_LPFType")


def _controller(m: Mapping) -> Table:
    table: Table = {"source": m.deck.file_name("DISCON")}
    for name, unit in CONTROLLER_KEYS.items():
        entry = m.discon(name, unit)
        if name in _FLAGS:
            entry = Entry(int(entry.value), unit, entry.source)  # type: ignore[arg-type]
        table[name] = entry
    return table


def turbine_tables(m: Mapping, airfoil_folder: str, blade_sections: int, tower_sections: int) -> list[tuple[str, Table]]:
    """Every table of the turbine file, in the file's order (airfoils referenced as ``<airfoil_folder>/NAME.csv``)."""
    return [
        ("turbine", _turbine(m)), ("environment", _environment(m)), ("geometry", _geometry(m)),
        ("nacelle", _nacelle(m)), ("hub", _hub(m)), ("blade", _blade(m, blade_sections)),
        ("blade.structure", _blade_structure(m)), ("blade.aero", _blade_aero(m)),
        ("airfoils", {n: f"{airfoil_folder}/{n}.csv" for n in airfoil_names(m.deck)}),
        ("tower", _tower(m, tower_sections)), ("tower.structure", _tower_structure(m)),
        ("drivetrain", _drivetrain(m)), ("generator", _generator(m)), ("pitch", _pitch(m)),
        ("controller", _controller(m)),
    ]
