"""The NMPC against the gain-scheduled PI in closed loop with the full dq turbine.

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
each wind. ``--fast`` runs the reference wind, one seed, 2 s, against the
control model as the plant (smoke test).

The plant's physics (:class:`wecs_ocp.mpc.closed_loop.PlantOptions`): ``--dynamic-inflow oye``,
``--dynamic-stall oye``, ``--gravity`` / ``--no-gravity`` (default: the turbine file's) and
``--full-field``, a PyConTurb box per wind and seed (11 x 11 points over the rotor, IEC coherence,
shear 0.2, TI 0.14, the seed's) that the plant's sections sample as they turn, the controllers
and the plant's hub input taking its rotor-effective wind. The MPC keeps its control model.

    python studies/mpc_closed_loop.py [--fast] [--t-end S] [--seeds N] [--winds V ...] [--out DIR]
        [--dynamic-inflow oye] [--dynamic-stall oye] [--gravity | --no-gravity] [--full-field]
    python studies/mpc_closed_loop.py --merge DIR [DIR ...] [--out DIR]

``--winds`` runs a subset (e.g. one wind per process on a multi-core machine, each with its own
``--out``); ``--merge`` then joins their tables. The tables are rewritten after every wind and
seed, so a stopped study keeps what it ran.

Cost here (the plant at BDF order 2): about 13 CPU-minutes per wind and seed for
``--controllers mpc pi`` (each 50 ms sample of the dq plant about 110 ms of integration per
controller, the IPOPT solve about 90 ms), 8 more for ``mpc-preview``; five processes on two
cores took about 30 min per wind and seed for mpc and pi. The table of docs/mpc.md:
``--controllers mpc pi`` per wind (``--winds W --out DIR``), ``--controllers mpc-preview`` per
wind and seed list, then ``--merge``.
"""
from __future__ import annotations

import argparse
import csv
from dataclasses import replace
from pathlib import Path

import numpy as np

from wecs_ocp import load_turbine
from wecs_ocp.linear.surface import reference_wind
from wecs_ocp.mpc.closed_loop import ClosedLoopSettings, PlantOptions, metrics, run_closed_loop
from wecs_ocp.mpc.model import control_model
from wecs_ocp.mpc.nmpc import NmpcController, NmpcSettings
from wecs_ocp.mpc.plots import plot_time_series
from wecs_ocp.parameters import Turbine
from wecs_ocp.wind import WindSeries, rotor_effective, turbulence
from wecs_ocp.wind_field import WindBox, box_from_pyconturb

OUT = Path(__file__).parent / "out"
#: the mean winds of the study about the reference wind (m/s): just above rated, the reference, well above
WIND_OFFSETS = (-2.0, 0.0, 4.0)
#: the turbulence intensity of every run (-)
TI = 0.14
KEYS = ["power_mean_w", "power_rms_error_w", "power_max_w", "pitch_travel_deg", "pitch_rate_std_deg_s",
        "motor_current_max_a", "tower_base_del_nm", "lss_del_nm", "blade_root_del_nm", "constraint_violation_max"]


def _mean(values: list[float]) -> float:
    """Mean over the finite values (NaN if none: the blade-root DEL of the control-model plant)."""
    v = np.asarray(values, dtype=float)
    return float(np.mean(v[np.isfinite(v)])) if np.any(np.isfinite(v)) else float("nan")


def _number(text: str) -> float | str:
    try:
        return float(text)
    except ValueError:
        return text


