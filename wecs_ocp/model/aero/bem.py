"""Blade-element momentum (BEM) theory per blade section, as CasADi Functions (paper eqs. 24-39).

The induction is solved with Ning's one-dimensional residual in the inflow angle phi (Ning 2014,
"A simple solution method for the blade element momentum equations with guaranteed
convergence", Wind Energy 17; the method of CCBlade and AeroDyn 15). A fixed number of bisection
steps on Ning's brackets (windmill and momentum states (0, 90 deg]; if it has no sign change,
the highest sign change of a 16-point geometric scan of it; propeller brake [-45 deg, 0); then
[90 deg, 180 deg)) gives an initial guess that a Newton rootfinder polishes; the
rootfinder node carries the derivatives (implicit-function theorem), the bisection none.

Conventions, per section i (SI, radians):

* ``v_axial`` (m/s): axial inflow at the section, wind minus tower-top and flapwise blade
  velocity, downwind positive; must be > 0.
* ``v_tangential`` (m/s): Omega r_i plus the edgewise blade velocity, in the direction of
  rotation; >= 0 (0 is a parked rotor: phi = 90 deg).
* ``pitch`` (rad): collective pitch plus the section's elastic torsion. The twist of Table A1 is
  added inside, so the local pitch is theta_i = pitch_i + twist_i and alpha = phi - theta (eq. 34).
* Loads are whole-section forces (per-length load times section length): ``f_axial`` (N)
  downwind, ``f_tangential`` (N) in the direction of rotation (driving), ``m_pitch`` (N m)
  positive towards feather, in the blade's form (``BladeParams.pitching_moment``):

  - ``"elastic-axis"``: about the elastic (pitch) axis. The polar's cm is about the aerodynamic
    centre and nose-up positive; lift and drag act at the aerodynamic centre, a distance e ahead
    of the elastic axis (towards the leading edge), so their chord-normal resultant
    c_N = cl cos(alpha) + cd sin(alpha) has the nose-up arm e (Hodges & Pierce, *Introduction to
    Structural Dynamics and Aeroelasticity*, 2nd ed., §5.2, eq. 5.5 with the moment taken about
    the elastic axis; Bisplinghoff, Ashley & Halfman, *Aeroelasticity*, §8-1). Towards feather
    is nose-down, hence

        m_pitch = -q c l (cm c + e c_N).

    e is ``(pitch_axis - 1/4) c`` for a blade with a pitch axis (the fraction of chord from the
    leading edge, schema 2; the aerodynamic centre at the quarter chord) and ``z_a`` otherwise
    (schema 1: the aerodynamic-centre coordinate, taken as its offset ahead of the elastic axis).
    The centre-of-gravity offsets y_G, z_G enter the inertia, not this arm.
  - ``"paper-eq39"``: the paper's eq. 39 about the centre of gravity,
    m_pitch = q c l (cm c + y_G C_n - (z_G - z_a) C_t), applied towards feather.

Each section has its own polar (:func:`~wecs_ocp.model.aero.polar.section_polars`: the blade's
``airfoil``, or the blend of the stations' tables around the section); sections that share one
polar share one mapped spline lookup, so a one-airfoil blade has a single lookup Function.

The swirl (wake rotation) term is faded out below a local speed ratio ``swirl_fade`` (default
0.01) so that a parked rotor has phi = 90 deg exactly, as CCBlade and AeroDyn define it; above
a local speed ratio of 0.1 the fade changes the swirl by less than 1%.
"""
from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import casadi as ca
import numpy as np

from ...cache import Cache
from ...errors import AeroError, ParameterError
from ...parameters import BladeParams
from .polar import Polar, Polars, load_polar, section_polars

HighInduction = Literal["buhl", "glauert", "none"]
_HIGH_INDUCTION = ("buhl", "glauert", "none")
_EPS = 1e-6  # bracket ends away from phi = 0 and 180 deg (rad), as CCBlade
_N_SCAN = 16  # sub-brackets scanned in (0, 90 deg] when Ning's bracket has no sign change
_GLAUERT_AC = 1.0 / 3  # Glauert critical induction, Spera linear form: CT(1 - a) never above Betz
RESIDUAL_TOL = 1e-10  # |residual| accepted by the numeric wrappers


