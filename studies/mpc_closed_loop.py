"""The NMPC against the gain-scheduled PI in closed loop with the full dq turbine.

Runs mean winds of 14, 16 and 20 m/s (IEC normal turbulence, TI 0.14) with seeds 1, 2 and 3,
each controller against the ``dq`` plant (EKF, persistence of the estimated wind), and writes
studies/out/mpc_closed_loop.csv (one row per run and controller), mpc_closed_loop_summary.csv
(means over the seeds, with the MPC's change against the PI), time-series figures of the first
seed at each wind, and the load bar charts. ``--fast`` runs 16 m/s, one seed, 2 s, against the
control model as the plant (smoke test).

    python studies/mpc_closed_loop.py [--fast] [--t-end S] [--out DIR]

The full study is long: each 50 ms sample of the dq plant costs about 0.1 s of integration and
the NMPC 30-100 ms (two cores shared), about 10 minutes per 120 s run and controller pair.
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from wecs_ocp import load_turbine
from wecs_ocp.mpc.closed_loop import ClosedLoopSettings, metrics, run_closed_loop
from wecs_ocp.mpc.model import control_model
from wecs_ocp.mpc.nmpc import NmpcController, NmpcSettings
from wecs_ocp.mpc.plots import plot_time_series
from wecs_ocp.wind import turbulence

OUT = Path(__file__).parent / "out"
KEYS = ["power_mean_w", "power_rms_error_w", "power_max_w", "pitch_travel_deg", "pitch_rate_std_deg_s",
        "motor_current_max_a", "tower_base_del_nm", "lss_del_nm", "blade_root_del_nm", "constraint_violation_max"]


def _mean(values: list[float]) -> float:
    """Mean over the finite values (NaN if none: the blade-root DEL of the control-model plant)."""
    v = np.asarray(values, dtype=float)
    return float(np.mean(v[np.isfinite(v)])) if np.any(np.isfinite(v)) else float("nan")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true", help="one short run against the control model (smoke test)")
    ap.add_argument("--t-end", type=float, default=120.0, help="duration of each run, s (default 120)")
    ap.add_argument("--seeds", type=int, default=3, help="turbulence seeds per wind speed, 1..N (default 3)")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    if args.seeds < 1 or not args.t_end > 0:
        ap.error("--seeds must be >= 1 and --t-end positive")
    turbine = load_turbine()
    winds, seeds = ([16.0], [1]) if args.fast else ([14.0, 16.0, 20.0], list(range(1, args.seeds + 1)))
    t_end = 2.0 if args.fast else args.t_end
    plant = "model" if args.fast else "dq"
    nmpc_settings = NmpcSettings(horizon_steps=20 if args.fast else 40, collocation_degree=2)
    settings = ClosedLoopSettings(plant=plant, estimator="ekf", preview="persistence", nmpc=nmpc_settings)
    model = control_model(turbine)
    nmpc = NmpcController(model, nmpc_settings)
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for mean in winds:
        for seed in seeds:
            wind = turbulence(mean, t_end + 1.0, seed=seed, hub_height=turbine.turbine.hub_height, ti=0.14,
                              dt=settings.sample_time)
            results = {c: run_closed_loop(turbine, wind, t_end, c, settings, model=model, nmpc=nmpc) for c in ("mpc", "pi")}
            for c, r in results.items():
                m = metrics(r)
                rows.append({"mean_wind_m_s": mean, "seed": seed, "controller": c, **m})
                print(f"{mean:5.1f} m/s seed {seed} {c:3s}: power RMS error {m['power_rms_error_w'] / 1e3:7.1f} kW, "
                      f"pitch travel {m['pitch_travel_deg']:7.1f} deg, tower DEL {m['tower_base_del_nm'] / 1e6:6.3f} MN m",
                      flush=True)
            if seed == seeds[0]:
                plot_time_series(results, args.out, stem=f"mpc_closed_loop_{mean:g}ms")
    fields = list(rows[0].keys())
    with open(args.out / "mpc_closed_loop.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields, restval="")
        w.writeheader()
        w.writerows(rows)
    with open(args.out / "mpc_closed_loop_summary.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["mean_wind_m_s", "metric", "mpc", "pi", "mpc_vs_pi_percent"])
        for mean in winds:
            for k in KEYS:
                vals = {c: _mean([r[k] for r in rows if r["mean_wind_m_s"] == mean and r["controller"] == c])
                        for c in ("mpc", "pi")}
                change = 100 * (vals["mpc"] / vals["pi"] - 1) if vals["pi"] else float("nan")
                w.writerow([mean, k, f"{vals['mpc']:.6g}", f"{vals['pi']:.6g}", f"{change:.1f}"])
    print(f"written: {args.out / 'mpc_closed_loop.csv'}, {args.out / 'mpc_closed_loop_summary.csv'} and figures")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
