"""Tuning of the NMPC and its EKF against the baseline: one wind and seed, several settings variants.

Each variant changes fields of :class:`~wecs_ocp.mpc.nmpc.NmpcSettings` (``nmpc.NAME=VALUE``) and
:class:`~wecs_ocp.mpc.estimator.EkfSettings` (``ekf.NAME=VALUE``) from the shipped defaults; every
variant and the turbine's baseline (the PI, or the ROSCO-like law of a variable-speed turbine) run the
same IEC turbulence (TI 0.14, rotor-effective wind) against the ``dq`` plant, the
MPC with the EKF and persistence of its wind estimate. Writes studies/out/mpc_tuning.csv and prints
the power RMS error, pitch travel and tower-base DEL of each against the baseline's.

    python studies/mpc_tuning.py [--wind V] [--turbine T] [--seed 1] [--t-end 60] [--sections N]
                                 [--variant LABEL:KEY=VALUE,...] [--out DIR]
    python studies/mpc_tuning.py --power-limit-sweep   # the sweep of docs/mpc.md, "Tuning", about 50 CPU-min

Without ``--variant`` or ``--power-limit-sweep`` it runs the shipped defaults and the baseline. ``--fast``: 2 s
against the control model as the plant (smoke test).
"""
from __future__ import annotations

import argparse
import csv
from dataclasses import fields, replace
from pathlib import Path

from wecs_ocp import load_turbine
from wecs_ocp.linear.surface import reference_wind
from wecs_ocp.mpc.closed_loop import ClosedLoopSettings, metrics, run_closed_loop
from wecs_ocp.mpc.model import control_model
from wecs_ocp.wind import rotor_effective, turbulence

OUT = Path(__file__).parent / "out"
#: the sweep of docs/mpc.md ("Tuning"): variants of the soft power limit at 1.1 x rated (w_power 1,
#: w_tower 1e-2, the EKF's wind step 0.02 m/s per sample) towards the shipped defaults
POWER_LIMIT_SWEEP = [
    "limit 1.1:nmpc.power_margin=0.1,nmpc.w_power=1,nmpc.w_tower=0.01,ekf.wind_std=0.02",
    "tower x10:nmpc.power_margin=0.1,nmpc.w_power=1,nmpc.w_tower=0.1,ekf.wind_std=0.02",
    "tower x100:nmpc.power_margin=0.1,nmpc.w_power=1,nmpc.w_tower=1,ekf.wind_std=0.02",
    "voltage move x100:nmpc.power_margin=0.1,nmpc.w_power=1,nmpc.w_tower=0.01,nmpc.w_voltage_move=1,ekf.wind_std=0.02",
    "limit 1.3:nmpc.power_margin=0.3,nmpc.w_power=1,nmpc.w_tower=0.01,ekf.wind_std=0.02",
    "limit 1.3, power x3:nmpc.power_margin=0.3,nmpc.w_power=3,nmpc.w_tower=0.01,ekf.wind_std=0.02",
    "limit 1.3, power x10:nmpc.power_margin=0.3,nmpc.w_power=10,nmpc.w_tower=0.01,ekf.wind_std=0.02",
    "limit 1.3, power x30:nmpc.power_margin=0.3,nmpc.w_power=30,nmpc.w_tower=0.01,ekf.wind_std=0.02",
    "limit 1.3, power x10, wind 0.04:nmpc.power_margin=0.3,nmpc.w_power=10,nmpc.w_tower=0.01,ekf.wind_std=0.04",
    "... tower 0.1:nmpc.power_margin=0.3,nmpc.w_power=10,nmpc.w_tower=0.1,ekf.wind_std=0.04",
    "... tower 0.3:nmpc.power_margin=0.3,nmpc.w_power=10,nmpc.w_tower=0.3,ekf.wind_std=0.04",
    "... tower 0.3, wind 0.06:nmpc.power_margin=0.3,nmpc.w_power=10,nmpc.w_tower=0.3,ekf.wind_std=0.06",
]


