"""Generate the shipped NACA 4415 polar table (a tool step: needs ``pip install -e .[polar]``, i.e. NeuralFoil).

The table is the OSU/NREL wind-tunnel measurement (Re = 1.0e6) where it exists, carried to the
blades' Reynolds number with NeuralFoil's Reynolds increment, NeuralFoil outside the measured
range, and Viterna-Corrigan (AirfoilPrep) beyond stall:

    cl(alpha) = cl_NF(alpha, Re) + [cl_meas(alpha) - cl_NF(alpha, 1e6)]     (measured alpha range)
    cd(alpha) = cd_NF(alpha, Re)                                           (no total-drag data)
    cm(alpha) = cm_NF(alpha, Re) + [cm_meas(alpha) - cm_NF(alpha, 1e6)]

The bracketed corrections are interpolated between the measured points (PCHIP) and held
constant beyond them. Data from ``--alpha-low`` to the measured stall angle (14.3 deg), then
extended to +-180 deg with cd_max from the blade's aspect ratio (AirfoilPrep, R / c(0.75 R)).

Usage::

    python tools/generate_polar.py                 # rewrites wecs_ocp/data/naca4415_polar.csv
    python tools/generate_polar.py --reynolds 1e6 --out /tmp/polar_1e6.csv
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

from wecs_ocp.model.aero.polar import Polar, cd_max_from_aspect_ratio, viterna_extend, write_polar_csv
from wecs_ocp.parameters import load_turbine

ROOT = Path(__file__).resolve().parents[1]
MEASURED = ROOT / "tests" / "data" / "naca4415_osu_re1e6.csv"
OUT = ROOT / "wecs_ocp" / "data" / "naca4415_polar.csv"
RE_MEASURED = 1.0e6
NU_AIR = 1.46e-5  # kinematic viscosity of air at 15 C, 1.225 kg/m^3 (m^2/s), ISA
N_CRIT = 9.0  # free transition in a low-turbulence tunnel (XFOIL's default)
MODEL = "xxlarge"


def blade_reynolds(v_wind: float = 13.0) -> np.ndarray:
    """Chord Reynolds number of each section at the paper's rated point (13 m/s, 50 rpm, a = 1/3)."""
    t = load_turbine()
    b = t.blade
    omega = 2 * math.pi * t.grid.frequency / t.generator.pole_pairs / t.gearbox.ratio
    w = np.hypot(v_wind * (1 - 1 / 3), omega * b.section_radius)
    return w * b.chord / NU_AIR


