"""Modal analysis of a linear turbine model: frequencies, damping, participation, named modes,
and mode tracking between operating points.

Eigenvalues lambda of A give the natural frequency |lambda| / 2 pi, the damped frequency
Im(lambda) / 2 pi and the damping ratio -Re(lambda) / |lambda|. One mode per complex pair
(Im > 0) and per real eigenvalue ("overdamped", named with "(real)").

Repeated eigenvalues: modes whose eigenvalues are linked by chains of
|lambda_i - lambda_j| <= REPEATED_TOL max(|lambda_i|, |lambda_j|) (1e-5, relative: a split that
would take 1e5 periods to show as a beat) form a cluster. Any basis of a cluster's eigenspace is a
set of eigenvectors and LAPACK's is arbitrary: a parked rotor has the cosine and sine forms of a
blade mode at one frequency (split by at most 4.5e-6 in the turbine, whose closest distinct
modes are 1.1e-4 apart). Within a cluster the left vectors are made the
dual basis of the right ones (psi_i phi_j = delta_ij), which LAPACK's are not there.

Participation (unit-free): the state participation factors p_ki = |phi_ki psi_ik| (right
eigenvector phi, left eigenvector psi; they sum to 1 over the states of a mode), summed over
groups of degrees of freedom: tower fore-aft and side-side, blade flap, edge and torsion in
collective and cyclic form, drivetrain torsion (hub speed, shafts, gear meshes), generator
electrical (fluxes, grid load), pitch servo. The groups are the states' tags
(:class:`~wecs_ocp.model.component.Signal`): the mode family names the group
(:data:`GROUP_NAMES`), the multi-blade coordinate of MBC3 or the blade index its frame; the j-th
cosine state of a group pairs with its j-th sine state (the order MBC3 writes them).

Whirl: with x(t) = Re(v e^{i w t}) a cyclic deflection pattern travels forward in the fixed frame
when Im(v_c conj(v_s)) > 0 and backward when < 0. Families and ``Mode.whirl`` give the direction
relative to the rotor: a pattern travelling forward more slowly than the rotor (damped frequency
below 1P) travels backward relative to it. Such a mode is a backward whirl (BW) whose
rotating-frame frequency f_rot is below 1P: its eigenvalue has Im = 2 pi (f_rot - 1P) < 0, and the
one kept (Im >= 0) is the conjugate, at 1P - f_rot, with the conjugate eigenvector. A forward
whirl always lies above 1P (at f_rot + 1P), so the rule is exact for an MBC3 model; it needs
``rotor_speed_rpm`` (without it, NaN, the fixed-frame direction names the mode).

Names: the dominant group with its whirl, and an ordinal by frequency within that family
("1st tower fore-aft", "1st flap BW", "2nd edge FW", "1st drivetrain torsion", "1st generator
electrical"). Without MBC (blade-numbered states) a blade family is only "flap", "edge", ...
Parked, the cyclic modes are standing waves whose whirl is rounding: a family's are named BW, FW,
BW, ... by frequency, the order of the spinning rotor's modes they continue into.

Tracking (:func:`track_modes`) runs from the last point of a sweep backwards: sweeps end where
the modes are best separated (the highest rotor speed) and begin where they may be degenerate
(parked). For each link from point p + 1 (tracked) to point p:

1. Each cluster of repeated eigenvalues at p gets the basis that continues the tracks at p + 1:
   their shapes (or the conjugates, whichever projects more) are projected onto the cluster's
   eigenspace by its spectral projector V_c W_c (exact modal coordinates: a least-squares
   projection would keep part of a neighbouring, non-orthogonal mode), the m largest projections
   (m the cluster's size) are replaced by the closest orthonormal set in the eigenspace
   (orthogonal Procrustes: the polar factor, in the 2-norm of the MBC3 states, in which the
   collective, BW and FW forms of a blade mode are orthogonal), completed by the rest of the
   eigenspace. With B = V_c T, new vector j takes the place (and the eigenvalue) of eigenvector i
   by the largest modal weights |T_ij (T^-1)_ji| (assignment), so a mode keeps its position and
   eigenvalue; participation, family and whirl are recomputed. Parked, this picks the BW and FW
   combinations that the spinning rotor's modes continue.
2. Modes are paired by the modal assurance criterion (MAC) of unit-free shape vectors (the
   square root of the participation factors with the phase of the eigenvector), taken as
   max(MAC(a, b), MAC(a, conj b)), so that a BW mode continues through zero fixed-frame
   frequency, where the eigenvalue kept becomes the conjugate (the state vector carries the phase
   between displacement and velocity, i.e. the sign of the frequency, so the conjugate of one mode
   is unlike any other: MAC(BW, conj FW) is 2e-4 to 0.02 in the turbine), and an optimal
   assignment (Hungarian algorithm, scipy's ``linear_sum_assignment``) on the cost
   1 - MAC + 0.3 |log(f_a / f_b)| + FAMILY_WEIGHT [the mode's family is not the track's majority
   family so far]. A pairing needs MAC >= ``min_mac``, or the same family and frequencies within
   VEERING_RATIO; else the mode starts a new track. Tracks absent at p + 1 (a mode real or
   overdamped there, e.g. a BW mode at the zero crossing of its fixed-frame frequency) are paired
   from p + 2 as well.

Each track is then named by the family most of its points name (majority vote), with ordinals
by the track's median frequency.

The family term (2, above 1 - MAC <= 1 and the frequency term) makes a track change family only
where its own has no continuation: it follows the character of a mode through an avoided
crossing (veering), as a Campbell diagram is read. There the two coupled modes are the in-phase
and the antiphase combination of the two characters, whose shares exchange along each eigenvalue
branch, and the MAC alone follows the branch: the tower side-side track would go on as the edge
FW (veering near 30 rpm), the tower fore-aft as the 3rd, 2nd or 1st flap collective (near 8, 26
and 56 rpm). Over a coarse step the tower-dominated modes at either side of such a veering are
unlike (MAC 0.07 to 0.2), hence the exception to ``min_mac``. Where no mode has the track's
family (the mixed points of a veering) the MAC decides, and either mode lies within the
veering's gap.
"""
from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import control
import numpy as np
import scipy.linalg
from scipy.optimize import linear_sum_assignment
from scipy.sparse.csgraph import connected_components

