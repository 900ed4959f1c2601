"""The one benchmark report: run every ``benchmarks/bench_*.py`` and write one JSON and one Markdown table.

    python -m benchmarks [--quick] [--only NAME ...] [--out DIR] [--previous FILE] [--save-previous]
                         [--docs FILE ...] [--from-report FILE]

Protocol: a bench module may expose ``run(quick: bool) -> list[dict]``, each dict a figure with
the keys ``name``, ``value``, ``peer``, ``peer_value``, ``ratio``, ``target`` and ``unit`` (any
other key with a plain value, e.g. IDAS's step count, goes into the JSON report beside them; and
optionally ``ratio_is``: "peer / value", the default, a speed-up that should reach the target,
or "value / peer", a growth that should stay below it). ``value`` and ``peer_value`` are measured
in the same run, so the ratio is meaningful on any machine; the absolute times are not.

Modules without their own ``run``: ``bench_bem`` and ``bench_generator`` are adapted here (their
``main`` is run with its printed timings parsed), ``bench_simulate`` through its row functions (both turbines);
any other is run as a script in a subprocess (with ``--quick`` if it accepts it) and every
printed line with "ratio ... N" ("ratio a / b = N", "ratio: N", "ratio N") becomes a figure. A
module that fails is reported with its error; the others still run.

Against the previous figures: ``benchmarks/previous.json`` (committed) is the report that the docs'
table was made from; each figure of this run is shown beside its previous ratio (the same bench
and name) and the change. ``--save-previous`` makes this run the new previous report;
``--docs FILE`` writes the table into FILE between the lines ``<!-- benchmarks:start -->`` and
``<!-- benchmarks:end -->`` (docs/benchmarks.md carries them), and the figures that have a target,
with whether each is met, between ``<!-- benchmark-targets:start -->`` and
``<!-- benchmark-targets:end -->`` (the README carries them): a file takes whichever pairs it
carries, so the published tables are always a report's, never typed by hand. A run in which a
bench failed writes its report to ``--out`` but neither the docs nor the previous report. ``--from-report
FILE`` runs no bench: it takes a report.json written before (to review a run before publishing it).
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import json
import math
import os
import platform
import re
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

HERE = Path(__file__).resolve().parent
PREVIOUS = HERE / "previous.json"
MARK_START, MARK_END = "<!-- benchmarks:start -->", "<!-- benchmarks:end -->"
TARGETS_START, TARGETS_END = "<!-- benchmark-targets:start -->", "<!-- benchmark-targets:end -->"
KEYS = ("name", "value", "peer", "peer_value", "ratio", "target", "unit")
SPEEDUP, GROWTH = "peer / value", "value / peer"
_NUMBER = r"([-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)"


def discover() -> list[str]:
    """Names of the bench modules beside this file (``bench_*.py``), sorted."""
    return sorted(p.stem for p in HERE.glob("bench_*.py"))


def figure(name: str, value: float | None, unit: str, peer: str | None = None, peer_value: float | None = None,
           target: float | None = None, ratio_is: str = SPEEDUP, ratio: float | None = None) -> dict[str, Any]:
    """One row of the report; the ratio is computed from value and peer_value unless given."""
    value, peer_value, ratio = (v if isinstance(v, int | float) and math.isfinite(v) else None
                                for v in (value, peer_value, ratio))
    if ratio is None and value is not None and peer_value is not None and value > 0 and peer_value > 0:
        ratio = peer_value / value if ratio_is == SPEEDUP else value / peer_value
    return {"name": name, "value": value, "peer": peer, "peer_value": peer_value, "ratio": ratio, "target": target,
            "unit": unit, "ratio_is": ratio_is}


def met(row: dict[str, Any]) -> bool | None:
    """Whether the row's ratio meets its target (None when either is missing)."""
    r, t = row.get("ratio"), row.get("target")
    if not isinstance(r, int | float) or not isinstance(t, int | float) or not math.isfinite(r):
        return None
    return r <= t if row.get("ratio_is") == GROWTH else r >= t


# ---- adapters for the bench modules written before the protocol -----------------------------
def _captured(fn: Callable[[], object]) -> str:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        fn()
    return buf.getvalue()


