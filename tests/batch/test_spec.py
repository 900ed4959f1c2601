"""The sweep file: schema validation with messages naming the key, grid expansion, case identity."""
from __future__ import annotations

import math

import pytest

from wecs_ocp.batch import load_sweep
from wecs_ocp.batch.spec import grid_values
from wecs_ocp.errors import ParameterError

TRIMS = """
[[study]]
kind = "trim"
[study.grid]
wind = "4:10:2"
pitch_deg = [0.0, 1.5]
"""


def test_grid_is_the_cartesian_product_times_the_seeds(sweep_file):
    sweep = load_sweep(sweep_file(TRIMS + "\n[[study]]\nkind = \"simulate\"\nseeds = [1, 2, 3]\n"
                                          "[study.settings]\nwind = 8.0\nwind_model = \"turbulence\"\n"))
    trims = [c for c in sweep.cases if c.kind == "trim"]
    sims = [c for c in sweep.cases if c.kind == "simulate"]
    assert len(trims) == 4 * 2 and len(sims) == 3
    assert sorted({c.settings["wind"] for c in trims}) == [4.0, 6.0, 8.0, 10.0]
    assert [c.seed for c in sims] == [1, 2, 3]
    assert len({c.case_id for c in sweep.cases}) == len(sweep.cases)
    assert sweep.results_dir.name == "sweep.results" and sweep.retries == 2


def test_case_identity_is_the_hash_of_the_filled_in_inputs(sweep_file, tmp_path):
    a = load_sweep(sweep_file(TRIMS, "a.toml"))
    explicit = TRIMS.replace("kind = \"trim\"", "kind = \"trim\"\n[study.settings]\npreset = \"dq\"\nshear_exponent = 0.0")
    b = load_sweep(sweep_file(explicit, "b.toml"))
    assert [c.case_id for c in a.cases] == [c.case_id for c in b.cases]   # defaults written out: same cases
    # another turbine text (one comment more) is another turbine: every case changes identity
    from importlib import resources
    text = resources.files("wecs_ocp.data").joinpath("khaouch2016_750kw.toml").read_text(encoding="utf-8")
    (tmp_path / "t.toml").write_text(text + "\n# copy\n", encoding="utf-8")
    c = load_sweep(sweep_file("turbine = \"t.toml\"\n" + TRIMS, "c.toml"))
    assert not {x.case_id for x in a.cases} & {x.case_id for x in c.cases}


@pytest.mark.parametrize(("text", "key"), [
    ("[[study]]\nkind = \"trim\"\nsettings.wnd = 3.0\n", "wnd"),
    ("[[study]]\nkind = \"trm\"\n", "kind"),
    ("[[study]]\nkinds = \"trim\"\n", "kinds"),
    ("[[study]]\nkind = \"trim\"\n", "wind"),                                  # required setting missing
    ("[[study]]\nkind = \"trim\"\ngrid.wind = \"10:4:2\"\n", "grid.wind"),       # reversed range
    ("[[study]]\nkind = \"trim\"\ngrid.wind = \"4:10:0\"\n", "grid.wind"),       # zero step
    ("[[study]]\nkind = \"trim\"\ngrid.wind = []\n", "grid.wind"),               # empty axis
    ("[[study]]\nkind = \"trim\"\ngrid.wind = [-3.0]\n", "wind"),                # out of range
    ("[[study]]\nkind = \"trim\"\nsettings.wind = 8.0\nsettings.sections = 0\n", "sections"),
    ("[[study]]\nkind = \"trim\"\nseeds = [1, 1]\nsettings.wind = 8.0\n", "seeds"),
    ("[[study]]\nkind = \"trim\"\nseeds = [-1]\nsettings.wind = 8.0\n", "seeds"),
    ("[[study]]\nkind = \"trim\"\nsettings.wind = 8.0\ngrid.wind = [9.0]\n", "grid.wind"),
    ("[[study]]\nkind = \"trim\"\nsettings.wind = 8.0\nsettings.scale.tower.EE = 1.1\n", "EE"),
    ("[[study]]\nkind = \"trim\"\nsettings.wind = 8.0\nsettings.scale.tower.E = -1.0\n", "scale.tower.E"),
    ("[[study]]\nkind = \"trim\"\nsettings.wind = 8.0\nsettings.scale.gearbox.z_sun = 2.0\n", "z_sun"),
    ("retries = -1\n[[study]]\nkind = \"trim\"\nsettings.wind = 8.0\n", "retries"),
    ("resultsdir = \"x\"\n[[study]]\nkind = \"trim\"\nsettings.wind = 8.0\n", "resultsdir"),
    ("turbine = \"missing.toml\"\n[[study]]\nkind = \"trim\"\nsettings.wind = 8.0\n", "turbine"),
    ("", "study"),
    ("[[study]]\nkind = \"trim\"\nsettings.wind = 8.0\n[[study]]\nkind = \"trim\"\nsettings.wind = 8.0\n", "twice"),
])
def test_bad_sweep_files_name_the_key(sweep_file, text, key):
    with pytest.raises(ParameterError, match=key.replace(".", r"\.")):
        load_sweep(sweep_file(text))


def test_unknown_key_suggests_the_closest(sweep_file):
    with pytest.raises(ParameterError, match="Did you mean 'wind'"):
        load_sweep(sweep_file("[[study]]\nkind = \"trim\"\nsettings.wnd = 3.0\n"))


def test_schema_and_toml_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("schema = 2\n", encoding="utf-8")
    with pytest.raises(ParameterError, match="schema"):
        load_sweep(bad)
    bad.write_text("schema = = 1\n", encoding="utf-8")
    with pytest.raises(ParameterError, match="not valid TOML"):
        load_sweep(bad)


def test_range_strings_include_the_end_on_the_grid():
    assert grid_values("w", "3:25:0.5")[-1] == 25.0 and len(grid_values("w", "3:25:0.5")) == 45
    assert grid_values("w", "0:1:0.3") == pytest.approx([0.0, 0.3, 0.6, 0.9])
    assert all(math.isfinite(v) for v in grid_values("w", "1:2:0.1"))
    with pytest.raises(ParameterError, match="range"):
        grid_values("w", "1:2")
