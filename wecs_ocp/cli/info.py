"""``wecs-ocp info``: the resolved turbine definition, in SI."""
from __future__ import annotations

import argparse
from dataclasses import fields
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..parameters import GeneratorParams, RatioDrivetrainParams, Turbine, VariableSpeedGeneratorParams
from .common import add_json, add_turbine, emit_json, turbine_from


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("info", help="the resolved turbine definition (SI units)",
                       description="Print the turbine definition after validation, in SI units.")
    add_turbine(p)
    add_json(p)
    p.set_defaults(handler=run)


def turbine_summary(t: Turbine) -> dict[str, Any]:
    """The JSON form of a turbine definition (keys end in their unit; None: not in this turbine's kinds or file)."""
    b, tw, g = t.blade, t.tower, t.generator
    return {
        "name": t.name,
        "source_file": t.source_file,
        "schema": t.schema,
        "kinds": {"drivetrain": t.drivetrain.kind, "generator": g.kind, "pitch": t.pitch.kind},
        "rated_power_w": t.turbine.rated_power,
        "rotor_radius_m": t.rotor_radius,
        "hub_radius_m": b.hub_radius,
        "hub_height_m": t.turbine.hub_height,
        "n_blades": t.turbine.n_blades,
        "cut_in_wind_m_s": t.turbine.cut_in_wind,
        "cut_out_wind_m_s": t.turbine.cut_out_wind,
        "rated_rotor_speed_rpm": None if t.turbine.rated_rotor_speed is None else t.turbine.rated_rotor_speed * 30 / np.pi,
        "gear_ratio": t.drivetrain.ratio,
        "pole_pairs": g.pole_pairs if isinstance(g, GeneratorParams) else None,
        "grid_voltage_v": None if t.grid is None else t.grid.voltage,
        "grid_frequency_hz": None if t.grid is None else t.grid.frequency,
        "air_density_kg_m3": t.environment.air_density,
        "tower": {
            "section_length_m": tw.length, "section_mass_kg": tw.mass,
            "section_EI_nm2": tw.EI_fa, "section_rotary_inertia_kgm2": tw.rotary_inertia,
            "top_mass_kg": t.tower_top_mass, "top_inertia_kgm2": t.tower_top_inertia,
            "top_roll_inertia_kgm2": t.tower_top_roll_inertia,
            "height_m": tw.height,
            "section_EI_fa_nm2": tw.EI_fa, "section_EI_ss_nm2": tw.EI_ss, "form": tw.form,
            "damping_ratio_fa": tw.damping_ratio_fa, "damping_ratio_ss": tw.damping_ratio_ss,
        },
        "blade": {
            "section_radius_m": b.section_radius, "section_length_m": b.length, "section_mass_kg": b.mass,
            "section_chord_m": b.chord, "section_twist_deg": np.degrees(b.twist),
            "section_EI_flap_nm2": b.EI_flap, "section_EI_edge_nm2": b.EI_edge,
            "section_GJ_nm2": b.GJ, "section_torsional_inertia_kgm2": b.torsional_inertia,
            "airfoil": b.airfoil,
            "form": b.form, "rigid_torsion": b.rigid_torsion, "principal_axes": b.principal_axes,
            "section_principal_twist_deg": np.degrees(b.principal_twist),
            "section_rotary_flap_kgm2": b.rotary_flap, "section_rotary_edge_kgm2": b.rotary_edge,
            "damping_ratio_flap": b.damping_ratio_flap, "damping_ratio_edge": b.damping_ratio_edge,
            "damping_ratio_torsion": b.damping_ratio_torsion,
            "section_airfoils": [[list(pair) for pair in sec] for sec in b.section_airfoils],
        },
        "generator": _generator(g),
        "drivetrain": _fields(t.drivetrain) if isinstance(t.drivetrain, RatioDrivetrainParams) else {"ratio": t.drivetrain.ratio},
        "pitch": _fields(t.pitch),
        "controller": None if t.controller is None else _fields(t.controller),
        "not_yet_modelled": not_yet_modelled(t),
        "assumptions": list(t.assumptions),
    }


def not_yet_modelled(t: Turbine) -> dict[str, Any]:
    """Geometry the file gives and the model does not use yet (SI; None: not given)."""
    geo, nac, b = t.geometry, t.nacelle, t.blade
    return {"precone_rad": geo.precone, "shaft_tilt_rad": geo.shaft_tilt, "overhang_m": geo.overhang,
            "tower_top_to_shaft_m": geo.tower_top_to_shaft, "tower_base_height_m": geo.tower_base_height,
            "nacelle_yaw_inertia_kgm2": nac.yaw_inertia, "nacelle_cm_downwind_m": nac.cm_downwind,
            "nacelle_cm_vertical_m": nac.cm_vertical, "blade_section_pitch_axis": b.pitch_axis}


def _fields(part: Any) -> dict[str, Any]:
    return {f.name: getattr(part, f.name) for f in fields(part)} | ({"kind": part.kind} if hasattr(part, "kind") else {})


def _generator(g: GeneratorParams | VariableSpeedGeneratorParams) -> dict[str, Any]:
    if isinstance(g, GeneratorParams):
        return {"Rs_ohm": g.R_s, "Rr_ohm": g.R_r, "Lls_h": g.L_ls, "Llr_h": g.L_lr, "Lm_h": g.L_m,
                "inertia_kgm2": g.inertia, "pole_pairs": g.pole_pairs, "kind": g.kind}
    return _fields(g)


