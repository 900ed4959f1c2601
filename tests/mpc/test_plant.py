"""The sampled full-turbine plant of the closed loop."""
import numpy as np
import pytest

from wecs_ocp.model.turbine import build_model
from wecs_ocp.mpc.plant import SampledPlant


def test_initial_state_at_a_high_pitch_holds_its_power(turbine):
    """At 22.3 m/s and 24.9 deg the trim from the default guess fails; the plant starts from the
    scheduled operating point instead, and the state it returns is steady: one sample later the
    electrical power is unchanged to 1e-4 and it is rated power (the pitch was chosen for it)."""
    plant = SampledPlant(build_model(turbine, "dq", pitch_input="voltage"), 0.05)
    x, command = plant.initial_state(22.3396, np.radians(24.86))
    p0 = plant.sample(x, command, 22.3396).power
    p1 = plant.sample(plant.step(x, command, 22.3396, 22.3396), command, 22.3396).power
    assert p1 == pytest.approx(p0, rel=1e-4)
    assert p0 == pytest.approx(turbine.turbine.rated_power, rel=0.01)


def test_initial_state_is_on_the_generators_stable_branch(turbine):
    """At 22.34 m/s and 24.885 deg (the 20 m/s, seed-1 run's start) Newton from the trim's default
    guess ends beyond the pull-out slip (700 kW at 338.8 rad/s); at 24.86 deg it fails
    instead. The plant's start must be the stable steady state:
    the generator within its pull-out slip of synchronous, rated power, unchanged one sample on."""
    from wecs_ocp.linear.bench import pull_out_slip
    from wecs_ocp.model.drivetrain.generator import synchronous_speed

    plant = SampledPlant(build_model(turbine, "dq", pitch_input="voltage"), 0.05)
    wind = 22.339550995411987
    x, command = plant.initial_state(wind, 0.4343313624282386)
    m0 = plant.sample(x, command, wind)
    w_s = synchronous_speed(turbine)
    assert abs(m0.generator_speed / w_s - 1.0) < abs(pull_out_slip(turbine))
    m1 = plant.sample(plant.step(x, command, wind, wind), command, wind)
    assert m1.power == pytest.approx(m0.power, rel=1e-4)
    assert m0.power == pytest.approx(turbine.turbine.rated_power, rel=0.01)


def test_full_state_of_the_dq_plant_at_rest_is_the_control_models_steady_state(turbine, cmodel):
    """At 16 m/s and the rated pitch the dq plant (flexible blades, gearbox, dq generator) is
    steady; its states mapped onto the control model's (the blade modes by mass-weighted
    projection, the twist from the shaft torque) equal the control model's own steady state:
    the blade modes' stiffness and load shapes, the drivetrain's equivalent stiffness and the
    reduced generator against the full models they come from."""
    pitch = np.radians(13.05)
    plant = SampledPlant(build_model(turbine, "dq", pitch_input="voltage"), 0.05, roles=cmodel.state_roles)
    x, command = plant.initial_state(16.0, pitch)
    mapped = dict(zip(cmodel.states, plant.full_state(x, command, 16.0), strict=True))
    own = dict(zip(cmodel.states, cmodel.steady_state(16.0, pitch=pitch)[0], strict=True))
    # the blade modes to 1 %: their load shapes are the BEM's at 15.75 m/s (1.3 x rated wind),
    # not 16 m/s (measured, edge: 0.611 against 0.614 m)
    for name, rel in (("rotor.omega", 1e-6), ("drivetrain.theta_main_shaft", 2e-3), ("rotor.edge.q", 1e-2),
                      ("rotor.edge.w", 1e-6), ("rotor.flap.q", 1e-2), ("generator.psi_dr", 2e-3),
                      ("generator.psi_qr", 1e-4), ("tower.fa.x_top", 0.01), ("generator.omega_m", 1e-6)):
        assert mapped[name] == pytest.approx(own[name], rel=rel), name
    for name in ("rotor.flap.w", "tower.fa.v_top", "pitch.pitch_rate"):
        assert abs(mapped[name]) < 1e-9, name


