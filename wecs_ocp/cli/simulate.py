"""``wecs-ocp simulate``, ``wecs-ocp paper`` and ``wecs-ocp diagram``."""
from __future__ import annotations

import argparse
import fnmatch
import json
import math
import sys
import time
from pathlib import Path

from ..errors import ParameterError, SimulationError
from ..files import atomic_path, output_dir, output_file
from ..linear.surface import preset_model, reference_wind
from ..model.aero.dynamic_inflow import DYNAMIC_INFLOW
from ..model.aero.dynamic_stall import DYNAMIC_STALL
from ..model.turbine import GEARBOX_FORMS, PRESETS
from ..results import COMPACT_VALUES, TimeSeries, compact_suffix, has_netcdf
from ..scenarios import CONTROLLERS, PAPER_WINDOW, column_names, result_bytes, run, scenario_wind, summary
from ..wind import SCENARIOS, WindSeries, extreme_operating_gust, from_csv, rotor_effective, turbulence
from .common import add_json, add_turbine, emit_json, plot_path, turbine_from
from .info import paper_turbine_only
from .wind_box import add_wind_box_args, box_wind, wind_box

#: the largest result a run may hold in memory (bytes)
MAX_RESULT_BYTES = 2_000_000_000

TURBULENT = ("ntm", "eog")


SIMULATE_NOTES = """
controller: 'baseline' (default) is the gain-scheduled PI on electrical power of the MPC study for the
paper's turbine, and the ROSCO-like torque and pitch law with the turbine file's [controller] values for a
variable-speed turbine (--turbine nrel5mw), sampled and held at its sample time (0.05 s: --dt must divide
it); 'none' holds the trim's scheduled pitch (and torque command), or --pitch DEG (paper turbine); 'mpc'
is the NMPC against the dq or paper plant (its sampled measurements are the results).
A run that leaves the region where the model holds (generator beyond its pull-out slip, rotor above
1.2 x rated speed, pitch beyond its limits) stops with exit 2 and keeps its results up to there.

files: --out FILE.csv or FILE.nc (NetCDF with the io extra; float32 above 5e6 values); without --out
nothing is written. --channels PATTERN (glob on names, repeatable or comma-separated, e.g. 'hub.*',
'derived.*') chooses the columns; a run whose results would exceed 2 GB is refused. See docs/simulation.md.
"""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="simulate a wind scenario or a wind file (IDAS)",
                       description="Trim at the initial wind (scheduled pitch), then simulate the complete turbine "
                                   "with IDAS under a controller. Means are over 50-100 s (or the second half of a "
                                   "shorter run).", epilog=SIMULATE_NOTES,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--scenario", choices=[*SCENARIOS, *TURBULENT],
                     help="paper-constant, paper-variable, ntm (IEC normal turbulence, rotor-effective) or eog "
                          "(IEC extreme operating gust)")
    src.add_argument("--wind-file", metavar="FILE", help="CSV of time_s, wind_m_s (at least two rows)")
    add_wind_box_args(src, p)
    _add_model_args(p)
    p.add_argument("--dynamic-inflow", choices=DYNAMIC_INFLOW, default="none",
                   help="induction of the section BEM: none (quasi-steady, the paper's; default) or oye (Øye's filters)")
    p.add_argument("--dynamic-stall", choices=DYNAMIC_STALL, default="none",
                   help="lift of the section BEM: none (static polar, the paper's; default) or oye (Øye's separation point)")
    p.add_argument("--controller", choices=CONTROLLERS, default=None,
                   help="pitch controller: baseline (default; gain-scheduled PI), none (pitch held), mpc")
    p.add_argument("--pitch", type=float, default=None, metavar="DEG",
                   help="fixed collective pitch (deg); implies --controller none")
    p.add_argument("--t-end", type=float, default=None, metavar="T", help="end time (s); default: the wind's end")
    p.add_argument("--dt", type=float, default=0.01, help="output step (s, default 0.01)")
    p.add_argument("--mean-wind", type=float, default=None,
                   help="ntm/eog mean wind (m/s, default: the turbine's reference wind above rated, 1.3 x its rated "
                        "wind rounded up to whole m/s)")
    p.add_argument("--ti", type=float, default=None, help="ntm turbulence intensity (default: IEC category A)")
    p.add_argument("--seed", type=int, default=1, help="ntm random seed (default 1)")
    p.add_argument("--out", metavar="FILE", default=None,
                   help="write the results to FILE (.csv, or .nc with the io extra); checked before the run")
    p.add_argument("--channels", metavar="PATTERN", action="append", default=None,
                   help="columns to keep and write (glob on names, repeatable or comma-separated; default: all)")
    p.add_argument("--plot", metavar="DIR", default=None, help="write figures into the folder DIR")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    add_json(p)
    p.set_defaults(handler=run_simulate)

    q = sub.add_parser("paper", help="reproduce the paper's checks and scenarios, with a report",
                       description="Run the paper's checks (blade torque, gearbox ratio, Cp) and its constant-wind "
                                   "scenario without pitch control (as the paper), compare every reported figure, and "
                                   "write a Markdown report with figures. Progress lines go to stderr.")
    q.add_argument("--out", metavar="DIR", default="paper-report", help="report folder (default ./paper-report)")
    q.add_argument("--preset", choices=list(PRESETS), default="dq",
                   help="model preset (default dq; 'paper' is the abc generator, about 5x slower than real time)")
    q.add_argument("--gearbox", choices=GEARBOX_FORMS, default="flexible",
                   help="staged gearbox: flexible (the paper's; default) or quasi-static (no kHz mesh modes; about "
                        "15x faster with --preset paper; docs/simulation.md gives its error)")
    q.add_argument("--t-end", type=float, default=None,
                   help="shorten the scenarios (s); default: the paper's 100 s (rows are labelled by the window used)")
    q.add_argument("--no-variable", action="store_true", help="skip the variable-wind scenario")
    q.add_argument("--no-data", action="store_true", help="do not write the scenarios' time series")
    q.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    add_turbine(q)
    add_json(q)
    q.set_defaults(handler=run_paper)

    d = sub.add_parser("diagram", help="draw the assembled model as a graph",
                       description="Components as boxes in layers read left to right (wind, rotor, drivetrain, "
                                   "generator, grid), bonds as edges labelled with their ports (effort/flow).")
    d.add_argument("--preset", choices=list(PRESETS), default="dq")
    d.add_argument("--out", metavar="FILE", default=None, help="image file (.png, .pdf, .svg); required without --json")
    add_turbine(d)
    add_json(d)
    d.set_defaults(handler=run_diagram)


