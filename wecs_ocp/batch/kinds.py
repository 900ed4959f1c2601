"""The kinds of case a sweep can run, each a pure function of (turbine, settings, seed).

A kind is a :class:`KindSpec`: a name, a function ``fn(turbine, settings, seed) -> dict`` that
returns JSON-able numbers (SI units), and the schema of its settings (:class:`Setting`), which
the sweep file is validated against before anything runs. The function must not depend on
anything but its arguments (no clock, no global random state, no files): a case is then
identified by the hash of its inputs, and running it twice gives the same result.

Built in: ``trim`` (a steady operating point: the scheduled pitch of
:func:`~wecs_ocp.linear.trim.operating_point` unless ``pitch_deg`` is set) and ``simulate`` (a
short run from that trim at the mean wind, constant wind or seeded IEC turbulence, under the
baseline PI or with the pitch held, as :func:`wecs_ocp.scenarios.run`); ``closed_loop`` (one run of the
NMPC study, :mod:`wecs_ocp.batch.closed_loop_kind`). Other modules add their own kinds with
:func:`register_kind` (the function must live in an importable module so that dask workers find
it by name).
"""
from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..cache import Cache
from ..errors import ParameterError
from ..parameters import Turbine

KindFunction = Callable[[Turbine, Mapping[str, Any], int], dict[str, Any]]
_TYPES = {"float": (int, float), "int": (int,), "str": (str,), "bool": (bool,)}


@dataclass(frozen=True)
class Setting:
    """One setting of a kind: its type ("float", "int", "str", "bool"), default (None and
    ``required`` False: unset), inclusive bounds, allowed values and a help text with the unit."""

    type: str
    default: Any = None
    required: bool = False
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] | None = None
    help: str = ""

    def check(self, where: str, value: Any) -> Any:
        """``value`` converted to the setting's type, or a ParameterError naming ``where``."""
        if value is None:
            if self.required:
                raise ParameterError(f"{where}: missing; expected a {self.type} ({self.help})")
            return None
        ok = _TYPES[self.type]
        if isinstance(value, bool) and self.type != "bool" or not isinstance(value, ok):
            raise ParameterError(f"{where}: expected a {self.type} ({self.help}), got {value!r}")
        if self.type == "float":
            value = float(value)
            if not math.isfinite(value):
                raise ParameterError(f"{where}: expected a finite number, got {value!r}")
        if self.minimum is not None and value < self.minimum:
            raise ParameterError(f"{where}: expected >= {self.minimum:g}, got {value!r}")
        if self.maximum is not None and value > self.maximum:
            raise ParameterError(f"{where}: expected <= {self.maximum:g}, got {value!r}")
        if self.choices is not None and value not in self.choices:
            raise ParameterError(f"{where}: expected one of {', '.join(self.choices)}, got {value!r}")
        return value


@dataclass(frozen=True)
class KindSpec:
    """A kind of case: its name, pure function and settings schema."""

    name: str
    function: KindFunction
    settings: Mapping[str, Setting] = field(default_factory=dict)
    description: str = ""

    def validate(self, settings: Mapping[str, Any], where: str) -> dict[str, Any]:
        """The settings with defaults filled in, checked against the schema (keys sorted)."""
        for key in settings:
            if key not in self.settings and not key.startswith("scale."):
                close = difflib.get_close_matches(key, list(self.settings), n=1)
                hint = f" Did you mean '{close[0]}'?" if close else f" Valid: {', '.join(sorted(self.settings))}."
                raise ParameterError(f"{where}.{key}: unknown setting of kind '{self.name}'.{hint}")
        out = {k: s.check(f"{where}.{k}", settings.get(k, s.default)) for k, s in self.settings.items()}
        out.update({k: v for k, v in settings.items() if k.startswith("scale.")})
        return dict(sorted(out.items()))


KINDS: dict[str, KindSpec] = {}


def register_kind(spec: KindSpec) -> None:
    """Add a kind of case (replacing one of the same name)."""
    KINDS[spec.name] = spec


def get_kind(name: str, where: str = "kind") -> KindSpec:
    """The registered kind ``name`` or a ParameterError listing the kinds."""
    if name not in KINDS:
        close = difflib.get_close_matches(name, list(KINDS), n=1)
        hint = f" Did you mean '{close[0]}'?" if close else ""
        raise ParameterError(f"{where}: unknown kind of case '{name}'; expected one of {', '.join(sorted(KINDS))}.{hint}")
    return KINDS[name]


# ---- model cache (per process) ---------------------------------------------------------------
_MODELS: Cache[Any] = Cache(16)


def _model(turbine: Turbine, settings: Mapping[str, Any]) -> Any:
    """The assembled model for these settings, built once per process and turbine definition."""
    from ..linear.surface import preset_model

    key = (turbine, settings["preset"], settings["sections"], settings["shear_exponent"])
    return _MODELS.get(key, lambda: preset_model(turbine, settings["preset"], sections=settings["sections"],
                                                shear_exponent=settings["shear_exponent"]))


def _model_settings(default_preset: str) -> dict[str, Setting]:
    return {
        "preset": Setting("str", default_preset, choices=("paper", "dq", "reduced"), help="model preset"),
        "sections": Setting("int", None, minimum=1, help="beam sections of blades and tower (unset: the turbine file's)"),
        "shear_exponent": Setting("float", 0.0, minimum=0.0, maximum=0.99, help="power-law wind shear exponent (-)"),
        "wind": Setting("float", required=True, minimum=0.1, maximum=70.0, help="hub-height (mean) wind speed, m/s"),
        "pitch_deg": Setting("float", None, minimum=-10.0, maximum=90.0,
                             help="fixed collective pitch, deg (unset: the scheduled pitch, rated power above rated)"),
    }


