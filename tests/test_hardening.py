"""Hardening: corrupted input files, out-of-range command-line arguments, NaN / Inf guards.

- Property-based (hypothesis): random corruption of the shipped turbine file and of a valid
  wind CSV gives a clean ParameterError / WindInputError or a valid object, never another
  exception and never a hang (each call runs under an alarm).
- Every existing command given an argument out of range (negative wind speed, zero sections,
  an empty or reversed range, a missing file) exits with code 2 and a message whose last line
  is the error (argparse's usage lines may come before it), no traceback.
"""
from __future__ import annotations

import contextlib
import dataclasses
import math
import re
import signal
import subprocess
import tempfile
from collections.abc import Iterator
from importlib import resources
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wecs_ocp.cli import build_parser, main
from wecs_ocp.errors import ParameterError, WindInputError
from wecs_ocp.guards import check_finite, check_finite_mapping
from wecs_ocp.parameters import DEFAULT_TURBINE, Turbine, load_turbine
from wecs_ocp.wind import WindSeries, from_csv

TURBINE_TEXT = resources.files("wecs_ocp.data").joinpath(DEFAULT_TURBINE).read_text(encoding="utf-8")
NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?(?![\w.])")
NUMBERS = [m.span() for m in NUMBER.finditer(TURBINE_TEXT)]
NASTY = ["nan", "inf", "-inf", "-1", "0", "-0.0", "1e400", "1e-320", "1e308", '"x"', "[]", "[1, 2]", "true", "{}", "",
         "0x10", "1_000", "2.5", "3"]
