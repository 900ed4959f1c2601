"""The one integrator wrapper: a CasADi SUNDIALS integrator (IDAS or CVODES) for a :class:`Dae`.

:func:`wecs_ocp.simulate.simulate` integrates over chunks of its output grid, the MPC's sampled
plant over one sample; both build their integrator here. The inputs are CasADi expressions of
the time since the start of the integration and of the integrator's parameters, so a caller
either feeds time functions (``simulate``: the parameter is the start time) or sample values
(the plant: command and wind at both ends of the sample).

The DAE's residual and its Jacobian run compiled by default (for models of at most
:data:`AUTO_COMPILE_MAX_STATES` states and algebraic variables): CasADi generates their C code, a C
compiler builds it once per model (:func:`wecs_ocp.cache.compile_functions`, a disk cache keyed by content)
and the integrator calls the library. Where that fails (no compiler), the integrator evaluates
the CasADi graph itself, after one :class:`~wecs_ocp.cache.CompilerWarning`.
"""
from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Sequence

import casadi as ca
import numpy as np

from .cache import Cache, CompileFailure, CompilerWarning, compile_functions
from .errors import ParameterError
from .model.assembly import Dae

#: Solvers: "auto" is IDAS when the DAE has algebraic variables, CVODES otherwise.
SOLVERS = ("auto", "idas", "cvodes")
#: Environment variable: "0" runs every integrator on the interpreted CasADi graph, "1" compiles
#: every model; unset, a model is compiled when it has at most :data:`AUTO_COMPILE_MAX_STATES`.
CODEGEN_ENV = "WECS_OCP_CODEGEN"
#: The largest DAE (states plus algebraic variables) compiled when not told: the compiler's time
#: and memory grow much faster than the model (the paper turbine's ``dq`` model, 164 states plus
#: 9 inflow angles: about a minute; the 24-section ``dq`` model: more than 8 minutes and 4.5 GB
#: in cc1, not finished), so larger models run interpreted unless compiling is asked for.
AUTO_COMPILE_MAX_STATES = 250

#: The compiled functions of :func:`dae_parts` that carry their Jacobian (IDAS's Newton matrix).
DIFFERENTIATED = ("wecs_res",)

_COMPILED: Cache[dict[str, ca.Function] | CompileFailure] = Cache(32)


def codegen_default(dae: Dae) -> bool:
    """Whether an integrator of ``dae`` runs compiled when not told: :data:`CODEGEN_ENV` "1"
    always, "0" never, unset when the DAE has at most :data:`AUTO_COMPILE_MAX_STATES`."""
    setting = os.environ.get(CODEGEN_ENV, "").strip()
    if setting in ("0", "1"):
        return setting == "1"
    return dae.n_x + dae.n_z <= AUTO_COMPILE_MAX_STATES


def dae_parts(dae: Dae) -> list[ca.Function]:
    """The functions a simulation of ``dae`` evaluates, of (t, x, z, u): ``wecs_res`` -> (ode, alg),
    compiled with its Jacobian (:data:`DIFFERENTIATED`), ``wecs_quad`` -> the energy quadratures'
    integrands (:meth:`Dae.simulation_function`; not differentiated, which SUNDIALS does not
    need) and ``wecs_report`` -> (y, energy), the outputs and the stored energy of the results
    (:meth:`Dae.report_function`)."""
    t, x, z, u = ca.MX.sym("t"), ca.MX.sym("x", dae.n_x), ca.MX.sym("z", dae.n_z), ca.MX.sym("u", dae.n_u)
    args, names = [t, x, z, u], ["t", "x", "z", "u"]
    p = ca.MX(0, 1)
    res = ca.Function("wecs_res", args, list(dae.function(t, x, z, u, p)), names, ["ode", "alg"])
    quad = ca.Function("wecs_quad", args, [dae.simulation_function(t, x, z, u, p)[2]], names, ["quad"])
    report = ca.Function("wecs_report", args, list(dae.report_function(t, x, z, u, p)), names, ["y", "energy"])
    return [res, quad, report]


def runs_compiled(dae: Dae, compiled: bool | None) -> bool:
    """Whether :func:`dae_integrator` with these arguments evaluates compiled code (compiles it if needed)."""
    return compiled_parts(dae, compiled) is not None


