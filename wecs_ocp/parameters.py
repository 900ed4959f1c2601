"""The turbine definition: frozen, validated dataclasses loaded from a TOML turbine file.

A turbine file has one table per subsystem; every physical entry is
``{ value = ..., unit = "...", source = "..." }`` with optional ``assumed = true`` and
``why = "..."`` for values that fill a gap of the source. Loading checks every key, unit, type,
sign and array length and raises :class:`~wecs_ocp.errors.ParameterError` naming the file, the
key, what came and what was expected. Values are stored in SI (angles in radians).

Schema 1 (the paper turbine) gives the beams by section and material; schema 2 (a converted
OpenFAST deck) by stations, integrated onto equal sections (:mod:`wecs_ocp.turbine_file.stations`),
with exchangeable drivetrain, generator and pitch kinds. ``docs/turbine-file.md`` lists every key.
"""
from __future__ import annotations

import tomllib
from dataclasses import fields, replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .data import AIRFOILS
from .errors import ParameterError
from .turbine_file.entries import build_table, check_lengths, checked_si, fail, suggest
from .turbine_file.params import (
    BladeParams,
    ControllerParams,
    EnvironmentParams,
    GearboxParams,
    GeneratorParams,
    GeometryParams,
    GridParams,
    HubParams,
    IdealPitchParams,
    NacelleParams,
    PitchParams,
    RatioDrivetrainParams,
    SecondOrderPitchParams,
    ShaftParams,
    StagedDrivetrainParams,
    TowerParams,
    Turbine,
    TurbineParams,
    VariableSpeedGeneratorParams,
    with_material_stiffness,
    with_material_tower_stiffness,
)
from .turbine_file.schema2 import read_airfoils, read_blade, read_tower

__all__ = ["SHIPPED_TURBINES", "DEFAULT_TURBINE", "BladeParams", "ControllerParams", "EnvironmentParams", "GearboxParams",
           "GeneratorParams", "GeometryParams", "GridParams", "HubParams", "IdealPitchParams", "NacelleParams", "PitchParams",
           "RatioDrivetrainParams", "SecondOrderPitchParams", "ShaftParams", "StagedDrivetrainParams", "TowerParams",
           "Turbine", "TurbineParams", "VariableSpeedGeneratorParams", "load_turbine", "shipped_turbines", "with_changes"]

#: The shipped turbine files by name (``load_turbine(name)``, ``--turbine name``).
SHIPPED_TURBINES = {"khaouch2016": "khaouch2016_750kw.toml", "khaouch2016_consistent": "khaouch2016_consistent.toml",
                    "nrel5mw": "nrel5mw.toml"}
DEFAULT_TURBINE = SHIPPED_TURBINES["khaouch2016"]

# The tables read key by key (schema 1 all of them; schema 2 those not station-based).
_PLAIN = {"turbine": TurbineParams, "environment": EnvironmentParams, "geometry": GeometryParams, "hub": HubParams,
          "nacelle": NacelleParams}
_SCHEMA1 = {**_PLAIN, "blade": BladeParams, "tower": TowerParams, "shafts": ShaftParams, "gearbox": GearboxParams,
            "generator": GeneratorParams, "grid": GridParams, "pitch": PitchParams}
_OPTIONAL = {1: {"geometry", "controller"}, 2: {"controller"}}
_KINDS: dict[str, dict[str, type]] = {
    "drivetrain": {"staged": StagedDrivetrainParams, "ratio": RatioDrivetrainParams},
    "generator": {"induction": GeneratorParams, "variable-speed": VariableSpeedGeneratorParams},
    "pitch": {"dc-motor": PitchParams, "second-order": SecondOrderPitchParams, "ideal": IdealPitchParams},
}
_TOP = {1: {"schema", "name", "description", "controller", *_SCHEMA1},
        2: {"schema", "name", "description", "controller", "airfoils", "blade", "tower", "drivetrain", "shafts",
            "gearbox", "generator", "grid", "pitch", *_PLAIN}}


def shipped_turbines() -> dict[str, str]:
    """The shipped turbine names whose files are installed, with their file names."""
    folder = resources.files("wecs_ocp.data")
    return {k: v for k, v in SHIPPED_TURBINES.items() if folder.joinpath(v).is_file()}


