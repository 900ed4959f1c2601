"""`wecs-ocp simulate`, `paper` and `diagram`: JSON contract, files, bad input."""
import json
from collections import Counter

import pytest
from matplotlib.image import imread

from wecs_ocp import load_turbine
from wecs_ocp.cli import main
from wecs_ocp.diagram import diagram_figure, model_graph
from wecs_ocp.model.turbine import build_model
from wecs_ocp.results import TimeSeries

SIMULATE_KEYS = ["lss_torque_nm", "hss_torque_nm", "gear_ratio", "rotor_speed_rad_s", "aero_power_w", "lss_power_w",
                 "hss_power_w", "electrical_power_w", "section_tangential_force_n", "tower_top_deflection_max_m",
                 "blade_tip_deflection_max_m", "gearbox_vibration_max_m", "energy_balance_rel_error", "wall_time_s",
                 "realtime_factor", "preset", "t_end_s", "controller"]


def test_simulate_json_and_files(capsys, tmp_path):
    out, plots = tmp_path / "run.csv", tmp_path / "figs"
    assert main(["simulate", "--scenario", "paper-constant", "--t-end", "12", "--json", "--out", str(out),
                 "--plot", str(plots), "--controller", "none"]) == 0
    s = json.loads(capsys.readouterr().out)
    for k in SIMULATE_KEYS:
        assert k in s
    assert s["preset"] == "dq" and s["t_end_s"] == pytest.approx(12.0) and s["controller"] == "none"
    assert len(s["section_tangential_force_n"]) == 3
    assert s["energy_balance_rel_error"] < 1e-4
    assert s["gear_ratio"] == pytest.approx(60.0, rel=1e-3)
    work = s["integrator"]                       # IDAS's counters: every step evaluates the residual at least once
    assert work["residual_evaluations"] >= work["integrator_steps"] > 0 and work["jacobian_evaluations"] >= 1
    assert 0 < work["residual_time_s"] + work["jacobian_time_s"] < s["wall_time_s"]
    assert "derived.aero_power" in TimeSeries.from_csv(out).names
    assert len(list(plots.glob("*.png"))) >= 6


@pytest.mark.parametrize("args, message", [
    (["simulate", "--scenario", "paper-constant", "--t-end", "-1"], "--t-end must be positive"),
    (["simulate", "--scenario", "paper-constant", "--out", "x.txt"], "expected a file name ending in .csv, .nc"),
    (["simulate", "--wind-file", "no/such.csv"], "cannot read the wind file"),
    (["simulate", "--scenario", "ntm", "--mean-wind", "-3"], "--mean-wind must be positive"),
    (["paper", "--t-end", "0"], "--t-end must be positive"),
    (["simulate", "--scenario", "ntm", "--preset", "reduced", "--gearbox", "quasi-static"],
     "--gearbox quasi-static is an option of the staged gearbox"),
    (["simulate", "--scenario", "ntm", "--turbine", "nrel5mw", "--gearbox", "quasi-static"],
     "this turbine has a ratio drivetrain, without gear meshes"),
    (["simulate", "--scenario", "ntm", "--controller", "mpc", "--gearbox", "quasi-static"],
     "the MPC run builds its own plant with the flexible gearbox"),
])
def test_bad_arguments(capsys, args, message):
    assert main(args) == 2
    assert message in capsys.readouterr().err


def test_failed_run_writes_partial_results(capsys, tmp_path):
    wind_file = tmp_path / "gust.csv"
    wind_file.write_text("time_s,wind_m_s\n0,10\n1,10\n1.2,400\n3,400\n")
    out = tmp_path / "partial.csv"
    assert main(["simulate", "--wind-file", str(wind_file), "--out", str(out), "--controller", "none"]) == 2
    err = capsys.readouterr().err
    assert "left the region where the model holds" in err and "Partial results (0 to" in err
    partial = TimeSeries.from_csv(out)
    assert not partial.meta["complete"] and 1.0 <= partial.t[-1] < 3.0


def test_paper_report(capsys, tmp_path):
    assert main(["paper", "--out", str(tmp_path), "--t-end", "15", "--no-variable", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    rows = {r["quantity"]: r for r in out["comparison"]}
    assert rows["blade root torque, 100 N on each section"]["agrees"] and \
        rows["blade root torque, 100 N on each section"]["figure"] == "Fig. 15"
    assert rows["gearbox input/output torque ratio"]["agrees"]
    assert (tmp_path / "report.md").read_text().count("![") >= 8
    assert (tmp_path / "paper-constant.csv").exists()


def test_diagram(capsys, tmp_path):
    """The diagram is the turbine's power path: each blade root bonded to the hub (flap and edge
    force and moment) and to its pitch bearing, the hub to the tower top (fore-aft and side-side
    force and moment) and to the drivetrain, the drivetrain to the generator, the generator to the
    grid (d and q); and the figure draws every node of that graph."""
    assert main(["diagram", "--preset", "dq", "--out", str(tmp_path / "d.png")]) == 0
    assert "written to" in capsys.readouterr().out
    model = build_model(load_turbine(), "dq")
    w, h = diagram_figure(model).get_size_inches() * 110   # the figure's own size at the CLI's 110 dpi
    assert imread(tmp_path / "d.png").shape[:2] == (round(h), round(w))
    graph = model_graph(model)
    bonds = Counter(tuple(sorted((u, v))) for u, v, d in graph.edges(data=True) if d["kind"] == "bond")
    want = {**{(f"blade{b}", "hub"): 4 for b in (1, 2, 3)}, **{(f"blade{b}", f"pitch{b}"): 1 for b in (1, 2, 3)},
            ("hub", "tower"): 4, ("drivetrain", "hub"): 1, ("drivetrain", "generator"): 1, ("generator", "grid"): 2}
    assert dict(bonds) == want
    signal_only = {"windfield", "aero1", "aero2", "aero3", "pitch1_control", "pitch2_control", "pitch3_control"}
    assert set(graph.nodes) == {n for pair in want for n in pair} | signal_only | {"inputs"}
    ax = diagram_figure(model).axes[0]
    drawn = {t.get_gid() for t in ax.texts if (t.get_gid() or "").startswith("node:")}
    assert drawn == {f"node:{n}" for n in graph.nodes}
    assert f"{len(model.dae.components)} components, 23 bonds" in ax.get_title()
