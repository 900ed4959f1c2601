"""The complete turbine: presets, trim, IDAS runs, energy audit, abc against dq."""
import casadi as ca
import numpy as np
import pytest

from wecs_ocp import wind
from wecs_ocp.errors import ParameterError, SimulationError
from wecs_ocp.linear.surface import preset_model
from wecs_ocp.linear.trim import steady_state
from wecs_ocp.model.turbine import build_model, with_options
from wecs_ocp.results import TimeSeries
from wecs_ocp.scenarios import run, summary
from wecs_ocp.simulate import SimulationOptions, energy_balance_error, simulate


@pytest.fixture(scope="module")
def dq(turbine):
    return build_model(turbine, "dq")


@pytest.fixture(scope="module")
def quasi_static(turbine):
    return build_model(turbine, "dq", gearbox="quasi-static")


def test_presets_state_counts(turbine):
    n = {p: preset_model(turbine, p).dae.n_x for p in ("paper", "dq", "reduced")}
    # paper = dq + the abc generator's rotor angle, three more flux and one grid phase and current
    assert n["paper"] == n["dq"] + 5
    # reduced: rotor speed and azimuth, 2 x 2 blade modal states, tower 2, shaft 1, generator 3 (two
    # rotor fluxes and the speed), servo 3 and its position loop's integrator
    assert n["reduced"] == 16
    # per added section: 10 states on each of 3 blades, 8 on the tower (two beams, 2 flows + 2 deformations)
    assert build_model(turbine, "dq", sections=6).dae.n_x == n["dq"] + 3 * (3 * 10 + 8)


def test_the_quasi_static_gearbox_has_the_flexible_statics(dq, quasi_static):
    """The quasi-static gearbox is the flexible one's static condensation: trimmed, both give the same
    speeds, torques, power and ring displacement; it drops the gear bodies and mesh deflections."""
    # 10 gear bodies and 11 independent deflections (both shafts' among them) become one lumped
    # body and the two shafts' twists
    assert quasi_static.dae.n_x == dq.dae.n_x - (10 + 11) + (1 + 2)
    a, b = steady_state(dq, 13.0), steady_state(quasi_static, 13.0)
    for key in ("rotor_speed", "generator_speed", "lss_torque", "hss_torque", "electrical_power", "gearbox_vibration"):
        ya, yb = a.value(dq.signals[key]), b.value(quasi_static.signals[key])
        assert yb == pytest.approx(ya, rel=1e-7), key
    assert abs(a.value(dq.signals["gearbox_vibration"])) > 1e-6   # m: the ring is loaded
    assert with_options(quasi_static, aero="algebraic").dae.n_x == quasi_static.dae.n_x
    with pytest.raises(ParameterError, match="gearbox must be one of flexible, quasi-static"):
        build_model(dq.turbine, "dq", gearbox="rigid")


def test_the_quasi_static_gearbox_closes_its_energy_balance(turbine, quasi_static):
    r = run(turbine, wind.step(10.0, 11.0, 0.05, 2.0), model=quasi_static, dt=0.01)
    assert r.series.meta["complete"] and r.series.meta["gearbox"] == "quasi-static"
    assert energy_balance_error(r.series) < 1e-4


@pytest.mark.parametrize("preset, t_end", [("dq", 2.0), ("reduced", 2.0), ("paper", 0.1)])
def test_every_preset_runs_with_a_closed_energy_balance(turbine, preset, t_end, generator_circuit):
    r = run(turbine, wind.step(10.0, 11.0, 0.05, t_end), preset=preset, dt=0.002 if preset == "paper" else 0.01)
    assert r.series.meta["complete"]
    assert energy_balance_error(r.series) < 1e-4
    s = summary(r)
    assert s["gear_ratio"] == pytest.approx(60.0, rel=2e-3)
    # the run starts trimmed: the rotor turns at the synchronous speed 2 pi f / p over the gear ratio,
    # less the slip of the generator's equivalent circuit at the electromagnetic torque (measured: 1e-15)
    _, slip_at = generator_circuit
    m, series = r.model, r.series
    slip = slip_at(turbine, series[m.signals["electromagnetic_torque"]][0])
    synchronous = 2 * np.pi * turbine.grid.frequency / turbine.generator.pole_pairs / turbine.gearbox.ratio
    assert series[m.signals["rotor_speed"]][0] == pytest.approx(synchronous * (1 - slip), rel=1e-12)


