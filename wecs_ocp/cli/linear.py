"""``wecs-ocp trim``, ``linearize``, ``campbell`` and ``power-curve``: steady operating points,
linear models, Campbell diagrams and the power curve of the assembled turbine."""
from __future__ import annotations

import argparse
import math

import numpy as np

from ..errors import ParameterError, TrimError
from ..files import output_file
from ..linear.surface import preset_model
from ..model.turbine import KINEMATIC_PITCH_KINDS, PRESETS, TurbineModel
from ..parameters import Turbine, with_changes
from .common import (
    add_json,
    add_plot,
    add_quiet,
    add_turbine,
    emit_json,
    parse_range,
    plot_path,
    progress,
    save_figure,
    turbine_from,
)

RPM = 30.0 / math.pi


def _add_model(p: argparse.ArgumentParser, pitch_input: str) -> None:
    p.add_argument("--preset", choices=[k for k in PRESETS], default="dq", help="model preset (default dq, the reference)")
    p.add_argument("--sections", type=int, default=None, metavar="N", help="beam sections (default: the turbine file's)")
    p.add_argument("--pitch-input", choices=("angle", "voltage"), default=None,
                   help=f"pitch commands: servo angle references or motor voltages (default {pitch_input}; angle for "
                        "a second-order or ideal pitch actuator, which has no motor)")
    p.add_argument("--gravity", action=argparse.BooleanOptionalAction, default=None,
                   help="the weight of the blade sections as they turn (default: the turbine file's "
                        "environment.gravity; --no-gravity as ElastoDyn's blade modes, which carry none)")
    p.set_defaults(default_pitch_input=pitch_input)
    add_turbine(p)


def _add_point(p: argparse.ArgumentParser) -> None:
    p.add_argument("--wind", type=float, required=True, metavar="M_S", help="hub-height wind speed (m/s)")
    p.add_argument("--pitch", type=float, default=None, metavar="DEG",
                   help="collective pitch (deg); default: scheduled (0 below rated, rated power above)")
    p.add_argument("--power", type=float, default=None, metavar="W",
                   help="electrical power target (W): the pitch is solved for")


def _model(args: argparse.Namespace, turbine: Turbine | None = None) -> TurbineModel:
    if args.sections is not None and args.sections < 1:
        raise ParameterError(f"--sections must be a positive whole number, got {args.sections}")
    turbine = turbine or turbine_from(args)
    if args.gravity is not None:
        turbine = with_changes(turbine, environment={"gravity": args.gravity})
    pitch_input = args.pitch_input or ("angle" if turbine.pitch.kind in KINEMATIC_PITCH_KINDS else args.default_pitch_input)
    return preset_model(turbine, args.preset, sections=args.sections, pitch_input=pitch_input)


def _check_point(args: argparse.Namespace, turbine: Turbine) -> None:
    """--wind, --pitch and --power checked against each other and the turbine, before any model is built."""
    if not (np.isfinite(args.wind) and args.wind > 0):
        raise ParameterError(f"--wind must be > 0 m/s, got {args.wind}")
    if args.pitch is not None and args.power is not None:
        raise ParameterError("give --pitch or --power, not both")
    lo, hi = np.degrees(turbine.pitch.pitch_min), np.degrees(turbine.pitch.pitch_max)
    if args.pitch is not None and not (np.isfinite(args.pitch) and lo <= args.pitch <= hi):
        raise ParameterError(f"--pitch {args.pitch:g}: outside the pitch range of the turbine, {lo:.3g} to {hi:.3g} deg "
                             "(pitch_min, pitch_max of its file); give a pitch in that range, or leave --pitch out "
                             "for the scheduled pitch")
    if args.power is not None and not (np.isfinite(args.power) and args.power > 0):
        raise ParameterError(f"--power must be > 0 W, got {args.power:g}")


def trim_failure(exc: TrimError, where: str, hint: str = "Try a --wind or --pitch closer to a point that converges, "
                 "or leave out --pitch and --power for the scheduled pitch") -> TrimError:
    """A failed trim said in the CLI's words (options, not Python calls)."""
    residuals = getattr(exc, "residuals", {})
    status = getattr(exc, "status", None)
    listed = ", ".join(f"{n} ({v:.3g})" for n, v in list(residuals.items())[:3])
    detail = f"Newton stopped ({status}); largest residuals: {listed}" if status else str(exc)
    return TrimError(f"no steady state {where}: {detail}. {hint}")


