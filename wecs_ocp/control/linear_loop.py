"""The sampled ROSCO-like law closed around a linear turbine: the discrete closed-loop matrix and its poles.

The plant is a continuous linear model dx' = A x + B u, y = C x + D u about a steady state the law
holds (:func:`~wecs_ocp.linear.trim.controlled_trim`), with the inputs (generator torque command,
collective pitch reference) and the outputs the law reads (generator speed, pitch, electrical power,
generator torque; the hub wind is held at its trim value). Over a sample of length T the commands are
held (zero-order hold), so x_{k+1} = Ad x_k + Bd u_k with Ad = exp(A T), Bd = int_0^T exp(A s) ds B.

The law is :func:`~.rosco.rosco_step` itself, linearised about its state at rest at the trim by
central differences (its filters, PI and the torque law are affine inside their limits, so the
differences are exact to rounding): with the law's state s (its floats, in field order) and the
measurements y_k = C x_k + D u_{k-1} (u_{k-1} the commands the state holds),

    s_{k+1} = S s_k + Y y_k,   u_k = G s_{k+1},

which gives the closed loop [x; s]_{k+1} = Phi [x; s]_k (less the memories the law's modes leave
untouched and unread, each an eigenvalue z = 1 that moves nothing). Its eigenvalues z give the poles
s = ln(z) / T of the sampled loop (the stability of small motions about the trim: |z| < 1).
"""
from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np
from scipy.linalg import expm

from ..errors import ParameterError
from .rosco import RoscoMeasurement, RoscoParams, RoscoState, rosco_initial_state, rosco_step

#: relative step of the central differences of the law (the law is affine near the trim)
STEP = 1e-6


@dataclass(frozen=True)
class SampledLoop:
    """The closed loop: ``matrix`` Phi (plant states, then the law's), ``sample_time`` T (s),
    ``n_plant`` the plant's states."""

    matrix: np.ndarray
    sample_time: float
    n_plant: int

    @property
    def eigenvalues(self) -> np.ndarray:
        """z of Phi, by decreasing modulus."""
        z = np.linalg.eigvals(self.matrix)
        return z[np.argsort(-np.abs(z))]

    @property
    def spectral_radius(self) -> float:
        """max |z| (< 1: the sampled loop is stable)."""
        return float(np.max(np.abs(self.eigenvalues)))

    def poles(self, below: float = np.inf) -> np.ndarray:
        """s = ln(z) / T (1/s) of the non-zero eigenvalues with |s| < ``below``, least damped first."""
        z = self.eigenvalues
        s = np.log(z[np.abs(z) > 1e-12].astype(complex)) / self.sample_time
        s = s[np.abs(s) < below]
        return s[np.argsort(-s.real)]


def _floats(s: RoscoState) -> np.ndarray:
    out: list[float] = []
    for f in fields(s):
        v = getattr(s, f.name)
        if f.name != "vs_state":
            out.extend(v if isinstance(v, tuple) else (v,))
    return np.array(out, dtype=float)


def _state(template: RoscoState, v: np.ndarray) -> RoscoState:
    values: dict[str, object] = {}
    i = 0
    for f in fields(template):
        old = getattr(template, f.name)
        if f.name == "vs_state":
            continue
        if isinstance(old, tuple):
            values[f.name] = tuple(float(a) for a in v[i:i + len(old)])
            i += len(old)
        else:
            values[f.name] = float(v[i])
            i += 1
    return replace(template, **values)  # type: ignore[arg-type]


def zero_order_hold(A: np.ndarray, B: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Ad = exp(A T), Bd = int_0^T exp(A s) ds B (the exponential of the augmented matrix)."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A * T, B * T
    E = expm(M)
    return E[:n, :n], E[:n, n:]


def sampled_loop(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, params: RoscoParams,
                 trim: RoscoMeasurement, sample_time: float) -> SampledLoop:
    """The law ``params`` sampled at ``sample_time`` (s) around the plant (A, B, C, D) (module docstring).

    Parameters
    ----------
    A, B, C, D : arrays
        The plant about the trim; B's columns: the generator torque command (N m) and the collective
        pitch reference (rad); C's rows: generator speed (rad/s), pitch (rad), electrical power (W),
        generator torque (N m).
    trim : RoscoMeasurement
        The measurements at the trim (the law's state is at rest there).

    Raises
    ------
    ParameterError
        Matrices of the wrong shape, or a non-positive sample time.
    """
    A, B, C, D = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (A, B, C, D))
    n = A.shape[0]
    if A.shape != (n, n) or B.shape != (n, 2) or C.shape != (4, n) or D.shape != (4, 2):
        raise ParameterError(f"sampled_loop: expected A (n, n), B (n, 2), C (4, n), D (4, 2) (torque and pitch in; speed, "
                             f"pitch, power, torque out), got {A.shape}, {B.shape}, {C.shape}, {D.shape}")
    if not (np.isfinite(sample_time) and sample_time > 0):
        raise ParameterError(f"sampled_loop: sample_time must be positive, got {sample_time!r}")
    T = float(sample_time)
    s0 = rosco_initial_state(params, trim)
    v0 = _floats(s0)
    y0 = np.array([trim.generator_speed, trim.pitch, trim.electrical_power, trim.generator_torque])

    def law(v: np.ndarray, y: np.ndarray) -> np.ndarray:
        m = RoscoMeasurement(y[0], y[1], trim.wind_speed, y[2], y[3])
        return _floats(rosco_step(params, _state(s0, v), m, T))

    def jac(f, x0: np.ndarray, scale: np.ndarray) -> np.ndarray:  # noqa: ANN001
        cols = []
        for j in range(len(x0)):
            h = STEP * scale[j]
            e = np.zeros_like(x0)
            e[j] = h
            cols.append((f(x0 + e) - f(x0 - e)) / (2 * h))
        return np.column_stack(cols)

    S = jac(lambda v: law(v, y0), v0, np.maximum(np.abs(v0), 1.0))
    Y = jac(lambda y: law(v0, y), y0, np.maximum(np.abs(y0), 1.0))
    names = [f.name for f in fields(s0) if f.name != "vs_state"]
    sizes = [len(getattr(s0, k)) if isinstance(getattr(s0, k), tuple) else 1 for k in names]
    at = dict(zip(names, np.cumsum([0, *sizes[:-1]]), strict=True))
    G = np.zeros((2, len(v0)))
    G[0, at["torque"]], G[1, at["pitch"]] = 1.0, 1.0
    Ad, Bd = zero_order_hold(A, B, T)
    # s_{k+1} = S s_k + Y (C x_k + D G s_k); x_{k+1} = Ad x_k + Bd G s_{k+1}
    Ss, Sx = S + Y @ D @ G, Y @ C
    top = np.hstack([Ad + Bd @ G @ Sx, Bd @ G @ Ss])
    bottom = np.hstack([Sx, Ss])
    phi = np.vstack([top, bottom])
    # the law's memories this mode neither updates nor reads (the k omega^2 PIs under TSR tracking, ...):
    # each holds its value (z = 1) and acts on nothing; they are left out
    k = np.arange(n, phi.shape[0])
    unit = np.eye(phi.shape[0])[k]
    tol = 1e-8
    inert = np.all(np.abs(phi[k] - unit) < tol, axis=1) & np.all(np.abs(phi[:, k] - unit.T) < tol, axis=0)
    keep = np.concatenate([np.arange(n), k[~inert]])
    return SampledLoop(matrix=phi[np.ix_(keep, keep)], sample_time=T, n_plant=n)
