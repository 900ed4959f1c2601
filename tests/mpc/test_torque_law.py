"""The control model's torque schedule (:class:`~wecs_ocp.mpc.model.TorqueLaw`) against the NREL 5 MW
baseline controller's torque law as its DISCON source writes it (Jonkman et al. 2009,
NREL/TP-500-38060, §7.1 and Appendix A: an if-chain over the regions with the constants below),
and on the shipped turbine's ROSCO constants at the points the file fixes."""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from wecs_ocp.mpc.model import TorqueLaw
from wecs_ocp.parameters import load_turbine

# the baseline DISCON's constants (Jonkman et al. 2009, Appendix A)
VS_CtInSp, VS_Rgn2Sp, VS_Rgn2K = 70.16224, 91.21091, 2.332287
VS_RtGnSp, VS_RtPwr, VS_MaxTq, VS_SlPc = 121.6805, 5296610.0, 47402.91, 10.0
PC_RefSpd = 122.9096


def baseline_torque(speed: float) -> float:
    """The baseline's generator torque (N m) at the generator speed (rad/s), the pitch below
    VS_Rgn3MP, transcribed from the DISCON source's region logic."""
    sy_sp = VS_RtGnSp / (1.0 + 0.01 * VS_SlPc)
    slope15 = VS_Rgn2K * VS_Rgn2Sp**2 / (VS_Rgn2Sp - VS_CtInSp)
    slope25 = (VS_RtPwr / VS_RtGnSp) / (VS_RtGnSp - sy_sp)
    tr_sp = (slope25 - math.sqrt(slope25 * (slope25 - 4.0 * VS_Rgn2K * sy_sp))) / (2.0 * VS_Rgn2K)
    if speed >= VS_RtGnSp:
        torque = VS_RtPwr / speed
    elif speed <= VS_CtInSp:
        torque = 0.0
    elif speed < VS_Rgn2Sp:
        torque = slope15 * (speed - VS_CtInSp)
    elif speed < tr_sp:
        torque = VS_Rgn2K * speed**2
    else:
        torque = slope25 * (speed - sy_sp)
    return min(torque, VS_MaxTq)


def test_the_schedule_is_the_nrel_baselines_torque_law():
    """On the baseline's constants (mechanical rated power, so efficiency 1) the schedule is the
    DISCON's if-chain at every speed from standstill to 15 % overspeed, numerically and as SX."""
    law = TorqueLaw(constant_power=True, rated_power=VS_RtPwr, efficiency=1.0, rated_torque=VS_RtPwr / PC_RefSpd,
                    max_torque=VS_MaxTq, min_torque=0.0, k=VS_Rgn2K, min_speed=VS_Rgn2Sp, rated_speed=PC_RefSpd)
    assert law.region3_speed == pytest.approx(VS_RtGnSp, rel=1e-6)
    w = ca.SX.sym("w")
    symbolic = ca.Function("t", [w], [law.symbolic(w)])
    speeds = np.linspace(1.0, 1.15 * PC_RefSpd, 2001)
    expected = np.array([baseline_torque(s) for s in speeds])
    # the constants are given to 7 digits, so the regions' ends match to about 1e-6 of the torque
    assert np.array([law(s) for s in speeds]) == pytest.approx(expected, rel=1e-5, abs=0.05)
    assert np.array([float(symbolic(s)) for s in speeds]) == pytest.approx(expected, rel=1e-5, abs=0.05)


def test_on_the_shipped_turbine_region_3_holds_the_set_point_and_a_lull_lowers_the_torque():
    """The NREL 5 MW's ROSCO constants: at the pitch loop's set point PC_RefSpd the torque is the
    file's rated torque VS_RtTq (VS_RtPwr / (VS_GenEff PC_RefSpd)); below the region-2.5 line the
    torque is VS_Rgn2K omega^2, well below the constant power's, and it never exceeds VS_MaxTq."""
    c = load_turbine("nrel5mw").controller
    law = TorqueLaw.from_turbine(load_turbine("nrel5mw"))
    assert law(c.PC_RefSpd) == pytest.approx(c.VS_RtTq, rel=1e-5)
    for speed in (0.5 * c.PC_RefSpd, 0.8 * c.PC_RefSpd, 0.95 * c.PC_RefSpd):
        assert law(speed) == pytest.approx(c.VS_Rgn2K * speed**2, rel=1e-12)
        assert law(speed) < 0.8 * c.VS_RtPwr / (c.VS_GenEff * speed)
    assert max(law(s) for s in np.linspace(1.0, 1.3 * c.PC_RefSpd, 500)) <= c.VS_MaxTq
