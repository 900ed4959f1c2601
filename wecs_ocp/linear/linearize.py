"""Linearisation of the assembled DAE at an operating point into a ``control.StateSpace``.

Exact CasADi Jacobians of x' = f(x, z, u), 0 = g(x, z, u), y = h(x, z, u) at the operating
point; algebraic variables are eliminated by the implicit-function theorem,

    A = f_x - f_z g_z^-1 g_x,   B = f_u - f_z g_z^-1 g_u,
    C = h_x - h_z g_z^-1 g_x,   D = h_u - h_z g_z^-1 g_u.

The cyclic states (rotor azimuth) are left out by default: with an isotropic rotor in uniform
inflow no state derivative depends on the azimuth at the trim (its column of A is zero, to
rounding), and its own equation psi' = Omega only integrates the rotor speed. An operating
point with a prescribed rotor speed (generator decoupled) gives the model of the rotor, tower
and pitch servos only: the hub speed, drivetrain, generator and grid states are held.

State and input labels are the DAE's names (``blade1.flap.v1``, ``wind``, ...); output labels
are the DAE's output names with ``:`` for ``.`` (``generator:power_e``), because python-control
keeps the dot for ``system.signal`` references in interconnections (:func:`output_label`).
The model is a :class:`LinearModel`, a ``control.StateSpace`` that carries the DAE's
:class:`~wecs_ocp.model.component.Signal` of each state, input and output with its tags, so
that MBC3 and the modal analysis read roles, families and blade indices, not labels.
:func:`save_linear` / :func:`load_linear` keep the matrices with their labels, the signals' tags
and the operating point in ``.npz`` (NumPy) or ``.mat`` (MATLAB) files.
"""
from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import casadi as ca
import control
import numpy as np
import scipy.io

from ..cache import Cache
from ..errors import ModelError, ParameterError
from ..files import atomic_path
from ..model.component import Signal
from ..model.turbine import TurbineModel
from .trim import OperatingPoint, cyclic_states, decoupled_states

#: Output roles of the default output set, where the model has them.
DEFAULT_OUTPUT_ROLES = ("electrical_power", "generator_speed", "rotor_speed", "lss_torque", "hss_torque", "slip",
                        "tower_top_fa", "tower_top_acc", "tower_top_ss", "tower_base_moment", "gearbox_vibration")
#: Per-blade output roles of the default output set, blade by blade (the pitch: of blade k's servo, or the
#: collective one).
BLADE_OUTPUT_ROLES = ("pitch", "root_flap_moment", "root_edge_moment", "tip_flap")

_JACOBIANS: Cache[ca.Function] = Cache(16)


class LinearModel(control.StateSpace):
    """A ``control.StateSpace`` labelled by, and carrying, the tagged signals of its states,
    inputs and outputs (``state_signals``, ``input_signals``, ``output_signals``: tuples of
    :class:`~wecs_ocp.model.component.Signal`, named as in the DAE; the output labels are
    :func:`output_label` of their names). The results of python-control's operations on it
    are plain StateSpace models, without the tags.
    """

    def __init__(self, A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, *, states: Sequence[Signal],
                 inputs: Sequence[Signal], outputs: Sequence[Signal], name: str) -> None:
        super().__init__(A, B, C, D, states=[s.name for s in states], inputs=[s.name for s in inputs],
                         outputs=[output_label(s.name) for s in outputs], name=name)
        self.state_signals = tuple(states)
        self.input_signals = tuple(inputs)
        self.output_signals = tuple(outputs)


def output_label(name: str) -> str:
    """The StateSpace label of a DAE output: ``generator.power_e`` -> ``generator:power_e``."""
    return name.replace(".", ":")


def output_name(label: str) -> str:
    """The DAE output name of a StateSpace output label (inverse of :func:`output_label`)."""
    return label.replace(":", ".")


def jacobian_function(model: TurbineModel) -> ca.Function:
    """(x, z, u) -> (f, g, h, f_x, f_z, f_u, g_x, g_z, g_u, h_x, h_z, h_u), exact, cached per model."""
    return _JACOBIANS.get(model, lambda: _jacobians(model))