from ..errors import ModelError
from ..model.component import Signal
from ..model.modes import ordinal
from .linearize import LinearModel

#: The participation group (and mode name) of each mode family of the states; untagged states are "other".
GROUP_NAMES = {"flap": "flap", "edge": "edge", "torsion": "torsion", "tower_fa": "tower fore-aft",
               "tower_ss": "tower side-side", "drivetrain": "drivetrain torsion", "generator": "generator electrical",
               "pitch": "pitch servo", "inflow": "dynamic inflow", "stall": "dynamic stall"}
_FRAMES = {"coll": "collective", "cos": "cos", "sin": "sin"}
#: Real eigenvalues with |Im| below this (rad/s) are real modes.
OSCILLATORY_TOL = 1e-8
#: Relative distance of repeated eigenvalues: a cluster is linked by |lambda_i - lambda_j| <= REPEATED_TOL
#: max(|lambda_i|, |lambda_j|). A split below it would take 1e5 periods to show as a beat. Parked, the cosine/sine
#: pairs of the turbine's blade modes are split by at most 4.5e-6, the closest distinct modes by 1.1e-4 (the 2nd
#: tower fore-aft and side-side); at 0.1 rpm the whirl splits the blade modes by 7e-5 and more.
REPEATED_TOL = 1e-5
#: Tracking cost of pairing a mode whose family differs from the track's majority family: above 1 - MAC (at most 1)
#: plus the frequency term across a veering, a track changes family only where its own has no continuation.
FAMILY_WEIGHT = 2.0
#: Parked (rotor speed 0), a cyclic mode with |whirl| below this is a standing wave: its direction
#: is rounding, and :func:`_parked_names` names it.
STANDING_WHIRL = 1e-6
#: A pairing below min_mac is allowed within one family up to this frequency ratio (an octave): across a veering,
#: whose gap reaches 32 % in the turbine's rotor-speed sweep, plus the slope of the line over a coarse step (the 1st
#: flap collective: 0.80 Hz at 50 rpm, 1.15 Hz at 60 rpm).
VEERING_RATIO = 2.0
_FORBIDDEN = 1e6   # assignment cost of a pairing not allowed


def dof_group(state: Signal) -> tuple[str, str]:
    """(group, frame) of a state from its tags: group e.g. "flap", "tower fore-aft", "drivetrain
    torsion" (:data:`GROUP_NAMES`); frame "collective", "cos", "sin" (MBC3), "blade" (blade k,
    not transformed) or "" (fixed frame)."""
    frame = _FRAMES[state.mbc] if state.mbc else ("blade" if state.blade else "")
    return GROUP_NAMES.get(state.family, "other"), frame