def compiled_parts(dae: Dae, compiled: bool | None) -> dict[str, ca.Function] | None:
    """The compiled :func:`dae_parts` of ``dae`` by name (built once per model, loaded once per
    process), or None: not asked for (``compiled`` False, or None and :func:`codegen_default`
    False), or compiling failed (then after one :class:`~wecs_ocp.cache.CompilerWarning`)."""
    if not (codegen_default(dae) if compiled is None else compiled):
        return None
    def build() -> dict[str, ca.Function] | CompileFailure:
        try:
            return compile_functions(dae_parts(dae), DIFFERENTIATED)
        except CompileFailure as exc:
            warnings.warn(f"{dae.name}: the DAE runs interpreted (slower): {exc} (set {CODEGEN_ENV}=0 to skip "
                          "compiling)", CompilerWarning, stacklevel=4)
            return exc
    got = _COMPILED.get(dae, build)
    return None if isinstance(got, CompileFailure) else got


def dae_integrator(dae: Dae, grid: float | Sequence[float] | np.ndarray, inputs: Callable[[ca.MX, ca.MX], ca.MX],
                   n_p: int, *, rtol: float, atol: float, max_order: int | None = None, max_step: float = 0.0,
                   first_step: float = 0.0, quadratures: bool = False, solver: str = "auto", name: str = "dae",
                   compiled: bool | None = None, linear_solver: str = "csparse") -> ca.Function:
    """A CasADi integrator of ``dae`` from t = 0 to the output times ``grid``.

    Parameters
    ----------
    dae : Dae
        The model; integrated with no DAE parameters (``p`` of the DAE empty).
    grid : float or (n,) array (s)
        Output times after the start (> 0, increasing); the outputs ``xf``, ``zf``, ``qf`` have one
        column per time.
    inputs : callable (tau, p) -> (n_u,) MX
        The DAE's inputs as expressions of the time since the start ``tau`` (s) and the
        integrator's parameters ``p`` (``n_p`` of them).
    n_p : int
        Number of integrator parameters (given as ``p=`` when the integrator is called).
    rtol, atol : float
        Relative and absolute tolerances of SUNDIALS.
    max_order : int, optional
        Largest BDF order (SUNDIALS' default, 5, when None).
    max_step : float (s)
        Largest step; 0: no limit.
    first_step : float (s)
        SUNDIALS' first step (``step0``, at most the first output time); 0: its own estimate, which
        after a restart is of the order of 1e-5 s, so that its step doubles some seven times, with
        a Jacobian at nearly every doubling, before it reaches its working size.
    quadratures : bool
        Integrate the DAE's energy quadratures too (:meth:`Dae.simulation_function`; output ``qf``).
    solver : {"auto", "idas", "cvodes"}
        "auto": IDAS when the DAE has algebraic variables, else CVODES. IDAS computes consistent
        algebraic initial values (``calc_ic``).
    name : str
        Name of the CasADi function.
    compiled : bool, optional
        Evaluate the DAE's residual and Jacobian as compiled C code (:func:`dae_parts`, built once
        per model); None: :func:`codegen_default`. Falls back to the interpreted graph, with a
        :class:`~wecs_ocp.cache.CompilerWarning`, when compiling fails.
    linear_solver : str
        CasADi's linear solver of the Newton matrix (SUNDIALS' ``linear_solver`` option; the
        default "csparse" is a sparse direct LU, "qr" a sparse QR, "lapacklu" a dense LU).

    Returns
    -------
    casadi.Function
        The integrator: inputs ``x0``, ``z0`` (IDAS), ``p``; outputs ``xf``, ``zf``, ``qf``.

    Raises
    ------
    ParameterError
        Unknown solver or linear solver, CVODES for a DAE with algebraic variables, or a grid that is not positive and increasing.
    """
    times = np.atleast_1d(np.asarray(grid, dtype=float))
    if solver not in SOLVERS:
        raise ParameterError(f"dae_integrator: solver '{solver}' is not known; expected one of {', '.join(SOLVERS)}")
    if not ca.has_linsol(linear_solver):
        raise ParameterError(f"dae_integrator: CasADi has no linear solver '{linear_solver}' (e.g. csparse, qr, lapacklu)")
    if solver == "cvodes" and dae.n_z:
        raise ParameterError(f"dae_integrator: {dae.name} has {dae.n_z} algebraic variables; CVODES integrates "
                             "ODEs only: use solver='idas' or 'auto'")
    if not (times.size and np.all(np.isfinite(times)) and times[0] > 0 and np.all(np.diff(times) > 0)):
        raise ParameterError(f"dae_integrator: the output times must be positive and increasing, got {times}")
    idas = solver == "idas" or (solver == "auto" and dae.n_z > 0)
    tau, p = ca.MX.sym("tau"), ca.MX.sym("p", n_p)
    x, z = ca.MX.sym("x", dae.n_x), ca.MX.sym("z", dae.n_z)
    u = inputs(tau, p)
    spec: dict[str, ca.MX] = {"x": x, "p": p, "t": tau}
    parts = compiled_parts(dae, compiled)
    if parts is not None:
        spec["ode"], alg = parts["wecs_res"](tau, x, z, u)
        if quadratures:
            spec["quad"] = parts["wecs_quad"](tau, x, z, u)
    elif quadratures:
        spec["ode"], alg, spec["quad"] = dae.simulation_function(tau, x, z, u, ca.MX(0, 1))
    else:
        spec["ode"], alg = dae.function(tau, x, z, u, ca.MX(0, 1))
    if idas:
        spec.update(z=z, alg=alg)
    opts: dict[str, object] = {"abstol": atol, "reltol": rtol, "linear_solver": linear_solver}
    if max_order is not None:
        opts["max_order"] = max_order
    if max_step > 0:
        opts["max_step_size"] = max_step
    if first_step > 0:
        opts["step0"] = min(first_step, float(times[0]))
    if idas:
        opts["calc_ic"] = True
    return ca.integrator(name, "idas" if idas else "cvodes", spec, 0.0, times.tolist(), opts)


