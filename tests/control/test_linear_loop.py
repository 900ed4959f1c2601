"""The sampled ROSCO-like law around a linear turbine (``wecs_ocp.control.linear_loop``): against python-control's
own sampled loop of a one-mass rotor, and on the NREL 5 MW with the deck's pitch (ROSCO's actuator model off:
the ideal actuator): stable at 14 m/s on 4 and 16 sections and at every above-rated wind to cut-out on 16, unstable
with the lag of a second-order actuator at PA_CornerFreq on 4 sections (docs/nrel5mw.md)."""
from dataclasses import replace

import control as ct
import numpy as np
import pytest

from wecs_ocp.control import RoscoMeasurement, rosco_params_from_turbine
from wecs_ocp.control.linear_loop import sampled_loop
from wecs_ocp.errors import ParameterError
from wecs_ocp.linear.linearize import linearize
from wecs_ocp.linear.trim import controlled_trim
from wecs_ocp.model.turbine import build_model
from wecs_ocp.parameters import SecondOrderPitchParams, load_turbine

T = 0.05
#: the pitch loop's pole with the flapwise EI x 1e3 (4 sections, 14 m/s)
FLAP_STIFF_POLE = complex(-0.348, 0.750)
#: the pitch loop's pole at 16 sections by wind (m/s), warm started from 12 m/s
PITCH_LOOP_16: dict[float, complex] = {
    12: complex(-0.055, 0.779), 13: complex(-0.125, 0.867), 14: complex(-0.173, 0.876), 15: complex(-0.209, 0.858),
    16: complex(-0.238, 0.828), 17: complex(-0.257, 0.805), 18: complex(-0.27, 0.795), 19: complex(-0.288, 0.777),
    20: complex(-0.304, 0.736), 21: complex(-0.31, 0.69), 22: complex(-0.314, 0.667), 23: complex(-0.324, 0.658),
    24: complex(-0.337, 0.645), 25: complex(-0.353, 0.63)
}


@pytest.fixture(scope="module")
def nrel5mw():
    return load_turbine("nrel5mw")


def test_the_pitch_loop_of_a_one_mass_rotor_is_python_controls(nrel5mw):
    """Rotor J w' = dQ/dw w + dQ/dtheta theta (the torque input left out): the closed-loop poles of
    python-control's loop (ZOH plant, Tustin speed filter, PI with the integrator updated before the
    output, ROSCO's order) are eigenvalues of the sampled loop."""
    p = rosco_params_from_turbine(nrel5mw)
    N, a, b, pitch = p.we_gearbox_ratio, -0.11, -0.75, 0.15
    A, B = np.array([[a]]), np.array([[0.0, b]])
    C = np.array([[N], [0.0], [0.0], [0.0]])
    w = p.pc_ref_spd
    trim = RoscoMeasurement(w, pitch, 14.0, p.vs_rt_pwr, p.vs_rt_pwr / p.vs_gen_eff / w)
    loop = sampled_loop(A, B, C, np.zeros((4, 2)), p, trim, T)

    kp, ki = (float(np.interp(pitch, p.pc_gs_angles, g)) for g in (p.pc_gs_kp, p.pc_gs_ki))
    plant = ct.c2d(ct.ss(a, b, N, 0.0), T, method="zoh")
    wc = p.f_lpf_corner_freq
    lpf = ct.c2d(ct.tf([wc], [1.0, wc]), T, method="tustin")
    pi = ct.tf([kp + T * ki, -kp], [1.0, -1.0], T)
    # u = C (ref - F y): the PI's negative gains on a plant whose speed falls with pitch
    cl = ct.feedback(ct.tf(plant), lpf * pi, sign=-1)
    poles = ct.poles(cl)
    z = loop.eigenvalues
    for pole in poles:
        assert np.min(np.abs(z - pole)) < 1e-6, (pole, z)
    assert np.max(np.abs(poles)) < 1.0 and loop.spectral_radius < 1.0


def test_sampled_loop_refuses_bad_shapes(nrel5mw):
    p = rosco_params_from_turbine(nrel5mw)
    trim = RoscoMeasurement(p.pc_ref_spd, 0.15, 14.0, p.vs_rt_pwr, 4e4)
    with pytest.raises(ParameterError, match="expected A"):
        sampled_loop(np.eye(2), np.zeros((2, 1)), np.zeros((4, 2)), np.zeros((4, 2)), p, trim, T)
    with pytest.raises(ParameterError, match="sample_time"):
        sampled_loop(np.eye(1), np.zeros((1, 2)), np.zeros((4, 1)), np.zeros((4, 2)), p, trim, 0.0)


