"""The station-based tables of a schema-2 turbine file: the blade, the tower and the airfoils.

The file gives ElastoDyn's and AeroDyn's stations; the loader integrates them onto the model's
equal sections (:mod:`.stations`), so the model sees section data only.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from .entries import fail, frozen_array, key_meta, read_entries, suggest
from .params import BladeParams, TowerParams
from .stations import (
    airfoil_blend,
    dominant_airfoil,
    equal_sections,
    midspan_values,
    section_compliance_means,
    section_totals,
    segment_rotary_inertia,
)

_BLADE = {
    "hub_radius": key_meta("m", "nonneg"),
    "tip_radius": key_meta("m"),
    "damping_ratio_flap": key_meta("-", "nonneg", "array"),
    "damping_ratio_edge": key_meta("-", "nonneg", "array"),
    "damping_ratio_torsion": key_meta("-", "nonneg", "array", optional=True),
    "mass_scale": key_meta("-", optional=True),
    "flap_stiffness_scale": key_meta("-", optional=True),
    "edge_stiffness_scale": key_meta("-", optional=True),
    "pitching_moment": key_meta("", "any", "str", optional=True),
    "principal_axes": key_meta("", "any", "str", optional=True),
}
_BLADE_STRUCTURE = {
    "span_fraction": key_meta("-", "nonneg", "array"),
    "structural_twist": key_meta("rad", "any", "array"),
    "mass_per_length": key_meta("kg/m", kind="array"),
    "EI_flap": key_meta("N*m^2", kind="array"),
    "EI_edge": key_meta("N*m^2", kind="array"),
    "GJ": key_meta("N*m^2", kind="array", optional=True),
    "torsional_inertia_per_length": key_meta("kg*m", kind="array", optional=True),
    "flap_inertia_per_length": key_meta("kg*m", "nonneg", "array", optional=True),
    "edge_inertia_per_length": key_meta("kg*m", "nonneg", "array", optional=True),
    "pitch_axis": key_meta("-", "nonneg", "array", optional=True),
}
_BLADE_AERO = {
    "span": key_meta("m", "nonneg", "array"),
    "chord": key_meta("m", kind="array"),
    "twist": key_meta("rad", "any", "array"),
}
_TOWER = {
    "height": key_meta("m"),
    "damping_ratio_fa": key_meta("-", "nonneg", "array"),
    "damping_ratio_ss": key_meta("-", "nonneg", "array"),
}
_TOWER_STRUCTURE = {
    "height_fraction": key_meta("-", "nonneg", "array"),
    "mass_per_length": key_meta("kg/m", kind="array"),
    "EI_fa": key_meta("N*m^2", kind="array"),
    "EI_ss": key_meta("N*m^2", kind="array"),
    "rotary_inertia_per_length": key_meta("kg*m", "nonneg", "array", optional=True),
}
#: How far (a fraction of the blade length) the last aero station may be from the tip (AeroDyn
#: decks often end at 61.4999 m of a 61.5 m blade).
SPAN_TOLERANCE = 1e-3
#: The span, as a fraction of the rotor radius, whose airfoil names the blade (``BladeParams.airfoil``).
DISPLAY_RADIUS_FRACTION = 0.75


def _table(path: str, where: str, parent: dict[str, Any], key: str) -> dict[str, Any]:
    if key not in parent:
        raise fail(path, where, f"missing table [{where}]")
    if not isinstance(parent[key], dict):
        raise fail(path, where, f"expected a table [{where}], got {parent[key]!r}")
    return parent[key]


def _sections(path: str, where: str, table: dict[str, Any]) -> int:
    n = table.get("sections")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise fail(path, where, f"expected the number of equal model sections, a whole number >= 1, got {n!r}")
    return n


def _stations(path: str, where: str, values: dict[str, Any], coordinate: str, end: float | None) -> np.ndarray:
    """The station coordinate: strictly increasing from 0 (to ``end`` if given); all arrays of its length."""
    x = values[coordinate]
    for key, v in values.items():
        if len(v) != len(x):
            raise fail(path, f"{where}.{key}", f"has {len(v)} entries but {where}.{coordinate} has {len(x)}; station "
                       "arrays must have equal length")
    if len(x) < 2 or x[0] != 0.0 or np.any(np.diff(x) <= 0) or (end is not None and x[-1] != end):
        to = f" to {end}" if end is not None else ""
        raise fail(path, f"{where}.{coordinate}", f"expected at least two strictly increasing stations from 0{to}, "
                   f"got {list(x)}")
    return x


def read_airfoils(path: str, data: dict[str, Any], resolve: Any) -> dict[str, str]:
    """[airfoils]: each name's polar reference (a shipped polar's name, or an absolute file path)."""
    table = _table(path, "airfoils", data, "airfoils")
    out = {}
    for name, ref in table.items():
        if not isinstance(ref, str) or not ref:
            raise fail(path, f"airfoils.{name}", f"expected a file name (a string), got {ref!r}")
        out[name] = resolve(f"airfoils.{name}", ref)
    if not out:
        raise fail(path, "airfoils", "expected at least one airfoil, name = \"file\"")
    return out


def read_blade(path: str, data: dict[str, Any], airfoils: dict[str, str]) -> tuple[BladeParams, list[str]]:
    """[blade], [blade.structure] and [blade.aero] as section data."""
    table = _table(path, "blade", data, "blade")
    n = _sections(path, "blade.sections", table)
    top, assumed = read_entries(path, "blade", table, _BLADE, 2, ignore=("sections", "structure", "aero"))
    st, a1 = read_entries(path, "blade.structure", _table(path, "blade.structure", table, "structure"), _BLADE_STRUCTURE, 2)
    aero_table = _table(path, "blade.aero", table, "aero")
    ae, a2 = read_entries(path, "blade.aero", aero_table, _BLADE_AERO, 2, ignore=("airfoil",))
    names = _airfoil_names(path, aero_table, airfoils)
    span = _stations(path, "blade.aero", ae | {"airfoil": names}, "span", None)
    _stations(path, "blade.structure", st, "span_fraction", 1.0)
    if "GJ" in st and "torsional_inertia_per_length" not in st:
        raise fail(path, "blade.structure.torsional_inertia_per_length", "missing key: a blade with GJ needs its "
                   "torsional inertia per length (kg*m)")
    if "GJ" in st and "damping_ratio_torsion" not in top:
        raise fail(path, "blade.damping_ratio_torsion", "missing key: a blade with GJ needs the damping ratio of its "
                   "first torsion mode (-)")
    hub = top["hub_radius"]
    L = top["tip_radius"] - hub
    if L <= 0 or abs(span[-1] - L) > SPAN_TOLERANCE * L:
        raise fail(path, "blade.aero.span", f"the aero stations end at {span[-1]} m from the root but the blade is "
                   f"tip_radius - hub_radius = {L} m long; expected the last station at the tip (within "
                   f"{SPAN_TOLERANCE:.1%} of the length)")
    x, edges = st["span_fraction"] * L, equal_sections(L, n)
    mu = st["mass_per_length"] * top.get("mass_scale", 1.0)

    mass = section_totals(x, mu, edges)

    def rotary(key: str) -> np.ndarray:
        cross = section_totals(x, st[key], edges) if key in st else 0.0
        return frozen_array(cross + segment_rotary_inertia(mass, np.diff(edges)))

    def mean(key: str, scale: str = "") -> np.ndarray:
        return frozen_array(section_compliance_means(x, st[key] * top.get(scale, 1.0), edges))

    zeros = frozen_array(np.zeros(n))
    at = DISPLAY_RADIUS_FRACTION * (hub + L) - hub
    blade = BladeParams(
        length=frozen_array(np.diff(edges)), mass=frozen_array(mass),
        torsional_inertia=frozen_array(section_totals(x, st["torsional_inertia_per_length"], edges)
                                       if "torsional_inertia_per_length" in st else np.zeros(n)),
        chord=frozen_array(midspan_values(span, ae["chord"], edges)),
        twist=frozen_array(midspan_values(span, ae["twist"], edges)),
        z_a=zeros, y_G=zeros, z_G=zeros, airfoil=airfoils[dominant_airfoil(span, names, at)], hub_radius=hub,
        EI_flap=mean("EI_flap", "flap_stiffness_scale"), EI_edge=mean("EI_edge", "edge_stiffness_scale"),
        GJ=mean("GJ") if "GJ" in st else frozen_array([]), rotary_flap=rotary("flap_inertia_per_length"),
        rotary_edge=rotary("edge_inertia_per_length"),
        pitch_axis=frozen_array(midspan_values(x, st["pitch_axis"], edges) if "pitch_axis" in st else []),
        structural_twist=frozen_array(midspan_values(x, st["structural_twist"], edges)),
        damping_ratio_flap=top["damping_ratio_flap"], damping_ratio_edge=top["damping_ratio_edge"],
        damping_ratio_torsion=top.get("damping_ratio_torsion", frozen_array([])),
        pitching_moment=top.get("pitching_moment", "elastic-axis"),
        principal_axes=top.get("principal_axes", "rotating"),
        section_airfoils=tuple(tuple((airfoils[k], w) for k, w in sec) for sec in airfoil_blend(span, names, edges)))
    return blade, assumed + a1 + a2


def _airfoil_names(path: str, aero: dict[str, Any], airfoils: dict[str, str]) -> list[str]:
    names = aero.get("airfoil")
    if not isinstance(names, list) or not names or not all(isinstance(k, str) for k in names):
        raise fail(path, "blade.aero.airfoil", f"expected a list of airfoil names (one per aero station), got {names!r}")
    for k in names:
        if k not in airfoils:
            raise fail(path, "blade.aero.airfoil", f"'{k}' is not an airfoil of [airfoils].{suggest(k, set(airfoils))}")
    return names


def read_tower(path: str, data: dict[str, Any]) -> tuple[TowerParams, list[str]]:
    """[tower] and [tower.structure] as section data; ``height`` is the flexible tower's length (m)."""
    table = _table(path, "tower", data, "tower")
    n = _sections(path, "tower.sections", table)
    top, assumed = read_entries(path, "tower", table, _TOWER, 2, ignore=("sections", "structure"))
    st, a1 = read_entries(path, "tower.structure", _table(path, "tower.structure", table, "structure"), _TOWER_STRUCTURE, 2)
    _stations(path, "tower.structure", st, "height_fraction", 1.0)
    L = top["height"]
    x, edges = st["height_fraction"] * L, equal_sections(L, n)
    mass = section_totals(x, st["mass_per_length"], edges)
    cross = section_totals(x, st["rotary_inertia_per_length"], edges) if "rotary_inertia_per_length" in st else 0.0
    tower = TowerParams(
        length=frozen_array(np.diff(edges)), mass=frozen_array(mass),
        rotary_inertia=frozen_array(cross + segment_rotary_inertia(mass, np.diff(edges))),
        EI_fa=frozen_array(section_compliance_means(x, st["EI_fa"], edges)),
        EI_ss=frozen_array(section_compliance_means(x, st["EI_ss"], edges)),
        damping_ratio_fa=top["damping_ratio_fa"], damping_ratio_ss=top["damping_ratio_ss"])
    return tower, assumed + a1