@dataclass(frozen=True)
class Mode:
    """One mode: name, natural frequency (Hz), damped frequency (Hz), damping ratio (-),
    eigenvalue (1/s, Im >= 0), family (e.g. "flap BW"), whirl relative to the rotor (-1 BW .. +1 FW,
    0 if not cyclic), participation (family -> fraction, summing to 1)."""

    name: str
    frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    eigenvalue: complex
    family: str
    whirl: float
    participation: dict[str, float]

    @property
    def oscillatory(self) -> bool:
        return self.damped_frequency_hz > 0.0

    def to_dict(self) -> dict[str, object]:
        return {"name": self.name, "frequency_hz": self.frequency_hz, "damping_ratio": self.damping_ratio,
                "damped_frequency_hz": self.damped_frequency_hz, "family": self.family,
                "participation": {k: v for k, v in self.participation.items() if v >= 0.01}}


@dataclass(frozen=True)
class ModalAnalysis:
    """The modes of one linear model, sorted by natural frequency.

    modes : tuple of Mode; shapes : (n_states, n_modes) complex right eigenvectors phi_i (unit 2-norm);
    mac_vectors : (n_states, n_modes) unit-free shape vectors for MAC; states : the tagged signals;
    rotor_speed_rpm (rpm) and wind_m_s (m/s) of the operating point (NaN if unknown);
    left_shapes : (n_states, n_modes) left eigenvectors psi_i as columns, psi_i phi_j = delta_ij
    (None if unknown: tracking then leaves the point's clusters of repeated eigenvalues as they are).
    """

    modes: tuple[Mode, ...]
    shapes: np.ndarray
    mac_vectors: np.ndarray
    states: tuple[Signal, ...]
    rotor_speed_rpm: float = float("nan")
    wind_m_s: float = float("nan")
    meta: dict[str, object] = field(default_factory=dict)
    left_shapes: np.ndarray | None = None

    @property
    def names(self) -> list[str]:
        return [m.name for m in self.modes]

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.states)

    def mode(self, name: str) -> Mode:
        """The mode of that name (KeyError with the known names otherwise)."""
        for m in self.modes:
            if m.name == name:
                return m
        raise KeyError(f"no mode '{name}'; modes: {', '.join(self.names[:20])}")

    def oscillatory(self, max_frequency_hz: float = np.inf) -> list[Mode]:
        return [m for m in self.modes if m.oscillatory and m.frequency_hz <= max_frequency_hz]

    def subset(self, cols: list[int]) -> ModalAnalysis:
        """The same analysis with the modes ``cols`` (positions in ``modes``) only."""
        return replace(self, modes=tuple(self.modes[k] for k in cols), shapes=self.shapes[:, cols],
                       mac_vectors=self.mac_vectors[:, cols],
                       left_shapes=None if self.left_shapes is None else self.left_shapes[:, cols])

    def to_dict(self, oscillatory_only: bool = True) -> dict[str, object]:
        modes = self.oscillatory() if oscillatory_only else list(self.modes)
        return {"rotor_speed_rpm": self.rotor_speed_rpm, "wind_m_s": self.wind_m_s,
                "modes": [m.to_dict() for m in modes]}


@dataclass(frozen=True)
class _Groups:
    """State positions of each group: fixed frame or blade-numbered (rest), collective, cyclic, and
    the matching cosine/sine pairs."""

    names: tuple[str, ...]
    rest: dict[str, np.ndarray]
    coll: dict[str, np.ndarray]
    cyc: dict[str, np.ndarray]
    pairs: dict[str, tuple[list[int], list[int]]]


def _groups(states: Sequence[Signal]) -> _Groups:
    groups = [dof_group(s) for s in states]
    frames = np.array([f for _, f in groups], dtype=str)
    names = tuple(sorted({g for g, _ in groups}))
    rest, coll, cyc = {}, {}, {}
    for g in names:
        idx = np.array([i for i, (gg, _) in enumerate(groups) if gg == g])
        f = frames[idx]
        coll[g], cyc[g] = idx[f == "collective"], idx[(f == "cos") | (f == "sin")]
        rest[g] = idx[(f != "collective") & (f != "cos") & (f != "sin")]
    return _Groups(names, rest, coll, cyc, _cyclic_pairs(groups))


