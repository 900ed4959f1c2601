"""The real-time iteration's condensed QP against the full QP of the same NLP.

At a warm-started sample of the benchmark's graded RTI, the step the RTI takes (HPIPM on the QP
with each stage's collocation points eliminated) is compared with CasADi's active-set ``qrqp``
on the full QP, collocation points and equations included, built from the same NLP functions:
the steps agree, and the RTI's step and multipliers satisfy the full QP's optimality conditions.
"""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from wecs_ocp.mpc.nmpc import NmpcController, NmpcSettings, graded_stages


@pytest.fixture(scope="module")
def sample(cmodel):
    """The RTI after three samples near rated, and the data of its next QP."""
    stages = graded_stages(40)
    ctl = NmpcController(cmodel, NmpcSettings(sample_time=0.05, horizon_steps=len(stages), stage_lengths=stages,
                                              collocation_degree=2, solver="rti"))
    x0, _ = cmodel.steady_state(16.0, power=cmodel.params["rated_power"])
    for k in range(3):
        ctl.step(x0 * (1 + 1e-3 * k), 16.0 + 0.3 * k)
    w0, lam_x0, lam_g0 = ctl._initial_guess(x0, ctl._u_prev)
    wind = np.full(len(stages), 16.5)
    par = np.concatenate([wind, ctl.power_reference(wind)])
    lbx, ubx = ctl._lbx.copy(), ctl._ubx.copy()
    lbx[:ctl._nxs] = ubx[:ctl._nxs] = np.concatenate([(x0 - ctl._offset) / ctl._scale, [ctl._u_prev]])
    return ctl, {"x0": w0, "p": par, "lbx": lbx, "ubx": ubx, "lbg": ctl._lbg, "ubg": ctl._ubg,
                 "lam_x0": lam_x0, "lam_g0": lam_g0}


def test_the_condensed_step_is_the_full_qps(sample):
    ctl, args = sample
    rti = ctl._solver
    f, grad, g, J, H = rti._data.fn(args["x0"], args["p"], args["lam_g0"])
    full = ca.conic("full", "qrqp", {"h": H.sparsity(), "a": J.sparsity()},
                    {"print_iter": False, "print_header": False})
    g = np.array(g).ravel()
    ref = full(h=H, g=grad, a=J, lba=args["lbg"] - g, uba=args["ubg"] - g, lbx=args["lbx"] - args["x0"],
               ubx=args["ubx"] - args["x0"])
    dw_ref = np.array(ref["x"]).ravel()
    got = rti(**args)
    dw = got["x"] - args["x0"]
    assert np.max(np.abs(dw_ref)) > 1.0   # a real step: the voltage plan moves by volts
    assert np.max(np.abs(dw - dw_ref)) < 1e-6 * np.max(np.abs(dw_ref))
    assert got["f"] - float(f) == pytest.approx(float(ref["cost"]), rel=1e-6)
    # the full QP's stationarity with the RTI's multipliers: H dw + grad + J' lam_g + lam_x = 0
    stationarity = (np.array(ca.mtimes(H, ca.DM(dw))).ravel() + np.array(grad).ravel()
                    + np.array(ca.mtimes(J.T, ca.DM(got["lam_g"]))).ravel() + got["lam_x"])
    assert np.max(np.abs(stationarity)) < 1e-6 * np.max(np.abs(np.array(grad)))
    # and its linearised constraints hold
    assert np.all(got["g"] >= args["lbg"] - 1e-7) and np.all(got["g"] <= args["ubg"] + 1e-7)


def test_the_rti_reports_its_parts(sample):
    ctl, args = sample
    ctl._solver(**args)
    stats = ctl._solver.stats()
    assert stats["return_status"] == "Solve_Succeeded"
    assert set(stats) >= {"t_wall_nlp_qp_data", "t_wall_condensing", "t_wall_QP"}
    assert all(stats[k] > 0 for k in stats if k.startswith("t_wall_"))


def test_a_stage_row_on_the_next_state_off_the_gap_diagonal_is_refused():
    """The condensed QP keeps only the diagonal of each gap's next-state block: any other coupling of a
    stage's rows to the next stage's state is refused when the RTI is built, not solved wrongly."""
    from wecs_ocp.errors import MpcError
    from wecs_ocp.mpc.rti import _blocks
    # 2 stages of 3 rows over 4 columns (the first 2 the stage's state), then the final state (2)
    gap_diagonal = ca.Sparsity.triplet(6, 10, [0, 1, 0, 1, 2], [0, 1, 4, 5, 3])
    _blocks(gap_diagonal, 3, 4, 2, 2)
    for row, col in ((0, 5), (2, 4)):   # a gap row off the diagonal, then an "other" row
        coupled = ca.Sparsity.triplet(6, 10, [0, 1, row], [0, 1, col])
        with pytest.raises(MpcError, match="other than through the gap's diagonal"):
            _blocks(coupled, 3, 4, 2, 2)