@dataclass(frozen=True)
class BemOptions:
    """Options of the section BEM.

    Attributes
    ----------
    tip_loss : bool
        Prandtl tip loss (default True: a three-bladed rotor of three sections needs it most at the tip).
    hub_loss : bool
        Prandtl hub loss (default True); it has no effect and is reported off when the hub radius is 0.
    high_induction : {"buhl", "glauert", "none"}
        Empirical thrust above momentum theory: Buhl (2005), continuous with tip loss (default;
        CCBlade's and AeroDyn's choice), Glauert in Spera's linear form with a_c = 1/3 (tangent to
        momentum at a_c; with Hansen's a_c = 0.2, CT (1 - a) exceeds Betz), or none (pure momentum).
    wake_rotation : bool
        Tangential induction a' (default True).
    swirl_fade : float (-)
        Local speed ratio below which the swirl term fades out (phi -> 90 deg at Omega = 0); 0 keeps it.
    n_bisect : int
        Bisection steps before the Newton polish (default 30: bracket width 1.5e-9 rad).
    tol : float (-)
        Absolute tolerance of the Newton rootfinder on the residual (default 1e-13).
    """

    tip_loss: bool = True
    hub_loss: bool = True
    high_induction: HighInduction = "buhl"
    wake_rotation: bool = True
    swirl_fade: float = 0.01
    n_bisect: int = 30
    tol: float = 1e-13

    def __post_init__(self) -> None:
        if self.high_induction not in _HIGH_INDUCTION:
            raise ParameterError(f"high_induction: '{self.high_induction}' is not one of {', '.join(_HIGH_INDUCTION)}")
        if not (math.isfinite(self.swirl_fade) and self.swirl_fade >= 0):
            raise ParameterError(f"swirl_fade must be a finite number >= 0, got {self.swirl_fade}")
        if not (isinstance(self.n_bisect, int) and 0 <= self.n_bisect <= 60):
            raise ParameterError(f"n_bisect must be an integer in 0..60, got {self.n_bisect!r}")
        if not (0 < self.tol < 1e-6):
            raise ParameterError(f"tol must be in (0, 1e-6), got {self.tol}")


def hub_loss_active(blade: BladeParams, options: BemOptions) -> bool:
    """Whether the hub loss acts: requested and a hub radius > 0 (at 0 Prandtl's hub factor is 1)."""
    return bool(options.hub_loss and blade.hub_radius > 0.0)


@dataclass(frozen=True, eq=False)
class _Rotor:
    """Geometry constants of the section BEM (DM columns over sections)."""

    r: ca.DM
    chord: ca.DM
    twist: ca.DM
    length: ca.DM
    z_a: ca.DM
    y_G: ca.DM
    z_G: ca.DM
    sigma: ca.DM  # local solidity B c / (2 pi r)
    n_blades: int
    r_tip: float
    r_hub: float
    ac_arm: ca.DM  # offset of the aerodynamic centre ahead of the elastic axis (m)
    paper_moment: bool  # the paper's eq. 39 instead of the moment about the elastic axis

    @staticmethod
    def of(blade: BladeParams, n_blades: int) -> _Rotor:
        if not (isinstance(n_blades, int | np.integer) and n_blades >= 1):
            raise ParameterError(f"n_blades must be a positive integer, got {n_blades!r}")
        r = np.asarray(blade.section_radius, dtype=float)
        if np.any(r <= 0) or np.any(r >= blade.tip_radius):
            raise ParameterError(f"section radii {r} must lie strictly between the axis and the tip "
                                 f"({blade.tip_radius} m)")
        def col(v: np.ndarray | float) -> ca.DM:
            return ca.DM(np.asarray(v, dtype=float))

        return _Rotor(col(r), col(blade.chord), col(blade.twist), col(blade.length), col(blade.z_a), col(blade.y_G),
                      col(blade.z_G), col(n_blades * np.asarray(blade.chord) / (2 * math.pi * r)), int(n_blades),
                      float(blade.tip_radius), float(blade.hub_radius), col(aerodynamic_centre_arm(blade)),
                      blade.pitching_moment == "paper-eq39")

    @property
    def n(self) -> int:
        return int(self.r.shape[0])


def _coefficients(polars: tuple[Polar, ...], alpha: ca.MX) -> tuple[ca.MX, ca.MX, ca.MX]:
    """cl, cd, cm of every section: one mapped lookup per distinct polar, over the sections that share it."""
    groups: dict[int, list[int]] = {}
    for i, p in enumerate(polars):
        groups.setdefault(id(p), []).append(i)
    if len(groups) == 1:
        cl, cd, cm = polars[0].function.map(len(polars))(alpha.T)
        return cl.T, cd.T, cm.T
    outs = [polars[idx[0]].function.map(len(idx))(alpha[idx].T) for idx in groups.values()]
    back = np.argsort([i for idx in groups.values() for i in idx]).tolist()  # grouped order -> section order
    cl, cd, cm = (ca.vertcat(*(o[k].T for o in outs))[back] for k in range(3))
    return cl, cd, cm