def _read_text(path: str | Path | None) -> tuple[str, str]:
    """(text, label) of a turbine file given as a shipped name, a path or None (the paper turbine)."""
    name = "khaouch2016" if path is None else str(path)
    if name in SHIPPED_TURBINES:
        file = SHIPPED_TURBINES[name]
        ref = resources.files("wecs_ocp.data").joinpath(file)
        if ref.is_file():
            return ref.read_text(encoding="utf-8"), f"<shipped {file}>"
    p = Path(name)
    if not p.is_file() and p.suffix == "" and len(p.parts) == 1:
        raise ParameterError(f"'{name}' is not a shipped turbine and no file of that name exists; expected one of "
                             f"{', '.join(shipped_turbines())} or the path of a turbine file (TOML)")
    try:
        return p.read_text(encoding="utf-8"), name
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{name}: cannot read the turbine file ({exc}); expected a TOML file") from None


def load_turbine(path: str | Path | None = None) -> Turbine:
    """Load and validate a turbine file: a shipped name (``"khaouch2016"``, ``"nrel5mw"``) or a path.

    ``None`` loads the shipped 750 kW paper turbine.

    Raises
    ------
    ParameterError
        On an unknown name, or any missing, unknown, ill-typed, ill-united or out-of-range entry;
        the message names the file and the key.
    """
    text, label = _read_text(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{label}: not valid TOML ({exc})") from None
    schema = data.get("schema")
    if isinstance(schema, bool) or schema not in _TOP:
        raise fail(label, "schema", f"expected schema = 1 or schema = 2, got {schema!r}")
    for key in data:
        if key not in _TOP[schema]:
            raise fail(label, key, f"unknown top-level key.{suggest(key, _TOP[schema])}")
    for key in ("name", "description"):
        if not isinstance(data.get(key), str):
            raise fail(label, key, f"missing or not a string: {data.get(key)!r}")
    parts, assumptions = (_schema1 if schema == 1 else _schema2)(label, data)
    if "controller" in data:
        parts["controller"], a = build_table(label, "controller", data["controller"], ControllerParams, schema)
        assumptions += a
    t = Turbine(name=data["name"], description=data["description"], source_file=label, assumptions=tuple(assumptions),
                schema=schema, **parts)
    _check_consistency(label, t)
    return t


def _tables(label: str, data: dict[str, Any], names: dict[str, type], schema: int) -> tuple[dict[str, Any], list[str]]:
    parts: dict[str, Any] = {}
    assumptions: list[str] = []
    for name, cls in names.items():
        if name not in data and name in _OPTIONAL[schema]:
            parts[name] = cls()
            continue
        if name not in data:
            raise fail(label, name, f"missing table [{name}]")
        parts[name], a = build_table(label, name, data[name], cls, schema)
        assumptions += a
    return parts, assumptions


def _schema1(label: str, data: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    parts, assumptions = _tables(label, data, _SCHEMA1, 1)
    blade = parts["blade"]
    parts["blade"] = with_material_stiffness(replace(blade, airfoil=_resolve_airfoil(label, "blade.airfoil", blade.airfoil,
                                                                                      _folder_of(label))))
    parts["tower"] = with_material_tower_stiffness(parts["tower"])
    parts["drivetrain"] = StagedDrivetrainParams(shafts=parts.pop("shafts"), gearbox=parts.pop("gearbox"))
    return parts, assumptions


def _schema2(label: str, data: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    parts, assumptions = _tables(label, data, _PLAIN, 2)
    folder = _folder_of(label)
    airfoils = read_airfoils(label, data, lambda where, ref: _resolve_airfoil(label, where, ref, folder))
    parts["blade"], a1 = read_blade(label, data, airfoils)
    parts["tower"], a2 = read_tower(label, data)
    assumptions += a1 + a2
    for name in _KINDS:
        parts[name], a = _kind_table(label, data, name)
        assumptions += a
    needs_grid = parts["generator"].kind == "induction"
    if needs_grid != ("grid" in data):
        raise fail(label, "grid", "an induction generator needs a [grid] table and no other generator kind has one; got "
                   f"generator kind '{parts['generator'].kind}' {'without' if needs_grid else 'with'} [grid]")
    parts["grid"], a = build_table(label, "grid", data["grid"], GridParams, 2) if needs_grid else (None, [])
    staged = parts["drivetrain"].kind == "staged"
    for name in ("shafts", "gearbox"):
        if name in data and not staged:
            raise fail(label, name, f"[{name}] belongs to a 'staged' drivetrain; this one is "
                       f"'{parts['drivetrain'].kind}': remove [{name}] or set drivetrain kind = \"staged\"")
    return parts, assumptions + a


def _kind_table(label: str, data: dict[str, Any], name: str) -> tuple[Any, list[str]]:
    """[drivetrain], [generator] or [pitch] of a schema-2 file by its ``kind``."""
    if name not in data or not isinstance(data[name], dict):
        raise fail(label, name, f"missing table [{name}] (with kind = one of {', '.join(_KINDS[name])})")
    table = dict(data[name])
    kind = table.pop("kind", None)
    if kind not in _KINDS[name]:
        raise fail(label, f"{name}.kind", f"expected one of {', '.join(repr(k) for k in _KINDS[name])}, got {kind!r}")
    cls = _KINDS[name][kind]
    if cls is StagedDrivetrainParams:
        if table:
            raise fail(label, f"drivetrain.{sorted(table)[0]}", "unknown key: a 'staged' drivetrain has only kind; its "
                       "values are in [shafts] and [gearbox]")
        parts, a = _tables(label, data, {"shafts": ShaftParams, "gearbox": GearboxParams}, 2)
        return StagedDrivetrainParams(**parts), a
    return build_table(label, name, table, cls, 2)


def _check_consistency(path: str, t: Turbine) -> None:
    if isinstance(t.drivetrain, StagedDrivetrainParams):
        g = t.drivetrain.gearbox
        if g.z_ring != g.z_sun + 2 * g.z_planet:
            raise fail(path, "gearbox.z_ring", f"ring teeth {g.z_ring} != sun + 2 planet = {g.z_sun} + 2*{g.z_planet} = "
                       f"{g.z_sun + 2 * g.z_planet}; a planetary stage needs z_ring = z_sun + 2 z_planet")
        if len(g.J_gears) != 4:
            raise fail(path, "gearbox.J_gears", f"expected 4 gears (two parallel stages), got {len(g.J_gears)}")
        if len(g.K_mesh) != 2:
            raise fail(path, "gearbox.K_mesh", f"expected 2 parallel stages, got {len(g.K_mesh)}")
    for where, value in (("drivetrain.efficiency", getattr(t.drivetrain, "efficiency", 1.0)),
                         ("generator.efficiency", getattr(t.generator, "efficiency", 1.0))):
        if value > 1.0:
            raise fail(path, where, f"expected a fraction in (0, 1], got {value}; a percentage divides by 100")
    if t.pitch.pitch_min >= t.pitch.pitch_max:
        raise fail(path, "pitch.pitch_min", "must be below pitch.pitch_max")
    if t.turbine.n_blades < 1:
        raise fail(path, "turbine.n_blades", f"expected at least one blade, got {t.turbine.n_blades}")
    _check_products(path, t)


#: The stiffnesses a material-form file derives as products (``with_material_stiffness``,
#: ``with_material_tower_stiffness``), with the fields they multiply.
_PRODUCTS = {"blade": {"EI_flap": "E * I_flap", "EI_edge": "E * I_edge", "GJ": "G * J"},
             "tower": {"EI_fa": "E * I", "EI_ss": "E * I"}}


def _check_products(path: str, t: Turbine) -> None:
    """Each finite factor can still give an infinite product (1e308 Pa times 2 m^4): refuse it,
    naming the section."""
    for part, products in _PRODUCTS.items():
        params = getattr(t, part)
        if getattr(params, "form", None) != "material":
            continue
        for name, formula in products.items():
            bad = np.flatnonzero(~np.isfinite(np.asarray(getattr(params, name), dtype=float)))
            if bad.size:
                raise fail(path, f"{part}.{formula.replace(' * ', ', ')}",
                           f"{part}.{name} = {formula} overflows at section {int(bad[0])}; expected material "
                           "values whose product is a finite stiffness (E of order 1e10 Pa, I of order 1 m^4)")


def _resolve_airfoil(path: str, where: str, value: str, folder: Path) -> str:
    """A shipped polar's name as it is, or a polar file (relative to ``folder``) as an absolute path."""
    if value in AIRFOILS:
        return value
    file = Path(value) if Path(value).is_absolute() else folder / value
    if not file.is_file():
        raise fail(path, where, f"'{value}' is neither a shipped polar ({', '.join(sorted(AIRFOILS))}) nor "
                   f"a polar file (no file {file}); expected a shipped polar's name, or the path, relative to the "
                   "turbine file, of a CSV (alpha_deg, cl, cd, cm) or AeroDyn airfoil file")
    return str(file.resolve())


def _folder_of(source_file: str) -> Path:
    """The folder that relative paths of a turbine file start from (a shipped file's: the data package)."""
    if source_file.startswith("<shipped"):
        return Path(str(resources.files("wecs_ocp.data")))
    return Path(source_file).parent


# ---- with_changes --------------------------------------------------------------------------

_MATERIAL = {"blade": ("E", "G", "I_flap", "I_edge", "J", "torsional_inertia", "damping"), "tower": ("E", "I", "damping")}
_DERIVED_BY_MATERIAL = {"blade": ("EI_flap", "EI_edge", "GJ", "rotary_flap", "rotary_edge"), "tower": ("EI_fa", "EI_ss")}


def _part(turbine: Turbine, name: str, label: str) -> Any:
    """The dataclass that ``with_changes`` edits for subsystem ``name``."""
    names = {"turbine", "environment", "geometry", "blade", "hub", "nacelle", "tower", "drivetrain", "shafts", "gearbox",
             "generator", "grid", "pitch", "controller"}
    if name not in names:
        raise ParameterError(f"{label}: unknown subsystem '{name}'.{suggest(name, names)}")
    try:
        part = getattr(turbine, name)
    except ParameterError as exc:
        raise ParameterError(f"{label}: {exc}") from None
    if part is None:
        raise ParameterError(f"{label}: the turbine has no [{name}] (its generator kind is '{turbine.generator.kind}')"
                             if name == "grid" else f"{label}: the turbine has no [{name}] table to change")
    if name == "drivetrain" and isinstance(part, StagedDrivetrainParams):
        raise ParameterError(f"{label}: a staged drivetrain changes through 'shafts' and 'gearbox', not 'drivetrain'")
    return part


def with_changes(turbine: Turbine, /, **sections: dict[str, Any]) -> Turbine:
    """A copy of ``turbine`` with some fields replaced, e.g. ``with_changes(t, tower={"E": 1e11})``.

    Values are in SI (radians), as the dataclasses hold them; they are checked as a turbine file's
    are (type, sign, finiteness, array lengths, the consistency of the gear teeth and the pitch
    range); a relative ``blade.airfoil`` path starts from the turbine file's folder. In the
    material form (schema 1) EI, GJ and the rotary inertias follow E, I, G, J and the torsional
    inertia; in the stiffness form (schema 2) they are changed themselves.

    Raises
    ------
    ParameterError
        An unknown subsystem or key, a key the part's form does not have, or a value a turbine
        file could not hold.
    """
    label = f"with_changes({turbine.source_file})"
    new: dict[str, Any] = {}
    for name, changes in sections.items():
        part = _part(turbine, name, label)
        specs = {f.name: f for f in fields(part) if f.metadata["kind"] != "derived"}
        for k in changes:
            if k not in specs:
                raise ParameterError(f"{label}: unknown key '{name}.{k}'.{suggest(k, set(specs))}")
            _check_form(label, name, part, k)
        conv = {k: checked_si(label, f"{name}.{k}", v, dict(specs[k].metadata)) for k, v in changes.items()}
        if name == "blade" and "airfoil" in conv:
            conv["airfoil"] = _resolve_airfoil(label, "blade.airfoil", conv["airfoil"], _folder_of(turbine.source_file))
        values = {f: getattr(part, f) for f in specs} | conv
        check_lengths(label, name, values, type(part))
        changed = replace(part, **conv)
        if name in _MATERIAL and part.form == "material":
            changed = with_material_stiffness(changed) if name == "blade" else with_material_tower_stiffness(changed)
        new[name] = changed
    for name in ("shafts", "gearbox"):
        if name in new:
            new["drivetrain"] = replace(new.get("drivetrain", turbine.drivetrain), **{name: new.pop(name)})
    out = replace(turbine, **new)
    _check_consistency(label, out)
    return out


def _check_form(label: str, name: str, part: Any, key: str) -> None:
    form = getattr(part, "form", None)
    if form == "material" and key in _DERIVED_BY_MATERIAL.get(name, ()):
        raise ParameterError(f"{label}: '{name}.{key}' of a material-form {name} (schema 1) follows from its material; "
                             f"change one of {', '.join(_MATERIAL[name])} instead")
    if form == "stiffness" and key in _MATERIAL.get(name, ()) and key != "torsional_inertia":
        raise ParameterError(f"{label}: a stiffness-form {name} (schema 2) has no '{name}.{key}'; change one of "
                             f"{', '.join(_DERIVED_BY_MATERIAL[name])} instead")