def _trim(args: argparse.Namespace, model: TurbineModel):   # -> OperatingPoint
    from ..linear.trim import TrimFailure, operating_point, steady_state
    where = f"at --wind {args.wind:g} m/s"
    if model.turbine.generator.kind == "variable-speed" and (args.pitch is not None or args.power is not None):
        raise ParameterError(f"--pitch and --power set the paper turbine's trim; {model.turbine.name}'s operating point "
                             "is the one its control law holds (torque law, speed limits, the pitch above rated): leave "
                             "them out")
    try:
        if args.power is not None:
            fine = steady_state(model, args.wind, 0.0)
            allowed = fine.value(model.signals["electrical_power"])
            if allowed < args.power:
                raise ParameterError(f"--power {args.power:.3g} W: at --wind {args.wind:g} m/s the wind allows at most "
                                     f"{allowed / 1e3:.3g} kW (the trim at fine pitch, 0 deg); give a smaller --power "
                                     "or a larger --wind")
            return steady_state(model, args.wind, fine.pitch, power=args.power, guess=fine)
        if args.pitch is not None:
            return steady_state(model, args.wind, np.radians(args.pitch))
        return operating_point(model, args.wind)
    except TrimFailure as exc:
        pitch = f", --pitch {args.pitch:g} deg" if args.pitch is not None else ""
        power = f", --power {args.power:.3g} W" if args.power is not None else ""
        raise trim_failure(exc, where + pitch + power) from None


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("trim", help="steady operating point of the turbine at a wind speed",
                       description="Trim: the steady state of the assembled turbine (Newton with exact Jacobians). "
                                   "Pitch 0 below rated power; above it the pitch that holds the rated power.")
    _add_point(p)
    _add_model(p, "angle")
    add_json(p)
    p.set_defaults(handler=run_trim)

    p = sub.add_parser("linearize", help="linear state-space model at an operating point",
                       description="Exact Jacobians at the trim into a labelled state-space model "
                                   "(inputs: wind, pitch-motor voltages, grid voltage).")
    _add_point(p)
    _add_model(p, "voltage")
    p.add_argument("--out", metavar="FILE", default=None,
                   help="write the model to FILE (.npz or .mat), with its operating point (meta: pitch in rad, "
                        "pitch_deg in deg)")
    p.add_argument("--mbc", action="store_true", help="apply the multi-blade (Coleman) transform MBC3")
    add_json(p)
    p.set_defaults(handler=run_linearize)

    p = sub.add_parser("campbell", help="Campbell diagram over wind speed or rotor speed",
                       description="Trim, linearise, MBC3 and modal analysis at each point; modes tracked by MAC "
                                   "and named. The rotor-speed sweep prescribes the speed with the generator "
                                   "decoupled, at a small wind (--at-wind), or with --structural without "
                                   "aerodynamics (the structural Campbell diagram).")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--wind", metavar="A:B:STEP", help="wind speeds (m/s)")
    g.add_argument("--rotor-speed", metavar="A:B:STEP", help="rotor speeds (rpm), 0 = parked")
    p.add_argument("--at-wind", type=float, default=None, metavar="M_S",
                   help="wind of the rotor-speed sweep (m/s, default 0.01: still air; the BEM needs > 0)")
    p.add_argument("--structural", action="store_true",
                   help="the structural Campbell diagram of the rotor-speed sweep: no aerodynamic loads (the "
                        "structure in vacuum, as HAWCStab2's structural Campbell or OpenFAST's with AeroDyn off)")
    p.add_argument("--generator", choices=("free", "held"), default=None,
                   help="a variable-speed turbine's generator in the rotor-speed sweep: free (the torque command held, "
                        "as OpenFAST linearises; the default) or held (the generator speed held); the induction "
                        "turbine's sweep decouples the generator")
    p.add_argument("--max-frequency", type=float, default=8.0, metavar="HZ",
                   help="upper end of the plot and of the text listing (Hz, default 8)")
    p.add_argument("--csv", metavar="FILE.csv", default=None, help="write the table (one row per point and mode) as CSV")
    _add_model(p, "voltage")
    add_json(p)
    add_plot(p, "the Campbell diagram")
    add_quiet(p)
    p.set_defaults(handler=run_campbell)

    p = sub.add_parser("power-curve", help="steady power curve and annual energy (Rayleigh wind)",
                       description="Scheduled trims over wind speed: electrical power, Cp, thrust, pitch, rotor "
                                   "speed, and the AEP for a Rayleigh distribution of the mean wind.")
    p.add_argument("--wind", default="3:25:0.5", metavar="A:B:STEP", help="wind speeds (m/s, default 3:25:0.5)")
    p.add_argument("--mean-wind", type=float, default=7.5, metavar="M_S", help="Rayleigh mean wind (m/s, default 7.5)")
    _add_model(p, "angle")
    add_json(p)
    add_plot(p, "the power curve")
    add_quiet(p)
    p.set_defaults(handler=run_power_curve)


