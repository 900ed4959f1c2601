"""pyBmodes, the independent finite-element reference, on the NREL 5 MW deck's ElastoDyn blade and tower files:
its figures pinned and checked against the published ones, and our model of the shipped nrel5mw turbine
compared with them (as soon as the turbine loader reads the file).

pyBmodes builds the blade two ways: ElastoDyn-compatible (``elastodyn_compatible=True``, its default: the
structural twist zeroed, flap and edge uncoupled) and with the structural twist kept (``False``: flap and
edge bending coupled through the turning principal axes), the reference of our ``principal_axes =
"rotating"`` blade. ``python tests/io/test_pybmodes_reference.py`` prints our blade's figures against it
at 16, 24, 32 and 48 sections.
"""
import os
import shutil
import sys
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

REFS = tomllib.loads((Path(__file__).parent / "nrel5mw_modal_references.toml").read_text())
ED = "NRELOffshrBsline5MW_Onshore_ElastoDyn.dat"
RATED_RPM = 12.1


def _families(shapes, first: str, second: str) -> dict[str, float]:
    """The 1st and 2nd modes of two bending families, by which displacement a mode shape carries."""
    out: dict[str, list[float]] = {first: [], second: []}
    for s in sorted(shapes, key=lambda s: s.freq_hz):
        flap, lag = np.max(np.abs(s.flap_disp)), np.max(np.abs(s.lag_disp))
        out[first if flap > lag else second].append(float(s.freq_hz))
    return {f"{name}{k + 1}": f for name, fs in out.items() for k, f in enumerate(fs[:2])}


def _parked_copy(folder: Path, tmp: Path) -> Path:
    """The ElastoDyn main file with RotSpeed = 0 and its blade and tower files, in ``tmp``."""
    for name in (ED, "NRELOffshrBsline5MW_Blade.dat", "NRELOffshrBsline5MW_Onshore_ElastoDyn_Tower.dat"):
        shutil.copy(folder / name, tmp / name)
    text = (tmp / ED).read_text().replace("       12.1   RotSpeed", "          0   RotSpeed")
    assert "0   RotSpeed" in text
    (tmp / ED).write_text(text)
    return tmp / ED


def _tip_ratios(shapes) -> dict[str, float]:
    """The in-plane over out-of-plane tip displacement of the 1st flap and 1st edge modes."""
    first = sorted(shapes, key=lambda s: s.freq_hz)[:2]
    return {"flap1": float(first[0].lag_disp[-1] / first[0].flap_disp[-1]),
            "edge1": float(first[1].lag_disp[-1] / first[1].flap_disp[-1])}


def pybmodes_figures(deck_folder: Path, tmp: Path) -> dict[str, dict[str, float]]:
    """pyBmodes' blade (parked and at the deck's 12.1 rpm; ElastoDyn-compatible, and ``_twisted`` with the
    structural twist) and tower frequencies (Hz) from the deck's ElastoDyn files, and the tip ratios of the
    twisted parked blade's first modes (``tip_ratio_parked_twisted``)."""
    from pybmodes.models import RotatingBlade, Tower

    out: dict[str, dict[str, float]] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # pyBmodes warns of the blade tip's stiffness step; the solve is unaffected
        for suffix, compatible in (("", True), ("_twisted", False)):
            rated = RotatingBlade.from_elastodyn(deck_folder / ED, elastodyn_compatible=compatible).run(n_modes=8)
            parked = RotatingBlade.from_elastodyn(_parked_copy(deck_folder, tmp),
                                                  elastodyn_compatible=compatible).run(n_modes=8)
            out[f"blade_rated{suffix}"] = {k: v for k, v in _families(rated.shapes, "flap", "edge").items() if k != "edge2"}
            out[f"blade_parked{suffix}"] = {k: v for k, v in _families(parked.shapes, "flap", "edge").items() if k != "edge2"}
            if not compatible:
                out["tip_ratio_parked_twisted"] = _tip_ratios(parked.shapes)
        tower = Tower.from_elastodyn(deck_folder / ED).run(n_modes=8)
    out["tower"] = _families(tower.shapes, "fa", "ss")
    return out


