"""Computing the rotor's coefficient surfaces (:class:`~wecs_ocp.model.aero.surface.AeroSurface`).

The surfaces come from the project's own section BEM (:func:`~wecs_ocp.model.aero.bem.section_bem`)
with the blades' **quasi-static elastic torsion**: at each (lambda, beta) the section twists phi
solve ``K_t phi = m_pitch(beta + phi)``, with K_t the torsion-rod stiffness of the blade (root
clamped at the servo; :func:`~wecs_ocp.model.structure.beam.rod_classical_matrices`) and m_pitch
the BEM's section pitching moments (eq. 39, positive towards feather), solved by the project's
steady-state solver (:func:`~wecs_ocp.linear.newton.newton`). That is exactly the steady state
of the flexible blades of the ``dq``/``paper`` presets (uniform inflow; the flapwise deflection
does not change the steady inflow), and it matters: the paper's blades (G J from Table A1) twist
by 3-5 deg at rated wind, which roughly halves the rotor's pitch sensitivity against a rigid
blade. ``elastic=False`` gives the rigid-blade surface (phi = 0) for comparison.

The elastic twist scales with the dynamic pressure, so a surface over lambda alone is exact only
at the rotor speed it was made for (``omega_ref``, the fixed-speed rotor's); the rotor speed of
this turbine moves by < 1 %. Each coefficient is fitted by a tensor-product Chebyshev polynomial
(least squares over the grid), and its largest error against the BEM off the grid is kept.

:func:`load_shape_ratios` gives the blade modes' aerodynamic coupling for the ``reduced`` preset's
modal rotor (:func:`~wecs_ocp.model.structure.modal_rotor.modal_rotor_component`).
"""
from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import scipy.sparse as sps

from ..cache import Cache, stored
from ..errors import AeroError, ParameterError, TrimError
from ..model.aero.bem import BemOptions, section_bem, section_loads, section_residual
from ..model.aero.polar import Polars, section_polars
from ..model.aero.surface import COEFFICIENTS, AeroSurface
from ..model.drivetrain.generator import nominal_rotor_speed
from ..model.drivetrain.testbench import drivetrain_on_grid
from ..model.structure.beam import rod_classical_matrices
from ..model.structure.blade import blade_structure
from ..model.structure.reduced import blade_mode
from ..model.turbine import TurbineModel, build_model
from ..parameters import Turbine
from .bench import steady_state
from .newton import newton

#: the load shapes' wind as a multiple of the rated wind: inside the above-rated range where the
#: MPC acts (15.75 m/s for the paper's turbine, whose rated wind on its surface is 12.12 m/s)
LOAD_SHAPE_WIND_RATIO = 1.3
#: tip-speed ratios of the default surface grid (-): 9 to 27 m/s on the paper's rotor at its 50 rpm;
#: below 4.5 the elastic blade has a fold (two torsion solutions) that no smooth surface follows
DEFAULT_TSR = (4.5, 13.5, 0.5)
#: the fit leaves out the grid's deep windmill-brake corner (high pitch at high tip-speed ratio,
#: where no operating point lies): the NREL 5 MW's Cp reaches -16 there, and fitting it doubled
#: the polynomial's error where the rotor makes power (0.020 against 0.010); the paper's surface
#: never falls below it
CP_FIT_FLOOR = -1.0
#: the highest wind of a rigid blade's default surface, as a multiple of the cut-out wind (gusts)
GUST_FACTOR = 1.2
#: the default grid's pitch span above the finest pitch and its step (deg): rated power up to about
#: 30 m/s on the paper's turbine, the gusts included; a grid that stopped 30 deg above the finest
#: pitch let the polynomial's extrapolation over-predict the power at 34 deg by 30 % against the BEM
DEFAULT_PITCH_SPAN = (42.0, 1.0)
#: convergence of the quasi-static rotor (Ning's residual, -, and the torsion, N m)
TORSION_TOL = 1e-8


