"""The sampled ROSCO-like law around a linear turbine (``wecs_ocp.control.linear_loop``): against python-control's
own sampled loop of a one-mass rotor, and on the NREL 5 MW at 14 m/s (4 sections), where the flapwise
flexibility of the coarse blade mesh decides the stability of the pitch loop."""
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
from wecs_ocp.parameters import load_turbine

T = 0.05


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


def _loop(turbine, sections: int = 4, wind: float = 14.0):
    m = build_model(turbine, "dq", sections=sections)
    op = controlled_trim(m, wind)
    sig = m.signals
    outs = [sig["generator_speed"], sig["pitch1"], sig["electrical_power"], sig["electromagnetic_torque"]]
    torque = m.dae.role_name("u", "generator_torque_ref")
    lm = linearize(op, outputs=outs, inputs=[torque] + m.pitch_inputs())
    B = np.column_stack([lm.B[:, 0], lm.B[:, 1:].sum(axis=1)])
    D = np.column_stack([lm.D[:, 0], lm.D[:, 1:].sum(axis=1)])
    v = [op.value(o) for o in outs]
    return sampled_loop(lm.A, B, lm.C, D, rosco_params_from_turbine(turbine), RoscoMeasurement(v[0], v[1], wind, v[2], v[3]), T)


def test_with_stiff_flapwise_bending_the_nrel5mw_pitch_loop_is_stable(nrel5mw):
    """4 sections, 14 m/s, the blades' flapwise EI times 1e3: the sampled loop is stable and its least damped
    pole below 3 rad/s is the pitch loop's, near the one-mass rotor's (-0.145 +- 0.825j with the tower
    stiff as well, docs/nrel5mw.md)."""
    b = nrel5mw.blade
    loop = _loop(replace(nrel5mw, blade=replace(b, EI_flap=np.asarray(b.EI_flap) * 1e3)))
    assert loop.spectral_radius < 1.0
    slow = loop.poles(below=1.5)
    assert slow[0].real == pytest.approx(-0.10, abs=0.03) and abs(slow[0].imag) == pytest.approx(0.82, abs=0.05)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the 4-section blade's first flap mode is at 0.34 Hz (0.68 Hz converged, "
                   "docs/nrel5mw.md): its lag destabilises the pitch loop (pole +0.108 +- 0.713j)")
def test_the_nrel5mw_pitch_loop_at_4_sections_is_stable(nrel5mw):
    assert _loop(nrel5mw).spectral_radius < 1.0