def test_trim_balances_the_drivetrain(turbine, dq, generator_circuit):
    op = steady_state(dq, 13.0)
    assert op.residual_norm < 1e-8
    lss, hss = op.value(dq.signals["lss_torque"]), op.value(dq.signals["hss_torque"])
    assert lss / hss == pytest.approx(60.0, rel=1e-9)     # steady: torque ratio of the teeth
    p_e = op.value(dq.signals["electrical_power"])
    p_shaft = hss * op.value(dq.signals["generator_speed"])
    # the equivalent circuit at the trim's shaft torque: its slip, terminal power and copper loss (measured: 3e-12)
    machine, slip_at = generator_circuit
    slip = slip_at(turbine, hss)
    _, p_in, loss = machine(turbine, slip)
    assert op.value(dq.signals["slip"]) == pytest.approx(slip, rel=1e-9)
    assert p_e == pytest.approx(-p_in, rel=1e-9)
    assert p_shaft - p_e == pytest.approx(loss, rel=1e-9)


def test_abc_and_dq_agree_at_steady_state(turbine, dq):
    """The paper preset (abc generator) run from the steady state keeps the dq torque and power."""
    op = steady_state(dq, 10.0)
    paper = build_model(turbine, "paper", aero="algebraic")
    op_abc = steady_state(build_model(turbine, "paper"), 10.0)
    ins = {"wind": 10.0, "grid_voltage": 1.0, **{k: 0.0 for k in paper.pitch_inputs()}}
    r = simulate(paper.dae, 0.1, op_abc.x, ins, dt=0.001, options=SimulationOptions(rtol=1e-7, atol=1e-7))
    for key in ("lss_torque", "electrical_power"):
        assert np.mean(r[paper.signals[key]]) == pytest.approx(op.value(dq.signals[key]), rel=5e-3)


def test_the_abc_operating_point_has_the_algebraic_inflow_of_its_model(turbine):
    """The abc model is trimmed on its dq twin: with the algebraic inflow the twin has the same
    algebraic variables, and the operating point's inflow angles solve the abc model's own
    algebraic equations (the twin built with the default form had none, and the linearisation
    of the closed loop's paper plant was NaN)."""
    paper = build_model(turbine, "paper", aero="algebraic")
    op = steady_state(paper, 10.0)
    assert op.z.size == paper.dae.n_z > 0
    alg = np.array(paper.dae.function(0.0, op.x, op.z, op.u, ca.DM(0, 1))[1]).ravel()
    assert np.max(np.abs(alg)) < 1e-8


def test_algebraic_and_rootfinder_inflow_agree(quasi_static):
    """The BEM solved in its block and the inflow angles as DAE algebraics are the same model. (On the
    quasi-static gearbox: the kHz mesh modes have nothing to do with the BEM's two forms, and at this
    tolerance they tripled the rootfinder form's steps.)"""
    m = quasi_static
    op = steady_state(m, 9.0)
    ins = {"wind": wind.step(9.0, 10.0, 0.1, 0.6), "grid_voltage": 1.0, **{k: 0.0 for k in m.pitch_inputs()}}
    opts = SimulationOptions(rtol=1e-7, atol=1e-7, chunks=1)
    a = simulate(m.dae, 0.6, op.x, ins, dt=0.05, options=opts)
    b = simulate(with_options(m, aero="algebraic").dae, 0.6, op.x, ins, dt=0.05, options=opts)
    for key in ("lss_torque", "electrical_power", "tower_top_fa"):
        ya, yb = a[m.signals[key]], b[m.signals[key]]
        assert np.max(np.abs(ya - yb)) < 1e-4 * np.max(np.abs(ya)) + 1e-9


def test_dataset_round_trip(turbine, tmp_path):
    r = run(turbine, wind.constant(8.0, 0.5), preset="reduced", dt=0.05)
    back = TimeSeries.from_csv(r.series.save(tmp_path / "run.csv"))
    assert back.names == r.series.names and np.array_equal(back.data, r.series.data)


