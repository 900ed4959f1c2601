"""The NREL 5 MW's 1st tower fore-aft and side-side frequencies against Jonkman et al. 2009 Table 9-1: the gap, term by term.

Table 9-1 (NREL/TP-500-38060, FAST): 1st tower fore-aft 0.3240 Hz, side-side 0.3120 Hz, computed parked with
the generator locked (RotSpeed = 0, GenDOF = False: J. Jonkman on the NREL forum, "Full-System natural
frequencies", forums.nrel.gov/t/full-system-natural-frequencies/1462), so the full model's reference case
is ``generator="held"``. The study walks from the full parked model (``campbell_rotor_speed`` as
tests/linear/test_campbell_nrel5mw.py calls it) to an ElastoDyn-like model of the tower, one term at a
time, each term a frequency ratio measured here:

1. the rotor's flexibility: the full model against its own tower carrying the rotor as the rigid body the
   full model's couplings give it (``build_model``'s tower top: the nacelle with its centre of mass above the
   top, the hub and the blades at the apex height; the blades' whole mass in both directions, sideways
   sum cos^2 psi_b = B / 2 of it through the hub's edgewise transformer and the span's B / 2 on the tower's
   top node; the nacelle's roll inertia; the blades' polar inertia in roll, half of it in tilt; no hub
   inertia about the diameters, no overhang offset: wecs_ocp/model/structure/hub.py), its centre of mass's
   static moment included;
2. that body turned, one part at a time, into the deck's rigid rotor-nacelle assembly (:func:`rna_body`,
   the body of tests/io/test_pybmodes_reference.py's ``rigid_rna_body``, there from pyBmodes' reader,
   here from openfast-io's through :func:`wecs_ocp.io.deck.read_deck`): the overhang's downwind offset, the
   hub's inertia, the rest (precone, shaft tilt);
3. the mesh: the file's 10 sections against ``--sections`` (the exact beam, (a));
4. FAST's tower: the assumed-mode (Rayleigh-Ritz) model with the deck's polynomial shapes, (b);
5. the static moment m h of the assembly's centre of mass h above the tower top, on (b) (on the exact
   beam: (c));
6. gravity: P-delta of the tower's and the assembly's weight and the assembly's weight at h, on 5 (on the
   exact beam: (d)).

The full model with its blades and shaft stiffened a hundredfold checks step 1's rigid equivalent. The
product of 2-6 on the rigid equivalent, times the full model's flexible rotor against it (1), is what the full
model would give with FAST's tower and tower-top body; the residual against Table 9-1 is what none of the
terms explains. The candidates for it (:func:`candidates`: the hub's roll inertia, the generator's inertia
locked and free, the shaft spring) are measured on the tower with the deck's body.

The assumed-mode model (b) follows ElastoDyn's theory (Jonkman 2007, *Dynamics Modeling and Loads Analysis
of an Offshore Floating Wind Turbine*, NREL/TP-500-41958, ch. 3 and app.; Jonkman & Buhl 2005, *FAST
User's Guide*, NREL/EL-500-38230, "Tower"; OpenFAST ElastoDyn's ``Coeff``): the tower's deflection in one
direction is sum_i phi_i(z) q_i with phi_i = sum_{k=2..6} c_ik (z / L)^k (TwFAM1Sh, TwFAM2Sh, TwSSM1Sh,
TwSSM2Sh: phi(0) = phi'(0) = 0, phi(L) = 1); the generalized stiffness is K_ij = int EI phi_i'' phi_j'' dz;
the generalized mass is int mu phi_i phi_j dz plus the rigid tower-top body through the shapes' tip value
and slope (its translation phi(L) q, its rotation phi'(L) q): m phi_i(L) phi_j(L) + I_top phi_i'(L) phi_j'(L)
(I_top about the tower top) and, with the static moment, m h (phi_i(L) phi_j'(L) + phi_i'(L) phi_j(L)).
Gravity adds -int N(z) phi_i' phi_j' dz, N(z) = g (m + int_z^L mu) (ElastoDyn's KTFAGrav and the tower
top's axial reduction) and -m g h phi_i'(L) phi_j'(L) (the body's centre of mass dropping as the top turns).
The integrals are ElastoDyn's: TwrNodes equal elements, the stations interpolated linearly to the element
centres, the midpoint rule. Both modes of each direction are kept, as FAST's TwFADOF1/2, TwSSDOF1/2. The
shape coefficients are read from the ElastoDyn tower file of ``--deck`` (the turbine file does not keep
them: the importer's coverage lists them as ElastoDyn's mode shapes, not model data).

The exact beam is ``tower_structure`` (the turbine file's stations, the file's 10 or ``--sections``
sections) with the body as its top node's mass and inertia and, where a step has them, its static moment
and its weight's overturning (``top_static_moment``, ``weight_static_moment``).

Writes tower_side_side_budget.json into --out (default studies/out/); --json prints it.

    python studies/tower_side_side_budget.py [--deck DIR] [--sections N] [--fast] [--json] [--out DIR]
"""
from __future__ import annotations

