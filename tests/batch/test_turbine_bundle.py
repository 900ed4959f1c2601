"""A sweep's turbine travels with the files it references: the NREL 5 MW file and its eight polar tables."""
from __future__ import annotations

import shutil
from importlib import resources
from pathlib import Path

import numpy as np

from wecs_ocp.batch import get_kind, load_sweep
from wecs_ocp.batch.runner import run_case
from wecs_ocp.batch.spec import turbine_from_text
from wecs_ocp.model.aero.polar import section_polars
from wecs_ocp.parameters import load_turbine

TRIM = '\n[[study]]\nkind = "trim"\n[study.grid]\nwind = [16.0]\n'


def _copy_of_nrel5mw(folder: Path) -> Path:
    data = Path(str(resources.files("wecs_ocp.data")))
    shutil.copy(data / "nrel5mw.toml", folder / "nrel5mw.toml")
    shutil.copytree(data / "nrel5mw", folder / "nrel5mw")
    return folder / "nrel5mw.toml"


def test_the_polar_tables_travel_with_the_sweep(sweep_file, tmp_path):
    own = _copy_of_nrel5mw(tmp_path)
    sweep = load_sweep(sweep_file(f'turbine = "{own.as_posix()}"' + TRIM))
    names = [rel for rel, _ in sweep.turbine_files]
    assert len(names) == 8 and all(n.startswith("nrel5mw/airfoils/") for n in names)
    shutil.rmtree(own.parent / "nrel5mw")   # the worker sees only the sweep's texts
    remote = turbine_from_text(sweep.turbine_text, sweep.turbine_files)
    here = load_turbine("nrel5mw")
    for a, b in zip(section_polars(remote.blade), section_polars(here.blade), strict=True):
        np.testing.assert_array_equal(a.cl, b.cl)
        np.testing.assert_array_equal(a.cd, b.cd)


def test_a_changed_polar_table_is_another_turbine(sweep_file, tmp_path):
    own = _copy_of_nrel5mw(tmp_path)
    before = load_sweep(sweep_file(f'turbine = "{own.as_posix()}"' + TRIM)).cases[0].case_id
    table = sorted((tmp_path / "nrel5mw" / "airfoils").glob("*.csv"))[-1]
    table.write_text(table.read_text() + "\n")
    assert load_sweep(sweep_file(f'turbine = "{own.as_posix()}"' + TRIM)).cases[0].case_id != before


def test_a_shipped_name_runs_a_case(sweep_file):
    """``turbine = "nrel5mw"`` (4 beam sections, to be quick): the trim at 16 m/s holds 5 MW at 12.1 rpm."""
    sweep = load_sweep(sweep_file('turbine = "nrel5mw"' + TRIM.replace("[study.grid]", "[study.settings]\nsections = 4\n"
                                                                                     "[study.grid]")))
    case = sweep.cases[0]
    out = run_case(get_kind("trim").function, sweep.turbine_text, case.settings, case.seed, sweep.turbine_files)
    assert out["ok"], out
    signals = out["result"]["signals"]
    assert abs(signals["electrical_power"] - 5e6) < 1e-3 and abs(signals["rotor_speed"] * 30 / np.pi - 12.1) < 5e-3
