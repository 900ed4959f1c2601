"""Model reduction of a linear turbine model, with the frequency-response error it costs.

- Balanced truncation (python-control ``balred`` with slycot; modes on the stability boundary
  or beyond are kept as they are, Hsu & Hou 1991). The model is scaled first so that every
  input-output channel counts alike: each output by the inverse of its largest gain over the
  frequency grid and each input likewise, then the reduced model is unscaled.
- Modal truncation that keeps named modes (:mod:`wecs_ocp.linear.modal`): the model in its
  real modal form (a 2 x 2 block per complex pair), the kept modes' blocks retained and the
  steady-state contribution of the others added to D (residualisation: the static gains match).

The error is reported over a frequency grid, per channel relative to that channel's peak gain,
max_w |G_ij(iw) - G_r,ij(iw)| / max_w |G_ij(iw)|, and as the grid H-infinity norm of the
scaled difference.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np

from ..errors import ParameterError
from .modal import ModalAnalysis, modal_analysis

#: Default frequency grid (rad/s): 0.01 Hz to 20 Hz.
DEFAULT_GRID = 2 * np.pi * np.logspace(-2, np.log10(20.0), 300)


@dataclass(frozen=True)
class Reduction:
    """A reduced model and its error: ``sys`` (order ``order``), ``method``, ``channel_error``
    (n_out, n_in) relative peak error per channel, ``max_error`` the largest, ``hinf_grid`` the
    grid H-infinity norm of the scaled error system, ``omega`` (rad/s) the grid, ``kept`` names."""

    sys: control.StateSpace
    order: int
    method: str
    channel_error: np.ndarray
    max_error: float
    hinf_grid: float
    omega: np.ndarray
    kept: tuple[str, ...] = ()


def frequency_response(sys: control.StateSpace, omega: np.ndarray) -> np.ndarray:
    """G(i w), shape (n_out, n_in, n_w), by a solve per frequency (well-conditioned for stiff A)."""
    A, B, C, D = (np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    out = np.empty((C.shape[0], B.shape[1], len(omega)), dtype=complex)
    for k, w in enumerate(omega):
        out[:, :, k] = C @ np.linalg.solve(1j * w * np.eye(n) - A, B) + D if n else D
    return out


def response_error(full: control.StateSpace, reduced: control.StateSpace, omega: np.ndarray = DEFAULT_GRID
                   ) -> tuple[np.ndarray, float, float]:
    """(channel_error, max_error, hinf_grid) of ``reduced`` against ``full`` (see the module docstring)."""
    G, Gr = frequency_response(full, omega), frequency_response(reduced, omega)
    peak = np.max(np.abs(G), axis=2)
    ch = np.max(np.abs(G - Gr), axis=2) / np.where(peak > 0, peak, 1.0)
    so, si = _scales(G)
    E = (G - Gr) * so[:, None, None] * si[None, :, None]
    hinf = max(float(np.linalg.svd(E[:, :, k], compute_uv=False)[0]) for k in range(len(omega)))
    return ch, float(ch.max()), hinf


def _scales(G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    peak = np.max(np.abs(G), axis=2)
    so = 1.0 / np.maximum(peak.max(axis=1), 1e-300)
    si = 1.0 / np.maximum((peak * so[:, None]).max(axis=0), 1e-300)
    return so, si


def balanced_truncation(sys: control.StateSpace, order: int, omega: np.ndarray = DEFAULT_GRID) -> Reduction:
    """Balanced truncation to ``order`` states (channel-scaled, see the module docstring).

    Raises
    ------
    ParameterError
        An order outside 1 .. n_states - 1.
    """
    if not 1 <= order < sys.nstates:
        raise ParameterError(f"reduction order must be in 1 .. {sys.nstates - 1}, got {order}")
    so, si = _scales(frequency_response(sys, omega))
    scaled = control.ss(sys.A, sys.B * si[None, :], sys.C * so[:, None], sys.D * so[:, None] * si[None, :])
    red = control.balred(scaled, order, method="truncate")
    r = control.ss(red.A, red.B / si[None, :], red.C / so[:, None], red.D / (so[:, None] * si[None, :]),
                   inputs=list(sys.input_labels), outputs=list(sys.output_labels), name=f"{sys.name} balred {order}")
    ch, mx, hinf = response_error(sys, r, omega)
    return Reduction(r, r.nstates, "balanced truncation", ch, mx, hinf, omega)


def modal_truncation(sys: control.StateSpace, keep: Sequence[str], analysis: ModalAnalysis | None = None,
                     omega: np.ndarray = DEFAULT_GRID) -> Reduction:
    """Keep the named modes (names of ``analysis``, default :func:`modal_analysis` of ``sys``),
    residualise the others (static correction of D).

    Raises
    ------
    ParameterError
        A name that is not a mode of the analysis.
    """
    ma = analysis or modal_analysis(sys)
    names = ma.names
    missing = [k for k in keep if k not in names]
    if missing:
        raise ParameterError(f"modal truncation: no mode(s) {', '.join(missing)}; modes: {', '.join(names[:24])}")
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    lam, V = np.linalg.eig(A)
    # real modal basis: for each complex pair the real and imaginary parts of the eigenvector
    chosen = {complex(ma.mode(k).eigenvalue) for k in keep}
    cols_keep, cols_rest, done = [], [], np.zeros(len(lam), bool)
    for i, ev in enumerate(lam):
        if done[i]:
            continue
        j = int(np.argmin(np.abs(lam - np.conj(ev)) + done * 1e300)) if abs(ev.imag) > 0 else i
        vecs = [V[:, i].real, V[:, i].imag] if abs(ev.imag) > 0 else [V[:, i].real]
        done[i] = done[j] = True
        target = cols_keep if min(abs(ev - c) for c in chosen) < 1e-9 * max(1.0, abs(ev)) else cols_rest
        target.extend(vecs)
    T = np.column_stack(cols_keep + cols_rest)
    Ti = np.linalg.inv(T)
    Am, Bm, Cm = Ti @ A @ T, Ti @ B, C @ T
    k = len(cols_keep)
    A11, A22 = Am[:k, :k], Am[k:, k:]
    Dr = D - Cm[:, k:] @ np.linalg.solve(A22, Bm[k:])
    r = control.ss(A11, Bm[:k], Cm[:, :k], Dr, inputs=list(sys.input_labels), outputs=list(sys.output_labels),
                   name=f"{sys.name} modal {k}")
    ch, mx, hinf = response_error(sys, r, omega)
    return Reduction(r, k, "modal truncation", ch, mx, hinf, omega, tuple(keep))