def _jacobians(model: TurbineModel) -> ca.Function:
    dae = model.dae
    x, z, u = ca.MX.sym("x", dae.n_x), ca.MX.sym("z", dae.n_z), ca.MX.sym("u", dae.n_u)
    p = ca.MX(0, 1)
    f, g = dae.function(0.0, x, z, u, p)
    h = dae.output_function(0.0, x, z, u, p)
    # one symbolic Jacobian cut into its nine blocks: building nine took 3.3 times as long (NREL 5 MW)
    J = ca.jacobian(ca.vertcat(f, g, h), ca.vertcat(x, z, u))
    rows = np.cumsum([0, dae.n_x, dae.n_z, h.shape[0]])
    cols = np.cumsum([0, dae.n_x, dae.n_z, dae.n_u])
    jac = [J[int(rows[i]):int(rows[i + 1]), int(cols[j]):int(cols[j + 1])] for i in range(3) for j in range(3)]
    return ca.Function(f"{dae.name}_jacobians", [x, z, u], [f, g, h, *jac])


def default_outputs(model: TurbineModel) -> list[str]:
    """The DAE outputs of the default linear model: electrical power, generator and rotor speed,
    shaft torques, slip, tower-top displacements and acceleration, tower-base moment, gearbox
    vibration, and per blade the pitch angle, root flap and edge moments and tip flap deflection
    (by their roles, where the model has them)."""
    dae = model.dae
    out = [dae.role_name("y", r) for r in DEFAULT_OUTPUT_ROLES if dae.find("y", role=r)]
    for b in range(1, model.n_blades + 1):
        for r in BLADE_OUTPUT_ROLES:
            found = dae.find("y", role=r, blade=b)
            if not found and r == "pitch" and b == 1:   # a collective servo
                found = dae.find("y", role=r, blade=0)
            out += [dae.outputs[i].name for i in found]
    return out


def linear_states(op: OperatingPoint, keep_cyclic: bool = False) -> list[int]:
    """Positions of the DAE states that the linear model keeps at this operating point."""
    model = op.model
    drop = set() if keep_cyclic else set(cyclic_states(model))
    if op.rotor_speed is not None:
        drop |= set(cyclic_states(model)) | {model.dae.role("x", "rotor_speed")} | set(decoupled_states(model))
    return [i for i in range(model.dae.n_x) if i not in drop]


def linearize(op: OperatingPoint, *, outputs: Sequence[str] | None = None, inputs: Sequence[str] | None = None,
              keep_cyclic: bool = False) -> LinearModel:
    """The linear model dx' = A dx + B du, dy = C dx + D du at ``op``.

    Parameters
    ----------
    op : OperatingPoint
        From :func:`~wecs_ocp.linear.trim.steady_state` (any preset; for an abc preset the
        point is not an equilibrium and the model is that of the instant at grid phase 0).
    outputs : list of str, optional
        DAE output names (or their labels); default :func:`default_outputs`.
    inputs : list of str, optional
        DAE input names; default all (wind, pitch references or motor voltages, grid voltage).
    keep_cyclic : bool
        Keep the azimuth state (default: left out, see the module docstring).

    Returns
    -------
    LinearModel
        A ``control.StateSpace`` labelled with the DAE's state, input and output names and
        carrying their tagged signals; ``name`` says where it was taken (python-control allows
        no dot in a name: 12.5 m/s is written 12p5 m/s).

    Raises
    ------
    ModelError
        An unknown output or input name, or a singular algebraic Jacobian g_z.
    """
    model, dae = op.model, op.model.dae
    out_names = [output_name(n) for n in outputs] if outputs is not None else default_outputs(model)
    in_names = list(inputs) if inputs is not None else list(dae.input_names)
    yi = [dae.index("y", n) for n in out_names]
    ui = [dae.index("u", n) for n in in_names]
    xi = linear_states(op, keep_cyclic)
    res = [np.array(v) for v in jacobian_function(model)(op.x, op.z, op.u)]
    fx, fz, fu, gx, gz, gu, hx, hz, hu = res[3:]
    if dae.n_z:
        try:
            lu = np.linalg.solve(gz, np.hstack([gx, gu]))
        except np.linalg.LinAlgError:
            raise ModelError(f"{dae.name}: the algebraic Jacobian g_z is singular at this point (index > 1?); "
                             "the algebraic variables cannot be eliminated") from None
        zx, zu = lu[:, :dae.n_x], lu[:, dae.n_x:]
        fx, fu = fx - fz @ zx, fu - fz @ zu
        hx, hu = hx - hz @ zx, hu - hz @ zu
    A = fx[np.ix_(xi, xi)]
    B = fu[np.ix_(xi, ui)]
    C = hx[np.ix_(yi, xi)]
    D = hu[np.ix_(yi, ui)]
    label = f"{dae.name} at {op.wind:g} m/s"
    if op.rotor_speed is not None:
        label += f", rotor speed {op.rotor_speed:g} rad/s prescribed"
    return LinearModel(A, B, C, D, states=[dae.states[i] for i in xi], inputs=[dae.inputs[i] for i in ui],
                       outputs=[dae.outputs[i] for i in yi], name=label.replace(".", "p"))


