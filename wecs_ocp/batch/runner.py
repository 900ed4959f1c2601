"""Run a sweep on dask.distributed (or in this process), with atomic results, a manifest and resume.

Who writes what: the workers only compute (a case's function returns a dict); this process, the
client, is the single writer of the results folder. Each finished case is written at once,
atomically, to ``cases/<kind>/<case_id>.json`` together with its inputs, and the manifest is
rewritten (atomically, at most once a second and at the end) with every case's state. So:

- a result file exists only for a finished case and is complete; its name is the hash of the
  case's inputs, so a case can never be stored twice;
- a sweep started again reads the result files (not the manifest) to find what is finished and
  runs only the rest;
- a worker that dies takes only the case it was running with it: the scheduler runs that case
  again on another worker (``retries`` times at most, dask's ``allowed-failures``);
- a case whose function raises a :class:`~wecs_ocp.errors.WecsError` (a trim that does not
  converge, a simulation that fails) is recorded as failed with the message at once, since it is
  deterministic; any other exception is retried ``retries`` times, then recorded as failed with
  its type and message. The sweep goes on either way.
"""
from __future__ import annotations

import contextlib
import datetime as _dt
import logging
import os
import socket
import time
import warnings
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..cache import Cache
from ..errors import ParameterError, WecsError, is_interrupt
from .kinds import KindFunction, get_kind
from .spec import Case, Sweep, scaled_turbine, turbine_from_text
from .store import MANIFEST, MANIFEST_SCHEMA, atomic_write_json, bundle_sha256, canonical_json, read_json

Progress = Callable[[int, int, Case | None, str], None]
LOCK = ".lock"


@dataclass(frozen=True)
class SweepSummary:
    """Counts of one run of a sweep (``cases_done`` and ``cases_failed`` in this run; ``cases_skipped``
    finished before it), its wall time (s) and the results folder."""

    cases_total: int
    cases_done: int
    cases_failed: int
    cases_skipped: int
    wall_time_s: float
    results_dir: str

    def to_dict(self) -> dict[str, Any]:
        return {"cases_total": self.cases_total, "cases_done": self.cases_done, "cases_failed": self.cases_failed,
                "cases_skipped": self.cases_skipped, "wall_time_s": self.wall_time_s, "results_dir": self.results_dir}


# ---- worker side ---------------------------------------------------------------------------
_TURBINES: Cache[Any] = Cache(32)


def run_case(function: KindFunction, turbine_text: str, settings: Mapping[str, Any], seed: int,
             turbine_files: tuple[tuple[str, str], ...] = ()) -> dict[str, Any]:
    """Run one case (on a worker): ``{"ok": True, "result", "wall_time_s", "worker"}`` or, for a
    WecsError, ``{"ok": False, "error"}``. Any other exception propagates (dask retries it).
    ``turbine_files``: the files the turbine file references (:func:`~.spec.referenced_files`)."""
    start = time.perf_counter()
    sha = bundle_sha256(turbine_text, turbine_files)
    scales = canonical_json({k: v for k, v in settings.items() if k.startswith("scale.")})
    worker = f"{socket.gethostname()}:{os.getpid()}"
    try:
        turbine = _TURBINES.get((sha, scales), lambda: scaled_turbine(turbine_from_text(turbine_text, turbine_files),
                                                                          dict(settings)))
        result = function(turbine, settings, seed)
    except WecsError as exc:
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}", "worker": worker}
    return {"ok": True, "result": result, "wall_time_s": time.perf_counter() - start, "worker": worker}


# ---- client side ---------------------------------------------------------------------------
def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


def finished(results_dir: Path, case: Case) -> bool:
    """Whether a complete result of exactly this case is stored."""
    obj = read_json(results_dir / case.result_name)
    return (isinstance(obj, dict) and "result" in obj and isinstance(obj.get("inputs"), dict)
            and canonical_json(obj["inputs"]) == canonical_json(case.inputs))


