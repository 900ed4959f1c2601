"""The NREL 5 MW rotor's Cp and Ct against CCBlade's own, both on a refined mesh of the same blade.

At the deck's 18 sections the two codes solve the same section BEM to 1.7e-6
(``test_bem_nrel5mw.py``) but integrate it by different rules: this model sums the lumped
sections (load x section length, the midpoint rule), CCBlade takes the trapezoid over the section
centres with zero load at hub and tip. The rules differ by up to 1.46 % in Cp at 18 sections (the
discretisation, not the physics). Splitting every section into four equal ones of the same chord,
twist and polar leaves the blade's geometry as it was and makes both rules converge to its
integral: the rotor coefficients then agree within 1 % over tip-speed ratio 3..12 and pitch -1..25
deg. Measured, worst relative error where |value| >= 0.05 (Cp, Ct): 18 sections 1.46 %, 1.35 %; 36
sections 0.77 %, 0.72 %; 72 (the test) 0.40 %, 0.36 %; 144 sections 0.19 %, 0.17 %: first order in
the section length, as the end segments of the trapezoid with zero load at the tip are
(``PYTHONPATH=$PWD python tests/model/test_bem_nrel5mw_converged.py`` prints them).
"""
from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from test_bem import _ccblade
from test_bem_nrel5mw import NEAR_ZERO, _deck, _ours, _run_ccblade, _turbine

from wecs_ocp.parameters import Turbine

SPLIT = 4


def _split(turbine: Turbine, k: int) -> Turbine:
    """Each section cut into k equal sections with its chord, twist, polar and structure."""
    b = turbine.blade
    per_section = {f.name: getattr(b, f.name) for f in dataclasses.fields(b)
                   if isinstance(getattr(b, f.name), np.ndarray) and getattr(b, f.name).shape == (b.n_sections,)}
    changes = {name: np.repeat(v, k) for name, v in per_section.items()}
    changes["length"] = np.repeat(b.length / k, k)
    changes["section_airfoils"] = tuple(p for p in b.section_airfoils for _ in range(k))
    return dataclasses.replace(turbine, blade=dataclasses.replace(b, **changes))


#: the refined blade and both codes' results, computed once for the module's tests
_REFINED: dict[str, Any] = {}


@pytest.fixture
def refined(reference_missing: Callable[[str], None]) -> dict[str, Any]:
    CCBlade = _ccblade(reference_missing)
    if not _REFINED:
        turbine = _split(_turbine(_deck(reference_missing)), SPLIT)
        runs = _run_ccblade(CCBlade, turbine)
        _REFINED.update(turbine=turbine, runs=runs, ours=_ours(turbine, runs))
    return _REFINED


def _worst(ours: np.ndarray, ref: np.ndarray) -> float:
    big = np.abs(ref) >= NEAR_ZERO
    return float(np.max(np.abs(ours[big] - ref[big]) / np.abs(ref[big])))


def test_the_split_blade_is_the_same_blade(refined: dict[str, Any], reference_missing: Callable[[str], None]) -> None:
    coarse = _turbine(_deck(reference_missing)).blade
    fine = refined["turbine"].blade
    assert fine.n_sections == SPLIT * coarse.n_sections
    assert np.sum(fine.length) == pytest.approx(np.sum(coarse.length), rel=1e-14)
    assert np.sum(fine.chord * fine.length) == pytest.approx(np.sum(coarse.chord * coarse.length), rel=1e-14)
    assert fine.section_radius[0] - fine.hub_radius == pytest.approx(coarse.length[0] / (2 * SPLIT), rel=1e-12)


def test_rotor_coefficients_agree_with_ccblade_within_one_percent(refined: dict[str, Any]) -> None:
    runs, ours = refined["runs"], refined["ours"]
    assert _worst(ours.cp, runs["cp"]) < 0.01
    assert _worst(ours.ct, runs["ct"]) < 0.01
    small = np.abs(runs["cp"]) < NEAR_ZERO
    assert np.max(np.abs(ours.cp[small] - runs["cp"][small]), initial=0.0) < 2e-3


def main() -> None:
    """Print the worst Cp and Ct errors against CCBlade on the blade split into 1, 2, 4 and 8 x 18 sections
    (``PYTHONPATH=$PWD python tests/model/test_bem_nrel5mw_converged.py`` from the project root)."""
    def missing(reason: str) -> None:
        raise SystemExit(reason)

    CCBlade, base = _ccblade(missing), _turbine(_deck(missing))
    for k in (1, 2, 4, 8):
        turbine = _split(base, k)
        runs = _run_ccblade(CCBlade, turbine)
        ours = _ours(turbine, runs)
        print(f"{turbine.blade.n_sections:4d} sections: Cp {100 * _worst(ours.cp, runs['cp']):.2f} %, "
              f"Ct {100 * _worst(ours.ct, runs['ct']):.2f} %")


if __name__ == "__main__":
    main()
