"""The closed loop against a richer plant: dynamic inflow and stall, gravity, a full-field wind box."""
import numpy as np
import pytest

from wecs_ocp.cli import main
from wecs_ocp.errors import ParameterError
from wecs_ocp.model.turbine import build_model
from wecs_ocp.mpc.closed_loop import ClosedLoopSettings, PlantOptions, closed_loop_plant, hub_wind, run_closed_loop
from wecs_ocp.mpc.plant import SampledPlant
from wecs_ocp.wind import constant
from wecs_ocp.wind_field import WindBox

#: the rated pitch at 16 m/s (rad; the control model's, as in tests/mpc/test_plant.py)
PITCH_16 = np.radians(13.05)
#: the time of the box's step (s), and its vertical gradient after it (m/s per rotor radius)
STEP_TIME, GRADIENT = 0.3, 2.0


def _outputs(plant: SampledPlant, x: np.ndarray, command: float, wind: float, time: float) -> np.ndarray:
    dae = plant.model.dae
    u = plant.input_vector(command, wind, time)
    return np.array(dae.output_function(time, x, np.zeros(dae.n_z), u, np.zeros(0))).ravel()


def _step_box(turbine, mean: float = 16.0) -> WindBox:
    """``mean`` m/s everywhere until STEP_TIME, then mean + GRADIENT (z - z_hub) / R: a linear profile
    whose disc average, the rotor-effective wind, stays ``mean``; trilinear interpolation holds it exactly."""
    H, R = turbine.turbine.hub_height, turbine.rotor_radius
    y, z = np.linspace(-1.1 * R, 1.1 * R, 5), np.linspace(H - 1.1 * R, H + 1.1 * R, 5)
    times = np.array([0.0, STEP_TIME - 1e-4, STEP_TIME, 2.0])
    u = np.full((len(times), len(y), len(z)), mean)
    u[2:] += GRADIENT * (z[None, None, :] - H) / R
    return WindBox(y, z, times, u, H, "a vertical gradient from 0.3 s")


def test_plant_options_reach_the_plant(turbine):
    """Øye's inflow and stall put their states (families ``inflow``, ``stall``) in the plant's DAE and
    gravity its weight: at the steady state (blade 1 up) the root edgewise moment of blade b changes
    by -g sum m_i (r_i - r_hub) sin(psi_b) (the weight's moment about the root, 139.3 kN m at
    1P), blade 1's not at all; the filters' equilibrium is the quasi-steady BEM's (same power)."""
    settings = ClosedLoopSettings(plant_options=PlantOptions(dynamic_inflow="oye", dynamic_stall="oye", gravity=True))
    plant = closed_loop_plant(turbine, settings, "pi")
    plain = closed_loop_plant(turbine, ClosedLoopSettings(), "pi")
    dae = plant.model.dae
    sections = plant.model.blade.n_sections * turbine.turbine.n_blades
    assert len(dae.find("x", family="stall")) == sections
    assert len(dae.find("x", family="inflow")) >= sections and not plain.model.dae.find("x", family="inflow")
    assert plant.model.turbine.environment.gravity and not turbine.environment.gravity
    (x, c), (x0, c0) = plant.initial_state(16.0, PITCH_16), plain.initial_state(16.0, PITCH_16)
    assert plant.sample(x, c, 16.0).power == pytest.approx(plain.sample(x0, c0, 16.0).power, rel=1e-6)
    y, y0 = _outputs(plant, x, c, 16.0, 0.0), _outputs(plain, x0, c0, 16.0, 0.0)
    b = turbine.blade
    weight = 9.80665 * float(np.sum(b.mass * (b.section_radius - b.hub_radius)))
    for k in (1, 2, 3):
        i, i0 = (p.model.dae.index("y", p.model.signals[f"blade{k}_root_edge_moment"]) for p in (plant, plain))
        psi = y[dae.role("y", "azimuth", blade=k)]
        assert y[i] - y0[i0] == pytest.approx(-weight * np.sin(psi), abs=1e-6 * weight), k


def test_the_box_clock_runs_with_the_samples(turbine):
    """A box uniform at 16 m/s until 0.3 s and with a vertical gradient after: the plant's section
    winds are the box's (16 + 2 r cos(psi_b) / R, psi_b the plant's own azimuths) from the sample at
    0.3 s on and 16 m/s before it; the blades' flapwise deflections stay equal (to 1e-12 m) while
    the integrator runs the clock over [0, 0.3] s and part from the next sample (1e-4 m)."""
    plant = SampledPlant(build_model(turbine, "dq", wind_box=_step_box(turbine)), 0.05)
    dae, n = plant.model.dae, plant.model.blade.n_sections
    r = plant.model.blade.section_radius
    x, c = plant.initial_state(16.0, PITCH_16)
    tips = [dae.find("x", role="flap_deflection", blade=k)[-1] for k in (1, 2, 3)]
    for k in range(8):
        t = 0.05 * k
        y = _outputs(plant, x, c, 16.0, t)
        for b in (1, 2, 3):
            winds = y[[dae.index("y", f"windfield.b{b}.s{i}") for i in range(1, n + 1)]]
            gradient = GRADIENT * r * np.cos(y[dae.role("y", "azimuth", blade=b)]) / turbine.rotor_radius
            np.testing.assert_allclose(winds, 16.0 + (gradient if t >= STEP_TIME - 1e-9 else 0.0), atol=1e-9)
        spread = np.ptp(x[tips])   # the state after [t - 0.05, t]
        if t < STEP_TIME - 1e-9:
            assert spread < 1e-12, t
        elif t > STEP_TIME + 1e-9:
            assert spread > 1e-4, t
        x = plant.step(x, c, 16.0, 16.0, t)