@pytest.fixture(scope="module")
def figures(deck_folder, tmp_path_factory):
    return pybmodes_figures(deck_folder, tmp_path_factory.mktemp("pybmodes"))


def test_pybmodes_figures_are_pinned(figures):
    tol = REFS["pybmodes"]["tolerance_rel"]
    for group in ("blade_parked", "blade_rated", "blade_parked_twisted", "blade_rated_twisted", "tip_ratio_parked_twisted",
                  "tower"):
        for name, value in REFS["pybmodes"][group].items():
            assert figures[group][name] == pytest.approx(value, rel=tol), (group, name)


def test_pybmodes_agrees_with_its_documented_nrel5mw_sample(figures):
    docs = REFS["pybmodes_docs"]
    for group in ("blade_rated", "tower"):
        for name, value in docs[group].items():
            assert figures[group][name] == pytest.approx(value, rel=docs["tolerance_rel"]), (group, name)


def test_pybmodes_agrees_with_jonkman_2009_table_9_1(figures):
    j = REFS["jonkman2009"]
    for name, (lo, hi) in (("flap1", j["blade_asymmetric_flap1"]), ("edge1", j["blade_asymmetric_edge1"]),
                           ("flap2", j["blade_asymmetric_flap2"])):
        f = figures["blade_parked"][name]
        assert lo * (1 - j["tolerance_blade_rel"]) <= f <= hi * (1 + j["tolerance_blade_rel"]), name
    for name, value in j["tower"].items():
        assert figures["tower"][name] == pytest.approx(value, rel=j["tolerance_tower_rel"]), name


def _shipped_turbine():
    """The shipped nrel5mw turbine, or xfail while the turbine loader does not read schema-2 files."""
    from wecs_ocp import load_turbine
    from wecs_ocp.errors import ParameterError

    try:
        return load_turbine("nrel5mw")
    except ParameterError as exc:
        if "cannot read the turbine file" not in str(exc) and "expected schema = 1" not in str(exc):
            raise   # a loader that reads schema 2 but rejects the shipped file: a failure, not the missing loader
        pytest.xfail(f"needs the schema-2 loader: load_turbine('nrel5mw') raises {type(exc).__name__}: {exc}")


BLADE_MODES = (("flap1", "blade 1st flap"), ("edge1", "blade 1st edge"), ("flap2", "blade 2nd flap"))


def test_our_model_matches_pybmodes(figures):
    """The shipped blade (16 sections, principal axes turning with the structural twist) against pyBmodes
    with the twist."""
    from wecs_ocp.model.structure.blade import blade_modes
    from wecs_ocp.model.structure.tower import tower_modes

    t = _shipped_turbine()
    assert t.blade.principal_axes == "rotating"
    tol = REFS["model"]
    for group, rpm in (("blade_parked_twisted", 0.0), ("blade_rated_twisted", RATED_RPM)):
        r = blade_modes(t.blade, rotor_speed_rpm=rpm)
        ours = dict(zip(r.names, r.frequencies_hz, strict=True))
        for (name, label), key in zip(BLADE_MODES, ("tolerance_blade1_rel", "tolerance_blade1_rel", "tolerance_blade2_rel"),
                                      strict=True):
            assert ours[label] == pytest.approx(figures[group][name], rel=tol[key]), (group, name)
    r = tower_modes(t)
    ours = dict(zip(r.names, r.frequencies_hz, strict=True))
    for name, label in (("fa1", "tower 1st fore-aft"), ("ss1", "tower 1st side-side")):
        assert ours[label] == pytest.approx(figures["tower"][name], rel=tol["tolerance_tower1_rel"]), name


def turbine_with_sections(sections: int, folder: Path):
    """The shipped nrel5mw turbine file with ``[blade] sections`` set, loaded from ``folder`` (its stations
    integrated onto the new sections, not the 16 sections refined)."""
    from wecs_ocp import load_turbine

    data = Path(__import__("wecs_ocp").__file__).parent / "data"
    text = (data / "nrel5mw.toml").read_text()
    assert text.count("\nsections = 16\n") == 1   # the blade's (the tower's is 10)
    if not (folder / "nrel5mw").exists():
        os.symlink(data / "nrel5mw", folder / "nrel5mw")   # the airfoil files, relative to the turbine file
    path = folder / f"nrel5mw_{sections}.toml"
    path.write_text(text.replace("\nsections = 16\n", f"\nsections = {sections}\n"))
    return load_turbine(path)