def _bench_bem(mod: ModuleType, quick: bool) -> list[dict[str, Any]]:
    if quick:
        best_of = mod.best_of
        mod.best_of = lambda fn, repeat=5: best_of(fn, repeat=min(repeat, 2))
    try:
        text = _captured(mod.main)
    finally:
        if quick:
            mod.best_of = best_of
    ms = [float(v) for v in re.findall(_NUMBER + r" ms", text)]
    if len(ms) != 4:
        raise RuntimeError(f"bench_bem printed an unexpected report:\n{text}")
    return [figure("BEM Cp-lambda curve, 100 points (CasADi rootfinder, mapped)", ms[0] / 1e3, "s",
                   "brentq + numpy, CCBlade's method", ms[1] / 1e3, target=1.0),
            figure("BEM Jacobian of 9 section loads (implicit function theorem)", ms[2] / 1e3, "s",
                   "brentq + numpy, central differences", ms[3] / 1e3, target=1.0)]


def _bench_generator(mod: ModuleType, quick: bool) -> list[dict[str, Any]]:
    repeat = mod.REPEAT
    mod.REPEAT = 2 if quick else repeat
    try:
        text = _captured(mod.main)
    finally:
        mod.REPEAT = repeat
    wall = dict(re.findall(r"(abc|dq): .*?wall time\s+" + _NUMBER + " ms", text))
    if set(wall) != {"abc", "dq"}:
        raise RuntimeError(f"bench_generator printed an unexpected report:\n{text}")
    return [figure("generator on the grid, 2 s, dq frame (IDAS)", float(wall["dq"]) / 1e3, "s",
                   "the same in the abc frame", float(wall["abc"]) / 1e3, target=1.0)]


def _bench_simulate(mod: ModuleType, quick: bool) -> list[dict[str, Any]]:
    rows = []
    for row in mod.preset_timings(quick) + mod.nrel5mw_timings(quick):   # against real time: the simulated seconds
        rows.append(figure(row["name"], row["value"], "s", "real time (the simulated seconds)",
                           row["value"] * row["realtime_factor"], target=row.get("target")))
    rows.append(mod.ivp_comparison(10.0 if quick else 30.0))
    return rows


ADAPTERS: dict[str, Callable[[ModuleType, bool], list[dict[str, Any]]]] = {
    "bench_bem": _bench_bem, "bench_generator": _bench_generator, "bench_simulate": _bench_simulate}


def _from_script(name: str, quick: bool, timeout: float) -> list[dict[str, Any]]:
    path = HERE / f"{name}.py"
    cmd = [sys.executable, str(path)]
    if quick and "--quick" in path.read_text(encoding="utf-8"):
        cmd.append("--quick")
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=HERE.parent)
    if r.returncode != 0:
        raise RuntimeError(f"{name} exited with {r.returncode}: {(r.stderr or r.stdout).strip()[-400:]}")
    rows = []
    for line in r.stdout.splitlines():
        m = re.search(r"\bratio\b[^=:\d]*[=:]?\s*" + _NUMBER, line)
        if m:
            rows.append(figure(f"{line.strip()[:90]}", None, "", ratio=float(m.group(1))))
    return rows


def run_module(name: str, quick: bool, timeout: float = 1800.0) -> list[dict[str, Any]]:
    """The figures of one bench module (see the module docstring for how each kind of module is run)."""
    if str(HERE.parent) not in sys.path:
        sys.path.insert(0, str(HERE.parent))
    mod = importlib.import_module(f"benchmarks.{name}")
    own_run = getattr(getattr(mod, "run", None), "__module__", None) == mod.__name__   # not one it imported
    if own_run:
        rows = mod.run(quick)
    elif name in ADAPTERS:
        rows = ADAPTERS[name](mod, quick)
    else:
        rows = _from_script(name, quick, timeout)
    out = []
    for row in rows:
        missing = [k for k in ("name", "value", "unit") if k not in row]
        if missing:
            raise RuntimeError(f"{name}.run returned a figure without {', '.join(missing)}: {row}")
        details = {k: v for k, v in row.items() if k not in KEYS and k != "ratio_is" and _plain(v)}
        out.append({**details, **figure(row["name"], row.get("value"), row.get("unit", ""), row.get("peer"),
                                        row.get("peer_value"), row.get("target"), row.get("ratio_is", SPEEDUP),
                                        row.get("ratio"))})
    return out


def _plain(v: Any) -> bool:
    """A figure's detail that the JSON report keeps (a finite number, a string, a flag or None)."""
    return v is None or isinstance(v, str | bool | int) or (isinstance(v, float) and math.isfinite(v))