def _induction(rot: _Rotor, polars: tuple[Polar, ...], opt: BemOptions, hub: bool, phi: ca.MX, vx: ca.MX, vy: ca.MX,
               theta: ca.MX) -> dict[str, ca.MX]:
    """Ning's residual and the induction at a given phi (vectors over sections)."""
    s, c = ca.sin(phi), ca.cos(phi)
    alpha = phi - theta  # eq. 34
    cl, cd, cm = _coefficients(polars, alpha)
    cn = cl * c + cd * s  # axial (normal) force coefficient, eqs. 26, 37
    ct = cl * s - cd * c  # tangential force coefficient, eqs. 27, 38
    B = rot.n_blades
    F = 1
    if opt.tip_loss:
        F = F * 2 / math.pi * ca.acos(ca.exp(-B / 2 * (rot.r_tip - rot.r) / (rot.r * ca.fabs(s))))
    if hub:
        F = F * 2 / math.pi * ca.acos(ca.exp(-B / 2 * (rot.r - rot.r_hub) / (rot.r_hub * ca.fabs(s))))
    k = rot.sigma * cn / (4 * F * s**2)  # a / (1 - a) in momentum theory (eq. 30 with loss)
    # 1 / (1 - a) by state; written without 1 - a so that no branch cancels or divides by zero
    momentum = 1 + k
    if opt.high_induction == "buhl":
        g2 = 2 * F * k - F * (4.0 / 3 - F)
        g3 = 2 * F * k - (25.0 / 9 - 2 * F)
        # if_else evaluates both branches and their derivatives: keep the branch not taken finite
        # (sqrt at 0 and a zero denominator would give NaN derivatives through 0 * inf)
        sq = ca.sqrt(ca.fmax(g2, 1e-12))
        near = ca.fabs(g3) < 1e-6
        buhl = ca.if_else(near, 2 * sq, g3 / ca.if_else(near, 1, sq + F - 5.0 / 3))
        windmill = ca.if_else(k <= 2.0 / 3, momentum, buhl)
    elif opt.high_induction == "glauert":
        ac = _GLAUERT_AC
        K = 1 / ca.fmax(k, 1e-12)
        X = K * (1 - 2 * ac)
        one_minus_a = 0.5 * (ca.sqrt(ca.fmax(X**2 + 4 * X + 4 * K * ac**2, 0)) - X)
        windmill = ca.if_else(k <= ac / (1 - ac), momentum, 1 / one_minus_a)
    else:
        windmill = momentum
    inv1ma = ca.if_else(phi > 0, windmill, 1 - k)  # propeller brake: a = k / (k - 1) (Ning 2014)
    if opt.wake_rotation:
        fade = 1 if opt.swirl_fade == 0 else vy**2 / (vy**2 + (opt.swirl_fade * vx) ** 2)
    else:
        fade = 0
    swirl = fade * rot.sigma * ct / (4 * F * s)  # cos(phi) kappa' (eq. 31 with loss)
    residual = (vy * s * inv1ma - vx * (c - swirl)) / ca.sqrt(vx**2 + vy**2)
    den = 4 * F * s * c - fade * rot.sigma * ct
    a_prime = ca.if_else(den == 0, 0, fade * rot.sigma * ct / ca.if_else(den == 0, 1, den))  # a' = kappa'/(1 - kappa')
    w2 = vx**2 / (s**2 * inv1ma**2)  # relative speed squared, V^2 (1 - a)^2 / sin^2 phi (eq. 37)
    return {"residual": residual, "a": 1 - 1 / inv1ma, "a_prime": a_prime, "alpha": alpha, "cl": cl, "cd": cd,
            "cm": cm, "cn": cn, "ct": ct, "w2": w2, "F": F * ca.DM.ones(rot.n)}


def aerodynamic_centre_arm(blade: BladeParams) -> np.ndarray:
    """Offset e (m) of each section's aerodynamic centre ahead of its elastic axis (module docstring).

    ``(pitch_axis - 1/4) chord`` where the blade gives its pitch axis, else ``z_a``.
    """
    if blade.pitch_axis.size:
        return (np.asarray(blade.pitch_axis) - 0.25) * np.asarray(blade.chord)
    return np.asarray(blade.z_a, dtype=float)