def test_plant_options_are_checked():
    with pytest.raises(ParameterError, match="dynamic_inflow 'beddoes' is not known; expected one of none, oye"):
        PlantOptions(dynamic_inflow="beddoes")
    with pytest.raises(ParameterError, match="gravity must be True, False or None"):
        PlantOptions(gravity="yes")
    with pytest.raises(ParameterError, match="plant 'model'.*use plant 'dq'"):
        ClosedLoopSettings(plant="model", plant_options=PlantOptions(gravity=True))
    with pytest.raises(ParameterError, match="dq twin, which has no dynamic-inflow"):
        ClosedLoopSettings(plant="paper", plant_options=PlantOptions(dynamic_stall="oye"))
    ClosedLoopSettings(plant="paper", plant_options=PlantOptions(gravity=True))


def test_a_box_must_fit_the_run(turbine):
    box = _step_box(turbine)
    with pytest.raises(ParameterError, match="lasts 2 s, shorter than the run"):
        hub_wind(turbine, box, 5.0, ClosedLoopSettings())
    with pytest.raises(ParameterError, match="the control model as the plant"):
        hub_wind(turbine, box, 1.0, ClosedLoopSettings(plant="model"))
    series = hub_wind(turbine, box, 1.0, ClosedLoopSettings())
    np.testing.assert_allclose(series(np.linspace(0, 2, 9)), 16.0, atol=1e-9)
    plain = constant(16.0)
    assert hub_wind(turbine, plain, 1.0, ClosedLoopSettings()) is plain


@pytest.mark.parametrize("line, fragment", [
    ("--plant model --dynamic-inflow oye", "--dynamic-inflow oye: the control model as the plant (--plant model)"),
    ("--plant model --no-gravity", "--no-gravity: the control model as the plant"),
    ("--plant paper --dynamic-stall oye", "--dynamic-stall oye: the paper plant starts from the trim of its dq twin"),
    ("--full-field --wind eog", "--full-field generates the IEC normal turbulence as a box; drop --wind eog"),
    ("--full-field --ti 0", "--full-field needs a positive --ti"),
    ("--plant model --plant-aero rootfinder", "--plant-aero rootfinder: the control model as the plant"),
    ("--dynamic-inflow pitt", "argument --dynamic-inflow: invalid choice: 'pitt'"),
])
def test_the_cli_refuses_a_bad_plant_option(line, fragment, capsys, monkeypatch):
    """One line on stderr, exit 2, before the box, the control model or any plant is built."""
    import wecs_ocp.mpc.model
    import wecs_ocp.wind_field

    def unreachable(*args, **kwargs):
        raise AssertionError("the long work was reached before the input was checked")
    monkeypatch.setattr(wecs_ocp.mpc.model, "control_model", unreachable)
    monkeypatch.setattr(wecs_ocp.wind_field, "box_from_pyconturb", unreachable)
    try:
        code = main(["mpc", "--t-end", "1", *line.split()])
    except SystemExit as exc:   # argparse's own refusal of a choice
        code = exc.code
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert fragment in err[-1]
    assert "Traceback" not in "".join(err)


def test_a_short_closed_loop_against_the_rich_plant(turbine, cmodel):
    """The PI, 0.25 s (5 samples) against dq + Øye inflow + gravity in the box: every sample recorded,
    the wind the controllers saw the box's rotor-effective one, the power near rated (10 %). Without
    the notch (its linearisation of the rich plant costs a minute)."""
    settings = ClosedLoopSettings(pi_notch=False, plant_options=PlantOptions(dynamic_inflow="oye", gravity=True))
    r = run_closed_loop(turbine, _step_box(turbine), 0.25, "pi", settings, model=cmodel)
    assert len(r.data["time"]) == 5
    np.testing.assert_allclose(r.data["wind"], 16.0, atol=1e-9)
    assert np.all(np.isfinite(r.data["blade_root_moment"]))
    np.testing.assert_allclose(r.data["power"], turbine.turbine.rated_power, rtol=0.1)


@pytest.mark.slow
def test_the_mpc_closes_the_loop_on_the_rich_plant(turbine, cmodel):
    """The MPC (EKF, persistence), 0.25 s against dq + Øye inflow + gravity in the box: no fallback."""
    from wecs_ocp.mpc.closed_loop import metrics

    settings = ClosedLoopSettings(plant_options=PlantOptions(dynamic_inflow="oye", gravity=True))
    r = run_closed_loop(turbine, _step_box(turbine), 0.25, "mpc", settings, model=cmodel)
    m = metrics(r)
    assert m["fallbacks"] == 0
    assert m["power_mean_w"] == pytest.approx(turbine.turbine.rated_power, rel=0.1)