def machine() -> dict[str, Any]:
    """The machine the figures were measured on: CPU model, cores, memory, OS, Python and key libraries."""
    cpu = platform.processor() or platform.machine()
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    mem = None
    with contextlib.suppress(OSError, ValueError, IndexError):
        mem = int(Path("/proc/meminfo").read_text().split()[1]) / 2**20
    libs = {}
    for lib in ("casadi", "numpy", "scipy", "dask", "distributed"):
        with contextlib.suppress(ImportError):
            libs[lib] = importlib.import_module(lib).__version__
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    return {"cpu": cpu, "cores": os.cpu_count(), "memory_gib": round(mem, 1) if mem else None, "load_average_1min": load,
            "os": platform.platform(), "python": platform.python_version(), "libraries": libs}


def _num(v: Any, unit: str = "") -> str:
    if not isinstance(v, int | float) or not math.isfinite(v):
        return "" if v is None else str(v)
    return f"{v:.3g} {unit}".strip()


def with_previous(report: dict[str, Any], previous: dict[str, Any] | None) -> dict[str, Any]:
    """Each figure with ``previous_ratio`` (the previous report's ratio of the same bench and name,
    None if it had none) and ``change_percent`` (this ratio against it)."""
    before = {(r["bench"], r["name"]): r.get("ratio") for r in (previous or {}).get("figures", [])}
    figures = []
    for row in report["figures"]:
        old, new = before.get((row["bench"], row["name"])), row.get("ratio")
        change = 100.0 * (new / old - 1.0) if isinstance(old, int | float) and old and isinstance(new, int | float) else None
        figures.append({**row, "previous_ratio": old, "change_percent": change})
    return {**report, "figures": figures, "previous_date": (previous or {}).get("date")}


def _marked(text: str, start: str, end: str) -> bool:
    return start in text and end in text


def check_docs(path: Path) -> str | None:
    """Why ``path`` cannot take a report's tables (missing, or neither marker pair), or None."""
    text = path.read_text(encoding="utf-8") if path.is_file() else ""
    if _marked(text, MARK_START, MARK_END) or _marked(text, TARGETS_START, TARGETS_END):
        return None
    return (f"--docs {path}: expected a file with the lines {MARK_START} and {MARK_END} (the full table) or "
            f"{TARGETS_START} and {TARGETS_END} (the targets)")


def _replace_between(text: str, start: str, end: str, table: str) -> str:
    head, rest = text.split(start, 1)
    return f"{head}{start}\n{table}{end}{rest.split(end, 1)[1]}"


def write_docs(path: Path, table: str, targets: str | None = None) -> None:
    """Replace the lines between the benchmark markers of ``path`` with ``table``, and those between the
    target markers with ``targets``.

    Raises
    ------
    SystemExit
        The file or its markers are missing (the message says which).
    """
    why = check_docs(path)
    if why:
        raise SystemExit(why)
    text = path.read_text(encoding="utf-8")
    if _marked(text, MARK_START, MARK_END):
        text = _replace_between(text, MARK_START, MARK_END, table)
    if targets is not None and _marked(text, TARGETS_START, TARGETS_END):
        text = _replace_between(text, TARGETS_START, TARGETS_END, targets)
    path.write_text(text, encoding="utf-8")