import argparse
import json
import math
import tomllib
from pathlib import Path
from typing import NamedTuple

import numpy as np
from scipy.linalg import eigh

import wecs_ocp
from wecs_ocp import load_turbine
from wecs_ocp.io.deck import read_deck
from wecs_ocp.model.structure.beam import classical_matrices
from wecs_ocp.model.structure.tower import tower_structure

OUT = Path(__file__).parent / "out"
DECK_IN_SHARED = Path("shared") / "reference" / "nrel5mw"
DECK = next((f / DECK_IN_SHARED for f in Path(__file__).resolve().parents if (f / DECK_IN_SHARED / "NREL-5MW.fst").is_file()),
            Path("..") / DECK_IN_SHARED)   # the shared/ folder beside the project (or beside a folder above a work tree)
TABLE_9_1 = {"fa": 0.3240, "ss": 0.3120}   # Jonkman et al. 2009, Table 9-1, FAST (Hz)
DIRECTIONS = {"fa": "fore-aft", "ss": "side-side"}
STIFFENING = 100.0   # the blades' and the shaft's stiffness factor of the rigid-rotor check (parked_campbell)


class Body(NamedTuple):
    """A rigid tower-top body: its mass carried in each direction (kg), its tilt (fore-aft) and roll (side-side)
    inertias about the tower top (kg m^2) and the height of its centre of mass above the top (m)."""

    mass_fa: float
    mass_ss: float
    tilt: float
    roll: float
    cm_height: float = 0.0

    def mass(self, d: str) -> float:
        return self.mass_fa if d == "fa" else self.mass_ss

    def inertia(self, d: str) -> float:
        return self.tilt if d == "fa" else self.roll


def rna_parts(ed: dict, blade: dict) -> list[tuple[str, float, np.ndarray, np.ndarray]]:
    """The deck's rotor-nacelle assembly as rigid parts (name, mass, position from the tower top, own inertia
    tensor about its centre of mass), frame x downwind, y lateral, z up.

    Nacelle: NacMass + YawBrMass at (NacCMxn, NacCMyn, NacCMzn), its own inertia NacYIner - m (NacCMxn^2 +
    NacCMyn^2) about every axis (ElastoDyn gives the yaw inertia only). Shaft axis e = (cos ShftTilt, 0,
    sin ShftTilt), apex at OverHang e + Twr2Shft z. Hub: HubMass at apex + HubCM e, HubIner about e and half of
    it about the diameters. Blades: BMassDen AdjBlMs from HubRad to TipRad along the coned axes (PreCone), as
    point masses (ElastoDyn's blade has no section rotary inertia).
    """
    m_nac = ed["NacMass"] + ed["YawBrMass"]
    r_nac = np.array([ed["NacCMxn"], ed["NacCMyn"], ed["NacCMzn"]])
    parts = [("nacelle", m_nac, r_nac, (ed["NacYIner"] - m_nac * (r_nac[0] ** 2 + r_nac[1] ** 2)) * np.eye(3))]
    tilt = math.radians(ed["ShftTilt"])
    e = np.array([math.cos(tilt), 0.0, math.sin(tilt)])
    apex = ed["OverHang"] * e + np.array([0.0, 0.0, ed["Twr2Shft"]])
    axial = np.outer(e, e)
    parts.append(("hub", ed["HubMass"], apex + ed["HubCM"] * e, ed["HubIner"] * (axial + 0.5 * (np.eye(3) - axial))))
    s = np.linspace(0.0, 1.0, 2001)
    length = ed["TipRad"] - ed["HubRad"]
    weights = np.full(s.size, length / (s.size - 1))
    weights[[0, -1]] *= 0.5   # the trapezoidal rule along the span
    dm = np.interp(s, blade["BlFract"], np.asarray(blade["BMassDen"]) * blade["AdjBlMs"]) * weights
    lateral = np.array([0.0, 1.0, 0.0])
    up = np.cross(e, lateral)
    cone = math.radians(ed["PreCone(1)"])
    for k in range(ed["NumBl"]):
        psi = 2.0 * math.pi * k / ed["NumBl"]
        axis = math.cos(cone) * (math.cos(psi) * up + math.sin(psi) * lateral) + math.sin(cone) * e
        parts += [("blades", mi, apex + ri * axis, np.zeros((3, 3)))
                  for mi, ri in zip(dm, ed["HubRad"] + s * length, strict=True)]
    return parts