WIND_TEXT = "time_s, wind_m_s\n# a comment\n" + "".join(f"{0.5 * k:g}, {8 + math.sin(k):.3f}\n" for k in range(12))
HARDENING = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@contextlib.contextmanager
def no_hang(seconds: int = 20) -> Iterator[None]:
    """Fail instead of hanging: SIGALRM after ``seconds``."""
    def alarm(signum: int, frame: object) -> None:
        raise TimeoutError(f"no answer after {seconds} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _write(data: str | bytes, suffix: str) -> Path:
    fd, name = tempfile.mkstemp(suffix=suffix)
    with open(fd, "wb") as fh:
        fh.write(data.encode("utf-8", errors="surrogatepass") if isinstance(data, str) else data)
    return Path(name)


def _all_finite(obj: object) -> None:
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if dataclasses.is_dataclass(v):
            _all_finite(v)
        elif isinstance(v, float | np.ndarray) and not isinstance(v, bool):
            check_finite(f.name, v)


def _corruptions(text: str, spans: list[tuple[int, int]]) -> st.SearchStrategy[str | bytes]:
    n = len(text)
    replace_number = st.tuples(st.sampled_from(spans), st.one_of(st.sampled_from(NASTY), st.floats().map(repr))).map(
        lambda a: text[:a[0][0]] + a[1] + text[a[0][1]:])
    delete = st.tuples(st.integers(0, n), st.integers(1, 200)).map(lambda a: text[:a[0]] + text[a[0] + a[1]:])
    insert = st.tuples(st.integers(0, n), st.text(max_size=30)).map(lambda a: text[:a[0]] + a[1] + text[a[0]:])
    truncate = st.integers(0, n).map(lambda k: text[:k])
    duplicate_line = st.integers(0, max(0, text.count("\n") - 1)).map(
        lambda k: "\n".join(lines[:k + 1] + lines[k:]) if (lines := text.split("\n")) else text)
    flip_byte = st.tuples(st.integers(0, n - 1), st.integers(0, 255)).map(
        lambda a: (b := bytearray(text.encode()))[:a[0]] + bytes([a[1]]) + b[a[0] + 1:])
    return st.one_of(replace_number, delete, insert, truncate, duplicate_line, flip_byte)


@HARDENING
@given(data=_corruptions(TURBINE_TEXT, NUMBERS))
def test_a_corrupted_turbine_file_gives_a_parameter_error_or_a_valid_turbine(data: str | bytes) -> None:
    path = _write(data, ".toml")
    try:
        with no_hang():
            turbine = load_turbine(path)
    except ParameterError as exc:
        assert str(path) in str(exc)           # the message names the file
        return
    finally:
        path.unlink()
    assert isinstance(turbine, Turbine)
    _all_finite(turbine)                        # what loads is finite everywhere


@HARDENING
@given(data=st.one_of(_corruptions(WIND_TEXT, [m.span() for m in NUMBER.finditer(WIND_TEXT)]),
                      st.text(max_size=200), st.binary(max_size=200)))
def test_a_corrupted_wind_file_gives_a_wind_input_error_or_a_valid_series(data: str | bytes) -> None:
    path = _write(data, ".csv")
    try:
        with no_hang():
            series = from_csv(path)
    except WindInputError as exc:
        assert str(path) in str(exc)
        return
    finally:
        path.unlink()
    assert isinstance(series, WindSeries)
    assert np.all(np.isfinite(series.time)) and np.all(np.isfinite(series.speed))
    assert np.all(np.diff(series.time) > 0) and np.all(series.speed >= 0)


# ---- command line: out-of-range arguments -----------------------------------------------------
MISSING = "/nonexistent/wecs-ocp/missing"
BAD_VALUES: dict[str, list[str]] = {
    "--turbine": [f"{MISSING}.toml"],
    "--polar": [f"{MISSING}.csv"],
    "--sections": ["0", "-3"],
    "--wind": ["-5", "", "25:3:0.5", "3:25:0"],
    "--mean-wind": ["-16", "0", ""],
    "--tsr": ["8:4:1", "", "4:8:0"],
    "--slip": ["0.05:-0.05:0.01", "", "-2:2:0.5"],
    "--rotor-speed": ["-5", "20:0:5", ""],
    "--pitch": ["", "6:-2:1"],
    "--t-end": ["0", "-1", "nan"],
    "--dt": ["0", "-0.01"],
    "--ti": ["-0.1", "1.5"],
    "--workers": ["-1"],
}
# required options given a valid value (a bad value given after it wins: argparse keeps the last)
BASE_ARGS = {"modes": ["--component", "blade"], "trim": ["--wind", "10"], "linearize": ["--wind", "10"]}
COMMANDS = ["info", "modes", "polar", "cp-curve", "generator-curve", "pitch-step", "sweep", "simulate", "trim",
            "linearize", "campbell", "mpc", "power-curve"]


def _subparsers() -> dict[str, object]:
    parser = build_parser()
    (action,) = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    return dict(action.choices)


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    try:
        with no_hang(120):
            code = main(argv)
    except SystemExit as exc:            # argparse: bad type or choice
        code = int(exc.code or 0)
    return code, capsys.readouterr().err


@pytest.mark.parametrize("command", COMMANDS)
def test_out_of_range_arguments_exit_2_with_a_message(command: str, capsys: pytest.CaptureFixture[str],
                                                       tmp_path: Path) -> None:
    sub = _subparsers()
    assert command in sub, f"wecs-ocp {command} is not a command; the commands are {sorted(sub)}"
    parser = sub[command]
    base = list(BASE_ARGS.get(command, []))
    if command == "sweep":
        good = tmp_path / "s.toml"
        good.write_text('schema = 1\n[[study]]\nkind = "trim"\nsettings.wind = 8.0\n', encoding="utf-8")
        base = [str(good), "--dry-run"]
        code, err = _run(["sweep", f"{MISSING}.toml"], capsys)
        assert code == 2 and "cannot read" in err
    required = [a.option_strings[0] for a in parser._actions if a.required and a.option_strings]
    assert all(r in base for r in required), f"wecs-ocp {command} requires {required}: give them in BASE_ARGS"
    options = {s for a in parser._actions for s in a.option_strings}
    tried, failures = 0, []
    for option, values in BAD_VALUES.items():
        if option not in options:
            continue
        for value in values:
            argv = [command, *base, f"{option}={value}"]
            code, err = _run(argv, capsys)
            tried += 1
            text = err.strip()
            if (code != 2 or not text or "Traceback" in err or "unrecognized arguments" in err
                    or "are required" in err or "error" not in text.splitlines()[-1]):
                failures.append(f"{' '.join(argv)!r}: exit {code}, stderr {text[-300:]!r}")
    assert tried > 0
    assert not failures, "\n".join(failures)


# ---- NaN / Inf guards -----------------------------------------------------------------------------
def test_guards_pass_finite_values_unchanged() -> None:
    x = check_finite("x0", [1.0, -2.5, 1e300])
    assert x.dtype == float and x.tolist() == [1.0, -2.5, 1e300]
    assert check_finite("dm", ca.DM([[1, 2], [3, 4]])).shape == (2, 2)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_guards_name_the_first_non_finite_element(bad: float) -> None:
    with pytest.raises(ParameterError, match=r"x0: element 2 \(hub.omega\) is .*1 non-finite of 4.*Try"):
        check_finite("x0", [0.0, 1.0, bad, 2.0], ["a", "b", "hub.omega", "c"], hint="Try the trim.")


def test_guards_on_matrices_and_mappings() -> None:
    with pytest.raises(ParameterError, match=r"element \(1, 0\)"):
        check_finite("A", [[1.0, 2.0], [np.nan, 3.0]])
    with pytest.raises(ParameterError, match="inputs 'wind'"):
        check_finite_mapping("inputs", {"grid_voltage": 1.0, "wind": float("inf")})
    with pytest.raises(ParameterError, match="expected numbers"):
        check_finite("x", ["a"])


# ---- CI runs the README's set-up ------------------------------------------------------------------
ROOT = Path(__file__).resolve().parents[1]
README_SETUP = ['pip install -c constraints.txt ".[test]" && wecs-ocp paper --out paper-report', "python -m pytest -q"]


def test_ci_runs_the_readme_set_up_commands() -> None:
    """.ci/run runs the two commands of the README's set-up block verbatim: the install must bring
    the test extra (pytest, ruff and the CCBlade reference) for the second to test what CI requires,
    at the versions of constraints.txt."""
    out = subprocess.run(["bash", str(ROOT / ".ci" / "run"), "--print-setup"], capture_output=True, text=True,
                         check=True, timeout=30)
    assert out.stdout.splitlines() == README_SETUP


def test_the_constraints_pin_every_dependency_the_figures_rest_on() -> None:
    """constraints.txt pins (==) each core dependency and the independent references, within pyproject's ranges."""
    import tomllib

    from packaging.requirements import Requirement

    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, _, version = line.partition("==")
            assert version, f"constraints.txt: {line!r} is not a pin (NAME==VERSION)"
            pins[name.lower().replace("_", "-")] = version
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    for spec in project["dependencies"] + project["optional-dependencies"]["test"]:
        req = Requirement(spec)
        name = req.name.lower().replace("_", "-")
        assert name in pins, f"constraints.txt pins no version of {name}"
        assert req.specifier.contains(pins[name]), f"constraints.txt: {name}=={pins[name]} outside pyproject's {req.specifier}"