class QuasiStaticRotor:
    """The steady rotor with quasi-static torsion: the section BEM and the torsion rod.

    :meth:`solve` gives the section twists and loads at (wind, omega, pitch): Newton on the
    inflow angles (Ning's residual, :func:`~wecs_ocp.model.aero.bem.section_residual`) and the
    twists (K_t phi - m_pitch) together, from the bracketed BEM solution at the guessed twist.
    ``elastic=False``, or a blade rigid in torsion (ElastoDyn's): no twist.
    """

    def __init__(self, turbine: Turbine, *, elastic: bool = True, polar: Polars | None = None,
                 options: BemOptions | None = None) -> None:
        blade = turbine.blade
        n, self.n_blades, rho = blade.n_sections, turbine.turbine.n_blades, turbine.environment.air_density
        self.n, self.elastic = n, elastic and not blade.rigid_torsion   # a blade rigid in torsion does not twist
        polar, options = polar if polar is not None else section_polars(blade), options or BemOptions()
        self._bem = section_bem(blade, self.n_blades, polar, options)
        self._rho = rho
        self.radius = np.asarray(blade.section_radius, dtype=float)
        z, par = ca.MX.sym("z", 2 * n), ca.MX.sym("par", 3)
        K = rod_classical_matrices(blade_structure(blade).torsion)[1] if self.elastic else np.zeros((n, n))
        inflow, tw = z[:n], (z[n:] if self.elastic else ca.MX.zeros(n))
        v_ax, v_t, pitch = par[0] * ca.DM.ones(n), par[1] * ca.DM(self.radius), par[2] + tw
        res_bem = section_residual(blade, self.n_blades, polar, options)(inflow, v_ax, v_t, pitch)
        fa, ft, mp = section_loads(blade, self.n_blades, polar, options)(inflow, v_ax, v_t, pitch, rho)[:3]
        res = ca.vertcat(res_bem, ca.mtimes(ca.DM(K), tw) - mp if self.elastic else z[n:])
        self._residual = ca.Function("quasi_static_residual", [z, par], [res, ca.jacobian(res, z)])
        self._loads = ca.Function("section_loads", [z, par], [fa, ft, mp])

    def solve(self, wind: float, omega: float, pitch: float, guess: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Twist (rad, (n,)), section loads of one blade (``f_axial``, ``f_tangential`` (N),
        ``m_pitch`` (N m)) and the rotor's ``torque``, ``thrust`` and one blade's ``pitch_moment``;
        ``z`` the inflow angles and twists, a ``guess`` for a neighbouring point (continuation).
        Without a guess the Newton starts from the bracketed BEM solution of the rigid blade.

        Raises
        ------
        TrimError
            The BEM has no solution at the guess, or Newton did not converge.
        """
        par = np.array([wind, omega, pitch])
        if guess is None:
            out = self._bem(wind * np.ones(self.n), omega * self.radius, pitch * np.ones(self.n), self._rho)
            if not np.all(np.array(out[10]).ravel() > 0.5):
                raise TrimError(f"quasi-static rotor at {wind:.3g} m/s, {omega:.3g} rad/s, pitch "
                                f"{np.degrees(pitch):.2f} deg: the BEM has no solution")
            guess = np.concatenate([np.array(out[5]).ravel(), np.zeros(self.n)])

        def fun(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            r, J = self._residual(v, par)
            return np.array(r).ravel(), J.full()   # 2 x sections unknowns: dense (a CSC copy costs more than the solve)

        z, r, _, status = newton(fun, np.asarray(guess, dtype=float), TORSION_TOL, 30)
        if status != "converged":
            raise TrimError(f"quasi-static rotor at {wind:.3g} m/s, {omega:.3g} rad/s, pitch {np.degrees(pitch):.2f} deg: "
                            f"{status} (residual {np.max(np.abs(r)):.3g})")
        fa, ft, mp = (np.array(v).ravel() for v in self._loads(z, par))
        return {"z": z, "phi": z[self.n:], "f_axial": fa, "f_tangential": ft, "m_pitch": mp,
                "torque": self.n_blades * ft @ self.radius, "thrust": self.n_blades * fa.sum(), "pitch_moment": mp.sum()}


def aero_surface(turbine: Turbine, *, elastic: bool = True, tsr: np.ndarray | None = None,
                 pitch_deg: np.ndarray | None = None, degree: tuple[int, int] = (6, 6), omega_ref: float | None = None,
                 polar: Polars | None = None, options: BemOptions | None = None, check: bool = True) -> AeroSurface:
    """Compute the Cp/Ct/Cm grid from the BEM (with quasi-static torsion) and fit the surfaces.

    Parameters
    ----------
    turbine : Turbine
    elastic : bool
        Include the blades' quasi-static torsion (default; see the module docstring).
    tsr : array (-), optional
        Tip-speed ratios of the grid (default :data:`DEFAULT_TSR`, first, last, step).
    pitch_deg : array (deg), optional
        Pitch angles of the grid (default from the turbine's finest pitch over
        :data:`DEFAULT_PITCH_SPAN` in its steps: -2 to 40 deg for the paper's turbine).
    degree : (int, int)
        Polynomial degree in tip-speed ratio and pitch.
    omega_ref : float (rad/s), optional
        Rotor speed of the grid (default :func:`~wecs_ocp.model.drivetrain.generator.nominal_rotor_speed`).
    check : bool
        Measure the surfaces' error against the BEM at the grid's cell centres (``fit_error``; where
        Cp >= :data:`CP_FIT_FLOOR`, the fitted domain).

    Raises
    ------
    AeroError
        Fewer than 90 % of the grid points have a BEM solution.
    ParameterError
        A grid not longer than the degree, or not increasing.
    """
    omega = omega_ref if omega_ref is not None else nominal_rotor_speed(turbine)
    rotor = QuasiStaticRotor(turbine, elastic=elastic, polar=polar, options=options)
    lam = default_tsr(turbine, omega, rotor.elastic) if tsr is None else np.asarray(tsr, dtype=float)
    if pitch_deg is None:
        fine = round(float(np.degrees(turbine.pitch.pitch_min)), 9)
        pdeg = _steps(fine, fine + DEFAULT_PITCH_SPAN[0], DEFAULT_PITCH_SPAN[1])
    else:
        pdeg = np.asarray(pitch_deg, dtype=float)
    if len(lam) <= degree[0] or len(pdeg) <= degree[1] or np.any(np.diff(lam) <= 0) or np.any(np.diff(pdeg) <= 0):
        raise ParameterError(f"aero_surface: need increasing grids longer than the degree {degree}, got "
                             f"{len(lam)} tip-speed ratios and {len(pdeg)} pitch angles")
    beta = np.radians(pdeg)
    R, rho = turbine.rotor_radius, turbine.environment.air_density
    vals = _grid(rotor, turbine, lam, beta, omega)
    ok = np.isfinite(vals["cp"])
    if ok.mean() < 0.9:
        raise AeroError(f"aero_surface: the BEM has a solution at only {ok.sum()} of {ok.size} grid points; "
                        "narrow the tip-speed-ratio or pitch range")
    fitted = ok & (np.nan_to_num(vals["cp"]) >= CP_FIT_FLOOR)
    surface = AeroSurface(tsr=lam, pitch=beta, values=vals, coefficients={}, fit_error={}, elastic=rotor.elastic,
                          omega_ref=float(omega), rho=float(rho), radius=float(R),
                          meta={"degree": degree, "grid_points": int(ok.size), "solved_points": int(ok.sum()),
                                "fitted_points": int(fitted.sum())})
    L, Bg = np.meshgrid(lam, beta, indexing="ij")
    u, v = surface._unit(L[fitted], Bg[fitted])
    A = np.polynomial.chebyshev.chebvander2d(u, v, list(degree))
    for k in COEFFICIENTS:
        surface.coefficients[k] = np.linalg.lstsq(A, vals[k][fitted], rcond=None)[0].reshape(degree[0] + 1, degree[1] + 1)
    if check:
        lam_c, beta_c = 0.5 * (lam[1:] + lam[:-1]), 0.5 * (beta[1:] + beta[:-1])
        ref = _grid(rotor, turbine, lam_c, beta_c, omega)
        Lc, Bc = np.meshgrid(lam_c, beta_c, indexing="ij")
        fit = surface(Lc, Bc)
        for k in COEFFICIENTS:
            good = np.isfinite(ref[k]) & (np.nan_to_num(ref["cp"]) >= CP_FIT_FLOOR)
            surface.fit_error[k] = float(np.max(np.abs(fit[k][good] - ref[k][good])))
    return surface


def default_tsr(turbine: Turbine, omega: float, elastic: bool) -> np.ndarray:
    """The default tip-speed ratios of the surface (-): :data:`DEFAULT_TSR`, and for a blade rigid
    in torsion (no fold) down to the rotor's speed ``omega`` at :data:`GUST_FACTOR` x its cut-out
    wind (TSR 2.5 for the NREL 5 MW at 12.1 rpm, where the elastic paper blade stops at 4.5)."""
    first, last, step = DEFAULT_TSR
    cut_out = turbine.turbine.cut_out_wind
    if not elastic and cut_out is not None:
        first = min(first, step * np.floor(omega * turbine.rotor_radius / (GUST_FACTOR * cut_out) / step))
    return _steps(first, last, step)


def _steps(first: float, last: float, step: float) -> np.ndarray:
    """first, first + step, ... up to last (included)."""
    return np.arange(first, last + 0.02 * step, step)


def _grid(rotor: QuasiStaticRotor, turbine: Turbine, lam: np.ndarray, beta: np.ndarray,
          omega: float) -> dict[str, np.ndarray]:
    """Cp, Ct, Cm on a grid, continuing the torsion guess along pitch (NaN where unsolved)."""
    R, rho = turbine.rotor_radius, turbine.environment.air_density
    area = np.pi * R**2
    vals = {k: np.full((len(lam), len(beta)), np.nan) for k in COEFFICIENTS}
    for i, lk in enumerate(lam):
        wind = omega * R / lk
        q = 0.5 * rho * area * wind**2
        guess = None
        for j, bj in enumerate(beta):
            try:
                s = rotor.solve(wind, omega, bj, guess)
            except (TrimError, RuntimeError):
                guess = None
                continue
            guess = s["z"]
            vals["cp"][i, j] = s["torque"] * omega / (q * wind)
            vals["ct"][i, j] = s["thrust"] / q
            vals["cm"][i, j] = s["pitch_moment"] / (q * R)
    return vals


def rated_efficiency(turbine: Turbine) -> float:
    """Electrical over aerodynamic power at rated power (-): the steady drivetrain and generator on
    the grid (:func:`~wecs_ocp.model.drivetrain.testbench.drivetrain_on_grid`, rigid gearbox) at
    the slip that delivers the turbine's rated power (generator, shaft and bearing losses); for a
    variable-speed generator the product of the gear's and the generator's efficiencies (ElastoDyn's
    ``GBoxEff``, ServoDyn's ``GenEff``: the only losses of those components)."""
    if turbine.generator.kind == "variable-speed":
        return turbine.drivetrain.efficiency * turbine.generator.efficiency
    bench = drivetrain_on_grid(turbine, "dq", flexible=False)
    rated = turbine.turbine.rated_power
    i_p, i_w = bench.index("y", "generator.power_e"), bench.index("x", "rotor.omega")

    def point(slip: float) -> tuple[float, float]:
        x, u = steady_state(bench, turbine, slip, "rotor.torque_aero")
        y = np.array(bench.output_function(0.0, x, [], u, [])).ravel()
        return float(y[i_p]), float(u[bench.index("u", "rotor.torque_aero")] * x[i_w])

    def fun(s: np.ndarray) -> tuple[np.ndarray, sps.csc_matrix]:
        h = 1e-7
        p0, p1 = point(s[0])[0], point(s[0] + h)[0]
        return np.array([(p0 - rated) / rated]), sps.csc_matrix([[(p1 - p0) / (h * rated)]])

    slip, _, _, status = newton(fun, np.array([-0.005]), 1e-10, 30)
    if status != "converged":
        raise TrimError(f"rated efficiency: no generator slip gives the rated power {rated / 1e3:.0f} kW on the "
                        f"drivetrain bench ({status})")
    electrical, aero = point(slip[0])
    return electrical / aero


def rated_wind(surface: AeroSurface, aero_power: float, pitch: float, omega: float) -> float:
    """The wind (m/s) at which the surface gives ``aero_power`` (W) at ``pitch`` (rad) and rotor
    speed ``omega`` (rad/s): the lowest crossing on the surface's tip-speed-ratio range.

    Raises
    ------
    TrimError
        The power is not reached on the surface's range.
    """
    winds = np.linspace(omega * surface.radius / surface.tsr[-1], omega * surface.radius / surface.tsr[0], 2001)
    power = np.array([surface.loads(v, omega, pitch)["power"] for v in winds]) - aero_power
    up = np.flatnonzero((power[:-1] < 0) & (power[1:] >= 0))
    if len(up) == 0:
        raise TrimError(f"rated wind: the surface does not reach {aero_power / 1e3:.0f} kW at pitch "
                        f"{np.degrees(pitch):.1f} deg between {winds[0]:.1f} and {winds[-1]:.1f} m/s")
    k = up[0]
    return float(winds[k] - power[k] * (winds[k + 1] - winds[k]) / (power[k + 1] - power[k]))


def load_shape_ratios(turbine: Turbine, surface: AeroSurface) -> dict[str, float]:
    """The blade modes' load-shape ratios rho_e = sum ft_i phi_e,i / sum ft_i r_i and
    rho_f = sum fa_i phi_f,i / sum fa_i, from the BEM's tangential and axial section forces
    (quasi-static torsion included) at one operating point above rated:

    - the efficiency eta at rated power from :func:`rated_efficiency` (the turbine's drivetrain and
      generator), the aerodynamic rated power P_rated / eta;
    - the rated wind: where the surface at the finest pitch and the fixed rotor speed gives it;
    - the wind :data:`LOAD_SHAPE_WIND_RATIO` x the rated wind, at the pitch where the surface gives
      the aerodynamic rated power (towards feather).

    Returns ``edge``, ``flap`` (-), ``wind`` (m/s), ``pitch`` (rad), ``efficiency``, ``rated_wind``.
    """
    omega = surface.omega_ref
    eta = rated_efficiency(turbine)
    aero_rated = turbine.turbine.rated_power / eta
    v_rated = rated_wind(surface, aero_rated, turbine.pitch.pitch_min, omega)
    wind = LOAD_SHAPE_WIND_RATIO * v_rated
    pitches = np.radians(np.arange(np.degrees(turbine.pitch.pitch_min), np.degrees(surface.pitch[-1]), 0.25))
    power = np.array([surface.loads(wind, omega, b)["power"] for b in pitches])
    beyond = np.flatnonzero(power < aero_rated)
    if len(beyond) == 0 or beyond[0] == 0:
        raise TrimError(f"load shapes: no pitch gives rated power at {wind:.2f} m/s on the surface")
    k = beyond[0]
    pitch = float(pitches[k - 1] + (pitches[k] - pitches[k - 1]) * (power[k - 1] - aero_rated) / (power[k - 1] - power[k]))
    loads = QuasiStaticRotor(turbine).solve(wind, omega, pitch)
    edge, flap = (blade_mode(turbine, family, omega) for family in ("edge", "flap"))
    f_t, f_a = loads["f_tangential"], loads["f_axial"]
    return {"edge": float(f_t @ edge.shape / (f_t @ edge.radius)), "flap": float(f_a @ flap.shape / np.sum(f_a)),
            "wind": float(wind), "pitch": pitch, "efficiency": float(eta), "rated_wind": float(v_rated)}


_SURFACES: Cache[AeroSurface] = Cache(4)


def _surface_with_load_shapes(turbine: Turbine) -> AeroSurface:
    surface = aero_surface(turbine)
    return replace(surface, load_shape=load_shape_ratios(turbine, surface))


def cached_surface(turbine: Turbine) -> AeroSurface:
    """The elastic :func:`aero_surface` of a turbine with its :func:`load_shape_ratios`, computed
    once per turbine definition and code (3-20 s of CPU), kept in the process and on disk
    (:func:`wecs_ocp.cache.stored`: every later run on the machine loads it)."""
    return _SURFACES.get(turbine, lambda: stored("aero_surface", turbine, lambda: _surface_with_load_shapes(turbine)))


def reference_wind(turbine: Turbine) -> float:
    """The turbine's reference wind above rated (m/s): :data:`LOAD_SHAPE_WIND_RATIO` x its rated
    wind (:func:`load_shape_ratios` on the :func:`cached_surface`) rounded up to whole m/s; the
    default mean wind of the closed loop and of the turbulent runs (16 m/s for the paper's turbine)."""
    return float(np.ceil(LOAD_SHAPE_WIND_RATIO * cached_surface(turbine).load_shape["rated_wind"]))


def reduced_model(turbine: Turbine, **options: object) -> TurbineModel:
    """``build_model(turbine, "reduced", surface=cached_surface(turbine), **options)``: the
    reduced preset with its surface (see :func:`wecs_ocp.model.turbine.build_model`)."""
    return build_model(turbine, "reduced", surface=cached_surface(turbine), **options)  # type: ignore[arg-type]


def preset_model(turbine: Turbine, preset: str, **options: object) -> TurbineModel:
    """:func:`~wecs_ocp.model.turbine.build_model` of any preset, the reduced one with its surface
    (:func:`reduced_model`)."""
    if preset == "reduced":
        return reduced_model(turbine, **options)
    return build_model(turbine, preset, **options)  # type: ignore[arg-type]


__all__ = ["LOAD_SHAPE_WIND_RATIO", "QuasiStaticRotor", "aero_surface", "cached_surface", "load_shape_ratios",
           "default_tsr", "preset_model", "rated_efficiency", "rated_wind", "reduced_model", "reference_wind"]
