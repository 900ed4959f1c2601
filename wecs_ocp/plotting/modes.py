"""Mode-shape figures of component modal analyses."""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..model.modes import ModalResult


def mode_shape_figure(result: ModalResult, n_modes: int = 6) -> Figure:
    """The first ``n_modes`` mode shapes against the span (normalised to a peak of 1).

    Bending modes are drawn by their deflection, torsion modes by their rotation.
    """
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    if result.shapes is None or result.positions is None:
        ax.text(0.5, 0.5, "no spatial mode shapes for this component", ha="center", transform=ax.transAxes)
        return fig
    dof = np.array(result.dof_names)
    for k in range(min(n_modes, len(result.names))):
        col = result.shapes[:, k]
        family = dof[np.argmax(np.abs(col))].split(".")[0]
        kind = "theta" if np.all(np.char.find(dof[np.char.startswith(dof, family + ".")].astype(str), ".w") < 0) else "w"
        rows = np.array([d.startswith(f"{family}.{kind}") for d in dof])
        x = np.concatenate([[0.0], result.positions[rows]])
        shape = np.concatenate([[0.0], col[rows]])
        peak = shape[np.argmax(np.abs(shape))]
        ax.plot(x, shape / peak if peak else shape, marker="o", ms=3,
                label=f"{result.names[k]}: {result.frequencies_hz[k]:.3f} Hz")
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_xlabel("distance from the root (m)")
    ax.set_ylabel("normalised mode shape (-)")
    rpm = f", {result.rotor_speed_rpm:g} rpm" if result.rotor_speed_rpm else ""
    ax.set_title(f"{result.component} modes, {result.sections} sections{rpm}")
    ax.legend(fontsize=8)
    return fig