_CUMULATIVE = ("n_call_", "t_wall_", "t_proc_")   # a function's own counters, summed over a buffer's calls


class ArrayCall:
    """A CasADi function called on numpy arrays through its FunctionBuffer, with no DM between:
    converting a 164 x 1000 DM to numpy costs about 11 ms (element by element), more than IDAS
    takes for a second of the ``dq`` model. ``inputs`` and ``outputs`` are the names used; an input
    not named is zero, an output not named is not computed. A failure raises the RuntimeError
    CasADi raises on a call (the integrator's message, an interrupt)."""

    def __init__(self, fn: ca.Function, inputs: Sequence[str], outputs: Sequence[str]) -> None:
        self.fn = fn
        self._buf, self._trigger = fn.buffer()
        self._totals: dict[str, float] = {}
        self._stats: dict[str, float] = {}
        self._ins = {n: np.zeros(fn.nnz_in(n)) for n in inputs}
        self._outs = {n: np.zeros(fn.nnz_out(n)) for n in outputs}
        for n, a in self._ins.items():
            self._buf.set_arg(fn.index_in(n), memoryview(a))
        for n, a in self._outs.items():
            self._buf.set_res(fn.index_out(n), memoryview(a))

    def __call__(self, **args: np.ndarray | float) -> dict[str, np.ndarray]:
        """The named outputs (fresh arrays of the outputs' shapes) at the named inputs (any shape of their size)."""
        for n, v in args.items():
            self._ins[n][:] = np.asarray(v, dtype=float).ravel(order="F")
        self._trigger()
        if self._buf.ret() != 0:   # type: ignore[attr-defined]
            raise RuntimeError(f"{self.fn.name()}: the evaluation failed")
        now = self._buf.stats()   # type: ignore[attr-defined]
        self._stats = {k: v - self._totals.get(k, 0) if k.startswith(_CUMULATIVE) else v for k, v in now.items()}
        self._totals = {k: v for k, v in now.items() if k.startswith(_CUMULATIVE)}
        return {n: a.reshape(self.fn.size_out(n), order="F").copy() for n, a in self._outs.items()}

    def stats(self) -> dict:
        """The statistics of the last call (an integrator's counters). The buffer's memory keeps its
        evaluation counters and timers (``n_call_*``, ``t_wall_*``, ``t_proc_*``) over calls, which
        a plain call starts afresh: they are given here as the last call's share."""
        return self._stats

