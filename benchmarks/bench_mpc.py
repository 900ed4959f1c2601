"""Benchmark: NMPC solve time per sample, against do-mpc on the same problem, and the RTI mode.

Run on demand (not a test):  python benchmarks/bench_mpc.py [--t-end 6] [--rti-grids | --plant-tolerances]

``--rti-grids`` runs only the real-time iteration on four graded grids (fine one-sample stages,
then longer ones), the comparison behind ``graded_stages``' default. ``--plant-tolerances`` runs
the graded RTI with HPIPM's presets (``NmpcSettings.hpipm_mode``, ``hpipm_lq``,
``hpipm_iterations``) and the IPOPT solve (its default tolerance and 1e-8) with the plant
integrated to 1e-8, 1e-9 and 1e-10: the spread of a closed-loop cost over runs that differ only
in the plant's integration error, the comparison behind the RTI's default QP settings.

Scenario: the control model's own DAE, the ``reduced`` preset, as the plant
(:class:`~wecs_ocp.mpc.plant.ModelPlant`: CVODES to 1e-8 over each sample, the voltage held, the
wind linear over the sample; with the drive's voltage clip and current-limiting stage, which
the NMPC's model leaves out), so that every solver sees the same states; full-state feedback,
persistence of the true hub wind, IEC normal turbulence at the reference wind (16 m/s for the
paper's turbine), TI 0.14, seed 1, T_s = 50 ms, horizon N = 40 (2 s), Radau collocation of
degree 2, starting at the rated-power equilibrium. Seven controllers in the same run:

- ``wecs-ocp IPOPT``: :class:`~wecs_ocp.mpc.nmpc.NmpcController` (its NLP, warm start);
- ``do-mpc IPOPT``: do-mpc 5.1 on the same continuous model (the control model's ODE), horizon,
  collocation, bounds and cost terms (power tracking, tower velocity, drivetrain torsion rate,
  fine pitch as ``lterm``; voltage moves as ``rterm``; the soft power limit by ``set_nl_cons``
  with its penalty), through do-mpc's default path (``setup`` + ``make_step``; its
  ``compile_nlp`` is not used) and with IPOPT's options set explicitly to ours (do-mpc 5.1 does
  not apply its own defaults). Not in do-mpc's problem: the pitch-rate move penalty (do-mpc's
  rterm is on inputs only) and the rotor-speed soft limit (inactive here);
- ``wecs-ocp fatrop``: the same NLP solved to convergence by fatrop on its stage structure;
- ``IPOPT graded``: our IPOPT solve on the graded grid (:func:`~wecs_ocp.mpc.nmpc.graded_stages`:
  the same 2 s in 4 one-sample and 9 four-sample stages);
- ``wecs-ocp RTI``: the real-time iteration, one full SQP step per sample (``mpc/rti.py``,
  Gauss-Newton Hessian, the QP condensed per stage and solved by HPIPM on the stage structure with
  ``NmpcSettings``' QP defaults) on the graded grid; the real-time controller;
- ``RTI 40 stages``: the same on the uniform grid of the IPOPT solve;
- ``RTI qrqp``: the graded RTI with CasADi's ``qrqp`` (no structure) as the condensed QP's solver,
  for comparison.

Printed: median and maximum solve time per sample (wall clock of the solver calls: ours as the
controller reports it, without the one-off build of the cold-retry solver; do-mpc's ``make_step``), their ratio to
T_s (the targets: median <= 0.2, maximum < 1), the median iteration count, the realised
closed-loop cost sum_k w_P ((P_k - P_rated) / P_rated)^2
+ w_du ((u_k - u_{k-1}) / V_lim)^2, and the power RMS error; and the speed ratio do-mpc / wecs-ocp.
"""
from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from wecs_ocp import load_turbine
from wecs_ocp.linear.surface import reference_wind
from wecs_ocp.mpc.model import control_model
from wecs_ocp.mpc.nmpc import MpcSolveError, NmpcController, NmpcSettings, graded_stages, state_scale
from wecs_ocp.mpc.plant import ModelPlant
from wecs_ocp.wind import turbulence

TS, N = 0.05, 40


