"""The NMPC against the baseline controller in closed loop with the full dq turbine.

Runs mean winds of 2 m/s below, at and 4 m/s above the turbine's reference wind
(:func:`wecs_ocp.linear.surface.reference_wind`; 14, 16 and 20 m/s for the paper's turbine) in IEC
normal turbulence (TI 0.14, Kaimal at the hub, as the rotor-effective wind of the rotor: the plants
take one wind for the whole disc) with seeds 1, 2 and 3,
four controllers against the ``dq`` plant: the MPC (IPOPT) with the EKF and persistence of its wind
estimate (``mpc``), the real-time iteration (one SQP step on HPIPM per sample, ``mpc-rti``) with the
same estimate, the MPC with the EKF and a perfect preview of the rotor-effective wind
(``mpc-preview``, lidar-like) and the PI (``pi``, with its notch), and writes
studies/out/mpc_closed_loop.csv (one row per run and controller), mpc_closed_loop_summary.csv
(means over the seeds, with the MPCs' change against the PI) and its bar chart
mpc_closed_loop_summary.png, and time-series figures and load bar charts of the first seed at
each wind (the runs of the first seed keep their time series). ``--fast`` runs the reference wind, one seed, 2 s, against the
control model as the plant (smoke test).

The plant's physics (:class:`wecs_ocp.mpc.closed_loop.PlantOptions`): ``--dynamic-inflow oye``,
``--dynamic-stall oye``, ``--gravity`` / ``--no-gravity`` (default: the turbine file's),
``--plant-aero rootfinder`` (the section BEM solved in every residual, the ODE form) and
``--full-field``, a PyConTurb box per wind and seed (11 x 11 points over the rotor, IEC coherence,
shear 0.2, TI 0.14, the seed's) that the plant's sections sample as they turn, the controllers
and the plant's hub input taking its rotor-effective wind. The MPC keeps its control model.

    python studies/mpc_closed_loop.py [--fast] [--t-end S] [--seeds N] [--winds V ...] [--out DIR]
        [--controllers C ...] [--workers N] [--dynamic-inflow oye] [--dynamic-stall oye]
        [--gravity | --no-gravity] [--plant-aero rootfinder] [--full-field] [--turbine T] [--sections N]

The turbine is a parameter (``--turbine``, default the paper's). On a variable-speed turbine the
baseline is its ROSCO-like law (``--controllers mpc baseline``; ``pi`` is the fixed-speed turbine's)
and the tables compare the MPCs with ``baseline``; the NREL 5 MW comparison of the project's issue
(14 and 18 m/s, seeds 1-3, 120 s; hours of CPU at the file's 16 blade sections, ``--sections``
fewer):

    python studies/mpc_closed_loop.py --turbine nrel5mw --winds 14 18 --controllers mpc baseline

The runs go through the project's batch runner (:mod:`wecs_ocp.batch`, kind ``closed_loop``):
the study writes its sweep file ``OUT/mpc_closed_loop.sweep.toml`` and runs it; each finished run
is stored at once, atomically, in ``OUT/mpc_closed_loop.results``, and the same command started
again (after a stop, or with more winds, seeds or controllers) runs only what is missing, then
writes the tables and figures from every stored run. ``--workers N`` runs N dask worker
processes (the ``batch`` extra); ``wecs-ocp sweep OUT/mpc_closed_loop.sweep.toml`` runs the same
file. The exit code is 1 when a run failed (its message is in the results' manifest).

Cost here (the plant at BDF order 2): about 13 CPU-minutes per wind and seed for
``--controllers mpc pi`` (each 50 ms sample of the dq plant about 110 ms of integration per
controller, the IPOPT solve about 90 ms), 8 more for ``mpc-preview``.
"""
from __future__ import annotations

import argparse
import csv
import json
from importlib import resources
from pathlib import Path

import numpy as np

from wecs_ocp import load_turbine
from wecs_ocp.batch import Case, Sweep, finished, load_sweep, run_sweep
from wecs_ocp.batch.closed_loop_kind import CONTROLLERS
from wecs_ocp.batch.store import read_json
from wecs_ocp.files import atomic_path
from wecs_ocp.linear.surface import reference_wind
from wecs_ocp.model.turbine import BEM_FORMS
from wecs_ocp.mpc.closed_loop import ClosedLoopResult, ClosedLoopSettings
from wecs_ocp.mpc.model import control_model
from wecs_ocp.mpc.plots import plot_time_series
from wecs_ocp.parameters import shipped_turbines