def our_blade_figures(t, rpm: float) -> dict[str, float]:
    from wecs_ocp.model.structure.blade import blade_modes

    r = blade_modes(t.blade, rotor_speed_rpm=rpm)
    ours = dict(zip(r.names, r.frequencies_hz, strict=True))
    return {name: float(ours[label]) for name, label in BLADE_MODES}


def test_our_converged_blade_matches_pybmodes_with_its_twist(figures, tmp_path):
    """At 48 sections the coupled blade is within the lumped mesh's N^-2 error of pyBmodes with the
    twist, as the uncoupled blade is of pyBmodes without it; the uncoupled blade misses the twisted
    reference by more (its 1st edge above it). The first modes' tip directions are pyBmodes'."""
    from wecs_ocp.model.structure.blade import blade_modes
    from wecs_ocp.parameters import with_changes

    _shipped_turbine()
    t = turbine_with_sections(48, tmp_path)
    tol = REFS["model"]["converged_48"]
    for group, rpm in (("blade_parked_twisted", 0.0), ("blade_rated_twisted", RATED_RPM)):
        ours = our_blade_figures(t, rpm)
        for name, _ in BLADE_MODES:
            assert ours[name] == pytest.approx(figures[group][name], rel=tol[name]), (group, name)
    plane = our_blade_figures(with_changes(t, blade={"principal_axes": "rotor-plane"}), 0.0)
    assert plane["edge1"] / figures["blade_parked_twisted"]["edge1"] - 1 > tol["edge1"]
    r = blade_modes(t.blade)
    n = t.blade.n_sections
    for name in ("flap1", "edge1"):
        phi = r.shapes[:, r.names.index(f"blade 1st {name[:-1]}")]
        ratio = phi[r.dof_names.index(f"edge.w{n}")] / phi[r.dof_names.index(f"flap.w{n}")]
        assert ratio == pytest.approx(figures["tip_ratio_parked_twisted"][name], rel=tol["tip_ratio"]), name


@pytest.mark.xfail(strict=True, reason="the model's tower-top body carries the rigid rotor's half polar inertia; "
                   "pyBmodes lumps the blades at the apex (see nrel5mw_modal_references.toml [model])")
def test_our_tower_second_mode_matches_pybmodes(figures):
    from wecs_ocp.model.structure.tower import tower_modes

    t = _shipped_turbine()
    r = tower_modes(t)
    ours = dict(zip(r.names, r.frequencies_hz, strict=True))
    assert ours["tower 2nd fore-aft"] == pytest.approx(figures["tower"]["fa2"], rel=0.07)


def main() -> None:
    """Print our blade's frequencies against pyBmodes (with the structural twist) at 16, 24, 32 and 48 sections."""
    import tempfile

    from deck_text import find_deck_folder

    from wecs_ocp.parameters import with_changes

    tmp = Path(tempfile.mkdtemp())
    ref = pybmodes_figures(find_deck_folder(), tmp)
    for sections in (16, 24, 32, 48):
        t = turbine_with_sections(sections, tmp)
        for axes, group in (("rotating", "twisted"), ("rotor-plane", "twisted"), ("rotor-plane", "")):
            for rpm, state in ((0.0, "parked"), (RATED_RPM, "rated")):
                key = f"blade_{state}_{group}" if group else f"blade_{state}"
                ours = our_blade_figures(with_changes(t, blade={"principal_axes": axes}), rpm)
                print(f"N = {sections:2d}, {axes:11s}, {state}, against pyBmodes {group or 'untwisted'}: " + ", ".join(
                    f"{k} {v:.4f} Hz ({100 * (v / ref[key][k] - 1):+.2f} %)" for k, v in ours.items()))


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).parent))
    main()