def closed_loop(step, plant, model, wind, n):  # noqa: ANN001, ANN201
    x0, _ = model.steady_state(float(wind(0.0)), power=model.params["rated_power"])
    x, u_prev = plant.initial_state(float(wind(0.0)), float(x0[model.index("pitch")]))
    times, iters, power, moves, fails = [], [], [], [], 0
    for k in range(n):
        v = float(wind(k * TS))
        start = time.perf_counter()
        u, it, ok, *solve = step(plant.full_state(x, u_prev, v), v, u_prev)
        times.append(solve[0] if solve else time.perf_counter() - start)   # ours: the solver's own clock
        iters.append(it)
        fails += 0 if ok else 1
        moves.append(u - u_prev)
        power.append(plant.sample(x, u, v).power)
        x = plant.step(x, u, v, float(wind((k + 1) * TS)))
        u_prev = u
    return np.array(times), np.array(iters), np.array(power), np.array(moves), fails


def ours(model, solver, qp_solver="hpipm", stages=None, **options):  # noqa: ANN001, ANN201
    """Our controller, its step function and the shares of each solve's time spent in the QP (the
    RTI's; NaN for a full solve) and in the NLP's functions (``{"qp": [...], "functions": [...]}``,
    from :attr:`MpcStep.solver_times`); ``options`` further :class:`NmpcSettings` fields."""
    shares: dict[str, list[float]] = {"qp": [], "functions": []}
    ctl = NmpcController(model, NmpcSettings(sample_time=TS, horizon_steps=len(stages) if stages else N,
                                             stage_lengths=stages, collocation_degree=2, solver=solver,
                                             qp_solver=qp_solver, **options))

    def step(x, v, u_prev):  # noqa: ANN001, ANN202
        try:
            st = ctl.step(x, v)
            shares["qp"].append(st.solver_times.get("QP", float("nan")) / st.solve_time)
            shares["functions"].append(sum(v for k, v in st.solver_times.items() if k.startswith("nlp_")) / st.solve_time)
            return st.u, st.iterations, True, st.solve_time
        except MpcSolveError as exc:   # the solve time leaves out the cold retry's one-off construction
            return exc.fallback.u if exc.fallback else u_prev, 0, False, exc.solve_time
    return ctl, step, shares


def do_mpc_controller(model, settings: NmpcSettings):  # noqa: ANN001, ANN201
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import do_mpc
    p = model.params
    m = do_mpc.model.Model("continuous", "SX")
    x = m.set_variable("_x", "x", (model.nx, 1))
    u = m.set_variable("_u", "u")
    wind = m.set_variable("_tvp", "wind")
    pref = m.set_variable("_tvp", "pref")
    m.set_rhs("x", model.ode(x, u, wind))
    power = model.output(x, u, wind)[0]
    m.set_expression("power", power)
    m.setup()
    x, u, pref, power = m.x["x"], m.u["u"], m.tvp["pref"], m.aux["power"]   # the set-up model's own symbols
    mpc = do_mpc.controller.MPC(m)
    mpc.settings.n_horizon = N
    mpc.settings.t_step = TS
    mpc.settings.collocation_deg = 2
    mpc.settings.store_full_solution = False
    mpc.settings.nlpsol_opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                                "ipopt.max_iter": settings.max_iter, "ipopt.tol": settings.tol,
                                "ipopt.acceptable_tol": 1e3 * settings.tol, "ipopt.acceptable_iter": 2,
                                "ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-8,
                                "ipopt.warm_start_mult_bound_push": 1e-8, "ipopt.mu_init": 1e-3,
                                "ipopt.nlp_scaling_method": "gradient-based"}
    s = settings
    i = {n: model.index(n) for n in ("tower_top_fa_velocity", "rotor_speed", "generator_speed", "pitch", "pitch_current",
                                     "pitch_rate")}
    twist_rate = x[i["rotor_speed"]] - x[i["generator_speed"]] / p["gear_ratio"]
    scale = state_scale(model)   # the NMPC's normalisations of the tower velocity and the twist rate
    s_vt, s_wr = scale[i["tower_top_fa_velocity"]], scale[i["rotor_speed"]]
    lterm = s.w_power * ((power - pref) / p["rated_power"]) ** 2 + s.w_tower * (x[i["tower_top_fa_velocity"]] / s_vt) ** 2 \
        + s.w_torsion * (twist_rate / s_wr) ** 2 + s.w_fine * (x[i["pitch"]] - p["pitch_min"]) ** 2
    mpc.set_objective(lterm=lterm, mterm=0 * x[0])
    mpc.set_rterm(u=s.w_voltage_move / p["voltage_limit"] ** 2)
    lo = np.full(model.nx, -np.inf)
    hi = np.full(model.nx, np.inf)
    lo[i["pitch_current"]], hi[i["pitch_current"]] = -p["current_limit"], p["current_limit"]
    lo[i["pitch_rate"]], hi[i["pitch_rate"]] = -p["pitch_rate_limit"], p["pitch_rate_limit"]
    lo[i["pitch"]], hi[i["pitch"]] = p["pitch_min"], p["pitch_max"]
    mpc.bounds["lower", "_x", "x"] = lo
    mpc.bounds["upper", "_x", "x"] = hi
    mpc.bounds["lower", "_u", "u"] = -p["voltage_limit"]
    mpc.bounds["upper", "_u", "u"] = p["voltage_limit"]
    mpc.scaling["_x", "x"] = state_scale(model)
    mpc.set_nl_cons("power_max", power / p["rated_power"], ub=1.0 + s.power_margin, soft_constraint=True,
                    penalty_term_cons=s.w_slack)
    tvp = mpc.get_tvp_template()
    current = {"wind": reference_wind(model.turbine), "pref": p["rated_power"]}

    def tvp_fun(t_now):  # noqa: ANN001, ANN202
        for k in range(N + 1):
            tvp["_tvp", k, "wind"] = current["wind"]
            tvp["_tvp", k, "pref"] = current["pref"]
        return tvp
    mpc.set_tvp_fun(tvp_fun)
    mpc.setup()
    ref_ctl = NmpcController(model, settings)
    started = {"done": False}

    def step(xk, v, u_prev):  # noqa: ANN001, ANN202
        current["wind"], current["pref"] = v, float(ref_ctl.power_reference(np.array([v]))[0])
        if not started["done"]:
            mpc.x0 = xk
            mpc.u0 = u_prev
            mpc.set_initial_guess()
            started["done"] = True
        u_k = float(np.array(mpc.make_step(xk)).ravel()[0])
        st = mpc.solver_stats
        return u_k, int(st["iter_count"]), bool(st["success"])
    return step


