"""``wecs-ocp mpc``: the NMPC and the turbine's baseline in closed loop against the full turbine."""
from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import Interrupted, ParameterError, TrimError, sigint_received
from ..files import output_dir
from ..model.aero.dynamic_inflow import DYNAMIC_INFLOW
from ..model.aero.dynamic_stall import DYNAMIC_STALL
from ..model.turbine import BEM_FORMS
from .common import add_json, add_quiet, add_turbine, emit_json, progress, turbine_from

if TYPE_CHECKING:
    from ..mpc.closed_loop import PlantOptions
    from ..mpc.nmpc import NmpcSettings
    from ..parameters import Turbine
    from ..wind import WindSeries
    from ..wind_field import WindBox


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("mpc", help="closed loop: nonlinear MPC of the pitch and/or the baseline controller",
                       description="Run the NMPC (IPOPT) of the collective pitch and/or the turbine's baseline controller "
                                   "against the full turbine (dq preset by default) in IEC normal turbulence or an extreme "
                                   "operating gust, with sample and hold, and print power, pitch, current, DEL and solver "
                                   "metrics. The paper's turbine: the NMPC commands the pitch motors' voltage, the baseline "
                                   "is the gain-scheduled PI on power ('pi'). A variable-speed turbine (nrel5mw): the NMPC "
                                   "commands the collective pitch reference with the generator torque on the static torque "
                                   "schedule (regions 1.5 to 3) of the turbine file's [controller], the baseline is its "
                                   "ROSCO-like law ('rosco').")
    p.add_argument("--mean-wind", type=float, default=None,
                   help="mean hub-height wind, m/s (default: the turbine's reference wind above rated, 1.3 x its rated "
                        "wind rounded up to whole m/s)")
    p.add_argument("--ti", type=float, default=0.14, help="turbulence intensity (default 0.14)")
    p.add_argument("--t-end", type=float, default=120.0, help="duration, s (default 120)")
    p.add_argument("--seed", type=int, default=1, help="turbulence seed (default 1)")
    p.add_argument("--wind", choices=("turbulence", "eog"), default="turbulence",
                   help="IEC normal turbulence (default) or the extreme operating gust at t-end/4")
    p.add_argument("--controller", choices=("mpc", "pi", "baseline", "both"), default="both",
                   help="which controller(s) to run: mpc, pi (the paper turbine's PI), baseline (the turbine's own: pi, or "
                        "the ROSCO-like law 'rosco' of a variable-speed turbine) or both (mpc and baseline; default); "
                        "the JSON keys name the law that ran")
    p.add_argument("--sections", type=int, default=None,
                   help="blade sections of the full plant (default the turbine file's; fewer run faster)")
    p.add_argument("--plant", choices=("dq", "paper", "model"), default="dq",
                   help="plant: full turbine with dq (default) or abc generator, or the control model itself")
    p.add_argument("--dynamic-inflow", choices=DYNAMIC_INFLOW, default="none",
                   help="the full plant's section BEM: none (quasi-steady induction, the paper's; default) or oye (Øye's "
                        "filters on the induced velocities); the MPC's model stays quasi-steady")
    p.add_argument("--dynamic-stall", choices=DYNAMIC_STALL, default="none",
                   help="the full plant's lift: none (static polar, the paper's; default) or oye (Øye's separation point)")
    p.add_argument("--plant-aero", choices=BEM_FORMS, default="algebraic",
                   help="the full plant's section inflow angles: algebraic variables of the DAE, integrated by IDAS "
                        "(default), or solved inside every residual (the ODE form, CVODES; three times the cost)")
    p.add_argument("--gravity", action=argparse.BooleanOptionalAction, default=None,
                   help="gravity on the full plant's blade sections as they turn, g the turbine file's environment.g "
                        "(m/s^2) (default: the turbine file's environment.gravity)")
    p.add_argument("--full-field", action="store_true",
                   help="turbulence: a full-field box from PyConTurb (11 x 11 points over the rotor, IEC coherence, shear "
                        "0.2, time step the sample time, --mean-wind, --ti, --seed) that the full plant's blade sections "
                        "sample as they turn; the controllers and the plant's hub input take its rotor-effective wind "
                        "(default: the rotor-effective wind of a hub-point series for the whole disc)")
    p.add_argument("--estimator", choices=("ekf", "full-state"), default="ekf", help="MPC state: EKF (default) or full state")
    p.add_argument("--preview", choices=("persistence", "perfect"), default="persistence",
                   help="MPC wind over the horizon: the estimate held (default) or the true future wind")
    p.add_argument("--sample-time", type=float, default=0.05, help="sample time, s (default 0.05)")
    p.add_argument("--horizon", type=int, default=40, help="horizon, samples (default 40)")
    p.add_argument("--solver", choices=("ipopt", "fatrop", "rti"), default="ipopt",
                   help="full IPOPT solve (default), full fatrop solve, or the real-time iteration (one SQP step, HPIPM)")
    p.add_argument("--degree", type=int, default=None,
                   help="Radau collocation degree per stage, 1..5 (default NmpcSettings' own)")
    p.add_argument("--grid", choices=("uniform", "graded"), default=None,
                   help="stage grid: every stage one sample (default for ipopt and fatrop), or 4 one-sample stages "
                        "then stages of 4 samples (default for rti)")
    p.add_argument("--plot", metavar="DIR", default=None,
                   help="write time-series figures (PNG) to the folder DIR (created if missing; on Ctrl-C those of "
                        "the samples run so far)")
    add_turbine(p)
    add_json(p)
    add_quiet(p)
    p.set_defaults(handler=run_mpc)