def _linear(m, wind: float, guess=None):
    """The sampled loop about the controlled trim of the model ``m`` at ``wind``, and the trim."""
    turbine = m.turbine
    op = controlled_trim(m, wind, guess=guess)
    sig = m.signals
    outs = [sig["generator_speed"], sig["pitch1"], sig["electrical_power"], sig["electromagnetic_torque"]]
    torque = m.dae.role_name("u", "generator_torque_ref")
    lm = linearize(op, outputs=outs, inputs=[torque] + m.pitch_inputs())
    B = np.column_stack([lm.B[:, 0], lm.B[:, 1:].sum(axis=1)])
    D = np.column_stack([lm.D[:, 0], lm.D[:, 1:].sum(axis=1)])
    v = [op.value(o) for o in outs]
    loop = sampled_loop(lm.A, B, lm.C, D, rosco_params_from_turbine(turbine), RoscoMeasurement(v[0], v[1], wind, v[2], v[3]), T)
    return loop, op


def _loop(turbine, sections: int = 4, wind: float = 14.0):
    return _linear(build_model(turbine, "dq", sections=sections), wind)[0]


def _pitch_loop_pole(loop):
    """The least damped oscillatory pole below 1.5 rad/s (the pitch loop's pair)."""
    slow = loop.poles(below=1.5)
    return slow[np.abs(slow.imag) > 0.3][0]


def test_with_stiff_flapwise_bending_the_nrel5mw_pitch_loop_is_stable(nrel5mw):
    """4 sections, 14 m/s, the blades' flapwise EI times 1e3: the sampled loop is stable and its least damped
    oscillatory pole below 1.5 rad/s is the pitch loop's (docs/nrel5mw.md)."""
    b = nrel5mw.blade
    loop = _loop(replace(nrel5mw, blade=replace(b, EI_flap=np.asarray(b.EI_flap) * 1e3)))
    assert loop.spectral_radius < 1.0
    pole = _pitch_loop_pole(loop)
    assert pole.real == pytest.approx(FLAP_STIFF_POLE.real, abs=0.01) and abs(pole.imag) == pytest.approx(
        FLAP_STIFF_POLE.imag, abs=0.02)


def test_the_nrel5mw_pitch_loop_at_4_sections_is_stable(nrel5mw):
    """The file's ideal actuators (the deck's PA_Mode = 0): the 4-section loop is stable, if barely (its flapwise lag,
    docs/nrel5mw.md); a second-order actuator at PA_CornerFreq 3.14 rad/s makes it unstable (+0.108 +- 0.713j)."""
    loop = _loop(nrel5mw)
    assert loop.spectral_radius < 1.0
    pole = _pitch_loop_pole(loop)
    assert pole.real == pytest.approx(-0.012, abs=0.005) and abs(pole.imag) == pytest.approx(0.792, abs=0.01)


def test_a_second_order_actuator_at_roscos_corner_frequency_destabilises_the_4_section_loop(nrel5mw):
    p = nrel5mw.pitch
    lag = replace(nrel5mw, pitch=SecondOrderPitchParams(natural_frequency=3.14, damping_ratio=0.707, pitch_min=p.pitch_min,
                                                        pitch_max=p.pitch_max, pitch_rate_limit=p.pitch_rate_limit))
    loop = _loop(lag)
    assert loop.spectral_radius > 1.0
    pole = _pitch_loop_pole(loop)
    assert pole.real == pytest.approx(0.108, abs=0.005) and abs(pole.imag) == pytest.approx(0.713, abs=0.01)


@pytest.mark.slow
def test_the_nrel5mw_pitch_loop_at_16_sections_is_stable_from_12_to_25_m_s(nrel5mw):
    """The file's 16 sections, the above-rated winds of the gain schedule to cut-out (warm started): the least
    damped oscillatory pole of the pitch loop, measured (docs/nrel5mw.md, the table of poles)."""
    m, op = build_model(nrel5mw, "dq", sections=16), None
    for wind, pole in PITCH_LOOP_16.items():
        loop, op = _linear(m, float(wind), guess=op)
        assert loop.spectral_radius < 1.0, wind
        got = _pitch_loop_pole(loop)
        assert got.real == pytest.approx(pole.real, abs=0.01) and abs(got.imag) == pytest.approx(pole.imag, abs=0.02), wind
