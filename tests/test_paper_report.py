"""The paper report: the paper's values beside the model's in every figure that has a counterpart, reasons once,
rows labelled by the window used, progress on stderr, --no-data."""
import json

import numpy as np
import pytest

from wecs_ocp.cli import main
from wecs_ocp.paper import REASON_POLAR, Row, reason_legend, reported, table_markdown
from wecs_ocp.plotting.timeseries import figures
from wecs_ocp.scenarios import run, scenario_wind


def test_reported_values_are_the_papers():
    r = reported()
    assert r["lss_torque"].value == 140.067e3 and r["lss_torque"].figure == "Fig. 38"
    assert r["electrical_power"].value == 733e3 and r["blade_tip_deflection_with_tower_max"].value == 0.45
    assert [r[f"tangential_force_s{i}"].value for i in (1, 2, 3)] == [1450.0, 1500.0, 1200.0]
    assert all(v.source and v.figure.startswith("Fig") for v in r.values())


def test_each_reason_once():
    rows = [Row(f"q{i}", "N", 1.0, 2.0, 0.1, REASON_POLAR) for i in range(11)] + [Row("ok", "-", 1.0, 1.0, 0.1, "exact")]
    text = table_markdown(rows) + "\n" + reason_legend(rows)
    assert text.count(REASON_POLAR) == 1 and "exact" not in text
    assert text.count("| [A] |") == 11


@pytest.fixture(scope="module")
def paper_run(turbine):
    return run(turbine, scenario_wind("paper-constant", turbine), preset="dq", t_end=1.0, controller="none", pitch=0.0)


def test_figures_show_the_papers_values(paper_run):
    figs = figures(paper_run.model, paper_run.series, reported=True)

    def paper_lines(name):
        return {line.get_label(): line for fig in [figs[name]] for ax in fig.axes for line in ax.get_lines()
                if line.get_label().startswith("paper")}
    torque = paper_lines("torques")
    assert np.allclose(torque["paper (Fig. 38): 140,067 N m, over 50-100 s"].get_ydata(), 140.067)
    assert len(paper_lines("forces")) == 3 and len(paper_lines("powers")) == 2
    assert len(paper_lines("deflections")) == 3 and len(paper_lines("gearbox")) == 1
    tips = [line for line in figs["deflections"].axes[1].get_lines() if line.get_label().startswith("blade ")]
    assert len({(line.get_linestyle(), line.get_marker()) for line in tips}) == len(tips) == 4


def test_paper_command(capsys, tmp_path):
    assert main(["paper", "--out", str(tmp_path), "--t-end", "3", "--no-variable", "--no-data", "--json"]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["data"] == [] and not list(tmp_path.glob("*.csv"))
    quantities = [r["quantity"] for r in out["comparison"]]
    assert "low-speed shaft torque (1.5-3 s)" in quantities and not any("50-100" in q for q in quantities)
    progress = captured.err.strip().splitlines()
    assert len(progress) >= 5 and all(line.startswith("paper") for line in progress)
    report = (tmp_path / "report.md").read_text()
    assert "(the paper's are over 50-100 s" in report and report.count("the run ends before the paper's window") == 1
    torque = next(r for r in out["comparison"] if r["quantity"].startswith("low-speed shaft torque"))
    assert not torque["agrees"] and "ends before the paper's window" in torque["reason"]
    assert main(["paper", "--out", str(tmp_path), "--t-end", "1", "--no-variable", "--no-data", "--quiet", "--json"]) == 0
    assert capsys.readouterr().err == ""


def test_paper_command_on_the_quasi_static_gearbox(capsys, tmp_path):
    assert main(["paper", "--out", str(tmp_path), "--t-end", "1", "--gearbox", "quasi-static", "--no-variable",
                 "--no-data", "--quiet", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["gearbox"] == "quasi-static" and out["preset"] == "dq"
    assert (tmp_path / "report.md").read_text().startswith("# Paper reproduction: Khaouch et al. (2016), preset `dq`, "
                                                          "quasi-static gearbox")
    assert main(["paper", "--out", str(tmp_path), "--preset", "reduced", "--gearbox", "quasi-static"]) == 2
    assert "the reduced preset has its equivalent shaft" in capsys.readouterr().err
