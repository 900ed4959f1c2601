"""The runner on a dask LocalCluster: 2 workers, resume, a worker killed mid-sweep, failures.

Needs dask.distributed (extra ``batch``); skipped without it. About 15 s on 2 cores.
"""
from __future__ import annotations

import json
import os
import signal
import sys

import pytest

distributed = pytest.importorskip("distributed", reason="dask.distributed is not installed (pip install 'wecs-ocp[batch]')")
import cloudpickle  # noqa: E402  (comes with distributed)

from wecs_ocp.batch import KindSpec, Setting, finished, load_sweep, register_kind, run_sweep  # noqa: E402
from wecs_ocp.batch.kinds import KINDS  # noqa: E402
from wecs_ocp.linear.surface import preset_model  # noqa: E402
from wecs_ocp.linear.trim import operating_point  # noqa: E402
from wecs_ocp.parameters import load_turbine  # noqa: E402

TRIMS = "[[study]]\nkind = \"trim\"\n[study.settings]\npreset = \"reduced\"\n[study.grid]\nwind = [10.0, 12.0, 14.0, 16.0]\n"
# simulations of about a second each, so that a worker can be killed in the middle of one
SIMS = ("retries = 3\n[[study]]\nkind = \"simulate\"\n[study.grid]\nwind = [7.0, 8.0, 9.0, 10.0, 11.0, 12.0]\n"
        "[study.settings]\nt_end = 1.0\ndt = 0.1\n")


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as c, distributed.Client(c) as client:
        yield c, client


def _results(sweep):
    files = sorted(sweep.results_dir.glob("cases/*/*.json"))
    return files, [json.loads(f.read_text()) for f in files]


def test_trims_on_two_local_workers_then_resume_skips_all(sweep_file):
    sweep = load_sweep(sweep_file(TRIMS))
    s = run_sweep(sweep, workers=2)
    assert (s.cases_total, s.cases_done, s.cases_failed, s.cases_skipped) == (4, 4, 0, 0)
    files, results = _results(sweep)
    assert len(files) == 4 and len({r["meta"]["worker"] for r in results}) <= 2
    # the values are those of a trim computed here, directly
    model = preset_model(load_turbine(), "reduced")
    for r in results:
        op = operating_point(model, r["inputs"]["settings"]["wind"])   # the kind schedules the pitch
        assert r["result"]["signals"]["electrical_power"] == pytest.approx(op.value(model.signals["electrical_power"]),
                                                                           rel=1e-9)
    s2 = run_sweep(load_sweep(sweep_file(TRIMS)), workers=2)
    assert (s2.cases_done, s2.cases_failed, s2.cases_skipped) == (0, 0, 4)


def test_killed_worker_case_is_retried_and_nothing_is_lost_or_duplicated(sweep_file, cluster):
    c, client = cluster
    sweep = load_sweep(sweep_file(SIMS))
    killed: dict[str, object] = {}

    def kill_one(k, n, case, state):
        if case is None or killed:
            return
        busy = [addr for addr, keys in client.processing().items() if keys]
        if not busy:   # between tasks: try again at the next case's report
            return
        pids = client.run(os.getpid)
        victim = busy[0]
        killed["pid"] = pids[victim]
        killed["keys"] = list(client.processing()[victim])
        os.kill(pids[victim], signal.SIGKILL)

    s = run_sweep(sweep, scheduler=c.scheduler_address, progress=kill_one)
    assert killed and killed["keys"]
    assert (s.cases_total, s.cases_done, s.cases_failed) == (6, 6, 0)
    files, results = _results(sweep)
    assert sorted(f.stem for f in files) == sorted(c.case_id for c in sweep.cases)    # every case, once
    assert all(finished(sweep.results_dir, c) for c in sweep.cases)
    by_id = {r["case_id"]: r for r in results}
    for key in killed["keys"]:                  # the cases the dead worker held ran again elsewhere
        assert not by_id[key.removeprefix("wecs-ocp-")]["meta"]["worker"].endswith(f":{killed['pid']}")
    for r in results:                           # the energy audit closes, the wind is the case's
        assert r["result"]["energy_balance_rel_error"] < 1e-3
        assert r["result"]["wind"]["mean"] == pytest.approx(r["inputs"]["settings"]["wind"], rel=1e-12)
    m = json.loads((sweep.results_dir / "manifest.json").read_text())
    assert m["counts"] == {"pending": 0, "done": 6, "failed": 0} and len(m["cases"]) == 6


def _broken(turbine, settings, seed):
    raise RuntimeError(f"broken kind, seed {seed}")


def test_a_case_failing_every_retry_is_recorded_and_the_sweep_goes_on(sweep_file, cluster):
    c, _ = cluster
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    register_kind(KindSpec("broken", _broken, {"x": Setting("float", 0.0)}))
    try:
        sweep = load_sweep(sweep_file(TRIMS.replace("wind = [10.0, 12.0, 14.0, 16.0]", "wind = [10.0]")
                                      + "[[study]]\nkind = \"broken\"\nseeds = [7]\n"))
        s = run_sweep(sweep, scheduler=c.scheduler_address, retries=1)
    finally:
        KINDS.pop("broken")
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert (s.cases_done, s.cases_failed) == (1, 1)
    m = json.loads((sweep.results_dir / "manifest.json").read_text())
    (failed,) = [e for e in m["cases"] if e["state"] == "failed"]
    assert failed["error"] == "RuntimeError: broken kind, seed 7 (after 2 attempts)"
