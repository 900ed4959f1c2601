"""Convergence of the blade and tower frequencies with the number of beam sections.

Writes studies/out/structural_convergence.{csv,png}: the first flap, edge and torsion
frequencies of the blade (parked and at 50 rpm) and the first two tower fore-aft frequencies
against N (multiples of 3, so the paper's sections stay whole), with the paper's N = 3 beside the
converged (N = 96) values.

    python studies/structural_convergence.py [--fast]
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from wecs_ocp import load_turbine
from wecs_ocp.model.structure.blade import blade_modes
from wecs_ocp.model.structure.tower import tower_modes

OUT = Path(__file__).parent / "out"
TRACKED = [("blade", 0.0, "blade 1st flap"), ("blade", 0.0, "blade 1st edge"), ("blade", 0.0, "blade 1st torsion"),
           ("blade", 50.0, "blade 1st flap"), ("blade", 50.0, "blade 1st edge"),
           ("tower", 0.0, "tower 1st fore-aft"), ("tower", 0.0, "tower 2nd fore-aft")]


def frequencies(turbine, n: int) -> list[float]:
    out = []
    for comp, rpm, name in TRACKED:
        r = blade_modes(turbine.blade, n, rpm) if comp == "blade" else tower_modes(turbine, n)
        out.append(float(r.frequencies_hz[r.names.index(name)]))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true", help="fewer mesh sizes (smoke test)")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    turbine = load_turbine()
    sections = [3, 6, 12, 24] if args.fast else [3, 6, 9, 12, 18, 24, 36, 48, 96]
    table = np.array([frequencies(turbine, n) for n in sections])
    ref = table[-1]
    args.out.mkdir(parents=True, exist_ok=True)
    labels = [f"{name} @ {rpm:g} rpm (Hz)" for _, rpm, name in TRACKED]
    with open(args.out / "structural_convergence.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["sections", *labels])
        for n, row in zip(sections, table, strict=True):
            w.writerow([n, *(f"{v:.6g}" for v in row)])
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    for k, label in enumerate(labels):
        ax.loglog(sections[:-1], np.abs(table[:-1, k] / ref[k] - 1) + 1e-12, marker="o", label=label)
    ax.set_xlabel("number of sections N")
    ax.set_ylabel(f"|f(N) / f(N={sections[-1]}) - 1|")
    ax.set_title("Frequency convergence of the lumped Rayleigh beams (paper: N = 3)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.savefig(args.out / "structural_convergence.png", dpi=120)
    print(f"{'mode':<40} {'N = 3':>10} {f'N = {sections[-1]}':>10} {'diff':>8}")
    for k, label in enumerate(labels):
        print(f"{label:<40} {table[0, k]:10.4f} {ref[k]:10.4f} {100 * (table[0, k] / ref[k] - 1):7.1f}%")
    print(f"written: {args.out / 'structural_convergence.csv'}, {args.out / 'structural_convergence.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
