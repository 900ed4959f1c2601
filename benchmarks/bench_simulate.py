"""Benchmark: simulation speed, each way measured against the interpreted CasADi graph in the same run.

    python benchmarks/bench_simulate.py [--quick]

1. The paper's constant-wind case (5 m/s, ramp to 13 m/s over 10-50 s) for the ``dq`` preset
   (100 s) and the ``paper`` preset (abc generator; 2 s, 0.5 s with --quick, from the start of the
   run), interpreted and compiled (the DAE's residual and Jacobian as C code; the compile, once per
   model, is timed apart and left out of the run's time; the ``dq`` rows the fastest of
   :data:`REPEAT` runs). For each: wall time, real-time factor,
   IDAS steps per simulated second, evaluations of the residual (with the quadratures') and of the
   Jacobian, what one of each costs and their share of the wall time (IDAS's own counters).
2. The integrator's settings on the compiled ``paper`` model at the 13 m/s trim (wind +-10 % at
   1 rad/s; 0.2 s): BDF order limited to 2 or 3, the sparse QR and the dense LU against the
   sparse LU ("csparse"), with the largest difference from the interpreted run of the rotor and
   generator speeds, the tower-top and the blade-tip motion, each on its own largest value.
3. Peer: scipy's solve_ivp (BDF, with the same exact CasADi Jacobian) on the ODE form of the dq
   model against IDAS on the same ODE (CVODES too, over the first 10 s), the same tolerances
   (rtol = atol = 1e-6) and the same output grid; the accuracy of each against an IDAS reference
   at 1e-9.

4. The NREL 5 MW's full flexible model (``dq``: 16 blade sections, 483 states) under its ROSCO-like
   law, a wind step from 13 to 14 m/s (10 s; 2 s with --quick), interpreted: its C code (what
   ``WECS_OCP_CODEGEN=1`` compiles) had not compiled after 13 CPU-minutes of gcc at 7.7 GB, so models this
   large are not compiled by default (``wecs_ocp.integrator``) and not here.

5. The ``paper`` preset with the quasi-static gearbox (``build_model(..., gearbox="quasi-static")``:
   no kHz mesh modes), compiled, on the case of 1., with its largest difference from the flexible
   gearbox's compiled run in rotor speed, LSS torque, electrical power, ring displacement and
   tower-top motion.

Targets (2 cores): paper >= 20x real time, dq >= 200x, the NREL 5 MW >= 50x, IDAS >= 3x faster
than solve_ivp.
"""
from __future__ import annotations

import argparse
import time
from dataclasses import replace

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from wecs_ocp import load_turbine, wind
from wecs_ocp.integrator import dae_integrator, runs_compiled
from wecs_ocp.linear.surface import preset_model
from wecs_ocp.linear.trim import operating_point, steady_state
from wecs_ocp.model.turbine import build_model, with_options
from wecs_ocp.scenarios import VS_LOOP_OPTIONS, run, scenario_wind
from wecs_ocp.simulate import SimulationOptions

TARGETS = {"paper": 20.0, "dq": 200.0, "nrel5mw": 50.0}
#: Runs of each preset's case, the fastest reported: the 100 s ``dq`` run takes about 0.3 s, where the
#: machine's other work moves single runs by 20-30 %.
REPEAT = {"dq": 3, "paper": 1}
#: The states compared between runs: rotor and generator speed, tower-top and blade-tip motion.
KEYS = ("hub.omega", "generator.omega_m", "tower.fa.v4", "blade1.flap.v3", "blade1.edge.v3")


def _timing_row(name: str, r, t_end: float, target: float, compiled: bool, compile_s: float | None, **extra) -> dict:
    """One timed run's figures from IDAS's counters (``r`` a :class:`~wecs_ocp.scenarios.Run`)."""
    m = r.series.meta
    evals = m["residual_evaluations"] + m["quadrature_evaluations"]
    in_functions = m["residual_time_s"] + m["quadrature_time_s"] + m["jacobian_time_s"]
    return {"name": name, "compiled": compiled, "value": r.wall_time_s, "unit": "s",
            "realtime_factor": t_end / r.wall_time_s, "target": target, "compile_s": compile_s if compiled else None,
            "steps_per_s": m["integrator_steps"] / t_end, "residuals_per_s": evals / t_end,
            "jacobians_per_s": m["jacobian_evaluations"] / t_end,
            "residual_us": 1e6 * (m["residual_time_s"] + m["quadrature_time_s"]) / max(evals, 1),
            "jacobian_us": 1e6 * m["jacobian_time_s"] / max(m["jacobian_evaluations"], 1),
            "share": in_functions / r.wall_time_s, **extra}


def _compile(model) -> float:
    """Seconds to compile the simulation's DAE (or load it from the cache)."""
    start = time.perf_counter()
    runs_compiled(with_options(model, aero="algebraic").dae, True)
    return time.perf_counter() - start


