"""Modal analysis of a linear turbine model: frequencies, damping, participation, named modes,
and mode tracking between operating points.

Eigenvalues lambda of A give the natural frequency |lambda| / 2 pi, the damped frequency
Im(lambda) / 2 pi and the damping ratio -Re(lambda) / |lambda|. One mode per complex pair
(Im > 0) and per real eigenvalue ("overdamped", named with "(real)").

Participation (unit-free): the state participation factors p_ki = |phi_ki psi_ik| (right
eigenvector phi, left eigenvector psi; they sum to 1 over the states of a mode), summed over
groups of degrees of freedom: tower fore-aft and side-side, blade flap, edge and torsion in
collective and cyclic form, drivetrain torsion (hub speed, shafts, gear meshes), generator
electrical (fluxes, grid load), pitch servo. A cyclic participation is backward or forward
whirl by the phase of the cosine and sine components: with x(t) = Re(v e^{i w t}) the mode is
a forward whirl (the deflection pattern travels with the rotor) when Im(v_c conj(v_s)) > 0 and
a backward whirl when < 0.

Names: the dominant group with its whirl, and an ordinal by frequency within that family
("1st tower fore-aft", "1st flap BW", "2nd edge FW", "1st drivetrain torsion", "1st generator
electrical"). Without MBC (blade-numbered states) a blade family is only "flap", "edge", ...

Tracking (:func:`track_modes`): between consecutive points of a sweep (from the last point
backwards) the modes are paired by the modal assurance criterion (MAC) of unit-free shape
vectors (the square root of the participation factors with the phase of the eigenvector) and an
optimal assignment (Hungarian algorithm, scipy's ``linear_sum_assignment``) on the cost
1 - MAC + 0.3 |log(f_a / f_b)|; each track is then named by the family most of
its points name (majority vote), with ordinals by the track's median frequency. This is robust
where two modes of one family cross, and at a parked rotor, where backward and forward whirl
are degenerate and the per-point classification is arbitrary.
"""
from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, field

import control
import numpy as np
import scipy.linalg
from scipy.optimize import linear_sum_assignment

from ..model.modes import ordinal

_BLADE = re.compile(r"^blade(_coll|_cos|_sin|\d+)\.(flap|edge|tors)\.")
_PITCH = re.compile(r"^pitch(_coll|_cos|_sin|\d*)(?:_control)?\.")
FAMILIES = {"flap": "flap", "edge": "edge", "tors": "torsion"}
#: Real eigenvalues with |Im| below this (rad/s) are real modes.
OSCILLATORY_TOL = 1e-8


def dof_group(name: str) -> tuple[str, str]:
    """(group, frame) of a state: group e.g. "flap", "tower fore-aft", "drivetrain torsion";
    frame "collective", "cos", "sin", "blade" (not transformed) or "" (fixed frame)."""
    m = _BLADE.match(name)
    if m:
        frame = {"_coll": "collective", "_cos": "cos", "_sin": "sin"}.get(m.group(1), "blade")
        return FAMILIES[m.group(2)], frame
    m = _PITCH.match(name)
    if m:
        frame = {"_coll": "collective", "_cos": "cos", "_sin": "sin"}.get(m.group(1), "blade" if m.group(1) else "")
        return "pitch servo", frame
    if name.startswith("tower.fa") or name.startswith("tower.x_top") or name.startswith("tower.v_top"):
        return "tower fore-aft", ""
    if name.startswith("tower.ss"):
        return "tower side-side", ""
    if name.startswith(("hub.", "rotor.", "drivetrain.")):
        return "drivetrain torsion", ""
    if name.startswith(("generator.", "grid.")):
        return "generator electrical", ""
    return "other", ""


