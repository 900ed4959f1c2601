"""Benchmark: the CasADi section BEM against the same work done the CCBlade way (brentq + numpy).

Not a test; run on demand: ``python benchmarks/bench_bem.py``. Prints timings and ratios of
(a) one Cp-lambda curve of 100 points, (b) the Jacobian of the 9 section loads (3 sections x
axial, tangential, moment) with respect to (V, Omega, pitch). The peer solves Ning's residual per
section with scipy's brentq on CCBlade's brackets, evaluates the same polar spline with numpy and
differentiates by central finite differences (CCBlade's own analytic derivatives are Fortran).
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from wecs_ocp.model.aero.bem import BemOptions, default_polar, section_bem
from wecs_ocp.model.aero.rotor import rotor_performance
from wecs_ocp.parameters import load_turbine

T = load_turbine()
B = T.blade
NB = T.turbine.n_blades
RHO = T.environment.air_density
POLAR = default_polar()
R = B.tip_radius
SIGMA = NB * B.chord / (2 * math.pi * B.section_radius)


def peer_section(vx: float, vy: float, theta: float, i: int) -> tuple[float, float, float]:
    """Ning's method as CCBlade codes it (tip loss, Buhl), numpy + brentq; section loads (N, N, N m)."""
    r, c, sig = B.section_radius[i], B.chord[i], SIGMA[i]

    def induction(phi: float) -> tuple[float, float, float, float, float]:
        s, co = math.sin(phi), math.cos(phi)
        cl, cd, cm = (float(v) for v in POLAR.evaluate(phi - theta))
        cn, ct = cl * co + cd * s, cl * s - cd * co
        F = 2 / math.pi * math.acos(math.exp(-NB / 2 * (R - r) / (r * abs(s))))
        k, kp = sig * cn / (4 * F * s * s), sig * ct / (4 * F * s * co)
        if phi > 0:
            if k <= 2 / 3:
                a = k / (1 + k)
            else:
                g1, g2, g3 = 2 * F * k - (10 / 9 - F), 2 * F * k - F * (4 / 3 - F), 2 * F * k - (25 / 9 - 2 * F)
                a = 1 - 1 / (2 * math.sqrt(g2)) if abs(g3) < 1e-6 else (g1 - math.sqrt(g2)) / g3
            f = s / (1 - a) - co / (vy / vx) * (1 - kp)
        else:
            a = k / (k - 1) if k > 1 else 0.0
            f = s * (1 - k) - co / (vy / vx) * (1 - kp)
        return f, a, cn, ct, cm

    res = lambda phi: induction(phi)[0]  # noqa: E731
    lo, hi = 1e-6, math.pi / 2
    if res(lo) * res(hi) > 0:
        lo, hi = (-math.pi / 4, -1e-6) if res(-math.pi / 4) < 0 < res(-1e-6) else (math.pi / 2, math.pi - 1e-6)
    phi = brentq(res, lo, hi, xtol=1e-13)
    _, a, cn, ct, cm = induction(phi)
    q = 0.5 * RHO * (vx * (1 - a) / math.sin(phi)) ** 2 * c * B.length[i]
    return q * cn, q * ct, q * (cm * c + B.y_G[i] * cn - (B.z_G[i] - B.z_a[i]) * ct)


def peer_loads(x: np.ndarray) -> np.ndarray:
    v, omega, pitch = x
    out = [peer_section(v, omega * B.section_radius[i], pitch + B.twist[i], i) for i in range(3)]
    return np.array(out).T.ravel()  # [f_axial x3, f_tangential x3, m_pitch x3]


def peer_cp_curve(tsr: np.ndarray, wind: float) -> np.ndarray:
    cp = np.empty_like(tsr)
    for j, lam in enumerate(tsr):
        omega = lam * wind / R
        loads = peer_loads(np.array([wind, omega, 0.0]))
        cp[j] = NB * float(np.dot(loads[3:6], B.section_radius)) * omega / (0.5 * RHO * math.pi * R**2 * wind**3)
    return cp


def best_of(fn: Callable[[], object], repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    tsr = np.linspace(2.0, 14.0, 100)
    wind = 8.0
    ours = rotor_performance(T, tsr, 0.0, wind).cp  # builds and caches the mapped Function
    peer = peer_cp_curve(tsr, wind)
    t_ours = best_of(lambda: rotor_performance(T, tsr, 0.0, wind))
    t_peer = best_of(lambda: peer_cp_curve(tsr, wind), repeat=3)
    print("(a) Cp-lambda curve, 100 points x 3 sections "
          f"(max |dCp| between the two = {np.max(np.abs(ours - peer)):.1e})")
    print(f"    CasADi rootfinder (mapped): {t_ours * 1e3:8.2f} ms")
    print(f"    brentq + numpy peer:        {t_peer * 1e3:8.2f} ms   ratio peer / CasADi = {t_peer / t_ours:.1f}")

    f = section_bem(B, NB, options=BemOptions())
    x = ca.MX.sym("x", 3)  # V, Omega, pitch
    o = f(x[0] * ca.DM.ones(3), x[1] * ca.DM(B.section_radius), x[2] * ca.DM.ones(3), RHO)
    y = ca.vertcat(o[0], o[1], o[2])
    jac = ca.Function("loads_jacobian", [x], [ca.jacobian(y, x)])
    x0 = np.array([wind, 7.0 * wind / R, math.radians(1.0)])
    j_ours = np.array(jac(x0))

    def peer_jac() -> np.ndarray:
        out = np.empty((9, 3))
        for k in range(3):
            h = 1e-6 * max(1.0, abs(x0[k]))
            e = np.zeros(3)
            e[k] = h
            out[:, k] = (peer_loads(x0 + e) - peer_loads(x0 - e)) / (2 * h)
        return out

    j_peer = peer_jac()
    rel = np.max(np.abs(j_ours - j_peer) / np.maximum(np.abs(j_ours), 1e-6 * np.max(np.abs(j_ours))))
    t_ours = best_of(lambda: jac(x0), repeat=20)
    t_peer = best_of(peer_jac, repeat=5)
    print(f"(b) Jacobian of 9 section loads w.r.t. (V, Omega, pitch) (max relative difference {rel:.1e})")
    print(f"    CasADi (implicit function theorem):  {t_ours * 1e3:8.3f} ms")
    print(f"    brentq + numpy, central differences: {t_peer * 1e3:8.3f} ms   "
          f"ratio peer / CasADi = {t_peer / t_ours:.1f}")


if __name__ == "__main__":
    main()
