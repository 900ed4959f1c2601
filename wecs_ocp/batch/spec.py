"""The sweep description file (TOML) and the cases it expands to.

Schema (``docs/batch.md`` has the full text)::

    schema = 1                        # required
    name = "tower study"              # optional (default: the file name)
    turbine = "my_turbine.toml"       # optional, relative to this file, or a shipped name (default: the paper's)
    results_dir = "tower_study.out"   # optional, relative to this file (default: "<file stem>.results")
    retries = 2                       # optional: extra attempts when a worker dies or a case raises a bug

    [[study]]                         # one or more
    kind = "trim"                     # a registered kind: trim, simulate, ...
    name = "stiff tower"              # optional label
    seeds = [1, 2, 3]                 # optional list of whole numbers >= 0 (default [0])
    [study.settings]                  # fixed settings of the kind
    preset = "dq"
    scale.tower.E = 1.1               # optional factors on turbine-file values (section.field)
    [study.grid]                      # settings varied over the Cartesian product
    wind = "4:20:2"                   # "A:B:STEP" (B included when on the grid) or a list
    pitch_deg = [0.0, 2.0]

Each study expands to grid x seeds cases; a case is identified by the hash of its kind, its
settings (defaults filled in), its seed and the SHA-256 of the turbine file's text with the files it
references (its polar tables: :func:`referenced_files`), which travel with the sweep to the workers.
"""
from __future__ import annotations

import difflib
import itertools
import math
import tomllib
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..parameters import DEFAULT_TURBINE, Turbine, load_turbine, shipped_turbines, with_changes
from .kinds import get_kind
from .store import bundle_sha256, cached_bundle, cached_text, canonical_json, sha256_text

_TOP = ("schema", "name", "turbine", "results_dir", "retries", "study")
_STUDY = ("kind", "name", "seeds", "settings", "grid")
MAX_CASES = 1_000_000