def measure(t_end: float) -> tuple[dict[str, tuple], object, NmpcSettings, dict[str, float]]:
    """Every controller's closed loop over ``t_end`` s: (name -> (solve times, iterations, power,
    moves, failures), the control model, the settings, and a dict: ``build_s NAME``, the
    construction time (s) of our IPOPT and RTI controllers and of do-mpc's, and
    ``rti_qp_share_median``, the QP's median share of the RTI's solve time, and
    ``ipopt_function_share_median``, the NLP functions' median share of IPOPT's)."""
    turbine = load_turbine()
    model = control_model(turbine)
    wind = turbulence(reference_wind(turbine), t_end + 1.0, seed=1, hub_height=turbine.turbine.hub_height, ti=0.14, dt=TS)
    n = int(round(t_end / TS))
    plant = ModelPlant(model, TS)
    settings = NmpcSettings(sample_time=TS, horizon_steps=N, collocation_degree=2)
    builds = {}   # the controllers' construction times (s)
    for name, make in (("wecs-ocp IPOPT", lambda: ours(model, "ipopt")),
                       ("wecs-ocp RTI", lambda: ours(model, "rti", "hpipm", graded_stages(N))),
                       ("do-mpc IPOPT", lambda: (None, do_mpc_controller(model, settings), []))):
        start = time.perf_counter()
        builds[name] = (make(), time.perf_counter() - start)
    rows = {"wecs-ocp IPOPT": closed_loop(builds["wecs-ocp IPOPT"][0][1], plant, model, wind, n),
            "do-mpc IPOPT": closed_loop(builds["do-mpc IPOPT"][0][1], plant, model, wind, n),
            "wecs-ocp fatrop": closed_loop(ours(model, "fatrop")[1], plant, model, wind, n),
            "IPOPT graded": closed_loop(ours(model, "ipopt", stages=graded_stages(N))[1], plant, model, wind, n),
            "wecs-ocp RTI": closed_loop(builds["wecs-ocp RTI"][0][1], plant, model, wind, n),
            "RTI 40 stages": closed_loop(ours(model, "rti", "hpipm")[1], plant, model, wind, n),
            "RTI qrqp": closed_loop(ours(model, "rti", "qrqp", graded_stages(N))[1], plant, model, wind, n)}
    shares = {"rti_qp_share_median": float(np.median(builds["wecs-ocp RTI"][0][2]["qp"])),
              "ipopt_function_share_median": float(np.median(builds["wecs-ocp IPOPT"][0][2]["functions"]))}
    return rows, model, settings, {**{f"build_s {k}": v[1] for k, v in builds.items()}, **shares}