@dataclass(frozen=True)
class Mode:
    """One mode: name, natural frequency (Hz), damped frequency (Hz), damping ratio (-),
    eigenvalue (1/s), family (e.g. "flap BW"), whirl (-1 BW .. +1 FW, 0 if not cyclic),
    participation (family -> fraction, summing to 1)."""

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

    modes : tuple of Mode; shapes : (n_states, n_modes) complex right eigenvectors;
    mac_vectors : (n_states, n_modes) unit-free shape vectors for MAC; state_names;
    rotor_speed_rpm (rpm) and wind_m_s (m/s) of the operating point (NaN if unknown).
    """

    modes: tuple[Mode, ...]
    shapes: np.ndarray
    mac_vectors: np.ndarray
    state_names: tuple[str, ...]
    rotor_speed_rpm: float = float("nan")
    wind_m_s: float = float("nan")
    meta: dict[str, object] = field(default_factory=dict)

    @property
    def names(self) -> list[str]:
        return [m.name for m in self.modes]

    def mode(self, name: str) -> Mode:
        """The mode of that name (KeyError with the known names otherwise)."""
        for m in self.modes:
            if m.name == name:
                return m
        raise KeyError(f"no mode '{name}'; modes: {', '.join(self.names[:20])}")

    def oscillatory(self, max_frequency_hz: float = np.inf) -> list[Mode]:
        return [m for m in self.modes if m.oscillatory and m.frequency_hz <= max_frequency_hz]

    def to_dict(self, oscillatory_only: bool = True) -> dict[str, object]:
        modes = self.oscillatory() if oscillatory_only else list(self.modes)
        return {"rotor_speed_rpm": self.rotor_speed_rpm, "wind_m_s": self.wind_m_s,
                "modes": [m.to_dict() for m in modes]}


def _family(group: str, frame: str, whirl: float) -> str:
    if frame in ("collective",):
        return f"{group} collective"
    if frame == "cyclic":
        return f"{group} {'FW' if whirl > 0 else 'BW'}"
    return group


def modal_analysis(sys: control.StateSpace | np.ndarray, state_names: list[str] | None = None, *,
                   rotor_speed_rpm: float = float("nan"), wind_m_s: float = float("nan")) -> ModalAnalysis:
    """Eigen-analysis of a (preferably MBC3-transformed) linear model with named modes.

    Parameters
    ----------
    sys : control.StateSpace or (n, n) array
        The model (its state labels name the groups), or A with ``state_names``.
    rotor_speed_rpm, wind_m_s : float
        Recorded with the result (Campbell diagrams).
    """
    if isinstance(sys, control.StateSpace):
        A, names = np.asarray(sys.A), list(sys.state_labels)
    else:
        A, names = np.asarray(sys), list(state_names or [])
    lam_all, VL, V_all = scipy.linalg.eig(A, left=True, right=True)   # one LAPACK call for both
    keep = np.where(lam_all.imag >= -OSCILLATORY_TOL)[0]
    lam, V = lam_all[keep], V_all[:, keep]
    W = (VL[:, keep].conj() / np.sum(VL[:, keep].conj() * V, axis=0)).T   # rows psi_i with psi_i phi_i = 1
    P = np.abs(V * W.T)
    P = P / np.maximum(P.sum(axis=0, keepdims=True), 1e-300)
    groups = [dof_group(n) for n in names]
    group_names = sorted({g for g, _ in groups})
    pairs = _cyclic_pairs(names)
    frames = np.array([f for _, f in groups])
    gidx = {g: np.array([i for i, (gg, _) in enumerate(groups) if gg == g]) for g in group_names}
    coll_mask = frames == "collective"
    cyc_mask = (frames == "cos") | (frames == "sin")
    whirl_all = {}
    for g, (c, s_) in pairs.items():
        num = 2 * np.imag(np.sum(V[c] * np.conj(V[s_]), axis=0))
        den = np.sum(np.abs(V[c]) ** 2 + np.abs(V[s_]) ** 2, axis=0)
        whirl_all[g] = np.where(den > 0, num / np.maximum(den, 1e-300), 0.0)
    sums = {}
    for g, idx in gidx.items():
        sums[g] = (P[idx[~coll_mask[idx] & ~cyc_mask[idx]]].sum(axis=0), P[idx[coll_mask[idx]]].sum(axis=0),
                   P[idx[cyc_mask[idx]]].sum(axis=0))
    modes_raw = []
    for j in range(len(lam)):
        part: dict[str, float] = {}
        for g in group_names:
            rest, coll, cyc = (float(a[j]) for a in sums[g])
            w = float(whirl_all[g][j]) if g in whirl_all else 0.0
            for label, val in ((g, rest), (f"{g} collective", coll), (_family(g, "cyclic", w), cyc)):
                if val > 0:
                    part[label] = part.get(label, 0.0) + val
        dominant = max(part, key=lambda k: part[k])
        whirl = next((float(whirl_all[g][j]) for g in whirl_all if dominant in (f"{g} BW", f"{g} FW")), 0.0)
        modes_raw.append((lam[j], dominant, whirl, part))
    wn = np.abs(lam)
    order = np.argsort(wn, kind="stable")
    counters: Counter[str] = Counter()
    modes = []
    for j in order:
        ev, family, whirl, part = modes_raw[j]
        real = abs(ev.imag) <= OSCILLATORY_TOL
        key = family + (" (real)" if real else "")
        counters[key] += 1
        name = f"{ordinal(counters[key])} {family}" + (" (real)" if real else "")
        zeta = float(-ev.real / abs(ev)) if abs(ev) > 0 else 0.0
        modes.append(Mode(name=name, frequency_hz=float(abs(ev) / (2 * np.pi)),
                          damped_frequency_hz=0.0 if real else float(ev.imag / (2 * np.pi)), damping_ratio=zeta,
                          eigenvalue=complex(ev), family=family, whirl=whirl, participation=part))
    shapes = V[:, order]
    mac = np.sqrt(P[:, order]) * np.exp(1j * np.angle(shapes))
    return ModalAnalysis(modes=tuple(modes), shapes=shapes, mac_vectors=mac, state_names=tuple(names),
                         rotor_speed_rpm=rotor_speed_rpm, wind_m_s=wind_m_s)


def _cyclic_pairs(names: list[str]) -> dict[str, tuple[list[int], list[int]]]:
    """Per group, the positions of matching cosine and sine states."""
    index = {n: i for i, n in enumerate(names)}
    out: dict[str, tuple[list[int], list[int]]] = {}
    for i, n in enumerate(names):
        g, frame = dof_group(n)
        if frame == "cos":
            partner = n.replace("_cos", "_sin", 1)
            if partner in index:
                c, s = out.setdefault(g, ([], []))
                c.append(i)
                s.append(index[partner])
    return out


def mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Modal assurance criterion between the columns of ``a`` and ``b``: |a_i^H b_j|^2 / (|a_i|^2 |b_j|^2)."""
    num = np.abs(a.conj().T @ b) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=0), np.sum(np.abs(b) ** 2, axis=0))
    return num / np.maximum(den, 1e-300)


