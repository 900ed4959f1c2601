"""Gearbox and shafts (paper §2.2.4): teeth ratio, Fig. 25 steady ratios, kinematics, power balance."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from wecs_ocp.model.drivetrain.gearbox import (
    base_radii,
    drivetrain,
    equivalent_lss_stiffness,
    lumped_inertia,
    rigid_gearbox,
    teeth_ratio,
)
from wecs_ocp.parameters import load_turbine


@pytest.fixture(scope="module")
def turbine():
    return load_turbine()


def steady(comp, torque_in: float, omega_in: float = 1.0) -> tuple[np.ndarray, float]:
    """Solve ode = 0 with the rotor-end torque imposed; unknowns the states and the generator speed."""
    z = ca.SX.sym("z", comp.x.shape[0] + 1)
    u = ca.vertcat(omega_in, z[-1])
    res = ca.vertcat(ca.substitute(comp.ode, ca.vertcat(comp.x, comp.u), ca.vertcat(z[:-1], u)),
                     ca.substitute(comp.y[0], ca.vertcat(comp.x, comp.u), ca.vertcat(z[:-1], u)) - torque_in)
    f = ca.Function("f", [z], [res, ca.jacobian(res, z)])
    r, J = (np.array(v) for v in f(np.zeros(z.shape[0])))
    sol = -np.linalg.solve(J, r.ravel())  # the drivetrain is linear
    assert np.abs(np.array(f(sol)[0])).max() < 1e-9 * max(1.0, torque_in)
    return sol[:-1], float(sol[-1])


def test_teeth_give_exactly_60(turbine):
    gb = turbine.gearbox
    assert teeth_ratio(gb) == pytest.approx(60.0, rel=1e-14)
    assert gb.z_ring == gb.z_sun + 2 * gb.z_planet  # errata 1: sun 21, planet 39
    r = base_radii(gb)  # the same ratio from the base radii: the module cancels within a mesh
    from_radii = (1 + r["ring"] / r["sun"]) * (r["gear1"] / r["gear2"]) * (r["gear3"] / r["gear4"])
    assert from_radii == pytest.approx(60.0, rel=1e-12)


@pytest.mark.parametrize("flexible", [True, False])
def test_fig25_steady_speed_ratio_and_torque(turbine, flexible):
    """Paper Fig. 25: 60 N m in gives 1 N m out, and the output turns 60 times faster."""
    comp = drivetrain(turbine, flexible=flexible)
    x, w_gen = steady(comp, 60.0, omega_in=1.0)
    y = comp.evaluate(x, u=np.array([1.0, w_gen]))["y"]
    assert w_gen == pytest.approx(60.0, rel=1e-10)
    assert y[comp.index("y", "hss_torque")] == pytest.approx(1.0, rel=1e-9)
    assert y[comp.index("y", "torque_generator")] == pytest.approx(-1.0, rel=1e-9)
    assert y[comp.index("y", "lss_torque")] == pytest.approx(60.0, rel=1e-12)


@pytest.mark.parametrize("flexible", [True, False])
def test_ring_housing_displacement_is_the_ring_reaction(turbine, flexible):
    """Static ring reaction of a planetary with carrier input: T_r = T_c z_r / (z_r + z_s); the
    quasi-static gearbox's (flexible=False) ring displacement is the same, from its one twist."""
    gb = turbine.gearbox
    comp = drivetrain(turbine, flexible=flexible)
    T_c = 140e3
    x, w_gen = steady(comp, T_c)
    vib = comp.evaluate(x, u=np.array([1.0, w_gen]))["y"][comp.index("y", "gearbox_vibration")]
    T_r = T_c * gb.z_ring / (gb.z_ring + gb.z_sun)
    assert vib == pytest.approx(T_r / base_radii(gb)["ring"] / gb.K_ring_housing, rel=1e-9)


def test_dependent_ring_planet_deflections_follow_from_the_angles(turbine):
    """The states keep 11 of the 13 spring deflections; the other two are fixed by kinematics."""
    comp = drivetrain(turbine)
    names = list(comp.meta["springs"])
    bodies = list(comp.meta["bodies"])
    rng = np.random.default_rng(1)
    q = dict(zip([*bodies, "rotor", "generator"], rng.normal(size=len(bodies) + 2), strict=True))
    r = base_radii(turbine.gearbox)
    rs, rp, rr = r["sun"], r["planet"], r["ring"]
    truth = {"main_shaft": q["rotor"] - q["carrier"], "ring_housing": rr * q["ring"],
             "stage1_shaft": q["sun"] - q["gear1"], "stage1_mesh": r["gear1"] * q["gear1"] - r["gear2"] * q["gear2"],
             "stage2_shaft": q["gear2"] - q["gear3"], "stage2_mesh": r["gear3"] * q["gear3"] - r["gear4"] * q["gear4"],
             "high_speed_shaft": q["gear4"] - q["generator"]}
    for k in range(1, turbine.gearbox.n_planets + 1):
        w_rel = q["carrier"] - q[f"planet{k}"]  # the paper's relative planet rotation
        truth[f"sun_planet{k}"] = rs * q["sun"] - rp * w_rel - rs * q["carrier"]  # eqs. 22-23
        truth[f"ring_planet{k}"] = -rp * w_rel + rr * q["carrier"] - rr * q["ring"]  # eqs. 20-21
    x = np.zeros(comp.x.shape[0])
    for i, s in enumerate(comp.states):
        for prefix in ("theta_", "delta_"):
            if s.name.startswith(prefix):
                x[i] = truth[s.name.removeprefix(prefix)]
    d = np.array(comp.meta["deflections"](x)).ravel()
    np.testing.assert_allclose(d, [truth[n] for n in names], rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("flexible", [True, False])
def test_power_balance_on_random_states(turbine, flexible):
    comp = drivetrain(turbine, flexible=flexible)
    bal = comp.balance_function
    rng = np.random.default_rng(7)
    for _ in range(20):
        x = rng.normal(size=comp.x.shape[0]) * np.where([s.unit == "m" for s in comp.states], 1e-5, 1.0)
        u = rng.normal(size=2) * 100
        dH, ports, mod, diss = (float(v) for v in bal(x, [], u, np.zeros(2)))
        assert diss >= 0.0
        assert abs(dH - (ports + mod - diss)) <= 1e-9 * max(abs(dH), abs(ports), abs(diss))


def test_rigid_gearbox_is_a_drop_in(turbine):
    flex, rigid = drivetrain(turbine), rigid_gearbox(turbine)
    assert [p for p in flex.ports] == [p for p in rigid.ports]
    assert [s.name for s in flex.outputs] == [s.name for s in rigid.outputs]
    J = rigid.meta["bodies"]["gearbox"]
    assert J == pytest.approx(lumped_inertia(turbine))
    # the main-shaft spring of the rigid model is the series stiffness; it is softer than K_ms alone
    assert rigid.meta["springs"]["main_shaft"][0] == pytest.approx(equivalent_lss_stiffness(turbine))
    assert equivalent_lss_stiffness(turbine) < turbine.shafts.K_ms