def rna_body(ed: dict, blade: dict) -> dict[str, float]:
    """The deck's rigid rotor-nacelle assembly (:func:`rna_parts`) about the tower top: ``mass`` (kg), centre of
    mass ``cm_x`` (downwind) and ``cm_z`` (up, m), ``tilt``, ``roll``, ``yaw`` inertias (kg m^2), and the roll
    inertia of each part (``roll_nacelle``, ``roll_hub``, ``roll_blades``) and the blades' polar inertia about
    the shaft (``polar_blades``)."""
    parts = rna_parts(ed, blade)
    mass = sum(m for _, m, _, _ in parts)
    cm = sum(m * r for _, m, r, _ in parts) / mass

    def about_top(name: str | None) -> np.ndarray:
        return sum(own + m * (r @ r * np.eye(3) - np.outer(r, r)) for n, m, r, own in parts if name in (None, n))

    inertia = about_top(None)
    tilt = math.radians(ed["ShftTilt"])
    e = np.array([math.cos(tilt), 0.0, math.sin(tilt)])
    apex = ed["OverHang"] * e + np.array([0.0, 0.0, ed["Twr2Shft"]])
    polar = sum(m * float((r - apex) @ (r - apex) - ((r - apex) @ e) ** 2) for n, m, r, _ in parts if n == "blades")
    return {"mass": float(mass), "cm_x": float(cm[0]), "cm_z": float(cm[2]), "tilt": float(inertia[1, 1]),
            "roll": float(inertia[0, 0]), "yaw": float(inertia[2, 2]), "polar_blades": float(polar),
            "apex_x": float(apex[0]), "apex_z": float(apex[2]),
            **{f"roll_{n}": float(about_top(n)[0, 0]) for n in ("nacelle", "hub", "blades")}}


# ---- the exact beam --------------------------------------------------------------------------------------