def _loads(rot: _Rotor, ind: dict[str, ca.MX], rho: ca.MX) -> tuple[ca.MX, ca.MX, ca.MX]:
    """Whole-section axial, tangential force (eqs. 37-38) and the pitching moment (module docstring)."""
    qcl = 0.5 * rho * ind["w2"] * rot.chord * rot.length
    f_axial = qcl * ind["cn"]
    f_tangential = qcl * ind["ct"]
    if rot.paper_moment:
        m_pitch = qcl * (ind["cm"] * rot.chord + rot.y_G * ind["cn"] - (rot.z_G - rot.z_a) * ind["ct"])  # eq. 39
    else:
        c_normal = ind["cl"] * ca.cos(ind["alpha"]) + ind["cd"] * ca.sin(ind["alpha"])  # normal to the chord
        m_pitch = -qcl * (ind["cm"] * rot.chord + rot.ac_arm * c_normal)
    return f_axial, f_tangential, m_pitch


#: The built BEM Functions by builder, blade, blade count, polars and options: a model's blades
#: share one, and later models of the same blade reuse it (building one costs 10-40 ms).
_BUILT: Cache[ca.Function] = Cache(64)


def _built_once(builder: Callable[..., ca.Function]) -> Callable[..., ca.Function]:
    """``builder`` (one of the section Functions below) built once per blade, polars and options."""
    @functools.wraps(builder)
    def built(blade: BladeParams, n_blades: int, polar: Polars | None = None,
              options: BemOptions | None = None) -> ca.Function:
        polars, opt = _polars(blade, polar), options or BemOptions()
        return _BUILT.get((builder.__name__, blade, int(n_blades), polars, opt),
                          lambda: builder(blade, n_blades, polars, opt))
    return built


def _symbols(n: int) -> tuple[ca.MX, ca.MX, ca.MX, ca.MX]:
    return ca.MX.sym("v_axial", n), ca.MX.sym("v_tangential", n), ca.MX.sym("pitch", n), ca.MX.sym("rho")


@_built_once
def section_residual(blade: BladeParams, n_blades: int, polar: Polars | None = None,
                     options: BemOptions | None = None) -> ca.Function:
    """Ning's residual with phi as a free variable, for DAE/NLP formulations (phi algebraic).

    Returns
    -------
    ca.Function
        ``bem_residual(phi[rad], v_axial[m/s], v_tangential[m/s], pitch[rad]) -> residual[-]``, all
        (n_sections,). The residual is Ning's, multiplied by v_tangential / |v| so that it is finite
        for a parked rotor; its roots are the BEM solutions.
    """
    rot, polars, opt = _setup(blade, n_blades, polar, options)
    phi = ca.MX.sym("phi", rot.n)
    vx, vy, pitch, _ = _symbols(rot.n)
    ind = _induction(rot, polars, opt, hub_loss_active(blade, opt), phi, vx, vy, pitch + rot.twist)
    return ca.Function("bem_residual", [phi, vx, vy, pitch], [ind["residual"]],
                       ["phi", "v_axial", "v_tangential", "pitch"], ["residual"])


@_built_once
def section_loads(blade: BladeParams, n_blades: int, polar: Polars | None = None,
                  options: BemOptions | None = None) -> ca.Function:
    """Section loads for a given phi (the companion of :func:`section_residual`).

    Returns
    -------
    ca.Function
        ``bem_loads(phi, v_axial, v_tangential, pitch, rho) -> (f_axial[N], f_tangential[N],
        m_pitch[N m], a, a_prime, alpha[rad])``, vectors over sections, rho scalar (kg/m^3).
    """
    rot, polars, opt = _setup(blade, n_blades, polar, options)
    phi = ca.MX.sym("phi", rot.n)
    vx, vy, pitch, rho = _symbols(rot.n)
    ind = _induction(rot, polars, opt, hub_loss_active(blade, opt), phi, vx, vy, pitch + rot.twist)
    fa, ft, mp = _loads(rot, ind, rho)
    return ca.Function("bem_loads", [phi, vx, vy, pitch, rho], [fa, ft, mp, ind["a"], ind["a_prime"], ind["alpha"]],
                       ["phi", "v_axial", "v_tangential", "pitch", "rho"],
                       ["f_axial", "f_tangential", "m_pitch", "a", "a_prime", "alpha"])


