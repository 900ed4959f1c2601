"""studies/tower_side_side_budget.py's assumed-mode (Rayleigh-Ritz) tower and its tower-top terms against
independent references: the closed-form cantilever with a tip body (its frequency equation and mode shape),
the lumped beam's P-delta (tower_structure's consistent string matrices), and the deck's rigid rotor-nacelle
assembly as pyBmodes' reader gives it (tests/io/test_pybmodes_reference.py)."""
import importlib.util
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.optimize import brentq

from wecs_ocp.parameters import TowerParams
from wecs_ocp.turbine_file.stations import segment_rotary_inertia

L, MU, EI = 80.0, 4000.0, 3.0e11              # a uniform cantilever (m, kg/m, N m^2)
M_TOP, J_TOP, H_TOP = 3.5e5, 2.0e7, 2.0       # its tip body: mass, inertia about the top, centre of mass above it


def _study():
    path = Path(__file__).parents[2] / "studies" / "tower_side_side_budget.py"
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


study = _study()


def _basis(beta: float, x: np.ndarray, n: int) -> np.ndarray:
    """The n-th derivatives of (cosh bx - cos bx, sinh bx - sin bx): the clamped-root solutions of EI w'''' = mu w'' w^2."""
    b = beta * x
    d = [(np.cosh(b) - np.cos(b), np.sinh(b) - np.sin(b)), (np.sinh(b) + np.sin(b), np.cosh(b) - np.cos(b)),
         (np.cosh(b) + np.cos(b), np.sinh(b) + np.sin(b)), (np.sinh(b) - np.sin(b), np.cosh(b) + np.cos(b))][n]
    return beta**n * np.array(d)


def _tip_conditions(beta: float, h: float) -> np.ndarray:
    """The tip body's equations on the basis' coefficients: translation M w2 (phi + h phi') = -EI phi''', rotation
    w2 (J phi' + M h phi) = EI phi'' (J about the tower top), w2 = EI beta^4 / mu."""
    w2 = EI * beta**4 / MU
    p, dp, ddp, dddp = (_basis(beta, np.array(L), n) for n in range(4))
    return np.array([M_TOP * w2 * (p + h * dp) + EI * dddp, w2 * (J_TOP * dp + M_TOP * h * p) - EI * ddp])


def exact_first_mode(h: float) -> tuple[float, np.ndarray]:
    """The first root beta of the tip body's frequency equation (det = 0, bracketed by a scan) and its shape's
    coefficients."""
    grid = np.linspace(0.05, 4.0, 4000) / L
    det = [np.linalg.det(_tip_conditions(b, h)) for b in grid]
    k = next(i for i in range(len(det) - 1) if np.sign(det[i]) != np.sign(det[i + 1]))
    beta = brentq(lambda b: np.linalg.det(_tip_conditions(b, h)), grid[k], grid[k + 1], xtol=1e-16)
    a = _tip_conditions(beta, h)[0]
    return beta, np.array([a[1], -a[0]])   # the null vector of the (singular) 2 x 2 conditions


def exact_shape(beta: float, coef: np.ndarray, elements: int):
    h = L / elements
    z = (np.arange(elements) + 0.5) * h
    tip = np.array(L)
    return study.Shapes(z=z, w=np.full(elements, h), phi=(coef @ _basis(beta, z, 0))[None],
                        dphi=(coef @ _basis(beta, z, 1))[None], ddphi=(coef @ _basis(beta, z, 2))[None],
                        tip=np.atleast_1d(coef @ _basis(beta, tip, 0)), tip_slope=np.atleast_1d(coef @ _basis(beta, tip, 1)))


