"""studies/aero_damping.py: the table it writes, the flap modes' aerodynamic damping against the
section-integral (Lock-number) estimate, and the edge modes' damping on khaouch2016_consistent."""
import dataclasses
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from wecs_ocp import load_turbine
from wecs_ocp.model.aero.bem import solve_sections
from wecs_ocp.model.structure.beam import classical_matrices
from wecs_ocp.model.structure.blade import blade_modes, blade_structure

STUDY = Path(__file__).parents[1] / "studies" / "aero_damping.py"
KEYS = {"turbine", "wind_m_s", "rotor_speed_rpm", "pitch_deg", "mode", "frequency_hz", "damping_ratio", "log_decrement",
        "decay_rate_1_s", "rotor_speed_structural_rpm", "frequency_structural_hz", "damping_ratio_structural",
        "log_decrement_structural", "decay_rate_structural_1_s", "damping_ratio_aero", "log_decrement_aero",
        "decay_rate_aero_1_s", "mac"}


@pytest.fixture(scope="module")
def study():
    spec = importlib.util.spec_from_file_location("aero_damping", STUDY)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_one_turbine_one_wind_gives_the_json_keys(study, tmp_path, capsys):
    """khaouch2016_consistent at 13 m/s: every mode family but the 1st drivetrain torsion's aerodynamic
    part is in the table; the log decrement is 2 pi zeta / sqrt(1 - zeta^2); the structure in vacuum
    turns at the synchronous speed less the motoring slip, within 0.2 % of the speed in air."""
    assert study.main(["--fast", "--json", "--out", str(tmp_path / "t.csv")]) == 0
    report = json.loads(capsys.readouterr().out)
    rows = {r["mode"]: r for r in report["rows"]}
    assert set(rows) == set(study.MODES) == set(report["modes"])
    for r in rows.values():
        assert set(r) == KEYS
        assert r["turbine"] == "khaouch2016_consistent" and r["wind_m_s"] == 13.0
        z = r["damping_ratio"]
        assert r["log_decrement"] == pytest.approx(2 * np.pi * z / np.sqrt(1 - z * z), rel=1e-12)
        assert r["damping_ratio_aero"] == pytest.approx(z - r["damping_ratio_structural"], abs=1e-15)
        assert r["rotor_speed_structural_rpm"] == pytest.approx(r["rotor_speed_rpm"], rel=2e-3)
    assert (tmp_path / "t.csv").read_text().splitlines()[0].split(",") == list(study.ModeDamping.__dataclass_fields__)


def _variant(air_density: float = 1.0, tower_stiffness: float = 1.0, torsion_stiffness: float = 1.0):
    """khaouch2016_consistent with its air density, tower bending stiffness and blade torsional stiffness scaled,
    and its bending in the rotor plane's frame (``principal_axes = "rotor-plane"``): the estimates below are
    those of the flapwise beam alone, which turned principal axes couple with the edgewise one."""
    t = load_turbine("khaouch2016_consistent")
    tw, b = t.tower, t.blade
    return dataclasses.replace(
        t, environment=dataclasses.replace(t.environment, air_density=t.environment.air_density * air_density),
        tower=dataclasses.replace(tw, I=tw.I * tower_stiffness, EI_fa=tw.EI_fa * tower_stiffness,
                                  EI_ss=tw.EI_ss * tower_stiffness),
        blade=dataclasses.replace(b, J=b.J * torsion_stiffness, GJ=b.GJ * torsion_stiffness, principal_axes="rotor-plane"))


def _flap_rows(study, turbine):
    """(the study's rows by mode at 13 m/s, the section damping c_i (N s/m), rotor speed (rad/s))."""
    model = study.model_of(turbine)
    op = study.operating_point(model, 13.0)
    rows = {r.mode: r for r in study.compare("variant", op, study.named_modes(op), study.structural_modes(model, op))}
    b, names, y = turbine.blade, model.dae.output_names, op.outputs()
    n = len(b.chord)

    def section(name: str) -> np.ndarray:
        return np.array([y[names.index(name.format(i + 1))] for i in range(n)])

    vx, vy = section("windfield.b1.s{}"), section("blade1.s{}.v_tangential")
    pitch, rho, dv = op.pitch + section("blade1.s{}.torsion"), turbine.environment.air_density, 1e-3
    up, down = (solve_sections(b, turbine.turbine.n_blades, vx + s * dv, vy, pitch, rho).f_axial[0] for s in (1, -1))
    return rows, (up - down) / (2 * dv), op.value(model.signals["rotor_speed"])