OUT = Path(__file__).parent / "out"
#: the mean winds of the study about the reference wind (m/s): just above rated, the reference, well above
WIND_OFFSETS = (-2.0, 0.0, 4.0)
#: the turbulence intensity of every run (-)
TI = 0.14
KEYS = ["power_mean_w", "power_rms_error_w", "power_max_w", "pitch_travel_deg", "pitch_rate_std_deg_s",
        "motor_current_max_a", "tower_base_del_nm", "lss_del_nm", "blade_root_del_nm", "constraint_violation_max"]
#: the MPCs' own figures in the summary (NaN for the PI and the baseline): solve times and the samples that fell back
SOLVER_KEYS = ["solve_time_median_s", "solve_time_max_s", "iterations_median", "fallbacks"]


def _mean(values: list[float]) -> float:
    """Mean over the finite values (NaN if none: the blade-root DEL of the control-model plant)."""
    v = np.asarray(values, dtype=float)
    return float(np.mean(v[np.isfinite(v)])) if np.any(np.isfinite(v)) else float("nan")


def write_tables(rows: list[dict], out: Path) -> None:
    """mpc_closed_loop.csv (every run), mpc_closed_loop_summary.csv (means over the seeds, the MPCs'
    change against the PI or the baseline, the other MPCs' (the real-time iteration's, the preview's)
    against the converged ``mpc`` where it ran, and the MPCs' solve times, iterations and fallbacks) and
    mpc_closed_loop_summary.png (bars of the means, the seeds as dots)."""
    out.mkdir(parents=True, exist_ok=True)
    fields = list(dict.fromkeys(k for r in rows for k in r))
    with open(out / "mpc_closed_loop.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields, restval="")
        w.writeheader()
        w.writerows(rows)
    winds = sorted({r["mean_wind_m_s"] for r in rows})
    controllers = list(dict.fromkeys(r["controller"] for r in rows))
    ref = "pi" if "pi" in controllers else ("baseline" if "baseline" in controllers else None)
    mpcs = [c for c in controllers if c != ref]
    variants = [c for c in mpcs if c != "mpc"] if "mpc" in mpcs else []

    def runs_of(mean: float, c: str, k: str) -> list[float]:
        return [r.get(k, float("nan")) for r in rows if r["mean_wind_m_s"] == mean and r["controller"] == c]
    with open(out / "mpc_closed_loop_summary.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["mean_wind_m_s", "metric", "seeds", *[c.replace("-", "_") for c in controllers],
                    *[f"{c.replace('-', '_')}_vs_{ref}_percent" for c in mpcs],
                    *[f"{c.replace('-', '_')}_vs_mpc_percent" for c in variants]])
        for mean in winds:
            for k in KEYS + SOLVER_KEYS:
                vals = {c: _mean(runs_of(mean, c, k)) for c in controllers}
                change = {c: 100 * (vals[c] / vals[ref] - 1) if ref and vals.get(ref) else float("nan") for c in mpcs}
                against = {c: 100 * (vals[c] / vals["mpc"] - 1) if vals["mpc"] else float("nan") for c in variants}
                w.writerow([mean, k, len(runs_of(mean, controllers[0], k)), *[f"{vals[c]:.6g}" for c in controllers],
                            *[f"{change[c]:.1f}" for c in mpcs], *[f"{against[c]:.1f}" for c in variants]])
    from matplotlib.figure import Figure
    shown = [("power_rms_error_w", 1e-3, "power RMS error (kW)"), ("pitch_travel_deg", 1.0, "pitch travel (deg)"),
             ("tower_base_del_nm", 1e-6, "tower-base DEL (MN m)"), ("blade_root_del_nm", 1e-3, "blade-root DEL (kN m)")]
    fig = Figure(figsize=(12, 3.6))
    axes = fig.subplots(1, len(shown))
    width = 0.8 / len(controllers)
    for ax, (k, scale, label) in zip(axes, shown, strict=True):
        for i, c in enumerate(controllers):
            x = np.arange(len(winds)) + (i - (len(controllers) - 1) / 2) * width
            ax.bar(x, [_mean(runs_of(m, c, k)) * scale for m in winds], width, color=f"C{i}", label=c)
            for xi, m in zip(x, winds, strict=True):
                ax.plot([xi] * len(runs_of(m, c, k)), np.array(runs_of(m, c, k), dtype=float) * scale, "k.", ms=3)
        ax.set_xticks(np.arange(len(winds)), [f"{m:g} m/s" for m in winds])
        ax.set_title(label, fontsize=10)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "mpc_closed_loop_summary.png", dpi=110)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true", help="one short run against the control model (smoke test)")
    ap.add_argument("--t-end", type=float, default=120.0, help="duration of each run, s (default 120)")
    ap.add_argument("--seeds", type=int, default=3, help="turbulence seeds per wind speed, 1..N (default 3)")
    ap.add_argument("--seed-list", type=int, nargs="+", metavar="S", help="run these seeds instead of 1..--seeds")
    ap.add_argument("--winds", type=float, nargs="+", default=None,
                    help="mean winds, m/s (default: the turbine's reference wind -2, +0, +4 m/s; 14 16 20 for the paper's)")
    ap.add_argument("--turbine", default=None, help="a shipped turbine or a turbine file (default: the paper's)")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--controllers", nargs="+", choices=tuple(CONTROLLERS), default=[c for c in CONTROLLERS if c != "baseline"],
                    help="which to run (default mpc, mpc-rti, mpc-preview and pi, the paper turbine's four; baseline: the "
                         "turbine's own, the ROSCO-like law of a variable-speed turbine)")
    ap.add_argument("--workers", type=int, default=0,
                    help="dask worker processes (default 0: the runs one after another in this process, without dask)")
    ap.add_argument("--dynamic-inflow", choices=("none", "oye"), default="none",
                    help="the plant's section BEM: none (quasi-steady, default) or oye (Øye's filters)")
    ap.add_argument("--dynamic-stall", choices=("none", "oye"), default="none",
                    help="the plant's lift: none (static polar, default) or oye (Øye's separation point)")
    ap.add_argument("--plant-aero", choices=BEM_FORMS, default="algebraic",
                    help="the plant's section inflow angles: algebraic variables (IDAS, default) or solved in every "
                         "residual (the ODE form, CVODES)")
    ap.add_argument("--gravity", action=argparse.BooleanOptionalAction, default=None,
                    help="gravity on the plant's blade sections (default: the turbine file's environment.gravity)")
    ap.add_argument("--sections", type=int, default=None,
                    help="blade sections of the full plant (default: the turbine file's)")
    ap.add_argument("--full-field", action="store_true",
                    help="a PyConTurb box per wind and seed, sampled by the plant's sections (default: the "
                         "rotor-effective wind of a hub-point series)")
    args = ap.parse_args(argv)
    if args.seeds < 1 or not args.t_end > 0 or (args.winds is not None and min(args.winds) <= 0) or args.workers < 0:
        ap.error("--seeds must be >= 1, --t-end and --winds positive, --workers >= 0")
    plant_options = ((args.dynamic_inflow, args.dynamic_stall) != ("none", "none") or args.gravity is not None
                     or args.plant_aero != "algebraic")
    if args.fast and (plant_options or args.full_field):
        ap.error("--fast runs against the control model, which has none of the plant options: drop --fast or them")
    turbine_file = _turbine_file(args.turbine)
    turbine = load_turbine(turbine_file)
    reference = reference_wind(turbine)
    winds, seeds = ([reference], [1]) if args.fast else (list(args.winds or [reference + dv for dv in WIND_OFFSETS]),
                                                         args.seed_list or list(range(1, args.seeds + 1)))
    settings = {"t_end": 2.0 if args.fast else args.t_end, "ti": TI, "plant": "model" if args.fast else "dq",
                "dynamic_inflow": args.dynamic_inflow, "dynamic_stall": args.dynamic_stall,
                "gravity": {None: "file", True: "on", False: "off"}[args.gravity], "full_field": args.full_field,
                "plant_aero": args.plant_aero,
                "horizon_steps": 20 if args.fast else 40, "collocation_degree": 2}
    if args.sections is not None:
        settings["sections"] = args.sections
    args.out.mkdir(parents=True, exist_ok=True)
    sweep_file = write_sweep(args.out, turbine_file, settings, winds, seeds, args.controllers)
    sweep = load_sweep(sweep_file)
    summary = run_sweep(sweep, workers=args.workers, progress=_reporter(sweep))
    done = _finished(sweep)   # every stored run, read once
    write_tables(_rows(done), args.out)
    params = control_model(turbine).params   # the servo's limits and the rated power, for the figures
    for mean in winds:
        first = {r["controller"]: r for r in done if r["mean_wind"] == mean and r["seed"] == seeds[0]}
        if first:
            plot_time_series({c: _as_result(r, params) for c, r in first.items()}, args.out, stem=f"mpc_closed_loop_{mean:g}ms")
    print(f"written: {args.out / 'mpc_closed_loop.csv'}, {args.out / 'mpc_closed_loop_summary.csv'} and figures "
          f"({summary.cases_done} runs now, {summary.cases_skipped} from before, {summary.cases_failed} failed; "
          f"the runs in {sweep.results_dir})")
    return 1 if summary.cases_failed else 0