def beam_matrices(turbine, body: Body, d: str, sections: int | None, *, static_moment: bool = False,
                  gravity: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """M, K of the tower's lumped beam in direction ``d`` carrying ``body`` at its top node; ``static_moment``
    adds m h between the top's translation and rotation; ``gravity`` (m/s^2) the P-delta of the tower's and the
    body's weight (``tower_structure``'s ``p_delta_g``) and the body's weight at h (-m g h on the top's rotation)."""
    moment = body.mass(d) * body.cm_height
    s = tower_structure(turbine.tower, body.mass(d), body.tilt, sections, top_inertia_ss=body.roll, p_delta_g=gravity,
                        top_static_moment=moment if static_moment else 0.0, weight_static_moment=moment)
    M, K, _ = classical_matrices(s.fa if d == "fa" else s.ss)
    return M, K


def first_frequency(M: np.ndarray, K: np.ndarray) -> float:
    """The lowest natural frequency (Hz) of M q'' + K q = 0."""
    return float(np.sqrt(eigh(K, M, eigvals_only=True, subset_by_index=[0, 0])[0]) / (2.0 * np.pi))


def beam_frequency(turbine, body: Body, d: str, sections: int | None = None, **terms) -> float:
    return first_frequency(*beam_matrices(turbine, body, d, sections, **terms))


# ---- the assumed-mode model ------------------------------------------------------------------------------

class Shapes(NamedTuple):
    """Assumed mode shapes on a quadrature: ``phi``, ``dphi``, ``ddphi`` (modes x points) at the points ``z``
    (m) with weights ``w`` (m), and the tip values ``tip`` and slopes ``tip_slope`` (modes,)."""

    z: np.ndarray
    w: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray
    tip: np.ndarray
    tip_slope: np.ndarray


def polynomial_shapes(coefficients: list[list[float]], length: float, elements: int) -> Shapes:
    """ElastoDyn's tower shapes phi = sum_{k=2..6} c_k (z / L)^k on ``elements`` equal elements (their centres,
    the midpoint rule: ElastoDyn's TwrNodes)."""
    h = length / elements
    z = (np.arange(elements) + 0.5) * h
    c = np.asarray(coefficients, dtype=float)            # (modes, 5): the coefficients of x^2 .. x^6
    k = np.arange(2, 2 + c.shape[1])

    def derivative(x: np.ndarray, n: int) -> np.ndarray:
        factor = np.ones_like(k, dtype=float)
        for j in range(n):
            factor = factor * (k - j)
        return c @ (factor[:, None] * np.power.outer(x / length, k - n).T) / length**n

    one = np.array([length])
    return Shapes(z=z, w=np.full(elements, h), phi=derivative(z, 0), dphi=derivative(z, 1), ddphi=derivative(z, 2),
                  tip=derivative(one, 0)[:, 0], tip_slope=derivative(one, 1)[:, 0])


def assumed_mode_matrices(shapes: Shapes, mu: np.ndarray, EI: np.ndarray, body: Body, d: str, *,
                          static_moment: bool = False, gravity: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The generalized mass and stiffness of the assumed modes (module docstring), ``mu`` and ``EI`` at the
    quadrature points; the body as in :func:`beam_matrices`."""
    m, inertia, h = body.mass(d), body.inertia(d), body.cm_height
    p, s, w = shapes.phi, shapes.dphi, shapes.w
    M = (p * mu * w) @ p.T + m * np.outer(shapes.tip, shapes.tip) + inertia * np.outer(shapes.tip_slope, shapes.tip_slope)
    if static_moment:
        coupling = np.outer(shapes.tip, shapes.tip_slope)
        M = M + m * h * (coupling + coupling.T)
    K = (shapes.ddphi * EI * w) @ shapes.ddphi.T
    if gravity:
        above = m + np.cumsum((mu * w)[::-1])[::-1] - 0.5 * mu * w   # the mass above each point (midpoint rule)
        K = K - gravity * ((s * above * w) @ s.T) - m * gravity * h * np.outer(shapes.tip_slope, shapes.tip_slope)
    return M, K


def tower_stations(deck_tower: dict) -> dict[str, np.ndarray]:
    """The turbine file's tower stations (``[tower.structure]`` of wecs_ocp/data/nrel5mw.toml: height fraction,
    mass per length, EI fore-aft and side-side), checked against the deck's ElastoDyn tower file (HtFract,
    TMassDen AdjTwMa, TwFAStif AdjFASt, TwSSStif AdjSSSt)."""
    data = tomllib.loads((Path(wecs_ocp.__file__).parent / "data" / "nrel5mw.toml").read_text())["tower"]["structure"]
    ours = {k: np.asarray(data[k]["value"], dtype=float) for k in ("height_fraction", "mass_per_length", "EI_fa", "EI_ss")}
    deck = {"height_fraction": deck_tower["HtFract"],
            "mass_per_length": np.asarray(deck_tower["TMassDen"]) * deck_tower["AdjTwMa"],
            "EI_fa": np.asarray(deck_tower["TwFAStif"]) * deck_tower["AdjFASt"],
            "EI_ss": np.asarray(deck_tower["TwSSStif"]) * deck_tower["AdjSSSt"]}
    for k, v in ours.items():
        if not np.allclose(v, deck[k], rtol=1e-9):
            raise SystemExit(f"the turbine file's [tower.structure] {k} differs from the deck's tower file")
    return ours


def assumed_mode_frequency(shapes: Shapes, stations: dict[str, np.ndarray], body: Body, d: str, modes: int = 2,
                           **terms) -> float:
    """The 1st frequency (Hz) of the assumed-mode tower in direction ``d`` with its first ``modes`` shapes."""
    length = shapes.z[-1] + 0.5 * shapes.w[-1]
    z = stations["height_fraction"] * length
    mu = np.interp(shapes.z, z, stations["mass_per_length"])
    EI = np.interp(shapes.z, z, stations["EI_fa" if d == "fa" else "EI_ss"])
    sub = shapes._replace(phi=shapes.phi[:modes], dphi=shapes.dphi[:modes], ddphi=shapes.ddphi[:modes],
                          tip=shapes.tip[:modes], tip_slope=shapes.tip_slope[:modes])
    return first_frequency(*assumed_mode_matrices(sub, mu, EI, body, d, **terms))


def with_drivetrain(M: np.ndarray, K: np.ndarray, rotor_inertia: float, stiffness: float, tilt: float
                    ) -> tuple[np.ndarray, np.ndarray]:
    """The side-side beam (:func:`beam_matrices`) with the rotor's polar inertia ``rotor_inertia`` (kg m^2) taken
    off the top's roll and put on a degree of freedom of its own, the rotor's rotation about the shaft, joined
    to the nacelle by the shaft spring ``stiffness`` (N m/rad): the generator locked, the shaft tilted by
    ``tilt`` (rad) from the roll axis (the roll turns the nacelle about the shaft by theta cos tilt)."""
    n, th, c = M.shape[0], M.shape[0] - 1, math.cos(tilt)
    M2, K2 = np.zeros((n + 1, n + 1)), np.zeros((n + 1, n + 1))
    M2[:n, :n], K2[:n, :n] = M, K
    M2[th, th] -= rotor_inertia * c**2
    M2[n, n] = rotor_inertia
    K2[th, th] += stiffness * c**2
    K2[th, n] = K2[n, th] = -stiffness * c
    K2[n, n] = stiffness
    return M2, K2


def parked_campbell(generator: str, blades: float = 1.0, shaft: float = 1.0) -> dict[str, float]:
    """The full parked model's 1st tower frequencies (Hz), as tests/linear/test_campbell_nrel5mw.py computes them
    (gravity off, principal axes turning with the twist); ``blades`` multiplies the blades' EI_flap and EI_edge,
    ``shaft`` the shaft's torsional stiffness (at :data:`STIFFENING` a rotor rigid at the tower's frequencies:
    the blades' 1st edge and the drivetrain torsion 10 times higher)."""
    from wecs_ocp.linear.campbell import campbell_rotor_speed
    from wecs_ocp.model.turbine import build_model
    from wecs_ocp.parameters import with_changes

    t = with_changes(load_turbine("nrel5mw"), environment={"gravity": False})
    t = with_changes(t, blade={"EI_flap": blades * t.blade.EI_flap, "EI_edge": blades * t.blade.EI_edge},
                     drivetrain={"torsional_stiffness": shaft * t.drivetrain.torsional_stiffness})
    model = build_model(t, "dq")
    modes = {m.name: m.frequency_hz for m in campbell_rotor_speed(model, [0.0], generator=generator,
                                                                    max_frequency_hz=3.0).points[0].modes}
    return {d: float(modes[f"1st tower {name}"]) for d, name in DIRECTIONS.items()}