def operating_values(op: OperatingPoint, sys: control.StateSpace) -> dict[str, object]:
    """The operating point of a linear model: x0, u0, y0 (the trim values of its signals, SI),
    wind (m/s), pitch (rad), rotor_speed (rad/s), azimuth (rad), preset, prescribed_speed."""
    dae = op.model.dae
    y = op.outputs()
    omega = op.x[dae.role("x", "rotor_speed")]
    azimuth = dae.find("x", role="azimuth")
    return {"x0": np.array([op.x[dae.index("x", n)] for n in sys.state_labels]),
            "u0": np.array([op.u[dae.index("u", n)] for n in sys.input_labels]),
            "y0": np.array([y[dae.index("y", output_name(n))] for n in sys.output_labels]),
            "wind": op.wind, "pitch": op.pitch, "rotor_speed": float(omega),
            "azimuth": float(op.x[dae.role("x", "azimuth")]) if azimuth else 0.0,
            "preset": op.model.preset.name, "prescribed_speed": op.rotor_speed is not None}


_GROUPS = ("state", "input", "output")


def _tags(s: Signal) -> list[object]:
    return [s.unit, s.description, s.role, s.family, s.blade, s.mbc]


def save_linear(sys: control.StateSpace, path: str | Path, values: dict[str, object] | None = None) -> Path:
    """Write a linear model with its labels, the tags of a LinearModel's signals (as JSON text,
    ``signal_tags``) and :func:`operating_values` to ``.npz`` or ``.mat``.

    The file is written atomically (a temporary file beside it, then renamed). ``values`` other
    than x0, u0, y0 go to ``meta`` (JSON text) and, in a ``.mat`` file, also to the struct
    ``operating_point``; ``pitch`` there is in rad (``pitch_deg`` in deg when given).

    Raises
    ------
    ParameterError
        Another file extension.
    """
    path = Path(path)
    data: dict[str, object] = {"A": sys.A, "B": sys.B, "C": sys.C, "D": sys.D,
                               "state_names": np.array(sys.state_labels, dtype=object),
                               "input_names": np.array(sys.input_labels, dtype=object),
                               "output_names": np.array(sys.output_labels, dtype=object), "name": sys.name}
    if isinstance(sys, LinearModel):
        data["signal_tags"] = json.dumps({g: [_tags(s) for s in getattr(sys, f"{g}_signals")] for g in _GROUPS})
    vals = dict(values or {})
    for k in ("x0", "u0", "y0"):
        if k in vals:
            data[k] = np.asarray(vals.pop(k), dtype=float)
    data["meta"] = json.dumps({k: (bool(v) if isinstance(v, bool | np.bool_) else v) for k, v in vals.items()})
    if path.suffix not in (".npz", ".mat"):
        raise ParameterError(f"linear model file '{path}': expected a .npz or .mat file name")
    with atomic_path(path) as tmp:
        if path.suffix == ".npz":
            np.savez(tmp, **{k: (np.array(v, dtype=str) if k.endswith("_names") else v) for k, v in data.items()})
        else:   # the operating point also as a struct of numbers and texts, for MATLAB (meta is JSON text)
            op = {k: v for k, v in vals.items() if isinstance(v, bool | int | float | str | np.generic)}
            scipy.io.savemat(tmp, data | {"operating_point": op})
    return path


