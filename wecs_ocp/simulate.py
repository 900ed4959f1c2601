"""Time simulation of an assembled DAE with IDAS (SUNDIALS, through CasADi).

The inputs are functions of time inside the DAE (wind histories as CasADi interpolants), so one
IDAS run covers a whole chunk of the output grid; the run is split into a few chunks only to
report progress and to keep what was computed if IDAS fails. The energy audit integrates the
external power, the dissipation and the modulation power as quadratures alongside. The DAE and
the results' outputs run as compiled C code by default (:mod:`wecs_ocp.integrator`); the outputs
are evaluated once per chunk, for the bounds and the results together.

A discrete controller (:class:`SampledController`) closes the loop through the same integrator:
its inputs are parameters of the integrator, held over each sample (zero-order hold), and the
chunks are its samples; between them it measures the outputs it reads and sets the next command.
:class:`Bound` limits the region where the model holds (a generator beyond its pull-out slip, an
overspeeding rotor): the run stops at the first sample outside with a :class:`SimulationError`
that keeps the results up to there.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Collection, Mapping
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from typing import Protocol

import casadi as ca
import numpy as np

from .errors import Interrupted, ParameterError, SimulationError, is_interrupt, sigint_received
from .guards import check_finite
from .integrator import ArrayCall, compiled_parts, dae_integrator
from .model.assembly import Dae
from .results import TimeSeries
from .wind import WindSeries

InputSpec = float | WindSeries | ca.Function
_BLOCK = 1000   # output times evaluated at once when the results are collected (building a map costs more than linear time)
_REPORTED = ("u", "y", "bounded", "energy")   # the report's outputs at each output time
#: IDAS's counters summed over the chunks into the results' metadata: steps, evaluations of the
#: residual (the quadratures' integrands too, a separate evaluation) and of its Jacobian, and
#: the wall time spent in them (s).
_STATS = {"nsteps": "integrator_steps", "n_call_daeF": "residual_evaluations", "n_call_quadF": "quadrature_evaluations",
          "n_call_jacF": "jacobian_evaluations", "t_wall_daeF": "residual_time_s", "t_wall_quadF": "quadrature_time_s",
          "t_wall_jacF": "jacobian_time_s"}
#: The names of those counters in the results' metadata.
INTEGRATOR_COUNTERS = tuple(_STATS.values())


@dataclass(frozen=True)
class SimulationOptions:
    """IDAS settings: rtol, atol (relative and absolute tolerances), max_step (s, 0 = free),
    first_step (s, 0 = IDAS's own estimate, see :func:`wecs_ocp.integrator.dae_integrator`),
    chunks (pieces of the run, for progress and partial results), compiled (the DAE's residual
    and Jacobian as compiled C code; None: unless ``WECS_OCP_CODEGEN=0``, see
    :func:`wecs_ocp.integrator.dae_integrator`)."""

    rtol: float = 1e-6
    atol: float = 1e-6
    max_step: float = 0.0
    first_step: float = 0.0
    chunks: int = 10
    compiled: bool | None = None


@dataclass(frozen=True)
class Bound:
    """A limit of the region where the model holds: the DAE output or state ``name`` within
    [``lo``, ``hi``] (its unit), described as ``what`` in the message of a run that leaves it."""

    name: str
    lo: float
    hi: float
    what: str


class SampledController(Protocol):
    """A discrete controller in the loop: every ``sample_time`` (s) it reads the DAE outputs
    ``measured`` and returns the values of the DAE inputs ``inputs``, held until the next sample."""

    sample_time: float
    inputs: tuple[str, ...]
    measured: tuple[str, ...]

    def initial(self) -> np.ndarray:
        """The held inputs before the first sample."""
        ...

    def step(self, t: float, measured: np.ndarray) -> np.ndarray:
        """The held inputs over [t, t + sample_time] from the measurements at t."""
        ...


def _input_function(dae: Dae, inputs: Mapping[str, InputSpec], held: tuple[str, ...] = ()) -> ca.Function:
    """u(t, h): the inputs as functions of time, the ``held`` ones the entries of h; an input of
    role ``time`` not given is the time t itself (the clock of a wind box)."""
    t, h = ca.MX.sym("t"), ca.MX.sym("h", len(held))
    exprs = []
    for name in dae.input_names:
        if name in held:
            exprs.append(h[held.index(name)])
            continue
        if name not in inputs and dae.inputs[dae.index("u", name)].role == "time":   # a wind box's clock
            exprs.append(t)
            continue
        if name not in inputs:
            raise ParameterError(f"{dae.name}: no value given for the input '{name}'; inputs: {', '.join(dae.input_names)}")
        spec = inputs[name]
        if isinstance(spec, WindSeries):
            exprs.append(spec.casadi()(t))
        elif isinstance(spec, ca.Function):
            exprs.append(spec(t))
        else:
            v = float(spec)
            if not math.isfinite(v):
                raise ParameterError(f"input '{name}' = {spec} is not finite")
            exprs.append(ca.MX(v))
    unknown = (set(inputs) | set(held)) - set(dae.input_names)
    if unknown:
        raise ParameterError(f"{dae.name}: unknown input(s) {', '.join(sorted(unknown))}; inputs: {', '.join(dae.input_names)}")
    return ca.Function("inputs", [t, h], [ca.vertcat(*exprs) if exprs else ca.MX(0, 1)])


class _Columns:
    """Arrays with one column per output time, kept as the blocks the chunks give them in (no
    Python per output time); :meth:`drop` forgets the last times (a run that left a bound)."""

    def __init__(self, count: int) -> None:
        self.blocks: list[list[np.ndarray]] = [[] for _ in range(count)]

    def add(self, *columns: np.ndarray) -> None:
        for blocks, c in zip(self.blocks, columns, strict=True):
            blocks.append(c)

    def drop(self, count: int) -> None:
        """Forgets the last ``count`` times."""
        while count > 0:
            last = self.blocks[0][-1].shape[1]
            for blocks in self.blocks:
                if last <= count:
                    blocks.pop()
                else:
                    blocks[-1] = blocks[-1][:, :last - count]
            count -= min(last, count)

    def arrays(self) -> list[np.ndarray]:
        return [np.hstack(blocks) for blocks in self.blocks]


class _Report:
    """The inputs, the kept outputs, the bounded quantities and the stored energy at the output
    times, evaluated a chunk at a time as the run goes (on both cores), so that the bounds and the
    results read one evaluation; compiled when ``parts`` are."""

    def __init__(self, dae: Dae, u_of_t: ca.Function, n_held: int, keep: list[int], bounded: list[str],
                 parts: Mapping[str, ca.Function] | None) -> None:
        t, x, z, h = ca.MX.sym("t"), ca.MX.sym("x", dae.n_x), ca.MX.sym("z", dae.n_z), ca.MX.sym("h", n_held)
        u = u_of_t(t, h)
        y, e = parts["wecs_report"](t, x, z, u) if parts is not None else dae.report_function(t, x, z, u, ca.MX(0, 1))
        rows = _named_rows(dae, x, y, bounded, "bound")
        outs = [u, y[keep] if keep else ca.MX(0, 1), ca.vertcat(*rows) if rows else ca.MX(0, 1), e]
        self.fn = ca.Function("report", [t, x, z, h], [ca.densify(o) for o in outs], ["t", "x", "z", "h"], _REPORTED)
        self.columns = _Columns(len(_REPORTED))
        self._maps: dict[int, ArrayCall] = {}   # per block length, a map built once (a map costs more than linear time)

    def _evaluate(self, t: np.ndarray, X: np.ndarray, Z: np.ndarray, H: np.ndarray) -> list[np.ndarray]:
        m = len(t)
        if m not in self._maps:
            self._maps[m] = ArrayCall(self.fn.map(m, "thread", 2), ("t", "x", "z", "h"), _REPORTED)
        try:
            out = self._maps[m](t=t, x=X, z=Z, h=H)
        except RuntimeError:
            raise SimulationError(f"the outputs cannot be evaluated between t = {t[0]:.4g} s and t = {t[-1]:.4g} s "
                                  "(a block of the model failed there)") from None
        return [out[n] for n in _REPORTED]

    def add(self, t: np.ndarray, X: np.ndarray, Z: np.ndarray, H: np.ndarray) -> np.ndarray:
        """Evaluates the times ``t`` (states, algebraic variables, held inputs as columns); returns the bounded rows."""
        bounded = []
        for a in range(0, len(t), _BLOCK):
            b = min(len(t), a + _BLOCK)
            values = self._evaluate(t[a:b], X[:, a:b], Z[:, a:b], H[:, a:b])
            self.columns.add(*values)
            bounded.append(values[2])
        return np.hstack(bounded)

    def drop(self, count: int) -> None:
        """Forgets the last ``count`` times."""
        self.columns.drop(count)

    def arrays(self) -> list[np.ndarray]:
        """u, y, the bounded rows and the energy, one column per time."""
        return self.columns.arrays()


def _named_rows(dae: Dae, x: ca.MX, y: ca.MX, names: list[str], what: str) -> list[ca.MX]:
    """The DAE outputs (of ``y``) or states (of ``x``) named ``names``, in order.

    Raises
    ------
    ParameterError
        A name that is neither (``what``: what the rows are for, in the message).
    """
    rows = []
    for n in names:
        if n in dae.output_names:
            rows.append(y[dae.index("y", n)])
        elif n in dae.state_names:
            rows.append(x[dae.index("x", n)])
        else:
            raise ParameterError(f"{dae.name}: no output or state '{n}' to {what}")
    return rows


def _rows_function(dae: Dae, names: list[str], parts: Mapping[str, ca.Function] | None) -> ca.Function:
    """(t, x, z, u) -> the DAE outputs or states ``names`` (one column per time when mapped); the
    outputs from the compiled report when ``parts`` are given."""
    t, x, z, u = ca.MX.sym("t"), ca.MX.sym("x", dae.n_x), ca.MX.sym("z", dae.n_z), ca.MX.sym("u", dae.n_u)
    y = parts["wecs_report"](t, x, z, u)[0] if parts is not None else dae.output_function(t, x, z, u, ca.MX(0, 1))
    rows = _named_rows(dae, x, y, names, "measure or bound")
    return ca.Function("rows", [t, x, z, u], [ca.vertcat(*rows) if rows else ca.MX(0, 1)])


def _samples_per_step(controller: SampledController, dt: float) -> int:
    m = controller.sample_time / dt
    if not controller.sample_time > 0 or abs(m - round(m)) > 1e-6 * max(1.0, m) or round(m) < 1:
        raise ParameterError(f"simulate: the controller's sample time {controller.sample_time:g} s is not a whole "
                             f"multiple of the output step {dt:g} s; choose --dt dividing it (e.g. "
                             f"{controller.sample_time / max(1, math.ceil(1 / m)):g} s)")
    return int(round(m))


def simulate(dae: Dae, t_end: float, x0: np.ndarray, inputs: Mapping[str, InputSpec], *, dt: float = 0.01,
             z0: np.ndarray | None = None, t0: float = 0.0, options: SimulationOptions | None = None,
             progress: Callable[[float, float], None] | None = None, controller: SampledController | None = None,
             bounds: tuple[Bound, ...] = (), outputs: Collection[str] | None = None) -> TimeSeries:
    """Integrate the DAE from t0 to t_end with outputs every ``dt`` seconds.

    Returns a :class:`TimeSeries` of every state, algebraic variable, output and input, plus
    ``energy.*`` columns (stored energy and the time integrals of external power, dissipation and
    modulation power, J). ``progress(t, t_end)`` is called after each chunk.

    Parameters
    ----------
    controller : SampledController, optional
        Sets its ``inputs`` (not in ``inputs``) every ``sample_time`` s, a whole multiple of ``dt``.
    bounds : tuple of Bound
        The region where the model holds, checked at every output time.
    outputs : collection of str, optional
        The DAE outputs to keep in the results (default: every one of :func:`distinct_outputs`);
        states, algebraic variables, inputs and energies are always kept.

    Raises
    ------
    SimulationError
        IDAS failed, or the run left a bound; ``.partial`` holds the TimeSeries up to the last
        completed chunk (up to the first output outside the bound) and the message names the time,
        the quantity and a hint.
    ParameterError
        Bad arguments (non-finite initial state, missing inputs, t_end <= t0).
    Interrupted
        Ctrl-C during IDAS; ``.partial`` holds the TimeSeries up to the last completed chunk.
    """
    opts = options or SimulationOptions()
    if not t_end > t0 or not dt > 0:
        raise ParameterError(f"simulate: expected t_end > t0 and dt > 0, got t0 = {t0}, t_end = {t_end}, dt = {dt}")
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (dae.n_x,):
        raise ParameterError(f"simulate: initial state must be {dae.n_x} numbers, got shape {x0.shape}")
    check_finite("simulate: initial state x0", x0, dae.state_names, hint="start from a trim (steady_state)")
    held = tuple(controller.inputs) if controller is not None else ()
    u_of_t = _input_function(dae, inputs, held)
    hk = np.asarray(controller.initial(), dtype=float) if controller is not None else np.zeros(0)
    n_out = int(round((t_end - t0) / dt))
    grid = t0 + dt * np.arange(n_out + 1)
    grid[-1] = t_end
    # every input over the output grid, before IDAS sees any of it
    u_grid = np.array(u_of_t.map(len(grid))(grid.reshape(1, -1), np.tile(hk.reshape(-1, 1), len(grid)))).T.ravel()
    if not np.all(np.isfinite(u_grid)):   # the names only when one is reported
        check_finite("simulate: inputs over the run", u_grid, [f"{n} at t = {tk:g} s" for tk in grid for n in dae.input_names])
    if z0 is None:
        z0 = np.array(dae.algebraic_guess(t0, x0, np.zeros(dae.n_z), u_of_t(t0, hk), [])).ravel()
    z0 = check_finite("simulate: initial algebraic variables z0", z0, dae.algebraic_names,
                      hint="the BEM found no inflow angle at the initial state: check the wind and the rotor speed")
    parts = compiled_parts(dae, opts.compiled)
    if controller is not None:
        per = _samples_per_step(controller, dt)
        measure = _rows_function(dae, list(controller.measured), parts)
    else:
        per = int(math.ceil(n_out / max(1, min(opts.chunks, n_out))))
    check = _BoundCheck(bounds) if bounds else None

    # one integrator over a chunk of `per` output steps; parameters: the chunk's start time, the held inputs
    integrators: dict[int, ArrayCall] = {}

    def integrator(steps: int) -> ArrayCall:   # at most two: full chunks and the last one
        if steps not in integrators:
            F = dae_integrator(dae, dt * np.arange(1, steps + 1), lambda tau, p: u_of_t(p[0] + tau, p[1:]),
                               1 + len(held), rtol=opts.rtol, atol=opts.atol, max_step=opts.max_step,
                               first_step=opts.first_step, quadratures=True, solver="idas", name="sim", compiled=opts.compiled)
            integrators[steps] = ArrayCall(F, ("x0", "z0", "p"), ("xf", "zf", "qf"))
        return integrators[steps]
    stats = dict.fromkeys(_STATS, 0.0)

    def info() -> dict[str, object]:
        return {"compiled": parts is not None,
                **{name: int(stats[key]) if key.startswith("n") else stats[key] for key, name in _STATS.items()}}
    keep = [i for i in distinct_outputs(dae) if outputs is None or dae.output_names[i] in outputs]
    report = _Report(dae, u_of_t, len(held), keep, [b.name for b in bounds], parts)

    columns = _Columns(4)   # time, states, algebraic variables, energy quadratures
    columns.add(grid[:1].reshape(1, 1), x0.reshape(-1, 1), z0.reshape(-1, 1), np.zeros((3, 1)))
    xk, zk, qk, t_last = x0, z0, np.zeros(3), float(grid[0])
    k = 0
    wall = time.perf_counter()
    report.add(grid[:1], x0.reshape(-1, 1), z0.reshape(-1, 1), hk.reshape(-1, 1))

    def partial() -> TimeSeries:
        return _collect(dae, report, columns, wall, complete=False, keep=keep, extra=info())
    overlap = _Overlap(report, check, columns, partial)
    try:
        while k < n_out:
            if sigint_received():   # a Ctrl-C that a solver before the run took for a failure
                overlap.settle()
                raise Interrupted(f"interrupted at t = {t_last:.4g} s", partial=partial(), time=t_last)
            steps = min(per, n_out - k)
            tk = grid[k]
            if controller is not None:
                hk = np.asarray(controller.step(float(tk), np.array(measure(tk, xk, zk, u_of_t(tk, hk))).ravel()),
                                dtype=float)
            try:
                res = integrator(steps)(x0=xk, z0=zk, p=np.concatenate([[tk], hk]))
            except (RuntimeError, KeyboardInterrupt) as exc:
                overlap.settle()
                if is_interrupt(exc):
                    raise Interrupted(f"interrupted at t = {t_last:.4g} s", partial=partial(), time=t_last) from None
                worst = _worst_state(dae, xk, zk, u_of_t(tk, hk))
                raise SimulationError(
                    f"IDAS failed between t = {tk:.4g} s and t = {tk + steps * dt:.4g} s ({str(exc).splitlines()[-1][:160]}); "
                    f"fastest-changing state at t = {tk:.4g} s: {worst}. Hint: check the parameters for non-physical "
                    "values, shorten the step (--dt) or tighten the tolerances. The results up to t = "
                    f"{t_last:.4g} s are kept.", partial=partial()) from None
            got = integrator(steps).stats()
            for key in _STATS:
                stats[key] += got.get(key, 0.0)
            xs, zs, qs = res["xf"].reshape(dae.n_x, steps), res["zf"].reshape(dae.n_z, steps), res["qf"].reshape(3, steps)
            overlap.settle()   # the chunk before: its results and its bounds
            bad = ~np.isfinite(xs)
            if bad.any():   # the results up to the chunk's start are kept
                raise SimulationError(f"non-finite state {dae.state_names[int(np.argmax(bad.any(axis=1)))]} after "
                                      f"t = {tk:.4g} s", partial=partial())
            t_chunk = grid[k + 1:k + steps + 1]
            columns.add(t_chunk.reshape(1, -1), xs, zs, qk.reshape(-1, 1) + qs)
            overlap.submit(t_chunk, xs, zs, np.tile(hk.reshape(-1, 1), steps))
            xk, zk, qk, t_last = xs[:, steps - 1], zs[:, steps - 1], qk + qs[:, steps - 1], float(t_chunk[-1])
            k += steps
            if progress is not None:
                progress(float(grid[k]), float(t_end))
        overlap.settle()
    finally:
        overlap.close()
    return _collect(dae, report, columns, wall, complete=True, keep=keep, extra=info())


class _Overlap:
    """Evaluates a chunk's results (:class:`_Report`) on a second thread while IDAS integrates the
    next chunk, then checks them against the bounds. Both calls run outside Python's lock (CasADi's
    function buffers call into C), so on two cores the results cost no wall time beside IDAS's:
    half the wall time of the ``dq`` model's 100 s run, which takes 29 IDAS steps but 100 output
    times per simulated second. ``settle`` comes before anything that reads the results or ends the run."""

    def __init__(self, report: _Report, check: _BoundCheck | None, columns: _Columns,
                 partial: Callable[[], TimeSeries]) -> None:
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="wecs-ocp-results")
        self._report, self._check, self._columns, self._partial = report, check, columns, partial
        self._job: tuple[Future[np.ndarray], np.ndarray] | None = None

    def submit(self, t: np.ndarray, X: np.ndarray, Z: np.ndarray, H: np.ndarray) -> None:
        """Starts evaluating the chunk at times ``t`` (the one before settled)."""
        self._job = (self._pool.submit(self._report.add, t, X, Z, H), t)

    def settle(self) -> None:
        """Waits for the chunk started last and checks its bounds (a SimulationError as
        :class:`_BoundCheck` raises it, or the evaluation's)."""
        if self._job is None:
            return
        job, t = self._job
        self._job = None
        bounded = job.result()
        if self._check is not None:
            self._check(bounded, t, self._columns, self._report, self._partial)

    def close(self) -> None:
        self._pool.shutdown(wait=True)


class _BoundCheck:
    """Checks the last chunk's bounded rows against the bounds; on the first time outside, drops
    the times after it and raises a SimulationError with the partial results."""

    def __init__(self, bounds: tuple[Bound, ...]) -> None:
        self.bounds = bounds
        self.lo = np.array([b.lo for b in bounds])
        self.hi = np.array([b.hi for b in bounds])

    def __call__(self, V: np.ndarray, t: np.ndarray, columns: _Columns, report: _Report,
                 partial: Callable[[], TimeSeries]) -> None:
        steps = V.shape[1]
        out = (V < self.lo[:, None]) | (V > self.hi[:, None]) | ~np.isfinite(V)
        if not out.any():
            return
        j = int(np.argmax(out.any(axis=0)))
        i = int(np.argmax(out[:, j]))
        drop = steps - j - 1
        columns.drop(drop)
        report.drop(drop)
        b = self.bounds[i]
        raise SimulationError(f"the run left the region where the model holds at t = {t[j]:.4g} s: {b.what} "
                              f"({b.name} = {V[i, j]:.4g}, allowed {b.lo:.4g} .. {b.hi:.4g}); the results up to "
                              f"t = {t[j]:.4g} s are kept. Hint: a controller that holds the turbine (--controller "
                              "baseline), a lower wind or a pitch nearer the schedule.", partial=partial())


def _worst_state(dae: Dae, x: np.ndarray, z: np.ndarray, u: ca.DM) -> str:
    try:
        f = np.array(dae.function(0.0, x, z, u, [])[0]).ravel()
        i = int(np.argmax(np.abs(f) / (np.abs(x) + 1.0)))
        return f"{dae.state_names[i]} = {x[i]:.4g} (rate {f[i]:.4g})"
    except RuntimeError:
        return "unavailable (the model cannot be evaluated there)"


def _collect(dae: Dae, report: _Report, columns: _Columns, wall: float, complete: bool, keep: list[int],
             extra: Mapping[str, object]) -> TimeSeries:
    T, X, Z, Q = columns.arrays()
    U, Y, _, E = report.arrays()
    names = dae.state_names + dae.algebraic_names + [dae.output_names[i] for i in keep]
    names += [f"input.{k}" for k in dae.input_names]
    names += ["energy.stored", "energy.external", "energy.dissipated", "energy.modulation"]
    units = [s.unit for s in dae.states] + [s.unit for s in dae.algebraics] + [dae.outputs[i].unit for i in keep]
    units += [s.unit for s in dae.inputs] + ["J"] * 4
    data = np.hstack([X.T, Z.T, Y.T, U.T, E.reshape(-1, 1), Q.T])
    meta = {"model": dae.name, "complete": complete, "wall_time_s": time.perf_counter() - wall, **extra,
            **{k: v for k, v in dae.meta.items() if isinstance(v, str | int | float | bool)}}
    return TimeSeries(T.ravel(), tuple(names), tuple(units), data, meta)


def result_names(dae: Dae, outputs: Collection[str] | None = None) -> list[str]:
    """The column names of :func:`simulate`'s results, in order (``outputs`` as there)."""
    kept = [dae.output_names[i] for i in distinct_outputs(dae) if outputs is None or dae.output_names[i] in outputs]
    return (dae.state_names + dae.algebraic_names + kept + [f"input.{k}" for k in dae.input_names]
            + ["energy.stored", "energy.external", "energy.dissipated", "energy.modulation"])


def distinct_outputs(dae: Dae) -> list[int]:
    """The outputs that are a quantity of their own, by index: one column per quantity.

    Left out: an output named as a state (a component that reports its own state: the state's
    column holds it), and a resolved component input whose expression is exactly a component
    output (the bond or link that feeds it; the output keeps its name). The assembly's outputs
    are the components' outputs, then their resolved inputs, then the blocks' outputs, each in
    component order; the inputs begin where that order starts again. Without the SX core of
    the outputs (``<name>_core_y``) only the first rule applies.
    """
    states = set(dae.state_names)
    names = dae.output_names
    rank = {c: i for i, c in enumerate(dae.components)}
    r = [rank.get(n.split(".", 1)[0], -1) for n in names]
    first_input = next((i for i in range(1, len(r)) if 0 <= r[i] < r[i - 1]), len(r))
    drop = {i for i, n in enumerate(names) if n in states}
    try:
        core = dae.output_function.find_function(f"{dae.name}_core_y")
    except RuntimeError:
        core = None
    if core is not None and core.is_a("SXFunction"):
        y = core(*[ca.SX.sym(core.name_in(i), core.size_in(i)) for i in range(core.n_in())])
        outputs = {y[i].element_hash(): i for i in range(first_input)}
        drop |= {j for j in range(first_input, len(names)) if r[j] >= 0 and y[j].element_hash() in outputs}
    return [i for i in range(len(names)) if i not in drop]


def energy_balance_error(result: TimeSeries) -> float:
    """|Delta H - integral(external + modulation - dissipation)| over integral |external| (-)."""
    dH = result["energy.stored"][-1] - result["energy.stored"][0]
    ext, diss, mod = (result[f"energy.{k}"][-1] for k in ("external", "dissipated", "modulation"))
    scale = max(abs(ext), abs(diss), abs(dH), 1e-12)
    return float(abs(dH - (ext + mod - diss)) / scale)