def _add_model_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", choices=list(PRESETS), default="dq", help="model preset (default dq)")
    p.add_argument("--sections", type=int, default=None, help="beam sections of blades and tower (default 3)")
    p.add_argument("--shear", type=float, default=0.0, help="power-law wind shear exponent (default 0)")
    p.add_argument("--gearbox", choices=GEARBOX_FORMS, default="flexible",
                   help="staged gearbox: flexible (every body and mesh, the paper's; default) or quasi-static (meshes "
                        "at their static deflection: no kHz mesh modes, about 10x faster with --preset paper)")
    add_turbine(p)


def _wind(args: argparse.Namespace, turbine) -> WindSeries:
    if args.wind_file:
        wind = from_csv(args.wind_file)
        if len(wind.time) < 2:
            raise ParameterError(f"--wind-file {args.wind_file}: one row is not a wind history; give at least two "
                                 "rows (the same speed at two times for a constant wind), or --scenario")
        return wind
    if args.scenario in SCENARIOS:
        return scenario_wind(args.scenario, turbine)
    if args.mean_wind is None:
        args.mean_wind = reference_wind(turbine)
    if not args.mean_wind > 0:
        raise ParameterError(f"--mean-wind must be positive, got {args.mean_wind}")
    t_end = args.t_end or 120.0
    if args.scenario == "ntm":   # one wind drives every section: the rotor-effective wind of the point series
        point = turbulence(args.mean_wind, t_end, seed=args.seed, hub_height=turbine.turbine.hub_height, ti=args.ti)
        return rotor_effective(point, turbine.rotor_radius)
    return extreme_operating_gust(args.mean_wind, 5.0, t_end, rotor_diameter=2 * turbine.rotor_radius,
                                  hub_height=turbine.turbine.hub_height)


class Progress:
    """Progress lines on stderr (a line per tenth of the run, with or without a terminal)."""

    def __init__(self, label: str, quiet: bool = False) -> None:
        self.label, self.quiet = label, quiet
        self.start = time.perf_counter()
        self.done = -1

    def __call__(self, t: float, t_end: float) -> None:
        tenth = int(10 * t / t_end + 1e-9)
        if self.quiet or tenth <= self.done:
            return
        self.done = tenth
        print(f"{self.label}: {t:.4g} of {t_end:.4g} s simulated ({time.perf_counter() - self.start:.0f} s)",
              file=sys.stderr, flush=True)

    def stage(self, text: str) -> None:
        if not self.quiet:
            print(f"{self.label}: {text}", file=sys.stderr, flush=True)