def induced_loads(blade: BladeParams, n_blades: int, polar: Polars | None = None, stall: bool = False) -> ca.Function:
    """Section loads at given induced velocities, the loads of the dynamic inflow and stall models.

    The relative velocity is (v_axial - w_axial, v_tangential + w_tangential), with the induced
    velocities w = (a v_axial, a' v_tangential) of the BEM (quasi-steady) or of a dynamic inflow
    model; phi = atan2 of its components (eq. 33), alpha = phi - theta (eq. 34), loads eqs. 37-39.
    With ``stall``, the lift is Øye's c_l = c_l,st + (f - f_s) (c_l,inv - c_l,fs) at the separation
    point ``f`` (:mod:`~wecs_ocp.model.aero.dynamic_stall`); at f = f_s(alpha) it is the static polar.

    Returns
    -------
    ca.Function
        ``induced_loads(v_axial[m/s], v_tangential[m/s], pitch[rad], rho[kg/m^3], w_axial[m/s],
        w_tangential[m/s], f[-]) -> (f_axial[N], f_tangential[N], m_pitch[N m], phi[rad], alpha[rad],
        cl[-], f_s[-], v_rel[m/s])``, vectors over sections (``f`` and ``f_s`` unused and 1 without stall).
    """
    from .dynamic_stall import dynamic_lift, stall_terms
    rot, polars, _ = _setup(blade, n_blades, polar, None)
    vx, vy, pitch, rho = _symbols(rot.n)
    w_ax, w_t, f = ca.MX.sym("w_axial", rot.n), ca.MX.sym("w_tangential", rot.n), ca.MX.sym("f", rot.n)
    v_ax, v_t = vx - w_ax, vy + w_t
    phi = ca.atan2(v_ax, v_t)  # eq. 33
    alpha = phi - (pitch + rot.twist)  # eq. 34
    cl, cd, cm = _coefficients(polars, alpha)
    f_s = ca.MX(ca.DM.ones(rot.n))
    if stall:
        f_s, d_cl = stall_terms(polars, alpha)
        cl = dynamic_lift(cl, f, f_s, d_cl)
    s, c = ca.sin(phi), ca.cos(phi)
    w2 = v_ax**2 + v_t**2
    ind = {"w2": w2, "cn": cl * c + cd * s, "ct": cl * s - cd * c, "cm": cm, "cl": cl, "cd": cd, "alpha": alpha}
    fa, ft, mp = _loads(rot, ind, rho)
    return ca.Function("induced_loads", [vx, vy, pitch, rho, w_ax, w_t, f], [fa, ft, mp, phi, alpha, cl, f_s, ca.sqrt(w2)],
                       ["v_axial", "v_tangential", "pitch", "rho", "w_axial", "w_tangential", "f"],
                       ["f_axial", "f_tangential", "m_pitch", "phi", "alpha", "cl", "f_s", "v_rel"])