@contextlib.contextmanager
def _lock(folder: Path) -> Iterator[None]:
    path = folder / LOCK
    me = f"{socket.gethostname()} {os.getpid()}"
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600)
        except FileExistsError:
            host, _, pid = path.read_text(encoding="utf-8", errors="replace").partition(" ")
            if host == socket.gethostname() and pid.strip().isdigit() and not _alive(int(pid)):
                path.unlink(missing_ok=True)   # stale: its sweep was killed
                continue
            raise WecsError(f"results folder {folder} is in use by another sweep ({host} pid {pid.strip()}); wait for it "
                            f"to finish, or delete {path} if that sweep is no longer running") from None
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(me)
        break
    try:
        yield
    finally:
        path.unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class _Book:
    """The client's record of every case's state, written to the manifest."""

    def __init__(self, sweep: Sweep, folder: Path) -> None:
        self.sweep, self.folder = sweep, folder
        self.entries: dict[str, dict[str, Any]] = {}
        for case in sweep.cases:
            done = finished(folder, case)
            self.entries[case.case_id] = {
                "case_id": case.case_id, "kind": case.kind, "study": case.study, "settings": case.settings,
                "seed": case.seed, "turbine_sha256": case.turbine_sha256, "state": "done" if done else "pending",
                "result_file": case.result_name if done else None, "error": None}
        self.skipped = sum(e["state"] == "done" for e in self.entries.values())
        self.done = self.failed = 0
        self._written = 0.0

    def record(self, case: Case, outcome: dict[str, Any]) -> str:
        entry = self.entries[case.case_id]
        if outcome.get("ok"):
            try:
                atomic_write_json(self.folder / case.result_name, {
                    "case_id": case.case_id, "inputs": case.inputs, "study": case.study, "result": outcome["result"],
                    "meta": {"wall_time_s": outcome["wall_time_s"], "worker": outcome["worker"], "finished_at": _now(),
                             "wecs_ocp_version": _version()}})
            except (TypeError, ValueError) as exc:   # a kind that returned something JSON cannot hold
                outcome = {"ok": False, "error": f"the result of kind '{case.kind}' is not JSON-able ({exc})"}
        if outcome.get("ok"):
            entry.update(state="done", result_file=case.result_name, error=None)
            self.done += 1
        else:
            entry.update(state="failed", result_file=None, error=str(outcome["error"]))
            self.failed += 1
        self.write(force=False)
        return str(entry["state"])

    def write(self, force: bool = True) -> None:
        if not force and time.monotonic() - self._written < 1.0:
            return
        s = self.sweep
        counts = {k: sum(e["state"] == k for e in self.entries.values()) for k in ("pending", "done", "failed")}
        atomic_write_json(self.folder / MANIFEST, {
            "schema": MANIFEST_SCHEMA, "sweep": s.name, "source": s.source, "turbine": s.turbine_label,
            "turbine_sha256": s.turbine_sha256, "updated_at": _now(), "counts": counts,
            "cases": list(self.entries.values())})
        self._written = time.monotonic()


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("wecs-ocp")
    except PackageNotFoundError:
        return "unknown"


def run_sweep(sweep: Sweep, *, workers: int | None = None, scheduler: str | None = None,
              retries: int | None = None, progress: Progress | None = None) -> SweepSummary:
    """Run every case of ``sweep`` not finished yet and record it in ``sweep.results_dir``.

    Parameters
    ----------
    workers : int, optional
        Worker processes of a dask ``LocalCluster`` (one thread each; default: the CPU count).
        0 runs the cases one after another in this process, without dask.
    scheduler : str, optional
        Address of a running dask scheduler (``tcp://HOST:PORT``) instead of a LocalCluster. Its
        workers need wecs-ocp installed; the results are written by this process, so the workers
        need no shared file system.
    retries : int, optional
        Extra attempts per case (default ``sweep.retries``).
    progress : callable, optional
        ``progress(0, to_run, None, "started")`` once, then ``progress(finished, to_run, case, state)``
        after each case, state "done" or "failed".

    Raises
    ------
    WecsError
        dask is not installed, the results folder is in use by another sweep, or the scheduler
        cannot be reached.
    """
    if workers is not None and scheduler is not None:
        raise ParameterError("give either workers (a local cluster) or a scheduler address, not both")
    if workers is not None and workers < 0:
        raise ParameterError(f"workers must be >= 0, got {workers}")
    tries = sweep.retries if retries is None else retries
    if tries < 0:
        raise ParameterError(f"retries must be >= 0, got {tries}")
    start = time.perf_counter()
    folder = sweep.results_dir
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"results folder {folder}: cannot create it ({exc})") from None
    old = read_json(folder / MANIFEST)
    if old is not None and (not isinstance(old, dict) or old.get("schema") != MANIFEST_SCHEMA):
        raise ParameterError(f"{folder / MANIFEST}: not a manifest of schema {MANIFEST_SCHEMA}; choose another results folder")
    with _lock(folder):
        book = _Book(sweep, folder)
        todo = [c for c in sweep.cases if book.entries[c.case_id]["state"] != "done"]
        try:
            if todo:
                if progress is not None:
                    progress(0, len(todo), None, "started")
                if workers == 0:
                    _run_here(todo, sweep, book, tries, progress)
                else:
                    _run_dask(todo, sweep, book, tries, progress, workers, scheduler)
        finally:
            book.write()
    return SweepSummary(cases_total=len(sweep.cases), cases_done=book.done, cases_failed=book.failed,
                        cases_skipped=book.skipped, wall_time_s=time.perf_counter() - start, results_dir=str(folder))