def load_linear(path: str | Path) -> tuple[control.StateSpace, dict[str, object]]:
    """Read a file of :func:`save_linear`: the model (a LinearModel where the file has the signals'
    tags) and its operating values."""
    path = Path(path)
    if path.suffix == ".npz":
        with np.load(path, allow_pickle=False) as f:
            raw = {k: f[k] for k in f.files}
        names = {k: [str(s) for s in raw[k]] for k in ("state_names", "input_names", "output_names")}
        meta_text, label = str(raw["meta"]), str(raw["name"])
        tags_text = str(raw["signal_tags"]) if "signal_tags" in raw else ""
    elif path.suffix == ".mat":
        raw = scipy.io.loadmat(path)
        names = {k: [_text(s) for s in np.ravel(raw[k])] for k in ("state_names", "input_names", "output_names")}
        meta_text, label = _text(raw["meta"]), _text(raw["name"])
        tags_text = _text(raw["signal_tags"]) if "signal_tags" in raw else ""
    else:
        raise ParameterError(f"linear model file '{path}': expected a .npz or .mat file name")
    mats = [np.atleast_2d(np.asarray(raw[k], dtype=float)) for k in ("A", "B", "C", "D")]
    n, m, p = len(names["state_names"]), len(names["input_names"]), len(names["output_names"])
    A, B, C, D = (M.reshape(shape) for M, shape in zip(mats, ((n, n), (n, m), (p, n), (p, m)), strict=True))
    if tags_text:
        tags = json.loads(tags_text)
        signals = {g: [Signal(output_name(n) if g == "output" else n, *t)
                       for n, t in zip(names[f"{g}_names"], tags[g], strict=True)] for g in _GROUPS}
        sys: control.StateSpace = LinearModel(A, B, C, D, states=signals["state"], inputs=signals["input"],
                                              outputs=signals["output"], name=label)
    else:
        sys = control.ss(A, B, C, D, states=names["state_names"], inputs=names["input_names"],
                         outputs=names["output_names"], name=label)
    values: dict[str, object] = json.loads(meta_text)
    for k in ("x0", "u0", "y0"):
        if k in raw:
            values[k] = np.ravel(np.asarray(raw[k], dtype=float))
    return sys, values


def _text(cell: object) -> str:
    """A string from a MATLAB cell or char array as scipy.io reads it."""
    while isinstance(cell, np.ndarray):
        cell = cell.ravel()[0] if cell.size else ""
    return str(cell).strip()


def finite_difference_jacobians(op: OperatingPoint, step: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Central finite differences of f (the state derivative) in x and u at ``op``, with a
    relative step ``step`` * max(1, |x_i|): the reference of the tests and the benchmark."""
    dae = op.model.dae
    if dae.n_z:
        raise ModelError(f"{dae.name}: finite differences are taken on explicit ODE models only (n_z = 0)")

    def f(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return np.array(dae.function(0.0, x, op.z, u, [])[0]).ravel()

    A = np.zeros((dae.n_x, dae.n_x))
    B = np.zeros((dae.n_x, dae.n_u))
    for j in range(dae.n_x):
        h = step * max(1.0, abs(op.x[j]))
        e = np.zeros(dae.n_x)
        e[j] = h
        A[:, j] = (f(op.x + e, op.u) - f(op.x - e, op.u)) / (2 * h)
    for j in range(dae.n_u):
        h = step * max(1.0, abs(op.u[j]))
        e = np.zeros(dae.n_u)
        e[j] = h
        B[:, j] = (f(op.x, op.u + e) - f(op.x, op.u - e)) / (2 * h)
    return A, B