@dataclass(frozen=True)
class Track:
    """One mode followed through a sweep: name, and per sweep point the mode index (or -1)."""

    name: str
    family: str
    members: tuple[int, ...]


def track_modes(analyses: list[ModalAnalysis], *, max_frequency_hz: float = np.inf, min_mac: float = 0.2,
                frequency_weight: float = 0.3) -> tuple[list[ModalAnalysis], list[Track]]:
    """Follow the oscillatory modes through a sweep by MAC and assignment, and name each track.

    Parameters
    ----------
    analyses : list of ModalAnalysis
        Of the same model (same state names) at consecutive sweep points.
    max_frequency_hz : float (Hz)
        Only modes up to this natural frequency are tracked.
    min_mac : float
        A pairing below this MAC starts a new track instead.
    frequency_weight : float
        Weight of |log(f_a / f_b)| added to 1 - MAC in the assignment cost.

    Returns
    -------
    analyses : list of ModalAnalysis
        The same, with the tracked modes renamed by their track (the others dropped).
    tracks : list of Track
    """
    n_pts = len(analyses)
    sel = [[k for k, m in enumerate(a.modes) if m.oscillatory and m.frequency_hz <= max_frequency_hz] for a in analyses]
    # tracked from the last point backwards: sweeps end where the modes are best separated (the
    # highest rotor speed), and begin where they may be degenerate (parked: BW = FW = collective)
    start = n_pts - 1
    tracks: list[list[int]] = [[-1] * (n_pts - 1) + [k] for k in sel[start]] if analyses else []
    for p in range(n_pts - 2, -1, -1):
        prev_modes = [(t, tr[p + 1]) for t, tr in enumerate(tracks) if tr[p + 1] >= 0]
        cur = sel[p]
        if prev_modes and cur:
            a_prev = analyses[p + 1].mac_vectors[:, [k for _, k in prev_modes]]
            a_cur = analyses[p].mac_vectors[:, cur]
            M = mac(a_prev, a_cur)
            f_prev = np.array([analyses[p + 1].modes[k].frequency_hz for _, k in prev_modes])
            f_cur = np.array([analyses[p].modes[k].frequency_hz for k in cur])
            # the frequency term separates modes of (near) identical shape (BW/FW/collective at standstill)
            cost = 1.0 - M + frequency_weight * np.abs(np.log(f_prev[:, None] / f_cur[None, :]))
            rows, cols = linear_sum_assignment(cost)
            used = set()
            for r, c in zip(rows, cols, strict=True):
                if M[r, c] >= min_mac:
                    tracks[prev_modes[r][0]][p] = cur[c]
                    used.add(c)
            new = [cur[c] for c in range(len(cur)) if c not in used]
        else:
            new = list(cur)
        for k in new:
            tracks.append([-1] * p + [k] + [-1] * (n_pts - p - 1))
    # name each track by majority vote of its family, ordinals by median frequency
    fam, med = [], []
    for tr in tracks:
        votes = Counter(analyses[p].modes[k].family for p, k in enumerate(tr) if k >= 0)
        fam.append(votes.most_common(1)[0][0])
        med.append(float(np.median([analyses[p].modes[k].frequency_hz for p, k in enumerate(tr) if k >= 0])))
    names = [""] * len(tracks)
    for family in set(fam):
        idx = sorted((i for i in range(len(tracks)) if fam[i] == family), key=lambda i: med[i])
        for n, i in enumerate(idx, start=1):
            names[i] = f"{ordinal(n)} {family}"
    result = []
    for p, a in enumerate(analyses):
        members = sorted(((tr[p], t) for t, tr in enumerate(tracks) if tr[p] >= 0),
                         key=lambda kt: a.modes[kt[0]].frequency_hz)
        renamed = []
        for k, t in members:
            m = a.modes[k]
            renamed.append(Mode(names[t], m.frequency_hz, m.damped_frequency_hz, m.damping_ratio, m.eigenvalue,
                                fam[t], m.whirl, m.participation))
        cols = [k for k, _ in members]
        result.append(ModalAnalysis(tuple(renamed), a.shapes[:, cols], a.mac_vectors[:, cols], a.state_names,
                                    a.rotor_speed_rpm, a.wind_m_s, a.meta))
    out_tracks = [Track(names[t], fam[t], tuple(tr)) for t, tr in enumerate(tracks)]
    return result, out_tracks
