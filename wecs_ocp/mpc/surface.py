"""Smooth rotor coefficient surfaces Cp, Ct, Cm over (tip-speed ratio, pitch) for the MPC model.

The surfaces come from the project's own section BEM (:func:`~wecs_ocp.model.aero.bem.section_bem`)
with the blades' **quasi-static elastic torsion**: at each (lambda, beta) the section twists phi
solve ``K_t phi = m_pitch(beta + phi)``, with K_t the torsion-rod stiffness of the blade
(root clamped at the servo; :func:`~wecs_ocp.model.structure.beam.rod_classical_matrices`) and
m_pitch the BEM's section pitching moments (eq. 39, positive towards feather). That is exactly
the steady state of the flexible blades of the ``dq``/``paper`` presets (uniform inflow, the
flapwise deflection does not change the steady inflow), and it matters: the paper's blades
(G J from Table A1) twist by 3-5 deg at rated wind, which roughly halves the rotor's pitch
sensitivity against the rigid blade of the ``control`` preset. ``elastic=False`` gives the
rigid-blade surface (phi = 0) for comparison.

The coefficients are per rotor (B blades), on the swept area A = pi R^2::

    Cp = Q Omega / (1/2 rho A V^3),  Ct = T / (1/2 rho A V^2),  Cm = M_root / (1/2 rho A R V^2)

with Q the aerodynamic torque, T the thrust and M_root the pitching moment that one blade puts
on its pitch bearing (towards feather; the servo's load). The elastic twist scales with the
dynamic pressure, so a surface over lambda alone is exact only at the rotor speed it was made
for (``omega_ref``, the fixed-speed rotor's); the rotor speed of this turbine moves by < 1 %.

Each coefficient is fitted by a tensor-product Chebyshev polynomial (least squares over the
grid), smooth and cheap inside an NLP (SX, exact Hessians), and its largest error against the
BEM on the grid is kept with it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..errors import AeroError, ParameterError
from ..model.aero.bem import BemOptions, section_bem
from ..model.aero.polar import Polar, load_polar
from ..model.drivetrain.generator import synchronous_speed
from ..model.structure.beam import rod_classical_matrices
from ..model.structure.blade import blade_structure
from ..parameters import Turbine

COEFFICIENTS = ("cp", "ct", "cm")


@dataclass(frozen=True, eq=False)
class AeroSurface:
    """Cp, Ct, Cm of the rotor on a (tip-speed ratio, pitch) grid and their polynomial surfaces.

    Attributes
    ----------
    tsr : (n_l,) array (-); pitch : (n_b,) array (rad)
        The grid (pitch is the servo's collective angle, before elastic twist).
    values : dict of (n_l, n_b) arrays
        ``cp``, ``ct``, ``cm`` from the BEM (NaN where it has no solution).
    coefficients : dict of arrays
        Chebyshev coefficients of each surface over the grid's box mapped to [-1, 1]^2.
    fit_error : dict of float
        Largest absolute error of each surface against the BEM at the grid's cell centres (off
        the fitting points) (-).
    elastic : bool
        Whether the quasi-static torsion was included.
    omega_ref : float (rad/s)
        Rotor speed the grid was computed at.
    rho, radius : float (kg/m^3, m)
    """

    tsr: np.ndarray
    pitch: np.ndarray
    values: dict[str, np.ndarray]
    coefficients: dict[str, np.ndarray]
    fit_error: dict[str, float]
    elastic: bool
    omega_ref: float
    rho: float
    radius: float
    meta: dict[str, object] = field(default_factory=dict)

    def _unit(self, tsr: ca.SX | np.ndarray, pitch: ca.SX | np.ndarray) -> tuple[object, object]:
        lo_l, hi_l, lo_b, hi_b = self.tsr[0], self.tsr[-1], self.pitch[0], self.pitch[-1]
        return (2 * tsr - (hi_l + lo_l)) / (hi_l - lo_l), (2 * pitch - (hi_b + lo_b)) / (hi_b - lo_b)

    def casadi(self) -> ca.Function:
        """``surface(tsr, pitch) -> (cp, ct, cm)``: the polynomials as an SX Function (exact derivatives).

        Outside the grid's box the polynomials extrapolate and soon go wrong; the default box
        (tip-speed ratio 4.5-13.5, pitch -2 to 40 deg) holds rated power from 12 to about 30 m/s."""
        lam, beta = ca.SX.sym("tsr"), ca.SX.sym("pitch")
        u, v = self._unit(lam, beta)
        outs = [_chebyshev_2d(self.coefficients[k], u, v) for k in COEFFICIENTS]
        return ca.Function("aero_surface", [lam, beta], outs, ["tsr", "pitch"], list(COEFFICIENTS))

    def __call__(self, tsr: np.ndarray | float, pitch: np.ndarray | float) -> dict[str, np.ndarray]:
        """The surface coefficients at points (numpy, broadcast)."""
        lam, beta = np.broadcast_arrays(np.asarray(tsr, dtype=float), np.asarray(pitch, dtype=float))
        u, v = self._unit(lam, beta)
        return {k: np.polynomial.chebyshev.chebval2d(u, v, self.coefficients[k]) for k in COEFFICIENTS}

    def loads(self, wind: float, omega: float, pitch: float) -> dict[str, float]:
        """Torque (N m), thrust (N), power (W) and the pitch-bearing moment of one blade (N m)."""
        area = np.pi * self.radius**2
        c = self(omega * self.radius / wind, pitch)
        q = 0.5 * self.rho * area * wind**2
        return {"torque": float(q * wind * c["cp"] / omega), "thrust": float(q * c["ct"]),
                "power": float(q * wind * c["cp"]), "pitch_moment": float(q * self.radius * c["cm"])}


def _chebyshev_2d(c: np.ndarray, u: ca.SX, v: ca.SX) -> ca.SX:
    """sum_ij c_ij T_i(u) T_j(v), the Chebyshev polynomials by their three-term recurrence."""
    def basis(x: ca.SX, n: int) -> list[ca.SX]:
        t = [ca.SX(1.0), x]
        while len(t) < n:
            t.append(2 * x * t[-1] - t[-2])
        return t[:n]
    tu, tv = basis(u, c.shape[0]), basis(v, c.shape[1])
    return sum(float(c[i, j]) * tu[i] * tv[j] for i in range(c.shape[0]) for j in range(c.shape[1]))


def quasi_static_solver(turbine: Turbine, *, elastic: bool = True, polar: Polar | None = None,
                        options: BemOptions | None = None) -> ca.Function:
    """The steady rotor with quasi-static torsion as one CasADi Function.

    Returns
    -------
    ca.Function
        ``rotor([wind (m/s), omega (rad/s), pitch (rad)], phi_guess (rad, (n,))) -> (torque (N m),
        thrust (N), pitch_moment (N m, one blade), phi (rad, (n,)), residual (N m), f_tangential
        (N, (n,), one blade's section forces in the direction of rotation), f_axial (N, (n,), downwind))``.
    """
    blade = turbine.blade
    n, B, rho = blade.n_sections, turbine.turbine.n_blades, turbine.environment.air_density
    bem = section_bem(blade, B, polar or load_polar(), options or BemOptions())
    _, K, _ = rod_classical_matrices(blade_structure(blade).torsion)
    r = ca.DM(blade.section_radius)
    phi, par = ca.MX.sym("phi", n), ca.MX.sym("par", 3)
    wind, omega, beta = par[0], par[1], par[2]
    guess = ca.MX.sym("guess", n)

    def loads(tw: ca.MX) -> list[ca.MX]:
        return bem(wind * ca.DM.ones(n), omega * r, beta + tw, rho)

    if elastic:
        res = ca.Function("torsion_residual", [phi, par], [ca.mtimes(ca.DM(K), phi) - loads(phi)[2]])
        solver = ca.rootfinder("torsion", "newton", res, {"error_on_fail": False, "abstol": 1e-8, "max_iter": 30})
        tw = solver(guess, par)
    else:
        tw = ca.MX.zeros(n)
    out = loads(tw)
    resid = ca.mmax(ca.fabs(ca.mtimes(ca.DM(K), tw) - out[2])) if elastic else ca.MX(0)
    return ca.Function("quasi_static_rotor", [par, guess],
                       [B * ca.dot(out[1], r), B * ca.sum1(out[0]), ca.sum1(out[2]), tw, resid, out[1], out[0]],
                       ["wind_omega_pitch", "phi_guess"], ["torque", "thrust", "pitch_moment", "phi", "residual",
                                                           "f_tangential", "f_axial"])




def aero_surface(turbine: Turbine, *, elastic: bool = True, tsr: np.ndarray | None = None,
                 pitch_deg: np.ndarray | None = None, degree: tuple[int, int] = (6, 6), omega_ref: float | None = None,
                 polar: Polar | None = None, options: BemOptions | None = None, check: bool = True) -> AeroSurface:
    """Compute the Cp/Ct/Cm grid from the BEM (with quasi-static torsion) and fit the surfaces.

    Parameters
    ----------
    turbine : Turbine
    elastic : bool
        Include the blades' quasi-static torsion (default; see the module docstring).
    tsr : array (-), optional
        Tip-speed ratios of the grid (default 4.5 to 13.5 in 0.5 steps: wind 9 to 27 m/s at
        50 rpm; below 4.5 the elastic blade has a fold (two torsion solutions) that no smooth
        surface follows).
    pitch_deg : array (deg), optional
        Pitch angles of the grid (default -2 to 40 deg in 1 deg steps: rated power up to about
        30 m/s, the gusts included; up to session 5 the grid stopped at 28 deg, and the
        polynomial's extrapolation beyond it over-predicted the power at 34 deg by 30 % against
        the BEM, where the 20 m/s, seed-2 closed loop lost its wind estimate).
    degree : (int, int)
        Polynomial degree in tip-speed ratio and pitch.
    omega_ref : float (rad/s), optional
        Rotor speed of the grid (default the synchronous speed over the gear ratio).
    check : bool
        Measure the surfaces' error against the BEM at the grid's cell centres (``fit_error``).

    Raises
    ------
    AeroError
        Fewer than 90 % of the grid points have a BEM solution.
    ParameterError
        A grid not longer than the degree, or not increasing.
    """
    lam = np.arange(4.5, 13.51, 0.5) if tsr is None else np.asarray(tsr, dtype=float)
    pdeg = np.arange(-2.0, 40.01, 1.0) if pitch_deg is None else np.asarray(pitch_deg, dtype=float)
    if len(lam) <= degree[0] or len(pdeg) <= degree[1] or np.any(np.diff(lam) <= 0) or np.any(np.diff(pdeg) <= 0):
        raise ParameterError(f"aero_surface: need increasing grids longer than the degree {degree}, got "
                             f"{len(lam)} tip-speed ratios and {len(pdeg)} pitch angles")
    beta = np.radians(pdeg)
    R, rho = turbine.rotor_radius, turbine.environment.air_density
    omega = omega_ref if omega_ref is not None else synchronous_speed(turbine) / turbine.gearbox.ratio
    solver = quasi_static_solver(turbine, elastic=elastic, polar=polar, options=options)
    vals = _grid(solver, turbine, lam, beta, omega)
    ok = np.isfinite(vals["cp"])
    if ok.mean() < 0.9:
        raise AeroError(f"aero_surface: the BEM has a solution at only {ok.sum()} of {ok.size} grid points; "
                        "narrow the tip-speed-ratio or pitch range")
    surface = AeroSurface(tsr=lam, pitch=beta, values=vals, coefficients={}, fit_error={}, elastic=elastic,
                          omega_ref=float(omega), rho=float(rho), radius=float(R),
                          meta={"degree": degree, "grid_points": int(ok.size), "solved_points": int(ok.sum())})
    L, Bg = np.meshgrid(lam, beta, indexing="ij")
    u, v = surface._unit(L[ok], Bg[ok])
    A = np.polynomial.chebyshev.chebvander2d(u, v, list(degree))
    for k in COEFFICIENTS:
        surface.coefficients[k] = np.linalg.lstsq(A, vals[k][ok], rcond=None)[0].reshape(degree[0] + 1, degree[1] + 1)
    if check:
        lam_c, beta_c = 0.5 * (lam[1:] + lam[:-1]), 0.5 * (beta[1:] + beta[:-1])
        ref = _grid(solver, turbine, lam_c, beta_c, omega)
        Lc, Bc = np.meshgrid(lam_c, beta_c, indexing="ij")
        fit = surface(Lc, Bc)
        for k in COEFFICIENTS:
            good = np.isfinite(ref[k])
            surface.fit_error[k] = float(np.max(np.abs(fit[k][good] - ref[k][good])))
    return surface


def _grid(solver: ca.Function, turbine: Turbine, lam: np.ndarray, beta: np.ndarray, omega: float) -> dict[str, np.ndarray]:
    """Cp, Ct, Cm on a grid, continuing the torsion guess along pitch (NaN where unsolved)."""
    R, rho = turbine.rotor_radius, turbine.environment.air_density
    area = np.pi * R**2
    vals = {k: np.full((len(lam), len(beta)), np.nan) for k in COEFFICIENTS}
    n = turbine.blade.n_sections
    for i, lk in enumerate(lam):
        wind = omega * R / lk
        q = 0.5 * rho * area * wind**2
        guess = np.zeros(n)
        for j, bj in enumerate(beta):
            torque, thrust, moment, phi, resid, _, _ = (np.array(v).ravel() for v in solver([wind, omega, bj], guess))
            if not (np.all(np.isfinite(phi)) and float(resid[0]) < 1e-3 * max(1.0, abs(float(moment[0])))):
                guess = np.zeros(n)
                continue
            guess = phi
            vals["cp"][i, j] = torque[0] * omega / (q * wind)
            vals["ct"][i, j] = thrust[0] / q
            vals["cm"][i, j] = moment[0] / (q * R)
    return vals
