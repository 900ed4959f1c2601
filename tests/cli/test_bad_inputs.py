"""Bad input to the commands: one line on stderr, no traceback, exit 2 (130 for Ctrl-C), and
caught before the long work.

The in-process rows run with the work made impossible to reach (model building, the power-target
trim, the control model, the sweep runner raise if called), so a row that passes was refused
before that work. The Ctrl-C rows run the command in a subprocess and send it a real SIGINT
once it has used a CPU second beyond its imports.
"""
from __future__ import annotations

import functools
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from wecs_ocp.cli import main

SWEEP = 'schema = 1\n[[study]]\nkind = "trim"\nsettings.preset = "reduced"\ngrid.wind = [8.0]\n'


def _unreachable(*args, **kwargs):
    raise AssertionError("the long work was reached before the input was checked")


def _forbid_work(monkeypatch, *, model_allowed: bool) -> None:
    import wecs_ocp.batch.runner
    import wecs_ocp.cli.linear
    import wecs_ocp.linear.trim
    import wecs_ocp.mpc.model

    if not model_allowed:
        monkeypatch.setattr(wecs_ocp.cli.linear, "preset_model", _unreachable)
    monkeypatch.setattr(wecs_ocp.mpc.model, "control_model", _unreachable)
    monkeypatch.setattr(wecs_ocp.batch.runner, "_Book", _unreachable)
    steady = wecs_ocp.linear.trim.steady_state

    def fine_pitch_only(model, wind, pitch=0.0, **kw):   # the check's own trim runs; the power Newton may not
        if kw.get("power") is not None:
            _unreachable()
        return steady(model, wind, pitch, **kw)
    monkeypatch.setattr(wecs_ocp.linear.trim, "steady_state", fine_pitch_only)


#: rows whose check needs the model: the fine-pitch trim that says how much power the wind allows
NEEDS_MODEL = {"trim --wind 8 --power 750e3"}


# (command line with {tmp} for a scratch folder, exit code, fragment of the message, in-process?)
ROWS = [
    ("trim --wind 10 --pitch 200", 2, "outside the pitch range of the turbine, -2 to 90 deg"),
    ("trim --wind 10 --pitch=-10", 2, "outside the pitch range of the turbine, -2 to 90 deg"),
    ("trim --wind 10 --power=-5", 2, "--power must be > 0 W"),
    ("trim --wind 10 --pitch 2 --power 5e5", 2, "give --pitch or --power, not both"),
    ("linearize --wind 13 --out {tmp}/afile/lin.npz", 2, "is a file, so it cannot hold 'lin.npz'"),
    ("linearize --wind 13 --out /proc/x/lin.npz", 2, "cannot write into the folder '/proc/x'"),
    ("linearize --wind 13 --out {tmp}/lin.txt", 2, "expected a .npz or .mat file name"),
    ("linearize --wind 13 --preset reduced --mbc", 2, "--mbc applies to presets with per-blade states"),
    ("campbell --wind 5:7:1 --csv /proc/x/c.csv", 2, "--csv /proc/x/c.csv: cannot write into the folder"),
    ("campbell --wind 5:7:1 --csv {tmp}/c.txt", 2, "expected a file name ending in .csv"),
    ("campbell --wind 5:7:1 --plot {tmp}/afile/c.png", 2, "is a file, so it cannot hold"),
    ("power-curve --wind 4:20:4 --mean-wind=-1", 2, "--mean-wind must be > 0 m/s"),
    ("power-curve --wind 4:20:4 --plot /proc/x/p.png", 2, "cannot write into the folder"),
    ("mpc --t-end 5 --plot {tmp}/afile", 2, "is a file, not a folder"),
    ("mpc --t-end 5 --plot /proc/x", 2, "--plot /proc/x: cannot write into the folder"),
    ("mpc --t-end 1 --sample-time 5", 2, "--sample-time 5 s is longer than --t-end 1 s"),
    ("mpc --t-end 5 --ti 2", 2, "--ti must lie in [0, 1)"),
    ("mpc --t-end nan", 2, "--t-end must be a positive number"),
    ("mpc --turbine nrel5mw --plant paper --t-end 5", 2, "preset 'paper' does not fit a variable-speed generator"),
    ("sweep {tmp}/s.toml --workers 0 --results /proc/x", 2, "--results /proc/x: cannot write into the folder"),
    ("sweep {tmp}/s.toml --workers 0 --turbine {tmp}/none.toml", 2, "none.toml"),
    ("pitch-step --plot /proc/x/p.png", 2, "cannot write into the folder"),
    ("modes --component tower --plot {tmp}/afile/m.png", 2, "is a file, so it cannot hold"),
    # the unreachable power target: the fine-pitch trim runs, the power Newton does not
    ("trim --wind 8 --power 750e3", 2, "the wind allows at most 141 kW (the trim at fine pitch, 0 deg)"),
    # Ctrl-C a second after the start: in a subprocess, a real SIGINT
    ("mpc --t-end 60 --quiet", 130, "interrupted"),
    ("simulate --scenario paper-constant --t-end 60", 130, "interrupted"),
    ("campbell --wind 3:25:1 --quiet", 130, "interrupted"),
]


def _argv(line: str, tmp) -> list[str]:
    return line.replace("{tmp}", str(tmp)).split()


def _cpu_seconds(pid: int) -> float:
    """The CPU time (user + system, s) process ``pid`` has used so far (Linux: /proc/PID/stat); inf once
    it has exited."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except FileNotFoundError:
        return float("inf")
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@functools.cache
def _import_cpu() -> float:
    """CPU seconds a fresh interpreter takes to import the CLI and its subcommands (CPU time, not
    wall time: the same on a loaded machine)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, "-c", "import wecs_ocp.cli; wecs_ocp.cli.build_parser()"], check=True, timeout=120)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _interrupted(argv: list[str], delay: float = 1.0) -> tuple[int, str, float]:
    """Run the command and send it SIGINT once it has used ``delay`` CPU seconds beyond its imports."""
    wait = _import_cpu() + delay
    p = subprocess.Popen([sys.executable, "-m", "wecs_ocp.cli", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    deadline = time.monotonic() + 120
    while p.poll() is None and _cpu_seconds(p.pid) < wait and time.monotonic() < deadline:
        time.sleep(0.02)
    p.send_signal(signal.SIGINT)
    sent = time.monotonic()
    _, err = p.communicate(timeout=120)
    return p.returncode, err, time.monotonic() - sent


@pytest.mark.parametrize("line, code, fragment", ROWS, ids=[r[0] for r in ROWS])
def test_bad_input_is_one_line_before_the_work(line, code, fragment, tmp_path, capsys, monkeypatch):
    (tmp_path / "afile").write_text("a file, not a folder\n")
    (tmp_path / "s.toml").write_text(SWEEP)
    argv = _argv(line, tmp_path)
    if code == 130:
        got, err, after = _interrupted(argv)
        assert after < 30, f"the command took {after:.1f} s to stop after SIGINT"
    else:
        _forbid_work(monkeypatch, model_allowed=line in NEEDS_MODEL)
        start = time.perf_counter()
        got = main(argv)
        err = capsys.readouterr().err
        assert time.perf_counter() - start < 60
    assert got == code, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert fragment in lines[0]
    assert lines[0].startswith(f"wecs-ocp {argv[0]}: ")