def read_measured(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rows = [ln.split(",") for ln in path.read_text().splitlines() if ln and not ln.startswith("#")][1:]
    a = np.array([float(r[0]) for r in rows])
    cl = np.array([float(r[1]) for r in rows])
    cm = np.array([float(r[2]) if r[2].strip() else np.nan for r in rows])
    return a, cl, cm


def main(argv: list[str] | None = None) -> int:
    import aerosandbox as asb  # tool-only dependencies
    import neuralfoil as nf

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--reynolds", type=float, default=None, help="table Reynolds number (default: median of the "
                   "blade sections at the rated point, 2 significant digits)")
    p.add_argument("--alpha-low", type=float, default=-12.0, help="lowest angle of the data range, deg")
    p.add_argument("--out", type=Path, default=OUT)
    args = p.parse_args(argv)

    re_sections = blade_reynolds()
    re_table = args.reynolds or float(f"{np.median(re_sections):.2g}")
    a_m, cl_m, cm_m = read_measured(MEASURED)
    a_stall = a_m[-1]
    alpha = np.append(np.arange(args.alpha_low, a_stall, 0.5), a_stall)

    af = asb.Airfoil("naca4415")

    def nfoil(a: np.ndarray, re: float) -> dict[str, np.ndarray]:
        return nf.get_aero_from_airfoil(af, alpha=a, Re=re, n_crit=N_CRIT, model_size=MODEL)

    at, ref = nfoil(alpha, re_table), nfoil(alpha, RE_MEASURED)
    ref_m = nfoil(a_m, RE_MEASURED)
    wide = np.arange(-12.0, 25.0, 0.25)
    ref_wide = nfoil(wide, RE_MEASURED)["CL"]
    d_cl = PchipInterpolator(a_m, cl_m - ref_m["CL"], extrapolate=False)(alpha)
    ok = np.isfinite(cm_m)
    d_cm = PchipInterpolator(a_m[ok], cm_m[ok] - ref_m["CM"][ok], extrapolate=False)(alpha)
    d_cl = np.where(alpha < a_m[0], cl_m[0] - ref_m["CL"][0], d_cl)
    d_cm = np.where(alpha < a_m[ok][0], cm_m[ok][0] - ref_m["CM"][ok][0], d_cm)
    d_cm = np.where(alpha > a_m[ok][-1], cm_m[ok][-1] - ref_m["CM"][ok][-1], d_cm)
    cl = at["CL"] + d_cl
    cd = at["CD"]
    cm = at["CM"] + d_cm

    t = load_turbine()
    r75 = 0.75 * t.rotor_radius
    c75 = float(np.interp(r75, t.blade.section_radius, t.blade.chord))
    aspect = t.rotor_radius / c75
    cd_max = cd_max_from_aspect_ratio(aspect)
    ea, ecl, ecd, ecm = viterna_extend(alpha, cl, cd, cm, cd_max)
    source = (f"NACA 4415 at Re = {re_table:.3g}: OSU/NREL measured lift and moment (Re = 1e6, NREL/TP-442-7815) "
              f"plus the NeuralFoil {nf.__version__} ({MODEL}, n_crit = {N_CRIT:g}) Reynolds increment, NeuralFoil "
              f"drag, Viterna-Corrigan (AirfoilPrep) beyond {args.alpha_low:g}..{a_stall:g} deg, "
              f"cd_max = {cd_max:.3f}")
    polar = Polar(np.radians(ea), ecl, ecd, ecm, source)
    conf = float(np.min(at["analysis_confidence"]))
    nf_err = np.interp(a_m, alpha, ref["CL"]) - cl_m
    ship_err = polar.evaluate(np.radians(a_m))[0] - cl_m
    header = [
        f"source: {source}",
        "",
        "Generated by tools/generate_polar.py; do not edit by hand. Columns: alpha_deg (deg), cl, cd, cm (quarter",
        "chord, nose up positive). Full circle -180..180 deg, periodic. Read by wecs_ocp.model.aero.load_polar.",
        "Blade sections' Reynolds numbers at the rated point (13 m/s, 50 rpm): "
        f"{', '.join(f'{r:.2g}' for r in re_sections)};",
        f"the table is at their median. NeuralFoil analysis confidence over the data range >= {conf:.2f}.",
        "Lift: measured (Re = 1e6) + [NeuralFoil(Re) - NeuralFoil(1e6)], the correction interpolated (PCHIP)",
        "between the measured points and held constant below -4.1 deg. Moment: the same with the measured cm",
        "(-4.1..10.2 deg). Drag: NeuralFoil at Re (the measurement archive lists pressure drag only).",
        f"Beyond the data: AirfoilPrep's Viterna-Corrigan, AR = R / c(0.75 R) = {aspect:.2f}, "
        "cd_max = 1.11 + 0.018 AR.",
        f"Raw NeuralFoil at Re = 1e6 vs the measured lift: max |dCL| = {np.max(np.abs(nf_err)):.3f} "
        f"(CL_max {np.max(ref_wide):.3f} at {wide[np.argmax(ref_wide)]:.2f} deg vs 1.35 at 14.3 deg).",
        f"This table (Re = {re_table:.3g}) vs the measured lift (Re = 1e6): dCL = "
        f"{', '.join(f'{e:+.3f}' for e in ship_err)} at {', '.join(f'{a:g}' for a in a_m)} deg",
        "(the Reynolds increment; at --reynolds 1e6 the table reproduces the measured points).",
    ]
    write_polar_csv(polar, args.out, header)
    sys.stdout.write(f"wrote {args.out} ({len(ea)} rows), Re = {re_table:.3g}\n")
    for h in header[-4:]:
        sys.stdout.write(h + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