def trim_summary(op, model: TurbineModel) -> dict:   # (OperatingPoint, ...) -> dict
    """The trim's summary with the speeds also in rpm and the tower-top fore-aft deflection (m)."""
    s = op.summary()
    s["rotor_speed_rpm"] = s["rotor_speed_rad_s"] * RPM
    s["generator_speed_rpm"] = s["generator_speed_rad_s"] * RPM
    top = model.signals.get("tower_top_fa")
    s["tower_top_deflection_m"] = op.value(top) if top is not None else None
    return s


def run_trim(args: argparse.Namespace) -> int:
    turbine = turbine_from(args)
    _check_point(args, turbine)
    model = _model(args, turbine)
    s = trim_summary(_trim(args, model), model)
    if args.json:
        emit_json(s)
        return 0
    print(f"trim of {model.dae.name} at {s['wind_m_s']:g} m/s (residual {s['residual_norm']:.2e})")
    rows = [("rotor speed", s["rotor_speed_rad_s"], f"rad/s  ({s['rotor_speed_rpm']:.2f} rpm)"),
            ("generator speed", s["generator_speed_rad_s"], f"rad/s  ({s['generator_speed_rpm']:.1f} rpm)"),
            ("slip", 100 * s["slip"] if s["slip"] is not None else math.nan, "%"), ("pitch", s["pitch_deg"], "deg"),
            ("LSS torque", s["lss_torque_nm"] / 1e3, "kN m"),
            ("HSS torque", s["hss_torque_nm"] / 1e3, "kN m"), ("aerodynamic power", s["aero_power_w"] / 1e3, "kW"),
            ("electrical power", s["electrical_power_w"] / 1e3, "kW"), ("thrust", s["thrust_n"] / 1e3, "kN"),
            ("Cp", s["cp"], "-"), ("tip-speed ratio", s["tsr"], "-")]
    if s["tower_top_deflection_m"] is not None:
        rows.append(("tower-top deflection", 1e3 * s["tower_top_deflection_m"], "mm (fore-aft)"))
    for label, value, unit in rows:
        print(f"  {label:<20} {value:12.4f} {unit}")
    print("  axial induction     " + " ".join(f"{a:.3f}" for a in s["axial_induction"]))
    return 0


def run_linearize(args: argparse.Namespace) -> int:
    from ..linear.linearize import linearize, operating_values, save_linear
    from ..linear.mbc import mbc3
    if args.out and not args.out.lower().endswith((".npz", ".mat")):
        raise ParameterError(f"--out {args.out}: expected a .npz or .mat file name (NumPy or MATLAB)")
    out = output_file(args.out, "--out", (".npz", ".mat")) if args.out else None
    turbine = turbine_from(args)
    _check_point(args, turbine)
    if args.mbc and not PRESETS[args.preset].flexible_rotor:
        raise ParameterError(f"--mbc applies to presets with per-blade states (dq, paper), not --preset {args.preset}")
    model = _model(args, turbine)
    op = _trim(args, model)
    lin = linearize(op)
    values = operating_values(op, lin)
    values["pitch_deg"] = float(np.degrees(op.pitch))
    values["rotor_speed_rpm"] = float(values["rotor_speed"]) * RPM
    if args.mbc:
        lin = mbc3(lin, float(values["azimuth"]), float(values["rotor_speed"]))
        values = {k: v for k, v in values.items() if k not in ("x0", "u0", "y0")} | {"mbc": True}
    if out is not None:
        save_linear(lin, out, values)
    ev = np.linalg.eigvals(lin.A)
    ev = ev[np.argsort(np.abs(ev), kind="stable")]
    if args.json:
        emit_json({"n_states": lin.nstates, "n_inputs": lin.ninputs, "n_outputs": lin.noutputs,
                   "state_names": list(lin.state_labels), "input_names": list(lin.input_labels),
                   "output_names": list(lin.output_labels), "eigenvalues_re": ev.real, "eigenvalues_im": ev.imag,
                   "wind_m_s": op.wind, "pitch_deg": float(np.degrees(op.pitch)),
                   "rotor_speed_rad_s": float(values["rotor_speed"]), "rotor_speed_rpm": values["rotor_speed_rpm"],
                   "mbc": bool(args.mbc), "file": str(out) if out else None})
        return 0
    print(f"{lin.name}: {lin.nstates} states, {lin.ninputs} inputs, {lin.noutputs} outputs; at {op.wind:g} m/s, pitch "
          f"{np.degrees(op.pitch):.3g} deg, rotor {float(values['rotor_speed']):.4g} rad/s ({values['rotor_speed_rpm']:.3g} rpm)")
    print("  inputs : " + ", ".join(lin.input_labels))
    print("  outputs: " + ", ".join(lin.output_labels))
    unstable = int(np.sum(ev.real > 1e-9))
    print(f"  eigenvalues: slowest {ev[0]:.4g}, fastest {ev[-1]:.4g}; {unstable} with positive real part")
    if out is not None:
        print(f"written to {out}")
    return 0