def _check(args: argparse.Namespace) -> None:
    if args.t_end is not None and not args.t_end > 0:
        raise ParameterError(f"--t-end must be positive, got {args.t_end}")
    if getattr(args, "dt", 1.0) <= 0:
        raise ParameterError(f"--dt must be positive, got {args.dt}")
    if getattr(args, "sections", None) is not None and args.sections < 1:
        raise ParameterError(f"--sections must be a positive whole number, got {args.sections}")


def _controller(args: argparse.Namespace) -> tuple[str, float | None]:
    if args.pitch is None:
        return args.controller or "baseline", None
    if args.controller not in (None, "none"):
        raise ParameterError(f"--pitch {args.pitch:g} is a run without a controller; drop --controller "
                             f"{args.controller} or --pitch")
    return "none", math.radians(args.pitch)


def _patterns(args: argparse.Namespace) -> list[str] | None:
    if not args.channels:
        return None
    pats = [p.strip() for text in args.channels for p in text.split(",") if p.strip()]
    if not pats:
        raise ParameterError("--channels: no pattern given; expected globs such as 'hub.*' or 'derived.*'")
    return pats


def _selected(names: list[str], patterns: list[str] | None) -> list[str] | None:
    """The names matching the patterns (every pattern must match one), or None for all."""
    if patterns is None:
        return None
    for pat in patterns:
        if not any(fnmatch.fnmatchcase(n, pat) for n in names):
            raise ParameterError(f"--channels {pat}: matches no variable of this model; patterns are globs on the "
                                 "names of 'simulate --out' files, such as 'hub.*', '*.pitch' or 'derived.*'")
    return [n for n in names if any(fnmatch.fnmatchcase(n, p) for p in patterns)]


def _guard_size(model, t_end: float, dt: float, outputs: list[str] | None) -> None:
    size = result_bytes(model, t_end, dt, outputs)
    if size > MAX_RESULT_BYTES:
        n = round(t_end / dt) + 1
        raise ParameterError(f"the results of {t_end:g} s at --dt {dt:g} ({n:.3g} samples x "
                             f"{len(column_names(model, outputs))} channels x 8 bytes) would take {size / 1e9:.3g} GB, "
                             f"above the {MAX_RESULT_BYTES / 1e9:g} GB limit; choose fewer channels with --channels "
                             "(e.g. 'derived.*'), a coarser --dt or a shorter run (--t-end)")


def _check_wind(wind: WindSeries, t_end: float, dt: float) -> None:
    if dt >= t_end:
        raise ParameterError(f"--dt {dt:g} s is not shorter than the run ({t_end:g} s): nothing would be simulated; "
                             "give a smaller --dt or a longer --t-end")
    if wind.t_end < t_end - 1e-9:
        print(f"wecs-ocp simulate: warning: the wind '{wind.description}' ends at {wind.t_end:g} s; held at "
              f"{float(wind.speed[-1]):.4g} m/s from t = {wind.t_end:g} s to {t_end:g} s", file=sys.stderr)


def _model_options(args: argparse.Namespace, controller: str) -> dict[str, str]:
    """The build_model keywords of --dynamic-inflow, --dynamic-stall and --gearbox (only those set)."""
    chosen = {k: getattr(args, k) for k in ("dynamic_inflow", "dynamic_stall") if getattr(args, k) != "none"}
    if chosen and args.preset == "reduced":
        raise ParameterError(f"--{next(iter(chosen)).replace('_', '-')} is an option of the section BEM; the reduced "
                             "preset's aerodynamic surface is quasi-steady: use --preset dq or paper")
    if chosen and controller == "mpc":
        raise ParameterError(f"--{next(iter(chosen)).replace('_', '-')}: the MPC run builds its own plant without "
                             "unsteady aerodynamics; use --controller baseline or none")
    if args.gearbox != "flexible" and controller == "mpc":
        raise ParameterError(f"--gearbox {args.gearbox}: the MPC run builds its own plant with the flexible "
                             "gearbox; use --controller baseline or none")
    return chosen | _gearbox(args)


def _gearbox(args: argparse.Namespace) -> dict[str, str]:
    """The build_model keyword of --gearbox (only when set), refused for the reduced preset."""
    if args.gearbox == "flexible":
        return {}
    if args.preset == "reduced":
        raise ParameterError(f"--gearbox {args.gearbox} is an option of the staged gearbox of --preset dq or "
                             "paper; the reduced preset has its equivalent shaft")
    return {"gearbox": args.gearbox}


