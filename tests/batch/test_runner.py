"""The runner in this process (workers = 0): results, manifest, resume, failures, the lock.

Physics check independent of the runner: the static tower-top deflection of a trim is inversely
proportional to the tower's Young's modulus (linear beam), so ``scale.tower.E = 1.1`` must
divide it by 1.1 while the power is unchanged.
"""
from __future__ import annotations

import json
import os

import pytest

from wecs_ocp.batch import KindSpec, Setting, finished, load_sweep, register_kind, run_sweep
from wecs_ocp.batch.kinds import KINDS
from wecs_ocp.batch.runner import LOCK
from wecs_ocp.errors import TrimError, WecsError

TRIMS = """
[[study]]
kind = "trim"
[study.grid]
wind = [8.0, 12.0]
[[study]]
kind = "trim"
name = "stiff tower"
[study.settings]
wind = 12.0
scale.tower.E = 1.1
"""
CALLS: dict[str, int] = {}


def _flaky(turbine, settings, seed):
    CALLS[settings["mode"]] = CALLS.get(settings["mode"], 0) + 1
    if settings["mode"] == "trim-error":
        raise TrimError("no steady state at this point (test)")
    if settings["mode"] == "bug":
        raise ZeroDivisionError("a bug in a kind (test)")
    if settings["mode"] == "not-json":
        return {"x": object()}
    return {"seed": seed, "x": settings["x"]}


@pytest.fixture
def flaky_kind():
    register_kind(KindSpec("flaky", _flaky, {"mode": Setting("str", "ok"), "x": Setting("float", 0.0)}))
    CALLS.clear()
    yield
    KINDS.pop("flaky")


def _manifest(folder):
    return json.loads((folder / "manifest.json").read_text())


def test_trims_stored_with_inputs_and_resume_skips_them(sweep_file):
    sweep = load_sweep(sweep_file(TRIMS))
    s1 = run_sweep(sweep, workers=0)
    assert (s1.cases_total, s1.cases_done, s1.cases_failed, s1.cases_skipped) == (3, 3, 0, 0)
    folder = sweep.results_dir
    files = sorted((folder / "cases" / "trim").glob("*.json"))
    assert [f.stem for f in files] == sorted(c.case_id for c in sweep.cases)
    res = {c.case_id: json.loads((folder / c.result_name).read_text()) for c in sweep.cases}
    base, stiff = (res[c.case_id]["result"] for c in sweep.cases[1:])
    assert base["residual_norm"] < 1e-6 and base["units"]["electrical_power"] == "W"
    assert stiff["signals"]["tower_top_fa"] == pytest.approx(base["signals"]["tower_top_fa"] / 1.1, rel=1e-6)
    assert stiff["signals"]["electrical_power"] == pytest.approx(base["signals"]["electrical_power"], rel=1e-9)
    m = _manifest(folder)
    assert m["counts"] == {"pending": 0, "done": 3, "failed": 0} and m["turbine_sha256"] == sweep.turbine_sha256
    assert not (folder / LOCK).exists()

    s2 = run_sweep(load_sweep(sweep_file(TRIMS)), workers=0)
    assert (s2.cases_done, s2.cases_failed, s2.cases_skipped) == (0, 0, 3)

    # a lost and a truncated result are computed again; the others are left alone
    (folder / sweep.cases[0].result_name).unlink()
    (folder / sweep.cases[1].result_name).write_text('{"case_id": "x", "inputs": {', encoding="utf-8")
    mtime = os.stat(folder / sweep.cases[2].result_name).st_mtime_ns
    s3 = run_sweep(sweep, workers=0)
    assert (s3.cases_done, s3.cases_skipped) == (2, 1)
    assert all(finished(folder, c) for c in sweep.cases)
    assert os.stat(folder / sweep.cases[2].result_name).st_mtime_ns == mtime


def test_failures_are_recorded_and_the_sweep_goes_on(sweep_file, flaky_kind):
    text = ("retries = 2\n[[study]]\nkind = \"flaky\"\ngrid.mode = [\"ok\", \"trim-error\", \"bug\", \"not-json\"]\n"
            "grid.x = [1.0, 2.0]\n")
    sweep = load_sweep(sweep_file(text))
    seen = []
    s = run_sweep(sweep, workers=0, progress=lambda k, n, case, state: seen.append((k, n, state)))
    assert (s.cases_total, s.cases_done, s.cases_failed) == (8, 2, 6)
    assert seen[0] == (0, 8, "started") and [k for k, _, _ in seen[1:]] == list(range(1, 9))
    assert CALLS == {"ok": 2, "trim-error": 2, "bug": 2 * 3, "not-json": 2}   # a WecsError is not retried, a bug twice
    m = _manifest(sweep.results_dir)
    errors = {e["settings"]["mode"]: e["error"] for e in m["cases"] if e["state"] == "failed"}
    assert errors["trim-error"].startswith("TrimError: no steady state")
    assert errors["bug"] == "ZeroDivisionError: a bug in a kind (test) (after 3 attempts)"
    assert "not JSON-able" in errors["not-json"]
    assert len(list(sweep.results_dir.glob("cases/flaky/*"))) == 2     # failed cases leave no result file
    # started again: the failed cases are tried again, the finished ones skipped
    s2 = run_sweep(sweep, workers=0, retries=0)
    assert (s2.cases_done, s2.cases_failed, s2.cases_skipped) == (0, 6, 2)


def test_a_running_sweep_locks_its_folder_and_a_stale_lock_is_taken_over(sweep_file, flaky_kind):
    sweep = load_sweep(sweep_file("[[study]]\nkind = \"flaky\"\n"))
    folder = sweep.results_dir
    folder.mkdir()
    import socket
    (folder / LOCK).write_text(f"{socket.gethostname()} {os.getpid()}", encoding="utf-8")   # alive: this process
    with pytest.raises(WecsError, match="in use by another sweep"):
        run_sweep(sweep, workers=0)
    (folder / LOCK).write_text(f"{socket.gethostname()} 999999999", encoding="utf-8")        # no such process
    assert run_sweep(sweep, workers=0).cases_done == 1 and not (folder / LOCK).exists()


def test_a_foreign_manifest_is_refused(sweep_file, flaky_kind):
    sweep = load_sweep(sweep_file("[[study]]\nkind = \"flaky\"\n"))
    sweep.results_dir.mkdir()
    (sweep.results_dir / "manifest.json").write_text('["not", "ours"]', encoding="utf-8")
    with pytest.raises(WecsError, match="not a manifest"):
        run_sweep(sweep, workers=0)