def _campbell(args: argparse.Namespace, model: TurbineModel, values: np.ndarray):   # -> CampbellResult
    from ..linear.campbell import campbell_rotor_speed, campbell_wind
    with progress(len(values), "campbell", quiet=args.quiet) as advance:
        try:
            if args.wind is not None:
                return campbell_wind(model, values, progress=lambda k, n: advance(k))
            generator = args.generator
            if generator is None and model.turbine.generator.kind == "variable-speed":
                generator = "free"
            return campbell_rotor_speed(model, values, wind=args.at_wind, generator=generator,
                                        structural=args.structural, progress=lambda k, n: advance(k))
        except TrimError as exc:
            flag = "--wind" if args.wind is not None else "--rotor-speed"
            raise trim_failure(exc, f"in the sweep {flag} {args.wind or args.rotor_speed}") from None


def _damping_cell(zeta: float) -> str:
    """A damping ratio in %, or "overdamped" where zeta >= 1 (no oscillation: the decay rate says more)."""
    if not np.isfinite(zeta):
        return f"{'-':>11}"
    return f"{'overdamped':>11}" if zeta >= 1 else f"{100 * zeta:11.3g}"


def run_campbell(args: argparse.Namespace) -> int:
    from ..linear.campbell import campbell_figure, crossings
    plot = plot_path(args.plot) if args.plot else None
    csv = output_file(args.csv, "--csv", (".csv",)) if args.csv else None
    if args.wind is not None:
        values = parse_range(args.wind, "--wind", minimum=0.1)
    else:
        values = parse_range(args.rotor_speed, "--rotor-speed", minimum=0.0)
        if args.structural and args.at_wind is not None:
            raise ParameterError(f"--at-wind {args.at_wind:g}: the --structural sweep has no aerodynamics, so no wind; "
                                 "leave out --at-wind, or --structural for the sweep in air")
        if args.at_wind is not None and not (np.isfinite(args.at_wind) and args.at_wind > 0):
            raise ParameterError(f"--at-wind must be > 0 m/s, got {args.at_wind}")
    if args.structural and args.wind is not None:
        raise ParameterError("--structural is a --rotor-speed sweep (the wind sweep's points are trims in air): "
                             "give --rotor-speed A:B:STEP")
    model = _model(args)
    if args.generator is not None and (args.wind is not None or model.turbine.generator.kind != "variable-speed"):
        raise ParameterError("--generator applies to the --rotor-speed sweep of a variable-speed turbine "
                             f"(got {model.turbine.name}, generator '{model.turbine.generator.kind}')")
    result = _campbell(args, model, values)
    if csv is not None:
        result.write_csv(csv)
    if plot is not None:
        save_figure(campbell_figure(result, max_frequency_hz=args.max_frequency), plot, dpi=130, bbox_inches="tight")
    if args.json:
        emit_json(result.to_dict() | {"rotor_speed_rpm": result.rotor_speed_rpm,
                                      "rotor_speed_rad_s": result.rotor_speed_rpm / RPM})
        return 0
    xlabel = "rpm" if result.sweep == "rotor_speed" else "m/s"
    names = [t.name for t in sorted(result.tracks, key=lambda t: np.nanmedian(result.track_values(t.name)))
             if np.nanmin(result.track_values(t.name)) <= args.max_frequency]
    kind = "Structural Campbell diagram (no aerodynamics)" if result.structural else "Campbell diagram"
    print(f"{kind} over {result.sweep.replace('_', ' ')} ({xlabel}): natural frequency (Hz) and damping ratio (%)")
    print(f"  {'mode':<28}" + "".join(f"{x:>8.4g}{'':>11}" for x in result.x))
    if result.sweep == "wind":
        print(f"  {'rotor speed (rpm)':<28}" + "".join(f"{r:8.2f}{'':>11}" for r in result.rotor_speed_rpm))
    print(f"  {'':<28}" + f"{'Hz':>8}{'damping %':>11}" * len(result.x))
    for n in names:
        f, z = result.track_values(n), result.track_values(n, "damping_ratio")
        print(f"  {n:<28}" + "".join((f"{v:8.3f}" if np.isfinite(v) else f"{'-':>8}") + _damping_cell(d)
                                     for v, d in zip(f, z, strict=True)))
    for h in (1, 3):
        cr = crossings(result, h, max_frequency_hz=args.max_frequency)
        if cr:
            print(f"  {h}P crosses: " + "; ".join(f"{c['mode']} at {c['x']:.3g} {xlabel} ({c['frequency_hz']:.3f} Hz)"
                                                for c in cr))
    if csv is not None:
        print(f"table written to {csv}")
    if plot is not None:
        print(f"Campbell diagram written to {plot}")
    return 0