def run_simulate(args: argparse.Namespace) -> int:
    _check(args)
    out = output_file(args.out, "--out", (".csv", ".nc")) if args.out else None
    plots = output_dir(args.plot, "--plot") if args.plot else None
    controller, pitch = _controller(args)
    options = _model_options(args, controller)
    patterns = _patterns(args)
    turbine = turbine_from(args)
    box = wind_box(args, turbine)
    wind = _wind(args, turbine) if box is None else box_wind(box, turbine)
    t_end = wind.t_end if args.t_end is None else float(args.t_end)
    _check_wind(wind, t_end, args.dt)
    model = None
    outputs = None
    if controller != "mpc":
        model = preset_model(turbine, args.preset, sections=args.sections, shear_exponent=args.shear, **options,
                             **({} if box is None else {"wind_box": box}))
        names = column_names(model)
        chosen = _selected(names, patterns)
        outputs = None if chosen is None else [n for n in chosen if n in model.dae.output_names]
        _guard_size(model, t_end, args.dt, outputs)
    progress = Progress(f"simulate {args.preset}", args.quiet)
    try:
        r = run(turbine, wind, preset=args.preset, t_end=t_end, dt=args.dt, sections=args.sections,
                shear_exponent=args.shear, pitch=pitch, controller=controller, progress=progress, model=model,
                outputs=outputs)
    except SimulationError as exc:
        raise SimulationError(f"{exc}{_save_partial(exc, out, patterns)}") from None
    s = summary(r) | {"dynamic_inflow": args.dynamic_inflow, "dynamic_stall": args.dynamic_stall,
                      "gearbox": args.gearbox}
    series = r.series if patterns is None else r.series.select(patterns)
    if out:
        series.save(out)
        if out.suffix == ".csv" and series.data.size > COMPACT_VALUES:
            print(f"wecs-ocp simulate: note: {series.data.size:.3g} values written as CSV; a .nc file (float32"
                  f"{'' if has_netcdf() else ', needs the io extra: xarray'}) is about a fifth of the size, and "
                  "--channels writes only the columns you need", file=sys.stderr)
    if plots is not None and r.loop_metrics is None:
        from ..plotting.timeseries import run_figures
        run_figures(r.model, r.series, plots)
    if args.json:
        emit_json(s)
        return 0
    _print_summary(s, wind, args.preset)
    if out:
        print(f"results written to {out}")
    return 0


def _save_partial(exc: SimulationError, out: Path | None, patterns: list[str] | None) -> str:
    """Write the partial results where --out points (else ./wecs-ocp-partial.csv); the sentence that says so."""
    if not isinstance(exc.partial, TimeSeries) or len(exc.partial.t) < 2:
        return " No partial results to write."
    path = out or Path("wecs-ocp-partial.csv")
    series = exc.partial
    if patterns is not None:
        keep = [p for p in patterns if any(fnmatch.fnmatchcase(n, p) for n in series.names)]
        series = series.select(keep) if keep else series
    series.save(path)
    return f" Partial results (0 to {series.t[-1]:.4g} s) written to {path}."


def _print_summary(s: dict, wind: WindSeries, preset: str) -> None:
    print(f"{wind.description}, preset {preset}, controller {s['controller']}: {s['t_end_s']:.1f} s simulated in "
          f"{s['wall_time_s']:.2f} s ({s['realtime_factor']:.1f}x real time)")
    for key, value in s.items():
        if isinstance(value, float | int) and not isinstance(value, bool) and key not in ("t_end_s", "wall_time_s",
                                                                                            "realtime_factor"):
            print(f"  {key:<32} {value:.6g}")