def _lock_estimate(blade, c: np.ndarray, omega: float) -> float:
    """First-order sigma_aero (1/s) of the rotating clamped blade's 1st flap mode: sum c_i phi_i^2 / (2 sum m_i phi_i^2)."""
    modes = blade_modes(blade, None, omega * 30 / np.pi)
    n = len(c)
    phi = modes.shapes[[modes.dof_names.index(f"flap.w{i + 1}") for i in range(n)], modes.names.index("blade 1st flap")]
    return float(np.sum(c * phi ** 2) / (2 * np.sum(np.asarray(blade.mass) * phi ** 2)))


def _blade_eigenvalue_estimate(blade, c: np.ndarray, omega: float) -> float:
    """sigma_aero (1/s) of the 1st flap mode of the rotating clamped blade with the section damping c_i on its
    flapwise deflections: the damped eigenvalue of M q'' + (D + C) q' + K q = 0, less that with D alone."""
    M, K, D = classical_matrices(blade_structure(blade, None).flap, omega)
    n = M.shape[0]
    C = np.zeros((n, n))
    C[np.arange(0, n, 2), np.arange(0, n, 2)] = c   # (w, theta) per node: the deflections are the even positions

    def decay(damping: np.ndarray) -> float:
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, damping)]])
        lam = np.linalg.eigvals(A)
        lam = lam[lam.imag > 0]
        return float(-lam[np.argmin(np.abs(lam))].real)
    return decay(D + C) - decay(D)


def test_flap_aerodynamic_damping_is_the_lock_estimate(study):
    """The aerodynamic decay rate of the 1st flap modes against the section-integral (Lock-number) estimate.

    A section moving downwind at w' sees the axial inflow v_axial - w', so its axial load changes by
    -c w' with c = d f_axial / d v_axial: for a blade element with the induction frozen,
    c = rho/2 c_chord W Cl_alpha dr (Hansen, *Aerodynamics of Wind Turbines*, 3rd ed., ch. 12; Burton
    et al., *Wind Energy Handbook*, 2nd ed., §5.8); the quasi-steady BEM of the model also lets the
    induction follow, and c is the derivative of the section BEM alone (``solve_sections``).
    Projected on the flap mode shape phi_i (one degree of freedom, Rayleigh's quotient) the modal
    damping is sum c_i phi_i^2 and the modal mass sum m_i phi_i^2, so that

        sigma_aero = zeta_aero omega = sum c_i phi_i^2 / (2 sum m_i phi_i^2)    (1/s).

    For a rigid blade hinged at the axis (phi = r, W = Omega r, uniform chord) this is
    rho Cl_alpha c R^4 Omega / (16 I_b) = gamma Omega / 16 with the Lock number gamma, i.e.
    zeta_aero = gamma / 16 (Omega / omega_flap). It is a first-order perturbation, exact as the damping
    tends to zero, so the check is at 1/50 of the air density: every section load, and so c, scales
    with rho at the same induction, and the 1st flap modes are damped by 1 to 2 % (collective, FW).

    There the whirling (BW, FW) 1st flap modes, whose root shears cancel at the hub, agree with the
    estimate within 0.4 % (tolerance 1 %: the rest of the one-mode projection, the 2nd flap mode's
    share). The collective mode pushes the hub, and the tower fore-aft moves with it, which takes out
    part of the blades' velocity relative to the air: with the turbine's tower its aerodynamic decay
    rate is 0.627 of the blade-alone estimate (measured, pinned to 1 %), with a tower 1000 times
    stiffer the estimate within 1 %.
    """
    for tower, collective in ((1.0, 0.627), (1000.0, 1.0)):
        rows, c, omega = _flap_rows(study, _variant(air_density=1 / 50, tower_stiffness=tower))
        estimate = _lock_estimate(load_turbine("khaouch2016_consistent").blade, c, omega)
        for whirl in ("BW", "FW"):
            assert rows[f"1st flap {whirl}"].decay_rate_aero_1_s == pytest.approx(estimate, rel=0.01)
        assert rows["1st flap collective"].decay_rate_aero_1_s / estimate == pytest.approx(collective, rel=0.01)
        assert max(rows[f"1st flap {k}"].damping_ratio for k in ("collective", "FW")) < 0.03