def _cyclic_pairs(groups: list[tuple[str, str]]) -> dict[str, tuple[list[int], list[int]]]:
    """Per group, the positions of matching cosine and sine states (the j-th of each).

    Raises
    ------
    ModelError
        A group with more cosine than sine states or the reverse.
    """
    out: dict[str, tuple[list[int], list[int]]] = {}
    for g in sorted({g for g, _ in groups}):
        c = [i for i, (gg, f) in enumerate(groups) if gg == g and f == "cos"]
        s = [i for i, (gg, f) in enumerate(groups) if gg == g and f == "sin"]
        if len(c) != len(s):
            raise ModelError(f"modal analysis: group '{g}' has {len(c)} cosine and {len(s)} sine states; "
                             "MBC3 writes them in pairs")
        if c:
            out[g] = (c, s)
    return out


def _classify(lam: np.ndarray, V: np.ndarray, W: np.ndarray, groups: _Groups, omega: float
              ) -> tuple[list[tuple[str, float, dict[str, float]]], np.ndarray]:
    """(family, whirl relative to the rotor, participation) of each mode (lam, columns of V, rows of
    W with W V = I) at rotor speed omega (rad/s, NaN if unknown), and the MAC vectors."""
    P = np.abs(V * W.T)
    P = P / np.maximum(P.sum(axis=0, keepdims=True), 1e-300)
    # forward in the fixed frame but slower than the rotor: backward relative to it, the conjugate image
    # of a BW mode whose rotating-frame frequency is below 1P (a FW mode sits at f_rot + 1P > 1P)
    slow = (omega > 0) & (lam.imag < omega * (1.0 - 1e-6))
    whirl_all = {}
    for g, (c, s) in groups.pairs.items():
        num = 2 * np.imag(np.sum(V[c] * np.conj(V[s]), axis=0))
        den = np.sum(np.abs(V[c]) ** 2 + np.abs(V[s]) ** 2, axis=0)
        w = np.where(den > 0, num / np.maximum(den, 1e-300), 0.0)
        whirl_all[g] = np.where(slow & (w > 0), -w, w)
    sums = {g: (P[groups.rest[g]].sum(axis=0), P[groups.coll[g]].sum(axis=0), P[groups.cyc[g]].sum(axis=0))
            for g in groups.names}
    out = []
    for j in range(len(lam)):
        part: dict[str, float] = {}
        for g in groups.names:
            rest, coll, cyc = (float(a[j]) for a in sums[g])
            w = float(whirl_all[g][j]) if g in whirl_all else 0.0
            for label, val in ((g, rest), (f"{g} collective", coll), (f"{g} {'FW' if w > 0 else 'BW'}", cyc)):
                if val > 0:
                    part[label] = part.get(label, 0.0) + val
        dominant = max(part, key=lambda k: part[k])
        whirl = next((float(whirl_all[g][j]) for g in whirl_all if dominant in (f"{g} BW", f"{g} FW")), 0.0)
        out.append((dominant, whirl, part))
    if omega == 0:
        out = _parked_names(lam, out)
    return out, np.sqrt(P) * np.exp(1j * np.angle(V))


def _parked_names(lam: np.ndarray, info: list[tuple[str, float, dict[str, float]]]
                  ) -> list[tuple[str, float, dict[str, float]]]:
    """Parked, the cyclic modes of a family are standing waves (yaw- and tilt-like patterns; no
    whirl to better than rounding, :data:`STANDING_WHIRL`), and their BW or FW name would be the
    rounding's. They are named as the spinning rotor's modes they continue into: as the rotor
    speed goes to zero the BW branch, at f_rot - 1P in the fixed frame, is the lower of a pair, so
    by frequency the standing modes of a family are BW, FW, BW, FW, ..."""
    out = list(info)
    standing: dict[str, list[int]] = {}
    for j, (name, whirl, _) in enumerate(info):
        if name.endswith((" BW", " FW")) and abs(whirl) < STANDING_WHIRL:
            standing.setdefault(name[:-3], []).append(j)
    for family, modes in standing.items():
        for rank, j in enumerate(sorted(modes, key=lambda i: lam[i].imag)):
            name, whirl, part = info[j]
            label = f"{family} {'BW' if rank % 2 == 0 else 'FW'}"
            share = part.pop(name)
            out[j] = (label, whirl, {**part, label: share})
    return out