def bodies(turbine, deck: dict[str, float], ed: dict) -> list[tuple[str, Body]]:
    """The tower-top bodies from the full model's rigid equivalent (module docstring, 1) to the deck's rigid
    assembly, one part at a time (2), each with its centre of mass's height."""
    b, B, h, nac = turbine.blade, turbine.turbine.n_blades, turbine.apex_height, turbine.nacelle
    polar = B * float(np.sum(b.mass * b.section_radius**2))
    rotor = turbine.hub.mass + B * b.total_mass
    mass = nac.mass + rotor
    body = Body(mass_fa=mass, mass_ss=mass, tilt=nac.tilt_inertia + 0.5 * polar + rotor * h**2,
                roll=turbine.nacelle_roll_inertia + polar + rotor * h**2,
                cm_height=(nac.mass * nac.cm_vertical + rotor * h) / mass)
    out = [("the full model's rigid equivalent", body)]
    body = body._replace(tilt=body.tilt + rotor * deck["apex_x"] ** 2)
    out.append(("+ the overhang's downwind offset (tilt)", body))
    body = body._replace(tilt=body.tilt + 0.5 * ed["HubIner"], roll=body.roll + ed["HubIner"])
    out.append(("+ the hub's inertia (HubIner)", body))
    out.append(("+ the rest: the deck's assembly (precone, shaft tilt)",
                Body(mass_fa=deck["mass"], mass_ss=deck["mass"], tilt=deck["tilt"], roll=deck["roll"],
                     cm_height=deck["cm_z"])))
    return out