def _wind(args: argparse.Namespace, turbine: Turbine) -> WindSeries | WindBox:
    """The run's wind: the gust, the rotor-effective wind of a hub-point series, or (--full-field) a box."""
    from ..wind import extreme_operating_gust, rotor_effective, turbulence
    hub_height, diameter, dt = turbine.turbine.hub_height, 2 * turbine.rotor_radius, args.sample_time
    if args.full_field:
        from ..wind_field import box_from_pyconturb
        from .wind_box import FULL_FIELD_GRID
        return box_from_pyconturb(args.mean_wind, args.ti, hub_height, turbine.rotor_radius, args.t_end + 1.0, dt,
                                  args.seed, FULL_FIELD_GRID, FULL_FIELD_GRID)
    if args.wind == "eog":
        return extreme_operating_gust(args.mean_wind, args.t_end / 4, args.t_end + 1.0, rotor_diameter=diameter,
                                      hub_height=hub_height, dt=dt)
    # the plants take one wind for the whole disc: the rotor-effective wind of the hub point series
    return rotor_effective(turbulence(args.mean_wind, args.t_end + 1.0, seed=args.seed, hub_height=hub_height,
                                      ti=args.ti, dt=dt), diameter / 2)


def _check(args: argparse.Namespace) -> None:
    for flag, value in (("--t-end", args.t_end), ("--mean-wind", args.mean_wind), ("--sample-time", args.sample_time)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise ParameterError(f"{flag} must be a positive number, got {value:g}")
    if not (math.isfinite(args.ti) and 0 <= args.ti < 1):
        raise ParameterError(f"--ti must lie in [0, 1) (a turbulence intensity, e.g. 0.14), got {args.ti:g}")
    if args.sample_time > args.t_end:
        raise ParameterError(f"--sample-time {args.sample_time:g} s is longer than --t-end {args.t_end:g} s")
    if args.horizon < 2:
        raise ParameterError(f"--horizon must be at least 2 samples, got {args.horizon}")
    if args.sections is not None and args.sections < 1:
        raise ParameterError(f"--sections must be at least 1, got {args.sections}")
    _check_plant(args)


def _check_plant(args: argparse.Namespace) -> None:
    """Refuse plant options the chosen plant or wind cannot take."""
    chosen = [f"--{k.replace('_', '-')} {getattr(args, k)}" for k in ("dynamic_inflow", "dynamic_stall")
              if getattr(args, k) != "none"]
    chosen += [] if args.gravity is None else ["--gravity" if args.gravity else "--no-gravity"]
    chosen += ["--full-field"] if args.full_field else []
    chosen += [] if args.plant_aero == "algebraic" else [f"--plant-aero {args.plant_aero}"]
    if args.plant == "model" and chosen:
        raise ParameterError(f"{chosen[0]}: the control model as the plant (--plant model) has the quasi-steady "
                             "aerodynamic surface, no gravity and one wind for the disc; use --plant dq")
    unsteady = [c for c in chosen if c.startswith("--dynamic")]
    if args.plant == "paper" and unsteady:
        raise ParameterError(f"{unsteady[0]}: the paper plant starts from the trim of its dq twin, which has no "
                             "unsteady-aerodynamics states; use --plant dq")
    if args.full_field and args.wind != "turbulence":
        raise ParameterError(f"--full-field generates the IEC normal turbulence as a box; drop --wind {args.wind} or "
                             "--full-field")
    if args.full_field and not args.ti > 0:
        raise ParameterError(f"--full-field needs a positive --ti (the box's turbulence intensity), got {args.ti:g}")


def plant_options(args: argparse.Namespace) -> PlantOptions:
    """The full plant's options from the command line."""
    from ..mpc.closed_loop import PlantOptions

    return PlantOptions(dynamic_inflow=args.dynamic_inflow, dynamic_stall=args.dynamic_stall, gravity=args.gravity,
                        aero=args.plant_aero)


def nmpc_settings(args: argparse.Namespace, grid: str) -> NmpcSettings:
    """The NMPC's settings from the command line: ``NmpcSettings``' own defaults unless an option is given."""
    from ..mpc.nmpc import NmpcSettings, graded_stages

    stages = graded_stages(args.horizon) if grid == "graded" else None
    degree = {} if args.degree is None else {"collocation_degree": args.degree}
    return NmpcSettings(sample_time=args.sample_time, horizon_steps=len(stages) if stages else args.horizon,
                        stage_lengths=stages, solver=args.solver, **degree)


def run_mpc(args: argparse.Namespace) -> int:
    from ..linear.surface import reference_wind
    from ..model.turbine import check_buildable
    from ..mpc.baseline import PiSettings
    from ..mpc.closed_loop import ClosedLoopSettings, hub_wind, metrics, resolve_controller, run_closed_loop
    from ..mpc.model import control_model
    from ..mpc.nmpc import NmpcController

    _check(args)
    plot_dir = output_dir(args.plot, "--plot") if args.plot else None
    turbine = turbine_from(args)
    if args.plant != "model":
        check_buildable(turbine, args.plant)   # before the wind, the control model and the plant are built
    if args.mean_wind is None:
        args.mean_wind = reference_wind(turbine)
    grid = args.grid or ("graded" if args.solver == "rti" else "uniform")
    settings = ClosedLoopSettings(plant=args.plant, estimator=args.estimator, preview=args.preview,
                                  plant_options=plant_options(args), nmpc=nmpc_settings(args, grid),
                                  pi=PiSettings(sample_time=args.sample_time), plant_sections=args.sections)
    wind = _wind(args, turbine)
    hub = hub_wind(turbine, wind, args.t_end, settings)
    model = control_model(turbine)
    which = [resolve_controller(model, n) for n in (["mpc", "baseline"] if args.controller == "both" else [args.controller])]
    out: dict[str, Any] = {"sample_time_s": args.sample_time, "horizon_s": args.sample_time * args.horizon,
                           "plant_preset": args.plant, "plant_sections": args.sections,
                           "plant_options": settings.plant_options.describe(turbine, args.full_field),
                           "estimator": args.estimator, "preview": args.preview, "wind": hub.description,
                           "mean_wind_m_s": args.mean_wind, "t_end_s": args.t_end,
                           "solver": args.solver, "grid": grid,
                           "horizon_stages": settings.nmpc.horizon_steps,
                           "collocation_degree": settings.nmpc.collocation_degree}
    results = {}
    for name in which:
        # one line per second of simulated time or per 10 % of the run, whichever is longer
        with progress(args.t_end, f"{name} vs {args.plant}", quiet=args.quiet, unit="s",
                      every=max(1.0, args.t_end / 10)) as advance:
            nmpc = NmpcController(model, settings.nmpc) if name == "mpc" else None
            try:
                results[name] = run_closed_loop(turbine, wind, args.t_end, name, settings, model=model, nmpc=nmpc,
                                                progress=lambda t, t_end: _sample_done(t, advance))
            except TrimError as exc:
                from .linear import trim_failure
                raise trim_failure(exc, f"of the {args.plant} plant at the first wind sample ({float(hub.speed[0]):.3g} m/s, "
                                   f"--mean-wind {args.mean_wind:g})", "Try another --mean-wind, or --wind eog") from None
            except Interrupted as exc:
                if exc.partial is not None:
                    results[name] = exc.partial
                    out[name] = metrics(exc.partial)
                _save_partial(args, exc, out, results, plot_dir)
                raise
        out[name] = metrics(results[name])
    if plot_dir is not None:
        from ..mpc.plots import plot_time_series
        out["plots"] = [str(p) for p in plot_time_series(results, plot_dir)]
    if args.json:
        emit_json(out)
        return 0
    _print(args, hub.description, out, which, results)
    return 0


def _sample_done(t: float, advance: Any) -> None:
    """After each sample: stop on a Ctrl-C that IPOPT swallowed (its intermediate callback only warns), else report."""
    if sigint_received():
        raise KeyboardInterrupt
    advance(t)


def _save_partial(args: argparse.Namespace, exc: Interrupted, out: dict[str, Any], results: dict[str, Any],
                  plot_dir: Any) -> None:
    """On Ctrl-C: the metrics of the runs done (the interrupted one up to its last sample) on stdout,
    their figures into --plot; ``exc.saved`` says where."""
    if not results:
        return
    done = [n for n in ("mpc", "pi", "rosco") if n in results]
    out["interrupted_at_s"] = exc.time
    where = ["the metrics up to then are on stdout"]
    if plot_dir is not None:
        from ..mpc.plots import plot_time_series
        out["plots"] = [str(p) for p in plot_time_series(results, plot_dir)]
        where.append(f"their figures in {plot_dir}")
    if args.json:
        emit_json(out)
    else:
        _print(args, out["wind"], out, done, results)
    exc.saved = ", ".join(where)


def _print(args: argparse.Namespace, description: str, out: dict[str, Any], which: list[str], results: dict[str, Any]) -> None:
    o = out["plant_options"]
    physics = "" if args.plant == "model" else (f" (inflow {o['dynamic_inflow']}, stall {o['dynamic_stall']}, gravity "
                                                f"{'on' if o['gravity'] else 'off'}{', full field' if o['full_field'] else ''})")
    print(f"closed loop, {description}, {args.t_end:g} s, plant {args.plant}{physics}, T_s {args.sample_time * 1e3:g} ms, "
          f"horizon {out['horizon_s']:g} s, estimator {args.estimator}, preview {args.preview}")
    keys = list(out[which[0]].keys())
    print(f"  {'metric':28s}" + "".join(f"{n:>16s}" for n in which))
    for k in keys:
        vals = [out[n].get(k, float("nan")) for n in which]
        print(f"  {k:28s}" + "".join(f"{v:16.5g}" if isinstance(v, float | int) and np.isfinite(v) else f"{'-':>16s}"
                                      for v in vals))
    for n in which:
        for t, status, why in results[n].fallbacks[:5]:
            print(f"  fallback at t = {t:.2f} s: {status}; {'; '.join(why)}")
