"""Aerodynamic damping of the first modes: the controlled turbine in air against its structure in vacuum.

For each turbine and wind speed the scheduled operating point is trimmed, linearised, transformed
by MBC3 and its modes named (as ``wecs-ocp campbell --wind``). The same structure without
aerodynamic loads (``aero="none"``, :func:`~wecs_ocp.linear.campbell.structural_model`) is then
trimmed at the same pitch and rotor speed:

- a fixed-speed (induction-generator) turbine keeps its generator on the grid, which holds the rotor
  at its synchronous speed less the motoring slip (50.00 against 50.05 rpm at 13 m/s on
  khaouch2016_consistent): drivetrain and generator are in both models;
- a variable-speed turbine has no equilibrium at its operating speed without the aerodynamic torque,
  so its rotor speed is prescribed (:func:`~wecs_ocp.linear.campbell.campbell_rotor_speed` with
  ``structural=True`` and ``generator="free"``: the torque command held, as OpenFAST linearises).

For each mode family (1st flap collective, BW, FW; 1st edge collective, BW, FW; 1st tower fore-aft and
side-side; 1st drivetrain torsion) it reports the natural frequency (Hz), the damping ratio
zeta = -Re(lambda) / |lambda|, the logarithmic decrement delta = 2 pi zeta / sqrt(1 - zeta^2) (the
decay per damped period, as HAWCStab2 reports it) and the decay rate sigma = -Re(lambda) (1/s), in
air and in vacuum, and the aerodynamic parts zeta_aero = zeta - zeta_structural (the way the field
quotes aerodynamic damping), delta_aero and sigma_aero. The decay rate is the same in the rotating
and the fixed frame; the damping ratio and the log decrement of a whirling mode are those of its
fixed-frame frequency (a BW mode close to 1P has a small fixed-frame frequency and so a large damping
ratio for the same decay rate). ``mac`` is the MAC of the two modes' shapes over the states common to
both models (an aerodynamic mode shape differs from the structural one where the damping is large).

    python studies/aero_damping.py [--turbine T ...] [--wind V ...] [--out FILE.csv] [--json] [--plot FILE]

``--out`` names the CSV (a directory: ``aero_damping.csv`` in it); the table goes to stdout, as JSON
with ``--json``; progress goes to stderr. ``--fast``: khaouch2016_consistent at 13 m/s only.
"""

import argparse
import csv
import json
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment

from wecs_ocp import load_turbine
from wecs_ocp.errors import TrimError
from wecs_ocp.linear.campbell import campbell_rotor_speed, structural_model
from wecs_ocp.linear.linearize import linearize
from wecs_ocp.linear.mbc import mbc3
from wecs_ocp.linear.modal import ModalAnalysis, modal_analysis, track_modes
from wecs_ocp.linear.surface import preset_model
from wecs_ocp.linear.trim import OperatingPoint, operating_point, steady_state
from wecs_ocp.model.turbine import KINEMATIC_PITCH_KINDS, TurbineModel
from wecs_ocp.parameters import Turbine

RPM = 30.0 / np.pi
TURBINES = ("khaouch2016_consistent", "nrel5mw")
WINDS = (8.0, 13.0, 18.0)
MODES = ("1st flap collective", "1st flap BW", "1st flap FW", "1st edge collective", "1st edge BW", "1st edge FW",
         "1st tower fore-aft", "1st tower side-side", "1st drivetrain torsion")
#: Modes kept up to this damping ratio: every oscillatory mode (the Campbell sweep's 0.95 would drop the
#: 1st flap BW of khaouch2016_consistent, 94.8 % at 13 m/s).
MAX_DAMPING = 0.9999
#: Least MAC (-) of a mode in air and its structural mode: the state-vector MAC of a heavily damped mode is low
#: (0.37-0.43 for the 1st flap modes of khaouch2016_consistent, damping ratio 50-95 %, against 0.87-1.00 for the
#: edge and side-side modes), since its velocities lag its displacements by another phase, and 0.22-0.24 for its
#: tower fore-aft, which the air mixes with the collective flap at the same frequency.
MIN_MAC = 0.1


