"""The entries of a turbine file: ``{ value, unit, source }`` read, checked and converted to SI.

Every message names the file, the key (``[table.key]``), what came and what was expected.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import field, fields
from typing import Any

import numpy as np

from ..errors import ParameterError

# Accepted spellings of each expected unit, with the factor to SI.
UNIT_ALIASES: dict[str, dict[str, float]] = {
    "rad": {"rad": 1.0, "deg": math.pi / 180.0},
    "rad/s": {"rad/s": 1.0, "deg/s": math.pi / 180.0, "rpm": math.pi / 30.0},
    "W": {"W": 1.0, "kW": 1e3, "MW": 1e6},
    "m": {"m": 1.0, "mm": 1e-3},
    "kg": {"kg": 1.0, "t": 1e3},
    "-": {"-": 1.0, "%": 1e-2},
}
ENTRY_KEYS = {"value", "unit", "source", "assumed", "why"}


def spec(unit: str, check: str = "positive", kind: str = "float", length: str | None = None, *,
         file: tuple[int, ...] = (1, 2), optional: tuple[int, ...] = (), default: Any = None) -> Any:
    """Field metadata: expected unit (SI), the sign check and the kind of value.

    check: "positive" (> 0), "nonneg" (>= 0), "any" (finite). kind: "float", "int", "array",
    "intarray", "str", "bool" (the last two plain TOML values, no entry table; "derived": set by
    the loader, never a key). length: the name of a group of
    arrays that must share one length. file: the schemas in which the field is a key of its
    table; optional: the schemas in which that key may be left out (the field keeps ``default``).
    """
    meta = {"unit": unit, "check": check, "kind": kind, "length": length, "file": file, "optional": optional}
    if default is None and not optional:
        return field(metadata=meta)
    if isinstance(default, np.ndarray):
        return field(default_factory=lambda: frozen_array(default), metadata=meta)
    return field(default=default, metadata=meta)


def frozen_array(values: Any) -> np.ndarray:
    """A read-only float array."""
    a = np.array(values, dtype=float)
    a.setflags(write=False)
    return a


def suggest(key: str, valid: set[str] | list[str]) -> str:
    """' Did you mean ...?' for the closest valid key, else the list of valid keys."""
    close = difflib.get_close_matches(key, sorted(valid), n=1, cutoff=0.5)
    return f" Did you mean '{close[0]}'?" if close else f" Valid keys: {', '.join(sorted(valid))}."


def fail(path: str, where: str, msg: str) -> ParameterError:
    """The error of key ``where`` of file ``path``."""
    return ParameterError(f"{path}: [{where}] {msg}")


def check_numbers(path: str, where: str, items: list[Any], kind: str, check: str, unit: str) -> None:
    """Every item a number of the right kind (whole for "int"/"intarray"), finite, and of the right sign."""
    for v in items:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise fail(path, where, f"expected a number, got {v!r} ({type(v).__name__})")
        if kind in ("int", "intarray") and (not isinstance(v, int)):
            raise fail(path, where, f"expected a whole number, got {v!r}")
        if not math.isfinite(v):
            raise fail(path, where, f"expected a finite number, got {v!r}")
        if check == "positive" and v <= 0:
            raise fail(path, where, f"expected a positive value, got {v!r} {unit}")
        if check == "nonneg" and v < 0:
            raise fail(path, where, f"expected a value >= 0, got {v!r} {unit}")


def read_value(path: str, where: str, raw: Any, meta: dict[str, Any]) -> tuple[Any, bool, str]:
    """Validate one entry and return (SI value, assumed, why)."""
    kind, unit, check = meta["kind"], meta["unit"], meta["check"]
    if kind == "str":
        if not isinstance(raw, str) or not raw:
            raise fail(path, where, f"expected a non-empty string, got {raw!r}")
        return raw, False, ""
    if kind == "bool":
        if not isinstance(raw, bool):
            raise fail(path, where, f"expected true or false, got {raw!r}")
        return raw, False, ""
    if not isinstance(raw, dict) or "value" not in raw:
        raise fail(path, where, f"expected a table {{ value = ..., unit = \"{unit}\", source = \"...\" }}, got {raw!r}")
    unknown = set(raw) - ENTRY_KEYS
    if unknown:
        k = sorted(unknown)[0]
        raise fail(path, where, f"unknown field '{k}' in the entry.{suggest(k, ENTRY_KEYS)}")
    if "unit" not in raw:
        raise fail(path, where, f"missing 'unit' (expected \"{unit}\")")
    if "source" not in raw or not isinstance(raw["source"], str):
        raise fail(path, where, "missing 'source' (a string saying where the value comes from)")
    got_unit = raw["unit"]
    aliases = UNIT_ALIASES.get(unit, {unit: 1.0})
    if got_unit not in aliases:
        raise fail(path, where, f"unit '{got_unit}' is not accepted; expected one of {sorted(aliases)}")
    assumed = raw.get("assumed", False)
    if not isinstance(assumed, bool):
        raise fail(path, where, f"'assumed' must be true or false, got {assumed!r}")
    why = raw.get("why", "")
    if assumed and not why:
        raise fail(path, where, "an assumed value needs a 'why'")
    value = raw["value"]
    if kind in ("array", "intarray"):
        if not isinstance(value, list) or not value:
            raise fail(path, where, f"expected a non-empty list of numbers (one per section), got {value!r}")
        items = value
    else:
        if isinstance(value, list):
            raise fail(path, where, f"expected a single number, got a list {value!r}")
        items = [value]
    check_numbers(path, where, items, kind, check, got_unit)
    return _converted(items, kind, aliases[got_unit]), assumed, why


def _converted(items: list[Any], kind: str, factor: float) -> Any:
    if kind == "array":
        return frozen_array([float(v) * factor for v in items])
    if kind == "intarray":
        a = np.array(items, dtype=int)
        a.setflags(write=False)
        return a
    if kind == "int":
        return int(items[0])
    return float(items[0]) * factor


def file_fields(cls: type, schema: int) -> dict[str, dict[str, Any]]:
    """The metadata of the fields of ``cls`` that are keys of its table in a file of ``schema``."""
    return {f.name: dict(f.metadata) for f in fields(cls) if f.metadata["kind"] != "derived" and schema in f.metadata["file"]}


def key_meta(unit: str, check: str = "positive", kind: str = "float", optional: bool = False) -> dict[str, Any]:
    """The metadata of a file key that is no dataclass field (a station array, a count)."""
    return {"unit": unit, "check": check, "kind": kind, "length": None, "file": (2,), "optional": (2,) if optional else ()}


def build_table(path: str, name: str, table: Any, cls: type, schema: int) -> tuple[Any, list[str]]:
    """The dataclass ``cls`` from the file table ``[name]``, and the assumptions it states."""
    if not isinstance(table, dict):
        raise fail(path, name, f"expected a table [{name}], got {table!r}")
    values, assumptions = read_entries(path, name, table, file_fields(cls, schema), schema)
    check_lengths(path, name, values, cls)
    try:
        return cls(**values), assumptions
    except ParameterError as exc:   # the dataclass's own check (a value out of its set): name the file
        raise ParameterError(f"{path}: {exc}") from None


def read_entries(path: str, name: str, table: dict[str, Any], specs: dict[str, dict[str, Any]], schema: int,
                 ignore: tuple[str, ...] = ()) -> tuple[dict[str, Any], list[str]]:
    """The SI values of the keys ``specs`` (their metadata) of table ``[name]``; keys in ``ignore`` are read elsewhere."""
    for key in table:
        if key not in specs and key not in ignore:
            raise fail(path, f"{name}.{key}", f"unknown key.{suggest(key, set(specs) | set(ignore))}")
    values: dict[str, Any] = {}
    assumptions: list[str] = []
    for key, meta in specs.items():
        where = f"{name}.{key}"
        if key not in table:
            if schema in meta["optional"]:
                continue
            raise fail(path, where, f"missing key (expected unit \"{meta['unit']}\")")
        value, assumed, why = read_value(path, where, table[key], meta)
        if assumed:
            assumptions.append(f"{where}: {why}")
        values[key] = value
    return values, assumptions


def check_lengths(path: str, name: str, values: dict[str, Any], cls: type) -> None:
    """The arrays of one length group (the sections of a beam, the gear stages) have one length.

    An empty array is a quantity the file's schema does not give; it belongs to no group.
    """
    lengths: dict[str, tuple[str, int]] = {}
    for f in fields(cls):
        group = f.metadata["length"]
        if group is None or f.name not in values:
            continue
        n = len(values[f.name])
        if n == 0:
            continue
        if group in lengths and lengths[group][1] != n:
            other, m = lengths[group]
            raise fail(path, f"{name}.{f.name}", f"has {n} entries but {name}.{other} has {m}; section arrays must "
                       "have equal length")
        lengths.setdefault(group, (f.name, n))


def checked_si(path: str, where: str, value: Any, meta: dict[str, Any]) -> Any:
    """One SI value given in code (``with_changes``), checked as :func:`read_value` checks a file's entry."""
    kind = meta["kind"]
    if kind == "str":
        if not isinstance(value, str) or not value:
            raise fail(path, where, f"expected a non-empty string, got {value!r}")
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise fail(path, where, f"expected True or False, got {value!r}")
        return value
    if isinstance(value, np.ndarray | np.generic):
        value = value.tolist()
    if kind in ("array", "intarray"):
        if not isinstance(value, list | tuple) or not value:
            raise fail(path, where, f"expected a non-empty list of numbers (one per section), got {value!r}")
        items = list(value)
    else:
        if isinstance(value, list | tuple):
            raise fail(path, where, f"expected a single number, got a list {value!r}")
        items = [value]
    check_numbers(path, where, items, kind, meta["check"], meta["unit"])
    return _converted(items, kind, 1.0)