def test_absurd_wind_keeps_partial_results(turbine):
    gust = wind.WindSeries(np.array([0.0, 1.0, 1.2, 3.0]), np.array([10.0, 10.0, 400.0, 400.0]), "absurd gust")
    with pytest.raises(SimulationError, match="left the region where the model holds|IDAS failed") as info:
        run(turbine, gust, preset="dq", options=SimulationOptions(chunks=12))
    partial = info.value.partial
    assert partial is not None and 1.0 <= partial.t[-1] < 3.0
    assert "derived.aero_power" in partial.names


def test_bad_model_options(turbine):
    with pytest.raises(ParameterError, match="unknown preset"):
        build_model(turbine, "fast")
    with pytest.raises(ParameterError, match="shear exponent"):
        build_model(turbine, "dq", shear_exponent=-0.1)


def test_shear_gives_each_blade_its_own_wind(turbine):
    """Power-law shear: the blade pointing up sees more wind than the ones below the hub."""
    from wecs_ocp.linear.trim import input_vector
    model = build_model(turbine, "dq", shear_exponent=0.2)
    op = steady_state(build_model(turbine, "dq"), 10.0)
    u = input_vector(model, 10.0, 0.0)
    y = np.array(model.dae.output_function(0.0, op.x, [], u, [])).ravel()
    tip = [y[model.dae.index("y", f"windfield.b{b}.s3")] for b in (1, 2, 3)]
    H, r = turbine.turbine.hub_height, turbine.blade.section_radius[2]
    assert tip[0] == pytest.approx(10.0 * ((H + r) / H) ** 0.2, rel=1e-12)                  # psi = 0: up
    assert tip[1] == pytest.approx(10.0 * ((H + r * np.cos(2 * np.pi / 3)) / H) ** 0.2, rel=1e-12)
    assert tip[1] == pytest.approx(tip[2], rel=1e-12)


# ---- the NREL 5 MW: the variable-speed kinds ------------------------------------------------------

@pytest.fixture(scope="module")
def nrel5mw():
    from wecs_ocp.parameters import load_turbine
    return load_turbine("nrel5mw")


def test_nrel5mw_dq_has_the_variable_speed_components(nrel5mw):
    """The ratio drivetrain, the torque-commanded generator (its command an input by role), one
    ideal actuator per blade (pitch_ref inputs, no pitch states) and blades without torsion states."""
    m = build_model(nrel5mw, "dq")
    dae = m.dae
    assert [dae.inputs[i].name for i in dae.find("u", role="generator_torque_ref")] == ["generator_torque_ref"]
    assert m.pitch_inputs() == ["pitch_ref1", "pitch_ref2", "pitch_ref3"]
    assert not dae.find("u", role="grid_voltage") and "slip" not in m.signals
    assert not [n for n in dae.state_names if ".tors." in n]
    assert {dae.states[i].name for i in dae.find("x", family="drivetrain")} == {
        "hub.omega", "drivetrain.theta_lss", "drivetrain.omega_generator"}


def test_nrel5mw_refuses_the_abc_preset(nrel5mw):
    with pytest.raises(ParameterError, match="no abc frame"):
        build_model(nrel5mw, "paper")


def test_nrel5mw_refuses_pitch_voltages(nrel5mw):
    with pytest.raises(ParameterError, match="takes pitch angles"):
        build_model(nrel5mw, "dq", pitch_input="voltage")


def test_nrel5mw_runs_with_a_closed_energy_balance(nrel5mw_dq):
    """From the controlled trim at 8 m/s, a wind step to 9 m/s with the torque command and the pitch held:
    dH/dt = port power - dissipation over the whole turbine (the generator's and actuators' source powers)."""
    from wecs_ocp.linear.trim import controlled_trim
    m = nrel5mw_dq
    op = controlled_trim(m, 8.0)
    fast = with_options(m, aero="algebraic")
    ins = {"wind": wind.step(8.0, 9.0, 0.05, 1.0), "generator_torque_ref": op.meta["generator_torque"],
           **{k: op.pitch for k in m.pitch_inputs()}}
    r = simulate(fast.dae, 1.0, op.x, ins, dt=0.01, options=SimulationOptions(rtol=1e-7, atol=1e-7, chunks=1))
    assert r.meta["complete"]
    assert energy_balance_error(r) < 1e-4
    speed = r[m.signals["rotor_speed"]]
    assert speed[0] == pytest.approx(op.value(m.signals["rotor_speed"]), rel=1e-9) and speed[-1] > speed[0]