def run_paper(args: argparse.Namespace) -> int:
    from ..paper import comparison, reason_legend, table_markdown
    from ..plotting.timeseries import cp_figure, run_figures, save_figure
    if args.t_end is not None and not args.t_end > 0:
        raise ParameterError(f"--t-end must be positive, got {args.t_end}")
    gearbox = _gearbox(args)
    out = output_dir(args.out, "--out")
    progress = Progress("paper", args.quiet)
    turbine = paper_turbine_only(turbine_from(args), "paper")
    progress.stage(f"building the {args.preset} model")
    model = preset_model(turbine, args.preset, aero=None if args.preset == "reduced" else "algebraic",
                         **gearbox)
    runs, files = {}, []
    names = ["paper-constant"] + ([] if args.no_variable else ["paper-variable"])
    for name in names:
        progress.stage(f"scenario {name} (no pitch control, as the paper)")
        progress.label, progress.done = f"paper {name}", -1
        runs[name] = run(turbine, scenario_wind(name, turbine), model=model, t_end=args.t_end, controller="none", pitch=0.0,
                         dt=0.01 if args.preset != "paper" else 0.002, progress=progress)
        progress.label = "paper"
        progress.stage(f"figures of {name}")
        run_figures(model, runs[name].series, out, prefix=f"{name}_", reported=name == "paper-constant")
        if not args.no_data:
            series = runs[name].series
            path = out / f"{name}{compact_suffix(series.data.size)}"
            series.save(path)
            files.append(path)
    progress.stage("Cp-lambda and the paper's checks")
    save_figure(cp_figure(turbine), out / "cp_lambda.png")
    summaries = {k: summary(v) for k, v in runs.items()}
    rows = comparison(turbine, summaries["paper-constant"])
    table = table_markdown(rows) + "\n\n" + reason_legend(rows)
    _write_report(out, args.preset, args.gearbox, summaries, table, names, files)
    if args.json:
        emit_json({"preset": args.preset, "gearbox": args.gearbox, "report": str(out / "report.md"), "scenarios": summaries,
                   "data": [str(f) for f in files],
                   "comparison": [{"quantity": r.quantity, "unit": r.unit, "paper": r.paper, "model": r.model,
                                   "rel_diff": r.rel_diff, "tolerance": r.tolerance, "agrees": r.agrees,
                                   "reason": r.reason, "figure": r.figure} for r in rows]})
        return 0
    print(table)
    if files and any(f.suffix == ".csv" for f in files) and not has_netcdf():
        print("\nnote: the time series are CSV; install the io extra (xarray) for compact NetCDF, or pass --no-data")
    print(f"\nreport: {out / 'report.md'}")
    return 0


def _write_report(out: Path, preset: str, gearbox: str, summaries: dict, table: str, names: list[str],
                  files: list[Path]) -> None:
    window = summaries["paper-constant"]["window_s"]
    model = f"preset `{preset}`" + ("" if gearbox == "flexible" else f", {gearbox} gearbox")
    lines = [f"# Paper reproduction: Khaouch et al. (2016), {model}", "",
             f"Generated by `wecs-ocp paper`. Without pitch control, as the paper. Means over {window[0]:g}-{window[1]:g} s"
             + ("" if tuple(window) == PAPER_WINDOW else f" (the paper's are over {PAPER_WINDOW[0]:g}-{PAPER_WINDOW[1]:g} s;"
                " the run is shorter)") + "; maxima over the run. The figures show the paper's reported values (black, "
             "dashed, with the figure number) beside the model's.", "",
             "## Reported figures", "", table, "", "![Cp-lambda](cp_lambda.png)", ""]
    for name in names:
        s = summaries[name]
        lines += [f"## Scenario `{name}`", "",
                  f"{s['t_end_s']:.0f} s simulated in {s['wall_time_s']:.1f} s ({s['realtime_factor']:.1f}x real time); "
                  f"energy balance error {s['energy_balance_rel_error']:.2e}.", "", "```json",
                  json.dumps({k: v for k, v in s.items() if k not in ("window_s",)}, indent=1, default=float), "```", ""]
        for fig in ("wind", "forces", "torques", "powers", "currents", "deflections", "gearbox"):
            lines.append(f"![{name} {fig}]({name}_{fig}.png)")
        lines.append("")
    if files:
        lines += ["## Data", ""] + [f"- `{f.name}`" for f in files] + [""]
    with atomic_path(out / "report.md") as tmp:
        tmp.write_text("\n".join(lines))


def run_diagram(args: argparse.Namespace) -> int:
    from ..diagram import diagram_figure, diagram_json
    if args.out is None and not args.json:
        raise ParameterError("diagram: give --out FILE (.png, .pdf, .svg) for the picture, or --json for nodes and bonds")
    path = plot_path(args.out, "--out") if args.out else None
    model = preset_model(turbine_from(args), args.preset)
    if path is not None:
        from ..plotting.timeseries import save_figure
        save_figure(diagram_figure(model), path)
    if args.json:
        emit_json(diagram_json(model) | ({"out": str(path)} if path else {}))
        return 0
    print(f"diagram of {model.dae.name} ({model.dae.n_x} states) written to {path}")
    return 0