def candidates(turbine, rigid: Body, rna: dict[str, float], ed: dict, sections: int, g: float) -> dict[str, dict[str, float]]:
    """What each candidate of the side-side residual moves (%) on (d), the exact beam with the deck's body, its
    static moment and gravity: the hub's roll inertia (HubIner, left out of the full model), the locked
    generator's own inertia (GenIner, rolling with the nacelle), the generator free (the rotor and the generator
    turning freely on the gearbox: the roll of the nacelle drives them through it, and the rotor's roll inertia
    J_r becomes J_r J_g (N - 1)^2 / (J_r + N^2 J_g), J_g = GenIner, N = GBRatio) and the shaft spring (DTTorSpr
    between the rotor's polar inertia and the nacelle, :func:`with_drivetrain`, rigid blades)."""
    M, K = beam_matrices(turbine, rigid, "ss", sections, static_moment=True, gravity=g)
    base = first_frequency(M, K)
    rotor, tilt = rna["polar_blades"] + ed["HubIner"], math.radians(ed["ShftTilt"])
    n_gear, j_gen = ed["GBRatio"], ed["GenIner"]
    free_roll = rotor * j_gen * (n_gear - 1) ** 2 / (rotor + n_gear**2 * j_gen)

    def with_roll(extra: float) -> float:
        M2 = M.copy()
        M2[-1, -1] += extra
        return first_frequency(M2, K)

    shaft = turbine.drivetrain.torsional_stiffness
    return {"hub_roll_inertia": {"value": ed["HubIner"], "effect_pct": pct(base, with_roll(-ed["HubIner"]))},
            "generator_inertia_locked": {"value": j_gen, "effect_pct": pct(with_roll(j_gen), base)},
            "generator_free_rotor_roll": {"value": free_roll,
                                          "effect_pct": pct(with_roll(free_roll - rotor * math.cos(tilt) ** 2), base)},
            "drivetrain_spring_locked": {"value": shaft,
                                         "effect_pct": pct(first_frequency(*with_drivetrain(M, K, rotor, shaft, tilt)), base)}}


def pct(new: float, old: float) -> float:
    return 100.0 * (new / old - 1.0)


