"""The parked NREL 5 MW's modes against Jonkman et al. 2009 (NREL/TP-500-38060), Table 9-1 (FAST).

Table 9-1 (Hz): 1st tower fore-aft 0.3240, side-side 0.3120, 2nd 2.9003, 2.9361; drivetrain torsion
0.6205; 1st blade collective flap 0.6993, asymmetric flap (yaw, pitch) 0.6664 / 0.6675, asymmetric
edge (pitch, yaw) 1.0793 / 1.0898. Table 9-1 was computed "for a stationary rotor with a locked
generator (RotSpeed = 0, GenDOF = False)" (J. Jonkman, NREL forum, "Full-System natural
frequencies", forums.nrel.gov/t/full-system-natural-frequencies/1462): the reference case is the
generator held. FAST's drivetrain torsion is then the rotor with its flexible blades on the shaft
spring, here the mode the collective edge carries; free, the model's drivetrain mode is the
free-free torsion.

The model's degrees of freedom differ from FAST's: no yaw or tower torsion (the asymmetric modes
couple only to the tower's bending), blades rigid in torsion as ElastoDyn's, no shaft bending, an
exact beam for the tower where FAST takes two assumed shapes per direction, and no precone or
shaft tilt in the dynamics (the apex height does enter: the hub sits on a lever above the tower
top, and the nacelle's centre of mass above it); the rotor is parked at 0.01 m/s (the BEM needs an
inflow), gravity off. Measured, held (principal axes turning with the structural twist): tower
0.3180 / 0.3154 (1st fore-aft / side-side), 2.8482 / 2.9701 (2nd); flap collective 0.6883,
cyclic 0.6539, 0.6597; edge cyclic 1.0729, 1.0872; the collective edge with the shaft 0.6100.
Free: tower 0.3180 / 0.3224, drivetrain (free-free) 1.6651. Parked, a cyclic pair's whirl label
(BW or FW) is not defined (standing modes), so the pairs are compared by frequency.
"""
from __future__ import annotations

import numpy as np
import pytest

from wecs_ocp.errors import ParameterError
from wecs_ocp.linear.campbell import campbell_rotor_speed
from wecs_ocp.model.turbine import build_model
from wecs_ocp.parameters import load_turbine, with_changes

TABLE_9_1 = {"1st tower fore-aft": 0.3240, "1st tower side-side": 0.3120, "2nd tower fore-aft": 2.9003,
             "2nd tower side-side": 2.9361, "1st flap collective": 0.6993}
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
def test_symmetric_modes_within_3_percent(held, name):
    assert held[name] == pytest.approx(TABLE_9_1[name], rel=0.03)


@pytest.mark.parametrize("family", list(ASYMMETRIC))
def test_asymmetric_pairs_within_3_percent(held, family):
    """Jonkman's yaw/pitch pair is the model's BW/FW pair (no yaw: the pair is not split the same way),
    compared in frequency order."""
    pair = sorted(f for name, f in held.items() if name.endswith((f"{family} BW", f"{family} FW")))[:2]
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


def test_the_free_generator_raises_the_side_side_mode(free, held):
    """Free, the rotor turns freely against the generator's small inertia, so it takes less of the tower
    top's roll: the side-side mode above the held one (measured 0.3224 against 0.3154 Hz, +2.2 %), the
    fore-aft mode the same."""
    assert free["1st tower side-side"] > 1.01 * held["1st tower side-side"]
    assert free["1st tower fore-aft"] == pytest.approx(held["1st tower fore-aft"], rel=1e-3)


def test_a_stiff_rotor_carries_the_tower_top_as_one_rigid_body(model):
    """With the blades and the shaft a hundred times stiffer (generator held), the full model's tower modes are
    those of the tower carrying the rotor-nacelle assembly as one rigid body, summed here by hand: the nacelle
    (its tilt and roll inertias about the top, its centre of mass cm_vertical above it) and the hub and blades at
    the apex height h (their mass m_r, the blades' polar inertia J_p in roll and J_p / 2 in tilt, m_r h^2 in
    both), the body's static moment coupling the top's translation and rotation. The hub's lever, the tower's
    top block and the blades' mass along their span sideways are all in that (measured at the file's 16 and 10
    sections 0.3205 / 0.3177 Hz in both to 1e-4; here on 6 sections)."""
    from wecs_ocp.model.structure.beam import classical_matrices
    from wecs_ocp.model.structure.tower import tower_structure

    t = model.turbine
    stiff = with_changes(t, blade={"EI_flap": 100 * t.blade.EI_flap, "EI_edge": 100 * t.blade.EI_edge},
                         drivetrain={"torsional_stiffness": 100 * t.drivetrain.torsional_stiffness})
    sections = 6   # blades and tower: the rigid body is summed from the model's own refined blade
    stiff_model = build_model(stiff, "dq", sections=sections)
    got = modes(stiff_model, "held")
    b, nac, h = stiff_model.blade, t.nacelle, t.apex_height
    polar = t.turbine.n_blades * float(np.sum(b.mass * b.section_radius**2))
    rotor = t.hub.mass + t.turbine.n_blades * b.total_mass
    s = tower_structure(t.tower, nac.mass + rotor, nac.tilt_inertia + 0.5 * polar + rotor * h**2, sections,
                        top_inertia_ss=t.nacelle_roll_inertia + polar + rotor * h**2,
                        top_static_moment=nac.mass * nac.cm_vertical + rotor * h)
    for mesh, name in ((s.fa, "1st tower fore-aft"), (s.ss, "1st tower side-side")):
        M, K, _ = classical_matrices(mesh)
        rigid = np.sqrt(np.min(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * np.pi)
        assert got[name] == pytest.approx(rigid, rel=1e-3), name


def test_generator_option_needs_a_variable_speed_turbine(turbine):
    with pytest.raises(ParameterError, match="variable-speed"):
        campbell_rotor_speed(build_model(turbine, "dq"), [0.0], generator="held")