def _units(model: Any) -> dict[str, str]:
    dae = model.dae
    return {role: dae.outputs[dae.index("y", name)].unit for role, name in model.signals.items()}


def trim_case(turbine: Turbine, settings: Mapping[str, Any], seed: int) -> dict[str, Any]:
    """A steady operating point: the scheduled one
    (:func:`wecs_ocp.linear.trim.operating_point`) or at ``pitch_deg``
    (:func:`~wecs_ocp.linear.trim.steady_state`); ``seed`` is unused.

    Returns ``wind_m_s``, ``pitch_deg``, ``residual_norm``, ``n_states`` and ``signals``: the
    value of every named signal of the model (``model.signals`` roles, SI units in ``units``).
    """
    from ..linear.trim import operating_point, steady_state

    model = _model(turbine, settings)
    op = operating_point(model, settings["wind"]) if settings["pitch_deg"] is None else \
        steady_state(model, settings["wind"], math.radians(settings["pitch_deg"]))
    return {"wind_m_s": settings["wind"], "pitch_deg": math.degrees(op.pitch), "residual_norm": op.residual_norm,
            "n_states": model.dae.n_x, "signals": {role: op.value(name) for role, name in model.signals.items()},
            "units": _units(model)}


SIMULATE_SIGNALS = ("rotor_speed", "generator_speed", "electrical_power", "lss_torque", "hss_torque", "tower_top_fa",
                    "tower_base_moment", "pitch1", "slip")


def simulate_case(turbine: Turbine, settings: Mapping[str, Any], seed: int) -> dict[str, Any]:
    """A run of ``t_end`` s from the trim at the mean wind, under constant wind or seeded IEC
    turbulence, with the ``controller`` of :func:`wecs_ocp.scenarios.run` (``none`` with a fixed
    ``pitch_deg``).

    Returns ``t_end_s``, ``n_states``, ``pitch_deg`` (the trim's), ``energy_balance_rel_error``,
    ``wind`` and ``signals``: per signal role its ``mean``, ``std``, ``min``, ``max`` (SI units in ``units``).
    """
    from ..scenarios import run
    from ..simulate import SimulationOptions, energy_balance_error
    from ..wind import constant, turbulence

    model = _model(turbine, settings)
    pitch = None if settings["pitch_deg"] is None else math.radians(settings["pitch_deg"])
    if pitch is not None and settings["controller"] != "none":
        raise ParameterError(f"pitch_deg = {settings['pitch_deg']:g} is a run without a controller; set "
                             "controller = 'none' or leave pitch_deg unset")
    if settings["wind_model"] == "turbulence":
        wind = turbulence(settings["wind"], settings["t_end"] + settings["dt"], seed=seed,
                          hub_height=turbine.turbine.hub_height, category=settings["category"],
                          ti=settings["ti"], dt=min(settings["dt"], 0.05))
    else:
        wind = constant(settings["wind"], settings["t_end"])
    r = run(turbine, wind, model=model, t_end=settings["t_end"], dt=settings["dt"], pitch=pitch,
            controller=settings["controller"], options=SimulationOptions(rtol=settings["rtol"], atol=settings["rtol"]))
    result = r.series
    roles = [role for role in SIMULATE_SIGNALS if role in model.signals]

    def stats(v: np.ndarray) -> dict[str, float]:
        return {"mean": float(np.mean(v)), "std": float(np.std(v)), "min": float(np.min(v)), "max": float(np.max(v))}

    units = _units(model)
    return {"t_end_s": settings["t_end"], "n_states": model.dae.n_x, "controller": settings["controller"],
            "pitch_deg": math.degrees(float(result[model.signals["pitch1"]][0])),
            "energy_balance_rel_error": energy_balance_error(result),
            "wind": stats(result["input.wind"]), "signals": {role: stats(result[model.signals[role]]) for role in roles},
            "units": {role: units[role] for role in roles}}


register_kind(KindSpec("trim", trim_case, _model_settings("dq"), "steady operating point at a wind speed and pitch"))
register_kind(KindSpec("simulate", simulate_case, {
    **_model_settings("reduced"),
    # pitch held by default: a case stays seconds long (the baseline builds its control model and notch first,
    # tens of seconds per worker) and any output step dt is allowed (the baseline's must divide 0.05 s)
    "controller": Setting("str", "none", choices=("baseline", "none"),
                          help="none (the trim's scheduled pitch held) or baseline (gain-scheduled PI on electrical power)"),
    "wind_model": Setting("str", "constant", choices=("constant", "turbulence"),
                          help="constant wind, or IEC normal turbulence (Kaimal) seeded by the case's seed"),
    "ti": Setting("float", None, minimum=0.0, maximum=0.99, help="turbulence intensity (-); unset: IEC category's"),
    "category": Setting("str", "A", choices=("A+", "A", "B", "C"), help="IEC turbulence category"),
    "t_end": Setting("float", 10.0, minimum=0.01, maximum=3600.0, help="simulated time, s"),
    "dt": Setting("float", 0.05, minimum=1e-4, maximum=1.0, help="output step, s"),
    "rtol": Setting("float", 1e-6, minimum=1e-12, maximum=1e-2, help="IDAS relative and absolute tolerance"),
}, "a short simulation from the trim at the mean wind"))