def _run_here(todo: list[Case], sweep: Sweep, book: _Book, tries: int, progress: Progress | None) -> None:
    for k, case in enumerate(todo, start=1):
        function = get_kind(case.kind).function
        for attempt in range(tries + 1):
            try:
                outcome = run_case(function, sweep.turbine_text, case.settings, case.seed, sweep.turbine_files)
                break
            except Exception as exc:  # noqa: BLE001 - a bug in a kind: retried, then recorded, the sweep goes on
                if is_interrupt(exc):   # Ctrl-C inside a CasADi call: no bug, the user stops the sweep
                    raise
                outcome = {"ok": False, "error": f"{type(exc).__name__}: {exc} (after {attempt + 1} attempts)"}
        state = book.record(case, outcome)
        if progress is not None:
            progress(k, len(todo), case, state)


def _run_dask(todo: list[Case], sweep: Sweep, book: _Book, tries: int, progress: Progress | None,
              workers: int | None, scheduler: str | None) -> None:
    try:
        import dask
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise WecsError("the batch runner needs dask.distributed: pip install 'wecs-ocp[batch]' "
                        "(or run the cases in this process with workers = 0, --workers 0)") from None
    with contextlib.ExitStack() as stack:
        if scheduler is None:
            n = workers if workers is not None else (os.cpu_count() or 1)
            stack.enter_context(dask.config.set({"distributed.scheduler.allowed-failures": tries}))
            with warnings.catch_warnings():   # "Port 8787 is already in use": it then takes a free port, as it should
                warnings.filterwarnings("ignore", message="Port .* is already in use", category=UserWarning)
                cluster = stack.enter_context(LocalCluster(n_workers=min(n, len(todo)), threads_per_worker=1,
                                                           processes=True, host="127.0.0.1", dashboard_address=None,
                                                           silence_logs=logging.CRITICAL))
            client = stack.enter_context(Client(cluster))
        else:
            try:
                client = stack.enter_context(Client(scheduler, timeout="10s"))
            except OSError as exc:
                raise WecsError(f"--scheduler {scheduler}: cannot connect ({exc}); expected tcp://HOST:PORT of a running "
                                "dask scheduler") from None
        by_key: dict[str, Case] = {}
        futures = []
        for case in todo:
            key = f"wecs-ocp-{case.case_id}"
            by_key[key] = case
            futures.append(client.submit(run_case, get_kind(case.kind).function, sweep.turbine_text, case.settings,
                                         case.seed, sweep.turbine_files, key=key, retries=tries, pure=False))
        for k, future in enumerate(as_completed(futures), start=1):
            case = by_key[future.key]
            if future.status == "error":
                exc = future.exception()
                name = type(exc).__name__
                text = (f"a worker died while running this case {tries + 1} times" if name == "KilledWorker"
                        else f"{name}: {exc}")
                outcome: dict[str, Any] = {"ok": False, "error": f"{text} (after {tries + 1} attempts)"}
            else:
                outcome = future.result()
            future.release()
            state = book.record(case, outcome)
            if progress is not None:
                progress(k, len(todo), case, state)
