"""Multi-blade coordinate (Coleman) transform, MBC3, of a linear turbine model.

Blade b's rotating-frame quantity q_b is written as q_b = q_0 + q_c cos psi_b + q_s sin psi_b
with psi_b = psi + 2 pi (b - 1) / B (psi = 0: blade 1 up, the hub's convention). For the first-
order state x = T(psi) q (T the identity on the fixed-frame states),

    q' = T^-1 (A T - Omega dT/dpsi) q + T^-1 B T_u v,    y_nr = T_y^-1 (C T q + D T_u v).

Rotating quantities are found by their names: states and outputs ``blade{b}.*``,
``pitch{b}.*``, ``pitch{b}_control.*``, ``aero{b}.*`` (outputs with ``:`` for ``.``); inputs ``pitch_ref{b}`` and
``pitch_voltage{b}``. Each is renamed ``blade_coll.*``, ``blade_cos.*``, ``blade_sin.*``
(``pitch_ref_coll``, ...). Whether each flagged state really is in the rotating frame is
checked by :func:`check_rotating_frame` (OpenFAST #3394: states flagged rotating whose
Jacobians are not make MBC3 inject a spurious spin softening).

The blade edgewise velocities are absolute (Omega r plus the deflection rate): at the trim they
are equal on every blade, so their perturbations transform like any rotating state.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, replace

import control
import numpy as np

from ..errors import ModelError
from .linearize import linearize
from .trim import OperatingPoint

_ROTATING = re.compile(r"^(blade|pitch|aero)(\d+)((?:_control)?[.:].+)$")
_ROTATING_INPUT = re.compile(r"^(pitch_ref|pitch_voltage)(\d+)$")
KINDS = ("coll", "cos", "sin")


def rotating_triplets(names: list[str], n_blades: int = 3, *, inputs: bool = False) -> list[tuple[str, list[int]]]:
    """Groups of one quantity on every blade: (base name with ``{k}`` for coll/cos/sin, positions
    by blade). A quantity not present on all ``n_blades`` blades is not grouped."""
    pattern = _ROTATING_INPUT if inputs else _ROTATING
    groups: dict[str, dict[int, int]] = {}
    for i, n in enumerate(names):
        m = pattern.match(n)
        if m:
            key = f"{m.group(1)}_{{k}}" + (m.group(3) if not inputs else "")
            groups.setdefault(key, {})[int(m.group(2))] = i
    return [(key, [d[b] for b in range(1, n_blades + 1)]) for key, d in groups.items()
            if sorted(d) == list(range(1, n_blades + 1))]


def mbc_matrices(names: list[str], azimuth: float, n_blades: int, inputs: bool = False
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """T(psi), its inverse (closed form), dT/dpsi and the new names for one signal set."""
    n = len(names)
    T, Ti, dT = np.eye(n), np.eye(n), np.zeros((n, n))
    new = list(names)
    psi = azimuth + 2 * np.pi * np.arange(n_blades) / n_blades
    c, s = np.cos(psi), np.sin(psi)
    for key, pos in rotating_triplets(names, n_blades, inputs=inputs):
        cols = pos[:3]
        for b, i in enumerate(pos):
            T[i, :] = 0.0
            T[i, cols] = 1.0, c[b], s[b]
            dT[i, cols[1]], dT[i, cols[2]] = -s[b], c[b]
        for k, row in enumerate(cols):   # q_0 = mean, q_c = (2/B) sum cos psi_b q_b, q_s likewise
            Ti[row, :] = 0.0
            Ti[row, pos] = (np.ones(n_blades), 2 * c, 2 * s)[k] / n_blades
        for col, kind in zip(cols, KINDS, strict=True):
            new[col] = key.format(k=kind)
    return T, Ti, dT, new


def mbc3(sys: control.StateSpace, azimuth: float, rotor_speed: float, n_blades: int = 3) -> control.StateSpace:
    """The MBC3 transform of a linear model taken at ``azimuth`` (rad) and ``rotor_speed`` (rad/s).

    Raises
    ------
    ModelError
        A number of blades other than three.
    """
    if n_blades != 3:
        raise ModelError(f"MBC3 is written for three blades; got {n_blades}")
    T, Ti, dT, sn = mbc_matrices(list(sys.state_labels), azimuth, n_blades)
    Tu, _, _, un = mbc_matrices(list(sys.input_labels), azimuth, n_blades, inputs=True)
    _, Tyi, _, yn = mbc_matrices(list(sys.output_labels), azimuth, n_blades)
    A = Ti @ (sys.A @ T - rotor_speed * dT)
    B = Ti @ sys.B @ Tu
    C = Tyi @ sys.C @ T
    D = Tyi @ sys.D @ Tu
    return control.ss(A, B, C, D, states=sn, inputs=un, outputs=yn, name=f"{sys.name} (MBC3)")


def at_azimuth(op: OperatingPoint, azimuth: float) -> OperatingPoint:
    """The same operating point with the rotor turned to ``azimuth`` (rad)."""
    model = op.model
    x = op.x.copy()
    psi = model.signals["rotor_speed"].replace("omega", "psi")
    x[model.dae.index("x", psi)] = azimuth
    return replace(op, x=x)


@dataclass(frozen=True)
class MbcResult:
    """The azimuth-averaged MBC3 model and what is left of the periodicity.

    sys : the averaged StateSpace; azimuths : (n,) (rad) sampled; variation : the largest
    relative deviation of A, B, C, D from their averages over the samples,
    max |M(psi) - mean M| / max |mean M| per matrix (a dict); rotor_speed (rad/s).
    """

    sys: control.StateSpace
    azimuths: np.ndarray
    variation: dict[str, float]
    rotor_speed: float


def mbc_averaged(op: OperatingPoint, n_azimuth: int = 12, **linearize_options: object) -> MbcResult:
    """Linearise at ``n_azimuth`` rotor azimuths over one third of a revolution, transform each
    by MBC3 and average. With an isotropic rotor in uniform inflow the variation is rounding."""
    omega = op.value(op.model.signals["rotor_speed"])
    az = 2 * np.pi / op.model.n_blades * np.arange(n_azimuth) / n_azimuth
    systems = [mbc3(linearize(at_azimuth(op, a), **linearize_options), float(a), omega) for a in az]  # type: ignore[arg-type]
    mats = {k: np.array([getattr(s, k) for s in systems]) for k in "ABCD"}
    mean = {k: v.mean(axis=0) for k, v in mats.items()}
    variation = {k: float(np.max(np.abs(mats[k] - mean[k])) / max(np.max(np.abs(mean[k])), 1e-300))
                 if mats[k].size else 0.0 for k in "ABCD"}
    s0 = systems[0]
    avg = control.ss(mean["A"], mean["B"], mean["C"], mean["D"], states=list(s0.state_labels),
                     inputs=list(s0.input_labels), outputs=list(s0.output_labels), name=f"{s0.name}, azimuth-averaged")
    return MbcResult(sys=avg, azimuths=az, variation=variation, rotor_speed=omega)


def check_rotating_frame(op: OperatingPoint, azimuth: float = 0.3) -> dict[str, float]:
    """Check that every state flagged rotating is in the rotating frame.

    Two tests, both 0 to rounding for a correct flag on an isotropic rotor in uniform inflow:

    - ``trim_spread``: the trim value of each flagged quantity is the same on every blade
      (largest difference relative to the largest value of that quantity);
    - ``permutation``: turning the rotor by one blade pitch relabels the blades,
      A(psi + 2 pi / B)[i_b, j_c] = A(psi)[i_(b+1), j_(c+1)] (fixed states keep their index),
      as the largest deviation relative to max |A|.

    A state expressed in a frozen or fixed frame but flagged rotating breaks both.
    """
    model = op.model
    B = model.n_blades
    sys0 = linearize(at_azimuth(op, azimuth), outputs=[])
    sys1 = linearize(at_azimuth(op, azimuth + 2 * np.pi / B), outputs=[])
    names = list(sys0.state_labels)
    sigma = np.arange(len(names))
    spread = 0.0
    dae = model.dae
    for _, pos in rotating_triplets(names, B):
        for b in range(B):
            sigma[pos[b]] = pos[(b + 1) % B]
        vals = np.array([op.x[dae.index("x", names[i])] for i in pos])
        spread = max(spread, float(np.ptp(vals) / max(np.max(np.abs(vals)), 1e-12)) if np.any(vals) else 0.0)
    A0, A1 = sys0.A, sys1.A
    perm = float(np.max(np.abs(A1 - A0[np.ix_(sigma, sigma)])) / np.max(np.abs(A0)))
    return {"trim_spread": spread, "permutation": perm}
