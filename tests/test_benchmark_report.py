"""``python -m benchmarks``: each figure beside its previous ratio, and the docs' table written from the report."""
from __future__ import annotations

import pytest

from benchmarks.report import (
    MARK_END,
    MARK_START,
    TARGETS_END,
    TARGETS_START,
    figure,
    main,
    markdown,
    targets_table,
    with_previous,
    write_docs,
)


def _report(ratio: float) -> dict:
    row = {"bench": "bench_x", **figure("solve", 1.0, "s", "peer", ratio, target=2.0)}
    return {"date": "2026-12-24", "quick": True, "figures": [row], "errors": {},
            "machine": {"cpu": "cpu", "cores": 2, "load_average_1min": 0.5, "python": "3.11", "libraries": {}}}


def test_each_figure_is_compared_with_the_previous_report():
    now = with_previous(_report(3.0), _report(2.0))
    row = now["figures"][0]
    assert row["previous_ratio"] == 2.0 and row["change_percent"] == pytest.approx(50.0)
    assert "| 2 | +50 % |" in markdown(now) and "Previous: the report of 2026-12-24." in markdown(now)
    first = with_previous(_report(3.0), None)["figures"][0]
    assert first["previous_ratio"] is None and first["change_percent"] is None


def test_the_docs_table_is_replaced_between_the_markers(tmp_path):
    page = tmp_path / "benchmarks.md"
    page.write_text(f"# Benchmarks\n\nabove\n{MARK_START}\nold table\n{MARK_END}\nbelow\n")
    write_docs(page, "| new | table |\n")
    assert page.read_text() == f"# Benchmarks\n\nabove\n{MARK_START}\n| new | table |\n{MARK_END}\nbelow\n"


def test_a_docs_file_without_markers_is_refused_before_any_bench(tmp_path, capsys):
    page = tmp_path / "plain.md"
    page.write_text("# no markers\n")
    with pytest.raises(SystemExit) as exc:
        main(["--only", "bench_mpc", "--docs", str(page), "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    assert "expected a file with the lines" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_readme_gets_the_targets_and_whether_each_is_met(tmp_path):
    """Only the figures with a target, with a met/not-met column that follows the ratio."""
    report = _report(3.0)
    report["figures"].append({"bench": "bench_x", **figure("untargeted", 1.0, "s", "peer", 5.0)})
    report["figures"].append({"bench": "bench_x", **figure("slow one", 1.0, "s", "peer", 1.5, target=2.0)})
    page = tmp_path / "README.md"
    page.write_text(f"intro\n{TARGETS_START}\nold\n{TARGETS_END}\nrest\n")
    write_docs(page, markdown(report), targets_table(report))
    text = page.read_text()
    assert "| solve | 3 | >= 2 | yes |" in text and "| slow one | 1.5 | >= 2 | **no** |" in text
    assert "untargeted" not in text and text.startswith("intro\n") and text.endswith("rest\n")


def test_tables_are_written_from_a_saved_report_without_running_a_bench(tmp_path):
    import json

    saved = tmp_path / "report.json"
    saved.write_text(json.dumps(_report(3.0)))
    page = tmp_path / "benchmarks.md"
    page.write_text(f"{MARK_START}\n{MARK_END}\n")
    previous = tmp_path / "previous.json"
    assert main(["--from-report", str(saved), "--docs", str(page), "--out", str(tmp_path / "out"),
                 "--previous", str(previous), "--save-previous"]) == 0
    assert "| bench_x | solve |" in page.read_text()
    assert json.loads(previous.read_text()) == _report(3.0)


def test_a_report_with_a_failed_bench_publishes_nothing(tmp_path, capsys):
    """A bench that failed (a missing peer, say) leaves the docs' tables and the previous report as they were."""
    import json

    failed = {**_report(3.0), "errors": {"bench_y": "ModuleNotFoundError: No module named 'peer'"}}
    saved = tmp_path / "report.json"
    saved.write_text(json.dumps(failed))
    page = tmp_path / "benchmarks.md"
    page.write_text(f"{MARK_START}\nold table\n{MARK_END}\n")
    previous = tmp_path / "previous.json"
    previous.write_text(json.dumps(_report(1.0)))
    assert main(["--from-report", str(saved), "--docs", str(page), "--out", str(tmp_path / "out"),
                 "--previous", str(previous), "--save-previous"]) == 1
    assert "old table" in page.read_text() and json.loads(previous.read_text()) == _report(1.0)
    assert "not published" in capsys.readouterr().err and (tmp_path / "out" / "report.json").is_file()
