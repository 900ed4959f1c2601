"""The PI's design and the load metrics against independent references."""
import numpy as np
import pytest

from wecs_ocp.mpc.baseline import GainScheduledPi, gain_schedule, pitch_power_gain
from wecs_ocp.mpc.closed_loop import damage_equivalent_load


def test_pitch_gain_matches_a_finite_difference_of_equilibria(cmodel):
    beta, g = pitch_power_gain(cmodel, 16.0)
    d = np.radians(0.05)
    p = [float(cmodel.output(*cmodel.steady_state(16.0, pitch=beta + s * d), 16.0)[0]) for s in (-1, 1)]
    assert g == pytest.approx((p[1] - p[0]) / (2 * d), rel=1e-3)
    assert g < 0


def test_pole_placement_gives_the_bandwidth(cmodel):
    """Static gain G behind the servo lag tau: the PI cancels the lag, the loop pole is at -bandwidth."""
    sc = gain_schedule(cmodel)
    tau = 0.125
    for G, kp, ki in zip(sc.gain, sc.k_p, sc.k_i, strict=True):
        # closed loop of G/(tau s + 1) with kp + ki/s: tau s^2 + (1 + |G| kp) s + |G| ki = 0
        roots = np.roots([tau, 1 + abs(G) * kp, abs(G) * ki])
        assert np.min(np.abs(roots + 2.0)) < 1e-6


def test_anti_windup_holds_the_integrator_at_fine_pitch(cmodel):
    pi = GainScheduledPi(cmodel, pitch0=0.0)
    for _ in range(200):
        ref = pi.step(300e3)   # far below rated: the reference sits at fine pitch
    assert ref == pytest.approx(cmodel.params["pitch_min"])
    ref = pi.step(900e3)   # above rated: it leaves fine pitch at once (no wound-up integrator)
    assert ref > cmodel.params["pitch_min"]


def test_del_of_a_sine_is_its_range():
    """A pure sine of amplitude A over n cycles in n seconds: one full cycle per second of range 2A."""
    t = np.linspace(0.0, 10.0, 2001)
    s = 3.0 * np.sin(2 * np.pi * t)
    assert damage_equivalent_load(s, 4, 10.0) == pytest.approx(6.0, rel=2e-2)
    assert damage_equivalent_load(s, 10, 10.0) == pytest.approx(6.0, rel=2e-2)