def run(quick: bool) -> list[dict]:
    """The figures of ``python -m benchmarks``: the speed-up over do-mpc, and the real-time ratios."""
    from benchmarks.report import figure

    rows, model, settings, builds = measure(3.0 if quick else 6.0)
    med = {k: float(np.median(v[0])) for k, v in rows.items()}
    worst = {k: float(np.max(v[0])) for k, v in rows.items()}
    cost = {k: closed_loop_cost(v[2], v[3], model, settings) for k, v in rows.items()}
    realtime = figure("NMPC median solve, the real-time controller (RTI) against do-mpc's converged IPOPT", med["wecs-ocp RTI"],
                      "s", "do-mpc 5.1", med["do-mpc IPOPT"], target=5.0)
    realtime.update(closed_loop_cost=cost["wecs-ocp RTI"], peer_closed_loop_cost=cost["do-mpc IPOPT"],
                    ipopt_closed_loop_cost=cost["wecs-ocp IPOPT"], **builds)
    return [figure("NMPC median solve, IPOPT (same model, horizon, cost, IPOPT options)", med["wecs-ocp IPOPT"], "s",
                   "do-mpc 5.1", med["do-mpc IPOPT"], target=2.0),
            realtime,
            figure("NMPC median solve, real-time iteration (HPIPM, graded grid)", med["wecs-ocp RTI"], "s",
                   "20 % of the sample time", 0.2 * TS, target=1.0),
            figure("NMPC largest solve, real-time iteration (HPIPM, graded grid)", worst["wecs-ocp RTI"], "s",
                   "the sample time", TS, target=1.0),
            figure("NMPC median solve, IPOPT to convergence", med["wecs-ocp IPOPT"], "s",
                   "20 % of the sample time", 0.2 * TS, target=1.0)]


def closed_loop_cost(power, moves, model, settings: NmpcSettings) -> float:  # noqa: ANN001
    """The realised cost sum_k w_P ((P_k - P_rated) / P_rated)^2 + w_du ((u_k - u_{k-1}) / V_lim)^2."""
    P_r, V = model.params["rated_power"], model.params["voltage_limit"]
    return float(settings.w_power * np.sum(((power - P_r) / P_r) ** 2) + settings.w_voltage_move * np.sum((moves / V) ** 2))


def compare_rti_grids(t_end: float) -> int:
    """The RTI's solve time and closed-loop cost on graded grids (fine stages, longer-stage factor)."""
    turbine = load_turbine()
    model = control_model(turbine)
    wind = turbulence(reference_wind(turbine), t_end + 1.0, seed=1, hub_height=turbine.turbine.hub_height, ti=0.14, dt=TS)
    n, plant = int(round(t_end / TS)), ModelPlant(model, TS)
    print(f"{'grid':>22s} {'stages':>7s} {'median ms':>10s} {'max ms':>8s} {'cl cost':>9s}")
    for fine, factor in ((8, 4), (6, 4), (4, 4), (8, 8)):
        stages = graded_stages(N, fine, factor)
        t, _, pw, mv, _ = closed_loop(ours(model, "rti", "hpipm", stages)[1], plant, model, wind, n)
        print(f"{f'{fine} x 1 + {factor}-sample':>22s} {len(stages):7d} {np.median(t) * 1e3:10.2f} {np.max(t) * 1e3:8.2f} "
              f"{closed_loop_cost(pw, mv, model, NmpcSettings()):9.3f}")
    return 0


#: the rows of ``--plant-tolerances``: label, solver, NmpcSettings fields (the RTI on the graded grid)
TOLERANCE_ROWS = (("RTI, HPIPM speed_abs", "rti", {"hpipm_mode": "speed_abs"}),
                  ("RTI, speed, Cholesky", "rti", {"hpipm_mode": "speed", "hpipm_lq": False, "hpipm_iterations": 15}),
                  ("RTI, speed, LQ, 15 it", "rti", {"hpipm_mode": "speed", "hpipm_iterations": 15}),
                  ("RTI, default: LQ, 12 it", "rti", {}),
                  ("RTI, HPIPM balance", "rti", {"hpipm_mode": "balance"}),
                  ("RTI, HPIPM robust", "rti", {"hpipm_mode": "robust"}),
                  ("IPOPT", "ipopt", {}),
                  ("IPOPT, tol 1e-8", "ipopt", {"tol": 1e-8}))


