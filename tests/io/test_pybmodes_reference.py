"""pyBmodes, the independent finite-element reference, on the NREL 5 MW deck's ElastoDyn blade and tower files:
its figures pinned and checked against the published ones, and our model of the shipped nrel5mw turbine
compared with them (as soon as the turbine loader reads the file).

pyBmodes builds the blade two ways: ElastoDyn-compatible (``elastodyn_compatible=True``, its default: the
structural twist zeroed, flap and edge uncoupled) and with the structural twist kept (``False``: flap and
edge bending coupled through the turning principal axes), the reference of our ``principal_axes =
"rotating"`` blade. ``python tests/io/test_pybmodes_reference.py`` prints our blade's figures against it
at 16, 24, 32 and 48 sections, and our tower's against pyBmodes' with the same tower-top body.

The tower is compared with both codes given the same tower-top body: the rotor-nacelle assembly as one
rigid body (nacelle, hub and the blades' distributed mass with precone, overhang and shaft tilt), from the
deck, its mass and its tilt and roll inertias about the tower top (:func:`rigid_rna_body`). pyBmodes'
``Tower.from_elastodyn`` builds its own body with the blades as a point mass at the rotor apex (no rotor
inertia); the rigid assembly is the body a clamped tower with a rigid rotor-nacelle assembly carries, as in
pyBmodes' own BModes-format NREL 5 MW tower sample (ixx 4.37e7, iyy 2.35e7 kg m^2) and its WindIO rigid-rotor
assembly. Neither code carries the static moment of the body's centre of mass 1.97 m above the top: our
tower's body sits at its top node, and pyBmodes' clamped-tower path takes the tip mass's ``cm_axial`` as a
transverse lever arm, so the body goes to both as a point body (``cm_axial = 0``) with its inertias about
the tower top.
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
        body = rigid_rna_body(deck_folder)
        rigid = pybmodes_tower(deck_folder, body).run(n_modes=8)
        weighed = pybmodes_tower(deck_folder, body).run(n_modes=8, gravity=True)
    out["tower"] = _families(tower.shapes, "fa", "ss")
    out["tower_rigid_rna"] = _families(rigid.shapes, "fa", "ss")
    out["tower_rigid_rna_gravity"] = _families(weighed.shapes, "fa", "ss")
    return out


def rigid_rna_body(deck_folder: Path) -> dict[str, float]:
    """The rotor-nacelle assembly as one rigid body, from the deck's ElastoDyn files (read by pyBmodes'
    reader): ``mass`` (kg), centre of mass ``cm_x`` (downwind), ``cm_z`` (up) from the tower top (m), and
    its inertias about the tower top (kg m^2), ``tilt`` about the lateral axis (fore-aft bending), ``roll``
    about the downwind axis (side-side) and ``yaw``.

    Frame x downwind, y lateral, z up, at the tower top. Nacelle: NacMass + YawBrMass at (NacCMxn, NacCMyn,
    NacCMzn), its own inertia about its centre of mass NacYIner - m (NacCMxn^2 + NacCMyn^2) about every
    axis (ElastoDyn gives the yaw inertia only; the assumption of the shipped turbine file's
    ``nacelle.tilt_inertia``). Shaft axis e = (cos ShftTilt, 0, sin ShftTilt), apex at OverHang e +
    Twr2Shft z (ElastoDyn's convention: the hub height TowerHt + Twr2Shft + OverHang sin ShftTilt). Hub:
    HubMass at apex + HubCM e, HubIner about e and half of it about the diameters. Blades: NumBl lines of
    BMassDen AdjBlMs from HubRad to TipRad along the coned blade axes (PreCone), summed as point masses
    (ElastoDyn's blade has no section rotary inertia); for NumBl >= 3 the tensor does not depend on the
    azimuth.
    """
    import math

    from pybmodes.io.elastodyn_reader import read_elastodyn_blade, read_elastodyn_main

    m = read_elastodyn_main(deck_folder / ED)
    b = read_elastodyn_blade(deck_folder / m.bld_file[0])
    bodies = []   # (mass, position, own inertia tensor about its centre of mass)
    m_nac = m.nac_mass + m.yaw_br_mass
    r_nac = np.array([m.nac_cm_xn, m.nac_cm_yn, m.nac_cm_zn])
    bodies.append((m_nac, r_nac, (m.nac_y_iner - m_nac * (r_nac[0] ** 2 + r_nac[1] ** 2)) * np.eye(3)))
    tilt = math.radians(m.shft_tilt)
    e = np.array([math.cos(tilt), 0.0, math.sin(tilt)])
    apex = m.overhang * e + np.array([0.0, 0.0, m.twr2shft])
    axial = np.outer(e, e)
    bodies.append((m.hub_mass, apex + m.hub_cm * e, m.hub_iner * axial + 0.5 * m.hub_iner * (np.eye(3) - axial)))
    s = np.linspace(0.0, 1.0, 2001)
    length = m.tip_rad - m.hub_rad
    weights = np.full(s.size, length / (s.size - 1))
    weights[[0, -1]] *= 0.5   # the trapezoidal rule along the span
    dm = np.interp(s, b.bl_fract, b.b_mass_den * b.adj_bl_ms) * weights
    lateral = np.array([0.0, 1.0, 0.0])
    up = np.cross(e, lateral)
    cone = math.radians(m.pre_cone[0])
    for k in range(m.num_bl):
        psi = 2.0 * math.pi * k / m.num_bl
        axis = math.cos(cone) * (math.cos(psi) * up + math.sin(psi) * lateral) + math.sin(cone) * e
        for mi, ri in zip(dm, m.hub_rad + s * length, strict=True):
            bodies.append((mi, apex + ri * axis, np.zeros((3, 3))))
    mass = sum(mi for mi, _, _ in bodies)
    cm = sum(mi * r for mi, r, _ in bodies) / mass
    inertia = sum(own + mi * (r @ r * np.eye(3) - np.outer(r, r)) for mi, r, own in bodies)
    return {"mass": float(mass), "cm_x": float(cm[0]), "cm_z": float(cm[2]), "tilt": float(inertia[1, 1]),
            "roll": float(inertia[0, 0]), "yaw": float(inertia[2, 2])}


def pybmodes_tower(deck_folder: Path, body: dict[str, float]):
    """pyBmodes' tower of the deck carrying ``body`` (:func:`rigid_rna_body`) as a point body at the tower
    top. pyBmodes (1.19) adds the tip mass's ``ixx`` to the rotation of the family it reports as
    ``flap_disp`` (the fore-aft of its ElastoDyn mode-shape fits) and ``iyy`` to ``lag_disp``'s
    (side-side): the tilt inertia goes in ``ixx``, the roll inertia in ``iyy``
    (:func:`test_pybmodes_puts_the_tip_inertias_on_the_families_we_read`)."""
    from pybmodes.io.bmi import TipMassProps
    from pybmodes.models import Tower

    tower = Tower.from_elastodyn(deck_folder / ED)
    # the tip-mass override pyBmodes' Tower.from_windio docstring names
    tower._bmi.tip_mass = TipMassProps(mass=body["mass"], cm_offset=0.0, cm_axial=0.0, ixx=body["tilt"], iyy=body["roll"],
                                       izz=body["yaw"], ixy=0.0, izx=0.0, iyz=0.0)
    return tower


@pytest.fixture(scope="module")
def figures(deck_folder, tmp_path_factory):
    return pybmodes_figures(deck_folder, tmp_path_factory.mktemp("pybmodes"))


def test_pybmodes_figures_are_pinned(figures):
    tol = REFS["pybmodes"]["tolerance_rel"]
    for group in ("blade_parked", "blade_rated", "blade_parked_twisted", "blade_rated_twisted", "tip_ratio_parked_twisted",
                  "tower", "tower_rigid_rna", "tower_rigid_rna_gravity"):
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
    """The shipped nrel5mw turbine."""
    from wecs_ocp import load_turbine

    return load_turbine("nrel5mw")


BLADE_MODES = (("flap1", "blade 1st flap"), ("edge1", "blade 1st edge"), ("flap2", "blade 2nd flap"))


def test_our_model_matches_pybmodes(figures):
    """The shipped blade (16 sections, principal axes turning with the structural twist) against pyBmodes
    with the twist."""
    from wecs_ocp.model.structure.blade import blade_modes

    t = _shipped_turbine()
    assert t.blade.principal_axes == "rotating"
    tol = REFS["model"]
    for group, rpm in (("blade_parked_twisted", 0.0), ("blade_rated_twisted", RATED_RPM)):
        r = blade_modes(t.blade, rotor_speed_rpm=rpm)
        ours = dict(zip(r.names, r.frequencies_hz, strict=True))
        for (name, label), key in zip(BLADE_MODES, ("tolerance_blade1_rel", "tolerance_blade1_rel", "tolerance_blade2_rel"),
                                      strict=True):
            assert ours[label] == pytest.approx(figures[group][name], rel=tol[key]), (group, name)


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


TOWER_MODES = (("fa1", "tower 1st fore-aft"), ("fa2", "tower 2nd fore-aft"), ("ss1", "tower 1st side-side"),
               ("ss2", "tower 2nd side-side"))


def our_tower_figures(t, body: dict[str, float], sections: int | None = None) -> dict[str, float]:
    """Our tower's 1st and 2nd fore-aft and side-side frequencies (Hz) carrying ``body`` (:func:`rigid_rna_body`)."""
    from wecs_ocp.model.structure.tower import tower_modes

    r = tower_modes(t, sections, top_mass=body["mass"], top_inertia=body["tilt"], top_inertia_ss=body["roll"])
    ours = dict(zip(r.names, r.frequencies_hz, strict=True))
    return {name: float(ours[label]) for name, label in TOWER_MODES}


def test_pybmodes_puts_the_tip_inertias_on_the_families_we_read(deck_folder):
    """pyBmodes' tip-mass ``ixx`` lowers the 2nd mode of the family it reports as ``flap_disp`` only, ``iyy``
    that of ``lag_disp`` only (the mapping :func:`pybmodes_tower` relies on)."""
    point = {"mass": 3.5e5, "tilt": 0.0, "roll": 0.0, "yaw": 0.0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f = {k: _families(pybmodes_tower(deck_folder, {**point, k: 2.0e7}).run(n_modes=8).shapes, "fa", "ss")
             for k in ("tilt", "roll")}
        f0 = _families(pybmodes_tower(deck_folder, point).run(n_modes=8).shapes, "fa", "ss")
    assert f0["fa2"] == pytest.approx(f0["ss2"], rel=1e-4)   # the deck's tower is axisymmetric
    assert f["tilt"]["fa2"] < 0.8 * f0["fa2"] and f["tilt"]["ss2"] == pytest.approx(f0["ss2"], rel=1e-4)
    assert f["roll"]["ss2"] < 0.8 * f0["ss2"] and f["roll"]["fa2"] == pytest.approx(f0["fa2"], rel=1e-4)


def test_the_rigid_rna_body_is_the_shipped_turbines(deck_folder):
    """The deck's rigid rotor-nacelle assembly (summed here from pyBmodes' reading of the ElastoDyn files, the
    blades' distributed mass at 2001 points) against the shipped turbine file's (``Turbine.tower_top_mass``,
    ``tower_top_inertia``, ``tower_top_roll_inertia``: the file's nacelle, hub, 16 blade sections and
    geometry): mass, and tilt and roll inertias about the tower top (measured +0.12 % and +0.15 %)."""
    t = _shipped_turbine()
    body = rigid_rna_body(deck_folder)
    assert body["mass"] == pytest.approx(t.tower_top_mass, rel=1e-6)
    assert t.tower_top_inertia == pytest.approx(body["tilt"], rel=0.002)
    assert t.tower_top_roll_inertia == pytest.approx(body["roll"], rel=0.002)
    # the centre of mass of pyBmodes' BModes-format NREL 5 MW tower sample (01_nrel5mw_land_tower.bmi: cm_axial
    # 1.96699 m, cm_loc -0.41378 m, from the OC3 Hywind documentation)
    assert body["cm_z"] == pytest.approx(1.96699, abs=0.005) and body["cm_x"] == pytest.approx(-0.41378, abs=0.01)


def test_our_tower_matches_pybmodes_with_the_same_top_body(figures, deck_folder):
    """The shipped tower (10 sections) and pyBmodes' with the same rigid rotor-nacelle assembly on top: 1st and
    2nd fore-aft and side-side within the lumped mesh's error (measured -0.42, -0.42, -0.42, -0.26 %; 0.10 to
    0.14 % at 80 sections)."""
    t = _shipped_turbine()
    ours = our_tower_figures(t, rigid_rna_body(deck_folder))
    tol = REFS["model"]["tolerance_tower_rel"]
    for name, _ in TOWER_MODES:
        assert ours[name] == pytest.approx(figures["tower_rigid_rna"][name], rel=tol), name


def test_the_default_tower_top_body_is_the_rigid_assembly(figures):
    """``tower_modes(turbine)`` (what ``wecs-ocp modes --component tower`` runs) with its default top body, the
    turbine file's rigid rotor-nacelle assembly, against pyBmodes with the deck's: as close as with the same
    body (:func:`test_our_tower_matches_pybmodes_with_the_same_top_body`)."""
    from wecs_ocp.model.structure.tower import tower_modes

    r = tower_modes(_shipped_turbine())
    ours = dict(zip(r.names, r.frequencies_hz, strict=True))
    tol = REFS["model"]["tolerance_tower_rel"]
    for name, label in TOWER_MODES:
        assert ours[label] == pytest.approx(figures["tower_rigid_rna"][name], rel=tol), name


def test_our_p_delta_softens_the_tower_as_pybmodes_gravity(figures, deck_folder):
    """``[environment] p_delta = true`` against pyBmodes' self-weight softening (``run(gravity=True)``, the
    weight of the tower and its top body, g = 9.80665 m/s^2 in both): the same relative drop of each of
    the four modes (measured 1st -1.72 % in both, 2nd -0.27 / -0.25 %), to 0.05 percentage points."""
    from wecs_ocp.parameters import with_changes

    t = _shipped_turbine()
    body = rigid_rna_body(deck_folder)
    plain = our_tower_figures(t, body)
    weighed = our_tower_figures(with_changes(t, environment={"p_delta": True}), body)
    for name, _ in TOWER_MODES:
        drop = figures["tower_rigid_rna_gravity"][name] / figures["tower_rigid_rna"][name] - 1
        assert weighed[name] / plain[name] - 1 == pytest.approx(drop, abs=REFS["model"]["tolerance_p_delta_abs"]), name


def test_the_blade_is_within_2_percent_of_pybmodes_from_24_sections(figures, tmp_path):
    """24 sections, the coarsest mesh with the 1st flap, 1st edge and 2nd flap within 2 % of pyBmodes with the
    twist, parked and at 12.1 rpm (23 sections: parked 2nd flap -2.01 %)."""
    _shipped_turbine()
    t = turbine_with_sections(24, tmp_path)
    tol = REFS["model"]["sections_24"]["tolerance_rel"]
    for group, rpm in (("blade_parked_twisted", 0.0), ("blade_rated_twisted", RATED_RPM)):
        ours = our_blade_figures(t, rpm)
        for name, _ in BLADE_MODES:
            assert ours[name] == pytest.approx(figures[group][name], rel=tol), (group, name)


def main() -> None:
    """Print our blade's frequencies against pyBmodes (with the structural twist) at 16, 24, 32 and 48 sections,
    and our tower's against pyBmodes' with the same rigid rotor-nacelle assembly at 6 to 80 sections, and with the
    turbine file's own rigid assembly (``tower_modes``' default body)."""
    import tempfile

    from deck_text import find_deck_folder

    from wecs_ocp import load_turbine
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
    body = rigid_rna_body(find_deck_folder())
    print("rigid rotor-nacelle assembly: " + ", ".join(f"{k} {v:.6g}" for k, v in body.items()))
    t = load_turbine("nrel5mw")
    from wecs_ocp.model.structure.tower import tower_modes

    for sections in (6, 8, 10, 12, 20, 40, 80):
        ours = our_tower_figures(t, body, sections)
        print(f"tower N = {sections:2d}, against pyBmodes with the same top body: " + ", ".join(
            f"{k} {v:.4f} Hz ({100 * (v / ref['tower_rigid_rna'][k] - 1):+.2f} %)" for k, v in ours.items()))
        r = tower_modes(t, sections)
        default = dict(zip(r.names, r.frequencies_hz, strict=True))
        print(f"tower N = {sections:2d}, the file's own body: " + ", ".join(
            f"{k} {default[label]:.4f} Hz ({100 * (default[label] / ref['tower_rigid_rna'][k] - 1):+.2f} %)"
            for k, label in TOWER_MODES))


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).parent))
    main()