@_built_once
def section_bem(blade: BladeParams, n_blades: int, polar: Polars | None = None,
                options: BemOptions | None = None) -> ca.Function:
    """The solved section BEM as one CasADi Function (MX, with a rootfinder node).

    Parameters
    ----------
    blade : BladeParams
        Sections (radius, chord, twist, length, offsets z_a, y_G, z_G).
    n_blades : int
        Number of blades (local solidity, Prandtl losses).
    polar : Polar or sequence of Polar, optional
        One airfoil table for every section, or one per section; default the blade's own
        (:func:`~wecs_ocp.model.aero.polar.section_polars`: ``airfoil``, or the per-section blends).
    options : BemOptions, optional
        Default ``BemOptions()``.

    Returns
    -------
    ca.Function
        ``section_bem(v_axial[m/s], v_tangential[m/s], pitch[rad], rho[kg/m^3]) -> (f_axial[N],
        f_tangential[N], m_pitch[N m], a, a_prime, phi[rad], alpha[rad], cl, cd, residual, bracketed)``;
        vectors (n_sections,), rho scalar. ``pitch`` is collective pitch plus torsion (the twist is
        added inside). ``bracketed`` is 1 where a sign change of the residual was found, 0 where
        the BEM equations have no solution on any bracket; ``residual`` is the residual at the
        returned phi. The numeric wrappers raise :class:`AeroError` on either; inside a DAE the
        caller may monitor them. Evaluate with MX or numbers, not SX (rootfinder).
    """
    rot, polars, opt = _setup(blade, n_blades, polar, options)
    hub = hub_loss_active(blade, opt)
    vx, vy, pitch, rho = _symbols(rot.n)
    theta = pitch + rot.twist
    phi_s, p_s = ca.MX.sym("phi", rot.n), ca.MX.sym("p", 3 * rot.n)
    core = ca.Function("bem_core", [phi_s, p_s],
                       [_induction(rot, polars, opt, hub, phi_s, p_s[:rot.n], p_s[rot.n:2 * rot.n],
                                   p_s[2 * rot.n:])["residual"]])
    p = ca.vertcat(vx, vy, theta)
    ones = ca.DM.ones(rot.n)

    def res(x: ca.MX) -> ca.MX:
        return core(x, p)

    r_e, r_90, r_n45, r_ne, r_180 = (res(v * ones) for v in (_EPS, math.pi / 2, -math.pi / 4, -_EPS, math.pi - _EPS))
    b1 = r_e * r_90 <= 0  # windmill / momentum states (Ning's standard bracket)
    # an even number of roots in (0, 90 deg] (pure momentum near phi = 0): the highest sign change of a scan
    grid = [_EPS, *np.geomspace(1e-3, math.pi / 2, _N_SCAN)]  # dense near phi = 0, where the dip is
    vals = [r_e, *(res(float(g) * ones) for g in grid[1:-1]), r_90]
    b1s = ca.DM.zeros(rot.n)
    lo_s, hi_s, f_s = _EPS * ones, math.pi / 2 * ones, r_e
    for j in range(1, len(grid)):
        change = vals[j - 1] * vals[j] <= 0
        lo_s = ca.if_else(change, float(grid[j - 1]) * ones, lo_s)
        hi_s = ca.if_else(change, float(grid[j]) * ones, hi_s)
        f_s = ca.if_else(change, vals[j - 1], f_s)
        b1s = ca.logic_or(b1s, change)
    b2 = ca.logic_and(r_n45 < 0, r_ne > 0)  # propeller brake
    b3 = r_90 * r_180 <= 0
    lo = ca.if_else(b1, _EPS * ones, ca.if_else(b1s, lo_s, ca.if_else(b2, -math.pi / 4 * ones, math.pi / 2 * ones)))
    hi = ca.if_else(b1, math.pi / 2 * ones, ca.if_else(b1s, hi_s, ca.if_else(b2, -_EPS * ones,
                                                                                  (math.pi - _EPS) * ones)))
    f_lo = ca.if_else(b1, r_e, ca.if_else(b1s, f_s, ca.if_else(b2, r_n45, r_90)))
    for _ in range(opt.n_bisect):
        mid = 0.5 * (lo + hi)
        f_mid = res(mid)
        same = f_mid * f_lo > 0
        lo = ca.if_else(same, mid, lo)
        f_lo = ca.if_else(same, f_mid, f_lo)
        hi = ca.if_else(same, hi, mid)
    guess = 0.5 * (lo + hi)
    rf = ca.rootfinder("bem_phi", "fast_newton", core, {"abstol": opt.tol, "max_iter": 20, "error_on_fail": False})
    phi = rf(guess, p)
    ind = _induction(rot, polars, opt, hub, phi, vx, vy, theta)
    fa, ft, mp = _loads(rot, ind, rho)
    bracketed = ca.logic_or(ca.logic_or(ca.logic_or(b1, b1s), b2), b3)
    return ca.Function("section_bem", [vx, vy, pitch, rho],
                       [fa, ft, mp, ind["a"], ind["a_prime"], phi, ind["alpha"], ind["cl"], ind["cd"],
                        ind["residual"], bracketed],
                       ["v_axial", "v_tangential", "pitch", "rho"],
                       ["f_axial", "f_tangential", "m_pitch", "a", "a_prime", "phi", "alpha", "cl", "cd",
                        "residual", "bracketed"])


def _setup(blade: BladeParams, n_blades: int, polar: Polars | None,
           options: BemOptions | None) -> tuple[_Rotor, tuple[Polar, ...], BemOptions]:
    return _Rotor.of(blade, n_blades), _polars(blade, polar), options or BemOptions()


def _polars(blade: BladeParams, polar: Polars | None) -> tuple[Polar, ...]:
    """The polar of each section: the blade's (:func:`section_polars`), one given for all, or one per section."""
    n = blade.n_sections
    if polar is None:
        return section_polars(blade)
    if isinstance(polar, Polar):
        return (polar,) * n
    out = tuple(polar)
    if len(out) != n or not all(isinstance(p, Polar) for p in out):
        raise ParameterError(f"polar: {len(out)} entries for {n} sections; expected one Polar, or one Polar per section")
    return out