def compare_plant_tolerances(t_end: float, qp_iterations: list[int] | None = None) -> int:
    """The closed-loop cost against the plant integrator's tolerance (1e-8, 1e-9, 1e-10) for the
    rows of :data:`TOLERANCE_ROWS`: the graded RTI with HPIPM's presets, and IPOPT on the uniform
    grid at its default tolerance and to 1e-8: how much of a closed-loop cost is the controller
    and how much the run. With ``qp_iterations``, the default QP (``speed`` on LQ factors) at
    those HPIPM iteration limits instead (the sweep behind :data:`~wecs_ocp.mpc.nmpc.REAL_TIME_QP_ITERATIONS`)."""
    turbine = load_turbine()
    model = control_model(turbine)
    wind = turbulence(reference_wind(turbine), t_end + 1.0, seed=1, hub_height=turbine.turbine.hub_height, ti=0.14, dt=TS)
    n, stages = int(round(t_end / TS)), graded_stages(N)
    print(f"{'controller':>24s} {'plant tol':>10s} {'median ms':>10s} {'max ms':>8s} {'cl cost':>9s}")
    rows = TOLERANCE_ROWS if not qp_iterations else [(f"RTI, LQ, {k} it", "rti", {"hpipm_iterations": k})
                                                     for k in qp_iterations]
    for name, solver, options in rows:
        for tol in (1e-8, 1e-9, 1e-10):
            plant = ModelPlant(model, TS, rtol=tol, atol=tol)
            step = ours(model, solver, "hpipm", stages if solver == "rti" else None, **options)[1]
            t, _, pw, mv, _ = closed_loop(step, plant, model, wind, n)
            print(f"{name:>24s} {tol:10.0e} {np.median(t) * 1e3:10.2f} {np.max(t) * 1e3:8.2f} "
                  f"{closed_loop_cost(pw, mv, model, NmpcSettings()):9.3f}", flush=True)
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=6.0, help="closed-loop duration, s (default 6)")
    ap.add_argument("--rti-grids", action="store_true", help="only the RTI, on four graded grids")
    ap.add_argument("--plant-tolerances", action="store_true",
                    help="only the RTI (HPIPM's presets) and IPOPT (two tolerances), each with the plant at three "
                         "tolerances")
    ap.add_argument("--qp-iterations", type=int, nargs="+", metavar="K",
                    help="with --plant-tolerances: only the RTI's default QP at these HPIPM iteration limits")
    args = ap.parse_args(argv)
    if args.rti_grids:
        return compare_rti_grids(args.t_end)
    if args.plant_tolerances:
        return compare_plant_tolerances(args.t_end, args.qp_iterations)
    rows, model, settings, builds = measure(args.t_end)
    n = int(round(args.t_end / TS))
    P_r = model.params["rated_power"]
    print(f"{n} samples of {TS * 1e3:g} ms, horizon {N} ({N * TS:g} s), {reference_wind(load_turbine()):g} m/s TI 0.14 "
          "seed 1, control-model plant")
    print(f"{'controller':16s} {'median ms':>10s} {'max ms':>9s} {'median/Ts':>10s} {'max/Ts':>8s} {'iters':>6s} "
          f"{'fails':>6s} {'cl cost':>9s} {'P rms kW':>9s}")
    for name, (t, it, pw, mv, fails) in rows.items():
        cost = closed_loop_cost(pw, mv, model, settings)
        print(f"{name:16s} {np.median(t) * 1e3:10.2f} {np.max(t) * 1e3:9.1f} {np.median(t) / TS:10.2f} "
              f"{np.max(t) / TS:8.2f} {np.median(it):6.0f} {fails:6d} {cost:9.3f} {np.sqrt(np.mean((pw - P_r) ** 2)) / 1e3:9.1f}")
    ratio = np.median(rows["do-mpc IPOPT"][0]) / np.median(rows["wecs-ocp IPOPT"][0])
    print(f"median solve time, do-mpc / wecs-ocp: {ratio:.2f}x")
    print(", ".join(f"{k} {v:.3g}" for k, v in builds.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