def _turbine_file(name: str | None) -> str | None:
    """A turbine file's path for the sweep file: a shipped name's installed file, or the path given."""
    if name in shipped_turbines():
        return str(resources.files("wecs_ocp.data").joinpath(shipped_turbines()[name]))
    return None if name is None else str(Path(name).resolve())


def write_sweep(out: Path, turbine_file: str | None, settings: dict, winds: list[float], seeds: list[int],
                controllers: list[str]) -> Path:
    """The study as a sweep file (``out/mpc_closed_loop.sweep.toml``, results in
    ``out/mpc_closed_loop.results``): the first seed with its time series (the figures), the other
    seeds without. ``wecs-ocp sweep`` runs the same file."""
    def value(v: object) -> str:
        return json.dumps(v) if not isinstance(v, bool) else str(v).lower()

    lines = ["schema = 1", 'name = "mpc closed loop"', 'results_dir = "mpc_closed_loop.results"']
    if turbine_file is not None:
        lines.append(f"turbine = {json.dumps(turbine_file)}")
    for group, series in ((seeds[:1], True), (seeds[1:], False)):
        if not group:
            continue
        lines += ["", "[[study]]", 'kind = "closed_loop"', f"seeds = {group}", "[study.settings]"]
        lines += [f"{k} = {value(v)}" for k, v in {**settings, "series": series}.items()]
        lines += ["[study.grid]", f"mean_wind = {[float(w) for w in winds]}", f"controller = {json.dumps(controllers)}"]
    path = out / "mpc_closed_loop.sweep.toml"
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    return path