def test_full_state_reads_roles_not_names(turbine, cmodel):
    """The dq plant with every component renamed maps onto the control model's states exactly as
    the original (the same steady state, the same map to 1e-12)."""
    pitch = np.radians(13.05)
    plants = [SampledPlant(build_model(turbine, "dq", pitch_input="voltage", prefix=p), 0.05, roles=cmodel.state_roles)
              for p in ("", "x_")]
    (x0, c0), (x1, c1) = (p.initial_state(16.0, pitch) for p in plants)
    assert plants[1].model.dae.state_names[0].startswith("x_")
    np.testing.assert_allclose(x1, x0, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(plants[1].full_state(x1, c1, 16.0), plants[0].full_state(x0, c0, 16.0), rtol=1e-12)


@pytest.mark.slow
def test_the_paper_plant_closes_the_loop_with_the_pi(turbine, cmodel):
    """The ``paper`` preset (abc generator) as the plant of the closed loop: 0.5 s of the PI at a
    steady 16 m/s from the scheduled operating point stays at rated power (to 3 %), no fallback."""
    from wecs_ocp.mpc.closed_loop import ClosedLoopSettings, metrics, run_closed_loop
    from wecs_ocp.wind import constant

    r = run_closed_loop(turbine, constant(16.0), 0.5, "pi", ClosedLoopSettings(plant="paper"), model=cmodel)
    m = metrics(r)
    assert r.settings.plant == "paper"
    assert m["power_mean_w"] == pytest.approx(turbine.turbine.rated_power, rel=0.03)
    assert m["constraint_violation_max"] == 0.0


def test_a_planet_mesh_oscillation_dies_out_within_a_sample(turbine):
    """A 1 rad/s kick of one planet's speed excites the 1 %-damped 2.26 kHz mesh modes, which
    physically decay in about 7 ms. At BDF order 3 the integration sustained the oscillation
    itself (about 2000 steps in every later sample); at the default order (2, A-stable) the
    samples after the first need a few steps each, and the planets turn together again."""
    model = build_model(turbine, "dq", pitch_input="voltage")
    plant = SampledPlant(model, 0.05)
    x, command = plant.initial_state(16.0, np.radians(12.0))
    names = model.dae.state_names
    planets = [names.index(f"drivetrain.omega_planet{i}") for i in (1, 2, 3)]
    x = x.copy()
    x[planets[0]] += 1.0
    steps = []
    for _ in range(3):
        x = plant.step(x, command, 16.0, 16.0)
        steps.append(plant._integrator.stats()["nsteps"])
    assert max(steps[1:]) < 50, steps
    assert np.ptp(x[planets]) < 1e-3


def _swing(plant, n, wind0=16.0, seed=1):
    """``n`` samples of a 1.7 deg swing of the pitch reference about 10 deg in a random-walk wind:
    the electrical power, tower-base moment and generator speed after each."""
    winds = wind0 + np.cumsum(np.random.default_rng(seed).normal(size=n + 1) * 0.2)
    x, hold = plant.initial_state(wind0, np.radians(10.0))
    out = []
    for k in range(n):
        command = hold + 0.03 * np.sin(0.5 * k * 0.05)
        x = plant.step(x, command, winds[k], winds[k + 1])
        s = plant.sample(x, command, winds[k + 1])
        out.append((s.power, s.tower_base_moment, s.generator_speed))
    return np.array(out), x


def test_the_closed_loops_plant_has_the_inflow_angles_as_algebraic_variables(turbine):
    """The closed loop's default plant integrates the section inflow angles as the DAE's algebraic
    variables (IDAS); with ``aero="rootfinder"`` it is the ODE form, the BEM solved in each
    residual (CVODES). The same equations: over 10 samples of a pitch swing in a random-walk wind
    the power, tower-base moment and generator speed agree to the looser tolerance (1e-4)."""
    from wecs_ocp.mpc.closed_loop import ClosedLoopSettings, PlantOptions, closed_loop_plant

    plants = [closed_loop_plant(turbine, ClosedLoopSettings(plant_options=PlantOptions(aero=a)), "pi")
              for a in ("algebraic", "rootfinder")]
    assert plants[0].model.dae.n_z == plants[0].model.blade.n_sections * turbine.turbine.n_blades
    assert plants[1].model.dae.n_z == 0
    (y, _), (y_ode, _) = (_swing(p, 10) for p in plants)
    np.testing.assert_allclose(y, y_ode, rtol=1e-4)


def test_a_sample_reads_the_algebraic_variables_consistent_with_its_state(turbine):
    """After a step the plant's measurement uses IDAS's final inflow angles; a fresh plant, which
    solves them from the state with the blocks' own BEM solvers, measures the same state alike
    (to the integrator's tolerance, 1e-5)."""
    model = build_model(turbine, "dq", pitch_input="angle", aero="algebraic")
    plant = SampledPlant(model, 0.05)
    _, x = _swing(plant, 3)
    fresh = SampledPlant(model, 0.05)
    a, b = plant.sample(x, np.radians(10.0), 16.0), fresh.sample(x, np.radians(10.0), 16.0)
    for field in ("power", "tower_base_moment", "blade_root_moment", "lss_torque"):
        assert getattr(a, field) == pytest.approx(getattr(b, field), rel=1e-5), field


@pytest.mark.slow
def test_the_algebraic_plant_is_closer_to_a_tight_integration_than_the_ode_form(turbine):
    """Against the ODE form integrated at 1e-8 (BDF order 5), 40 samples of the pitch swing: the
    algebraic form at its tolerance (1e-5) has the smaller largest error of the power, the
    tower-base moment and the generator speed than the ODE form at its own (1e-4), and below
    1e-5 of the signal's largest magnitude."""
    reference, _ = _swing(SampledPlant(build_model(turbine, "dq", pitch_input="angle"), 0.05, rtol=1e-8, atol=1e-8,
                                       max_order=5), 40)
    errors = {}
    for aero in ("algebraic", "rootfinder"):
        y, _ = _swing(SampledPlant(build_model(turbine, "dq", pitch_input="angle", aero=aero), 0.05), 40)
        errors[aero] = np.max(np.abs(y - reference), axis=0) / np.max(np.abs(reference), axis=0)
    assert np.all(errors["algebraic"] < errors["rootfinder"]), errors
    assert np.all(errors["algebraic"] < 1e-5), errors