def preset_timings(quick: bool) -> list[dict]:
    """Each preset interpreted and compiled, then the ``paper`` preset with the quasi-static gearbox
    (compiled), with its largest difference from the flexible gearbox's compiled run (:func:`_difference`)."""
    turbine = load_turbine()
    rows = []
    runs = {}
    for preset, t_end in (("dq", 100.0), ("paper", 0.5 if quick else 2.0)):
        model = preset_model(turbine, preset)
        compile_s = _compile(model)
        for compiled in (False, True):
            r = runs[preset] = min((run(turbine, scenario_wind("paper-constant", turbine), model=model, t_end=t_end,
                                        dt=0.002 if preset == "paper" else 0.01, options=SimulationOptions(compiled=compiled))
                                    for _ in range(REPEAT[preset])), key=lambda r: r.wall_time_s)
            rows.append(_timing_row(f"paper-constant, preset {preset} ({t_end:g} s), "
                                    f"{'compiled' if compiled else 'interpreted'}", r, t_end, TARGETS[preset], compiled,
                                    compile_s, preset=preset))
    model = build_model(turbine, "paper", gearbox="quasi-static")
    compile_s = _compile(model)
    r = run(turbine, scenario_wind("paper-constant", turbine), model=model, t_end=t_end, dt=0.002,
            options=SimulationOptions(compiled=True))
    rows.append(_timing_row(f"paper-constant, preset paper, quasi-static gearbox ({t_end:g} s), compiled", r, t_end,
                            TARGETS["paper"], True, compile_s, preset="paper-quasi-static",
                            difference=_difference(runs["paper"], r)))
    return rows


#: The outputs compared between the flexible and the quasi-static gearbox (roles).
COMPARED = ("rotor_speed", "lss_torque", "electrical_power", "gearbox_vibration", "tower_top_fa")


def _difference(flexible, quasi_static) -> dict[str, float]:
    """Largest difference of each :data:`COMPARED` output over the run, on the flexible run's largest
    absolute value."""
    out = {}
    for role in COMPARED:
        a, b = flexible.series[flexible.model.signals[role]], quasi_static.series[quasi_static.model.signals[role]]
        out[role] = float(np.max(np.abs(a - b)) / np.max(np.abs(a)))
    return out


def nrel5mw_timings(quick: bool) -> list[dict]:
    """The NREL 5 MW's ``dq`` model under its ROSCO-like law, 13 -> 14 m/s, interpreted."""
    turbine = load_turbine("nrel5mw")
    model = preset_model(turbine, "dq")
    t_end = 2.0 if quick else 10.0
    r = run(turbine, wind.step(13.0, 14.0, 1.0, t_end, rise=1.0), model=model, t_end=t_end, dt=0.05,
            controller="baseline", options=replace(VS_LOOP_OPTIONS, compiled=False))
    return [_timing_row(f"NREL 5 MW, dq ({model.dae.n_x} states), ROSCO-like law, 13 -> 14 m/s ({t_end:g} s), "
                        "interpreted", r, t_end, TARGETS["nrel5mw"], False, None, preset="nrel5mw")]


def integrator_settings(t_end: float) -> list[dict]:
    """The compiled paper model under each IDAS setting, one integrator call over ``t_end``."""
    model = build_model(load_turbine(), "paper")
    op = operating_point(model, 13.0)
    dae = with_options(model, aero="algebraic").dae
    z0 = np.array(dae.algebraic_guess(0.0, op.x, np.zeros(dae.n_z), op.u, [])).ravel()
    gust = ca.DM([1.0 if n == "wind" else 0.0 for n in dae.input_names])
    keys = [dae.index("x", n) for n in KEYS]
    grid = np.linspace(t_end / 10, t_end, 10)
    rows, ref = [], None
    for label, kw in (("interpreted", {"compiled": False}), ("compiled", {}), ("compiled, BDF order <= 2", {"max_order": 2}),
                      ("compiled, BDF order <= 3", {"max_order": 3}), ("compiled, sparse QR", {"linear_solver": "qr"}),
                      ("compiled, dense LU", {"linear_solver": "lapacklu"})):
        F = dae_integrator(dae, grid, lambda tau, p: ca.DM(op.u) * (1 + 0.1 * ca.sin(tau) * gust), 0, rtol=1e-6,
                           atol=1e-6, quadratures=True, solver="idas", **kw)
        start = time.perf_counter()
        xf = np.array(F(x0=op.x, z0=z0, p=[])["xf"])
        wall = time.perf_counter() - start
        st = F.stats()
        ref = xf if ref is None else ref
        diff = np.abs(xf[keys] - ref[keys]) / (np.max(np.abs(ref[keys]), axis=1, keepdims=True) + 1e-6)
        rows.append({"name": label, "value": wall, "unit": "s", "steps": st["nsteps"], "jacobians": st["n_call_jacF"],
                     "order": st["qlast"], "max_diff": float(np.max(diff))})
    return rows