def _mode(name: str, ev: complex, family: str, whirl: float, part: dict[str, float]) -> Mode:
    real = abs(ev.imag) <= OSCILLATORY_TOL
    zeta = float(-ev.real / abs(ev)) if abs(ev) > 0 else 0.0
    return Mode(name=name, frequency_hz=float(abs(ev) / (2 * np.pi)),
                damped_frequency_hz=0.0 if real else float(ev.imag / (2 * np.pi)), damping_ratio=zeta,
                eigenvalue=complex(ev), family=family, whirl=whirl, participation=part)


def _clusters(lam: np.ndarray) -> list[np.ndarray]:
    """Positions of the clusters of repeated eigenvalues (chains within REPEATED_TOL, relative)."""
    if not len(lam):
        return []
    a = np.abs(lam)
    near = np.abs(lam[:, None] - lam[None, :]) <= REPEATED_TOL * np.maximum(a[:, None], a[None, :])
    n, labels = connected_components(near, directed=False)
    return [np.flatnonzero(labels == k) for k in range(n)]


def _duals(lam: np.ndarray, L: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Left eigenvectors (rows of L) made dual to the right ones (columns of V), cluster by cluster."""
    W = np.empty_like(L)
    for c in _clusters(lam):
        W[c] = np.linalg.pinv(L[c] @ V[:, c]) @ L[c]
    return W


def _state_signals(sys: control.StateSpace | np.ndarray, states: Sequence[Signal] | Sequence[str] | None
                   ) -> tuple[Signal, ...]:
    """The tagged states of ``sys``: its own (a LinearModel) or ``states``."""
    own = sys.state_signals if isinstance(sys, LinearModel) else None
    labels = list(sys.state_labels) if isinstance(sys, control.StateSpace) else None
    given = tuple(s for s in states or () if isinstance(s, Signal))
    if states is not None and len(given) == len(states):
        if labels is not None and [s.name for s in given] != labels:
            raise ModelError("modal analysis: the states given are not those of the model's labels")
        return given
    if own is not None and (states is None or list(states) == labels):
        return own
    raise ModelError("modal analysis: the modes are named by the states' tags; give a LinearModel (linearize(), "
                     "mbc3()) or the states' Signals (with their family and blade tags)"
                     + (f", not names ({', '.join(map(str, list(states)[:3]))}, ...)" if states else ""))


def modal_analysis(sys: control.StateSpace | np.ndarray, states: Sequence[Signal] | Sequence[str] | None = None, *,
                   rotor_speed_rpm: float = float("nan"), wind_m_s: float = float("nan")) -> ModalAnalysis:
    """Eigen-analysis of a (preferably MBC3-transformed) linear model with named modes.

    Parameters
    ----------
    sys : LinearModel, control.StateSpace or (n, n) array
        The model, or its A matrix.
    states : sequence of Signal, optional
        The tagged states (their families and blade or MBC3 tags name the groups); default the
        LinearModel's own (names equal to its labels are accepted for them).
    rotor_speed_rpm, wind_m_s : float
        Recorded with the result (Campbell diagrams); the rotor speed (rpm) also decides which
        cyclic modes whirl backward relative to the rotor (see the module docstring).

    Raises
    ------
    ModelError
        No tagged states (a plain StateSpace or array without ``states``).
    """
    signals = _state_signals(sys, states)
    A = np.asarray(sys.A) if isinstance(sys, control.StateSpace) else np.asarray(sys)
    lam_all, VL, V_all = scipy.linalg.eig(A, left=True, right=True)   # one LAPACK call for both
    keep = np.where(lam_all.imag >= -OSCILLATORY_TOL)[0]
    lam, V = lam_all[keep], V_all[:, keep]
    W = _duals(lam, VL[:, keep].conj().T, V)   # rows psi_i with psi_i phi_j = delta_ij
    info, mac_vectors = _classify(lam, V, W, _groups(signals), rotor_speed_rpm * np.pi / 30)
    order = np.argsort(np.abs(lam), kind="stable")
    counters: Counter[str] = Counter()
    modes = []
    for j in order:
        family, whirl, part = info[j]
        key = family + (" (real)" if abs(lam[j].imag) <= OSCILLATORY_TOL else "")
        counters[key] += 1
        modes.append(_mode(f"{ordinal(counters[key])} {key}", lam[j], family, whirl, part))
    return ModalAnalysis(modes=tuple(modes), shapes=V[:, order], mac_vectors=mac_vectors[:, order],
                         states=signals, rotor_speed_rpm=rotor_speed_rpm, wind_m_s=wind_m_s,
                         left_shapes=W.T[:, order])


def mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Modal assurance criterion between the columns of ``a`` and ``b``: |a_i^H b_j|^2 / (|a_i|^2 |b_j|^2)."""
    num = np.abs(a.conj().T @ b) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=0), np.sum(np.abs(b) ** 2, axis=0))
    return num / np.maximum(den, 1e-300)