@dataclass(frozen=True)
class ModeDamping:
    """One structural mode at one operating point and the mode in air that continues it (:func:`counterparts`).

    Frequencies (Hz) are natural frequencies; damping ratios and log decrements (-); decay rates (1/s);
    the ``_aero`` values are air less vacuum; ``mac`` (-) the MAC of the two shapes on their common states.
    """

    turbine: str
    wind_m_s: float
    rotor_speed_rpm: float
    pitch_deg: float
    mode: str
    frequency_hz: float
    damping_ratio: float
    log_decrement: float
    decay_rate_1_s: float
    rotor_speed_structural_rpm: float
    frequency_structural_hz: float
    damping_ratio_structural: float
    log_decrement_structural: float
    decay_rate_structural_1_s: float
    damping_ratio_aero: float
    log_decrement_aero: float
    decay_rate_aero_1_s: float
    mac: float


def log_decrement(zeta: float) -> float:
    """Logarithmic decrement (-) of a damping ratio: ln(x_n / x_{n+1}) over one damped period,
    2 pi zeta / sqrt(1 - zeta^2) (inf for zeta >= 1, NaN for NaN)."""
    if not np.isfinite(zeta):
        return math.nan
    return math.inf if zeta >= 1.0 else 2.0 * math.pi * zeta / math.sqrt(1.0 - zeta * zeta)


def model_of(turbine: Turbine) -> TurbineModel:
    """The turbine's reference model (preset dq) with the pitch commands ``wecs-ocp campbell`` uses."""
    pitch_input = "angle" if turbine.pitch.kind in KINEMATIC_PITCH_KINDS else "voltage"
    return preset_model(turbine, "dq", pitch_input=pitch_input)


def named_modes(op: OperatingPoint) -> ModalAnalysis:
    """The MBC3 modes of an operating point, named as one Campbell point: oscillatory, below
    :data:`MAX_DAMPING`, without the MBC3 images at exactly 1P of real rotating-frame modes."""
    omega = op.value(op.model.signals["rotor_speed"])
    a = modal_analysis(mbc3(linearize(op, outputs=[]), 0.0, omega), rotor_speed_rpm=omega * RPM, wind_m_s=op.wind)
    p1 = omega * RPM / 60.0
    keep = [k for k, m in enumerate(a.modes) if m.damping_ratio <= MAX_DAMPING
            and not (m.family.endswith(("BW", "FW")) and abs(m.damped_frequency_hz - p1) < 1e-6 * max(1.0, p1))]
    return track_modes([a.subset(keep)])[0][0]


def structural_modes(model: TurbineModel, op: OperatingPoint) -> ModalAnalysis:
    """The modes of the structure in vacuum at the pitch and rotor speed of ``op`` (module docstring)."""
    if model.turbine.generator.kind == "variable-speed":
        rpm = op.value(model.signals["rotor_speed"]) * RPM
        return campbell_rotor_speed(model, [rpm], pitch=op.pitch, structural=True, generator="free",
                                    max_damping=MAX_DAMPING).points[0]
    return named_modes(steady_state(structural_model(model), op.wind, op.pitch))


def _common(a: ModalAnalysis, b: ModalAnalysis) -> tuple[list[int], list[int]]:
    """Positions in ``a`` and in ``b`` of the states both models have (by name)."""
    common = sorted(set(a.state_names) & set(b.state_names))
    return ([list(a.state_names).index(n) for n in common], [list(b.state_names).index(n) for n in common])


def shape_mac(u: np.ndarray, v: np.ndarray) -> float:
    """MAC (-) of two complex shapes, the larger of MAC(u, v) and MAC(u, conj v) (a BW mode below 1P
    is kept as its conjugate)."""
    den = float(np.vdot(u, u).real * np.vdot(v, v).real)
    return max(abs(np.vdot(u, w)) ** 2 for w in (v, np.conj(v))) / den if den > 0 else math.nan


def counterparts(air: ModalAnalysis, vacuum: ModalAnalysis) -> dict[str, tuple[int, float]]:
    """For each mode of ``vacuum`` (by name), the mode of ``air`` it continues and their MAC: within
    each family an optimal assignment on the MAC of the unit-free shape vectors
    (:attr:`~wecs_ocp.linear.modal.ModalAnalysis.mac_vectors`) over the common states, pairs with
    MAC >= :data:`MIN_MAC` only. A structural mode that the aerodynamics make overdamped has no
    oscillatory counterpart and is left out (its name would otherwise pass to the next mode)."""
    ia, ib = _common(air, vacuum)
    out: dict[str, tuple[int, float]] = {}
    for family in {m.family for m in vacuum.modes}:
        vs = [j for j, m in enumerate(vacuum.modes) if m.family == family]
        av = [i for i, m in enumerate(air.modes) if m.family == family]
        if not av:
            continue
        M = np.array([[shape_mac(air.mac_vectors[ia, i], vacuum.mac_vectors[ib, j]) for i in av] for j in vs])
        for r, c in zip(*linear_sum_assignment(-np.nan_to_num(M)), strict=True):
            if M[r, c] >= MIN_MAC:
                out[vacuum.modes[vs[r]].name] = (av[c], float(M[r, c]))
    return out