def preset_sizes(t: Turbine) -> dict[str, dict[str, object]]:
    """States, algebraic variables and inputs of each model preset (the simulation form).

    A preset that the turbine's kinds cannot build (:func:`~wecs_ocp.model.turbine.check_buildable`)
    has None sizes and the reason in ``unavailable``; the description says what the preset means for
    this turbine (:func:`~wecs_ocp.model.turbine.preset_description`).
    """
    from ..linear.surface import preset_model
    from ..model.turbine import PRESETS, check_buildable, preset_description
    out: dict[str, dict[str, object]] = {}
    for name in PRESETS:
        description = preset_description(t, name)
        try:
            check_buildable(t, name)
            dae = preset_model(t, name).dae
        except ParameterError as exc:
            out[name] = {"n_states": None, "n_inputs": None, "description": description, "unavailable": str(exc)}
            continue
        out[name] = {"n_states": dae.n_x, "n_inputs": dae.n_u, "description": description}
    return out


#: The subsystem kinds of the paper's turbine, which the paper-only commands need.
PAPER_KINDS = {"drivetrain": "staged", "generator": "induction", "pitch": "dc-motor"}


def paper_turbine_only(t: Turbine, command: str) -> Turbine:
    """The turbine, if its kinds are the paper turbine's (:data:`PAPER_KINDS`).

    Raises
    ------
    ParameterError
        Another kind: names the command, the kinds it needs and the commands that serve this turbine.
    """
    other = {part: getattr(t, part).kind for part, kind in PAPER_KINDS.items() if getattr(t, part).kind != kind}
    if other:
        have = ", ".join(f"{part} '{kind}'" for part, kind in other.items())
        raise ParameterError(f"wecs-ocp {command} is for the paper's turbine (a staged gearbox, an induction generator on "
                             f"the grid, DC-motor pitch servos); {t.name} has a {have}. For it use info, modes "
                             "--component blade|tower, polar, cp-curve, trim, linearize, campbell, power-curve, "
                             "simulate, mpc and sweep")
    return t


def run(args: argparse.Namespace) -> int:
    t = turbine_from(args)
    s = turbine_summary(t)
    s["presets"] = preset_sizes(t)
    if args.json:
        emit_json(s)
        return 0
    print(f"{t.name}: {t.description}  ({t.source_file})")
    print(f"  rated power        {s['rated_power_w'] / 1e3:.0f} kW, {s['n_blades']} blades")
    print(f"  rotor radius       {s['rotor_radius_m']:.2f} m (hub radius {s['hub_radius_m']:.2f} m)")
    print(f"  hub height         {s['hub_height_m']:.2f} m")
    print(f"  kinds              drivetrain {t.drivetrain.kind}, generator {t.generator.kind}, pitch {t.pitch.kind} "
          f"(schema {t.schema})")
    print(f"  gear ratio         {s['gear_ratio']:.3f}")
    print(f"  generator          {g_line(s['generator'])}")
    if t.grid is not None:
        print(f"  grid               {s['grid_voltage_v']:.0f} V line-to-line, {s['grid_frequency_hz']:.0f} Hz")
    print(f"  tower              {len(t.tower.length)} sections, top mass {s['tower']['top_mass_kg'] / 1e3:.1f} t")
    print(f"  blade              {t.blade.n_sections} sections, mass {t.blade.total_mass:.0f} kg, airfoil {t.blade.airfoil}"
          + (", rigid in torsion" if t.blade.rigid_torsion else ""))
    print("  read, not yet modelled:")
    for key, value in s["not_yet_modelled"].items():
        print(f"    {key:<36} {_short(value)}")
    print("  model presets:")
    for name, p in s["presets"].items():
        if p["n_states"] is None:
            print(f"    {name:<8} not available: {p['unavailable']}")
        else:
            print(f"    {name:<8} {p['n_states']:4d} states, {p['n_inputs']} inputs: {p['description']}")
    print(f"  assumptions ({len(t.assumptions)}), values filling the source's gaps:")
    for a in t.assumptions:
        print(f"    - {a}")
    return 0


def _short(value: Any) -> str:
    """A value for a line of text: arrays by their range."""
    if value is None:
        return "not given"
    if isinstance(value, np.ndarray):
        return f"{value.min():.4g} .. {value.max():.4g} ({value.size} sections)" if value.size else "not given"
    return f"{value:.6g}"


def g_line(g: dict[str, Any]) -> str:
    if g.get("kind") != "induction":
        return (f"{g['kind']}: rated torque {g['rated_torque']:.4g} N m at {g['rated_speed'] * 30 / np.pi:.5g} rpm, "
                f"efficiency {g['efficiency']:.3g}, converter lag {g['converter_time_constant']:.3g} s")
    return (f"Rs {g['Rs_ohm']:.3g} ohm, Rr {g['Rr_ohm']:.3g} ohm, Lls {g['Lls_h']:.3g} H, "
            f"Llr {g['Llr_h']:.3g} H, Lm {g['Lm_h']:.3g} H, p = {g['pole_pairs']}, J = {g['inertia_kgm2']} kg m^2")