@dataclass(frozen=True)
class Case:
    """One case: kind, settings (validated, defaults filled, sorted), seed, turbine hash and study label."""

    kind: str
    settings: dict[str, Any]
    seed: int
    turbine_sha256: str
    study: str = ""

    @property
    def inputs(self) -> dict[str, Any]:
        """What the case's result depends on (hashed into :attr:`case_id`)."""
        return {"kind": self.kind, "settings": self.settings, "seed": self.seed, "turbine_sha256": self.turbine_sha256}

    @property
    def case_id(self) -> str:
        """A 20-hex-digit identity: SHA-256 of the canonical JSON of :attr:`inputs`."""
        return sha256_text(canonical_json(self.inputs))[:20]

    @property
    def result_name(self) -> str:
        """The result file's path relative to the results folder."""
        return f"cases/{self.kind}/{self.case_id}.json"


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep: name, source file, turbine text and label, results folder, retries and cases."""

    name: str
    source: str
    turbine_text: str
    turbine_label: str
    results_dir: Path
    retries: int
    cases: tuple[Case, ...]
    turbine_files: tuple[tuple[str, str], ...] = ()

    @property
    def turbine_sha256(self) -> str:
        return bundle_sha256(self.turbine_text, self.turbine_files)


def _fail(where: str, msg: str) -> ParameterError:
    return ParameterError(f"{where}: {msg}")


def _unknown(where: str, key: str, valid: tuple[str, ...]) -> ParameterError:
    close = difflib.get_close_matches(key, valid, n=1)
    hint = f" Did you mean '{close[0]}'?" if close else f" Valid keys: {', '.join(valid)}."
    return _fail(f"{where}.{key}", f"unknown key.{hint}")


def _flatten(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in table.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def grid_values(where: str, value: Any) -> list[Any]:
    """The values of one grid axis: a non-empty list of scalars, or a range string 'A:B:STEP'."""
    if isinstance(value, str):
        parts = value.split(":")
        try:
            nums = [float(p) for p in parts]
        except ValueError:
            raise _fail(where, f"'{value}' is not a range A:B:STEP; give a list for other values") from None
        if len(nums) != 3 or not all(math.isfinite(v) for v in nums):
            raise _fail(where, f"expected a range 'A:B:STEP' of finite numbers, got '{value}'")
        a, b, step = nums
        if step <= 0:
            raise _fail(where, f"the step of '{value}' must be positive")
        if b < a:
            raise _fail(where, f"the range '{value}' is reversed (B < A)")
        n = int(math.floor((b - a) / step + 1e-9)) + 1
        if n > MAX_CASES:
            raise _fail(where, f"the range '{value}' has {n} values; at most {MAX_CASES}")
        return [float(v) for v in a + step * np.arange(n)]
    if not isinstance(value, list) or not value:
        raise _fail(where, f"expected a non-empty list or a range 'A:B:STEP', got {value!r}")
    for v in value:
        if isinstance(v, list | dict):
            raise _fail(where, f"expected a list of numbers or strings, got an element {v!r}")
    return list(value)


def _check_scales(where: str, settings: dict[str, Any], turbine: Turbine) -> None:
    for key, factor in settings.items():
        if not key.startswith("scale."):
            continue
        parts = key.split(".")
        if len(parts) != 3:
            raise _fail(f"{where}.{key}", "expected scale.<section>.<field>, e.g. scale.tower.E")
        _, section, name = parts
        part = getattr(turbine, section, None)
        if part is None or section in ("name", "description", "source_file", "assumptions"):
            raise _fail(f"{where}.{key}", f"no turbine-file section '{section}'")
        valid = tuple(f.name for f in fields(part))
        if name not in valid:
            raise _unknown(f"{where}.scale.{section}", name, valid)
        value = getattr(part, name)
        if not isinstance(value, float | np.ndarray) or isinstance(value, np.ndarray) and value.dtype.kind != "f":
            raise _fail(f"{where}.{key}", f"only real-valued fields can be scaled; {section}.{name} is {value!r}")
        if isinstance(factor, bool) or not isinstance(factor, int | float) or not (math.isfinite(factor) and factor > 0):
            raise _fail(f"{where}.{key}", f"expected a positive finite factor, got {factor!r}")


def scaled_turbine(turbine: Turbine, settings: dict[str, Any]) -> Turbine:
    """``turbine`` with the ``scale.<section>.<field>`` factors of ``settings`` applied."""
    changes: dict[str, dict[str, Any]] = {}
    for key, factor in sorted(settings.items()):
        if key.startswith("scale."):
            _, section, name = key.split(".")
            changes.setdefault(section, {})[name] = getattr(getattr(turbine, section), name) * float(factor)
    return with_changes(turbine, **changes) if changes else turbine


def load_sweep(path: str | Path, results_dir: str | Path | None = None,
               default_turbine: str | Path | None = None) -> Sweep:
    """Read and validate a sweep file and expand its cases. ``default_turbine``: the turbine file of a sweep
    file that names none (relative to the working folder; default the shipped turbine).

    Raises
    ------
    ParameterError
        A missing, unknown or ill-typed key (the message names it), an unknown kind or setting,
        an unreadable file or turbine file.
    """
    p = Path(path)
    label = str(p)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise _fail(label, f"cannot read the sweep file ({exc}); expected a TOML file") from None
    except tomllib.TOMLDecodeError as exc:
        raise _fail(label, f"not valid TOML ({exc})") from None
    for key in data:
        if key not in _TOP:
            raise _unknown(label, key, _TOP)
    if data.get("schema") != 1:
        raise _fail(f"{label}: schema", f"expected schema = 1, got {data.get('schema')!r}")
    name = data.get("name", p.stem)
    if not isinstance(name, str):
        raise _fail(f"{label}: name", f"expected a string, got {name!r}")
    retries = data.get("retries", 2)
    if isinstance(retries, bool) or not isinstance(retries, int) or not 0 <= retries <= 100:
        raise _fail(f"{label}: retries", f"expected a whole number 0..100, got {retries!r}")
    turbine_file = data.get("turbine", None if default_turbine is None else str(Path(default_turbine).absolute()))
    if turbine_file is None:
        text = resources.files("wecs_ocp.data").joinpath(DEFAULT_TURBINE).read_text(encoding="utf-8")
        turbine = load_turbine()
        turbine_label = turbine.source_file
        files = ()
    else:
        if not isinstance(turbine_file, str):
            raise _fail(f"{label}: turbine", f"expected a file name, got {turbine_file!r}")
        tpath = (p.parent / turbine_file) if not Path(turbine_file).is_absolute() else Path(turbine_file)
        if not tpath.exists() and turbine_file in shipped_turbines():   # a shipped turbine's name
            tpath = Path(str(resources.files("wecs_ocp.data").joinpath(shipped_turbines()[turbine_file])))
        try:
            text = tpath.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise _fail(f"{label}: turbine", f"cannot read '{tpath}' ({exc})") from None
        turbine = load_turbine(tpath)
        turbine_label = str(tpath)
        files = referenced_files(turbine, tpath.parent)
    if results_dir is None:
        rd = data.get("results_dir", f"{p.stem}.results")
        if not isinstance(rd, str) or not rd:
            raise _fail(f"{label}: results_dir", f"expected a folder name, got {rd!r}")
        results = Path(rd) if Path(rd).is_absolute() else p.parent / rd
    else:
        results = Path(results_dir)
    studies = data.get("study")
    if not isinstance(studies, list) or not studies or not all(isinstance(s, dict) for s in studies):
        raise _fail(f"{label}: study", "expected one or more [[study]] tables")
    sha = bundle_sha256(text, files)
    cases: list[Case] = []
    seen: set[str] = set()
    for k, study in enumerate(studies, start=1):
        cases += _expand(f"{label}: study[{k}]", study, turbine, sha, seen)
    return Sweep(name=name, source=label, turbine_text=text, turbine_label=turbine_label, results_dir=results,
                 retries=retries, cases=tuple(cases), turbine_files=files)


def referenced_files(turbine: Turbine, folder: Path) -> tuple[tuple[str, str], ...]:
    """The polar files a turbine file references inside its ``folder`` (the blade's ``airfoil`` and
    the schema-2 ``[airfoils]`` tables), as (path relative to the folder, text), sorted. A file
    outside the folder keeps its absolute path in the turbine file and is read from there.

    Raises
    ------
    ParameterError
        A referenced file that cannot be read as text.
    """
    b = turbine.blade
    paths = {b.airfoil, *(p for section in b.section_airfoils for p, _ in section)}
    root = folder.resolve()
    out = []
    for p in sorted(paths):
        path = Path(p)
        if not path.is_absolute() or root not in path.resolve().parents:
            continue   # a shipped polar's name, or a file outside the folder
        try:
            out.append((path.resolve().relative_to(root).as_posix(), path.read_text(encoding="utf-8")))
        except (OSError, UnicodeDecodeError) as exc:
            raise ParameterError(f"{turbine.source_file}: cannot read the polar file {path} ({exc})") from None
    return tuple(out)


def _expand(where: str, study: dict[str, Any], turbine: Turbine, sha: str, seen: set[str]) -> list[Case]:
    for key in study:
        if key not in _STUDY:
            raise _unknown(where, key, _STUDY)
    if "kind" not in study:
        raise _fail(f"{where}.kind", "missing; expected the kind of case, e.g. kind = \"trim\"")
    if not isinstance(study["kind"], str):
        raise _fail(f"{where}.kind", f"expected a string, got {study['kind']!r}")
    kind = get_kind(study["kind"], f"{where}.kind")
    label = study.get("name", f"study {where.rsplit('[', 1)[-1].rstrip(']')}")
    if not isinstance(label, str):
        raise _fail(f"{where}.name", f"expected a string, got {label!r}")
    seeds = study.get("seeds", [0])
    if (not isinstance(seeds, list) or not seeds
            or not all(isinstance(s, int) and not isinstance(s, bool) and 0 <= s < 2**32 for s in seeds)):
        raise _fail(f"{where}.seeds", f"expected a non-empty list of whole numbers 0..2^32-1, got {seeds!r}")
    if len(set(seeds)) != len(seeds):
        raise _fail(f"{where}.seeds", f"repeated seeds in {seeds}")
    fixed, grid = study.get("settings", {}), study.get("grid", {})
    for key, table in (("settings", fixed), ("grid", grid)):
        if not isinstance(table, dict):
            raise _fail(f"{where}.{key}", f"expected a table [{key}], got {table!r}")
    fixed, grid = _flatten(fixed), _flatten(grid)
    both = sorted(set(fixed) & set(grid))
    if both:
        raise _fail(f"{where}.grid.{both[0]}", "is also in settings; give it in one of the two")
    axes = {k: grid_values(f"{where}.grid.{k}", v) for k, v in grid.items()}
    n = len(seeds) * math.prod(len(v) for v in axes.values())
    if n > MAX_CASES:
        raise _fail(f"{where}.grid", f"expands to {n} cases; at most {MAX_CASES}")
    out = []
    for combo in itertools.product(*axes.values()):
        settings = {**fixed, **dict(zip(axes, combo, strict=True))}
        checked = kind.validate(settings, f"{where}.settings")
        _check_scales(f"{where}.settings", checked, turbine)
        for seed in seeds:
            case = Case(kind.name, checked, int(seed), sha, label)
            if case.case_id in seen:
                raise _fail(where, f"case {case.case_id} ({canonical_json(case.settings)}, seed {seed}) is listed twice")
            seen.add(case.case_id)
            out.append(case)
    return out


def turbine_from_text(text: str, files: tuple[tuple[str, str], ...] = ()) -> Turbine:
    """Load a turbine from its file text and the files it references (:func:`referenced_files`),
    through a content-addressed copy in the private cache."""
    return load_turbine(cached_bundle(text, files) if files else cached_text(text, ".toml"))