def parse_variant(text: str) -> tuple[str, dict[str, float], dict[str, float]]:
    """``LABEL:nmpc.NAME=VALUE,ekf.NAME=VALUE`` -> (label, NmpcSettings changes, EkfSettings changes)."""
    from wecs_ocp.mpc.estimator import EkfSettings
    from wecs_ocp.mpc.nmpc import NmpcSettings
    label, _, body = text.partition(":")
    known = {"nmpc": {f.name: f.type for f in fields(NmpcSettings)}, "ekf": {f.name: f.type for f in fields(EkfSettings)}}
    cast = {"int": int, "bool": lambda v: bool(float(v))}
    changes: dict[str, dict[str, float]] = {"nmpc": {}, "ekf": {}}
    for item in filter(None, body.split(",")):
        key, eq, value = item.partition("=")
        group, _, name = key.strip().partition(".")
        if not eq or group not in known or name not in known[group]:
            raise ValueError(f"--variant '{text}': '{item}' is not GROUP.NAME=VALUE with GROUP nmpc or ekf and NAME a "
                             f"field of its settings (nmpc: {', '.join(sorted(known['nmpc']))}; "
                             f"ekf: {', '.join(sorted(known['ekf']))})")
        try:
            changes[group][name] = cast.get(known[group][name], float)(value)   # whole numbers for int fields
        except ValueError:
            raise ValueError(f"--variant '{text}': the value of {key} must be a number, got '{value}'") from None
    return label.strip() or "default", changes["nmpc"], changes["ekf"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wind", type=float, default=None,
                    help="mean hub-height wind, m/s (default: the turbine's reference wind, 16 for the paper's)")
    ap.add_argument("--turbine", default=None, help="a shipped turbine or a turbine file (default: the paper's)")
    ap.add_argument("--seed", type=int, default=1, help="turbulence seed (default 1)")
    ap.add_argument("--t-end", type=float, default=60.0, help="duration, s (default 60)")
    ap.add_argument("--variant", action="append", default=[], metavar="LABEL:KEY=VALUE,...",
                    help="a settings variant (repeatable), e.g. 'fast wind:ekf.wind_std=0.04,nmpc.w_power=10'")
    ap.add_argument("--power-limit-sweep", action="store_true",
                    help="run the sweep of the soft power limit and the weights (docs/mpc.md, 'Tuning')")
    ap.add_argument("--sections", type=int, default=None, help="blade sections of the dq plant (default the file's)")
    ap.add_argument("--fast", action="store_true", help="2 s against the control model (smoke test)")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    try:
        chosen = (POWER_LIMIT_SWEEP if args.power_limit_sweep else []) + args.variant
        variants = [parse_variant(v) for v in chosen] or [("default", {}, {})]
    except ValueError as exc:
        ap.error(str(exc))
    if not (args.t_end > 0 and (args.wind is None or args.wind > 0)):
        ap.error("--t-end and --wind must be positive")
    if args.sections is not None and args.sections < 1:
        ap.error(f"--sections must be at least 1, got {args.sections}")
    turbine = load_turbine(args.turbine)
    model = control_model(turbine)
    args.wind = reference_wind(turbine) if args.wind is None else args.wind
    t_end = 2.0 if args.fast else args.t_end
    base = ClosedLoopSettings(plant="model" if args.fast else "dq", plant_sections=args.sections)
    if args.fast:
        base = replace(base, nmpc=replace(base.nmpc, horizon_steps=10, collocation_degree=2))
    wind = rotor_effective(turbulence(args.wind, t_end + 1.0, seed=args.seed, hub_height=turbine.turbine.hub_height,
                                      ti=0.14, dt=base.sample_time), turbine.rotor_radius)
    rows = []
    baseline = run_closed_loop(turbine, wind, t_end, "baseline", base, model=model)
    pi = metrics(baseline)
    rows.append({"label": baseline.controller, "changes": "", **pi})
    for label, nm, ek in variants:
        s = replace(base, nmpc=replace(base.nmpc, **nm), ekf=replace(base.ekf, **ek))
        m = metrics(run_closed_loop(turbine, wind, t_end, "mpc", s, model=model))
        rows.append({"label": label, "changes": " ".join(f"{k}={v:g}" for k, v in {**nm, **ek}.items()), **m})
    args.out.mkdir(parents=True, exist_ok=True)
    table = args.out / "mpc_tuning.csv"
    with open(table, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(dict.fromkeys(k for r in rows for k in r)), restval="")
        w.writeheader()
        w.writerows(rows)
    print(f"{args.wind:g} m/s, seed {args.seed}, {t_end:g} s, plant {base.plant}; change against the {baseline.controller}")
    print(f"{'variant':45s} {'power RMS err (kW)':>20s} {'pitch travel (deg)':>20s} {'tower DEL (MN m)':>20s}")
    for r in rows:
        cells = []
        for k, scale in (("power_rms_error_w", 1e-3), ("pitch_travel_deg", 1.0), ("tower_base_del_nm", 1e-6)):
            change = "" if r is rows[0] or not pi[k] else f" ({100 * (r[k] / pi[k] - 1):+.0f} %)"
            cells.append(f"{r[k] * scale:.3g}{change}")
        print(f"{r['label']:45s} {cells[0]:>20s} {cells[1]:>20s} {cells[2]:>20s}")
    print(f"written: {table}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