def _mac_either(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """max(MAC(a, b), MAC(a, conj b)): a BW mode through zero fixed-frame frequency is kept as its conjugate."""
    return np.maximum(mac(a, b), mac(a, np.conj(b)))


@dataclass(frozen=True)
class Track:
    """One mode followed through a sweep: name, family, and per sweep point the mode's position in
    that point's analysis as given to :func:`track_modes` (or -1)."""

    name: str
    family: str
    members: tuple[int, ...]


def _align(V: np.ndarray, W: np.ndarray, prev: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The basis of a cluster's eigenspace that continues the previous point's shapes.

    V (n, m) and W (m, n) with W V = I: the cluster's right and left eigenvectors; prev (n, k): the
    previous point's shape vectors (unit 2-norm). Returns the right (orthonormal columns) and left
    vectors (rows) of the new basis, vector i in the place of the eigenvector i whose eigenvalue it
    is given.
    """
    m = V.shape[1]
    # spectral projections onto the eigenspace, of each shape or of its conjugate (whichever is larger)
    Y, Yc = V @ (W @ prev), V @ (W @ np.conj(prev))
    Y = np.where(np.linalg.norm(Yc, axis=0) > np.linalg.norm(Y, axis=0), Yc, Y)
    top = np.argsort(-np.linalg.norm(Y, axis=0), kind="stable")[:m]
    Q, _ = np.linalg.qr(V)
    U, _, Vh = np.linalg.svd(Q.conj().T @ Y[:, top])
    k = len(top)
    B = Q @ np.hstack([U[:, :k] @ Vh, U[:, k:]])   # polar factor (closest orthonormal set), completed
    T = W @ B                             # B = V T
    Ti = np.linalg.inv(T)
    rows, cols = linear_sum_assignment(-np.abs(T * Ti.T))   # eigenvalue i to vector j by its modal weight
    order = cols[np.argsort(rows)]
    return B[:, order], Ti[order] @ W


def track_modes(analyses: list[ModalAnalysis], *, max_frequency_hz: float = np.inf, min_mac: float = 0.2,
                frequency_weight: float = 0.3) -> tuple[list[ModalAnalysis], list[Track]]:
    """Follow the oscillatory modes through a sweep by MAC and assignment, and name each track
    (the module docstring describes the method).

    Parameters
    ----------
    analyses : list of ModalAnalysis
        Of the same model (same states) at consecutive sweep points.
    max_frequency_hz : float (Hz)
        Only modes up to this natural frequency are tracked.
    min_mac : float
        No pairing below this MAC (but within one family, up to VEERING_RATIO in frequency): the
        mode starts a new track instead.
    frequency_weight : float
        Weight of |log(f_a / f_b)| added to 1 - MAC in the assignment cost.

    Returns
    -------
    analyses : list of ModalAnalysis
        The same, with the tracked modes renamed by their track (the others dropped); at the
        clusters of repeated eigenvalues the modes' shapes, participation, family and whirl are
        those of the aligned basis.
    tracks : list of Track
    """
    n_pts = len(analyses)
    if not n_pts:
        return [], []
    groups = _groups(analyses[0].states)
    modes = [list(a.modes) for a in analyses]
    shapes = [np.array(a.shapes, dtype=complex) for a in analyses]
    macv = [np.array(a.mac_vectors, dtype=complex) for a in analyses]
    left = [None if a.left_shapes is None else np.array(a.left_shapes, dtype=complex) for a in analyses]
    sel = [[k for k, m in enumerate(a.modes) if m.oscillatory and m.frequency_hz <= max_frequency_hz] for a in analyses]
    tracks: list[list[int]] = [[-1] * (n_pts - 1) + [k] for k in sel[-1]]
    votes = [Counter([modes[-1][k].family]) for k in sel[-1]]   # the families of each track's points so far
    for p in range(n_pts - 2, -1, -1):
        # the tracks at p + 1, and those that skip it (a mode real or overdamped there) from p + 2
        prev = [(t, q, tr[q]) for t, tr in enumerate(tracks) for q in (p + 1, p + 2)
                if q < n_pts and tr[q] >= 0 and all(k < 0 for k in tr[p + 1:q])]
        cur = sel[p]
        used = set()
        if prev and cur:
            if left[p] is not None:
                target = np.column_stack([shapes[q][:, k] for _, q, k in prev])
                _align_clusters(cur, target / np.linalg.norm(target, axis=0), modes[p], shapes[p], macv[p], left[p],
                                groups, analyses[p].rotor_speed_rpm * np.pi / 30)
            M = _mac_either(np.column_stack([macv[q][:, k] for _, q, k in prev]), macv[p][:, cur])
            jump = np.abs(np.log(np.array([modes[q][k].frequency_hz for _, q, k in prev])[:, None]
                                 / np.array([modes[p][k].frequency_hz for k in cur])[None, :]))
            other = (np.array([votes[t].most_common(1)[0][0] for t, _, _ in prev])[:, None]
                     != np.array([modes[p][k].family for k in cur])[None, :])
            # the frequency term separates modes of (near) identical shape, the family term keeps a track on its
            # character through a veering, where the shapes at either side differ (MAC < min_mac at a coarse step)
            cost = 1.0 - M + frequency_weight * jump + FAMILY_WEIGHT * other
            allowed = (M >= min_mac) | (~other & (jump <= np.log(VEERING_RATIO)))
            rows, cols = linear_sum_assignment(np.where(allowed, cost, _FORBIDDEN))
            for r, c in zip(rows, cols, strict=True):
                if allowed[r, c]:
                    t = prev[r][0]
                    tracks[t][p] = cur[c]
                    votes[t][modes[p][cur[c]].family] += 1
                    used.add(c)
        for c, k in enumerate(cur):
            if c not in used:
                tracks.append([-1] * p + [k] + [-1] * (n_pts - p - 1))
                votes.append(Counter([modes[p][k].family]))
    # name each track by majority vote of its family, ordinals by median frequency
    fam = [v.most_common(1)[0][0] for v in votes]
    med = [float(np.median([modes[p][k].frequency_hz for p, k in enumerate(tr) if k >= 0])) for tr in tracks]
    names = [""] * len(tracks)
    for family in set(fam):
        idx = sorted((i for i in range(len(tracks)) if fam[i] == family), key=lambda i: med[i])
        for n, i in enumerate(idx, start=1):
            names[i] = f"{ordinal(n)} {family}"
    result = []
    for p, a in enumerate(analyses):
        members = sorted(((tr[p], t) for t, tr in enumerate(tracks) if tr[p] >= 0),
                         key=lambda kt: modes[p][kt[0]].frequency_hz)
        cols = [k for k, _ in members]
        renamed = tuple(replace(modes[p][k], name=names[t], family=fam[t]) for k, t in members)
        result.append(replace(a, modes=renamed, shapes=shapes[p][:, cols], mac_vectors=macv[p][:, cols],
                              left_shapes=None if left[p] is None else left[p][:, cols]))
    out_tracks = [Track(names[t], fam[t], tuple(tr)) for t, tr in enumerate(tracks)]
    return result, out_tracks


def _align_clusters(cur: list[int], target: np.ndarray, modes: list[Mode], shapes: np.ndarray, macv: np.ndarray,
                    left: np.ndarray, groups: _Groups, omega: float) -> None:
    """Replace, in place, the basis of each cluster of repeated eigenvalues among the modes ``cur`` of
    one point by the one that continues ``target`` (the previous point's shapes, unit 2-norm)."""
    lam = np.array([modes[k].eigenvalue for k in cur])
    for c in _clusters(lam):
        if len(c) < 2:
            continue
        ks = [cur[i] for i in c]
        B, Wn = _align(shapes[:, ks], left[:, ks].T, target)
        info, mv = _classify(lam[c], B, Wn, groups, omega)
        shapes[:, ks], left[:, ks], macv[:, ks] = B, Wn.T, mv
        for j, k in enumerate(ks):
            modes[k] = _mode(modes[k].name, lam[c][j], *info[j])