def compare(turbine: str, op: OperatingPoint, air: ModalAnalysis, vacuum: ModalAnalysis,
            modes: Sequence[str] = MODES) -> list[ModeDamping]:
    """One :class:`ModeDamping` per structural mode of ``modes`` with a counterpart in air
    (:func:`counterparts`), named as the structure's mode."""
    rows = []
    pairs = counterparts(air, vacuum)
    for name in modes:
        if name not in pairs:
            continue
        (i, mac), s = pairs[name], vacuum.mode(name)
        m, sigma, sig_s = air.modes[i], -air.modes[i].eigenvalue.real, -s.eigenvalue.real
        rows.append(ModeDamping(
            turbine=turbine, wind_m_s=op.wind, rotor_speed_rpm=air.rotor_speed_rpm, pitch_deg=math.degrees(op.pitch),
            mode=name, frequency_hz=m.frequency_hz, damping_ratio=m.damping_ratio,
            log_decrement=log_decrement(m.damping_ratio), decay_rate_1_s=sigma,
            rotor_speed_structural_rpm=vacuum.rotor_speed_rpm, frequency_structural_hz=s.frequency_hz,
            damping_ratio_structural=s.damping_ratio, log_decrement_structural=log_decrement(s.damping_ratio),
            decay_rate_structural_1_s=sig_s, damping_ratio_aero=m.damping_ratio - s.damping_ratio,
            log_decrement_aero=log_decrement(m.damping_ratio) - log_decrement(s.damping_ratio),
            decay_rate_aero_1_s=sigma - sig_s, mac=mac))
    return rows


def aero_damping(turbine: Turbine, winds: Sequence[float], name: str | None = None,
                 progress: Callable[[str], None] | None = None) -> list[ModeDamping]:
    """The table of :func:`compare` at each wind (m/s) for one turbine; ``progress(text)`` after each point."""
    model = model_of(turbine)
    rows: list[ModeDamping] = []
    op = None
    for w in winds:
        try:
            op = operating_point(model, float(w))
        except TrimError:   # from the last point: above rated, the rated-power trim continued from it
            if op is None:
                raise
            op = operating_point(model, float(w), guess=op)
        rows += compare(name or turbine.name, op, named_modes(op), structural_modes(model, op))
        if progress:
            progress(f"{name or turbine.name}: {w:g} m/s done")
    return rows


def _cell(v: object) -> str:
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def write_csv(rows: Sequence[ModeDamping], path: Path) -> Path:
    """The table, one row per turbine, wind and mode (the :class:`ModeDamping` fields as columns)."""
    fields = list(ModeDamping.__dataclass_fields__)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(fields)
        for r in rows:
            w.writerow([_cell(getattr(r, k)) for k in fields])
    return path


def _json_value(v: object) -> object:
    return None if isinstance(v, float) and not math.isfinite(v) else v


def to_json(rows: Sequence[ModeDamping]) -> dict[str, object]:
    """{"modes": MODES, "rows": [ModeDamping fields, NaN and inf as null]}."""
    return {"modes": list(MODES), "rows": [{k: _json_value(v) for k, v in asdict(r).items()} for r in rows]}