def budget(deck_folder: Path, sections: int, campbell: bool) -> dict:
    """The study's figures (module docstring): frequencies in Hz, effects in %. With ``campbell`` the candidates
    also hold the full model's (generator held) blades' flexibility (its frequency against the blades a
    :data:`STIFFENING` times stiffer) and its shaft's (the blades stiffened, against the shaft stiffened too)."""
    deck = read_deck(deck_folder / "NREL-5MW.fst")
    ed, tw = deck.values["ElastoDyn"], deck.values["ElastoDynTower"]
    g = deck.values["Fst"]["Gravity"]
    turbine = load_turbine("nrel5mw")
    rna = rna_body(ed, deck.values["ElastoDynBlade"])
    rigid = Body(mass_fa=rna["mass"], mass_ss=rna["mass"], tilt=rna["tilt"], roll=rna["roll"], cm_height=rna["cm_z"])
    stations = tower_stations(tw)
    length = ed["TowerHt"] - ed["TowerBsHt"]
    shapes = {"fa": polynomial_shapes([tw["TwFAM1Sh"], tw["TwFAM2Sh"]], length, ed["TwrNodes"]),
              "ss": polynomial_shapes([tw["TwSSM1Sh"], tw["TwSSM2Sh"]], length, ed["TwrNodes"])}
    fine = {d: polynomial_shapes([tw[f"Tw{d.upper()}M1Sh"], tw[f"Tw{d.upper()}M2Sh"]], length, 4000) for d in DIRECTIONS}
    file_sections = turbine.tower.n_sections
    out: dict = {"rna_body": rna, "sections": sections, "file_sections": file_sections, "table_9_1": TABLE_9_1,
                 "gravity": g, "twr_nodes": ed["TwrNodes"]}
    f: dict[str, dict[str, float]] = {}
    for d in DIRECTIONS:
        r = {"a": beam_frequency(turbine, rigid, d, sections),
             "a_file_sections": beam_frequency(turbine, rigid, d, file_sections),
             "b": assumed_mode_frequency(shapes[d], stations, rigid, d),
             "b_one_mode": assumed_mode_frequency(shapes[d], stations, rigid, d, modes=1),
             "b_fine_quadrature": assumed_mode_frequency(fine[d], stations, rigid, d),
             "c": beam_frequency(turbine, rigid, d, sections, static_moment=True),
             "c_file_sections": beam_frequency(turbine, rigid, d, file_sections, static_moment=True),
             "d": beam_frequency(turbine, rigid, d, sections, static_moment=True, gravity=g),
             "a_p_delta": beam_frequency(turbine, rigid._replace(cm_height=0.0), d, sections, gravity=g),
             "b_static_moment": assumed_mode_frequency(shapes[d], stations, rigid, d, static_moment=True),
             "elastodyn_like": assumed_mode_frequency(shapes[d], stations, rigid, d, static_moment=True, gravity=g)}
        r["bodies"] = [(name, beam_frequency(turbine, body, d, file_sections, static_moment=True))
                       for name, body in bodies(turbine, rna, ed)]
        f[d] = r
    out["candidates_ss"] = candidates(turbine, rigid, rna, ed, sections, g)
    if campbell:
        out["campbell"] = {gen: parked_campbell(gen) for gen in ("held", "free")}
        out["campbell"]["held_blades_stiffened"] = parked_campbell("held", blades=STIFFENING)
        out["campbell"]["held_rotor_stiffened"] = parked_campbell("held", blades=STIFFENING, shaft=STIFFENING)
        c = out["campbell"]
        out["candidates_ss"]["full_model_blades_flexibility"] = {
            "value": STIFFENING, "effect_pct": pct(c["held"]["ss"], c["held_blades_stiffened"]["ss"])}
        out["candidates_ss"]["full_model_shaft_flexibility"] = {
            "value": STIFFENING, "effect_pct": pct(c["held_blades_stiffened"]["ss"], c["held_rotor_stiffened"]["ss"])}
    out["frequencies"] = f
    out["walk"] = walk(out)
    return out


def walk(out: dict) -> dict[str, list]:
    """The walk from the full model (generator held; without the Campbell figures, --fast, from its rigid
    equivalent) to the ElastoDyn-like tower: (step, frequency Hz, effect % against the step before) per
    direction, then the prediction of FAST (the ElastoDyn-like tower times the full model's flexible rotor
    against its rigid equivalent) and the residual of Table 9-1 against it."""
    res: dict[str, list] = {}
    for d, r in out["frequencies"].items():
        steps: list[tuple[str, float]] = []
        held = out.get("campbell", {}).get("held", {}).get(d)
        if held is not None:
            steps.append(("full model, parked, generator held", held))
        steps += r["bodies"]
        steps += [(f"the exact beam on {out['sections']} sections (c)", r["c"]),
                  ("the deck's assumed modes (b) + the static moment", r["b_static_moment"]),
                  ("+ gravity (P-delta, the body's weight at h)", r["elastodyn_like"])]
        rows = [(name, fr, None if k == 0 else pct(fr, steps[k - 1][1])) for k, (name, fr) in enumerate(steps)]
        predicted = r["elastodyn_like"]
        if held is not None:
            flexible = held / r["bodies"][0][1]   # the full model's flexible rotor against its rigid equivalent
            predicted *= flexible
            rows.append(("FAST's tower and body with the full model's flexible rotor", predicted, pct(flexible, 1.0)))
        rows.append((f"Table 9-1 (FAST): the residual{'' if held is not None else ', the rotor rigid'}", TABLE_9_1[d],
                     pct(TABLE_9_1[d], predicted)))
        res[d] = rows
    return res