_DEFAULT_POLAR: Cache[Polar] = Cache(1)


def default_polar() -> Polar:
    """The shipped NACA 4415 polar (read once)."""
    return _DEFAULT_POLAR.get((), load_polar)


# ---- numeric wrappers ---------------------------------------------------------------------------

@dataclass(frozen=True)
class SectionSolution:
    """Solved BEM per operating point and section, arrays (n_points, n_sections), SI.

    f_axial, f_tangential : (N); m_pitch : (N m); a, a_prime, cl, cd : (-); phi, alpha : (rad);
    residual : (-) Ning's scaled residual at phi (fixed-point path: last change of phi, rad).
    """

    f_axial: np.ndarray
    f_tangential: np.ndarray
    m_pitch: np.ndarray
    a: np.ndarray
    a_prime: np.ndarray
    phi: np.ndarray
    alpha: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    residual: np.ndarray


_MAPPED: Cache[ca.Function] = Cache(32)


def _cached_bem(blade: BladeParams, n_blades: int, polars: tuple[Polar, ...], options: BemOptions,
                m: int) -> ca.Function:
    """:func:`section_bem` (itself built once), mapped over ``m`` points."""
    fn = section_bem(blade, n_blades, polars, options)
    return fn if m == 1 else _MAPPED.get((blade, int(n_blades), polars, options, m), lambda: fn.map(m))


def _as_points(v: np.ndarray | float, n: int, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.ndim == 0:
        a = np.full((1, n), float(a))
    elif a.ndim == 1:
        a = a.reshape(1, n) if a.size == n else a.reshape(-1, 1)
    if a.ndim == 2 and a.shape[1] == 1:
        a = a * np.ones((1, n))
    if a.ndim != 2 or a.shape[1] != n:
        raise ParameterError(f"{name}: shape {np.shape(v)} does not broadcast to (n_points, {n} sections)")
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"{name}: non-finite values; expected finite numbers")
    return a


def solve_sections(blade: BladeParams, n_blades: int, v_axial: np.ndarray | float, v_tangential: np.ndarray | float,
                   pitch: np.ndarray | float, rho: float, polar: Polars | None = None,
                   options: BemOptions | None = None) -> SectionSolution:
    """Solve the section BEM at numeric operating points (numpy in, numpy out).

    Parameters
    ----------
    v_axial, v_tangential : array (m/s)
        Scalars, (n_sections,), (n_points,) or (n_points, n_sections); see the module conventions.
    pitch : array (rad)
        Collective pitch plus torsion, same shapes; the twist is added inside.
    rho : float (kg/m^3)
        Air density.

    Raises
    ------
    AeroError
        Where the BEM equations have no solution on Ning's brackets, or the rootfinder did not
        reach |residual| < 1e-10; the message names the point, the section and the inputs.
    ParameterError
        Ill-shaped or non-positive axial inflow, negative tangential speed.
    """
    rot, polars, opt = _setup(blade, n_blades, polar, options)
    n = rot.n
    vx, vy, th = (_as_points(v, n, name) for v, name in ((v_axial, "v_axial"), (v_tangential, "v_tangential"),
                                                          (pitch, "pitch")))
    m = max(vx.shape[0], vy.shape[0], th.shape[0])
    try:
        vx, vy, th = (np.broadcast_to(v, (m, n)) for v in (vx, vy, th))
    except ValueError:
        raise ParameterError(f"operating points do not broadcast: {vx.shape}, {vy.shape}, {th.shape}") from None
    if np.any(vx <= 0):
        raise ParameterError("v_axial must be > 0 (wind through the rotor from upwind); got min "
                             f"{vx.min():.4g} m/s. Reverse flow is outside this BEM")
    if np.any(vy < 0):
        raise ParameterError(f"v_tangential must be >= 0 (rotor turning forward or parked); got min {vy.min():.4g} m/s")
    if not (math.isfinite(rho) and rho > 0):
        raise ParameterError(f"rho must be a positive air density (kg/m^3), got {rho}")
    fn = _cached_bem(blade, n_blades, polars, opt, m)
    out = fn(vx.T, vy.T, th.T, rho)
    arr = [np.array(o).T.reshape(m, n) for o in out]
    sol = SectionSolution(*arr[:10])
    bad = (arr[10] < 0.5) | ~(np.abs(sol.residual) < RESIDUAL_TOL)
    if np.any(bad):
        i, j = (int(v[0]) for v in np.nonzero(bad))
        why = "no sign change of the BEM residual on any bracket" if arr[10][i, j] < 0.5 else \
            f"the rootfinder stopped at |residual| = {abs(sol.residual[i, j]):.3g}"
        raise AeroError(f"BEM has no solution at point {i}, section {j}: v_axial = {vx[i, j]:.4g} m/s, "
                        f"v_tangential = {vy[i, j]:.4g} m/s, pitch = {math.degrees(th[i, j]):.3f} deg ({why}); "
                        "try another high_induction correction or check the operating point")
    return sol