def figure(rows: Sequence[ModeDamping]):   # -> matplotlib Figure
    """Per turbine: the aerodynamic damping ratio (%) of each mode, one bar per wind speed."""
    from matplotlib.figure import Figure
    turbines = list(dict.fromkeys(r.turbine for r in rows))
    fig = Figure(figsize=(10, 3.4 * len(turbines)))
    axes = np.atleast_1d(fig.subplots(len(turbines), 1, squeeze=False)[:, 0])
    for ax, t in zip(axes, turbines, strict=True):
        mine = [r for r in rows if r.turbine == t]
        winds = list(dict.fromkeys(r.wind_m_s for r in mine))
        x = np.arange(len(MODES))
        for k, w in enumerate(winds):
            z = {r.mode: r.damping_ratio_aero for r in mine if r.wind_m_s == w}
            ax.bar(x + (k - (len(winds) - 1) / 2) * 0.8 / len(winds), [100 * z.get(m, np.nan) for m in MODES],
                   0.8 / len(winds), label=f"{w:g} m/s")
        ax.set_xticks(x, [m.removeprefix("1st ") for m in MODES], rotation=20, fontsize=8)
        ax.set_yscale("symlog", linthresh=1.0)   # linear below 1 % of critical, where the edge and side-side values lie
        ax.set_ylabel("zeta_aero (%)")
        ax.set_title(f"{t}: aerodynamic damping ratio, zeta in air - zeta in vacuum")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def markdown(rows: Sequence[ModeDamping]) -> str:
    """The tables of ``docs/aero-damping.md``: per turbine its operating points, then per mode and wind
    f (Hz), zeta, delta, zeta_s and zeta_aero (all but f in %); "overdamped in air" where a structural
    mode has no counterpart."""
    out = []
    for t in dict.fromkeys(r.turbine for r in rows):
        mine = [r for r in rows if r.turbine == t]
        winds = list(dict.fromkeys(r.wind_m_s for r in mine))
        ops = {r.wind_m_s: r for r in mine}
        out += [f"#### {t}", "", "Operating points: " + "; ".join(
            f"{w:g} m/s: {ops[w].rotor_speed_rpm:.2f} rpm, pitch {ops[w].pitch_deg:.2f} deg" for w in winds) + ".", "",
            "| mode | " + " | ".join(f"{w:g} m/s: f (Hz), zeta, delta, zeta_s, zeta_aero" for w in winds) + " |",
            "|---|" + "---|" * len(winds)]
        for mode in MODES:
            cells = []
            for w in winds:
                r = next((r for r in mine if r.wind_m_s == w and r.mode == mode), None)
                cells.append("overdamped in air" if r is None else
                             f"{r.frequency_hz:.3f}, {100 * r.damping_ratio:.2f}, {100 * r.log_decrement:.1f}, "
                             f"{100 * r.damping_ratio_structural:.2f}, **{100 * r.damping_ratio_aero:.2f}**")
            out.append(f"| {mode} | " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def _out_path(out: Path | None) -> Path | None:
    if out is None:
        return None
    if out.is_dir():
        return out / "aero_damping.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--turbine", nargs="+", default=list(TURBINES), help="shipped turbines or turbine files")
    ap.add_argument("--wind", nargs="+", type=float, default=list(WINDS), help="wind speeds (m/s)")
    ap.add_argument("--out", type=Path, default=None, help="the CSV table (a directory: aero_damping.csv in it)")
    ap.add_argument("--json", action="store_true", help="the table as JSON on stdout")
    ap.add_argument("--plot", type=Path, default=None, help="bar chart of the aerodynamic damping ratios")
    ap.add_argument("--fast", action="store_true", help="khaouch2016_consistent at 13 m/s (smoke test)")
    ap.add_argument("--markdown", action="store_true", help="the tables of docs/aero-damping.md on stdout")
    args = ap.parse_args(argv)
    if args.fast:
        args.turbine, args.wind = ["khaouch2016_consistent"], [13.0]
    if min(args.wind) <= 0:
        ap.error(f"--wind: wind speeds must be > 0 m/s, got {args.wind}")
    rows: list[ModeDamping] = []
    for t in args.turbine:
        try:
            rows += aero_damping(load_turbine(t), args.wind, name=t, progress=lambda s: print(s, file=sys.stderr))
        except TrimError as exc:
            print(f"aero_damping: {t}: {exc}", file=sys.stderr)
            return 1
    out = _out_path(args.out)
    if out is not None:
        write_csv(rows, out)
        print(f"table written to {out}", file=sys.stderr)
    if args.plot is not None:
        figure(rows).savefig(args.plot, dpi=120, bbox_inches="tight")
        print(f"figure written to {args.plot}", file=sys.stderr)
    if args.json:
        print(json.dumps(to_json(rows), indent=1))
    elif args.markdown:
        print(markdown(rows))
    else:
        for r in rows:
            print(f"{r.turbine:<24} {r.wind_m_s:5.1f} m/s {r.mode:<24} {r.frequency_hz:7.3f} Hz"
                  f"  zeta {100 * r.damping_ratio:6.2f} %  structural {100 * r.damping_ratio_structural:6.2f} %"
                  f"  aero {100 * r.damping_ratio_aero:6.2f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