@pytest.mark.parametrize("static_moment", [False, True])
def test_the_exact_shape_gives_the_exact_frequency(static_moment):
    """Rayleigh's quotient is stationary at a mode: the assumed-mode matrices with the closed-form shape of the
    cantilever with its tip body (mass, inertia and, with the static moment, its centre of mass 2 m above the
    top) return that mode's frequency, to the midpoint rule's error."""
    h = H_TOP if static_moment else 0.0
    beta, coef = exact_first_mode(h)
    body = study.Body(mass_fa=M_TOP, mass_ss=M_TOP, tilt=J_TOP, roll=J_TOP, cm_height=h)
    M, K = study.assumed_mode_matrices(exact_shape(beta, coef, 4000), np.full(4000, MU), np.full(4000, EI), body, "ss",
                                       static_moment=static_moment)
    exact = beta**2 * np.sqrt(EI / MU) / (2 * np.pi)
    assert study.first_frequency(M, K) == pytest.approx(exact, rel=1e-6)


def _uniform_turbine(sections: int):
    """The uniform cantilever as the stiffness-form tower the turbine files give (a section's rotary inertia its
    own m h^2 / 12 as a rigid segment, vanishing with the mesh)."""
    n = np.full(sections, L / sections)
    tower = TowerParams(length=n, mass=MU * n, rotary_inertia=segment_rotary_inertia(MU * n, n), EI_fa=np.full(sections, EI),
                        EI_ss=np.full(sections, EI), damping_ratio_fa=np.array([0.01]), damping_ratio_ss=np.array([0.01]))
    return SimpleNamespace(tower=tower)


def test_the_beams_static_moment_converges_to_the_exact_frequency():
    """The lumped beam (200 sections) with m h between its top node's translation and rotation against the closed
    form, which the static moment lowers by 2.9 %: measured -1.3e-6."""
    beta, _ = exact_first_mode(H_TOP)
    exact = beta**2 * np.sqrt(EI / MU) / (2 * np.pi)
    without = exact_first_mode(0.0)[0] ** 2 * np.sqrt(EI / MU) / (2 * np.pi)
    body = study.Body(mass_fa=M_TOP, mass_ss=M_TOP, tilt=J_TOP, roll=J_TOP, cm_height=H_TOP)
    f = study.beam_frequency(_uniform_turbine(200), body, "ss", static_moment=True)
    assert exact / without - 1 < -0.025
    assert f == pytest.approx(exact, rel=2e-5)


def test_the_assumed_modes_gravity_is_the_beams_p_delta():
    """At a small gravity the frequency's drop is first order in g, and the first-order drop is the Rayleigh
    quotient of the geometric stiffness on the unloaded mode: the assumed-mode matrices' -int N phi'^2 with the
    exact shape give the lumped beam's drop under tower_structure's P-delta (the weight of the tower and the
    top mass; no centre-of-mass height, whose term both add alike) to 1 % of it (measured -0.192 % and
    -0.192 %, 0.3 % apart)."""
    beta, coef = exact_first_mode(0.0)
    body = study.Body(mass_fa=M_TOP, mass_ss=M_TOP, tilt=J_TOP, roll=J_TOP)
    shape = exact_shape(beta, coef, 4000)
    g = 1.0
    rr = [study.first_frequency(*study.assumed_mode_matrices(shape, np.full(4000, MU), np.full(4000, EI), body, "ss",
                                                              gravity=gg)) for gg in (0.0, g)]
    beam = [study.beam_frequency(_uniform_turbine(200), body, "ss", gravity=gg) for gg in (0.0, g)]
    drop_rr, drop_beam = rr[1] / rr[0] - 1, beam[1] / beam[0] - 1
    assert drop_beam < -1e-3
    assert drop_rr == pytest.approx(drop_beam, rel=0.01)


def test_the_studys_assembly_is_pybmodes_readers(deck_folder):
    """The study's rigid rotor-nacelle assembly, from openfast-io's reading of the deck, against the one
    tests/io/test_pybmodes_reference.py builds from pyBmodes' reader."""
    from test_pybmodes_reference import rigid_rna_body

    from wecs_ocp.io.deck import read_deck

    deck = read_deck(deck_folder / "NREL-5MW.fst")
    ours = study.rna_body(deck.values["ElastoDyn"], deck.values["ElastoDynBlade"])
    theirs = rigid_rna_body(deck_folder)
    for key, value in theirs.items():
        assert ours[key] == pytest.approx(value, rel=1e-9, abs=1e-9), key
