"""Drivetrain: main shaft, three-stage gearbox and high-speed shaft (paper §2.2.4, Figs. 20-25).

Two fidelities with the same ports, so that either is a drop-in for the other:

* :func:`drivetrain` (``flexible=True``, default): the planetary stage of Figs. 21-22 (carrier,
  sun, elastically held ring and ``n_planets`` planets, sun-planet and ring-planet meshes as
  spring-dampers along the line of action, eqs. 20-23), the two parallel stages of Fig. 23
  (mesh compliance K1, D1, K2, D2 and stage-shaft compliance Kst1, Dst1, Kst2, Dst2), the main
  shaft (Kms, Dms) and the high-speed shaft (Khs, Dhs): Fig. 24.
* :func:`rigid_gearbox` (or ``drivetrain(flexible=False)``), the quasi-static gearbox: one
  transformer of ratio 60 with the gear bodies lumped into one inertia on its high-speed side,
  between the two compliant shafts (the shafts give the ports their causality). Its low-speed
  spring carries the series stiffness of the main shaft and all gearbox compliances (static
  condensation), so the first torsion mode is kept and the 0.8-3 kHz mesh modes are not: the
  meshes and the ring sit at their static deflection under the transmitted torque
  (:func:`static_deflections`), and ``gearbox_vibration`` is the ring's static displacement.

Layout (Fig. 20): rotor -- main shaft -- carrier; sun -- stage-1 shaft -- gear 1 (z1 = 70);
gear 1 meshes gear 2 (z2 = 20); gear 2 -- stage-2 shaft -- gear 3 (z3 = 51); gear 3 meshes
gear 4 (z4 = 17); gear 4 -- high-speed shaft -- generator. The ring is tied to the housing by the
spring-damper (Krg, Drg); its displacement ``gearbox_vibration = r_b,ring * theta_ring`` (m) is
the paper's "gearbox vibration" (Fig. 42).

Sign conventions. Carrier, sun and ring angles are positive in the rotor's direction of
rotation. Each parallel-stage shaft's angle is counted positive in its own running direction
(external meshes reverse the sense twice, so gear 4 and the generator turn with the rotor).
The planet coordinate is its absolute spin, positive in the rotor's sense; the paper's
relative spin omega_p of eqs. 20 and 22 is ``omega_carrier - omega_planet``.

Base radii (a gap of the paper, see docs/paper.md): ``r_b = m z cos(alpha) / 2`` with the
turbine file's module (planetary 10 mm, parallel 6 mm and 5 mm) and pressure angle (20 deg).
The mesh stiffnesses in N/m act along the line of action at these radii. The ratio of the
stage does not depend on the module (radii of a mesh scale with the teeth).

Every spring ``j`` has a deflection rate that is a linear combination of the body speeds and
port speeds, ``d_j' = G_j . w``; its force (or torque) is ``F_j = K_j d_j + D_j d_j'``; the bodies
obey ``J w' = -G^T F`` and the port efforts are ``+G_port^T F``. This keeps the power balance
exact by construction: dH/dt = sum(port power) - sum(D_j d_j'^2).

The six planet mesh deflections have rank four (the planetary's rolling motion leaves them
all zero), so the states are ``delta_sp_k`` for every planet and ``delta_rp_1``; the other
ring-planet deflections follow from ``delta_sp_k - delta_rp_k = delta_sp_1 - delta_rp_1`` (both
sides equal r_s(theta_s - theta_c) - r_r(theta_c - theta_r), eqs. 20-23).

Ports (both components)
-----------------------
rotor : effort ``torque_rotor`` (N m, output), flow ``omega_rotor`` (rad/s, input).
    The torque acting ON the drivetrain at its rotor end (the main-shaft torque, positive when
    the rotor drives the drivetrain).
generator : effort ``torque_generator`` (N m, output), flow ``omega_generator`` (rad/s, input).
    The torque acting ON the drivetrain at its generator end (minus the high-speed-shaft
    torque: negative when the drivetrain drives the generator).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ...parameters import GearboxParams, Turbine
from ..component import Component, Port, Signal, make_component


def base_radii(gb: GearboxParams) -> dict[str, float]:
    """Base-circle radii ``r_b = m z cos(alpha) / 2`` of every gear (m).

    Returns
    -------
    dict
        Keys ``sun``, ``planet``, ``ring``, ``gear1`` .. ``gear4``.
    """
    c = np.cos(gb.pressure_angle)
    m_pl, (m1, m2) = gb.module_planetary, gb.module_parallel
    z1, z2, z3, z4 = (int(z) for z in gb.z_gears)
    return {
        "sun": m_pl * gb.z_sun * c / 2, "planet": m_pl * gb.z_planet * c / 2, "ring": m_pl * gb.z_ring * c / 2,
        "gear1": m1 * z1 * c / 2, "gear2": m1 * z2 * c / 2, "gear3": m2 * z3 * c / 2, "gear4": m2 * z4 * c / 2,
    }


def teeth_ratio(gb: GearboxParams) -> float:
    """Speed ratio from the teeth alone, ``(1 + z_r/z_s)(z1/z2)(z3/z4)`` (-); 60 for the paper."""
    z1, z2, z3, z4 = (int(z) for z in gb.z_gears)
    return (1 + gb.z_ring / gb.z_sun) * (z1 / z2) * (z3 / z4)


@dataclass(frozen=True)
class _Spring:
    """A spring-damper of the network: name, stiffness K, damping D, unit of its deflection,
    the row of G (coefficients of the body speeds, then of the two port speeds)."""

    name: str
    K: float
    D: float
    unit: str
    row: np.ndarray


def _flexible_network(t: Turbine) -> tuple[list[str], np.ndarray, list[_Spring]]:
    """Bodies (names, inertias) and springs of the flexible drivetrain."""
    gb, sh = t.gearbox, t.shafts
    r = base_radii(gb)
    n = gb.n_planets
    bodies = ["carrier", *[f"planet{k + 1}" for k in range(n)], "sun", "ring",
              "gear1", "gear2", "gear3", "gear4"]
    inertia = np.array([gb.J_carrier, *[gb.J_planet] * n, gb.J_sun, gb.J_ring, *gb.J_gears])
    col = {b: i for i, b in enumerate(bodies)}
    col.update(rotor=len(bodies), generator=len(bodies) + 1)

    def row(**coef: float) -> np.ndarray:
        g = np.zeros(len(col))
        for key, v in coef.items():
            g[col[key]] = v
        return g

    rs, rp, rr = r["sun"], r["planet"], r["ring"]
    springs = [_Spring("main_shaft", sh.K_ms, sh.D_ms, "rad", row(rotor=1.0, carrier=-1.0))]
    for k in range(n):
        p = f"planet{k + 1}"
        # eqs. 22-23: V_sB - V_pB = r_s w_s - r_p w_p,rel - r_s w_c with w_p,rel = w_c - w_planet
        springs.append(_Spring(f"sun_planet{k + 1}", gb.K_sun_planet, gb.D_sun_planet, "m",
                               row(sun=rs, carrier=-(rs + rp), **{p: rp})))
    for k in range(n):
        p = f"planet{k + 1}"
        # eqs. 20-21: V_pA - V_rA = -r_p w_p,rel + r_r w_c - r_r w_r
        springs.append(_Spring(f"ring_planet{k + 1}", gb.K_ring_planet, gb.D_ring_planet, "m",
                               row(carrier=rr - rp, ring=-rr, **{p: rp})))
    r1, r2, r3, r4 = r["gear1"], r["gear2"], r["gear3"], r["gear4"]
    springs += [
        _Spring("ring_housing", gb.K_ring_housing, gb.D_ring_housing, "m", row(ring=rr)),
        _Spring("stage1_shaft", gb.K_stage_shaft[0], gb.D_stage_shaft[0], "rad", row(sun=1.0, gear1=-1.0)),
        _Spring("stage1_mesh", gb.K_mesh[0], gb.D_mesh[0], "m", row(gear1=r1, gear2=-r2)),
        _Spring("stage2_shaft", gb.K_stage_shaft[1], gb.D_stage_shaft[1], "rad", row(gear2=1.0, gear3=-1.0)),
        _Spring("stage2_mesh", gb.K_mesh[1], gb.D_mesh[1], "m", row(gear3=r3, gear4=-r4)),
        _Spring("high_speed_shaft", sh.K_hs, sh.D_hs, "rad", row(gear4=1.0, generator=-1.0)),
    ]
    return bodies, inertia, springs


def _static_condensation(t: Turbine) -> tuple[float, dict[str, float]]:
    """The flexible network's statics with gear 4 held and the rotor end turned by one radian.

    Static condensation of the stiffness matrix S = G' diag(K) G onto the rotor end: the bodies
    take q_b = -S_bb^-1 S_br, every spring the deflection G [q_b; 1]. Returns the series stiffness
    referred to the LSS (N m/rad) and each spring's deflection per radian of LSS twist (m/rad or
    rad/rad), the high-speed shaft excluded.
    """
    bodies, _, springs = _flexible_network(t)
    keep = [i for i, b in enumerate(bodies) if b != "gear4"] + [len(bodies)]  # bodies and the rotor end
    springs = [s for s in springs if s.name != "high_speed_shaft"]
    G = np.array([s.row for s in springs])[:, keep]
    S = G.T @ np.diag([s.K for s in springs]) @ G
    b, r = slice(0, len(keep) - 1), len(keep) - 1
    q_b = -np.linalg.solve(S[b, b], S[b, r])
    deflection = G @ np.append(q_b, 1.0)
    stiffness = float(S[r, r] + S[r, b] @ q_b)
    return stiffness, {s.name: float(d) for s, d in zip(springs, deflection, strict=True)}


def equivalent_lss_stiffness(t: Turbine) -> float:
    """Static torsional stiffness from the rotor end to gear 4 held fixed, referred to the LSS (N m/rad).

    The main shaft, the planetary meshes, the ring-housing joint, the parallel meshes and the
    stage shafts in series (static condensation of the flexible network's stiffness matrix).
    """
    return _static_condensation(t)[0]


def static_deflections(t: Turbine) -> dict[str, float]:
    """Each spring's static deflection per radian of LSS twist (rotor end to gear 4), by name.

    The quasi-static gearbox's mesh, ring and stage-shaft deflections: at a twist theta of its
    low-speed spring (torque K_eq theta) the flexible network, held static, has these times theta.
    """
    return _static_condensation(t)[1]


def _rigid_network(t: Turbine) -> tuple[list[str], np.ndarray, list[_Spring]]:
    """One lumped gear body on the high-speed side between the two shafts.

    The low-speed spring is the series stiffness of the main shaft and every gearbox compliance
    (:func:`equivalent_lss_stiffness`), so that the reduced model keeps the first torsion mode.
    """
    sh = t.shafts
    return (["gearbox"], np.array([lumped_inertia(t)]),
            [_Spring("main_shaft", equivalent_lss_stiffness(t), sh.D_ms, "rad",
                     np.array([-1.0 / teeth_ratio(t.gearbox), 1.0, 0.0])),
             _Spring("high_speed_shaft", sh.K_hs, sh.D_hs, "rad", np.array([1.0, 0.0, -1.0]))])


def kinematic_speeds(t: Turbine, omega_rotor: float) -> dict[str, float]:
    """Speed of every gear body when the gearbox turns rigidly (ring held) (rad/s).

    Follows eqs. 20-23 with zero mesh deflection rates; keys as the flexible bodies.
    """
    gb = t.gearbox
    r = base_radii(gb)
    z1, z2, z3, z4 = (int(z) for z in gb.z_gears)
    w_c = omega_rotor
    w_s = (1 + gb.z_ring / gb.z_sun) * w_c
    # ring-planet rate zero with the ring held: r_p w_planet = -(r_r - r_p) w_c
    w_p = -(r["ring"] - r["planet"]) / r["planet"] * w_c
    w2 = w_s * z1 / z2
    out = {"carrier": w_c, "sun": w_s, "ring": 0.0, "gear1": w_s, "gear2": w2, "gear3": w2, "gear4": w2 * z3 / z4}
    out.update({f"planet{k + 1}": w_p for k in range(gb.n_planets)})
    return out


def lumped_inertia(t: Turbine) -> float:
    """Inertia of all gear bodies referred to the high-speed side, sum J_i (w_i / w_4)^2 (kg m^2)."""
    gb = t.gearbox
    w = kinematic_speeds(t, 1.0)
    J = {"carrier": gb.J_carrier, "sun": gb.J_sun, "ring": gb.J_ring,
         **{f"gear{i + 1}": gb.J_gears[i] for i in range(4)},
         **{f"planet{k + 1}": gb.J_planet for k in range(gb.n_planets)}}
    return float(sum(J[b] * (w[b] / w["gear4"]) ** 2 for b in J))


def drivetrain(turbine: Turbine, *, flexible: bool = True, name: str = "drivetrain") -> Component:
    """The drivetrain between the rotor and the generator, as a :class:`Component`.

    Parameters
    ----------
    turbine : Turbine
        Uses ``turbine.shafts`` and ``turbine.gearbox``.
    flexible : bool
        True: the full gearbox of Fig. 24; False: the rigid transformer of :func:`rigid_gearbox`.
    name : str
        Component name (prefix of its variables).

    Returns
    -------
    Component
        States (flexible): ``theta_main_shaft`` (rad, twist), ``omega_<body>`` (rad/s) for
        carrier, planets, sun, ring, gear1..gear4, and the deflections of the independent
        springs: ``delta_sun_planet<k>``, ``delta_ring_planet1``, ``delta_ring_housing``,
        ``delta_stage1_mesh``, ``delta_stage2_mesh`` (m), ``theta_stage1_shaft``,
        ``theta_stage2_shaft``, ``theta_high_speed_shaft`` (rad). Rigid: ``theta_main_shaft``,
        ``omega_gearbox`` (rad/s, high-speed side), ``theta_high_speed_shaft``.
        Outputs: ``torque_rotor``, ``torque_generator`` (N m, port efforts, see module
        docstring), ``lss_torque``, ``hss_torque`` (N m, shaft torques, positive when power flows
        from rotor to generator), ``gearbox_vibration`` (m, ring-housing joint; its static
        displacement if rigid).
        ``meta``: ``springs`` (name -> (K, D, unit)), ``deflections`` (Function x -> the deflection
        of every spring, in the order of ``springs``), ``bodies`` (name -> inertia), ``ratio``,
        ``flexible``.
    """
    bodies, inertia, springs = (_flexible_network if flexible else _rigid_network)(turbine)
    nb = len(bodies)
    G = np.array([s.row for s in springs])
    # independent spring deflections: all but the ring-planet meshes of planets 2..n
    dependent = [j for j, s in enumerate(springs) if s.name.startswith("ring_planet") and s.name != "ring_planet1"]
    independent = [j for j in range(len(springs)) if j not in dependent]

    def state_name(s: _Spring) -> str:
        return ("theta_" if s.unit == "rad" else "delta_") + s.name

    states = [Signal(state_name(springs[j]), springs[j].unit, f"deflection of {springs[j].name}", family="drivetrain")
              for j in independent]
    states += [Signal(f"omega_{b}", "rad/s", f"speed of the {b}", family="drivetrain") for b in bodies]
    x = ca.SX.sym("x", len(states))
    u = ca.SX.sym("u", 2)
    d_ind = x[:len(independent)]
    w_bodies = x[len(independent):]
    w = ca.vertcat(w_bodies, u)

    d = [None] * len(springs)
    for i, j in enumerate(independent):
        d[j] = d_ind[i]
    idx = {s.name: j for j, s in enumerate(springs)}
    for j in dependent:
        k = springs[j].name.removeprefix("ring_planet")
        # delta_rp_k = delta_sp_k - delta_sp_1 + delta_rp_1 (module docstring)
        d[j] = d[idx[f"sun_planet{k}"]] - d[idx["sun_planet1"]] + d[idx["ring_planet1"]]
    d_all = ca.vertcat(*d)
    rate = ca.mtimes(ca.DM(G), w)
    K = ca.DM([s.K for s in springs])
    D = ca.DM([s.D for s in springs])
    F = K * d_all + D * rate
    acc = -ca.mtimes(ca.DM(G[:, :nb]).T, F) / ca.DM(inertia)
    ode = ca.vertcat(rate[independent], acc)
    e_ports = ca.mtimes(ca.DM(G[:, nb:]).T, F)
    j_ms, j_hs = idx["main_shaft"], idx["high_speed_shaft"]
    # the quasi-static gearbox: the ring's static deflection under the low-speed spring's twist
    vib = d_all[idx["ring_housing"]] if flexible else static_deflections(turbine)["ring_housing"] * d_all[j_ms]
    y = ca.vertcat(e_ports[0], e_ports[1], F[j_ms], F[j_hs], vib)
    energy = 0.5 * ca.sum1(K * d_all**2) + 0.5 * ca.sum1(ca.DM(inertia) * w_bodies**2)
    dissipation = ca.sum1(D * rate**2)
    return make_component(
        name, states=states, x=x, ode=ode,
        inputs=[Signal("omega_rotor", "rad/s", "rotor (hub) speed at the main shaft's rotor end"),
                Signal("omega_generator", "rad/s", "generator rotor speed at the high-speed shaft's end")],
        u=u,
        outputs=[Signal("torque_rotor", "N*m", "torque ON the drivetrain at its rotor end (= LSS torque)"),
                 Signal("torque_generator", "N*m", "torque ON the drivetrain at its generator end (= -HSS torque)"),
                 Signal("lss_torque", "N*m", "main (low-speed) shaft torque", role="lss_torque"),
                 Signal("hss_torque", "N*m", "high-speed shaft torque", role="hss_torque"),
                 Signal("gearbox_vibration", "m", "ring-housing joint displacement", role="gearbox_vibration")],
        y=y,
        ports=[Port("rotor", "torque_rotor", "omega_rotor", "flow", "main shaft, rotor end"),
               Port("generator", "torque_generator", "omega_generator", "flow", "high-speed shaft, generator end")],
        energy=energy, dissipation=dissipation,
        meta={"springs": {s.name: (s.K, s.D, s.unit) for s in springs},
              "deflections": ca.Function(f"{name}_deflections", [x], [d_all], ["x"], ["d"]),
              "bodies": dict(zip(bodies, inertia.tolist(), strict=True)),
              "ratio": teeth_ratio(turbine.gearbox), "flexible": flexible},
    )


def rigid_gearbox(turbine: Turbine, *, name: str = "drivetrain") -> Component:
    """The reduced drivetrain: transformer of the teeth ratio (60), lumped gear inertia, compliant shafts.

    Same ports and outputs as :func:`drivetrain`; see there.
    """
    return drivetrain(turbine, flexible=False, name=name)