def report(out: dict) -> str:
    lines = []
    rna = out["rna_body"]
    lines.append(f"rigid rotor-nacelle assembly (deck): mass {rna['mass']:.0f} kg, centre of mass {rna['cm_x']:.3f} m downwind, "
                 f"{rna['cm_z']:.3f} m up; tilt {rna['tilt']:.5g}, roll {rna['roll']:.5g} kg m^2 about the tower top")
    f = out["frequencies"]
    lines.append("")
    lines.append(f"{'1st tower mode (Hz)':58s} {'fore-aft':>9s} {'side-side':>9s}")
    for key, label in (("a_file_sections", f"(a) exact beam, {out['file_sections']} sections"),
                       ("a", f"(a) exact beam, {out['sections']} sections"),
                       ("b_one_mode", "(b) assumed modes, 1st shape only"),
                       ("b", f"(b) assumed modes, both shapes ({out['twr_nodes']} elements)"),
                       ("b_fine_quadrature", "(b) assumed modes, both shapes, 4000 elements"),
                       ("c", "(c) (a) + static moment m h"),
                       ("a_p_delta", "(a) + P-delta (tower_structure's p_delta)"),
                       ("d", "(d) (c) + P-delta + the body's weight at h"),
                       ("elastodyn_like", "(b) + static moment + gravity (ElastoDyn-like)")):
        lines.append(f"{label:58s} {f['fa'][key]:9.4f} {f['ss'][key]:9.4f}")
    for gen, v in out.get("campbell", {}).items():
        label = f"full model, parked, generator {gen}".replace("_", ", ", 1).replace("_stiffened", f" stiffened x{STIFFENING:g}")
        lines.append(f"{label:58s} {v['fa']:9.4f} {v['ss']:9.4f}")
    lines.append(f"{'Jonkman 2009 Table 9-1 (FAST)':58s} {TABLE_9_1['fa']:9.4f} {TABLE_9_1['ss']:9.4f}")
    lines.append("")
    lines.append(f"{'walk (each step against the row above)':58s} {'FA Hz':>8s} {'%':>6s} {'SS Hz':>8s} {'%':>6s}")
    for (name, ffa, efa), (_, fss, ess) in zip(out["walk"]["fa"], out["walk"]["ss"], strict=True):
        lines.append(f"{name:58s} {ffa:8.4f} {'' if efa is None else f'{efa:+6.2f}':>6s} {fss:8.4f} "
                     f"{'' if ess is None else f'{ess:+6.2f}':>6s}")
    lines.append("")
    lines.append("candidates of the side-side residual, on (d) (full_model_*: in the full model, held, the stiffening factor):")
    for name, c in out["candidates_ss"].items():
        lines.append(f"  {name:28s} {c['value']:11.4g}  {c['effect_pct']:+6.2f} %")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--deck", type=Path, default=DECK, help=f"the NREL 5 MW OpenFAST deck's folder (default {DECK})")
    ap.add_argument("--sections", type=int, default=80, help="the exact beam's sections for (a), (c), (d) (default 80)")
    ap.add_argument("--fast", action="store_true", help="without the full model's parked Campbell (tens of seconds)")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    if not (args.deck / "NREL-5MW.fst").is_file():
        ap.error(f"--deck {args.deck}: no NREL-5MW.fst there; expected the NREL 5 MW OpenFAST deck's folder")
    if args.sections < 2:
        ap.error(f"--sections {args.sections}: expected at least 2")
    out = budget(args.deck, args.sections, campbell=not args.fast)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "tower_side_side_budget.json").write_text(json.dumps(out, indent=1))
    print(json.dumps(out, indent=1) if args.json else report(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