def markdown(report: dict[str, Any]) -> str:
    """The report as a Markdown table (ratios are what travel between machines)."""
    m = report["machine"]
    lines = [f"Benchmarks ({'quick' if report['quick'] else 'full'} run, {report['date']}) on {m['cpu']}, "
             f"{m['cores']} cores (load average {m['load_average_1min']:.1f} at the start), "
             f"Python {m['python']}, CasADi {m['libraries'].get('casadi', '?')}. "
             "Each figure's peer is measured in the same run; the ratio is peer / value (a speed-up) unless "
             "marked (growth: value / peer)." + (f" Previous: the report of {report['previous_date']}."
                                                 if report.get("previous_date") else ""), "",
             "| bench | figure | value | peer | peer value | ratio | target | met | previous ratio | change |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for row in report["figures"]:
        ratio = _num(row["ratio"]) + (" (growth)" if row.get("ratio_is") == GROWTH and row["ratio"] else "")
        ok = {True: "yes", False: "no", None: ""}[met(row)]
        target = ("<= " if row.get("ratio_is") == GROWTH else ">= ") + _num(row["target"]) if row["target"] else ""
        change = row.get("change_percent")
        lines.append(f"| {row['bench']} | {row['name']} | {_num(row['value'], row['unit'])} | {row['peer'] or ''} | "
                     f"{_num(row['peer_value'], row['unit'])} | {ratio} | {target} | {ok} | "
                     f"{_num(row.get('previous_ratio'))} | {'' if change is None else f'{change:+.0f} %'} |")
    for name, err in report["errors"].items():
        lines.append(f"| {name} | failed: {err.splitlines()[0][:120]} | | | | | | | | |")
    return "\n".join(lines) + "\n"


def targets_table(report: dict[str, Any]) -> str:
    """The figures with a target: the ratio against it and whether it is met (the README's table)."""
    m = report["machine"]
    lines = [f"Measured by `python -m benchmarks` ({report['date']}, {m['cpu']}, {m['cores']} cores, load average "
             f"{m['load_average_1min']:.1f} at the start); each ratio against a peer measured in the same run.", "",
             "| figure | ratio | target | met |", "|---|---|---|---|"]
    for row in report["figures"]:
        if not row.get("target"):
            continue
        growth = row.get("ratio_is") == GROWTH
        ok = {True: "yes", False: "**no**", None: ""}[met(row)]
        lines.append(f"| {row['name']} | {_num(row['ratio'])} | {'<=' if growth else '>='} {_num(row['target'])} | {ok} |")
    return "\n".join(lines) + "\n"


def run_benches(names: list[str], quick: bool) -> dict[str, Any]:
    """The report of a run of the bench modules ``names`` (one failing module is reported, not raised)."""
    host = machine()   # before the benches: the load average is that of the other users of the machine
    figures, errors, timings = [], {}, {}
    for name in names:
        print(f"running {name} ...", file=sys.stderr, flush=True)
        start = time.perf_counter()
        try:
            rows = run_module(name, quick)
        except Exception as exc:  # noqa: BLE001 - one broken bench must not stop the report
            errors[name] = f"{type(exc).__name__}: {exc}"
            rows = []
        timings[name] = time.perf_counter() - start
        figures += [{"bench": name, **row} for row in rows]
    return {"date": time.strftime("%Y-%m-%d"), "quick": quick, "machine": host, "figures": figures,
            "errors": errors, "bench_wall_time_s": timings}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="short runs (fewer repeats, shorter simulations)")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run only these bench modules (e.g. bench_sweep)")
    parser.add_argument("--out", default=str(HERE / "out"), metavar="DIR",
                        help="folder of report.json and report.md (default benchmarks/out, git-ignored)")
    parser.add_argument("--previous", default=str(PREVIOUS), metavar="FILE",
                        help="the report to compare with (default benchmarks/previous.json)")
    parser.add_argument("--save-previous", action="store_true", help="make this run's report the previous one")
    parser.add_argument("--from-report", metavar="FILE",
                        help="run no bench: write the tables (and --save-previous) from this report.json")
    parser.add_argument("--docs", nargs="+", default=[], metavar="FILE",
                        help="write the tables into these files, between their benchmark markers (docs/benchmarks.md: "
                             "the full table; README.md: the targets)")
    args = parser.parse_args(argv)
    docs = [Path(d) for d in args.docs]
    for path in docs:   # before any bench: a wrong file fails at once
        why = check_docs(path)
        if why:
            parser.error(why)
    previous_path = Path(args.previous)
    previous = json.loads(previous_path.read_text(encoding="utf-8")) if previous_path.is_file() else None
    names = discover()
    if args.only:
        wanted = [n if n.startswith("bench_") else f"bench_{n}" for n in args.only]
        unknown = sorted(set(wanted) - set(names))
        if unknown:
            parser.error(f"no bench module {', '.join(unknown)}; available: {', '.join(names)}")
        names = wanted
    if args.from_report:
        try:
            report = json.loads(Path(args.from_report).read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            parser.error(f"--from-report {args.from_report}: not a readable report.json ({exc})")
    else:
        report = run_benches(names, args.quick)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    text = json.dumps(report, indent=1, allow_nan=False, default=str) + "\n"
    (out / "report.json").write_text(text, encoding="utf-8")
    table = markdown(with_previous(report, previous))
    (out / "report.md").write_text(table, encoding="utf-8")
    print(table)
    print(f"written: {out / 'report.json'}, {out / 'report.md'}", file=sys.stderr)
    if report["errors"]:   # the published tables and the previous report stay whole: a failed bench publishes nothing
        if docs or args.save_previous:
            print(f"not published (--docs, --save-previous): {', '.join(sorted(report['errors']))} failed; fix it and run "
                  "again, or publish a complete report with --from-report", file=sys.stderr)
        return 1
    for path in docs:
        write_docs(path, table, targets_table(report))
    if args.save_previous:
        previous_path.write_text(text, encoding="utf-8")
    return 0