@pytest.mark.slow
def test_flap_aerodynamic_damping_at_full_density(study):
    """At the turbine's air density the 1st flap modes are damped 50 to 95 %, beyond the first-order estimate.

    With the tower and the blade's torsion made 1000 times stiffer (so that the blade flaps alone and its
    sections do not twist), the three 1st flap modes' aerodynamic decay rate is that of the clamped
    rotating blade with the section damping c_i on its deflections, solved as a damped eigenvalue problem
    (M q'' + (D + C) q' + K q = 0, the beam's matrices at the rotor speed) within 1 % (0.2 % for BW and
    FW, 0.9 % for the collective, which still moves the stiff tower); the one-mode Lock estimate is
    then 5 to 10 % low (7 % measured: at this damping the mode shape changes). With the turbine's own
    torsional stiffness the decay rate is 1.4 to 1.5 times that (measured 5.10 against 3.55 1/s): the
    lift at the aerodynamic centre, ahead of the elastic axis, twists the flapping sections nose-up
    and raises the lift change, so bending-torsion coupling adds to the flap damping.
    """
    stiff = _variant(tower_stiffness=1000.0, torsion_stiffness=1000.0)
    rows, c, omega = _flap_rows(study, stiff)
    exact, lock = _blade_eigenvalue_estimate(stiff.blade, c, omega), _lock_estimate(stiff.blade, c, omega)
    for kind in ("collective", "BW", "FW"):
        assert rows[f"1st flap {kind}"].decay_rate_aero_1_s == pytest.approx(exact, rel=0.01), kind
    assert 0.90 < lock / exact < 0.95
    rows, _, _ = _flap_rows(study, _variant())
    assert 1.4 < rows["1st flap FW"].decay_rate_aero_1_s / exact < 1.5


@pytest.mark.slow
def test_edge_modes_are_damped_at_8_13_18(study):
    """The edge modes of khaouch2016_consistent keep a positive damping ratio at 8, 13 and 18 m/s, in
    air and in vacuum, and the aerodynamics add to it where the rotor's edge modes whirl (BW, FW:
    0.2 to 2.2 % measured); the 1st edge collective, which moves with the drivetrain, changes by less
    than 0.1 % of critical at 8 and 13 m/s."""
    rows = study.aero_damping(load_turbine("khaouch2016_consistent"), [8.0, 13.0, 18.0])
    edge = [r for r in rows if r.mode.startswith("1st edge")]
    assert len(edge) == 9
    for r in edge:
        assert r.damping_ratio > 0.02 and r.damping_ratio_structural > 0.02, r
        if not r.mode.endswith("collective"):
            assert r.damping_ratio_aero > 0.001, r


@pytest.mark.slow
def test_nrel5mw_flap_aerodynamic_damping_is_the_lock_estimate(study):
    """The NREL 5 MW at 13 m/s (12.1 rpm, pitch 6.7 deg): its blade has no torsion degree of freedom and
    the tower is far below the flap modes (0.33 against 0.7 Hz), so the turbine's 1st flap modes take the
    blade-alone aerodynamic decay rate at full density: within 2 % of the one-mode Lock estimate (measured
    0.1 to 1.2 %) and of the clamped blade's damped eigenvalue (measured 1.2 to 2.3 % above them: 61 to
    78 % of critical changes the mode shape less than on khaouch2016_consistent's soft blade)."""
    turbine = load_turbine("nrel5mw")
    rows, c, omega = _flap_rows(study, turbine)
    lock, exact = _lock_estimate(turbine.blade, c, omega), _blade_eigenvalue_estimate(turbine.blade, c, omega)
    for kind in ("collective", "BW", "FW"):
        sigma = rows[f"1st flap {kind}"].decay_rate_aero_1_s
        assert sigma == pytest.approx(lock, rel=0.02), kind
        assert sigma == pytest.approx(exact, rel=0.03), kind
