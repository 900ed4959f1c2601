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
from wecs_ocp.model.structure.blade import blade_modes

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


def _section_estimate(turbine, model, op):
    """sigma_aero (1/s) of the rotating blade's 1st flap mode from the section loads (see the test)."""
    b, names, y = turbine.blade, model.dae.output_names, op.outputs()
    n = len(b.chord)
    out = {k: np.array([y[names.index(f"{k.format(i + 1)}")] for i in range(n)])
           for k in ("windfield.b1.s{}", "blade1.s{}.v_tangential", "blade1.s{}.torsion")}
    vx, vy, pitch = out["windfield.b1.s{}"], out["blade1.s{}.v_tangential"], op.pitch + out["blade1.s{}.torsion"]
    rho, dv = turbine.environment.air_density, 1e-3
    up, down = (solve_sections(b, turbine.turbine.n_blades, vx + s * dv, vy, pitch, rho).f_axial[0] for s in (1, -1))
    c = (up - down) / (2 * dv)   # N s/m per section: the quasi-steady BEM's d f_axial / d v_axial
    modes = blade_modes(b, None, op.value(model.signals["rotor_speed"]) * 30 / np.pi)
    phi = modes.shapes[[modes.dof_names.index(f"flap.w{i + 1}") for i in range(n)], modes.names.index("blade 1st flap")]
    return float(np.sum(c * phi ** 2) / (2 * np.sum(np.asarray(b.mass) * phi ** 2)))


def test_flap_aerodynamic_damping_is_the_section_integral(study):
    """The aerodynamic decay rate of the 1st flap modes against the section-integral estimate.

    A section moving downwind at w' sees the axial inflow v_axial - w', so its axial load changes by
    -c w' with c = d f_axial / d v_axial: for a blade element with the induction frozen,
    c = rho/2 c_chord W Cl_alpha dr (Hansen, *Aerodynamics of Wind Turbines*, 3rd ed., ch. 12; Burton
    et al., *Wind Energy Handbook*, 2nd ed., §5.8); the quasi-steady BEM of the model also lets the
    induction follow, and the derivative is taken from the section BEM alone (``solve_sections``).
    Projected on the flap mode shape phi_i (one degree of freedom, Rayleigh's quotient) the modal
    damping is sum c_i phi_i^2 and the modal mass sum m_i phi_i^2, so that

        sigma_aero = zeta_aero omega = sum c_i phi_i^2 / (2 sum m_i phi_i^2)    (1/s).

    For a rigid blade hinged at the axis (phi = r, W = Omega r, uniform chord) this is
    rho Cl_alpha c R^4 Omega / (16 I_b) = gamma Omega / 16 with the Lock number gamma, i.e.
    zeta_aero = gamma / 16 (Omega / omega_flap). The one-mode projection is a first-order
    perturbation, exact as the damping tends to zero; at the turbine's air density the 1st flap modes
    are damped 50 to 95 % and mix with the 2nd flap (the measured cyclic sigma_aero is 5.10 1/s against
    an estimate of 3.37). The check is therefore at 1/50 of the density, where every section load, and
    so c, scales with rho at the same induction, and the collective and FW flap modes are damped by 1 to
    2.3 % (the BW's fixed-frame damping ratio is larger for the same decay rate, at 0.07 Hz): there the
    whirling (BW, FW) 1st flap modes, whose root loads cancel at the hub, agree within 0.3 % (the
    tolerance of 1 % is above that and below the 2 % that the mode shape's change with the slightly
    different trim would cause). The collective mode drives the tower fore-aft through the hub, which
    moves with the blades and takes out part of their velocity relative to the air: its aerodynamic
    decay rate is 0.627 of the blade-alone estimate (measured, pinned to 1 %).
    """
    turbine = load_turbine("khaouch2016_consistent")
    env = dataclasses.replace(turbine.environment, air_density=turbine.environment.air_density / 50)
    turbine = dataclasses.replace(turbine, environment=env)
    model = study.model_of(turbine)
    op = study.operating_point(model, 13.0)
    rows = {r.mode: r for r in study.compare("thin air", op, study.named_modes(op), study.structural_modes(model, op))}
    estimate = _section_estimate(turbine, model, op)
    for whirl in ("BW", "FW"):
        assert rows[f"1st flap {whirl}"].decay_rate_aero_1_s == pytest.approx(estimate, rel=0.01)
    assert max(rows[f"1st flap {k}"].damping_ratio for k in ("collective", "FW")) < 0.03
    assert rows["1st flap collective"].decay_rate_aero_1_s / estimate == pytest.approx(0.627, rel=0.01)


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