def write_tables(rows: list[dict], out: Path) -> None:
    """mpc_closed_loop.csv (every run), mpc_closed_loop_summary.csv (means over the seeds, the MPCs'
    change against the PI) and mpc_closed_loop_summary.png (bars of the means, the seeds as dots)."""
    out.mkdir(parents=True, exist_ok=True)
    fields = list(dict.fromkeys(k for r in rows for k in r))
    with open(out / "mpc_closed_loop.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields, restval="")
        w.writeheader()
        w.writerows(rows)
    winds = sorted({r["mean_wind_m_s"] for r in rows})
    controllers = list(dict.fromkeys(r["controller"] for r in rows))
    mpcs = [c for c in controllers if c != "pi"]

    def runs_of(mean: float, c: str, k: str) -> list[float]:
        return [r[k] for r in rows if r["mean_wind_m_s"] == mean and r["controller"] == c]
    with open(out / "mpc_closed_loop_summary.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["mean_wind_m_s", "metric", "seeds", *[c.replace("-", "_") for c in controllers],
                    *[f"{c.replace('-', '_')}_vs_pi_percent" for c in mpcs]])
        for mean in winds:
            for k in KEYS:
                vals = {c: _mean(runs_of(mean, c, k)) for c in controllers}
                change = {c: 100 * (vals[c] / vals["pi"] - 1) if vals.get("pi") else float("nan") for c in mpcs}
                w.writerow([mean, k, len(runs_of(mean, controllers[0], k)), *[f"{vals[c]:.6g}" for c in controllers],
                            *[f"{change[c]:.1f}" for c in mpcs]])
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
    ap.add_argument("--controllers", nargs="+", choices=("mpc", "mpc-rti", "mpc-preview", "pi"),
                    default=["mpc", "mpc-rti", "mpc-preview", "pi"], help="which of the four to run (default all)")
    ap.add_argument("--merge", type=Path, nargs="+", metavar="DIR",
                    help="run nothing: merge the tables of separate runs (e.g. one wind per process) into --out")
    ap.add_argument("--dynamic-inflow", choices=("none", "oye"), default="none",
                    help="the plant's section BEM: none (quasi-steady, default) or oye (Øye's filters)")
    ap.add_argument("--dynamic-stall", choices=("none", "oye"), default="none",
                    help="the plant's lift: none (static polar, default) or oye (Øye's separation point)")
    ap.add_argument("--gravity", action=argparse.BooleanOptionalAction, default=None,
                    help="gravity on the plant's blade sections (default: the turbine file's environment.gravity)")
    ap.add_argument("--full-field", action="store_true",
                    help="a PyConTurb box per wind and seed, sampled by the plant's sections (default: the "
                         "rotor-effective wind of a hub-point series)")
    args = ap.parse_args(argv)
    if args.merge:
        rows = []
        for folder in args.merge:
            table = folder / "mpc_closed_loop.csv"
            if not table.is_file():
                ap.error(f"--merge: {table} does not exist (expected the folder of an earlier run)")
            with open(table, newline="") as fh:
                rows += [{k: _number(v) for k, v in r.items()} for r in csv.DictReader(fh)]
        write_tables(rows, args.out)
        print(f"written: {args.out / 'mpc_closed_loop.csv'}, {args.out / 'mpc_closed_loop_summary.csv'}, "
              f"{args.out / 'mpc_closed_loop_summary.png'} ({len(rows)} runs)")
        return 0
    if args.seeds < 1 or not args.t_end > 0 or (args.winds is not None and min(args.winds) <= 0):
        ap.error("--seeds must be >= 1, --t-end and --winds positive")
    options = PlantOptions(dynamic_inflow=args.dynamic_inflow, dynamic_stall=args.dynamic_stall, gravity=args.gravity)
    if args.fast and (options != PlantOptions() or args.full_field):
        ap.error("--fast runs against the control model, which has none of the plant options: drop --fast or them")
    turbine = load_turbine(args.turbine)
    reference = reference_wind(turbine)
    default_winds = [reference + dv for dv in WIND_OFFSETS]
    winds, seeds = ([reference], [1]) if args.fast else (list(args.winds or default_winds),
                                                         args.seed_list or list(range(1, args.seeds + 1)))
    t_end = 2.0 if args.fast else args.t_end
    plant = "model" if args.fast else "dq"
    nmpc_settings = NmpcSettings(horizon_steps=20 if args.fast else 40, collocation_degree=2)
    # the MPC (IPOPT) with each preview (the EKF's estimate held, or the true rotor-effective wind
    # ahead), the real-time iteration with persistence, and the PI
    runs = {"mpc": ("mpc", "persistence", "ipopt"), "mpc-rti": ("mpc", "persistence", "rti"),
            "mpc-preview": ("mpc", "perfect", "ipopt"), "pi": ("pi", "persistence", "ipopt")}
    runs = {c: runs[c] for c in args.controllers}
    model = control_model(turbine)
    controllers = {solver: NmpcController(model, replace(nmpc_settings, solver=solver))
                   for solver in {r[2] for r in runs.values() if r[0] == "mpc"}}
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for mean in winds:
        for seed in seeds:
            wind = _wind(turbine, mean, seed, t_end + 1.0, nmpc_settings.sample_time, args.full_field)
            results = {}
            for label, (controller, preview, solver) in runs.items():
                nmpc = controllers[solver]
                settings = ClosedLoopSettings(plant=plant, estimator="ekf", preview=preview, nmpc=nmpc.settings,
                                              plant_options=options)
                results[label] = run_closed_loop(turbine, wind, t_end, controller, settings, model=model, nmpc=nmpc)
            for c, r in results.items():
                m = metrics(r)
                rows.append({"mean_wind_m_s": mean, "seed": seed, "controller": c, "preview": runs[c][1],
                             "solver": runs[c][2] if runs[c][0] == "mpc" else "", "plant": plant,
                             **options.describe(turbine, args.full_field), **m})
                print(f"{mean:5.1f} m/s seed {seed} {c:11s}: power RMS error {m['power_rms_error_w'] / 1e3:7.1f} kW, "
                      f"pitch travel {m['pitch_travel_deg']:7.1f} deg, tower DEL {m['tower_base_del_nm'] / 1e6:6.3f} MN m",
                      flush=True)
            if seed == seeds[0]:
                plot_time_series(results, args.out, stem=f"mpc_closed_loop_{mean:g}ms")
            write_tables(rows, args.out)   # after every wind and seed: a stopped study keeps what it ran
    print(f"written: {args.out / 'mpc_closed_loop.csv'}, {args.out / 'mpc_closed_loop_summary.csv'} and figures")
    return 0


def _wind(turbine: Turbine, mean: float, seed: int, duration: float, dt: float, full_field: bool) -> WindSeries | WindBox:
    """The run's wind: a PyConTurb box (``full_field``), or the rotor-effective wind of a Kaimal hub-point
    series (the plants' uniform inflow); TI :data:`TI`, ``duration`` and step ``dt`` (s)."""
    H, R = turbine.turbine.hub_height, turbine.rotor_radius
    if full_field:
        return box_from_pyconturb(mean, TI, H, R, duration, dt, seed)
    return rotor_effective(turbulence(mean, duration, seed=seed, hub_height=H, ti=TI, dt=dt), R)


if __name__ == "__main__":
    raise SystemExit(main())
