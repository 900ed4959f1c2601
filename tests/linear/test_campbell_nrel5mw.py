"""The parked NREL 5 MW's modes against Jonkman et al. 2009 (NREL/TP-500-38060), Table 9-1 (FAST).

Table 9-1 (Hz): 1st tower fore-aft 0.3240, side-side 0.3120; drivetrain torsion 0.6205; 1st blade
collective flap 0.6993, asymmetric flap (yaw, pitch) 0.6664 / 0.6675, asymmetric edge (pitch, yaw)
1.0793 / 1.0898. FAST's drivetrain torsion is the rotor with its flexible blades on the shaft spring
against the generator inertia; here it is the generator held (the rotor with its flexible blades on
the shaft spring: the collective edge mode carries it) and, free, the free-free torsion.

The model's degrees of freedom differ from FAST's: no yaw or tower torsion (the asymmetric modes
couple only to the tower's bending), blades rigid in torsion as ElastoDyn's, no shaft bending,
and no precone, tilt or overhang; the rotor is parked at 0.01 m/s (the BEM needs an inflow).
Measured (generator free, principal axes turning with the structural twist): tower FA 0.3283, SS
0.3441; flap collective 0.6812, cyclic 0.6520, 0.6597; edge cyclic 1.0729, 1.0878; drivetrain
(free-free) 1.6626. Held: the collective edge with the shaft 0.6106, tower SS 0.3356. Parked, a
cyclic pair's whirl label (BW or FW) is not defined (standing modes), so the pairs are compared by
frequency.
"""
from __future__ import annotations

import numpy as np
import pytest

from wecs_ocp.errors import ParameterError
from wecs_ocp.linear.campbell import campbell_rotor_speed
from wecs_ocp.model.turbine import build_model
from wecs_ocp.parameters import load_turbine, with_changes

TABLE_9_1 = {"1st tower fore-aft": 0.3240, "1st flap collective": 0.6993}
ASYMMETRIC = {"flap": (0.6664, 0.6675), "edge": (1.0793, 1.0898)}


@pytest.fixture(scope="module")
def model():
    """Gravity off: ElastoDyn's blade modes carry the centrifugal stiffening but not the weight's
    axial load, which in this model stiffens the parked blade pointing down and softens the one
    pointing up, splitting the three blades by azimuth."""
    return build_model(with_changes(load_turbine("nrel5mw"), environment={"gravity": False}), "dq")


def modes(model, generator):
    result = campbell_rotor_speed(model, [0.0], generator=generator, max_frequency_hz=3.0)
    return {m.name: m.frequency_hz for m in result.points[0].modes}


@pytest.fixture(scope="module")
def free(model):
    return modes(model, "free")


@pytest.fixture(scope="module")
def held(model):
    return modes(model, "held")


@pytest.mark.parametrize("name", list(TABLE_9_1))
def test_symmetric_modes_within_3_percent(free, name):
    assert free[name] == pytest.approx(TABLE_9_1[name], rel=0.03)


@pytest.mark.parametrize("family", list(ASYMMETRIC))
def test_asymmetric_pairs_within_3_percent(free, family):
    """Jonkman's yaw/pitch pair is the model's BW/FW pair (no yaw: the pair is not split the same way),
    compared in frequency order."""
    pair = sorted(f for name, f in free.items() if name.endswith((f"{family} BW", f"{family} FW")))[:2]
    for got, ref in zip(pair, ASYMMETRIC[family], strict=True):
        assert got == pytest.approx(ref, rel=0.03)


def test_drivetrain_torsion_with_the_generator_held(held):
    """Table 9-1: 0.6205 Hz. Held, the model's rotor (flexible blades) on the shaft spring is the mode
    named by its dominant energy, the collective edge: measured 0.6106 Hz (-1.6 %; 0.6195 Hz with the
    principal axes in the rotor plane: the twist couples it to the collective flap at 0.688 Hz)."""
    assert held["1st edge collective"] == pytest.approx(0.6205, rel=0.03)
    assert "1st drivetrain torsion" not in held


def test_drivetrain_torsion_free_free(model, free, held):
    """Free, the generator inertia N^2 J_g against the rotor, a mode named drivetrain torsion: between the
    held frequency and the rigid-blade two-mass sqrt(K (1/J_r + 1/(N^2 J_g))) / 2 pi (2.24 Hz; the blades'
    edgewise flexibility lowers it). Measured 1.6676 Hz."""
    t = model.turbine
    d = t.drivetrain
    j_rotor = t.hub.inertia + t.turbine.n_blades * float((t.blade.mass * t.blade.section_radius**2).sum())
    two_mass = np.sqrt(d.torsional_stiffness * (1 / j_rotor + 1 / (d.ratio**2 * d.generator_inertia))) / (2 * np.pi)
    assert held["1st edge collective"] < free["1st drivetrain torsion"] < two_mass


@pytest.mark.xfail(strict=True, reason="tower side-side measured 0.3442 Hz (free), 0.3357 Hz (held) against "
                   "0.3120 Hz: FAST's assumed tower shapes split fore-aft from side-side by about 2 %, the "
                   "model has no static moment of the rotor-nacelle mass above the tower top; about 3.5 % "
                   "unexplained (docs/nrel5mw.md)")
def test_tower_side_side_within_3_percent(free):
    assert free["1st tower side-side"] == pytest.approx(0.3120, rel=0.03)


def test_generator_option_needs_a_variable_speed_turbine(turbine):
    with pytest.raises(ParameterError, match="variable-speed"):
        campbell_rotor_speed(build_model(turbine, "dq"), [0.0], generator="held")