def run_power_curve(args: argparse.Namespace) -> int:
    from ..linear.power_curve import power_curve
    plot = plot_path(args.plot) if args.plot else None
    winds = parse_range(args.wind, "--wind", minimum=0.1)
    if not (np.isfinite(args.mean_wind) and args.mean_wind > 0):
        raise ParameterError(f"--mean-wind must be > 0 m/s, got {args.mean_wind}")
    model = _model(args)
    with progress(len(winds), "power curve", quiet=args.quiet) as advance:
        try:
            pc = power_curve(model, winds, args.mean_wind, progress=lambda k, n: advance(k))
        except TrimError as exc:
            raise trim_failure(exc, f"in the sweep --wind {args.wind}") from None
    rpm = pc.rotor_speed_rad_s * RPM
    if plot is not None:
        _plot_power_curve(pc, plot)
    if args.json:
        emit_json(pc.to_dict() | {"rotor_speed_rpm": rpm})
        return 0
    print(f"  {'wind (m/s)':>10} {'power (kW)':>11} {'Cp':>7} {'thrust (kN)':>12} {'pitch (deg)':>12} {'rotor (rad/s)':>14} "
          f"{'rotor (rpm)':>12}")
    for k in range(len(pc.wind_m_s)):
        print(f"  {pc.wind_m_s[k]:10.2f} {pc.power_w[k] / 1e3:11.1f} {pc.cp[k]:7.3f} {pc.thrust_n[k] / 1e3:12.1f} "
              f"{pc.pitch_deg[k]:12.2f} {pc.rotor_speed_rad_s[k]:14.4f} {rpm[k]:12.2f}")
    print(f"AEP {pc.aep_wh / 1e6:.1f} MWh (Rayleigh mean {pc.mean_wind_m_s:g} m/s; motoring counted as disconnected)")
    if plot is not None:
        print(f"power curve written to {plot}")
    return 0


def _plot_power_curve(pc, path) -> None:   # (PowerCurve, Path)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    a1.plot(pc.wind_m_s, pc.power_w / 1e3, "o-", ms=3, label="electrical")
    a1.plot(pc.wind_m_s, pc.aero_power_w / 1e3, "--", label="aerodynamic")
    a1.set_ylabel("power (kW)")
    a1.legend()
    a1.grid(alpha=0.3)
    a2.plot(pc.wind_m_s, pc.cp, "o-", ms=3, label="Cp")
    a2.plot(pc.wind_m_s, pc.pitch_deg / 30.0, "s-", ms=3, label="pitch / 30 deg")
    a2.set_xlabel("wind speed (m/s)")
    a2.legend()
    a2.grid(alpha=0.3)
    a1.set_title(f"Power curve; AEP {pc.aep_wh / 1e6:.0f} MWh at a Rayleigh mean of {pc.mean_wind_m_s:g} m/s")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
