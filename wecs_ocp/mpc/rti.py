"""The real-time iteration: full SQP steps on the NLP of :mod:`.nmpc`, each QP condensed per stage.

One iteration evaluates the NLP's value, gradient, constraints, their Jacobian and the
Hessian (the Gauss-Newton one of a least-squares cost, or the exact Hessian of the Lagrangian)
once, in one function, solves the QP in the step and takes the full step: the RTI of Diehl,
Bock and Schloeder (SIAM J. Control Optim. 43, 2005). CasADi's ``sqpmethod`` with one
iteration takes the same step, then evaluates the Jacobian again at the new point for its
convergence test and runs a line search that the RTI does not use.

The QP is condensed stage by stage before the QP solver sees it. In each stage the collocation
points v_k enter through the stage's collocation equations C_x dx_k + C_v dv_k + C_u du_k = -c_k
alone, with C_v invertible (the Radau IIA step of a stage shorter than the model's time
constants), so dv_k = T_0 + T_x dx_k + T_u du_k is substituted into the stage's other rows, its
Hessian block and gradient (H_r = M' H M, g_r = M' (g + H m_0), M the map (dx_k, du_k) -> dz_k,
m_0 its offset); the interior points' limits become constraint rows. This is the elimination of
the integration variables that acados applies to its implicit Runge-Kutta stages (Quirynen et
al., J. Process Control 2015). The condensed QP has the stage's state and its inputs alone: 2
inputs per stage instead of 2 + n_x d, and HPIPM's Riccati recursion costs (n_x + n_u)^3 per
stage. Its solution is the full QP's: dv_k follows from the formula above, the collocation
equations' multipliers from the stationarity of the Lagrangian in v_k.

The solver is called like a CasADi NLP solver (``x0, p, lbx, ubx, lbg, ubg, lam_x0, lam_g0`` ->
``x, f, g, lam_x, lam_g``; ``stats()``), where ``f`` and ``g`` are the QP model's values at the
new point (f + grad f' dw + dw' H dw / 2 and g + J dw): the RTI evaluates nothing after its step.
Each QP starts afresh (``lam_x0`` is not used); ``lam_g0`` enters the exact Hessian only.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import MpcError


@dataclass(frozen=True)
class StageLayout:
    """The block structure of the NLP: N stages, each with the variables (x_k: ``nx``, v_k:
    ``nv`` eliminated, u_k: ``nu``) and the constraint rows (the gap x_{k+1} = ... : ``nx``, the
    equations that fix v_k: ``nv``, then ``n_other``), then x_N. ``bounded`` are the entries of
    v_k whose limits stay (as constraint rows) in the condensed QP."""

    N: int
    nx: int
    nv: int
    nu: int
    n_other: int
    bounded: tuple[int, ...]

    @property
    def stage(self) -> int:
        return self.nx + self.nv + self.nu

    @property
    def rows(self) -> int:
        return self.nx + self.nv + self.n_other


class _Buffered:
    """A CasADi function evaluated on numpy arrays of its inputs' and outputs' nonzeros."""

    def __init__(self, fn: ca.Function) -> None:
        self.fn = fn   # the buffer evaluates it: it must live as long
        self._buf, self._eval = fn.buffer()
        self.ins = [np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())]
        self.outs = [np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())]
        for i, a in enumerate(self.ins):
            self._buf.set_arg(i, memoryview(a))
        for i, a in enumerate(self.outs):
            self._buf.set_res(i, memoryview(a))

    def __call__(self, *args: np.ndarray | float) -> list[np.ndarray]:
        for a, v in zip(self.ins[:len(args)], args, strict=True):
            a[:] = v
        self._eval()
        return self.outs


def _blocks(sp: ca.Sparsity, row_block: int, col_block: int, n: int, extra: int) -> tuple[np.ndarray, np.ndarray]:
    """Where each nonzero of ``sp`` lands in a stack of n dense stage blocks of row_block x
    (col_block + extra) (rows and columns of stage k, then the next stage's first ``extra``
    columns): (flat positions, kept) with ``kept`` the nonzeros inside the stage rows."""
    rows, cols = (np.array(v) for v in sp.get_triplet())
    k = rows // row_block
    local = cols - k * col_block
    inside = (k < n) & (local >= 0) & (local < col_block + extra)
    if np.any((k < n) & ~inside):
        raise MpcError("RTI: the NLP's Jacobian or Hessian couples stages beyond the next stage's state")
    flat = (k * row_block + rows % row_block) * (col_block + extra) + local
    if extra:   # the next stage's state enters its gap row alone: the condensed QP keeps only that diagonal
        nxt = inside & (local >= col_block)
        if np.any(nxt & (rows % row_block != local - col_block)):
            raise MpcError("RTI: a stage's rows depend on the next stage's state other than through the gap's "
                           "diagonal; the condensed QP keeps only that diagonal")
    return flat[inside], inside


class RealTimeIteration:
    """``iterations`` full SQP steps of the NLP whose QP data ``qp_data`` (x, p, lam_g) -> (f,
    grad f, g, jac g, H) is given on the stage structure ``layout``, each condensed QP by the
    CasADi conic plugin ``qp_solver`` with ``qp_options`` (HPIPM's stage structure is added)."""

    def __init__(self, qp_data: ca.Function, layout: StageLayout, qp_solver: str, qp_options: dict,
                 iterations: int = 1) -> None:
        self._data, self._lay, self._iterations = _Buffered(qp_data), layout, iterations
        L = layout
        self._J_at, self._J_kept = _blocks(qp_data.sparsity_out(3), L.rows, L.stage, L.N, L.nx)
        self._H_at, self._H_kept = _blocks(qp_data.sparsity_out(4), L.stage, L.stage, L.N, 0)
        nr, ng = L.nx + L.nu, L.nx + L.n_other + len(L.bounded)
        self._nr, self._ng = nr, ng
        # the condensed QP: per stage (x_k, u_k), rows (gap, other, the points' limits); then x_N
        n_y, n_a = L.N * nr + L.nx, L.N * ng
        a_pattern, h_pattern = np.zeros((n_a, n_y), bool), np.zeros((n_y, n_y), bool)
        for k in range(L.N):
            a_pattern[k * ng:(k + 1) * ng, k * nr:(k + 1) * nr] = True
            a_pattern[k * ng + np.arange(L.nx), (k + 1) * nr + np.arange(L.nx)] = True   # the gap's identity in x_{k+1}
            h_pattern[k * nr:(k + 1) * nr, k * nr:(k + 1) * nr] = True
        self._A_sp, self._A_rc = _sparsity(a_pattern)
        self._H_sp, self._H_rc = _sparsity(h_pattern)
        structure = {"N": L.N, "nx": [L.nx] * (L.N + 1), "nu": [L.nu] * L.N + [0], "ng": [ng - L.nx] * L.N + [0]}
        opts = {**structure, **qp_options} if qp_solver == "hpipm" else qp_options
        self._qp = ca.conic("rti_qp", qp_solver, {"h": self._H_sp, "a": self._A_sp}, opts)
        self._stats: dict = {}

    def __call__(self, *, x0, p, lbx, ubx, lbg, ubg, lam_x0=None, lam_g0=None) -> dict:  # noqa: ANN001
        w = np.asarray(x0, dtype=float).ravel().copy()
        lam_g = np.zeros(len(np.ravel(lbg))) if lam_g0 is None else np.asarray(lam_g0, dtype=float).ravel()
        times = dict.fromkeys(("nlp_qp_data", "condensing", "QP"), 0.0)
        done = 0
        while done < self._iterations and np.all(np.isfinite(w)):
            t0 = time.perf_counter()
            f, grad, g, J, H = (a.copy() for a in self._data(w, np.ravel(p), lam_g))
            t1 = time.perf_counter()
            step = self._condense(w, grad, g, J, H, np.ravel(lbx), np.ravel(ubx), np.ravel(lbg), np.ravel(ubg))
            t2 = time.perf_counter()
            y, lam_a, lam_y = self._solve(*step["qp"])
            t3 = time.perf_counter()
            dw, lam_x, lam_g = self._expand(step, y, lam_a, lam_y)
            model = self._model(step, dw)
            times["nlp_qp_data"] += t1 - t0
            times["condensing"] += t2 - t1 + time.perf_counter() - t3
            times["QP"] += t3 - t2
            w = w + dw
            done += 1
        self._stats = {"return_status": "Solve_Succeeded" if np.all(np.isfinite(w)) else "Non_Finite_Step",
                       "iter_count": done, **{f"t_wall_{k}": v for k, v in times.items()}}
        return {"x": w, "f": float(f[0]) + model["f"], "g": g + model["g"], "lam_x": lam_x, "lam_g": lam_g}

    def stats(self) -> dict:
        """The last call's ``return_status``, ``iter_count`` and ``t_wall_*`` (s) of its parts."""
        return dict(self._stats)

    # ---- condensing -----------------------------------------------------------------------------
    def _condense(self, w, grad, g, J, H, lbx, ubx, lbg, ubg) -> dict:  # noqa: ANN001
        """The stage blocks, the elimination of each stage's v_k and the condensed QP's data."""
        L = self._lay
        N, nx, nv, nu, st = L.N, L.nx, L.nv, L.nu, L.stage
        ix, iv, iu = np.arange(nx), nx + np.arange(nv), nx + nv + np.arange(nu)
        B = np.zeros(N * L.rows * (st + nx))
        B[self._J_at] = J[self._J_kept]
        B = B.reshape(N, L.rows, st + nx)
        Hk = np.zeros(N * st * st)
        Hk[self._H_at] = H[self._H_kept]
        Hk = Hk.reshape(N, st, st)
        gk = g[:N * L.rows].reshape(N, L.rows)
        zk = w[:N * st].reshape(N, st)
        gradk = grad[:N * st].reshape(N, st)
        coll = B[:, nx:nx + nv, :st]
        # dv = T0 + Tx dx + Tu du from C_x dx + C_v dv + C_u du = -c
        rhs = np.concatenate([gk[:, nx:nx + nv, None], coll[:, :, ix], coll[:, :, iu]], axis=2)
        T = -np.linalg.solve(coll[:, :, iv], rhs)
        M = np.zeros((N, st, nx + nu))
        M[:, ix, ix] = 1.0
        M[:, nx + nv + np.arange(nu), nx + np.arange(nu)] = 1.0
        M[:, nx:nx + nv, :] = T[:, :, 1:]
        m0 = np.zeros((N, st))
        m0[:, iv] = T[:, :, 0]
        kept = np.concatenate([np.arange(nx), nx + nv + np.arange(L.n_other)])   # gap and other rows
        Bs = B[:, kept, :st]
        offset = np.einsum("nrc,nc->nr", Bs, m0)
        bnd = np.array(L.bounded, dtype=int)
        rows = np.concatenate([Bs @ M, T[:, bnd, 1:]], axis=1)   # (N, ng, nr)
        lo_g, hi_g = lbg[:N * L.rows].reshape(N, L.rows)[:, kept], ubg[:N * L.rows].reshape(N, L.rows)[:, kept]
        v = zk[:, iv][:, bnd]
        lo_v, hi_v = lbx[:N * st].reshape(N, st)[:, iv][:, bnd], ubx[:N * st].reshape(N, st)[:, iv][:, bnd]
        lba = np.concatenate([lo_g - gk[:, kept] - offset, lo_v - v - T[:, bnd, 0]], axis=1)
        uba = np.concatenate([hi_g - gk[:, kept] - offset, hi_v - v - T[:, bnd, 0]], axis=1)
        Mt = np.transpose(M, (0, 2, 1))
        Hr = Mt @ Hk @ M
        gr = (Mt @ (gradk + (Hk @ m0[:, :, None])[:, :, 0])[:, :, None])[:, :, 0]
        return {"B": B, "Hk": Hk, "gradk": gradk, "T": T, "M": M, "m0": m0, "kept": kept,
                "qp": (rows, B[:, :nx, st:], Hr, gr, lba, uba, self._reduced(lbx - w), self._reduced(ubx - w),
                       grad[N * st:])}

    def _reduced(self, a: np.ndarray) -> np.ndarray:
        """(x_k, u_k) of every stage and x_N out of a vector over w."""
        L = self._lay
        body = a[:L.N * L.stage].reshape(L.N, L.stage)
        return np.concatenate([np.hstack([body[:, :L.nx], body[:, L.nx + L.nv:]]).ravel(), a[L.N * L.stage:]])

    def _solve(self, rows, next_x, Hr, gr, lba, uba, lbx, ubx, grad_end) -> tuple:  # noqa: ANN001
        """The condensed QP by the conic solver: (dy, lam_a, lam_x)."""
        L, nr, ng = self._lay, self._nr, self._ng
        n_y = L.N * nr + L.nx
        A = np.zeros((L.N * ng, n_y))
        Hd = np.zeros((n_y, n_y))
        for k in range(L.N):
            A[k * ng:(k + 1) * ng, k * nr:(k + 1) * nr] = rows[k]
            A[k * ng + np.arange(L.nx), (k + 1) * nr + np.arange(L.nx)] = np.diagonal(next_x[k])
            Hd[k * nr:(k + 1) * nr, k * nr:(k + 1) * nr] = Hr[k]
        q = np.concatenate([gr.ravel(), grad_end])
        # a fresh buffer (and solver memory) per QP: a reused FunctionBuffer of CasADi's HPIPM
        # interface returns its first QP's solution for new data; the buffer saves the DM
        # conversions of a plain call (about 1 ms here)
        qp = _Buffered(self._qp)
        x, _, lam_a, lam_x = qp(Hd[self._H_rc], q, A[self._A_rc], lba.ravel(), uba.ravel(), lbx, ubx, 0.0, 0.0, 0.0)
        return x, lam_a, lam_x

    def _expand(self, step: dict, y: np.ndarray, lam_a: np.ndarray, lam_y: np.ndarray) -> tuple:
        """(dw, lam_x, lam_g) of the full QP from the condensed one's solution."""
        L = self._lay
        N, nx, nv, nr, ng = L.N, L.nx, L.nv, self._nr, self._ng
        yk = y[:N * nr].reshape(N, nr)
        dv = step["T"][:, :, 0] + np.einsum("nvr,nr->nv", step["T"][:, :, 1:], yk)
        dz = np.concatenate([yk[:, :nx], dv, yk[:, nx:]], axis=1)
        dw = np.concatenate([dz.ravel(), y[N * nr:]])
        lam_yk, lam_ak = lam_y[:N * nr].reshape(N, nr), lam_a.reshape(N, ng)
        lam_v = np.zeros((N, nv))
        lam_v[:, list(L.bounded)] = lam_ak[:, nx + L.n_other:]
        lam_x = np.concatenate([np.concatenate([lam_yk[:, :nx], lam_v, lam_yk[:, nx:]], axis=1).ravel(), lam_y[N * nr:]])
        # the collocation rows' multipliers: stationarity of the Lagrangian in v_k
        B, kept = step["B"], step["kept"]
        iv = nx + np.arange(nv)
        stat = (np.einsum("nvt,nt->nv", step["Hk"][:, iv, :], dz) + step["gradk"][:, iv] + lam_v
                + np.einsum("nrv,nr->nv", B[:, kept][:, :, iv], lam_ak[:, :nx + L.n_other]))
        lam_c = -np.linalg.solve(np.transpose(B[:, nx:nx + nv, iv], (0, 2, 1)), stat[:, :, None])[:, :, 0]
        lam_g = np.zeros((N, L.rows))
        lam_g[:, kept] = lam_ak[:, :nx + L.n_other]
        lam_g[:, nx:nx + nv] = lam_c
        return dw, lam_x, lam_g.ravel()

    def _model(self, step: dict, dw: np.ndarray) -> dict:
        """The QP model's change of f (grad' dw + dw' H dw / 2) and of g (J dw) over the step."""
        L = self._lay
        N, nx, st = L.N, L.nx, L.stage
        dz = dw[:N * st].reshape(N, st)
        nxt = np.vstack([dz[1:, :nx], dw[N * st:][None, :nx]])
        df = float(np.sum(step["gradk"] * dz) + 0.5 * np.einsum("ns,nst,nt->", dz, step["Hk"], dz))
        dg = np.einsum("nrc,nc->nr", step["B"][:, :, :st], dz) + np.einsum("nrc,nc->nr", step["B"][:, :, st:], nxt)
        return {"f": df, "g": dg.ravel()}


def _sparsity(pattern: np.ndarray) -> tuple[ca.Sparsity, tuple[np.ndarray, np.ndarray]]:
    """The CasADi sparsity of a boolean pattern and its nonzeros' (rows, columns) in CasADi's
    (column-major) order."""
    cols, rows = np.nonzero(pattern.T)
    return ca.Sparsity.triplet(pattern.shape[0], pattern.shape[1], rows.tolist(), cols.tolist()), (rows, cols)