def ivp_comparison(t_end: float) -> dict:
    turbine = load_turbine()
    model = build_model(turbine, "dq")
    op = steady_state(model, 5.0)
    dae = model.dae
    w = wind.paper_constant().casadi()
    x, t = ca.MX.sym("x", dae.n_x), ca.MX.sym("t")
    u = ca.vertcat(*[w(t) if n == "wind" else ca.MX(op.u[i]) for i, n in enumerate(dae.input_names)])
    ode = dae.function(t, x, ca.MX(0, 1), u, ca.MX(0, 1))[0]
    grid = np.linspace(0.0, t_end, int(t_end * 10) + 1)

    def idas(tol: float, plugin: str = "idas", n: int = len(grid)) -> tuple[np.ndarray, float]:
        integ = ca.integrator("I", plugin, {"x": x, "t": t, "ode": ode}, 0.0, grid[1:n], {"abstol": tol, "reltol": tol})
        start = time.perf_counter()
        xs = np.array(integ(x0=op.x)["xf"])
        return np.column_stack([op.x, xs]), time.perf_counter() - start

    f = ca.Function("f", [t, x], [ode])
    jac = ca.Function("J", [t, x], [ca.jacobian(ode, x)])
    start = time.perf_counter()
    sol = solve_ivp(lambda tt, xx: np.array(f(tt, xx)).ravel(), (0.0, t_end), op.x, method="BDF", t_eval=grid,
                    jac=lambda tt, xx: np.array(jac(tt, xx)), rtol=1e-6, atol=1e-6)
    t_ivp = time.perf_counter() - start
    ref, _ = idas(1e-9)
    x_idas, t_idas = idas(1e-6)
    # CVODES over the steady first 10 s only: over the ramp that follows it did not finish in 10 minutes
    x_cvodes, t_cvodes = idas(1e-6, "cvodes", 101)
    _, t_idas_10 = idas(1e-6, n=101)
    # accuracy on the quantities studies read
    keys = [dae.index("x", n) for n in KEYS]
    scale = np.max(np.abs(ref[keys]), axis=1, keepdims=True) + 1e-6
    err = {"idas": float(np.max(np.abs(x_idas[keys] - ref[keys]) / scale)),
           "cvodes": float(np.max(np.abs(x_cvodes[keys] - ref[keys, :101]) / scale)),
           "solve_ivp": float(np.max(np.abs(sol.y[keys] - ref[keys]) / scale))}
    return {"name": f"dq ODE form, {t_end:g} s: IDAS vs solve_ivp BDF", "value": t_idas, "peer": "scipy solve_ivp BDF",
            "peer_value": t_ivp, "ratio": t_ivp / t_idas, "target": 3.0, "unit": "s", "max_rel_error": err,
            "cvodes_10s": t_cvodes, "idas_10s": t_idas_10}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter runs")
    args = ap.parse_args()
    rows = preset_timings(args.quick) + nrel5mw_timings(args.quick)
    for row in rows:
        compile_note = f"; compile {row['compile_s']:.1f} s once" if row["compile_s"] is not None else ""
        print(f"{row['name']:<48} wall {row['value']:7.2f} s  {row['realtime_factor']:7.2f}x real time "
              f"(target {row['target']:g}x){compile_note}\n"
              f"{'':<48} per simulated s: {row['steps_per_s']:8.0f} steps, {row['residuals_per_s']:8.0f} residuals "
              f"({row['residual_us']:.0f} us each), {row['jacobians_per_s']:6.0f} Jacobians ({row['jacobian_us']:.0f} us "
              f"each); {100 * row['share']:.0f} % of the wall time in them")
    qs = next(r for r in rows if r["preset"] == "paper-quasi-static")
    print("quasi-static against the flexible gearbox (paper, compiled), largest difference on the flexible run's "
          "largest value: " + ", ".join(f"{k} {v:.1e}" for k, v in qs["difference"].items()))
    for preset in ("dq", "paper"):
        a, b = (next(r for r in rows if r["preset"] == preset and r["compiled"] is c) for c in (False, True))
        print(f"preset {preset}: compiled over interpreted, wall time ratio {a['value'] / b['value']:.2f}; "
              f"residual {a['residual_us'] / b['residual_us']:.1f}x, Jacobian {a['jacobian_us'] / b['jacobian_us']:.1f}x")
    settings = integrator_settings(0.1 if args.quick else 0.2)
    base = next(r for r in settings if r["name"] == "compiled")
    for row in settings:
        print(f"paper at the 13 m/s trim, {row['name']:<28} wall {row['value']:6.2f} s, ratio to compiled "
              f"{base['value'] / row['value']:5.2f}; {row['steps']} steps, {row['jacobians']} Jacobians, last order "
              f"{row['order']}; max difference {row['max_diff']:.1e} on the key states")
    c = ivp_comparison(10.0 if args.quick else 30.0)
    print(f"{c['name']:<48} IDAS {c['value']:.2f} s, solve_ivp {c['peer_value']:.2f} s, ratio {c['ratio']:.1f} "
          f"(target >= 3); first 10 s: CVODES {c['cvodes_10s']:.2f} s, IDAS {c['idas_10s']:.2f} s; max relative error "
          f"vs IDAS 1e-9: IDAS "
          f"{c['max_rel_error']['idas']:.1e}, CVODES {c['max_rel_error']['cvodes']:.1e}, solve_ivp "
          f"{c['max_rel_error']['solve_ivp']:.1e}")


if __name__ == "__main__":
    main()
