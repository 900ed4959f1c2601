"""The ``closed_loop`` kind: one run of the NMPC study (``studies/mpc_closed_loop.py``).

A case is one controller against the plant over ``t_end`` s of IEC normal turbulence at
``mean_wind`` (Kaimal, turbulence intensity ``ti``, the case's seed): the rotor-effective wind of
a hub-point series, or with ``full_field`` a PyConTurb box (11 x 11 points over the rotor, IEC
coherence, shear 0.2) that the plant's sections sample as they turn. The controllers
(:data:`CONTROLLERS`) are the MPC solved by IPOPT with the EKF and persistence of its wind
estimate (``mpc``), the real-time iteration with the same estimate on the graded grid of
:func:`~wecs_ocp.mpc.nmpc.graded_stages` (``mpc-rti``, as ``wecs-ocp mpc --solver rti`` runs it), the MPC with a
perfect preview of the rotor-effective wind (``mpc-preview``), the gain-scheduled PI (``pi``, the
fixed-speed turbine's) and the turbine's baseline (``baseline``: the PI, or the ROSCO-like law of a
variable-speed turbine), as :func:`wecs_ocp.mpc.closed_loop.run_closed_loop` runs them; the
run's ``law`` names the one that ran. ``sections`` sets the full plant's blade sections. Each
worker builds the control model and each NMPC once per turbine and settings.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..cache import Cache
from ..model.turbine import BEM_FORMS
from ..parameters import Turbine
from .kinds import KindSpec, Setting, register_kind

#: the study's controllers: (controller of run_closed_loop, the MPC's wind preview, its NLP solver)
CONTROLLERS = {"mpc": ("mpc", "persistence", "ipopt"), "mpc-rti": ("mpc", "persistence", "rti"),
               "mpc-preview": ("mpc", "perfect", "ipopt"), "pi": ("pi", "persistence", "ipopt"),
               "baseline": ("baseline", "persistence", "ipopt")}
#: the plant's gravity setting: the turbine file's, on or off
GRAVITY = {"file": None, "on": True, "off": False}
_BUILT: Cache[Any] = Cache(8)


def closed_loop_wind(turbine: Turbine, mean: float, seed: int, duration: float, dt: float, ti: float,
                     full_field: bool) -> Any:
    """The run's wind (module docstring): a :class:`~wecs_ocp.wind_field.WindBox` or the
    rotor-effective :class:`~wecs_ocp.wind.WindSeries`, ``duration`` s at steps ``dt`` (s)."""
    from ..wind import rotor_effective, turbulence
    from ..wind_field import box_from_pyconturb

    H, R = turbine.turbine.hub_height, turbine.rotor_radius
    if full_field:
        return box_from_pyconturb(mean, ti, H, R, duration, dt, seed)
    return rotor_effective(turbulence(mean, duration, seed=seed, hub_height=H, ti=ti, dt=dt), R)


def closed_loop_case(turbine: Turbine, settings: Mapping[str, Any], seed: int) -> dict[str, Any]:
    """One closed-loop run (module docstring).

    Returns the metrics of :func:`~wecs_ocp.mpc.closed_loop.metrics` (their ``--json`` keys), the
    run's ``controller``, ``preview``, ``solver`` and ``plant``, the plant options as run and, with
    ``series``, the time series (column -> list, :data:`~wecs_ocp.mpc.closed_loop.COLUMNS`, SI).
    """
    from ..mpc.closed_loop import ClosedLoopSettings, PlantOptions, metrics, run_closed_loop
    from ..mpc.model import control_model
    from ..mpc.nmpc import NmpcController, NmpcSettings, graded_stages

    controller, preview, solver = CONTROLLERS[settings["controller"]]
    options = PlantOptions(dynamic_inflow=settings["dynamic_inflow"], dynamic_stall=settings["dynamic_stall"],
                           gravity=GRAVITY[settings["gravity"]], aero=settings["plant_aero"])
    degree = {} if settings["collocation_degree"] is None else {"collocation_degree": settings["collocation_degree"]}
    stages = graded_stages(settings["horizon_steps"]) if solver == "rti" else None   # the CLI's default grid
    nmpc_settings = NmpcSettings(horizon_steps=len(stages) if stages else settings["horizon_steps"], stage_lengths=stages,
                                 solver=solver, **degree)
    model = _BUILT.get(("control model", turbine), lambda: control_model(turbine))
    nmpc = _BUILT.get(("nmpc", turbine, nmpc_settings), lambda: NmpcController(model, nmpc_settings))
    wind = closed_loop_wind(turbine, settings["mean_wind"], seed, settings["t_end"] + 1.0, nmpc_settings.sample_time,
                            settings["ti"], settings["full_field"])
    run = ClosedLoopSettings(plant=settings["plant"], estimator="ekf", preview=preview, nmpc=nmpc.settings,
                             plant_options=options, plant_sections=settings.get("sections"))
    r = run_closed_loop(turbine, wind, settings["t_end"], controller, run, model=model, nmpc=nmpc)
    out: dict[str, Any] = {"controller": settings["controller"], "law": r.controller, "preview": preview,
                           "solver": solver if controller == "mpc" else "", "plant": settings["plant"],
                           **options.describe(turbine, settings["full_field"]), **metrics(r)}
    if settings["series"]:
        out["series"] = {k: v.tolist() for k, v in r.data.items()}
    return out


register_kind(KindSpec("closed_loop", closed_loop_case, {
    "mean_wind": Setting("float", required=True, minimum=0.1, maximum=70.0, help="mean wind speed, m/s"),
    "controller": Setting("str", required=True, choices=tuple(CONTROLLERS),
                          help="mpc (IPOPT, EKF, persistence), mpc-rti, mpc-preview (perfect preview), pi or baseline "
                               "(the turbine's: pi, or the ROSCO-like law of a variable-speed turbine)"),
    "t_end": Setting("float", 120.0, minimum=0.05, maximum=3600.0, help="duration, s"),
    "ti": Setting("float", 0.14, minimum=0.0, maximum=0.99, help="turbulence intensity (-)"),
    "plant": Setting("str", "dq", choices=("dq", "paper", "model"),
                     help="the full turbine (dq or abc generator) or the control model itself"),
    "dynamic_inflow": Setting("str", "none", choices=("none", "oye"), help="the plant's section BEM: none or Øye's filters"),
    "dynamic_stall": Setting("str", "none", choices=("none", "oye"), help="the plant's lift: static polar or Øye's model"),
    "gravity": Setting("str", "file", choices=tuple(GRAVITY), help="gravity on the plant's blades: the file's, on or off"),
    "full_field": Setting("bool", False, help="a PyConTurb box sampled by the plant's sections"),
    "plant_aero": Setting("str", "algebraic", choices=BEM_FORMS,
                          help="the plant's section inflow angles: algebraic variables (IDAS) or solved in every "
                               "residual (the ODE form, CVODES)"),
    "horizon_steps": Setting("int", 40, minimum=2, maximum=400, help="NMPC horizon, samples of 50 ms"),
    "collocation_degree": Setting("int", None, minimum=1, maximum=9,
                                  help="NMPC Radau collocation degree (unset: NmpcSettings' default)"),
    "series": Setting("bool", False, help="return the time series too (for figures)"),
    "sections": Setting("int", None, minimum=1, maximum=64,
                        help="blade sections of the full plant (unset: the turbine file's)"),
}, "the NMPC study's closed loop: one controller against the plant in turbulence"))