def _reporter(sweep: Sweep):  # noqa: ANN202
    """The runner's progress: one line per finished run, with its headline metrics."""
    def report(done: int, total: int, case: Case | None, state: str) -> None:
        if case is None:
            print(f"{total} runs to do", flush=True)
            return
        where = f"[{done}/{total}] {case.settings['mean_wind']:5.1f} m/s seed {case.seed} {case.settings['controller']:11s}"
        stored = read_json(sweep.results_dir / case.result_name)
        if state != "done" or stored is None:
            print(f"{where}: {state}", flush=True)
            return
        m = stored["result"]
        print(f"{where}: power RMS error {m['power_rms_error_w'] / 1e3:7.1f} kW, pitch travel "
              f"{m['pitch_travel_deg']:7.1f} deg, tower DEL {m['tower_base_del_nm'] / 1e6:6.3f} MN m", flush=True)
    return report


def _finished(sweep: Sweep) -> list[dict]:
    """The finished runs of the sweep: settings, seed, result and wall time (s, ``wall_time_s``) of each."""
    out = []
    for case in sweep.cases:
        if finished(sweep.results_dir, case):
            stored = read_json(sweep.results_dir / case.result_name)
            result = {k: float("nan") if v is None else v for k, v in stored["result"].items()}   # JSON keeps NaN as null
            out.append({**case.settings, "seed": case.seed, **result, "wall_time_s": stored["meta"]["wall_time_s"]})
    return out


def _rows(done: list[dict]) -> list[dict]:
    """One table row per finished run (:func:`_finished`; the time series left out)."""
    keep = ("mean_wind", "seed", "controller", "preview", "solver", "plant", "dynamic_inflow", "dynamic_stall",
            "gravity", "full_field", "plant_aero")
    rows = []
    for r in done:
        metrics = {k: v for k, v in r.items() if k not in keep and k not in ("series", "t_end", "ti", "horizon_steps",
                                                                           "collocation_degree")}
        rows.append({"mean_wind_m_s": r["mean_wind"], **{k: r[k] for k in keep[1:]}, **metrics})
    return rows


def _as_result(run: dict, p: dict) -> ClosedLoopResult:
    """A stored run with its time series as a ClosedLoopResult, for the figures (``p``: the control
    model's params)."""
    data = {k: np.asarray(v, dtype=float) for k, v in run["series"].items()}
    settings = ClosedLoopSettings(plant="model" if run["plant"] == "model" else "dq",
                                  preview=CONTROLLERS[run["controller"]][1])
    return ClosedLoopResult(controller=run.get("law", CONTROLLERS[run["controller"]][0]), data=data, settings=settings,
                            solve_times=np.array([]), iterations=np.array([]), fallbacks=[],
                            limits={k: p[k] for k in ("voltage_limit", "current_limit", "pitch_min", "pitch_max",
                                                      "pitch_rate_limit") if k in p},
                            rated_power=p["rated_power"])


if __name__ == "__main__":
    raise SystemExit(main())