def paper_fixed_point(blade: BladeParams, n_blades: int, v_axial: np.ndarray | float,
                      v_tangential: np.ndarray | float, pitch: np.ndarray | float, rho: float,
                      polar: Polars | None = None, options: BemOptions | None = None, *, relax: float = 0.3,
                      max_iter: int = 2000, tol: float = 1e-10) -> SectionSolution:
    """The paper's fixed-point iteration on a, a' (eqs. 30-36), a numpy reference path.

    Initial guess eq. 32 (Manwell's small-angle estimate), then phi (eq. 33), alpha (eq. 34),
    new a, a' (eqs. 35-36, with the same loss and high-induction options as the Ning path),
    under-relaxed by ``relax``, until phi changes by less than ``tol`` (rad). Windmill states only.

    Raises
    ------
    AeroError
        If the iteration does not converge in ``max_iter`` steps (it does not, e.g., in the
        propeller-brake and deep-stall states, which is why Ning's method is the default).
    """
    rot, polars, opt = _setup(blade, n_blades, polar, options)
    n = rot.n
    vx, vy, th = (_as_points(v, n, name) for v, name in ((v_axial, "v_axial"), (v_tangential, "v_tangential"),
                                                          (pitch, "pitch")))
    m = max(vx.shape[0], vy.shape[0], th.shape[0])
    vx, vy, th = (np.broadcast_to(v, (m, n)).astype(float) for v in (vx, vy, th))
    if np.any(vx <= 0) or np.any(vy <= 0):
        raise ParameterError("paper_fixed_point needs v_axial > 0 and v_tangential > 0 (a turning rotor)")
    phi_s = ca.MX.sym("phi", n)
    vxs, vys, ths, rhos = _symbols(n)
    ind = _induction(rot, polars, opt, hub_loss_active(blade, opt), phi_s, vxs, vys, ths + rot.twist)
    fa, ft, mp = _loads(rot, ind, rhos)
    step = ca.Function("fp", [phi_s, vxs, vys, ths, rhos], [ind["a"], ind["a_prime"], fa, ft, mp, ind["alpha"],
                                                             ind["cl"], ind["cd"], ind["residual"]]).map(m)
    sigma = np.asarray(rot.sigma).ravel()
    lam_r = vy / vx
    beta = th + np.asarray(rot.twist).ravel()
    arg = 4 - 4 * math.pi * lam_r * sigma + math.pi * lam_r**2 * sigma * (8 * beta + math.pi * sigma)
    a = np.clip(0.25 * (2 + math.pi * lam_r * sigma - np.sqrt(np.maximum(arg, 0.0))), 0.0, 0.5)  # eq. 32
    ap = np.zeros_like(a)
    phi = np.arctan2(vx * (1 - a), vy * (1 + ap))
    change = np.inf
    for _ in range(max_iter):
        out = step(phi.T, vx.T, vy.T, th.T, rho)
        a_new, ap_new = np.array(out[0]).T, np.array(out[1]).T  # eqs. 35-36
        a = (1 - relax) * a + relax * a_new
        ap = (1 - relax) * ap + relax * ap_new
        phi_new = np.arctan2(vx * (1 - a), vy * (1 + ap))  # eq. 33
        change = float(np.max(np.abs(phi_new - phi)))
        phi = phi_new
        if change < tol:
            break
    else:
        raise AeroError(f"the paper's fixed-point iteration (eqs. 30-36) did not converge in {max_iter} steps "
                        f"(last change of phi {change:.3g} rad); use the default Ning solver")
    out = [np.array(o).T for o in step(phi.T, vx.T, vy.T, th.T, rho)]
    return SectionSolution(f_axial=out[2], f_tangential=out[3], m_pitch=out[4], a=out[0], a_prime=out[1], phi=phi,
                           alpha=out[5], cl=out[6], cd=out[7], residual=np.full_like(phi, change))
